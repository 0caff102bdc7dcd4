//! Running a plan: one scene per rayon task, one JSON result file per scene written atomically
//! (temporary file and rename) and named by the scene's hash, so that an interrupted study
//! resumes by skipping the files already there. Each scene runs on one thread by the
//! single-threaded solver, so a result does not depend on the number of threads.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use icepic_solver::{Scene, Simulation};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::plan::{result_file_name, PlannedScene, Point, Shard};
use crate::files::write_atomic;
use crate::force_metrics::{peak_fx, peak_of, plateau_mean_fx};
use crate::json::nan_if_null;

/// The `kind` of a result file.
pub const RESULT_KIND: &str = "icepic.study.result";
/// The `kind` of a plan file.
pub const PLAN_KIND: &str = "icepic.study.plan";

/// What a study keeps of one scene. Everything but `wall_seconds` is a deterministic function
/// of the scene and the solver build.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneResult {
    pub kind: String,
    pub key: String,
    pub point: Point,
    pub solver_version: String,
    /// The resolved scene, as TOML.
    pub scene: String,
    /// Peak of Fx, mask reaction (method a) (N), and its time (s); NaN (written as null) for a
    /// run that failed, as the other numbers.
    #[serde(deserialize_with = "nan_if_null")]
    pub peak_fx_newtons: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub peak_time_seconds: f64,
    /// Peak of Fx by the face line (method b) (N).
    #[serde(deserialize_with = "nan_if_null")]
    pub peak_fx_line_newtons: f64,
    /// Mean Fx (method a) over the plateau t in [T/2, T] (N).
    #[serde(deserialize_with = "nan_if_null")]
    pub plateau_fx_newtons: f64,
    pub steps: usize,
    pub unconverged_solves: usize,
    /// Why the run stopped early, if it did; such a result is kept (it is the scene's outcome)
    /// but left out of the fits.
    pub error: Option<String>,
    /// Fx (method a) per step (N), t = dt, 2 dt, ...
    pub fx: Vec<f64>,
    pub wall_seconds: f64,
}

impl SceneResult {
    pub fn ok(&self) -> bool {
        self.error.is_none() && self.peak_fx_newtons.is_finite() && self.peak_fx_newtons > 0.0
    }
    /// The result without its wall time, for comparing two runs of the same scene.
    pub fn without_timing(&self) -> SceneResult {
        SceneResult { wall_seconds: 0.0, ..self.clone() }
    }
    /// Whether two results of a scene agree, wall time aside; NaNs (a failed run) agree with
    /// NaNs, as their files do.
    pub fn same_result(&self, other: &SceneResult) -> bool {
        let json = |r: &SceneResult| serde_json::to_value(r.without_timing()).expect("results serialize");
        json(self) == json(other)
    }
}

/// The plan file written beside the results: every scene of the whole study (all shards), so
/// that a merge can tell what is missing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanFile {
    pub kind: String,
    pub design: String,
    pub resolution: String,
    pub overrides: Vec<String>,
    pub scenes: Vec<PlanEntry>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanEntry {
    pub key: String,
    pub point: Point,
}

/// Run one scene to its result.
pub fn run_scene(p: &PlannedScene) -> SceneResult {
    let clock = Instant::now();
    let out = Simulation::run(&p.scene, |_, _| {});
    let wall_seconds = clock.elapsed().as_secs_f64();
    let mut r = SceneResult {
        kind: RESULT_KIND.into(),
        key: p.key.clone(),
        point: p.point,
        solver_version: icepic_solver::VERSION.into(),
        scene: p.scene.to_toml(),
        peak_fx_newtons: f64::NAN,
        peak_time_seconds: f64::NAN,
        peak_fx_line_newtons: f64::NAN,
        plateau_fx_newtons: f64::NAN,
        steps: 0,
        unconverged_solves: 0,
        error: None,
        fx: Vec::new(),
        wall_seconds,
    };
    match out {
        Ok(o) => {
            let s = &o.summary;
            let peak = peak_fx(&o.forces);
            r.peak_fx_newtons = peak.value;
            r.peak_time_seconds = peak.t;
            r.peak_fx_line_newtons = peak_of(&o.forces, |f| f.fx_line).value;
            r.steps = s.steps;
            r.unconverged_solves = s.unconverged_solves;
            r.plateau_fx_newtons = plateau_mean_fx(&o.forces, &p.scene);
            r.fx = o.forces.iter().map(|f| f.fx).collect();
        }
        Err(e) => r.error = Some(e.to_string()),
    }
    r
}

