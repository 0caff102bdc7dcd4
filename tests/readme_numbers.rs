//! The headline numbers that the README and the book quote live in one result file,
//! docs/results/paper-resolution.toml, and are checked here against fresh runs at full size
//! (130 x 50 cells of 10 m, 30 particles per cell, 300 s): the base case (the built-in scene,
//! at the default 3 s step), the five rows of the paper's Table 1 (scene files at a
//! 1 s step) and the time-step rows marked `checked` (the claim "2 s is within 0.2 % of 1 s,
//! 5 s is not", and the splitting-error bound's row, within 1 % of 1 s in about half the
//! steps). The book's tables are rendered from the same file (docs/src/generated/*.md), and a
//! test fails when the committed tables differ from it, so no number is parsed from prose. A
//! change of the solver that moves any of them fails here until the file is re-measured.
//! About 30 s of CPU a full run in the optimised test profile (the bounded-step run two
//! thirds of that). `cargo test` runs the base case, scenes/base.toml at 1 s and the three
//! time-step runs (five runs on two threads); the other four shapes of Table 1 are the full tier, `cargo test --workspace
//! -- --ignored`, kept out of CI's run for its time limit and run whenever the results are
//! re-measured. The five shapes' 20 m peaks of the same table are cheap and run in `cargo test`.
//!
//! Bands: half a unit of the last digit quoted (0.0005 MN for three digits, 0.00005 for four,
//! 0.5 s for a whole second, 0.05 s for a tenth); the mean Newton count is quoted as a whole
//! number (half an iteration). Every step must converge. The time-step claim is also asserted as
//! a relation between runs, so that it holds whatever digits the table shows: 2 s within 0.2 %
//! of 1 s in the peak and within 0.5 % in both late means (the late force, a flow past the
//! structure, is more sensitive than the peak), 5 s at least 5 % low in both late means.
//!
//! `ICEPIC_BLESS_DOCS=1 cargo test --test readme_numbers generated` rewrites the rendered tables
//! after the result file was edited.

use icepic_solver::{ForceSample, RunOutput, Scene, Simulation};
use serde::Deserialize;
use std::sync::OnceLock;

const RESULTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/results/paper-resolution.toml");

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Results {
    base_case: BaseCase,
    table1: Vec<Table1Row>,
    time_step: Vec<TimeStepRow>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BaseCase {
    steps: usize,
    peak_fx_mn: String,
    peak_time_s: String,
    mean_newton_iterations: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Table1Row {
    label: String,
    scene: String,
    peak_fx_mn: String,
    peak_time_s: String,
    face_line_peak_mn: String,
    paper_mn: String,
    difference: String,
    peak_20m_mn: String,
    peak_5m_mn: String,
    grid_uncertainty: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TimeStepRow {
    run: String,
    #[serde(default)]
    checked: bool,
    steps: String,
    peak_fx_mn: String,
    peak_time_s: String,
    mean_150_200_mn: String,
    mean_200_250_mn: String,
    cpu: String,
}

fn results() -> &'static Results {
    static R: OnceLock<Results> = OnceLock::new();
    R.get_or_init(|| {
        let text = std::fs::read_to_string(RESULTS).unwrap_or_else(|e| panic!("{RESULTS}: {e}"));
        toml::from_str(&text).unwrap_or_else(|e| panic!("{RESULTS}: {e}"))
    })
}

fn table1_row(scene: &str) -> &'static Table1Row {
    results().table1.iter().find(|r| r.scene == scene).unwrap_or_else(|| panic!("{RESULTS} has no Table 1 row {scene}"))
}

fn time_step_row(run: &str) -> &'static TimeStepRow {
    let row = results().time_step.iter().find(|r| r.run == run);
    let row = row.unwrap_or_else(|| panic!("{RESULTS} has no time-step row {run:?}"));
    assert!(row.checked, "{run}: a row this test checks is marked `checked = true`");
    row
}

/// The leading number of a quoted value ("154 (1 rejected)" -> 154, "0.3707" -> 0.3707).
fn leading(cell: &str) -> f64 {
    let digits: String = cell.chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
    digits.parse().unwrap_or_else(|e| panic!("{RESULTS}: value {cell:?}: {e}"))
}

/// Half a unit of the last digit of a quoted decimal ("0.371" -> 0.0005, "172" -> 0.5).
fn half_unit(cell: &str) -> f64 {
    let digits: String = cell.chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
    let decimals = digits.split_once('.').map_or(0, |(_, d)| d.len());
    0.5 * 10f64.powi(-(decimals as i32))
}

