//! What a golden check and a refresh promise, on a tiny golden set made in a temporary folder
//! (a 8 x 4 cell channel, 4 steps: milliseconds per run).

use std::path::Path;

use icepic_harness::record;
use icepic_harness::regression::golden::{self, GoldenError, GoldenSet, RefreshOptions, RefreshOutcome};

#[path = "../../tests/scenes/mod.rs"]
mod scenes;

/// The tiny square channel, its tolerance never met: the run is unconverged whatever the solver.
fn tiny(overrides: &[&str]) -> String {
    let mut all = vec!["solver.pseudo_tolerance=1e-12"];
    all.extend_from_slice(overrides);
    scenes::with(scenes::TINY_SQUARE, &all)
}

const ALLOW: RefreshOptions = RefreshOptions { allow_unconverged: true, force: false, dry_run: false };

/// A golden set with the scene `tiny` and, when `with_golden`, its golden file.
fn tiny_set(with_golden: bool) -> (tempfile::TempDir, GoldenSet) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("scenes")).unwrap();
    std::fs::write(dir.path().join("scenes/tiny.toml"), tiny(&[])).unwrap();
    let set = GoldenSet::new(dir.path());
    if with_golden {
        let mut report = String::new();
        assert_eq!(golden::refresh(&set, "tiny", ALLOW, &mut report).unwrap(), RefreshOutcome::Created, "{report}");
    }
    (dir, set)
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

fn assert_names_file(err: &GoldenError, path: &Path) {
    let msg = err.to_string();
    assert!(matches!(err, GoldenError::GoldenFile { .. }), "{msg}");
    assert!(msg.contains(&path.display().to_string()), "the error must name {}: {msg}", path.display());
}

#[test]
fn corrupt_golden_file_is_an_error_naming_the_file() {
    let (_dir, set) = tiny_set(true);
    let path = set.golden_path("tiny");
    let good = std::fs::read(&path).unwrap();
    // Every single flipped byte, anywhere in the file, is caught (magic, CRCs, record framing).
    for k in 0..good.len() {
        let mut bad = good.clone();
        bad[k] ^= 0x55;
        assert!(record::decode(&bad).is_err(), "flipping byte {k} of {} went unnoticed", good.len());
    }
    // Through the check, a corrupt file fails before any run, naming the file.
    let mut bad = good.clone();
    bad[good.len() / 2] ^= 0x01;
    std::fs::write(&path, &bad).unwrap();
    assert_names_file(&golden::check(&set, "tiny", &[]).unwrap_err(), &path);
}

#[test]
fn truncated_golden_file_is_an_error_naming_the_file() {
    let (_dir, set) = tiny_set(true);
    let path = set.golden_path("tiny");
    let good = std::fs::read(&path).unwrap();
    for len in [0, 1, 8, good.len() / 3, good.len() / 2, good.len() - 9, good.len() - 1] {
        assert!(record::decode(&good[..len]).is_err(), "truncation to {len} bytes went unnoticed");
    }
    std::fs::write(&path, &good[..good.len() / 2]).unwrap();
    let err = golden::check(&set, "tiny", &[]).unwrap_err();
    assert_names_file(&err, &path);
    assert!(err.to_string().contains("truncated"), "{err}");
}

#[test]
fn missing_golden_file_is_an_error_naming_the_file() {
    let (_dir, set) = tiny_set(false);
    let err = golden::check(&set, "tiny", &[]).unwrap_err();
    assert_names_file(&err, &set.golden_path("tiny"));
}

#[test]
fn a_run_recording_without_tolerances_is_not_a_golden() {
    let (_dir, set) = tiny_set(true);
    let path = set.golden_path("tiny");
    let mut rec = record::read(&path).unwrap();
    rec.golden = None;
    std::fs::write(&path, record::encode_recording(&rec).unwrap()).unwrap();
    let err = golden::check(&set, "tiny", &[]).unwrap_err();
    assert_names_file(&err, &path);
    assert!(err.to_string().contains("tolerances"), "{err}");
}

#[test]
fn an_identical_fresh_run_passes_bit_identical() {
    let (_dir, set) = tiny_set(true);
    let c = golden::check(&set, "tiny", &[]).unwrap();
    assert!(c.identical(), "{c}");
    assert!(c.to_string().contains("PASS (bit-identical)"), "{c}");
}

