//! End to end: `icepic verify --hard` runs every scene of a catalogue folder and prints one
//! outcome line per scene, judged against what the file must show
//! (`icepic_harness::regression::hard_expectations`), then every claim with its verdict; it
//! exits 0 when the only failures are known ones inside their pinned bands, and never crashes. The scenes themselves are tested in
//! harness/tests/hard_cases.rs; here a three-scene copy of the catalogue, reduced to a 20 m grid
//! and 6 particles per cell, keeps the run short: no-ice and thin-ice must PASS, slow-drift is a
//! known failure (its pack spreads at the free edges faster than the drift).

use std::process::Command;

use icepic_harness::regression::hard_expectations::expectation;

/// The outcome the catalogue documents for `stem` on cells of `dx` metres: KNOWN FAILURE where a
/// claim (or convergence) is known to fail at that size, PASS (or STOPPED, where the file allows
/// a stop) otherwise.
fn documented(stem: &str, dx: f64) -> &'static [&'static str] {
    let e = expectation(stem).unwrap_or_else(|| panic!("{stem}: no expectation"));
    let at = |k: &Option<icepic_harness::regression::hard_expectations::Known>| {
        k.is_some_and(|k| k.cell_sizes.contains(&dx))
    };
    if e.claims.iter().any(|c| at(&c.known_failure)) || at(&e.unconverged) {
        &["KNOWN FAILURE"]
    } else if e.may_stop {
        &["PASS", "STOPPED"]
    } else {
        &["PASS"]
    }
}

#[test]
fn verify_hard_prints_the_documented_outcome_per_scene_and_exits_0_when_only_known_failures_fail() {
    let catalogue = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("verify_hard");
    let _ = std::fs::remove_dir_all(&catalogue);
    std::fs::create_dir_all(&catalogue).unwrap();
    let names = ["no-ice", "slow-drift", "thin-ice"];
    for name in names {
        std::fs::copy(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/hard").join(format!("{name}.toml")),
            catalogue.join(format!("{name}.toml")),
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
    let rows: Vec<&str> = stdout.lines().skip(1).take(names.len()).collect();
    assert_eq!(rows.len(), names.len(), "{stdout}");
    let (mut failed, mut known) = (0, 0);
    for (row, name) in rows.iter().zip(names) {
        assert!(row.starts_with(&format!("{name} ")), "{stdout}");
        // Columns: scene, steps, peak Fx, volume error, max A, wall s, then the outcome.
        let outcome = row.split_whitespace().skip(6).collect::<Vec<_>>().join(" ");
        let allowed = documented(name, 20.0);
        assert!(allowed.iter().any(|l| outcome.starts_with(l)), "{name}: {outcome}, documented {allowed:?}");
        assert!(!row.contains("panicked"), "{row}");
        failed += usize::from(outcome.starts_with("FAIL"));
        known += usize::from(outcome.starts_with("KNOWN FAILURE"));
    }
    assert_eq!((failed, known), (0, 1), "slow-drift alone fails, as known: {stdout}");
    assert!(stdout.contains("3 scene(s), 0 failed, 1 with known failures only"), "{stdout}");
    // The claims table: the known failure marked, with its pinned band beside its reason.
    let speed = stdout.lines().find(|l| l.contains("hard.slow-drift.speed_at_most")).expect("the claim's row");
    assert!(speed.contains(" known ") && speed.contains("pinned in ["), "{speed}");
    assert!(stdout.contains("1 known, 0 failed, 0 unexpected pass; gate passes (exit 0)"), "{stdout}");
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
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
