//! The `icepic` command line: run a scene, verify, compare golden files.

mod cli;
mod cmd_verify;

fn main() {
    std::process::exit(cli::main());
}
