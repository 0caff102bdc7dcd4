//! The paper's parametric study (section 4): plan the scenes ([`plan`]), run them in parallel,
//! resumably and by shard ([`run`]), collect shard outputs ([`merge`]), and fit Eq. 4.4 to the
//! peaks ([`fit`]) beside the paper's Table 1, Table 2 and exponents.

pub mod fit;
pub mod merge;
pub mod plan;
pub mod run;
pub mod slurm;
pub mod study_file;

use std::fmt::Write as _;

use icepic_solver::scene::Shape;
use serde::{Deserialize, Serialize};

use crate::check::{num, Table};
use crate::paper::{table1_peak_mn, table2_shape_coefficient};
use fit::{axis_fits, joint_fit, paper_exponent, shape_coefficients_at_paper_exponents, AxisFit, JointFit};
use plan::{Axis, Point};
use run::{PlanEntry, SceneResult};

/// A simulated value further than this from the paper's (relative) is called a disagreement in
/// the report. 10 %: the paper's Table 1 separates neighbouring shapes by 6-12 %, so a larger
/// difference changes the table's story.
pub const DISAGREE_RELATIVE: f64 = 0.10;

/// One row of Table 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table1Row {
    pub shape: Shape,
    /// Peak Fx (mask reaction, method a) at base conditions (MN).
    pub simulated_mn: f64,
    /// Peak Fx by the face line (method b) (MN).
    pub simulated_line_mn: f64,
    pub paper_mn: f64,
    pub relative_difference: f64,
    /// Simulated / simulated square, and the paper's normalized force.
    pub normalized: f64,
    pub paper_normalized: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table2Row {
    pub shape: Shape,
    /// S of the joint fit (exponents fitted too).
    pub fitted: f64,
    /// S with the exponents held at the paper's.
    pub at_paper_exponents: f64,
    pub paper: f64,
    pub relative_difference: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExponentRow {
    pub axis: Axis,
    /// The joint fit of Eq. 4.4 over every shape.
    pub joint: Option<f64>,
    /// The one-axis fit of the circle (the paper's Figs. 7-9).
    pub circle: Option<f64>,
    pub paper: f64,
    pub relative_difference: Option<f64>,
}

/// One scene in the report (no wall time: the report is deterministic).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResultRow {
    pub key: String,
    pub point: Point,
    pub peak_mn: f64,
    pub peak_line_mn: f64,
    pub plateau_mn: f64,
    pub peak_time_seconds: f64,
    pub unconverged_solves: usize,
    pub error: Option<String>,
}

/// Everything a study concludes; a deterministic function of the result files (the same for a
/// local run and a merge of shards).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyReport {
    pub solver_version: String,
    pub design: String,
    pub resolution: String,
    pub planned: usize,
    pub missing: Vec<PlanEntry>,
    pub results: Vec<ResultRow>,
    pub table1: Vec<Table1Row>,
    pub table2: Vec<Table2Row>,
    pub exponents: Vec<ExponentRow>,
    pub joint_fit: Option<JointFit>,
    pub axis_fits: Vec<AxisFit>,
    /// Shapes by decreasing simulated and paper base force.
    pub ranking: Vec<Shape>,
    pub paper_ranking: Vec<Shape>,
    pub disagreements: Vec<String>,
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b) / b
}

fn shape_order(s: Shape) -> usize {
    Shape::ALL.iter().position(|x| *x == s).unwrap_or(usize::MAX)
}

fn point_order(a: &Point, b: &Point) -> std::cmp::Ordering {
    (shape_order(a.shape), a.h, a.phi, a.v)
        .partial_cmp(&(shape_order(b.shape), b.h, b.phi, b.v))
        .unwrap_or(std::cmp::Ordering::Equal)
}

