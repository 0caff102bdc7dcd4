//! One time step, in the order of section 2.3:
//! 1. advect the particles with the last grid velocity (App. A, Eq. A.3-A.5);
//! 2. particles to grid: concentration and thickness (Eq. A.6, A.7);
//! 3. ridging correction (App. A);
//! 4. pressure (Eq. 2.5);
//! 5. momentum solve (Eq. 2.1 by App. B) for the new grid velocity;
//! 6. the force on the structure (see [`crate::force`]).
//!
//! Step 1 of the next step maps the new velocities back to the particles (Eq. A.3).
//! With `solver.momentum_transport = "particles"` step 2 also maps the particles' momentum to
//! the cells and step 5 ends by updating the particles' velocities
//! ([`crate::particle_momentum`]).
//!
//! [`State`] is plain data (time, particles, velocities, tallies); [`Simulation`] holds the
//! scene, what is derived from it, and scratch buffers.

use std::ops::ControlFlow;
use std::time::Instant;

use crate::advection;
use crate::error::RunError;
use crate::force::{self, ForceSample};
use crate::grid::Grid;
use crate::momentum::{Forcing, Momentum, MomentumError, MomentumReport, NodeData, Work};
use crate::particle_momentum;
use crate::particle_to_grid::{particles_to_grid, IceFields};
use crate::particles::Particles;
use crate::pressure::{pressure, relative_change};
use crate::rheology::MohrCoulomb;
use crate::ridging;
use crate::scene::Scene;
use crate::shock_viscosity;
pub use crate::step_control::RejectedAttempt;
use crate::step_control::StepControl;
use crate::structure;

/// A step whose nonlinear loop ends with a scaled residual above this (m/s) is not merely
/// unconverged but diverged (the velocity error is of the order of the drift itself): the run
/// stops rather than carry such velocities into the particles. Below it, an unconverged step is
/// counted and reported.
pub const DIVERGED_RESIDUAL: f64 = 0.1;

/// Everything that evolves: enough to continue a run.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    pub step: usize,
    pub time: f64,
    pub particles: Particles,
    /// Node velocities (m/s).
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    /// Ice volume that has left through the open edges (m^3).
    pub outflow_volume: f64,
    /// Particle volume at t = 0 (m^3).
    pub initial_volume: f64,
    /// The pressure of the last step (N/m per cell; empty before the first), against which the
    /// next step measures its splitting error ([`crate::pressure::relative_change`]).
    pub pressure: Vec<f64>,
    /// The floe-length law's smoothed rate g per cell (1/s) of the last step, the next solve's
    /// start ([`crate::momentum::floe_length`]); empty for the paper's law and before the first.
    pub rates: Vec<f64>,
}

/// Wall-clock seconds per stage of one step.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StageTimes {
    pub advect: f64,
    pub particles_to_grid: f64,
    pub ridging: f64,
    pub pressure: f64,
    pub momentum: f64,
    pub force: f64,
}

/// What one step did, beside the force.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepDiagnostics {
    pub step: usize,
    pub t: f64,
    /// The step's time step (s): `time.dt`, or the adaptive controller's ([`crate::step_control`]).
    #[serde(default)]
    pub dt: f64,
    /// Attempts at this step that the adaptive controller rejected, in order, each retried from
    /// the saved state with dt halved (empty for a fixed step).
    #[serde(default)]
    pub rejected: Vec<RejectedAttempt>,
    pub momentum: MomentumReport,
    /// Ice volume on the particles and on the grid (sum h A dx dy), and the outflow so far (m^3).
    pub particle_volume: f64,
    pub grid_volume: f64,
    pub outflow_volume: f64,
    /// Total particle area (m^2) and the largest grid concentration after ridging.
    pub particle_area: f64,
    pub max_concentration: f64,
    /// Ridging in this step: cells capped and area removed (m^2); particle volume before and
    /// after the correction (m^3).
    pub ridged_cells: usize,
    pub ridged_area: f64,
    pub ridging_volume_change: f64,
    pub particles: usize,
    pub times: StageTimes,
    /// The step's splitting-error estimate, the relative change of the pressure over the step
    /// ([`crate::pressure::relative_change`]; 0 at the first step).
    #[serde(default)]
    pub pressure_change: f64,
}

/// One step's outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    pub force: ForceSample,
    pub diagnostics: StepDiagnostics,
}

