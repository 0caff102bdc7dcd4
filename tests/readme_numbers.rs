//! The README's headline numbers are read from the README and checked against fresh runs at full
//! size (130 x 50 cells of 10 m, 30 particles per cell, 300 s): the base case of "On a fresh
//! machine", the five rows of "Results at the paper's resolution" (the paper's Table 1) and the
//! time-step rows of "Convergence" that carry the claim "2 s is within 0.2 % of 1 s, 5 s is
//! not", and the splitting-error bound's row (within 1 % of 1 s in about half the steps). A
//! change of the solver that moves any of them fails here until the README is re-measured.
//! About 30 s of CPU a full run in the optimised test profile (the bounded-step run two
//! thirds of that). `cargo test` runs the base case and the three time-step runs (four runs on
//! two threads); the other four shapes of Table 1 are the full tier, `cargo test --workspace
//! -- --ignored` (README, "On a fresh machine"), kept out of CI's run for its time limit and
//! run whenever the README's results are re-measured. The five shapes' 20 m peaks of the same
//! table (its grid-uncertainty columns) are cheap and run in `cargo test`.
//!
//! Bands: half a unit of the last digit the README quotes (0.0005 MN for three digits, 0.00005
//! for four, 0.5 s for a whole second, 0.05 s for a tenth); the mean Newton count is quoted as a
//! whole number (half an iteration). Every step must converge, as the README says. The
//! time-step claim is also asserted as a relation between runs, so that it holds whatever digits
//! the table shows: 2 s within 0.1 % of 1 s in the peak (measured 0.03 %) and within 0.5 % in
//! both late means (measured 0.12 % and 0.30 %: the late force, a flow past the structure, is
//! more sensitive than the peak), 5 s at least 5 % low in both late means (measured 8 % and
//! 17 %).

use icepic_solver::{ForceSample, RunOutput, Scene, Simulation};
use std::sync::OnceLock;

fn readme_text() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap()
}

/// The README with its whitespace collapsed (quoted sentences may wrap).
fn readme() -> String {
    readme_text().split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The number that follows `before` in `text` (digits and one decimal point).
fn number_after(text: &str, before: &str) -> f64 {
    let at = text.find(before).unwrap_or_else(|| panic!("README no longer says {before:?}")) + before.len();
    let digits: String = text[at..].chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
    digits.parse().unwrap_or_else(|e| panic!("README: {before:?} is followed by {digits:?}: {e}"))
}

/// The cells of the README table row that starts with `| {label} |`, label cell left out.
fn table_row(label: &str) -> Vec<String> {
    let text = readme_text();
    let line = text
        .lines()
        .find(|l| l.starts_with(&format!("| {label} |")))
        .unwrap_or_else(|| panic!("README has no table row {label:?}"));
    line.trim_matches('|').split('|').skip(1).map(|c| c.trim().to_string()).collect()
}

/// The leading number of a table cell ("154 (1 rejected)" -> 154, "0.3707" -> 0.3707).
fn leading(cell: &str) -> f64 {
    let digits: String = cell.chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
    digits.parse().unwrap_or_else(|e| panic!("README cell {cell:?}: {e}"))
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
        "{what}: fresh {fresh:.6}, README says {cell} (band {band}): re-measure the README"
    );
}

/// Mean Fx (MN) of the samples with `from <= t <= to`: how the README's late means are taken.
fn sample_mean_mn(forces: &[ForceSample], from: f64, to: f64) -> f64 {
    let inside: Vec<f64> = forces.iter().filter(|f| f.t >= from && f.t <= to).map(|f| f.fx).collect();
    assert!(!inside.is_empty(), "no sample in {from}-{to} s");
    inside.iter().sum::<f64>() / inside.len() as f64 / 1e6
}

fn run(scene: &Scene) -> RunOutput {
    let out = Simulation::run(scene, |_, _| {}).expect("the run reaches its end");
    assert_eq!(out.summary.unconverged_solves, 0, "README: every step's momentum solve converges");
    assert!((out.summary.final_time_seconds - scene.time.duration).abs() < 1e-9);
    out
}

