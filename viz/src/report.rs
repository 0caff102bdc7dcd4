//! `icepic report`: one self-contained HTML file (every picture an inline base64 PNG, the
//! style inline, no script, no link to anything outside the file) with
//! 1. the verification table of `icepic verify` (every claim, its value, bound and verdict, the
//!    evidence tables folded);
//! 2. the convergence plots: peak and plateau-mean Fx against cell size, time step and particles
//!    per cell with the GCI band of the finest solution, from the `grid_convergence` claims;
//! 3. optionally the figures of one run (`--run RUN.mcap`, the paper's Figs 2-5);
//! 4. the work-precision diagram, from the speed report's JSON (`--bench FILE`);
//! 5. the parametric study (`--study DIR`: `DIR/study.json`): Figs 6-9 and Tables 1-2 beside
//!    the paper's, and the Kulluk comparison (`DIR/kulluk.json`).
//!
//! Inputs 4 and 5 come from other commands; a missing one is a section that says
//! "not available" and how to make it. Their JSON layouts (read leniently: unknown keys are
//! ignored, and a file that does not match is shown as plain tables) are in the book's report page,
//! section "The report's inputs".

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use icepic_harness::check::{num, CheckResult, Verdict};
use icepic_harness::paper::{self, eq44, structure_name, table1_peak_mn, table2_shape_coefficient};
use icepic_solver::scene::Shape;
use serde_json::Value;

use icepic_harness::bench::work_precision::Report;
use icepic_harness::study::study_file::StudyFile;

use crate::figures::{self, FigureError, Series, XyChart};
pub use crate::html::{escape, figure_html, img, not_available, table_html};
use crate::work_precision;

