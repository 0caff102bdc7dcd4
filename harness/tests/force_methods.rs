//! The two force methods agree on a wall-to-wall structure (derived in
//! harness/src/checks/force_methods.rs), and a structure that leaves a gap at the walls breaks
//! the relation.

mod common;

use common::assert_pass;
use icepic_harness::check::runner::Level;
use icepic_harness::check::Verdict;
use icepic_harness::checks::force_methods;
use icepic_solver::scene::Structures;

/// Tolerance: the round-off bound of two recursive sums of 4 (ny + 1) terms (force_methods.rs).
#[test]
fn line_force_equals_mask_reaction_on_a_wall_to_wall_structure() {
    assert_pass(&force_methods::check(Level::Test)[0]);
}

/// A planted defect from the test side: the solver's square is two cells narrower than the
/// channel (a one-cell gap at each wall, its upstream face where it was) while the claim keeps
/// the nominal wall-to-wall line; the flanks' shear and the gap cells enter the mask reaction
/// and not the line, and the claim must fail.
#[test]
fn a_structure_short_of_the_walls_fails_the_wall_to_wall_claim() {
    let nominal = force_methods::scene(Level::Test);
    let mut perturbed = nominal.clone();
    let mut s = perturbed.structures()[0].clone();
    let dx = nominal.domain.cell_size;
    s.width -= 2.0 * dx;
    s.center[0] += dx;
    perturbed.structure = Structures::One(s);
    let r = force_methods::wall_to_wall(&perturbed, &nominal);
    assert_eq!(r.verdict, Verdict::Fail, "measured {:e}, bound {}", r.measured, r.expected.describe());
}
