//! The 2-D manufactured stress of `checks::nodal_forces`: the solver's nodal forces and cell
//! stresses converge at second order. A slip in the solver's shear term must fail these tests:
//! that mutant is listed in `ci/mutants-required.txt` with this test target.

use icepic_harness::check::runner::Level;
use icepic_harness::check::Verdict;
use icepic_harness::checks::nodal_forces;

#[test]
fn nodal_forces_and_cell_stresses_of_a_smooth_2d_field_converge_at_second_order() {
    for r in nodal_forces::check(Level::Test) {
        assert_eq!(
            r.verdict,
            Verdict::Pass,
            "{}: order {:.3}, bound {}\n{:?}",
            r.id,
            r.measured,
            r.expected.describe(),
            r.evidence
        );
    }
}

#[test]
fn the_error_falls_by_about_four_with_each_halving_of_the_cell() {
    let e: Vec<_> = nodal_forces::CELLS.iter().map(|&n| nodal_forces::errors(n)).collect();
    for w in e.windows(2) {
        eprintln!("{:?} -> {:?}", w[0], w[1]);
        assert!(w[0].force / w[1].force > 3.0 && w[0].stress / w[1].stress > 3.0, "{:?} -> {:?}", w[0], w[1]);
    }
}
