//! Speed against error: the work-precision report of `icepic bench speed-error`.
//!
//! The base case is run at a list of settings of the resolution knobs (cell size, particles per
//! cell, time step, nonlinear tolerance and iteration cap, nonlinear method, linear solver).
//! For each, the wall time is the minimum over repeated runs (after a warm-up run, on a machine
//! that may be shared: the minimum is the least disturbed), and the error is measured against a
//! reference run, the finest setting of the plan (stated in the report): the relative error of
//! the peak Fx and the relative L2 error of the Fx history over time (the reference history
//! interpolated linearly to each sample time). A setting is on the Pareto front when no other
//! setting is both faster and more accurate (per error measure). As in SciML's work-precision
//! diagrams (DiffEqDevTools.jl), error is drawn against time on log-log axes.

use std::path::Path;
use std::time::Instant;

use icepic_solver::diagnostics::StageTimes;
use icepic_solver::{ForceSample, Scene, SceneError, Simulation};
use serde::{Deserialize, Serialize};

use crate::force_metrics::{l2_relative_error, peak_fx};
use crate::json::nan_if_null;

/// One point of the plan: a name and the `--set` overrides of the base case that make it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Setting {
    pub name: String,
    pub overrides: Vec<String>,
}

impl Setting {
    fn new(name: &str, overrides: &[&str]) -> Setting {
        Setting { name: name.into(), overrides: overrides.iter().map(|s| s.to_string()).collect() }
    }

    pub fn scene(&self, base: &Scene) -> Result<Scene, BenchError> {
        base.with_overrides(&self.overrides)
            .map_err(|source| BenchError::Setting { setting: self.name.clone(), source: Box::new(source) })
    }
}

/// Why the work-precision report could not be made or written.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The plan's base overrides do not apply.
    #[error(transparent)]
    Base(Box<SceneError>),
    /// A setting's overrides do not apply.
    #[error("{setting}: {source}")]
    Setting { setting: String, source: Box<SceneError> },
    #[error("the reference run failed: {0}")]
    ReferenceFailed(RunStatus),
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    #[error(transparent)]
    Write(#[from] crate::files::WriteError),
}

/// How a setting's run ended, written into `speed_error.json` as `"ok"` or the reason the run
/// stopped (`""` in a row that does not say).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(from = "String", into = "String")]
pub enum RunStatus {
    /// Ran to the end.
    Ok,
    /// Stopped (or could not start): why, as the solver said it.
    Stopped(String),
    /// Not recorded (a row read from a file without a status).
    #[default]
    Unknown,
}

impl RunStatus {
    pub fn is_ok(&self) -> bool {
        *self == RunStatus::Ok
    }
}

impl From<String> for RunStatus {
    fn from(s: String) -> RunStatus {
        match s.as_str() {
            "ok" => RunStatus::Ok,
            "" => RunStatus::Unknown,
            _ => RunStatus::Stopped(s),
        }
    }
}

impl From<RunStatus> for String {
    fn from(s: RunStatus) -> String {
        s.to_string()
    }
}

impl std::fmt::Display for RunStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            RunStatus::Ok => f.write_str("ok"),
            RunStatus::Stopped(why) => f.write_str(why),
            RunStatus::Unknown => Ok(()),
        }
    }
}

/// What to run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// `default` or `quick`.
    pub name: String,
    /// Overrides applied to the built-in base case before each setting's own.
    pub base_overrides: Vec<String>,
    /// The finest setting: the errors are measured against it.
    pub reference: Setting,
    pub settings: Vec<Setting>,
    /// Timed runs per setting at most (the minimum is reported).
    pub repeats: u32,
    /// A setting whose first run takes longer than this (s) is not repeated: its time is
    /// already well above the noise.
    pub single_run_above_seconds: f64,
}

