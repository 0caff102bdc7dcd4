//! The global momentum budget of a run: the force the structure reports against what the ice
//! lost in momentum and drag and what the side walls took.
//!
//! The stress forces are internal: every cell's four corner forces sum to zero (its corner
//! signs do, [`icepic_solver::strain`]), so over all nodes they sum to zero, and the force on the
//! structure, the sum over its nodes ([`icepic_solver::force::mask_reaction`]), is minus their sum
//! over every other node. There the momentum equation holds (Eq. 2.1 as the solver writes it,
//! [`icepic_solver::momentum`]): a [M (u - u^n)/dt + adv + D (u - U_w) - tau_a] = f, except for v
//! on the side walls, where v = 0 and f_y is the wall's reaction. So, with a node's dual area a,
//! mass M per unit area, D = c_w rho_w |u - U_w|:
//!   F_x = sum over non-structure nodes of a [M du/dt + adv_u + D (u - U_w) - tau_ax]  (drift: -x)
//!   F_y = -sum over nodes with v free of a [M dv/dt + adv_v + D v - tau_ay] - (wall reactions)
//! with the walls' reaction their nodes' stress force f_y. Everything on the right comes from the
//! velocities, the masses, the closed-form drag and the wall nodes, nothing from the structure's
//! nodes: the budget sees the size and the sign of both components of the reported force.
//!
//! Set-up: the mirror check's reduced base case with the structure off the centre line
//! (y = 200 m of 500 m), so that Fy is not zero, solved to 1e-9 m/s (not the default 1e-5) so
//! that the budget's own error is small beside Fy. Tolerance: a node's equation holds to its
//! scaled residual r times a (M/dt + D) plus a round-off floor of at most
//! [`icepic_solver::momentum::residual::ROUND_OFF_ALLOWANCE`] tolerances (the solver's convergence test), so
//! the sums hold to (r_final + that allowance) times sum a (M/dt + D); the claim asks for the
//! largest difference over the steps within that bound.

use icepic_solver::momentum::residual::ROUND_OFF_ALLOWANCE;
use icepic_solver::momentum::NonlinearStop;
use icepic_solver::shock_viscosity;
use icepic_solver::stress_divergence::nodal_forces;
use icepic_solver::{RunError, Scene, Simulation};

use super::mirror_symmetry;
use crate::check::runner::{self, Level};
use crate::check::{CheckResult, Expected, Table};

const CHECK: &str = "momentum_budget";
/// The solver's tolerance for this check (m/s).
pub const TOLERANCE: f64 = 1e-9;

/// The off-centre reduced base case, solved to [`TOLERANCE`].
pub fn scene(level: Level) -> Scene {
    runner::set(&mirror_symmetry::scene(level, 200.0), &format!("solver.pseudo_tolerance={TOLERANCE}"))
}

/// One step's budget (N).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepBudget {
    pub t: f64,
    /// The reported force (method (a)), along the drift and across.
    pub fx: f64,
    pub fy: f64,
    /// The same from the budget.
    pub fx_budget: f64,
    pub fy_budget: f64,
    /// The walls' reaction on the ice (N, +y) and the bound on the sums' error.
    pub walls_y: f64,
    pub bound: f64,
}

/// The measured budget at every step of a run of `scene`, and its unconverged steps.
pub type Measured = Result<(Vec<StepBudget>, usize), RunError>;

