//! Free drift under a wind at an angle to the channel: [`super::wind_drift`]'s closed form in
//! two dimensions. The ice starts with the current (w = u - U_w = 0) and the air stress
//! tau_a = c_a rho_a |U_a| U_a, with U_a at [`WIND_DIRECTION_DEG`] to the drift, drives it
//! against the water drag:
//!   rho_i h A dw/dt = tau_a - c_w rho_w |w| w   (w and tau_a vectors).
//! From w = 0 the slip stays parallel to tau_a (both sides are), so its length s obeys the scalar
//! law of [`super::wind_drift`] and
//!   w(t) = w* tanh(k |w*| t),  w* = tau_a / |tau_a| sqrt(|tau_a| / (c_w rho_w)),
//! k = c_w rho_w / (rho_i h A): both components of the water drag and of the air stress are read,
//! where the claim along the channel reads only the x ones.
//!
//! Claim `wind_at_angle`: at every step and at every measured node, |(u, v) - U_w - w_exact|
//! within the backward-Euler error bound of [`super::wind_drift`] (the exact and the discrete
//! slips are both parallel to tau_a, so their difference is that of the lengths) plus sqrt(2)
//! times the sum of the steps' final scaled residuals: a residual r bounds each component's
//! error by r (the drag's Jacobian c_w rho_w (|w| I + w w^T / |w|) is symmetric with no negative
//! eigenvalue, so the step's system is at least as well scaled as a node's inertia and drag), hence
//! the vector's by sqrt(2) r, and the backward-Euler map is non-expansive in the Euclidean norm.
//!
//! **The measured nodes and the walls.** The side walls are full slip: v = 0 on them. The ice
//! in the cells next to a wall therefore moves more slowly across the channel than the ice
//! beyond, so the lattice of particles there is sheared and the mass mapped to the first row
//! changes; that row's velocity leaves the closed form, which shears the next cell's particles,
//! and so on, one row further for each generation and smaller each time (the ice pressure, at
//! P* = 1e-3 N/m^2, couples the nodes by nothing else). Measured on this channel (20 m cells,
//! the wind at 30 deg): the largest departure from the closed form over 60 s is 2.6e-2 m/s on
//! the wall rows, 5.4e-4 m/s one row in, 3-5e-5 m/s two rows in and the interior's 1e-5 m/s
//! (the backward-Euler error) from the third row; over 200 s the walls reach about one row
//! further (2.8e-3 m/s two rows in, 3.3e-4 m/s three rows in, 2-4e-5 m/s four rows in against
//! the interior's 8e-5 m/s). So the claim reads the rows [`WALL_CLEARANCE`] = 5 cells or more
//! from both walls of a 14-cell (280 m) channel, and the columns of [`wind_drift::columns`],
//! clear of the channel's ends as for the wind along it. The window is measured on the claim
//! itself at every level: the `wall_influence_m_s` metric is the largest difference at any step
//! between a measured node's velocity and the centre row's at the same x, required below a
//! tenth of the bound (a wall that reached the measured rows would move them apart from the
//! centre): 1.0e-8 m/s over the quick level's 60 s, 2.8e-6 m/s over the standard level's 200 s,
//! against bounds of 2.0e-4 and 5.5e-4 m/s (`next_to_wall_row_error_m_s`, the rows just outside,
//! shows where the walls begin).
//!
//! The solver runs `solver_scene`, the claim's closed form uses `nominal`: they are the same
//! scene, except in a planted-defect test, which gives the solver a perturbed wind and must see
//! the claim fail.

use icepic_solver::{Scene, Simulation};

use super::free_drift::{relaxation_constant, step_drift, Stepped};
use super::wind_drift;
use crate::check::runner::Level;
use crate::check::{CheckResult, Expected, Table};

const CHECK: &str = "free_drift";

/// The wind's angle to the drift (degrees, from -x toward +y): large enough that the air
/// stress's y component (half its length) moves the ice across the channel as much as along.
pub const WIND_DIRECTION_DEG: f64 = 30.0;

