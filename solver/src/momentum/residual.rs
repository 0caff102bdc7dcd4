//! The nonlinear residual of Eq. 2.1 on the nodes, the loop's stopping measure, and the bound
//! on its round-off.

use super::problem::Momentum;
use super::work::Work;
use crate::grid::Grid;
use crate::rheology::viscosities;
use crate::stress_divergence::nodal_forces;

/// Safety factor on the round-off bound of the residual (a few roundings per term, four
/// cells per node).
pub const ROUND_OFF_FACTOR: f64 = 16.0;

/// The most of a residual (in units of the tolerance) that may be put down to round-off.
pub const ROUND_OFF_ALLOWANCE: f64 = 10.0;

impl Momentum<'_> {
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
        viscosities(self.grid, self.rheology, self.pressure, u, v, eta);
        self.residual_for_eta(u, v, eta, work)
    }

    /// The residual of [`Momentum::residual`] with the viscosities given (the floe-length law
    /// sets them from its own unknowns, [`super::floe_length`]).
    pub fn residual_for_eta(&self, u: &[f64], v: &[f64], eta: &[f64], work: &mut Work) -> (f64, usize) {
        let g = self.grid;
        nodal_forces(g, self.pressure, eta, u, v, &mut work.fu, &mut work.fv);
        crate::shock_viscosity::add_forces(g, self.shock_viscosity, u, v, &mut work.fu, &mut work.fv);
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
                a * (m * (u[n] - self.u_old[n]) / self.dt + self.advection.adv_u[n] + d * (u[n] - wx) - ax) - work.fu[n]
            };
            let rv = if nd.fixed_v[n] {
                0.0
            } else {
                a * (m * (v[n] - self.v_old[n]) / self.dt + self.advection.adv_v[n] + d * (v[n] - wy) - ay) - work.fv[n]
            };
            work.ru[n] = ru;
            work.rv[n] = rv;
            // f64::max drops a NaN, and inf - inf is NaN: without the test, a node whose
            // residual or scale is not finite would read as converged.
            let r = if ru.is_finite() && rv.is_finite() && scale.is_finite() {
                (ru.abs().max(rv.abs()) - floor).max(0.0) / scale
            } else {
                f64::NAN
            };
            if r > worst.0 || r.is_nan() {
                worst = (r, n);
            }
        }
        worst
    }
}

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
