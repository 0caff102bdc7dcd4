//! How we compute a scene: the `[solver]` table. None of these is physics; each is a numerical
//! choice the paper leaves open (K, drag, the time step, the solver's floors and iteration
//! limits are not in it), documented here once.

use serde::{Deserialize, Serialize};

use crate::error::SceneError;

/// How [`crate::linear::banded::BandMatrix::factor_with`] computes the Cholesky factor. Both give the same factor up
/// to round-off (they sum the same products in a different, fixed order), and each gives the
/// same bits on every run, thread count and x86-64 machine (plain SSE2 arithmetic, no FMA).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Factorisation {
    /// One dot product per entry of L, row after row (four partial sums per dot).
    RowDot,
    /// Rows in blocks of [`crate::linear::banded::ROW_BLOCK`], columns in pairs: each pass over k updates a 4 x 2 tile
    /// of dot products held in registers, so every loaded entry of L is used 2 or 4 times
    /// instead of once (about 0.4 loads per multiply-add instead of 1). Default.
    #[default]
    Tiled,
}

/// Linear solver for each decoupled system of App. B (one velocity component, one level).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LinearMethod {
    /// Banded Cholesky factorisation of the symmetric positive definite system: solves to
    /// round-off, so the pseudo-time loop alone decides convergence. Plain SSE2, so the same
    /// bits on every x86-64 machine.
    Direct,
    /// The paper's point successive over-relaxation (App. B), stopped on the scaled residual.
    Sor,
    /// Sparse Cholesky factorisation with a nested-dissection ordering
    /// ([`crate::linear::sparse`]): the same solution as `direct` to round-off, with fewer
    /// operations (the factor's fill grows as N log N for N unknowns instead of N^1.5), so the
    /// base case runs faster for the same force. Default. Timings: the book's Performance page.
    SparseCholesky,
}

/// The nonlinear iteration for each step's momentum equations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NonlinearMethod {
    /// The paper's scheme (App. B, Zhang & Hibler 1997): two decoupled, linearised levels per
    /// pseudo-time iteration, viscosities lagged (a Picard iteration).
    ZhangHibler,
    /// Newton's method with a line search on the step's convex potential (see
    /// [`crate::momentum::newton`]); u and v solved together with the consistent tangent.
    Newton,
}

/// Which velocity a node's ice brings into the step, the u^n of the inertia term
/// M (u^{n+1} - u^n) / dt once the momentum advection of App. B is added (see
/// [`crate::momentum_advection`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MomentumTransport {
    /// The node's own velocity at its departure point, u^n(x_d), the grid-side reading of the
    /// paper's lagged advection terms.
    SemiLagrangian,
    /// The mass-weighted velocity of the particles around the node: each particle carries a
    /// velocity, deposited with its volume by the weights of Eq. A.6 and updated by the grid's
    /// increment after the solve, so the transport conserves momentum
    /// ([`crate::particle_momentum`]). It brings the one-dimensional jam's wall force closer to
    /// the exact jam, but raises the 2-D force without changing its decline under refinement,
    /// so it is not the default: the paper's scheme is the grid-side one. Measurements: the
    /// book's page on the exact one-dimensional jam.
    Particles,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverSettings {
    /// Nonlinear iteration: `zhang_hibler` (the paper's) or `newton`.
    pub nonlinear: NonlinearMethod,
    /// Linear solver: for each level of App. B, or for Newton's tangent (`direct` or
    /// `sparse_cholesky`).
    pub linear: LinearMethod,
    /// Nonlinear iterations (App. B's pseudo-time iterations, or Newton iterations) at most per
    /// step. 60 leaves Newton ample room on the base case; the Zhang-Hibler loop needs far
    /// more at small `delta_min` and is best run with a larger limit.
    pub max_pseudo_iterations: u32,
    /// The nonlinear loop stops when the residual of Eq. 2.1 at the current velocities and
    /// viscosities, scaled to a velocity by the node's inertia and drag (|R| / (A (M/dt + D)),
    /// m/s), is below this at every node. 1e-5 m/s is 2e-5 of the base-case drift, so a
    /// residual of that size at every structure node is far below the force's other errors.
    pub pseudo_tolerance: f64,
    /// Point SOR relaxation factor (paper silent; 1 < omega < 2 over-relaxes).
    pub sor_omega: f64,
    /// Point SOR sweeps at most per linear solve.
    pub max_sor_sweeps: u32,
    /// Point SOR stops when the linear residual scaled the same way is below this (m/s).
    pub linear_tolerance: f64,
    /// Mean ice thickness floor (m) for the mass of open-water nodes (section 2.3: "a minimum
    /// value of ice thickness at such nodes"); 0.05 m as MITgcm's HICE_reg.
    pub min_thickness: f64,
    /// Numerical floor on Delta (1/s) beside the rheology's e0: Delta = max(|e1 - e2|, e0,
    /// delta_min). It bounds eta = p sin(phi)/Delta at p sin(phi)/delta_min so that the
    /// systems stay solvable in double precision; 0 turns it off. Far below the floors where
    /// Newton stops converging and far above those where the force changes (the threshold-rate
    /// check varies it together with e0; measurements: the book's Convergence page).
    pub delta_min: f64,
    /// Keep the momentum advection terms of App. B (u du/dx + v du/dy, lagged on u^n).
    pub momentum_advection: bool,
    /// How the advection terms carry momentum: `semi_lagrangian` or `particles` (see
    /// [`MomentumTransport`]).
    pub momentum_transport: MomentumTransport,
    /// With `momentum_transport = "particles"`: the FLIP fraction of the particles' velocity
    /// update, in [0, 1] (1 pure FLIP, 0 pure PIC; see [`crate::particle_momentum`]). Default 1:
    /// each step of PIC's share smooths the velocity by the two maps, which changes the force.
    pub flip: f64,
    /// Coefficient c_q of the shock viscosity in compressing cells (see
    /// [`crate::shock_viscosity`]), >= 0; 0 is the paper's scheme without it. Default 1: it
    /// brings the one-dimensional jam's wall force to the exact jam's and damps the ringing
    /// behind the front, and a larger c_q gives the same force (measurements: the book's page on
    /// the exact one-dimensional jam).
    pub shock_viscosity: f64,
    /// How the banded Cholesky factor of the direct solves (Newton's tangent, and
    /// `linear = "direct"`) is computed: `row_dot` (one dot product per entry) or `tiled` (4 x 2
    /// register tiles, which reuse each loaded entry of L). The two agree to round-off; each is
    /// bit-reproducible (see [`Factorisation`]). Default `tiled`, the faster (timings: the book's
    /// Performance page).
    pub factorisation: Factorisation,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            nonlinear: NonlinearMethod::Newton,
            linear: LinearMethod::SparseCholesky,
            max_pseudo_iterations: 60,
            pseudo_tolerance: 1e-5,
            sor_omega: 1.5,
            max_sor_sweeps: 2000,
            linear_tolerance: 1e-7,
            min_thickness: 0.05,
            delta_min: 1e-10,
            momentum_advection: true,
            momentum_transport: MomentumTransport::SemiLagrangian,
            flip: 1.0,
            shock_viscosity: 1.0,
            factorisation: Factorisation::Tiled,
        }
    }
}

