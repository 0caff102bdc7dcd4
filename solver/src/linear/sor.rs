//! Point successive over-relaxation, the paper's linear solver (App. B), stopped on the scaled
//! residual rather than on the size of the last update (NOTES.md: with eta ~ 1e22 an update
//! test passes after two sweeps while rigid zones have not moved).

use super::{LinearOutcome, NodeSystem, StopReason};
use crate::stress_divergence::CENTRE;

/// How often (in sweeps) the residual is evaluated; MITgcm checks every 2 (NOTES.md).
pub const CHECK_EVERY: u32 = 2;

/// Per-sweep record, for tests and reports: the largest update and the scaled residual.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SorTrace {
    pub max_update: Vec<f64>,
    pub residual: Vec<f64>,
}

/// Solve in place from the initial guess in `x`. Stops when the scaled residual is below
/// `tolerance` (m/s) or after `max_sweeps`.
pub fn solve(
    sys: &NodeSystem,
    x: &mut [f64],
    omega: f64,
    tolerance: f64,
    max_sweeps: u32,
    mut trace: Option<&mut SorTrace>,
) -> LinearOutcome {
    let mut residual = sys.scaled_residual(x).0;
    if residual < tolerance {
        return LinearOutcome { sweeps: 0, residual, reason: StopReason::Converged };
    }
    for sweep in 1..=max_sweeps {
        let max_update = self::sweep(sys, x, omega);
        let check = sweep % CHECK_EVERY == 0 || sweep == max_sweeps || trace.is_some();
        if check {
            residual = sys.scaled_residual(x).0;
        }
        if let Some(t) = trace.as_deref_mut() {
            t.max_update.push(max_update);
            t.residual.push(residual);
        }
        if check && residual < tolerance {
            return LinearOutcome { sweeps: sweep, residual, reason: StopReason::Converged };
        }
        if !residual.is_finite() {
            break;
        }
    }
    LinearOutcome { sweeps: max_sweeps, residual, reason: StopReason::IterationLimit }
}

/// One point-SOR sweep over the free nodes in index order; returns the largest update (m/s).
pub fn sweep(sys: &NodeSystem, x: &mut [f64], omega: f64) -> f64 {
    let mut max_update: f64 = 0.0;
    for n in 0..x.len() {
        if sys.fixed[n] {
            continue;
        }
        let s = &sys.stencil[n];
        let mut off = 0.0;
        for (m, k) in sys.neighbours(n) {
            if !sys.fixed[m] {
                off += s[k] * x[m];
            }
        }
        let new = (1.0 - omega) * x[n] + omega * (sys.rhs[n] - off) / s[CENTRE];
        max_update = max_update.max((new - x[n]).abs());
        x[n] = new;
    }
    max_update
}