/// The measured budget at every step of a run of `scene`; `Err` names the failed step.
pub fn measure(scene: &Scene) -> Measured {
    let (mut sim, mut state) = Simulation::new(scene)?;
    let g = *sim.grid();
    let (mut out, mut unconverged) = (Vec::new(), 0);
    let (mut fu, mut fv) = (vec![0.0; g.nodes()], vec![0.0; g.nodes()]);
    for _ in 0..scene.steps() {
        let (u_old, v_old) = (state.u.clone(), state.v.clone());
        let rec = sim.step(&mut state)?;
        let m = &rec.diagnostics.momentum;
        // A step that stalled has reached what double precision resolves of its residual (at
        // this check's 1e-9 m/s a near-rigid cell's round-off, some 1e-7 m/s, can exceed the
        // convergence test's floor of ROUND_OFF_ALLOWANCE tolerances): its final residual
        // enters its bound below, so only a step cut off by the iteration limit or gone
        // non-finite is one the budget cannot speak for.
        unconverged += usize::from(!m.converged && m.stop != NonlinearStop::Stalled);
        let dt = rec.diagnostics.dt;
        let (nd, adv) = (sim.nodes(), sim.advection());
        let f = sim.forcing();
        let [wx, wy] = f.water;
        let [ax, ay] = f.air_stress.unwrap_or([0.0; 2]);
        nodal_forces(&g, &state.pressure, sim.eta(), &state.u, &state.v, &mut fu, &mut fv);
        shock_viscosity::add_forces(&g, sim.shock_viscosity(), &state.u, &state.v, &mut fu, &mut fv);
        let (mut bx, mut by, mut walls, mut scale) = (0.0, 0.0, 0.0, 0.0);
        for n in 0..g.nodes() {
            if sim.mask()[n] {
                continue;
            }
            let (u, v) = (state.u[n], state.v[n]);
            let d = f.water_drag * (u - wx).hypot(v - wy);
            let (a, mass) = (nd.area[n], nd.mass[n]);
            scale += a * (mass / dt + d);
            bx += a * (mass * (u - u_old[n]) / dt + adv.adv_u[n] + d * (u - wx) - ax);
            if nd.fixed_v[n] {
                walls -= fv[n];
            } else {
                by += a * (mass * (v - v_old[n]) / dt + adv.adv_v[n] + d * (v - wy) - ay);
            }
        }
        let bound = (m.residual + ROUND_OFF_ALLOWANCE * scene.solver.pseudo_tolerance) * scale;
        out.push(StepBudget {
            t: rec.force.t,
            fx: rec.force.fx,
            fy: rec.force.fy,
            fx_budget: bx,
            fy_budget: -by + walls,
            walls_y: walls,
            bound,
        });
    }
    Ok((out, unconverged))
}

pub fn check(level: Level) -> Vec<CheckResult> {
    let s = scene(level);
    claims(&measure(&s))
}

/// The claims of a measured budget (a planted-defect test hands in a perturbed one).
pub fn claims(measured: &Measured) -> Vec<CheckResult> {
    let (steps, unconverged) = match measured {
        Ok((s, u)) => (s.as_slice(), *u),
        Err(_) => (&[][..], 0),
    };
    let mut t = Table::new(&["t_s", "fx_N", "fx_budget_N", "fy_N", "fy_budget_N", "walls_y_N", "bound_N"]);
    let every = (steps.len() / 10).max(1);
    let (mut worst_x, mut worst_y, mut worst_bound) = (0.0f64, 0.0f64, 0.0f64);
    let (mut over_x, mut over_y) = (0.0f64, 0.0f64);
    for (k, b) in steps.iter().enumerate() {
        worst_x = worst_x.max((b.fx - b.fx_budget).abs());
        worst_y = worst_y.max((b.fy - b.fy_budget).abs());
        worst_bound = worst_bound.max(b.bound);
        over_x = over_x.max((b.fx - b.fx_budget).abs() / b.bound);
        over_y = over_y.max((b.fy - b.fy_budget).abs() / b.bound);
        if k % every == every - 1 {
            t.push(vec![
                b.t.into(),
                b.fx.into(),
                b.fx_budget.into(),
                b.fy.into(),
                b.fy_budget.into(),
                b.walls_y.into(),
                b.bound.into(),
            ]);
        }
    }
    let max_fy = steps.iter().map(|b| b.fy.abs()).fold(0.0, f64::max);
    let ran = measured.is_ok() && !steps.is_empty();
    let why = match measured {
        Err(e) => format!("run stopped: {e}"),
        Ok(_) => "no step ran".into(),
    };
    let converged = format!("{unconverged} step(s) ended at the iteration limit or non-finite");
    let tolerance = "each node's equation holds to its scaled residual times a (M/dt + D), plus the round-off floor of the solver's convergence test";
    vec![
        CheckResult::new(
            CHECK,
            "momentum_budget.fx",
            "The structure's Fx equals the momentum and drag the ice loses (the stress forces being internal).",
            "max over steps of |Fx - Fx_budget| / the step's bound",
            over_x,
            Expected::AtMost { bound: 1.0 },
            tolerance,
        )
        .with_evidence(t.clone())
        .metric("max_abs_difference_N", worst_x)
        .metric("max_bound_N", worst_bound)
        .require(ran, why.clone())
        .require(unconverged == 0, converged.clone()),
        CheckResult::new(
            CHECK,
            "momentum_budget.fy",
            "The structure's Fy, size and sign, equals the ice's momentum and drag budget across the channel less the side walls' reaction.",
            "max over steps of |Fy - Fy_budget| / the step's bound",
            over_y,
            Expected::AtMost { bound: 1.0 },
            tolerance,
        )
        .with_evidence(t)
        .metric("max_abs_difference_N", worst_y)
        .metric("max_abs_fy_N", max_fy)
        .require(ran, why)
        .require(unconverged == 0, converged)
        .require(max_fy > 10.0 * worst_bound, "Fy is within ten bounds of zero: the scene does not test its sign"),
    ]
}
