//! One time step, in the order of section 2.3:
//! 1. advect the particles with the last grid velocity (App. A, Eq. A.3-A.5);
//! 2. particles to grid: concentration and thickness (Eq. A.6, A.7);
//! 3. ridging correction (App. A);
//! 4. pressure (Eq. 2.5);
//! 5. momentum: the node masses and the momentum advection at u^n ([`crate::momentum_advection`]),
//!    then the momentum solve (Eq. 2.1 by App. B) for the new grid velocity;
//! 6. the force on the structure (see [`crate::force`]).
//!
//! Step 1 of the next step maps the new velocities back to the particles (Eq. A.3).
//! With `solver.momentum_transport = "particles"` step 2 also maps the particles' momentum to
//! the cells and step 5 ends by updating the particles' velocities
//! ([`crate::particle_momentum`]).
//!
//! [`State`] is plain data (time, particles, velocities, tallies); [`Simulation`] holds the
//! scene, what is derived from it, and scratch buffers.

use std::time::Instant;

use crate::diagnostics::{StageTimes, StepDiagnostics, StepRecord};
use crate::error::{RunError, Stage};
use crate::force::{self, CellStress, ForceSample};
use crate::grid::Grid;
use crate::momentum::{Forcing, Momentum, MomentumError, MomentumReport, NodeData, Solved, StressForces, Work};
use crate::momentum_advection::{Carried, MomentumAdvection};
use crate::particle_advection;
use crate::particle_momentum;
use crate::particle_to_grid::{particles_to_grid, IceFields};
use crate::particles::Particles;
use crate::pressure::{pressure, relative_change};
use crate::rheology::MohrCoulomb;
use crate::ridging::{self, RidgingReport};
use crate::scene::Scene;
use crate::settings::Transport;
use crate::shock_viscosity;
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
    /// The pressure of the last step (Eq. 2.5, N/m per cell; empty before the first), which its
    /// momentum solve held fixed and against which the next step measures its splitting error
    /// ([`crate::pressure::relative_change`]).
    pub pressure: Vec<f64>,
    /// The floe-length law's smoothed rate g per cell (1/s) of the last step, the next solve's
    /// start ([`crate::momentum::floe_length`]); empty for the paper's law and before the first.
    pub rates: Vec<f64>,
}

/// The scene, what is derived from it, and the step's fields; observers read them through the
/// accessors below (read-only), the step's stages write them.
#[derive(Clone)]
pub struct Simulation {
    scene: Scene,
    grid: Grid,
    rheology: MohrCoulomb,
    /// Structure nodes (no slip).
    mask: Vec<bool>,
    nodes: NodeData,
    /// The momentum advection stage's output ([`crate::momentum_advection`]).
    advection: MomentumAdvection,
    forcing: Forcing,
    fields: IceFields,
    /// The buffer the next pressure is computed into; the pressure itself is the state's.
    spare_pressure: Vec<f64>,
    /// Shock-viscosity coefficient per cell (N s/m), see [`crate::shock_viscosity`].
    shock_viscosity: Vec<f64>,
    /// Viscosity from the latest velocities (N s/m).
    eta: Vec<f64>,
    /// With `MomentumTransport::Particles`: the momentum the particles carry to the cells
    /// (h A u, m^2/s), see [`crate::particle_momentum`].
    carried: (Vec<f64>, Vec<f64>),
    work: Work,
}

