//! The field snapshots of a run file (`record.fields_every`): `/fields/cells` and
//! `/fields/nodes` as `foxglove.Grid` messages read back equal to the fields captured during the
//! run, to f32 rounding. A small channel on a 20 m grid.

use icepic_harness::record::{self, capture, fields, Provenance, RecordingInput};
use icepic_solver::Scene;

/// 400 m x 200 m, a 60 m square, ice from its face to the upstream end; 12 steps of 1 s.
fn scene(fields_every: u32) -> Scene {
    let toml = format!(
        r#"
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
[record]
fields_every = {fields_every}
"#
    );
    Scene::from_toml(&toml).unwrap()
}

#[test]
fn recorded_snapshots_equal_the_live_fields_to_f32_rounding() {
    let scene = scene(6);
    let (out, cap) = capture::run_capturing(&scene, false, |_, _| {}).unwrap();
    let input = RecordingInput {
        scene: &scene,
        scene_file: None,
        overrides: &[],
        provenance: Provenance::current(),
        golden: None,
    };
    let bytes = record::encode_with_channels(&out, &input, &fields::channels(&cap.snapshots)).unwrap();
    record::decode(&bytes).expect("a run file with field channels still reads as a recording");
    let back = fields::read_snapshots(&bytes).unwrap();
    assert_eq!(back.len(), cap.snapshots.len());
    let close = |a: &[f64], b: &[f64], what: &str| {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            // f32 keeps 24 bits: relative rounding <= 2^-24.
            assert!((x - y).abs() <= y.abs() * 6e-8 + 1e-30, "{what}: {x} vs {y}");
        }
    };
    for (r, l) in back.iter().zip(&cap.snapshots) {
        assert_eq!((r.t, r.nx, r.ny, r.dx), (l.t, l.nx, l.ny, l.dx));
        close(&r.concentration, &l.concentration, "concentration");
        close(&r.thickness, &l.thickness, "thickness");
        close(&r.pressure, &l.pressure, "pressure");
        close(&r.sigma_xx, &l.sigma_xx, "sigma_xx");
        close(&r.u, &l.u, "u");
        close(&r.v, &l.v, "v");
    }
    let some_ice = back.last().unwrap();
    assert!(some_ice.sigma_xx.iter().any(|&s| s > 0.0), "compressive stress is positive somewhere");
}
