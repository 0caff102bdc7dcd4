//! The hard-case catalogue (`scenes/hard`), reduced for `cargo test`: a 20 m grid and 6
//! particles per cell instead of the files' 10 m and 16, over the files' own durations (20 s,
//! or 4 steps of 50 s for large-dt). Per file, one test: the run meets the file's documented
//! outcome (`regression::hard_expectations`): no panic, finite fields, volume conserved to
//! 1e-12, concentration <= 1, every nonlinear loop converged, no stop unless the file allows one
//! (large-dt only), and every claim of its opening comment holds, or, where it is a known
//! failure, still fails.

use icepic_harness::regression::hard_cases::{
    catalogue_files, default_catalogue_dir, load_hard_case, run_hard_case, HardCaseReport,
};
use icepic_harness::regression::hard_expectations::{judge, Judged, Judgement, References, EXPECTATIONS};
use icepic_solver::RunError;

/// The coarsening for `cargo test`: every catalogue length is a multiple of 20 m and every
/// structure still covers grid nodes at 20 m.
const REDUCED: &[&str] = &["domain.cell_size=20", "ice.particles_per_cell=6"];

fn run_reduced(file: &str) -> (HardCaseReport, Judgement) {
    let case = load_hard_case(&default_catalogue_dir().join(file), REDUCED).unwrap_or_else(|e| panic!("{e}"));
    let r = run_hard_case(&case.scene);
    let j = judge(&case, &r, &mut References::default());
    (r, j)
}

fn assert_documented(file: &str) {
    let (r, j) = run_reduced(file);
    let allowed = match &j.outcome {
        Judged::Pass | Judged::KnownFailure(_) => true,
        // Only where the file allows it (the judgement checks that), and with a clear error:
        // every RunError of a step names the step and where.
        Judged::Stopped(e) => e.contains("step") && r.error.is_some(),
        Judged::Fail(_) => false,
    };
    assert!(allowed, "{file}: {}\n{:#?}", j.outcome, j.claims);
}

macro_rules! hard_case {
    ($name:ident, $file:literal) => {
        #[test]
        fn $name() {
            assert_documented($file);
        }
    };
}

hard_case!(thin_ice_meets_its_documented_outcome, "thin-ice.toml");
hard_case!(thick_ice_meets_its_documented_outcome, "thick-ice.toml");
hard_case!(fast_drift_meets_its_documented_outcome, "fast-drift.toml");
hard_case!(slow_drift_meets_its_documented_outcome, "slow-drift.toml");
hard_case!(phi_20_meets_its_documented_outcome, "phi-20.toml");
hard_case!(phi_50_meets_its_documented_outcome, "phi-50.toml");
hard_case!(full_concentration_meets_its_documented_outcome, "full-concentration.toml");
hard_case!(sparse_ice_meets_its_documented_outcome, "sparse-ice.toml");
hard_case!(large_dt_meets_its_documented_outcome, "large-dt.toml");
hard_case!(e0_tiny_meets_its_documented_outcome, "e0-tiny.toml");
hard_case!(p_star_low_meets_its_documented_outcome, "p-star-low.toml");
hard_case!(p_star_high_meets_its_documented_outcome, "p-star-high.toml");
hard_case!(structure_at_wall_meets_its_documented_outcome, "structure-at-wall.toml");
hard_case!(two_structures_meets_its_documented_outcome, "two-structures.toml");
hard_case!(structure_at_ice_edge_meets_its_documented_outcome, "structure-at-ice-edge.toml");
hard_case!(tight_domain_meets_its_documented_outcome, "tight-domain.toml");
hard_case!(no_ice_meets_its_documented_outcome, "no-ice.toml");
hard_case!(opposing_wind_meets_its_documented_outcome, "opposing-wind.toml");

/// The files above, so that a scene added to the catalogue without a test is noticed.
const TESTED: &[&str] = &[
    "e0-tiny",
    "fast-drift",
    "full-concentration",
    "large-dt",
    "no-ice",
    "opposing-wind",
    "p-star-high",
    "p-star-low",
    "phi-20",
    "phi-50",
    "slow-drift",
    "sparse-ice",
    "structure-at-ice-edge",
    "structure-at-wall",
    "thick-ice",
    "thin-ice",
    "tight-domain",
    "two-structures",
];

