//! The momentum solve of App. B (Zhang & Hibler 1997), inside a pseudo-time loop.
//!
//! Each pseudo-time iteration k, from the latest iterate u^(k-1) (u^(0) = u^n):
//! 1. level 1: eta and the water-drag coefficient D = c_w rho_w |U_w - u| from u^(k-1); solve
//!    the u equation with v^(k-1) in the cross terms, then the v equation with the new u;
//! 2. u^c = (u_1 + u^(k-1)) / 2 (Eq. B.2); eta and D from u^c;
//! 3. level 2: the same two solves give u^(k).
//! The loop stops when the nonlinear residual of Eq. 2.1 at u^(k), with eta and D from u^(k)
//! itself, scaled to a velocity by area (M/dt + D), is below `pseudo_tolerance` at every free
//! node, or after `max_pseudo_iterations`. At k = 1 this is the paper's scheme (eta from u^n,
//! then from u^c); the later iterations relinearise on the latest iterate, so that the fixed
//! point is the backward-Euler solution of Eq. 2.1.
//!
//! Per node and component, in force units (N), with A_n the node's dual area:
//!   A_n [M (u - u^n)/dt + M (u u_x + v u_y)^n + D u - D U_w - tau_a] + (K u)_n = f^expl_n,
//! where K is the implicit viscous operator and f^expl the pressure gradient and cross terms
//! (see [`crate::stress_divergence`]). NOTES.md: B.1's cross term d_y[eta d_x u^n] is read as
//! d_y[eta d_x v^n], and the advection terms carry the mass so the units agree.

use crate::grid::Grid;
use crate::linear::{banded, sor, LinearOutcome, NodeSystem, StopReason};
use crate::rheology::{viscosities, MohrCoulomb};
use crate::settings::{LinearMethod, NonlinearMethod, SolverSettings};
use crate::shock_viscosity;
use crate::stress_divergence::{explicit_forces, nodal_forces, viscous_stencil, Component, CENTRE};

/// Per-node quantities that are fixed during one step's momentum solve.
#[derive(Debug, Clone)]
pub struct NodeData {
    /// Dual-cell area inside the domain (m^2).
    pub area: Vec<f64>,
    /// Ice mass per unit area rho_i max(mean thickness, min_thickness) (kg/m^2).
    pub mass: Vec<f64>,
    /// Dirichlet nodes for u (structure) and v (structure and walls).
    pub fixed_u: Vec<bool>,
    pub fixed_v: Vec<bool>,
    /// Momentum advection force per unit area at u^n, M (u u_x + v u_y) (N/m^2).
    pub adv_u: Vec<f64>,
    pub adv_v: Vec<f64>,
}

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

/// Why a step's nonlinear loop stopped.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NonlinearStop {
    /// The scaled residual fell below `pseudo_tolerance`.
    #[default]
    Converged,
    /// `max_pseudo_iterations` reached.
    IterationLimit,
    /// The residual stayed within 0.1 % of one value for `STALL_WINDOW` iterations: the
    /// iteration has reached what double precision resolves and cannot progress. (Newton's
    /// global phase can plateau for several iterations, but not to three digits.)
    Stalled,
}

/// Iterations over which an unchanging residual counts as stalled.
pub const STALL_WINDOW: usize = 6;

/// Whether a residual history has stalled (see [`NonlinearStop::Stalled`]).
pub fn stalled(history: &[f64]) -> bool {
    let n = history.len();
    if n <= STALL_WINDOW {
        return false;
    }
    let last = history[n - 1];
    history[n - 1 - STALL_WINDOW..].iter().all(|&r| (r - last).abs() <= 1e-3 * last)
}

/// What the momentum solve of one step did.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MomentumReport {
    pub pseudo_iterations: u32,
    pub converged: bool,
    pub stop: NonlinearStop,
    /// Final scaled nonlinear residual (m/s) and the flat node index where it is largest.
    pub residual: f64,
    pub residual_node: usize,
    /// Scaled nonlinear residual before the first and after every pseudo-time iteration.
    pub residual_history: Vec<f64>,
    pub linear_solves: u32,
    /// Largest and total SOR sweeps (0 for the direct solver).
    pub max_sweeps: u32,
    pub total_sweeps: u64,
    /// Linear solves that hit `max_sor_sweeps`.
    pub linear_unconverged: u32,
    /// Newton line searches that found no decrease of the potential (the full step was taken).
    pub line_search_failures: u32,
    /// Largest scaled residual a linear solve ended with (m/s).
    pub max_linear_residual: f64,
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

