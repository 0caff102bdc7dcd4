//! Check 4: convergence of the force under refinement of the grid, the time step and the
//! particles per cell, by the GCI procedure of Celik et al. (2008) ([`crate::check::gci`]).
//!
//! The scene is a reduced channel (so that 5 m and 2.5 m cells stay affordable): 600 m x 240 m,
//! a square structure 80 m wide centred at (160, 120) m, ice (h = 1 m, A = 0.8, V = 0.5 m/s, the
//! paper's rheology) from the structure's upstream face x = 200 m to the upstream end. A square
//! whose faces lie on nodes of the coarsest grid (40 m) has the same discrete outline on every
//! grid, so refinement changes the discretisation and not the geometry (a circle's staircase
//! would change with the grid).
//!
//! The runs last [`DURATION`] = 100 s at every level, so that the quantities are those of the
//! loaded phase and not of the impact. The ice starts in contact with the structure at full
//! speed: the first ~20 s are an impact transient whose spike depends on the grid, then the
//! ice packs against the structure and the force holds until ~110 s, when the pack starts to
//! clear around the structure. The window of
//! both quantities is that loaded phase, t in [T/2, T] = [50, 100] s: its mean
//! (`plateau_mean_fx`) and its largest value (`loaded_peak_fx`). Shorter runs measured the
//! impact (at 8-10 s) or the end of the transient (at 40 s).
//!
//! Studies (everything physical fixed in each):
//! - grid: cells 40, 20, 10 m at `Test`/`Quick` (what `cargo test` affords), 20, 10, 5 m at
//!   `Standard` (`icepic verify`), plus 2.5 m at `Full`; dt = 1 s on every grid, not refined
//!   with dx: the time-step study below measures the temporal error on the finest standard grid,
//!   where it is largest (the error of a fixed step grows under refinement); 30 particles per
//!   cell at concentration 1 on every grid (the paper's "approximately 30", section 3), enough
//!   that the particles' error stays small on every grid (at 8 per cell, the earlier choice, it
//!   grew under refinement and was read as part of the grid's);
//! - time step: dt = 1, 0.5, 0.25 s (halved twice) on 20 m cells at `Test`/`Quick` and on 5 m
//!   at `Standard`/`Full` ([`dt_study_cell`]; on 10 m the three loaded peaks agree closely but
//!   their differences do not shrink, which the procedure calls divergent; on 5 m they converge);
//! - particles per cell: 60, 30, 13 on the finest grid of the level's grid study (10 m at
//!   `Test`/`Quick`, 5 m at `Standard`, 2.5 m at `Full`), with h = ppc^(-1/2) (the particle
//!   spacing in cell sizes); 13 and 30 are not squares (at A = 0.8, 10.4 and 24 a cell), so the
//!   placement's per-cell pattern is exercised as well;
//! - grid, viscoplastic: the grid study with `rheology.relaxation_time` = 40 s
//!   ([`RELAXATION_TIME`]), the regularisation that gives the paper's rate-independent law a
//!   rate and so a length scale (Needleman 1988). The paper's law is not grid-converged in the
//!   loaded phase (its mean falls with every halving, with no asymptotic range: a known
//!   failure, the signature of the localisation of a non-associated pressure-dependent law,
//!   Rudnicki & Rice 1975); at tau = 40 s the mean converges, at a force well above the paper's
//!   law's. Both are reported, the default stays the paper's (the measurements: the book's
//!   verification checks, the known failures).
//!
//! A claim passes when the finest three runs converge monotonically with GCI_fine <= 5 %, or
//! oscillate within a band whose range (times Celik's 1.25) is <= 5 %, and every run completed
//! with every step converged. A divergent triple fails. The 5 % is below the 6 % gaps between
//! neighbouring shapes in the paper's Table 1 (circle 0.424 vs octagon 0.452 and diamond 0.399
//! MN), so a grid uncertainty within it keeps the shape ranking resolved.

use icepic_solver::scene::{Shape, Structure, Structures};
use icepic_solver::Scene;

use crate::check::gci::{gci, Convergence, Gci};
use crate::check::runner::{self, Level, Run};
use crate::check::{CheckResult, Expected, Table};
use crate::force_metrics;

const CHECK: &str = "grid_convergence";
pub const GCI_BOUND: f64 = 0.05;

