//! Check 2: mass conservation of the PIC stages.
//!
//! Over a whole run of the reduced base case with the ice starting at x = 0 (so that it leaves
//! through the open edge within a few steps and the outflow tally is exercised) and at
//! concentration 0.95 (so that the structure ridges the ice in front of it within a few steps,
//! where 0.8 takes longer than the short runs):
//! - `volume_budget`: particle volume + outflow = initial volume, every step;
//! - `grid_volume`: sum h A dx dy on the grid = particle volume, every step (Eq. A.6-A.7 with
//!   weights that sum to one);
//! - `ridging_volume`: the ridging correction changes no volume;
//! - `area_never_raised`: particle area never grows over a step (advection keeps it, outflow and
//!   ridging only remove), and the grid's removed area is never negative;
//! - `max_concentration`: concentration never exceeds 1 after the correction.
//!
//! Each reports its worst step. The tolerance is 1e-12 relative: a sum of N ~ 1e4-1e5
//! particle volumes has a round-off of about sqrt(N) eps ~ 1e-14 relative (N eps ~ 1e-11 in the
//! worst case, never approached by sums of same-signed terms of similar size).

use crate::check::runner::{self, Level};
use crate::check::{CheckResult, Expected, Rounding, Table};

const CHECK: &str = "mass_conservation";
pub const RELATIVE: f64 = 1e-12;

/// The reduced base case with the ice from x = 0.
pub fn scene(level: Level) -> icepic_solver::Scene {
    let s = runner::base_case(level);
    let s = runner::set(&s, "ice.x_min=0");
    let s = runner::set(&s, "ice.concentration=0.95");
    let duration = match level {
        Level::Test => 20.0,
        Level::Quick => 20.0,
        Level::Standard | Level::Full => 60.0,
    };
    runner::set(&s, &format!("time.duration={duration}"))
}

/// Worst value and its step.
#[derive(Debug, Clone, Copy)]
struct Worst {
    value: f64,
    step: usize,
    t: f64,
}

impl Worst {
    fn new() -> Worst {
        Worst { value: f64::NEG_INFINITY, step: 0, t: 0.0 }
    }
    fn see(&mut self, value: f64, step: usize, t: f64) {
        if value > self.value || value.is_nan() {
            *self = Worst { value, step, t };
        }
    }
}

/// What one run of the scene measured: the worst step of each budget.
struct Measured {
    budget: Worst,
    grid: Worst,
    ridging: Worst,
    concentration: Worst,
    area_growth: Worst,
    removed_negative: Worst,
    initial_area: f64,
    initial_volume: f64,
    ridged_steps: usize,
    final_outflow: f64,
    completed: bool,
    status: String,
    table: Table,
}

pub fn check(level: Level) -> Vec<CheckResult> {
    let m = measure(level);
    vec![volume_budget(&m), grid_volume(&m), ridging_volume(&m), area_never_raised(&m), max_concentration(&m)]
}

/// Run the scene and track each budget's worst step.
fn measure(level: Level) -> Measured {
    let scene = scene(level);
    let initial_area = icepic_solver::particles::Particles::initial(&scene).total_area();
    let mut area_before = initial_area;
    let mut area_growth = Worst::new();
    let mut removed_negative = Worst::new();
    let run = runner::run_observed(&scene, |_, state, rec| {
        let d = &rec.diagnostics;
        area_growth.see((d.particle_area - area_before) / initial_area, d.step, d.t);
        area_before = state.particles.total_area();
        removed_negative.see(-d.ridged_area, d.step, d.t);
    });
    let v0 = run.initial_volume;
    let mut budget = Worst::new();
    let mut grid = Worst::new();
    let mut ridging = Worst::new();
    let mut conc = Worst::new();
    let mut t = Table::new(&[
        "step",
        "t_s",
        "particles",
        "particle_volume_m3",
        "outflow_m3",
        "budget_rel",
        "grid_rel",
        "ridging_rel",
        "ridged_cells",
        "ridged_area_m2",
        "max_concentration",
    ]);
    let every = (run.diagnostics.len() / 10).max(1);
    for (n, d) in run.diagnostics.iter().enumerate() {
        let b = ((d.particle_volume + d.outflow_volume - v0) / v0).abs();
        let g =
            if d.particle_volume > 0.0 { ((d.grid_volume - d.particle_volume) / d.particle_volume).abs() } else { 0.0 };
        let r = (d.ridging_volume_change / v0).abs();
        budget.see(b, d.step, d.t);
        grid.see(g, d.step, d.t);
        ridging.see(r, d.step, d.t);
        conc.see(d.max_concentration, d.step, d.t);
        if n % every == 0 || n + 1 == run.diagnostics.len() {
            t.push(vec![
                d.step.into(),
                d.t.into(),
                d.particles.into(),
                d.particle_volume.into(),
                d.outflow_volume.into(),
                b.into(),
                g.into(),
                r.into(),
                d.ridged_cells.into(),
                d.ridged_area.into(),
                d.max_concentration.into(),
            ]);
        }
    }
    Measured {
        budget,
        grid,
        ridging,
        concentration: conc,
        area_growth,
        removed_negative,
        initial_area,
        initial_volume: v0,
        ridged_steps: run.diagnostics.iter().filter(|d| d.ridged_cells > 0).count(),
        final_outflow: run.diagnostics.last().map_or(0.0, |d| d.outflow_volume),
        completed: run.completed(),
        status: run.status(),
        table: t,
    }
}

