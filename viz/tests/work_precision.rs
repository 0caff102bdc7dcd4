//! The work-precision diagram of `icepic bench speed-error` and the report's diagram, drawn from
//! a speed report (two settings made by hand: the solver is not run here).

use icepic_harness::bench::work_precision::{Report, Row, RunStatus};
use icepic_viz::work_precision;

fn report() -> Report {
    let row = |name: &str, cpu: f64, peak: f64, l2: f64, front: bool| Row {
        name: name.into(),
        wall_seconds: 2.0 * cpu,
        cpu_seconds: cpu,
        peak_error: peak,
        l2_error: l2,
        pareto_peak: front,
        pareto_l2: front,
        status: RunStatus::Ok,
        ..Row::default()
    };
    Report {
        plan: "test".into(),
        reference: Row { name: "reference dt 0.5".into(), ..Row::default() },
        rows: vec![
            row("dt 1", 2.0, 1e-3, 2e-3, true),
            row("dt 2", 1.0, 5e-3, 4e-3, true),
            Row { name: "cap 4".into(), status: RunStatus::Stopped("diverged".into()), ..Row::default() },
        ],
        ..Report::default()
    }
}

#[test]
fn diagram_writes_svg_and_png_naming_every_completed_setting() {
    let dir = tempfile::tempdir().unwrap();
    let (svg, png) = (dir.path().join("speed_error.svg"), dir.path().join("speed_error.png"));
    work_precision::write_diagram(&report(), &svg, &png).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.contains("dt 1") && text.contains("dt 2"), "labels of the settings");
    assert!(!text.contains("cap 4"), "a setting that did not complete is not drawn");
    assert!(text.contains("CPU time of the run (s)"), "the time axis is the CPU time");
    assert_eq!(&std::fs::read(&png).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn diagram_of_a_report_without_a_completed_setting_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let empty = Report { rows: vec![Row::default()], ..report() };
    let err = work_precision::write_diagram(&empty, &dir.path().join("a.svg"), &dir.path().join("a.png"));
    assert!(err.is_err());
}

#[test]
fn report_diagram_has_one_line_per_label_of_the_readme_layout() {
    let text = r#"{"work_precision": [
        {"label": "newton", "wall_seconds": 1.0, "error": 1e-3}, {"label": "newton", "wall_s": 4.0, "error": 1e-5},
        {"method": "zhang_hibler", "seconds": 3.0, "relative_error": 1e-2}, {"label": "failed", "wall_seconds": null, "error": 1.0}],
        "unknown": {"ignored": true}}"#;
    let report: Report = serde_json::from_str(text).unwrap();
    let chart = work_precision::by_label(&report).unwrap();
    let labels: Vec<&str> = chart.series.iter().map(|s| s.label.as_str()).collect();
    assert_eq!(labels, ["newton", "zhang_hibler"], "a point without a time is left out, and so is its label");
    assert_eq!(chart.series[0].points, [(1.0, 1e-3), (4.0, 1e-5)]);
}
