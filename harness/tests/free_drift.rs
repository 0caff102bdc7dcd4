//! Free drift at test size: with no structure the ice relaxes to the water velocity under
//! quadratic drag.

mod common;

use std::sync::OnceLock;

use common::{assert_pass, claim};
use icepic_harness::check::runner::Level;
use icepic_harness::check::CheckResult;

fn results() -> &'static [CheckResult] {
    static R: OnceLock<Vec<CheckResult>> = OnceLock::new();
    R.get_or_init(|| icepic_harness::checks::free_drift::check(Level::Test))
}

/// Tolerance: backward-Euler global error bound t dt k^2 |w0|^3 plus the sum of the steps'
/// final residuals (derived in free_drift.rs).
#[test]
fn free_drift_relaxes_to_water_velocity_as_the_quadratic_drag_solution() {
    assert_pass(claim(results(), "free_drift.relaxation"));
}

/// Tolerance: the sum of the steps' final scaled residuals.
#[test]
fn free_drift_follows_the_backward_euler_recursion_within_the_residuals() {
    assert_pass(claim(results(), "free_drift.backward_euler"));
}

/// Under a wind along the channel the ice slips ahead of the current as the closed form of the
/// quadratic air-water drag balance (tolerance: the backward-Euler bound plus the residuals,
/// derived in wind_drift.rs).
#[test]
fn wind_drives_the_ice_to_the_slip_where_air_and_water_drag_balance() {
    use icepic_harness::checks::wind_drift;
    assert_pass(&wind_drift::check(Level::Test)[0]);
}

/// A planted defect from the test side: the solver is given the air drag scaled by 1.1 (the
/// steady slip 5 % larger) while the claim keeps the nominal forcing; the claim must fail, and
/// so it must for an air drag scaled by 0.9 and for no wind at all.
#[test]
fn a_perturbed_air_drag_fails_the_wind_claim() {
    use icepic_harness::check::Verdict;
    use icepic_harness::checks::wind_drift;
    let nominal = wind_drift::scene(Level::Test);
    for (what, edit) in [
        ("air drag x 1.1", (|s: &mut icepic_solver::Scene| s.drift.air_drag *= 1.1) as fn(&mut icepic_solver::Scene)),
        ("air drag x 0.9", |s| s.drift.air_drag *= 0.9),
        ("no wind", |s| s.drift.wind_speed = 0.0),
    ] {
        let mut perturbed = nominal.clone();
        edit(&mut perturbed);
        let r = wind_drift::claim(&perturbed, &nominal);
        assert_eq!(r.verdict, Verdict::Fail, "{what}: measured {:e}, bound {}", r.measured, r.expected.describe());
    }
}

fn angled() -> &'static icepic_harness::check::CheckResult {
    static R: OnceLock<CheckResult> = OnceLock::new();
    R.get_or_init(|| icepic_harness::checks::wind_angle::check(Level::Test).remove(0))
}

/// Under a wind at 30 deg to the channel the ice slips parallel to the air stress, both
/// components as the closed form, at the nodes the walls do not reach (tolerance: the
/// backward-Euler bound plus sqrt(2) times the residuals, derived in wind_angle.rs; the walls'
/// reach is required below a tenth of it).
#[test]
fn wind_at_an_angle_drives_the_ice_parallel_to_the_air_stress_in_both_components() {
    assert_pass(angled());
}

/// Planted defects from the test side that the claim along the channel cannot see: the solver
/// is given the wind rotated by 3 deg (toward and away from +y), or the air stress's y component
/// dropped (the wind along the channel at the speed whose stress is the nominal one's x
/// component, sqrt(cos 30 deg) of it), while the claim keeps the nominal wind. The angled claim
/// must fail each; the along-channel claim, given the same defect on its own scene (rotated from
/// 0 deg, or a y component it never had), passes the rotation: that is why the angled claim
/// exists.
#[test]
fn a_rotated_wind_or_a_dropped_cross_stress_fails_the_angled_claim() {
    use icepic_harness::check::Verdict;
    use icepic_harness::checks::{wind_angle, wind_drift};
    use icepic_solver::Scene;
    let nominal = wind_angle::scene(Level::Test);
    for (what, edit) in [
        ("wind rotated +3 deg", (|s: &mut Scene| s.drift.wind_direction_deg += 3.0) as fn(&mut Scene)),
        ("wind rotated -3 deg", |s| s.drift.wind_direction_deg -= 3.0),
        ("air stress's y component dropped", |s| {
            s.drift.wind_speed *= s.drift.wind_direction_deg.to_radians().cos().sqrt();
            s.drift.wind_direction_deg = 0.0;
        }),
    ] {
        let mut perturbed = nominal.clone();
        edit(&mut perturbed);
        let r = wind_angle::claim(&perturbed, &nominal);
        assert_eq!(r.verdict, Verdict::Fail, "{what}: measured {:e}, bound {}", r.measured, r.expected.describe());
    }
    let along = wind_drift::scene(Level::Test);
    let mut rotated = along.clone();
    rotated.drift.wind_direction_deg = 3.0;
    let r = wind_drift::claim(&rotated, &along);
    assert_eq!(r.verdict, Verdict::Pass, "the along-channel claim reads u only: measured {:e}", r.measured);
}
