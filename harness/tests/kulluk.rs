//! The Kulluk validation at test size (20 m cells, 4 particles per cell, 40 s): the mechanics of
//! the check (every run, every claim with its band and source) and the paper's own Eq. 4.4
//! numbers. At this size the peaks are not a validation; `icepic validate kulluk` is.

mod common;

use std::sync::OnceLock;

use common::{assert_pass, assert_reported, claim};
use icepic_harness::check::runner::Level;
use icepic_harness::check::{CheckResult, Expected, Verdict};
use icepic_harness::validation::kulluk;

fn results() -> &'static [CheckResult] {
    static R: OnceLock<Vec<CheckResult>> = OnceLock::new();
    R.get_or_init(|| kulluk::check(Level::Test))
}

/// Tolerance 0.005 MN: the paper prints 0.66 and 0.86 MN to two digits.
#[test]
fn eq44_with_the_circles_s_reproduces_the_papers_066_to_086_mn() {
    assert_pass(claim(results(), "kulluk.eq44.v0.25"));
    assert_pass(claim(results(), "kulluk.eq44.v0.5"));
}

#[test]
fn every_speed_is_compared_with_the_field_upper_bound_of_1_mn() {
    for v in kulluk::SPEEDS {
        let r = claim(results(), &format!("kulluk.peak.v{v}"));
        assert_reported(r, kulluk::cases().len());
        assert_eq!(r.expected, Expected::AtMost { bound: 1.0 });
        assert!(r.tolerance_source.contains("Wright 1999"), "{}", r.tolerance_source);
        assert!(r.measured.is_finite() && r.measured > 0.0, "{}: peak {}", r.id, r.measured);
        assert!(r.metrics.contains_key("eq44_mn") && r.metrics.contains_key("plateau_mn"));
        assert!(r.notes.iter().any(|n| n.contains("field range")), "{:?}", r.notes);
    }
}

#[test]
fn field_trends_are_measured_with_finite_coefficients() {
    for t in ["thickness", "speed", "concentration"] {
        let r = claim(results(), &format!("kulluk.trend.{t}"));
        assert!(r.measured.is_finite(), "{t}: {}", r.measured);
        assert!(r.metrics["change_over_range"].is_finite());
    }
    assert_eq!(claim(results(), "kulluk.trend.thickness").verdict, Verdict::Info);
    assert_eq!(claim(results(), "kulluk.trend.concentration").expected, Expected::AtLeast { bound: 0.0 });
}

/// Thicker ice gives more force even at test size (h = 1, 2, 3 m): the exponent is positive.
#[test]
fn force_grows_with_thickness() {
    assert!(claim(results(), "kulluk.trend.thickness").measured > 0.0);
}