#[test]
fn check_with_a_changed_strength_fails_with_a_readable_report() {
    let (_dir, set) = tiny_set(true);
    let c = golden::check(&set, "tiny", &["rheology.p_star=16000".to_string()]).unwrap();
    assert!(!c.passed(), "{c}");
    let report = c.to_string();
    for needle in
        ["FAIL", "rheology.p_star: 15000.0 -> 16000.0", "force.fx ", "first fail", "digits", "out of tolerance:"]
    {
        assert!(report.contains(needle), "report lacks '{needle}':\n{report}");
    }
    let fx = c.fields.iter().find(|f| f.field == "force.fx").unwrap();
    assert!(fx.failures > 0 && fx.first_failure.is_some() && fx.min_digits < 5.0, "{fx:?}");
}

#[test]
fn a_different_time_axis_is_a_failure_not_a_comparison() {
    let (_dir, set) = tiny_set(true);
    let c = golden::check(&set, "tiny", &["time.duration=3".to_string()]).unwrap();
    assert!(!c.passed() && c.time_axis.is_some() && c.fields.is_empty(), "{c}");
}

#[test]
fn refresh_refuses_an_unconverged_run_unless_allowed_and_writes_nothing() {
    let (dir, set) = tiny_set(false);
    let mut report = String::new();
    let strict = RefreshOptions { allow_unconverged: false, ..ALLOW };
    let err = golden::refresh(&set, "tiny", strict, &mut report).unwrap_err();
    assert!(matches!(err, GoldenError::Refused { .. }) && err.to_string().contains("--allow-unconverged"), "{err}");
    assert_eq!(files_in(dir.path()), ["scenes"], "nothing written");
    assert_eq!(golden::refresh(&set, "tiny", ALLOW, &mut report).unwrap(), RefreshOutcome::Created);
}

#[test]
fn refresh_is_atomic_a_failed_write_leaves_the_old_golden_intact() {
    let (dir, set) = tiny_set(true);
    let path = set.golden_path("tiny");
    let before = std::fs::read(&path).unwrap();
    assert_eq!(files_in(dir.path()), ["scenes", "tiny.mcap"], "a successful refresh leaves no temporary file");
    // Block the temporary file's name with a folder, so that the write fails half-way.
    let blocker = dir.path().join(format!(".tiny.mcap.tmp-{}", std::process::id()));
    std::fs::create_dir(&blocker).unwrap();
    let mut report = String::new();
    let err = golden::refresh(&set, "tiny", RefreshOptions { force: true, ..ALLOW }, &mut report).unwrap_err();
    assert_names_file(&err, &path);
    assert_eq!(std::fs::read(&path).unwrap(), before, "the old golden is untouched");
    std::fs::remove_dir(&blocker).unwrap();
    assert_eq!(files_in(dir.path()), ["scenes", "tiny.mcap"]);
}

#[test]
fn refresh_describes_the_change_before_writing_and_keeps_an_unchanged_file() {
    let (_dir, set) = tiny_set(true);
    let path = set.golden_path("tiny");
    let before = std::fs::read(&path).unwrap();
    let mut report = String::new();
    assert_eq!(golden::refresh(&set, "tiny", ALLOW, &mut report).unwrap(), RefreshOutcome::Unchanged);
    assert_eq!(std::fs::read(&path).unwrap(), before, "an unchanged golden is not rewritten");

    let scene = set.scene_path("tiny");
    std::fs::write(&scene, tiny(&["ice.particles_per_cell=5.0"])).unwrap();
    let mut report = String::new();
    let dry = RefreshOptions { dry_run: true, ..ALLOW };
    assert_eq!(golden::refresh(&set, "tiny", dry, &mut report).unwrap(), RefreshOutcome::WouldWrite);
    assert_eq!(std::fs::read(&path).unwrap(), before, "a dry run writes nothing");
    assert!(report.contains("ice.particles_per_cell: 4.0 -> 5.0") && report.contains("force.fx"), "{report}");

    let mut report = String::new();
    assert_eq!(golden::refresh(&set, "tiny", ALLOW, &mut report).unwrap(), RefreshOutcome::Updated);
    let after = record::read(&path).unwrap();
    assert!(after.scene_toml().contains("particles_per_cell = 5.0"));
    for key in ["solver_version", "git_commit", "created_utc", "settings_hash", "build_profile"] {
        assert!(after.run.contains_key(key), "provenance lacks {key}");
    }
    assert!(golden::check(&set, "tiny", &[]).unwrap().identical());
}

#[test]
fn unknown_golden_name_lists_the_known_ones() {
    let (_dir, set) = tiny_set(false);
    let err = set.select(&["circel".to_string()]).unwrap_err();
    assert!(err.to_string().contains("there are: tiny"), "{err}");
}
