//! The paper's nonlinear method (App. B; Zhang & Hibler 1997): a pseudo-time loop of two
//! decoupled, linearised levels. Each pseudo-time iteration k, from the latest iterate
//! u^(k-1) (u^(0) = u^n):
//! 1. level 1: eta and the water-drag coefficient D = c_w rho_w |U_w - u| from u^(k-1); solve
//!    the u equation with v^(k-1) in the cross terms, then the v equation with the new u;
//! 2. u^c = (u_1 + u^(k-1)) / 2 (Eq. B.2); eta and D from u^c;
//! 3. level 2: the same two solves give u^(k).
//!
//! At k = 1 this is the paper's scheme (eta from u^n, then from u^c); the later iterations
//! relinearise on the latest iterate, so that the fixed point is the backward-Euler solution of
//! Eq. 2.1. Each level's system is one velocity component:
//!   (diag(A_n (M/dt + D)) + K) u = A_n [M u^n/dt - M adv^n + D U_w + tau_a] + f^expl,
//! K the implicit viscous operator and f^expl the pressure gradient and cross terms of
//! [`crate::stress_divergence::explicit_forces`].

use super::iteration::NonlinearIteration;
use super::problem::Momentum;
use super::report::MomentumReport;
use super::work::Work;
use crate::grid::CENTRE;
use crate::linear::{LinearError, StopReason, SymmetricSystem};
use crate::rheology::viscosities;
use crate::stress_divergence::{explicit_forces, viscous_stencil, Component};

/// The loop's scratch: level 1's answer and the midpoint u^c.
pub struct ZhangHibler {
    u1: Vec<f64>,
    v1: Vec<f64>,
    uc: Vec<f64>,
    vc: Vec<f64>,
}

impl ZhangHibler {
    pub fn new(nodes: usize) -> ZhangHibler {
        ZhangHibler { u1: vec![0.0; nodes], v1: vec![0.0; nodes], uc: vec![0.0; nodes], vc: vec![0.0; nodes] }
    }
}

impl NonlinearIteration for ZhangHibler {
    fn next_iter(
        &mut self,
        m: &Momentum,
        u: &mut [f64],
        v: &mut [f64],
        work: &mut Work,
        report: &mut MomentumReport,
    ) -> Result<(), LinearError> {
        self.u1.copy_from_slice(u);
        self.v1.copy_from_slice(v);
        level(m, u, v, &mut self.u1, &mut self.v1, work, report)?;
        for n in 0..u.len() {
            self.uc[n] = 0.5 * (self.u1[n] + u[n]);
            self.vc[n] = 0.5 * (self.v1[n] + v[n]);
        }
        // Level 2 starts from level 1's answer and takes its cross terms from it.
        level(m, &self.uc, &self.vc, &mut self.u1, &mut self.v1, work, report)?;
        u.copy_from_slice(&self.u1);
        v.copy_from_slice(&self.v1);
        Ok(())
    }
}

/// One level of App. B: eta and D from (ul, vl); u then v solved, each with the newest other.
fn level(
    m: &Momentum,
    ul: &[f64],
    vl: &[f64],
    u: &mut [f64],
    v: &mut [f64],
    work: &mut Work,
    report: &mut MomentumReport,
) -> Result<(), LinearError> {
    let g = m.grid;
    let mut eta = std::mem::take(&mut work.eta_lin);
    viscosities(g, m.rheology, m.pressure, ul, vl, &mut eta);
    viscous_stencil(g, &eta, &mut work.stencil);
    let mut sys = work.take_system(1);
    sys.clear();
    for i in 0..g.nx {
        for j in 0..g.ny {
            if eta[g.cell(i, j)] > 0.0 {
                sys.couple_cell(g.corners(i, j));
            }
        }
    }
    let mut linear = work.take_linear(m.settings);
    let mut result = Ok(());
    for comp in [Component::U, Component::V] {
        assemble(m, comp, &eta, (ul, vl), (&*u, &*v), &mut sys, work);
        let x = match comp {
            Component::U => &mut *u,
            Component::V => &mut *v,
        };
        match linear.solve(&sys, x) {
            Ok(out) => {
                let residual = out.residual.unwrap_or_else(|| sys.scaled_residual(x).0);
                report.linear_solves += 1;
                report.max_sweeps = report.max_sweeps.max(out.iterations);
                report.total_sweeps += out.iterations as u64;
                report.max_linear_residual = report.max_linear_residual.max(residual);
                if out.reason == StopReason::IterationLimit {
                    report.linear_unconverged += 1;
                }
            }
            Err(e) => {
                result = Err(e);
                break;
            }
        }
    }
    work.put_linear(m.settings, linear);
    work.system = Some(sys);
    work.eta_lin = eta;
    result
}

/// Assemble the system for one component with eta and D from `(ul, vl)` (the linearisation
/// point) and the other component taken from `(u, v)`.
fn assemble(
    m: &Momentum,
    comp: Component,
    eta: &[f64],
    (ul, vl): (&[f64], &[f64]),
    (u, v): (&[f64], &[f64]),
    sys: &mut SymmetricSystem,
    work: &mut Work,
) {
    let g = m.grid;
    let nd = m.nodes;
    explicit_forces(g, m.pressure, eta, u, v, comp, &mut work.expl);
    // The shock viscosity lagged on the latest iterate (a Picard step, like eta here).
    crate::shock_viscosity::add_component_forces(g, m.shock_viscosity, u, v, comp == Component::U, &mut work.expl);
    let (old, adv, fixed, w, air) = match comp {
        Component::U => {
            (m.u_old, &m.advection.adv_u, &nd.fixed_u, m.forcing.water[0], m.forcing.air_stress.map_or(0.0, |a| a[0]))
        }
        Component::V => {
            (m.v_old, &m.advection.adv_v, &nd.fixed_v, m.forcing.water[1], m.forcing.air_stress.map_or(0.0, |a| a[1]))
        }
    };
    for n in 0..g.nodes() {
        let (mass, a) = (nd.mass[n], nd.area[n]);
        let d = m.drag(ul[n], vl[n]);
        sys.fixed[n] = fixed[n];
        sys.scale[n] = a * (mass / m.dt + d);
        let row = sys.stencil_mut(n);
        row.copy_from_slice(&work.stencil[n]);
        row[CENTRE] += a * (mass / m.dt + d);
        sys.rhs[n] = a * (mass * old[n] / m.dt - adv[n] + d * w + air) + work.expl[n];
    }
}
