//! Particles carried across a full-slip side wall come back at their mirror image and no ice
//! leaves through the walls (closed form in harness/src/checks/wall_reflection.rs).

mod common;

use common::{assert_pass, claim};
use icepic_harness::check::runner::Level;
use icepic_harness::check::Verdict;
use icepic_harness::checks::wall_reflection;

/// Tolerance: 8 eps (width + V dt), the roundings of the step and the reflection.
#[test]
fn a_particle_crossing_a_side_wall_is_put_back_at_its_mirror_image() {
    let r = wall_reflection::check(Level::Test);
    assert_pass(claim(&r, "wall_reflection.mirror_image"));
}

/// Exact: advection changes positions only.
#[test]
fn no_ice_leaves_through_a_side_wall() {
    let r = wall_reflection::check(Level::Test);
    assert_pass(claim(&r, "wall_reflection.ice_stays"));
}

/// A planted defect from the test side: the solver's step 1 % longer than the closed form's
/// (every particle 8 cm off its image); the claim must fail.
#[test]
fn a_step_one_percent_off_fails_the_mirror_image_claim() {
    let nominal = wall_reflection::scene(Level::Test);
    let mut perturbed = nominal.clone();
    perturbed.time.dt *= 1.01;
    perturbed.time.duration = perturbed.time.dt;
    let r = wall_reflection::claims(&perturbed, &nominal);
    let m = claim(&r, "wall_reflection.mirror_image");
    assert_eq!(m.verdict, Verdict::Fail, "measured {:e}, bound {}", m.measured, m.expected.describe());
}
