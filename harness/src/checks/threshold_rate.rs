//! Check 3: insensitivity of the force to the threshold strain rate e0 (Eq. 2.7).
//!
//! The paper uses e0 = 1e-20 s^-1 and states that smaller values made no difference. The solver
//! also has a numerical floor `solver.delta_min` (Delta = max(|e1 - e2|, e0, delta_min)), which
//! would hide the question, so we vary both:
//! - the e0 sweep with the floor off (delta_min = 0): e0 = 1e-12, 1e-14, ..., 1e-24;
//! - the delta_min sweep at the paper's e0 = 1e-20: delta_min = 1e-4, 1e-6, 1e-8, 1e-10 (the
//!   solver default).
//!
//! Each run has an effective floor f = max(e0, delta_min). A floor too small for double
//! precision cannot be solved (the tangent is not positive definite in floating point, or the
//! residual cannot be brought below the tolerance): such runs are listed with their outcome,
//! never used as a reference. The reference is the run with the smallest floor that completed
//! with every step converged; it must lie below the default floor, or there is nothing to
//! compare the default with and both claims below fail as "cannot check". We report per run the peak Fx, its relative difference from the
//! reference, the L2 difference of the Fx history, convergence (unconverged steps, largest
//! final residual) and cost (pseudo-iterations, SOR sweeps, wall time).
//!
//! Claims:
//! - `smallest_solvable_floor` (reported): the reference's floor; the paper's e0 = 1e-20 lies
//!   below it: in double precision the paper's "smaller values made no difference" can only be
//!   checked down to the smallest floor at which the solve converges.
//! - `insensitive_below`: the largest floor T such that every run with the reference's floor <=
//!   f <= T converged at every step and has its peak within 0.5 % of the reference. Passes when
//!   T is at least the solver's default delta_min: the default sits in the insensitive range.
//! - `default_floor`: the solver's default delta_min changes the peak by at most 0.5 %.

use crate::check::runner::{self, Level, Run};
use crate::check::{num, Cell, CheckResult, Expected, Rounding, Table};
use crate::force_metrics::l2_relative_error;

const CHECK: &str = "threshold_rate";
/// Insensitive means within 0.5 % on the peak force.
pub const PEAK_TOLERANCE: f64 = 0.005;
/// The paper's e0 (section 3).
pub const PAPER_E0: f64 = 1e-20;

/// One run of the sweep.
#[derive(Debug, Clone)]
pub struct SweepRun {
    pub e0: f64,
    pub delta_min: f64,
    pub run: Run,
}

impl SweepRun {
    pub fn floor(&self) -> f64 {
        self.e0.max(self.delta_min)
    }
}

/// The (e0, delta_min) pairs of a level.
pub fn plan(level: Level) -> Vec<(f64, f64)> {
    let (e0s, dms): (&[f64], &[f64]) = match level {
        Level::Test => (&[1e-12, 1e-16, 1e-20, 1e-24], &[1e-6, 1e-10]),
        Level::Quick => (&[1e-12, 1e-16, 1e-20, 1e-24], &[1e-4, 1e-7, 1e-10]),
        Level::Standard | Level::Full => {
            (&[1e-12, 1e-14, 1e-16, 1e-18, 1e-20, 1e-22, 1e-24], &[1e-4, 1e-6, 1e-8, 1e-10])
        }
    };
    let mut p: Vec<(f64, f64)> = e0s.iter().map(|&e| (e, 0.0)).collect();
    p.extend(dms.iter().map(|&d| (PAPER_E0, d)));
    p
}

pub fn sweep(level: Level) -> Vec<SweepRun> {
    let base = runner::base_case(level);
    plan(level)
        .into_iter()
        .map(|(e0, dm)| {
            let s = runner::set(&base, &format!("rheology.e0={e0:e}"));
            let s = runner::set(&s, &format!("solver.delta_min={dm:e}"));
            SweepRun { e0, delta_min: dm, run: runner::run(&s) }
        })
        .collect()
}

pub fn check(level: Level) -> Vec<CheckResult> {
    results(&sweep(level))
}

/// What the claims read off a finished sweep.
struct Measured {
    default_dm: f64,
    /// Floor of the reference (the smallest floor at which every step converged), NaN if none.
    ref_floor: f64,
    ref_peak: f64,
    /// Largest floor from the reference up to which every run converged and agrees with it.
    threshold: f64,
    /// The default run's relative peak difference against the reference.
    default_rel: f64,
    default_converged: bool,
    reference_converged: bool,
    notes: Vec<String>,
    table: Table,
}

/// The claims of a finished sweep.
pub fn results(runs: &[SweepRun]) -> Vec<CheckResult> {
    let m = measure(runs);
    vec![smallest_solvable_floor(&m), insensitive_below(&m), default_floor(&m)]
}

