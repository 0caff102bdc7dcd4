//! The verification checks, one file each; [`crate::check::suite`] lists them in the order
//! `icepic verify` runs them. Beside them, [`jam`]: the one-dimensional ice jam, an exact
//! solution of the model compared with a run (`harness/tests/jam.rs`).

pub mod free_drift;
pub mod grid_convergence;
pub mod jam;
pub mod mass_conservation;
pub mod mirror_symmetry;
pub mod solver_convergence;
pub mod stress_ratio;
pub mod threshold_rate;
