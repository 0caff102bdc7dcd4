//! The `icepic` command line: run a scene, verify, compare golden files.

mod cli;
mod cmd_bench;
mod cmd_golden;
mod cmd_plot;
mod cmd_report;
mod cmd_run;
mod cmd_scene;
mod cmd_study;
mod cmd_sweep;
mod cmd_validate;
mod cmd_verify;
mod cmd_verify_hard;

fn main() {
    std::process::exit(cli::main());
}
