//! Check 3 at test size: the force does not depend on the threshold rate e0, and the check
//! cannot pass by comparing the default floor with itself.

mod common;

use std::sync::OnceLock;

use common::{assert_pass_or_known, assert_reported, claim};
use icepic_harness::check::runner::{base_case, Level, Run};
use icepic_harness::check::{CheckResult, Verdict};
use icepic_harness::checks::threshold_rate::{self, SweepRun};
use icepic_solver::{ForceSample, Summary};

fn results() -> &'static [CheckResult] {
    static R: OnceLock<Vec<CheckResult>> = OnceLock::new();
    R.get_or_init(|| threshold_rate::check(Level::Test))
}

#[test]
fn sweep_varies_both_e0_and_delta_min_including_the_floor_off() {
    let plan = threshold_rate::plan(Level::Test);
    assert!(plan.iter().any(|&(_, dm)| dm == 0.0), "delta_min = 0 is in the sweep");
    assert!(plan.iter().any(|&(_, dm)| (1e-10..=1e-4).contains(&dm)), "a delta_min in [1e-10, 1e-4]");
    assert!(plan.iter().any(|&(e0, _)| e0 < threshold_rate::PAPER_E0), "an e0 below the paper's");
    let r = claim(results(), "threshold_rate.insensitive_below");
    assert_reported(r, plan.len());
}

/// Tolerance 0.5 % on the peak; T >= the default delta_min (the paper's e0 = 1e-20 is below
/// what double precision solves: `smallest_solvable_floor`); the reference is below the default.
#[test]
fn force_is_insensitive_to_the_threshold_rate_up_to_the_default_floor() {
    let r = claim(results(), "threshold_rate.insensitive_below");
    assert_pass_or_known(r, Level::Test);
    if r.verdict == Verdict::Pass {
        assert!(r.metrics["reference_floor"] < icepic_solver::SolverSettings::default().delta_min);
    }
}

/// Tolerance 0.5 % on the peak.
#[test]
fn default_delta_min_does_not_change_the_peak_force() {
    assert_pass_or_known(claim(results(), "threshold_rate.default_floor"), Level::Test);
}

/// A run of the sweep with a made-up outcome: peak `peak` N, `unconverged` steps.
fn fake(e0: f64, delta_min: f64, peak: f64, unconverged: usize) -> SweepRun {
    let run = Run {
        scene: base_case(Level::Test),
        forces: vec![ForceSample { t: 1.0, fx: peak, ..Default::default() }],
        diagnostics: Vec::new(),
        summary: Summary { unconverged_solves: unconverged, ..Summary::default() },
        initial_volume: 1.0,
        error: None,
        wall_seconds: 0.0,
    };
    SweepRun { e0, delta_min, run }
}

/// When no floor below the default converged, the reference would be the default run itself:
/// both claims fail as "cannot check" instead of comparing the default with itself.
#[test]
fn with_no_converged_floor_below_the_default_the_claims_cannot_pass() {
    let dm = icepic_solver::SolverSettings::default().delta_min;
    let runs = [fake(1e-24, 0.0, 1.0e5, 3), fake(threshold_rate::PAPER_E0, dm, 1.0e5, 0)];
    let r = threshold_rate::results(&runs);
    for id in ["threshold_rate.insensitive_below", "threshold_rate.default_floor"] {
        let c = claim(&r, id);
        assert_eq!(c.verdict, Verdict::Fail, "{id}");
        assert!(c.notes.iter().any(|n| n.contains("cannot check")), "{id}: {:?}", c.notes);
    }
}
