//! The ridging correction in closed form: a uniform A = 1.2 capped at 1 with the volume kept
//! (harness/src/checks/ridging_cap.rs).

use icepic_harness::check::runner::Level;
use icepic_harness::check::Verdict;
use icepic_harness::checks::ridging_cap;

/// Tolerance: 16 eps (the mapping's and the correction's roundings).
#[test]
fn ridging_caps_the_concentration_at_one_and_keeps_the_volume() {
    let r = ridging_cap::check(Level::Test).remove(0);
    assert_eq!(r.verdict, Verdict::Pass, "measured {:e}; {}\n{}", r.measured, r.why(), r.evidence.render());
}

/// A planted defect from the test side: the solver's ice 1 % thicker than the claim's, so h A
/// after the correction is 1 % above h0 A0; the claim must fail.
#[test]
fn ice_one_percent_thicker_fails_the_ridging_claim() {
    let nominal = ridging_cap::scene(Level::Test);
    let mut perturbed = nominal.clone();
    perturbed.ice.thickness *= 1.01;
    let r = ridging_cap::claim(&perturbed, &nominal);
    assert_eq!(r.verdict, Verdict::Fail, "measured {:e}, bound {}", r.measured, r.expected.describe());
}
