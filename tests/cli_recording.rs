//! The command line around recordings: `icepic run --out` writes `run.mcap`, and
//! `icepic golden` checks and refreshes a golden set (here a tiny one in a temporary folder).

use std::path::Path;
use std::process::{Command, Output};

#[path = "scenes/mod.rs"]
mod scenes;

/// The tiny square channel at a fixed step: two iterations a step never converge, and the
/// adaptive step would retry them; a fixed step keeps it at 4 steps.
fn tiny() -> String {
    scenes::with(scenes::TINY_SQUARE, &["time.adaptive=false"])
}

fn icepic(args: &[&str], ci: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_icepic"));
    c.args(args).env_remove("CI");
    if let Some(v) = ci {
        c.env("CI", v);
    }
    c.output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

fn tiny_set(dir: &Path) -> String {
    std::fs::create_dir_all(dir.join("scenes")).unwrap();
    std::fs::write(dir.join("scenes/tiny.toml"), tiny()).unwrap();
    dir.display().to_string()
}

#[test]
fn run_out_writes_an_mcap_with_the_scene_and_csv_only_on_request() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("tiny.toml");
    std::fs::write(&scene, tiny()).unwrap();
    let out = dir.path().join("out");
    // The tiny scene never converges (two iterations a step): keeping it needs the flag.
    let o = icepic(&["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "--allow-unconverged"], None);
    assert!(o.status.success(), "{}", text(&o));
    let rec = icepic_harness::record::read(&out.join("run.mcap")).unwrap();
    assert_eq!(rec.force.len(), 4);
    assert_eq!(rec.attachments[0].text, tiny(), "the scene file is attached as given");
    assert!(!out.join("force.csv").exists());
    let o =
        icepic(&["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "--csv", "--allow-unconverged"], None);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(std::fs::read_to_string(out.join("force.csv")).unwrap().lines().count(), 5);
}

#[test]
fn a_run_that_fails_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("tiny.toml");
    std::fs::write(&scene, tiny()).unwrap();
    let out = dir.path().join("out");
    let o =
        icepic(&["run", scene.to_str().unwrap(), "--set", "ice.thickness=-1", "--out", out.to_str().unwrap()], None);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(!out.exists());
}

#[test]
fn an_unconverged_run_exits_1_and_writes_nothing_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("tiny.toml");
    std::fs::write(&scene, tiny()).unwrap();
    let out = dir.path().join("out");
    let o = icepic(&["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "--json"], None);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(!out.exists(), "no file of an unconverged run");
    assert!(text(&o).contains("error: 4 step(s) ended") && text(&o).contains("--allow-unconverged"), "{}", text(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((j["converged"].as_bool(), j["files_written"].as_bool()), (Some(false), Some(false)));
    let o = icepic(&["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "--allow-unconverged"], None);
    assert!(o.status.success() && out.join("run.mcap").is_file(), "{}", text(&o));
    assert!(text(&o).contains("warning: 4 step(s) ended"), "{}", text(&o));
}

#[test]
fn golden_check_with_an_override_fails_with_a_report_and_exit_code_1() {
    let dir = tempfile::tempdir().unwrap();
    let set = tiny_set(dir.path());
    let o = icepic(&["golden", "refresh", "--dir", &set, "--allow-unconverged"], None);
    assert!(o.status.success(), "{}", text(&o));
    let o = icepic(&["golden", "check", "--dir", &set], None);
    assert!(o.status.success() && text(&o).contains("PASS (bit-identical)"), "{}", text(&o));
    let o = icepic(&["golden", "check", "--dir", &set, "--set", "rheology.p_star=16000"], None);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let report = text(&o);
    assert!(report.contains("FAIL") && report.contains("rheology.p_star: 15000.0 -> 16000.0"), "{report}");
    assert!(report.contains("0 passed, 1 failed"), "{report}");
}

#[test]
fn golden_refresh_is_refused_under_ci() {
    let dir = tempfile::tempdir().unwrap();
    let set = tiny_set(dir.path());
    let o = icepic(&["golden", "refresh", "--dir", &set, "--allow-unconverged"], Some("true"));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("never refreshed by CI"), "{}", text(&o));
    assert!(!dir.path().join("tiny.mcap").exists());
}

#[test]
fn golden_check_of_an_unknown_name_or_a_bad_override_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let set = tiny_set(dir.path());
    let o = icepic(&["golden", "check", "--dir", &set, "circel"], None);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let o = icepic(&["golden", "check", "--dir", &set, "--set", "rheology.p_sta=1"], None);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}