impl Plan {
    /// The paper's base case (300 s) over the knobs, some quarter of an hour on one core (the
    /// measured table: the book's Performance page).
    /// The reference is 10 m cells, 60 particles per cell, a fixed dt = 0.5 s, tolerance 1e-7
    /// m/s (at most 200 iterations a step; two of its 600 steps end at 2.9e-7 m/s, the round-off
    /// floor, which the run keeps): finer in every knob than the settings, except the cell size
    /// (5 m cells would take hours), so the cell-size errors are against 10 m.
    pub fn default_plan() -> Plan {
        let s = Setting::new;
        Plan {
            name: "default".into(),
            base_overrides: vec![],
            reference: s(
                "reference 10 m, 60 ppc, fixed dt 0.5, tol 1e-7",
                &[
                    "ice.particles_per_cell=60",
                    "time.dt=0.5",
                    "time.adaptive=false",
                    "solver.pseudo_tolerance=1e-7",
                    "solver.max_pseudo_iterations=200",
                ],
            ),
            settings: vec![
                s("10 m, 30 ppc, dt 1 (default)", &[]),
                s("10 m, 30 ppc, dt 1, banded (old default)", &["solver.linear=\"direct\""]),
                s("10 m, 30 ppc, dt 2", &["time.dt=2"]),
                s("10 m, 30 ppc, dt 2.5", &["time.dt=2.5"]),
                s("10 m, 30 ppc, dt 3", &["time.dt=3"]),
                s("10 m, 30 ppc, dt 4", &["time.dt=4"]),
                // The step controller sized by the splitting error (the book's Convergence page).
                s(
                    "10 m, 30 ppc, dt 1, dt_max 10, max_pressure_change 0.06",
                    &["time.dt_max=10", "time.max_pressure_change=0.06"],
                ),
                s(
                    "10 m, 30 ppc, dt 1, dt_max 10, max_pressure_change 0.08",
                    &["time.dt_max=10", "time.max_pressure_change=0.08"],
                ),
                s("10 m, 15 ppc, dt 1", &["ice.particles_per_cell=15"]),
                s("10 m, 15 ppc, dt 2", &["ice.particles_per_cell=15", "time.dt=2"]),
                s("10 m, 8 ppc, dt 2", &["ice.particles_per_cell=8", "time.dt=2"]),
                s("10 m, 30 ppc, dt 1, tol 1e-4", &["solver.pseudo_tolerance=1e-4"]),
                s(
                    "10 m, 15 ppc, dt 2, tol 1e-3",
                    &["ice.particles_per_cell=15", "time.dt=2", "solver.pseudo_tolerance=1e-3"],
                ),
                // An iteration cap is a fixed-step setting: the adaptive step retries every
                // capped (unconverged) solve with dt halved, down to dt_min, which measured
                // nothing but the retries (the 10 m cap-6 run had not ended after 4 minutes).
                s("10 m, 30 ppc, dt 1, cap 6, fixed step", &["solver.max_pseudo_iterations=6", "time.adaptive=false"]),
                s(
                    "10 m, 15 ppc, dt 2, cap 4, fixed step",
                    &[
                        "ice.particles_per_cell=15",
                        "time.dt=2",
                        "solver.max_pseudo_iterations=4",
                        "time.adaptive=false",
                    ],
                ),
                s("20 m, 30 ppc, dt 1", &["domain.cell_size=20"]),
                s("20 m, 30 ppc, dt 2", &["domain.cell_size=20", "time.dt=2"]),
                s("20 m, 8 ppc, dt 2", &["domain.cell_size=20", "ice.particles_per_cell=8", "time.dt=2"]),
                s("20 m, 8 ppc, dt 4", &["domain.cell_size=20", "ice.particles_per_cell=8", "time.dt=4"]),
                // The paper's scheme at the paper's resolution, at the floor where its loop
                // converges (as in the quick plan; at the default floor it stalls).
                s(
                    "10 m, 30 ppc, dt 1, zhang_hibler, delta_min 1e-4",
                    &["solver.nonlinear=\"zhang_hibler\"", "solver.delta_min=1e-4", "solver.max_pseudo_iterations=200"],
                ),
            ],
            repeats: 2,
            single_run_above_seconds: 30.0,
        }
    }

