//! Check 2 at test size: the PIC stages conserve ice volume.

mod common;

use std::sync::OnceLock;

use common::{assert_pass, claim};
use icepic_harness::check::runner::Level;
use icepic_harness::check::CheckResult;

fn results() -> &'static [CheckResult] {
    static R: OnceLock<Vec<CheckResult>> = OnceLock::new();
    R.get_or_init(|| icepic_harness::checks::mass_conservation::check(Level::Test))
}

/// Tolerance 1e-12 relative (mass_conservation::RELATIVE); round-off is ~1e-14.
#[test]
fn particle_volume_plus_outflow_equals_initial_volume_every_step() {
    assert_pass(claim(results(), "mass_conservation.volume_budget"));
}

#[test]
fn grid_volume_equals_particle_volume_every_step() {
    assert_pass(claim(results(), "mass_conservation.grid_volume"));
}

#[test]
fn ridging_never_changes_volume() {
    assert_pass(claim(results(), "mass_conservation.ridging_volume"));
}

#[test]
fn particle_area_is_never_raised() {
    assert_pass(claim(results(), "mass_conservation.area_never_raised"));
}

/// Exact: the correction assigns 1.0.
#[test]
fn concentration_never_exceeds_one_after_ridging() {
    assert_pass(claim(results(), "mass_conservation.max_concentration"));
}
