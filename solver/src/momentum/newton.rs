//! Newton's method for one step's momentum equations, the default beside the Zhang-Hibler
//! pseudo-time loop: it converges where lagged viscosities stall (Lemieux et al. 2010 on
//! Newton-type viscous-plastic solvers).
//!
//! Backward Euler of Eq. 2.1 with p fixed over the step is the minimum of the convex potential
//! of [`super::potential`]. Each iteration solves the tangent system H d = -grad Phi (u and v
//! together, by the linear solver the settings name: H is symmetric positive definite because
//! M/dt > 0), then backtracks d until Phi decreases enough (Armijo, factor 1e-4), which makes
//! the iteration globally convergent for this convex problem. The plastic tangent
//! eta (I - n n^T) has no stiffness along the flow direction n; that is what lets a rigid zone
//! start to move in one iteration where a lagged eta ~ p sin(phi)/f holds it still.

use rayon::prelude::*;

use super::iteration::NonlinearIteration;
use super::potential::potential_change;
use super::problem::Momentum;
use super::report::MomentumReport;
use super::work::Work;
use crate::linear::{LinearError, SymmetricSystem};
use crate::shock_viscosity;
use crate::strain::{norm4, strain_operator, Gradients};

/// Armijo sufficient-decrease factor (Nocedal & Wright 2006, Eq. 3.4; 1e-4 is their
/// suggested value) and the most halvings of a step.
pub const ARMIJO: f64 = 1e-4;
const MAX_HALVINGS: u32 = 30;
/// Cells per parallel task of the tangent's assembly (a fixed chunking; each cell's block is
/// its own, so the chunk sets only the grain).
const CELL_CHUNK: usize = 256;

/// The local dof pairs (a, b) of a cell with global dof b <= dof a: the lower triangle of its
/// 8 x 8 block, each global entry once. Local dof k is component k / 4 of corner k % 4 of
/// [`crate::grid::Grid::corners`], whose node numbers rank (0,0) < (0,1) < (1,0) < (1,1), i.e.
/// corner k % 4 has rank [0, 2, 1, 3][k % 4], the same in every cell; global dofs interleave
/// (u, v) per node. Taken once at compile time so that the assembly does not compare global
/// dofs per pair (a cell touches each of its entries once, so the order of the pairs does not
/// change a bit of the sum over cells).
const LOWER_PAIRS: [(usize, usize); 36] = lower_pairs();

const fn lower_pairs() -> [(usize, usize); 36] {
    const RANK: [usize; 4] = [0, 2, 1, 3];
    let mut pairs = [(0, 0); 36];
    let (mut a, mut n) = (0, 0);
    while a < 8 {
        let mut b = 0;
        while b < 8 {
            if 2 * RANK[b % 4] + b / 4 <= 2 * RANK[a % 4] + a / 4 {
                pairs[n] = (a, b);
                n += 1;
            }
            b += 1;
        }
        a += 1;
    }
    assert!(n == 36, "8 dofs have 36 lower pairs");
    pairs
}

/// A dual with |w| below 1 - INSIDE_MARGIN is strictly inside the yield surface (the
/// projection in [`update_dual`] leaves |w| = 1 to a few roundings).
const INSIDE_MARGIN: f64 = 1e-12;

/// Newton's state over one step: the dual variable of every cell and the search direction.
pub struct Newton {
    /// Strain-rate and divergence operators of a cell.
    ops: CellOperators,
    /// The dual variable w per cell, the normalised deviatoric stress (see [`tangent`]).
    dual: Vec<[f64; 4]>,
    /// The Newton direction, interleaved (u, v) per node.
    d: Vec<f64>,
    /// Each cell's block of the tangent (None without pressure), before it is added in.
    blocks: Vec<Option<[f64; 36]>>,
}

impl Newton {
    /// Start from (u, v): the dual variable of each cell is its strain-rate direction.
    pub fn new(m: &Momentum, u: &[f64], v: &[f64]) -> Newton {
        let g = m.grid;
        let floor = m.rheology.delta_floor;
        let dual = (0..g.cells())
            .map(|c| {
                let (i, j) = g.cell_ij(c);
                let e = Gradients::of_cell(g, i, j, u, v).vector();
                let norm = norm4(&e).max(floor);
                e.map(|x| x / norm)
            })
            .collect();
        Newton { ops: CellOperators::new(g.dx), dual, d: vec![0.0; 2 * g.nodes()], blocks: Vec::new() }
    }
}

