//! What the command-line tests share: the tiny scene (from `tests/scenes`) and the way they call
//! the binary.

use std::process::{Command, Output};

#[path = "../scenes/mod.rs"]
mod scenes;
pub use scenes::TINY_CIRCLE as TINY;

/// `icepic ARGS` outside CI's environment.
pub fn icepic(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_icepic")).args(args).env_remove("CI").output().unwrap()
}

/// stdout and stderr together.
pub fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}
