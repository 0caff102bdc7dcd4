//! The field snapshots of a run file (`record.fields_every`): `/fields/cells` and
//! `/fields/nodes` as `foxglove.Grid` messages read back equal to the fields captured during the
//! run, to f32 rounding. A small channel on a 20 m grid.

use icepic_harness::record::{self, capture, fields, Provenance, RecordingInput};
use icepic_solver::Scene;

#[path = "../../tests/scenes/mod.rs"]
mod scenes;

/// The shared square channel on a 20 m grid, recording the fields every `fields_every` steps.
fn scene(fields_every: u32) -> Scene {
    scenes::scene(scenes::SQUARE_CHANNEL, &[&format!("record.fields_every={fields_every}")])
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
