//! The run loop: from a scene's initial state to its duration, one accepted step after another
//! ([`crate::step_control`] chooses each dt and retries failed attempts), and the run's
//! [`Summary`] from its force history and diagnostics.

use std::ops::ControlFlow;
use std::time::Instant;

use crate::diagnostics::{StepDiagnostics, StepRecord};
use crate::error::RunError;
use crate::force::ForceSample;
use crate::scene::Scene;
use crate::simulation::{Simulation, State};
use crate::step_control::StepControl;

impl Simulation {
    /// The one step loop: from the scene's initial state to its duration, calling
    /// `observe(sim, state, record)` after every step; the observer may end the run early by
    /// returning `ControlFlow::Break`. A run that stops on an error returns it with what was
    /// computed before it ([`RunStopped`]).
    pub fn run_with(
        scene: &Scene,
        mut observe: impl FnMut(&Simulation, &State, &StepRecord) -> ControlFlow<()>,
    ) -> Result<RunOutput, Box<RunStopped>> {
        let clock = Instant::now();
        let (mut sim, mut state) =
            Simulation::new(scene).map_err(|error| Box::new(RunStopped { error, output: RunOutput::default() }))?;
        let steps = scene.steps();
        let mut out = RunOutput {
            forces: Vec::with_capacity(steps),
            diagnostics: Vec::with_capacity(steps),
            ..Default::default()
        };
        let mut stop = None;
        let mut control = StepControl::new(scene);
        while !control.done(&state) {
            match control.advance(&mut sim, &mut state) {
                Ok(rec) => {
                    let flow = observe(&sim, &state, &rec);
                    out.forces.push(rec.force);
                    out.diagnostics.push(rec.diagnostics);
                    if flow.is_break() {
                        break;
                    }
                }
                Err(e) => {
                    stop = Some(e);
                    break;
                }
            }
        }
        out.summary = Summary::of(&out, state.initial_volume, clock.elapsed().as_secs_f64());
        match stop {
            None => Ok(out),
            Some(error) => Err(Box::new(RunStopped { error, output: out })),
        }
    }

    /// Run to the scene's duration, calling `progress(step, steps)` after each step (for an
    /// adaptive run, the simulated time in units of `time.dt`, so that it ends at `steps`).
    pub fn run(scene: &Scene, mut progress: impl FnMut(usize, usize)) -> Result<RunOutput, RunError> {
        let steps = scene.steps();
        Simulation::run_with(scene, |_, state, _| {
            progress(StepControl::progress(scene, state), steps);
            ControlFlow::Continue(())
        })
        .map_err(|stopped| stopped.error)
    }
}

/// A run that stopped on an error: the error, and the forces, diagnostics and summary of the
/// steps before it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunStopped {
    pub error: RunError,
    pub output: RunOutput,
}

/// The force history, the per-step diagnostics and the summary of a run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunOutput {
    pub forces: Vec<ForceSample>,
    pub diagnostics: Vec<StepDiagnostics>,
    pub summary: Summary,
}

/// The headline numbers of a run (the keys of `icepic run --json`).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    /// Peak of Fx by the mask reaction, method (a) (N).
    pub peak_fx_newtons: f64,
    /// Peak of Fx by the face line, method (b) (N).
    pub peak_fx_line_newtons: f64,
    /// Time of the method (a) peak (s).
    pub peak_time_seconds: f64,
    /// Largest |Fy| by method (a) (N).
    pub max_abs_fy_newtons: f64,
    /// Largest compressive stress next to the structure (N/m).
    pub max_stress_newtons_per_metre: f64,
    pub final_time_seconds: f64,
    pub steps: usize,
    pub wall_seconds: f64,
    /// (particle volume + outflow - initial) / initial at the end.
    pub ice_volume_relative_drift: f64,
    /// Largest |grid volume - particle volume| / particle volume over all steps.
    pub grid_volume_max_relative_error: f64,
    pub max_pseudo_iterations: u32,
    pub mean_pseudo_iterations: f64,
    pub max_sor_sweeps: u32,
    /// Steps whose nonlinear loop ended without converging, for any reason (iteration limit,
    /// stall; see [`crate::momentum::NonlinearStop`]) but below [`crate::simulation::DIVERGED_RESIDUAL`], so that
    /// the run went on.
    pub unconverged_solves: usize,
    /// Linear solves that hit their sweep limit.
    pub unconverged_linear_solves: u64,
    /// Largest final nonlinear residual over all steps (m/s).
    pub max_final_residual: f64,
    /// Attempts the adaptive controller rejected (and retried with dt halved), over all steps.
    #[serde(default)]
    pub rejected_steps: usize,
    /// Smallest and largest accepted time step (s).
    #[serde(default)]
    pub min_dt_seconds: f64,
    #[serde(default)]
    pub max_dt_seconds: f64,
}

