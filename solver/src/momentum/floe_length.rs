//! The floe-length law: the paper's Mohr-Coulomb law (Eq. 2.4-2.7) with a length l, solved by
//! Newton's method on velocities and one smoothed rate g per ice cell together.
//!
//! The paper's law has no length ("floe size does not appear explicitly in the formulation",
//! section 3): rate-independent Coulomb flow localises into bands as thin as the grid allows
//! (Barker, Schaeffer, Bohorquez & Gray, J. Fluid Mech. 779, 2015), so its force moves with the
//! cell. This law keeps the step's potential convex and rate-independent and gives it a length,
//! by writing the plastic dissipation p sin(phi) Delta through |x| = min_g (x^2/(2g) + g/2) and
//! penalising the gradient of g:
//!   Phi_plastic = sum_cells A p s h(Delta_c, g_c) + sum_faces l^2 s p_f q(g_c, g_c'),
//!   h(D, g) = D^2 / (2 g) + g / 2,   q(a, b) = (a - b)^2 / (a + b) = (a - b)^2 / (2 gbar),
//! s = sin(phi), with the other terms of [`super::potential`] unchanged. The face term is the
//! discrete form of l^2 p s |grad g|^2 / (2 g) per unit area on square cells (face area dx^2,
//! gradient (g' - g)/dx), and p_f = 2 p_c p_c' / (p_c + p_c') the harmonic mean of the two
//! cells' pressures: zero at a face to open water, and second-order accurate where p is smooth
//! (the smaller of the two, zero at open water too, would be first order). Both terms are perspective functions, jointly convex in (u, g) for
//! g > 0 and homogeneous of degree one (Boyd & Vandenberghe 2004, section 3.2.6), so the law
//! stays rate-independent and the step stays a convex minimisation. It is the perspective form
//! of the nonlocal granular fluidity idea (Kamrin & Koval, Phys. Rev. Lett. 108, 2012; Henann &
//! Kamrin, PNAS 110, 2013), where g plays the fluidity's role: stationarity in g gives
//! eta = p s / g with g the strain rate Delta smoothed over a length of order l (a Helmholtz-like
//! equation for g). In the granular fluidity the cooperativity length is a multiple of order one
//! of the grain size, so l is of the order of the floe size (its factor is not calibrated for
//! ice).
//!
//! Conditions:
//! - l -> 0: g = max(Delta, f) cell by cell (f the floor of Eq. 2.7), h = psi + f/2 of
//!   [`super::potential`] up to a constant: Eq. 2.6-2.7 exactly. At l = 0 the solver takes the
//!   paper's path ([`super::newton`]), bit for bit.
//! - Open water and the structure: faces to cells without ice (p = 0: open water, the structure's
//!   interior, outside the domain) carry no term, the zero-flux (Neumann) condition dg/dn = 0, the
//!   "soft" wall condition of Henann & Kamrin. A uniform deformation therefore has g = Delta
//!   everywhere and the local law's stress, whatever l.
//! - The floor: g >= f = max(e0, delta_min), a bound kept by a projected Newton step (Bertsekas,
//!   SIAM J. Control Optim. 20, 1982): a g at the bound whose gradient pushes it down is held for
//!   that iteration, the others take the Newton step, projected back onto g >= f.
//! - The tension cut-off (section 2.2) keeps its meaning: past s Delta = g the Mohr radius
//!   p s Delta / g would exceed p and the largest principal stress would be tensile, so there h
//!   continues linearly in Delta, D / s - g / (2 s^2) + g / 2 (the perspective of the Huber
//!   function, still jointly convex), and eta = p / Delta: the largest principal stress is at
//!   most zero. At l = 0 g = Delta and this never binds, as in the paper's law.
//!
//! Unknowns: the linear systems carry three dofs a node ([`crate::linear`]), u, v and the g of
//! the cell whose lower-left corner the node is. The residual the loop stops on is the larger
//! of the velocity residual of Eq. 2.1 (with eta = p s / g) and the g residual turned into the
//! same unit: dPhi/dg_c / (A p s) is the relative error of the cell's Mohr radius; times
//! p s dx it is a force on the cell's corners, scaled as the velocity residual.

use super::iteration::NonlinearIteration;
use super::newton::{add_cell_block, add_node_terms, CellOperators, ARMIJO};
use super::potential::{add_cell_change, node_change, trial_strain};
use super::problem::Momentum;
use super::report::MomentumReport;
use super::work::Work;
use crate::linear::LinearError;
use crate::shock_viscosity;
use crate::strain::{norm4, Gradients};

