//! Full slip at the side walls for the particles (section 2.3, [`icepic_solver::particle_advection`]):
//! a particle carried across the wall y = 0 or y = width is put back at its mirror image, x
//! unchanged, and no ice leaves through a wall.
//!
//! Set-up: the free-drift channel ([`super::free_drift::scene`]: 400 m x 100 m, no structure,
//! negligible pressure) at concentration 0.5 with 8 particles per cell at concentration 1 (a 2
//! x 2 lattice a cell, the first row 5 m from each wall). The claim builds the simulation and
//! sets a uniform cross-channel velocity v = +-V at every node, the walls' included, and u = 0,
//! before the first step, whose first stage advects the particles with that field. With
//! V dt = 8 m the rows 5 m from the wall the ice moves toward cross it. On a uniform field the
//! midpoint rule moves every particle by V dt exactly (the bilinear weights sum to one), so the
//! closed form of the step is
//!   x1 = x0,   y1 = |y0 + V dt| at y = 0,   y1 = 2 width - (y0 + V dt) at y = width,
//! and the particles' number, total area and total volume are those of t = 0 (the ice
//! concentration stays below 1 beside the wall, where the reflected rows double it, so the
//! ridging correction does not act: the claim requires no ridged cell).
//!
//! Claims, both walls (one run toward each):
//! - `mirror_image`: max over particles of |x1 - x0| + |y1 - y1_exact| within 8 eps (width +
//!   V dt): the weights' sum is one to a few eps, and the position's addition and its reflection
//!   round once each, at the size of the width.
//! - `ice_stays`: |N1 - N0| / N0 + |sum a1 - sum a0| / sum a0 + |sum V1 - sum V0| / sum V0 = 0:
//!   advection moves the particles and changes nothing else; only the open ends x = 0 and x =
//!   length remove any, and u = 0 takes none there.
//!
//! The solver runs `solver_scene`, the closed form uses `nominal`: the same scene, except in a
//! planted-defect test, which gives the solver a step 1 % longer and must see `mirror_image`
//! fail.

use icepic_solver::{Scene, Simulation};

use crate::check::runner::Level;
use crate::check::{CheckResult, Expected, Rounding, Table};

const CHECK: &str = "wall_reflection";

/// The cross-channel speed (m/s): V dt = 8 m at dt = 1 s.
pub const CROSS_SPEED: f64 = 8.0;

/// The free-drift channel at concentration 0.5, 8 particles per cell, one step.
pub fn scene(level: Level) -> Scene {
    let mut s = super::free_drift::scene(level);
    s.ice.concentration = 0.5;
    s.ice.particles_per_cell = 8.0;
    s.time.duration = s.time.dt;
    if let Err(e) = s.validate() {
        panic!("harness scene: {e}");
    }
    s
}

/// One run's step, toward one wall.
struct Moved {
    wall: &'static str,
    worst: f64,
    reflected: usize,
    particles: usize,
    /// The relative change in number, area and volume.
    change: f64,
    ridged: usize,
    error: Option<String>,
}

/// One step of `solver_scene` with the cross velocity `v` against the closed form of `nominal`.
fn step_toward(solver_scene: &Scene, nominal: &Scene, v: f64, wall: &'static str) -> Moved {
    let mut m = Moved { wall, worst: f64::NAN, reflected: 0, particles: 0, change: f64::NAN, ridged: 0, error: None };
    let (mut sim, mut state) = match Simulation::new(solver_scene) {
        Ok(x) => x,
        Err(e) => {
            m.error = Some(e.to_string());
            return m;
        }
    };
    state.u.iter_mut().for_each(|u| *u = 0.0);
    state.v.iter_mut().for_each(|x| *x = v);
    let before = state.particles.clone();
    let width = nominal.domain.width;
    let shift = v * nominal.time.dt;
    match sim.step(&mut state) {
        Err(e) => m.error = Some(e.to_string()),
        Ok(rec) => m.ridged = rec.diagnostics.ridged_cells,
    }
    let after = &state.particles;
    m.particles = before.len();
    let relative = |a: f64, b: f64| (a - b).abs() / b;
    m.change = relative(after.len() as f64, before.len() as f64)
        + relative(after.total_area(), before.total_area())
        + relative(after.total_volume(), before.total_volume());
    if after.len() != before.len() {
        return m;
    }
    let mut worst = 0.0f64;
    for k in 0..before.len() {
        let y = before.y[k] + shift;
        let exact = if y < 0.0 {
            -y
        } else if y > width {
            2.0 * width - y
        } else {
            y
        };
        m.reflected += usize::from(exact != y);
        worst = worst.max((after.x[k] - before.x[k]).abs() + (after.y[k] - exact).abs());
    }
    m.worst = worst;
    m
}

