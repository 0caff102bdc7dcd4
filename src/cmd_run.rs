//! `icepic run`: run a scene (default: the paper's base case), print its summary, and with
//! `--out` write the run file (`run.mcap`, through `icepic_harness::record`), the resolved scene,
//! optionally `force.csv` and the figures (`--plot`, through `cmd_plot`).

use std::path::{Path, PathBuf};

use icepic_solver::{RunError, Scene};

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
}

/// Load a scene file (or the default) and apply `--set` overrides.
pub fn load_scene(path: Option<&Path>, set: &[String]) -> Result<Scene, String> {
    let scene = match path {
        None => Scene::default(),
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
            Scene::from_toml(&text).map_err(|e| format!("{}: {e}", p.display()))?
        }
    };
    scene.with_overrides(set).map_err(|e| e.to_string())
}

pub fn run(args: RunArgs) -> i32 {
    let scene = match load_scene(args.scene.as_deref(), &args.set) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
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
    if let Some(dir) = &args.out {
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
    }
    let s = &out.summary;
    if args.json {
        println!("{}", serde_json::to_string_pretty(s).expect("summary serializes"));
    } else {
        println!("peak Fx (mask reaction)  {:>10.4} MN at t = {} s", s.peak_fx_newtons / 1e6, s.peak_time_seconds);
        println!("peak Fx (face line)      {:>10.4} MN", s.peak_fx_line_newtons / 1e6);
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
    if s.unconverged_solves > 0 {
        eprintln!(
            "warning: {} step(s) ended with the nonlinear loop above solver.pseudo_tolerance, at its iteration limit or stalled (largest residual {:.3e} m/s)",
            s.unconverged_solves, s.max_final_residual
        );
    }
    0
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
) -> Result<(), String> {
    use icepic_harness::files::write_atomic;
    use icepic_harness::record::{self, Provenance, RecordingInput, SceneFile};
    let scene_file = match &args.scene {
        Some(p) => Some(SceneFile {
            name: p.display().to_string(),
            text: std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?,
        }),
        None => None,
    };
    let input =
        RecordingInput { scene, scene_file, overrides: &args.set, provenance: Provenance::current(), golden: None };
    let fields = icepic_harness::record::fields::channels(snapshots);
    let bytes = record::encode_with_channels(out, &input, &fields).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    write_atomic(&dir.join("run.mcap"), &bytes).map_err(|e| e.to_string())?;
    write_atomic(&dir.join("scene.toml"), scene.to_toml().as_bytes()).map_err(|e| e.to_string())?;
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
    write_atomic(&dir.join("force.csv"), csv.as_bytes()).map_err(|e| e.to_string())
}
