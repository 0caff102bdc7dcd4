//! Newton's method for one step's momentum equations, an alternative to the Zhang-Hibler
//! pseudo-time loop that converges where lagged viscosities stall (NOTES.md pitfalls; Lemieux
//! et al. 2010 on Newton-type VP solvers).
//!
//! Backward Euler of Eq. 2.1 with p fixed over the step is the minimum of a convex potential
//!   Phi(u) = sum_nodes A_n [ M |u - u^n|^2 / (2 dt) + (M adv^n) . u + (c_w rho_w / 3) |u - U_w|^3
//!            - tau_a . u ] + sum_cells A_c [ psi(Delta_c) - p_c div u + zeta_c min(div u, 0)^2 / 2 ],
//! with psi(D) = p sin(phi) D^2 / (2 f) for D < f and p sin(phi) (D - f/2) above, f the floor
//! max(e0, delta_min), and zeta_c the shock viscosity ([`crate::shock_viscosity`]; its tangent
//! is zeta B_div^T B_div in compressed cells): psi'(D)/D is exactly eta of Eq. 2.6-2.7, and
//! grad Phi is the residual of [`Momentum::residual`]. Each iteration solves the tangent system H d = -grad Phi (u and v
//! together, banded Cholesky: H is symmetric positive definite because M/dt > 0), then
//! backtracks d until Phi decreases enough (Armijo, factor 1e-4), which makes the iteration
//! globally convergent for this convex problem. The plastic tangent eta (I - n n^T) has no
//! stiffness along the flow direction n; that is what lets a rigid zone start to move in one
//! iteration where a lagged eta ~ p sin(phi)/f holds it still.

use crate::linear::banded::BandMatrix;
use crate::momentum::{active_columns, stalled, Momentum, MomentumReport, NotPositiveDefinite, Work};
use crate::rheology::{Gradients, HOURGLASS};
use crate::shock_viscosity;

/// Corner signs as in [`crate::stress_divergence`].
const AX: [f64; 4] = [-1.0, 1.0, -1.0, 1.0];
const AY: [f64; 4] = [-1.0, -1.0, 1.0, 1.0];
const S: [f64; 4] = [1.0, -1.0, -1.0, 1.0];
/// Armijo sufficient-decrease factor and the most halvings of a step.
const ARMIJO: f64 = 1e-4;
const MAX_HALVINGS: u32 = 30;

/// The cell's strain-rate vector e = (u_x - v_y, u_y + v_x, hu, hv), |e| = Delta.
fn strain_vector(g: &Gradients) -> [f64; 4] {
    [g.ux - g.vy, g.uy + g.vx, g.hu, g.hv]
}

/// B: d e / d (u_0..u_3, v_0..v_3) for a square cell of side dx.
pub fn strain_operator(dx: f64) -> [[f64; 8]; 4] {
    let (c, q) = (0.5 / dx, HOURGLASS / dx);
    let mut b = [[0.0; 8]; 4];
    for k in 0..4 {
        b[0][k] = AX[k] * c;
        b[0][4 + k] = -AY[k] * c;
        b[1][k] = AY[k] * c;
        b[1][4 + k] = AX[k] * c;
        b[2][k] = S[k] * q;
        b[3][4 + k] = S[k] * q;
    }
    b
}

/// Solve one node's 2 x 2 system [huu huv; huv hvv] x = b in place (fixed components are 0).
fn solve_node_block(block: &[f64; 3], fixed_u: bool, fixed_v: bool, x: &mut [f64]) {
    let [huu, hvv, huv] = *block;
    match (fixed_u, fixed_v) {
        (true, true) => x.iter_mut().for_each(|v| *v = 0.0),
        (true, false) => (x[0], x[1]) = (0.0, x[1] / hvv),
        (false, true) => (x[0], x[1]) = (x[0] / huu, 0.0),
        (false, false) => {
            let det = huu * hvv - huv * huv;
            (x[0], x[1]) = ((hvv * x[0] - huv * x[1]) / det, (huu * x[1] - huv * x[0]) / det);
        }
    }
}

