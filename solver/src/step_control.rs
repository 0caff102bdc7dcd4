//! The time step of a run: `time.dt` for every step (the default), or, with
//! `time.adaptive = true`, an adaptive controller.
//!
//! Adaptive control. A step whose momentum solve fails (diverged, not converged to
//! `solver.pseudo_tolerance`, a tangent not positive definite, a non-finite velocity) is
//! rejected: the state is restored from the copy taken before the step and the step retried with
//! dt halved. A smaller dt makes the step's problem better conditioned in the two ways that
//! matter here: the inertia M/dt that holds every node grows against the stress stiffness, and
//! the pressure, held fixed over the step, is held for less time while the ice it pushes
//! decompresses (the plastic-wave limit of splitting transport from momentum; Williams,
//! Tremblay & Lemieux, J. Comput. Phys. 2017). After `GROW_AFTER` accepted steps in a row the
//! step grows by `GROWTH`, up to `time.dt_max`; every step is also bounded by the Courant
//! number `time.cfl` >= max |u| dt / dx, |u| the largest node speed at its start, which the
//! particles are advected with (App. A), and the last step ends on `time.duration`. A step that
//! fails at `time.dt_min` is not halved again: if its solve merely ended unconverged below
//! [`crate::simulation::DIVERGED_RESIDUAL`] it is kept and counted as a fixed step would be;
//! otherwise the run stops with [`RunError::StepControl`].
//!
//! With `time.max_pressure_change` the controller also bounds the splitting error: a step
//! whose estimate ([`crate::pressure::relative_change`], the relative change of the pressure
//! its momentum solve holds fixed) exceeds the bound is rejected and retried with dt halved,
//! and after every accepted step the next one is sized so that, at the rate just measured
//! (the estimate is linear in dt), it would reach [`PRESSURE_CHANGE_TARGET`] of the bound; it
//! still grows by at most `GROWTH` per `GROW_AFTER` steps. The target below one keeps the
//! rejections rare as the rate changes (the usual safety factor of error-controlled steps:
//! Hairer, Norsett & Wanner, Solving Ordinary Differential Equations I, II.4).
//!
//! Halving on a failed Newton iteration and slow regrowth are the usual safeguards of implicit
//! integrators (Hairer & Wanner, Solving Ordinary Differential Equations II, on the step
//! reduction after a failed Newton iteration); the factors are conventional, not tuned. Everything depends only on the state, so an adaptive run is as
//! deterministic as a fixed one. Each accepted step records its dt and the attempts rejected
//! before it ([`RejectedAttempt`]) in its diagnostics; forces are recorded at accepted steps.

use crate::diagnostics::StepRecord;
pub use crate::diagnostics::{RejectReason, RejectedAttempt};
use crate::error::{RunError, Stage};
use crate::scene::Scene;
use crate::simulation::{Simulation, State};

/// Growth factor of the step after `GROW_AFTER` accepted steps in a row.
pub const GROWTH: f64 = 1.5;
/// Accepted steps in a row before the step grows.
pub const GROW_AFTER: u32 = 5;

/// The fraction of `time.max_pressure_change` that the next step is sized for. Chosen, not
/// tuned to a result: the estimate's rate changes from one step to the next by a few percent,
/// so a margin of 1/0.6 between the target and the bound leaves few attempts rejected (the
/// rejected counts: the book's Convergence page).
pub const PRESSURE_CHANGE_TARGET: f64 = 0.6;

/// Chooses each step's dt and retries failed steps (module docs).
#[derive(Debug, Clone)]
pub struct StepControl {
    adaptive: bool,
    steps: usize,
    duration: f64,
    /// The controller's current step (s), before the Courant and end-of-run bounds.
    dt: f64,
    dt_min: f64,
    dt_max: f64,
    cfl: f64,
    max_pressure_change: Option<f64>,
    /// Accepted steps since the step last changed.
    accepted: u32,
}

impl StepControl {
    pub fn new(scene: &Scene) -> StepControl {
        let t = &scene.time;
        StepControl {
            adaptive: t.adaptive,
            steps: scene.steps(),
            duration: t.duration,
            dt: t.dt,
            dt_min: t.dt_min(),
            dt_max: t.dt_max(),
            cfl: t.cfl(),
            max_pressure_change: t.max_pressure_change,
            accepted: 0,
        }
    }

    /// Whether the run has reached its end: `steps` fixed steps, or `duration`.
    pub fn done(&self, state: &State) -> bool {
        if self.adaptive {
            self.duration - state.time <= END_TOLERANCE * self.duration
        } else {
            state.step >= self.steps
        }
    }

