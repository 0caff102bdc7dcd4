//! icepic-harness: verification, regression and validation checks for the icepic solver, and
//! the run files they read and write. Each check runs the solver on scenes it builds and returns
//! typed results ([`check::CheckResult`]); `icepic verify` and `cargo test` call the same checks.
//!
//! - [`check`]: what a check is and how it runs (result types, the size levels and run loop, the
//!   suite of `icepic verify`, the grid convergence index);
//! - [`checks`]: the verification checks themselves, one file each;
//! - [`regression`]: golden force histories and the hard-case catalogue;
//! - [`record`]: the MCAP run file (writing, reading, channel schemas, field snapshots);
//! - [`study`]: the paper's parametric study (section 4) and its Slurm arrays;
//! - [`uncertainty`]: a scene's design force with its numerical uncertainty (three grids, GCI);
//! - [`validation`]: comparisons with field data (the Kulluk);
//! - [`force_metrics`]: the peak, plateau mean and L2 error of a force history, one definition
//!   each;
//! - [`design_force`]: the design load of a run (which force method, sign, whether the peak is
//!   bracketed);
//! - [`paper`]: the paper's published numbers (Tables 1-2, Eq. 4.4, the Kulluk field data);
//! - [`json`]: NaN as `null` in the JSON files, read back as NaN;
//! - [`files`]: the atomic file write every output goes through;
//! - [`mod@bench`]: the work-precision report of `icepic bench speed-error`.

pub mod bench;
pub mod check;
pub mod checks;
pub mod design_force;
pub mod files;
pub mod force_metrics;
pub mod json;
pub mod paper;
pub mod record;
pub mod regression;
pub mod study;
pub mod uncertainty;
pub mod validation;
