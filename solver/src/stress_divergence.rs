//! The divergence of the stress as forces on the velocity nodes, and its implicit part as a
//! 9-point stencil.
//!
//! The forces are the exact derivative of the stress power over each cell with bilinear
//! velocities (the Q1 finite-element form of the central differences of App. B): with p and
//! eta constant in a cell, the viscous power integrates to eta A [Delta_c^2 + (dx^2/6)
//! (u_xy^2 + v_xy^2)], Delta_c the centre value and u_xy the cross derivative. The second term
//! is what a one-point (centre-only) rule drops; without it the checkerboard velocity mode has
//! zero stiffness and the two node sub-lattices decouple. The implicit operator is therefore
//! symmetric positive semi-definite and exactly the adjoint of the strain rates, so the work of
//! these forces equals minus the stress power, to round-off.
//!
//! Corner signs and the strain rates are those of [`crate::strain`].

use crate::grid::slot;
use crate::grid::Grid;
use crate::strain::{Gradients, AX, AY, HOURGLASS, S};

/// Full nodal forces (N) of the stress of every cell: pressure and viscous parts. `fu`, `fv`
/// are overwritten.
pub fn nodal_forces(grid: &Grid, p: &[f64], eta: &[f64], u: &[f64], v: &[f64], fu: &mut [f64], fv: &mut [f64]) {
    fu.iter_mut().for_each(|f| *f = 0.0);
    fv.iter_mut().for_each(|f| *f = 0.0);
    let half = 0.5 * grid.dx;
    let hq = HOURGLASS;
    for i in 0..grid.nx {
        for j in 0..grid.ny {
            let c = grid.cell(i, j);
            let (pc, e) = (p[c], eta[c]);
            if pc == 0.0 && e == 0.0 {
                continue;
            }
            let nodes = grid.corners(i, j);
            let g = Gradients::of_cell(grid, i, j, u, v);
            // Hourglass force -e s (u00 - u10 - u01 + u11) / 6, from the scaled g.hu.
            let (hu, hv) = (g.hu * grid.dx * hq, g.hv * grid.dx * hq);
            let shear = e * (g.uy + g.vx);
            let dxx = e * (g.ux - g.vy);
            for k in 0..4 {
                let n = nodes[k];
                fu[n] += half * (AX[k] * (pc - dxx) - AY[k] * shear) - e * S[k] * hu;
                fv[n] += half * (AY[k] * (pc + dxx) - AX[k] * shear) - e * S[k] * hv;
            }
        }
    }
}

/// The forces of the terms that App. B moves to the right-hand side of the equation for one
/// component: the pressure gradient and the cross terms in the other component. For the u
/// equation pass (u, v) = (.., v) and `Component::U`; these plus -K u are the full `fu`.
pub fn explicit_forces(grid: &Grid, p: &[f64], eta: &[f64], u: &[f64], v: &[f64], comp: Component, out: &mut [f64]) {
    out.iter_mut().for_each(|f| *f = 0.0);
    let half = 0.5 * grid.dx;
    for i in 0..grid.nx {
        for j in 0..grid.ny {
            let c = grid.cell(i, j);
            let (pc, e) = (p[c], eta[c]);
            if pc == 0.0 && e == 0.0 {
                continue;
            }
            let nodes = grid.corners(i, j);
            let g = Gradients::of_cell(grid, i, j, u, v);
            for k in 0..4 {
                out[nodes[k]] += match comp {
                    Component::U => half * (AX[k] * (pc + e * g.vy) - AY[k] * e * g.vx),
                    Component::V => half * (AY[k] * (pc + e * g.ux) - AX[k] * e * g.uy),
                };
            }
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Component {
    U,
    V,
}

/// The implicit viscous operator K (N s/m per m/s) as a 9-point stencil per node, the same for
/// u and v: per cell eta [ (a_x a_x' + a_y a_y')/4 + s s'/6 ] between corners, i.e. the Q1
/// Laplacian (2/3 on the diagonal, -1/6 to edge neighbours, -1/3 across the cell).
pub fn viscous_stencil(grid: &Grid, eta: &[f64], stencil: &mut [[f64; 9]]) {
    stencil.iter_mut().for_each(|s| *s = [0.0; 9]);
    let di = [0i32, 1, 0, 1];
    let dj = [0i32, 0, 1, 1];
    for i in 0..grid.nx {
        for j in 0..grid.ny {
            let e = eta[grid.cell(i, j)];
            if e == 0.0 {
                continue;
            }
            let nodes = grid.corners(i, j);
            for a in 0..4 {
                for b in 0..4 {
                    // s s'/6 = HOURGLASS^2 s s', written as a division so that the operator's
                    // bits do not depend on how HOURGLASS^2 rounds.
                    let k = (AX[a] * AX[b] + AY[a] * AY[b]) * 0.25 + S[a] * S[b] / 6.0;
                    stencil[nodes[a]][slot(di[b] - di[a], dj[b] - dj[a])] += e * k;
                }
            }
        }
    }
}
