//! Momentum carried by the particles (`solver.momentum_transport = "particles"`): the velocity
//! of the ice arrives at a node with the ice's mass, so the transport conserves momentum.
//!
//! Why: with the paper's grid-side advection terms (App. B; [`crate::momentum_advection`])
//! the inertia of a node is M^{n+1} (u^{n+1} - u^n(x_d)) / dt, the node's new mass times the
//! change of the velocity field at its departure point. Where moving ice runs into ice at
//! rest (the compaction front of a jam) the node behind the front is at rest, u^n(x_d) = 0,
//! while its mass grows by the ice that arrived at the drift speed: that momentum vanishes
//! without a stress to stop it, and the front's stress falls short of the jump condition
//! sigma_1 - sigma_0 = rho_i h A0 V (V + U_s) (harness `jam`). Carried on the particles, the
//! momentum that arrives is the momentum that the stress has to stop.
//!
//! The maps (PIC's momentum transfer, Harlow 1964; FLIP's update of the particle velocity by
//! the grid's increment, Brackbill & Ruppel 1986; as in the material point method, Sulsky,
//! Chen & Schreyer 1994):
//! - particles to nodes: the node velocity the step starts from is the mass-weighted particle
//!   velocity, u_c = sum_p S_ip m_p u_p / sum_p S_ip m_p, with S_ip the weight by which
//!   particle p's mass reaches node i: the tent weight of Eq. A.6 onto the cell centres, then
//!   a quarter of each cell to each of its nodes (the node mass of section 2.3 is the mean of
//!   its cells' h A);
//! - nodes to particles: the transpose of the same weights (cell velocity the mean of its four
//!   nodes, then the tent weight at the particle), so that sum_p m_p Delta u_p = sum_i M_i
//!   Delta u_i exactly: neither map creates or destroys momentum.
//!
//! The particle keeps its velocity and adds the grid's increment u^{n+1} - u_c (FLIP), blended
//! with a fraction `1 - flip` of the grid velocity itself (PIC): pure PIC smooths the velocity
//! by the two maps every step (from the variances of the two kernels, a diffusivity of about
//! 5 dx^2 / (6 dt) per axis: 80 m^2/s on 10 m cells at dt = 1 s, against |u| dx / 2 = 2.5 m^2/s
//! for the semi-Lagrangian form), pure FLIP keeps velocity noise the grid cannot see.
//!
//! On the one-dimensional jam it brings the loose ice's wall force closer to the exact jam; in
//! 2-D it raises the force without changing its grid dependence, so it is an option, not the
//! default (measurements: the book's page on the exact one-dimensional jam).

use crate::grid::Grid;
use crate::particles::Particles;
use crate::weights;

/// Per cell, sum over particles of w V_p u_p / (dx dy) (m^2/s) with the weights of Eq. A.6:
/// the cell's share of h A u.
pub fn momentum_to_cells(grid: &Grid, p: &Particles, mu: &mut [f64], mv: &mut [f64]) {
    mu.iter_mut().for_each(|v| *v = 0.0);
    mv.iter_mut().for_each(|v| *v = 0.0);
    let inv = 1.0 / grid.cell_area();
    for n in 0..p.len() {
        let (i, j, w) = weights::bilinear(p.x[n], p.y[n], grid.dx, 0.5 * grid.dx, grid.nx, grid.ny);
        let (qu, qv) = (p.volume[n] * p.u[n] * inv, p.volume[n] * p.v[n] * inv);
        for (k, wk) in w.iter().enumerate() {
            let c = grid.cell(i + (k & 1), j + (k >> 1));
            mu[c] += wk * qu;
            mv[c] += wk * qv;
        }
    }
}

/// Cell-centre values, the mean of each cell's four nodes.
fn node_mean_per_cell(grid: &Grid, f: &[f64], out: &mut [f64]) {
    for i in 0..grid.nx {
        for j in 0..grid.ny {
            let n = [grid.node(i, j), grid.node(i + 1, j), grid.node(i, j + 1), grid.node(i + 1, j + 1)];
            out[grid.cell(i, j)] = 0.25 * (f[n[0]] + f[n[1]] + f[n[2]] + f[n[3]]);
        }
    }
}

/// After the solve: each particle adds the grid's increment `u - start` at its position (the
/// transpose of the mass map, module docs), blended with the grid velocity by `flip`.
pub fn update_particle_velocities(
    grid: &Grid,
    p: &mut Particles,
    (u, v): (&[f64], &[f64]),
    (start_u, start_v): (&[f64], &[f64]),
    flip: f64,
) {
    let du: Vec<f64> = u.iter().zip(start_u).map(|(a, b)| a - b).collect();
    let dv: Vec<f64> = v.iter().zip(start_v).map(|(a, b)| a - b).collect();
    let mut cells =
        [vec![0.0; grid.cells()], vec![0.0; grid.cells()], vec![0.0; grid.cells()], vec![0.0; grid.cells()]];
    node_mean_per_cell(grid, &du, &mut cells[0]);
    node_mean_per_cell(grid, &dv, &mut cells[1]);
    node_mean_per_cell(grid, u, &mut cells[2]);
    node_mean_per_cell(grid, v, &mut cells[3]);
    for n in 0..p.len() {
        let (i, j, w) = weights::bilinear(p.x[n], p.y[n], grid.dx, 0.5 * grid.dx, grid.nx, grid.ny);
        let mut s = [0.0; 4];
        for (k, wk) in w.iter().enumerate() {
            let c = grid.cell(i + (k & 1), j + (k >> 1));
            for (q, cell) in s.iter_mut().zip(&cells) {
                *q += wk * cell[c];
            }
        }
        p.u[n] = flip * (p.u[n] + s[0]) + (1.0 - flip) * s[2];
        p.v[n] = flip * (p.v[n] + s[1]) + (1.0 - flip) * s[3];
    }
}
