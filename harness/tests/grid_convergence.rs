//! Check 4 at test size: convergence of the force under grid, time-step and particle refinement
//! (issue #3). The GCI formulas are unit-tested against Celik et al.'s worked example in
//! harness/src/gci.rs (`gci_matches_celik_worked_example`).

mod common;

use std::sync::OnceLock;

use common::{assert_pass, assert_reported, claim};
use icepic_harness::report::CheckResult;
use icepic_harness::runner::Level;

fn results() -> &'static [CheckResult] {
    static R: OnceLock<Vec<CheckResult>> = OnceLock::new();
    R.get_or_init(|| icepic_harness::grid_convergence::check(Level::Test))
}

const IDS: [&str; 6] = [
    "grid_convergence.grid.peak_fx",
    "grid_convergence.grid.plateau_mean_fx",
    "grid_convergence.time_step.peak_fx",
    "grid_convergence.time_step.plateau_mean_fx",
    "grid_convergence.particles_per_cell.peak_fx",
    "grid_convergence.particles_per_cell.plateau_mean_fx",
];

#[test]
fn every_study_reports_order_extrapolation_and_gci() {
    for id in IDS {
        let r = claim(results(), id);
        assert_reported(r, 3);
        for key in ["order", "extrapolated", "gci_fine", "asymptotic_ratio", "convergence_ratio"] {
            assert!(r.metrics.contains_key(key), "{id}: metric {key}");
        }
    }
}

/// Tolerance: monotone and GCI_fine <= 5 % (grid_convergence::GCI_BOUND, below the 6 % gaps
/// between shapes in the paper's Table 1), every step converged.
#[test]
fn force_converges_under_grid_time_step_and_particle_refinement() {
    let failed: Vec<String> = IDS
        .iter()
        .map(|id| claim(results(), id))
        .filter(|r| !r.passed())
        .map(|r| format!("{}: {}", r.id, r.notes.join("; ")))
        .collect();
    assert!(failed.is_empty(), "{}", failed.join("\n"));
    for id in IDS {
        assert_pass(claim(results(), id));
    }
}
