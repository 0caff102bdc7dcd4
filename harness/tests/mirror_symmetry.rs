//! Mirror symmetry at test size: a scene mirrored about the centre line gives the same Fx and
//! the opposite Fy.

mod common;

use common::{assert_pass, assert_reported};
use icepic_harness::check::runner::Level;
use icepic_harness::checks::mirror_symmetry;

#[test]
fn mirrored_scene_is_the_mirror_image() {
    let a = mirror_symmetry::scene(Level::Test, 200.0);
    let b = mirror_symmetry::mirrored(&a);
    assert_eq!(b.structures()[0].center, [a.structures()[0].center[0], 300.0]);
    assert_eq!(mirror_symmetry::mirrored(&b), a, "mirroring twice is the identity");
}

/// Tolerance 1e-6 of the peak Fx: round-off amplified by the systems' condition (~1e8).
#[test]
fn mirrored_scene_gives_same_fx_and_opposite_fy() {
    let r = mirror_symmetry::check(Level::Test);
    assert_reported(&r[0], 1);
    assert_pass(&r[0]);
}
