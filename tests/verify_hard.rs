//! End to end: `icepic verify --hard` runs every scene of a catalogue folder and prints one
//! outcome line per scene; it exits 1 exactly when some scene failed, and never crashes. The
//! scenes themselves are tested in harness/tests/hard_cases.rs; here a two-scene copy of the
//! catalogue, reduced to a 20 m grid and 6 particles per cell, keeps the run short.

use std::process::Command;

#[test]
fn verify_hard_prints_an_outcome_per_scene_and_exits_1_exactly_when_one_failed() {
    let catalogue = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("verify_hard");
    let _ = std::fs::remove_dir_all(&catalogue);
    std::fs::create_dir_all(&catalogue).unwrap();
    for name in ["no-ice.toml", "thin-ice.toml"] {
        std::fs::copy(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/hard").join(name),
            catalogue.join(name),
        )
        .unwrap();
    }
    let out = Command::new(env!("CARGO_BIN_EXE_icepic"))
        .args(["verify", "--hard", "--catalogue"])
        .arg(&catalogue)
        .args(["--set", "domain.cell_size=20", "--set", "ice.particles_per_cell=6"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let scenes = 2;
    let rows: Vec<&str> = stdout.lines().skip(1).take(scenes).collect();
    assert_eq!(rows.len(), scenes, "{stdout}");
    assert!(rows[0].starts_with("no-ice ") && rows[1].starts_with("thin-ice "), "{stdout}");
    for row in &rows {
        assert!(row.contains("PASS") || row.contains("STOPPED") || row.contains("FAIL"), "{row}");
        assert!(!row.contains("panicked"), "{row}");
    }
    let failed = rows.iter().filter(|r| r.contains("FAIL")).count();
    assert!(stdout.contains(&format!("{scenes} scene(s), {failed} failed")), "{stdout}");
    assert_eq!(out.status.code(), Some(i32::from(failed > 0)), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn hard_case_options_without_hard_are_rejected_with_exit_2() {
    let out =
        Command::new(env!("CARGO_BIN_EXE_icepic")).args(["verify", "--catalogue", "scenes/hard"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn verify_hard_with_a_bad_override_exits_2_naming_it() {
    let out = Command::new(env!("CARGO_BIN_EXE_icepic"))
        .args(["verify", "--hard", "--set", "domain.cel_size=20"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("domain.cel_size") && stderr.contains("did you mean `domain.cell_size`?"), "{stderr}");
}
