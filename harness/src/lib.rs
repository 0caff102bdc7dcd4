//! icepic-harness: verification, regression and validation checks for the icepic solver.
//! The CLI (`icepic verify ...`) and `cargo test` call the same checks.

pub mod convergence;
pub mod golden;
pub mod hard_cases;
pub mod recording;