fn assert_quoted(what: &str, fresh: f64, cell: &str) {
    let (quoted, band) = (leading(cell), half_unit(cell));
    assert!(
        (fresh - quoted).abs() <= band + 1e-12,
        "{what}: fresh {fresh:.6}, {RESULTS} says {cell} (band {band}): re-measure it"
    );
}

/// Mean Fx (MN) of the samples with `from <= t <= to`: how the quoted late means are taken.
fn sample_mean_mn(forces: &[ForceSample], from: f64, to: f64) -> f64 {
    let inside: Vec<f64> = forces.iter().filter(|f| f.t >= from && f.t <= to).map(|f| f.fx).collect();
    assert!(!inside.is_empty(), "no sample in {from}-{to} s");
    inside.iter().sum::<f64>() / inside.len() as f64 / 1e6
}

fn run(scene: &Scene) -> RunOutput {
    let out = Simulation::run(scene, |_, _| {}).expect("the run reaches its end");
    assert_eq!(out.summary.unconverged_solves, 0, "every step's momentum solve converges");
    assert!((out.summary.final_time_seconds - scene.time.duration).abs() < 1e-9);
    out
}

fn scene_file(name: &str) -> Scene {
    let path = format!("{}/scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Scene::from_toml(&std::fs::read_to_string(&path).unwrap()).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The step of the scene files of the paper's runs (s; the paper gives none), 1 s, the
/// built-in default before it became 3 s.
const SCENE_FILE_DT: f64 = 1.0;

fn with_dt(dt: f64) -> Scene {
    let mut scene = Scene::default();
    scene.time.dt = dt;
    scene
}

fn bounded_scene() -> Scene {
    with_dt(SCENE_FILE_DT).with_overrides(&["time.dt_max=10", "time.max_pressure_change=0.05"]).unwrap()
}

/// The five full-size runs the tests in `cargo test` compare.
struct Runs {
    /// The built-in default scene (the base case at the default 3 s step).
    base: RunOutput,
    /// scenes/base.toml: the base case at its 1 s step, the time-step table's reference.
    paper_step: RunOutput,
    two: RunOutput,
    five: RunOutput,
    /// dt 1 s, dt_max 10 s, max_pressure_change 0.05.
    bounded: RunOutput,
}

/// The runs, made once on two threads (1 s and 5 s on one, the default, 2 s and the bounded
/// step on the other), so that test threads waiting for them do not serialise five runs. A failed run is kept as its message: every test reports it
/// without running again.
fn all_runs() -> &'static Runs {
    static RUNS: OnceLock<Result<Runs, String>> = OnceLock::new();
    let made = RUNS.get_or_init(|| {
        std::panic::catch_unwind(|| {
            std::thread::scope(|s| {
                let other = s.spawn(|| (run(&Scene::default()), run(&with_dt(2.0)), run(&bounded_scene())));
                let paper_step = run(&scene_file("base"));
                let five = run(&with_dt(5.0));
                let (base, two, bounded) = other.join().unwrap_or_else(|e| std::panic::resume_unwind(e));
                Runs { base, paper_step, two, five, bounded }
            })
        })
        .map_err(|e| {
            let text = e.downcast_ref::<String>().cloned();
            text.or_else(|| e.downcast_ref::<&str>().map(|m| m.to_string())).unwrap_or_default()
        })
    });
    made.as_ref().unwrap_or_else(|e| panic!("a full-size run failed: {e}"))
}

fn base_case() -> &'static RunOutput {
    &all_runs().base
}

fn paper_step() -> &'static RunOutput {
    &all_runs().paper_step
}

#[test]
fn base_case_peak_force_time_and_newton_count_are_those_quoted() {
    let quoted = &results().base_case;
    let s = &base_case().summary;
    assert_eq!(Scene::default().time.dt, 3.0, "the README quotes the default step's run");
    assert_eq!(s.steps, quoted.steps);
    assert_quoted("base case: peak Fx", s.peak_fx_newtons / 1e6, &quoted.peak_fx_mn);
    assert_quoted("base case: peak time", s.peak_time_seconds, &quoted.peak_time_s);
    assert_quoted("base case: mean Newton iterations", s.mean_pseudo_iterations, &quoted.mean_newton_iterations);
    assert_time_step_row("10 m, dt 3 s (default)", base_case());
}

