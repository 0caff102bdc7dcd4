//! The harness's claims can fail: each test plants a defect from the test side (the solver is
//! given a perturbed constant, forcing or geometry while the claim keeps the nominal one) and
//! shows that the claim named for it fails; the check's own test shows it passes without. Each
//! case is one short run of the check at test size. Slips in the solver's code are covered by
//! the mutants listed in `ci/mutants-required.txt`.

use icepic_harness::check::runner::Level;
use icepic_harness::check::{CheckResult, Verdict};
use icepic_harness::checks::{free_drift, mirror_symmetry, stress_ratio};

fn assert_fails(r: &CheckResult, defect: &str) {
    assert_eq!(r.verdict, Verdict::Fail, "{} passes with {defect}: measured {:e}", r.id, r.measured);
}

/// The solver's sin(phi) 1 % above the claim's (the claim's sin(phi) scaled by 1/1.01): the
/// RMS Mohr radius of every plastic cell stands 1 % off p sin(phi), the ratio ~2 % off Kp.
#[test]
fn yield_surface_catches_sin_phi_one_percent_off() {
    let r = stress_ratio::yield_surface_of(Level::Test, &[40.0], 1.0 / 1.01);
    assert_fails(&r, "sin(phi) 1 % off");
    assert!(r.metrics["max_deviation"] > 0.009, "{:?}", r.metrics);
}

/// The solver given a water drag 10 % too large: the ice relaxes to the current faster than
/// w0 / (1 + k |w0| t) of the nominal drag (0.008 m/s apart at 60 s, against a bound of 5e-4).
#[test]
fn free_drift_catches_a_water_drag_ten_percent_off() {
    let nominal = free_drift::scene(Level::Test);
    let mut perturbed = nominal.clone();
    perturbed.drift.water_drag *= 1.1;
    let r = free_drift::claims(&perturbed, &nominal);
    assert_fails(&r[0], "the water drag x 1.1");
}

/// The mirrored run given its structure a quarter cell off the mirror image (the mask no longer
/// symmetric, as a mask one node short would make it): the claim must see it.
#[test]
fn mirror_symmetry_catches_a_structure_a_quarter_cell_off_its_mirror_image() {
    let a = mirror_symmetry::scene(Level::Test, 200.0);
    let mut b = mirror_symmetry::mirrored(&a);
    let mut v = b.structures().to_vec();
    v[0].center[1] += 0.25 * a.domain.cell_size;
    b.structure = icepic_solver::scene::Structures::One(v.remove(0));
    let r = mirror_symmetry::compare(&a, &b);
    assert_fails(&r[0], "the mirrored structure a quarter cell off");
}
