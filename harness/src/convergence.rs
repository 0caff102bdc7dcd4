//! Evidence that the momentum solve converges: the peak force against the nonlinear iteration
//! budget and the linear tolerance, and the residual histories of hard steps. Plain data;
//! [`crate::solver_convergence`] turns it into check results (the stress against the yield
//! surface as iterations grow is `stress_ratio.balanced`).

use icepic_solver::force::ForceSample;
use icepic_solver::{Scene, Simulation};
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

/// Concentration from which the ice next to the structure counts as packed. With K = 20 the
/// pressure rises e-fold per 0.05 of concentration, so the ice stops compacting just short of
/// 1 and ridging (which caps at exactly 1) is rare at P* = 15 kPa (section 3: "no detectable
/// ridging"); 0.98 is the first state the base case reaches that is as packed as it gets.
pub const PACKED: f64 = 0.98;

/// Residual histories of the step of the peak force and of the first step with packed ice
/// (concentration >= [`PACKED`]) in a cell touching the structure.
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
            packed = Some(history("first step with packed ice (A >= 0.98) at the structure"));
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
        (0..g.ny)
            .any(|j| sim.fields.concentration[g.cell(i, j)] >= PACKED && g.corners(i, j).iter().any(|&n| sim.mask[n]))
    })
}
