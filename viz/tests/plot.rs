//! `icepic plot` and `icepic run --plot` as library calls: the figures, from the field snapshots
//! in the run file or from the rerun when the file has none. A small channel on a 20 m grid.

use icepic_harness::record::capture::{self, Capture};
use icepic_harness::record::fields::{self as snapshot, FieldSnapshot};
use icepic_harness::record::{self, Provenance, RecordingInput};
use icepic_solver::Scene;
use icepic_viz::plot::{self, FieldSource, FIGURES};

#[path = "../../tests/scenes/mod.rs"]
mod scenes;

/// The shared square channel on a 20 m grid, recording the fields every `fields_every` steps.
fn scene(fields_every: u32) -> Scene {
    scenes::scene(scenes::SQUARE_CHANNEL, &[&format!("record.fields_every={fields_every}")])
}

fn write_run(dir: &std::path::Path, scene: &Scene) -> (std::path::PathBuf, Capture) {
    let (out, cap) = capture::run_capturing(scene, true, |_, _| {}).unwrap();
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
fn plot_without_snapshots_reruns_the_stored_scene_to_the_peak() {
    let dir = tempfile::tempdir().unwrap();
    let (run, cap) = write_run(dir.path(), &scene(0));
    let live: FieldSnapshot = cap.peak.unwrap();
    let out = plot::plot_file(&run, dir.path(), None).unwrap();
    assert_eq!(out.source, FieldSource::Rerun { t: live.t }, "fields at the time of the peak force");
    let rerun = capture::rerun_to(&scene(0), live.t).unwrap();
    assert_eq!(rerun, live, "the rerun reproduces the live fields bit for bit (same machine)");
}
