//! `icepic run`'s summary for a design review, end to end on a tiny scene: the design force
//! named with the other method beside it and the sign convention, the flag of a peak that the
//! run does not bracket, and `--uncertainty` (the GCI of three grids, what dominates, its
//! files and the report's run page).

use std::process::Output;

mod common;
use common::{icepic, text, TINY};

fn scene(dir: &std::path::Path) -> String {
    let p = dir.join("tiny.toml");
    std::fs::write(&p, TINY).unwrap();
    p.display().to_string()
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(o)))
}

#[test]
fn the_summary_names_the_design_method_the_other_beside_it_and_the_sign() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path());
    let o = icepic(&["run", &s, "--set", "time.duration=3"]);
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    for says in ["design force Fx", "method (a), mask reaction", "method (b), -sigma_xx along the upstream face"] {
        assert!(t.contains(says), "{says}: {t}");
    }
    assert!(t.contains("Fx > 0 is a load on the structure in the drift direction (-x)"), "{t}");
    let o = icepic(&["run", &s, "--set", "time.duration=3", "--json"]);
    let j = json(&o);
    let d = &j["design_force"];
    assert_eq!((d["method"].as_str(), d["other_method"].as_str()), (Some("mask_reaction"), Some("face_line")));
    // The summary's keys stay at the top level, and the design force is the summary's peak.
    let (a, b) = (j["peak_fx_newtons"].as_f64().unwrap(), j["peak_fx_line_newtons"].as_f64().unwrap());
    assert_eq!(d["peak_newtons"].as_f64(), Some(a));
    assert_eq!(d["other_peak_newtons"].as_f64(), Some(b));
    assert!((d["other_relative_difference"].as_f64().unwrap() - (b - a) / a).abs() <= 1e-15);
    assert_eq!(j["converged"].as_bool(), Some(true));
}

/// At 6 s the largest sample is the impact's at t = 1 s, but the force rises again over the
/// last steps and ends at 98 % of it (it passes it by 20 s): "still rising", though the peak is
/// not the last step. At 20 s the peak is the last step; at 80 s it is bracketed.
#[test]
fn a_run_that_stops_while_the_force_builds_is_flagged_in_text_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path());
    let o = icepic(&["run", &s, "--json"]);
    assert!(o.status.success(), "{}", text(&o));
    let d = json(&o)["design_force"].clone();
    assert_eq!(d["peak_time_seconds"].as_f64(), Some(1.0));
    assert_eq!((d["peak_at_last_step"].as_bool(), d["still_rising"].as_bool()), (Some(false), Some(true)), "{d}");
    assert!(text(&o).contains("warning: the force still rises at the end"), "{}", text(&o));
    let o = icepic(&["run", &s, "--set", "time.duration=20"]);
    let t = text(&o);
    assert!(t.contains("PEAK NOT BRACKETED") && t.contains("warning: the peak is at the last step (t = 20 s)"), "{t}");
    // By 80 s the load has peaked (62 s) and falls as the floe clears around the circle.
    let o = icepic(&["run", &s, "--set", "time.duration=80", "--json"]);
    let d = json(&o)["design_force"].clone();
    assert_eq!((d["peak_at_last_step"].as_bool(), d["still_rising"].as_bool()), (Some(false), Some(false)), "{d}");
    assert!(!text(&o).contains("warning"), "{}", text(&o));
}

/// Three grids of 50 / 25 / 12.5 m, then 1 particle per cell and dt = 2 s at 25 m: five runs
/// of 4 s. The test checks the study's form and its consistency with the runs it made, not
/// the size of the uncertainty (a 4 s, 4-particle run estimates nothing of a real scene).
#[test]
fn uncertainty_runs_three_grids_and_one_coarsening_each_and_writes_json_figure_and_report() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path());
    let out = dir.path().join("out");
    let o = icepic(&["run", &s, "--set", "time.duration=4", "--uncertainty", "--json", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let u = json(&o)["uncertainty"].clone();
    let runs = u["runs"].as_array().unwrap();
    let cells: Vec<f64> = runs.iter().map(|r| r["cell_size_m"].as_f64().unwrap()).collect();
    assert_eq!(cells, [12.5, 25.0, 50.0, 25.0, 25.0]);
    assert_eq!(runs[3]["particles_per_cell"].as_f64(), Some(1.0));
    assert_eq!(runs[4]["dt_s"].as_f64(), Some(2.0));
    // The scene's own run inside the study is the run itself (deterministic).
    let j = json(&o);
    assert_eq!(runs[1]["peak_newtons"].as_f64(), j["peak_fx_newtons"].as_f64());
    assert!(["monotone", "oscillatory", "divergent", "exact"].contains(&u["gci"]["convergence"].as_str().unwrap()));
    assert!(["cell", "particles", "step"].contains(&u["dominant"].as_str().unwrap()));
    for f in ["run.mcap", "uncertainty.json", "uncertainty.png", "uncertainty.svg"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let o = icepic(&["run", &s, "--set", "time.duration=4", "--uncertainty"]);
    let t = text(&o);
    assert!(t.contains("uncertainty of the design force") && t.contains("dominant:"), "{t}");
    // The report's run page reads uncertainty.json beside the run file.
    let html = dir.path().join("report.html");
    let verify = dir.path().join("verify.json");
    std::fs::write(&verify, r#"{"level": "test", "results": []}"#).unwrap();
    let o = icepic(&[
        "report",
        "--verify",
        verify.to_str().unwrap(),
        "--run",
        out.join("run.mcap").to_str().unwrap(),
        "--out",
        html.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(page.contains("id=\"design-force\">Design force Fx = "), "headline");
    assert!(page.contains("Numerical uncertainty") && !page.contains("uncertainty of this run's force not available"));
    for input in ["domain.cell_size", "ice.particles_per_cell", "drift.speed", "m/s"] {
        assert!(page.contains(input), "{input}");
    }
}

/// A scene the study cannot coarsen (425 m is 17 cells of 25 m but 8.5 of 50 m) fails before
/// the run, as bad input naming the key.
#[test]
fn uncertainty_of_a_scene_whose_coarse_grid_does_not_fit_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path());
    let o = icepic(&["run", &s, "--set", "domain.length=425", "--uncertainty"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let t = text(&o);
    assert!(t.contains("the uncertainty study's 2 dx run (domain.cell_size=50)") && t.contains("domain.length"), "{t}");
    assert!(!t.contains("design force"), "no run before the study's scenes are known good: {t}");
}
