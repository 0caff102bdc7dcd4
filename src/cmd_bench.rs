//! `icepic bench speed-error`: the work-precision report (harness/src/bench/work_precision.rs;
//! the diagram viz/src/work_precision.rs).

use std::path::{Path, PathBuf};

use icepic_harness::bench::work_precision::{self, Plan};

#[derive(clap::Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    what: BenchCommand,
}

#[derive(clap::Subcommand)]
enum BenchCommand {
    /// Run the base case over the resolution knobs; print wall time against the error of the
    /// peak force and of the force history, with the Pareto front.
    SpeedError(SpeedErrorArgs),
}

#[derive(clap::Args)]
struct SpeedErrorArgs {
    /// The 20 m plan (a few minutes) instead of the paper-resolution one (a quarter of an hour).
    #[arg(long)]
    quick: bool,
    /// Where to write speed_error.json, speed_error.svg and speed_error.png: a folder, or the
    /// path of the JSON file (the diagrams go beside it). Default: the current folder.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Timed runs per setting at most (the minimum is reported).
    #[arg(long)]
    repeats: Option<u32>,
}

pub fn main(args: BenchArgs) -> i32 {
    match args.what {
        BenchCommand::SpeedError(a) => speed_error(a),
    }
}

fn speed_error(args: SpeedErrorArgs) -> i32 {
    let mut plan = if args.quick { Plan::quick_plan() } else { Plan::default_plan() };
    if let Some(r) = args.repeats {
        if r == 0 {
            eprintln!("error: --repeats 0: allowed is an integer >= 1");
            return 2;
        }
        plan.repeats = r;
    }
    let out = args.out.unwrap_or_else(|| PathBuf::from("."));
    let (dir, json) = if out.extension().is_some_and(|e| e == "json") {
        (out.parent().map(|p| p.to_path_buf()).unwrap_or_default(), out.clone())
    } else {
        (out.clone(), out.join("speed_error.json"))
    };
    eprintln!("plan {}: reference and {} settings; times on this machine", plan.name, plan.settings.len());
    let report = match work_precision::run(&plan, |line| eprintln!("{line}")) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return 1;
        }
    };
    print!("{}", work_precision::table(&report));
    if let Some(r) = work_precision::fastest_within(&report, 0.01) {
        println!("{}", work_precision::stage_line(r));
    }
    let dir = if dir.as_os_str().is_empty() { PathBuf::from(".") } else { dir };
    if let Err(e) = write(&report, &dir, &json) {
        eprintln!("error: {e}");
        return 1;
    }
    println!("wrote {}, speed_error.svg and speed_error.png in {}", json.display(), dir.display());
    0
}

/// Why the report's files were not written.
#[derive(Debug, thiserror::Error)]
enum WriteError {
    #[error(transparent)]
    Dir(#[from] crate::error::FileError),
    #[error(transparent)]
    Json(#[from] work_precision::BenchError),
    #[error(transparent)]
    Diagram(#[from] icepic_viz::work_precision::DiagramError),
}

/// `speed_error.json` (at `json`), `speed_error.svg` and `speed_error.png` (in `dir`).
fn write(report: &work_precision::Report, dir: &Path, json: &Path) -> Result<(), WriteError> {
    crate::error::create_dir_all(dir)?;
    work_precision::write_json(report, json)?;
    Ok(icepic_viz::work_precision::write_diagram(report, &dir.join("speed_error.svg"), &dir.join("speed_error.png"))?)
}
