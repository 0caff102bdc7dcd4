//! The momentum solve of one step: Eq. 2.1 on the velocity nodes, backward Euler in time with
//! the pressure fixed over the step, by one of two nonlinear methods:
//! - [`newton`]: Newton's method on the step's convex potential ([`potential`]), the default;
//! - [`zhang_hibler`]: the paper's pseudo-time loop of two linearised levels (App. B);
//! - [`floe_length`]: Newton's method for the law with a floe length (`rheology.floe_length`
//!   > 0), on velocities and a smoothed rate per ice cell.
//!
//! All three run in the loop of [`iteration`], stop on the scaled residual of [`residual`] and
//! report through [`report`]; their linear systems go through the seam of [`crate::linear`].
//!
//! Per node and component, in force units (N), with A_n the node's dual area:
//!   A_n [M (u - u^n)/dt + M (u u_x + v u_y)^n + D u - D U_w - tau_a] + (K u)_n = f^expl_n,
//! where K is the implicit viscous operator and f^expl the pressure gradient and cross terms
//! (see [`crate::stress_divergence`]). Two readings of App. B: Eq. B.1's cross term
//! d_y[eta d_x u^n] is read as d_y[eta d_x v^n] (the x equation's shear term couples to v), and
//! the advection terms carry the mass so that the units agree.

pub mod floe_length;
pub mod iteration;
pub mod newton;
pub mod nodes;
pub mod potential;
pub mod problem;
pub mod report;
pub mod residual;
pub mod work;
pub mod zhang_hibler;

pub use nodes::NodeData;
pub use problem::{Forcing, Momentum, MomentumError, Solved, StressForces};
pub use report::{stalled, MomentumReport, NonlinearStop, STALL_WINDOW};
pub use work::Work;

use crate::linear::LinearError;
use crate::settings::NonlinearMethod;

impl Momentum<'_> {
    /// Solve for u^{n+1}, v^{n+1} in place (they enter holding u^n, v^n) by the method the
    /// settings name, and leave eta(u^{n+1}) in `eta`; returns the report and the stress forces
    /// at u^{n+1} (the loop ends with the residual at the final velocities).
    pub fn solve(
        &self,
        u: &mut [f64],
        v: &mut [f64],
        eta: &mut [f64],
        work: &mut Work,
    ) -> Result<Solved, MomentumError> {
        let (result, dofs_per_node) = match self.settings.nonlinear {
            NonlinearMethod::ZhangHibler => {
                let mut method = zhang_hibler::ZhangHibler::new(self.grid.nodes());
                (iteration::iterate(self, &mut method, u, v, eta, work), 1)
            }
            NonlinearMethod::Newton if self.rheology.floe_length > 0.0 => {
                let mut method = floe_length::FloeNewton::new(self, u, v, &work.rates);
                let result = iteration::iterate(self, &mut method, u, v, eta, work);
                work.rates.clear();
                work.rates.extend_from_slice(method.rates());
                (result, floe_length::DOFS)
            }
            NonlinearMethod::Newton => {
                let mut method = newton::Newton::new(self, u, v);
                (iteration::iterate(self, &mut method, u, v, eta, work), 2)
            }
        };
        let report = result.map_err(|e| match e {
            LinearError::NotPositiveDefinite { dof } => {
                MomentumError::NotPositiveDefinite { node: dof / dofs_per_node }
            }
        })?;
        Ok(Solved { report, stress_forces: StressForces { fu: work.fu.clone(), fv: work.fv.clone() } })
    }
}
