//! `icepic run`: run a scene (default: the paper's base case), print its summary, and with
//! `--out` write the run file (`run.mcap`, through `icepic_harness::record`), the resolved scene,
//! optionally `force.csv` and the figures (`--plot`, through `cmd_plot`).

use std::path::{Path, PathBuf};

use icepic_harness::design_force::{design_force, DesignForce};
use icepic_solver::{RunError, Scene, SceneError};

use crate::error::FileError;

#[derive(clap::Args)]
pub struct RunArgs {
    /// Scene file (TOML); omit for the built-in base case.
    pub scene: Option<PathBuf>,
    /// Override one key, e.g. --set rheology.friction_angle_deg=35 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Write run.mcap (force history, diagnostics, scene, provenance) and scene.toml here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write force.csv into the --out folder.
    #[arg(long, requires = "out")]
    pub csv: bool,
    /// Print one JSON object with the summary to stdout.
    #[arg(long)]
    pub json: bool,
    /// Also draw the figures (as `icepic plot`) into the --out folder, fields at the force peak.
    #[arg(long, requires = "out")]
    pub plot: bool,
    /// Keep a run with unconverged momentum steps: write its files and exit 0. Without it such
    /// a run writes nothing and exits 1.
    #[arg(long)]
    pub allow_unconverged: bool,
    /// Also estimate the force's numerical uncertainty: the scene at 2 dx, dx and dx/2 (GCI)
    /// and at half the particles per cell and twice the step (see `icepic_harness::uncertainty`).
    #[arg(long)]
    pub uncertainty: bool,
}

/// What `icepic run --json` prints: the solver's summary keys, the design force, and whether
/// every step converged.
#[derive(serde::Serialize)]
struct RunJson<'a> {
    #[serde(flatten)]
    summary: &'a icepic_solver::Summary,
    design_force: &'a DesignForce,
    converged: bool,
    /// Whether the files of --out were written.
    files_written: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    uncertainty: Option<&'a icepic_harness::uncertainty::Uncertainty>,
}

/// Why the scene to run could not be loaded (exit code 2).
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error(transparent)]
    File(#[from] FileError),
    #[error("{}: {source}", .path.display())]
    Parse { path: PathBuf, source: Box<SceneError> },
    /// A `--set` override does not apply.
    #[error(transparent)]
    Override(Box<SceneError>),
}