    /// `--quick`: the base case at 20 m cells for 200 s (the peak is near 170 s), a few minutes.
    /// The reference is 20 m, 30 ppc, dt 0.5 s, tolerance 1e-6 m/s.
    pub fn quick_plan() -> Plan {
        let s = Setting::new;
        Plan {
            name: "quick".into(),
            base_overrides: vec!["domain.cell_size=20".into(), "time.duration=200".into()],
            reference: s("reference 20 m, 30 ppc, dt 0.5, tol 1e-6", &["time.dt=0.5", "solver.pseudo_tolerance=1e-6"]),
            settings: vec![
                s("20 m, 30 ppc, dt 1", &[]),
                s("20 m, 30 ppc, dt 1, banded", &["solver.linear=\"direct\""]),
                s("20 m, 30 ppc, dt 2", &["time.dt=2"]),
                s("20 m, 15 ppc, dt 1", &["ice.particles_per_cell=15"]),
                s("20 m, 8 ppc, dt 2", &["ice.particles_per_cell=8", "time.dt=2"]),
                s("20 m, 8 ppc, dt 4", &["ice.particles_per_cell=8", "time.dt=4"]),
                s("20 m, 30 ppc, dt 1, tol 1e-4", &["solver.pseudo_tolerance=1e-4"]),
                s(
                    "20 m, 8 ppc, dt 2, cap 4, fixed step",
                    &["ice.particles_per_cell=8", "time.dt=2", "solver.max_pseudo_iterations=4", "time.adaptive=false"],
                ),
                s("50 m, 8 ppc, dt 2", &["domain.cell_size=50", "ice.particles_per_cell=8", "time.dt=2"]),
                // The paper's scheme beside Newton. At the default floor its loop stalls far from
                // balance and the run stops (solver_convergence check), so it runs at the floor
                // where it converges, delta_min = 1e-4 (the threshold-rate check: peak within 5e-4).
                s(
                    "20 m, 30 ppc, dt 1, zhang_hibler, delta_min 1e-4",
                    &["solver.nonlinear=\"zhang_hibler\"", "solver.delta_min=1e-4", "solver.max_pseudo_iterations=200"],
                ),
            ],
            repeats: 2,
            single_run_above_seconds: 30.0,
        }
    }
}

/// One setting's measurements.
///
/// `speed_error.json` is read back by `icepic report --bench` with this type, leniently: a key
/// missing is its default (NaN for a number), unknown keys are ignored, `null` reads as NaN, and
/// the generic layout of the book's report page ("The report's inputs") is accepted through aliases: `label`,
/// `method` or `solver` for `name`; `wall_s`, `seconds` or `time_s` for `wall_seconds`; `error` or
/// `relative_error` for `peak_error`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Row {
    #[serde(alias = "label", alias = "method", alias = "solver")]
    pub name: String,
    pub overrides: Vec<String>,
    /// Minimum wall time over the timed runs (s), and every timed run's.
    #[serde(alias = "wall_s", alias = "seconds", alias = "time_s", deserialize_with = "nan_if_null")]
    pub wall_seconds: f64,
    pub wall_seconds_all: Vec<f64>,
    /// CPU time of the running thread over the fastest run (s; Linux /proc/thread-self/schedstat,
    /// NaN elsewhere): on a shared machine the wall time includes waiting for a core, this does not.
    #[serde(deserialize_with = "nan_if_null")]
    pub cpu_seconds: f64,
    pub steps: usize,
    pub particles_initial: usize,
    #[serde(deserialize_with = "nan_if_null")]
    pub peak_fx_newtons: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub peak_time_seconds: f64,
    /// |peak - reference peak| / reference peak ([`crate::force_metrics::peak_fx`]).
    #[serde(alias = "error", alias = "relative_error", deserialize_with = "nan_if_null")]
    pub peak_error: f64,
    /// The relative L2 error of the Fx history ([`crate::force_metrics::l2_relative_error`]).
    #[serde(deserialize_with = "nan_if_null")]
    pub l2_error: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub mean_iterations: f64,
    pub unconverged_steps: usize,
    pub pareto_peak: bool,
    pub pareto_l2: bool,
    /// Per-stage wall time summed over the steps of the fastest run (s).
    pub stage_seconds: StageTimes,
    /// "ok" or why the run stopped.
    pub status: RunStatus,
}

