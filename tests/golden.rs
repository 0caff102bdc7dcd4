//! Every golden file in `golden/` is checked against a fresh run of its scene, one test per
//! golden, with the same report as `icepic golden check`; and a table of their peak forces is an
//! insta snapshot, so that a refresh that moves a headline number shows up in review.
//!
//! After `icepic golden refresh`, update the snapshot with
//! `INSTA_UPDATE=always cargo test --test golden` (CI=true never writes it: a mismatch fails).

use icepic_harness::regression::golden::{self, GoldenSet};

fn set() -> GoldenSet {
    GoldenSet::new(concat!(env!("CARGO_MANIFEST_DIR"), "/golden"))
}

fn check(name: &str) {
    let c = golden::check(&set(), name, &[]).unwrap_or_else(|e| panic!("{e}"));
    println!("{c}");
    assert!(c.passed(), "\n{c}");
}

macro_rules! golden_tests {
    ($($name:ident),* $(,)?) => {
        /// Each golden file matches a fresh run of its scene within the tolerances it stores.
        mod fresh_run_matches_golden {
            $( #[test] fn $name() { super::check(stringify!($name)); } )*
        }
        const LISTED: &[&str] = &[$(stringify!($name)),*];
    };
}

golden_tests!(
    circle,
    circle_10m,
    circle_long,
    dense_fast,
    diamond,
    floe_length,
    kulluk,
    no_shock_viscosity,
    octagon,
    offcentre_10m,
    particle_momentum,
    pressure_step,
    relaxation_time,
    rotated_square,
    square,
    two_structures,
    wind,
    wind_angle,
    zhang_hibler
);

#[test]
fn every_golden_scene_has_a_test_and_a_readable_file() {
    let names = set().names().unwrap();
    let mut listed: Vec<String> = LISTED.iter().map(|s| s.to_string()).collect();
    listed.sort();
    assert_eq!(names, listed, "add new golden scenes to golden_tests! above");
    for name in &names {
        set().read_golden(name).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn peak_forces_of_the_golden_set() {
    let s = set();
    let goldens: Vec<_> = s.names().unwrap().into_iter().map(|n| (n.clone(), s.read_golden(&n).unwrap())).collect();
    let table = golden::peak_table(&goldens).unwrap();
    insta::assert_snapshot!(table);
}
