//! Properties of random valid small scenes, checked after every step:
//! - every field is finite (node velocities, pressure, viscosity, particles, force);
//! - ice volume is conserved: |particle volume + outflow - initial| <= 1e-12 initial;
//! - the grid concentration after ridging is <= 1;
//!
//! and mirror symmetry: the scene mirrored about the channel's centre line y = width/2 gives the
//! same Fx and the opposite Fy at every step.
//!
//! Each scene runs as `icepic run` runs it, through the step controller
//! (`solver/src/step_control.rs`, adaptive by default): a drawn dt whose solve fails is retried
//! halved, as it would be for a user. (Stepping with a fixed dt let a random scene stop on a
//! 5 s step that diverged, a failure of the draw, not of the solver: a diamond, 15 x 7 cells,
//! h = 0.1 m, A = 0.943, 1.54 m/s, phi = 40.5 deg, 2 particles per cell, diverged at step 2.)
//!
//! Scenes: 10 x 6 to 20 x 10 cells of 10 m, any shape, 3-15 steps, 2-8 particles per cell.
//! PROPTEST_CASES (default 256) sets the number of scenes per property; failing cases are
//! persisted in `properties.proptest-regressions` beside this file and replayed first.

use icepic_solver::scene::{Shape, Structure, Structures};
use icepic_solver::step_control::StepControl;
use icepic_solver::{Scene, Simulation};
use proptest::prelude::*;

/// Relative volume error allowed after a step: particle volumes never change, so only the
/// summation order differs (~N x 1.1e-16 for N <= 2000 particles here, i.e. < 1e-12).
const VOLUME_TOLERANCE: f64 = 1e-12;

const CELL: f64 = 10.0;

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(256);
    ProptestConfig { cases, ..ProptestConfig::default() }
}

/// Fractions in [0, 1] become positions; every length is a whole number of metres so that
/// mirrored coordinates (width - y) are exact in floating point.
#[derive(Debug, Clone)]
struct Draw {
    nx: usize,
    ny: usize,
    shape: Shape,
    size: f64,
    at: (f64, f64),
    ice_x: (f64, f64),
    ice_y: Option<(f64, f64)>,
    thickness: f64,
    concentration: f64,
    phi: f64,
    speed: f64,
    dt: f64,
    steps: usize,
    particles_per_cell: f64,
}

fn draw() -> impl Strategy<Value = Draw> {
    let grid = (10usize..=20, 6usize..=10);
    let structure = (prop::sample::select(Shape::ALL.to_vec()), 0.0..1.0f64, (0.0..1.0f64, 0.0..1.0f64));
    let ice = ((0.0..1.0f64, 0.0..1.0f64), prop::option::of((0.0..1.0f64, 0.0..1.0f64)));
    let physics = (0.1..4.0f64, 0.3..=1.0f64, 20.0..50.0f64, 0.0..2.0f64);
    let time = (prop::sample::select(vec![0.25, 0.5, 1.0, 2.0, 5.0]), 3usize..=15, 2.0..8.0f64);
    (grid, structure, ice, physics, time).prop_map(
        |((nx, ny), (shape, size, at), (ice_x, ice_y), (thickness, concentration, phi, speed), (dt, steps, ppc))| {
            Draw {
                nx,
                ny,
                shape,
                size,
                at,
                ice_x,
                ice_y,
                thickness,
                concentration,
                phi,
                speed,
                dt,
                steps,
                particles_per_cell: ppc,
            }
        },
    )
}

impl Draw {
    fn scene(&self) -> Scene {
        let (length, width) = (self.nx as f64 * CELL, self.ny as f64 * CELL);
        let mut scene = Scene::default();
        scene.domain.length = length;
        scene.domain.width = width;
        scene.domain.cell_size = CELL;
        // Width from 2 cells (always covers a node) to 60 % of the narrower side, whole metres.
        let max = 0.6 * length.min(width);
        let w = (2.0 * CELL + self.size * (max - 2.0 * CELL)).round();
        let probe = Structure { shape: self.shape, width: w, center: [0.0, 0.0] };
        let half = icepic_solver::structure::half_extent(&probe);
        let place = |f: f64, h: f64, extent: f64| (h.ceil() + f * (extent - 2.0 * h.ceil())).round();
        let center = [place(self.at.0, half[0], length), place(self.at.1, half[1], width)];
        scene.structure = Structures::One(Structure { center, ..probe });
        let span = |(a, b): (f64, f64), extent: f64| {
            let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
            ((lo * extent).round(), (hi * extent).round())
        };
        (scene.ice.x_min, scene.ice.x_max) = span(self.ice_x, length);
        if let Some(y) = self.ice_y {
            let (y0, y1) = span(y, width);
            (scene.ice.y_min, scene.ice.y_max) = (Some(y0), Some(y1));
        }
        scene.ice.thickness = self.thickness;
        scene.ice.concentration = self.concentration;
        scene.ice.particles_per_cell = self.particles_per_cell;
        scene.rheology.friction_angle_deg = self.phi;
        scene.drift.speed = self.speed;
        scene.time.dt = self.dt;
        scene.time.duration = self.dt * self.steps as f64;
        scene.validate().unwrap_or_else(|e| panic!("generated an invalid scene ({e}): {self:?}"));
        scene
    }
}

/// The scene mirrored about y = width/2.
fn mirrored(scene: &Scene) -> Scene {
    let w = scene.domain.width;
    let mut m = scene.clone();
    if let Structures::One(s) = &mut m.structure {
        s.center[1] = w - s.center[1];
    }
    let (y0, y1) = scene.ice_y_range();
    (m.ice.y_min, m.ice.y_max) = (Some(w - y1), Some(w - y0));
    m
}