/// Each file states its claim, loads at both sizes, has an expectation whose claims quote its
/// comment, and is tested here; only large-dt may stop.
#[test]
fn every_catalogue_scene_states_its_claim_has_an_expectation_and_is_tested_here() {
    let files = catalogue_files(&default_catalogue_dir()).unwrap();
    let mut names = Vec::new();
    for f in &files {
        let full = load_hard_case(f, &[]).unwrap_or_else(|e| panic!("{e}"));
        assert!(full.claim.contains("correct run"), "{}: the claim must say what a correct run shows", full.name);
        load_hard_case(f, REDUCED).unwrap_or_else(|e| panic!("reduced: {e}"));
        let exp = EXPECTATIONS
            .iter()
            .find(|e| e.file == full.name)
            .unwrap_or_else(|| panic!("{}: no expectation", full.name));
        for c in exp.claims {
            assert!(full.claim.contains(c.words), "{}: the comment does not say '{}'", full.name, c.words);
        }
        assert_eq!(exp.may_stop, full.claim.contains("or stops with a clear RunError"), "{}", full.name);
        names.push(full.name);
    }
    assert_eq!(names, TESTED);
    assert_eq!(EXPECTATIONS.iter().map(|e| e.file).collect::<Vec<_>>(), TESTED);
}

#[test]
fn a_report_with_a_panic_or_a_forbidden_stop_is_classified_as_a_failure() {
    // No valid scene is known to panic, so catch_unwind itself is not exercised here; this
    // checks that a caught panic, and a stop where the file does not allow one, fail.
    let case = load_hard_case(&default_catalogue_dir().join("thin-ice.toml"), REDUCED).unwrap();
    let mut r = run_hard_case(&case.scene);
    assert_eq!(judge(&case, &r, &mut References::default()).outcome, Judged::Pass);
    let mut stopped = r.clone();
    stopped.error = Some(RunError::NonFinite {
        stage: icepic_solver::Stage::Momentum,
        step: 3,
        time: 3.0,
        quantity: "velocity",
        location: "node (1, 1)".into(),
    });
    let j = judge(&case, &stopped, &mut References::default());
    assert!(matches!(&j.outcome, Judged::Fail(r) if r[0].contains("does not allow")), "{}", j.outcome);
    r.panic = Some("index out of bounds".into());
    let j = judge(&case, &r, &mut References::default());
    assert!(matches!(&j.outcome, Judged::Fail(r) if r[0].contains("panicked")), "{}", j.outcome);
}

/// A known failure passes the gate only inside its pinned band: the slow-drift run with its
/// largest speed set above the band, and below the claim's bound, fails (the finding changed,
/// or the claim now holds).
#[test]
fn a_known_failure_outside_its_band_or_holding_fails_the_file() {
    use icepic_harness::check::Verdict;
    let case = load_hard_case(&default_catalogue_dir().join("slow-drift.toml"), REDUCED).unwrap();
    let r = run_hard_case(&case.scene);
    let speed =
        |j: &Judgement| j.results.iter().find(|c| c.id == "hard.slow-drift.speed_at_most").expect("the claim").verdict;
    let j = judge(&case, &r, &mut References::default());
    assert!(matches!(j.outcome, Judged::KnownFailure(_)), "{}", j.outcome);
    assert_eq!(speed(&j), Verdict::Known);
    let mut worse = r.clone();
    worse.max_speed = 1.0;
    let j = judge(&case, &worse, &mut References::default());
    assert!(matches!(&j.outcome, Judged::Fail(f) if f[0].contains("left its pinned band")), "{}", j.outcome);
    assert_eq!(speed(&j), Verdict::Fail);
    let mut fixed = r;
    fixed.max_speed = 0.01;
    let j = judge(&case, &fixed, &mut References::default());
    assert!(matches!(&j.outcome, Judged::Fail(f) if f[0].contains("but passes")), "{}", j.outcome);
    assert_eq!(speed(&j), Verdict::UnexpectedPass);
}
