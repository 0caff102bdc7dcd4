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
mod cmd_uncertainty;
mod cmd_validate;
mod cmd_verify;
mod cmd_verify_hard;
mod error;

fn main() {
    // Output piped into a reader that stops early (`icepic study --list | head`) ends the
    // process quietly, as it does other Unix tools, instead of panicking in `println!`: Rust
    // ignores SIGPIPE by default, so the write fails and `println!` panics. Only writes to a
    // pipe or socket raise it; result files are regular files.
    #[cfg(unix)]
    // SAFETY: called first in main, before any thread exists; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    std::process::exit(cli::main());
}
