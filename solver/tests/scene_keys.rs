//! The key table of `icepic_solver::scene::keys`, from which `icepic scene` and the book's scene
//! reference are generated, says what the code does: it lists exactly the keys a scene
//! serializes, each bound it states is the one `Scene::validate` enforces, and the commented
//! TOML it produces reads back to the scene it was made from.

use icepic_solver::scene::keys::{Range, TABLES};
use icepic_solver::Scene;

/// The scene with every optional key set, so that all keys serialize.
fn scene_with_every_key() -> Scene {
    Scene::default()
        .with_overrides(&[
            "ice.y_min=0",
            "ice.y_max=500",
            "time.cfl=1",
            "time.dt=1",
            "time.dt_max=2",
            "time.dt_min=0.01",
            "time.max_pressure_change=0.05",
        ])
        .unwrap()
}

#[test]
fn the_key_table_lists_exactly_the_keys_a_scene_serializes() {
    let root = toml::Value::try_from(scene_with_every_key()).unwrap();
    let tables = root.as_table().unwrap();
    let documented: Vec<&str> = TABLES.iter().map(|t| t.name).collect();
    let serialized: Vec<&str> = tables.keys().map(|k| k.as_str()).collect();
    let (mut a, mut b) = (documented.clone(), serialized.clone());
    a.sort();
    b.sort();
    assert_eq!(a, b, "the tables documented and the tables of a scene");
    for t in TABLES {
        let table = tables[t.name].as_table().unwrap();
        let mut keys: Vec<&str> = table.keys().map(|k| k.as_str()).collect();
        let mut docs: Vec<&str> = t.keys.iter().map(|k| k.name).collect();
        keys.sort();
        docs.sort();
        assert_eq!(docs, keys, "[{}]: documented keys against serialized keys", t.name);
        let default = toml::Value::try_from(Scene::default()).unwrap();
        for k in t.keys {
            let is_set = default[t.name].get(k.name).is_some();
            assert_eq!(
                is_set,
                k.unset.is_none(),
                "{}.{}: a key unset by default must say what unset means, and only such a key",
                t.name,
                k.name
            );
        }
    }
}

/// Whether the value is refused, with an error that names the key and what is allowed.
fn rejected(key: &str, value: f64) -> bool {
    match Scene::default().with_override(&format!("{key}={value:?}")) {
        Ok(_) => false,
        Err(e) => {
            let shown = e.to_string();
            assert!(shown.contains(key) && shown.contains("allowed"), "{key} = {value}: the error names the key: {e}");
            true
        }
    }
}

fn accepted(key: &str, value: f64) -> bool {
    Scene::default().with_override(&format!("{key}={value:?}")).is_ok()
}

#[test]
fn every_stated_bound_is_the_one_the_scene_check_enforces() {
    let mut checked = 0;
    for t in TABLES {
        for k in t.keys {
            let key = format!("{}.{}", t.name, k.name);
            let key = key.as_str();
            match k.range {
                Range::Positive => {
                    assert!(rejected(key, 0.0) && rejected(key, -1.0), "{key}: > 0");
                }
                Range::NonNegative => {
                    assert!(rejected(key, -1e-3) && accepted(key, 0.0), "{key}: >= 0");
                }
                Range::Open(lo, hi) => {
                    assert!(rejected(key, lo) && rejected(key, hi), "{key}: open ({lo}, {hi})");
                    assert!(accepted(key, 0.5 * (lo + hi)), "{key}: open ({lo}, {hi})");
                }
                Range::OpenClosed(lo, hi) => {
                    assert!(rejected(key, lo) && accepted(key, hi) && rejected(key, hi + 1e-3), "{key}");
                }
                Range::Closed(lo, hi) => {
                    assert!(accepted(key, lo) && accepted(key, hi), "{key}: [{lo}, {hi}]");
                    assert!(rejected(key, lo - 1e-3) && rejected(key, hi + 1e-3), "{key}: [{lo}, {hi}]");
                }
                Range::AtLeastOne => {
                    let zero = Scene::default().with_override(&format!("{key}=0"));
                    assert!(zero.is_err_and(|e| e.to_string().contains(key)), "{key}: >= 1");
                    assert!(Scene::default().with_override(&format!("{key}=1")).is_ok(), "{key}: 1 allowed");
                }
                Range::OneOf(words) => {
                    for w in words {
                        // `sor` needs the Zhang-Hibler loop; each word is a valid value somewhere.
                        let with = if *w == "sor" { vec!["solver.nonlinear=zhang_hibler"] } else { vec![] };
                        let set = format!("{key}={w}");
                        let all: Vec<&str> = with.into_iter().chain([set.as_str()]).collect();
                        assert!(Scene::default().with_overrides(&all).is_ok(), "{key} = {w}");
                    }
                    assert!(Scene::default().with_override(&format!("{key}=no_such_word")).is_err(), "{key}");
                }
                Range::Bool | Range::Finite | Range::Text(_) => continue,
            }
            checked += 1;
        }
    }
    assert!(checked >= 30, "only {checked} keys have a stated bound");
}

#[test]
fn the_commented_toml_reads_back_to_the_scene_and_prints_e0_readably() {
    let text = Scene::default().commented_toml();
    assert_eq!(Scene::from_toml(&text).unwrap(), Scene::default());
    assert!(text.contains("e0 = 1e-20\n"), "e0 as 1e-20:\n{text}");
    assert!(!text.contains("0.0000000"), "no long zero runs");
    for t in TABLES {
        for k in t.keys {
            assert!(text.contains(&format!("\n{} = ", k.name)) || text.contains(&format!("\n# {} = ", k.name)));
        }
    }
    let every = scene_with_every_key();
    assert_eq!(Scene::from_toml(&every.commented_toml()).unwrap(), every);
    let two = Scene::from_toml(
        "[[structure]]\nshape = \"square\"\ncenter = [460, 150]\nwidth = 60\n\
         [[structure]]\nshape = \"circle\"\ncenter = [460, 350]\nwidth = 60\n",
    )
    .unwrap();
    assert_eq!(Scene::from_toml(&two.commented_toml()).unwrap(), two);
}
