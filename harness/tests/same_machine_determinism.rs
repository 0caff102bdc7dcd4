//! Same build, same machine: a run is bit-for-bit reproducible, whatever else runs beside it.
//! The solver is single-threaded and has no random numbers, no hash-ordered iteration and no
//! global state; two runs of one scene at the same time on two threads and a third after them
//! give identical force histories, compared as f64 bits and as the bytes of the `/force`
//! messages that go into an MCAP file.

use icepic_solver::{RunOutput, Scene, Simulation};

fn scene() -> Scene {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../golden/scenes/dense_fast.toml");
    let text = std::fs::read_to_string(path).unwrap();
    Scene::from_toml(&text).unwrap().with_override("time.duration=12").unwrap()
}

fn force_bytes(out: &RunOutput) -> Vec<u8> {
    out.forces.iter().flat_map(|f| serde_json::to_vec(f).unwrap()).collect()
}

fn force_bits(out: &RunOutput) -> Vec<u64> {
    out.forces.iter().flat_map(|f| [f.t, f.fx, f.fy, f.fx_line, f.fy_line, f.max_stress]).map(f64::to_bits).collect()
}

/// The diagnostics without the wall-clock stage times, which are not results.
fn diagnostics_without_times(out: &RunOutput) -> Vec<u8> {
    out.diagnostics
        .iter()
        .flat_map(|d| {
            let mut v = serde_json::to_value(d).unwrap();
            v.as_object_mut().unwrap().remove("times");
            serde_json::to_vec(&v).unwrap()
        })
        .collect()
}

#[test]
fn two_runs_of_one_scene_give_identical_bytes_of_the_force_history() {
    let scene = scene();
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(|| Simulation::run(&scene, |_, _| {}).unwrap());
        let b = s.spawn(|| Simulation::run(&scene, |_, _| {}).unwrap());
        (a.join().unwrap(), b.join().unwrap())
    });
    let c = Simulation::run(&scene, |_, _| {}).unwrap();
    assert!(a.forces.iter().any(|f| f.fx != 0.0), "the scene must load the structure");
    for other in [&b, &c] {
        assert_eq!(force_bits(&a), force_bits(other));
        assert_eq!(force_bytes(&a), force_bytes(other));
        assert_eq!(diagnostics_without_times(&a), diagnostics_without_times(other));
    }
}
