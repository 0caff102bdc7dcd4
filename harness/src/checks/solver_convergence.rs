//! Check: the momentum solve converges, shown rather than asserted.
//!
//! Claims, on the reduced base case of the level:
//! - `every_step`: with the default settings every step's nonlinear loop ends below its
//!   tolerance (`solver.pseudo_tolerance`, round-off allowance included, momentum.rs);
//! - `iteration_budget`: the peak force against the cap on Newton iterations, caps chosen from
//!   the measured iteration counts ([`newton_caps`]): the cap one short of the most a step
//!   needed binds, and changes the peak by less than 0.5 % from the cap that converges every
//!   step. The evidence has a sweep of the paper's Zhang-Hibler iteration, for comparison;
//! - `linear_tolerance` (reported): the Zhang-Hibler iteration with the paper's point SOR, the
//!   peak force against the SOR tolerance;
//! - `hard_steps`: the residual histories of the step of the peak force and of the first step
//!   with packed ice at the structure end below the tolerance.

use std::ops::ControlFlow;

use icepic_solver::{RunError, Scene, Simulation};
use serde::{Deserialize, Serialize};

use crate::check::runner::{self, Level};
use crate::check::{CheckResult, Expected, Rounding, Table};
use crate::force_metrics::{peak_fx, Peak};

const CHECK: &str = "solver_convergence";
/// The peak force is settled when one more iteration changes it by less than 0.5 %.
pub const SETTLED: f64 = 0.005;

fn budget_table(rows: &[BudgetRow], method: &str, setting: &str, t: &mut Table) {
    for r in rows {
        t.push(vec![
            method.into(),
            format!("{setting} = {}", r.setting).into(),
            (r.peak_fx / 1e6).into(),
            r.peak_time.into(),
            r.change.into(),
            r.unconverged_steps.into(),
            r.mean_iterations.into(),
            r.total_sweeps.into(),
            r.error.clone().unwrap_or_else(|| "ok".into()).into(),
        ]);
    }
}

fn table() -> Table {
    Table::new(&[
        "method",
        "setting",
        "peak_fx_MN",
        "peak_t_s",
        "change",
        "unconverged",
        "mean_iter",
        "sweeps",
        "status",
    ])
}

fn cap(s: &Scene, k: f64) -> Scene {
    runner::set(s, &format!("solver.max_pseudo_iterations={k}"))
}

/// The Newton caps of the budget sweep: 1, 2, 4, ... below `m - 1`, then `m - 1` and `m`, where
/// `m` is the most iterations any step of the default run took. Cap `m` repeats the default run
/// (no step needs more); cap `m - 1` stops the hardest step(s) one iteration short, so it binds.
/// Fixed caps would compare two identical runs whenever no step needs the smaller one.
pub fn newton_caps(m: u32) -> Vec<f64> {
    let mut caps: Vec<f64> = (0..).map(|k| 2f64.powi(k)).take_while(|&c| c < f64::from(m.saturating_sub(1))).collect();
    if m >= 2 {
        caps.push(f64::from(m - 1));
    }
    caps.push(f64::from(m.max(1)));
    caps
}

/// The caps of the Zhang-Hibler sweep of the evidence (comparison only).
const ZHANG_HIBLER_CAPS: [f64; 6] = [1.0, 2.0, 4.0, 8.0, 16.0, 32.0];

/// What the check's runs measured.
struct Measured {
    /// The default run: its summary, whether it completed, and why not.
    default_summary: icepic_solver::Summary,
    default_completed: bool,
    default_status: String,
    /// The most iterations a step of the default run took, and the Newton caps' sweep.
    most: u32,
    newton: Vec<BudgetRow>,
    /// The Newton sweep (and at the standard level the Zhang-Hibler one) as evidence.
    budget_table: Table,
    /// The Zhang-Hibler + SOR sweep over the linear tolerance, and its evidence.
    sor: Vec<BudgetRow>,
    sor_table: Table,
    pseudo_tolerance: f64,
    /// The residual histories of the hard steps, or why the run stopped.
    hard: Result<Vec<StepHistory>, RunError>,
}

pub fn check(level: Level) -> Vec<CheckResult> {
    let m = measure(level);
    vec![every_step(&m), iteration_budget(&m), linear_tolerance(&m), hard_steps_converge(&m)]
}

