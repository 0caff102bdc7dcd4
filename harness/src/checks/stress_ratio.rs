//! Check 1: the principal-stress ratio of the Mohr-Coulomb rheology.
//!
//! In a cell that deforms plastically, Eq. 2.4-2.6 give principal stresses -p (1 -+ sin phi), so
//! sigma_2 / sigma_1 = Kp = (1 + sin phi)/(1 - sin phi) (NOTES.md: 3.00, 3.69, 4.60, 5.83 at 30, 35,
//! 40, 45 deg). Three claims:
//!
//! - `identity`: with eta evaluated again from the final velocity of each step the ratio is an
//!   identity of the formulas; this measures that the harness and the solver agree on Delta, eta
//!   and the stress, to round-off, for phi = 30, 35, 40, 45 deg. The principal stresses are the
//!   cell's, -p -+ eta Delta with Delta the cell mean of |e1 - e2| (rheology.rs); the evidence
//!   also lists the deviation of the centre-point stress, which measures the checkerboard part
//!   of the velocity rather than the rheology.
//! - `balanced`: the stress in balance with the momentum equation is the one with the viscosity
//!   the solver last linearised on. We rebuild it as eta from the previous pseudo-iterate
//!   u^(k-1) (a run capped at k-1 iterations from the same state is the same iteration stopped one
//!   earlier; the step is a function of the state alone), and the velocity u^(k). The deviation
//!   of that stress from Kp measures how far the nonlinear iteration is from its fixed point;
//!   we report it for k = 1, 2, 4, ..., 32.
//! - `uniaxial`: ice driven against a wall spanning a narrow channel. With full-slip side walls
//!   and a particle lattice of 2 x 2 particles per cell (uniform across y), the discrete problem
//!   is one-dimensional: v = 0, e_xy = 0, and the compressing ice is in the passive state,
//!   sigma_xx / sigma_yy = Kp (not only the principal ratio). The wall is a square structure as
//!   wide as the channel (allowed: its outline touches both walls), 10 m cells.

use icepic_solver::rheology::MohrCoulomb;
use icepic_solver::strain::Gradients;
use icepic_solver::{Scene, Simulation, State};

use crate::check::runner::{self, quantile, Level};
use crate::check::{CheckResult, Expected, Rounding, Table};

const CHECK: &str = "stress_ratio";

/// A cell counts as plastic when Delta exceeds the floor max(e0, delta_min) by this factor
/// (issue #3: "Delta above the floor by a margin, e.g. 10x").
pub const PLASTIC_MARGIN: f64 = 10.0;

/// Round-off bound on |ratio / Kp - 1| for eta evaluated from the same velocity: the ratio is
/// (1 + sin phi (1 + eps)) / (1 - sin phi (1 + eps)) with eps a few ulps from eta * Delta, so its
/// relative error is about 2 eps / (1 - sin phi) < 1e-14 for phi <= 45 deg; 1e-12 leaves room
/// for the ~10 operations of the stress and principal values.
pub const ROUND_OFF: f64 = 1e-12;

/// The accuracy asked of the ratio where it is not an identity (issue #3: "fraction within 1 %").
pub const RATIO_TOLERANCE: f64 = 0.01;

pub fn passive_ratio(phi_deg: f64) -> f64 {
    let s = phi_deg.to_radians().sin();
    (1.0 + s) / (1.0 - s)
}

/// Deviations |ratio/Kp - 1| of the cells of one or more states, and how the ice cells split.
#[derive(Debug, Clone, Default)]
pub struct CellCensus {
    /// Cells with ice (p > 0).
    pub ice: usize,
    /// Of those, Delta <= margin * floor (viscous, the threshold regime of Eq. 2.7).
    pub viscous: usize,
    /// Plastic cells where the (lagged) eta would make the larger principal stress tensile, so
    /// the tension cut-off acts and the ratio is not Kp by design.
    pub cutoff: usize,
    /// Plastic cells with the cut-off inactive: their deviations.
    pub deviations: Vec<f64>,
    /// The same cells' deviations of the centre-point stress (informational, see `census`).
    pub centre: Vec<f64>,
}