/// Unknowns a node: u, v, g.
pub const DOFS: usize = 3;
const MAX_HALVINGS: u32 = 30;
/// Levenberg shift of each g pivot, relative to the rate curvature A p s / g: the Hessian of a
/// cell is only semidefinite (degree-one homogeneity), and a rigid cell (Delta = 0) has no
/// curvature in g at all; the shift keeps the tangent definite there. It changes the Newton
/// direction by about this fraction, not the solution.
const G_SHIFT: f64 = 1e-6;

/// The local term h(D, g) of the module docs, per unit A p s.
#[inline]
fn local(delta: f64, g: f64, s: f64, cutoff: bool) -> f64 {
    if cutoff && s * delta > g {
        delta / s - g / (2.0 * s * s) + 0.5 * g
    } else {
        0.5 * delta * delta / g + 0.5 * g
    }
}

/// The rate g_eff whose viscous branch gives the cell's eta = p s / g_eff: g, or s Delta past the
/// tension cut-off.
#[inline]
fn effective_rate(delta: f64, g: f64, s: f64, cutoff: bool) -> f64 {
    if cutoff && s * delta > g {
        s * delta
    } else {
        g
    }
}

/// d h / d g per unit A p s: (1 - (Delta / g_eff)^2) / 2.
#[inline]
fn local_slope(delta: f64, g: f64, s: f64, cutoff: bool) -> f64 {
    let r = delta / effective_rate(delta, g, s, cutoff);
    0.5 * (1.0 - r * r)
}

/// q(a, b) = (a - b)^2 / (a + b) of the module docs.
#[inline]
fn face(a: f64, b: f64) -> f64 {
    (a - b) * (a - b) / (a + b)
}

/// d q / d a (by symmetry d q / d b is `face_slope(b, a)`).
#[inline]
fn face_slope(a: f64, b: f64) -> f64 {
    (a - b) * (a + 3.0 * b) / ((a + b) * (a + b))
}

/// The cells with ice (p > 0) as (i, j, cell, p), i outer and j inner (the order of every cell
/// loop of the solver, so that sums over them keep their bits).
fn ice_cells<'a>(m: &'a Momentum) -> impl Iterator<Item = (usize, usize, usize, f64)> + 'a {
    let g = m.grid;
    (0..g.nx).flat_map(move |i| (0..g.ny).map(move |j| (i, j, g.cell(i, j)))).filter_map(|(i, j, c)| {
        let p = m.pressure[c];
        (p != 0.0).then_some((i, j, c, p))
    })
}

/// The faces between two ice cells, each once: (cell, neighbour, weight l^2 s p_f).
fn ice_faces(m: &Momentum) -> Vec<(usize, usize, f64)> {
    let g = m.grid;
    let (l, s) = (m.rheology.floe_length, m.rheology.sin_phi);
    let mut faces = Vec::new();
    for (i, j, c, p) in ice_cells(m) {
        for (ni, nj) in [(i + 1, j), (i, j + 1)] {
            if ni < g.nx && nj < g.ny {
                let n = g.cell(ni, nj);
                let q = m.pressure[n];
                if q > 0.0 {
                    faces.push((c, n, l * l * s * (2.0 * p * q / (p + q))));
                }
            }
        }
    }
    faces
}

/// Newton's state over one step: the smoothed rate of every cell and the search direction.
pub struct FloeNewton {
    ops: CellOperators,
    /// g per cell (1/s); the floor in cells without ice.
    g: Vec<f64>,
    /// d Phi / d g per cell at the current point (N m), 0 where g is held at the floor.
    slope_g: Vec<f64>,
    /// Whether a cell's g is held at the floor this iteration.
    held: Vec<bool>,
    faces: Vec<(usize, usize, f64)>,
    /// The Newton direction, (u, v, g) per node.
    d: Vec<f64>,
    trial: Vec<f64>,
}

impl FloeNewton {
    /// Start from `start` (the last step's g, one per cell) where it has a value above the
    /// floor, else from g = max(Delta(u, v), f), the local law's value.
    pub fn new(m: &Momentum, u: &[f64], v: &[f64], start: &[f64]) -> FloeNewton {
        let grid = m.grid;
        let floor = m.rheology.delta_floor;
        let g = (0..grid.cells())
            .map(|c| {
                let (i, j) = grid.cell_ij(c);
                if m.pressure[c] > 0.0 && start.len() == grid.cells() && start[c] > floor {
                    start[c]
                } else if m.pressure[c] > 0.0 {
                    Gradients::of_cell(grid, i, j, u, v).delta().max(floor)
                } else {
                    floor
                }
            })
            .collect();
        FloeNewton {
            ops: CellOperators::new(grid.dx),
            g,
            slope_g: vec![0.0; grid.cells()],
            held: vec![false; grid.cells()],
            faces: ice_faces(m),
            d: vec![0.0; DOFS * grid.nodes()],
            trial: vec![0.0; grid.cells()],
        }
    }