impl Summary {
    pub fn of(out: &RunOutput, initial_volume: f64, wall_seconds: f64) -> Summary {
        let mut s = Summary { wall_seconds, steps: out.forces.len(), ..Default::default() };
        // The peaks are the largest samples, also when every sample is negative (ice drawn
        // away from the structure); a run without samples keeps 0.
        if !out.forces.is_empty() {
            s.peak_fx_newtons = f64::NEG_INFINITY;
            s.peak_fx_line_newtons = f64::NEG_INFINITY;
        }
        for f in &out.forces {
            if f.fx > s.peak_fx_newtons {
                s.peak_fx_newtons = f.fx;
                s.peak_time_seconds = f.t;
            }
            s.peak_fx_line_newtons = s.peak_fx_line_newtons.max(f.fx_line);
            s.max_abs_fy_newtons = s.max_abs_fy_newtons.max(f.fy.abs());
            s.max_stress_newtons_per_metre = s.max_stress_newtons_per_metre.max(f.max_stress);
            s.final_time_seconds = f.t;
        }
        let mut iters = 0u64;
        s.min_dt_seconds = if out.diagnostics.is_empty() { 0.0 } else { f64::INFINITY };
        for d in &out.diagnostics {
            s.rejected_steps += d.rejected.len();
            s.min_dt_seconds = s.min_dt_seconds.min(d.dt);
            s.max_dt_seconds = s.max_dt_seconds.max(d.dt);
            let m = &d.momentum;
            s.max_pseudo_iterations = s.max_pseudo_iterations.max(m.pseudo_iterations);
            iters += m.pseudo_iterations as u64;
            s.max_sor_sweeps = s.max_sor_sweeps.max(m.max_sweeps);
            s.unconverged_solves += usize::from(!m.converged);
            s.unconverged_linear_solves += m.linear_unconverged as u64;
            s.max_final_residual = s.max_final_residual.max(m.residual);
            if d.particle_volume > 0.0 {
                s.grid_volume_max_relative_error =
                    s.grid_volume_max_relative_error.max((d.grid_volume - d.particle_volume).abs() / d.particle_volume);
            }
        }
        s.mean_pseudo_iterations =
            if out.diagnostics.is_empty() { 0.0 } else { iters as f64 / out.diagnostics.len() as f64 };
        if let Some(d) = out.diagnostics.last() {
            if initial_volume > 0.0 {
                s.ice_volume_relative_drift = (d.particle_volume + d.outflow_volume - initial_volume) / initial_volume;
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, fx: f64) -> ForceSample {
        ForceSample { t, fx, fy: 0.0, fx_line: 2.0 * fx, fy_line: 0.0, max_stress: 0.0 }
    }

    #[test]
    fn the_peak_is_the_largest_sample_even_when_every_sample_is_negative() {
        let out = RunOutput {
            forces: vec![sample(1.0, -3.0), sample(2.0, -1.0), sample(3.0, -2.0)],
            diagnostics: Vec::new(),
            summary: Summary::default(),
        };
        let s = Summary::of(&out, 0.0, 0.0);
        assert_eq!((s.peak_fx_newtons, s.peak_time_seconds, s.peak_fx_line_newtons), (-1.0, 2.0, -2.0));
        let empty = RunOutput { forces: Vec::new(), diagnostics: Vec::new(), summary: Summary::default() };
        assert_eq!(Summary::of(&empty, 0.0, 0.0).peak_fx_newtons, 0.0);
    }
}
