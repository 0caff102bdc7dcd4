//! End to end: `icepic run` on a bad scene file or a bad `--set` exits with code 2, prints
//! one error naming the file (or the override), the key, the value and what is allowed, and
//! writes nothing: the `--out` folder is not even created.

use std::path::PathBuf;
use std::process::Command;

/// A fresh folder for one test under cargo's scratch space for integration tests.
fn scratch(test: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("bad_input").join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

struct Rejection {
    stderr: String,
}

/// Run `icepic run [scene.toml] --set ... --out DIR` and check the common claims: exit code 2,
/// nothing on stdout, no output folder, and an `error:` line that contains every fragment.
fn assert_rejected(test: &str, scene: Option<&[u8]>, sets: &[&str], fragments: &[&str]) -> Rejection {
    let dir = scratch(test);
    let out = dir.join("out");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_icepic"));
    cmd.arg("run");
    if let Some(bytes) = scene {
        let path = dir.join("scene.toml");
        std::fs::write(&path, bytes).unwrap();
        cmd.arg(&path);
    }
    for s in sets {
        cmd.arg("--set").arg(s);
    }
    let result = cmd.arg("--out").arg(&out).output().expect("icepic runs");
    let stderr = String::from_utf8_lossy(&result.stderr).into_owned();
    assert_eq!(result.status.code(), Some(2), "exit code; stderr:\n{stderr}");
    assert!(result.stdout.is_empty(), "stdout: {}", String::from_utf8_lossy(&result.stdout));
    assert!(!out.exists(), "--out folder was created");
    assert!(stderr.starts_with("error: "), "{stderr}");
    if scene.is_some() {
        assert!(stderr.contains("scene.toml: "), "the file is named: {stderr}");
    }
    for f in fragments {
        assert!(stderr.contains(f), "missing '{f}' in:\n{stderr}");
    }
    Rejection { stderr }
}

#[test]
fn a_valid_scene_writes_its_outputs_so_the_absence_checks_mean_something() {
    let dir = scratch("valid");
    let out = dir.join("out");
    let status = Command::new(env!("CARGO_BIN_EXE_icepic"))
        .args(["run", "--set", "domain.length=200", "--set", "domain.width=100", "--set", "domain.cell_size=20"])
        .args(["--set", "structure.width=40", "--set", "structure.center=[60,50]", "--set", "ice.x_min=100"])
        .args([
            "--set",
            "ice.x_max=200",
            "--set",
            "ice.particles_per_cell=4",
            "--set",
            "time.duration=2",
            "--set",
            "time.dt=1",
            "--json",
            "--csv",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(status.status.code(), Some(0), "{}", String::from_utf8_lossy(&status.stderr));
    assert!(out.join("run.mcap").is_file() && out.join("scene.toml").is_file() && out.join("force.csv").is_file());
}

#[test]
fn malformed_toml_names_the_file_line_and_column() {
    assert_rejected("malformed", Some(b"[domain]\nlength = 1300.0\nwidth = = 500\n"), &[], &["line 3, column 9"]);
}

#[test]
fn unknown_key_names_the_key_and_suggests_the_nearest() {
    assert_rejected(
        "unknown_key",
        Some(b"[domain]\nlenght = 1300.0\n"),
        &[],
        &["domain.lenght", "line 2, column 1", "unknown field `lenght`", "did you mean `domain.length`?"],
    );
}

#[test]
fn wrong_type_names_the_key_the_value_and_the_expected_type() {
    assert_rejected(
        "wrong_type",
        Some(b"[ice]\nthickness = \"thick\"\n"),
        &[],
        &["ice.thickness", "line 2, column 13", "string \"thick\"", "expected f64"],
    );
}

#[test]
fn negative_cell_size_names_the_key_and_the_allowed_range() {
    assert_rejected("negative_size", Some(b"[domain]\ncell_size = -10.0\n"), &[], &["domain.cell_size = -10", "> 0"]);
}

#[test]
fn zero_thickness_names_the_key_and_the_allowed_range() {
    assert_rejected("zero_size", Some(b"[ice]\nthickness = 0.0\n"), &[], &["ice.thickness = 0", "> 0"]);
}

#[test]
fn friction_angle_outside_0_to_90_is_refused() {
    assert_rejected(
        "phi",
        Some(b"[rheology]\nfriction_angle_deg = 90.0\n"),
        &[],
        &["rheology.friction_angle_deg = 90", "(0, 90)"],
    );
}

#[test]
fn concentration_outside_0_to_1_is_refused() {
    assert_rejected(
        "concentration",
        Some(b"[ice]\nconcentration = 1.2\n"),
        &[],
        &["ice.concentration = 1.2", "(0, 1]"],
    );
}

#[test]
fn structure_outside_the_domain_is_refused() {
    assert_rejected(
        "structure_outside",
        Some(b"[structure]\ncenter = [1290.0, 250.0]\n"),
        &[],
        &["structure.center = [1290, 250]", "inside the domain"],
    );
}

#[test]
fn ice_region_outside_the_domain_is_refused() {
    assert_rejected("ice_outside", Some(b"[ice]\ny_max = 600.0\n"), &[], &["ice.y_max = 600", "[0, 500]"]);
}

#[test]
fn grid_too_large_for_memory_is_refused_before_allocating() {
    let r = assert_rejected(
        "too_large",
        Some(b"[domain]\ncell_size = 0.05\n"),
        &[],
        &["scene too large", "velocity nodes"],
    );
    assert!(r.stderr.contains("raise domain.cell_size"), "{}", r.stderr);
}

#[test]
fn non_positive_time_step_is_refused() {
    assert_rejected("dt", Some(b"[time]\ndt = 0.0\n"), &[], &["time.dt = 0", "> 0"]);
}

#[test]
fn duration_shorter_than_the_time_step_is_refused() {
    assert_rejected(
        "duration",
        Some(b"[time]\ndt = 5.0\nduration = 2.0\n"),
        &[],
        &["time.duration = 2", ">= time.dt = 5"],
    );
}

#[test]
fn file_that_is_not_utf8_is_refused_naming_the_file() {
    assert_rejected("not_utf8", Some(&[0xff, 0xfe, b'[', 0x80]), &[], &["valid UTF-8"]);
}

#[test]
fn missing_scene_file_is_refused_naming_the_file() {
    let dir = scratch("missing");
    let out = dir.join("out");
    let r = Command::new(env!("CARGO_BIN_EXE_icepic"))
        .arg("run")
        .arg(dir.join("nope.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("nope.toml") && !out.exists(), "{stderr}");
}

#[test]
fn set_with_an_unknown_key_path_names_it_and_suggests_the_nearest() {
    assert_rejected(
        "set_unknown",
        None,
        &["rheology.friction_angle=35"],
        &[
            "--set rheology.friction_angle=35",
            "unknown field `friction_angle`",
            "did you mean `rheology.friction_angle_deg`?",
        ],
    );
}

#[test]
fn set_with_the_wrong_type_names_the_key_and_the_expected_type() {
    assert_rejected(
        "set_type",
        None,
        &["time.dt=fast"],
        &["--set time.dt=fast", "time.dt", "string \"fast\"", "expected f64"],
    );
}

#[test]
fn set_out_of_range_names_the_key_and_the_allowed_range() {
    assert_rejected(
        "set_range",
        None,
        &["rheology.friction_angle_deg=0"],
        &["rheology.friction_angle_deg = 0", "(0, 90)"],
    );
}

#[test]
fn set_without_an_equals_sign_is_explained() {
    assert_rejected("set_no_equals", None, &["time.dt"], &["--set time.dt", "expected KEY=VALUE"]);
}

#[test]
fn set_on_a_bad_file_reports_the_file_first() {
    assert_rejected("set_and_file", Some(b"[ice]\nthickness = -1.0\n"), &["ice.thickness=1"], &["ice.thickness = -1"]);
}

#[test]
fn unknown_command_line_flag_exits_2() {
    let r = Command::new(env!("CARGO_BIN_EXE_icepic")).args(["run", "--no-such-flag"]).output().unwrap();
    assert_eq!(r.status.code(), Some(2));
}

#[test]
fn verify_with_an_unknown_check_name_lists_the_checks_and_exits_2() {
    let r = Command::new(env!("CARGO_BIN_EXE_icepic")).args(["verify", "--check", "jamm"]).output().unwrap();
    assert_eq!(r.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(stderr.contains("no check 'jamm'") && stderr.contains("jam, shear_layer, grid_convergence"), "{stderr}");
}
