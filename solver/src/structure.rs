//! Structure shapes and the no-slip mask (section 2.3: "setting velocities to zero for all
//! nodes within the structure").

use crate::grid::Grid;
use crate::scene::{Shape, Structure};

/// A node on the outline counts as inside: relative slack for round-off in node coordinates.
const OUTLINE_SLACK: f64 = 1e-9;

/// Half of the structure's extent along x and y (m).
pub fn half_extent(s: &Structure) -> [f64; 2] {
    let a = 0.5 * s.width;
    match s.shape {
        Shape::Circle | Shape::Square | Shape::Octagon | Shape::Diamond => [a, a],
        Shape::RotatedSquare => [s.width / std::f64::consts::SQRT_2; 2],
    }
}

/// The width the structure presents across the drift (m): 141 m for the paper's rotated square.
pub fn presented_width(s: &Structure) -> f64 {
    2.0 * half_extent(s)[1]
}

/// Whether the point (x, y) lies inside or on the outline of the structure.
pub fn contains(s: &Structure, x: f64, y: f64) -> bool {
    let a = 0.5 * s.width * (1.0 + OUTLINE_SLACK);
    let (dx, dy) = ((x - s.center[0]).abs(), (y - s.center[1]).abs());
    match s.shape {
        Shape::Circle => dx * dx + dy * dy <= a * a,
        Shape::Square => dx <= a && dy <= a,
        // Regular octagon with inradius a: the diagonal flats are also at distance a.
        Shape::Octagon => dx <= a && dy <= a && dx + dy <= a * std::f64::consts::SQRT_2,
        // Diagonal = width: a square rotated 45 degrees with half-diagonal a.
        Shape::Diamond => dx + dy <= a,
        // Side = width rotated 45 degrees: half-diagonal = width / sqrt 2.
        Shape::RotatedSquare => dx + dy <= 2.0 * a / std::f64::consts::SQRT_2,
    }
}

/// The no-slip mask: `true` at every velocity node inside any structure.
pub fn node_mask(grid: &Grid, structures: &[Structure]) -> Vec<bool> {
    let mut mask = vec![false; grid.nodes()];
    for i in 0..=grid.nx {
        for j in 0..=grid.ny {
            let (x, y) = grid.node_xy(i, j);
            mask[grid.node(i, j)] = structures.iter().any(|s| contains(s, x, y));
        }
    }
    mask
}
