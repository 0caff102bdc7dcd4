//! One step's momentum problem (Eq. 2.1): what it is made of, what a solve gives back, and how
//! it fails. The solve itself, by the method the settings name, is [`super::Momentum::solve`].

use super::nodes::NodeData;
use super::report::MomentumReport;
use crate::grid::Grid;
use crate::momentum_advection::MomentumAdvection;
use crate::rheology::MohrCoulomb;
use crate::settings::SolverSettings;

/// Drag forcing (Eq. 2.2, 2.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forcing {
    /// Water velocity U_w (m/s).
    pub water: [f64; 2],
    /// c_w rho_w (kg/m^3).
    pub water_drag: f64,
    /// Air stress c_a rho_a |U_a| U_a (N/m^2); `None` when there is no wind.
    pub air_stress: Option<[f64; 2]>,
}

/// The pieces of one step's momentum problem.
pub struct Momentum<'a> {
    pub grid: &'a Grid,
    pub rheology: &'a MohrCoulomb,
    pub settings: &'a SolverSettings,
    pub dt: f64,
    pub pressure: &'a [f64],
    /// Shock-viscosity coefficient zeta per cell (N s/m), see [`crate::shock_viscosity`].
    pub shock_viscosity: &'a [f64],
    pub nodes: &'a NodeData,
    /// The lagged momentum advection per node ([`crate::momentum_advection`]).
    pub advection: &'a MomentumAdvection,
    pub forcing: Forcing,
    pub u_old: &'a [f64],
    pub v_old: &'a [f64],
}

/// A momentum solve that could not proceed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MomentumError {
    /// A linear system was not positive definite in floating point (at this node).
    #[error("linear system not positive definite at node {node}")]
    NotPositiveDefinite { node: usize },
}

impl Momentum<'_> {
    /// Water drag coefficient D = c_w rho_w |U_w - u| (Eq. 2.3) at velocity (u, v).
    pub fn drag(&self, u: f64, v: f64) -> f64 {
        let [wx, wy] = self.forcing.water;
        self.forcing.water_drag * (wx - u).hypot(wy - v)
    }
}

/// What a momentum solve gives besides the velocities.
#[derive(Debug, Clone)]
pub struct Solved {
    pub report: MomentumReport,
    pub stress_forces: StressForces,
}

/// The stress-divergence force on each node at the solved velocities (N): of the rheology's
/// stress with eta(u^{n+1}), and of the shock viscosity ([`crate::stress_divergence`]). The force
/// stage sums it over the structure nodes ([`crate::force::mask_reaction`]).
#[derive(Debug, Clone, PartialEq)]
pub struct StressForces {
    pub fu: Vec<f64>,
    pub fv: Vec<f64>,
}
