//! The HTML report from synthetic inputs: self-contained (no URL outside the file, every image
//! an inline PNG that decodes to a non-empty picture), every section present, and a missing
//! input shown as "not available" with the command that makes it.

use base64::Engine as _;
use icepic_harness::check::{CheckResult, Expected, Table};
use icepic_viz::report::{self, ReportInputs, StudyInput, Unavailable};
use serde_json::json;

fn grid_claim(study: &str, quantity: &str, h: [f64; 3], f: [f64; 3]) -> CheckResult {
    let mut t = Table::new(&[study, "value", "status"]);
    for k in 0..3 {
        t.push(vec![h[k].into(), f[k].into(), "ok".into()]);
    }
    let g = icepic_harness::check::gci::gci(h, f);
    CheckResult::new(
        "grid_convergence",
        &format!("grid_convergence.{study}.{quantity}"),
        "converges",
        "GCI_fine",
        g.gci_fine,
        Expected::AtMost { bound: 0.05 },
        "5 %",
    )
    .with_evidence(t)
    .metric("gci_fine", g.gci_fine)
    .metric("extrapolated", g.extrapolated)
}

fn results() -> Vec<CheckResult> {
    vec![
        CheckResult::new(
            "mass",
            "mass.budget",
            "volume <kept> & \"closed\"",
            "rel",
            1e-16,
            Expected::AtMost { bound: 1e-12 },
            "round-off",
        ),
        grid_claim("grid", "peak_fx", [5.0, 10.0, 20.0], [3.0e5, 2.9e5, 2.6e5]),
        grid_claim("grid", "plateau_mean_fx", [5.0, 10.0, 20.0], [2.0e5, 1.95e5, 1.8e5]),
        grid_claim("time_step", "peak_fx", [0.25, 0.5, 1.0], [3.0e5, 2.98e5, 2.9e5]),
        grid_claim("particles_per_cell", "peak_fx", [0.125, 0.177, 0.25], [3.0e5, 2.97e5, 2.9e5]),
    ]
}

fn inputs(bench: Result<serde_json::Value, Unavailable>, study: Result<StudyInput, Unavailable>) -> ReportInputs {
    ReportInputs {
        level: "test".into(),
        verify_source: "synthetic".into(),
        results: results(),
        solver_version: "0.0.0".into(),
        git_commit: None,
        created_utc: "2026-01-01T00:00:00Z".into(),
        run_page: None,
        bench,
        study,
    }
}

fn study_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let history: Vec<[f64; 2]> = (1..=50).map(|k| [k as f64, 4e5 * (1.0 - (-(k as f64) / 10.0).exp())]).collect();
    let study = json!({
        "shapes": [
            {"shape": "square", "peak_fx_n": 5.1e5, "history": history},
            {"shape": "circle", "peak_fx_n": 4.3e5, "history": history},
        ],
        "sweeps": {
            "thickness": {"shape": "circle", "points": [{"value": 0.5, "peak_fx_n": 1.3e5}, {"value": 1.0, "peak_fx_n": 4.2e5}, {"value": 2.0, "peak_fx_n": 1.3e6}]},
            "friction_angle": {"points": [{"value": 35.0, "peak_fx_n": 3.5e5}, {"value": 45.0, "peak_fx_n": 5.0e5}]},
            "speed": {"points": [{"value": 0.1, "peak_fx_n": 2.8e5}, {"value": 1.0, "peak_fx_n": 7.0e5}]}
        },
        "shape_coefficients": [{"shape": "square", "s": 0.31}]
    });
    std::fs::write(dir.path().join("study.json"), study.to_string()).unwrap();
    std::fs::write(
        dir.path().join("kulluk.json"),
        json!({"rows": [{"speed_m_s": 0.25, "peak_fx_mn": 0.7}]}).to_string(),
    )
    .unwrap();
    dir
}

fn images(html: &str) -> Vec<(u32, u32)> {
    html.split("src=\"data:image/png;base64,")
        .skip(1)
        .map(|rest| {
            let b64 = &rest[..rest.find('"').unwrap()];
            let png = base64::engine::general_purpose::STANDARD.decode(b64).unwrap();
            let img = image::load_from_memory(&png).unwrap();
            (img.width(), img.height())
        })
        .collect()
}

#[test]
fn report_is_self_contained_with_no_external_urls() {
    let dir = study_dir();
    let bench = json!({"work_precision": [
        {"label": "newton", "wall_seconds": 1.0, "error": 1e-3}, {"label": "newton", "wall_seconds": 4.0, "error": 1e-5},
        {"label": "zhang_hibler", "wall_seconds": 3.0, "error": 1e-2}, {"label": "zhang_hibler", "wall_seconds": 9.0, "error": 1e-3}]});
    let html = report::render(&inputs(Ok(bench), StudyInput::read(dir.path()).map_err(Unavailable::from))).unwrap();
    assert!(!html.contains("http://") && !html.contains("https://"), "no absolute URL anywhere");
    for attr in ["src=\"", "href=\""] {
        for rest in html.split(attr).skip(1) {
            assert!(
                rest.starts_with("data:image/png;base64,") || rest.starts_with('#'),
                "{attr}{}",
                &rest[..40.min(rest.len())]
            );
        }
    }
    for tag in ["<script", "<link", "<iframe", "@import", "url("] {
        assert!(!html.contains(tag), "nothing to fetch: {tag}");
    }
    // 3 convergence studies, the work-precision diagram, Fig. 6, Figs 7-9.
    let imgs = images(&html);
    assert_eq!(imgs.len(), 3 + 1 + 1 + 3, "{imgs:?}");
    assert!(imgs.iter().all(|&(w, h)| w > 0 && h > 0), "every image has a size: {imgs:?}");
    assert!(html.contains("volume &lt;kept&gt; &amp; &quot;closed&quot;"), "claim text is escaped");
    for section in [
        "id=\"verification\"",
        "id=\"convergence\"",
        "id=\"speed\"",
        "id=\"study\"",
        "id=\"kulluk\"",
        "Table 1",
        "Table 2",
    ] {
        assert!(html.contains(section), "{section}");
    }
    assert!(html.contains("<td class=\"num\">0.502</td>"), "the paper's Table 1 beside ours");
    assert!(html.contains("<td class=\"num\">0.31</td>"), "our S from the study");
}

