//! The figures of one run, as `icepic plot RUN.mcap` and `icepic run --plot` write them:
//! `fig2_force.{png,svg}` (force history), and at a chosen time (default: the time of the peak
//! of Fx by the mask reaction) `fig3_concentration`, `fig4_sigma_xx` and `fig5_velocity`.
//!
//! The fields come from the run file's `foxglove.Grid` snapshots when it has them (the nearest
//! snapshot to the chosen time), otherwise from a rerun of the stored scene up to that time
//! (the solver is deterministic on one machine, `harness/tests/same_machine_determinism.rs`).

use std::path::{Path, PathBuf};

use icepic_harness::force_metrics;
use icepic_harness::record::fields::{self as snapshot, FieldSnapshot};
use icepic_harness::record::{self, capture};
use icepic_solver::{ForceSample, Scene};

use crate::figures::{self, FieldMap, ForceHistory, MapFrame, Picture, VelocityField};

/// Where the field figures' data came from.
#[derive(Debug, Clone, PartialEq)]
pub enum FieldSource {
    /// A snapshot stored in the run file, at time `t` (s).
    Recorded { t: f64 },
    /// A rerun of the stored scene up to `t` (s).
    Rerun { t: f64 },
    /// Captured while the run was going (`icepic run --plot`).
    Live { t: f64 },
}

impl FieldSource {
    pub fn time(&self) -> f64 {
        match *self {
            FieldSource::Recorded { t } | FieldSource::Rerun { t } | FieldSource::Live { t } => t,
        }
    }
    pub fn describe(&self) -> String {
        match *self {
            FieldSource::Recorded { t } => format!("fields at t = {t} s read from the run file's snapshots"),
            FieldSource::Rerun { t } => {
                format!("fields at t = {t} s computed by rerunning the stored scene (the file has no snapshots)")
            }
            FieldSource::Live { t } => format!("fields at t = {t} s captured during the run"),
        }
    }
}

/// The figure files, by stem; each is written as `.png` and `.svg`.
pub const FIGURES: [&str; 4] = ["fig2_force", "fig3_concentration", "fig4_sigma_xx", "fig5_velocity"];

/// What a plot wrote.
#[derive(Debug, Clone)]
pub struct PlotOutput {
    pub files: Vec<PathBuf>,
    pub source: FieldSource,
    /// The time asked for (s): the requested one or the peak's.
    pub requested_time: f64,
}

/// A run's scene title: shape, width, h, V, phi.
pub fn describe_scene(scene: &Scene) -> String {
    let shapes: Vec<String> =
        scene.structures().iter().map(|s| format!("{} {} m", s.shape.name().replace('_', " "), s.width)).collect();
    format!(
        "{}, h = {} m, V = {} m/s, φ = {}°, {} m cells",
        shapes.join(" + "),
        scene.ice.thickness,
        scene.drift.speed,
        scene.rheology.friction_angle_deg,
        scene.domain.cell_size
    )
}

fn frame(scene: &Scene, title: String) -> MapFrame {
    MapFrame { length: scene.domain.length, width: scene.domain.width, structures: scene.structures().to_vec(), title }
}

/// Why a run's figures could not be made; each names the file it concerns.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("{}: cannot read: {source}", .path.display())]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{}: {source}", .path.display())]
    Decode { path: PathBuf, source: record::DecodeError },
    #[error("{}: stored scene: {source}", .path.display())]
    StoredScene { path: PathBuf, source: Box<icepic_solver::SceneError> },
    #[error("{}: {source}", .path.display())]
    Snapshots { path: PathBuf, source: snapshot::GridError },
    #[error(transparent)]
    Series(#[from] record::SeriesError),
    #[error(transparent)]
    Rerun(#[from] capture::RerunError),
    #[error(transparent)]
    Figure(#[from] figures::FigureError),
    #[error("{}: {source}", .path.display())]
    CreateDir { path: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Write(#[from] icepic_harness::files::WriteError),
}

/// The four pictures of a run: force history (marking the fields' time) and the fields.
pub fn pictures(scene: &Scene, forces: &[ForceSample], fields: &FieldSnapshot) -> Result<Vec<Picture>, PlotError> {
    let what = describe_scene(scene);
    let t = fields.t;
    let history = ForceHistory {
        title: format!("Force on the structure: {what}"),
        samples: forces.iter().map(|f| (f.t, f.fx, f.fx_line, f.fy)).collect(),
        marker: Some(t),
        peak: Some(force_metrics::peak_fx(forces)).filter(|p| p.value.is_finite()).map(|p| (p.t, p.value)),
    };
    Ok(vec![
        figures::render(&history)?,
        figures::render(&FieldMap::concentration(frame(scene, format!("Ice concentration at t = {t} s")), fields))?,
        figures::render(&FieldMap::sigma_xx(
            frame(scene, format!("Stress −σxx (compressive positive) at t = {t} s")),
            fields,
        ))?,
        figures::render(&VelocityField::new(frame(scene, format!("Ice velocity at t = {t} s")), fields))?,
    ])
}

/// Write the pictures of [`pictures`] into `dir` (each through a temporary file and a rename).
pub fn write_pictures(dir: &Path, pics: &[Picture]) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|source| PlotError::CreateDir { path: dir.to_path_buf(), source })?;
    let mut files = Vec::new();
    for (stem, p) in FIGURES.iter().zip(pics) {
        for (ext, bytes) in [("png", p.png.as_slice()), ("svg", p.svg.as_bytes())] {
            let path = dir.join(format!("{stem}.{ext}"));
            icepic_harness::files::write_atomic(&path, bytes)?;
            files.push(path);
        }
    }
    Ok(files)
}

/// `icepic plot`: the four figures of a run file into `dir`, the fields at `time` (default:
/// the peak's time).
pub fn plot_file(path: &Path, dir: &Path, time: Option<f64>) -> Result<PlotOutput, PlotError> {
    let (pics, source, requested_time) = pictures_of_file(path, time)?;
    let files = write_pictures(dir, &pics)?;
    Ok(PlotOutput { files, source, requested_time })
}

/// The four pictures of a run file (as [`plot_file`], without writing them), where their
/// fields came from, and the time asked for.
pub fn pictures_of_file(path: &Path, time: Option<f64>) -> Result<(Vec<Picture>, FieldSource, f64), PlotError> {
    let at = || path.to_path_buf();
    let bytes = std::fs::read(path).map_err(|source| PlotError::Read { path: at(), source })?;
    let rec = record::decode(&bytes).map_err(|source| PlotError::Decode { path: at(), source })?;
    let scene =
        Scene::from_toml(rec.scene_toml()).map_err(|e| PlotError::StoredScene { path: at(), source: Box::new(e) })?;
    let forces = rec.forces()?;
    let requested_time = time.unwrap_or_else(|| force_metrics::peak_fx(&forces).t);
    let snapshots = snapshot::read_snapshots(&bytes).map_err(|source| PlotError::Snapshots { path: at(), source })?;
    let (fields, source) = match snapshots
        .into_iter()
        .min_by(|a, b| (a.t - requested_time).abs().total_cmp(&(b.t - requested_time).abs()))
    {
        Some(s) => {
            let t = s.t;
            (s, FieldSource::Recorded { t })
        }
        None => {
            let s = capture::rerun_to(&scene, requested_time)?;
            let t = s.t;
            (s, FieldSource::Rerun { t })
        }
    };
    Ok((pictures(&scene, &forces, &fields)?, source, requested_time))
}
