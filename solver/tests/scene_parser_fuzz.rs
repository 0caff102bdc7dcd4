//! Fuzzing the scene parser with proptest: whatever the input, `Scene::from_toml` and
//! `Scene::with_override` return Ok or a `SceneError` and never panic; every error message is
//! non-empty and every accepted scene validates again after a round trip through TOML.
//!
//! Three generators, each `FUZZ_CASES` inputs by default (raise with PROPTEST_CASES):
//! arbitrary strings, arbitrary bytes (decoded lossily, as a file could be), and scene-shaped
//! text built from real table and key names with hostile values, which reaches validation.

use icepic_solver::Scene;
use proptest::prelude::*;

/// Parsing is microseconds, so the fuzz can afford more cases than the simulation properties.
const FUZZ_CASES: u32 = 2000;

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(FUZZ_CASES);
    ProptestConfig { cases, ..ProptestConfig::default() }
}

fn check(text: &str) {
    match Scene::from_toml(text) {
        Ok(scene) => {
            let again = Scene::from_toml(&scene.to_toml()).expect("an accepted scene round-trips");
            assert_eq!(again, scene);
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

const KEYS: &[(&str, &[&str])] = &[
    ("domain", &["length", "width", "cell_size", "lenght"]),
    ("structure", &["shape", "width", "center"]),
    ("[structure]", &["shape", "width", "center"]),
    ("ice", &["thickness", "concentration", "x_min", "x_max", "y_min", "y_max", "particles_per_cell", "density"]),
    ("drift", &["speed", "wind_speed", "wind_direction_deg", "water_drag", "water_density", "air_drag", "air_density"]),
    ("rheology", &["friction_angle_deg", "p_star", "k", "e0", "tension_cutoff", "relaxation_time", "floe_length"]),
    ("time", &["dt", "duration"]),
    ("record", &["diagnostics", "fields_every"]),
    ("solver", &["linear", "max_pseudo_iterations", "pseudo_tolerance", "sor_omega", "min_thickness", "delta_min"]),
    ("nonsense", &["x"]),
];

fn hostile_value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| format!("{v:?}")),
        (-2000.0..2000.0f64).prop_map(|v| format!("{v:?}")),
        any::<i64>().prop_map(|v| v.to_string()),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        Just("1e308".to_string()),
        Just("5e-324".to_string()),
        Just("true".to_string()),
        Just("\"circle\"".to_string()),
        Just("\"sor\"".to_string()),
        Just("[1.0, 2.0]".to_string()),
        Just("[]".to_string()),
        Just("{ a = 1 }".to_string()),
        "\"[a-z_]{0,12}\"",
        (-1e4..1e4f64, -1e4..1e4f64).prop_map(|(a, b)| format!("[{a:?}, {b:?}]")),
    ]
}

/// A scene-shaped file: a few tables from `KEYS`, each with a few keys and hostile values.
fn scene_like() -> impl Strategy<Value = String> {
    let table = (0..KEYS.len()).prop_flat_map(|t| {
        let (name, keys) = KEYS[t];
        prop::collection::vec((0..keys.len(), hostile_value()), 0..4).prop_map(move |kv| {
            let mut s = format!("[{name}]\n");
            for (k, v) in kv {
                s.push_str(&format!("{} = {v}\n", keys[k]));
            }
            s
        })
    });
    prop::collection::vec(table, 0..5).prop_map(|t| t.concat())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn arbitrary_strings_never_panic_the_parser(text in any::<String>()) {
        check(&text);
    }

    #[test]
    fn arbitrary_bytes_never_panic_the_parser(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        check(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn scene_shaped_text_with_hostile_values_never_panics(text in scene_like()) {
        check(&text);
    }

    #[test]
    fn arbitrary_overrides_never_panic(key in "[a-z_\\[\\]0-9.]{0,30}", value in hostile_value(), raw in any::<String>()) {
        let base = Scene::default();
        for assignment in [format!("{key}={value}"), raw.clone(), format!("{key}={raw}")] {
            match base.with_override(&assignment) {
                Ok(s) => s.validate().unwrap(),
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            }
        }
    }
}
