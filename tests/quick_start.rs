//! The README's quick start works as written: the example scene `scenes/example.toml` runs
//! through `icepic run SCENE --out DIR --csv --json` (on 20 m cells, a quarter of its cells, so
//! that the test takes seconds; everything else as the file says), every step converges, and
//! the outputs the README names are there and agree with each other (the summary's peak is the
//! run file's).

use std::process::Command;

#[test]
fn the_example_scene_runs_and_writes_the_outputs_the_readme_names() {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/example.toml");
    let parsed = icepic_solver::Scene::from_toml(&std::fs::read_to_string(scene).unwrap()).unwrap();
    assert_eq!(parsed.structures()[0].shape, icepic_solver::scene::Shape::Square, "the example is a caisson");
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("my-run");
    let out = Command::new(env!("CARGO_BIN_EXE_icepic"))
        .args(["run", scene, "--set", "domain.cell_size=20", "--out", out_dir.to_str().unwrap(), "--csv", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).expect("--json prints one JSON object");
    assert_eq!(summary["unconverged_solves"], 0, "every step converges: {summary}");
    let peak = summary["peak_fx_newtons"].as_f64().expect("the summary has the peak");
    assert!(peak > 0.0, "the ice pushes the caisson downstream (Fx > 0): {peak} N");

    for file in ["run.mcap", "scene.toml", "force.csv"] {
        assert!(out_dir.join(file).is_file(), "{file} written");
    }
    let rec = icepic_harness::record::read(&out_dir.join("run.mcap")).unwrap();
    let recorded = rec.force.iter().map(|f| f["fx"].as_f64().expect("fx")).fold(f64::MIN, f64::max);
    assert_eq!(recorded, peak, "the summary's peak is the largest Fx of the run file");
    let rows = std::fs::read_to_string(out_dir.join("force.csv")).unwrap().lines().count();
    assert_eq!(rows, rec.force.len() + 1, "force.csv: a header and one row a step");
}