/// The momentum advection of a run ([`crate::momentum_advection`]), from the scene's two keys
/// `solver.momentum_advection` (on or off) and `solver.momentum_transport` (which form).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transport {
    /// No advection terms (`momentum_advection = false`).
    Off,
    /// The node's velocity at its departure point (`momentum_transport = "semi_lagrangian"`).
    SemiLagrangian,
    /// The momentum the particles carry (`momentum_transport = "particles"`).
    Particles,
}

impl SolverSettings {
    /// The momentum advection the two keys select.
    pub fn transport(&self) -> Transport {
        match (self.momentum_advection, self.momentum_transport) {
            (false, _) => Transport::Off,
            (true, MomentumTransport::SemiLagrangian) => Transport::SemiLagrangian,
            (true, MomentumTransport::Particles) => Transport::Particles,
        }
    }

    /// Whether the particles carry momentum (the advection terms on, in the `particles` form).
    pub fn carries_momentum_on_particles(&self) -> bool {
        self.transport() == Transport::Particles
    }

    pub fn validate(&self) -> Result<(), SceneError> {
        use crate::error::check::*;
        if self.max_pseudo_iterations == 0 {
            return Err(SceneError::range("solver.max_pseudo_iterations", 0, "an integer >= 1"));
        }
        positive("solver.pseudo_tolerance", self.pseudo_tolerance)?;
        in_range_open("solver.sor_omega", self.sor_omega, 0.0, 2.0)?;
        if self.max_sor_sweeps == 0 {
            return Err(SceneError::range("solver.max_sor_sweeps", 0, "an integer >= 1"));
        }
        positive("solver.linear_tolerance", self.linear_tolerance)?;
        positive("solver.min_thickness", self.min_thickness)?;
        non_negative("solver.delta_min", self.delta_min)?;
        non_negative("solver.shock_viscosity", self.shock_viscosity)?;
        within("solver.flip", self.flip, 0.0, 1.0)?;
        // Newton's tangent couples u and v and is solved to round-off; an iterative linear solve
        // with its own tolerance would make the Newton step inexact without a rule for how
        // inexact (the paper's point SOR belongs to the decoupled levels of App. B).
        if self.nonlinear == NonlinearMethod::Newton && self.linear == LinearMethod::Sor {
            return Err(SceneError::range(
                "solver.linear",
                "\"sor\"",
                "\"sparse_cholesky\" or \"direct\" with solver.nonlinear = \"newton\" (\"sor\" needs solver.nonlinear = \"zhang_hibler\")",
            ));
        }
        Ok(())
    }
}
