//! `icepic golden check|refresh|list`: the golden force histories in `golden/`.
//!
//! Exit codes as the rest of the CLI: 0 all passed (or refreshed), 1 a check failed or a refresh
//! was refused, 2 bad input (unknown name, bad override, refresh under CI).

use std::path::PathBuf;
use std::time::Instant;

use icepic_harness::regression::golden::{self, GoldenError, GoldenSet, RefreshOptions};

#[derive(clap::Args)]
pub struct GoldenArgs {
    #[command(subcommand)]
    action: Action,
}

#[derive(clap::Subcommand)]
enum Action {
    /// Run golden scenes afresh and compare with their files (all when no NAME is given).
    Check {
        /// Golden names (stems of golden/scenes/*.toml).
        names: Vec<String>,
        /// Override a key in every fresh run, e.g. --set rheology.p_star=16000 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        #[command(flatten)]
        common: Common,
    },
    /// Run golden scenes and store them, after printing what changes (never under CI=true).
    Refresh {
        names: Vec<String>,
        /// Store runs with steps whose nonlinear loop ended above the tolerance (at its iteration
        /// limit, or stalled).
        #[arg(long)]
        allow_unconverged: bool,
        /// Rewrite files even when nothing compared has changed.
        #[arg(long)]
        force: bool,
        /// Print what would change; write nothing.
        #[arg(long)]
        dry_run: bool,
        #[command(flatten)]
        common: Common,
    },
    /// List the golden scenes and their files.
    List {
        #[command(flatten)]
        common: Common,
    },
}

#[derive(clap::Args)]
struct Common {
    /// Golden folder (default: ./golden, else the source tree's).
    #[arg(long)]
    dir: Option<PathBuf>,
    /// Scenes run at once (default: the number of CPUs).
    #[arg(long)]
    jobs: Option<usize>,
}

impl Common {
    fn set(&self) -> GoldenSet {
        GoldenSet::new(self.dir.clone().unwrap_or_else(golden::default_dir))
    }
    fn jobs(&self) -> usize {
        self.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
    }
}

fn input_error(e: &GoldenError) -> bool {
    matches!(e, GoldenError::UnknownName { .. } | GoldenError::Set { .. })
}

pub fn main(args: GoldenArgs) -> i32 {
    match args.action {
        Action::Check { names, set, common } => check(&common, &names, &set),
        Action::Refresh { names, allow_unconverged, force, dry_run, common } => {
            refresh(&common, &names, RefreshOptions { allow_unconverged, force, dry_run })
        }
        Action::List { common } => list(&common),
    }
}

fn check(common: &Common, names: &[String], overrides: &[String]) -> i32 {
    let set = common.set();
    let names = match set.select(names) {
        Ok(n) => n,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    // A bad override is bad input: find out before running anything.
    if let Err(e) = set.scene(&names[0], overrides) {
        eprintln!("error: {e}");
        return 2;
    }
    let clock = Instant::now();
    let results = golden::parallel_map(&names, common.jobs(), |name| {
        let start = Instant::now();
        let r = golden::check(&set, name, overrides);
        eprintln!("checked {name} in {:.1} s", start.elapsed().as_secs_f64());
        r
    });
    let mut failed = 0;
    for r in &results {
        match r {
            Ok(c) => {
                print!("{c}");
                failed += usize::from(!c.passed());
            }
            Err(e) => {
                println!("golden check error: {e}");
                failed += 1;
            }
        }
    }
    println!(
        "{} passed, {} failed ({} golden files, {:.1} s)",
        results.len() - failed,
        failed,
        results.len(),
        clock.elapsed().as_secs_f64()
    );
    i32::from(failed > 0)
}

fn refresh(common: &Common, names: &[String], opts: RefreshOptions) -> i32 {
    if let Err(e) = golden::refresh_allowed(std::env::var("CI").ok().as_deref()) {
        eprintln!("error: {e}");
        return 2;
    }
    let set = common.set();
    let names = match set.select(names) {
        Ok(n) => n,
        Err(e) => {
            eprintln!("error: {e}");
            return if input_error(&e) { 2 } else { 1 };
        }
    };
    let results = golden::parallel_map(&names, common.jobs(), |name| {
        let mut report = String::new();
        let r = golden::refresh(&set, name, opts, &mut report);
        eprintln!("ran {name}");
        (report, r)
    });
    let mut refused = 0;
    for (report, r) in &results {
        print!("{report}");
        if let Err(e) = r {
            println!("{e}");
            refused += 1;
        }
    }
    let changed = results.iter().filter(|(_, r)| matches!(r, Ok(o) if *o != golden::RefreshOutcome::Unchanged)).count();
    println!("{} refreshed or created, {} unchanged, {} refused", changed, results.len() - changed - refused, refused);
    if changed > 0 && !opts.dry_run {
        println!("the peak-force snapshot may change too: INSTA_UPDATE=always cargo test --test golden, then review");
    }
    i32::from(refused > 0)
}

fn list(common: &Common) -> i32 {
    let set = common.set();
    let names = match set.names() {
        Ok(n) => n,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    for name in names {
        let status = match set.read_golden(&name) {
            Ok(r) => format!(
                "{} steps, solver {}, created {}",
                r.force.len(),
                r.run.get("solver_version").map_or("?", String::as_str),
                r.run.get("created_utc").map_or("?", String::as_str)
            ),
            Err(e) => format!("UNREADABLE: {e}"),
        };
        println!("{name:<16} {}  {status}", set.golden_path(&name).display());
    }
    0
}