impl Default for Row {
    /// A row with nothing measured: every number NaN, named "run".
    fn default() -> Row {
        Row::unmeasured("run", &[], RunStatus::Unknown)
    }
}

impl Row {
    /// The time the front and the diagram use: CPU time where known, else wall time.
    pub fn time(&self) -> f64 {
        if self.cpu_seconds.is_finite() {
            self.cpu_seconds
        } else {
            self.wall_seconds
        }
    }

    /// A row with nothing measured yet (every number NaN) and this status.
    fn unmeasured(name: &str, overrides: &[String], status: RunStatus) -> Row {
        Row {
            name: name.into(),
            overrides: overrides.to_vec(),
            wall_seconds: f64::NAN,
            wall_seconds_all: Vec::new(),
            cpu_seconds: f64::NAN,
            steps: 0,
            particles_initial: 0,
            peak_fx_newtons: f64::NAN,
            peak_time_seconds: f64::NAN,
            peak_error: f64::NAN,
            l2_error: f64::NAN,
            mean_iterations: f64::NAN,
            unconverged_steps: 0,
            pareto_peak: false,
            pareto_l2: false,
            stage_seconds: StageTimes::default(),
            status,
        }
    }
}

/// The report: the plan, the reference run and the settings' rows; `speed_error.json`.
/// Read leniently as [`Row`] is; the report page's generic layout names the rows `work_precision` or
/// `points`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Report {
    pub plan: String,
    pub base_overrides: Vec<String>,
    pub reference: Row,
    #[serde(alias = "work_precision", alias = "points")]
    pub rows: Vec<Row>,
    /// How the times were taken (shared machine, minimum over runs).
    pub timing_note: String,
    pub solver_version: String,
}

/// CPU time of this process's threads so far (s): the sum over /proc/self/task of each
/// thread's time on a core, so that a run's parallel stages (rayon's worker threads, which
/// live as long as the process) count; NaN where /proc is missing.
pub fn process_cpu_seconds() -> f64 {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else { return f64::NAN };
    let mut ns = 0.0;
    for task in tasks.flatten() {
        let stat = std::fs::read_to_string(task.path().join("schedstat")).ok();
        ns += stat.and_then(|s| s.split_whitespace().next().and_then(|x| x.parse::<f64>().ok())).unwrap_or(0.0);
    }
    ns * 1e-9
}

/// One run and its timing.
struct Measured {
    forces: Vec<ForceSample>,
    row: Row,
}

fn measure(base: &Scene, setting: &Setting, plan: &Plan) -> Measured {
    let scene = match setting.scene(base) {
        Ok(s) => s,
        Err(e) => return failed(setting, RunStatus::Stopped(e.to_string())),
    };
    let mut times = Vec::new();
    let mut best: Option<(f64, icepic_solver::RunOutput)> = None;
    let mut cpu_seconds = f64::NAN;
    let mut status = RunStatus::Ok;
    for k in 0..plan.repeats.max(1) {
        let clock = Instant::now();
        let cpu = process_cpu_seconds();
        match Simulation::run(&scene, |_, _| {}) {
            Ok(mut out) => {
                let wall = clock.elapsed().as_secs_f64();
                let used = process_cpu_seconds() - cpu;
                times.push(wall);
                // The least disturbed run: least CPU time where it is known, else least wall time.
                let key = if used.is_finite() { used } else { wall };
                if best.as_ref().is_none_or(|(b, _)| key < *b) {
                    out.summary.wall_seconds = wall;
                    cpu_seconds = used;
                    best = Some((key, out));
                }
                if k == 0 && wall > plan.single_run_above_seconds {
                    break;
                }
            }
            Err(e) => {
                status = RunStatus::Stopped(e.to_string().chars().take(80).collect());
                times.push(clock.elapsed().as_secs_f64());
                break;
            }
        }
    }
    let best = best.map(|(_, out)| out);
    let Some(out) = best else {
        let mut m = failed(setting, status);
        m.row.wall_seconds_all = times;
        return m;
    };
    let mut stages = StageTimes::default();
    for d in &out.diagnostics {
        let t = d.times;
        stages.advect += t.advect;
        stages.particles_to_grid += t.particles_to_grid;
        stages.ridging += t.ridging;
        stages.pressure += t.pressure;
        stages.momentum += t.momentum;
        stages.force += t.force;
    }
    let s = &out.summary;
    let peak = peak_fx(&out.forces);
    let row = Row {
        name: setting.name.clone(),
        overrides: setting.overrides.clone(),
        wall_seconds: s.wall_seconds,
        wall_seconds_all: times,
        cpu_seconds,
        steps: s.steps,
        particles_initial: out.diagnostics.first().map_or(0, |d| d.particles),
        peak_fx_newtons: peak.value,
        peak_time_seconds: peak.t,
        peak_error: f64::NAN,
        l2_error: f64::NAN,
        mean_iterations: s.mean_pseudo_iterations,
        unconverged_steps: s.unconverged_solves,
        pareto_peak: false,
        pareto_l2: false,
        stage_seconds: stages,
        status,
    };
    Measured { forces: out.forces, row }
}