/// Build the report from the results (any order) and the plan entries (for what is missing).
pub fn report(results: &[SceneResult], plan: &[PlanEntry], design: &str, resolution: &str) -> StudyReport {
    let mut rows: Vec<ResultRow> = results
        .iter()
        .map(|r| ResultRow {
            key: r.key.clone(),
            point: r.point,
            peak_mn: r.peak_fx_newtons / 1e6,
            peak_line_mn: r.peak_fx_line_newtons / 1e6,
            plateau_mn: r.plateau_fx_newtons / 1e6,
            peak_time_seconds: r.peak_time_seconds,
            unconverged_solves: r.unconverged_solves,
            error: r.error.clone(),
        })
        .collect();
    rows.sort_by(|a, b| point_order(&a.point, &b.point).then(a.key.cmp(&b.key)));
    let missing: Vec<PlanEntry> = plan.iter().filter(|e| !results.iter().any(|r| r.key == e.key)).cloned().collect();
    let ok: Vec<&ResultRow> = rows.iter().filter(|r| r.error.is_none() && r.peak_mn > 0.0).collect();
    let data: Vec<(Point, f64)> = ok.iter().map(|r| (r.point, r.peak_mn)).collect();
    let mut disagreements = Vec::new();

    let base = |s: Shape| ok.iter().find(|r| r.point.shape == s && r.point.is_base()).copied();
    let square = base(Shape::Square).map(|r| r.peak_mn);
    let table1: Vec<Table1Row> = Shape::ALL
        .iter()
        .filter_map(|&s| base(s).map(|r| (s, r)))
        .map(|(s, r)| Table1Row {
            shape: s,
            simulated_mn: r.peak_mn,
            simulated_line_mn: r.peak_line_mn,
            paper_mn: table1_peak_mn(s),
            relative_difference: rel(r.peak_mn, table1_peak_mn(s)),
            normalized: square.map_or(f64::NAN, |q| r.peak_mn / q),
            paper_normalized: table1_peak_mn(s) / table1_peak_mn(Shape::Square),
        })
        .collect();
    for r in &table1 {
        if r.relative_difference.abs() > DISAGREE_RELATIVE {
            disagreements.push(format!(
                "Table 1, {}: simulated peak {:.3} MN is {:+.0} % from the paper's {:.3} MN",
                r.shape.name(),
                r.simulated_mn,
                100.0 * r.relative_difference,
                r.paper_mn
            ));
        }
    }
    let mut ranking: Vec<Shape> = table1.iter().map(|r| r.shape).collect();
    ranking.sort_by(|a, b| {
        let f = |s: &Shape| table1.iter().find(|r| r.shape == *s).map_or(0.0, |r| r.simulated_mn);
        f(b).total_cmp(&f(a))
    });
    let mut paper_ranking = ranking.clone();
    paper_ranking.sort_by(|a, b| table1_peak_mn(*b).total_cmp(&table1_peak_mn(*a)));
    if ranking != paper_ranking {
        disagreements.push(format!(
            "shape ranking by base-case peak: simulated {}, paper {}",
            names(&ranking),
            names(&paper_ranking)
        ));
    }

    let joint = joint_fit(&data);
    let axis = axis_fits(&data);
    let constrained = shape_coefficients_at_paper_exponents(&data);
    let table2: Vec<Table2Row> = joint
        .as_ref()
        .map(|j| {
            j.shape_coefficients
                .iter()
                .map(|&(s, x)| Table2Row {
                    shape: s,
                    fitted: x,
                    at_paper_exponents: constrained.iter().find(|c| c.0 == s).map_or(f64::NAN, |c| c.1),
                    paper: table2_shape_coefficient(s),
                    relative_difference: rel(x, table2_shape_coefficient(s)),
                })
                .collect()
        })
        .unwrap_or_default();
    for r in &table2 {
        if r.relative_difference.abs() > DISAGREE_RELATIVE {
            disagreements.push(format!(
                "Table 2, {}: fitted S = {:.3} is {:+.0} % from the paper's {:.2}",
                r.shape.name(),
                r.fitted,
                100.0 * r.relative_difference,
                r.paper
            ));
        }
    }
    let exponents: Vec<ExponentRow> = Axis::ALL
        .iter()
        .map(|&a| {
            let j = joint.as_ref().and_then(|j| j.exponent(a));
            let c = axis.iter().find(|f| f.shape == Shape::Circle && f.axis == a).map(|f| f.exponent);
            ExponentRow {
                axis: a,
                joint: j,
                circle: c,
                paper: paper_exponent(a),
                relative_difference: j.map(|x| rel(x, paper_exponent(a))),
            }
        })
        .filter(|r| r.joint.is_some() || r.circle.is_some())
        .collect();
    for r in &exponents {
        if let Some(d) = r.relative_difference.filter(|d| d.abs() > DISAGREE_RELATIVE) {
            disagreements.push(format!(
                "{} of Eq. 4.4: fitted {:.2} is {:+.0} % from the paper's {}",
                exponent_label(r.axis),
                r.joint.unwrap_or(f64::NAN),
                100.0 * d,
                r.paper
            ));
        }
    }
    if let Some(j) = &joint {
        if j.max_relative_residual > DISAGREE_RELATIVE {
            disagreements.push(format!(
                "Eq. 4.4 does not fit every run: largest residual {:+.0} % (rms of log residuals {:.3})",
                100.0 * signed_max(&j.residuals),
                j.rms_log_residual
            ));
        }
    }
    for r in rows.iter().filter(|r| r.error.is_some()) {
        disagreements.push(format!("run failed ({}): {}", r.point, r.error.as_deref().unwrap_or("")));
    }
    StudyReport {
        solver_version: results.first().map_or(icepic_solver::VERSION.into(), |r| r.solver_version.clone()),
        design: design.into(),
        resolution: resolution.into(),
        planned: plan.len().max(rows.len()),
        missing,
        results: rows,
        table1,
        table2,
        exponents,
        joint_fit: joint,
        axis_fits: axis,
        ranking,
        paper_ranking,
        disagreements,
    }
}

