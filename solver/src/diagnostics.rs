//! What a step reports beside the force: its diagnostics (momentum solve, volumes, ridging,
//! stage times, the splitting-error estimate) and the attempts the adaptive controller rejected
//! before it ([`crate::step_control`]). Plain data, written by [`crate::simulation`], read by
//! [`crate::run`] and every observer.

use crate::force::ForceSample;
use crate::momentum::MomentumReport;

/// Wall-clock seconds per stage of one step.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StageTimes {
    pub advect: f64,
    pub particles_to_grid: f64,
    pub ridging: f64,
    pub pressure: f64,
    pub momentum: f64,
    pub force: f64,
}

/// What one step did, beside the force.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepDiagnostics {
    pub step: usize,
    pub t: f64,
    /// The step's time step (s): `time.dt`, or the adaptive controller's ([`crate::step_control`]).
    #[serde(default)]
    pub dt: f64,
    /// Attempts at this step that the adaptive controller rejected, in order, each retried from
    /// the saved state with dt halved (empty for a fixed step).
    #[serde(default)]
    pub rejected: Vec<RejectedAttempt>,
    pub momentum: MomentumReport,
    /// Ice volume on the particles and on the grid (sum h A dx dy), and the outflow so far (m^3).
    pub particle_volume: f64,
    pub grid_volume: f64,
    pub outflow_volume: f64,
    /// Total particle area (m^2) and the largest grid concentration after ridging.
    pub particle_area: f64,
    pub max_concentration: f64,
    /// Ridging in this step: cells capped and area removed (m^2); particle volume before and
    /// after the correction (m^3).
    pub ridged_cells: usize,
    pub ridged_area: f64,
    pub ridging_volume_change: f64,
    pub particles: usize,
    pub times: StageTimes,
    /// The step's splitting-error estimate, the relative change of the pressure over the step
    /// ([`crate::pressure::relative_change`]; 0 at the first step).
    #[serde(default)]
    pub pressure_change: f64,
}

/// One step's outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    pub force: ForceSample,
    pub diagnostics: StepDiagnostics,
}

/// Why an attempt was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RejectReason {
    /// The solve ended above [`crate::simulation::DIVERGED_RESIDUAL`].
    Diverged,
    /// The solve ended above the tolerance but below [`crate::simulation::DIVERGED_RESIDUAL`].
    Unconverged,
    /// A linear system was not positive definite.
    NotPositiveDefinite,
    /// A non-finite velocity, residual or force.
    NonFinite,
    /// The step's splitting-error estimate exceeded `time.max_pressure_change`.
    PressureChange,
}

/// One rejected attempt at a step.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RejectedAttempt {
    /// The attempted time step (s).
    pub dt: f64,
    pub reason: RejectReason,
    /// The solve's final scaled residual (m/s); 0 where the solve gave none.
    pub residual: f64,
    /// The attempt's splitting-error estimate ([`crate::pressure::relative_change`]); 0 where
    /// the attempt stopped before its pressure stage.
    #[serde(default)]
    pub pressure_change: f64,
}
