//! The robustness sweep: scenes spread over the parameter space the model is used in, each of
//! which must run to its duration with every step converged (default solver settings, the
//! adaptive step included). A stop or an unconverged step is a finding about the solver.
//!
//! The points are Roberts' R_d quasirandom sequence (M. Roberts, "The unreasonable effectiveness
//! of quasirandom sequences", 2018): u_k(n) = frac(1/2 + n g^-(k+1)), g the positive root of
//! x^10 = x + 1, which fills the nine dimensions evenly for any count, without the correlated
//! leading points of a Halton sequence in large prime bases, and is the same on every machine: h 0.5-3 m, V 0.1-1.5 m/s, phi 20-50
//! deg, A 0.5-1, P* 5-50 kPa (uniform in log P*), the five shapes and a pair of structures,
//! cells of 5, 10 or 20 m, 8-30 particles per cell. The channel is 600 m x 300 m with a 60 m
//! structure at x = 200 m (a pair: two 40 m squares off the centre line), covered by the ice
//! from x = 100 m to the upstream end as in the base case; the duration is the time the ice takes
//! to drift 1.5 structure widths, 90 m / V, within 60-600 s (chosen so that every speed builds
//! up the ice in front of the structure; that a plateau is reached is not checked).
//!
//! Each result is one JSON file in the output folder, written atomically and named by the point's
//! index, so an interrupted sweep resumes by skipping the files already there, and shards
//! (`--shard K/N`, the points with index % N == K) can run on several machines.

use std::path::{Path, PathBuf};
use std::time::Instant;

use icepic_solver::scene::{Shape, Structure, Structures};
use icepic_solver::{Scene, Simulation};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::files::write_atomic;
use crate::json::nan_if_null;
use crate::study::plan::Shard;

/// The `kind` of a result file.
pub const RESULT_KIND: &str = "icepic.robustness.result";

/// The structure of a sweep point: one of the paper's shapes, or two squares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Layout {
    One(Shape),
    TwoSquares,
}

/// One scene of the sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    /// 1-based index in the quasirandom sequence.
    pub index: usize,
    pub thickness: f64,
    pub speed: f64,
    pub friction_angle_deg: f64,
    pub concentration: f64,
    pub p_star: f64,
    pub layout: Layout,
    pub cell_size: f64,
    pub particles_per_cell: f64,
    pub duration: f64,
}

/// Dimensions of the sweep: h, V, phi, A, P*, layout, cell, particles per cell, and a spare.
const DIMENSIONS: usize = 9;

/// Roberts' generalised golden ratio for `DIMENSIONS`: the positive root of x^(d+1) = x + 1, by
/// Newton's method from 2 (the function is convex there, so the iteration falls monotonically).
fn generalised_golden_ratio() -> f64 {
    let d1 = (DIMENSIONS + 1) as i32;
    let mut x: f64 = 2.0;
    for _ in 0..64 {
        x -= (x.powi(d1) - x - 1.0) / (f64::from(d1) * x.powi(d1 - 1) - 1.0);
    }
    x
}

/// The `n`-th point of the R_d sequence in [0, 1)^DIMENSIONS.
fn quasirandom(n: usize) -> [f64; DIMENSIONS] {
    let g = generalised_golden_ratio();
    let mut u = [0.0; DIMENSIONS];
    for (k, x) in u.iter_mut().enumerate() {
        let alpha = g.powi(-(k as i32 + 1));
        *x = (0.5 + n as f64 * alpha).fract();
    }
    u
}

const LAYOUTS: [Layout; 6] = [
    Layout::One(Shape::Square),
    Layout::One(Shape::Octagon),
    Layout::One(Shape::Circle),
    Layout::One(Shape::Diamond),
    Layout::One(Shape::RotatedSquare),
    Layout::TwoSquares,
];
const CELL_SIZES: [f64; 3] = [5.0, 10.0, 20.0];

/// Round to `step` (the sweep's values are printed and read back as text).
fn round_to(x: f64, step: f64) -> f64 {
    (x / step).round() * step
}

