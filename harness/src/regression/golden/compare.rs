//! Comparing a fresh run with its golden file, field by field.
//!
//! The rule is that of MOOSE's gold-file comparison (exodiff / CSVDiff): a value whose magnitude is below the
//! field's `abs_zero` counts as zero; two zeros agree; otherwise the relative difference
//! |a - b| / max(|a|, |b|) must not exceed `rel_err`. A field with a `relative_to` list is
//! compared on its scale instead (exodiff's "combined" tolerance with the field's range as the
//! absolute part): |a - b| / S, S = the largest magnitude of the listed fields over the golden
//! history. The transverse force Fy uses this with S = max(|Fx|, |Fy|): in a symmetric scene Fy is
//! round-off (1e-9 N) whose sample-relative difference means nothing, yet in a one-sided one
//! (wind, structures off the centre line) it is a result that must be held to the force's
//! accuracy. Beside pass/fail we report, as MITgcm's
//! testreport does, the digits of agreement -log10(|a - b| / (0.5 (|a| + |b|))), the smallest over
//! the history (16 when every sample is bit-identical).
//!
//! The time axes must agree exactly (same number of steps, same times to the bit): a different
//! `time.dt` or `time.duration` is a different test, not a small difference.

use std::collections::BTreeMap;
use std::fmt;

use crate::record::{Recording, SeriesError};

/// Per-field tolerance, stored with every golden file (metadata `icepic.golden`, key
/// `tolerances`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tolerance {
    /// Values of smaller magnitude count as zero (in the field's unit).
    pub abs_zero: f64,
    /// Largest allowed |a - b| / max(|a|, |b|), or |a - b| / S with `relative_to`.
    pub rel_err: f64,
    /// Fields whose largest magnitude over the golden history is the scale S of the relative
    /// difference; empty: each sample's own magnitude. (Absent in goldens made before the field
    /// existed, which compare sample by sample.)
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub relative_to: Vec<String>,
}

/// MOOSE's default relative tolerance for gold files (its `rel_err`, 5.5e-6).
///
/// Why this value. On the same build and machine a run is bit-for-bit reproducible (tested in
/// `tests/same_machine_determinism.rs`), so on the machine that refreshed the goldens any
/// tolerance passes and this one only matters elsewhere. Elsewhere, the arithmetic itself
/// (IEEE-754 double, no fused multiply-add and no reassociation unless asked for) is the same on
/// every x86-64 CPU and every rustc; what differs is the platform's libm (`exp` in the pressure,
/// `sin`/`cos` in the rheology and the shapes: glibc picks FMA variants at run time on some CPUs),
/// one unit in the last place, ~1e-16. A pseudo-time loop that is stopped at an iteration cap
/// (as it is now) amplifies such differences but by nowhere near ten orders of magnitude, so
/// 5.5e-6 leaves wide margin, while any change of physics or numerics that matters (raising
/// P* by 7 % moves the forces by percents) fails by orders of magnitude. If another machine
/// fails by a little, the digits-of-agreement column says by how much: widen the tolerance of
/// that field here, with the evidence in the commit, and refresh.
pub const DEFAULT_REL_ERR: f64 = 5.5e-6;

