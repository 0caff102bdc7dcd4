//! The `icepic` command line: run a scene, verify, compare golden files.

mod cli;
mod cmd_bench;
mod cmd_golden;
mod cmd_verify;
mod cmd_verify_hard;

fn main() {
    std::process::exit(cli::main());
}