fn scene_file(name: &str) -> Scene {
    let path = format!("{}/scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Scene::from_toml(&std::fs::read_to_string(&path).unwrap()).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn with_dt(dt: f64) -> Scene {
    let mut scene = Scene::default();
    scene.time.dt = dt;
    scene
}

fn bounded_scene() -> Scene {
    Scene::default().with_overrides(&["time.dt_max=10", "time.max_pressure_change=0.05"]).unwrap()
}

/// The four full-size runs the tests in `cargo test` compare.
struct Runs {
    /// The built-in default scene (the base case, dt 1 s).
    base: RunOutput,
    two: RunOutput,
    five: RunOutput,
    /// dt 1 s, dt_max 10 s, max_pressure_change 0.05.
    bounded: RunOutput,
}

/// The runs, made once on two threads (the base case and dt 5 s on one, dt 2 s and the bounded
/// step on the other: 395 s of CPU in all), so that test threads waiting for them
/// do not serialise four runs. A failed run is kept as its message: every test reports it
/// without running again.
fn all_runs() -> &'static Runs {
    static RUNS: OnceLock<Result<Runs, String>> = OnceLock::new();
    let made = RUNS.get_or_init(|| {
        std::panic::catch_unwind(|| {
            std::thread::scope(|s| {
                let other = s.spawn(|| (run(&with_dt(2.0)), run(&bounded_scene())));
                let base = run(&Scene::default());
                let five = run(&with_dt(5.0));
                let (two, bounded) = other.join().unwrap_or_else(|e| std::panic::resume_unwind(e));
                Runs { base, two, five, bounded }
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

#[test]
fn base_case_peak_force_time_and_newton_count_are_those_the_readme_quotes() {
    let flat = readme();
    // "... prints, among others, a peak force of 0.371 MN at t = 172 s"; the text may wrap.
    let peak_mn = number_after(&flat, "a peak force of ");
    let peak_s = number_after(&flat, &format!("a peak force of {peak_mn} MN at t = "));
    let newton = number_after(&flat, "(Newton, ");

    let s = &base_case().summary;
    assert_eq!(s.steps, 300);
    assert!(
        (s.peak_fx_newtons / 1e6 - peak_mn).abs() <= 0.0005,
        "peak Fx {} MN, README says {peak_mn} MN",
        s.peak_fx_newtons / 1e6
    );
    assert!(
        (s.peak_time_seconds - peak_s).abs() <= 0.5,
        "peak at t = {} s, README says {peak_s} s",
        s.peak_time_seconds
    );
    assert!(
        (s.mean_pseudo_iterations - newton).abs() <= 0.5,
        "mean Newton iterations {:.2}, README says {newton}",
        s.mean_pseudo_iterations
    );
}

/// A row of the Table 1 comparison: mask-reaction peak (MN), its time (s), face-line peak (MN).
fn assert_table1_row(label: &str, out: &RunOutput) {
    let row = table_row(label);
    let s = &out.summary;
    assert_quoted(&format!("{label}: peak Fx"), s.peak_fx_newtons / 1e6, &row[0]);
    assert_quoted(&format!("{label}: peak time"), s.peak_time_seconds, &row[1]);
    assert_quoted(&format!("{label}: face-line peak"), s.peak_fx_line_newtons / 1e6, &row[2]);
}

#[test]
fn table_1_circle_is_the_base_case_and_matches_the_readme() {
    assert_eq!(scene_file("base"), Scene::default(), "scenes/base.toml is the built-in default");
    assert_table1_row("circle (`scenes/base.toml`)", base_case());
}

#[test]
#[ignore = "full tier (a full-size run): cargo test --workspace -- --ignored"]
fn table_1_square_matches_the_readme() {
    assert_table1_row("square", &run(&scene_file("square")));
}

#[test]
#[ignore = "full tier (a full-size run): cargo test --workspace -- --ignored"]
fn table_1_octagon_matches_the_readme() {
    assert_table1_row("octagon", &run(&scene_file("octagon")));
}

#[test]
#[ignore = "full tier (a full-size run): cargo test --workspace -- --ignored"]
fn table_1_diamond_matches_the_readme() {
    assert_table1_row("diamond", &run(&scene_file("diamond")));
}

#[test]
#[ignore = "full tier (a full-size run): cargo test --workspace -- --ignored"]
fn table_1_rotated_square_matches_the_readme() {
    assert_table1_row("rotated square (141 m)", &run(&scene_file("rotated_square")));
}

/// The 20 m peak of every Table 1 row (the first number of its "20 / 5 m peak" cell), from
/// fresh runs of the five scenes with `domain.cell_size = 20` (some 4 s of CPU each). The 5 m
/// peaks beside them, five minutes of CPU a run, are re-measured with the README's command
/// when the results are.
#[test]
fn table_1_coarse_grid_peaks_are_those_the_readme_quotes() {
    let rows = [
        ("square", "square"),
        ("octagon", "octagon"),
        ("circle (`scenes/base.toml`)", "base"),
        ("diamond", "diamond"),
        ("rotated square (141 m)", "rotated_square"),
    ];
    for (label, file) in rows {
        let row = table_row(label);
        let cell = row[5].split('/').next().unwrap_or_default().trim().to_string();
        let scene = scene_file(file).with_override("domain.cell_size=20").unwrap();
        let out = run(&scene);
        assert_quoted(&format!("{label}: 20 m peak Fx"), out.summary.peak_fx_newtons / 1e6, &cell);
    }
}

/// A row of the time-step table: steps, peak (MN), its time, means over 150-200 and 200-250 s.
fn assert_time_step_row(label: &str, out: &RunOutput) {
    let row = table_row(label);
    let s = &out.summary;
    assert_eq!(s.steps as f64, leading(&row[0]), "{label}: steps (README {:?})", row[0]);
    let rejected = row[0].split_once('(').map_or(0.0, |(_, r)| leading(r));
    assert_eq!(s.rejected_steps as f64, rejected, "{label}: rejected attempts (README {:?})", row[0]);
    assert_quoted(&format!("{label}: peak Fx"), s.peak_fx_newtons / 1e6, &row[1]);
    assert_quoted(&format!("{label}: peak time"), s.peak_time_seconds, &row[2]);
    assert_quoted(&format!("{label}: mean 150-200 s"), sample_mean_mn(&out.forces, 150.0, 200.0), &row[3]);
    assert_quoted(&format!("{label}: mean 200-250 s"), sample_mean_mn(&out.forces, 200.0, 250.0), &row[4]);
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn a_two_second_step_reproduces_the_one_second_force_as_the_readme_says() {
    let reference = base_case();
    assert_time_step_row("10 m, dt 1 s (default)", reference);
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
fn a_five_second_step_converges_but_gives_a_low_late_force_as_the_readme_says() {
    let reference = base_case();
    let five = &all_runs().five;
    assert_time_step_row("10 m, dt 5 s", five);
    for (from, to) in [(150.0, 200.0), (200.0, 250.0)] {
        let (coarse, fine) = (sample_mean_mn(&five.forces, from, to), sample_mean_mn(&reference.forces, from, to));
        assert!(coarse <= 0.95 * fine, "dt 5 s: mean over {from}-{to} s {coarse:.4} MN against {fine:.4} MN at 1 s");
    }
}

#[test]
fn a_pressure_change_bound_keeps_the_force_within_one_percent_in_about_half_the_steps() {
    let reference = base_case();
    let bounded = &all_runs().bounded;
    assert_time_step_row("10 m, dt 1 s, dt_max 10 s, max_pressure_change 0.05", bounded);
    // The README's 154 of 300 steps; "about half" is at most 55 % of them.
    assert!(20 * bounded.summary.steps <= 11 * reference.summary.steps, "{} steps", bounded.summary.steps);
    let peak = relative(bounded.summary.peak_fx_newtons, reference.summary.peak_fx_newtons);
    assert!(peak <= 0.01, "the bounded step moves the peak by {:.2} %", 100.0 * peak);
    for (from, to) in [(150.0, 200.0), (200.0, 250.0)] {
        let mean = relative(sample_mean_mn(&bounded.forces, from, to), sample_mean_mn(&reference.forces, from, to));
        assert!(mean <= 0.01, "the bounded step moves the mean over {from}-{to} s by {:.2} %", 100.0 * mean);
    }
}
