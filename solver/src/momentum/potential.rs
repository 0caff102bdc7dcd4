//! The step's convex potential, whose gradient is the residual of [`super::Momentum::residual`]
//! and whose minimum is the backward-Euler solution of Eq. 2.1 with p fixed over the step:
//!   Phi(u) = sum_nodes A_n [ M |u - u^n|^2 / (2 dt) + (M adv^n) . u + (c_w rho_w / 3) |u - U_w|^3
//!            - tau_a . u ] + sum_cells A_c [ psi(Delta_c) + p_c tau Delta_c^2 / 2 - p_c div u
//!            + zeta_c min(div u, 0)^2 / 2 ],
//! with psi(D) = p sin(phi) D^2 / (2 f) for D < f and p sin(phi) (D - f/2) above, f the floor
//! max(e0, delta_min): psi'(D)/D is exactly eta of Eq. 2.6-2.7; tau is the relaxation time of
//! [`crate::rheology`] (0 in the paper's law), whose term gives the p tau of eta; zeta_c is the
//! shock viscosity ([`crate::shock_viscosity`]; its tangent in [`super::newton`] is
//! zeta B_div^T B_div in compressed cells).

use rayon::prelude::*;

use super::problem::Momentum;
use crate::strain::{norm4, Gradients, AX, AY};

/// psi of the module docs, per unit p sin(phi).
#[inline]
pub fn psi(delta: f64, floor: f64) -> f64 {
    if delta < floor {
        0.5 * delta * delta / floor
    } else {
        delta - 0.5 * floor
    }
}

/// The node terms of Phi (inertia, advection, water and air drag) at u + t d less at u, for
/// d with `dpn` dofs a node (u and v first).
pub fn node_change(m: &Momentum, u: &[f64], v: &[f64], d: &[f64], dpn: usize, t: f64) -> f64 {
    let nd = m.nodes;
    let [wx, wy] = m.forcing.water;
    let [ax, ay] = m.forcing.air_stress.unwrap_or([0.0; 2]);
    let cr = m.forcing.water_drag;
    let mut total = 0.0;
    for n in 0..m.grid.nodes() {
        let (du, dv) = (t * d[dpn * n], t * d[dpn * n + 1]);
        if du == 0.0 && dv == 0.0 {
            continue;
        }
        let (a, mass) = (nd.area[n], nd.mass[n]);
        let inertia =
            mass / (2.0 * m.dt) * (du * (2.0 * (u[n] - m.u_old[n]) + du) + dv * (2.0 * (v[n] - m.v_old[n]) + dv));
        let (ex, ey) = (u[n] - wx, v[n] - wy);
        let (s0, s1) = (ex.hypot(ey), (ex + du).hypot(ey + dv));
        let drag = cr / 3.0 * (s1 - s0) * (s1 * s1 + s1 * s0 + s0 * s0);
        total += a * (inertia + m.advection.adv_u[n] * du + m.advection.adv_v[n] * dv + drag - ax * du - ay * dv);
    }
    total
}

/// Cells per parallel task of [`potential_change`]: a fixed chunking, so that the partial sums
/// and the order they are added in do not depend on the thread count.
const CELL_CHUNK: usize = 256;

/// Phi(u + t d) - Phi(u) for d interleaved (u, v) per node, summed term by term so that a small
/// change is not lost to the round-off of the large totals. `b` is
/// [`crate::strain::strain_operator`] of the grid. The cell terms are summed in parallel over
/// fixed chunks of cells (rayon), each chunk in cell order, and the chunks' sums added in
/// chunk order after the node terms: the same bits for any thread count.
pub fn potential_change(m: &Momentum, u: &[f64], v: &[f64], d: &[f64], t: f64, b: &[[f64; 8]; 4]) -> f64 {
    let g = m.grid;
    let (floor, sin_phi) = (m.rheology.delta_floor, m.rheology.sin_phi);
    let chunks: Vec<f64> = (0..g.cells().div_ceil(CELL_CHUNK))
        .into_par_iter()
        .map(|chunk| {
            let mut sum = 0.0;
            for c in chunk * CELL_CHUNK..((chunk + 1) * CELL_CHUNK).min(g.cells()) {
                let p = m.pressure[c];
                if p == 0.0 {
                    continue;
                }
                let (i, j) = g.cell_ij(c);
                let corners = g.corners(i, j);
                let grad = Gradients::of_cell(g, i, j, u, v);
                let e = grad.vector();
                let (e1, div) = trial_strain(&e, b, &corners, d, 2, t, g.dx);
                let (n1, n0) = (norm4(&e1), norm4(&e));
                let plastic = p * sin_phi * (psi(n1, floor) - psi(n0, floor));
                add_cell_change(m, c, &grad, [n0, n1], div, plastic, &mut sum);
            }
            sum
        })
        .collect();
    chunks.into_iter().fold(node_change(m, u, v, d, 2, t), |total, sum| total + sum)
}

/// The strain rates e + t B d of a cell whose rates at u are `e`, and the divergence of t d, for
/// d with `dpn` dofs a node (u and v first).
pub fn trial_strain(
    e: &[f64; 4],
    b: &[[f64; 8]; 4],
    corners: &[usize; 4],
    d: &[f64],
    dpn: usize,
    t: f64,
    dx: f64,
) -> ([f64; 4], f64) {
    let mut ed = [0.0; 4];
    let mut div = 0.0;
    for k in 0..8 {
        let dk = t * d[dpn * corners[k % 4] + k / 4];
        if dk == 0.0 {
            continue;
        }
        for r in 0..4 {
            ed[r] += b[r][k] * dk;
        }
        div += dk * if k < 4 { AX[k] } else { AY[k - 4] } * 0.5 / dx;
    }
    ([e[0] + ed[0], e[1] + ed[1], e[2] + ed[2], e[3] + ed[3]], div)
}

/// The change of cell c's terms of Phi: `plastic` (the change of its rate-independent part),
/// the relaxation time's, the pressure's and the shock viscosity's, for |e| going from
/// `norms[0]` to `norms[1]` and the divergence changing by `div`; `grad` the rates at u. Added
/// to `total` in two sums (the shock term apart), as the potential's terms are summed.
pub fn add_cell_change(
    m: &Momentum,
    c: usize,
    grad: &Gradients,
    norms: [f64; 2],
    div: f64,
    plastic: f64,
    total: &mut f64,
) {
    let area = m.grid.cell_area();
    let p = m.pressure[c];
    let tau = m.rheology.relaxation_time;
    let [n0, n1] = norms;
    let rate = if tau > 0.0 { 0.5 * tau * (n1 - n0) * (n1 + n0) } else { 0.0 };
    *total += area * (plastic + p * rate - p * div);
    let zq = m.shock_viscosity[c];
    if zq > 0.0 {
        let d0 = crate::shock_viscosity::divergence(grad);
        *total += area * 0.5 * zq * ((d0 + div).min(0.0).powi(2) - d0.min(0.0).powi(2));
    }
}
