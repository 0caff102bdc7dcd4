//! The numerical uncertainty of a scene's design force (the peak of Fx by the mask reaction,
//! [`crate::design_force`]), on demand for any scene: `icepic run SCENE --uncertainty`.
//!
//! Five runs of the scene, everything physical fixed:
//! - the grid ladder: cells of 2 dx, dx and dx/2 (dx the scene's `domain.cell_size`), at the
//!   scene's particles per cell and step, as the harness's grid study does
//!   (`checks/grid_convergence.rs`): the particle spacing, dx / sqrt(ppc), refines with the
//!   cells. The scene's own grid is the middle one, so the coarse one still resolves what the
//!   scene's author chose to resolve (2 dx) and the estimate covers a solution finer than theirs;
//!   the GCI rule of [`crate::check::gci`] (monotone: GCI_fine; oscillatory: 1.25 x range /
//!   |f_fine|; divergent: no estimate) gives the uncertainty of the dx/2 peak;
//! - one coarsening of each other ingredient alone, at the scene's grid: the particle spacing
//!   doubled (a quarter of the particles per cell) and the step doubled (`time.dt`, and
//!   `time.dt_max` when set). With the cell's effect (2 dx against dx) they say which of the
//!   three, coarsened by the same factor 2, moves the force most: the one that dominates.
//!
//! The runs go two at a time (rayon; a run's parallel stages share the pool and give the same
//! bits for any thread count, so the results do not depend on the number of threads), the
//! costliest first.

use std::time::Instant;

use icepic_solver::{Scene, SceneError, Simulation};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::check::gci::{gci, Convergence, Gci};
use crate::design_force::design_force;
use crate::json::nan_if_null;

/// What a run of the study coarsens.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Factor {
    /// The grid ladder (2 dx, dx, dx/2).
    Cell,
    /// Particle spacing doubled: particles per cell / 4.
    Particles,
    /// Time step doubled.
    Step,
}

impl Factor {
    pub fn name(self) -> &'static str {
        match self {
            Factor::Cell => "cell",
            Factor::Particles => "particles",
            Factor::Step => "step",
        }
    }
}

/// One run of the study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyRun {
    pub factor: Factor,
    pub cell_size_m: f64,
    pub particles_per_cell: f64,
    pub dt_s: f64,
    /// Peak Fx, mask reaction (N), and its time (s).
    #[serde(deserialize_with = "nan_if_null")]
    pub peak_newtons: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub peak_time_seconds: f64,
    pub peak_not_bracketed: bool,
    pub steps: usize,
    pub unconverged_solves: usize,
    /// Wall time of the run on its thread (s).
    pub wall_seconds: f64,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
}

/// The effect on the peak of coarsening one ingredient by a factor 2 at the scene's grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Effect {
    pub factor: Factor,
    /// (F coarsened - F scene) / F scene.
    #[serde(deserialize_with = "nan_if_null")]
    pub relative_change: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Uncertainty {
    pub quantity: String,
    /// The ladder's runs fine to coarse, then the particles' and the step's.
    pub runs: Vec<StudyRun>,
    /// The GCI of the ladder's peaks (steps = cell sizes, fine to coarse).
    pub gci: Ladder,
    /// The finest peak (N), its uncertainty (relative, by the rule of `gci.rs`) and the rule.
    #[serde(deserialize_with = "nan_if_null")]
    pub fine_newtons: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub relative_uncertainty: f64,
    pub rule: String,
    /// Whether the uncertainty is an estimate (the ladder converges and every run completed
    /// with every step converged).
    pub estimated: bool,
    /// The scene's own peak (N) and cell size (m).
    #[serde(deserialize_with = "nan_if_null")]
    pub scene_newtons: f64,
    pub scene_cell_size_m: f64,
    pub effects: Vec<Effect>,
    /// The factor whose coarsening moves the peak most.
    pub dominant: Factor,
    /// Wall time of the whole study (s) and the threads it ran on.
    pub wall_seconds: f64,
    pub threads: usize,
    /// What the study does not establish, in words.
    pub notes: Vec<String>,
}

/// The numbers of [`Gci`] that the study shows, NaN written as `null` and read back as NaN
/// ([`crate::json`]), so that `uncertainty.json` reads back whatever the ladder did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ladder {
    pub convergence: Convergence,
    /// Convergence ratio R = e21 / e32.
    #[serde(deserialize_with = "nan_if_null")]
    pub ratio: f64,
    /// Observed order p.
    #[serde(deserialize_with = "nan_if_null")]
    pub order: f64,
    /// Richardson-extrapolated peak (N).
    #[serde(deserialize_with = "nan_if_null")]
    pub extrapolated: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub gci_fine: f64,
    /// 1.25 x range / |f_fine|.
    #[serde(deserialize_with = "nan_if_null")]
    pub oscillation: f64,
    /// GCI_32 / (r21^p GCI_21): close to 1 in the asymptotic range.
    #[serde(deserialize_with = "nan_if_null")]
    pub asymptotic_ratio: f64,
}