/// Simulated time of every run of the check (s): the loaded phase [T/2, T] = [50, 100] s (see
/// the module docs).
pub const DURATION: f64 = 100.0;

/// The reduced channel at 20 m cells, dt = 1 s, 30 particles per cell, [`DURATION`] at every level.
pub fn scene(_level: Level) -> Scene {
    runner::scene_with(|s| {
        s.domain.length = 600.0;
        s.domain.width = 240.0;
        s.domain.cell_size = 20.0;
        s.structure = Structures::One(Structure { shape: Shape::Square, width: 80.0, center: [160.0, 120.0] });
        s.ice.x_min = 200.0;
        s.ice.x_max = 600.0;
        s.ice.particles_per_cell = 30.0;
        s.time.duration = DURATION;
    })
}

/// A refinement study: one run per step size, fine to coarse.
#[derive(Debug, Clone)]
pub struct Study {
    pub name: &'static str,
    /// What h means for this study.
    pub step_name: &'static str,
    pub h: Vec<f64>,
    pub runs: Vec<Run>,
}

/// The grid study's cells at a level, finest first.
fn cells(level: Level) -> &'static [f64] {
    match level {
        Level::Test | Level::Quick => &[10.0, 20.0, 40.0],
        Level::Standard => &[5.0, 10.0, 20.0],
        Level::Full => &[2.5, 5.0, 10.0, 20.0],
    }
}

pub fn grid_study(level: Level) -> Study {
    cell_study("grid", &scene(level), level)
}

/// Runs of `base` on the level's cells.
fn cell_study(name: &'static str, base: &Scene, level: Level) -> Study {
    let cells = cells(level);
    let runs = cells.iter().map(|dx| runner::run(&runner::set(base, &format!("domain.cell_size={dx}")))).collect();
    Study { name, step_name: "cell_size_m", h: cells.to_vec(), runs }
}

/// Relaxation time (s) of the viscoplastic grid study: the smallest of those tried (5, 10, 20,
/// 40 s) whose loaded-phase mean converges under refinement on this channel (module docs).
pub const RELAXATION_TIME: f64 = 40.0;

/// The grid study with the viscoplastic regularisation `rheology.relaxation_time` =
/// [`RELAXATION_TIME`] (Needleman 1988; [`icepic_solver::rheology`]), everything else the same.
pub fn viscoplastic_grid_study(level: Level) -> Study {
    let base = runner::set(&scene(level), &format!("rheology.relaxation_time={RELAXATION_TIME}"));
    cell_study("grid_viscoplastic", &base, level)
}

/// The time-step study's cells (m): 20 m at `Test`/`Quick`, 5 m at `Standard` and `Full`, the
/// finest grid of the standard study, because the time error at a fixed step grows under
/// refinement (module docs).
pub fn dt_study_cell(level: Level) -> f64 {
    match level {
        Level::Test | Level::Quick => 20.0,
        Level::Standard | Level::Full => 5.0,
    }
}

pub fn dt_study(level: Level) -> Study {
    let base = runner::set(&scene(level), &format!("domain.cell_size={}", dt_study_cell(level)));
    let dts = [0.25, 0.5, 1.0];
    let runs = dts.iter().map(|dt| runner::run(&runner::set(&base, &format!("time.dt={dt}")))).collect();
    Study { name: "time_step", step_name: "dt_s", h: dts.to_vec(), runs }
}

pub fn ppc_study(level: Level) -> Study {
    let base = runner::set(&scene(level), &format!("domain.cell_size={}", cells(level)[0]));
    let ppcs = [60.0, 30.0, 13.0];
    let runs = ppcs.iter().map(|n| runner::run(&runner::set(&base, &format!("ice.particles_per_cell={n}")))).collect();
    Study {
        name: "particles_per_cell",
        step_name: "ppc^-1/2",
        h: ppcs.iter().map(|n: &f64| n.powf(-0.5)).collect(),
        runs,
    }
}

/// The largest Fx of the loaded phase t in [T/2, T] ([`force_metrics::peak_fx`] of those
/// samples): the peak without the impact transient.
pub fn loaded_peak(r: &Run) -> f64 {
    let end = r.scene.steps() as f64 * r.scene.time.dt;
    let loaded: Vec<_> = r.forces.iter().filter(|f| f.t >= 0.5 * end - 1e-9).copied().collect();
    force_metrics::peak_fx(&loaded).value
}