impl NonlinearIteration for Newton {
    fn next_iter(
        &mut self,
        m: &Momentum,
        u: &mut [f64],
        v: &mut [f64],
        work: &mut Work,
        report: &mut MomentumReport,
    ) -> Result<(), LinearError> {
        let g = m.grid;
        let nd = m.nodes;
        let nn = g.nodes();
        let b = &self.ops.b;
        let area = g.cell_area();
        let floor = m.rheology.delta_floor;
        let sin_phi = m.rheology.sin_phi;
        let fixed = |dof: usize| if dof % 2 == 0 { nd.fixed_u[dof / 2] } else { nd.fixed_v[dof / 2] };
        // The relaxation time's p tau |e|^2 / 2 adds p tau I to a cell's tangent, here in units of
        // p sin(phi).
        let rate_tangent = m.rheology.relaxation_time / sin_phi;

        let mut h = work.take_system(2);
        h.clear();
        add_node_terms(m, u, v, &mut h);
        // Cell terms A p sin(phi) B^T T B with the primal-dual tangent T: each cell's block in
        // parallel (rayon, fixed chunks of cells, disjoint outputs), then gathered into the
        // tangent's rows in cell order ([`SymmetricSystem::add_cell_blocks`]), so each entry
        // sums the same terms in the same order whatever the thread count.
        let dual = &self.dual;
        let ops = &self.ops;
        self.blocks.resize(g.cells(), None);
        self.blocks.par_chunks_mut(CELL_CHUNK).enumerate().for_each(|(chunk, blocks)| {
            for (k, block) in blocks.iter_mut().enumerate() {
                let c = chunk * CELL_CHUNK + k;
                let p = m.pressure[c];
                if p == 0.0 {
                    *block = None;
                    continue;
                }
                let (i, j) = g.cell_ij(c);
                let corners = g.corners(i, j);
                let dofs: [usize; 8] = std::array::from_fn(|k| 2 * corners[k % 4] + k / 4);
                let grad = Gradients::of_cell(g, i, j, u, v);
                let e = grad.vector();
                // Shock viscosity: zeta B_div^T B_div where the cell is compressed.
                let zq = m.shock_viscosity[c];
                let zq = if zq > 0.0 && shock_viscosity::divergence(&grad) < 0.0 { area * zq } else { 0.0 };
                let mut t = tangent(&e, &dual[c], floor);
                for (r, row) in t.iter_mut().enumerate() {
                    row[r] += rate_tangent;
                }
                *block = Some(cell_block(ops, &t, area * p * sin_phi, zq, |k| !fixed(dofs[k])));
            }
        });
        h.add_cell_blocks(&self.blocks, &LOWER_PAIRS);
        for n in 0..nn {
            h.rhs[2 * n] = -work.ru[n];
            h.rhs[2 * n + 1] = -work.rv[n];
            h.fixed[2 * n] = nd.fixed_u[n];
            h.fixed[2 * n + 1] = nd.fixed_v[n];
        }
        work.solve_tangent(m.settings, h, &mut self.d)?;
        report.linear_solves += 1;
        let d = &self.d;

        // Line search on Phi along d.
        let slope: f64 = (0..nn).map(|n| work.ru[n] * d[2 * n] + work.rv[n] * d[2 * n + 1]).sum();
        let mut step = 1.0;
        let mut accepted = false;
        if slope < 0.0 {
            for halvings in 0..=MAX_HALVINGS {
                if potential_change(m, u, v, d, step, b) <= ARMIJO * step * slope {
                    accepted = true;
                    report.line_search_halvings += halvings;
                    break;
                }
                step *= 0.5;
            }
        }
        if !accepted {
            report.line_search_failures += 1;
            step = 1.0;
        }
        // The dual takes the whole Newton step whatever the line search did to the primal one
        // (the primal and dual step lengths of Chan, Golub & Mulet are separate): damped by a
        // short step t, w = (1 - t) n + t w_Newton drifts back to the yield surface, and a cell
        // on its way to rigid then looks nearly plastic to the next tangent, which overshoots
        // it (the backtracking then halved the step once more each iteration).
        update_dual(m, (&*u, &*v), d, 1.0, b, floor, &mut self.dual);
        for n in 0..nn {
            u[n] += step * d[2 * n];
            v[n] += step * d[2 * n + 1];
        }
        Ok(())
    }
}

