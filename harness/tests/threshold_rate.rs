//! Check 3 at test size: the force does not depend on the threshold rate e0.

mod common;

use std::sync::OnceLock;

use common::{assert_pass, assert_reported, claim};
use icepic_harness::check::runner::Level;
use icepic_harness::check::CheckResult;
use icepic_harness::checks::threshold_rate;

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

/// Tolerance 0.5 % on the peak; T >= the default delta_min (the paper's e0 = 1e-20
/// is below what double precision solves: `smallest_solvable_floor`).
#[test]
fn force_is_insensitive_to_the_threshold_rate_up_to_the_default_floor() {
    assert_pass(claim(results(), "threshold_rate.insensitive_below"));
}

/// Tolerance 0.5 % on the peak.
#[test]
fn default_delta_min_does_not_change_the_peak_force() {
    assert_pass(claim(results(), "threshold_rate.default_floor"));
}
