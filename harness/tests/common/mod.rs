//! Helpers shared by the check tests: run a check once per test binary and look up its claims.

#![allow(dead_code)]

use icepic_harness::check::{CheckResult, Verdict};

/// The claim `id` among `results`.
pub fn claim<'a>(results: &'a [CheckResult], id: &str) -> &'a CheckResult {
    results.iter().find(|r| r.id == id).unwrap_or_else(|| panic!("no claim {id}"))
}

/// Everything a reader needs when a claim fails.
pub fn explain(r: &CheckResult) -> String {
    format!(
        "{}\n  {}: measured {:e}, expected {} ({})\n  notes: {}\n  metrics: {:?}\n{}",
        r.claim,
        r.quantity,
        r.measured,
        r.expected.describe(),
        r.tolerance_source,
        r.notes.join("; "),
        r.metrics,
        r.evidence.render()
    )
}

pub fn assert_pass(r: &CheckResult) {
    assert_eq!(r.verdict, Verdict::Pass, "{} failed:\n{}", r.id, explain(r));
}

/// The check's mechanics, whatever the verdict: a finite or NaN-explained value and evidence.
pub fn assert_reported(r: &CheckResult, min_rows: usize) {
    assert!(
        r.evidence.rows.len() >= min_rows,
        "{}: {} evidence rows, expected >= {min_rows}",
        r.id,
        r.evidence.rows.len()
    );
    assert!(!r.tolerance_source.is_empty(), "{}: tolerance without a source", r.id);
    for row in &r.evidence.rows {
        assert_eq!(row.len(), r.evidence.columns.len(), "{}: ragged evidence row", r.id);
    }
}

/// The claim passes, or it is a known failure at `level` that fails inside its pinned band
/// (`icepic_harness::check::known_failures`): a listed claim that passes or leaves its band, or
/// an unlisted one that fails, fails the test, with what to change.
pub fn assert_pass_or_known(r: &CheckResult, level: icepic_harness::check::runner::Level) {
    if let Err(errors) = icepic_harness::check::known_failures::audit(std::slice::from_ref(r), level) {
        panic!("{}\n{}", errors.join("\n"), explain(r));
    }
}