/// The fields compared, with their tolerances; `abs_zero` is one millionth or less of any
/// physically meaningful value of the field:
/// - forces (N): 1e-3 N, against structure forces of 1e4-1e6 N; the transverse forces are
///   compared on the scale of the force (module docs), so nothing is flushed;
/// - stress next to the structure (N/m): 1e-6 N/m, against 1e3-1e4 N/m;
/// - ice volume (m^3) and area (m^2): 1e-6, against 1e4-1e6;
/// - concentration: 1e-12.
///
/// Not compared: iteration and sweep counts, residuals and wall-clock stage times. They are in
/// the file (for plotting and for solver work) but are not results: the counts change whenever
/// the solver's stopping rule does, which the forces already reveal when it matters.
pub fn default_tolerances() -> BTreeMap<String, Tolerance> {
    let tol = |abs_zero| Tolerance { abs_zero, rel_err: DEFAULT_REL_ERR, relative_to: Vec::new() };
    let on_scale_of = |fields: [&str; 2]| Tolerance {
        abs_zero: 0.0,
        rel_err: DEFAULT_REL_ERR,
        relative_to: fields.map(String::from).to_vec(),
    };
    [
        ("force.fx", tol(1e-3)),
        ("force.fy", on_scale_of(["force.fx", "force.fy"])),
        ("force.fx_line", tol(1e-3)),
        ("force.fy_line", on_scale_of(["force.fx_line", "force.fy_line"])),
        ("force.max_stress", tol(1e-6)),
        ("diagnostics.particle_volume", tol(1e-6)),
        ("diagnostics.particle_area", tol(1e-6)),
        ("diagnostics.outflow_volume", tol(1e-6)),
        ("diagnostics.max_concentration", tol(1e-12)),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect()
}

/// Why a golden file's stored tolerances are unusable.
#[derive(Debug, thiserror::Error)]
pub enum ToleranceError {
    #[error("no 'icepic.golden' metadata with tolerances (a run recording, not a golden file?)")]
    Missing,
    #[error("tolerances in 'icepic.golden' do not parse: {0}")]
    Parse(#[source] serde_json::Error),
    #[error("the golden file lists no fields to compare")]
    Empty,
    #[error("tolerance of {field} is not a pair of finite numbers >= 0: {tolerance:?}")]
    Invalid { field: String, tolerance: Tolerance },
}

/// The tolerances stored in a golden file.
pub fn tolerances_of(golden: &Recording) -> Result<BTreeMap<String, Tolerance>, ToleranceError> {
    let text = golden.golden.as_ref().and_then(|g| g.get("tolerances")).ok_or(ToleranceError::Missing)?;
    let t: BTreeMap<String, Tolerance> = serde_json::from_str(text).map_err(ToleranceError::Parse)?;
    if t.is_empty() {
        return Err(ToleranceError::Empty);
    }
    for (field, tol) in &t {
        if !(tol.abs_zero >= 0.0 && tol.rel_err >= 0.0 && tol.abs_zero.is_finite() && tol.rel_err.is_finite()) {
            return Err(ToleranceError::Invalid { field: field.clone(), tolerance: tol.clone() });
        }
    }
    Ok(t)
}

/// Digits of agreement shown for bit-identical values.
pub const EXACT_DIGITS: f64 = 16.0;

/// MITgcm's digits of agreement of two values (EXACT_DIGITS when equal).
pub fn digits_of_agreement(a: f64, b: f64) -> f64 {
    if a == b {
        return EXACT_DIGITS;
    }
    let scale = 0.5 * (a.abs() + b.abs());
    (-((a - b).abs() / scale).log10()).clamp(-99.0, EXACT_DIGITS)
}

/// The MOOSE relative difference after flushing values below `abs_zero` to zero: over
/// max(|a|, |b|), or over `scale` when one is given (a field with `relative_to`).
pub fn relative_difference(a: f64, b: f64, abs_zero: f64, scale: Option<f64>) -> f64 {
    let flush = |x: f64| if x.abs() < abs_zero { 0.0 } else { x };
    let (a, b) = (flush(a), flush(b));
    if a == b {
        0.0
    } else {
        (a - b).abs() / scale.unwrap_or(a.abs().max(b.abs()))
    }
}

/// One sample of interest in a field's comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub golden: f64,
    pub fresh: f64,
    pub rel: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct FieldReport {
    pub field: String,
    pub tolerance: Tolerance,
    /// Samples over tolerance, and the first of them.
    pub failures: usize,
    pub first_failure: Option<Sample>,
    /// The largest relative difference (after abs_zero) over the history.
    pub worst: Option<Sample>,
    /// Smallest digits of agreement over the history.
    pub min_digits: f64,
    /// Every sample bit-identical.
    pub identical: bool,
    /// The field could not be compared (missing in one of the two).
    pub error: Option<String>,
}

impl FieldReport {
    pub fn passed(&self) -> bool {
        self.error.is_none() && self.failures == 0
    }
}

/// The outcome of one golden comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The golden's name and file.
    pub name: String,
    pub file: String,
    /// Set when the time axes differ (then no field is compared and the check fails).
    pub time_axis: Option<String>,
    /// Keys whose values differ between the golden's scene and the fresh run's.
    pub scene_changes: Vec<String>,
    pub fields: Vec<FieldReport>,
    /// The golden's provenance, for the report.
    pub golden_provenance: String,
}

impl Comparison {
    pub fn passed(&self) -> bool {
        self.time_axis.is_none() && !self.fields.is_empty() && self.fields.iter().all(FieldReport::passed)
    }

    /// Same scene and every compared field bit-identical.
    pub fn identical(&self) -> bool {
        self.passed() && self.scene_changes.is_empty() && self.fields.iter().all(|f| f.identical)
    }
}

/// Compare `fresh` with `golden` using the golden's stored tolerances. Errors (no tolerances
/// stored) are failures to compare, which callers must treat as failures.
pub fn compare(name: &str, file: &str, golden: &Recording, fresh: &Recording) -> Result<Comparison, ToleranceError> {
    let tolerances = tolerances_of(golden)?;
    Ok(compare_with(name, file, golden, fresh, &tolerances))
}

/// Compare with the given tolerances (refresh uses the new ones to describe the change).
pub fn compare_with(
    name: &str,
    file: &str,
    golden: &Recording,
    fresh: &Recording,
    tolerances: &BTreeMap<String, Tolerance>,
) -> Comparison {
    let g = &golden.run;
    let golden_provenance = format!(
        "solver {} commit {} created {} ({})",
        g.get("solver_version").map_or("?", String::as_str),
        g.get("git_commit").map_or("?", String::as_str),
        g.get("created_utc").map_or("?", String::as_str),
        g.get("build_profile").map_or("?", String::as_str),
    );
    let mut c = Comparison {
        name: name.to_string(),
        file: file.to_string(),
        time_axis: None,
        scene_changes: scene_changes(golden.scene_toml(), fresh.scene_toml()),
        fields: Vec::new(),
        golden_provenance,
    };
    let times = |r: &Recording| r.series("force.t");
    let (gt, ft) = match (times(golden), times(fresh)) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) => {
            c.time_axis = Some(format!("golden: {e}"));
            return c;
        }
        (_, Err(e)) => {
            c.time_axis = Some(format!("fresh run: {e}"));
            return c;
        }
    };
    let span = |t: &[f64]| format!("{} samples, t = {} .. {} s", t.len(), t[0], t[t.len() - 1]);
    if gt.len() != ft.len()
        || gt.iter().zip(&ft).any(|(a, b)| a.to_bits() != b.to_bits())
        || golden.force_times != fresh.force_times
    {
        c.time_axis = Some(format!("time axes differ: golden has {}, fresh run has {}", span(&gt), span(&ft)));
        return c;
    }
    for (field, tol) in tolerances {
        let scale = match scale_of(golden, &tol.relative_to) {
            Ok(scale) => scale,
            Err(e) => {
                c.fields.push(FieldReport::not_compared(field, tol, format!("golden: {e}")));
                continue;
            }
        };
        c.fields.push(compare_field(field, tol, scale, &gt, golden.series(field), fresh.series(field)));
    }
    c
}

