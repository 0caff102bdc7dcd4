//! `icepic verify`: run the harness's verification checks and print one table (or JSON), each
//! claim with its verdict: pass, FAIL, info, known (a listed failure with its value inside its
//! pinned band, reason beside it) or UNEXPECTED PASS (a listed failure that passes). Exit code
//! 0 when nothing failed and nothing passed unexpectedly, 1 otherwise
//! (`icepic_harness::check::gate`).

use std::path::PathBuf;

use icepic_harness::check::gate::{gate_exit_code, VerifyOutput};
use icepic_harness::check::known_failures;
use icepic_harness::check::runner::Level;
use icepic_harness::check::{render_summary, CheckResult, Verdict};

#[derive(clap::Args)]
pub struct VerifyArgs {
    /// Reduced sizes: under a minute in release.
    #[arg(long, conflicts_with = "full")]
    pub quick: bool,
    /// Add the 2.5 m grid to the grid-convergence study (slow).
    #[arg(long)]
    pub full: bool,
    /// Run only this check (repeatable), by the names `icepic verify` prints: mass_conservation,
    /// free_drift, stress_ratio, mirror_symmetry, solver_convergence, threshold_rate, jam,
    /// grid_convergence.
    #[arg(long = "check", value_name = "NAME", value_parser = check_name, conflicts_with = "hard")]
    pub check: Vec<String>,
    /// Print one JSON object with every result and its evidence to stdout.
    #[arg(long)]
    pub json: bool,
    /// Also print each claim's evidence table.
    #[arg(long)]
    pub evidence: bool,
    /// Judge saved results (the output of `icepic verify --json`) against today's known-failure
    /// table instead of running the checks: the same table, verdicts and exit code.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["quick", "full", "check", "hard"])]
    pub results: Option<PathBuf>,
    /// Run the hard-case catalogue instead (scenes/hard/*.toml).
    #[arg(long, conflicts_with_all = ["quick", "full", "evidence"])]
    pub hard: bool,
    /// With --hard: the catalogue folder (default: scenes/hard here, else the source tree's).
    #[arg(long, value_name = "DIR", requires = "hard")]
    pub catalogue: Option<std::path::PathBuf>,
    /// With --hard: override a key in every scene, e.g. --set domain.cell_size=20 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", requires = "hard")]
    pub set: Vec<String>,
}

/// A `--check` name that is not one of the suite's checks.
#[derive(Debug, thiserror::Error)]
#[error("no check '{name}'; the checks are {}", .checks.join(", "))]
pub struct UnknownCheck {
    name: String,
    checks: Vec<&'static str>,
}

fn check_name(name: &str) -> Result<String, UnknownCheck> {
    let checks: Vec<&'static str> = icepic_harness::check::suite::CHECKS.iter().map(|c| c.name).collect();
    if checks.contains(&name) {
        Ok(name.to_string())
    } else {
        Err(UnknownCheck { name: name.to_string(), checks })
    }
}

pub fn run(args: VerifyArgs) -> i32 {
    if args.hard {
        return crate::cmd_verify_hard::run(args.catalogue, &args.set, args.json);
    }
    let clock = std::time::Instant::now();
    let (level, results) = match &args.results {
        Some(path) => match read_results(path) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: {e}");
                return 2;
            }
        },
        None => {
            let level = if args.quick {
                Level::Quick
            } else if args.full {
                Level::Full
            } else {
                Level::Standard
            };
            let results = icepic_harness::check::suite::run_selected(level, &args.check, |name| {
                eprintln!("verify: {name} ({} s)", clock.elapsed().as_secs())
            });
            (level, results)
        }
    };
    print_results(level, &results, args.json, args.evidence);
    eprintln!("verify: done in {:.1} s", clock.elapsed().as_secs_f64());
    gate_exit_code(&results)
}

/// Saved results, re-judged against the known-failure table of their level.
fn read_results(path: &std::path::Path) -> Result<(Level, Vec<CheckResult>), crate::error::FileError> {
    let saved: VerifyOutput = crate::error::read_json(path, "not the output of icepic verify --json")?;
    let mut results = saved.results;
    known_failures::mark(&mut results, saved.level);
    Ok((saved.level, results))
}

fn print_results(level: Level, results: &[CheckResult], json: bool, evidence: bool) {
    if json {
        let j = VerifyOutput::new(level, results.to_vec());
        println!("{}", serde_json::to_string_pretty(&j).expect("results serialize"));
        return;
    }
    println!("icepic verify ({} level, solver {})\n", level.name(), icepic_solver::VERSION);
    print!("{}", render_summary(results));
    for r in results {
        if evidence || (r.verdict == Verdict::Fail && !r.notes.is_empty()) {
            println!("\n{} [{}]: {}", r.id, r.verdict.label(), r.notes.join("; "));
        }
        if evidence {
            println!("  {}\n  {}", r.claim, r.quantity);
            print!("{}", r.evidence.render());
        }
    }
}
