//! The momentum solve's scratch buffers, reused across steps.

use crate::grid::Grid;
use crate::linear::{solver_for, LinearError, LinearSolver, SymmetricSystem};
use crate::settings::SolverSettings;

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
    pub(super) grid: Grid,
    pub(super) system: Option<SymmetricSystem>,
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
    pub(super) fn take_system(&mut self, dofs_per_node: usize) -> SymmetricSystem {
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
    pub(super) fn take_linear(&mut self, s: &SolverSettings) -> Box<dyn LinearSolver> {
        match self.linear.take() {
            Some((made_for, solver)) if made_for == *s => solver,
            _ => solver_for(s),
        }
    }

    pub(super) fn put_linear(&mut self, s: &SolverSettings, solver: Box<dyn LinearSolver>) {
        self.linear = Some((s.clone(), solver));
    }

    /// Solve the tangent system `h` into `d` by the linear solver the settings name, and keep
    /// `h` as the system last assembled.
    pub(super) fn solve_tangent(
        &mut self,
        s: &SolverSettings,
        h: SymmetricSystem,
        d: &mut [f64],
    ) -> Result<(), LinearError> {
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
