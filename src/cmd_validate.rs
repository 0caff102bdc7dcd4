//! `icepic validate kulluk`: the Kulluk field comparison (paper section 4), printed as a table.
//! Validation, not verification: a failed claim is a finding about the model against the field
//! (exit status 1), and CI does not run it.

use icepic_harness::check::runner::Level;
use icepic_harness::check::{any_failed, render_summary};
use icepic_harness::study::plan::Resolution;
use icepic_harness::validation::kulluk;

#[derive(clap::Args)]
pub struct ValidateArgs {
    #[command(subcommand)]
    pub what: Validation,
}

#[derive(clap::Subcommand)]
pub enum Validation {
    /// The Kulluk (Wright 1999): 70 m circle, h = 2 m, phi = 30 deg, V = 0.25-0.5 m/s.
    Kulluk {
        /// Default: 20 m cells, 8 particles per cell, dt = 1 s, 300 s; or study (the same with
        /// dt = 2 s), paper (10 m, 30, 1 s) or tiny.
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
            let results = kulluk::results(&study, level);
            if json {
                let j = serde_json::json!({ "study": study, "results": results });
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
            i32::from(any_failed(&results))
        }
    }
}