    /// The smoothed rate g per cell (1/s).
    pub fn rates(&self) -> &[f64] {
        &self.g
    }

    /// Phi at (u + t d_u, g_trial) less Phi at (u, g), term by term.
    fn potential_change(&self, m: &Momentum, u: &[f64], v: &[f64], t: f64, g_trial: &[f64]) -> f64 {
        let grid = m.grid;
        let (s, cutoff) = (m.rheology.sin_phi, m.rheology.tension_cutoff);
        let mut total = node_change(m, u, v, &self.d, DOFS, t);
        for (i, j, c, p) in ice_cells(m) {
            let corners = grid.corners(i, j);
            let grad = Gradients::of_cell(grid, i, j, u, v);
            let e = grad.vector();
            let (e1, div) = trial_strain(&e, &self.ops.b, &corners, &self.d, DOFS, t, grid.dx);
            let (n0, n1) = (norm4(&e), norm4(&e1));
            let plastic = p * s * (local(n1, g_trial[c], s, cutoff) - local(n0, self.g[c], s, cutoff));
            add_cell_change(m, c, &grad, [n0, n1], div, plastic, &mut total);
        }
        for &(a, b, w) in &self.faces {
            total += w * (face(g_trial[a], g_trial[b]) - face(self.g[a], self.g[b]));
        }
        total
    }
}

impl NonlinearIteration for FloeNewton {
    fn residual(&mut self, m: &Momentum, u: &[f64], v: &[f64], eta: &mut [f64], work: &mut Work) -> (f64, usize) {
        let grid = m.grid;
        let (s, cutoff, tau) = (m.rheology.sin_phi, m.rheology.tension_cutoff, m.rheology.relaxation_time);
        let floor = m.rheology.delta_floor;
        let area = grid.cell_area();
        for c in 0..grid.cells() {
            let p = m.pressure[c];
            self.slope_g[c] = 0.0;
            eta[c] = 0.0;
            if p > 0.0 {
                let (i, j) = grid.cell_ij(c);
                let delta = Gradients::of_cell(grid, i, j, u, v).delta();
                eta[c] = p * s / effective_rate(delta, self.g[c], s, cutoff) + p * tau;
                self.slope_g[c] = area * p * s * local_slope(delta, self.g[c], s, cutoff);
            }
        }
        for &(a, b, w) in &self.faces {
            let (ga, gb) = (self.g[a], self.g[b]);
            self.slope_g[a] += w * face_slope(ga, gb);
            self.slope_g[b] += w * face_slope(gb, ga);
        }
        let (mut worst, mut node) = m.residual_for_eta(u, v, eta, work);
        let nd = m.nodes;
        for c in 0..grid.cells() {
            let p = m.pressure[c];
            self.held[c] = self.g[c] <= floor && self.slope_g[c] >= 0.0;
            if p == 0.0 || self.held[c] {
                self.slope_g[c] = 0.0;
                continue;
            }
            // The relative error of the Mohr radius, as a force p s dx on the corners.
            let force = self.slope_g[c].abs() / (area * p * s) * p * s * grid.dx;
            let (i, j) = grid.cell_ij(c);
            for n in grid.corners(i, j) {
                let scale = nd.area[n] * (nd.mass[n] / m.dt + m.drag(u[n], v[n]));
                let r = if force.is_finite() { force / scale } else { f64::NAN };
                if r > worst || r.is_nan() {
                    (worst, node) = (r, n);
                }
            }
        }
        (worst, node)
    }

