//! Argument parsing: the subcommands and their dispatch to one file each (`cmd_*.rs`). Exit
//! codes: 0 success, 1 a failed check or run, 2 bad input (scene, override, arguments).

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "icepic",
    version,
    about = "Broken-ice forces on offshore structures (Sayed, Frederking & Barker 2000)"
)]
struct Cli {
    /// Threads of a run's parallel stages (particle advection, the tangent's assembly), given
    /// before the command: `icepic --threads 1 run`. Results are bit-identical for any count.
    /// Default: RAYON_NUM_THREADS if set, else all cores.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene (default: the paper's base case) and print its summary.
    Run(crate::cmd_run::RunArgs),
    /// Print the built-in base-case scene as commented TOML (each key's unit, range, meaning).
    Scene(crate::cmd_scene::SceneArgs),
    /// Run the verification checks (--hard: the hard-case catalogue); exit 1 when a claim fails
    /// or a known failure passes (docs/src/verification-gate.md).
    Verify(crate::cmd_verify::VerifyArgs),
    /// Check or refresh the golden force histories (golden/*.mcap).
    Golden(crate::cmd_golden::GoldenArgs),
    /// Draw a run's figures (force history; concentration, -sigma_xx, velocity at a time).
    Plot(crate::cmd_plot::PlotArgs),
    /// Write the self-contained HTML verification report.
    Report(crate::cmd_report::ReportArgs),
    /// The paper's parametric study (section 4): run, shard, merge, fit Eq. 4.4; Slurm arrays.
    Study(crate::cmd_study::StudyArgs),
    /// Validation against field data: `icepic validate kulluk`.
    Validate(crate::cmd_validate::ValidateArgs),
    /// Benchmarks: `speed-error`, the work-precision report.
    Bench(crate::cmd_bench::BenchArgs),
    /// The robustness sweep: scenes over the parameter space, each must run through converged.
    Sweep(crate::cmd_sweep::SweepArgs),
}

pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { 2 } else { 0 };
        }
    };
    if let Some(n) = cli.threads {
        if n == 0 {
            eprintln!("error: --threads 0: allowed is an integer >= 1");
            return 2;
        }
        if let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(n).build_global() {
            eprintln!("error: --threads {n}: {e}");
            return 1;
        }
    }
    match cli.command {
        Command::Run(args) => crate::cmd_run::run(args),
        Command::Scene(args) => crate::cmd_scene::run(args),
        Command::Verify(args) => crate::cmd_verify::run(args),
        Command::Golden(args) => crate::cmd_golden::main(args),
        Command::Plot(args) => crate::cmd_plot::run(args),
        Command::Report(args) => crate::cmd_report::run(args),
        Command::Study(args) => crate::cmd_study::main(args),
        Command::Validate(args) => crate::cmd_validate::run(args),
        Command::Bench(args) => crate::cmd_bench::main(args),
        Command::Sweep(args) => crate::cmd_sweep::run(args),
    }
}