/// The `index`-th point of the sweep (1-based).
pub fn point(index: usize) -> SweepPoint {
    let u = quasirandom(index);
    let pick = |u: f64, n: usize| ((u * n as f64) as usize).min(n - 1);
    let speed = round_to(0.1 + 1.4 * u[1], 0.01);
    SweepPoint {
        index,
        thickness: round_to(0.5 + 2.5 * u[0], 0.01),
        speed,
        friction_angle_deg: round_to(20.0 + 30.0 * u[2], 0.1),
        concentration: round_to(0.5 + 0.5 * u[3], 0.001),
        p_star: round_to(5e3 * 10f64.powf(u[4]), 10.0),
        layout: LAYOUTS[pick(u[5], LAYOUTS.len())],
        cell_size: CELL_SIZES[pick(u[6], CELL_SIZES.len())],
        particles_per_cell: round_to(8.0 + 22.0 * u[7], 0.5),
        duration: round_to((90.0 / speed).clamp(60.0, 600.0), 1.0),
    }
}

/// The first `count` points.
pub fn plan(count: usize) -> Vec<SweepPoint> {
    (1..=count).map(point).collect()
}

/// The reduced sweep of `cargo test`: the same points on 20 m cells for at most 60 s.
pub fn reduced(p: SweepPoint) -> SweepPoint {
    SweepPoint { cell_size: 20.0, duration: p.duration.min(60.0), ..p }
}

/// The scene of a point.
pub fn scene(p: &SweepPoint) -> Scene {
    let mut s = Scene::default();
    s.domain.length = 600.0;
    s.domain.width = 300.0;
    s.domain.cell_size = p.cell_size;
    s.structure = match p.layout {
        Layout::One(shape) => Structures::One(Structure { shape, width: 60.0, center: [200.0, 150.0] }),
        Layout::TwoSquares => Structures::Many(vec![
            Structure { shape: Shape::Square, width: 40.0, center: [200.0, 90.0] },
            Structure { shape: Shape::Square, width: 40.0, center: [260.0, 200.0] },
        ]),
    };
    s.ice.x_min = 100.0;
    s.ice.x_max = 600.0;
    s.ice.thickness = p.thickness;
    s.ice.concentration = p.concentration;
    s.ice.particles_per_cell = p.particles_per_cell;
    s.drift.speed = p.speed;
    s.rheology.friction_angle_deg = p.friction_angle_deg;
    s.rheology.p_star = p.p_star;
    s.time.duration = p.duration;
    s.record.diagnostics = false;
    s
}

/// What the sweep keeps of one scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepResult {
    pub kind: String,
    pub point: SweepPoint,
    pub solver_version: String,
    /// Time reached (s): the duration unless the run stopped.
    pub final_time_seconds: f64,
    pub steps: usize,
    pub rejected_steps: usize,
    pub unconverged_solves: usize,
    #[serde(deserialize_with = "nan_if_null")]
    pub min_dt_seconds: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub peak_fx_newtons: f64,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
    pub wall_seconds: f64,
}

impl SweepResult {
    /// Ran to its duration with every step converged.
    pub fn held(&self) -> bool {
        self.error.is_none() && self.unconverged_solves == 0
    }
}

/// Run one point.
pub fn run_point(p: &SweepPoint) -> SweepResult {
    let clock = Instant::now();
    let s = scene(p);
    let mut r = SweepResult {
        kind: RESULT_KIND.into(),
        point: *p,
        solver_version: icepic_solver::VERSION.into(),
        final_time_seconds: 0.0,
        steps: 0,
        rejected_steps: 0,
        unconverged_solves: 0,
        min_dt_seconds: f64::NAN,
        peak_fx_newtons: f64::NAN,
        error: None,
        wall_seconds: 0.0,
    };
    let summary = match Simulation::run_with(&s, |_, _, _| std::ops::ControlFlow::Continue(())) {
        Ok(out) => out.summary,
        Err(stopped) => {
            r.error = Some(stopped.error.to_string());
            stopped.output.summary
        }
    };
    r.final_time_seconds = summary.final_time_seconds;
    r.steps = summary.steps;
    r.rejected_steps = summary.rejected_steps;
    r.unconverged_solves = summary.unconverged_solves;
    r.min_dt_seconds = summary.min_dt_seconds;
    r.peak_fx_newtons = summary.peak_fx_newtons;
    r.wall_seconds = clock.elapsed().as_secs_f64();
    r
}

/// The result file of a point in `dir`.
pub fn result_path(dir: &Path, p: &SweepPoint) -> PathBuf {
    dir.join(format!("robustness_{:04}.json", p.index))
}

