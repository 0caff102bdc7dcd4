//! The check infrastructure: the typed result every check returns ([`CheckResult`] and its
//! parts), the size levels and the run loop of the checks ([`runner`]), the list that
//! `icepic verify` runs ([`suite`]), the claims known to fail ([`known_failures`]), the gate
//! over a result set ([`gate`]) and the grid convergence index ([`gci`]).

pub mod gate;
pub mod gci;
pub mod known_failures;
mod result;
pub mod runner;
pub mod suite;

pub use gate::render_summary;
pub use result::*;
