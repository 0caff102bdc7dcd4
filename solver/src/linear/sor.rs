//! Point successive over-relaxation, the paper's linear solver (App. B), stopped on the scaled
//! residual rather than on the size of the last update (with eta ~ 1e22 an update
//! test passes after two sweeps while rigid zones have not moved).

use super::seam::{LinearError, LinearOutcome, LinearSolver, StopReason, SymmetricSystem};

/// Point SOR as a [`LinearSolver`] (the settings' `sor_omega`, `linear_tolerance`,
/// `max_sor_sweeps`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointSor {
    pub omega: f64,
    pub tolerance: f64,
    pub max_sweeps: u32,
}

impl LinearSolver for PointSor {
    fn solve(&mut self, sys: &SymmetricSystem, x: &mut [f64]) -> Result<LinearOutcome, LinearError> {
        Ok(solve(sys, x, self.omega, self.tolerance, self.max_sweeps, None))
    }
}

/// How often (in sweeps) the residual is evaluated; MITgcm's line SOR checks every 2.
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
    sys: &SymmetricSystem,
    x: &mut [f64],
    omega: f64,
    tolerance: f64,
    max_sweeps: u32,
    mut trace: Option<&mut SorTrace>,
) -> LinearOutcome {
    let mut residual = sys.scaled_residual(x).0;
    if residual < tolerance {
        return LinearOutcome { iterations: 0, residual: Some(residual), reason: StopReason::Converged };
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
            return LinearOutcome { iterations: sweep, residual: Some(residual), reason: StopReason::Converged };
        }
        if !residual.is_finite() {
            break;
        }
    }
    LinearOutcome { iterations: max_sweeps, residual: Some(residual), reason: StopReason::IterationLimit }
}

/// One point-SOR sweep over the free nodes in index order; returns the largest update (m/s).
pub fn sweep(sys: &SymmetricSystem, x: &mut [f64], omega: f64) -> f64 {
    let mut max_update: f64 = 0.0;
    for n in 0..x.len() {
        if sys.fixed[n] {
            continue;
        }
        let mut off = 0.0;
        sys.for_each_off_diagonal(n, |m, a| {
            if !sys.fixed[m] {
                off += a * x[m];
            }
        });
        let new = (1.0 - omega) * x[n] + omega * (sys.rhs[n] - off) / sys.diagonal(n);
        max_update = max_update.max((new - x[n]).abs());
        x[n] = new;
    }
    max_update
}