/// The node terms of the tangent of a system with `h.dofs_per_node` (2 or 3) dofs a node, u
/// and v first: inertia and the Hessian of the cubic drag potential.
pub(super) fn add_node_terms(m: &Momentum, u: &[f64], v: &[f64], h: &mut SymmetricSystem) {
    let nd = m.nodes;
    let dpn = h.dofs_per_node;
    let [wx, wy] = m.forcing.water;
    let cr = m.forcing.water_drag;
    for n in 0..m.grid.nodes() {
        let (a, mass) = (nd.area[n], nd.mass[n]);
        let (ex, ey) = (u[n] - wx, v[n] - wy);
        let speed = ex.hypot(ey);
        let (mut huu, mut hvv, mut huv) = (a * mass / m.dt, a * mass / m.dt, 0.0);
        if speed > 0.0 {
            huu += a * cr * (speed + ex * ex / speed);
            hvv += a * cr * (speed + ey * ey / speed);
            huv += a * cr * ex * ey / speed;
        }
        h.add(dpn * n, dpn * n, huu);
        h.add(dpn * n + 1, dpn * n + 1, hvv);
        if !nd.fixed_u[n] && !nd.fixed_v[n] {
            h.add_symmetric(dpn * n + 1, dpn * n, huv);
        }
    }
}

/// A cell's operators on its 8 local velocity dofs: the strain rates B
/// ([`strain_operator`]) and the divergence ([`shock_viscosity::divergence_operator`]).
pub(super) struct CellOperators {
    pub b: [[f64; 8]; 4],
    pub bdiv: [f64; 8],
}

impl CellOperators {
    pub fn new(dx: f64) -> CellOperators {
        CellOperators { b: strain_operator(dx), bdiv: shock_viscosity::divergence_operator(dx) }
    }
}

/// A cell's velocity block of the tangent, `scale` B^T T B + zq B_div^T B_div (zq the area
/// times the shock viscosity where it acts, else 0), over the pairs of free local dofs.
pub(super) fn add_cell_block(
    h: &mut SymmetricSystem,
    corners: &[usize; 4],
    ops: &CellOperators,
    t: &[[f64; 4]; 4],
    scale: f64,
    zq: f64,
    free: impl Fn(usize) -> bool,
) {
    add_block(h, corners, &cell_block(ops, t, scale, zq, free));
}

/// The values of [`add_cell_block`]'s block, one per pair of [`LOWER_PAIRS`] (0 where a dof of
/// the pair is not free).
fn cell_block(ops: &CellOperators, t: &[[f64; 4]; 4], scale: f64, zq: f64, free: impl Fn(usize) -> bool) -> [f64; 36] {
    let (b, bdiv) = (&ops.b, &ops.bdiv);
    let mut tb = [[0.0; 8]; 4];
    for r in 0..4 {
        for k in 0..8 {
            tb[r][k] = (0..4).map(|q| t[r][q] * b[q][k]).sum();
        }
    }
    let free: [bool; 8] = std::array::from_fn(free);
    let mut block = [0.0; 36];
    for (value, &(a, bb)) in block.iter_mut().zip(&LOWER_PAIRS) {
        if free[a] && free[bb] {
            *value = scale * (0..4).map(|r| b[r][a] * tb[r][bb]).sum::<f64>() + zq * bdiv[a] * bdiv[bb];
        }
    }
    block
}

/// Add a cell's block (from [`cell_block`]) into the tangent, skipping zeros.
fn add_block(h: &mut SymmetricSystem, corners: &[usize; 4], block: &[f64; 36]) {
    for (&value, &(a, bb)) in block.iter().zip(&LOWER_PAIRS) {
        if value != 0.0 {
            h.add_cell_pair(corners, a, bb, value);
        }
    }
}

