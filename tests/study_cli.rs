//! `icepic study` end to end on a tiny sweep (the circle's thickness axis, 10 s): a local run
//! and the merge of two shards write the same report.json; --emit-slurm writes a job array with
//! one task per shard and a dependent merge.

use std::path::Path;
use std::process::{Command, Output};

const SWEEP: &[&str] = &["--resolution", "tiny", "--shape", "circle", "--vary", "h", "--set", "time.duration=10"];

/// One icepic process at a time (the machine's cores are shared; a local run uses two threads).
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn icepic(args: &[&str]) -> Output {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    Command::new(env!("CARGO_BIN_EXE_icepic")).args(args).env_remove("CI").output().unwrap()
}

fn study(extra: &[&str]) -> Output {
    let mut a = vec!["study"];
    a.extend_from_slice(SWEEP);
    a.extend_from_slice(extra);
    let o = icepic(&a);
    assert!(o.status.success(), "icepic {a:?}:\n{}", String::from_utf8_lossy(&o.stderr));
    o
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn merged_shards_report_equals_the_local_report() {
    let t = tempfile::tempdir().unwrap();
    let local = t.path().join("local");
    study(&["--out", path(&local), "--threads", "2"]);
    for k in 0..2 {
        let shard = format!("{k}/2");
        study(&["--shard", &shard, "--threads", "1", "--out", path(&t.path().join(format!("shards/shard-{k}")))]);
    }
    let merged = t.path().join("merged");
    let o = icepic(&["study", "merge", path(&t.path().join("shards")), "--out", path(&merged)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("Table 1") && text.contains("Exponents"), "{text}");
    let a = std::fs::read(local.join("report.json")).unwrap();
    let b = std::fs::read(merged.join("report.json")).unwrap();
    assert!(a == b, "report.json differs between the local run and the merged shards");
}

#[test]
fn merge_of_one_shard_reports_the_missing_scenes_and_exits_1() {
    let t = tempfile::tempdir().unwrap();
    study(&["--shard", "1/2", "--out", path(&t.path().join("s1"))]);
    let o = icepic(&["study", "merge", path(t.path())]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stdout).contains("missing (2)"));
}

#[test]
fn emit_slurm_writes_an_array_of_one_task_per_shard_and_a_dependent_merge() {
    let t = tempfile::tempdir().unwrap();
    study(&["--emit-slurm", path(t.path()), "--shards", "3"]);
    let array = std::fs::read_to_string(t.path().join("study.sbatch")).unwrap();
    assert!(array.contains("#SBATCH --array=0-2\n"), "{array}");
    assert!(array.contains("SLURM_ARRAY_TASK_ID") && array.contains("--shard \"$K/3\""), "{array}");
    assert!(array.contains("#SBATCH --time=") && array.contains("#SBATCH --mem="));
    let submit = std::fs::read_to_string(t.path().join("submit.sh")).unwrap();
    assert!(submit.contains("--dependency=afterok:"), "{submit}");
    assert!(std::fs::read_to_string(t.path().join("merge.sbatch")).unwrap().contains("study merge"));
}

/// `--courant` sets each scene's step from its drift (the plan file names the rule and every
/// result's scene has its step), a bad value is an error naming the flag, and the Slurm tasks
/// get the same rule.
#[test]
fn a_courant_number_reaches_every_scene_and_the_slurm_tasks() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("run");
    study(&["--vary", "v", "--courant", "0.1", "--max-dt", "4", "--out", path(&out)]);
    let plan = std::fs::read_to_string(out.join("plan.json")).unwrap();
    assert!(plan.contains("dt = min(0.1 x 20 m / V, 4 s)"), "{plan}");
    let mut results = 0;
    for entry in std::fs::read_dir(&out).unwrap() {
        let file = entry.unwrap().path();
        if !file.file_name().unwrap().to_string_lossy().starts_with("scene-") {
            continue;
        }
        let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
        let scene = icepic_solver::Scene::from_toml(r["scene"].as_str().unwrap()).unwrap();
        let v = r["point"]["v"].as_f64().unwrap();
        // 0.1 x 20 m / V on the tiny resolution's cells: 2 s at 1 m/s, 4 s (the cap) below.
        let expected = if v == 1.0 { 2.0 } else { 4.0 };
        approx::assert_relative_eq!(scene.time.dt, expected, max_relative = 1e-15);
        results += 1;
    }
    assert_eq!(results, 7, "base, 3 h and 3 V");
    study(&["--courant", "0.1", "--emit-slurm", path(&t.path().join("slurm")), "--shards", "2"]);
    let array = std::fs::read_to_string(t.path().join("slurm/study.sbatch")).unwrap();
    assert!(array.contains("--courant 0.1 --max-dt 5"), "{array}");
    let mut a = vec!["study"];
    a.extend_from_slice(SWEEP);
    a.extend_from_slice(&["--courant=-0.1", "--list"]);
    let o = icepic(&a);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--courant -0.1"), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A plan listed into a pipe whose reader has gone (`icepic study --list | head -1` once head
/// has exited) ends by the pipe's signal, as other Unix tools do, not by a panic in the
/// printing code. The read end is closed before the process starts, so its first write fails.
#[cfg(unix)]
#[test]
fn listing_into_a_closed_pipe_ends_by_sigpipe_without_a_panic() {
    use std::os::fd::{FromRawFd, OwnedFd};
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let mut fds = [0; 2];
    // SAFETY: fds has room for the two descriptors pipe() writes.
    assert_eq!(unsafe { libc::pipe(fds.as_mut_ptr()) }, 0);
    // SAFETY: both descriptors were just opened by pipe() and are owned here alone.
    let (read_end, write_end) = unsafe { (OwnedFd::from_raw_fd(fds[0]), OwnedFd::from_raw_fd(fds[1])) };
    drop(read_end);
    let out = Command::new(env!("CARGO_BIN_EXE_icepic"))
        .args(["study", "--design", "full", "--list"])
        .stdout(Stdio::from(write_end))
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "stderr:\n{stderr}");
    assert_eq!(out.status.signal(), Some(libc::SIGPIPE), "status {:?}", out.status);
}
