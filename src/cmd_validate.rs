//! `icepic validate kulluk`: the Kulluk field comparison (paper section 4), printed as a table.
//! Validation, not verification, gated by the rule of `icepic verify`: each claim passes, fails,
//! is a known failure inside its pinned band (`icepic_harness::validation::kulluk_known`) or
//! passes unexpectedly; exit 0 when nothing failed and nothing passed unexpectedly, 1
//! otherwise. CI does not run it.

use icepic_harness::check::gate::{gate_exit_code, tally};
use icepic_harness::check::render_summary;
use icepic_harness::check::runner::Level;
use icepic_harness::study::plan::Resolution;
use icepic_harness::validation::{kulluk, kulluk_known};

#[derive(clap::Args)]
pub struct ValidateArgs {
    #[command(subcommand)]
    pub what: Validation,
}

#[derive(clap::Subcommand)]
pub enum Validation {
    /// The Kulluk (Wright 1999): 70 m circle, h = 2 m, phi = 30 deg, V = 0.25-0.5 m/s.
    Kulluk {
        /// Default: the paper's resolution (10 m cells, 30 particles per cell, dt = 1 s, 300 s);
        /// or study (20 m, 8 per cell, dt = 2 s), paper (the default's numbers) or tiny.
        #[arg(long, value_parser = Resolution::parse)]
        resolution: Option<Resolution>,
        /// Print the runs and claims as JSON.
        #[arg(long)]
        json: bool,
    },
}

pub fn run(args: ValidateArgs) -> i32 {
    match args.what {
        Validation::Kulluk { resolution, json } => {
            let resolution = resolution.unwrap_or(kulluk::KULLUK_RESOLUTION);
            let clock = std::time::Instant::now();
            eprintln!("validate kulluk: {} runs at {}", kulluk::cases().len(), resolution.describe());
            let study = kulluk::run(&resolution);
            let level = if resolution == Resolution::TINY { Level::Test } else { Level::Standard };
            let mut results = kulluk::results(&study, level);
            kulluk_known::mark(&mut results, &resolution);
            if json {
                let j = serde_json::json!({ "study": study, "tally": tally(&results), "results": results });
                println!("{}", serde_json::to_string_pretty(&j).expect("results serialize"));
            } else {
                print!("{}", study.render());
                println!();
                print!("{}", render_summary(&results));
                for r in &results {
                    if !r.notes.is_empty() {
                        println!("  {}: {}", r.id, r.notes.join("; "));
                    }
                }
            }
            let cpu: f64 = study.runs.iter().map(|r| r.wall_seconds).sum();
            eprintln!(
                "validate kulluk: done in {:.1} s ({:.1} s of runs, {} threads)",
                clock.elapsed().as_secs_f64(),
                cpu,
                rayon::current_num_threads()
            );
            gate_exit_code(&results)
        }
    }
}