impl CellCensus {
    pub fn max(&self) -> f64 {
        self.deviations.iter().cloned().fold(f64::NAN, f64::max)
    }
    pub fn p99(&self) -> f64 {
        quantile(&self.deviations, 0.99)
    }
    pub fn within(&self, tol: f64) -> f64 {
        if self.deviations.is_empty() {
            return f64::NAN;
        }
        self.deviations.iter().filter(|&&d| d <= tol).count() as f64 / self.deviations.len() as f64
    }
    pub fn plastic(&self) -> usize {
        self.cutoff + self.deviations.len()
    }
}

/// Which stress ratio a census measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ratio {
    /// sigma_2 / sigma_1 (principal).
    Principal,
    /// sigma_xx / sigma_yy (passive state of uniaxial compression along x).
    Axes,
}

/// Census of the cells of `sim`'s grid at velocities (u, v), with eta from `eta_of(cell, p)`.
/// `keep(i, j)` selects the cells to look at; for `Ratio::Axes` only compressing cells
/// (e_xx < 0) are counted as deviations.
#[allow(clippy::too_many_arguments)]
pub fn census(
    sim: &Simulation,
    mc: &MohrCoulomb,
    kp: f64,
    u: &[f64],
    v: &[f64],
    eta_of: impl Fn(usize, usize, usize) -> f64,
    keep: impl Fn(usize, usize) -> bool,
    ratio: Ratio,
    into: &mut CellCensus,
) {
    let g = &sim.grid;
    for i in 0..g.nx {
        for j in 0..g.ny {
            let c = g.cell(i, j);
            let p = sim.pressure[c];
            if p <= 0.0 || !keep(i, j) {
                continue;
            }
            into.ice += 1;
            let grad = Gradients::of_cell(g, i, j, u, v);
            let delta = grad.delta();
            if !mc.is_plastic(delta, PLASTIC_MARGIN) {
                into.viscous += 1;
                continue;
            }
            let eta = eta_of(i, j, c);
            if mc.tension_cutoff && eta * delta > p {
                into.cutoff += 1;
                continue;
            }
            let s = mc.stress(p, eta, &grad);
            let r = match ratio {
                Ratio::Principal => {
                    // The cell's principal stresses -p -+ eta Delta, Delta the cell mean
                    // (rheology.rs): the Q1 stress varies over the cell, and Eq. 2.6 holds for
                    // its mean. The centre value alone is recorded apart: it differs where the
                    // velocity has a checkerboard (hourglass) part.
                    let (c1, c2) = s.principal();
                    into.centre.push((c2 / c1 / kp - 1.0).abs());
                    (p + eta * delta) / (p - eta * delta)
                }
                Ratio::Axes => {
                    if grad.ux >= 0.0 {
                        continue;
                    }
                    s.xx / s.yy
                }
            };
            into.deviations.push((r / kp - 1.0).abs());
        }
    }
}

/// eta evaluated from (u, v) itself with the simulation's current pressure.
fn eta_from(sim: &Simulation, mc: &MohrCoulomb, u: &[f64], v: &[f64], i: usize, j: usize, c: usize) -> f64 {
    mc.eta(sim.pressure[c], Gradients::of_cell(&sim.grid, i, j, u, v).delta())
}

/// The step from `state` taken with at most `k` pseudo-iterations, on a copy; returns the new
/// state and the simulation that took it (its pressure is the step's).
fn step_capped(scene: &Scene, state: &State, k: u32) -> Result<(Simulation, State, u32, bool, f64), String> {
    let scene = runner::set(scene, &format!("solver.max_pseudo_iterations={k}"));
    let (mut sim, _) = Simulation::new(&scene).map_err(|e| e.to_string())?;
    let mut s = state.clone();
    let rec = sim.step(&mut s).map_err(|e| e.to_string())?;
    let m = &rec.diagnostics.momentum;
    Ok((sim, s, m.pseudo_iterations, m.converged, m.residual))
}

