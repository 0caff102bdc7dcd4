//! The hard-case catalogue (`scenes/hard/*.toml`): run one scene step by step and classify what
//! happened. A run passes when it completes with
//! - finite fields after every step (node velocities, pressure, viscosity, particle positions,
//!   areas and volumes, the force sample),
//! - ice volume conserved: |particle volume + outflow - initial| / initial <= [`VOLUME_TOLERANCE`]
//!   after every step (absolute when there is no ice),
//! - concentration <= 1 after the ridging correction (the correction caps it at exactly 1),
//! - every pseudo-time loop converged (`Summary::unconverged_solves == 0`).
//!
//! Stopping early with a [`RunError`] (which names the stage, step and location) is classified
//! as such, provided the invariants held up to the stop; whether a file may stop, and what else
//! its run must show (its opening comment's claims), is in [`super::hard_expectations`]. A
//! panic is always a failure: it is caught and reported.

use std::ops::ControlFlow;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::Instant;

use icepic_solver::grid::Grid;
use icepic_solver::{ForceSample, RunError, RunOutput, Scene, SceneError, Simulation, Summary};

/// Relative volume error allowed after any step. Particle volumes never change (ridging shrinks
/// areas only), so the only error is the order of summation over at most ~1e6 particles:
/// ~1e6 x 1.1e-16 = 1e-10 worst case, ~1e-13 in practice for the catalogue's sizes.
pub const VOLUME_TOLERANCE: f64 = 1e-12;

/// Largest grid concentration allowed after ridging. The correction sets capped cells to
/// exactly 1.0, so no round-off allowance is needed.
pub const MAX_CONCENTRATION: f64 = 1.0;

/// What one catalogue run showed.
#[derive(Debug, Clone, PartialEq)]
pub struct HardCaseReport {
    /// Steps completed (of `steps_planned`).
    pub steps: usize,
    pub steps_planned: usize,
    /// The first step and quantity that was not finite, if any.
    pub non_finite: Option<String>,
    /// Largest relative volume error over the steps completed.
    pub max_volume_error: f64,
    /// Largest grid concentration after ridging over the steps completed.
    pub max_concentration: f64,
    /// Steps whose nonlinear loop ended above `solver.pseudo_tolerance` (at its iteration limit,
    /// or stalled): `Summary::unconverged_solves`.
    pub unconverged_solves: usize,
    /// Largest final nonlinear residual (m/s).
    pub max_final_residual: f64,
    /// The peak of Fx over the steps completed ([`crate::force_metrics::peak_fx`]; NaN if none).
    pub peak_fx: f64,
    /// The force samples of the steps completed.
    pub forces: Vec<ForceSample>,
    /// Largest node speed |(u, v)| after any step (m/s).
    pub max_speed: f64,
    /// Cells the ridging correction capped, summed over the steps.
    pub ridged_cells: usize,
    /// Ice volume at the start (m^3) and particles after the last step completed.
    pub initial_volume: f64,
    pub final_particles: usize,
    /// The fields after the last step completed (for the catalogue's claims on where the ice is
    /// and how it moves).
    pub last: Option<LastFields>,
    /// Headline numbers of the steps completed.
    pub summary: Summary,
    /// The run stopped with this error.
    pub error: Option<RunError>,
    /// The run panicked with this message.
    pub panic: Option<String>,
    pub wall_seconds: f64,
}

/// The fields after a run's last completed step.
#[derive(Debug, Clone, PartialEq)]
pub struct LastFields {
    pub grid: Grid,
    /// Node velocities (m/s).
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    /// Cell concentrations after ridging.
    pub concentration: Vec<f64>,
}

/// The classification of a [`HardCaseReport`].
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Completed with every property of the module doc.
    Passed,
    /// Stopped with a clear error, the invariants holding until then.
    StoppedCleanly(String),
    /// Anything else: each reason says which property failed and by how much.
    Failed(Vec<String>),
}

impl Outcome {
    pub fn is_failure(&self) -> bool {
        matches!(self, Outcome::Failed(_))
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            Outcome::Passed => f.write_str("PASS"),
            Outcome::StoppedCleanly(e) => write!(f, "STOPPED (clean error): {e}"),
            Outcome::Failed(reasons) => write!(f, "FAIL: {}", reasons.join("; ")),
        }
    }
}

impl HardCaseReport {
    /// Failures of the properties that must hold whatever the solver's convergence: no panic,
    /// finite fields, volume conserved, concentration capped.
    pub fn invariant_failures(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(p) = &self.panic {
            out.push(format!("panicked after {} steps: {p}", self.steps));
        }
        if let Some(n) = &self.non_finite {
            out.push(format!("non-finite {n}"));
        }
        if self.max_volume_error.is_nan() || self.max_volume_error > VOLUME_TOLERANCE {
            out.push(format!("volume error {:.3e} > {VOLUME_TOLERANCE:e}", self.max_volume_error));
        }
        if self.max_concentration.is_nan() || self.max_concentration > MAX_CONCENTRATION {
            out.push(format!("concentration {} > {MAX_CONCENTRATION}", self.max_concentration));
        }
        out
    }

    /// Failure of the convergence property, if any.
    pub fn convergence_failure(&self) -> Option<String> {
        (self.unconverged_solves > 0).then(|| {
            format!(
                "pseudo-time loop unconverged in {}/{} steps (largest final residual {:.3e} m/s)",
                self.unconverged_solves, self.steps, self.max_final_residual
            )
        })
    }

    pub fn outcome(&self) -> Outcome {
        let mut reasons = self.invariant_failures();
        reasons.extend(self.convergence_failure());
        if !reasons.is_empty() {
            return Outcome::Failed(reasons);
        }
        match &self.error {
            Some(e) => Outcome::StoppedCleanly(e.to_string()),
            None => Outcome::Passed,
        }
    }
}