fn failed(setting: &Setting, status: RunStatus) -> Measured {
    Measured { forces: Vec::new(), row: Row::unmeasured(&setting.name, &setting.overrides, status) }
}

/// For points (time, error), which are on the Pareto front: no other point has a time and an
/// error both no larger and one of them smaller. NaN points are never on it.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<bool> {
    let ok = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    points
        .iter()
        .map(|p| ok(p) && !points.iter().any(|q| ok(q) && q.0 <= p.0 && q.1 <= p.1 && (q.0 < p.0 || q.1 < p.1)))
        .collect()
}

/// Run the plan; `progress(line)` is told about each run as it ends.
pub fn run(plan: &Plan, mut progress: impl FnMut(&str)) -> Result<Report, BenchError> {
    let base = Scene::default().with_overrides(&plan.base_overrides).map_err(|e| BenchError::Base(Box::new(e)))?;
    // Warm-up: a short run of the first setting, untimed (caches, page faults, CPU clock).
    if let Some(first) = plan.settings.first() {
        let warm = first.scene(&base)?.with_override("time.duration=10").map_err(|e| BenchError::Base(Box::new(e)))?;
        let _ = Simulation::run(&warm, |_, _| {});
    }
    let single = Plan { repeats: 1, ..plan.clone() };
    let reference = measure(&base, &plan.reference, &single);
    if !reference.row.status.is_ok() {
        return Err(BenchError::ReferenceFailed(reference.row.status));
    }
    progress(&format!(
        "{:>8.1} s wall {:>8.1} s cpu  {}",
        reference.row.wall_seconds, reference.row.cpu_seconds, reference.row.name
    ));
    let mut rows = Vec::new();
    for setting in &plan.settings {
        let m = measure(&base, setting, plan);
        let mut row = m.row;
        if row.status.is_ok() {
            let peak_ref = reference.row.peak_fx_newtons;
            row.peak_error = (row.peak_fx_newtons - peak_ref).abs() / peak_ref;
            row.l2_error = l2_relative_error(&m.forces, &reference.forces);
        }
        progress(&format!("{:>8.1} s wall {:>8.1} s cpu  {}", row.wall_seconds, row.cpu_seconds, row.name));
        rows.push(row);
    }
    let peak = pareto_front(&rows.iter().map(|r| (r.time(), r.peak_error)).collect::<Vec<_>>());
    let l2 = pareto_front(&rows.iter().map(|r| (r.time(), r.l2_error)).collect::<Vec<_>>());
    for (k, r) in rows.iter_mut().enumerate() {
        r.pareto_peak = peak[k];
        r.pareto_l2 = l2[k];
    }
    let mut reference_row = reference.row;
    reference_row.peak_error = 0.0;
    reference_row.l2_error = 0.0;
    Ok(Report {
        plan: plan.name.clone(),
        base_overrides: plan.base_overrides.clone(),
        reference: reference_row,
        rows,
        timing_note: format!(
            "whole runs one at a time (each on {} thread(s)), after an untimed warm-up run; per setting the run with the least CPU time \
             of up to {} (one if the first took over {} s wall); the Pareto fronts and the diagram use that CPU \
             time (the process's threads' time on a core, /proc/self/task/*/schedstat), because on a shared machine the wall \
             time also counts waiting for a core; both are in the table",
            rayon::current_num_threads(),
            plan.repeats,
            plan.single_run_above_seconds
        ),
        solver_version: icepic_solver::VERSION.into(),
    })
}