fn measure(runs: &[SweepRun]) -> Measured {
    let default_dm = icepic_solver::SolverSettings::default().delta_min;
    let mut order: Vec<usize> = (0..runs.len()).collect();
    order.sort_by(|&a, &b| runs[a].floor().total_cmp(&runs[b].floor()));
    let converged = |k: usize| runs[k].run.completed() && runs[k].run.summary.unconverged_solves == 0;
    let reference = order.iter().copied().find(|&k| converged(k));
    let mut notes = Vec::new();
    let mut t = Table::new(&[
        "e0",
        "delta_min",
        "floor",
        "peak_fx_MN",
        "peak_rel_diff",
        "l2_rel_diff",
        "unconverged_steps",
        "max_residual_m_s",
        "pseudo_iterations",
        "sor_sweeps",
        "wall_s",
        "status",
    ]);
    let (ref_peak, ref_forces) = match reference {
        Some(k) => (runs[k].run.peak_fx(), runs[k].run.forces.clone()),
        None => (f64::NAN, Vec::new()),
    };
    if let Some(k) = reference {
        if order[0] != k {
            notes.push(format!(
                "the smallest floor (e0 = {}, delta_min = {}) did not converge: {}; reference is e0 = {}, delta_min = {}",
                num(runs[order[0]].e0),
                num(runs[order[0]].delta_min),
                runs[order[0]].run.status(),
                num(runs[k].e0),
                num(runs[k].delta_min)
            ));
        }
    }
    let rel = |r: &SweepRun| ((r.run.peak_fx() - ref_peak) / ref_peak).abs();
    for &k in &order {
        let r = &runs[k];
        t.push(vec![
            r.e0.into(),
            r.delta_min.into(),
            r.floor().into(),
            (r.run.peak_fx() / 1e6).into(),
            rel(r).into(),
            l2_relative_error(&r.run.forces, &ref_forces).into(),
            r.run.summary.unconverged_solves.into(),
            r.run.summary.max_final_residual.into(),
            r.run.total_pseudo_iterations().into(),
            r.run.total_sweeps().into(),
            Cell::Num((r.run.wall_seconds * 100.0).round() / 100.0),
            r.run.status().into(),
        ]);
    }
    // Largest floor from the reference up to which everything converged and agrees.
    let start = reference.map_or(order.len(), |k| order.iter().position(|&o| o == k).unwrap_or(order.len()));
    let mut threshold = f64::NAN;
    for &k in &order[start..] {
        if !(converged(k) && rel(&runs[k]) <= PEAK_TOLERANCE) {
            break;
        }
        threshold = runs[k].floor();
    }
    let default = runs.iter().find(|r| r.e0 == PAPER_E0 && r.delta_min == default_dm);
    Measured {
        default_dm,
        ref_floor: reference.map_or(f64::NAN, |k| runs[k].floor()),
        ref_peak,
        threshold,
        default_rel: default.map_or(f64::NAN, rel),
        default_converged: default.is_some_and(|r| r.run.summary.unconverged_solves == 0),
        reference_converged: reference.is_some_and(|k| runs[k].run.summary.unconverged_solves == 0),
        notes,
        table: t,
    }
}

// With no converged run below the default floor the reference would be the default run (or a
// larger floor) and both comparisons would compare the default with itself: they cannot be
// checked, and say so by failing.
fn comparable(m: &Measured) -> bool {
    m.ref_floor < m.default_dm
}

fn cannot(m: &Measured) -> String {
    format!(
        "cannot check: no run with a floor below the default delta_min = {:e} converged at every step, so there is nothing to compare the default with",
        m.default_dm
    )
}

fn smallest_solvable_floor(m: &Measured) -> CheckResult {
    CheckResult::new(
        CHECK,
        "threshold_rate.smallest_solvable_floor",
        "The smallest floor max(e0, delta_min) at which every step of the run converged (double precision bounds it from below).",
        "floor of the reference run (1/s)",
        m.ref_floor,
        Expected::Report,
        "measured: runs with smaller floors are listed with their outcome",
    )
    .with_evidence(m.table.clone())
}

fn insensitive_below(m: &Measured) -> CheckResult {
    let mut insensitive = CheckResult::new(
        CHECK,
        "threshold_rate.insensitive_below",
        "The peak force is insensitive (within 0.5 %) to the threshold rate from the smallest solvable floor up to T, every run converged, and T reaches the solver's default delta_min.",
        "largest floor T (1/s) up to which all converged runs agree with the reference within 0.5 %",
        m.threshold,
        Expected::AtLeast { bound: m.default_dm },
        "0.5 % on the peak; the bound is the default floor, so the default is shown to sit in the insensitive range",
    )
    .with_evidence(m.table.clone())
    .metric("reference_peak_fx_n", m.ref_peak)
    .metric("reference_floor", m.ref_floor)
    .require(comparable(m), cannot(m));
    insensitive.notes.extend(m.notes.iter().cloned());
    insensitive
}

fn default_floor(m: &Measured) -> CheckResult {
    CheckResult::new(
        CHECK,
        "threshold_rate.default_floor",
        "The solver's default numerical floor delta_min changes the peak force by at most 0.5 % against the smallest floor.",
        &format!("|peak(e0 = 1e-20, delta_min = {:e}) / peak(reference) - 1|", m.default_dm),
        m.default_rel,
        Expected::AtMost { bound: PEAK_TOLERANCE },
        "0.5 % on the peak",
    )
    .with_rounding(Rounding::RoundOff)
    .with_evidence(m.table.clone())
    .require(m.default_converged, "the default-floor run has unconverged steps")
    .require(m.reference_converged, "the reference run has unconverged steps")
    .require(comparable(m), cannot(m))
}
