//! Free drift: with no structure and negligible ice pressure, the ice velocity relaxes to the
//! water velocity under quadratic drag alone (an exact result of the quadratic drag law):
//!   rho_i h A du/dt = -c_w rho_w |u - U_w| (u - U_w)
//! (our mass per unit area is rho_i times the mean thickness h A, and the drag is not scaled by
//! concentration). With w = u - U_w and k = c_w rho_w / (rho_i h A), the exact solution is
//! w(t) = w0 / (1 + k |w0| t).
//!
//! Set-up: a 400 m x 100 m channel with no structure, covered wall to wall and end to end by ice
//! of h = 1 m, A = 0.8, with 5 particles per cell at concentration 1 (4 per cell, a 2 x 2
//! lattice: the mapped concentration is uniform and stays uniform as the lattice moves, since
//! tent weights at half-cell spacing sum to a constant). P* = 1e-3 N/m^2 (validation wants it
//! positive), so that the pressure pushing the ice out at the open ends (otherwise ~275 N/m,
//! several times the drag on a cell) does not spread it: the ice is in free drift. The Scene starts
//! the ice at the current's velocity; we build the simulation and set u = 0 (w0 = 0.5 m/s) before
//! stepping. We follow the mean u over the nodes of the middle half in x (the ends lose ice).
//!
//! Two claims with derived tolerances, each requiring every step to have converged (a final
//! residual bounds the velocity error only of a converged step):
//! - `relaxation`: |w - w_exact| at every step is within the backward-Euler error bound plus the
//!   solver's own error. Backward Euler's local error is (dt^2/2)|w''| <= dt^2 k^2 |w0|^3 (w'' =
//!   2 k^2 w^3); the step is contractive (f' = -2k|w| < 0), so the global error is at most the sum,
//!   t dt k^2 |w0|^3 (O(dt)). Each step's final scaled residual r_n bounds its velocity error (for
//!   this diagonal problem the error is r_n (M/dt + D)/(M/dt + 2D) <= r_n), so the solver adds at
//!   most sum r_n.
//! - `backward_euler`: against the exact backward-Euler recursion w_{n+1} + dt k w_{n+1}^2 = w_n
//!   the difference is within sum r_n alone.

use icepic_solver::momentum::MomentumReport;
use icepic_solver::scene::Structures;
use icepic_solver::{Scene, Simulation, State};

use crate::check::runner::{self, Level};
use crate::check::{CheckResult, Expected, Rounding, Table};

const CHECK: &str = "free_drift";

pub fn scene(level: Level) -> Scene {
    runner::scene_with(|s| {
        s.domain.length = 400.0;
        s.domain.width = 100.0;
        s.domain.cell_size = 20.0;
        s.structure = Structures::Many(Vec::new());
        s.ice.x_min = 0.0;
        s.ice.x_max = 400.0;
        s.ice.particles_per_cell = 5.0;
        s.rheology.p_star = 1e-3;
        s.time.duration = match level {
            Level::Test | Level::Quick => 60.0,
            _ => 200.0,
        };
    })
}

/// The relaxation constant k = c_w rho_w / (rho_i h A) (1/m).
pub fn relaxation_constant(s: &Scene) -> f64 {
    s.drift.water_drag * s.drift.water_density / (s.ice.density * s.ice.thickness * s.ice.concentration)
}

/// What the free-drift run measured: the worst errors against the exact relaxation and the
/// backward-Euler recursion, and what bounds them.
struct Measured {
    k: f64,
    worst_exact: f64,
    worst_be: f64,
    /// The backward-Euler global error bound at the run's end (m/s).
    be_bound: f64,
    sum_res: f64,
    unconverged: usize,
    error: Option<String>,
    table: Table,
}

pub fn check(level: Level) -> Vec<CheckResult> {
    let s = scene(level);
    claims(&s, &s)
}

/// The claims of a run of `solver_scene` against the closed forms of `scene`: the same scene,
/// except in a planted-defect test, which gives the solver a perturbed drag and must see the
/// claims fail.
pub fn claims(solver_scene: &Scene, scene: &Scene) -> Vec<CheckResult> {
    let m = measure(solver_scene, scene);
    vec![relaxation(&m), backward_euler(&m)]
}