/// The measured rows are at least this many cells from each side wall.
pub const WALL_CLEARANCE: usize = 5;

/// The largest difference between a measured node and the centre row, as a fraction of the
/// claim's bound, before the walls count as having reached the measured rows.
pub const WALL_INFLUENCE_FRACTION: f64 = 0.1;

/// [`wind_drift::scene`]'s channel (600 m long) widened to 280 m, with
/// [`wind_drift::WIND_SPEED`] at [`WIND_DIRECTION_DEG`].
pub fn scene(level: Level) -> Scene {
    let mut s = wind_drift::scene(level);
    s.domain.width = 280.0;
    s.drift.wind_direction_deg = WIND_DIRECTION_DEG;
    if let Err(e) = s.validate() {
        panic!("harness scene: {e}");
    }
    s
}

/// The air stress on the ice (N/m^2, x and y), as the scene states it: U_a = wind_speed (-cos
/// theta, sin theta).
pub fn air_stress(s: &Scene) -> [f64; 2] {
    let theta = s.drift.wind_direction_deg.to_radians();
    let ua = [-s.drift.wind_speed * theta.cos(), s.drift.wind_speed * theta.sin()];
    let c = s.drift.air_drag * s.drift.air_density * ua[0].hypot(ua[1]);
    [c * ua[0], c * ua[1]]
}

/// The steady slip w* (m/s, x and y): parallel to the air stress, with c_w rho_w |w*| w* = tau_a.
pub fn steady_slip(s: &Scene) -> [f64; 2] {
    let tau = air_stress(s);
    let t = tau[0].hypot(tau[1]);
    let length = (t / (s.drift.water_drag * s.drift.water_density)).sqrt();
    [length * tau[0] / t, length * tau[1] / t]
}

pub fn check(level: Level) -> Vec<CheckResult> {
    let s = scene(level);
    vec![claim(&s, &s)]
}