fn signed_max(r: &[fit::Residual]) -> f64 {
    r.iter().map(|r| r.relative).max_by(|a, b| a.abs().total_cmp(&b.abs())).unwrap_or(f64::NAN)
}

fn names(s: &[Shape]) -> String {
    s.iter().map(|s| s.name()).collect::<Vec<_>>().join(" > ")
}

fn exponent_label(a: Axis) -> &'static str {
    match a {
        Axis::H => "thickness exponent a (h^a, Eq. 4.1)",
        Axis::Phi => "friction exponent b ((sin phi/sin 40)^b, Eq. 4.2)",
        Axis::V => "speed coefficient c (exp(c V), Eq. 4.3)",
    }
}

fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:+.1} %", 100.0 * x)
    } else {
        "-".into()
    }
}

fn opt(x: Option<f64>) -> String {
    x.map_or("-".into(), |x| format!("{x:.3}"))
}

fn fixed(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "-".into()
    }
}

impl StudyReport {
    /// The text report: every run, Table 1, Table 2, the exponents, the fit residuals and the
    /// disagreements.
    pub fn render(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "icepic study: {} design, resolution {}", self.design, self.resolution);
        let _ = writeln!(
            out,
            "{} scenes planned, {} with results, {} missing; solver {}",
            self.planned,
            self.results.len(),
            self.missing.len(),
            self.solver_version
        );
        let _ =
            writeln!(out, "force = peak of Fx by the mask reaction (method a); plateau = mean Fx over t in [T/2, T]\n");
        let mut t = Table::new(&[
            "shape",
            "h (m)",
            "phi",
            "V (m/s)",
            "peak (MN)",
            "t_peak (s)",
            "line (MN)",
            "plateau (MN)",
            "status",
        ]);
        for r in &self.results {
            t.push(vec![
                r.point.shape.name().into(),
                num(r.point.h).into(),
                num(r.point.phi).into(),
                num(r.point.v).into(),
                format!("{:.3}", r.peak_mn).into(),
                num(r.peak_time_seconds).into(),
                format!("{:.3}", r.peak_line_mn).into(),
                format!("{:.3}", r.plateau_mn).into(),
                match (&r.error, r.unconverged_solves) {
                    (Some(e), _) => e.chars().take(50).collect::<String>(),
                    (None, 0) => "ok".to_string(),
                    (None, n) => format!("{n} unconverged"),
                }
                .into(),
            ]);
        }
        out.push_str(&t.render());