#[derive(Clone)]
pub struct Simulation {
    pub scene: Scene,
    pub grid: Grid,
    pub rheology: MohrCoulomb,
    /// Structure nodes (no slip).
    pub mask: Vec<bool>,
    pub nodes: NodeData,
    pub forcing: Forcing,
    pub fields: IceFields,
    pub pressure: Vec<f64>,
    /// Shock-viscosity coefficient per cell (N s/m), see [`crate::shock_viscosity`].
    pub shock_viscosity: Vec<f64>,
    /// Viscosity from the latest velocities (N s/m).
    pub eta: Vec<f64>,
    /// With `MomentumTransport::Particles`: the momentum the particles carry to the cells
    /// (h A u, m^2/s), see [`crate::particle_momentum`].
    carried: (Vec<f64>, Vec<f64>),
    work: Work,
}

impl Simulation {
    /// Build from a validated scene; returns the simulation and its initial state.
    pub fn new(scene: &Scene) -> Result<(Simulation, State), RunError> {
        scene.validate()?;
        let (nx, ny) = scene.cells();
        let grid = Grid::new(nx, ny, scene.domain.cell_size);
        let mask = structure::node_mask(&grid, scene.structures());
        let nodes = NodeData::new(&grid, &mask);
        let n = grid.nodes();
        let d = &scene.drift;
        let air_stress = (d.wind_speed != 0.0 && d.air_drag > 0.0).then(|| {
            let ua = -d.wind_speed;
            [d.air_drag * d.air_density * ua.abs() * ua, 0.0]
        });
        let water_drag = d.water_drag * d.water_density;
        let forcing = Forcing { water: [-d.speed, 0.0], water_drag, air_stress };
        let mut particles = Particles::initial(scene);
        if scene.solver.carries_momentum_on_particles() {
            particles.u = vec![-scene.drift.speed; particles.len()];
            particles.v = vec![0.0; particles.len()];
        }
        let u = (0..n).map(|k| if mask[k] { 0.0 } else { -d.speed }).collect();
        let state = State {
            step: 0,
            time: 0.0,
            initial_volume: particles.total_volume(),
            particles,
            u,
            v: vec![0.0; n],
            outflow_volume: 0.0,
            pressure: Vec::new(),
            rates: Vec::new(),
        };
        let sim = Simulation {
            rheology: MohrCoulomb::new(&scene.rheology, scene.solver.delta_min),
            scene: scene.clone(),
            mask,
            nodes,
            forcing,
            fields: IceFields::zeros(&grid),
            pressure: vec![0.0; grid.cells()],
            shock_viscosity: vec![0.0; grid.cells()],
            eta: vec![0.0; grid.cells()],
            carried: (vec![0.0; grid.cells()], vec![0.0; grid.cells()]),
            work: Work::new(&grid),
            grid,
        };
        Ok((sim, state))
    }

    /// Advance `state` by one time step of `time.dt`.
    pub fn step(&mut self, state: &mut State) -> Result<StepRecord, RunError> {
        self.step_dt(state, self.scene.time.dt)
    }

