//! Scenes that the tests of more than one crate run, in one place. Each test crate includes this
//! file (`#[path = "<root>/tests/scenes/mod.rs"] mod scenes;`); a test that runs a variant of a
//! scene states the difference where it runs it ([`with`]), so variants cannot drift apart unseen.

#![allow(dead_code)]

use icepic_solver::Scene;

/// A 60 m circle in a 400 m x 200 m channel of 25 m cells, the ice in contact at t = 0: an
/// impact peak at t = 1 s, a dip, then the load builds again past the impact peak (at 20 s
/// the largest sample is the last).
pub const TINY_CIRCLE: &str = r#"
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

/// A 400 m x 200 m channel of 50 m cells (8 x 4), a 100 m square, 4 steps of 1 s with two
/// pseudo-iterations a step: milliseconds per run. For the golden-file tests.
pub const TINY_SQUARE: &str = r#"
[domain]
length = 400.0
width = 200.0
cell_size = 50.0

[structure]
shape = "square"
width = 100.0
center = [150.0, 100.0]

[ice]
x_min = 100.0
x_max = 400.0
particles_per_cell = 4.0

[time]
dt = 1.0
duration = 4.0

[solver]
max_pseudo_iterations = 2
"#;

/// A 400 m x 200 m channel of 20 m cells, a 60 m square, ice from its face to the upstream end;
/// 12 steps of 1 s. For the field-snapshot and figure tests.
pub const SQUARE_CHANNEL: &str = r#"
[domain]
length = 400.0
width = 200.0
cell_size = 20.0
[structure]
shape = "square"
width = 60.0
center = [120.0, 100.0]
[ice]
x_min = 150.0
x_max = 400.0
particles_per_cell = 4.0
[time]
dt = 1.0
duration = 12.0
"#;

/// `base` with `overrides` (`TABLE.KEY=VALUE`, as `--set`) written into their tables: a scene
/// file as one would write it by hand (a key already there is replaced). The file is checked to
/// be the scene that `--set` would give.
pub fn with(base: &str, overrides: &[&str]) -> String {
    let mut lines: Vec<String> = base.lines().map(String::from).collect();
    for o in overrides {
        let (path, value) = o.split_once('=').expect("TABLE.KEY=VALUE");
        let (table, key) = path.split_once('.').expect("TABLE.KEY=VALUE");
        let line = format!("{key} = {value}");
        let Some(start) = lines.iter().position(|l| l.trim() == format!("[{table}]")) else {
            lines.extend([format!("[{table}]"), line]);
            continue;
        };
        let mut end = lines[start + 1..].iter().position(|l| l.starts_with('[')).map_or(lines.len(), |e| start + 1 + e);
        match lines[start + 1..end].iter().position(|l| l.split('=').next().map(str::trim) == Some(key)) {
            Some(k) => lines[start + 1 + k] = line,
            None => {
                while end > start + 1 && lines[end - 1].trim().is_empty() {
                    end -= 1;
                }
                lines.insert(end, line);
            }
        }
    }
    let text = lines.join("\n") + "\n";
    assert_eq!(scene(&text, &[]), scene(base, overrides), "the scene file of {overrides:?}:\n{text}");
    text
}

/// `base` with `overrides` (`KEY=VALUE`, as `--set`).
pub fn scene(base: &str, overrides: &[&str]) -> Scene {
    Scene::from_toml(base).expect("a shared test scene parses").with_overrides(overrides).expect("valid overrides")
}
