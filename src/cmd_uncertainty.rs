//! `icepic run SCENE --uncertainty`: the design force with its numerical uncertainty
//! (`icepic_harness::uncertainty`), as text, JSON (inside `--json`), and with `--out` the files
//! `uncertainty.json` and `uncertainty.{png,svg}`.

use std::path::Path;

use icepic_harness::uncertainty::{self, Uncertainty};
use icepic_solver::Scene;

use crate::error::FileError;

/// Two runs at a time: the machine's cores, at most 2 (the study has two long runs, dx/2 and dx).
fn threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get()).min(2)
}

/// Why the uncertainty study failed: its scenes (exit code 2) or its files (1).
#[derive(Debug, thiserror::Error)]
pub enum EstimateError {
    #[error(transparent)]
    Study(#[from] uncertainty::UncertaintyError),
    #[error(transparent)]
    File(#[from] FileError),
    #[error(transparent)]
    Write(#[from] icepic_harness::files::WriteError),
    #[error(transparent)]
    Figure(#[from] icepic_viz::figures::FigureError),
}

impl EstimateError {
    pub fn exit_code(&self) -> i32 {
        match self {
            EstimateError::Study(_) => 2,
            _ => 1,
        }
    }
}

/// Run the study, reporting each run on stderr, and write its files into `out` if given.
pub fn estimate(scene: &Scene, out: Option<&Path>) -> Result<Uncertainty, EstimateError> {
    let threads = threads();
    eprintln!("uncertainty: 5 runs (2 dx, dx, dx/2; particles / 4; dt x 2), {threads} at a time");
    let u = uncertainty::estimate(scene, threads, |r| {
        eprintln!(
            "uncertainty: {} run dx {} m, {} particles per cell, dt {} s: peak {:.4} MN ({:.1} s)",
            r.factor.name(),
            r.cell_size_m,
            r.particles_per_cell,
            r.dt_s,
            r.peak_newtons * 1e-6,
            r.wall_seconds
        )
    })?;
    if let Some(dir) = out {
        write(dir, &u)?;
    }
    Ok(u)
}

fn write(dir: &Path, u: &Uncertainty) -> Result<(), EstimateError> {
    use icepic_harness::files::write_atomic;
    crate::error::create_dir_all(dir)?;
    let json = serde_json::to_string_pretty(u).expect("the study serializes");
    write_atomic(&dir.join("uncertainty.json"), json.as_bytes())?;
    let pic = icepic_viz::figures::render(&icepic_viz::uncertainty::chart(u))?;
    write_atomic(&dir.join("uncertainty.png"), &pic.png)?;
    Ok(write_atomic(&dir.join("uncertainty.svg"), pic.svg.as_bytes())?)
}

/// The text block printed after the run's summary.
pub fn text(u: &Uncertainty) -> String {
    let mn = 1e-6;
    let g = &u.gci;
    let mut s = String::new();
    s.push_str(&format!(
        "uncertainty of the design force (peak Fx, mask reaction) over cells {} / {} / {} m:\n",
        g_h(u, 0),
        g_h(u, 1),
        g_h(u, 2)
    ));
    for r in &u.runs {
        s.push_str(&format!(
            "  {:<9} dx {:>6} m  ppc {:>5}  dt {:>5} s  peak {:.4} MN at t = {} s  ({} steps, {} unconverged, {:.1} s)\n",
            r.factor.name(),
            r.cell_size_m,
            r.particles_per_cell,
            r.dt_s,
            r.peak_newtons * mn,
            r.peak_time_seconds,
            r.steps,
            r.unconverged_solves,
            r.wall_seconds
        ));
    }
    s.push_str(&format!(
        "  {} (R = e21/e32 = {:.3}), observed order {:.2}, extrapolated {:.4} MN, GCI_fine {:.2} %\n",
        g.convergence.name(),
        g.ratio,
        g.order,
        g.extrapolated * mn,
        100.0 * g.gci_fine
    ));
    if u.estimated {
        s.push_str(&format!(
            "  design force {:.4} MN +/- {:.1} % ({}) at dx = {} m; the scene's own dx = {} m gives {:.4} MN{}\n",
            u.fine_newtons * mn,
            100.0 * u.relative_uncertainty,
            u.rule,
            g_h(u, 0),
            u.scene_cell_size_m,
            u.scene_newtons * mn,
            if g.convergence == icepic_harness::check::gci::Convergence::Monotone {
                format!(
                    ", {:+.1} % from the extrapolated value",
                    100.0 * (u.scene_newtons - g.extrapolated) / g.extrapolated
                )
            } else {
                String::new()
            }
        ));
    } else {
        s.push_str(&format!(
            "  NO ESTIMATE: the numerical uncertainty of {:.4} MN (dx = {} m) is not established (see the notes)\n",
            u.fine_newtons * mn,
            g_h(u, 0)
        ));
    }
    let effects: Vec<String> =
        u.effects.iter().map(|e| format!("{} {:+.2} %", e.factor.name(), 100.0 * e.relative_change)).collect();
    s.push_str(&format!(
        "  coarsened x2 at dx = {} m: {}; dominant: {}\n",
        u.scene_cell_size_m,
        effects.join(", "),
        u.dominant.name()
    ));
    for n in &u.notes {
        s.push_str(&format!("  note: {n}\n"));
    }
    s.push_str(&format!("  wall {:.1} s on {} thread(s)\n", u.wall_seconds, u.threads));
    s
}

fn g_h(u: &Uncertainty, k: usize) -> f64 {
    u.runs[k].cell_size_m
}
