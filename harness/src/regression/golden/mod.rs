//! Golden force histories: one MCAP file per canonical scene in `golden/`, its scene in
//! `golden/scenes/NAME.toml`. A check runs the scene afresh and compares it with the file
//! ([`compare`]); a refresh runs it and stores it, after saying what changed.
//!
//! The CLI (`icepic golden check|refresh`) and `cargo test` (`tests/golden.rs`) both call
//! [`check`] and [`refresh`], so they print the same report.
//!
//! A golden that is missing, truncated, corrupt or not an icepic golden is an error naming the
//! file ([`GoldenError`]), never a pass.

pub mod compare;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use icepic_solver::{RunOutput, Scene, Simulation};

use crate::force_metrics;
use crate::record::{self, Provenance, Recording, RecordingInput, SceneFile};
pub use compare::{Comparison, Tolerance};

/// Why a golden could not be checked or refreshed. Each is a failure.
#[derive(Debug, thiserror::Error)]
pub enum GoldenError {
    /// No golden of that name (lists the ones there are).
    #[error("no golden scene named '{name}' in {} (there are: {})", .dir.display(), .available.join(", "))]
    UnknownName { name: String, dir: PathBuf, available: Vec<String> },
    /// The scene file is missing or invalid (or an override does not apply).
    #[error("{}: {reason}", .path.display())]
    Scene { path: PathBuf, reason: String },
    /// The golden file is missing, truncated, corrupt, or not a golden.
    #[error("golden file {}: {reason}", .path.display())]
    GoldenFile { path: PathBuf, reason: String },
    /// The fresh run failed (non-finite value, ...).
    #[error("golden '{name}': the run failed: {reason}")]
    Run { name: String, reason: String },
    /// Refresh refused to store the run.
    #[error("golden '{name}': refusing to refresh: {reason}")]
    Refused { name: String, reason: String },
    /// A refresh asked for on CI.
    #[error(
        "CI is set: golden files are never refreshed by CI; run the refresh on a developer machine and commit the files"
    )]
    RefreshOnCi,
    /// The set's folder itself is unusable.
    #[error("{}: {reason}", .path.display())]
    Set { path: PathBuf, reason: String },
}

/// A folder of golden files: `DIR/NAME.mcap` beside `DIR/scenes/NAME.toml`.
#[derive(Debug, Clone)]
pub struct GoldenSet {
    pub dir: PathBuf,
}

impl GoldenSet {
    pub fn new(dir: impl Into<PathBuf>) -> GoldenSet {
        GoldenSet { dir: dir.into() }
    }

    pub fn scene_path(&self, name: &str) -> PathBuf {
        self.dir.join("scenes").join(format!("{name}.toml"))
    }

    pub fn golden_path(&self, name: &str) -> PathBuf {
        self.dir.join(format!("{name}.mcap"))
    }

    /// The names of the golden scenes (the stems of `scenes/*.toml`), sorted.
    pub fn names(&self) -> Result<Vec<String>, GoldenError> {
        let scenes = self.dir.join("scenes");
        let entries = std::fs::read_dir(&scenes)
            .map_err(|e| GoldenError::Set { path: scenes.clone(), reason: format!("cannot list: {e}") })?;
        let mut names: Vec<String> = entries
            .filter_map(|e| e.ok())
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
            .collect();
        names.sort();
        if names.is_empty() {
            return Err(GoldenError::Set { path: scenes, reason: "no *.toml golden scenes".into() });
        }
        Ok(names)
    }

    /// The given names, checked to exist, or all names when none are given.
    pub fn select(&self, requested: &[String]) -> Result<Vec<String>, GoldenError> {
        let all = self.names()?;
        if requested.is_empty() {
            return Ok(all);
        }
        for name in requested {
            if !all.contains(name) {
                return Err(GoldenError::UnknownName { name: name.clone(), dir: self.dir.clone(), available: all });
            }
        }
        Ok(requested.to_vec())
    }

    /// The scene of `name` with `overrides` applied, and the file as written.
    pub fn scene(&self, name: &str, overrides: &[String]) -> Result<(Scene, SceneFile), GoldenError> {
        let path = self.scene_path(name);
        let err = |reason: String| GoldenError::Scene { path: path.clone(), reason };
        let text = std::fs::read_to_string(&path).map_err(|e| err(format!("cannot read: {e}")))?;
        let mut scene = Scene::from_toml(&text).map_err(|e| err(e.to_string()))?;
        for o in overrides {
            scene = scene.with_override(o).map_err(|e| err(e.to_string()))?;
        }
        Ok((scene, SceneFile { name: format!("{name}.toml"), text }))
    }

    /// Read and check the golden file of `name`.
    pub fn read_golden(&self, name: &str) -> Result<Recording, GoldenError> {
        let path = self.golden_path(name);
        let rec = record::read(&path).map_err(|e| {
            let reason = match e {
                record::RecordingError::Read { source, .. } => format!("cannot read: {source}"),
                record::RecordingError::Decode { source, .. } => source.to_string(),
                other => other.to_string(),
            };
            GoldenError::GoldenFile { path: path.clone(), reason }
        })?;
        compare::tolerances_of(&rec)
            .map_err(|e| GoldenError::GoldenFile { path: path.clone(), reason: e.to_string() })?;
        Ok(rec)
    }
}

