//! What the command-line tests share: the tiny scene and the way they call the binary.

use std::process::{Command, Output};

/// A 60 m circle in a 400 m x 200 m channel of 25 m cells, the ice in contact at t = 0: an
/// impact peak at t = 1 s, a dip, then the load builds again past the impact peak (at 20 s
/// the largest sample is the last).
pub const TINY: &str = r#"
[domain]
length = 400.0
width = 200.0
cell_size = 25.0
[structure]
shape = "circle"
width = 60.0
center = [120.0, 100.0]
[ice]
x_min = 150.0
x_max = 400.0
particles_per_cell = 4.0
[time]
dt = 1.0
duration = 6.0
"#;

/// `icepic ARGS` outside CI's environment.
pub fn icepic(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_icepic")).args(args).env_remove("CI").output().unwrap()
}

/// stdout and stderr together.
pub fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}
