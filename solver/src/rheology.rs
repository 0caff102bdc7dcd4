//! Viscous-plastic Mohr-Coulomb rheology, Eq. 2.4-2.7, evaluated at cell centres.
//!
//! With zeta = 0 (Eq. 2.4) the stress is sigma = -p I + eta (2 e - tr(e) I), so the principal
//! stresses are -p +- eta Delta with Delta = |e1 - e2| = sqrt((e_xx - e_yy)^2 + 4 e_xy^2).
//! With eta = p sin(phi)/Delta (Eq. 2.6) they are -p (1 -+ sin phi): their ratio is the passive
//! ratio (1 + sin phi)/(1 - sin phi) wherever Delta exceeds the threshold (Eq. 2.7).

use crate::grid::Grid;
use crate::scene::Rheology;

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

/// 1 / sqrt(6): with bilinear velocities, the cell mean of Delta^2 is the centre value plus
/// (dx^2 / 6) (u_xy^2 + v_xy^2) (square cells).
pub const HOURGLASS: f64 = 0.408_248_290_463_863;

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
    /// [`crate::newton`]) and the checkerboard mode is resisted like any other deformation.
    #[inline]
    pub fn delta(&self) -> f64 {
        let c = self.delta_centre();
        (c * c + self.hu * self.hu + self.hv * self.hv).sqrt()
    }
    pub fn divergence(&self) -> f64 {
        self.ux + self.vy
    }
}

/// The rheology's constants for a run, with the solver's numerical floor on Delta folded in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MohrCoulomb {
    pub sin_phi: f64,
    /// max(e0, delta_min): the smallest Delta used in Eq. 2.6.
    pub delta_floor: f64,
    pub tension_cutoff: bool,
}

impl MohrCoulomb {
    pub fn new(r: &Rheology, delta_min: f64) -> MohrCoulomb {
        MohrCoulomb { sin_phi: r.sin_phi(), delta_floor: r.e0.max(delta_min), tension_cutoff: r.tension_cutoff }
    }

    /// Shear viscosity, Eq. 2.6-2.7 (N s/m).
    #[inline]
    pub fn eta(&self, p: f64, delta: f64) -> f64 {
        p * self.sin_phi / delta.max(self.delta_floor)
    }

    /// Whether a cell deforms plastically: Delta above the floor by `margin` (a factor).
    pub fn is_plastic(&self, delta: f64, margin: f64) -> bool {
        delta > margin * self.delta_floor
    }

    /// Stress (N/m, tension positive) from pressure, viscosity and strain rates, with the
    /// tension cut-off of section 2.2: if the larger principal stress -p + eta Delta would be
    /// tensile, eta is lowered to p / Delta so that it is zero. With eta evaluated from the same
    /// velocities this never binds (eta Delta <= p sin phi < p); it acts when eta is lagged, as
    /// in the iterations of App. B (NOTES.md).
    #[inline]
    pub fn stress(&self, p: f64, eta: f64, g: &Gradients) -> Stress {
        let delta = g.delta_centre();
        let eta = if self.tension_cutoff && eta * delta > p {
            if delta > 0.0 {
                p / delta
            } else {
                0.0
            }
        } else {
            eta
        };
        Stress { xx: -p + eta * (g.ux - g.vy), yy: -p + eta * (g.vy - g.ux), xy: eta * (g.uy + g.vx) }
    }
}

/// A 2-D stress tensor (N/m), tension positive.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Stress {
    pub xx: f64,
    pub yy: f64,
    pub xy: f64,
}

impl Stress {
    /// Principal stresses (larger, smaller), tension positive.
    pub fn principal(&self) -> (f64, f64) {
        let mean = 0.5 * (self.xx + self.yy);
        let r = (0.5 * (self.xx - self.yy)).hypot(self.xy);
        (mean + r, mean - r)
    }
}

/// Viscosity in every cell from velocities and pressure.
pub fn viscosities(grid: &Grid, mc: &MohrCoulomb, p: &[f64], u: &[f64], v: &[f64], eta: &mut [f64]) {
    for i in 0..grid.nx {
        for j in 0..grid.ny {
            let c = grid.cell(i, j);
            eta[c] = if p[c] > 0.0 { mc.eta(p[c], Gradients::of_cell(grid, i, j, u, v).delta()) } else { 0.0 };
        }
    }
}
