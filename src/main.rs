//! The `icepic` command line: run a scene, verify, compare golden files.

mod cli;

fn main() {
    std::process::exit(cli::main());
}
