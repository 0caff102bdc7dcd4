//! The momentum advection stage: the advection terms of App. B, which the paper adds to Zhang & Hibler's scheme
//! "by using velocities from the previous time step": M (u u_x + v u_y) and M (u v_x + v v_y)
//! at u^n, in semi-Lagrangian form: per node, M (u^n(x) - u^n(x_d)) / dt, with x_d the
//! departure point of the node traced back over dt along u^n by the midpoint rule the particles
//! use (Eq. A.4, A.5) and u^n(x_d) from the bilinear map (Eq. A.3). Added to the inertia term
//! M (u^{n+1} - u^n) / dt it makes the node's acceleration the Lagrangian one,
//! M (u^{n+1}(x) - u^n(x_d)) / dt; for smooth u it tends to M (u . grad) u as dt -> 0.
//!
//! Why not the central differences of u^n that a literal reading of App. B gives: lagged
//! (forward Euler) central differences of an advection term are unstable at every Courant
//! number C = |u| dt / dx > 0 (von Neumann amplification |1 + i C sin(k dx)| > 1), held only
//! by drag and stress. At a free ice edge, where there is no stress to damp it and the water
//! drag c_w rho_w |u - U_w| / M is weak, a disturbance grows step after step: on the strip
//! arrested by a wall (600 x 240 m channel, 10 m cells) the speed at the upstream edge rose
//! from 0.6 m/s at t = 65 s to 10 m/s at 134 s and 8e4 m/s at 168 s, every step "converged",
//! until Newton's line search stalled on a potential dominated by the drag of those speeds;
//! without the advection terms the same run stays below 0.7 m/s. The interpolated u^n(x_d) is
//! a convex combination of the four surrounding node values, so the term can never produce a
//! velocity outside the range of u^n: it is stable at any Courant number (at C <= 1 it is
//! first-order upwinding, with numerical diffusion |u| dx (1 - C) / 2 per axis). It is the
//! grid-side counterpart of the PIC transport of the particles (semi-Lagrangian advection:
//! Staniforth & Côté, Mon. Weather Rev. 119, 1991). On the base case it changes the force by
//! under 1 % against the lagged central differences where those are stable.
//!
//! A departure point beyond an open edge or a wall is clamped to the domain: water arriving
//! through the upstream edge carries that edge's velocity, and the walls are full slip.
//!
//! It is not conservative: a node behind a compaction front is at rest, u^n(x_d) = 0, while
//! its mass grows by ice that arrived at the drift speed, and that momentum is lost without a
//! stress. [`MomentumAdvection::carried`] is the conservative alternative
//! (`solver.momentum_transport = "particles"`, [`crate::particle_momentum`]).
//!
//! The stage runs after the node masses ([`NodeData::update_mass`]) and before the momentum
//! solve, which reads its output as the lagged term of Eq. 2.1 ([`crate::momentum`]).

use crate::grid::Grid;
use crate::momentum::nodes::NodeData;
use crate::particle_to_grid::IceFields;
use crate::settings::Transport;
use crate::weights::velocity_at;

/// What the particles bring to the cells for [`Transport::Particles`]: the cells' ice (h A)
/// and the momentum they carry (h A u, h A v; [`crate::particle_momentum::momentum_to_cells`]).
#[derive(Debug, Clone, Copy)]
pub struct Carried<'a> {
    pub fields: &'a IceFields,
    pub mu: &'a [f64],
    pub mv: &'a [f64],
}

/// The stage's output, per node: the advection force per unit area M (u^n - u_start) / dt
/// (N/m^2) for u and v, zero at fixed nodes and without advection; with momentum carried by
/// the particles also the velocity u_c the step starts from (m/s), for the particles' update
/// after the solve ([`crate::particle_momentum::update_particle_velocities`]).
#[derive(Debug, Clone, PartialEq)]
pub struct MomentumAdvection {
    pub adv_u: Vec<f64>,
    pub adv_v: Vec<f64>,
    pub start_u: Vec<f64>,
    pub start_v: Vec<f64>,
}

impl MomentumAdvection {
    /// No advection on `nodes` nodes (the start of a run, and a run without the terms).
    pub fn zeros(nodes: usize) -> MomentumAdvection {
        let zero = vec![0.0; nodes];
        MomentumAdvection { adv_u: zero.clone(), adv_v: zero.clone(), start_u: zero.clone(), start_v: zero }
    }