/// Run `scene` to its duration (or its first error), checking the invariants after each step.
/// Never panics: a panic inside the solver is caught and reported.
pub fn run_hard_case(scene: &Scene) -> HardCaseReport {
    let clock = Instant::now();
    let mut report = HardCaseReport {
        steps: 0,
        steps_planned: scene.steps(),
        non_finite: None,
        max_volume_error: 0.0,
        max_concentration: 0.0,
        unconverged_solves: 0,
        max_final_residual: 0.0,
        peak_fx: f64::NAN,
        forces: Vec::new(),
        max_speed: 0.0,
        ridged_cells: 0,
        initial_volume: 0.0,
        final_particles: 0,
        last: None,
        summary: Summary::default(),
        error: None,
        panic: None,
        wall_seconds: 0.0,
    };
    // The observer keeps the steps too, so that a panic still reports the steps before it.
    let mut out = RunOutput::default();
    let mut initial_volume = 0.0;
    let result = catch_unwind(AssertUnwindSafe(|| {
        Simulation::run_with(scene, |sim, state, rec| {
            initial_volume = state.initial_volume;
            let d = &rec.diagnostics;
            report.steps = state.step;
            let drift = (d.particle_volume + d.outflow_volume - initial_volume).abs();
            let error = if initial_volume > 0.0 { drift / initial_volume } else { drift };
            report.max_volume_error = report.max_volume_error.max(error);
            report.max_concentration = report.max_concentration.max(d.max_concentration);
            if report.non_finite.is_none() {
                report.non_finite =
                    first_non_finite(sim, state, &rec.force).map(|q| format!("{q} after step {}", state.step));
            }
            report.ridged_cells += d.ridged_cells;
            report.final_particles = state.particles.len();
            let speed = state.u.iter().zip(&state.v).map(|(u, v)| u.hypot(*v)).fold(0.0, f64::max);
            report.max_speed = report.max_speed.max(speed);
            report.last = Some(LastFields {
                grid: *sim.grid(),
                u: state.u.clone(),
                v: state.v.clone(),
                concentration: sim.ice().concentration.clone(),
            });
            out.forces.push(rec.force);
            out.diagnostics.push(rec.diagnostics.clone());
            ControlFlow::Continue(())
        })
    }));
    match result {
        Ok(Ok(_)) => {}
        Ok(Err(stopped)) => report.error = Some(stopped.error),
        Err(payload) => report.panic = Some(panic_message(payload.as_ref())),
    }
    report.wall_seconds = clock.elapsed().as_secs_f64();
    report.peak_fx = crate::force_metrics::peak_fx(&out.forces).value;
    report.forces = out.forces.clone();
    report.initial_volume = initial_volume;
    report.summary = Summary::of(&out, initial_volume, report.wall_seconds);
    report.unconverged_solves = report.summary.unconverged_solves;
    report.max_final_residual = report.summary.max_final_residual;
    report
}

/// The name of the first field holding a NaN or an infinity.
fn first_non_finite(
    sim: &Simulation,
    state: &icepic_solver::State,
    force: &icepic_solver::ForceSample,
) -> Option<&'static str> {
    let all = |v: &[f64]| v.iter().all(|x| x.is_finite());
    let p = &state.particles;
    let checks: [(&'static str, bool); 9] = [
        ("u", all(&state.u)),
        ("v", all(&state.v)),
        ("pressure", all(&state.pressure)),
        ("eta", all(sim.eta())),
        ("particle x", all(&p.x)),
        ("particle y", all(&p.y)),
        ("particle area", all(&p.area)),
        ("particle volume", all(&p.volume)),
        ("force", [force.fx, force.fy, force.fx_line, force.fy_line, force.max_stress].iter().all(|f| f.is_finite())),
    ];
    checks.iter().find(|(_, ok)| !ok).map(|(name, _)| *name)
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string panic payload)".into()
    }
}

/// `scenes/hard` of this source tree.
pub fn default_catalogue_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/hard")
}

/// One catalogue entry: its name (the file stem), its claim (the opening comment) and scene.
#[derive(Debug, Clone)]
pub struct HardCase {
    pub name: String,
    pub claim: String,
    pub scene: Scene,
}

/// Why a catalogue file could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CatalogueError {
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("{path}: {source}")]
    Scene { path: String, source: Box<SceneError> },
    #[error("{path}: the first line must be a comment stating what the scene tests and what a correct run must show")]
    NoClaim { path: String },
}

/// Load one catalogue file and apply `overrides` (e.g. a coarser grid for `cargo test`).
pub fn load_hard_case(path: &Path, overrides: &[&str]) -> Result<HardCase, CatalogueError> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CatalogueError::Io { path: shown.clone(), message: e.to_string() })?;
    let claim = match text.lines().next().and_then(|l| l.strip_prefix('#')) {
        Some(c) if !c.trim().is_empty() => c.trim().to_string(),
        _ => return Err(CatalogueError::NoClaim { path: shown }),
    };
    let scene = Scene::from_toml(&text)
        .and_then(|s| s.with_overrides(overrides))
        .map_err(|source| CatalogueError::Scene { path: shown.clone(), source: Box::new(source) })?;
    let name = path.file_stem().map_or(shown.clone(), |s| s.to_string_lossy().into_owned());
    Ok(HardCase { name, claim, scene })
}

/// Every `*.toml` in `dir`, sorted by name.
pub fn catalogue_files(dir: &Path) -> Result<Vec<PathBuf>, CatalogueError> {
    let io = |e: std::io::Error| CatalogueError::Io { path: dir.display().to_string(), message: e.to_string() };
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(io)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    Ok(files)
}
