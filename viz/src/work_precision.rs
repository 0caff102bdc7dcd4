//! The work-precision charts, from the speed report (`speed_error.json`,
//! `icepic_harness::bench::work_precision::Report`):
//! - [`diagram`]: the diagram of `icepic bench speed-error`, both error measures of every
//!   setting against its CPU time, log-log, each Pareto front joined by a line, as in SciML's
//!   work-precision diagrams (DiffEqDevTools);
//! - [`by_label`]: the report's diagram, one line per label through its settings' (wall time,
//!   peak error), so that a file in the report page's generic layout (several points per method)
//!   draws one curve per method.

use std::path::Path;

use icepic_harness::bench::work_precision::{Report, Row};
use icepic_harness::files::write_atomic;

use crate::figures::{self, Series, XyChart};

/// Errors below this are drawn at it (a setting that reproduces the reference to round-off).
const ERROR_FLOOR: f64 = 1e-5;

/// The diagram of `icepic bench speed-error`.
pub fn diagram(report: &Report) -> XyChart {
    let ok: Vec<&Row> = report.rows.iter().filter(|r| r.status.is_ok() && r.time() > 0.0).collect();
    // (label, the row's error, whether the row is on that error's Pareto front)
    type Measure = (&'static str, fn(&Row) -> f64, fn(&Row) -> bool);
    let measures: [Measure; 2] = [
        ("peak Fx error", |r| r.peak_error, |r| r.pareto_peak),
        ("L2 error of the Fx history", |r| r.l2_error, |r| r.pareto_l2),
    ];
    let mut series = Vec::new();
    for (k, (label, error, on_front)) in measures.into_iter().enumerate() {
        let point = |r: &&Row| (r.time(), error(r).max(ERROR_FLOOR));
        let mut points = Series::scatter(label, ok.iter().map(point).collect());
        points.color = Some(k);
        if k == 0 {
            points.point_labels = ok.iter().map(|r| r.name.clone()).collect();
        }
        let mut front: Vec<(f64, f64)> = ok.iter().filter(|r| on_front(r)).map(point).collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut line =
            Series { markers: false, dashed: false, ..Series::points(format!("{label}, Pareto front"), front) };
        line.color = Some(k);
        series.extend([points, line]);
    }
    XyChart {
        title: format!("icepic work-precision ({} plan; reference: {})", report.plan, report.reference.name),
        x_label: "CPU time of the run (s), least over repeats".into(),
        y_label: "relative error against the reference".into(),
        log_x: true,
        log_y: true,
        y_from_zero: false,
        series,
        size: Some((1000, 700)),
    }
}

/// The report's diagram: (wall time, peak error) of every row with both, one line per label;
/// `None` when no row has both.
pub fn by_label(report: &Report) -> Option<XyChart> {
    let pts: Vec<&Row> =
        report.rows.iter().filter(|r| r.wall_seconds.is_finite() && r.peak_error.is_finite()).collect();
    if pts.is_empty() {
        return None;
    }
    let mut labels: Vec<&str> = pts.iter().map(|r| r.name.as_str()).collect();
    labels.sort();
    labels.dedup();
    let series = labels
        .iter()
        .map(|l| {
            let mut xy: Vec<(f64, f64)> =
                pts.iter().filter(|r| r.name == *l).map(|r| (r.wall_seconds, r.peak_error)).collect();
            xy.sort_by(|a, b| a.0.total_cmp(&b.0));
            Series::points(*l, xy)
        })
        .collect();
    Some(XyChart {
        title: "Work-precision diagram".into(),
        x_label: "wall time (s)".into(),
        y_label: "error against the reference".into(),
        log_x: true,
        log_y: true,
        y_from_zero: false,
        series,
        size: None,
    })
}

/// Why the work-precision diagram was not written.
#[derive(Debug, thiserror::Error)]
pub enum DiagramError {
    #[error("no completed setting to draw")]
    NothingToDraw,
    #[error(transparent)]
    Figure(#[from] figures::FigureError),
    #[error(transparent)]
    Write(#[from] icepic_harness::files::WriteError),
}

/// Write [`diagram`] as SVG and PNG (each atomically).
pub fn write_diagram(report: &Report, svg: &Path, png: &Path) -> Result<(), DiagramError> {
    if !report.rows.iter().any(|r| r.status.is_ok() && r.time() > 0.0) {
        return Err(DiagramError::NothingToDraw);
    }
    let pic = figures::render(&diagram(report))?;
    write_atomic(svg, pic.svg.as_bytes())?;
    Ok(write_atomic(png, &pic.png)?)
}