/// What happened to one scene in a call of [`run_plan`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Its file was already there (resume).
    Skipped,
    Ran,
}

/// Progress events, sent from the worker threads.
pub enum Event<'a> {
    /// `total` scenes to consider, `done` of which already have their file.
    Start {
        total: usize,
        done: usize,
    },
    Finished {
        scene: &'a PlannedScene,
        result: &'a SceneResult,
    },
}

/// Read a result file; `None` if it is missing, unreadable or not for this key.
pub fn read_result(path: &Path) -> Option<SceneResult> {
    let text = std::fs::read_to_string(path).ok()?;
    let r: SceneResult = serde_json::from_str(&text).ok()?;
    (r.kind == RESULT_KIND).then_some(r)
}

pub fn write_json<T: Serialize>(path: &Path, value: &T) -> std::io::Result<()> {
    let mut bytes = serde_json::to_vec_pretty(value).expect("study values serialize");
    bytes.push(b'\n');
    write_atomic(path, &bytes).map_err(|e| std::io::Error::other(e.to_string()))
}

pub fn plan_file(plan: &[PlannedScene], design: &str, resolution: &str, overrides: &[String]) -> PlanFile {
    PlanFile {
        kind: PLAN_KIND.into(),
        design: design.into(),
        resolution: resolution.into(),
        overrides: overrides.to_vec(),
        scenes: plan.iter().map(|p| PlanEntry { key: p.key.clone(), point: p.point }).collect(),
    }
}

/// Run the shard's scenes of `plan` that have no result file in `dir` yet, `threads` at a time
/// (0 = one per core), writing each result as it finishes. Returns the results of the shard's
/// scenes in plan order, read back from `dir`, with what was done to each.
pub fn run_plan(
    plan: &[PlannedScene],
    shard: Shard,
    dir: &Path,
    threads: usize,
    progress: impl Fn(Event) + Sync,
) -> std::io::Result<Vec<(SceneResult, Outcome)>> {
    std::fs::create_dir_all(dir)?;
    let mine = shard.select(plan);
    let path = |p: &PlannedScene| -> PathBuf { dir.join(result_file_name(&p.key)) };
    let todo: Vec<&PlannedScene> =
        mine.iter().filter(|p| read_result(&path(p)).is_none_or(|r| r.key != p.key)).collect();
    progress(Event::Start { total: mine.len(), done: mine.len() - todo.len() });
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(std::io::Error::other)?;
    let failures = AtomicUsize::new(0);
    let written: Vec<std::io::Result<()>> = pool.install(|| {
        todo.par_iter()
            .with_max_len(1)
            .map(|p| {
                let r = run_scene(p);
                let w = write_json(&path(p), &r);
                if w.is_err() {
                    failures.fetch_add(1, Ordering::Relaxed);
                }
                progress(Event::Finished { scene: p, result: &r });
                w
            })
            .collect()
    });
    written.into_iter().collect::<std::io::Result<Vec<()>>>()?;
    let ran: Vec<&str> = todo.iter().map(|p| p.key.as_str()).collect();
    mine.iter()
        .map(|p| {
            let r = read_result(&path(p))
                .ok_or_else(|| std::io::Error::other(format!("{}: result missing after the run", path(p).display())))?;
            let outcome = if ran.contains(&p.key.as_str()) { Outcome::Ran } else { Outcome::Skipped };
            Ok((r, outcome))
        })
        .collect()
}

/// The scene of a result, parsed back (for tools that want to rerun it).
pub fn scene_of(r: &SceneResult) -> Result<Scene, icepic_solver::SceneError> {
    Scene::from_toml(&r.scene)
}