/// Why an input of the report (`--bench`, `--study`) has nothing to show: the section says so.
#[derive(Debug, thiserror::Error)]
pub enum Unavailable {
    /// Not given: how to make it.
    #[error("{0}")]
    NotGiven(&'static str),
    /// Given but not readable.
    #[error(transparent)]
    Unreadable(#[from] InputError),
}

/// Why a given input file or folder of the report cannot be read; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("{}: no such folder", .0.display())]
    NoFolder(PathBuf),
    #[error("{}: {source}", .path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{}: not JSON: {source}", .path.display())]
    NotJson { path: PathBuf, source: serde_json::Error },
    #[error(transparent)]
    Recording(#[from] icepic_harness::record::RecordingError),
    #[error(transparent)]
    Series(#[from] icepic_harness::record::SeriesError),
    #[error("{}: holds neither study.json, kulluk.json nor pictures", .0.display())]
    Empty(PathBuf),
}

/// Everything the report shows.
#[derive(Debug)]
pub struct ReportInputs {
    /// The level the verification ran at (`quick`, ...), and where its results came from.
    pub level: String,
    pub verify_source: String,
    pub results: Vec<CheckResult>,
    pub solver_version: String,
    pub git_commit: Option<String>,
    pub created_utc: String,
    /// The run page of one run file (`--run`), for a design review.
    pub run_page: Option<crate::report_run::RunPage>,
    /// The speed report's JSON (`--bench FILE`), or why it is missing.
    pub bench: Result<Value, Unavailable>,
    /// The study folder (`--study DIR`), or why it is missing.
    pub study: Result<StudyInput, Unavailable>,
}

/// What a study folder holds.
#[derive(Debug, Clone, Default)]
pub struct StudyInput {
    pub dir: PathBuf,
    /// `study.json`, read as [`StudyFile`].
    pub study: Option<StudyFile>,
    /// `study.json` when it is JSON but not in the study file's layout (why, and the file):
    /// shown as plain tables.
    pub study_unmatched: Option<(String, Value)>,
    /// `kulluk.json`, any JSON (shown as tables).
    pub kulluk: Option<Value>,
    /// Pictures the study drew itself (`DIR/*.png`), by file name.
    pub images: Vec<(String, Vec<u8>)>,
    /// Force histories of the shape runs, by shape: (t s, Fx N).
    pub histories: Vec<(String, Vec<(f64, f64)>)>,
}

impl StudyInput {
    /// Read `dir/study.json`, `dir/kulluk.json`, `dir/*.png`, and the run files the study names.
    pub fn read(dir: &Path) -> Result<StudyInput, InputError> {
        if !dir.is_dir() {
            return Err(InputError::NoFolder(dir.to_path_buf()));
        }
        let json = |name: &str| -> Result<Option<Value>, InputError> {
            let p = dir.join(name);
            if !p.exists() {
                return Ok(None);
            }
            let text = std::fs::read_to_string(&p).map_err(|source| InputError::Io { path: p.clone(), source })?;
            serde_json::from_str(&text).map(Some).map_err(|source| InputError::NotJson { path: p, source })
        };
        let mut input = StudyInput { dir: dir.to_path_buf(), kulluk: json("kulluk.json")?, ..Default::default() };
        if let Some(v) = json("study.json")? {
            match serde_json::from_value::<StudyFile>(v.clone()) {
                Ok(study) => input.study = Some(study),
                Err(e) => input.study_unmatched = Some((e.to_string(), v)),
            }
        }
        let mut names: Vec<PathBuf> = std::fs::read_dir(dir)
            .map_err(|source| InputError::Io { path: dir.to_path_buf(), source })?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "png"))
            .collect();
        names.sort();
        for p in names {
            let bytes = std::fs::read(&p).map_err(|source| InputError::Io { path: p.clone(), source })?;
            input.images.push((p.file_name().unwrap_or_default().to_string_lossy().into_owned(), bytes));
        }
        for s in input.study.iter().flat_map(|s| &s.shapes) {
            if let Some(h) = &s.history {
                input.histories.push((s.shape.clone(), h.clone()));
            } else if let Some(run) = &s.run {
                let rec = icepic_harness::record::read(&dir.join(run))?;
                let (t, fx) = (rec.series("force.t")?, rec.series("force.fx")?);
                input.histories.push((s.shape.clone(), t.into_iter().zip(fx).collect()));
            }
        }
        if input.study.is_none() && input.study_unmatched.is_none() && input.kulluk.is_none() && input.images.is_empty()
        {
            return Err(InputError::Empty(dir.to_path_buf()));
        }
        Ok(input)
    }
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:1em 0;font-size:0.9em}th,td{border:1px solid #ccc;padding:3px 7px;text-align:left;vertical-align:top}\
th{background:#f0f0f0}td.num{text-align:right;font-variant-numeric:tabular-nums}\
.pass{color:#17692a;font-weight:bold}.fail{color:#b00020;font-weight:bold}.info{color:#555}.known{color:#8a5a00;font-weight:bold}\
.headline{font-size:1.4em;font-weight:bold;padding:0.4em 0.6em;background:#eef4fb;border-left:5px solid #1f77b4}\
.warn{color:#7a2500;background:#fdecea;padding:0.5em;border-left:4px solid #b00020}\
.na{color:#8a5a00;background:#fff6e0;padding:0.5em;border-left:4px solid #e0a000}\
figure{margin:1em 0}figure img{max-width:100%;height:auto;border:1px solid #ddd}figcaption{font-size:0.9em;color:#444}\
details{margin:0.2em 0}summary{cursor:pointer}code{background:#f4f4f4;padding:0 3px}";

/// The report as one HTML document.
pub fn render(r: &ReportInputs) -> Result<String, FigureError> {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>icepic report</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
    );
    let _ = writeln!(h, "<h1>icepic report</h1>");
    let _ = writeln!(
        h,
        "<p>Solver {} &middot; commit <code>{}</code> &middot; written {} &middot; checks at the <b>{}</b> level ({}).</p>",
        escape(&r.solver_version),
        escape(r.git_commit.as_deref().unwrap_or("unknown")),
        escape(&r.created_utc),
        escape(&r.level),
        escape(&r.verify_source)
    );
    h.push_str(
        "<p>The model is that of Sayed, Frederking &amp; Barker (ISOPE 2000); the figure numbers are the paper's.</p>\n",
    );
    h.push_str(
        "<ol><li><a href=\"#run\">The run: design force, inputs, uncertainty, provenance</a></li>\
<li><a href=\"#verification\">Verification</a></li><li><a href=\"#convergence\">Convergence</a></li><li><a href=\"#speed\">Work and precision</a></li>\
<li><a href=\"#study\">Parametric study (Figs 6-9, Tables 1-2)</a></li><li><a href=\"#kulluk\">Kulluk</a></li></ol>\n",
    );
    match &r.run_page {
        Some(page) => crate::report_run::render(&mut h, page)?,
        None => {
            h.push_str("<h2 id=\"run\">The run: design force</h2>\n");
            h.push_str(&not_available(
                "The run page",
                "pass a run file, e.g. icepic run SCENE --uncertainty --out run && icepic report --run run/run.mcap",
            ))
        }
    }
    verification_section(&mut h, &r.results);
    convergence_section(&mut h, &r.results)?;
    speed_section(&mut h, &r.bench)?;
    study_sections(&mut h, &r.study)?;
    h.push_str("</body>\n</html>\n");
    Ok(h)
}

fn verdict_cell(v: Verdict) -> String {
    let class = match v {
        Verdict::Pass => "pass",
        Verdict::Fail => "fail",
        Verdict::Info => "info",
        // A known failure is a finding inside its pinned band, not a red failure.
        Verdict::Known => "known",
        Verdict::UnexpectedPass => "fail",
    };
    format!("<td class=\"{class}\">{}</td>", v.label())
}

fn verification_section(h: &mut String, results: &[CheckResult]) {
    let t = icepic_harness::check::gate::tally(results);
    let gate_fails = t.fail + t.unexpected_pass > 0;
    let _ = writeln!(
        h,
        "<h2 id=\"verification\">Verification</h2>\n<p>{} claims: {} pass, {} info, <span class=\"known\">{} known</span> (known failures, each inside its pinned band), <span class=\"{}\">{} failed, {} unexpected pass</span>; the gate {}. Each row is one claim of <code>icepic verify</code>; open a row's evidence for the runs behind it.</p>",
        t.claims,
        t.pass,
        t.info,
        t.known,
        if gate_fails { "fail" } else { "pass" },
        t.fail,
        t.unexpected_pass,
        if gate_fails { "fails (icepic verify exits 1)" } else { "passes (icepic verify exits 0)" }
    );
    h.push_str(
        "<table><tr><th>claim</th><th>measured</th><th>expected</th><th>verdict</th><th>what and why</th></tr>\n",
    );
    for r in results {
        let _ = write!(
            h,
            "<tr><td><code>{}</code></td><td class=\"num\">{}</td><td>{}</td>{}<td>{}<br><i>{}</i>; tolerance: {}",
            escape(&r.id),
            escape(&num(r.measured)),
            escape(&r.expected.describe()),
            verdict_cell(r.verdict),
            escape(&r.claim),
            escape(&r.quantity),
            escape(&r.tolerance_source)
        );
        let why = r.why();
        if !why.is_empty() {
            let _ = write!(h, "<br><b>{}:</b> {}", escape(r.verdict.label()), escape(&why));
        }
        if !r.notes.is_empty() {
            let _ = write!(h, "<br>notes: {}", escape(&r.notes.join("; ")));
        }
        if !r.evidence.rows.is_empty() {
            let rows: Vec<Vec<String>> =
                r.evidence.rows.iter().map(|row| row.iter().map(|c| c.to_string()).collect()).collect();
            let _ =
                write!(h, "<details><summary>evidence</summary>{}</details>", table_html(&r.evidence.columns, &rows));
        }
        h.push_str("</td></tr>\n");
    }
    h.push_str("</table>\n");
}

/// One refinement study's points from its `grid_convergence` claims.
#[derive(Debug, Clone)]
pub struct ConvergenceSeries {
    pub study: String,
    pub quantity: String,
    /// (step, value N), fine to coarse as in the evidence.
    pub points: Vec<(f64, f64)>,
    pub gci_fine: f64,
    pub extrapolated: f64,
    pub verdict: Verdict,
}

/// The series of every `grid_convergence.<study>.<quantity>` claim.
pub fn convergence_series(results: &[CheckResult]) -> Vec<ConvergenceSeries> {
    results
        .iter()
        .filter(|r| r.check == "grid_convergence")
        .filter_map(|r| {
            let mut parts = r.id.splitn(3, '.').skip(1);
            let (study, quantity) = (parts.next()?.to_string(), parts.next()?.to_string());
            let value_col = r.evidence.columns.iter().position(|c| c == "value")?;
            let points = r
                .evidence
                .rows
                .iter()
                .filter_map(|row| Some((cell_f64(row.first()?)?, cell_f64(row.get(value_col)?)?)))
                .collect();
            Some(ConvergenceSeries {
                study,
                quantity,
                points,
                gci_fine: r.metrics.get("gci_fine").copied().unwrap_or(f64::NAN),
                extrapolated: r.metrics.get("extrapolated").copied().unwrap_or(f64::NAN),
                verdict: r.verdict,
            })
        })
        .collect()
}

fn cell_f64(c: &icepic_harness::check::Cell) -> Option<f64> {
    use icepic_harness::check::Cell;
    match c {
        Cell::Num(x) => Some(*x),
        Cell::Int(i) => Some(*i as f64),
        _ => None,
    }
}

/// The convergence chart of one study: every quantity's points, its GCI band around the finest
/// value, and the Richardson-extrapolated value.
pub fn convergence_chart(study: &str, series: &[&ConvergenceSeries]) -> XyChart {
    let (x_label, to_x): (&str, fn(f64) -> f64) = match study {
        // The grid studies: the paper's law and its viscoplastic regularisation.
        s if s == "grid" || s.starts_with("grid_") => ("cell size dx (m)", |h| h),
        "time_step" => ("time step dt (s)", |h| h),
        "particles_per_cell" => ("particles per cell at concentration 1 (h = ppc^-1/2)", |h| (h * h).recip()),
        _ => ("step h", |h| h),
    };
    let mut out = Vec::new();
    for (k, s) in series.iter().enumerate() {
        let mn: Vec<(f64, f64)> = s.points.iter().map(|&(h, f)| (to_x(h), f * 1e-6)).collect();
        let f1 = mn.first().map_or(f64::NAN, |p| p.1);
        let name = s.quantity.replace("_fx", " Fx").replace('_', " ");
        let mut pts = Series::points(
            format!("{name} ({}; GCI_fine = {:.2} %)", s.verdict.label(), 100.0 * s.gci_fine),
            mn.clone(),
        );
        if s.gci_fine.is_finite() {
            let half = (s.gci_fine * f1).abs();
            pts.band = Some((f1 - half, f1 + half));
        }
        pts.color = Some(k);
        out.push(pts);
        if s.extrapolated.is_finite() {
            let xs: Vec<f64> = mn.iter().map(|p| p.0).collect();
            let (lo, hi) = (xs.iter().cloned().fold(f64::INFINITY, f64::min), xs.iter().cloned().fold(0.0, f64::max));
            let mut ext = Series::curve(
                format!("{name}, Richardson extrapolation"),
                vec![(lo, s.extrapolated * 1e-6), (hi, s.extrapolated * 1e-6)],
            );
            ext.color = Some(k);
            out.push(ext);
        }
    }
    XyChart {
        title: format!("Convergence under {} refinement", study.replace('_', " ")),
        x_label: x_label.into(),
        y_label: "force Fx (MN)".into(),
        log_x: true,
        log_y: false,
        y_from_zero: false,
        series: out,
        size: None,
    }
}

fn convergence_section(h: &mut String, results: &[CheckResult]) -> Result<(), FigureError> {
    h.push_str("<h2 id=\"convergence\">Convergence</h2>\n");
    let all = convergence_series(results);
    if all.is_empty() {
        h.push_str(&not_available("Convergence plots", "the verification results hold no grid_convergence claims"));
        return Ok(());
    }
    h.push_str("<p>The shaded band is the finest solution &plusmn; its GCI (Celik et al. 2008, safety factor 1.25); the dashed line is the Richardson-extrapolated value.</p>\n");
    let mut studies: Vec<&str> = all.iter().map(|s| s.study.as_str()).collect();
    studies.dedup();
    for study in studies {
        let series: Vec<&ConvergenceSeries> = all.iter().filter(|s| s.study == study).collect();
        let pic = figures::render(&convergence_chart(study, &series))?;
        h.push_str(&figure_html(
            &pic,
            &format!("Force against the {} (grid_convergence.{study})", study.replace('_', " ")),
        ));
    }
    Ok(())
}

fn speed_section(h: &mut String, bench: &Result<Value, Unavailable>) -> Result<(), FigureError> {
    h.push_str("<h2 id=\"speed\">Work and precision</h2>\n");
    let bench = match bench {
        Ok(b) => b,
        Err(why) => {
            h.push_str(&not_available("The work-precision diagram", &why.to_string()));
            return Ok(());
        }
    };
    // A file in neither the speed report's nor the report page's generic layout draws nothing.
    let chart = serde_json::from_value::<Report>(bench.clone()).ok().as_ref().and_then(work_precision::by_label);
    match chart {
        Some(chart) => h.push_str(&figure_html(
            &figures::render(&chart)?,
            "Error against wall time, one line per method or setting",
        )),
        None => h.push_str(&not_available(
            "The work-precision diagram",
            "the --bench file has no work_precision points (label, wall_seconds, error); its content follows",
        )),
    }
    h.push_str(&generic(bench));
    Ok(())
}

/// Any JSON as HTML: arrays of objects as tables, objects as nested lists.
pub fn generic(v: &Value) -> String {
    match v {
        Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_object) => {
            let mut cols: Vec<String> = Vec::new();
            for o in a {
                for k in o.as_object().expect("object").keys() {
                    if !cols.contains(k) {
                        cols.push(k.clone());
                    }
                }
            }
            let rows: Vec<Vec<String>> =
                a.iter().map(|o| cols.iter().map(|c| o.get(c).map_or(String::new(), scalar)).collect()).collect();
            table_html(&cols, &rows)
        }
        Value::Object(o) => {
            let mut s = String::from("<ul>");
            for (k, x) in o {
                let _ = write!(s, "<li><b>{}</b>: {}</li>", escape(k), generic(x));
            }
            s.push_str("</ul>");
            s
        }
        _ => escape(&scalar(v)),
    }
}

fn scalar(v: &Value) -> String {
    match v {
        Value::Number(n) => n.as_f64().map_or(n.to_string(), |x| if n.is_f64() { num(x) } else { n.to_string() }),
        Value::String(s) => s.clone(),
        Value::Null => "null".into(),
        Value::Array(a) if a.len() > 12 => format!("[{} values]", a.len()),
        other => other.to_string(),
    }
}

fn study_sections(h: &mut String, study: &Result<StudyInput, Unavailable>) -> Result<(), FigureError> {
    h.push_str("<h2 id=\"study\">Parametric study (Figs 6-9, Tables 1-2)</h2>\n");
    let input = match study {
        Ok(s) => s,
        Err(why) => {
            let why = why.to_string();
            h.push_str(&not_available("The parametric study", &why));
            h.push_str(&paper_tables_only());
            h.push_str("<h2 id=\"kulluk\">Kulluk</h2>\n");
            h.push_str(&not_available("The Kulluk comparison", &why));
            return Ok(());
        }
    };
    let _ = writeln!(h, "<p>From <code>{}</code>.</p>", escape(&input.dir.display().to_string()));
    if !input.histories.is_empty() {
        let series = input
            .histories
            .iter()
            .map(|(name, pts)| {
                let mut s = Series::points(name.replace('_', " "), pts.iter().map(|&(t, fx)| (t, fx * 1e-6)).collect());
                s.markers = false;
                s
            })
            .collect();
        let chart = XyChart {
            title: "Fig. 6: total force for structures of various shapes".into(),
            x_label: "time t (s)".into(),
            y_label: "Fx (MN)".into(),
            log_x: false,
            log_y: false,
            y_from_zero: true,
            series,
            size: None,
        };
        h.push_str(&figure_html(
            &figures::render(&chart)?,
            "Fig. 6: force histories by shape (h = 1 m, V = 0.5 m/s, φ = 40°)",
        ));
    }
    match &input.study {
        Some(s) => {
            for (key, fig, x_label, to_x, fit) in sweeps() {
                if let Some(chart) = sweep_chart(s, key, fig, x_label, to_x, fit) {
                    h.push_str(&figure_html(&figures::render(&chart)?, &chart.title));
                }
            }
            h.push_str(&study_tables(s));
        }
        None => {
            match &input.study_unmatched {
                Some((why, v)) => {
                    h.push_str(&not_available(
                        "Figs 7-9 and Tables 1-2",
                        &format!("study.json is not in the layout of icepic study ({why}); its content follows"),
                    ));
                    h.push_str(&generic(v));
                }
                None => h.push_str(&not_available("study.json", "the folder has no study.json")),
            }
            h.push_str(&paper_tables_only());
        }
    }
    for (name, png) in &input.images {
        h.push_str(&format!(
            "<figure>{}<figcaption>{} (drawn by the study)</figcaption></figure>\n",
            img(png, name),
            escape(name)
        ));
    }
    h.push_str("<h2 id=\"kulluk\">Kulluk</h2>\n");
    h.push_str(&kulluk_paragraph());
    match &input.kulluk {
        Some(k) => h.push_str(&generic(k)),
        None => h.push_str(&not_available(
            "The Kulluk comparison",
            "run icepic validate kulluk into the study folder (kulluk.json)",
        )),
    }
    Ok(())
}

type Sweep = (&'static str, &'static str, &'static str, fn(f64) -> f64, fn(f64, f64) -> f64);

/// The study's sweeps: key in study.json, figure title, x label, x from the swept value, and
/// the paper's fit (MN) at x for shape coefficient S.
fn sweeps() -> [Sweep; 3] {
    [
        (
            "thickness",
            "Fig. 7: total force against ice thickness",
            "ice thickness h (m)",
            |h| h,
            |s, h| eq44(s, h, paper::BASE_PHI, paper::BASE_V),
        ),
        (
            "friction_angle",
            "Fig. 8: total force against sin φ",
            "sin φ (-)",
            |phi| phi.to_radians().sin(),
            |s, sphi| eq44(s, paper::BASE_H, sphi.asin().to_degrees(), paper::BASE_V),
        ),
        (
            "speed",
            "Fig. 9: total force against ice velocity",
            "ice velocity V (m/s)",
            |v| v,
            |s, v| eq44(s, paper::BASE_H, paper::BASE_PHI, v),
        ),
    ]
}

/// The chart of a sweep of study.json (Figs 7-9) beside the paper's Eq. 4.4 for its shape.
fn sweep_chart(
    study: &StudyFile,
    key: &str,
    title: &str,
    x_label: &str,
    to_x: fn(f64) -> f64,
    fit: fn(f64, f64) -> f64,
) -> Option<XyChart> {
    let sweep = study.sweep(key)?;
    let shape = sweep.shape.as_str();
    let mut pts: Vec<(f64, f64)> =
        sweep.points.iter().filter_map(|p| Some((to_x(p.value?), p.peak_fx_n? * 1e-6))).collect();
    if pts.is_empty() {
        return None;
    }
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let s = table2_shape_coefficient(Shape::ALL.iter().copied().find(|x| x.name() == shape).unwrap_or(Shape::Circle));
    let (lo, hi) = (pts[0].0, pts[pts.len() - 1].0);
    let curve = (0..=40).map(|k| lo + (hi - lo) * k as f64 / 40.0).map(|x| (x, fit(s, x))).collect();
    Some(XyChart {
        title: format!("{title} ({})", shape.replace('_', " ")),
        x_label: x_label.into(),
        y_label: "peak Fx (MN)".into(),
        log_x: false,
        log_y: false,
        y_from_zero: true,
        series: vec![Series::points("icepic", pts), {
            let mut c = Series::curve(format!("paper, Eq. 4.4 with S = {s}"), curve);
            c.color = Some(5);
            c
        }],
        size: None,
    })
}

fn paper_tables_only() -> String {
    let square = table1_peak_mn(Shape::Square);
    let rows: Vec<Vec<String>> = Shape::ALL
        .iter()
        .map(|&shape| {
            let (fmax, s) = (table1_peak_mn(shape), table2_shape_coefficient(shape));
            vec![
                structure_name(shape).to_string(),
                format!("{fmax:.3}"),
                format!("{:.2}", fmax / square),
                format!("{s:.2}"),
            ]
        })
        .collect();
    format!(
        "<p>The paper's Tables 1 and 2, for comparison when the study is run:</p>{}",
        table_html(
            &["structure".into(), "paper max force (MN)".into(), "paper normalised".into(), "paper S".into()],
            &rows
        )
    )
}

/// Tables 1 and 2 beside the paper's: `study.shapes[] = {shape, peak_fx_n}` and
/// `study.shape_coefficients[] = {shape, s}`.
fn study_tables(study: &StudyFile) -> String {
    let square = study.shape("square").and_then(|r| r.peak_fx_n);
    let mut t1 = Vec::new();
    let mut t2 = Vec::new();
    for shape in Shape::ALL {
        let (key, name) = (shape.name(), structure_name(shape));
        let (fmax, s) = (table1_peak_mn(shape), table2_shape_coefficient(shape));
        let ours = study.shape(key).and_then(|r| r.peak_fx_n).map(|x| x * 1e-6);
        let fmt = |x: Option<f64>, d: usize| x.map_or("-".to_string(), |x| format!("{x:.d$}"));
        let norm = ours.zip(square).map(|(o, q)| o / (q * 1e-6));
        let diff = ours.map(|o| 100.0 * (o - fmax) / fmax);
        t1.push(vec![
            name.to_string(),
            fmt(ours, 3),
            format!("{fmax:.3}"),
            fmt(diff, 1),
            fmt(norm, 2),
            format!("{:.2}", fmax / table1_peak_mn(Shape::Square)),
        ]);
        let our_s = study.shape_coefficient(key);
        t2.push(vec![name.to_string(), fmt(our_s, 2), format!("{s:.2}")]);
    }
    format!(
        "<h3>Table 1: maximum force, base case</h3>{}<h3>Table 2: shape coefficient S of Eq. 4.4</h3>{}",
        table_html(
            &[
                "structure".into(),
                "icepic (MN)".into(),
                "paper (MN)".into(),
                "difference (%)".into(),
                "icepic normalised".into(),
                "paper normalised".into()
            ],
            &t1
        ),
        table_html(&["structure".into(), "icepic S".into(), "paper S".into()], &t2)
    )
}

/// The paper's Kulluk data (section 4, after Wright 1999), from [`paper::kulluk`].
fn kulluk_paragraph() -> String {
    use paper::kulluk::*;
    let num2 = |x: f64| format!("{x:.2}");
    format!(
        "<p>Paper: Gulf Kulluk, {} m at the waterline, managed ice h = {} m, drift {}-{} m/s; measured mooring forces less than {:.1} to {:.1} MN (Wright 1999); the paper's Eq. 4.4 with φ = {}° gives {}-{} MN.</p>\n",
        WIDTH_M,
        THICKNESS_M,
        num2(SPEED_RANGE.0),
        num2(SPEED_RANGE.1),
        FORCE_RANGE_MN.0,
        FORCE_RANGE_MN.1,
        FRICTION_ANGLE_DEG,
        EQ44_ESTIMATE_MN.0,
        EQ44_ESTIMATE_MN.1
    )
}
