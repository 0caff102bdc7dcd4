//! The nonlinear loop both methods share, after argmin's split of one iteration from the loop
//! that drives it: evaluate the residual, iterate until it is below `pseudo_tolerance`, the
//! iteration limit is reached, it stops changing ([`super::report::stalled`]) or it is no longer
//! finite, and record why ([`super::report::NonlinearStop`]).

use super::problem::Momentum;
use super::report::{stalled, MomentumReport};
use super::work::Work;
use crate::linear::LinearError;

/// One nonlinear method: an iteration from the current velocities.
pub trait NonlinearIteration {
    /// Advance (u, v) by one iteration. On entry `work` holds the residual at (u, v) (see
    /// [`Momentum::residual`]).
    fn next_iter(
        &mut self,
        m: &Momentum,
        u: &mut [f64],
        v: &mut [f64],
        work: &mut Work,
        report: &mut MomentumReport,
    ) -> Result<(), LinearError>;

    /// The scaled residual the loop stops on (m/s) and its node, leaving eta(u, v) in `eta`,
    /// the stress forces in `work.fu/fv` and the gradient in `work.ru/rv`: by default that of
    /// Eq. 2.1 ([`Momentum::residual`]); a method with unknowns beside (u, v) adds theirs.
    fn residual(&mut self, m: &Momentum, u: &[f64], v: &[f64], eta: &mut [f64], work: &mut Work) -> (f64, usize) {
        m.residual(u, v, eta, work)
    }
}

/// Run `method` from (u, v) until the loop stops; leaves eta(u, v) in `eta`.
pub fn iterate(
    m: &Momentum,
    method: &mut impl NonlinearIteration,
    u: &mut [f64],
    v: &mut [f64],
    eta: &mut [f64],
    work: &mut Work,
) -> Result<MomentumReport, LinearError> {
    let s = m.settings;
    let mut report = MomentumReport::default();
    let (mut res, mut node) = method.residual(m, u, v, eta, work);
    report.residual_history.push(res);
    while res >= s.pseudo_tolerance && report.pseudo_iterations < s.max_pseudo_iterations {
        method.next_iter(m, u, v, work, &mut report)?;
        report.pseudo_iterations += 1;
        (res, node) = method.residual(m, u, v, eta, work);
        report.residual_history.push(res);
        if !res.is_finite() || stalled(&report.residual_history) {
            break;
        }
    }
    report.finish(res, node, s);
    Ok(report)
}
