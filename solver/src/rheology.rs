//! Viscous-plastic Mohr-Coulomb rheology, Eq. 2.4-2.7, evaluated at cell centres.
//!
//! With zeta = 0 (Eq. 2.4) the stress is sigma = -p I + eta (2 e - tr(e) I), so the principal
//! stresses are -p +- eta Delta with Delta = |e1 - e2| = sqrt((e_xx - e_yy)^2 + 4 e_xy^2).
//! With eta = p sin(phi)/Delta (Eq. 2.6) they are -p (1 -+ sin phi): their ratio is the passive
//! ratio (1 + sin phi)/(1 - sin phi) wherever Delta exceeds the threshold (Eq. 2.7).
//!
//! Optional viscoplastic regularisation (`rheology.relaxation_time` tau, default 0): eta =
//! p sin(phi)/Delta + p tau, a Mohr radius p (sin(phi) + tau Delta) that grows with the rate.
//! The paper's rate-independent law has no length scale, and on the grid study's channel its
//! loaded force falls with every halving of the cell: the localisation of rate-independent
//! plasticity, which rate dependence regularises by giving the equations a length scale that
//! grows with tau (Needleman, Comput. Methods Appl. Mech. Eng. 67, 1988), at the price of a
//! larger force (measurements: the book's verification checks, the grid study). It adds
//! p tau |e|^2 / 2 per unit
//! area to the step's potential (convex, so Newton's method is unchanged; see
//! [`crate::momentum::potential`]). It does not apply the tension cut-off to the rate part:
//! above Delta = (1 - sin phi)/tau the largest principal stress -p + p (sin(phi) + tau Delta) is
//! tensile.

use crate::grid::Grid;
use crate::scene::Rheology;
use crate::strain::Gradients;

/// The rheology's constants for a run, with the solver's numerical floor on Delta folded in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MohrCoulomb {
    pub sin_phi: f64,
    /// max(e0, delta_min): the smallest Delta used in Eq. 2.6.
    pub delta_floor: f64,
    pub tension_cutoff: bool,
    /// Viscoplastic relaxation time tau (s); 0 for the paper's law.
    pub relaxation_time: f64,
    /// Floe length l (m) of the nonlocal law; 0 for the paper's local law.
    pub floe_length: f64,
}

impl MohrCoulomb {
    pub fn new(r: &Rheology, delta_min: f64) -> MohrCoulomb {
        MohrCoulomb {
            sin_phi: r.sin_phi(),
            delta_floor: r.e0.max(delta_min),
            tension_cutoff: r.tension_cutoff,
            relaxation_time: r.relaxation_time,
            floe_length: r.floe_length,
        }
    }

    /// Shear viscosity, Eq. 2.6-2.7 (N s/m), plus p tau with the relaxation time (module docs).
    #[inline]
    pub fn eta(&self, p: f64, delta: f64) -> f64 {
        p * self.sin_phi / delta.max(self.delta_floor) + p * self.relaxation_time
    }

    /// Whether a cell deforms plastically: Delta above the floor by `margin` (a factor).
    pub fn is_plastic(&self, delta: f64, margin: f64) -> bool {
        delta > margin * self.delta_floor
    }

    /// Stress (N/m, tension positive) from pressure, viscosity and strain rates, with the
    /// tension cut-off of section 2.2: if the larger principal stress -p + eta Delta would be
    /// tensile, eta is lowered to p / Delta so that it is zero. With eta evaluated from the same
    /// velocities and no relaxation time this never binds (eta Delta <= p sin phi < p); it acts
    /// when eta is lagged, as in the iterations of App. B, and above Delta = (1 - sin phi)/tau.
    #[inline]
    pub fn stress(&self, p: f64, eta: f64, g: &Gradients) -> Stress {
        let delta = g.delta_centre();
        let tensile = eta * delta > p;
        let eta = if self.tension_cutoff && tensile {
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
