//! Free drift under wind: the free-drift channel ([`super::free_drift::scene`]: no structure,
//! negligible ice pressure) with a wind along the channel. The ice starts with the current
//! (w = u - U_w = 0) and the air stress tau_a = c_a rho_a |U_a| U_a drives it against the water
//! drag, so that (drag not scaled by concentration, mass rho_i h A per unit area)
//!   rho_i h A dw/dt = tau_a - c_w rho_w |w| w.
//! Its steady state solves the quadratic c_w rho_w |w*| w* = tau_a, w* = sign(tau_a)
//! sqrt(|tau_a| / (c_w rho_w)), and from w = 0 the exact solution is
//!   w(t) = w* tanh(k |w*| t),  k = c_w rho_w / (rho_i h A),
//! an independent reference for the air drag, which no other claim reads.
//!
//! Claim `wind_relaxation`: |w - w_exact| at every step within the backward-Euler error bound
//! plus the solver's own error. With W = |w|, W' = k (W*^2 - W^2) and W'' = -2 k^2 W (W*^2 -
//! W^2), so |W''| <= (4 / (3 sqrt 3)) k^2 W*^3 (the largest of 2 x (1 - x^2) on [0, 1]); the
//! step is contractive (f' = -2 k W < 0), so the global error is at most t dt (2 / (3 sqrt 3))
//! k^2 W*^3; each converged step's final scaled residual adds at most itself (as in
//! [`super::free_drift`]).
//!
//! **The measured nodes.** The channel is the free-drift channel lengthened to 600 m, and the
//! claim reads the nodes of [`columns`], x = 40 m to the middle. The upstream edge of the sheet
//! (at x = length at t = 0, moving downstream at about 0.5 m/s) leaves open-water nodes behind
//! it whose mass is the floor `solver.min_thickness`, a sixteenth of the ice's h A: there k is
//! sixteen times larger and the slip reaches w* sooner, and the particles near the edge, moving
//! faster, carry the disturbance ahead of it, some 140 m over 200 s (measured on the 600 m
//! channel: the nodes at x > 340 m leave the closed form by more than the interior's
//! backward-Euler error). The downstream end disturbs its two columns (x <= 20 m). On the
//! 400 m channel's middle half (x = 100-300 m), which this claim read at first, the standard
//! level's 200 s failed it: 0.041 m/s against a bound of 4.2e-4 m/s, the slip leaving the closed
//! form from about 80 s as the edge's disturbance reached x = 300 m.
//!
//! The solver runs `solver_scene`, the claim's reference uses `nominal`: they are the same
//! scene, except in a planted-defect test, which gives the solver a perturbed forcing (the air
//! drag scaled) and must see the claim fail.

use icepic_solver::{Scene, Simulation};

use super::free_drift::{relaxation_constant, step_drift, Stepped};
use crate::check::runner::Level;
use crate::check::{CheckResult, Expected, Table};

const CHECK: &str = "free_drift";

/// The wind speed (m/s, toward -x with the current): a strong wind, so that the air stress
/// (0.62 Pa) moves the ice by a fifth of its steady slip within the quick level's 60 s.
pub const WIND_SPEED: f64 = 20.0;

/// The free-drift channel at `level`, 600 m long, with [`WIND_SPEED`].
pub fn scene(level: Level) -> Scene {
    let mut s = super::free_drift::scene(level);
    s.domain.length = 600.0;
    s.ice.x_max = 600.0;
    s.drift.wind_speed = WIND_SPEED;
    if let Err(e) = s.validate() {
        panic!("harness scene: {e}");
    }
    s
}

/// The columns of nodes the claims read on a grid of `nx` cells along the channel: from the
/// third (x = 2 dx) to the middle, clear of both ends' disturbances over 200 s (module docs).
pub fn columns(nx: usize) -> std::ops::RangeInclusive<usize> {
    2..=nx / 2
}

