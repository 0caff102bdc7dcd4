//! `icepic verify`: run the harness's verification checks and print one table (or JSON). Exit
//! code 1 when any claim fails, a known failure included (its reason is printed beside it: it is
//! a finding, not a pass).

use icepic_harness::check::runner::Level;
use icepic_harness::check::{any_failed, render_summary, CheckResult, Verdict};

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
    /// Run the hard-case catalogue instead (scenes/hard/*.toml).
    #[arg(long, conflicts_with_all = ["quick", "full", "json", "evidence"])]
    pub hard: bool,
    /// With --hard: the catalogue folder (default: scenes/hard here, else the source tree's).
    #[arg(long, value_name = "DIR", requires = "hard")]
    pub catalogue: Option<std::path::PathBuf>,
    /// With --hard: override a key in every scene, e.g. --set domain.cell_size=20 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", requires = "hard")]
    pub set: Vec<String>,
}

fn check_name(name: &str) -> Result<String, String> {
    let names: Vec<&str> = icepic_harness::check::suite::CHECKS.iter().map(|c| c.name).collect();
    if names.contains(&name) {
        Ok(name.to_string())
    } else {
        Err(format!("no check '{name}'; the checks are {}", names.join(", ")))
    }
}

#[derive(serde::Serialize)]
struct VerifyJson<'a> {
    solver_version: &'a str,
    level: Level,
    failed: usize,
    results: &'a [CheckResult],
}

pub fn run(args: VerifyArgs) -> i32 {
    if args.hard {
        return crate::cmd_verify_hard::run(args.catalogue, &args.set);
    }
    let level = if args.quick {
        Level::Quick
    } else if args.full {
        Level::Full
    } else {
        Level::Standard
    };
    let clock = std::time::Instant::now();
    let results = icepic_harness::check::suite::run_selected(level, &args.check, |name| {
        eprintln!("verify: {name} ({} s)", clock.elapsed().as_secs())
    });
    let failed = results.iter().filter(|r| r.verdict == Verdict::Fail).count();
    if args.json {
        let j = VerifyJson { solver_version: icepic_solver::VERSION, level, failed, results: &results };
        println!("{}", serde_json::to_string_pretty(&j).expect("results serialize"));
    } else {
        println!("icepic verify ({} level, solver {})\n", level.name(), icepic_solver::VERSION);
        print!("{}", render_summary(&results));
        for r in &results {
            if args.evidence || (r.verdict == Verdict::Fail && !r.notes.is_empty()) {
                println!("\n{} [{}]: {}", r.id, r.verdict.label(), r.notes.join("; "));
            }
            if args.evidence {
                println!("  {}\n  {}", r.claim, r.quantity);
                print!("{}", r.evidence.render());
            }
        }
    }
    eprintln!("verify: done in {:.1} s", clock.elapsed().as_secs_f64());
    i32::from(any_failed(&results))
}
