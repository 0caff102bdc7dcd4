//! Check 1 at test size: the Mohr-Coulomb principal-stress ratio.

mod common;

use std::sync::OnceLock;

use common::{assert_pass, assert_reported, claim};
use icepic_harness::check::runner::Level;
use icepic_harness::check::CheckResult;
use icepic_harness::checks::stress_ratio;

fn identity() -> &'static CheckResult {
    static R: OnceLock<CheckResult> = OnceLock::new();
    R.get_or_init(|| stress_ratio::identity(Level::Test))
}

fn balanced() -> &'static CheckResult {
    static R: OnceLock<CheckResult> = OnceLock::new();
    R.get_or_init(|| stress_ratio::balanced_vs_iterations(Level::Test))
}

#[test]
fn passive_ratio_matches_the_notes() {
    // Rankine's passive coefficient Kp = (1 + sin phi)/(1 - sin phi) = 3.00, 3.69, 4.60, 5.83 at
    // 30, 35, 40, 45 deg, tabulated to two decimals (0.005).
    for (phi, kp) in [(30.0, 3.00), (35.0, 3.69), (40.0, 4.60), (45.0, 5.83)] {
        assert!((stress_ratio::passive_ratio(phi) - kp).abs() <= 0.005, "phi = {phi}");
    }
}

/// Tolerance 1e-12 (stress_ratio::ROUND_OFF): an identity once eta is re-evaluated.
#[test]
fn plastic_cells_stand_in_the_passive_ratio_with_reevaluated_eta() {
    assert_pass(claim(std::slice::from_ref(identity()), "stress_ratio.identity"));
}

#[test]
fn balanced_ratio_is_reported_for_every_pseudo_iteration_count() {
    assert_reported(balanced(), 5);
}

/// Tolerance 1 % on the 99th percentile.
#[test]
fn balanced_ratio_is_within_one_percent_after_the_pseudo_iterations() {
    assert_pass(balanced());
}

/// Tolerance 1e-9: the set-up is uniform across y, so e_xy is round-off.
#[test]
fn uniaxial_compression_against_a_wall_is_in_the_passive_state() {
    assert_pass(&stress_ratio::uniaxial(Level::Test));
}
