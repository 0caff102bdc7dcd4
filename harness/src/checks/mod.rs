//! The verification checks, one file each; [`crate::check::suite`] lists them in the order
//! `icepic verify` runs them.

pub mod free_drift;
pub mod grid_convergence;
pub mod mass_conservation;
pub mod mirror_symmetry;
pub mod solver_convergence;
pub mod stress_ratio;
pub mod threshold_rate;
