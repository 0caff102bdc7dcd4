//! The README's headline numbers for the base case ("On a fresh machine") are read from the
//! README and checked against a fresh run of the built-in default scene (the paper's base case
//! at full size: 130 x 50 cells of 10 m, 30 particles per cell, 300 steps of 1 s; about 80 s of
//! CPU in the optimised test profile). A change of the solver that moves them fails here until
//! the README is re-measured.
//!
//! Bands: the README quotes the peak to three digits (MN) and its time to the second, so the
//! fresh peak must round to the quoted digits (half a unit of the last digit: 0.0005 MN, 0.5 s);
//! the mean Newton count is quoted as a whole number (half an iteration). Every step must
//! converge, as the README says.

use icepic_solver::{Scene, Simulation};

/// The number that follows `before` in `text` (digits and one decimal point).
fn number_after(text: &str, before: &str) -> f64 {
    let at = text.find(before).unwrap_or_else(|| panic!("README no longer says {before:?}")) + before.len();
    let digits: String = text[at..].chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
    digits.parse().unwrap_or_else(|e| panic!("README: {before:?} is followed by {digits:?}: {e}"))
}

#[test]
fn base_case_peak_force_time_and_newton_count_are_those_the_readme_quotes() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    // "... prints, among others, a peak force of 0.371 MN at t = 172 s"; the text may wrap.
    let flat = readme.split_whitespace().collect::<Vec<_>>().join(" ");
    let peak_mn = number_after(&flat, "a peak force of ");
    let peak_s = number_after(&flat, &format!("a peak force of {peak_mn} MN at t = "));
    let newton = number_after(&flat, "(Newton, ");

    let out = Simulation::run(&Scene::default(), |_, _| {}).expect("the base case runs to its end");
    let s = out.summary;
    assert_eq!(s.unconverged_solves, 0, "README: every step's momentum solve converges");
    assert_eq!(s.steps, 300);
    let fresh_mn = s.peak_fx_newtons / 1e6;
    assert!(
        (fresh_mn - peak_mn).abs() <= 0.0005,
        "peak Fx {fresh_mn:.4} MN, README says {peak_mn} MN: re-measure the README"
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