/// The scale S of a `relative_to` list: the largest magnitude of those fields over the golden
/// history (`None` for an empty list). A scale of zero (no force at any time) compares exactly.
fn scale_of(golden: &Recording, fields: &[String]) -> Result<Option<f64>, SeriesError> {
    if fields.is_empty() {
        return Ok(None);
    }
    let mut scale = 0.0_f64;
    for field in fields {
        scale = golden.series(field)?.iter().fold(scale, |m, x| m.max(x.abs()));
    }
    Ok(Some(scale))
}

impl FieldReport {
    fn new(field: &str, tolerance: &Tolerance) -> Self {
        FieldReport {
            field: field.to_string(),
            tolerance: tolerance.clone(),
            failures: 0,
            first_failure: None,
            worst: None,
            min_digits: EXACT_DIGITS,
            identical: true,
            error: None,
        }
    }

    fn not_compared(field: &str, tolerance: &Tolerance, error: String) -> Self {
        FieldReport { error: Some(error), ..FieldReport::new(field, tolerance) }
    }
}

fn compare_field(
    field: &str,
    tolerance: &Tolerance,
    scale: Option<f64>,
    t: &[f64],
    golden: Result<Vec<f64>, SeriesError>,
    fresh: Result<Vec<f64>, SeriesError>,
) -> FieldReport {
    let mut r = FieldReport::new(field, tolerance);
    let (golden, fresh) = match (golden, fresh) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) => {
            r.error = Some(format!("golden: {e}"));
            return r;
        }
        (_, Err(e)) => {
            r.error = Some(format!("fresh run: {e}"));
            return r;
        }
    };
    for ((&t, &a), &b) in t.iter().zip(&golden).zip(&fresh) {
        r.identical &= a.to_bits() == b.to_bits();
        let rel = relative_difference(a, b, tolerance.abs_zero, scale);
        let digits = if rel == 0.0 { EXACT_DIGITS } else { digits_of_agreement(a, b) };
        r.min_digits = r.min_digits.min(digits);
        let sample = Sample { t, golden: a, fresh: b, rel };
        // The largest difference; among equal ones (all zero when identical) the largest value.
        if r.worst.is_none_or(|w| rel > w.rel || (rel == w.rel && a.abs() > w.golden.abs())) {
            r.worst = Some(sample);
        }
        if rel.is_nan() || rel > tolerance.rel_err {
            r.failures += 1;
            r.first_failure.get_or_insert(sample);
        }
    }
    r
}