/// The claim for the solver run of `solver_scene` against the closed form of `nominal`.
pub fn claim(solver_scene: &Scene, nominal: &Scene) -> CheckResult {
    let k = relaxation_constant(nominal);
    let ws = steady_slip(nominal);
    let speed = ws[0].hypot(ws[1]);
    let uw = -nominal.drift.speed;
    let dt = solver_scene.time.dt;
    let mut t = Table::new(&[
        "step",
        "t_s",
        "w_x_m_s",
        "w_y_m_s",
        "exact_x",
        "exact_y",
        "worst_node_error_m_s",
        "next_to_wall_row_error_m_s",
        "residual_m_s",
    ]);
    let (mut worst, mut wall_influence, mut near_wall, mut time) = (0.0f64, 0.0f64, 0.0f64, 0.0);
    let mut stepped = Stepped::default();
    match Simulation::new(solver_scene) {
        Err(e) => stepped.error = Some(e.to_string()),
        Ok((mut sim, mut state)) => {
            let g = *sim.grid();
            let cols = wind_drift::columns(g.nx);
            let (j0, j1, jc) = (WALL_CLEARANCE, g.ny - WALL_CLEARANCE, g.ny / 2);
            let every = (solver_scene.steps() / 10).max(1);
            stepped = step_drift(&mut sim, &mut state, solver_scene.steps(), |n, state, m| {
                time = state.time;
                let s = (k * speed * time).tanh();
                let exact = [ws[0] * s, ws[1] * s];
                let slip = |i: usize, j: usize| [state.u[g.node(i, j)] - uw, state.v[g.node(i, j)]];
                let off = |w: [f64; 2], e: [f64; 2]| (w[0] - e[0]).hypot(w[1] - e[1]);
                let (mut step_worst, mut sum) = (0.0f64, [0.0; 2]);
                for i in cols.clone() {
                    let centre = slip(i, jc);
                    for j in j0..=j1 {
                        let w = slip(i, j);
                        step_worst = step_worst.max(off(w, exact));
                        wall_influence = wall_influence.max(off(w, centre));
                        sum = [sum[0] + w[0], sum[1] + w[1]];
                    }
                }
                // The rows just outside the measured ones, for the evidence: how far the walls reach.
                let step_near = cols
                    .clone()
                    .flat_map(|i| [(i, j0 - 1), (i, j1 + 1)])
                    .map(|(i, j)| off(slip(i, j), exact))
                    .fold(0.0f64, f64::max);
                near_wall = near_wall.max(step_near);
                worst = worst.max(step_worst);
                if n % every == every - 1 {
                    let count = (cols.clone().count() * (j1 - j0 + 1)) as f64;
                    t.push(vec![
                        state.step.into(),
                        time.into(),
                        (sum[0] / count).into(),
                        (sum[1] / count).into(),
                        exact[0].into(),
                        exact[1].into(),
                        step_worst.into(),
                        step_near.into(),
                        m.residual.into(),
                    ]);
                }
            });
        }
    }
    let Stepped { sum_res, unconverged, error } = stepped;
    let be_bound = time * dt * 2.0 / (3.0 * 3f64.sqrt()) * k * k * speed.powi(3);
    let bound = be_bound + 2f64.sqrt() * sum_res;
    let tau = air_stress(nominal);
    CheckResult::new(
        CHECK,
        "free_drift.wind_at_angle",
        "Under a wind at 30 deg to the channel, the ice starting with the current slips ahead of it parallel to the air stress, as w(t) = w* tanh(k|w*| t) in both components, at the nodes the side walls do not reach.",
        "max over steps and measured nodes of |(u, v) - U_w - w_exact| (m/s)",
        worst,
        Expected::AtMost { bound },
        "backward-Euler global error <= t dt (2/(3 sqrt 3)) k^2 |w*|^3 (O(dt)) plus sqrt(2) times the sum of the steps' final scaled residuals",
    )
    .with_evidence(t)
    .metric("steady_slip_x_m_s", ws[0])
    .metric("steady_slip_y_m_s", ws[1])
    .metric("air_stress_x_pa", tau[0])
    .metric("air_stress_y_pa", tau[1])
    .metric("backward_euler_bound", be_bound)
    .metric("sum_residuals", sum_res)
    .metric("wall_influence_m_s", wall_influence)
    .metric("next_to_wall_row_error_m_s", near_wall)
    .require(error.is_none(), format!("run stopped: {}", error.clone().unwrap_or_default()))
    .require(unconverged == 0, format!("{unconverged} step(s) ended above the solver tolerance"))
    .require(
        wall_influence <= WALL_INFLUENCE_FRACTION * bound,
        format!(
            "the walls reach the measured rows: a node {wall_influence:.2e} m/s from the centre row, above {WALL_INFLUENCE_FRACTION} of the bound"
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The steady slip solves the quadratic drag balance in both components, parallel to the
    /// wind: toward -x and +y for a wind from -x toward +y.
    #[test]
    fn the_steady_slip_balances_air_and_water_drag_in_both_components() {
        let s = scene(Level::Test);
        let (ws, tau) = (steady_slip(&s), air_stress(&s));
        let c = s.drift.water_drag * s.drift.water_density * ws[0].hypot(ws[1]);
        for d in 0..2 {
            assert!((c * ws[d] - tau[d]).abs() <= 1e-15 * tau[0].hypot(tau[1]), "component {d}");
        }
        assert!(ws[0] < 0.0 && ws[1] > 0.0);
        let angle = (ws[1] / -ws[0]).atan().to_degrees();
        assert!((angle - WIND_DIRECTION_DEG).abs() < 1e-12, "the slip is along the wind: {angle} deg");
    }

    /// The harness's air stress is the solver's (computed apart, to the last bits of cos/sin).
    #[test]
    fn the_harness_air_stress_is_the_solvers() {
        let s = scene(Level::Test);
        let (mine, solver) = (air_stress(&s), s.air_stress().unwrap());
        for d in 0..2 {
            assert!((mine[d] - solver[d]).abs() <= 1e-15 * mine[0].hypot(mine[1]), "component {d}");
        }
    }
}
