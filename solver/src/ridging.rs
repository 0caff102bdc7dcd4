//! Ridging correction (App. A, last paragraph): where Eq. A.6 gives c > 1, set c = 1 and raise
//! h so that the cell keeps its volume; map the correction back to the particles by shrinking
//! their areas with the same weights (volume untouched, so a particle's thickness rises).

use crate::grid::Grid;
use crate::particle_to_grid::IceFields;
use crate::particles::Particles;
use crate::weights;

/// What the correction did in one step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RidgingReport {
    /// Cells whose concentration was capped.
    pub cells: usize,
    /// Ice area removed from the grid (m^2).
    pub area_removed: f64,
}

/// Cap c at 1 with h c conserved on the grid, and scale each particle's area by the weighted
/// mean of the cells' area factors 1/c (<= 1). Returns what was done.
pub fn correct(grid: &Grid, fields: &mut IceFields, p: &mut Particles) -> RidgingReport {
    let mut report = RidgingReport::default();
    let mut factor = vec![1.0; grid.cells()];
    for c in 0..grid.cells() {
        let a = fields.concentration[c];
        if a > 1.0 {
            factor[c] = 1.0 / a;
            fields.thickness[c] *= a;
            fields.concentration[c] = 1.0;
            report.cells += 1;
            report.area_removed += (a - 1.0) * grid.cell_area();
        }
    }
    if report.cells == 0 {
        return report;
    }
    for n in 0..p.len() {
        let (i, j, w) = weights::bilinear(p.x[n], p.y[n], grid.dx, 0.5 * grid.dx, grid.nx, grid.ny);
        let mut f = 0.0;
        for (k, wk) in w.iter().enumerate() {
            if *wk != 0.0 {
                f += wk * factor[grid.cell(i + (k & 1), j + (k >> 1))];
            }
        }
        p.area[n] *= f.min(1.0);
    }
    report
}
