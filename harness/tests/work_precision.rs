//! Claims about the work-precision report: the Pareto front, and that a small plan runs end to
//! end into a JSON report that reads back. The error measures are tested in
//! harness/src/force_metrics.rs, the diagram in viz/tests/work_precision.rs.

use icepic_harness::bench::work_precision::{self, pareto_front, Plan, Setting};

#[test]
fn pareto_front_keeps_exactly_the_points_nothing_beats_in_both_time_and_error() {
    let points = [(1.0, 0.5), (2.0, 0.1), (3.0, 0.2), (4.0, 0.01), (0.5, f64::NAN), (2.0, 0.1)];
    // (3, 0.2) is beaten by (2, 0.1); the two equal points do not beat each other; NaN is out.
    assert_eq!(pareto_front(&points), vec![true, true, false, true, false, true]);
}

#[test]
fn a_small_plan_writes_a_json_report_that_reads_back() {
    let plan = Plan {
        name: "test".into(),
        base_overrides: vec!["domain.cell_size=50".into(), "ice.particles_per_cell=4".into(), "time.duration=6".into()],
        reference: Setting { name: "reference dt 0.5".into(), overrides: vec!["time.dt=0.5".into()] },
        settings: vec![
            Setting { name: "dt 1".into(), overrides: vec![] },
            Setting { name: "dt 2".into(), overrides: vec!["time.dt=2".into()] },
        ],
        repeats: 1,
        single_run_above_seconds: 30.0,
    };
    let report = work_precision::run(&plan, |_| {}).unwrap();
    assert_eq!(report.rows.len(), 2);
    assert!(report.rows.iter().all(|r| r.status.is_ok() && r.peak_error.is_finite() && r.l2_error.is_finite()));
    assert!(report.rows.iter().any(|r| r.pareto_peak) && report.rows.iter().any(|r| r.pareto_l2));
    assert_eq!(report.rows[1].steps, 3);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("speed_error.json");
    work_precision::write_json(&report, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["rows"].as_array().unwrap().len(), 2);
    assert!(json["rows"][0]["stage_seconds"]["momentum"].is_number());
    // What `icepic report --bench` reads: the same type, NaN (written as null) back as NaN.
    let back: work_precision::Report = serde_json::from_str(&text).unwrap();
    assert_eq!(back.rows.len(), 2);
    assert_eq!(back.rows[1].name, "dt 2");
    assert_eq!(back.rows[1].peak_error.to_bits(), report.rows[1].peak_error.to_bits());
}