    /// A progress position in fixed steps: the step count, or for an adaptive run the
    /// simulated time in units of `time.dt`.
    pub fn progress(scene: &Scene, state: &State) -> usize {
        if scene.time.adaptive {
            (state.time / scene.time.dt).round() as usize
        } else {
            state.step
        }
    }

    /// The next step's dt for `state` (s): the controller's, bounded by the Courant number and
    /// the end of the run.
    pub fn next_dt(&self, sim: &Simulation, state: &State) -> f64 {
        let speed = state.u.iter().zip(&state.v).fold(0.0_f64, |m, (u, v)| m.max(u.hypot(*v)));
        let mut dt = self.dt.min(self.dt_max);
        if speed > 0.0 {
            dt = dt.min(self.cfl * sim.grid().dx / speed);
        }
        let remaining = self.duration - state.time;
        if dt >= remaining * (1.0 - END_TOLERANCE) {
            dt = remaining;
        }
        dt
    }

    /// Advance `state` by one accepted step.
    pub fn advance(&mut self, sim: &mut Simulation, state: &mut State) -> Result<StepRecord, RunError> {
        if !self.adaptive {
            return sim.step(state);
        }
        let mut rejected = Vec::new();
        loop {
            let dt = self.next_dt(sim, state);
            let saved = state.clone();
            let outcome = sim.step_dt(state, dt);
            let too_large =
                |rec: &StepRecord| self.max_pressure_change.is_some_and(|m| rec.diagnostics.pressure_change > m);
            let failure = match &outcome {
                Ok(rec) if rec.diagnostics.momentum.converged && too_large(rec) && 0.5 * dt >= self.dt_min => {
                    Some((RejectReason::PressureChange, rec.diagnostics.momentum.residual))
                }
                Ok(rec) if rec.diagnostics.momentum.converged => None,
                Ok(rec) => Some((RejectReason::Unconverged, rec.diagnostics.momentum.residual)),
                Err(RunError::Diverged { residual, .. }) => Some((RejectReason::Diverged, *residual)),
                Err(RunError::NotPositiveDefinite { .. }) => Some((RejectReason::NotPositiveDefinite, 0.0)),
                Err(RunError::NonFinite { stage: Stage::Momentum | Stage::Force, .. }) => {
                    Some((RejectReason::NonFinite, 0.0))
                }
                Err(_) => return outcome,
            };
            let Some((reason, residual)) = failure else {
                return Ok(self.accept(outcome, rejected));
            };
            let pressure_change = outcome.as_ref().map_or(0.0, |rec| rec.diagnostics.pressure_change);
            rejected.push(RejectedAttempt { dt, reason, residual, pressure_change });
            if 0.5 * dt < self.dt_min {
                return match outcome {
                    // Unconverged below DIVERGED_RESIDUAL (a larger residual is an error): what a
                    // fixed step would keep, counted in the summary's unconverged solves.
                    Ok(rec) => {
                        rejected.pop();
                        Ok(self.accept(Ok(rec), rejected))
                    }
                    Err(e) => Err(RunError::StepControl {
                        time: saved.time,
                        dt_min: self.dt_min,
                        attempts: rejected.len(),
                        last: Box::new(e),
                    }),
                };
            }
            *state = saved;
            self.dt = 0.5 * dt;
            self.accepted = 0;
        }
    }

    /// Keep an accepted step and choose the controller's next step.
    fn accept(&mut self, outcome: Result<StepRecord, RunError>, rejected: Vec<RejectedAttempt>) -> StepRecord {
        let mut rec = outcome.expect("only a successful step is accepted");
        let dt = rec.diagnostics.dt;
        rec.diagnostics.rejected = rejected;
        self.accepted += 1;
        if self.accepted >= GROW_AFTER && self.dt < self.dt_max {
            self.dt = (self.dt * GROWTH).min(self.dt_max);
            self.accepted = 0;
        }
        if let Some(bound) = self.max_pressure_change {
            let change = rec.diagnostics.pressure_change;
            if change > 0.0 {
                let sized = dt * PRESSURE_CHANGE_TARGET * bound / change;
                self.dt = self.dt.max(dt).min(sized).clamp(self.dt_min, self.dt_max);
            }
        }
        rec
    }
}

/// Relative tolerance on the end of an adaptive run: a remainder of duration below this
/// fraction is round-off of the summed steps, not a step to take.
const END_TOLERANCE: f64 = 1e-12;
