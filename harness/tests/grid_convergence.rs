//! Check 4 at test size: convergence of the force of the loaded phase (t in [50, 100] s, after
//! the impact) under grid (40, 20, 10 m, 30 particles per cell), time-step (on 20 m) and particle
//! refinement (13, 30, 60 per cell on 10 m). Every claim either
//! passes or is a known failure that must still fail (`check::known_failures`: when it starts
//! to pass, remove its entry). The GCI formulas are unit-tested against Celik et al.'s worked
//! example in harness/src/check/gci.rs (`gci_matches_celik_worked_example`). The standard level
//! (20, 10, 5 m, dt study and particles on 5 m) runs with `icepic verify` (87 s of CPU in
//! release).

mod common;

use std::sync::OnceLock;

use common::{assert_pass, assert_pass_or_known, assert_reported, claim};
use icepic_harness::check::runner::Level;
use icepic_harness::check::CheckResult;
use icepic_harness::checks::grid_convergence;

fn results() -> &'static [CheckResult] {
    static R: OnceLock<Vec<CheckResult>> = OnceLock::new();
    R.get_or_init(|| grid_convergence::check(Level::Test))
}

const IDS: [&str; 8] = [
    "grid_convergence.grid.loaded_peak_fx",
    "grid_convergence.grid.plateau_mean_fx",
    "grid_convergence.grid_viscoplastic.loaded_peak_fx",
    "grid_convergence.grid_viscoplastic.plateau_mean_fx",
    "grid_convergence.time_step.loaded_peak_fx",
    "grid_convergence.time_step.plateau_mean_fx",
    "grid_convergence.particles_per_cell.loaded_peak_fx",
    "grid_convergence.particles_per_cell.plateau_mean_fx",
];

#[test]
fn every_study_reports_order_extrapolation_and_gci_over_the_loaded_phase() {
    assert_eq!(results().iter().map(|r| r.id.as_str()).collect::<Vec<_>>(), IDS);
    for id in IDS {
        let r = claim(results(), id);
        assert_reported(r, 3);
        for key in ["order", "extrapolated", "gci_fine", "asymptotic_ratio", "convergence_ratio"] {
            assert!(r.metrics.contains_key(key), "{id}: metric {key}");
        }
    }
    assert_eq!(grid_convergence::scene(Level::Test).time.duration, grid_convergence::DURATION);
}

/// Tolerance: GCI_fine <= 5 % if monotone, 1.25 x range <= 5 % if oscillatory
/// (grid_convergence::GCI_BOUND, below the 6 % gaps between shapes in the paper's Table 1),
/// every step converged.
#[test]
fn loaded_force_converges_under_time_step_refinement() {
    assert_pass(claim(results(), "grid_convergence.time_step.loaded_peak_fx"));
    assert_pass(claim(results(), "grid_convergence.time_step.plateau_mean_fx"));
}

/// As above, for 13, 30 and 60 particles per cell on 10 m cells (the finest of this level's
/// grids). Measured: GCI_fine 0.48 % (peak) and 0.06 % (mean), monotone.
#[test]
fn loaded_force_converges_under_particle_refinement() {
    assert_pass(claim(results(), "grid_convergence.particles_per_cell.loaded_peak_fx"));
    assert_pass(claim(results(), "grid_convergence.particles_per_cell.plateau_mean_fx"));
}

/// As above, on 40, 20 and 10 m cells: a known failure (the force falls with every halving of
/// the cell).
#[test]
fn loaded_force_converges_under_grid_refinement_or_is_a_known_failure() {
    assert_pass_or_known(claim(results(), "grid_convergence.grid.loaded_peak_fx"), Level::Test);
    assert_pass_or_known(claim(results(), "grid_convergence.grid.plateau_mean_fx"), Level::Test);
}

/// With the viscoplastic regularisation (tau = 40 s) the loaded force converges on 40, 20, 10 m
/// cells where the paper's law does not (the claim above): measured GCI_fine 4.2 % (peak) and
/// 4.7 % (mean), monotone, observed order about 1 (release runs of the check's scenes).
#[test]
fn loaded_force_converges_under_grid_refinement_with_the_viscoplastic_regularisation() {
    assert_pass(claim(results(), "grid_convergence.grid_viscoplastic.loaded_peak_fx"));
    assert_pass(claim(results(), "grid_convergence.grid_viscoplastic.plateau_mean_fx"));
}

/// `scenes/grid_channel.toml`, the file the book's grid pictures are made from, is the
/// study's scene, so the pictures show what the claims measure.
#[test]
fn the_grid_channel_scene_file_is_the_grid_studys_scene() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/grid_channel.toml");
    let file = icepic_solver::Scene::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(file, grid_convergence::scene(Level::Standard));
}
