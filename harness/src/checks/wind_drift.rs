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
//! The solver runs `solver_scene`, the claim's reference uses `nominal`: they are the same
//! scene, except in a planted-defect test, which gives the solver a perturbed forcing (the air
//! drag scaled) and must see the claim fail.

use icepic_solver::{Scene, Simulation};

use super::free_drift::relaxation_constant;
use crate::check::runner::Level;
use crate::check::{CheckResult, Expected, Table};

const CHECK: &str = "free_drift";

/// The wind speed (m/s, toward -x with the current): a strong wind, so that the air stress
/// (0.62 Pa) moves the ice by a fifth of its steady slip within the quick level's 60 s.
pub const WIND_SPEED: f64 = 20.0;

/// The free-drift channel at `level` with [`WIND_SPEED`].
pub fn scene(level: Level) -> Scene {
    let mut s = super::free_drift::scene(level);
    s.drift.wind_speed = WIND_SPEED;
    if let Err(e) = s.validate() {
        panic!("harness scene: {e}");
    }
    s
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
    let (mut worst, mut sum_res, mut unconverged, mut time) = (0.0f64, 0.0, 0usize, 0.0);
    let mut error = None;
    match Simulation::new(solver_scene) {
        Err(e) => error = Some(e.to_string()),
        Ok((mut sim, mut state)) => {
            let g = *sim.grid();
            // The middle half in x: the ends lose ice.
            let (i0, i1) = (g.nx / 4, 3 * g.nx / 4);
            let every = (solver_scene.steps() / 10).max(1);
            for n in 0..solver_scene.steps() {
                let rec = match sim.step(&mut state) {
                    Ok(r) => r,
                    Err(e) => {
                        error = Some(e.to_string());
                        break;
                    }
                };
                let m = &rec.diagnostics.momentum;
                sum_res += m.residual;
                unconverged += usize::from(!m.converged);
                let (mut su, mut count) = (0.0, 0.0);
                for i in i0..=i1 {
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
            }
        }
    }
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
