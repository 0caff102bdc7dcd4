//! The gate of `icepic verify`, `icepic verify --hard` and `icepic validate`: the verdict
//! counts, the exit status (0 when nothing failed and nothing passed unexpectedly, 1
//! otherwise), and the JSON that `icepic verify --json` writes and `--results` reads back.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::result::{num, CheckResult, Table, Verdict};
use crate::check::runner::Level;

/// Whether the gate fails (`icepic verify`, `--hard` and `validate` exit 1 then): some claim
/// failed, or a known failure passed unexpectedly.
pub fn gate_fails(results: &[CheckResult]) -> bool {
    results.iter().any(|r| r.verdict.fails_gate())
}

/// The exit status of a gate over `results`: 0 when nothing failed and nothing passed
/// unexpectedly, 1 otherwise.
pub fn gate_exit_code(results: &[CheckResult]) -> i32 {
    i32::from(gate_fails(results))
}

/// How many claims have each verdict, in [`Verdict`] order.
pub fn tally(results: &[CheckResult]) -> Tally {
    let n = |v: Verdict| results.iter().filter(|r| r.verdict == v).count();
    Tally {
        claims: results.len(),
        pass: n(Verdict::Pass),
        fail: n(Verdict::Fail),
        info: n(Verdict::Info),
        known: n(Verdict::Known),
        unexpected_pass: n(Verdict::UnexpectedPass),
    }
}

/// The verdict counts of a result set (for the JSON and the summary line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Tally {
    pub claims: usize,
    pub pass: usize,
    pub fail: usize,
    pub info: usize,
    pub known: usize,
    pub unexpected_pass: usize,
}

impl std::fmt::Display for Tally {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "{} claims: {} pass, {} info, {} known, {} failed, {} unexpected pass; gate {}",
            self.claims,
            self.pass,
            self.info,
            self.known,
            self.fail,
            self.unexpected_pass,
            if self.fail + self.unexpected_pass == 0 { "passes (exit 0)" } else { "fails (exit 1)" }
        )
    }
}

/// What `icepic verify --json` prints: the level, the tally and every claim with its verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VerifyOutput {
    pub solver_version: String,
    pub level: Level,
    /// The number of claims that fail the gate (failures and unexpected passes).
    pub failed: usize,
    #[serde(default)]
    pub tally: Option<Tally>,
    pub results: Vec<CheckResult>,
}

impl VerifyOutput {
    pub fn new(level: Level, results: Vec<CheckResult>) -> VerifyOutput {
        let t = tally(&results);
        VerifyOutput {
            solver_version: icepic_solver::VERSION.to_string(),
            level,
            failed: t.fail + t.unexpected_pass,
            tally: Some(t),
            results,
        }
    }
}

/// The one table of `icepic verify` (and of `--hard` and `validate`): every claim, its value,
/// bound, verdict and why (see [`CheckResult::why`]), then the tally and the gate.
pub fn render_summary(results: &[CheckResult]) -> String {
    let mut t = Table::new(&["claim", "measured", "expected", "verdict"]);
    for r in results {
        t.push(vec![
            r.id.clone().into(),
            num(r.measured).into(),
            r.expected.describe().into(),
            r.verdict.label().into(),
        ]);
    }
    // The table right-aligns its columns; the why column, free text, is appended left-aligned.
    let mut out = String::new();
    let rendered = t.render();
    let mut lines = rendered.lines();
    if let Some(header) = lines.next() {
        let _ = writeln!(out, "{header}  why");
    }
    for (line, r) in lines.zip(results) {
        let why = r.why();
        let _ = writeln!(out, "{}", if why.is_empty() { line.to_string() } else { format!("{line}  {why}") });
    }
    let _ = writeln!(out, "\n{}", tally(results));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::result::{Expected, KnownMark};

    fn at_most(id: &str, measured: f64) -> CheckResult {
        CheckResult::new("c", id, "", "", measured, Expected::AtMost { bound: 1.0 }, "")
    }

    /// Strict xfail: a listed failure inside its band is known and passes the gate; outside its
    /// band, or passing, it fails the gate; an unlisted failure fails it.
    #[test]
    fn a_known_failure_passes_the_gate_only_inside_its_band() {
        let band = || Some(KnownMark::new("why", 1.5, 2.5));
        let mut inside = at_most("c.in", 2.0);
        inside.mark_known(band());
        assert_eq!(inside.verdict, Verdict::Known);
        assert!(!gate_fails(std::slice::from_ref(&inside)));
        let mut worse = at_most("c.worse", 30.0);
        worse.mark_known(band());
        assert_eq!(worse.verdict, Verdict::Fail);
        assert!(worse.why().contains("left its pinned band"), "{}", worse.why());
        let mut fixed = at_most("c.fixed", 0.5);
        fixed.mark_known(band());
        assert_eq!(fixed.verdict, Verdict::UnexpectedPass);
        let unlisted = at_most("c.unlisted", 2.0);
        for r in [&worse, &fixed, &unlisted] {
            assert_eq!(gate_exit_code(std::slice::from_ref(r)), 1, "{}", r.id);
        }
        assert_eq!(gate_exit_code(&[inside.clone(), at_most("c.ok", 0.5)]), 0);
        // Applying the listing twice, or after it changed, starts from the check's verdict.
        inside.mark_known(band());
        assert_eq!(inside.verdict, Verdict::Known);
        worse.mark_known(Some(KnownMark::new("why", 20.0, 40.0)));
        assert_eq!((worse.verdict, worse.unmet.len()), (Verdict::Known, 0));
        inside.mark_known(None);
        assert_eq!((inside.verdict, inside.known.is_none()), (Verdict::Fail, true));
    }

    /// A failure whose value is inside its bound says why (the condition beside the bound).
    #[test]
    fn a_failure_inside_its_bound_says_why() {
        let r = at_most("c.x", 0.5).require(false, "divergent: the differences do not shrink");
        assert_eq!(r.verdict, Verdict::Fail);
        assert_eq!(r.why(), "divergent: the differences do not shrink");
        assert!(render_summary(&[r]).contains("FAIL  divergent"));
        assert!(at_most("c.y", 2.0).why().starts_with("outside the bound <= 1.000"));
    }
}
