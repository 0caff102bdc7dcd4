//! `icepic plot RUN.mcap`: the figures of a run (the paper's Figs 2-5) as PNG and SVG, and the
//! figure writing of `icepic run --plot`.

use std::path::{Path, PathBuf};

use icepic_harness::record::fields::FieldSnapshot;
use icepic_solver::{RunOutput, Scene};
use icepic_viz::plot::{self, FieldSource};

#[derive(clap::Args)]
pub struct PlotArgs {
    /// A run file written by `icepic run --out DIR` (DIR/run.mcap).
    pub run: PathBuf,
    /// Time of the field figures (s); default: the time of the peak force (mask reaction).
    #[arg(long, value_name = "SECONDS")]
    pub time: Option<f64>,
    /// Folder for the figures (default: the run file's folder).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

pub fn run(args: PlotArgs) -> i32 {
    if let Some(t) = args.time.filter(|t| !(t.is_finite() && *t > 0.0)) {
        eprintln!("error: --time {t}: must be a time after the start, > 0 s");
        return 2;
    }
    let dir = args.out.clone().unwrap_or_else(|| {
        args.run.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")).to_path_buf()
    });
    if !args.run.is_file() {
        eprintln!("error: {}: no such run file", args.run.display());
        return 2;
    }
    match plot::plot_file(&args.run, &dir, args.time) {
        Ok(out) => {
            let t = out.source.time();
            if (t - out.requested_time).abs() > 1e-9 {
                println!("asked for t = {} s; the nearest available is t = {t} s", out.requested_time);
            }
            println!("{}", out.source.describe());
            if matches!(out.source, FieldSource::Rerun { .. }) {
                println!("(set record.fields_every in the scene to store snapshots and skip the rerun)");
            }
            for f in &out.files {
                println!("wrote {}", f.display());
            }
            0
        }
        Err(e) => {
            eprintln!("error: {e}");
            1
        }
    }
}

/// `icepic run --plot`: the figures into the --out folder, the fields captured at the peak.
pub fn write_run_figures(
    dir: &Path,
    scene: &Scene,
    out: &RunOutput,
    fields: &FieldSnapshot,
) -> Result<(), plot::PlotError> {
    let pics = plot::pictures(scene, &out.forces, fields)?;
    let files = plot::write_pictures(dir, &pics)?;
    eprintln!(
        "{}; wrote {} figure files in {}",
        FieldSource::Live { t: fields.t }.describe(),
        files.len(),
        dir.display()
    );
    Ok(())
}