pub fn check(level: Level) -> Vec<CheckResult> {
    let mut out = Vec::new();
    for study in [grid_study(level), viscoplastic_grid_study(level), dt_study(level), ppc_study(level)] {
        out.push(claim(&study, "loaded_peak_fx", "largest Fx over t in [T/2, T] (N)", loaded_peak));
        out.push(claim(&study, "plateau_mean_fx", "mean Fx over t in [T/2, T] (N)", |r| r.plateau_mean_fx()));
    }
    out
}

fn claim(study: &Study, qname: &str, qdesc: &str, value: fn(&Run) -> f64) -> CheckResult {
    let f: Vec<f64> = study.runs.iter().map(value).collect();
    let mut t = Table::new(&[
        study.step_name,
        "value",
        "unconverged_steps",
        "max_residual_m_s",
        "pseudo_iterations",
        "wall_s",
        "status",
    ]);
    for (k, r) in study.runs.iter().enumerate() {
        t.push(vec![
            study.h[k].into(),
            f[k].into(),
            r.summary.unconverged_solves.into(),
            r.summary.max_final_residual.into(),
            r.total_pseudo_iterations().into(),
            ((r.wall_seconds * 100.0).round() / 100.0).into(),
            r.status().into(),
        ]);
    }
    let g = gci([study.h[0], study.h[1], study.h[2]], [f[0], f[1], f[2]]);
    let coarse = (f.len() >= 4).then(|| gci([study.h[1], study.h[2], study.h[3]], [f[1], f[2], f[3]]));
    let unconverged: usize = study.runs.iter().map(|r| r.summary.unconverged_solves).sum();
    let completed = study.runs.iter().all(Run::completed);
    let (measured, how) = (g.uncertainty(), g.uncertainty_rule());
    let mut r = CheckResult::new(
        CHECK,
        &format!("grid_convergence.{}.{}", study.name, qname),
        &format!(
            "The {qdesc} converges under {} refinement: GCI_fine <= 5 % (Celik et al. 2008) on the finest three if monotone, 1.25 x their range <= 5 % if oscillatory; never divergent.",
            study.name.replace('_', " ")
        ),
        &format!("{how} of {qdesc}"),
        measured,
        Expected::AtMost { bound: GCI_BOUND },
        "5 %: below the 6 % gaps between neighbouring shapes in the paper's Table 1, so the shape ranking stays resolved",
    )
    .with_evidence(t)
    .note(format!("{} (R = e21/e32 = {:.3})", g.convergence.name(), g.ratio))
    .require(g.convergence != Convergence::Divergent, "divergent: the differences do not shrink")
    .require(completed, "a run stopped early")
    .require(unconverged == 0, format!("{unconverged} unconverged steps over the study's runs"));
    r = r.metric("oscillation_uncertainty", g.oscillation);
    r = add_metrics(r, "", &g);
    if let Some(c) = coarse {
        r = add_metrics(r, "coarse_", &c).note(format!("coarsest three: {}", c.convergence.name()));
    }
    r
}

fn add_metrics(r: CheckResult, prefix: &str, g: &Gci) -> CheckResult {
    r.metric(&format!("{prefix}order"), g.order)
        .metric(&format!("{prefix}extrapolated"), g.extrapolated)
        .metric(&format!("{prefix}approx_rel_error"), g.approx_rel_error)
        .metric(&format!("{prefix}gci_fine"), g.gci_fine)
        .metric(&format!("{prefix}asymptotic_ratio"), g.asymptotic_ratio)
        .metric(&format!("{prefix}convergence_ratio"), g.ratio)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The standard level's time-step study runs on that level's finest grid (where a fixed
    /// step's error is largest), the full level's on the same 5 m, and the test and quick
    /// levels on the channel's own 20 m.
    #[test]
    fn the_time_step_study_runs_on_the_finest_standard_grid() {
        assert_eq!(dt_study_cell(Level::Standard), cells(Level::Standard)[0]);
        assert_eq!(dt_study_cell(Level::Full), cells(Level::Standard)[0]);
        for level in [Level::Test, Level::Quick] {
            assert_eq!(dt_study_cell(level), scene(level).domain.cell_size);
        }
    }
}