/// Why the files of `--out` could not be written (exit code 1).
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error(transparent)]
    File(#[from] FileError),
    #[error(transparent)]
    Record(#[from] icepic_harness::record::RecordingError),
    #[error(transparent)]
    Write(#[from] icepic_harness::files::WriteError),
}

/// Load a scene file (or the default) and apply `--set` overrides.
pub fn load_scene(path: Option<&Path>, set: &[String]) -> Result<Scene, LoadError> {
    let scene = match path {
        None => Scene::default(),
        Some(p) => {
            let text = crate::error::read_to_string(p)?;
            Scene::from_toml(&text).map_err(|e| LoadError::Parse { path: p.to_path_buf(), source: Box::new(e) })?
        }
    };
    scene.with_overrides(set).map_err(|e| LoadError::Override(Box::new(e)))
}

pub fn run(args: RunArgs) -> i32 {
    let scene = match load_scene(args.scene.as_deref(), &args.set) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    // The study's scenes are checked before the run, so that a scene the study cannot refine
    // or coarsen (2 dx not a divisor of the domain, say) fails at once.
    if args.uncertainty {
        if let Err(e) = icepic_harness::uncertainty::plan(&scene) {
            eprintln!("error: {e}");
            return 2;
        }
    }
    let bar = progress_bar(scene.steps() as u64);
    let result = icepic_harness::record::capture::run_capturing(&scene, args.plot, |k, _| bar.set_position(k as u64));
    bar.finish_and_clear();
    let (out, capture) = match result {
        Ok(o) => o,
        Err(RunError::Scene(e)) => {
            eprintln!("error: {e}");
            return 2;
        }
        Err(e) => {
            eprintln!("error: {e}");
            return 1;
        }
    };
    let s = &out.summary;
    let design = design_force(&out.forces);
    let converged = s.unconverged_solves == 0;
    let keep = converged || args.allow_unconverged;
    let mut files_written = false;
    if let (Some(dir), true) = (&args.out, keep) {
        if let Err(e) = write_outputs(dir, &scene, &out, &capture.snapshots, &args) {
            eprintln!("error: {e}");
            return 1;
        }
        if let Some(fields) = capture.peak.as_ref().filter(|_| args.plot) {
            if let Err(e) = crate::cmd_plot::write_run_figures(dir, &scene, &out, fields) {
                eprintln!("error: {e}");
                return 1;
            }
        }
        files_written = true;
    }
    let uncertainty = if args.uncertainty && keep {
        match crate::cmd_uncertainty::estimate(&scene, args.out.as_deref()) {
            Ok(u) => Some(u),
            Err(e) => {
                eprintln!("error: {e}");
                return e.exit_code();
            }
        }
    } else {
        None
    };
    if args.json {
        let j =
            RunJson { summary: s, design_force: &design, converged, files_written, uncertainty: uncertainty.as_ref() };
        println!("{}", serde_json::to_string_pretty(&j).expect("summary serializes"));
    } else {
        print_summary(s, &design);
        if let Some(u) = &uncertainty {
            print!("{}", crate::cmd_uncertainty::text(u));
        }
    }
    if let Some(w) = design.warning() {
        eprintln!("warning: {w}");
    }
    if !converged {
        eprintln!(
            "{}: {} step(s) ended with the nonlinear loop above solver.pseudo_tolerance, at its iteration limit or stalled (largest residual {:.3e} m/s)",
            if keep { "warning" } else { "error" },
            s.unconverged_solves,
            s.max_final_residual
        );
        if !keep {
            eprintln!(
                "error: the force of an unconverged run is not a solution of the model: {}exit 1; pass --allow-unconverged to keep it",
                if args.out.is_some() { "no file written, " } else { "" }
            );
            return 1;
        }
    }
    0
}

/// The text summary: the design force first, then the other method, the sign convention, the
/// solver's tallies.
fn print_summary(s: &icepic_solver::Summary, d: &DesignForce) {
    println!(
        "design force Fx          {:>10.4} MN at t = {} s  (method (a), mask reaction: the resultant of all ice stresses on the structure)",
        d.peak_newtons / 1e6,
        d.peak_time_seconds
    );
    println!(
        "other method             {:>10.4} MN at t = {} s  (method (b), -sigma_xx along the upstream face; {:+.1} % from (a))",
        d.other_peak_newtons / 1e6,
        d.other_peak_time_seconds,
        100.0 * d.other_relative_difference
    );
    println!("sign convention          {}", d.sign_convention);
    println!(
        "final Fx                 {:>10.4} MN at t = {} s  (trend over the last {:.0} %: {:+.2e} MN/s){}",
        d.final_newtons / 1e6,
        d.final_time_seconds,
        100.0 * icepic_harness::design_force::FINAL_WINDOW,
        d.final_trend_newtons_per_second / 1e6,
        if d.peak_not_bracketed() { "  PEAK NOT BRACKETED" } else { "" }
    );
    println!("max |Fy|                 {:>10.4} MN", s.max_abs_fy_newtons / 1e6);
    println!("max stress at structure  {:>10.2} kN/m", s.max_stress_newtons_per_metre / 1e3);
    println!(
        "steps {}  wall {:.1} s  pseudo-iterations max {} mean {:.1}  unconverged {}",
        s.steps, s.wall_seconds, s.max_pseudo_iterations, s.mean_pseudo_iterations, s.unconverged_solves
    );
    println!(
        "ice volume drift {:.2e}  max final residual {:.2e} m/s",
        s.ice_volume_relative_drift, s.max_final_residual
    );
}

fn progress_bar(len: u64) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:40}] step {pos}/{len} eta {eta}")
            .expect("valid template"),
    );
    bar
}

/// Write `run.mcap`, `scene.toml` and (with `--csv`) `force.csv` into `dir`, each through a
/// temporary file and a rename; `run.mcap` first, and nothing if the run cannot be recorded.
fn write_outputs(
    dir: &Path,
    scene: &Scene,
    out: &icepic_solver::RunOutput,
    snapshots: &[icepic_harness::record::fields::FieldSnapshot],
    args: &RunArgs,
) -> Result<(), OutputError> {
    use icepic_harness::files::write_atomic;
    use icepic_harness::record::{self, Provenance, RecordingInput, SceneFile};
    let scene_file = match &args.scene {
        Some(p) => Some(SceneFile { name: p.display().to_string(), text: crate::error::read_to_string(p)? }),
        None => None,
    };
    let input =
        RecordingInput { scene, scene_file, overrides: &args.set, provenance: Provenance::current(), golden: None };
    let fields = icepic_harness::record::fields::channels(snapshots);
    let bytes = record::encode_with_channels(out, &input, &fields)?;
    crate::error::create_dir_all(dir)?;
    write_atomic(&dir.join("run.mcap"), &bytes)?;
    write_atomic(&dir.join("scene.toml"), scene.to_toml().as_bytes())?;
    if !args.csv {
        return Ok(());
    }
    let mut csv =
        String::from("t_s,fx_n,fy_n,fx_line_n,fy_line_n,max_stress_n_per_m,pseudo_iterations,residual_m_per_s\n");
    for (f, d) in out.forces.iter().zip(&out.diagnostics) {
        csv.push_str(&format!(
            "{},{:e},{:e},{:e},{:e},{:e},{},{:e}\n",
            f.t, f.fx, f.fy, f.fx_line, f.fy_line, f.max_stress, d.momentum.pseudo_iterations, d.momentum.residual
        ));
    }
    Ok(write_atomic(&dir.join("force.csv"), csv.as_bytes())?)
}
