//! The linear-solver seam. Both nonlinear methods of [`crate::momentum`] assemble a symmetric
//! positive definite system on the velocity nodes into a [`SymmetricSystem`], by global unknown
//! (dof) indices, and hand it to a [`LinearSolver`]:
//! - the Zhang-Hibler levels (App. B): one velocity component, one dof per node,
//!   (diag(area (M/dt + D)) + K) x = b with K the Q1 viscous operator;
//! - Newton: both components, two dofs per node (dof 2n = u, 2n + 1 = v of node n), the
//!   tangent of the step's potential;
//! - Newton with the floe-length law ([`crate::momentum::floe_length`]): three dofs per node,
//!   u, v and the smoothed rate g of the cell whose lower-left corner the node is (fixed where
//!   that cell has no ice or does not exist); g couples to its cell's corners and to its four
//!   face neighbours, all inside the node's 9-point neighbourhood.
//!
//! Fixed (Dirichlet, x = 0) dofs are the structure mask and, for v, the side walls. Every
//! coupling lies in a node's 9-point neighbourhood (the Q1 stencil), which the storage uses.
//!
//! Adding a solver is one file here and one arm of [`crate::settings::LinearMethod`] (and of
//! [`solver_for`]).

pub mod banded;
pub mod seam;
pub mod sor;
pub mod sparse;

pub use seam::{LinearError, LinearOutcome, LinearSolver, StopReason, SymmetricSystem};

use crate::settings::{LinearMethod, SolverSettings};

/// The solver the settings name.
pub fn solver_for(s: &SolverSettings) -> Box<dyn LinearSolver> {
    match s.linear {
        LinearMethod::Direct => Box::new(banded::BandedCholesky::new(s.factorisation)),
        LinearMethod::Sor => {
            Box::new(sor::PointSor { omega: s.sor_omega, tolerance: s.linear_tolerance, max_sweeps: s.max_sor_sweeps })
        }
        LinearMethod::SparseCholesky => Box::new(sparse::SparseCholesky::new(sparse::SparseOrdering::NestedDissection)),
    }
}