/// The air stress on the ice (N/m^2, along x), as the scene states it.
pub fn air_stress(s: &Scene) -> f64 {
    let ua = -s.drift.wind_speed;
    s.drift.air_drag * s.drift.air_density * ua.abs() * ua
}

/// The steady slip w* = u - U_w (m/s): the root of c_w rho_w |w| w = tau_a.
pub fn steady_slip(s: &Scene) -> f64 {
    let tau = air_stress(s);
    tau.signum() * (tau.abs() / (s.drift.water_drag * s.drift.water_density)).sqrt()
}

pub fn check(level: Level) -> Vec<CheckResult> {
    let s = scene(level);
    vec![claim(&s, &s)]
}

/// The claim for the solver run of `solver_scene` against the closed form of `nominal`.
pub fn claim(solver_scene: &Scene, nominal: &Scene) -> CheckResult {
    let k = relaxation_constant(nominal);
    let ws = steady_slip(nominal);
    let uw = -nominal.drift.speed;
    let dt = solver_scene.time.dt;
    let mut t = Table::new(&["step", "t_s", "w_m_s", "w_exact", "residual_m_s", "iterations", "max_abs_v"]);
    let (mut worst, mut time) = (0.0f64, 0.0);
    let mut stepped = Stepped::default();
    match Simulation::new(solver_scene) {
        Err(e) => stepped.error = Some(e.to_string()),
        Ok((mut sim, mut state)) => {
            let g = *sim.grid();
            let every = (solver_scene.steps() / 10).max(1);
            stepped = step_drift(&mut sim, &mut state, solver_scene.steps(), |n, state, m| {
                let (mut su, mut count) = (0.0, 0.0);
                for i in columns(g.nx) {
                    for j in 0..=g.ny {
                        su += state.u[g.node(i, j)];
                        count += 1.0;
                    }
                }
                let w = su / count - uw;
                time = state.time;
                let exact = ws * (k * ws.abs() * time).tanh();
                worst = worst.max((w - exact).abs());
                if n % every == every - 1 {
                    let max_v = state.v.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                    t.push(vec![
                        state.step.into(),
                        time.into(),
                        w.into(),
                        exact.into(),
                        m.residual.into(),
                        m.pseudo_iterations.into(),
                        max_v.into(),
                    ]);
                }
            });
        }
    }
    let Stepped { sum_res, unconverged, error } = stepped;
    let be_bound = time * dt * 2.0 / (3.0 * 3f64.sqrt()) * k * k * ws.abs().powi(3);
    CheckResult::new(
        CHECK,
        "free_drift.wind_relaxation",
        "Under a wind along the channel, the ice starting with the current slips ahead of it as w(t) = w* tanh(k|w*| t), w* the root of c_w rho_w |w*| w* = tau_a = c_a rho_a |U_a| U_a.",
        "max over steps of |w - w_exact| (m/s)",
        worst,
        Expected::AtMost { bound: be_bound + sum_res },
        "backward-Euler global error <= t dt (2/(3 sqrt 3)) k^2 |w*|^3 (O(dt)) plus the sum of the steps' final scaled residuals",
    )
    .with_evidence(t)
    .metric("steady_slip_m_s", ws)
    .metric("air_stress_pa", air_stress(nominal))
    .metric("backward_euler_bound", be_bound)
    .metric("sum_residuals", sum_res)
    .require(error.is_none(), format!("run stopped: {}", error.clone().unwrap_or_default()))
    .require(unconverged == 0, format!("{unconverged} step(s) ended above the solver tolerance"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The steady slip solves the quadratic drag balance, with the air stress's sign.
    #[test]
    fn the_steady_slip_balances_air_and_water_drag() {
        let s = scene(Level::Test);
        let ws = steady_slip(&s);
        let water = s.drift.water_drag * s.drift.water_density * ws.abs() * ws;
        assert!((water - air_stress(&s)).abs() <= 1e-15 * air_stress(&s).abs());
        assert!(ws < 0.0 && air_stress(&s) < 0.0, "a wind toward -x pushes the ice toward -x");
    }
}