pub fn check(level: Level) -> Vec<CheckResult> {
    let s = scene(level);
    claims(&s, &s)
}

/// The claims of runs of `solver_scene` against the closed form of `nominal`.
pub fn claims(solver_scene: &Scene, nominal: &Scene) -> Vec<CheckResult> {
    let runs = [
        step_toward(solver_scene, nominal, -CROSS_SPEED, "y = 0"),
        step_toward(solver_scene, nominal, CROSS_SPEED, "y = width"),
    ];
    let mut t =
        Table::new(&["wall", "particles", "reflected", "max_position_error_m", "relative_change", "ridged_cells"]);
    for m in &runs {
        t.push(vec![
            m.wall.into(),
            m.particles.into(),
            m.reflected.into(),
            m.worst.into(),
            m.change.into(),
            m.ridged.into(),
        ]);
    }
    let worst = runs.iter().map(|m| m.worst).fold(0.0, |a: f64, b| if b.is_nan() { f64::NAN } else { a.max(b) });
    let change = runs.iter().map(|m| m.change).fold(0.0, |a: f64, b| if b.is_nan() { f64::NAN } else { a.max(b) });
    let bound = 8.0 * f64::EPSILON * (nominal.domain.width + CROSS_SPEED * nominal.time.dt);
    let sound = |r: CheckResult| {
        let errors: Vec<String> = runs.iter().filter_map(|m| m.error.clone()).collect();
        let ridged: usize = runs.iter().map(|m| m.ridged).sum();
        r.require(errors.is_empty(), format!("run stopped: {}", errors.join("; "))).require(
            ridged == 0,
            format!("{ridged} ridged cell(s): the ridging correction changed the particles' areas"),
        )
    };
    let reflected = runs.iter().all(|m| m.reflected > 0);
    vec![
        sound(
            CheckResult::new(
                CHECK,
                "wall_reflection.mirror_image",
                "A particle carried across a full-slip side wall is put back at its mirror image in the wall, x unchanged, at either wall.",
                "max over particles and both walls of |x1 - x0| + |y1 - y1_exact| (m)",
                worst,
                Expected::AtMost { bound },
                "8 eps (width + V dt): on a uniform field every particle moves by V dt to a few eps; the addition and the reflection round once each",
            )
            .with_evidence(t.clone())
            .with_rounding(Rounding::RoundOff)
            .metric("shift_m", CROSS_SPEED * nominal.time.dt)
            .require(reflected, "no particle crossed a wall: the scene does not test the reflection"),
        ),
        sound(
            CheckResult::new(
                CHECK,
                "wall_reflection.ice_stays",
                "No ice leaves through a side wall: a step that carries particles across both walls keeps their number, total area and total volume.",
                "max over both walls of the relative change in number + area + volume",
                change,
                Expected::AtMost { bound: 0.0 },
                "exact: advection changes positions only, the walls remove nothing, and u = 0 takes no particle through the open ends",
            )
            .with_evidence(t)
            .with_rounding(Rounding::RoundOff),
        ),
    ]
}
