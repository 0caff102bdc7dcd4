//! The momentum solve converges, at test size: every step of the reduced base case at the
//! paper's e0 = 1e-20 and dt = 1 s, the peak force settled against the iteration count (caps
//! chosen from the measured iterations, the one short of the most binding), and the hard steps
//! ending below the tolerance.

mod common;

use std::sync::OnceLock;

use common::{assert_pass, claim};
use icepic_harness::check::runner::Level;
use icepic_harness::check::CheckResult;
use icepic_harness::checks::solver_convergence::newton_caps;

fn results() -> &'static [CheckResult] {
    static R: OnceLock<Vec<CheckResult>> = OnceLock::new();
    R.get_or_init(|| icepic_harness::checks::solver_convergence::check(Level::Test))
}

/// Tolerance: zero unconverged steps (solver.pseudo_tolerance, 1e-5 m/s scaled).
#[test]
fn every_step_of_the_base_case_converges_at_the_papers_e0() {
    assert_pass(claim(results(), "solver_convergence.every_step"));
}

/// Tolerance: 0.5 % between the cap one short of the most iterations a step took (which must
/// leave a step unconverged) and the cap that converges every step.
#[test]
fn peak_force_is_settled_against_the_iteration_count() {
    let r = claim(results(), "solver_convergence.iteration_budget");
    assert_pass(r);
    let most = r.metrics["most_iterations"];
    assert!(r.evidence.rows.iter().any(|row| row[1].to_string() == format!("max_pseudo_iterations = {}", most - 1.0)));
}

#[test]
fn budget_caps_end_with_the_binding_cap_and_the_measured_most() {
    assert_eq!(newton_caps(24), [1.0, 2.0, 4.0, 8.0, 16.0, 23.0, 24.0]);
    assert_eq!(newton_caps(9), [1.0, 2.0, 4.0, 8.0, 9.0]);
    assert_eq!(newton_caps(1), [1.0]);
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
