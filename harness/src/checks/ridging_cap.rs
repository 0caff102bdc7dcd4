//! The ridging correction (App. A, [`icepic_solver::ridging`]) in closed form at the run
//! level: where the particles map to a concentration A > 1, it sets A = 1 and raises the
//! thickness so that h A, the cell's volume per unit area, is kept, and shrinks every particle's
//! area by the weighted mean of its cells' factors 1/A (its volume kept).
//!
//! Set-up: the free-drift channel ([`super::free_drift::scene`]: 400 m x 100 m, no structure,
//! ice of h0 = 1 m at A0 = 0.8 wall to wall and end to end, a 2 x 2 lattice a cell, whose mapped
//! concentration is uniform and stays so as the lattice moves). Before the first step the claim
//! scales every particle's area by k = 1.5, its volume unchanged: the cells then map to A = k A0
//! = 1.2 at thickness h0 / k. The step's ridging stage (after the advection by the current,
//! 0.5 m) must give, in every cell of the middle half in x (the ends lose ice) and for every
//! particle there,
//!   A = 1,   h A = h0 A0 = 0.8 m,   a = a_0 k / (k A0) = a_0 / A0,
//! a_0 the particle's area at t = 0 (the tent weights sum to one over the four cells around a
//! particle, all at 1/(k A0)).
//!
//! Claim `volume_kept`: the largest of |A - 1|, |h A / (h0 A0) - 1| and |a / (a_0 / A0) - 1|
//! within 16 eps (the mapping sums a few tent-weighted terms a cell, the correction multiplies
//! twice, each rounding at most eps relative). The ridging must act (ridged cells > 0).
//!
//! A ridging threshold below 1 has no scene key: the correction caps at 1.
//!
//! The solver runs `solver_scene`, the closed form uses `nominal`: the same scene, except in a
//! planted-defect test, which gives the solver ice 1 % thicker and must see the claim fail.

use icepic_solver::{Scene, Simulation};

use crate::check::runner::Level;
use crate::check::{CheckResult, Expected, Rounding, Table};

const CHECK: &str = "ridging";
/// The factor on every particle's area before the first step.
pub const AREA_FACTOR: f64 = 1.5;
const ROUND_OFF: f64 = 16.0 * f64::EPSILON;

/// The free-drift channel, one step.
pub fn scene(level: Level) -> Scene {
    let mut s = super::free_drift::scene(level);
    s.time.duration = s.time.dt;
    s
}

pub fn check(level: Level) -> Vec<CheckResult> {
    let s = scene(level);
    vec![claim(&s, &s)]
}

/// The claim for one step of `solver_scene` against the closed form of `nominal`.
pub fn claim(solver_scene: &Scene, nominal: &Scene) -> CheckResult {
    let (h0, a0) = (nominal.ice.thickness, nominal.ice.concentration);
    let mut t = Table::new(&["quantity", "worst", "closed_form"]);
    let (mut worst_a, mut worst_ha, mut worst_area, mut ridged) = (f64::NAN, f64::NAN, f64::NAN, 0usize);
    let mut error = None;
    match Simulation::new(solver_scene) {
        Err(e) => error = Some(e.to_string()),
        Ok((mut sim, mut state)) => {
            let start_area = state.particles.area.clone();
            state.particles.area.iter_mut().for_each(|a| *a *= AREA_FACTOR);
            match sim.step(&mut state) {
                Err(e) => error = Some(e.to_string()),
                Ok(rec) => {
                    ridged = rec.diagnostics.ridged_cells;
                    let g = *sim.grid();
                    let (x0, x1) = (0.25 * g.length(), 0.75 * g.length());
                    let f = sim.ice();
                    let (mut wa, mut wha, mut warea) = (0.0f64, 0.0f64, 0.0f64);
                    for i in g.nx / 4..3 * g.nx / 4 {
                        for j in 0..g.ny {
                            let c = g.cell(i, j);
                            let (a, h) = (f.concentration[c], f.thickness[c]);
                            wa = wa.max((a - 1.0).abs());
                            wha = wha.max((h * a / (h0 * a0) - 1.0).abs());
                        }
                    }
                    let p = &state.particles;
                    if p.len() == start_area.len() {
                        for ((x, a), a_start) in p.x.iter().zip(&p.area).zip(&start_area) {
                            if (x0..=x1).contains(x) {
                                warea = warea.max((a / (a_start / a0) - 1.0).abs());
                            }
                        }
                    } else {
                        error = Some(format!("{} particles left the channel", start_area.len() - p.len()));
                    }
                    (worst_a, worst_ha, worst_area) = (wa, wha, warea);
                }
            }
        }
    }
    t.push(vec!["|A - 1|".into(), worst_a.into(), 0.0.into()]);
    t.push(vec!["|h A / (h0 A0) - 1|".into(), worst_ha.into(), (h0 * a0).into()]);
    t.push(vec!["|a / (a0 / A0) - 1|".into(), worst_area.into(), (1.0 / a0).into()]);
    CheckResult::new(
        CHECK,
        "ridging.volume_kept",
        "Where the particles map to A = 1.2 > 1, ridging sets A = 1 with h A kept and every particle's area divided by A.",
        "max over the middle cells and particles of |A - 1|, |h A/(h0 A0) - 1|, |a/(a0/A0) - 1|",
        worst_a.max(worst_ha).max(worst_area),
        Expected::AtMost { bound: ROUND_OFF },
        "16 eps: a few tent-weighted terms a cell and two products, each rounding at most eps relative",
    )
    .with_evidence(t)
    .with_rounding(Rounding::RoundOff)
    .metric("ridged_cells", ridged as f64)
    .require(error.is_none(), format!("run stopped: {}", error.clone().unwrap_or_default()))
    .require(ridged > 0, "no cell ridged: the scene does not test the correction")
}
