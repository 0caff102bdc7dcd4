//! The discrete strain rates of a cell, in one place: the velocity gradients of the bilinear
//! (Q1) velocity field from the four corner velocities, the hourglass (cross-derivative) terms,
//! and the strain-rate operator B that maps corner velocities to them. The rheology (Eq. 2.6-2.7),
//! the stress divergence (App. B) and Newton's tangent all use these definitions.
//!
//! Corner k of a cell is (0,0), (1,0), (0,1), (1,1) (see [`crate::grid::Grid::corners`]), with
//! signs (a_x, a_y) = (-,-), (+,-), (-,+), (+,+) and s = a_x a_y.

use crate::grid::Grid;

/// Corner signs along x, along y, and their product (module docs).
pub const AX: [f64; 4] = [-1.0, 1.0, -1.0, 1.0];
pub const AY: [f64; 4] = [-1.0, -1.0, 1.0, 1.0];
pub const S: [f64; 4] = [1.0, -1.0, -1.0, 1.0];

/// 1 / sqrt(6): with bilinear velocities, the cell mean of Delta^2 is the centre value plus
/// (dx^2 / 6) (u_xy^2 + v_xy^2) (square cells).
pub const HOURGLASS: f64 = 0.408_248_290_463_863;

/// Velocity gradients of a cell from its four corner velocities: the centre values (central
/// differences on the B-grid) and the cross derivatives u_xy, v_xy of the bilinear field,
/// scaled by dx / sqrt(6) so that they add to Delta^2 as the cell mean does (see
/// [`Gradients::delta`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Gradients {
    pub ux: f64,
    pub uy: f64,
    pub vx: f64,
    pub vy: f64,
    /// (dx / sqrt 6) u_xy and (dx / sqrt 6) v_xy (1/s).
    pub hu: f64,
    pub hv: f64,
}

impl Gradients {
    #[inline]
    pub fn of_cell(grid: &Grid, i: usize, j: usize, u: &[f64], v: &[f64]) -> Gradients {
        let [n00, n10, n01, n11] = grid.corners(i, j);
        let h = 0.5 / grid.dx;
        let q = HOURGLASS / grid.dx;
        Gradients {
            ux: (u[n10] + u[n11] - u[n00] - u[n01]) * h,
            uy: (u[n01] + u[n11] - u[n00] - u[n10]) * h,
            vx: (v[n10] + v[n11] - v[n00] - v[n01]) * h,
            vy: (v[n01] + v[n11] - v[n00] - v[n10]) * h,
            hu: (u[n00] - u[n10] - u[n01] + u[n11]) * q,
            hv: (v[n00] - v[n10] - v[n01] + v[n11]) * q,
        }
    }

    /// |e1 - e2| at the cell centre, the difference of the principal strain rates.
    #[inline]
    pub fn delta_centre(&self) -> f64 {
        (self.ux - self.vy).hypot(self.uy + self.vx)
    }

    /// Delta of Eq. 2.7 for the cell: the root mean square of |e1 - e2| over the cell with
    /// bilinear velocities, sqrt(Delta_c^2 + hu^2 + hv^2). Using the cell mean (not the centre
    /// value) makes the stress power of a cell exactly eta A Delta^2 = A p sin(phi) Delta in
    /// plastic flow, so the discrete problem is the minimum of a convex potential (see
    /// [`crate::momentum::potential`]) and the checkerboard mode is resisted like any other
    /// deformation.
    #[inline]
    pub fn delta(&self) -> f64 {
        let c = self.delta_centre();
        (c * c + self.hu * self.hu + self.hv * self.hv).sqrt()
    }

    pub fn divergence(&self) -> f64 {
        self.ux + self.vy
    }

    /// The cell's strain-rate vector e = (u_x - v_y, u_y + v_x, hu, hv), whose norm is Delta.
    #[inline]
    pub fn vector(&self) -> [f64; 4] {
        [self.ux - self.vy, self.uy + self.vx, self.hu, self.hv]
    }
}

/// B: d e / d (u_0..u_3, v_0..v_3) for a square cell of side dx, e as in [`Gradients::vector`].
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

/// Euclidean norm of a cell's strain-rate (or dual) vector: |e| = Delta.
#[inline]
pub fn norm4(x: &[f64; 4]) -> f64 {
    (x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3]).sqrt()
}
