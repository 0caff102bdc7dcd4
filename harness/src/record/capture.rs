//! The run loop of `icepic run`: a scene run as `Simulation::run` does, keeping beside the force
//! history the field snapshots the scene asks for (`record.fields_every`) and, when the figures
//! are wanted, the fields at the peak of Fx; and the rerun of a stored scene to a time, for the
//! fields of a run file that has no snapshots.

use std::ops::ControlFlow;

use icepic_solver::step_control::StepControl;
use icepic_solver::{RunError, RunOutput, Scene, Simulation};

use super::fields::FieldSnapshot;

/// What `icepic run` keeps beside the force history.
#[derive(Debug, Clone, Default)]
pub struct Capture {
    /// Every `record.fields_every`-th step (none when it is 0).
    pub snapshots: Vec<FieldSnapshot>,
    /// The fields at the peak of Fx (mask reaction; the first step of the largest value), when
    /// asked for.
    pub peak: Option<FieldSnapshot>,
}

/// Run a scene as `Simulation::run` does, keeping the field snapshots the scene asks for
/// (`record.fields_every`) and, with `keep_peak`, the fields at the force peak; `progress(step,
/// steps)` after each step.
pub fn run_capturing(
    scene: &Scene,
    keep_peak: bool,
    mut progress: impl FnMut(usize, usize),
) -> Result<(RunOutput, Capture), RunError> {
    let steps = scene.steps();
    let every = scene.record.fields_every as usize;
    let mut cap = Capture::default();
    let mut best = f64::NEG_INFINITY;
    let out = Simulation::run_with(scene, |sim, state, rec| {
        if every > 0 && state.step % every == 0 {
            cap.snapshots.push(FieldSnapshot::capture(sim, state));
        }
        if keep_peak && rec.force.fx > best {
            best = rec.force.fx;
            cap.peak = Some(FieldSnapshot::capture(sim, state));
        }
        // For an adaptive run, the simulated time in units of time.dt, so that it ends at `steps`.
        progress(StepControl::progress(scene, state), steps);
        ControlFlow::Continue(())
    })
    .map_err(|stopped| stopped.error)?;
    Ok((out, cap))
}

/// Why [`rerun_to`] has no fields to show.
#[derive(Debug, thiserror::Error)]
pub enum RerunError {
    #[error("rerunning the stored scene: {0}")]
    Run(#[source] RunError),
    #[error("rerunning the stored scene: it has no step {0}")]
    NoStep(usize),
}

/// Rerun `scene` up to the step nearest `t` (at least one step, at most the scene's) and
/// capture its fields.
pub fn rerun_to(scene: &Scene, t: f64) -> Result<FieldSnapshot, RerunError> {
    let steps = ((t / scene.time.dt).round() as usize).clamp(1, scene.steps());
    let mut fields = None;
    // An adaptive scene reruns through its step control (the same steps as the run, which is
    // deterministic) up to the first step ending within half a step of `t`.
    let adaptive = scene.time.adaptive;
    Simulation::run_with(scene, |sim, state, rec| {
        let reached = if adaptive { state.time >= t - 0.5 * rec.diagnostics.dt } else { state.step >= steps };
        if !reached {
            return ControlFlow::Continue(());
        }
        fields = Some(FieldSnapshot::capture(sim, state));
        ControlFlow::Break(())
    })
    .map_err(|stopped| RerunError::Run(stopped.error))?;
    fields.ok_or(RerunError::NoStep(steps))
}