/// The primal-dual tangent T (4 x 4) of Chan, Golub & Mulet (1999): for a viscous cell
/// (|e| < f) I / f; for a plastic one (I - (w n^T + n w^T) / 2) / |e| with n = e / |e| and w the
/// dual variable, the normalised deviatoric stress (|w| <= 1, = 1 on the yield surface).
/// With w = n this is the primal tangent (I - n n^T) / |e|; with the dual it keeps the
/// stiffness of a cell whose stress direction is known but whose strain rate is near zero.
///
/// A plastic cell whose dual is strictly inside the yield surface (|w| < 1) is one the last
/// step found below yield, i.e. on its way to rigid, where its strain rate is e* = f w (the
/// stress w on the viscous branch). For it T is the symmetric secant
/// (I - s s^T / |s|^2) / |e| + y y^T / (y . s) with s = e - f w and y = n - w, so that
/// T s = y: the linear model's stress n - T s at e* is exactly w, and a cell whose dual has
/// settled reaches the viscous branch in one step. The symmetrised CGM tangent gives
/// n - T s = (w + (w . n) n) / 2 there (for f << |e|), short of w unless w is parallel to n, so
/// such a cell's strain rate fell by only a small factor an iteration while the residual
/// stalled (the probed step: the book's Performance page, "Newton iterations"). T is positive semidefinite:
/// y . s = |e| (1 - n.w) - f (n.w - |w|^2) >= f |n - w|^2 >= 0 for |e| >= f, |w| <= 1.
fn tangent(e: &[f64; 4], w: &[f64; 4], floor: f64) -> [[f64; 4]; 4] {
    let norm = norm4(e);
    let mut t = [[0.0; 4]; 4];
    if norm < floor {
        for (r, row) in t.iter_mut().enumerate() {
            row[r] = 1.0 / floor;
        }
        return t;
    }
    if norm4(w) < 1.0 - INSIDE_MARGIN {
        let n: [f64; 4] = e.map(|x| x / norm);
        let s: [f64; 4] = std::array::from_fn(|r| e[r] - floor * w[r]);
        let y: [f64; 4] = std::array::from_fn(|r| n[r] - w[r]);
        let s_norm = norm4(&s);
        let ys: f64 = (0..4).map(|r| y[r] * s[r]).sum();
        for r in 0..4 {
            for q in 0..4 {
                t[r][q] = (f64::from(u8::from(r == q)) - s[r] * s[q] / (s_norm * s_norm)) / norm;
                if ys > 0.0 {
                    t[r][q] += y[r] * y[q] / ys;
                }
            }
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
/// onto |w| <= 1 (the yield condition). [`Newton`] calls it with t = 1, the full Newton step.
fn update_dual(
    m: &Momentum,
    (u, v): (&[f64], &[f64]),
    d: &[f64],
    t: f64,
    b: &[[f64; 8]; 4],
    floor: f64,
    dual: &mut [[f64; 4]],
) {
    let g = m.grid;
    // Each cell's dual is its own: updated in parallel over fixed chunks of cells.
    dual.par_chunks_mut(CELL_CHUNK).enumerate().for_each(|(chunk, duals)| {
        for (k, dual) in duals.iter_mut().enumerate() {
            let c = chunk * CELL_CHUNK + k;
            if m.pressure[c] == 0.0 {
                continue;
            }
            let (i, j) = g.cell_ij(c);
            let corners = g.corners(i, j);
            let e = Gradients::of_cell(g, i, j, u, v).vector();
            let tan = tangent(&e, dual, floor);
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
            *dual = w;
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn apply(t: &[[f64; 4]; 4], x: &[f64; 4]) -> [f64; 4] {
        std::array::from_fn(|r| (0..4).map(|q| t[r][q] * x[q]).sum())
    }

    /// Strain rates and duals of plastic cells (|e| >= f): strictly inside the yield surface,
    /// at several angles to n, and near the rigid limit |e| ~ f.
    fn inside_cases() -> Vec<([f64; 4], [f64; 4], f64)> {
        let f = 1e-10;
        let mut cases = Vec::new();
        for (k, scale) in [1e-3, 1e-6, 3e-10, 1.0000001e-10].into_iter().enumerate() {
            let e = [scale * 0.6, -scale * 0.3, scale * 0.2 * k as f64, scale * 0.7];
            for w in [[0.5, 0.1, -0.2, 0.3], [-0.9, 0.0, 0.3, 0.1], [0.0, 0.0, 0.0, 0.0], [0.3, -0.15, 0.1, 0.35]] {
                cases.push((e, w, f));
            }
        }
        cases
    }

    /// For a dual inside the yield surface the tangent is the secant to the viscous branch:
    /// T s = y with s = e - f w and y = n - w, so the linear model's normalised stress at
    /// e* = f w is w. Tolerance: the entries are ~1/|e| and y ~ 1, so 1e-12 of |y| covers the
    /// rounding of 16-term sums.
    #[test]
    fn an_inside_dual_gets_the_secant_to_the_viscous_branch() {
        for (e, w, f) in inside_cases() {
            let t = tangent(&e, &w, f);
            let norm = norm4(&e);
            let s: [f64; 4] = std::array::from_fn(|r| e[r] - f * w[r]);
            let y: [f64; 4] = std::array::from_fn(|r| e[r] / norm - w[r]);
            let ts = apply(&t, &s);
            let err = (0..4).map(|r| (ts[r] - y[r]).abs()).fold(0.0, f64::max);
            assert!(err <= 1e-12 * norm4(&y).max(1e-300), "T s - y = {err:e} for e {e:?}, w {w:?}");
        }
    }

    /// The secant tangent is symmetric and positive semidefinite (so the Newton matrix, with
    /// M/dt > 0 on its diagonal, stays positive definite for the Cholesky solves): x^T T x >= 0
    /// for the unit vectors, their pairwise sums and differences, and s, to round-off.
    #[test]
    fn the_secant_tangent_is_symmetric_and_positive_semidefinite() {
        for (e, w, f) in inside_cases() {
            let t = tangent(&e, &w, f);
            let scale = 1.0 / norm4(&e);
            for r in 0..4 {
                for q in 0..4 {
                    assert_eq!(t[r][q].to_bits(), t[q][r].to_bits(), "T[{r}][{q}] for e {e:?}");
                }
            }
            let mut probes: Vec<[f64; 4]> = Vec::new();
            for a in 0..4 {
                probes.push(std::array::from_fn(|r| f64::from(u8::from(r == a))));
                for b in a + 1..4 {
                    for sign in [1.0, -1.0] {
                        probes.push(std::array::from_fn(|r| {
                            f64::from(u8::from(r == a)) + sign * f64::from(u8::from(r == b))
                        }));
                    }
                }
            }
            probes.push(std::array::from_fn(|r| e[r] - f * w[r]));
            for x in probes {
                let xtx: f64 = (0..4).map(|r| x[r] * apply(&t, &x)[r]).sum();
                let size = norm4(&x).powi(2) * scale;
                assert!(xtx >= -1e-12 * size, "x^T T x = {xtx:e} for x {x:?}, e {e:?}, w {w:?}");
            }
        }
    }

    /// The fixed pair table is, in every cell of a grid (the narrowest, ny = 1, included), the
    /// set of local pairs whose global dofs satisfy b <= a, each once.
    #[test]
    fn the_lower_pairs_are_each_cells_lower_triangle() {
        for (nx, ny) in [(1, 1), (3, 1), (4, 5)] {
            let g = crate::grid::Grid::new(nx, ny, 10.0);
            for i in 0..nx {
                for j in 0..ny {
                    let corners = g.corners(i, j);
                    let dof = |k: usize| 2 * corners[k % 4] + k / 4;
                    let mut expected: Vec<(usize, usize)> =
                        (0..8).flat_map(|a| (0..8).map(move |b| (a, b))).filter(|&(a, b)| dof(b) <= dof(a)).collect();
                    let mut table = LOWER_PAIRS.to_vec();
                    expected.sort_unstable();
                    table.sort_unstable();
                    assert_eq!(table, expected, "cell ({i}, {j}) of {nx} x {ny}");
                }
            }
        }
    }

    /// On the yield surface (|w| = 1) and for w = n the tangent is Chan, Golub & Mulet's, the
    /// primal (I - n n^T)/|e| for w = n: T n = 0, T x = x/|e| for x orthogonal to n.
    #[test]
    fn a_dual_on_the_yield_surface_keeps_the_primal_dual_tangent() {
        let e = [3e-4, -1e-4, 2e-4, 5e-4];
        let norm = norm4(&e);
        let n = e.map(|x| x / norm);
        let t = tangent(&e, &n, 1e-10);
        let tn = apply(&t, &n);
        assert!(tn.iter().all(|x| x.abs() <= 1e-12 / norm), "T n = {tn:?}");
        let x = [n[1], -n[0], n[3], -n[2]];
        let tx = apply(&t, &x);
        assert!((0..4).all(|r| (tx[r] - x[r] / norm).abs() <= 1e-12 / norm), "T x = {tx:?}");
    }
}