fn measure(level: Level) -> Measured {
    let scene = runner::base_case(level);
    let default_run = runner::run(&scene);
    let most = default_run.summary.max_pseudo_iterations;
    let caps = newton_caps(most);
    let newton = budget_sweep(&scene, &caps, cap);
    // The paper's iteration beside it, at the standard level and above (cost).
    let thorough = matches!(level, Level::Standard | Level::Full);
    let zh_scene = runner::set(&scene, "solver.nonlinear=\"zhang_hibler\"");
    let mut t = table();
    budget_table(&newton, "newton", "max_pseudo_iterations", &mut t);
    if thorough {
        budget_table(
            &budget_sweep(&zh_scene, &ZHANG_HIBLER_CAPS, cap),
            "zhang_hibler",
            "max_pseudo_iterations",
            &mut t,
        );
    }
    // The paper's solver with its linear solver: 3 steps of 8 pseudo-time iterations (point SOR
    // needs its full 2000 sweeps in stiff ice, ~1e9 node updates a step).
    let sor_scene = runner::set(&zh_scene, "solver.linear=\"sor\"");
    let sor_scene = runner::set(&runner::set(&sor_scene, "time.duration=3"), "solver.max_pseudo_iterations=8");
    // The quick tiers stop at 1e-3: the 1e-4 sweep alone is ~1e5 SOR sweeps, most of the
    // check's cost, for a value that is only reported.
    let tols: &[f64] = if thorough { &[1e-2, 1e-3, 1e-4, 1e-5] } else { &[1e-2, 1e-3] };
    let sor = budget_sweep(&sor_scene, tols, |s, tol| runner::set(s, &format!("solver.linear_tolerance={tol:e}")));
    let mut ts = table();
    budget_table(&sor, "zhang_hibler + sor", "linear_tolerance", &mut ts);
    Measured {
        default_completed: default_run.completed(),
        default_status: default_run.status(),
        default_summary: default_run.summary,
        most,
        newton,
        budget_table: t,
        sor,
        sor_table: ts,
        pseudo_tolerance: scene.solver.pseudo_tolerance,
        hard: hard_steps(&scene),
    }
}

fn every_step(m: &Measured) -> CheckResult {
    let s = &m.default_summary;
    CheckResult::new(
        CHECK,
        "solver_convergence.every_step",
        "With the default settings (e0 = 1e-20, dt = 1 s) every step's nonlinear loop ends below its tolerance.",
        "steps whose loop ended above the tolerance",
        s.unconverged_solves as f64,
        Expected::AtMost { bound: 0.0 },
        "every step converged; a step at its limit is counted, never silent",
    )
    .metric("max_iterations", s.max_pseudo_iterations as f64)
    .metric("mean_iterations", s.mean_pseudo_iterations)
    .metric("max_final_residual_m_s", s.max_final_residual)
    .require(m.default_completed, format!("the run stopped: {}", m.default_status))
}

fn iteration_budget(m: &Measured) -> CheckResult {
    let (newton, most) = (&m.newton, m.most);
    let last = newton.last().expect("caps are not empty");
    let short = (newton.len() >= 2).then(|| &newton[newton.len() - 2]);
    CheckResult::new(
        CHECK,
        "solver_convergence.iteration_budget",
        &format!("Stopping the hardest steps one Newton iteration short of convergence (cap {} against the {most} the default run needed at most) changes the peak force by less than 0.5 %: the iteration count is not what sets the peak. The cap one short must bind (leave unconverged steps) and the full one converge every step (the paper's Zhang-Hibler iteration beside it at the standard level, for comparison).", most.saturating_sub(1)),
        "relative change of the peak between caps m - 1 and m, m the most iterations of a step",
        last.change,
        Expected::AtMost { bound: SETTLED },
        "0.5 % on the peak force",
    )
    .with_rounding(Rounding::RoundOff)
    .with_evidence(m.budget_table.clone())
    .metric("most_iterations", f64::from(most))
    .require(last.unconverged_steps == 0, "the cap m still leaves unconverged steps")
    .require(
        short.is_some_and(|r| r.unconverged_steps > 0),
        "cannot check: the cap m - 1 does not bind (no step ended unconverged), so the two caps give the same run",
    )
}

fn linear_tolerance(m: &Measured) -> CheckResult {
    CheckResult::new(
        CHECK,
        "solver_convergence.linear_tolerance",
        "The paper's scheme (Zhang-Hibler with point SOR, 8 pseudo-time iterations): the peak force over 3 steps against the SOR tolerance.",
        "relative change of the peak between the last two tolerances",
        m.sor.last().map_or(f64::NAN, |r| r.change),
        Expected::Report,
        "reported: the paper's scheme is the baseline, not the default",
    )
    .with_evidence(m.sor_table.clone())
}

fn hard_steps_converge(m: &Measured) -> CheckResult {
    let mut th = Table::new(&["step", "t_s", "iterations", "final_residual_m_s", "history_m_s"]);
    let (found, worst, error) = match &m.hard {
        Ok(h) => {
            for s in h {
                let hist: Vec<String> = s.residual.iter().map(|r| format!("{r:.1e}")).collect();
                th.push(vec![
                    format!("{} ({})", s.step, s.label).into(),
                    s.t.into(),
                    (s.residual.len() - 1).into(),
                    (*s.residual.last().unwrap_or(&f64::NAN)).into(),
                    hist.join(" ").into(),
                ]);
            }
            let worst = h.iter().map(|s| *s.residual.last().unwrap_or(&f64::NAN)).fold(0.0, f64::max);
            (h.len(), worst, None)
        }
        Err(e) => (0, f64::NAN, Some(e)),
    };
    CheckResult::new(
        CHECK,
        "solver_convergence.hard_steps",
        "The hard steps (peak force; first packed ice at the structure) end with the residual below the tolerance.",
        "largest final scaled residual of those steps (m/s)",
        worst,
        Expected::AtMost { bound: m.pseudo_tolerance },
        "solver.pseudo_tolerance",
    )
    .with_rounding(Rounding::RoundOff)
    .with_evidence(th)
    .require(found > 0, "no hard step was found")
    .require(error.is_none(), format!("the run stopped: {}", error.map(ToString::to_string).unwrap_or_default()))
}