#[test]
fn report_says_not_available_for_missing_inputs() {
    let html = report::render(&inputs(
        Err(Unavailable::NotGiven("run the speed report")),
        Err(Unavailable::NotGiven("run icepic study")),
    ))
    .unwrap();
    assert!(html.contains("The work-precision diagram not available: run the speed report"));
    assert!(html.contains("The parametric study not available: run icepic study"));
    assert!(html.contains("The Kulluk comparison not available"));
    assert!(html.contains("The run page not available"));
    assert!(html.contains("<td class=\"num\">0.502</td>"), "the paper's tables are shown even without a study");
    assert_eq!(images(&html).len(), 3, "the convergence plots only");
}

#[test]
fn convergence_band_is_the_finest_value_plus_minus_its_gci() {
    let r = results();
    let series = report::convergence_series(&r);
    assert_eq!(series.len(), 4);
    let grid: Vec<_> = series.iter().filter(|s| s.study == "grid").collect();
    let chart = report::convergence_chart("grid", &grid);
    let peak = &chart.series[0];
    let (lo, hi) = peak.band.unwrap();
    let g = icepic_harness::check::gci::gci([5.0, 10.0, 20.0], [3.0e5, 2.9e5, 2.6e5]);
    assert!((hi - lo - 2.0 * g.gci_fine * 0.3).abs() < 1e-12, "band width 2 GCI f1 in MN");
    assert!(((lo + hi) / 2.0 - 0.3).abs() < 1e-12, "centred on the finest value");
    let ppc: Vec<_> = series.iter().filter(|s| s.study == "particles_per_cell").collect();
    let x: Vec<f64> =
        report::convergence_chart("particles_per_cell", &ppc).series[0].points.iter().map(|p| p.0).collect();
    assert!((x[0] - 64.0).abs() < 1e-9 && (x[2] - 16.0).abs() < 1e-9, "ppc axis from h = ppc^-1/2: {x:?}");
}

/// The SVG y of the first `<text>` element holding `label` (plotters writes the text on a line
/// of its own).
fn text_y(svg: &str, label: &str) -> f64 {
    let at = svg.find(&format!(">\n{label}\n<")).unwrap_or_else(|| panic!("no text {label:?}"));
    let open = svg[..at].rfind("<text").unwrap();
    let y = &svg[open..at];
    let v = &y[y.find(" y=\"").unwrap() + 4..];
    v[..v.find('"').unwrap()].parse().unwrap()
}

/// The grid plot's legend covered its 20-40 m segment (upper right): every legend row now lies
/// below the plot's 480 px, in a strip of its own.
#[test]
fn the_legend_lies_below_the_plot_and_covers_no_data() {
    let r = results();
    let series = report::convergence_series(&r);
    let grid: Vec<_> = series.iter().filter(|s| s.study == "grid").collect();
    let chart = report::convergence_chart("grid", &grid);
    let pic = icepic_viz::figures::render(&chart).unwrap();
    assert_eq!(pic.height, 480 + 12 + 20 * chart.series.len() as u32);
    for s in &chart.series {
        assert!(text_y(&pic.svg, &report::escape(&s.label)) > 480.0, "{}", s.label);
    }
}

/// The viscoplastic grid study is on a cell-size axis (it said "step h"), and a log axis of
/// 0.25 / 0.5 / 1 s (no decade inside) is ticked at the three steps (it had one tick).
#[test]
fn each_study_has_its_own_axis_and_a_short_log_axis_has_a_tick_per_step() {
    let r = vec![
        grid_claim("grid_viscoplastic", "peak_fx", [5.0, 10.0, 20.0], [3.0e5, 2.9e5, 2.6e5]),
        grid_claim("time_step", "peak_fx", [0.25, 0.5, 1.0], [3.0e5, 2.98e5, 2.9e5]),
    ];
    let series = report::convergence_series(&r);
    let vp = report::convergence_chart("grid_viscoplastic", &[&series[0]]);
    assert_eq!(vp.x_label, "cell size dx (m)");
    let dt = icepic_viz::figures::render(&report::convergence_chart("time_step", &[&series[1]])).unwrap();
    for tick in ["0.25", "0.5", "1"] {
        assert!(text_y(&dt.svg, tick) > 0.0, "tick {tick}");
    }
}