/// The primal-dual tangent T (4 x 4) of Chan, Golub & Mulet (1999): for a viscous cell
/// (|e| < f) I / f; for a plastic one (I - (w n^T + n w^T) / 2) / |e| with n = e / |e| and w the
/// dual variable, the normalised deviatoric stress (|w| <= 1, = 1 on the yield surface).
/// With w = n this is the primal tangent (I - n n^T) / |e|; with the dual it keeps the
/// stiffness of a cell whose stress direction is known but whose strain rate is near zero.
fn tangent(e: &[f64; 4], w: &[f64; 4], floor: f64) -> [[f64; 4]; 4] {
    let norm = norm4(&e);
    let mut t = [[0.0; 4]; 4];
    if norm < floor {
        for (r, row) in t.iter_mut().enumerate() {
            row[r] = 1.0 / floor;
        }
        return t;
    }
    for r in 0..4 {
        for q in 0..4 {
            let nr = e[r] / norm;
            let nq = e[q] / norm;
            t[r][q] = (f64::from(u8::from(r == q)) - 0.5 * (w[r] * nq + nr * w[q])) / norm;
        }
    }
    t
}

/// The dual update after a step t d: w = e/max(|e|, f) + T B (t d) at the old e, projected
/// onto |w| <= 1 (the yield condition).
#[allow(clippy::too_many_arguments)]
fn update_dual(
    m: &Momentum,
    u: &[f64],
    v: &[f64],
    d: &[f64],
    t: f64,
    b: &[[f64; 8]; 4],
    floor: f64,
    dual: &mut [[f64; 4]],
) {
    let g = m.grid;
    for i in 0..g.nx {
        for j in 0..g.ny {
            let c = g.cell(i, j);
            if m.pressure[c] == 0.0 {
                continue;
            }
            let corners = g.corners(i, j);
            let e = strain_vector(&Gradients::of_cell(g, i, j, u, v));
            let tan = tangent(&e, &dual[c], floor);
            let mut bd = [0.0; 4];
            for k in 0..8 {
                let dk = t * d[2 * corners[k % 4] + k / 4];
                for r in 0..4 {
                    bd[r] += b[r][k] * dk;
                }
            }
            let norm = norm4(&e).max(floor);
            let mut w: [f64; 4] = std::array::from_fn(|r| e[r] / norm + (0..4).map(|q| tan[r][q] * bd[q]).sum::<f64>());
            let wn = norm4(&w);
            if wn > 1.0 {
                w.iter_mut().for_each(|x| *x /= wn);
            }
            dual[c] = w;
        }
    }
}

/// Euclidean norm of a cell's strain-rate (or dual) vector: |e| = Delta.
#[inline]
fn norm4(x: &[f64; 4]) -> f64 {
    (x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3]).sqrt()
}

/// psi of the module docs, per unit p sin(phi).
#[inline]
fn psi(delta: f64, floor: f64) -> f64 {
    if delta < floor {
        0.5 * delta * delta / floor
    } else {
        delta - 0.5 * floor
    }
}