// ---------------------------------------------------------------------------------------------
// The evidence: budget sweeps and residual histories of hard steps (plain data).

/// One run of a budget sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BudgetRow {
    /// The knob's value (iteration cap, or linear tolerance in m/s).
    pub setting: f64,
    pub peak_fx: f64,
    pub peak_time: f64,
    /// |peak - previous row's peak| / previous, NaN for the first row.
    pub change: f64,
    pub unconverged_steps: usize,
    pub mean_iterations: f64,
    pub total_sweeps: u64,
    pub wall_seconds: f64,
    /// The run's error, if it stopped.
    pub error: Option<String>,
}

/// Run `scene` once per setting, each changed by `apply(scene, setting)`.
pub fn budget_sweep(scene: &Scene, settings: &[f64], apply: impl Fn(&Scene, f64) -> Scene) -> Vec<BudgetRow> {
    let mut rows: Vec<BudgetRow> = Vec::new();
    for &setting in settings {
        let s = apply(scene, setting);
        let row = match Simulation::run(&s, |_, _| {}) {
            Ok(out) => {
                let Peak { value: peak_fx, t: peak_time } = peak_fx(&out.forces);
                let sum = &out.summary;
                BudgetRow {
                    setting,
                    peak_fx,
                    peak_time,
                    change: f64::NAN,
                    unconverged_steps: sum.unconverged_solves,
                    mean_iterations: sum.mean_pseudo_iterations,
                    total_sweeps: out.diagnostics.iter().map(|d| d.momentum.total_sweeps).sum(),
                    wall_seconds: sum.wall_seconds,
                    error: None,
                }
            }
            Err(e) => BudgetRow {
                setting,
                peak_fx: f64::NAN,
                peak_time: f64::NAN,
                change: f64::NAN,
                unconverged_steps: 0,
                mean_iterations: f64::NAN,
                total_sweeps: 0,
                wall_seconds: f64::NAN,
                error: Some(e.to_string()),
            },
        };
        rows.push(row);
    }
    for k in 1..rows.len() {
        rows[k].change = (rows[k].peak_fx - rows[k - 1].peak_fx).abs() / rows[k - 1].peak_fx.abs();
    }
    rows
}

/// The nonlinear residual history of one step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepHistory {
    pub label: String,
    pub step: usize,
    pub t: f64,
    /// Scaled residual (m/s) before the first and after every iteration.
    pub residual: Vec<f64>,
}

/// Concentration from which the ice next to the structure counts as packed. With K = 20 the
/// pressure rises e-fold per 0.05 of concentration, so the ice stops compacting just short of
/// 1 and ridging (which caps at exactly 1) is rare at P* = 15 kPa (section 3: "no detectable
/// ridging"); 0.98 is the first state the base case reaches that is as packed as it gets.
pub const PACKED: f64 = 0.98;

/// Residual histories of the step of the peak force and of the first step with packed ice
/// (concentration >= [`PACKED`]) in a cell touching the structure.
pub fn hard_steps(scene: &Scene) -> Result<Vec<StepHistory>, RunError> {
    let mut packed: Option<StepHistory> = None;
    let mut best: Option<(f64, StepHistory)> = None;
    Simulation::run_with(scene, |sim, _, rec| {
        let history = |label: &str| StepHistory {
            label: label.into(),
            step: rec.diagnostics.step,
            t: rec.force.t,
            residual: rec.diagnostics.momentum.residual_history.clone(),
        };
        if packed.is_none() && packed_at_structure(sim) {
            packed = Some(history("first step with packed ice (A >= 0.98) at the structure"));
        }
        // The peak's step: the first of the largest Fx, as force_metrics::peak_fx.
        if best.as_ref().is_none_or(|(f, _)| rec.force.fx > *f) {
            best = Some((rec.force.fx, history("step of the peak force")));
        }
        ControlFlow::Continue(())
    })
    .map_err(|stopped| stopped.error)?;
    Ok(best.map(|b| b.1).into_iter().chain(packed).collect())
}

fn packed_at_structure(sim: &Simulation) -> bool {
    let g = *sim.grid();
    (0..g.nx).any(|i| {
        (0..g.ny)
            .any(|j| sim.ice().concentration[g.cell(i, j)] >= PACKED && g.corners(i, j).iter().any(|&n| sim.mask()[n]))
    })
}