/// One accepted step: its forces, its dt and whether its nonlinear loop converged.
#[derive(Debug, Clone, Copy)]
struct Step {
    fx: f64,
    fy: f64,
    dt: f64,
    converged: bool,
}

/// Every accepted step of the scene's run, after checking the per-step invariants.
fn run_checked(scene: &Scene) -> Result<Vec<Step>, TestCaseError> {
    let (mut sim, mut state) = Simulation::new(scene).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let initial = state.initial_volume;
    let mut control = StepControl::new(scene);
    let mut steps = Vec::new();
    while !control.done(&state) {
        let rec = control.advance(&mut sim, &mut state).map_err(|e| TestCaseError::fail(format!("run error: {e}")))?;
        let d = &rec.diagnostics;
        let f = &rec.force;
        // Convergence is not asserted here: a step that fails even at time.dt_min but ends below
        // the divergence bound is kept and counted in Summary::unconverged_solves (the
        // decompression stall of solver/src/step_control.rs).
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        let p = &state.particles;
        prop_assert!(finite(&state.u) && finite(&state.v), "velocity at step {}", d.step);
        prop_assert!(finite(&state.pressure) && finite(sim.eta()), "pressure or eta at step {}", d.step);
        prop_assert!(
            finite(&p.x) && finite(&p.y) && finite(&p.area) && finite(&p.volume),
            "particles at step {}",
            d.step
        );
        prop_assert!(finite(&[f.fx, f.fy, f.fx_line, f.fy_line, f.max_stress]), "force at step {}: {f:?}", d.step);
        let drift = (d.particle_volume + d.outflow_volume - initial).abs();
        prop_assert!(drift <= VOLUME_TOLERANCE * initial, "volume drift {drift:e} of {initial:e} at step {}", d.step);
        prop_assert!(d.max_concentration <= 1.0, "concentration {} at step {}", d.max_concentration, d.step);
        steps.push(Step { fx: f.fx, fy: f.fy, dt: d.dt, converged: d.momentum.converged });
    }
    Ok(steps)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn every_step_is_finite_conserves_volume_and_caps_concentration(d in draw()) {
        run_checked(&d.scene())?;
    }

    /// A scene mirrored about the centre line gives the same Fx and the opposite Fy, with the
    /// default settings (the nonlinear loop iterates to its tolerance).
    #[test]
    fn mirroring_the_scene_flips_fy_and_keeps_fx_with_the_converged_loop(d in draw()) {
        let mut scene = d.scene();
        scene.solver.pseudo_tolerance = MIRROR_PSEUDO_TOLERANCE;
        assert_mirror_symmetric(&scene, MIRROR_TOLERANCE_CONVERGED)?;
    }
}

/// Relative to the force scale (see `assert_mirror_symmetric`). The mirrored mask and ice
/// rectangle are exact (whole-metre coordinates); the particle lattice and the elimination order
/// of the direct solves differ by round-off, and each run is solved to
/// [`MIRROR_PSEUDO_TOLERANCE`], so the two differ by the round-off of the converged solution:
/// 1e-6. The comparison covers the steps up to the first one whose loop did not reach that
/// tolerance in either run: from there the two runs are two different approximations, apart
/// by what the loops left (a thick-ice, 1.7 m/s, dt = 5 s scene, seed kept in
/// properties.proptest-regressions, stalls at 2e-6 to 1e-5 m/s from step 2 on, and its runs
/// drift apart to 1.3e-5 of the force scale by step 15, while its converged step 1 agrees to
/// all 16 digits). Measured over 262 random scenes (the regressions and 256 new ones): 2091 of
/// 2353 steps compared; 36 scenes cut short, 20 of them (thick ice or dt = 5 s) from step 1.
const MIRROR_TOLERANCE_CONVERGED: f64 = 1e-6;

/// The mirror claim is about the discrete equations, so both runs are solved far below the
/// default `solver.pseudo_tolerance` (1e-5 m/s): at the default the two loops stop at different
/// points within it, and a random scene (the seed kept in properties.proptest-regressions:
/// thick ice, dt = 5 s) differed by 1.9e-5 of the force scale at step 9; at 1e-9 m/s it agrees
/// within 1e-6.
const MIRROR_PSEUDO_TOLERANCE: f64 = 1e-9;

/// Run the scene and its mirror image and compare the forces of every step.
fn assert_mirror_symmetric(scene: &Scene, tolerance: f64) -> Result<(), TestCaseError> {
    let a = run_checked(scene)?;
    let b = run_checked(&mirrored(scene))?;
    // Scale: the force of full-strength ice (P* h) on the structure's width, the unit of the
    // nodal forces whose sum is the reaction (the net can be a small difference of them), or
    // the largest force component of the run if that is larger.
    let s = &scene.structures()[0];
    let strength = scene.rheology.p_star * scene.ice.thickness * s.width;
    let scale = a.iter().flat_map(|s| [s.fx.abs(), s.fy.abs()]).fold(strength, f64::max);
    // The same step in both runs: the controller chose the same dt (a retry in one run and not
    // the other would compare different times) and both loops converged.
    let comparable = a.iter().zip(&b).take_while(|(p, q)| p.converged && q.converged && p.dt == q.dt);
    for (k, (p, q)) in comparable.enumerate() {
        let (fx, fy, gx, gy) = (p.fx, p.fy, q.fx, q.fy);
        prop_assert!((fx - gx).abs() <= tolerance * scale, "step {}: Fx {fx:e} vs {gx:e} (scale {scale:e})", k + 1);
        prop_assert!((fy + gy).abs() <= tolerance * scale, "step {}: Fy {fy:e} vs {gy:e} (scale {scale:e})", k + 1);
    }
    Ok(())
}
