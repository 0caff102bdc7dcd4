//! The Kulluk validation at test size (the tiny resolution: 20 m cells, 4 particles per cell,
//! 40 s at dt = 1 s): the mechanics of `icepic validate kulluk`, not a validation. Every run
//! completes and every claim is made, with its band and source; whether the claims pass is the
//! validation's finding at its own resolution (the book's Validation: the Kulluk), and that the
//! claims can fail is shown on synthetic studies in harness/src/validation/kulluk.rs.

use std::sync::OnceLock;

use icepic_harness::check::runner::Level;
use icepic_harness::check::{CheckResult, Expected};
use icepic_harness::validation::kulluk;

fn study() -> &'static (kulluk::KullukStudy, Vec<CheckResult>) {
    static R: OnceLock<(kulluk::KullukStudy, Vec<CheckResult>)> = OnceLock::new();
    R.get_or_init(|| {
        let s = kulluk::run(&kulluk::resolution(Level::Test));
        let r = kulluk::results(&s, Level::Test);
        (s, r)
    })
}

fn claim(id: &str) -> &'static CheckResult {
    study().1.iter().find(|r| r.id == id).unwrap_or_else(|| panic!("no claim {id}"))
}

#[test]
fn every_kulluk_run_completes_at_test_size() {
    for r in &study().0.runs {
        assert!(r.error.is_none(), "h = {} V = {} A = {}: {:?}", r.h, r.v, r.a, r.error);
        assert!(r.peak_mn.is_finite() && r.peak_mn > 0.0, "h = {} V = {} A = {}: peak {}", r.h, r.v, r.a, r.peak_mn);
    }
}

/// The claims as their sources state them: the field's forces as an upper bound ("less than
/// 0.8 to 1.0 MN"), the paper's Eq. 4.4 estimate as its own comparison, and the field's laws,
/// two-sided where the field gives one.
#[test]
fn the_validation_makes_five_claims_with_their_sources_bands() {
    let ids: Vec<&str> = study().1.iter().map(|r| r.id.as_str()).collect();
    assert_eq!(
        ids,
        [
            "kulluk.magnitude",
            "kulluk.eq44_estimate",
            "kulluk.trend.thickness",
            "kulluk.trend.speed",
            "kulluk.trend.concentration"
        ]
    );
    assert_eq!(claim("kulluk.magnitude").expected, Expected::AtMost { bound: 1.0 });
    assert_eq!(claim("kulluk.eq44_estimate").expected, Expected::Within { low: 0.66, high: 0.86 });
    let (lo, hi) = kulluk::THICKNESS_EXPONENT_BAND;
    assert_eq!(claim("kulluk.trend.thickness").expected, Expected::Within { low: lo, high: hi });
    let b = kulluk::SPEED_CHANGE_BAND;
    assert_eq!(claim("kulluk.trend.speed").expected, Expected::Within { low: -b, high: b });
    assert_eq!(claim("kulluk.trend.concentration").expected, Expected::AtLeast { bound: 0.0 });
    for r in &study().1 {
        assert!(r.measured.is_finite(), "{}: {}", r.id, r.measured);
        let source = if r.id == "kulluk.eq44_estimate" { "Eq. 4.4" } else { "Wright" };
        assert!(r.tolerance_source.contains(source), "{}: {}", r.id, r.tolerance_source);
        assert!(r.notes.iter().any(|n| n.contains("mechanics test")), "{}: {:?}", r.id, r.notes);
    }
}

/// The magnitude is shown beside Eq. 4.4 as the paper applied it (0.66-0.86 MN) and scaled to
/// the 70 m width.
#[test]
fn the_magnitude_is_shown_beside_eq44_and_its_width_scaling() {
    let r = claim("kulluk.eq44_estimate");
    assert!((r.metrics["eq44_mn_low"] - 0.66).abs() < 0.005 && (r.metrics["eq44_mn_high"] - 0.86).abs() < 0.005);
    assert!((r.metrics["eq44_70m_mn_high"] / r.metrics["eq44_mn_high"] - 0.7).abs() < 1e-12);
    assert_eq!(r.evidence.rows.len(), kulluk::SPEEDS.len());
}