/// A fresh run of a golden scene, in recording form.
pub struct FreshRun {
    pub output: RunOutput,
    pub recording: Recording,
}

/// Run the scene of `name` (with `overrides`) and put it in recording form with golden
/// metadata (current default tolerances).
pub fn run_fresh(set: &GoldenSet, name: &str, overrides: &[String]) -> Result<FreshRun, GoldenError> {
    let (scene, file) = set.scene(name, overrides)?;
    let output = Simulation::run(&scene, |_, _| {})
        .map_err(|e| GoldenError::Run { name: name.into(), reason: e.to_string() })?;
    let input = RecordingInput {
        scene: &scene,
        scene_file: Some(file),
        overrides,
        provenance: Provenance::current(),
        golden: Some(golden_metadata(name)),
    };
    let recording = Recording::from_run(&output, &input)
        .map_err(|e| GoldenError::Run { name: name.into(), reason: e.to_string() })?;
    Ok(FreshRun { output, recording })
}

/// The `icepic.golden` metadata of a golden written now.
pub fn golden_metadata(name: &str) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("name".into(), name.to_string());
    m.insert("scene_file".into(), format!("golden/scenes/{name}.toml"));
    m.insert("tolerances".into(), serde_json::to_string(&compare::default_tolerances()).expect("tolerances serialize"));
    m.insert("refresh_command".into(), format!("cargo run --release -- golden refresh {name}"));
    m
}

/// Check one golden: read the file first (a bad file fails before any run), run the scene with
/// `overrides`, compare. `Ok` holds the comparison, which may have failed.
pub fn check(set: &GoldenSet, name: &str, overrides: &[String]) -> Result<Comparison, GoldenError> {
    let golden = set.read_golden(name)?;
    let fresh = run_fresh(set, name, overrides)?;
    let file = set.golden_path(name);
    compare::compare(name, &file.display().to_string(), &golden, &fresh.recording)
        .map_err(|e| GoldenError::GoldenFile { path: file, reason: e.to_string() })
}

#[derive(Debug, Clone, Copy, Default)]
pub struct RefreshOptions {
    /// Store a run with steps whose nonlinear loop ended above the tolerance (at its iteration
    /// limit, or stalled).
    pub allow_unconverged: bool,
    /// Rewrite the file even when nothing compared has changed (e.g. after a format change).
    pub force: bool,
    /// Say what would change, write nothing.
    pub dry_run: bool,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RefreshOutcome {
    /// A new golden (there was no readable file before).
    Created,
    /// The file was replaced.
    Updated,
    /// Same scene, every compared field bit-identical: the file was left alone.
    Unchanged,
    /// `dry_run`: what would have been done.
    WouldWrite,
}

/// Refresh is never done by CI: `ci` is the value of the `CI` environment variable.
pub fn refresh_allowed(ci: Option<&str>) -> Result<(), GoldenError> {
    match ci {
        Some(v) if v.eq_ignore_ascii_case("true") || v == "1" => Err(GoldenError::RefreshOnCi),
        _ => Ok(()),
    }
}

/// Refresh one golden: run its scene, refuse a failed, non-finite or (unless allowed)
/// unconverged run, describe the change against the old file (appended to `report`), and write
/// the new file atomically (temporary file in `golden/`, then rename).
pub fn refresh(
    set: &GoldenSet,
    name: &str,
    opts: RefreshOptions,
    report: &mut String,
) -> Result<RefreshOutcome, GoldenError> {
    use std::fmt::Write;
    let fresh = run_fresh(set, name, &[])?;
    let s = &fresh.output.summary;
    if s.unconverged_solves > 0 && !opts.allow_unconverged {
        return Err(GoldenError::Refused {
            name: name.into(),
            reason: format!(
                "{} of {} steps ended with the nonlinear loop above the tolerance, at its iteration limit or stalled (largest residual {:.3e} m/s); \
                 pass --allow-unconverged to store it anyway",
                s.unconverged_solves, s.steps, s.max_final_residual
            ),
        });
    }
    let path = set.golden_path(name);
    let old = if path.exists() { Some(set.read_golden(name)) } else { None };
    let outcome = match &old {
        None => {
            let _ = writeln!(report, "golden '{name}': new file {}", path.display());
            RefreshOutcome::Created
        }
        Some(Err(e)) => {
            let _ = writeln!(report, "golden '{name}': the old file is unreadable and will be replaced: {e}");
            RefreshOutcome::Created
        }
        Some(Ok(old)) => {
            let c = compare::compare_with(
                name,
                &path.display().to_string(),
                old,
                &fresh.recording,
                &compare::default_tolerances(),
            );
            let same_tolerances = compare::tolerances_of(old).ok() == Some(compare::default_tolerances());
            if c.identical() && same_tolerances && !opts.force {
                let _ = writeln!(report, "golden '{name}': unchanged (same scene, bit-identical fields); file kept");
                return Ok(RefreshOutcome::Unchanged);
            }
            let _ = writeln!(report, "golden '{name}': changes against the stored file:");
            let _ = write!(report, "{}", indent(&c.to_string()));
            if !same_tolerances {
                let _ = writeln!(report, "  tolerances change to the current defaults");
            }
            RefreshOutcome::Updated
        }
    };
    if s.unconverged_solves > 0 {
        let _ = writeln!(
            report,
            "  warning: storing a run with {} unconverged steps of {} (--allow-unconverged)",
            s.unconverged_solves, s.steps
        );
    }
    if opts.dry_run {
        let _ = writeln!(report, "  dry run: nothing written");
        return Ok(RefreshOutcome::WouldWrite);
    }
    let bytes = record::encode_recording(&fresh.recording)
        .map_err(|e| GoldenError::Refused { name: name.into(), reason: format!("MCAP writer: {e}") })?;
    // Read back what we are about to store: a golden that does not decode is never written.
    record::decode(&bytes)
        .map_err(|e| GoldenError::Refused { name: name.into(), reason: format!("self-check: {e}") })?;
    crate::files::write_atomic(&path, &bytes)
        .map_err(|e| GoldenError::GoldenFile { path: path.clone(), reason: e.to_string() })?;
    let _ = writeln!(report, "  wrote {} ({} bytes)", path.display(), bytes.len());
    Ok(outcome)
}

fn indent(s: &str) -> String {
    s.lines().map(|l| format!("  {l}\n")).collect()
}

/// Run `f` over `items` on up to `jobs` threads; results in the order of `items`. The solver is
/// single-threaded and shares nothing, so results do not depend on `jobs`.
pub fn parallel_map<T: Sync, R: Send>(items: &[T], jobs: usize, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Mutex;
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<R>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, items.len().max(1)) {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= items.len() {
                    break;
                }
                let r = f(&items[k]);
                results.lock().expect("no panic while holding the lock")[k] = Some(r);
            });
        }
    });
    results.into_inner().expect("no poisoned lock").into_iter().map(|r| r.expect("every item ran")).collect()
}