/// Read-only views of the step's fields (after a step: the fields it computed; the pressure is
/// [`State::pressure`]).
impl Simulation {
    pub fn scene(&self) -> &Scene {
        &self.scene
    }
    pub fn grid(&self) -> &Grid {
        &self.grid
    }
    pub fn rheology(&self) -> &MohrCoulomb {
        &self.rheology
    }
    /// Structure nodes (no slip).
    pub fn mask(&self) -> &[bool] {
        &self.mask
    }
    /// Per-node area, mass and fixed components of the last momentum solve.
    pub fn nodes(&self) -> &NodeData {
        &self.nodes
    }
    /// The momentum advection the last momentum solve started from.
    pub fn advection(&self) -> &MomentumAdvection {
        &self.advection
    }
    pub fn forcing(&self) -> Forcing {
        self.forcing
    }
    /// Concentration and thickness per cell after ridging.
    pub fn ice(&self) -> &IceFields {
        &self.fields
    }
    /// Shock-viscosity coefficient per cell (N s/m), see [`crate::shock_viscosity`].
    pub fn shock_viscosity(&self) -> &[f64] {
        &self.shock_viscosity
    }
    /// Viscosity eta at the solved velocities (N s/m per cell).
    pub fn eta(&self) -> &[f64] {
        &self.eta
    }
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
        let air_stress = scene.air_stress();
        let water_drag = d.water_drag * d.water_density;
        let forcing = Forcing { water: [-d.speed, 0.0], water_drag, air_stress };
        let mut particles = Particles::initial(scene);
        if scene.solver.transport() == Transport::Particles {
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
            advection: MomentumAdvection::zeros(nodes.area.len()),
            nodes,
            forcing,
            fields: IceFields::zeros(&grid),
            spare_pressure: vec![0.0; grid.cells()],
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

    /// Advance `state` by one time step of `dt` (s): the stages of section 2.3 in order (module
    /// docs), each a method below, timed. On an error `state` is partly advanced;
    /// [`crate::step_control`] keeps a copy to retry from.
    pub fn step_dt(&mut self, state: &mut State, dt: f64) -> Result<StepRecord, RunError> {
        let at = StepAt { step: state.step + 1, time: state.time + dt, dt };
        let mut times = StageTimes::default();
        timed(&mut times.advect, || self.advect(state, &at))?;
        timed(&mut times.particles_to_grid, || self.particles_to_grid(state));
        let ridging = timed(&mut times.ridging, || self.ridging(state));
        let pressure_change = timed(&mut times.pressure, || self.pressure(state, &at))?;
        let solved = timed(&mut times.momentum, || {
            self.momentum_advection(state, &at);
            self.momentum(state, &at)
        })?;
        let force = timed(&mut times.force, || self.force(state, &solved.stress_forces, &at))?;
        state.step = at.step;
        state.time = at.time;
        let report = solved.report;
        let diagnostics = self.diagnostics(state, &at, report, ridging, pressure_change, times);
        Ok(StepRecord { force, diagnostics })
    }

    /// Stage 1: advect the particles with the last grid velocity (App. A).
    fn advect(&mut self, state: &mut State, at: &StepAt) -> Result<(), RunError> {
        let p = &mut state.particles;
        state.outflow_volume += particle_advection::advect(&self.grid, &state.u, &state.v, at.dt, p);
        match (0..p.len()).find(|&k| !(p.x[k].is_finite() && p.y[k].is_finite())) {
            Some(k) => Err(at.non_finite(Stage::Advect, "particle position", format!("particle {k}"))),
            None => Ok(()),
        }
    }

    /// Stage 2: concentration and thickness on the cells (Eq. A.6, A.7), and with momentum on
    /// the particles the momentum they carry.
    fn particles_to_grid(&mut self, state: &State) {
        particles_to_grid(&self.grid, &state.particles, &mut self.fields);
        if self.scene.solver.transport() == Transport::Particles {
            let (mu, mv) = &mut self.carried;
            particle_momentum::momentum_to_cells(&self.grid, &state.particles, mu, mv);
        }
    }

    /// Stage 3: the ridging correction (App. A), with the particle volume it changed (m^3).
    fn ridging(&mut self, state: &mut State) -> (RidgingReport, f64) {
        let volume_before = state.particles.total_volume();
        let ridged = ridging::correct(&self.grid, &mut self.fields, &mut state.particles);
        (ridged, state.particles.total_volume() - volume_before)
    }

    /// Stage 4: the pressure (Eq. 2.5) into the state and the shock viscosity; returns the
    /// splitting-error estimate against the last step's pressure.
    fn pressure(&mut self, state: &mut State, at: &StepAt) -> Result<f64, RunError> {
        let g = &self.grid;
        let mut p = std::mem::take(&mut self.spare_pressure);
        p.resize(g.cells(), 0.0);
        pressure(&self.scene.rheology, &self.fields, &mut p);
        if let Some(c) = (0..g.cells()).find(|&c| !p[c].is_finite()) {
            self.spare_pressure = p;
            let (i, j) = g.cell_ij(c);
            return Err(at.non_finite(Stage::Pressure, "pressure", format!("cell ({i}, {j})")));
        }
        let pressure_change = relative_change(&state.pressure, &p);
        self.spare_pressure = std::mem::replace(&mut state.pressure, p);
        shock_viscosity::coefficients(
            g,
            &self.scene.rheology,
            self.scene.ice.density,
            self.scene.solver.shock_viscosity,
            &self.fields,
            &state.pressure,
            &mut self.shock_viscosity,
        );
        Ok(pressure_change)
    }

    /// Stage 5a: the node masses (section 2.3) and the momentum advection of App. B at u^n
    /// ([`crate::momentum_advection`]) in the form the scene selects.
    fn momentum_advection(&mut self, state: &State, at: &StepAt) {
        let g = &self.grid;
        let solver = &self.scene.solver;
        self.nodes.update_mass(g, &self.fields, self.scene.ice.density, solver.min_thickness);
        let carried = Carried { fields: &self.fields, mu: &self.carried.0, mv: &self.carried.1 };
        self.advection.update(solver.transport(), g, &self.nodes, carried, (&state.u, &state.v), at.dt);
    }

    /// Stage 5b: the momentum solve (Eq. 2.1 by App. B) for the new grid velocity, checked for
    /// divergence and non-finite values; with momentum on the particles, their update.
    fn momentum(&mut self, state: &mut State, at: &StepAt) -> Result<Solved, RunError> {
        let g = self.grid;
        let (u_old, v_old) = (state.u.clone(), state.v.clone());
        let solver = &self.scene.solver;
        let momentum = Momentum {
            grid: &g,
            rheology: &self.rheology,
            settings: solver,
            dt: at.dt,
            pressure: &state.pressure,
            shock_viscosity: &self.shock_viscosity,
            nodes: &self.nodes,
            advection: &self.advection,
            forcing: self.forcing,
            u_old: &u_old,
            v_old: &v_old,
        };
        self.work.rates.clone_from(&state.rates);
        let solved =
            momentum.solve(&mut state.u, &mut state.v, &mut self.eta, &mut self.work).map_err(|e| match e {
                MomentumError::NotPositiveDefinite { node } => {
                    let (i, j) = g.node_ij(node);
                    RunError::NotPositiveDefinite {
                        step: at.step,
                        time: at.time,
                        location: format!("node ({i}, {j})"),
                        dt: at.dt,
                    }
                }
            })?;
        state.rates.clone_from(&self.work.rates);
        check_solution(&g, state, &solved.report, at)?;
        if solver.transport() == Transport::Particles {
            particle_momentum::update_particle_velocities(
                &g,
                &mut state.particles,
                (&state.u, &state.v),
                (&self.advection.start_u, &self.advection.start_v),
                solver.flip,
            );
        }
        Ok(solved)
    }

    /// Stage 6: the force on the structure, both ways ([`crate::force`]).
    fn force(&self, state: &State, stress: &StressForces, at: &StepAt) -> Result<ForceSample, RunError> {
        let (fx, fy) = force::mask_reaction(&self.mask, stress);
        let cells = CellStress { pressure: &state.pressure, eta: &self.eta, zeta: &self.shock_viscosity };
        let (fx_line, fy_line, max_stress) = force::line_force_and_max_stress(
            &self.grid,
            &self.rheology,
            self.scene.structures(),
            &self.mask,
            cells,
            (&state.u, &state.v),
        );
        if ![fx, fy, fx_line, fy_line, max_stress].iter().all(|f| f.is_finite()) {
            return Err(at.non_finite(Stage::Force, "force", "structure".into()));
        }
        Ok(ForceSample { t: at.time, fx, fy, fx_line, fy_line, max_stress })
    }

    /// What the step reports beside the force ([`crate::diagnostics`]), after it.
    fn diagnostics(
        &self,
        state: &State,
        at: &StepAt,
        momentum: MomentumReport,
        (ridged, ridging_volume_change): (RidgingReport, f64),
        pressure_change: f64,
        times: StageTimes,
    ) -> StepDiagnostics {
        let p = &state.particles;
        StepDiagnostics {
            step: at.step,
            t: at.time,
            dt: at.dt,
            rejected: Vec::new(),
            momentum,
            particle_volume: p.total_volume(),
            grid_volume: self.fields.volume(&self.grid),
            outflow_volume: state.outflow_volume,
            particle_area: p.total_area(),
            max_concentration: self.fields.concentration.iter().cloned().fold(0.0, f64::max),
            ridged_cells: ridged.cells,
            ridged_area: ridged.area_removed,
            ridging_volume_change,
            particles: p.len(),
            pressure_change,
            times,
        }
    }
}

/// The step being taken: its number, the time it ends at (s) and its dt (s).
struct StepAt {
    step: usize,
    time: f64,
    dt: f64,
}

impl StepAt {
    fn non_finite(&self, stage: Stage, quantity: &'static str, location: String) -> RunError {
        RunError::NonFinite { stage, step: self.step, time: self.time, quantity, location }
    }
}

/// Run `f`, adding its wall-clock seconds to `slot`.
fn timed<T>(slot: &mut f64, f: impl FnOnce() -> T) -> T {
    let clock = Instant::now();
    let out = f();
    *slot = clock.elapsed().as_secs_f64();
    out
}

/// The momentum solve's velocities and residual are a result: finite, and not diverged.
fn check_solution(g: &Grid, state: &State, report: &MomentumReport, at: &StepAt) -> Result<(), RunError> {
    if let Some(k) = (0..g.nodes()).find(|&k| !(state.u[k].is_finite() && state.v[k].is_finite())) {
        let (i, j) = g.node_ij(k);
        return Err(at.non_finite(Stage::Momentum, "velocity", format!("node ({i}, {j})")));
    }
    if !report.converged && report.residual > DIVERGED_RESIDUAL {
        let (i, j) = g.node_ij(report.residual_node);
        return Err(RunError::Diverged {
            step: at.step,
            time: at.time,
            residual: report.residual,
            location: format!("node ({i}, {j})"),
            iterations: report.pseudo_iterations,
            dt: at.dt,
            suggested_dt: at.dt / 2.0,
        });
    }
    if !report.residual.is_finite() {
        let (i, j) = g.node_ij(report.residual_node);
        return Err(at.non_finite(Stage::Momentum, "residual", format!("node ({i}, {j})")));
    }
    Ok(())
}
