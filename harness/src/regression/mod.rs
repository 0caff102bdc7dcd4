//! Regression tests of whole runs: the golden force histories ([`golden`]) and the catalogue of
//! hard cases ([`hard_cases`]) with what each file must show ([`hard_expectations`]), and the
//! robustness sweep ([`robustness`]).

pub mod golden;
pub mod hard_cases;
pub mod hard_expectations;
pub mod robustness;
