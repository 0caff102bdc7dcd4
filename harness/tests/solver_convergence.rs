//! The momentum solve converges, at test size: every step of the reduced base case
//! at the paper's e0 = 1e-20 and dt = 1 s, the peak force settling with the iteration budget,
//! and the hard steps ending below the tolerance.

mod common;

use std::sync::OnceLock;

use common::{assert_pass, claim};
use icepic_harness::check::runner::Level;
use icepic_harness::check::CheckResult;

fn results() -> &'static [CheckResult] {
    static R: OnceLock<Vec<CheckResult>> = OnceLock::new();
    R.get_or_init(|| icepic_harness::checks::solver_convergence::check(Level::Test))
}

/// Tolerance: zero unconverged steps (solver.pseudo_tolerance, 1e-5 m/s scaled).
#[test]
fn every_step_of_the_base_case_converges_at_the_papers_e0() {
    assert_pass(claim(results(), "solver_convergence.every_step"));
}

/// Tolerance: 0.5 % between the last two iteration caps.
#[test]
fn peak_force_settles_as_the_iteration_budget_grows() {
    assert_pass(claim(results(), "solver_convergence.iteration_budget"));
}

#[test]
fn hard_steps_end_below_the_tolerance() {
    assert_pass(claim(results(), "solver_convergence.hard_steps"));
}

#[test]
fn the_papers_sor_scheme_is_reported_beside() {
    let r = claim(results(), "solver_convergence.linear_tolerance");
    assert!(r.evidence.rows.len() >= 2, "one row per SOR tolerance");
}