/// A row of the Table 1 comparison: mask-reaction peak (MN), its time (s), face-line peak (MN),
/// and the paper's value as harness/src/paper.rs has it.
fn assert_table1_row(scene: &str, out: &RunOutput) {
    let row = table1_row(scene);
    let s = &out.summary;
    assert_quoted(&format!("{scene}: peak Fx"), s.peak_fx_newtons / 1e6, &row.peak_fx_mn);
    assert_quoted(&format!("{scene}: peak time"), s.peak_time_seconds, &row.peak_time_s);
    assert_quoted(&format!("{scene}: face-line peak"), s.peak_fx_line_newtons / 1e6, &row.face_line_peak_mn);
    let shape = scene_file(scene).structures()[0].shape;
    assert_quoted(&format!("{scene}: the paper's peak"), icepic_harness::paper::table1_peak_mn(shape), &row.paper_mn);
}

#[test]
fn table_1_circle_is_the_base_case_and_matches_the_result_file() {
    assert_eq!(scene_file("base"), with_dt(SCENE_FILE_DT), "scenes/base.toml is the built-in default at a 1 s step");
    assert_table1_row("base", paper_step());
}

#[test]
#[ignore = "full tier (a full-size run): cargo test --workspace -- --ignored"]
fn table_1_square_matches_the_result_file() {
    assert_table1_row("square", &run(&scene_file("square")));
}

#[test]
#[ignore = "full tier (a full-size run): cargo test --workspace -- --ignored"]
fn table_1_octagon_matches_the_result_file() {
    assert_table1_row("octagon", &run(&scene_file("octagon")));
}

#[test]
#[ignore = "full tier (a full-size run): cargo test --workspace -- --ignored"]
fn table_1_diamond_matches_the_result_file() {
    assert_table1_row("diamond", &run(&scene_file("diamond")));
}

#[test]
#[ignore = "full tier (a full-size run): cargo test --workspace -- --ignored"]
fn table_1_rotated_square_matches_the_result_file() {
    assert_table1_row("rotated_square", &run(&scene_file("rotated_square")));
}

/// The 20 m peak of every Table 1 row, from fresh runs of the five scenes with
/// `domain.cell_size = 20` (some 4 s of CPU each). The 5 m peaks beside them, five minutes of
/// CPU a run, are re-measured with the book's command when the results are.
#[test]
fn table_1_coarse_grid_peaks_are_those_quoted() {
    assert_eq!(results().table1.len(), 5, "Table 1 has the paper's five shapes");
    for row in &results().table1 {
        let scene = scene_file(&row.scene).with_override("domain.cell_size=20").unwrap();
        let out = run(&scene);
        assert_quoted(&format!("{}: 20 m peak Fx", row.scene), out.summary.peak_fx_newtons / 1e6, &row.peak_20m_mn);
    }
}

