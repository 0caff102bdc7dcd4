//! Check: the momentum solve converges, shown rather than asserted (NOTES.md pitfalls).
//!
//! Claims, on the reduced base case of the level:
//! - `every_step`: with the default settings every step's nonlinear loop ends below its
//!   tolerance (`solver.pseudo_tolerance`, round-off allowance included, momentum.rs);
//! - `iteration_budget`: the peak force against the cap on nonlinear iterations (1, 2, ..., 32)
//!   settles: the last two caps agree within 0.5 % and the last converges every step. The
//!   evidence has the same sweep for the paper's Zhang-Hibler iteration, for comparison;
//! - `linear_tolerance` (reported): the Zhang-Hibler iteration with the paper's point SOR, the
//!   peak force against the SOR tolerance;
//! - `hard_steps`: the residual histories of the step of the peak force and of the first step
//!   with packed ice at the structure end below the tolerance.

use icepic_solver::Scene;

use crate::convergence::{budget_sweep, hard_steps, BudgetRow};
use crate::report::{CheckResult, Expected, Rounding, Table};
use crate::runner::{self, Level};

const CHECK: &str = "solver_convergence";
/// Issue #10: the peak force "until it changes by less than 0.5 %".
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

pub fn check(level: Level) -> Vec<CheckResult> {
    let scene = runner::base_case(level);
    let caps = [1.0, 2.0, 4.0, 8.0, 16.0, 32.0];
    let newton = budget_sweep(&scene, &caps, cap);
    // The paper's iteration beside it, at the standard level and above (cost).
    let thorough = matches!(level, Level::Standard | Level::Full);
    let zh_scene = runner::set(&scene, "solver.nonlinear=\"zhang_hibler\"");
    let mut t = table();
    budget_table(&newton, "newton", "max_pseudo_iterations", &mut t);
    if thorough {
        budget_table(&budget_sweep(&zh_scene, &caps, cap), "zhang_hibler", "max_pseudo_iterations", &mut t);
    }

    let default_run = runner::run(&scene);
    let every = CheckResult::new(
        CHECK,
        "solver_convergence.every_step",
        "With the default settings (e0 = 1e-20, dt = 1 s) every step's nonlinear loop ends below its tolerance.",
        "steps whose loop ended above the tolerance",
        default_run.summary.unconverged_solves as f64,
        Expected::AtMost { bound: 0.0 },
        "issue #10: every step converged; a step at its limit is counted, never silent",
    )
    .metric("max_iterations", default_run.summary.max_pseudo_iterations as f64)
    .metric("mean_iterations", default_run.summary.mean_pseudo_iterations)
    .metric("max_final_residual_m_s", default_run.summary.max_final_residual)
    .require(default_run.completed(), format!("the run stopped: {}", default_run.status()));

    let last = newton.last().expect("caps are not empty");
    let budget = CheckResult::new(
        CHECK,
        "solver_convergence.iteration_budget",
        "The peak force settles as the cap on Newton iterations grows: the last two caps agree within 0.5 % and the last converges every step (the paper's Zhang-Hibler iteration beside it, for comparison).",
        "relative change of the peak between the last two caps",
        last.change,
        Expected::AtMost { bound: SETTLED },
        "issue #10: until the peak changes by less than 0.5 %",
    )
    .with_rounding(Rounding::WithinBound)
    .with_evidence(t)
    .require(last.unconverged_steps == 0, "the largest cap still leaves unconverged steps");

    // The paper's solver with its linear solver: 3 steps of 8 pseudo-time iterations (point SOR
    // needs its full 2000 sweeps in stiff ice, ~1e9 node updates a step).
    let sor_scene = runner::set(&zh_scene, "solver.linear=\"sor\"");
    let sor_scene = runner::set(&runner::set(&sor_scene, "time.duration=3"), "solver.max_pseudo_iterations=8");
    let tols: &[f64] = if thorough { &[1e-2, 1e-3, 1e-4, 1e-5] } else { &[1e-2, 1e-4] };
    let sor = budget_sweep(&sor_scene, tols, |s, tol| runner::set(s, &format!("solver.linear_tolerance={tol:e}")));
    let mut ts = table();
    budget_table(&sor, "zhang_hibler + sor", "linear_tolerance", &mut ts);
    let linear = CheckResult::new(
        CHECK,
        "solver_convergence.linear_tolerance",
        "The paper's scheme (Zhang-Hibler with point SOR, 8 pseudo-time iterations): the peak force over 3 steps against the SOR tolerance.",
        "relative change of the peak between the last two tolerances",
        sor.last().map_or(f64::NAN, |r| r.change),
        Expected::Report,
        "reported: the paper's scheme is the baseline, not the default",
    )
    .with_evidence(ts);

    let mut th = Table::new(&["step", "t_s", "iterations", "final_residual_m_s", "history_m_s"]);
    let tol = scene.solver.pseudo_tolerance;
    let (found, worst, error) = match hard_steps(&scene) {
        Ok(h) => {
            for s in &h {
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
    let hard_result = CheckResult::new(
        CHECK,
        "solver_convergence.hard_steps",
        "The hard steps (peak force; first packed ice at the structure) end with the residual below the tolerance.",
        "largest final scaled residual of those steps (m/s)",
        worst,
        Expected::AtMost { bound: tol },
        "solver.pseudo_tolerance",
    )
    .with_rounding(Rounding::WithinBound)
    .with_evidence(th)
    .require(found > 0, "no hard step was found")
    .require(error.is_none(), format!("the run stopped: {}", error.clone().unwrap_or_default()));
    vec![every, budget, linear, hard_result]
}