/// Balanced census of one step from `state`: velocity u^(k) with eta from u^(k-1).
fn balanced(
    scene: &Scene,
    state: &State,
    k: u32,
    kp: f64,
    ratio: Ratio,
    keep: &dyn Fn(usize, usize) -> bool,
) -> Result<(CellCensus, u32, bool, f64), String> {
    let (sim, after, iters, converged, residual) = step_capped(scene, state, k)?;
    let (ul, vl) = if k <= 1 {
        (state.u.clone(), state.v.clone())
    } else {
        let (_, prev, ..) = step_capped(scene, state, k - 1)?;
        (prev.u, prev.v)
    };
    let mc = sim.rheology;
    let mut c = CellCensus::default();
    census(
        &sim,
        &mc,
        kp,
        &after.u,
        &after.v,
        |i, j, cell| eta_from(&sim, &mc, &ul, &vl, i, j, cell),
        keep,
        ratio,
        &mut c,
    );
    Ok((c, iters, converged, residual))
}

/// Run `scene` for all but its last step and return the state before the last step.
fn state_before_last(scene: &Scene) -> Result<State, String> {
    let (mut sim, mut state) = Simulation::new(scene).map_err(|e| e.to_string())?;
    for _ in 1..scene.steps() {
        sim.step(&mut state).map_err(|e| e.to_string())?;
    }
    Ok(state)
}

pub fn check(level: Level) -> Vec<CheckResult> {
    vec![identity(level), balanced_vs_iterations(level), uniaxial(level)]
}

/// Claim `identity`: every step's final velocity, phi = 30..45.
pub fn identity(level: Level) -> CheckResult {
    let mut t = Table::new(&[
        "phi_deg",
        "Kp",
        "ice_cells",
        "plastic",
        "viscous",
        "max_dev",
        "p99_dev",
        "within_1pc",
        "centre_within_1pc",
        "solver_eta_agrees",
        "unconverged_steps",
        "status",
    ]);
    let mut worst: f64 = 0.0;
    let mut all_ok = true;
    let mut notes = Vec::new();
    let mut any_plastic = true;
    for phi in [30.0, 35.0, 40.0, 45.0] {
        let scene = runner::set(&runner::base_case(level), &format!("rheology.friction_angle_deg={phi}"));
        let kp = passive_ratio(phi);
        let mut cen = CellCensus::default();
        let mut eta_mismatch: f64 = 0.0;
        let run = runner::run_observed(&scene, |sim, state, _| {
            let mc = sim.rheology;
            census(
                sim,
                &mc,
                kp,
                &state.u,
                &state.v,
                |i, j, c| eta_from(sim, &mc, &state.u, &state.v, i, j, c),
                |_, _| true,
                Ratio::Principal,
                &mut cen,
            );
            // The solver leaves eta(u^{n+1}) in sim.eta: the harness's evaluation must agree.
            for i in 0..sim.grid.nx {
                for j in 0..sim.grid.ny {
                    let c = sim.grid.cell(i, j);
                    let e = eta_from(sim, &mc, &state.u, &state.v, i, j, c);
                    if e > 0.0 {
                        eta_mismatch = eta_mismatch.max((sim.eta[c] / e - 1.0).abs());
                    }
                }
            }
        });
        let m = cen.max();
        if m.is_nan() {
            any_plastic = false;
        }
        worst = worst.max(if m.is_nan() { f64::INFINITY } else { m });
        all_ok &= run.completed();
        if !run.completed() {
            notes.push(format!("phi = {phi}: run stopped: {}", run.status()));
        }
        t.push(vec![
            phi.into(),
            kp.into(),
            cen.ice.into(),
            cen.plastic().into(),
            cen.viscous.into(),
            m.into(),
            cen.p99().into(),
            cen.within(RATIO_TOLERANCE).into(),
            (cen.centre.iter().filter(|&&d| d <= RATIO_TOLERANCE).count() as f64 / cen.centre.len().max(1) as f64)
                .into(),
            (eta_mismatch <= ROUND_OFF).into(),
            run.summary.unconverged_solves.into(),
            run.status().into(),
        ]);
    }
    let mut r = CheckResult::new(
        CHECK,
        "stress_ratio.identity",
        "In every plastic cell (Delta > 10 x floor, ice present, cut-off inactive) the principal stresses from each step's final velocity, with eta evaluated again from it, stand in ratio (1+sin phi)/(1-sin phi), phi = 30, 35, 40, 45 deg.",
        "max over cells, steps and phi of |(sigma_2/sigma_1)/Kp - 1|",
        worst,
        Expected::AtMost { bound: ROUND_OFF },
        "round-off: an identity of Eq. 2.4-2.6 once eta is evaluated from the same velocity; a few ulps amplified by 1/(1 - sin phi) <= 3.4",
    )
    .with_rounding(Rounding::WithinBound)
    .with_evidence(t)
    .require(all_ok, "a run stopped early")
    .require(any_plastic, "no plastic cell was found for some phi");
    r.notes.extend(notes);
    r
}

