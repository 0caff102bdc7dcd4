//! The study runner on a tiny sweep (the circle's thickness axis, 20 m cells, 4 particles per
//! cell, 10 s): results do not depend on the number of threads, a rerun skips finished scenes,
//! and the shards of a sweep merge to the same results as one run.

use std::path::Path;

use icepic_harness::study::merge;
use icepic_harness::study::plan::{plan, Axis, PlannedScene, Resolution, Shard, StudySpec};
use icepic_harness::study::run::{plan_file, run_plan, write_json, Outcome, SceneResult};
use icepic_harness::study::study_file::StudyFile;
use icepic_solver::scene::Shape;

fn sweep() -> Vec<PlannedScene> {
    let spec = StudySpec {
        shapes: vec![Shape::Circle],
        axes: vec![Axis::H],
        resolution: Resolution::TINY,
        overrides: vec!["time.duration=10".into()],
        ..StudySpec::default()
    };
    plan(&spec).unwrap()
}

fn run(dir: &Path, shard: Shard, threads: usize) -> Vec<(SceneResult, Outcome)> {
    let p = sweep();
    write_json(&dir.join("plan.json"), &plan_file(&p, "one-at-a-time", "tiny", &[])).unwrap();
    run_plan(&p, shard, dir, threads, |_| {}).unwrap()
}

fn strip(r: &[(SceneResult, Outcome)]) -> Vec<SceneResult> {
    let mut v: Vec<SceneResult> = r.iter().map(|(r, _)| r.without_timing()).collect();
    v.sort_by(|a, b| a.key.cmp(&b.key));
    v
}

#[test]
fn results_are_identical_for_one_and_two_threads_and_resume_skips_finished_scenes() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let one = run(a.path(), Shard::ALL, 1);
    let two = run(b.path(), Shard::ALL, 2);
    assert_eq!(one.len(), 4);
    assert!(one.iter().all(|(r, o)| *o == Outcome::Ran && r.ok()), "every scene ran and succeeded");
    assert_eq!(strip(&one), strip(&two), "bit-identical results (wall time aside)");
    let again = run(a.path(), Shard::ALL, 2);
    assert!(again.iter().all(|(_, o)| *o == Outcome::Skipped));
    assert_eq!(strip(&again), strip(&one));

    // Shards 0/3, 1/3, 2/3 (sizes 2, 1, 1) into their own folders merge to the same results.
    let c = tempfile::tempdir().unwrap();
    let mut sizes = Vec::new();
    for k in 0..3 {
        let dir = c.path().join(format!("shard-{k}"));
        std::fs::create_dir_all(&dir).unwrap();
        sizes.push(run(&dir, Shard { index: k, count: 3 }, 1).len());
    }
    assert_eq!(sizes, vec![2, 1, 1]);
    let got = merge::collect(&[c.path().to_path_buf()]).unwrap();
    let mut merged: Vec<SceneResult> = got.results.values().map(|r| r.without_timing()).collect();
    merged.sort_by(|a, b| a.key.cmp(&b.key));
    assert_eq!(merged, strip(&one));
    assert_eq!(got.plan.unwrap().scenes.len(), 4);
}

/// `study.json` (what `icepic report --study` reads) holds the thickness sweep of the circle
/// with the peak forces of the results, in order of h, and the base run as the circle's Table 1
/// entry.
#[test]
fn study_file_carries_the_sweeps_and_the_base_peak() {
    let dir = tempfile::tempdir().unwrap();
    let results = strip(&run(dir.path(), Shard::ALL, 2));
    let entries = plan_file(&sweep(), "one-at-a-time", "tiny", &[]).scenes;
    let rep = icepic_harness::study::report(&results, &entries, "one-at-a-time", "tiny");
    let file = StudyFile::of(&rep);
    // What is written is what the report reads back.
    let back: StudyFile = serde_json::from_str(&serde_json::to_string(&file).unwrap()).unwrap();
    assert_eq!(back, file);
    let points = &file.sweep("thickness").unwrap().points;
    assert_eq!(points.len(), results.len(), "one point per thickness");
    let hs: Vec<f64> = points.iter().map(|p| p.value.unwrap()).collect();
    assert!(hs.windows(2).all(|w| w[0] < w[1]), "sorted by h: {hs:?}");
    for p in points {
        let r = results.iter().find(|r| Some(r.point.h) == p.value).unwrap();
        assert_eq!(p.peak_fx_n.unwrap(), r.peak_fx_newtons / 1e6 * 1e6);
    }
    assert_eq!(file.shapes.len(), 1);
    assert_eq!(file.shapes[0].shape, "circle");
}

/// A scene whose run fails is a result too (kept, left out of the fits): its file, with
/// the NaN peaks written as null, reads back, so a rerun skips it and a merge that finds it
/// twice sees the same result.
#[test]
fn a_failed_scene_is_kept_and_skipped_on_resume() {
    let spec = StudySpec {
        shapes: vec![Shape::Circle],
        axes: vec![Axis::V],
        resolution: Resolution::TINY,
        // 20 s steps with two nonlinear iterations diverge at the first step (at a fixed step:
        // the adaptive one would halve it until it converges).
        overrides: vec![
            "time.dt=20".into(),
            "time.duration=20".into(),
            "solver.max_pseudo_iterations=2".into(),
            "time.adaptive=false".into(),
        ],
        ..StudySpec::default()
    };
    let p = plan(&spec).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let first = run_plan(&p[..1], Shard::ALL, dir.path(), 1, |_| {}).unwrap();
    let (r, o) = &first[0];
    assert_eq!(*o, Outcome::Ran);
    assert!(r.error.is_some() && r.peak_fx_newtons.is_nan(), "the run failed: {:?}", r.error);
    let again = run_plan(&p[..1], Shard::ALL, dir.path(), 1, |_| {}).unwrap();
    assert_eq!(again[0].1, Outcome::Skipped);
    assert!(again[0].0.same_result(r));
    let twice = merge::collect(&[dir.path().to_path_buf(), dir.path().to_path_buf()]).unwrap();
    assert_eq!(twice.results.len(), 1);
}
