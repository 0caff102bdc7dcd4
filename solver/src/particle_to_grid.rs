//! Particles to the scalar grid, Eq. A.6-A.7: concentration c = sum w A_n / (dx dy) and
//! thickness h = sum w V_n / (c dx dy), with the bilinear weights of Eq. A.1-A.2 centred on
//! the cell centres. The weights of each particle sum to one (see [`crate::weights::axis`]),
//! so the grid holds exactly the particles' area and volume.

use crate::grid::Grid;
use crate::particles::Particles;
use crate::weights;

/// Scalar fields at cell centres.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct IceFields {
    /// Concentration A (area fraction).
    pub concentration: Vec<f64>,
    /// Floe thickness h (m), volume / ice area; 0 where there is no ice.
    pub thickness: Vec<f64>,
}

impl IceFields {
    pub fn zeros(grid: &Grid) -> IceFields {
        IceFields { concentration: vec![0.0; grid.cells()], thickness: vec![0.0; grid.cells()] }
    }
    /// Mean thickness h A (m), the ice volume per unit area.
    pub fn mean_thickness(&self, c: usize) -> f64 {
        self.thickness[c] * self.concentration[c]
    }
    /// Ice volume held by the grid (m^3).
    pub fn volume(&self, grid: &Grid) -> f64 {
        crate::particles::compensated_sum((0..grid.cells()).map(|c| self.mean_thickness(c) * grid.cell_area()))
    }
}

/// Map particle area and volume to the cell centres (A.6, A.7).
pub fn particles_to_grid(grid: &Grid, p: &Particles, out: &mut IceFields) {
    let area = &mut out.concentration;
    let volume = &mut out.thickness;
    area.iter_mut().for_each(|v| *v = 0.0);
    volume.iter_mut().for_each(|v| *v = 0.0);
    for n in 0..p.len() {
        let (i, j, w) = weights::bilinear(p.x[n], p.y[n], grid.dx, 0.5 * grid.dx, grid.nx, grid.ny);
        for (k, wk) in w.iter().enumerate() {
            if *wk == 0.0 {
                continue;
            }
            let c = grid.cell(i + (k & 1), j + (k >> 1));
            area[c] += wk * p.area[n];
            volume[c] += wk * p.volume[n];
        }
    }
    let inv = 1.0 / grid.cell_area();
    for c in 0..grid.cells() {
        let (a, v) = (area[c], volume[c]);
        area[c] = a * inv;
        volume[c] = if a > 0.0 { v / a } else { 0.0 };
    }
}