/// Three significant digits, plain notation for the magnitudes we tabulate.
pub fn sig3(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let decimals = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// A table of headline numbers of each golden (peaks over the history), rounded to three
/// significant digits: the peak Fx of both methods (MN), when the method (a) peak occurs (s),
/// the largest |Fy| (MN, to 0.001 MN: on these symmetric scenes it is round-off, whose digits
/// are not a property of the model) and the largest stress next to the structure (kN/m).
pub fn peak_table(goldens: &[(String, Recording)]) -> Result<String, record::SeriesError> {
    let mut out = format!(
        "{:<16} {:>10} {:>8} {:>12} {:>10} {:>12}\n",
        "golden", "peak Fx MN", "at t s", "peak line MN", "max|Fy| MN", "max stress kN/m"
    );
    for (name, r) in goldens {
        let forces = r.forces()?;
        let fy = r.series("force.fy")?;
        let stress = r.series("force.max_stress")?;
        let peak = force_metrics::peak_fx(&forces);
        let max = |v: &[f64]| v.iter().cloned().fold(0.0, f64::max);
        out.push_str(&format!(
            "{:<16} {:>10} {:>8} {:>12} {:>10} {:>12}\n",
            name,
            sig3(peak.value / 1e6),
            peak.t,
            sig3(force_metrics::peak_of(&forces, |f| f.fx_line).value / 1e6),
            format!("{:.3}", fy.iter().map(|x| x.abs()).fold(0.0, f64::max) / 1e6),
            sig3(max(&stress) / 1e3)
        ));
    }
    Ok(out)
}

/// The default golden folder: `golden/` in the current directory, else the one in the source
/// tree this binary was built from.
pub fn default_dir() -> PathBuf {
    let here = Path::new("golden");
    if here.join("scenes").is_dir() {
        return here.to_path_buf();
    }
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().map_or(here.to_path_buf(), |root| root.join("golden"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refresh_is_refused_when_ci_is_true() {
        assert!(refresh_allowed(Some("true")).is_err());
        assert!(refresh_allowed(Some("TRUE")).is_err());
        assert!(refresh_allowed(Some("1")).is_err());
        assert!(refresh_allowed(Some("false")).is_ok());
        assert!(refresh_allowed(None).is_ok());
    }

    #[test]
    fn sig3_rounds_to_three_significant_digits() {
        assert_eq!(sig3(0.30123), "0.301");
        assert_eq!(sig3(12.349), "12.3");
        assert_eq!(sig3(1234.4), "1234");
        assert_eq!(sig3(0.0), "0");
    }

    #[test]
    fn parallel_map_keeps_order() {
        let v: Vec<usize> = (0..17).collect();
        assert_eq!(parallel_map(&v, 3, |x| x * 2), v.iter().map(|x| x * 2).collect::<Vec<_>>());
    }
}