/// Claim `balanced`: the deviation with lagged eta, for k = 1, 2, 4, ... pseudo-iterations.
pub fn balanced_vs_iterations(level: Level) -> CheckResult {
    let scene = runner::base_case(level);
    let kp = passive_ratio(scene.rheology.friction_angle_deg);
    let ks: &[u32] = match level {
        Level::Test | Level::Quick => &[1, 2, 4, 8, 16],
        _ => &[1, 2, 4, 8, 16, 32],
    };
    let mut t = Table::new(&[
        "k",
        "iterations",
        "converged",
        "residual_m_s",
        "ice_cells",
        "plastic",
        "viscous",
        "cutoff",
        "max_dev",
        "p99_dev",
        "within_1pc",
    ]);
    let mut last_p99 = f64::NAN;
    let mut first_p99 = f64::NAN;
    let mut notes = Vec::new();
    match state_before_last(&scene) {
        Err(e) => notes.push(format!("the prefix run stopped: {e}")),
        Ok(state) => {
            for &k in ks {
                match balanced(&scene, &state, k, kp, Ratio::Principal, &|_, _| true) {
                    Ok((c, iters, conv, res)) => {
                        let p99 = c.p99();
                        if first_p99.is_nan() {
                            first_p99 = p99;
                        }
                        last_p99 = p99;
                        t.push(vec![
                            k.into(),
                            iters.into(),
                            conv.into(),
                            res.into(),
                            c.ice.into(),
                            c.plastic().into(),
                            c.viscous.into(),
                            c.cutoff.into(),
                            c.max().into(),
                            p99.into(),
                            c.within(RATIO_TOLERANCE).into(),
                        ]);
                    }
                    Err(e) => {
                        notes.push(format!("k = {k}: step failed: {e}"));
                        last_p99 = f64::NAN;
                    }
                }
            }
        }
    }
    let kmax = *ks.last().expect("non-empty");
    let converged_at: Vec<String> =
        t.rows.iter().filter(|row| row[2] == crate::check::Cell::Bool(true)).map(|row| row[0].to_string()).collect();
    notes.push(if converged_at.is_empty() {
        format!("the step converged for none of k = {ks:?}")
    } else {
        format!("the step converged for k = {}", converged_at.join(", "))
    });
    let mut r = CheckResult::new(
        CHECK,
        "stress_ratio.balanced",
        "With the viscosity the solver last used (eta from the previous pseudo-iterate) the principal-stress ratio in plastic cells is Kp within 1 % for 99 % of the cells, at the last step of the reduced base case, after the largest k.",
        &format!("99th percentile of |(sigma_2/sigma_1)/Kp - 1| at k = {kmax}"),
        last_p99,
        Expected::AtMost { bound: RATIO_TOLERANCE },
        "issue #3 (ratio within 1 %); a converged step's eta is that of its own velocity, so the deviation vanishes at the fixed point",
    )
    .with_evidence(t)
    .with_rounding(Rounding::WithinBound)
    .metric("p99_at_k1", first_p99)
    .metric("p99_at_kmax", last_p99)
    .metric("phi_deg", scene.rheology.friction_angle_deg)
    .note(format!("t = {} s (the last step of the reduced base case), phi = {} deg", scene.time.duration, scene.rheology.friction_angle_deg));
    r.notes.extend(notes);
    r
}

/// The uniaxial set-up: a 100 m wide, 600 m long channel blocked by a 100 m square at its
/// downstream end (x from 0 to 100 m); ice from the wall to the upstream end, concentration 0.8,
/// 5 particles per cell at concentration 1 (= 4 per cell, a 2 x 2 lattice aligned with the
/// cells, so the mapped concentration is uniform across y); 10 m cells.
pub fn uniaxial_scene(level: Level) -> Scene {
    use icepic_solver::scene::{Shape, Structure, Structures};
    let s = runner::scene_with(|s| {
        s.domain.length = 600.0;
        s.domain.width = 100.0;
        s.domain.cell_size = 10.0;
        s.structure = Structures::One(Structure { shape: Shape::Square, width: 100.0, center: [50.0, 50.0] });
        s.ice.x_min = 100.0;
        s.ice.x_max = 600.0;
        s.ice.particles_per_cell = 5.0;
        s.time.duration = match level {
            Level::Test | Level::Quick => 20.0,
            Level::Standard | Level::Full => 60.0,
        };
    });
    s
}