/// What every claim carries: the evidence, its worst step, and that the run completed.
fn finish(m: &Measured, r: CheckResult, w: &Worst) -> CheckResult {
    r.with_evidence(m.table.clone())
        .metric("worst_step", w.step as f64)
        .note(format!("worst at step {} (t = {} s)", w.step, w.t))
        .require(m.completed, format!("run stopped: {}", m.status))
}

fn volume_budget(m: &Measured) -> CheckResult {
    let r = CheckResult::new(
        CHECK,
        "mass_conservation.volume_budget",
        "Particle volume + outflow = initial volume at every step.",
        "max over steps of |V_particles + V_outflow - V_0| / V_0",
        m.budget.value,
        Expected::AtMost { bound: RELATIVE },
        "1e-12 relative; round-off of the volume sums is ~1e-14",
    )
    .with_rounding(Rounding::RoundOff)
    .metric("outflow_fraction", m.final_outflow / m.initial_volume)
    .require(m.final_outflow > 0.0, "no ice left the domain: the outflow tally was not exercised");
    finish(m, r, &m.budget)
}

fn grid_volume(m: &Measured) -> CheckResult {
    let r = CheckResult::new(
        CHECK,
        "mass_conservation.grid_volume",
        "Grid volume (sum h A cell area) = particle volume at every step.",
        "max over steps of |V_grid - V_particles| / V_particles",
        m.grid.value,
        Expected::AtMost { bound: RELATIVE },
        "1e-12 relative; the particle-to-grid weights sum to one",
    )
    .with_rounding(Rounding::RoundOff);
    finish(m, r, &m.grid)
}

fn ridging_volume(m: &Measured) -> CheckResult {
    let r = CheckResult::new(
        CHECK,
        "mass_conservation.ridging_volume",
        "The ridging correction never changes the ice volume.",
        "max over steps of |volume change by ridging| / V_0",
        m.ridging.value,
        Expected::AtMost { bound: RELATIVE },
        "1e-12 relative; ridging scales areas only",
    )
    .with_rounding(Rounding::RoundOff)
    .metric("steps_with_ridging", m.ridged_steps as f64)
    .require(m.ridged_steps > 0, "no step ridged: the correction was not exercised");
    finish(m, r, &m.ridging)
}

fn area_never_raised(m: &Measured) -> CheckResult {
    let r = CheckResult::new(
        CHECK,
        "mass_conservation.area_never_raised",
        "Particle area never grows over a step, and the ridged area is never negative.",
        "max over steps of max(area growth / A_0, -ridged area / A_0)",
        m.area_growth.value.max(m.removed_negative.value / m.initial_area),
        Expected::AtMost { bound: RELATIVE },
        "ridging never raises area; 1e-12 relative for the round-off of the area sums",
    )
    .with_rounding(Rounding::RoundOff);
    finish(m, r, &m.area_growth)
}

fn max_concentration(m: &Measured) -> CheckResult {
    let r = CheckResult::new(
        CHECK,
        "mass_conservation.max_concentration",
        "Concentration never exceeds 1 after the ridging correction.",
        "max over steps and cells of the concentration after ridging",
        m.concentration.value,
        Expected::AtMost { bound: 1.0 },
        "exact: the correction assigns 1.0 to every cell above 1",
    )
    .with_rounding(Rounding::RoundOff);
    finish(m, r, &m.concentration)
}
