//! icepic-harness: verification, regression and validation checks for the icepic solver. Each
//! check runs the solver on scenes it builds and returns typed results ([`report::CheckResult`]);
//! `icepic verify` and `cargo test` call the same checks.

pub mod convergence;
pub mod free_drift;
pub mod gci;
pub mod golden;
pub mod grid_convergence;
pub mod hard_cases;
pub mod jam;
pub mod kulluk;
pub mod mass_conservation;
pub mod mirror_symmetry;
pub mod recording;
pub mod report;
pub mod runner;
pub mod solver_convergence;
pub mod stress_ratio;
pub mod study;
pub mod suite;
pub mod threshold_rate;
pub mod work_precision;
