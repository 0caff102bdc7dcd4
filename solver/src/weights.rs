//! Bilinear ("tent") weights of Eq. A.1-A.2: w = (dx - |x_p - x_ij|)/dx within one cell size.
//! Each particle touches two grid points per axis; the two weights sum to one. The same weights
//! on the nodes interpolate the velocity (Eq. A.3, [`velocity_at`]).

use crate::grid::Grid;

/// The lower of the two grid points along one axis and the weights of it and the next one, for
/// grid points at `offset + k dx`, k = 0..count. A point beyond the outer grid points gives its
/// weight to the nearest one, so the weights always sum to one (this is what keeps the
/// particle-to-grid map conservative next to walls and open edges).
#[inline]
pub fn axis(pos: f64, dx: f64, offset: f64, count: usize) -> (usize, [f64; 2]) {
    let g = (pos - offset) / dx;
    if g <= 0.0 {
        return (0, [1.0, 0.0]);
    }
    let last = count - 1;
    if g >= last as f64 {
        return (last.saturating_sub(1), if last == 0 { [1.0, 0.0] } else { [0.0, 1.0] });
    }
    let k = g.floor() as usize;
    let f = g - k as f64;
    (k, [1.0 - f, f])
}

/// Weights of a particle at (x, y) on the four surrounding points of a grid with `nx` by `ny`
/// points at (offset + i dx, offset + j dx). Returns the lower-left (i, j) and the weights in
/// the order (0,0), (1,0), (0,1), (1,1).
#[inline]
pub fn bilinear(x: f64, y: f64, dx: f64, offset: f64, nx: usize, ny: usize) -> (usize, usize, [f64; 4]) {
    let (i, wx) = axis(x, dx, offset, nx);
    let (j, wy) = axis(y, dx, offset, ny);
    (i, j, [wx[0] * wy[0], wx[1] * wy[0], wx[0] * wy[1], wx[1] * wy[1]])
}

/// Velocity at (x, y) from the node velocities (Eq. A.3).
#[inline]
pub fn velocity_at(grid: &Grid, u: &[f64], v: &[f64], x: f64, y: f64) -> (f64, f64) {
    let (i, j, w) = bilinear(x, y, grid.dx, 0.0, grid.nx + 1, grid.ny + 1);
    let n = grid.node(i, j);
    let s = grid.ny + 1;
    let idx = [n, n + s, n + 1, n + s + 1];
    let (mut up, mut vp) = (0.0, 0.0);
    for k in 0..4 {
        up += w[k] * u[idx[k]];
        vp += w[k] * v[idx[k]];
    }
    (up, vp)
}
