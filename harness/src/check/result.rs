//! The typed result every check returns, shared by `icepic verify`, `cargo test` and later
//! reports.
//!
//! A check makes one or more claims; each claim is a [`CheckResult`]: the quantity measured, its
//! value, what it is compared with ([`Expected`]) and why that tolerance ([`CheckResult::tolerance_source`]),
//! the verdict, and the evidence: the table of runs behind the number. Everything serializes with
//! serde (`icepic verify --json`).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use crate::json::{nan_if_null, nan_if_null_values};

/// The outcome of one claim. A check gives `Pass`, `Fail` or `Info`; the gate
/// ([`CheckResult::mark_known`]) turns a listed failure into `Known` (its value inside its
/// pinned band) or leaves it `Fail` (outside), and a listed claim that passes into
/// `UnexpectedPass`: the convention of pytest's strict xfail and LLVM lit's XFAIL/XPASS.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Pass,
    Fail,
    /// Measured and reported, with no bound to meet (e.g. a convergence rate we only record).
    Info,
    /// A known failure: the claim fails, as listed, with its value inside the pinned band.
    Known,
    /// A known failure that now passes: the listing is out of date (a fix, or a changed claim).
    UnexpectedPass,
}

impl Verdict {
    pub fn from_bool(ok: bool) -> Verdict {
        if ok {
            Verdict::Pass
        } else {
            Verdict::Fail
        }
    }
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "FAIL",
            Verdict::Info => "info",
            Verdict::Known => "known",
            Verdict::UnexpectedPass => "UNEXPECTED PASS",
        }
    }
    /// Whether this verdict fails the gate (`icepic verify` exits 1): a failure, or a known
    /// failure that passes.
    pub fn fails_gate(self) -> bool {
        matches!(self, Verdict::Fail | Verdict::UnexpectedPass)
    }
    /// The check's own verdict, before the known-failure listing was applied.
    pub fn of_check(self) -> Verdict {
        match self {
            Verdict::Known => Verdict::Fail,
            Verdict::UnexpectedPass => Verdict::Pass,
            v => v,
        }
    }
}

/// A known failure as applied to its claim: the one-sentence reason and the band its measured
/// value is pinned in (`low <= measured <= high`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KnownMark {
    pub reason: String,
    #[serde(deserialize_with = "nan_if_null")]
    pub low: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub high: f64,
}

impl KnownMark {
    pub fn new(reason: &str, low: f64, high: f64) -> KnownMark {
        KnownMark { reason: reason.into(), low, high }
    }
    pub fn holds(&self, measured: f64) -> bool {
        (self.low..=self.high).contains(&measured)
    }
    pub fn describe(&self) -> String {
        format!("[{}, {}]", num(self.low), num(self.high))
    }
}

/// What the measured value is compared with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Expected {
    /// measured <= bound.
    AtMost {
        #[serde(deserialize_with = "nan_if_null")]
        bound: f64,
    },
    /// measured >= bound.
    AtLeast {
        #[serde(deserialize_with = "nan_if_null")]
        bound: f64,
    },
    /// |measured - value| <= tolerance (absolute).
    Near {
        #[serde(deserialize_with = "nan_if_null")]
        value: f64,
        #[serde(deserialize_with = "nan_if_null")]
        tolerance: f64,
    },
    /// low <= measured <= high (a two-sided band).
    Within {
        #[serde(deserialize_with = "nan_if_null")]
        low: f64,
        #[serde(deserialize_with = "nan_if_null")]
        high: f64,
    },
    /// No bound: the value is reported only.
    Report,
}

impl Expected {
    pub fn holds(&self, measured: f64) -> bool {
        match *self {
            Expected::AtMost { bound } => measured <= bound,
            Expected::AtLeast { bound } => measured >= bound,
            Expected::Near { value, tolerance } => (measured - value).abs() <= tolerance,
            Expected::Within { low, high } => (low..=high).contains(&measured),
            Expected::Report => true,
        }
    }

    pub fn describe(&self) -> String {
        match *self {
            Expected::AtMost { bound } => format!("<= {}", num(bound)),
            Expected::AtLeast { bound } => format!(">= {}", num(bound)),
            Expected::Near { value, tolerance } => format!("{} +- {}", num(value), num(tolerance)),
            Expected::Within { low, high } => format!("in [{}, {}]", num(low), num(high)),
            Expected::Report => "(reported)".into(),
        }
    }
}

