
pub mod convergence;