impl MomentumReport {
    /// Record the final residual and why the loop stopped.
    pub fn finish(&mut self, residual: f64, node: usize, s: &SolverSettings) {
        self.converged = residual < s.pseudo_tolerance;
        self.stop = if self.converged {
            NonlinearStop::Converged
        } else if self.pseudo_iterations >= s.max_pseudo_iterations {
            NonlinearStop::IterationLimit
        } else {
            NonlinearStop::Stalled
        };
        self.residual = residual;
        self.residual_node = node;
    }
}

/// Error from a linear solve that could not proceed.
#[derive(Debug, Clone, PartialEq)]
pub struct NotPositiveDefinite {
    pub node: usize,
}

impl<'a> Momentum<'a> {
    pub fn drag(&self, u: f64, v: f64) -> f64 {
        let [wx, wy] = self.forcing.water;
        self.forcing.water_drag * (wx - u).hypot(wy - v)
    }

    /// Nonlinear residual of Eq. 2.1 at (u, v), with eta and D from (u, v): the largest scaled
    /// value (m/s) and its node. A residual cannot be resolved below the round-off of its own
    /// evaluation: the stress force of a near-rigid cell is eta ~ p sin(phi)/delta_min times
    /// a strain rate that is a difference of O(|u|) velocities, uncertain by eps |u| / dx. That
    /// bound ([`round_off_forces`]) is subtracted from |R| before scaling, but never more than
    /// `ROUND_OFF_ALLOWANCE` times the tolerance: "converged" means balanced to the tolerance
    /// within the precision the arithmetic has, and where that precision is itself worse (eta
    /// so large that round-off swamps the tolerance, e.g. no floor at e0 = 1e-20) the step
    /// cannot converge and says so. Leaves eta(u, v) in `eta`, the stress forces in `work.fu/fv`
    /// and the residual (N, the gradient of the step's potential) in `work.ru/rv`.
    pub fn residual(&self, u: &[f64], v: &[f64], eta: &mut [f64], work: &mut Work) -> (f64, usize) {
        let g = self.grid;
        viscosities(g, self.rheology, self.pressure, u, v, eta);
        nodal_forces(g, self.pressure, eta, u, v, &mut work.fu, &mut work.fv);
        shock_viscosity::add_forces(g, self.shock_viscosity, u, v, &mut work.fu, &mut work.fv);
        let nd = self.nodes;
        let [wx, wy] = self.forcing.water;
        let [ax, ay] = self.forcing.air_stress.unwrap_or([0.0; 2]);
        round_off_forces(g, self.pressure, eta, u, v, &mut work.floor);
        let mut worst = (0.0, 0);
        for n in 0..g.nodes() {
            let (m, a) = (nd.mass[n], nd.area[n]);
            let d = self.drag(u[n], v[n]);
            let scale = a * (m / self.dt + d);
            let node_terms = a
                * (m / self.dt * (u[n].abs() + self.u_old[n].abs() + v[n].abs() + self.v_old[n].abs())
                    + d * (u[n].abs() + v[n].abs() + wx.abs() + wy.abs()));
            let floor = (work.floor[n] + ROUND_OFF_FACTOR * f64::EPSILON * node_terms)
                .min(ROUND_OFF_ALLOWANCE * self.settings.pseudo_tolerance * scale);
            let ru = if nd.fixed_u[n] {
                0.0
            } else {
                a * (m * (u[n] - self.u_old[n]) / self.dt + nd.adv_u[n] + d * (u[n] - wx) - ax) - work.fu[n]
            };
            let rv = if nd.fixed_v[n] {
                0.0
            } else {
                a * (m * (v[n] - self.v_old[n]) / self.dt + nd.adv_v[n] + d * (v[n] - wy) - ay) - work.fv[n]
            };
            work.ru[n] = ru;
            work.rv[n] = rv;
            let r = (ru.abs().max(rv.abs()) - floor).max(0.0) / scale;
            if r > worst.0 || r.is_nan() {
                worst = (r, n);
            }
        }
        worst
    }

