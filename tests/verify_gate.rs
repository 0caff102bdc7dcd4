//! End to end: the exit status of `icepic verify` as a gate, on synthetic result sets written
//! through the library (`icepic verify --results FILE` judges saved results against today's
//! known-failure table, the same path as a run): 0 when every claim passes or is a known failure
//! inside its pinned band; 1 for an unlisted failure, a known failure outside its band, or a
//! known failure that passes. No simulation runs.

use std::process::Command;

use icepic_harness::check::gate::VerifyOutput;
use icepic_harness::check::known_failures::KNOWN_FAILURES;
use icepic_harness::check::runner::Level;
use icepic_harness::check::{CheckResult, Expected};

/// A claim `id` that measures `measured` against `<= bound`.
fn claim(id: &str, measured: f64, bound: f64) -> CheckResult {
    CheckResult::new("synthetic", id, "a synthetic claim", "x", measured, Expected::AtMost { bound }, "test")
}

/// The first known failure, a level it is pinned at, and its band.
fn listed() -> (&'static str, Level, f64, f64) {
    let k = KNOWN_FAILURES.first().expect("a known failure");
    let p = k.pins[0];
    (k.id, p.levels[0], p.low, p.high)
}

/// `icepic verify --results FILE [extra]` on `results` saved at `level`: (exit code, stdout).
fn gate(name: &str, level: Level, results: Vec<CheckResult>, extra: &[&str]) -> (Option<i32>, String) {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("verify_gate");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{name}.json"));
    std::fs::write(&file, serde_json::to_string(&VerifyOutput::new(level, results)).unwrap()).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_icepic"))
        .args(["verify", "--results"])
        .arg(&file)
        .args(extra)
        .output()
        .unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stdout).into_owned())
}

/// A passing claim and a listed failure whose value is inside its band (the check's own
/// verdict: fail, the bound being below the value).
fn as_expected() -> (Level, Vec<CheckResult>) {
    let (id, level, low, high) = listed();
    let mid = 0.5 * (low + high);
    (level, vec![claim("synthetic.ok", 0.5, 1.0), claim(id, mid, 0.5 * low)])
}

#[test]
fn verify_exits_0_when_every_claim_passes_or_fails_as_known() {
    let (level, results) = as_expected();
    let (code, stdout) = gate("as_expected", level, results, &[]);
    assert_eq!(code, Some(0), "{stdout}");
    let (id, ..) = listed();
    let row = stdout.lines().find(|l| l.contains(id)).expect("the known failure's row");
    assert!(row.contains(" known ") && row.contains("pinned in ["), "{row}");
    assert!(stdout.contains("1 known, 0 failed, 0 unexpected pass; gate passes (exit 0)"), "{stdout}");
}

#[test]
fn verify_exits_1_on_a_failure_that_is_not_known() {
    let (level, mut results) = as_expected();
    results.push(claim("synthetic.broken", 2.0, 1.0));
    let (code, stdout) = gate("unlisted_failure", level, results, &[]);
    assert_eq!(code, Some(1), "{stdout}");
    let row = stdout.lines().find(|l| l.contains("synthetic.broken")).expect("its row");
    assert!(row.contains(" FAIL ") && row.contains("outside the bound"), "{row}");
}

#[test]
fn verify_exits_1_when_a_known_failure_leaves_its_band() {
    let (id, level, _, high) = listed();
    let results = vec![claim("synthetic.ok", 0.5, 1.0), claim(id, 4.0 * high, 0.0)];
    let (code, stdout) = gate("out_of_band", level, results, &[]);
    assert_eq!(code, Some(1), "{stdout}");
    let row = stdout.lines().find(|l| l.contains(id)).expect("its row");
    assert!(row.contains(" FAIL ") && row.contains("left its pinned band"), "{row}");
}

#[test]
fn verify_exits_1_when_a_known_failure_passes_unexpectedly() {
    let (id, level, low, _) = listed();
    let results = vec![claim("synthetic.ok", 0.5, 1.0), claim(id, low, 2.0 * low.abs() + 1.0)];
    let (code, stdout) = gate("unexpected_pass", level, results.clone(), &[]);
    assert_eq!(code, Some(1), "{stdout}");
    assert!(stdout.lines().any(|l| l.contains(id) && l.contains("UNEXPECTED PASS")), "{stdout}");
    // The JSON carries the verdict as a typed field.
    let (code, json) = gate("unexpected_pass_json", level, results, &["--json"]);
    assert_eq!(code, Some(1));
    let j: serde_json::Value = serde_json::from_str(&json).unwrap();
    let r = j["results"].as_array().unwrap().iter().find(|r| r["id"] == id).unwrap();
    assert_eq!(r["verdict"], "unexpected_pass");
    assert_eq!((j["failed"].as_u64(), j["tally"]["unexpected_pass"].as_u64()), (Some(1), Some(1)));
}

#[test]
fn a_known_failure_is_known_only_at_its_pinned_level() {
    let (id, level, low, high) = listed();
    let other = [Level::Test, Level::Quick, Level::Standard, Level::Full]
        .into_iter()
        .find(|l| KNOWN_FAILURES[0].pin(*l).is_none())
        .expect("a level without a pin");
    let mid = 0.5 * (low + high);
    assert_eq!(gate("at_level", level, vec![claim(id, mid, 0.5 * low)], &[]).0, Some(0));
    assert_eq!(gate("other_level", other, vec![claim(id, mid, 0.5 * low)], &[]).0, Some(1));
}
