//! `icepic verify --hard`: run the hard-case catalogue (`scenes/hard/*.toml`) and print one
//! outcome per scene, judged against what the file must show
//! (`icepic_harness::regression::hard_expectations`). Exit 0 when none failed, 1 when any failed
//! (a known failure included: it is a finding), 2 when the catalogue or an override is bad.

use std::path::PathBuf;

use icepic_harness::regression::hard_cases::{catalogue_files, default_catalogue_dir, load_hard_case, run_hard_case};
use icepic_harness::regression::hard_expectations::{judge, Judged, References};

/// Run every scene of the catalogue in `catalogue` (default: scenes/hard) with `set` applied.
pub fn run(catalogue: Option<PathBuf>, set: &[String]) -> i32 {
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
    println!(
        "{:width$}  {:>5}  {:>9}  {:>9}  {:>6}  {:>7}  outcome",
        "scene", "steps", "peak Fx", "vol err", "max A", "wall s"
    );
    let (mut failed, mut known) = (0, 0);
    let mut refs = References::default();
    for case in &cases {
        let r = run_hard_case(&case.scene);
        let outcome = judge(case, &r, &mut refs).outcome;
        failed += usize::from(outcome.is_failure());
        known += usize::from(matches!(outcome, Judged::KnownFailure(_)));
        println!(
            "{:width$}  {:>5}  {:>7.4}MN  {:>9.1e}  {:>6.3}  {:>7.1}  {outcome}",
            case.name,
            format!("{}/{}", r.steps, r.steps_planned),
            r.peak_fx / 1e6,
            r.max_volume_error,
            r.max_concentration,
            r.wall_seconds,
        );
    }
    println!("{} scene(s), {} failed", cases.len(), failed);
    if known > 0 {
        println!(
            "{known} known failure(s): findings, each with its reason in harness/src/regression/hard_expectations.rs"
        );
    }
    i32::from(failed > 0)
}