/// Claim `uniaxial`: sigma_xx / sigma_yy = Kp in the compressing cells away from the ends.
pub fn uniaxial(level: Level) -> CheckResult {
    let scene = uniaxial_scene(level);
    let kp = passive_ratio(scene.rheology.friction_angle_deg);
    let g = Simulation::new(&scene).map(|(s, _)| s.grid).ok();
    // Away from the ends: not the two columns next to the wall, not the last four upstream
    // columns (the ice edge recedes there; no ice enters at x = length).
    let (nx, wall_col) = g.map_or((0, 0), |g| (g.nx, (100.0 / g.dx).round() as usize));
    let keep = move |i: usize, _j: usize| i >= wall_col + 2 && i + 4 < nx;
    let mut reeval = CellCensus::default();
    let mut max_v: f64 = 0.0;
    let mut t = Table::new(&["eta", "ice_cells", "plastic", "viscous", "cutoff", "max_dev", "p99_dev", "within_1pc"]);
    let mut notes = Vec::new();
    let run = runner::run_observed(&scene, |sim, state, _| {
        let mc = sim.rheology;
        census(
            sim,
            &mc,
            kp,
            &state.u,
            &state.v,
            |i, j, c| eta_from(sim, &mc, &state.u, &state.v, i, j, c),
            keep,
            Ratio::Axes,
            &mut reeval,
        );
        max_v = state.v.iter().fold(max_v, |m, v| m.max(v.abs()));
    });
    t.push(vec![
        "re-evaluated".into(),
        reeval.ice.into(),
        reeval.plastic().into(),
        reeval.viscous.into(),
        reeval.cutoff.into(),
        reeval.max().into(),
        reeval.p99().into(),
        reeval.within(RATIO_TOLERANCE).into(),
    ]);
    let mut lag = None;
    match state_before_last(&scene) {
        Ok(state) => match balanced(&scene, &state, scene.solver.max_pseudo_iterations, kp, Ratio::Axes, &keep) {
            Ok((c, iters, conv, res)) => {
                t.push(vec![
                    format!("lagged (k = {iters}, converged {conv}, residual {res:.1e})").into(),
                    c.ice.into(),
                    c.plastic().into(),
                    c.viscous.into(),
                    c.cutoff.into(),
                    c.max().into(),
                    c.p99().into(),
                    c.within(RATIO_TOLERANCE).into(),
                ]);
                lag = Some(c);
            }
            Err(e) => notes.push(format!("lagged census failed: {e}")),
        },
        Err(e) => notes.push(format!("prefix run failed: {e}")),
    }
    let measured = reeval.max();
    let mut r = CheckResult::new(
        CHECK,
        "stress_ratio.uniaxial",
        "Ice driven against a wall spanning a narrow channel is in the passive state: in every compressing plastic cell away from the ends, sigma_xx/sigma_yy = (1+sin phi)/(1-sin phi) (eta from the final velocity).",
        "max over cells and steps of |(sigma_xx/sigma_yy)/Kp - 1|",
        measured,
        Expected::AtMost { bound: 1e-9 },
        "the set-up is uniform across y, so e_xy and v are round-off; the deviation is quadratic in e_xy/Delta; 1e-9 allows e_xy/Delta up to 3e-5",
    )
    .with_rounding(Rounding::WithinBound)
    .with_evidence(t)
    .metric("max_abs_v_m_s", max_v)
    .metric("unconverged_steps", run.summary.unconverged_solves as f64)
    .require(run.completed(), format!("run stopped: {}", run.status()))
    .require(!reeval.deviations.is_empty(), "no compressing plastic cell away from the ends");
    if let Some(c) = lag {
        r = r.metric("lagged_p99_dev", c.p99()).metric("lagged_within_1pc", c.within(RATIO_TOLERANCE));
    }
    r.notes.extend(notes);
    r
}
