//! The verification checks, one file each; [`crate::check::suite`] lists them in the order
//! `icepic verify` runs them. [`jam`] is the one-dimensional ice jam, an exact solution of the
//! model and its comparison with a run; [`jam_verification`] makes the claims of it.

pub mod force_methods;
pub mod free_drift;
pub mod grid_convergence;
pub mod jam;
pub mod jam_verification;
pub mod mass_conservation;
pub mod mirror_symmetry;
pub mod momentum_budget;
pub mod nodal_forces;
pub mod ridging_cap;
pub mod shear_layer;
pub mod shear_layer_reference;
pub mod solver_convergence;
pub mod stress_ratio;
pub mod tension_cutoff;
pub mod threshold_rate;
pub mod wall_reflection;
pub mod wind_angle;
pub mod wind_drift;