/// How many significant digits of the measured value enter the reviewed snapshot (see
/// [`SnapshotRow`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Rounding {
    /// A physical value: [`PHYSICAL_DIGITS`] significant digits.
    Physical,
    /// A round-off level value (e.g. 2e-16): [`ROUND_OFF_DIGITS`] significant digit, its order of
    /// magnitude, so that a drift from 1e-14 to just under the bound shows.
    RoundOff,
}

/// Significant digits of a physical value in the snapshot.
pub const PHYSICAL_DIGITS: usize = 2;
/// Significant digits of a round-off level value in the snapshot.
pub const ROUND_OFF_DIGITS: usize = 1;

impl Rounding {
    pub fn digits(self) -> usize {
        match self {
            Rounding::Physical => PHYSICAL_DIGITS,
            Rounding::RoundOff => ROUND_OFF_DIGITS,
        }
    }
}

/// One cell of an evidence table. A NaN (a run that failed) is written as `null` and reads back
/// as `Num(NaN)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Cell {
    Int(i64),
    Num(f64),
    Text(String),
    Bool(bool),
}

impl<'de> Deserialize<'de> for Cell {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Cell, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Written {
            Int(i64),
            Num(f64),
            Text(String),
            Bool(bool),
            Null(()),
        }
        Ok(match Written::deserialize(d)? {
            Written::Int(i) => Cell::Int(i),
            Written::Num(x) => Cell::Num(x),
            Written::Text(s) => Cell::Text(s),
            Written::Bool(b) => Cell::Bool(b),
            Written::Null(()) => Cell::Num(f64::NAN),
        })
    }
}

impl From<f64> for Cell {
    fn from(x: f64) -> Cell {
        Cell::Num(x)
    }
}
impl From<usize> for Cell {
    fn from(x: usize) -> Cell {
        Cell::Int(x as i64)
    }
}
impl From<u32> for Cell {
    fn from(x: u32) -> Cell {
        Cell::Int(x as i64)
    }
}
impl From<u64> for Cell {
    fn from(x: u64) -> Cell {
        Cell::Int(x as i64)
    }
}
impl From<bool> for Cell {
    fn from(x: bool) -> Cell {
        Cell::Bool(x)
    }
}
impl From<&str> for Cell {
    fn from(x: &str) -> Cell {
        Cell::Text(x.to_string())
    }
}
impl From<String> for Cell {
    fn from(x: String) -> Cell {
        Cell::Text(x)
    }
}

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            Cell::Int(i) => write!(f, "{i}"),
            Cell::Num(x) => f.write_str(&num(*x)),
            Cell::Text(s) => f.write_str(s),
            Cell::Bool(b) => write!(f, "{b}"),
        }
    }
}

/// The runs behind a number: one row per run (or per grid, per step, ...).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Table {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    pub fn new(columns: &[&str]) -> Table {
        Table { columns: columns.iter().map(|c| c.to_string()).collect(), rows: Vec::new() }
    }
    pub fn push(&mut self, row: Vec<Cell>) {
        debug_assert_eq!(row.len(), self.columns.len(), "row width matches the header");
        self.rows.push(row);
    }
    /// Plain fixed-width text rendering.
    pub fn render(&self) -> String {
        let cells: Vec<Vec<String>> = self.rows.iter().map(|r| r.iter().map(|c| c.to_string()).collect()).collect();
        let mut width: Vec<usize> = self.columns.iter().map(|c| c.len()).collect();
        for r in &cells {
            for (k, c) in r.iter().enumerate() {
                width[k] = width[k].max(c.len());
            }
        }
        let mut out = String::new();
        let line = |out: &mut String, r: &[String]| {
            let parts: Vec<String> = r.iter().enumerate().map(|(k, c)| format!("{c:>w$}", w = width[k])).collect();
            let _ = writeln!(out, "  {}", parts.join("  "));
        };
        line(&mut out, &self.columns);
        for r in &cells {
            line(&mut out, r);
        }
        out
    }
}

