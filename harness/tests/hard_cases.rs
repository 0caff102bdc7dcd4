//! The hard-case catalogue (`scenes/hard`), reduced for `cargo test`: a 20 m grid and 6
//! particles per cell instead of the files' 10 m and 16, over the files' own durations (20 s,
//! or 4 steps of 50 s for large-dt). Per scene, two claims:
//! - `is_finite_conserves_volume_and_caps_concentration`: no panic, finite fields, volume
//!   conserved to 1e-12, concentration <= 1 after every step; a stop must be a clear
//!   `RunError` (stage, step, location);
//! - `every_pseudo_time_loop_converges`: every step's nonlinear loop reaches its tolerance.

use icepic_harness::regression::hard_cases::{
    catalogue_files, default_catalogue_dir, load_hard_case, run_hard_case, HardCaseReport,
};
use icepic_solver::RunError;

/// The coarsening for `cargo test`: every catalogue length is a multiple of 20 m and every
/// structure still covers grid nodes at 20 m.
const REDUCED: &[&str] = &["domain.cell_size=20", "ice.particles_per_cell=6"];

fn run_reduced(file: &str) -> HardCaseReport {
    let case = load_hard_case(&default_catalogue_dir().join(file), REDUCED).unwrap_or_else(|e| panic!("{e}"));
    run_hard_case(&case.scene)
}

fn assert_invariants(r: &HardCaseReport) {
    let failures = r.invariant_failures();
    assert!(failures.is_empty(), "{failures:?}\n{r:#?}");
    match &r.error {
        None => assert_eq!(r.steps, r.steps_planned),
        Some(e @ RunError::NonFinite { stage, location, .. }) => {
            assert!(!stage.is_empty() && !location.is_empty(), "unclear error: {e}");
        }
        Some(e) => panic!("a valid scene stopped with {e}"),
    }
}

fn assert_converges(r: &HardCaseReport) {
    assert_eq!(r.convergence_failure(), None);
}

macro_rules! hard_case {
    ($name:ident, $file:literal) => {
        mod $name {
            use super::*;

            #[test]
            fn is_finite_conserves_volume_and_caps_concentration() {
                assert_invariants(&run_reduced($file));
            }

            #[test]
            fn every_pseudo_time_loop_converges() {
                assert_converges(&run_reduced($file));
            }
        }
    };
}

hard_case!(thin_ice, "thin-ice.toml");
hard_case!(thick_ice, "thick-ice.toml");
hard_case!(fast_drift, "fast-drift.toml");
hard_case!(slow_drift, "slow-drift.toml");
hard_case!(phi_20, "phi-20.toml");
hard_case!(phi_50, "phi-50.toml");
hard_case!(full_concentration, "full-concentration.toml");
hard_case!(sparse_ice, "sparse-ice.toml");
hard_case!(large_dt, "large-dt.toml");
hard_case!(e0_tiny, "e0-tiny.toml");
hard_case!(p_star_low, "p-star-low.toml");
hard_case!(p_star_high, "p-star-high.toml");
hard_case!(structure_at_wall, "structure-at-wall.toml");
hard_case!(two_structures, "two-structures.toml");
hard_case!(structure_at_ice_edge, "structure-at-ice-edge.toml");
hard_case!(tight_domain, "tight-domain.toml");
hard_case!(no_ice, "no-ice.toml");
hard_case!(opposing_wind, "opposing-wind.toml");

/// The files above, so that a scene added to the catalogue without a test is noticed.
const TESTED: &[&str] = &[
    "e0-tiny",
    "fast-drift",
    "full-concentration",
    "large-dt",
    "no-ice",
    "opposing-wind",
    "p-star-high",
    "p-star-low",
    "phi-20",
    "phi-50",
    "slow-drift",
    "sparse-ice",
    "structure-at-ice-edge",
    "structure-at-wall",
    "thick-ice",
    "thin-ice",
    "tight-domain",
    "two-structures",
];

#[test]
fn every_catalogue_scene_states_its_claim_is_valid_at_both_sizes_and_is_tested_here() {
    let files = catalogue_files(&default_catalogue_dir()).unwrap();
    let mut names = Vec::new();
    for f in &files {
        let full = load_hard_case(f, &[]).unwrap_or_else(|e| panic!("{e}"));
        assert!(full.claim.contains("correct run"), "{}: the claim must say what a correct run shows", full.name);
        load_hard_case(f, REDUCED).unwrap_or_else(|e| panic!("reduced: {e}"));
        names.push(full.name);
    }
    assert_eq!(names, TESTED);
}

#[test]
fn a_report_with_a_panic_is_classified_as_a_failure() {
    // No valid scene is known to panic, so catch_unwind itself is not exercised here; this
    // checks that a caught panic is classified as a failure.
    let mut r = run_reduced("no-ice.toml");
    assert!(!r.outcome().is_failure(), "{:?}", r.outcome());
    r.panic = Some("index out of bounds".into());
    assert!(r.outcome().is_failure() && r.outcome().to_string().contains("panicked"));
}
