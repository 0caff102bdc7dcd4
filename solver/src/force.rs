//! The force the ice exerts on the structure(s), two ways (both recorded):
//! (a) the reaction at the masked nodes: the stress-divergence forces that the no-slip mask
//!     cancels, summed over all structure nodes. Drag at masked nodes is left out: it is water
//!     on the structure, not ice: with the ice far away, the structure feels nothing.
//! (b) the paper's method (section 3): the mean of -sigma_xx along a line at the upstream face,
//!     times the presented width. We take the column of cells just upstream of the face (the
//!     paper's "node #51" line sits on the face, where the cells behind it are structure).
//! Fx is along the drift (toward -x), so ice pushing the structure downstream gives Fx > 0.

use crate::grid::Grid;
use crate::momentum::StressForces;
use crate::rheology::MohrCoulomb;
use crate::scene::Structure;
use crate::shock_viscosity;
use crate::strain::Gradients;
use crate::structure;

/// One sample of the force history.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ForceSample {
    /// Time (s).
    pub t: f64,
    /// Method (a), mask reaction (N): along the drift, and across (+y).
    pub fx: f64,
    pub fy: f64,
    /// Method (b), face line (N): mean -sigma_xx times width; mean sigma_xy times width.
    pub fx_line: f64,
    pub fy_line: f64,
    /// Largest compressive -sigma_xx in a cell touching a structure node (N/m).
    pub max_stress: f64,
}

/// Method (a) from the nodal forces (N) of the stress that the momentum solve returned.
pub fn mask_reaction(mask: &[bool], stress: &StressForces) -> (f64, f64) {
    let (mut fx, mut fy) = (0.0, 0.0);
    for n in 0..mask.len() {
        if mask[n] {
            fx -= stress.fu[n];
            fy += stress.fv[n];
        }
    }
    (fx, fy)
}

/// The cells of the face line for method (b): column and rows.
pub fn face_line(grid: &Grid, s: &Structure) -> (usize, std::ops::Range<usize>) {
    let [hx, hy] = structure::half_extent(s);
    let face = s.center[0] + hx;
    let col = ((face / grid.dx - 1e-9).ceil().max(0.0) as usize).min(grid.nx - 1);
    let lo = ((s.center[1] - hy) / grid.dx + 1e-9).floor().max(0.0) as usize;
    let hi = (((s.center[1] + hy) / grid.dx - 1e-9).ceil() as usize).min(grid.ny);
    (col, lo..hi.max(lo + 1))
}

/// The cell fields the stress is made of (N/m, N s/m per cell): pressure p, viscosity eta and
/// the shock-viscosity coefficient zeta ([`crate::shock_viscosity`]).
#[derive(Debug, Clone, Copy)]
pub struct CellStress<'a> {
    pub pressure: &'a [f64],
    pub eta: &'a [f64],
    pub zeta: &'a [f64],
}

/// Method (b) and the largest stress next to the structure, from the stress of the rheology
/// and the shock viscosity at the velocities (u, v).
pub fn line_force_and_max_stress(
    grid: &Grid,
    mc: &MohrCoulomb,
    structures: &[Structure],
    mask: &[bool],
    cells: CellStress,
    (u, v): (&[f64], &[f64]),
) -> (f64, f64, f64) {
    let CellStress { pressure: p, eta, zeta } = cells;
    // The rheology's stress plus the isotropic shock-viscosity stress q (compressive).
    let stress = |i: usize, j: usize| {
        let c = grid.cell(i, j);
        let g = Gradients::of_cell(grid, i, j, u, v);
        let mut s = mc.stress(p[c], eta[c], &g);
        let q = shock_viscosity::stress(zeta[c], &g);
        s.xx -= q;
        s.yy -= q;
        s
    };
    let (mut fx, mut fy) = (0.0, 0.0);
    for s in structures {
        let (col, rows) = face_line(grid, s);
        let width = structure::presented_width(s);
        let count = rows.len() as f64;
        for j in rows {
            let st = stress(col, j);
            fx += -st.xx * width / count;
            fy += st.xy * width / count;
        }
    }
    let mut max_stress: f64 = 0.0;
    for i in 0..grid.nx {
        for j in 0..grid.ny {
            if p[grid.cell(i, j)] > 0.0 && grid.corners(i, j).iter().any(|&n| mask[n]) {
                max_stress = max_stress.max(-stress(i, j).xx);
            }
        }
    }
    (fx, fy, max_stress)
}