        let _ = writeln!(out, "\nTable 1: maximum force at base conditions (h = 1 m, phi = 40, V = 0.5 m/s)");
        let mut t = Table::new(&["shape", "sim (MN)", "paper (MN)", "diff", "sim norm", "paper norm", "sim line (MN)"]);
        for r in &self.table1 {
            t.push(vec![
                r.shape.name().into(),
                format!("{:.3}", r.simulated_mn).into(),
                format!("{:.3}", r.paper_mn).into(),
                pct(r.relative_difference).into(),
                fixed(r.normalized, 2).into(),
                fixed(r.paper_normalized, 2).into(),
                format!("{:.3}", r.simulated_line_mn).into(),
            ]);
        }
        out.push_str(&t.render());
        if !self.ranking.is_empty() {
            let _ = writeln!(out, "  ranking: simulated {}", names(&self.ranking));
            let _ = writeln!(out, "           paper     {}", names(&self.paper_ranking));
        }

        let _ = writeln!(out, "\nTable 2: shape coefficient S of Eq. 4.4 (least squares in log space, all runs)");
        let mut t = Table::new(&["shape", "fitted S", "paper S", "diff", "S at paper exponents", "diff "]);
        for r in &self.table2 {
            t.push(vec![
                r.shape.name().into(),
                format!("{:.3}", r.fitted).into(),
                format!("{:.2}", r.paper).into(),
                pct(r.relative_difference).into(),
                fixed(r.at_paper_exponents, 3).into(),
                pct(r.at_paper_exponents / r.paper - 1.0).into(),
            ]);
        }
        out.push_str(&t.render());
        let _ = writeln!(
            out,
            "  fitted S goes with the fitted exponents below; S at paper exponents holds a, b, c at 1.67, 1.8, 1.07"
        );

        let _ = writeln!(out, "\nExponents of Eqs. 4.1-4.3");
        let mut t = Table::new(&["term", "joint fit", "circle only", "paper", "diff (joint)"]);
        for r in &self.exponents {
            let term = match r.axis {
                Axis::H => "h^a",
                Axis::Phi => "(sin phi/sin 40)^b",
                Axis::V => "exp(c V)",
            };
            t.push(vec![
                term.into(),
                opt(r.joint).into(),
                opt(r.circle).into(),
                format!("{:.3}", r.paper).into(),
                r.relative_difference.map_or("-".into(), pct).into(),
            ]);
        }
        out.push_str(&t.render());
        if let Some(j) = &self.joint_fit {
            let _ = writeln!(
                out,
                "  fit residuals: {} runs, rms of ln(F/fit) {:.3}, largest |F/fit - 1| {:.1} %",
                j.observations,
                j.rms_log_residual,
                100.0 * j.max_relative_residual
            );
            let mut worst: Vec<&fit::Residual> = j.residuals.iter().collect();
            worst.sort_by(|a, b| b.relative.abs().total_cmp(&a.relative.abs()));
            for r in worst.iter().take(3) {
                let _ = writeln!(
                    out,
                    "    {}: {:.3} MN, fit {:.3} MN ({})",
                    r.point,
                    r.force_mn,
                    r.fitted_mn,
                    pct(r.relative)
                );
            }
        }
        let _ = writeln!(out);
        if self.disagreements.is_empty() {
            let _ = writeln!(out, "agreement: every value within {:.0} % of the paper", 100.0 * DISAGREE_RELATIVE);
        } else {
            let _ = writeln!(
                out,
                "where the simulation disagrees with the paper (by more than {:.0} %):",
                100.0 * DISAGREE_RELATIVE
            );
            for d in &self.disagreements {
                let _ = writeln!(out, "  - {d}");
            }
        }
        if !self.missing.is_empty() {
            let _ =
                writeln!(out, "\nmissing ({}): rerun the study (or the shard) to fill them in:", self.missing.len());
            for m in self.missing.iter().take(10) {
                let _ = writeln!(out, "  {} ({})", m.point, m.key);
            }
        }
        out
    }
}
