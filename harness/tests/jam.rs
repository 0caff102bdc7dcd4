//! The one-dimensional jam against its exact solution (harness/src/checks/jam.rs): the run at 20 m
//! cells, 20 particles per cell, dt = 1 s, 50 s, compared over 10-50 s.

use icepic_harness::checks::jam::{compare, JamComparison, JamParameters, JamResolution};

fn run(overrides: &[&str]) -> JamComparison {
    let r = JamResolution { cell_size: 20.0, particles_per_cell: 20.0, dt: 1.0, duration: 50.0 };
    let c = compare(&JamParameters::paper(), &r, overrides, (10.0, 50.0)).unwrap();
    assert!(c.error.is_none(), "{:?}", c.error);
    c
}

#[test]
fn jam_wall_force_and_concentration_match_the_model_jam_with_shock_viscosity() {
    let c = run(&[]);
    // Measured -1.1 % (20 m), +0.6 % (10 m), +0.4 % (5 m): 3 % leaves room for the particle
    // arrangement without admitting the 9 % deficit of the scheme without shock viscosity.
    assert!(c.force_error().abs() <= 0.03, "mean force {:.4e} N vs model {:.4e} N", c.mean_force, c.mean_model_force);
    // Arrested ice: measured 0.8775 against the model's mean 0.8795; without shock viscosity
    // 0.8946. 0.008 is between the two.
    assert!(
        (c.jam_concentration - c.model_jam_concentration).abs() <= 0.008,
        "jam concentration {:.4} vs model {:.4}",
        c.jam_concentration,
        c.model_jam_concentration
    );
    // Ringing (std of computed minus exact force over the window, relative): measured 5.9 %
    // at 20 m (17.0 % without shock viscosity).
    assert!(c.ringing <= 0.08, "ringing {:.3}", c.ringing);
}

#[test]
fn jam_without_shock_viscosity_over_compacts_and_falls_short() {
    // The finding the shock viscosity fixes: the paper's scheme stops each node by the yield
    // stress of one cell, which compacts it past the jump conditions (module docs of
    // solver/src/shock_viscosity.rs). Measured at 20 m: A 0.8946 (the model's mean 0.8795),
    // force -9.2 %, ringing 17.0 %.
    let c = run(&["solver.shock_viscosity=0"]);
    assert!(c.jam_concentration - c.model_jam_concentration >= 0.015, "A {:.4}", c.jam_concentration);
    assert!(c.force_error() <= -0.05, "force error {:.3}", c.force_error());
    assert!(c.ringing >= 0.10, "ringing {:.3}", c.ringing);
}

#[test]
fn jam_claims_of_icepic_verify_pass_at_the_test_level_and_fail_only_where_known() {
    use icepic_harness::check::known_failures::audit;
    use icepic_harness::check::runner::Level;
    use icepic_harness::checks::jam_verification;
    let results = jam_verification::check(Level::Test);
    // The paper's set on 20 m cells: wall force, arrested concentration, front speed.
    assert_eq!(results.len(), 3, "{results:?}");
    if let Err(problems) = audit(&results, Level::Test) {
        panic!("{}", problems.join("\n"));
    }
}

#[test]
fn carrying_momentum_on_the_particles_closes_the_loose_ice_gap() {
    // Loose ice (A0 0.7) on 10 m cells: the grid-side momentum advection loses the momentum of
    // the ice arriving behind the front, the particle transport (FLIP, solver/src/
    // particle_momentum.rs) keeps it. Measured -3.2 % and -1.1 % of the model's jam; the
    // bounds are the claim's 2 % for the particle form and a 2.5 % deficit for the grid-side
    // one (the finding this test keeps in view; the area balance is right in both).
    let p = JamParameters { concentration: 0.7, ..JamParameters::paper() };
    let r = JamResolution { cell_size: 10.0, particles_per_cell: 20.0, dt: 1.0, duration: 50.0 };
    let window = (10.0, 50.0);
    let grid_side = compare(&p, &r, &["time.adaptive=true"], window).unwrap();
    let carried = compare(&p, &r, &["time.adaptive=true", "solver.momentum_transport=\"particles\""], window).unwrap();
    assert!(grid_side.error.is_none() && carried.error.is_none());
    assert!(grid_side.force_error() <= -0.025, "grid-side: {:+.4}", grid_side.force_error());
    assert!(carried.force_error().abs() <= 0.02, "particles: {:+.4}", carried.force_error());
    for c in [&grid_side, &carried] {
        assert!((c.jam_concentration - c.model_jam_concentration).abs() <= 0.005, "A {:.4}", c.jam_concentration);
    }
}