pub fn solve(
    m: &Momentum,
    u: &mut [f64],
    v: &mut [f64],
    eta: &mut [f64],
    work: &mut Work,
) -> Result<MomentumReport, NotPositiveDefinite> {
    let g = m.grid;
    let nd = m.nodes;
    let s = m.settings;
    let nn = g.nodes();
    let stride = g.ny + 1;
    let bw = 2 * (stride + 1) + 1;
    let b = strain_operator(g.dx);
    let bdiv = shock_viscosity::divergence_operator(g.dx);
    let area = g.cell_area();
    let floor = m.rheology.delta_floor;
    let sin_phi = m.rheology.sin_phi;
    let [wx, wy] = m.forcing.water;
    let cr = m.forcing.water_drag;
    let mut report = MomentumReport::default();
    let mut d = vec![0.0; 2 * nn];
    // Only the node columns that touch ice are coupled; the others are 2 x 2 node systems.
    let (lo, hi) = active_columns(g, m.pressure).unwrap_or((0, 0));
    let base = 2 * lo * stride;
    let len = 2 * (hi + 1 - lo) * stride;
    let in_band = |dof: usize| dof >= base && dof < base + len;
    let mut h = BandMatrix::zeros(len, bw);
    let mut node_blocks = vec![[0.0; 3]; nn];
    let fixed = |dof: usize| if dof % 2 == 0 { nd.fixed_u[dof / 2] } else { nd.fixed_v[dof / 2] };

    let mut dual: Vec<[f64; 4]> = (0..g.cells())
        .map(|c| {
            let (i, j) = g.cell_ij(c);
            let e = strain_vector(&Gradients::of_cell(g, i, j, u, v));
            let norm = norm4(&e).max(floor);
            e.map(|x| x / norm)
        })
        .collect();
    let (mut res, mut node) = m.residual(u, v, eta, work);
    report.residual_history.push(res);
    while res >= s.pseudo_tolerance && report.pseudo_iterations < s.max_pseudo_iterations {
        // Tangent: node terms (inertia and the Hessian of the cubic drag potential).
        h.clear();
        for n in 0..nn {
            let (a, mass) = (nd.area[n], nd.mass[n]);
            let (ex, ey) = (u[n] - wx, v[n] - wy);
            let speed = ex.hypot(ey);
            let (mut huu, mut hvv, mut huv) = (a * mass / m.dt, a * mass / m.dt, 0.0);
            if speed > 0.0 {
                huu += a * cr * (speed + ex * ex / speed);
                hvv += a * cr * (speed + ey * ey / speed);
                huv += a * cr * ex * ey / speed;
            }
            node_blocks[n] = [huu, hvv, huv];
            if in_band(2 * n) {
                let r = 2 * n - base;
                h.add(r, r, huu);
                h.add(r + 1, r + 1, hvv);
                if !nd.fixed_u[n] && !nd.fixed_v[n] {
                    h.add(r + 1, r, huv);
                }
            }
        }
        // Cell terms A p sin(phi) B^T T B with the primal-dual tangent T (module docs).
        for i in 0..g.nx {
            for j in 0..g.ny {
                let c = g.cell(i, j);
                let p = m.pressure[c];
                if p == 0.0 {
                    continue;
                }
                let corners = g.corners(i, j);
                let dofs: [usize; 8] = std::array::from_fn(|k| 2 * corners[k % 4] + k / 4);
                let grad = Gradients::of_cell(g, i, j, u, v);
                let e = strain_vector(&grad);
                // Shock viscosity: zeta B_div^T B_div where the cell is compressed.
                let zq = m.shock_viscosity[c];
                let zq = if zq > 0.0 && shock_viscosity::divergence(&grad) < 0.0 { area * zq } else { 0.0 };
                let t = tangent(&e, &dual[c], floor);
                let mut tb = [[0.0; 8]; 4];
                for r in 0..4 {
                    for k in 0..8 {
                        tb[r][k] = (0..4).map(|q| t[r][q] * b[q][k]).sum();
                    }
                }
                let scale = area * p * sin_phi;
                for a in 0..8 {
                    if fixed(dofs[a]) {
                        continue;
                    }
                    for bb in 0..8 {
                        if fixed(dofs[bb]) || dofs[bb] > dofs[a] {
                            continue;
                        }
                        let val: f64 =
                            scale * (0..4).map(|r| b[r][a] * tb[r][bb]).sum::<f64>() + zq * bdiv[a] * bdiv[bb];
                        if val != 0.0 {
                            h.add(dofs[a] - base, dofs[bb] - base, val);
                        }
                    }
                }
            }
        }
        for dof in base..base + len {
            if fixed(dof) {
                h.set_identity_row(dof - base);
                h.clear_column(dof - base);
            }
        }
        h.factor_with(s.factorisation).map_err(|r| NotPositiveDefinite { node: (r + base) / 2 })?;
        for n in 0..nn {
            d[2 * n] = -work.ru[n];
            d[2 * n + 1] = -work.rv[n];
            if !in_band(2 * n) {
                solve_node_block(&node_blocks[n], nd.fixed_u[n], nd.fixed_v[n], &mut d[2 * n..2 * n + 2]);
            }
        }
        h.solve_in_place(&mut d[base..base + len]);
        report.linear_solves += 1;

        // Line search on Phi along d.
        let slope: f64 = (0..nn).map(|n| work.ru[n] * d[2 * n] + work.rv[n] * d[2 * n + 1]).sum();
        let mut step = 1.0;
        let mut accepted = false;
        if slope < 0.0 {
            for _ in 0..=MAX_HALVINGS {
                if potential_change(m, u, v, &d, step, &b, floor, sin_phi) <= ARMIJO * step * slope {
                    accepted = true;
                    break;
                }
                step *= 0.5;
            }
        }
        if !accepted {
            report.line_search_failures += 1;
            step = 1.0;
        }
        update_dual(m, u, v, &d, step, &b, floor, &mut dual);
        for n in 0..nn {
            u[n] += step * d[2 * n];
            v[n] += step * d[2 * n + 1];
        }
        report.pseudo_iterations += 1;
        (res, node) = m.residual(u, v, eta, work);
        report.residual_history.push(res);
        if !res.is_finite() || stalled(&report.residual_history) {
            break;
        }
    }
    report.finish(res, node, s);
    Ok(report)
}