    fn next_iter(
        &mut self,
        m: &Momentum,
        u: &mut [f64],
        v: &mut [f64],
        work: &mut Work,
        report: &mut MomentumReport,
    ) -> Result<(), LinearError> {
        let grid = m.grid;
        let nd = m.nodes;
        let nn = grid.nodes();
        let area = grid.cell_area();
        let (s, cutoff) = (m.rheology.sin_phi, m.rheology.tension_cutoff);
        let floor = m.rheology.delta_floor;
        let rate_tangent = m.rheology.relaxation_time / s;
        let fixed_uv = |dof: usize| if dof % DOFS == 0 { nd.fixed_u[dof / DOFS] } else { nd.fixed_v[dof / DOFS] };
        let gdof = |c: usize| {
            let (i, j) = grid.cell_ij(c);
            DOFS * grid.node(i, j) + 2
        };

        let mut h = work.take_system(DOFS);
        h.clear();
        add_node_terms(m, u, v, &mut h);
        for r in 0..DOFS * nn {
            h.fixed[r] = if r % DOFS == 2 { true } else { fixed_uv(r) };
            h.rhs[r] = 0.0;
        }
        for n in 0..nn {
            h.rhs[DOFS * n] = -work.ru[n];
            h.rhs[DOFS * n + 1] = -work.rv[n];
        }
        for (i, j, c, p) in ice_cells(m) {
            let corners = grid.corners(i, j);
            h.couple_cell(corners);
            let dofs: [usize; 8] = std::array::from_fn(|k| DOFS * corners[k % 4] + k / 4);
            let grad = Gradients::of_cell(grid, i, j, u, v);
            let e = grad.vector();
            let delta = norm4(&e);
            let ge = effective_rate(delta, self.g[c], s, cutoff);
            let zq = m.shock_viscosity[c];
            let zq = if zq > 0.0 && shock_viscosity::divergence(&grad) < 0.0 { area * zq } else { 0.0 };
            // Past the cut-off h is linear in g and |e| / s in e: the primal plastic tangent
            // (I - n n^T) / (s Delta) in u, no coupling to g, no curvature in g but the
            // faces' (and the shift). Below it the perspective's Hessian
            // [I / g, -e / g^2; -e^T / g^2, Delta^2 / g^3].
            let past_cutoff = ge != self.g[c];
            let mut t = [[0.0; 4]; 4];
            for (r, row) in t.iter_mut().enumerate() {
                for (q, x) in row.iter_mut().enumerate() {
                    let identity = f64::from(u8::from(r == q));
                    *x = if past_cutoff { (identity - e[r] * e[q] / (delta * delta)) / ge } else { identity / ge };
                }
                row[r] += rate_tangent;
            }
            let scale = area * p * s;
            add_cell_block(&mut h, &corners, &self.ops, &t, scale, zq, |k| !fixed_uv(dofs[k]));
            let gd = gdof(c);
            h.fixed[gd] = false;
            if self.held[c] {
                h.add(gd, gd, 1.0);
                continue;
            }
            h.rhs[gd] = -self.slope_g[c];
            if past_cutoff {
                h.add(gd, gd, scale * G_SHIFT / ge);
                continue;
            }
            h.add(gd, gd, scale * (delta * delta / (ge * ge * ge) + G_SHIFT / ge));
            for (k, &dof) in dofs.iter().enumerate() {
                if fixed_uv(dof) {
                    continue;
                }
                let be: f64 = (0..4).map(|r| self.ops.b[r][k] * e[r]).sum();
                h.add_symmetric(gd, dof, -scale * be / (ge * ge));
            }
        }
        for &(a, b, w) in &self.faces {
            let (ga, gb) = (self.g[a], self.g[b]);
            let w8 = 8.0 * w / ((ga + gb) * (ga + gb) * (ga + gb));
            let (da, db) = (gdof(a), gdof(b));
            if !self.held[a] {
                h.add(da, da, w8 * gb * gb);
            }
            if !self.held[b] {
                h.add(db, db, w8 * ga * ga);
            }
            if !self.held[a] && !self.held[b] {
                h.add_symmetric(da, db, -w8 * ga * gb);
            }
        }
        work.solve_tangent(m.settings, h, &mut self.d)?;
        report.linear_solves += 1;

        // Projected line search on Phi along d (Armijo on the projected path).
        let d = &self.d;
        let slope_u: f64 = (0..nn).map(|n| work.ru[n] * d[DOFS * n] + work.rv[n] * d[DOFS * n + 1]).sum();
        let mut step = 1.0;
        let mut accepted = false;
        let mut trial = std::mem::take(&mut self.trial);
        for halvings in 0..=MAX_HALVINGS {
            let mut slope = step * slope_u;
            for c in 0..grid.cells() {
                trial[c] = if m.pressure[c] > 0.0 && !self.held[c] {
                    (self.g[c] + step * d[gdof(c)]).max(floor)
                } else {
                    self.g[c]
                };
                slope += self.slope_g[c] * (trial[c] - self.g[c]);
            }
            if slope >= 0.0 {
                break;
            }
            if self.potential_change(m, u, v, step, &trial) <= ARMIJO * slope {
                accepted = true;
                report.line_search_halvings += halvings;
                break;
            }
            step *= 0.5;
        }
        if !accepted {
            report.line_search_failures += 1;
            step = 1.0;
            for c in 0..grid.cells() {
                if m.pressure[c] > 0.0 && !self.held[c] {
                    trial[c] = (self.g[c] + d[gdof(c)]).max(floor);
                }
            }
        }
        for n in 0..nn {
            u[n] += step * d[DOFS * n];
            v[n] += step * d[DOFS * n + 1];
        }
        std::mem::swap(&mut self.g, &mut trial);
        self.trial = trial;
        Ok(())
    }
}
