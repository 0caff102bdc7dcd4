//! Running scenes for the checks: the size levels, the reduced base case, and a run loop that
//! keeps whatever a check needs (forces, diagnostics, or its own per-step observations) and turns
//! a failed run into data instead of a panic.

use std::ops::ControlFlow;

use icepic_solver::diagnostics::StepRecord;
use icepic_solver::{ForceSample, Scene, Simulation, State, StepDiagnostics, Summary};
use serde::{Deserialize, Serialize};

use crate::force_metrics;

/// How big the checks' runs are. `Test` is what `cargo test` runs, `Quick` is
/// `icepic verify --quick` (under a minute in release), `Standard` is `icepic verify` (a few
/// minutes), `Full` is `Standard` plus the 2.5 m grid of the grid-convergence study (`--full`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Level {
    Test,
    Quick,
    Standard,
    Full,
}

impl Level {
    /// Simulated time of the reduced base case (s): enough for the ice (which starts touching
    /// the structure) to load it. The paper's peak near 120 s is beyond these runs: the checks
    /// test properties of every step, not the peak's value.
    pub fn base_duration(self) -> f64 {
        match self {
            Level::Test => 10.0,
            Level::Quick => 20.0,
            Level::Standard | Level::Full => 60.0,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Level::Test => "test",
            Level::Quick => "quick",
            Level::Standard => "standard",
            Level::Full => "full",
        }
    }
}

/// Apply an override that the harness knows to be valid.
pub fn set(scene: &Scene, assignment: &str) -> Scene {
    scene.with_override(assignment).unwrap_or_else(|e| panic!("harness override {assignment}: {e}"))
}

/// The step (s) of every check's scene: 1 s (the paper gives none), at which the checks' bounds and the
/// known failures' bands were measured. Fixed here, not taken from the scene default (a 3 s
/// step, chosen for the base case's speed against its error: the book's Performance page), so
/// that a change of the user's default does not move what the checks compare.
pub const CHECK_DT: f64 = 1.0;

/// The default scene at a fixed step of [`CHECK_DT`] (see [`base_case`]) changed by `edit`,
/// validated (the harness's scenes are valid by design).
pub fn scene_with(edit: impl FnOnce(&mut Scene)) -> Scene {
    let mut s = Scene::default();
    s.time.adaptive = false;
    s.time.dt = CHECK_DT;
    edit(&mut s);
    if let Err(e) = s.validate() {
        panic!("harness scene: {e}");
    }
    s
}

/// The paper's base case (circle, 130 x 50 cells of 10 m, phi = 40 deg, ...) reduced for the
/// checks: 20 m cells, 8 particles per cell at concentration 1, the level's duration and cap.
/// Everything physical is the paper's. The step is fixed at [`CHECK_DT`] (`time.adaptive = false`): the checks
/// compare runs that differ in one setting (a cap, a floor, the grid) step for step, and an
/// unconverged step must show as one, not be retried at a smaller dt. The controller is tested
/// in solver/tests/step_control.rs and used by the jam claims and the robustness sweep.
pub fn base_case(level: Level) -> Scene {
    let s = Scene::default();
    let s = set(&s, "time.adaptive=false");
    let s = set(&s, &format!("time.dt={CHECK_DT}"));
    let s = set(&s, "domain.cell_size=20");
    let s = set(&s, "ice.particles_per_cell=8");
    let s = set(&s, &format!("time.duration={}", level.base_duration()));
    s
}

/// One run as the checks keep it.
#[derive(Debug, Clone)]
pub struct Run {
    pub scene: Scene,
    pub forces: Vec<ForceSample>,
    pub diagnostics: Vec<StepDiagnostics>,
    pub summary: Summary,
    /// The ice volume at t = 0 (m^3); 0 when the run did not complete a step.
    pub initial_volume: f64,
    /// Why the run stopped early, if it did (a non-finite value, a bad scene).
    pub error: Option<String>,
    pub wall_seconds: f64,
}

impl Run {
    pub fn completed(&self) -> bool {
        self.error.is_none()
    }
    /// The peak of Fx ([`force_metrics::peak_fx`]), NaN for a run without steps.
    pub fn peak_fx(&self) -> f64 {
        force_metrics::peak_fx(&self.forces).value
    }
    /// The plateau mean of Fx ([`force_metrics::plateau_mean_fx`]).
    pub fn plateau_mean_fx(&self) -> f64 {
        force_metrics::plateau_mean_fx(&self.forces, &self.scene)
    }
    pub fn total_pseudo_iterations(&self) -> u64 {
        self.diagnostics.iter().map(|d| d.momentum.pseudo_iterations as u64).sum()
    }
    pub fn total_sweeps(&self) -> u64 {
        self.diagnostics.iter().map(|d| d.momentum.total_sweeps).sum()
    }
    /// "ok", or the error, shortened for a table.
    pub fn status(&self) -> String {
        match &self.error {
            None => "ok".into(),
            Some(e) => e.chars().take(60).collect(),
        }
    }
}

/// Run a scene to its duration.
pub fn run(scene: &Scene) -> Run {
    run_observed(scene, |_, _, _| {})
}

/// Run a scene, calling `observe(sim, state, record)` after every step.
pub fn run_observed(scene: &Scene, mut observe: impl FnMut(&Simulation, &State, &StepRecord)) -> Run {
    let mut initial_volume = 0.0;
    let result = Simulation::run_with(scene, |sim, state, rec| {
        initial_volume = state.initial_volume;
        observe(sim, state, rec);
        ControlFlow::Continue(())
    });
    let (out, error) = match result {
        Ok(out) => (out, None),
        Err(stopped) => (stopped.output, Some(stopped.error.to_string())),
    };
    Run {
        scene: scene.clone(),
        forces: out.forces,
        diagnostics: out.diagnostics,
        wall_seconds: out.summary.wall_seconds,
        summary: out.summary,
        initial_volume,
        error,
    }
}

/// Quantiles of a sample (sorted copy); `q` in [0, 1], nearest-rank.
pub fn quantile(xs: &[f64], q: f64) -> f64 {
    if xs.is_empty() {
        return f64::NAN;
    }
    let mut v = xs.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let k = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
    v[k]
}
