//! Shock viscosity: a bulk viscous stress in compressing cells, so that a compaction front
//! satisfies the Rankine-Hugoniot conditions on the grid (von Neumann & Richtmyer 1950;
//! the linear form of Landshoff 1955, as in Wilkins 1980, J. Comput. Phys. 36).
//!
//! Why it is needed. The rheology of Eq. 2.4-2.7 is rate-independent: a compacting cell carries
//! its yield stress (1 + sin phi) p(A) whatever its strain rate. Where drifting ice is
//! stopped (against a structure, behind a jam) the stopping is a compaction shock, and in the
//! continuum the jump from the incoming state to the arrested one follows the Rayleigh line of
//! the jump conditions, above the yield curve, the difference being the energy the shock
//! dissipates. On the grid, nothing carries that difference: the front is one cell wide, and
//! each node is stopped by the yield stress of the cell behind it alone, so the node's kinetic
//! energy goes into compacting that cell along its yield curve until the node is at rest. The
//! arrested ice is then denser than the jump conditions allow, on every grid and at every time
//! step, the front runs too slowly, and, since the arrested ice is rigid, every node's stop
//! reaches the structure at once: the force is a sawtooth of one node's period. Plastic
//! compaction cannot be undone (the ice would have to be in tension to expand), so the excess
//! compaction of each peak stays.
//!
//! The cure is the classical one for shocks in a non-dissipative discretisation: in cells that
//! are being compressed, an isotropic viscous stress q = zeta max(-div u, 0) (compressive) is
//! added to the pressure, with the linear coefficient
//!   zeta = c_q rho_i h A c dx,    c^2 = (1 + sin phi) K p / (rho_i h),
//! c the speed of a compaction wave in the yielding ice (from Eq. 2.5: d[(1 + sin phi) p]/dA
//! = K (1 + sin phi) p, per unit mass rho_i h A per unit area, times A). Across a front of
//! velocity jump w spread over a cell or two, q ~ c_q rho_i h A c w, the size of the momentum
//! flux the jump conditions demand, so the front's path leaves the yield curve and the kinetic
//! energy is dissipated by q instead of by over-compaction. zeta is proportional to dx: it
//! vanishes with the cell size in smooth flow, and away from fronts (rigid ice, div u = 0, or
//! diverging ice) q is zero. It is evaluated from the step's pressure and concentration and held
//! over the step like p (so the step stays the minimum of a convex potential: q adds
//! zeta min(div u, 0)^2 / 2 per unit area, see [`crate::newton`]).
//!
//! c_q (`solver.shock_viscosity`, default 1) is a numerical choice; 0 turns the term off (the
//! paper's scheme). On the one-dimensional jam (`harness/src/checks/jam.rs`) c_q = 1 brings the
//! wall force, the arrested concentration and the front speed to the exact jam's on every grid
//! and damps the ringing, and a larger c_q gives the same force; the measurements, with and
//! without it, are on the book's page on the exact one-dimensional jam.
//!
//! Where it enters: the residual's stress forces ([`add_forces`], so also the mask reaction of
//! [`crate::force`]), Newton's potential (zeta min(div u, 0)^2 / 2 per unit area) and tangent
//! (zeta B_div^T B_div in compressed cells) in [`crate::newton`], the Zhang-Hibler right-hand
//! side lagged on the latest iterate ([`add_component_forces`]), and the face-line stress of
//! method (b).

use crate::grid::Grid;
use crate::particle_to_grid::IceFields;
use crate::scene::Rheology;
use crate::strain::Gradients;

/// Corner signs as in [`crate::stress_divergence`].
const AX: [f64; 4] = [-1.0, 1.0, -1.0, 1.0];
const AY: [f64; 4] = [-1.0, -1.0, 1.0, 1.0];

/// zeta per cell (N s/m) for coefficient `c_q`: c_q dx A sqrt((1 + sin phi) K p rho_i h),
/// which is c_q rho_i h A c dx of the module docs. Zero where there is no pressure.
pub fn coefficients(
    grid: &Grid,
    r: &Rheology,
    ice_density: f64,
    c_q: f64,
    fields: &IceFields,
    p: &[f64],
    out: &mut [f64],
) {
    let stiffness = (1.0 + r.sin_phi()) * r.k;
    for c in 0..grid.cells() {
        let (a, h) = (fields.concentration[c], fields.thickness[c]);
        out[c] =
            if c_q > 0.0 && p[c] > 0.0 { c_q * grid.dx * a * (stiffness * p[c] * ice_density * h).sqrt() } else { 0.0 };
    }
}

/// Divergence of the cell's velocity (1/s), at the centre.
#[inline]
pub fn divergence(g: &Gradients) -> f64 {
    g.ux + g.vy
}

/// The compressive viscous stress q = zeta max(-div u, 0) of a cell (N/m).
#[inline]
pub fn stress(zeta: f64, g: &Gradients) -> f64 {
    zeta * (-divergence(g)).max(0.0)
}

/// d(div u)/d(corner velocity) for the cell's 8 unknowns (u at corners 0..3, then v).
pub fn divergence_operator(dx: f64) -> [f64; 8] {
    std::array::from_fn(|k| if k < 4 { AX[k] } else { AY[k - 4] } * 0.5 / dx)
}

/// Add the nodal forces (N) of q to `fu`, `fv`: q acts as an extra pressure.
pub fn add_forces(grid: &Grid, zeta: &[f64], u: &[f64], v: &[f64], fu: &mut [f64], fv: &mut [f64]) {
    let half = 0.5 * grid.dx;
    for i in 0..grid.nx {
        for j in 0..grid.ny {
            let z = zeta[grid.cell(i, j)];
            if z == 0.0 {
                continue;
            }
            let q = stress(z, &Gradients::of_cell(grid, i, j, u, v));
            if q == 0.0 {
                continue;
            }
            for (k, n) in grid.corners(i, j).into_iter().enumerate() {
                fu[n] += half * AX[k] * q;
                fv[n] += half * AY[k] * q;
            }
        }
    }
}

/// The u (`along_x`) or v part of [`add_forces`], added to `out`.
pub fn add_component_forces(grid: &Grid, zeta: &[f64], u: &[f64], v: &[f64], along_x: bool, out: &mut [f64]) {
    let half = 0.5 * grid.dx;
    for i in 0..grid.nx {
        for j in 0..grid.ny {
            let z = zeta[grid.cell(i, j)];
            if z == 0.0 {
                continue;
            }
            let q = stress(z, &Gradients::of_cell(grid, i, j, u, v));
            for (k, n) in grid.corners(i, j).into_iter().enumerate() {
                out[n] += half * if along_x { AX[k] } else { AY[k] } * q;
            }
        }
    }
}
