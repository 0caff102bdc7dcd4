//! Free drift at test size: with no structure the ice relaxes to the water velocity under
//! quadratic drag.

mod common;

use std::sync::OnceLock;

use common::{assert_pass, claim};
use icepic_harness::check::runner::Level;
use icepic_harness::check::CheckResult;

fn results() -> &'static [CheckResult] {
    static R: OnceLock<Vec<CheckResult>> = OnceLock::new();
    R.get_or_init(|| icepic_harness::checks::free_drift::check(Level::Test))
}

/// Tolerance: backward-Euler global error bound t dt k^2 |w0|^3 plus the sum of the steps'
/// final residuals (derived in free_drift.rs).
#[test]
fn free_drift_relaxes_to_water_velocity_as_the_quadratic_drag_solution() {
    assert_pass(claim(results(), "free_drift.relaxation"));
}

/// Tolerance: the sum of the steps' final scaled residuals.
#[test]
fn free_drift_follows_the_backward_euler_recursion_within_the_residuals() {
    assert_pass(claim(results(), "free_drift.backward_euler"));
}
