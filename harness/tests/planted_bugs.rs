//! The harness's claims can fail: with one known defect planted in the solver
//! (`icepic_solver::planted`, a test-only feature this crate's dev-dependency turns on), the
//! claim named for it fails; without it the same claim passes (the check's own test). Each case
//! is one short run of the check at test size.

use icepic_harness::check::runner::Level;
use icepic_harness::check::{CheckResult, Verdict};
use icepic_harness::checks::{free_drift, mirror_symmetry, stress_ratio};
use icepic_solver::planted::{self, Bug};

fn assert_fails(r: &CheckResult, bug: Bug) {
    assert_eq!(r.verdict, Verdict::Fail, "{} passes with {bug:?} planted: measured {:e}", r.id, r.measured);
}

/// sin(phi) 1 % too large in the rheology: eta is 1 % too large, the RMS Mohr radius of every
/// plastic cell 1 % above p sin(phi) of the scene, the ratio ~2 % above Kp.
#[test]
fn yield_surface_catches_sin_phi_one_percent_off() {
    let r = planted::with(Bug::SinPhiOnePercent, || stress_ratio::yield_surface_of(Level::Test, &[40.0], 1.0));
    assert_fails(&r, Bug::SinPhiOnePercent);
    assert!(r.metrics["max_deviation"] > 0.01, "{:?}", r.metrics);
}

/// The hourglass constant doubled in Delta: the solver's Delta is no longer the cell RMS of the
/// bilinear strain rate the harness integrates, so R = eta Delta_rms falls short of p sin(phi)
/// wherever the velocity has a checkerboard part.
#[test]
fn yield_surface_catches_the_hourglass_constant_doubled() {
    let r = planted::with(Bug::HourglassDoubled, || stress_ratio::yield_surface_of(Level::Test, &[40.0], 1.0));
    assert_fails(&r, Bug::HourglassDoubled);
}

/// Water drag with the wrong sign: the ice accelerates away from the current instead of
/// relaxing to it.
#[test]
fn free_drift_catches_the_drag_sign() {
    let r = planted::with(Bug::DragSign, || free_drift::check(Level::Test));
    assert_fails(&r[0], Bug::DragSign);
}

/// The structure mask one node short: the mask is no longer symmetric about the centre line.
#[test]
fn mirror_symmetry_catches_the_mask_one_node_short() {
    let r = planted::with(Bug::MaskOneNodeShort, || mirror_symmetry::check(Level::Test));
    assert_fails(&r[0], Bug::MaskOneNodeShort);
}
