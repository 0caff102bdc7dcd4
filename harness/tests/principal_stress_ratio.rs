//! Check 1 at test size: the Mohr-Coulomb principal-stress ratio of the stress the momentum
//! equation integrates, and the proof that the claim can fail.

mod common;

use std::sync::OnceLock;

use common::{assert_pass, assert_pass_or_known, assert_reported};
use icepic_harness::check::runner::Level;
use icepic_harness::check::{CheckResult, Verdict};
use icepic_harness::checks::stress_ratio;

fn yield_surface() -> &'static CheckResult {
    static R: OnceLock<CheckResult> = OnceLock::new();
    R.get_or_init(|| stress_ratio::yield_surface(Level::Test))
}

fn balanced() -> &'static CheckResult {
    static R: OnceLock<CheckResult> = OnceLock::new();
    R.get_or_init(|| stress_ratio::balanced_vs_iterations(Level::Test))
}

#[test]
fn passive_ratio_matches_the_printed_values() {
    // Kp = 3.00, 3.69, 4.60, 5.83 at 30, 35, 40, 45 deg (printed to 0.005).
    for (phi, kp) in [(30.0, 3.00), (35.0, 3.69), (40.0, 4.60), (45.0, 5.83)] {
        assert!((stress_ratio::passive_ratio(phi) - kp).abs() <= 0.005, "phi = {phi}");
    }
}

/// Tolerance: each cell's round-off bound (stress_ratio::roundoff_bound). The census must have
/// found plastic cells at every phi, and the evidence shows why the claim is the cell's RMS
/// circle: pointwise (Gauss points, centre) the ratio is within 1 % of Kp in a minority of the
/// plastic cells.
#[test]
fn plastic_cells_are_on_the_yield_surface_of_the_cell_mean_formulation() {
    let r = yield_surface();
    assert_pass(r);
    assert_reported(r, stress_ratio::FRICTION_ANGLES.len());
    let col = |name: &str| r.evidence.columns.iter().position(|c| c == name).unwrap();
    for row in &r.evidence.rows {
        let num = |k: usize| match row[k] {
            icepic_harness::check::Cell::Num(x) => x,
            icepic_harness::check::Cell::Int(i) => i as f64,
            _ => f64::NAN,
        };
        assert!(num(col("plastic")) > 100.0, "plastic cells at every phi: {row:?}");
        assert!(num(col("centres_within_1pc")) < 0.5, "the centre stress is not the claim: {row:?}");
    }
}

/// The claim can fail: the same census with sin(phi) one part in a million off the solver's
/// (the stress evaluated with a sin(phi) the solver's eta was not made with) fails, since the
/// round-off bound of every cell is below 4e-7.
#[test]
fn yield_surface_fails_when_the_stress_and_the_solvers_eta_disagree_on_sin_phi_by_1e_6() {
    let r = stress_ratio::yield_surface_of(Level::Test, &[40.0], 1.0 + 1e-6);
    assert_eq!(r.verdict, Verdict::Fail, "{:?}", r.measured);
    assert!(r.measured > 1.0);
}

#[test]
fn balanced_ratio_is_reported_for_every_pseudo_iteration_cap() {
    assert_reported(balanced(), 5);
}

/// Tolerance 1 % on the 99th percentile; the step must have converged. A known failure at the
/// test level (`check::known_failures`): the residual test is met before the viscosity field has
/// settled to 1 % everywhere.
#[test]
fn balanced_ratio_is_within_one_percent_once_the_step_converges_or_is_a_known_failure() {
    assert_pass_or_known(balanced(), Level::Test);
}

/// Tolerance 1e-9: the set-up is uniform across y, so e_xy is round-off.
#[test]
fn uniaxial_compression_against_a_wall_is_in_the_passive_state() {
    assert_pass(&stress_ratio::uniaxial(Level::Test));
}