impl From<&Gci> for Ladder {
    fn from(g: &Gci) -> Ladder {
        Ladder {
            convergence: g.convergence,
            ratio: g.ratio,
            order: g.order,
            extrapolated: g.extrapolated,
            gci_fine: g.gci_fine,
            oscillation: g.oscillation,
            asymptotic_ratio: g.asymptotic_ratio,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum UncertaintyError {
    #[error("the uncertainty study's {what} run ({key}) is not a valid scene: {source}")]
    Scene { what: &'static str, key: String, source: Box<SceneError> },
    #[error("could not start {0} threads: {1}")]
    Threads(usize, String),
}

/// The five scenes of the study: (factor, scene), the ladder fine to coarse first.
pub fn plan(scene: &Scene) -> Result<Vec<(Factor, Scene)>, UncertaintyError> {
    let (dx, ppc, dt) = (scene.domain.cell_size, scene.ice.particles_per_cell, scene.time.dt);
    let with = |what: &'static str, sets: Vec<String>| {
        scene.with_overrides(&sets).map_err(|source| UncertaintyError::Scene {
            what,
            key: sets.join(" "),
            source: Box::new(source),
        })
    };
    let mut step = vec![format!("time.dt={}", 2.0 * dt)];
    if let Some(m) = scene.time.dt_max {
        step.push(format!("time.dt_max={}", 2.0 * m));
    }
    Ok(vec![
        (Factor::Cell, with("dx/2", vec![format!("domain.cell_size={}", 0.5 * dx)])?),
        (Factor::Cell, scene.clone()),
        (Factor::Cell, with("2 dx", vec![format!("domain.cell_size={}", 2.0 * dx)])?),
        (Factor::Particles, with("particles", vec![format!("ice.particles_per_cell={}", 0.25 * ppc)])?),
        (Factor::Step, with("step", step)?),
    ])
}

fn run_one(factor: Factor, scene: &Scene) -> StudyRun {
    let clock = Instant::now();
    let (forces, steps, unconverged, error) =
        match Simulation::run_with(scene, |_, _, _| std::ops::ControlFlow::Continue(())) {
            Ok(o) => (o.forces, o.summary.steps, o.summary.unconverged_solves, None),
            Err(stopped) => {
                let o = stopped.output;
                (o.forces, o.summary.steps, o.summary.unconverged_solves, Some(stopped.error.to_string()))
            }
        };
    let d = design_force(&forces);
    StudyRun {
        factor,
        cell_size_m: scene.domain.cell_size,
        particles_per_cell: scene.ice.particles_per_cell,
        dt_s: scene.time.dt,
        peak_newtons: d.peak_newtons,
        peak_time_seconds: d.peak_time_seconds,
        peak_not_bracketed: d.peak_not_bracketed(),
        steps,
        unconverged_solves: unconverged,
        wall_seconds: clock.elapsed().as_secs_f64(),
        error,
    }
}

/// Run the study on `threads` threads (`on_done(run)` as each run ends).
pub fn estimate(
    scene: &Scene,
    threads: usize,
    on_done: impl Fn(&StudyRun) + Sync,
) -> Result<Uncertainty, UncertaintyError> {
    let plan = plan(scene)?;
    let clock = Instant::now();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| UncertaintyError::Threads(threads, e.to_string()))?;
    // The plan's order is the costliest first (dx/2 is 4x the cells), so that the two threads
    // end together; par_iter keeps the plan's order in its result.
    let runs: Vec<StudyRun> = pool.install(|| {
        plan.par_iter()
            .with_max_len(1)
            .map(|(factor, s)| {
                let r = run_one(*factor, s);
                on_done(&r);
                r
            })
            .collect()
    });
    Ok(summarise(runs, clock.elapsed().as_secs_f64(), threads))
}

/// The study's numbers from its five runs (in the order of [`plan`]).
pub fn summarise(runs: Vec<StudyRun>, wall_seconds: f64, threads: usize) -> Uncertainty {
    let h = [runs[0].cell_size_m, runs[1].cell_size_m, runs[2].cell_size_m];
    let f = [runs[0].peak_newtons, runs[1].peak_newtons, runs[2].peak_newtons];
    let g = gci(h, f);
    let scene = f[1];
    let rel = |x: f64| (x - scene) / scene;
    let effects = vec![
        Effect { factor: Factor::Cell, relative_change: rel(f[2]) },
        Effect { factor: Factor::Particles, relative_change: rel(runs[3].peak_newtons) },
        Effect { factor: Factor::Step, relative_change: rel(runs[4].peak_newtons) },
    ];
    let dominant = effects
        .iter()
        .max_by(|a, b| a.relative_change.abs().total_cmp(&b.relative_change.abs()))
        .map_or(Factor::Cell, |e| e.factor);
    let clean = runs.iter().all(|r| r.error.is_none() && r.unconverged_solves == 0);
    let mut notes = Vec::new();
    if g.convergence == Convergence::Divergent {
        notes.push(
            "the three peaks do not converge (their differences do not shrink from 2 dx to dx/2): no uncertainty \
             can be stated at these grids; the number shown is the formula's GCI_fine and estimates nothing"
                .to_string(),
        );
    }
    for r in runs.iter().filter(|r| r.error.is_some() || r.unconverged_solves > 0) {
        notes.push(format!(
            "the {} run (dx {} m, {} particles per cell, dt {} s) {}",
            r.factor.name(),
            r.cell_size_m,
            r.particles_per_cell,
            r.dt_s,
            match &r.error {
                Some(e) => format!("stopped early: {e}"),
                None => format!("has {} unconverged step(s)", r.unconverged_solves),
            }
        ));
    }
    if runs.iter().any(|r| r.peak_not_bracketed) {
        notes.push("in at least one run the peak is at the end of the run (not bracketed): run longer".to_string());
    }
    notes.push(
        "the cell's effect is that of the cells and the particle spacing together (particles per cell fixed); \
         the step is not refined on the ladder, so the ladder's uncertainty holds the step's error at the scene's dt"
            .to_string(),
    );
    Uncertainty {
        quantity: "peak Fx, mask reaction (method a)".into(),
        fine_newtons: f[0],
        relative_uncertainty: g.uncertainty(),
        rule: g.uncertainty_rule().into(),
        estimated: clean && g.convergence != Convergence::Divergent,
        gci: Ladder::from(&g),
        scene_newtons: scene,
        scene_cell_size_m: h[1],
        effects,
        dominant,
        wall_seconds,
        threads,
        notes,
        runs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(factor: Factor, dx: f64, peak: f64) -> StudyRun {
        StudyRun {
            factor,
            cell_size_m: dx,
            particles_per_cell: 30.0,
            dt_s: 1.0,
            peak_newtons: peak,
            peak_time_seconds: 100.0,
            peak_not_bracketed: false,
            steps: 300,
            unconverged_solves: 0,
            wall_seconds: 1.0,
            error: None,
        }
    }

    /// The README's 20 / 10 / 5 m circle peaks (0.383 / 0.371 / 0.367 MN) converge monotonically;
    /// the particles' and the step's runs moving the peak less than the cell's, the cell dominates.
    #[test]
    fn a_monotone_ladder_gives_gci_fine_and_the_largest_effect_dominates() {
        let u = summarise(
            vec![
                run(Factor::Cell, 5.0, 0.367e6),
                run(Factor::Cell, 10.0, 0.371e6),
                run(Factor::Cell, 20.0, 0.383e6),
                run(Factor::Particles, 10.0, 0.369e6),
                run(Factor::Step, 10.0, 0.372e6),
            ],
            1.0,
            2,
        );
        assert_eq!(u.gci.convergence, Convergence::Monotone);
        assert_eq!(u.relative_uncertainty, u.gci.gci_fine);
        assert!(u.estimated);
        let back: Uncertainty = serde_json::from_str(&serde_json::to_string(&u).unwrap()).unwrap();
        assert_eq!(back, u, "uncertainty.json reads back");
        assert_eq!(u.dominant, Factor::Cell);
        assert_eq!((u.fine_newtons, u.scene_newtons, u.scene_cell_size_m), (0.367e6, 0.371e6, 10.0));
    }

    #[test]
    fn a_divergent_ladder_or_an_unconverged_run_is_no_estimate() {
        let mut runs = vec![
            run(Factor::Cell, 5.0, 0.30e6),
            run(Factor::Cell, 10.0, 0.36e6),
            run(Factor::Cell, 20.0, 0.37e6),
            run(Factor::Particles, 10.0, 0.2e6),
            run(Factor::Step, 10.0, 0.36e6),
        ];
        let u = summarise(runs.clone(), 1.0, 2);
        assert_eq!(u.gci.convergence, Convergence::Divergent);
        assert!(!u.estimated && u.notes[0].contains("do not converge"));
        assert_eq!(u.dominant, Factor::Particles);
        runs[0] = run(Factor::Cell, 5.0, 0.359e6);
        runs[4].unconverged_solves = 3;
        let u = summarise(runs, 1.0, 2);
        assert_eq!(u.gci.convergence, Convergence::Monotone);
        assert!(!u.estimated && u.notes.iter().any(|n| n.contains("3 unconverged")), "{:?}", u.notes);
    }
}