/// One claim of one check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckResult {
    /// The check this claim belongs to (`stress_ratio`, `mass_conservation`, ...).
    pub check: String,
    /// Stable identifier of the claim (`stress_ratio.identity`), used by the snapshot and tests.
    pub id: String,
    /// The claim in words.
    pub claim: String,
    /// What is measured, with its unit.
    pub quantity: String,
    /// NaN when the run behind it failed (written as `null`).
    #[serde(deserialize_with = "nan_if_null")]
    pub measured: f64,
    pub expected: Expected,
    /// Why this tolerance: where the number comes from.
    pub tolerance_source: String,
    pub verdict: Verdict,
    /// The conditions beside the bound that were not met ([`CheckResult::require`]): why a claim
    /// whose value is inside its bound fails (divergent, a run stopped, ...).
    #[serde(default)]
    pub unmet: Vec<String>,
    /// The known-failure listing of this claim, if it has one ([`CheckResult::mark_known`]).
    #[serde(default)]
    pub known: Option<KnownMark>,
    /// Anything the reader needs to interpret the verdict (non-convergence, a failed run, ...).
    pub notes: Vec<String>,
    pub rounding: Rounding,
    /// Derived numbers beside the headline (observed order, GCI, ...).
    #[serde(deserialize_with = "nan_if_null_values")]
    pub metrics: BTreeMap<String, f64>,
    pub evidence: Table,
}

impl CheckResult {
    /// A claim whose verdict follows from `expected` alone.
    pub fn new(
        check: &str,
        id: &str,
        claim: &str,
        quantity: &str,
        measured: f64,
        expected: Expected,
        source: &str,
    ) -> Self {
        let verdict = match expected {
            Expected::Report => Verdict::Info,
            _ => Verdict::from_bool(expected.holds(measured)),
        };
        CheckResult {
            check: check.into(),
            id: id.into(),
            claim: claim.into(),
            quantity: quantity.into(),
            measured,
            expected,
            tolerance_source: source.into(),
            verdict,
            unmet: Vec::new(),
            known: None,
            notes: Vec::new(),
            rounding: Rounding::Physical,
            metrics: BTreeMap::new(),
            evidence: Table::default(),
        }
    }
    pub fn with_evidence(mut self, t: Table) -> Self {
        self.evidence = t;
        self
    }
    pub fn with_rounding(mut self, r: Rounding) -> Self {
        self.rounding = r;
        self
    }
    pub fn note(mut self, n: impl Into<String>) -> Self {
        self.notes.push(n.into());
        self
    }
    pub fn metric(mut self, k: &str, v: f64) -> Self {
        self.metrics.insert(k.into(), v);
        self
    }
    /// Demote a pass to a fail with a reason (a condition beside the bound, e.g. a failed run).
    pub fn require(mut self, ok: bool, why: impl Into<String>) -> Self {
        if !ok {
            if self.verdict == Verdict::Pass {
                self.verdict = Verdict::Fail;
            }
            let why = why.into();
            self.unmet.push(why.clone());
            self.notes.push(why);
        }
        self
    }
    pub fn passed(&self) -> bool {
        !self.verdict.fails_gate()
    }

    /// Apply the claim's known-failure listing (`None`: not listed) to the check's verdict: a
    /// listed failure with its value inside the pinned band is `Known`, outside it `Fail` (the
    /// failure changed: it needs a new review); a listed claim that passes is
    /// `UnexpectedPass`. Idempotent: it starts from the check's own verdict.
    pub fn mark_known(&mut self, known: Option<KnownMark>) {
        const LEFT: &str = "known failure whose value left its pinned band";
        self.unmet.retain(|u| !u.starts_with(LEFT));
        self.verdict = self.verdict.of_check();
        let Some(k) = known else {
            self.known = None;
            return;
        };
        match self.verdict {
            Verdict::Fail if k.holds(self.measured) => self.verdict = Verdict::Known,
            Verdict::Fail => self.unmet.push(format!(
                "{LEFT} {}: measured {}; review the failure and its entry",
                k.describe(),
                num(self.measured)
            )),
            _ => self.verdict = Verdict::UnexpectedPass,
        }
        self.known = Some(k);
    }

