//! The momentum solve of one step: Eq. 2.1 on the velocity nodes, backward Euler in time with
//! the pressure fixed over the step, by one of two nonlinear methods:
//! - [`newton`]: Newton's method on the step's convex potential ([`potential`]), the default;
//! - [`zhang_hibler`]: the paper's pseudo-time loop of two linearised levels (App. B);
//! - [`floe_length`]: Newton's method for the law with a floe length (`rheology.floe_length`
//!   > 0), on velocities and a smoothed rate per ice cell.
//!
//! All three run in the loop of [`iteration`], stop on the scaled residual of [`residual`] and
//! report through [`report`]; their linear systems go through the seam of [`crate::linear`].
//!
//! Per node and component, in force units (N), with A_n the node's dual area:
//!   A_n [M (u - u^n)/dt + M (u u_x + v u_y)^n + D u - D U_w - tau_a] + (K u)_n = f^expl_n,
//! where K is the implicit viscous operator and f^expl the pressure gradient and cross terms
//! (see [`crate::stress_divergence`]). Two readings of App. B: Eq. B.1's cross term
//! d_y[eta d_x u^n] is read as d_y[eta d_x v^n] (the x equation's shear term couples to v), and
//! the advection terms carry the mass so that the units agree.

pub mod advection;
pub mod floe_length;
pub mod iteration;
pub mod newton;
pub mod nodes;
pub mod potential;
pub mod report;
pub mod residual;
pub mod zhang_hibler;

pub use nodes::NodeData;
pub use report::{stalled, MomentumReport, NonlinearStop, STALL_WINDOW};

use crate::grid::Grid;
use crate::linear::{solver_for, LinearError, LinearSolver, SymmetricSystem};
use crate::rheology::MohrCoulomb;
use crate::settings::{NonlinearMethod, SolverSettings};

/// Drag forcing (Eq. 2.2, 2.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forcing {
    /// Water velocity U_w (m/s).
    pub water: [f64; 2],
    /// c_w rho_w (kg/m^3).
    pub water_drag: f64,
    /// Air stress c_a rho_a |U_a| U_a (N/m^2); `None` when there is no wind.
    pub air_stress: Option<[f64; 2]>,
}

/// The pieces of one step's momentum problem.
pub struct Momentum<'a> {
    pub grid: &'a Grid,
    pub rheology: &'a MohrCoulomb,
    pub settings: &'a SolverSettings,
    pub dt: f64,
    pub pressure: &'a [f64],
    /// Shock-viscosity coefficient zeta per cell (N s/m), see [`crate::shock_viscosity`].
    pub shock_viscosity: &'a [f64],
    pub nodes: &'a NodeData,
    pub forcing: Forcing,
    pub u_old: &'a [f64],
    pub v_old: &'a [f64],
}

/// A momentum solve that could not proceed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MomentumError {
    /// A linear system was not positive definite in floating point (at this node).
    #[error("linear system not positive definite at node {node}")]
    NotPositiveDefinite { node: usize },
}

impl Momentum<'_> {
    /// Water drag coefficient D = c_w rho_w |U_w - u| (Eq. 2.3) at velocity (u, v).
    pub fn drag(&self, u: f64, v: f64) -> f64 {
        let [wx, wy] = self.forcing.water;
        self.forcing.water_drag * (wx - u).hypot(wy - v)
    }

    /// Solve for u^{n+1}, v^{n+1} in place (they enter holding u^n, v^n) by the method the
    /// settings name, and leave eta(u^{n+1}) in `eta`; returns the report and the stress forces
    /// at u^{n+1} (the loop ends with the residual at the final velocities).
    pub fn solve(
        &self,
        u: &mut [f64],
        v: &mut [f64],
        eta: &mut [f64],
        work: &mut Work,
    ) -> Result<Solved, MomentumError> {
        let (result, dofs_per_node) = match self.settings.nonlinear {
            NonlinearMethod::ZhangHibler => {
                let mut method = zhang_hibler::ZhangHibler::new(self.grid.nodes());
                (iteration::iterate(self, &mut method, u, v, eta, work), 1)
            }
            NonlinearMethod::Newton if self.rheology.floe_length > 0.0 => {
                let mut method = floe_length::FloeNewton::new(self, u, v, &work.rates);
                let result = iteration::iterate(self, &mut method, u, v, eta, work);
                work.rates.clear();
                work.rates.extend_from_slice(method.rates());
                (result, floe_length::DOFS)
            }
            NonlinearMethod::Newton => {
                let mut method = newton::Newton::new(self, u, v);
                (iteration::iterate(self, &mut method, u, v, eta, work), 2)
            }
        };
        let report = result.map_err(|e| match e {
            LinearError::NotPositiveDefinite { dof } => {
                MomentumError::NotPositiveDefinite { node: dof / dofs_per_node }
            }
        })?;
        Ok(Solved { report, stress_forces: StressForces { fu: work.fu.clone(), fv: work.fv.clone() } })
    }
}

