//! Benchmarks of the solver as a whole: speed against error ([`work_precision`]).

pub mod work_precision;