fn measure(solver_scene: &Scene, scene: &Scene) -> Measured {
    let k = relaxation_constant(scene);
    let uw = -scene.drift.speed;
    let dt = scene.time.dt;
    let mut t =
        Table::new(&["step", "t_s", "w_m_s", "w_exact", "w_backward_euler", "residual_m_s", "iterations", "max_abs_v"]);
    let mut worst_exact: f64 = 0.0;
    let mut worst_be: f64 = 0.0;
    let mut stepped = Stepped::default();
    let w0 = 0.0 - uw;
    let mut w_be = w0;
    let mut time = 0.0;
    // The ice starts at rest, not at the scene's initial state (moving with the current): hence
    // `step_drift`, not `Simulation::run_with`.
    match Simulation::new(solver_scene) {
        Err(e) => stepped.error = Some(e.to_string()),
        Ok((mut sim, mut state)) => {
            state.u.iter_mut().for_each(|u| *u = 0.0);
            let g = *sim.grid();
            let (i0, i1) = (g.nx / 4, 3 * g.nx / 4);
            let every = (scene.steps() / 10).max(1);
            stepped = step_drift(&mut sim, &mut state, scene.steps(), |n, state, m| {
                let (mut su, mut count) = (0.0, 0.0);
                for i in i0..=i1 {
                    for j in 0..=g.ny {
                        su += state.u[g.node(i, j)];
                        count += 1.0;
                    }
                }
                let w = su / count - uw;
                time = state.time;
                let exact = w0 / (1.0 + k * w0.abs() * time);
                w_be = (-1.0 + (1.0 + 4.0 * dt * k * w_be).sqrt()) / (2.0 * dt * k);
                worst_exact = worst_exact.max((w - exact).abs());
                worst_be = worst_be.max((w - w_be).abs());
                let max_v = state.v.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                if n % every == every - 1 {
                    t.push(vec![
                        state.step.into(),
                        time.into(),
                        w.into(),
                        exact.into(),
                        w_be.into(),
                        m.residual.into(),
                        m.pseudo_iterations.into(),
                        max_v.into(),
                    ]);
                }
            });
        }
    }
    let Stepped { sum_res, unconverged, error } = stepped;
    let be_bound = time * dt * k * k * w0.abs().powi(3);
    Measured { k, worst_exact, worst_be, be_bound, sum_res, unconverged, error, table: t }
}

/// What stepping a drift run gives each drift claim: the sum of the steps' final scaled
/// residuals (m/s), the steps that ended above the tolerance, and the error that stopped it.
#[derive(Debug, Default)]
pub(super) struct Stepped {
    pub sum_res: f64,
    pub unconverged: usize,
    pub error: Option<String>,
}

/// Take `steps` steps of `sim` from `state`, calling `observe(n, state, report)` after each
/// accepted one, and stop at the first that fails. A step loop of its own rather than
/// `Simulation::run_with`, so that a claim may start the ice from a state of its own.
pub(super) fn step_drift(
    sim: &mut Simulation,
    state: &mut State,
    steps: usize,
    mut observe: impl FnMut(usize, &State, &MomentumReport),
) -> Stepped {
    let mut out = Stepped::default();
    for n in 0..steps {
        match sim.step(state) {
            Ok(rec) => {
                let m = &rec.diagnostics.momentum;
                out.sum_res += m.residual;
                out.unconverged += usize::from(!m.converged);
                observe(n, state, m);
            }
            Err(e) => {
                out.error = Some(e.to_string());
                break;
            }
        }
    }
    out
}

/// Why a claim cannot hold whatever its value: the run stopped, or a step did not converge.
/// The bounds add the steps' final residuals, which bound the velocity error only of a step
/// that converged: an unconverged step's residual is not a bound the claim may lean on.
fn sound(m: &Measured, r: CheckResult) -> CheckResult {
    r.require(m.error.is_none(), format!("run stopped: {}", m.error.clone().unwrap_or_default()))
        .require(m.unconverged == 0, format!("{} step(s) ended above the solver tolerance", m.unconverged))
}

fn relaxation(m: &Measured) -> CheckResult {
    let r = CheckResult::new(
        CHECK,
        "free_drift.relaxation",
        "With no structure the ice velocity relaxes to the water velocity as w(t) = w0/(1 + k|w0| t), k = c_w rho_w/(rho_i h A).",
        "max over steps of |w - w_exact| (m/s)",
        m.worst_exact,
        Expected::AtMost { bound: m.be_bound + m.sum_res },
        "backward-Euler global error <= t dt k^2 |w0|^3 (O(dt)) plus the sum of the steps' final scaled residuals",
    )
    .with_evidence(m.table.clone())
    .metric("k_per_m", m.k)
    .metric("backward_euler_bound", m.be_bound)
    .metric("sum_residuals", m.sum_res)
    .metric("unconverged_steps", m.unconverged as f64);
    sound(m, r)
}

fn backward_euler(m: &Measured) -> CheckResult {
    let r = CheckResult::new(
        CHECK,
        "free_drift.backward_euler",
        "The solver's free-drift velocity follows the exact backward-Euler recursion w' + dt k w'^2 = w within its own residuals.",
        "max over steps of |w - w_BE| (m/s)",
        m.worst_be,
        Expected::AtMost { bound: m.sum_res },
        "each step's final scaled residual bounds its velocity error; the recursion is contractive",
    )
    .with_evidence(m.table.clone())
    .with_rounding(Rounding::RoundOff)
    .metric("unconverged_steps", m.unconverged as f64);
    sound(m, r)
}
