//! `icepic verify --hard`: run the hard-case catalogue (`scenes/hard/*.toml`) and print one
//! outcome per scene, then every claim of the files (and each run's convergence) with its
//! verdict: pass, FAIL, known (a listed failure inside its pinned band) or UNEXPECTED PASS
//! (`icepic_harness::regression::hard_expectations`). Exit 0 when nothing failed and nothing
//! passed unexpectedly (known failures are findings, not failures of the gate), 1 otherwise, 2
//! when the catalogue or an override is bad.

use std::path::PathBuf;

use icepic_harness::check::gate::{gate_fails, tally};
use icepic_harness::check::{render_summary, CheckResult};
use icepic_harness::regression::hard_cases::{catalogue_files, default_catalogue_dir, load_hard_case, run_hard_case};
use icepic_harness::regression::hard_expectations::{judge, Judged, References};

/// Run every scene of the catalogue in `catalogue` (default: scenes/hard) with `set` applied;
/// with `json`, print the scenes and claims as one JSON object instead of the tables.
pub fn run(catalogue: Option<PathBuf>, set: &[String], json: bool) -> i32 {
    let dir = catalogue.unwrap_or_else(|| {
        let here = PathBuf::from("scenes/hard");
        if here.is_dir() {
            here
        } else {
            default_catalogue_dir()
        }
    });
    let files = match catalogue_files(&dir) {
        Ok(f) if !f.is_empty() => f,
        Ok(_) => {
            eprintln!("error: {}: no *.toml scenes", dir.display());
            return 2;
        }
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    let overrides: Vec<&str> = set.iter().map(String::as_str).collect();
    let mut cases = Vec::with_capacity(files.len());
    for f in &files {
        match load_hard_case(f, &overrides) {
            Ok(c) => cases.push(c),
            Err(e) => {
                eprintln!("error: {e}");
                return 2;
            }
        }
    }
    let width = cases.iter().map(|c| c.name.len()).max().unwrap_or(0);
    let mut table = format!(
        "{:width$}  {:>5}  {:>9}  {:>9}  {:>6}  {:>7}  outcome\n",
        "scene", "steps", "peak Fx", "vol err", "max A", "wall s"
    );
    let (mut failed, mut known) = (0, 0);
    let mut refs = References::default();
    let mut claims: Vec<CheckResult> = Vec::new();
    let mut scenes = Vec::new();
    for case in &cases {
        let r = run_hard_case(&case.scene);
        let j = judge(case, &r, &mut refs);
        failed += usize::from(j.outcome.is_failure());
        known += usize::from(matches!(j.outcome, Judged::KnownFailure(_)));
        table.push_str(&format!(
            "{:width$}  {:>5}  {:>7.4}MN  {:>9.1e}  {:>6.3}  {:>7.1}  {}\n",
            case.name,
            format!("{}/{}", r.steps, r.steps_planned),
            r.peak_fx / 1e6,
            r.max_volume_error,
            r.max_concentration,
            r.wall_seconds,
            j.outcome,
        ));
        scenes.push(serde_json::json!({
            "scene": case.name,
            "outcome": j.outcome.label(),
            "detail": j.outcome.to_string(),
            "steps": r.steps,
            "steps_planned": r.steps_planned,
            "peak_fx_n": r.peak_fx,
        }));
        claims.extend(j.results);
    }
    if json {
        let j = serde_json::json!({
            "solver_version": icepic_solver::VERSION,
            "failed_scenes": failed,
            "tally": tally(&claims),
            "scenes": scenes,
            "results": claims,
        });
        println!("{}", serde_json::to_string_pretty(&j).expect("results serialize"));
    } else {
        print!("{table}");
        println!("{} scene(s), {} failed, {} with known failures only\n", cases.len(), failed, known);
        print!("{}", render_summary(&claims));
    }
    // A claim that fails the gate fails its scene too; both are asked so that neither can hide.
    i32::from(failed > 0 || gate_fails(&claims))
}
