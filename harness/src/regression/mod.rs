//! Regression tests of whole runs: the golden force histories ([`golden`]) and the catalogue of
//! hard cases ([`hard_cases`]).

pub mod golden;
pub mod hard_cases;