/// A row of the time-step table: steps (and rejected attempts), peak (MN), its time, means over
/// 150-200 and 200-250 s.
fn assert_time_step_row(label: &str, out: &RunOutput) {
    let row = time_step_row(label);
    let s = &out.summary;
    assert_eq!(s.steps as f64, leading(&row.steps), "{label}: steps (quoted {:?})", row.steps);
    let rejected = row.steps.split_once('(').map_or(0.0, |(_, r)| leading(r));
    assert_eq!(s.rejected_steps as f64, rejected, "{label}: rejected attempts (quoted {:?})", row.steps);
    assert_quoted(&format!("{label}: peak Fx"), s.peak_fx_newtons / 1e6, &row.peak_fx_mn);
    assert_quoted(&format!("{label}: peak time"), s.peak_time_seconds, &row.peak_time_s);
    assert_quoted(&format!("{label}: mean 150-200 s"), sample_mean_mn(&out.forces, 150.0, 200.0), &row.mean_150_200_mn);
    assert_quoted(&format!("{label}: mean 200-250 s"), sample_mean_mn(&out.forces, 200.0, 250.0), &row.mean_200_250_mn);
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn a_two_second_step_reproduces_the_one_second_force() {
    let reference = paper_step();
    assert_time_step_row("10 m, dt 1 s (the scene files')", reference);
    let two = &all_runs().two;
    assert_time_step_row("10 m, dt 2 s", two);
    let peak = relative(two.summary.peak_fx_newtons, reference.summary.peak_fx_newtons);
    // Measured +0.12 % (+0.03 % before the secant tangent, when one 2 s step of that run was
    // rejected and the steps after it were smaller); the time-step error of the peak is
    // -0.08 % at 0.5 s.
    assert!(peak <= 2e-3, "dt 2 s moves the peak by {:.3} %", 100.0 * peak);
    for (from, to) in [(150.0, 200.0), (200.0, 250.0)] {
        let mean = relative(sample_mean_mn(&two.forces, from, to), sample_mean_mn(&reference.forces, from, to));
        assert!(mean <= 5e-3, "dt 2 s moves the mean over {from}-{to} s by {:.3} %", 100.0 * mean);
    }
}

#[test]
fn a_five_second_step_converges_but_gives_a_low_late_force() {
    let reference = paper_step();
    let five = &all_runs().five;
    assert_time_step_row("10 m, dt 5 s", five);
    for (from, to) in [(150.0, 200.0), (200.0, 250.0)] {
        let (coarse, fine) = (sample_mean_mn(&five.forces, from, to), sample_mean_mn(&reference.forces, from, to));
        assert!(coarse <= 0.95 * fine, "dt 5 s: mean over {from}-{to} s {coarse:.4} MN against {fine:.4} MN at 1 s");
    }
}

#[test]
fn a_pressure_change_bound_keeps_the_force_within_one_percent_in_about_half_the_steps() {
    let reference = paper_step();
    let bounded = &all_runs().bounded;
    assert_time_step_row("10 m, dt 1 s, dt_max 10 s, max_pressure_change 0.05", bounded);
    // 154 of 300 steps measured; "about half" is at most 55 % of them.
    assert!(20 * bounded.summary.steps <= 11 * reference.summary.steps, "{} steps", bounded.summary.steps);
    let peak = relative(bounded.summary.peak_fx_newtons, reference.summary.peak_fx_newtons);
    assert!(peak <= 0.01, "the bounded step moves the peak by {:.2} %", 100.0 * peak);
    for (from, to) in [(150.0, 200.0), (200.0, 250.0)] {
        let mean = relative(sample_mean_mn(&bounded.forces, from, to), sample_mean_mn(&reference.forces, from, to));
        assert!(mean <= 0.01, "the bounded step moves the mean over {from}-{to} s by {:.2} %", 100.0 * mean);
    }
}

fn cells(values: &[&str]) -> String {
    format!("| {} |\n", values.join(" | "))
}

/// The book's Table 1 (docs/src/generated/table1.md), rendered from the result file.
fn table1_markdown() -> String {
    let mut out = String::from(
        "| shape | peak Fx, mask reaction (MN) | at t (s) | peak Fx, face line (MN) | paper (MN) | difference | 20 / 5 m peak (MN) | grid uncertainty |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for r in &results().table1 {
        let grid = format!("{} / {}", r.peak_20m_mn, r.peak_5m_mn);
        out.push_str(&cells(&[
            &r.label,
            &r.peak_fx_mn,
            &r.peak_time_s,
            &r.face_line_peak_mn,
            &r.paper_mn,
            &r.difference,
            &grid,
            &r.grid_uncertainty,
        ]));
    }
    out
}

/// The book's time-step and grid table (docs/src/generated/time-step.md).
fn time_step_markdown() -> String {
    let mut out = String::from(
        "| run | steps | peak Fx (MN) | at t (s) | mean Fx 150-200 s | mean Fx 200-250 s | CPU |\n\
         | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for r in &results().time_step {
        let run = if r.checked { format!("{} (checked)", r.run) } else { r.run.clone() };
        out.push_str(&cells(&[
            &run,
            &r.steps,
            &r.peak_fx_mn,
            &r.peak_time_s,
            &r.mean_150_200_mn,
            &r.mean_200_250_mn,
            &r.cpu,
        ]));
    }
    out
}

fn assert_generated(name: &str, text: &str) {
    let path = format!("{}/docs/src/generated/{name}", env!("CARGO_MANIFEST_DIR"));
    let header = format!(
        "<!-- Rendered from docs/results/paper-resolution.toml by tests/readme_numbers.rs; do not edit.\n     \
         Edit the result file, then ICEPIC_BLESS_DOCS=1 cargo test --test readme_numbers generated. -->\n\n{text}"
    );
    if std::env::var_os("ICEPIC_BLESS_DOCS").is_some() {
        std::fs::write(&path, &header).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == header,
        "{path} differs from the result file's rendering: ICEPIC_BLESS_DOCS=1 cargo test --test readme_numbers generated"
    );
}

#[test]
fn generated_tables_of_the_book_are_those_of_the_result_file() {
    assert_generated("table1.md", &table1_markdown());
    assert_generated("time-step.md", &time_step_markdown());
}
