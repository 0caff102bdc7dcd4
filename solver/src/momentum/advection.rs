//! The momentum advection terms of App. B, which the paper adds to Zhang & Hibler's scheme
//! "by using velocities from the previous time step".

use super::nodes::NodeData;
use crate::grid::Grid;

/// Momentum advection force per unit area M (u u_x + v u_y) at u^n (App. B), central
/// differences on the node grid (one-sided at the edges); zero at fixed nodes. Writes
/// `nodes.adv_u`, `nodes.adv_v` from `nodes.mass`.
pub fn momentum_advection(g: &Grid, nodes: &mut NodeData, u: &[f64], v: &[f64]) {
    let d = |f: &[f64], i: usize, j: usize, along_x: bool| -> f64 {
        let (lo, hi) = if along_x {
            (g.node(i.saturating_sub(1), j), g.node((i + 1).min(g.nx), j))
        } else {
            (g.node(i, j.saturating_sub(1)), g.node(i, (j + 1).min(g.ny)))
        };
        let span =
            if along_x { (i + 1).min(g.nx) - i.saturating_sub(1) } else { (j + 1).min(g.ny) - j.saturating_sub(1) };
        (f[hi] - f[lo]) / (span as f64 * g.dx)
    };
    for i in 0..=g.nx {
        for j in 0..=g.ny {
            let n = g.node(i, j);
            let (un, vn) = (u[n], v[n]);
            let mass = nodes.mass[n];
            nodes.adv_u[n] =
                if nodes.fixed_u[n] { 0.0 } else { mass * (un * d(u, i, j, true) + vn * d(u, i, j, false)) };
            nodes.adv_v[n] =
                if nodes.fixed_v[n] { 0.0 } else { mass * (un * d(v, i, j, true) + vn * d(v, i, j, false)) };
        }
    }
}
