//! Evidence that the momentum solve converges (issue: "a momentum solve that demonstrably
//! converges"): the peak force against the nonlinear iteration budget and the linear
//! tolerance, the residual histories of hard steps, and how consistent the stress is with the
//! yield surface as iterations grow. Plain data; [`crate::solver_convergence`] turns it into
//! check results.

use icepic_solver::force::ForceSample;
use icepic_solver::rheology::Gradients;
use icepic_solver::{Scene, Simulation, State};
use serde::{Deserialize, Serialize};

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

fn peak(forces: &[ForceSample]) -> (f64, f64) {
    forces.iter().fold((f64::NAN, f64::NAN), |(p, t), f| if !(f.fx <= p) { (f.fx, f.t) } else { (p, t) })
}

/// Run `scene` once per setting, each changed by `apply(scene, setting)`.
pub fn budget_sweep(scene: &Scene, settings: &[f64], apply: impl Fn(&Scene, f64) -> Scene) -> Vec<BudgetRow> {
    let mut rows: Vec<BudgetRow> = Vec::new();
    for &setting in settings {
        let s = apply(scene, setting);
        let row = match Simulation::run(&s, |_, _| {}) {
            Ok(out) => {
                let (peak_fx, peak_time) = peak(&out.forces);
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

/// Residual histories of the step of the peak force and of the first step with packed ice
/// (concentration 1 after ridging) in a cell touching the structure.
pub fn hard_steps(scene: &Scene) -> Result<Vec<StepHistory>, String> {
    let (mut sim, mut state) = Simulation::new(scene).map_err(|e| e.to_string())?;
    let mut packed: Option<StepHistory> = None;
    let mut best: Option<(f64, StepHistory)> = None;
    for _ in 0..scene.steps() {
        let rec = sim.step(&mut state).map_err(|e| e.to_string())?;
        let history = |label: &str| StepHistory {
            label: label.into(),
            step: rec.diagnostics.step,
            t: rec.force.t,
            residual: rec.diagnostics.momentum.residual_history.clone(),
        };
        if packed.is_none() && packed_at_structure(&sim) {
            packed = Some(history("first step with A = 1 at the structure"));
        }
        if best.as_ref().is_none_or(|(f, _)| rec.force.fx > *f) {
            best = Some((rec.force.fx, history("step of the peak force")));
        }
    }
    Ok(best.map(|b| b.1).into_iter().chain(packed).collect())
}

fn packed_at_structure(sim: &Simulation) -> bool {
    let g = sim.grid;
    (0..g.nx).any(|i| {
        (0..g.ny).any(|j| sim.fields.concentration[g.cell(i, j)] >= 1.0 && g.corners(i, j).iter().any(|&n| sim.mask[n]))
    })
}

/// Consistency with the yield surface after k iterations of one step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct YieldRow {
    pub iterations: u32,
    /// Plastic cells (ice present, Delta above 10 x the floor at iterate k).
    pub plastic_cells: usize,
    /// Fraction of them whose principal stresses -p -+ eta Delta, from Delta of iterate k and
    /// the viscosity of iterate k-1 (what the last linearisation balanced), stand in the
    /// passive ratio within 1 %.
    pub on_surface: f64,
    /// Largest relative deviation of that ratio from (1 + sin phi)/(1 - sin phi).
    pub max_deviation: f64,
    pub residual: f64,
}

/// Advance `scene` by `warm_steps` converged steps, then repeat the next step with iteration
/// caps `caps` (each from the same state) and measure [`YieldRow`].
pub fn yield_surface_study(scene: &Scene, warm_steps: usize, caps: &[u32]) -> Result<Vec<YieldRow>, String> {
    let (mut sim, mut state) = Simulation::new(scene).map_err(|e| e.to_string())?;
    for _ in 0..warm_steps {
        sim.step(&mut state).map_err(|e| e.to_string())?;
    }
    let iterate = |k: u32| -> Result<(Simulation, State, f64), String> {
        let (mut s, mut st) = (sim.clone(), state.clone());
        if k == 0 {
            return Ok((s, st, f64::NAN));
        }
        s.scene.solver.max_pseudo_iterations = k;
        s.scene.solver.pseudo_tolerance = f64::MIN_POSITIVE;
        let rec = s.step(&mut st).map_err(|e| e.to_string())?;
        Ok((s, st, rec.diagnostics.momentum.residual))
    };
    let kp = {
        let sin = scene.rheology.friction_angle_deg.to_radians().sin();
        (1.0 + sin) / (1.0 - sin)
    };
    let mut rows = Vec::new();
    for &k in caps {
        let (_, prev, _) = iterate(k - 1)?;
        let (sim_k, now, residual) = iterate(k)?;
        let g = sim_k.grid;
        let mc = sim_k.rheology;
        let (mut plastic, mut within, mut worst) = (0usize, 0usize, 0.0f64);
        for i in 0..g.nx {
            for j in 0..g.ny {
                let c = g.cell(i, j);
                let p = sim_k.pressure[c];
                let gk = Gradients::of_cell(&g, i, j, &now.u, &now.v);
                if p <= 0.0 || !mc.is_plastic(gk.delta(), 10.0) {
                    continue;
                }
                // k = 1 lags on u^n, which the step started from (the previous step's answer).
                // Principal stresses in the cell-mean sense, -p -+ eta Delta (rheology.rs).
                let gl = Gradients::of_cell(&g, i, j, &prev.u, &prev.v);
                let s = mc.eta(p, gl.delta()) * gk.delta();
                let (big, small) = (-p + s, -p - s);
                if big >= 0.0 {
                    continue; // tension cut-off active: excluded by the claim
                }
                let dev = ((small / big) - kp).abs() / kp;
                plastic += 1;
                within += usize::from(dev <= 0.01);
                worst = worst.max(dev);
            }
        }
        rows.push(YieldRow {
            iterations: k,
            plastic_cells: plastic,
            on_surface: if plastic > 0 { within as f64 / plastic as f64 } else { f64::NAN },
            max_deviation: worst,
            residual,
        });
    }
    Ok(rows)
}