    /// Assemble the system for one component with eta and D from `(ul, vl)` (the linearisation
    /// point) and the other component taken from `(u, v)`.
    fn assemble(
        &self,
        comp: Component,
        eta: &[f64],
        ul: &[f64],
        vl: &[f64],
        u: &[f64],
        v: &[f64],
        sys: &mut NodeSystem,
        work: &mut Work,
    ) {
        let g = self.grid;
        let nd = self.nodes;
        explicit_forces(g, self.pressure, eta, u, v, comp, &mut work.expl);
        // The shock viscosity lagged on the latest iterate (a Picard step, like eta here).
        shock_viscosity::add_component_forces(g, self.shock_viscosity, u, v, comp == Component::U, &mut work.expl);
        let (old, adv, fixed, w, air) = match comp {
            Component::U => (
                self.u_old,
                &nd.adv_u,
                &nd.fixed_u,
                self.forcing.water[0],
                self.forcing.air_stress.map_or(0.0, |a| a[0]),
            ),
            Component::V => (
                self.v_old,
                &nd.adv_v,
                &nd.fixed_v,
                self.forcing.water[1],
                self.forcing.air_stress.map_or(0.0, |a| a[1]),
            ),
        };
        for n in 0..g.nodes() {
            let (m, a) = (nd.mass[n], nd.area[n]);
            let d = self.drag(ul[n], vl[n]);
            sys.fixed[n] = fixed[n];
            sys.scale[n] = a * (m / self.dt + d);
            sys.stencil[n] = work.stencil[n];
            sys.stencil[n][CENTRE] += sys.scale[n];
            sys.rhs[n] = a * (m * old[n] / self.dt - adv[n] + d * w + air) + work.expl[n];
        }
    }

    fn linear_solve(
        &self,
        sys: &NodeSystem,
        x: &mut [f64],
        active: Option<(usize, usize)>,
    ) -> Result<LinearOutcome, NotPositiveDefinite> {
        let s = self.settings;
        match s.linear {
            LinearMethod::Direct => {
                banded::solve_with(sys, x, active, s.factorisation).map_err(|node| NotPositiveDefinite { node })
            }
            LinearMethod::Sor => Ok(sor::solve(sys, x, s.sor_omega, s.linear_tolerance, s.max_sor_sweeps, None)),
        }
    }

    /// One level of App. B: eta and D from (ul, vl); u then v solved, each with the newest other.
    fn level(
        &self,
        ul: &[f64],
        vl: &[f64],
        u: &mut [f64],
        v: &mut [f64],
        work: &mut Work,
        report: &mut MomentumReport,
    ) -> Result<(), NotPositiveDefinite> {
        let g = self.grid;
        let mut eta = std::mem::take(&mut work.eta_lin);
        viscosities(g, self.rheology, self.pressure, ul, vl, &mut eta);
        viscous_stencil(g, &eta, &mut work.stencil);
        let active = active_columns(g, &eta);
        let mut sys = std::mem::replace(&mut work.sys, NodeSystem::empty(*g));
        for comp in [Component::U, Component::V] {
            self.assemble(comp, &eta, ul, vl, u, v, &mut sys, work);
            let x = match comp {
                Component::U => &mut *u,
                Component::V => &mut *v,
            };
            let out = self.linear_solve(&sys, x, active)?;
            report.linear_solves += 1;
            report.max_sweeps = report.max_sweeps.max(out.sweeps);
            report.total_sweeps += out.sweeps as u64;
            report.max_linear_residual = report.max_linear_residual.max(out.residual);
            if out.reason == StopReason::IterationLimit {
                report.linear_unconverged += 1;
            }
        }
        work.sys = sys;
        work.eta_lin = eta;
        Ok(())
    }

