//! `icepic sweep`: the robustness sweep (`icepic_harness::regression::robustness`): scenes over
//! the model's parameter space, each of which must run to its end with every step converged.
//! Resumable (results already in the folder are kept) and shardable; exit 1 when any scene
//! stopped or left a step unconverged.

use std::path::PathBuf;

use icepic_harness::regression::robustness::{self, render_row};
use icepic_harness::study::plan::Shard;

#[derive(clap::Args)]
pub struct SweepArgs {
    /// Number of scenes (the first N points of the sequence).
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub count: u32,
    /// The same points on 20 m cells for at most 60 s (what `cargo test` runs, for the first 12).
    #[arg(long)]
    pub reduced: bool,
    /// Folder of the result files (one JSON per scene; existing ones are kept and not rerun).
    #[arg(long, value_name = "DIR", default_value = "robustness")]
    pub out: PathBuf,
    /// Run only the points with index % N == K.
    #[arg(long, value_name = "K/N", value_parser = Shard::parse, default_value = "0/1")]
    pub shard: Shard,
    /// Threads, one scene each (0: all cores). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

pub fn run(a: SweepArgs) -> i32 {
    let mut points = robustness::plan(a.count as usize);
    if a.reduced {
        points = points.into_iter().map(robustness::reduced).collect();
    }
    let threads = if a.threads == 0 { std::thread::available_parallelism().map_or(1, |n| n.get()) } else { a.threads };
    eprintln!(
        "sweep: {} scenes ({} in shard {}), {threads} threads, results in {}",
        points.len(),
        a.shard.select(&points).len(),
        a.shard,
        a.out.display()
    );
    let results = match robustness::run(&points, &a.out, a.shard, threads, |r| eprintln!("{}", render_row(r))) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return 1;
        }
    };
    for r in &results {
        println!("{}", render_row(r));
    }
    let stopped = results.iter().filter(|r| r.error.is_some()).count();
    let unconverged = results.iter().filter(|r| r.error.is_none() && r.unconverged_solves > 0).count();
    let rejected: usize = results.iter().map(|r| r.rejected_steps).sum();
    println!(
        "{} scene(s): {stopped} stopped, {unconverged} with unconverged steps, {rejected} rejected step attempts in all",
        results.len()
    );
    i32::from(stopped + unconverged > 0)
}
