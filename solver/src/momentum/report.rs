//! What one step's momentum solve did, and why its nonlinear loop stopped.

use crate::settings::SolverSettings;

/// Why a step's nonlinear loop stopped.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NonlinearStop {
    /// The scaled residual fell below `pseudo_tolerance`.
    #[default]
    Converged,
    /// `max_pseudo_iterations` reached.
    IterationLimit,
    /// The residual stayed within 0.1 % of one value for `STALL_WINDOW` iterations: the
    /// iteration has reached what double precision resolves and cannot progress. (Newton's
    /// global phase can plateau for several iterations, but not to three digits.)
    Stalled,
    /// The residual became NaN or infinite.
    NonFinite,
}

/// Iterations over which an unchanging residual counts as stalled.
pub const STALL_WINDOW: usize = 6;

/// Whether a residual history has stalled (see [`NonlinearStop::Stalled`]).
pub fn stalled(history: &[f64]) -> bool {
    let n = history.len();
    if n <= STALL_WINDOW {
        return false;
    }
    let last = history[n - 1];
    history[n - 1 - STALL_WINDOW..].iter().all(|&r| (r - last).abs() <= 1e-3 * last)
}

/// What the momentum solve of one step did.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MomentumReport {
    pub pseudo_iterations: u32,
    pub converged: bool,
    pub stop: NonlinearStop,
    /// Final scaled nonlinear residual (m/s) and the flat node index where it is largest.
    pub residual: f64,
    pub residual_node: usize,
    /// Scaled nonlinear residual before the first and after every pseudo-time iteration.
    pub residual_history: Vec<f64>,
    pub linear_solves: u32,
    /// Largest and total SOR sweeps (0 for the direct solver).
    pub max_sweeps: u32,
    pub total_sweeps: u64,
    /// Linear solves that hit `max_sor_sweeps`.
    pub linear_unconverged: u32,
    /// Newton line searches that found no decrease of the potential (the full step was taken).
    pub line_search_failures: u32,
    /// Halvings of the Newton step that the accepted line searches made, summed over the
    /// iterations (0 when every iteration took the full step).
    #[serde(default)]
    pub line_search_halvings: u32,
    /// Largest scaled residual a linear solve ended with (m/s).
    pub max_linear_residual: f64,
}

impl MomentumReport {
    /// Record the final residual and why the loop stopped.
    pub fn finish(&mut self, residual: f64, node: usize, s: &SolverSettings) {
        self.converged = residual < s.pseudo_tolerance;
        self.stop = if self.converged {
            NonlinearStop::Converged
        } else if !residual.is_finite() {
            NonlinearStop::NonFinite
        } else if self.pseudo_iterations >= s.max_pseudo_iterations {
            NonlinearStop::IterationLimit
        } else {
            NonlinearStop::Stalled
        };
        self.residual = residual;
        self.residual_node = node;
    }
}