/// What a momentum solve gives besides the velocities.
#[derive(Debug, Clone)]
pub struct Solved {
    pub report: MomentumReport,
    pub stress_forces: StressForces,
}

/// The stress-divergence force on each node at the solved velocities (N): of the rheology's
/// stress with eta(u^{n+1}), and of the shock viscosity ([`crate::stress_divergence`]). The force
/// stage sums it over the structure nodes ([`crate::force::mask_reaction`]).
#[derive(Debug, Clone, PartialEq)]
pub struct StressForces {
    pub fu: Vec<f64>,
    pub fv: Vec<f64>,
}

/// Scratch buffers reused across steps (the solver holds no state of its own): forces and
/// residuals per node, the viscous stencil, the linear system and the linear solver (kept so
/// that a factorisation's storage or an analysed pattern is reused; a clone starts without).
pub struct Work {
    pub fu: Vec<f64>,
    pub fv: Vec<f64>,
    pub ru: Vec<f64>,
    pub rv: Vec<f64>,
    /// Round-off bound of each node's residual (N).
    pub floor: Vec<f64>,
    pub expl: Vec<f64>,
    pub stencil: Vec<[f64; 9]>,
    pub eta_lin: Vec<f64>,
    /// The floe-length law's smoothed rate g per cell (1/s): the start of a solve on entry (empty
    /// for none), its result on return. The simulation keeps it in its state between steps.
    pub rates: Vec<f64>,
    grid: Grid,
    system: Option<SymmetricSystem>,
    /// The linear solver and the settings it was made for.
    linear: Option<(SolverSettings, Box<dyn LinearSolver>)>,
}

impl Work {
    pub fn new(g: &Grid) -> Work {
        let n = g.nodes();
        Work {
            fu: vec![0.0; n],
            fv: vec![0.0; n],
            ru: vec![0.0; n],
            rv: vec![0.0; n],
            floor: vec![0.0; n],
            expl: vec![0.0; n],
            stencil: vec![[0.0; 9]; n],
            eta_lin: vec![0.0; g.cells()],
            rates: Vec::new(),
            grid: *g,
            system: None,
            linear: None,
        }
    }

    /// The system buffer for `dofs_per_node` unknowns a node (put it back in `system`).
    fn take_system(&mut self, dofs_per_node: usize) -> SymmetricSystem {
        match self.system.take() {
            Some(s) if s.dofs_per_node == dofs_per_node => s,
            _ => SymmetricSystem::new(self.grid, dofs_per_node),
        }
    }

    /// The system last assembled (for benches of the linear solvers on a real tangent).
    pub fn last_system(&self) -> Option<&SymmetricSystem> {
        self.system.as_ref()
    }

    /// The linear solver the settings name (give it back with [`Work::put_linear`]).
    fn take_linear(&mut self, s: &SolverSettings) -> Box<dyn LinearSolver> {
        match self.linear.take() {
            Some((made_for, solver)) if made_for == *s => solver,
            _ => solver_for(s),
        }
    }

    fn put_linear(&mut self, s: &SolverSettings, solver: Box<dyn LinearSolver>) {
        self.linear = Some((s.clone(), solver));
    }

    /// Solve the tangent system `h` into `d` by the linear solver the settings name, and keep
    /// `h` as the system last assembled.
    fn solve_tangent(&mut self, s: &SolverSettings, h: SymmetricSystem, d: &mut [f64]) -> Result<(), LinearError> {
        let mut linear = self.take_linear(s);
        let solved = linear.solve(&h, d);
        self.put_linear(s, linear);
        self.system = Some(h);
        solved.map(|_| ())
    }
}

impl Clone for Work {
    fn clone(&self) -> Work {
        Work {
            fu: self.fu.clone(),
            fv: self.fv.clone(),
            ru: self.ru.clone(),
            rv: self.rv.clone(),
            floor: self.floor.clone(),
            expl: self.expl.clone(),
            stencil: self.stencil.clone(),
            eta_lin: self.eta_lin.clone(),
            rates: self.rates.clone(),
            grid: self.grid,
            system: self.system.clone(),
            linear: None,
        }
    }
}

impl std::fmt::Debug for Work {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.debug_struct("Work").field("grid", &self.grid).finish_non_exhaustive()
    }
}
