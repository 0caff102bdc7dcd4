//! The run loop of `icepic run`: a scene run as `Simulation::run` does, keeping beside the force
//! history the field snapshots the scene asks for (`record.fields_every`) and, when the figures
//! are wanted, the fields at the peak of Fx; and the rerun of a stored scene to a time, for the
//! fields of a run file that has no snapshots.

use icepic_solver::{RunError, RunOutput, Scene, Simulation, Summary};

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
    let clock = std::time::Instant::now();
    let (mut sim, mut state) = Simulation::new(scene)?;
    let steps = scene.steps();
    let every = scene.record.fields_every as usize;
    let mut out =
        RunOutput { forces: Vec::with_capacity(steps), diagnostics: Vec::with_capacity(steps), ..Default::default() };
    let mut cap = Capture::default();
    let mut best = f64::NEG_INFINITY;
    for _ in 0..steps {
        let rec = sim.step(&mut state)?;
        if every > 0 && state.step % every == 0 {
            cap.snapshots.push(FieldSnapshot::capture(&sim, &state));
        }
        if keep_peak && rec.force.fx > best {
            best = rec.force.fx;
            cap.peak = Some(FieldSnapshot::capture(&sim, &state));
        }
        out.forces.push(rec.force);
        out.diagnostics.push(rec.diagnostics);
        progress(state.step, steps);
    }
    out.summary = Summary::of(&out, state.initial_volume, clock.elapsed().as_secs_f64());
    Ok((out, cap))
}

/// Rerun `scene` up to the step nearest `t` (at least one step, at most the scene's) and
/// capture its fields.
pub fn rerun_to(scene: &Scene, t: f64) -> Result<FieldSnapshot, String> {
    let steps = ((t / scene.time.dt).round() as usize).clamp(1, scene.steps());
    let (mut sim, mut state) = Simulation::new(scene).map_err(|e| e.to_string())?;
    for _ in 0..steps {
        sim.step(&mut state).map_err(|e| format!("rerunning the stored scene: {e}"))?;
    }
    Ok(FieldSnapshot::capture(&sim, &state))
}