    /// Solve for u^{n+1}, v^{n+1} in place (they enter holding u^n, v^n) by the method the
    /// settings name, and leave eta(u^{n+1}) in `eta`.
    pub fn solve(
        &self,
        u: &mut [f64],
        v: &mut [f64],
        eta: &mut [f64],
        work: &mut Work,
    ) -> Result<MomentumReport, NotPositiveDefinite> {
        match self.settings.nonlinear {
            NonlinearMethod::ZhangHibler => self.solve_zhang_hibler(u, v, eta, work),
            NonlinearMethod::Newton => crate::newton::solve(self, u, v, eta, work),
        }
    }

    /// The Zhang-Hibler pseudo-time loop described at the top of this module.
    pub fn solve_zhang_hibler(
        &self,
        u: &mut [f64],
        v: &mut [f64],
        eta: &mut [f64],
        work: &mut Work,
    ) -> Result<MomentumReport, NotPositiveDefinite> {
        let s = self.settings;
        let mut report = MomentumReport::default();
        let (mut res, mut node) = self.residual(u, v, eta, work);
        report.residual_history.push(res);
        let (mut u1, mut v1) = (u.to_vec(), v.to_vec());
        let (mut uc, mut vc) = (u.to_vec(), v.to_vec());
        while res >= s.pseudo_tolerance && report.pseudo_iterations < s.max_pseudo_iterations {
            u1.copy_from_slice(u);
            v1.copy_from_slice(v);
            self.level(u, v, &mut u1, &mut v1, work, &mut report)?;
            for n in 0..u.len() {
                uc[n] = 0.5 * (u1[n] + u[n]);
                vc[n] = 0.5 * (v1[n] + v[n]);
            }
            // Level 2 starts from level 1's answer and takes its cross terms from it.
            self.level(&uc, &vc, &mut u1, &mut v1, work, &mut report)?;
            u.copy_from_slice(&u1);
            v.copy_from_slice(&v1);
            report.pseudo_iterations += 1;
            (res, node) = self.residual(u, v, eta, work);
            report.residual_history.push(res);
            if !res.is_finite() || stalled(&report.residual_history) {
                break;
            }
        }
        report.finish(res, node, s);
        Ok(report)
    }
}

/// Safety factor on the round-off bound of the residual (a few roundings per term, four
/// cells per node).
pub const ROUND_OFF_FACTOR: f64 = 16.0;

/// The most of a residual (in units of the tolerance) that may be put down to round-off.
pub const ROUND_OFF_ALLOWANCE: f64 = 10.0;

/// Per node, a bound on the round-off of its stress force (N): ROUND_OFF_FACTOR eps times, over
/// the adjacent cells, eta (sum of corner |u| + |v|) + p dx (the size of the terms whose
/// difference the force is).
pub fn round_off_forces(g: &Grid, p: &[f64], eta: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
    out.iter_mut().for_each(|f| *f = 0.0);
    for i in 0..g.nx {
        for j in 0..g.ny {
            let c = g.cell(i, j);
            if p[c] == 0.0 && eta[c] == 0.0 {
                continue;
            }
            let corners = g.corners(i, j);
            let speed: f64 = corners.iter().map(|&n| u[n].abs() + v[n].abs()).sum();
            let bound = ROUND_OFF_FACTOR * f64::EPSILON * (eta[c] * speed + p[c] * g.dx);
            for n in corners {
                out[n] += bound;
            }
        }
    }
}

/// The node columns touched by any cell with viscosity, or `None` if there is none.
pub fn active_columns(g: &Grid, eta: &[f64]) -> Option<(usize, usize)> {
    let mut lo = usize::MAX;
    let mut hi = 0;
    for i in 0..g.nx {
        if (0..g.ny).any(|j| eta[g.cell(i, j)] > 0.0) {
            lo = lo.min(i);
            hi = hi.max(i + 1);
        }
    }
    (lo != usize::MAX).then_some((lo, hi))
}

/// Scratch buffers reused across steps (the solver holds no state of its own).
#[derive(Debug, Clone)]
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
    pub sys: NodeSystem,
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
            sys: NodeSystem::empty(*g),
        }
    }
}

impl NodeSystem {
    pub fn empty(grid: Grid) -> NodeSystem {
        let n = grid.nodes();
        NodeSystem { grid, stencil: vec![[0.0; 9]; n], rhs: vec![0.0; n], fixed: vec![false; n], scale: vec![1.0; n] }
    }
}