    /// What the summary table's `why` column says: the reason of a known failure, what changed
    /// for a listed claim that now passes or left its band, and, for a failure whose value is
    /// inside its bound, the unmet conditions.
    pub fn why(&self) -> String {
        match (self.verdict, &self.known) {
            (Verdict::Known, Some(k)) => format!("{} (pinned in {})", k.reason, k.describe()),
            (Verdict::UnexpectedPass, Some(k)) => {
                format!("listed as a known failure (pinned in {}) but passes: update the listing", k.describe())
            }
            (Verdict::Fail, _) => {
                let outside = (!self.expected.holds(self.measured)).then(|| {
                    if self.measured.is_nan() {
                        "no value (a run failed)".to_string()
                    } else {
                        format!("outside the bound {}", self.expected.describe())
                    }
                });
                outside.into_iter().chain(self.unmet.iter().cloned()).collect::<Vec<_>>().join("; ")
            }
            _ => String::new(),
        }
    }
}

/// A number in a short, readable form (4 significant digits; scientific outside 1e-3..1e5).
pub fn num(x: f64) -> String {
    if x.is_nan() {
        return "none".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

/// A claim reduced to what a reviewer must see change: the verdict, the measured value and the
/// bound, rounded to the claim's [`Rounding`] digits, and for a known failure its pinned band.
/// Wall times never enter it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnapshotRow {
    pub id: String,
    pub verdict: Verdict,
    pub measured: String,
    pub expected: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pinned: Option<String>,
}

/// Claims that fail the gate, each as `id (verdict: why)`: they cannot enter a snapshot.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("claims that fail the gate cannot enter a snapshot: {}", .0.join(", "))]
pub struct GateFailures(pub Vec<String>);

/// The rounded rows of the reviewed snapshot: every claim, the known failures included with
/// their values. A claim that fails the gate cannot enter a snapshot (a snapshot that holds a
/// failure accepts it): the error lists them; a failure must be fixed or listed with its reason
/// and pinned band in [`crate::check::known_failures::KNOWN_FAILURES`], an unexpected pass
/// unlisted.
pub fn snapshot_rows(results: &[CheckResult]) -> Result<Vec<SnapshotRow>, GateFailures> {
    let failed: Vec<String> = results
        .iter()
        .filter(|r| r.verdict.fails_gate())
        .map(|r| format!("{} ({}: {})", r.id, r.verdict.label(), r.why()))
        .collect();
    if !failed.is_empty() {
        return Err(GateFailures(failed));
    }
    Ok(results
        .iter()
        .map(|r| {
            let d = r.rounding.digits();
            SnapshotRow {
                id: r.id.clone(),
                verdict: r.verdict,
                measured: significant(r.measured, d),
                expected: rounded_expected(&r.expected, d),
                pinned: r.known.as_ref().map(|k| format!("in [{}, {}]", significant(k.low, d), significant(k.high, d))),
            }
        })
        .collect())
}

/// The bound with `d` significant digits.
fn rounded_expected(e: &Expected, d: usize) -> String {
    match *e {
        Expected::AtMost { bound } => format!("<= {}", significant(bound, d)),
        Expected::AtLeast { bound } => format!(">= {}", significant(bound, d)),
        Expected::Near { value, tolerance } => format!("{} +- {}", significant(value, d), significant(tolerance, d)),
        Expected::Within { low, high } => format!("in [{}, {}]", significant(low, d), significant(high, d)),
        Expected::Report => "(reported)".into(),
    }
}

/// `x` rounded to `d` >= 1 significant digits, in scientific notation: `3.1e-1` for (0.3125, 2),
/// `3e-1` for (0.3125, 1).
pub fn significant(x: f64, d: usize) -> String {
    if !x.is_finite() {
        return num(x);
    }
    if x == 0.0 {
        return "0".into();
    }
    format!("{x:.p$e}", p = d.max(1) - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_keeps_the_stated_digits() {
        assert_eq!(significant(0.3125, 2), "3.1e-1");
        assert_eq!(significant(0.3125, 1), "3e-1");
        assert_eq!(significant(4.6, 1), "5e0");
        assert_eq!(significant(-1.26e-7, 2), "-1.3e-7");
        assert_eq!(significant(0.0, 2), "0");
        assert_eq!(significant(f64::NAN, 2), "none");
    }

    #[test]
    fn a_failing_claim_cannot_enter_a_snapshot() {
        let pass = CheckResult::new("c", "c.ok", "", "", 0.5, Expected::AtMost { bound: 1.0 }, "");
        let fail = CheckResult::new("c", "c.bad", "", "", 2.0, Expected::AtMost { bound: 1.0 }, "");
        assert_eq!(snapshot_rows(std::slice::from_ref(&pass)).unwrap()[0].measured, "5.0e-1");
        let err = snapshot_rows(&[pass, fail]).unwrap_err().to_string();
        assert!(err.contains("c.bad") && !err.contains("c.ok"), "{err}");
    }

    #[test]
    fn a_drift_under_the_bound_shows_in_the_snapshot() {
        let row = |x: f64| {
            let r = CheckResult::new("c", "c.x", "", "", x, Expected::AtMost { bound: 1e-12 }, "")
                .with_rounding(Rounding::RoundOff);
            snapshot_rows(&[r]).unwrap()[0].measured.clone()
        };
        assert_ne!(row(1e-14), row(9e-13));
    }

    fn at_most(id: &str, measured: f64) -> CheckResult {
        CheckResult::new("c", id, "", "", measured, Expected::AtMost { bound: 1.0 }, "")
    }

    /// The snapshot holds a known failure's value and pinned band, and no claim that fails the
    /// gate.
    #[test]
    fn a_known_failure_enters_the_snapshot_with_its_band() {
        let mut k = at_most("c.k", 2.0);
        k.mark_known(Some(KnownMark::new("why", 1.5, 2.5)));
        let rows = snapshot_rows(std::slice::from_ref(&k)).unwrap();
        assert_eq!((rows[0].verdict, rows[0].measured.as_str()), (Verdict::Known, "2.0e0"));
        assert_eq!(rows[0].pinned.as_deref(), Some("in [1.5e0, 2.5e0]"));
        let mut x = at_most("c.x", 0.5);
        x.mark_known(Some(KnownMark::new("why", 1.5, 2.5)));
        assert!(snapshot_rows(&[k, x]).unwrap_err().to_string().contains("c.x (UNEXPECTED PASS"));
    }

    #[test]
    fn the_verdict_serialises_as_a_snake_case_field() {
        let mut r = at_most("c.k", 2.0);
        r.mark_known(Some(KnownMark::new("why", 1.5, 2.5)));
        let j = serde_json::to_value(&r).unwrap();
        assert_eq!(j["verdict"], "known");
        assert_eq!(j["known"]["low"], 1.5);
        r.mark_known(Some(KnownMark::new("why", 2.5, 3.5)));
        assert_eq!(serde_json::to_value(&r).unwrap()["verdict"], "fail");
        let back: CheckResult = serde_json::from_value(serde_json::to_value(&r).unwrap()).unwrap();
        assert_eq!(back, r);
        assert_eq!(serde_json::to_value(Verdict::UnexpectedPass).unwrap(), "unexpected_pass");
    }

    #[test]
    fn verdict_follows_the_bound() {
        let r = CheckResult::new("c", "c.x", "", "", 2.0, Expected::AtMost { bound: 1.0 }, "");
        assert_eq!(r.verdict, Verdict::Fail);
        let r =
            CheckResult::new("c", "c.x", "", "", 0.5, Expected::AtMost { bound: 1.0 }, "").require(false, "run failed");
        assert_eq!(r.verdict, Verdict::Fail);
        let r = CheckResult::new("c", "c.x", "", "", f64::NAN, Expected::AtMost { bound: 1.0 }, "");
        assert_eq!(r.verdict, Verdict::Fail, "NaN never passes");
    }

    /// `icepic report --verify FILE` reads what `icepic verify --json` writes, also for a failed
    /// run, whose NaNs are written as null.
    #[test]
    fn a_result_with_nan_reads_back_from_json() {
        let mut t = Table::new(&["peak", "status"]);
        t.push(vec![f64::NAN.into(), "diverged".into()]);
        let r = CheckResult::new("c", "c.x", "", "", f64::NAN, Expected::Near { value: 1.0, tolerance: f64::NAN }, "")
            .metric("order", f64::NAN)
            .with_evidence(t);
        let back: CheckResult = serde_json::from_str(&serde_json::to_string(&r).unwrap()).unwrap();
        assert!(back.measured.is_nan() && back.metrics["order"].is_nan());
        assert!(matches!(back.evidence.rows[0][0], Cell::Num(x) if x.is_nan()));
        assert_eq!(back.evidence.rows[0][1], Cell::Text("diverged".into()));
    }
}