/// The fastest setting whose peak error is at most `limit`.
pub fn fastest_within(report: &Report, limit: f64) -> Option<&Row> {
    report.rows.iter().filter(|r| r.peak_error <= limit).min_by(|a, b| a.time().total_cmp(&b.time()))
}

/// The table printed by `icepic bench speed-error`.
pub fn table(report: &Report) -> String {
    let mut s = String::new();
    let r = &report.reference;
    s.push_str(&format!(
        "reference: {}  peak Fx {:.4} MN at t = {} s, {:.1} s (cpu {:.1} s)\n",
        r.name,
        r.peak_fx_newtons / 1e6,
        r.peak_time_seconds,
        r.wall_seconds,
        r.cpu_seconds
    ));
    s.push_str(&format!(
        "{:<46} {:>8} {:>8} {:>9} {:>9} {:>9} {:>6} {:>5}  {}\n",
        "setting", "time s", "cpu s", "peak MN", "peak err", "L2 err", "iters", "unconv", "front (peak, L2)"
    ));
    for r in &report.rows {
        let front = match (r.pareto_peak, r.pareto_l2) {
            (true, true) => "* *",
            (true, false) => "*  ",
            (false, true) => "  *",
            _ => "",
        };
        s.push_str(&format!(
            "{:<46} {:>8.2} {:>8.2} {:>9.4} {:>8.2}% {:>8.2}% {:>6.1} {:>5}  {}{}\n",
            r.name,
            r.wall_seconds,
            r.cpu_seconds,
            r.peak_fx_newtons / 1e6,
            100.0 * r.peak_error,
            100.0 * r.l2_error,
            r.mean_iterations,
            r.unconverged_steps,
            front,
            if r.status.is_ok() { String::new() } else { format!(" ({})", r.status) }
        ));
    }
    for limit in [0.01, 0.05] {
        match fastest_within(report, limit) {
            Some(r) => s.push_str(&format!(
                "fastest within {:.0} % of the reference peak: {} ({:.2} s cpu, {:.2} s wall, {:.2} %)\n",
                100.0 * limit,
                r.name,
                r.cpu_seconds,
                r.wall_seconds,
                100.0 * r.peak_error
            )),
            None => s.push_str(&format!("no setting within {:.0} % of the reference peak\n", 100.0 * limit)),
        }
    }
    s.push_str(&format!("{}\n", report.timing_note));
    s
}

/// The per-stage breakdown of one row, one line.
pub fn stage_line(r: &Row) -> String {
    let t = &r.stage_seconds;
    let total = t.advect + t.particles_to_grid + t.ridging + t.pressure + t.momentum + t.force;
    let pct = |x: f64| 100.0 * x / total;
    format!(
        "{}: advect {:.2} s ({:.1} %), particles to grid {:.2} s ({:.1} %), ridging {:.2} s ({:.1} %), pressure {:.3} s ({:.1} %), momentum {:.2} s ({:.1} %), force {:.3} s ({:.1} %)",
        r.name,
        t.advect,
        pct(t.advect),
        t.particles_to_grid,
        pct(t.particles_to_grid),
        t.ridging,
        pct(t.ridging),
        t.pressure,
        pct(t.pressure),
        t.momentum,
        pct(t.momentum),
        t.force,
        pct(t.force)
    )
}

/// Write the report as `speed_error.json` (pretty-printed, atomically). The diagram is drawn
/// by `icepic_viz::work_precision`.
pub fn write_json(report: &Report, path: &Path) -> Result<(), BenchError> {
    let json = serde_json::to_string_pretty(report)?;
    Ok(crate::files::write_atomic(path, json.as_bytes())?)
}
