//! `icepic --threads N`: the count of a run's worker threads, which changes no result.

mod common;

use common::{icepic, text, TINY};

#[test]
fn zero_threads_is_rejected_naming_the_option_and_the_allowed_range() {
    let o = icepic(&["--threads", "0", "run"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--threads 0: allowed is an integer >= 1"), "{}", text(&o));
}

#[test]
fn one_and_two_threads_print_the_same_summary_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("tiny.toml");
    std::fs::write(&scene, TINY).unwrap();
    let summary = |threads: &str| {
        let o = icepic(&["--threads", threads, "run", scene.to_str().unwrap(), "--json"]);
        assert!(o.status.success(), "{}", text(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        ["peak_fx_newtons", "peak_fx_line_newtons", "max_stress_newtons_per_metre", "mean_pseudo_iterations"]
            .map(|k| v[k].as_f64().unwrap_or_else(|| panic!("{k} in the summary")).to_bits())
    };
    assert_eq!(summary("1"), summary("2"));
}