    /// Advance `state` by one time step of `dt` (s). On an error `state` is partly advanced;
    /// [`crate::step_control`] keeps a copy to retry from.
    pub fn step_dt(&mut self, state: &mut State, dt: f64) -> Result<StepRecord, RunError> {
        let step = state.step + 1;
        let t = state.time + dt;
        let g = self.grid;
        let mut times = StageTimes::default();
        let nonfinite =
            |stage, quantity, location: String| RunError::NonFinite { stage, step, time: t, quantity, location };

        let clock = Instant::now();
        let carry = self.scene.solver.carries_momentum_on_particles();
        state.outflow_volume += advection::advect(&g, &state.u, &state.v, dt, &mut state.particles);
        if let Some(k) = (0..state.particles.len())
            .find(|&k| !(state.particles.x[k].is_finite() && state.particles.y[k].is_finite()))
        {
            return Err(nonfinite("advect", "particle position", format!("particle {k}")));
        }
        times.advect = clock.elapsed().as_secs_f64();

        let clock = Instant::now();
        particles_to_grid(&g, &state.particles, &mut self.fields);
        if carry {
            particle_momentum::momentum_to_cells(&g, &state.particles, &mut self.carried.0, &mut self.carried.1);
        }
        times.particles_to_grid = clock.elapsed().as_secs_f64();

        let clock = Instant::now();
        let volume_before = state.particles.total_volume();
        let ridged = ridging::correct(&g, &mut self.fields, &mut state.particles);
        let ridging_volume_change = state.particles.total_volume() - volume_before;
        times.ridging = clock.elapsed().as_secs_f64();

        let clock = Instant::now();
        pressure(&self.scene.rheology, &self.fields, &mut self.pressure);
        if let Some(c) = (0..g.cells()).find(|&c| !self.pressure[c].is_finite()) {
            let (i, j) = g.cell_ij(c);
            return Err(nonfinite("pressure", "pressure", format!("cell ({i}, {j})")));
        }
        let pressure_change = relative_change(&state.pressure, &self.pressure);
        shock_viscosity::coefficients(
            &g,
            &self.scene.rheology,
            self.scene.ice.density,
            self.scene.solver.shock_viscosity,
            &self.fields,
            &self.pressure,
            &mut self.shock_viscosity,
        );
        times.pressure = clock.elapsed().as_secs_f64();

        let clock = Instant::now();
        let (u_old, v_old) = (state.u.clone(), state.v.clone());
        let solver = &self.scene.solver;
        self.nodes.update(
            &g,
            &self.fields,
            self.scene.ice.density,
            solver.min_thickness,
            solver.momentum_advection,
            carry.then_some((&self.carried.0[..], &self.carried.1[..])),
            &u_old,
            &v_old,
            dt,
        );
        let momentum = Momentum {
            grid: &g,
            rheology: &self.rheology,
            settings: solver,
            dt,
            pressure: &self.pressure,
            shock_viscosity: &self.shock_viscosity,
            nodes: &self.nodes,
            forcing: self.forcing,
            u_old: &u_old,
            v_old: &v_old,
        };
        self.work.rates.clone_from(&state.rates);
        let report =
            momentum.solve(&mut state.u, &mut state.v, &mut self.eta, &mut self.work).map_err(|e| match e {
                MomentumError::NotPositiveDefinite { node } => {
                    let (i, j) = g.node_ij(node);
                    RunError::NotPositiveDefinite { step, time: t, location: format!("node ({i}, {j})"), dt }
                }
            })?;
        state.rates.clone_from(&self.work.rates);
        if let Some(k) = (0..g.nodes()).find(|&k| !(state.u[k].is_finite() && state.v[k].is_finite())) {
            let (i, j) = g.node_ij(k);
            return Err(nonfinite("momentum", "velocity", format!("node ({i}, {j})")));
        }
        if !report.converged && report.residual > DIVERGED_RESIDUAL {
            let (i, j) = g.node_ij(report.residual_node);
            return Err(RunError::Diverged {
                step,
                time: t,
                residual: report.residual,
                location: format!("node ({i}, {j})"),
                iterations: report.pseudo_iterations,
                dt,
                suggested_dt: dt / 2.0,
            });
        }
        if !report.residual.is_finite() {
            let (i, j) = g.node_ij(report.residual_node);
            return Err(nonfinite("momentum", "residual", format!("node ({i}, {j})")));
        }
        if carry {
            particle_momentum::update_particle_velocities(
                &g,
                &mut state.particles,
                (&state.u, &state.v),
                (&self.nodes.start_u, &self.nodes.start_v),
                solver.flip,
            );
        }
        times.momentum = clock.elapsed().as_secs_f64();

        // The solve ended with the residual at the final velocities, so work.fu/fv hold the
        // stress forces of eta(u^{n+1}) at u^{n+1}.
        let clock = Instant::now();
        let (fx, fy) = force::mask_reaction(&self.mask, &self.work.fu, &self.work.fv);
        let (fx_line, fy_line, max_stress) = force::line_force_and_max_stress(
            &g,
            &self.rheology,
            self.scene.structures(),
            &self.mask,
            &self.pressure,
            &self.eta,
            &self.shock_viscosity,
            &state.u,
            &state.v,
        );
        let sample = ForceSample { t, fx, fy, fx_line, fy_line, max_stress };
        if ![fx, fy, fx_line, fy_line, max_stress].iter().all(|f| f.is_finite()) {
            return Err(nonfinite("force", "force", "structure".into()));
        }
        times.force = clock.elapsed().as_secs_f64();

        state.step = step;
        state.time = t;
        state.pressure.clone_from(&self.pressure);
        let p = &state.particles;
        let diagnostics = StepDiagnostics {
            step,
            t,
            dt,
            rejected: Vec::new(),
            momentum: report,
            particle_volume: p.total_volume(),
            grid_volume: self.fields.volume(&g),
            outflow_volume: state.outflow_volume,
            particle_area: p.total_area(),
            max_concentration: self.fields.concentration.iter().cloned().fold(0.0, f64::max),
            ridged_cells: ridged.cells,
            ridged_area: ridged.area_removed,
            ridging_volume_change,
            particles: p.len(),
            pressure_change,
            times,
        };
        Ok(StepRecord { force: sample, diagnostics })
    }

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
    /// stall; see [`crate::momentum::NonlinearStop`]) but below [`DIVERGED_RESIDUAL`], so that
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
