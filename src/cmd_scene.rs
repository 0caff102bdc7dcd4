//! `icepic scene`: print the built-in base-case scene as TOML, every key with its default.

use icepic_solver::Scene;

pub fn run() -> i32 {
    print!("{}", Scene::default().to_toml());
    0
}
