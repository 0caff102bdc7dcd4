//! `icepic plot` and `icepic run --plot` as library calls: the figures, the field snapshots in
//! the run file, and the rerun when the file has none. A small channel on a 20 m grid.

use icepic_harness::record::{self, Provenance, RecordingInput};
use icepic_solver::Scene;
use icepic_viz::plot::{self, FieldSource, FIGURES};
use icepic_viz::snapshot::{self, FieldSnapshot};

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

fn write_run(dir: &std::path::Path, scene: &Scene) -> (std::path::PathBuf, plot::Capture) {
    let (out, cap) = plot::run_capturing(scene, true, |_, _| {}).unwrap();
    let input =
        RecordingInput { scene, scene_file: None, overrides: &[], provenance: Provenance::current(), golden: None };
    let bytes = record::encode_with_channels(&out, &input, &snapshot::channels(&cap.snapshots)).unwrap();
    let path = dir.join("run.mcap");
    std::fs::write(&path, bytes).unwrap();
    (path, cap)
}

fn png_size(path: &std::path::Path) -> (u32, u32) {
    let img = image::load_from_memory(&std::fs::read(path).unwrap()).unwrap();
    (img.width(), img.height())
}

#[test]
fn plot_writes_png_and_svg_of_each_figure() {
    let dir = tempfile::tempdir().unwrap();
    let (run, _) = write_run(dir.path(), &scene(4));
    let out = plot::plot_file(&run, dir.path(), None).unwrap();
    assert_eq!(out.files.len(), 2 * FIGURES.len());
    for stem in FIGURES {
        let (w, h) = png_size(&dir.path().join(format!("{stem}.png")));
        assert!(w >= 600 && h >= 200, "{stem}.png is {w} x {h}");
        let svg = std::fs::read_to_string(dir.path().join(format!("{stem}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{stem}.svg is one SVG document");
        let axis = if stem == "fig2_force" { "time t (s)" } else { "x (m)" };
        assert!(svg.contains(axis), "{stem}.svg labels its axis {axis:?}");
    }
    for (stem, unit) in
        [("fig3_concentration", "concentration A (-)"), ("fig4_sigma_xx", "(kN/m)"), ("fig5_velocity", "(m/s)")]
    {
        let svg = std::fs::read_to_string(dir.path().join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains(unit), "{stem}: the colour bar names its unit {unit:?}");
    }
}

#[test]
fn plot_reads_the_recorded_snapshot_nearest_the_peak() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scene(4);
    let (run, cap) = write_run(dir.path(), &sc);
    assert_eq!(cap.snapshots.len(), 3, "steps 4, 8, 12");
    let out = plot::plot_file(&run, dir.path(), Some(7.0)).unwrap();
    assert_eq!(out.source, FieldSource::Recorded { t: 8.0 });
    assert_eq!(out.requested_time, 7.0);
}

#[test]
fn recorded_snapshots_equal_the_live_fields_to_f32_rounding() {
    let dir = tempfile::tempdir().unwrap();
    let (run, cap) = write_run(dir.path(), &scene(6));
    let bytes = std::fs::read(&run).unwrap();
    record::decode(&bytes).expect("a run file with field channels still reads as a recording");
    let back = snapshot::read_snapshots(&bytes).unwrap();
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

#[test]
fn plot_without_snapshots_reruns_the_stored_scene_to_the_peak() {
    let dir = tempfile::tempdir().unwrap();
    let (run, cap) = write_run(dir.path(), &scene(0));
    let live: FieldSnapshot = cap.peak.unwrap();
    let out = plot::plot_file(&run, dir.path(), None).unwrap();
    assert_eq!(out.source, FieldSource::Rerun { t: live.t }, "fields at the time of the peak force");
    let rerun = plot::rerun_to(&scene(0), live.t).unwrap();
    assert_eq!(rerun, live, "the rerun reproduces the live fields bit for bit (same machine)");
}
