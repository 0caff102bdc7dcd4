//! `icepic report`: the self-contained HTML verification report (see `icepic_viz::report`).

use std::path::{Path, PathBuf};

use icepic_harness::check::runner::Level;
use icepic_harness::check::CheckResult;
use icepic_harness::record::Provenance;
use icepic_viz::report::{self, InputError, ReportInputs, StudyInput, Unavailable};

use crate::error::FileError;

#[derive(clap::Args)]
pub struct ReportArgs {
    /// The HTML file to write (atomically: a temporary file, then a rename), or a folder to write
    /// report.html into (an existing folder, or a path ending in /, created if need be).
    #[arg(long, default_value = "report.html", value_name = "FILE|DIR")]
    pub out: PathBuf,
    /// Level of the verification checks run for the report: test, quick, standard or full.
    #[arg(long, default_value = "quick", value_parser = ["test", "quick", "standard", "full"])]
    pub level: String,
    /// Use these results (the output of `icepic verify --json`) instead of running the checks.
    #[arg(long, value_name = "FILE", conflicts_with = "level")]
    pub verify: Option<PathBuf>,
    /// The run page of this run file: inputs, design force, history, fields at the peak,
    /// uncertainty (uncertainty.json beside it, or --uncertainty), limitations, provenance.
    #[arg(long, value_name = "RUN.mcap")]
    pub run: Option<PathBuf>,
    /// The uncertainty study of the run (the uncertainty.json of `icepic run --uncertainty --out`);
    /// default: uncertainty.json beside the run file, when there is one.
    #[arg(long, value_name = "FILE", requires = "run")]
    pub uncertainty: Option<PathBuf>,
    /// The study folder: study.json (Figs 6-9, Tables 1-2), kulluk.json, and any *.png.
    #[arg(long, value_name = "DIR")]
    pub study: Option<PathBuf>,
    /// The speed report's JSON, for the work-precision diagram.
    #[arg(long, value_name = "FILE")]
    pub bench: Option<PathBuf>,
}

#[derive(serde::Deserialize)]
struct VerifyJson {
    level: String,
    results: Vec<CheckResult>,
}

pub fn run(args: ReportArgs) -> i32 {
    match build(&args) {
        Ok(inputs) => {
            let html = match report::render(&inputs) {
                Ok(h) => h,
                Err(e) => {
                    eprintln!("error: {e}");
                    return 1;
                }
            };
            let out = match report_path(&args.out) {
                Ok(p) => p,
                Err(e) => {
                    eprintln!("error: {e}");
                    return 1;
                }
            };
            if let Err(e) = icepic_harness::files::write_atomic(&out, html.as_bytes()) {
                eprintln!("error: {e}");
                return 1;
            }
            println!("wrote {} ({} KiB)", out.display(), html.len() / 1024);
            0
        }
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

/// The file `--out` names: `report.html` inside it when it is a folder (one that exists, or a
/// path ending in a separator, then created), else the path itself.
fn report_path(out: &Path) -> Result<PathBuf, FileError> {
    let names_a_folder = out.as_os_str().to_string_lossy().ends_with(std::path::MAIN_SEPARATOR);
    if out.is_dir() || names_a_folder {
        crate::error::create_dir_all(out)?;
        return Ok(out.join("report.html"));
    }
    Ok(out.to_path_buf())
}

/// Why the report's inputs could not be gathered (exit code 2: bad input).
#[derive(Debug, thiserror::Error)]
enum BuildError {
    #[error(transparent)]
    File(#[from] FileError),
    #[error("--level {level}: {source}")]
    Level { level: String, source: serde_json::Error },
    #[error(transparent)]
    RunPage(#[from] icepic_viz::report_run::RunPageError),
}

fn build(args: &ReportArgs) -> Result<ReportInputs, BuildError> {
    let (level, verify_source, results) = match &args.verify {
        Some(p) => {
            let j: VerifyJson = crate::error::read_json(p, "not the output of icepic verify --json")?;
            (j.level, format!("results read from {}", p.display()), j.results)
        }
        None => {
            let level: Level = serde_json::from_value(serde_json::Value::String(args.level.clone()))
                .map_err(|source| BuildError::Level { level: args.level.clone(), source })?;
            let clock = std::time::Instant::now();
            let results = icepic_harness::check::suite::run_all(level, |name| {
                eprintln!("report: verify {name} ({} s)", clock.elapsed().as_secs())
            });
            (level.name().to_string(), "run for this report".to_string(), results)
        }
    };
    let run_page = match &args.run {
        None => None,
        Some(p) => Some(icepic_viz::report_run::RunPage::read(p, args.uncertainty.as_deref())?),
    };
    let bench = match &args.bench {
        None => {
            Err(Unavailable::NotGiven("run icepic bench speed-error and pass its speed_error.json with --bench FILE"))
        }
        Some(p) => read_bench(p).map_err(Unavailable::from),
    };
    let study = match &args.study {
        None => Err(Unavailable::NotGiven(
            "run icepic study and icepic validate kulluk into one folder and pass it with --study DIR",
        )),
        Some(d) => StudyInput::read(d).map_err(Unavailable::from),
    };
    let p = Provenance::current();
    Ok(ReportInputs {
        level,
        verify_source,
        results,
        solver_version: p.solver_version,
        git_commit: p.git_commit,
        created_utc: p.created_utc,
        run_page,
        bench,
        study,
    })
}

/// The speed report's JSON (any JSON: the report reads it leniently).
fn read_bench(p: &Path) -> Result<serde_json::Value, InputError> {
    let text = std::fs::read_to_string(p).map_err(|source| InputError::Io { path: p.to_path_buf(), source })?;
    serde_json::from_str(&text).map_err(|source| InputError::NotJson { path: p.to_path_buf(), source })
}