    /// The stage: the advection terms at u^n = `uv` over a step of `dt` in the form `transport`
    /// selects, from the node masses of `nodes`; [`Transport::Off`] leaves the output as it is
    /// (zero: it is never written).
    pub fn update(
        &mut self,
        transport: Transport,
        g: &Grid,
        nodes: &NodeData,
        carried: Carried,
        uv: (&[f64], &[f64]),
        dt: f64,
    ) {
        let advection = transport != Transport::Off;
        if advection {
            match transport {
                Transport::SemiLagrangian => self.semi_lagrangian(g, nodes, uv, dt),
                Transport::Particles => self.carried(g, nodes, carried, uv, dt),
                Transport::Off => {}
            }
        }
    }

    /// Per node, the advection force per unit area (N/m^2) M (u^n(x) - u^n(x_d)) / dt for u and
    /// v (module docs); zero at fixed nodes. Writes `adv_u`, `adv_v` from `nodes.mass`.
    pub fn semi_lagrangian(&mut self, g: &Grid, nodes: &NodeData, (u, v): (&[f64], &[f64]), dt: f64) {
        let (length, width) = (g.length(), g.width());
        let inside = |x: f64, y: f64| (x.clamp(0.0, length), y.clamp(0.0, width));
        for i in 0..=g.nx {
            for j in 0..=g.ny {
                let n = g.node(i, j);
                if nodes.fixed_u[n] && nodes.fixed_v[n] {
                    self.adv_u[n] = 0.0;
                    self.adv_v[n] = 0.0;
                    continue;
                }
                let (x, y) = g.node_xy(i, j);
                let (xm, ym) = inside(x - 0.5 * dt * u[n], y - 0.5 * dt * v[n]);
                let (um, vm) = velocity_at(g, u, v, xm, ym);
                let (xd, yd) = inside(x - dt * um, y - dt * vm);
                let (ud, vd) = velocity_at(g, u, v, xd, yd);
                let k = nodes.mass[n] / dt;
                self.adv_u[n] = if nodes.fixed_u[n] { 0.0 } else { k * (u[n] - ud) };
                self.adv_v[n] = if nodes.fixed_v[n] { 0.0 } else { k * (v[n] - vd) };
            }
        }
    }

    /// The advection force with the momentum the particles carry (`Transport::Particles`):
    /// per node, M (u^n - u_c) / dt, with u_c the mass-weighted velocity of the ice in the node's
    /// cells, sum over its cells of `carried` (h A u, from
    /// [`crate::particle_momentum::momentum_to_cells`]) over the sum of h A. Added to the inertia
    /// term it makes the node's acceleration M (u^{n+1} - u_c) / dt: the momentum the ice brought
    /// into the node's cells is the momentum it starts the step with, so where ice runs into
    /// arrested ice the momentum it brings is what the stress has to stop (Rankine-Hugoniot at a
    /// compaction front), not the velocity of the node's departure point times the node's new,
    /// larger mass. A node with no ice around it keeps u^n (no term). Writes u_c to
    /// `nodes.start_u`, `nodes.start_v` for the particles' update after the solve.
    pub fn carried(&mut self, g: &Grid, nodes: &NodeData, carried: Carried, (u, v): (&[f64], &[f64]), dt: f64) {
        let Carried { fields, mu, mv } = carried;
        for i in 0..=g.nx {
            for j in 0..=g.ny {
                let n = g.node(i, j);
                let hu = g.sum_around(i, j, |c| mu[c]);
                let hv = g.sum_around(i, j, |c| mv[c]);
                let h = g.sum_around(i, j, |c| fields.mean_thickness(c));
                let (uc, vc) = if h > 0.0 { (hu / h, hv / h) } else { (u[n], v[n]) };
                self.start_u[n] = uc;
                self.start_v[n] = vc;
                let k = nodes.mass[n] / dt;
                self.adv_u[n] = if nodes.fixed_u[n] { 0.0 } else { k * (u[n] - uc) };
                self.adv_v[n] = if nodes.fixed_v[n] { 0.0 } else { k * (v[n] - vc) };
            }
        }
    }
}