/// Flatten a TOML document into `dotted.key = value` lines.
fn flatten(text: &str) -> BTreeMap<String, String> {
    fn walk(prefix: &str, v: &toml::Value, out: &mut BTreeMap<String, String>) {
        match v {
            toml::Value::Table(t) => {
                for (k, x) in t {
                    walk(&if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") }, x, out);
                }
            }
            other => {
                out.insert(prefix.to_string(), other.to_string());
            }
        }
    }
    let mut out = BTreeMap::new();
    if let Ok(t) = text.parse::<toml::Table>() {
        walk("", &toml::Value::Table(t), &mut out);
    }
    out
}

/// A scene's TOML with every key resolved: a key the file leaves out (one added to the scene
/// format after the file was written) takes its default, so it is not a difference. Text that
/// does not parse as a scene is compared as it is.
fn resolved(text: &str) -> String {
    icepic_solver::Scene::from_toml(text).map(|s| s.to_toml()).unwrap_or_else(|_| text.to_string())
}

/// `key: golden -> fresh` for every key whose resolved value differs.
pub fn scene_changes(golden: &str, fresh: &str) -> Vec<String> {
    let (a, b) = (flatten(&resolved(golden)), flatten(&resolved(fresh)));
    let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    keys.into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .map(|k| {
            let show = |m: &BTreeMap<String, String>| m.get(k).cloned().unwrap_or_else(|| "(absent)".into());
            format!("{k}: {} -> {}", show(&a), show(&b))
        })
        .collect()
}

fn g(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else {
        format!("{x:.6e}")
    }
}

impl fmt::Display for Comparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let verdict = if self.identical() {
            "PASS (bit-identical)".to_string()
        } else if self.passed() {
            "PASS (within tolerance)".to_string()
        } else if self.time_axis.is_some() {
            "FAIL (time axis)".to_string()
        } else {
            let bad = self.fields.iter().filter(|r| !r.passed()).count();
            format!("FAIL ({bad} of {} fields out of tolerance)", self.fields.len())
        };
        writeln!(f, "golden '{}' ({}): {verdict}", self.name, self.file)?;
        writeln!(f, "  golden made by {}", self.golden_provenance)?;
        if !self.scene_changes.is_empty() {
            writeln!(f, "  scene differs from the golden's (golden -> fresh):")?;
            for c in &self.scene_changes {
                writeln!(f, "    {c}")?;
            }
        }
        if let Some(t) = &self.time_axis {
            return writeln!(f, "  {t}");
        }
        writeln!(
            f,
            "  {:<30} {:<4} {:>9} {:>10} {:>9} {:>14} {:>14} {:>9} {:>7}",
            "field", "", "rel_err", "first fail", "worst rel", "golden", "fresh", "at t (s)", "digits"
        )?;
        for r in &self.fields {
            if let Some(e) = &r.error {
                writeln!(f, "  {:<30} FAIL {e}", r.field)?;
                continue;
            }
            let status = if r.passed() { "ok" } else { "FAIL" };
            let first = r.first_failure.map_or("-".to_string(), |s| format!("{} s", s.t));
            let (rel, gv, fv, at) = match r.worst {
                Some(w) => (format!("{:.2e}", w.rel), g(w.golden), g(w.fresh), format!("{}", w.t)),
                None => ("-".into(), "-".into(), "-".into(), "-".into()),
            };
            let name =
                if r.tolerance.relative_to.is_empty() { r.field.clone() } else { format!("{} (force scale)", r.field) };
            writeln!(
                f,
                "  {:<30} {:<4} {:>9.1e} {:>10} {:>9} {:>14} {:>14} {:>9} {:>7.1}",
                name, status, r.tolerance.rel_err, first, rel, gv, fv, at, r.min_digits
            )?;
        }
        if !self.passed() {
            let failing: Vec<String> = self
                .fields
                .iter()
                .filter(|r| !r.passed())
                .map(|r| format!("{} ({} samples)", r.field, r.failures))
                .collect();
            writeln!(f, "  out of tolerance: {}", failing.join(", "))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_below_abs_zero_count_as_zero() {
        assert_eq!(relative_difference(1e-12, -3e-11, 1e-10, None), 0.0);
        assert_eq!(relative_difference(0.0, 2e-10, 1e-10, None), 1.0);
    }

    #[test]
    fn relative_difference_is_against_the_larger_magnitude() {
        assert_eq!(relative_difference(100.0, 99.0, 0.0, None), 0.01);
        assert_eq!(relative_difference(-99.0, -100.0, 0.0, None), 0.01);
    }

    #[test]
    fn a_field_on_the_force_scale_is_compared_against_that_scale() {
        // Round-off in a symmetric scene's Fy passes against a 1e5 N force...
        assert!(relative_difference(1e-9, -2e-9, 0.0, Some(1e5)) < 1e-13);
        // ...while a 1 N change of a 100 N Fy fails on a 1e5 N scale only above 1e-5.
        assert_eq!(relative_difference(100.0, 101.0, 0.0, Some(1e5)), 1e-5);
        assert!(relative_difference(100.0, 101.0, 0.0, Some(1e5)) > DEFAULT_REL_ERR);
    }

    #[test]
    fn the_transverse_forces_are_compared_on_the_force_scale_and_nothing_else_is() {
        let t = default_tolerances();
        assert_eq!(t["force.fy"].relative_to, ["force.fx", "force.fy"]);
        assert_eq!(t["force.fy_line"].relative_to, ["force.fx_line", "force.fy_line"]);
        assert_eq!(t["force.fy"].abs_zero, 0.0, "nothing is flushed to zero");
        assert!(t.iter().filter(|(k, _)| !k.starts_with("force.fy")).all(|(_, v)| v.relative_to.is_empty()));
    }

    #[test]
    fn tolerances_stored_before_the_force_scale_still_parse_as_sample_relative() {
        let old: Tolerance = serde_json::from_str(r#"{"abs_zero": 0.001, "rel_err": 5.5e-6}"#).unwrap();
        assert!(old.relative_to.is_empty());
    }

    #[test]
    fn digits_of_agreement_follow_mitgcm() {
        assert_eq!(digits_of_agreement(1.0, 1.0), EXACT_DIGITS);
        approx::assert_abs_diff_eq!(digits_of_agreement(1.0, 1.001), -(0.001f64 / 1.0005).log10(), epsilon = 1e-12);
        approx::assert_abs_diff_eq!(digits_of_agreement(100.0, 101.0), 2.0 + (100.5f64).log10() - 2.0, epsilon = 1e-12);
    }

    #[test]
    fn scene_changes_name_the_key() {
        let a = "[rheology]\np_star = 15000.0\nk = 20.0\n";
        let b = "[rheology]\np_star = 16000.0\nk = 20.0\n";
        assert_eq!(scene_changes(a, b), vec!["rheology.p_star: 15000.0 -> 16000.0".to_string()]);
    }

    #[test]
    fn a_key_the_golden_leaves_out_at_its_default_is_not_a_scene_change() {
        let fresh = icepic_solver::Scene::default().to_toml();
        let golden: String = fresh.lines().filter(|l| !l.starts_with("flip =")).map(|l| format!("{l}\n")).collect();
        assert_ne!(golden, fresh, "the golden's text lacks solver.flip");
        assert!(scene_changes(&golden, &fresh).is_empty(), "{:?}", scene_changes(&golden, &fresh));
        let other = fresh.replace("flip = 1.0", "flip = 0.5");
        assert_eq!(scene_changes(&fresh, &other), vec!["solver.flip: 1.0 -> 0.5".to_string()]);
    }

    #[test]
    fn default_tolerances_round_trip_through_json() {
        let t = default_tolerances();
        let back: BTreeMap<String, Tolerance> = serde_json::from_str(&serde_json::to_string(&t).unwrap()).unwrap();
        assert_eq!(t, back);
    }
}