/// Why the sweep could not run or store its results.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("cannot create {}: {source}", .path.display())]
    CreateDir { path: PathBuf, source: std::io::Error },
    #[error(transparent)]
    ThreadPool(#[from] rayon::ThreadPoolBuildError),
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    #[error(transparent)]
    Write(#[from] crate::files::WriteError),
}

/// Run the shard's points of `points` that have no result file in `dir` yet (on `threads`
/// threads, one scene each), writing each result as it completes; return every result of the
/// shard, read back or fresh, in index order. `progress` is called after each fresh run.
pub fn run(
    points: &[SweepPoint],
    dir: &Path,
    shard: Shard,
    threads: usize,
    progress: impl Fn(&SweepResult) + Sync,
) -> Result<Vec<SweepResult>, SweepError> {
    std::fs::create_dir_all(dir).map_err(|source| SweepError::CreateDir { path: dir.to_path_buf(), source })?;
    let mine = shard.select(points);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.max(1)).build()?;
    pool.install(|| {
        mine.par_iter()
            .map(|p| {
                let path = result_path(dir, p);
                if let Some(done) = std::fs::read(&path)
                    .ok()
                    .and_then(|b| serde_json::from_slice::<SweepResult>(&b).ok())
                    .filter(|r| r.point == *p && r.kind == RESULT_KIND)
                {
                    return Ok(done);
                }
                let r = run_point(p);
                let json = serde_json::to_vec_pretty(&r)?;
                write_atomic(&path, &json)?;
                progress(&r);
                Ok(r)
            })
            .collect()
    })
}

/// One line of a result, for the table.
pub fn render_row(r: &SweepResult) -> String {
    let p = &r.point;
    let layout = match p.layout {
        Layout::One(s) => s.name(),
        Layout::TwoSquares => "two_squares",
    };
    let outcome = match (&r.error, r.unconverged_solves) {
        (Some(e), _) => format!("STOPPED at t = {} s: {e}", r.final_time_seconds),
        (None, 0) => "ok".to_string(),
        (None, n) => format!("UNCONVERGED: {n} step(s)"),
    };
    format!(
        "{:>4} h {:4.2} V {:4.2} phi {:4.1} A {:5.3} P* {:5.0} {:<14} {:>2} m {:4.1} ppc {:>3} s | {:>4} steps {:>3} rejected, dt_min {:7.4} s, peak {:7.4} MN | {outcome}",
        p.index,
        p.thickness,
        p.speed,
        p.friction_angle_deg,
        p.concentration,
        p.p_star,
        layout,
        p.cell_size,
        p.particles_per_cell,
        p.duration,
        r.steps,
        r.rejected_steps,
        r.min_dt_seconds,
        r.peak_fx_newtons / 1e6,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_golden_ratio_solves_its_equation() {
        let g = generalised_golden_ratio();
        assert!((g.powi(DIMENSIONS as i32 + 1) - g - 1.0).abs() < 1e-14, "g = {g}");
    }

    #[test]
    fn sweep_points_are_deterministic_and_cover_every_range() {
        let pts = plan(200);
        assert_eq!(pts, plan(200));
        let span = |f: &dyn Fn(&SweepPoint) -> f64| {
            pts.iter().map(f).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)))
        };
        let (lo, hi) = span(&|p| p.thickness);
        assert!(lo < 0.6 && hi > 2.9, "h {lo}..{hi}");
        let (lo, hi) = span(&|p| p.speed);
        assert!(lo < 0.15 && hi > 1.45, "V {lo}..{hi}");
        let (lo, hi) = span(&|p| p.friction_angle_deg);
        assert!(lo < 21.0 && hi > 49.0, "phi {lo}..{hi}");
        let (lo, hi) = span(&|p| p.concentration);
        assert!(lo < 0.51 && hi > 0.99, "A {lo}..{hi}");
        let (lo, hi) = span(&|p| p.p_star);
        assert!(lo < 5.5e3 && hi > 45e3, "P* {lo}..{hi}");
        for layout in LAYOUTS {
            assert!(pts.iter().filter(|p| p.layout == layout).count() >= 25, "{layout:?}");
        }
        for dx in CELL_SIZES {
            assert!(pts.iter().filter(|p| p.cell_size == dx).count() >= 50, "{dx} m");
        }
    }

    #[test]
    fn every_point_is_a_valid_scene() {
        for p in plan(200) {
            scene(&p).validate().unwrap_or_else(|e| panic!("point {}: {e}", p.index));
        }
    }
}