/// Phi(u + t d) - Phi(u) for d interleaved (u, v) per node, summed term by term so that a small change is not lost to the
/// round-off of the large totals.
#[allow(clippy::too_many_arguments)]
pub fn potential_change(
    m: &Momentum,
    u: &[f64],
    v: &[f64],
    d: &[f64],
    t: f64,
    b: &[[f64; 8]; 4],
    floor: f64,
    sin_phi: f64,
) -> f64 {
    let g = m.grid;
    let nd = m.nodes;
    let [wx, wy] = m.forcing.water;
    let [ax, ay] = m.forcing.air_stress.unwrap_or([0.0; 2]);
    let cr = m.forcing.water_drag;
    let mut total = 0.0;
    for n in 0..g.nodes() {
        let (du, dv) = (t * d[2 * n], t * d[2 * n + 1]);
        if du == 0.0 && dv == 0.0 {
            continue;
        }
        let (a, mass) = (nd.area[n], nd.mass[n]);
        let inertia =
            mass / (2.0 * m.dt) * (du * (2.0 * (u[n] - m.u_old[n]) + du) + dv * (2.0 * (v[n] - m.v_old[n]) + dv));
        let (ex, ey) = (u[n] - wx, v[n] - wy);
        let (s0, s1) = (ex.hypot(ey), (ex + du).hypot(ey + dv));
        let drag = cr / 3.0 * (s1 - s0) * (s1 * s1 + s1 * s0 + s0 * s0);
        total += a * (inertia + nd.adv_u[n] * du + nd.adv_v[n] * dv + drag - ax * du - ay * dv);
    }
    let area = g.cell_area();
    for i in 0..g.nx {
        for j in 0..g.ny {
            let c = g.cell(i, j);
            let p = m.pressure[c];
            if p == 0.0 {
                continue;
            }
            let corners = g.corners(i, j);
            let grad = Gradients::of_cell(g, i, j, u, v);
            let e = strain_vector(&grad);
            let mut ed = [0.0; 4];
            let mut div = 0.0;
            for k in 0..8 {
                let dk = t * d[2 * corners[k % 4] + k / 4];
                if dk == 0.0 {
                    continue;
                }
                for r in 0..4 {
                    ed[r] += b[r][k] * dk;
                }
                div += dk * if k < 4 { AX[k] } else { AY[k - 4] } * 0.5 / g.dx;
            }
            let e1 = [e[0] + ed[0], e[1] + ed[1], e[2] + ed[2], e[3] + ed[3]];
            total += area * (p * sin_phi * (psi(norm4(&e1), floor) - psi(norm4(&e), floor)) - p * div);
            let zq = m.shock_viscosity[c];
            if zq > 0.0 {
                let d0 = shock_viscosity::divergence(&grad);
                total += area * 0.5 * zq * ((d0 + div).min(0.0).powi(2) - d0.min(0.0).powi(2));
            }
        }
    }
    total
}
