//! Which scenes a study runs: the design (one parameter at a time around the base case, or the
//! full Cartesian product), the axes and shapes selected, the resolution, and the shard.
//!
//! The paper's section 4 varied h in {0.5, 1, 2, 4} m, phi in {35, 40, 45} deg and V in
//! {0.1, 0.2, 0.5, 1} m/s. Its Figs. 7-9 (circle) vary one parameter at a time around the base
//! case (h = 1 m, phi = 40 deg, V = 0.5 m/s) and its Fig. 6 / Table 1 compare the five shapes at
//! base conditions. The default design is that one-at-a-time design for all five shapes
//! (1 base + 3 h + 2 phi + 3 V = 9 scenes per shape, 45 in all); `Design::Full` is the product
//! (5 x 4 x 3 x 4 = 240 scenes).

use std::fmt;

use icepic_solver::scene::{Shape, Structure, Structures};
use icepic_solver::{Scene, SceneError};
use serde::{Deserialize, Serialize};

use crate::paper::{BASE_H, BASE_PHI, BASE_V};

/// The paper's values (section 4).
pub const THICKNESSES: [f64; 4] = [0.5, 1.0, 2.0, 4.0];
pub const FRICTION_ANGLES: [f64; 3] = [35.0, 40.0, 45.0];
pub const SPEEDS: [f64; 4] = [0.1, 0.2, 0.5, 1.0];

/// One point of the parameter space.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub shape: Shape,
    /// Thickness h (m).
    pub h: f64,
    /// Friction angle phi (deg).
    pub phi: f64,
    /// Drift speed V (m/s).
    pub v: f64,
}

impl Point {
    pub fn base(shape: Shape) -> Point {
        Point { shape, h: BASE_H, phi: BASE_PHI, v: BASE_V }
    }
    pub fn is_base(&self) -> bool {
        self.h == BASE_H && self.phi == BASE_PHI && self.v == BASE_V
    }
}

impl fmt::Display for Point {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{} h={} phi={} V={}", self.shape.name(), self.h, self.phi, self.v)
    }
}

/// The parameters a one-at-a-time design can vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    H,
    Phi,
    V,
}

/// A study option given a value it does not take (each message names the option and what it
/// takes).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("unknown axis '{0}': expected h, phi or v")]
    UnknownAxis(String),
    #[error("unknown design '{0}': expected one-at-a-time or full")]
    UnknownDesign(String),
    #[error("unknown resolution '{0}': expected study, paper or tiny")]
    UnknownResolution(String),
    #[error("--courant {0}: the Courant number must be positive and finite")]
    Courant(f64),
    #[error("--max-dt {0}: the largest step must be positive and finite (s)")]
    MaxDt(f64),
    #[error("--shard '{0}': expected K/N with 0 <= K < N, e.g. 0/4")]
    Shard(String),
}

impl Axis {
    pub const ALL: [Axis; 3] = [Axis::H, Axis::Phi, Axis::V];
    pub fn name(self) -> &'static str {
        match self {
            Axis::H => "h",
            Axis::Phi => "phi",
            Axis::V => "v",
        }
    }
    pub fn parse(s: &str) -> Result<Axis, PlanError> {
        match s.to_ascii_lowercase().as_str() {
            "h" | "thickness" => Ok(Axis::H),
            "phi" | "friction_angle" => Ok(Axis::Phi),
            "v" | "speed" | "velocity" => Ok(Axis::V),
            _ => Err(PlanError::UnknownAxis(s.into())),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Design {
    /// Base case per shape plus one parameter changed at a time (the paper's Figs. 6-9).
    OneAtATime,
    /// Every combination of the selected shapes and values.
    Full,
}

impl Design {
    pub fn parse(s: &str) -> Result<Design, PlanError> {
        match s {
            "one-at-a-time" | "one_at_a_time" | "oat" => Ok(Design::OneAtATime),
            "full" => Ok(Design::Full),
            _ => Err(PlanError::UnknownDesign(s.into())),
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Design::OneAtATime => "one-at-a-time",
            Design::Full => "full",
        }
    }
}

/// The numerical size of every scene of the study; everything physical is the paper's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Resolution {
    pub name: &'static str,
    pub cell_size: f64,
    pub particles_per_cell: f64,
    /// The time step (s), unless `courant` is set.
    pub dt: f64,
    /// With `Some`, each scene's time step follows its drift ([`Courant`]) in place of `dt`.
    pub courant: Option<Courant>,
    pub duration: f64,
}

/// A time step that follows the drift: dt = min(C dx / V, max_dt). The force needs a transport
/// Courant number V dt / dx, not a time; at the slowest drift C dx / V alone gives so few
/// steps that the peak moves, hence the cap (both measured over the one-at-a-time design: the
/// book's Convergence page and Validation: the parametric study).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Courant {
    /// C, the drift's Courant number V dt / dx.
    pub number: f64,
    /// The largest step (s).
    pub max_dt: f64,
}

impl Resolution {
    /// The paper's resolution (10 m, 30 particles per cell, dt = 1 s, 300 s).
    pub const PAPER: Resolution = Resolution {
        name: "paper",
        cell_size: 10.0,
        particles_per_cell: 30.0,
        dt: 1.0,
        courant: None,
        duration: 300.0,
    };
    /// The default study resolution, chosen so that the 45 scenes of the default design finish
    /// in under 30 minutes on 2 cores; it reads the base case's peak low (the book's
    /// Validation: the parametric study gives by how much).
    pub const STUDY: Resolution =
        Resolution { name: "study", cell_size: 20.0, particles_per_cell: 8.0, dt: 2.0, courant: None, duration: 300.0 };
    /// Seconds a scene, for tests and the cluster smoke test; not for conclusions.
    pub const TINY: Resolution =
        Resolution { name: "tiny", cell_size: 20.0, particles_per_cell: 4.0, dt: 2.0, courant: None, duration: 40.0 };

    pub fn parse(s: &str) -> Result<Resolution, PlanError> {
        match s {
            "paper" => Ok(Resolution::PAPER),
            "study" => Ok(Resolution::STUDY),
            "tiny" => Ok(Resolution::TINY),
            _ => Err(PlanError::UnknownResolution(s.into())),
        }
    }

    /// This resolution with the time step of each scene set by its drift ([`Courant`]).
    pub fn with_courant(self, number: f64, max_dt: f64) -> Result<Resolution, PlanError> {
        if !(number > 0.0 && number.is_finite()) {
            return Err(PlanError::Courant(number));
        }
        if !(max_dt > 0.0 && max_dt.is_finite()) {
            return Err(PlanError::MaxDt(max_dt));
        }
        Ok(Resolution { courant: Some(Courant { number, max_dt }), ..self })
    }

    /// The time step of a scene drifting at `speed` (m/s).
    pub fn dt_for(&self, speed: f64) -> f64 {
        match self.courant {
            Some(c) => (c.number * self.cell_size / speed).min(c.max_dt),
            None => self.dt,
        }
    }

    pub fn describe(&self) -> String {
        let dt = match self.courant {
            Some(c) => format!("dt = min({} x {} m / V, {} s)", c.number, self.cell_size, c.max_dt),
            None => format!("dt = {} s", self.dt),
        };
        format!(
            "{}: {} m cells, {} particles per cell, {dt}, {} s simulated",
            self.name, self.cell_size, self.particles_per_cell, self.duration
        )
    }
}

/// What to run: the design, the selection, the resolution and extra overrides.
#[derive(Debug, Clone, PartialEq)]
pub struct StudySpec {
    pub design: Design,
    /// Shapes to include (all five by default), in the order of [`Shape::ALL`].
    pub shapes: Vec<Shape>,
    /// One-at-a-time: the axes to vary (all by default); the base point is always included.
    /// Full: the axes listed take all their values, the others stay at the base value.
    pub axes: Vec<Axis>,
    pub resolution: Resolution,
    /// `--set KEY=VALUE` applied to every scene after the point and the resolution.
    pub overrides: Vec<String>,
}

impl Default for StudySpec {
    fn default() -> Self {
        StudySpec {
            design: Design::OneAtATime,
            shapes: Shape::ALL.to_vec(),
            axes: Axis::ALL.to_vec(),
            resolution: Resolution::STUDY,
            overrides: Vec::new(),
        }
    }
}

/// One scene of the plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedScene {
    pub point: Point,
    pub scene: Scene,
    /// Hash of the resolved scene's TOML (16 hex digits): the result file's name.
    pub key: String,
}

impl PlannedScene {
    pub fn file_name(&self) -> String {
        result_file_name(&self.key)
    }
}

pub fn result_file_name(key: &str) -> String {
    format!("scene-{key}.json")
}

/// The points of a design, in a fixed order (shapes in [`Shape::ALL`] order, then h, phi, V).
pub fn points(spec: &StudySpec) -> Vec<Point> {
    let values = |axis: Axis| -> Vec<f64> {
        let (all, base): (&[f64], f64) = match axis {
            Axis::H => (&THICKNESSES, BASE_H),
            Axis::Phi => (&FRICTION_ANGLES, BASE_PHI),
            Axis::V => (&SPEEDS, BASE_V),
        };
        if spec.axes.contains(&axis) {
            all.to_vec()
        } else {
            vec![base]
        }
    };
    let shapes: Vec<Shape> = Shape::ALL.iter().copied().filter(|s| spec.shapes.contains(s)).collect();
    let mut out = Vec::new();
    for shape in shapes {
        match spec.design {
            Design::Full => {
                for &h in &values(Axis::H) {
                    for &phi in &values(Axis::Phi) {
                        for &v in &values(Axis::V) {
                            out.push(Point { shape, h, phi, v });
                        }
                    }
                }
            }
            Design::OneAtATime => {
                let base = Point::base(shape);
                out.push(base);
                for axis in Axis::ALL {
                    if !spec.axes.contains(&axis) {
                        continue;
                    }
                    for x in values(axis) {
                        let p = match axis {
                            Axis::H => Point { h: x, ..base },
                            Axis::Phi => Point { phi: x, ..base },
                            Axis::V => Point { v: x, ..base },
                        };
                        if !p.is_base() {
                            out.push(p);
                        }
                    }
                }
            }
        }
    }
    out
}

/// The scene of a point at a resolution: the base case with the structure's shape (100 m wide,
/// as in the paper; the rotated square is the 100 m square turned 45 deg), h, phi and V set.
pub fn scene_for(point: &Point, resolution: &Resolution, overrides: &[String]) -> Result<Scene, SceneError> {
    let mut s = Scene {
        structure: Structures::One(Structure { shape: point.shape, ..Structure::default() }),
        ..Scene::default()
    };
    s.ice.thickness = point.h;
    s.rheology.friction_angle_deg = point.phi;
    s.drift.speed = point.v;
    s.domain.cell_size = resolution.cell_size;
    s.ice.particles_per_cell = resolution.particles_per_cell;
    s.time.dt = resolution.dt_for(point.v);
    s.time.duration = resolution.duration;
    s.with_overrides(overrides)
}

/// Every scene of the spec, in plan order.
pub fn plan(spec: &StudySpec) -> Result<Vec<PlannedScene>, SceneError> {
    points(spec)
        .into_iter()
        .map(|point| {
            let scene = scene_for(&point, &spec.resolution, &spec.overrides)?;
            let key = scene_key(&scene);
            Ok(PlannedScene { point, scene, key })
        })
        .collect()
}

/// A stable 64-bit FNV-1a hash of the resolved scene's TOML, as 16 hex digits. Any change to
/// any key (physics, resolution, solver) gives a new name, so a stale result is never reused.
pub fn scene_key(scene: &Scene) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in scene.to_toml().bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// `--shard K/N`: shard K (0-based) of N takes the scenes at plan positions i with
/// i mod N = K. Round robin spreads the costly scenes (thick ice, fast drift) over the shards.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    pub fn parse(s: &str) -> Result<Shard, PlanError> {
        let bad = || PlanError::Shard(s.into());
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    pub fn select<T: Clone>(&self, items: &[T]) -> Vec<T> {
        items.iter().enumerate().filter(|(i, _)| i % self.count == self.index).map(|(_, x)| x.clone()).collect()
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_design_is_nine_scenes_per_shape() {
        let p = points(&StudySpec::default());
        assert_eq!(p.len(), 45);
        assert_eq!(p.iter().filter(|p| p.is_base()).count(), 5);
    }

    #[test]
    fn full_design_is_the_cartesian_product() {
        let spec = StudySpec { design: Design::Full, ..StudySpec::default() };
        assert_eq!(points(&spec).len(), 5 * 4 * 3 * 4);
    }

    #[test]
    fn one_axis_of_one_shape_is_the_base_and_its_values() {
        let spec = StudySpec { shapes: vec![Shape::Circle], axes: vec![Axis::H], ..StudySpec::default() };
        let hs: Vec<f64> = points(&spec).iter().map(|p| p.h).collect();
        assert_eq!(hs, vec![1.0, 0.5, 2.0, 4.0]);
    }

    #[test]
    fn shards_partition_the_plan() {
        let items: Vec<usize> = (0..45).collect();
        let mut all: Vec<usize> = (0..4).flat_map(|k| Shard { index: k, count: 4 }.select(&items)).collect();
        all.sort();
        assert_eq!(all, items);
        assert!(Shard::parse("4/4").is_err());
        assert_eq!(Shard::parse("1/3"), Ok(Shard { index: 1, count: 3 }));
    }

    #[test]
    fn scene_keys_differ_between_points_and_are_stable() {
        let plan = plan(&StudySpec::default()).unwrap();
        let mut keys: Vec<&str> = plan.iter().map(|p| p.key.as_str()).collect();
        keys.sort();
        keys.dedup();
        assert_eq!(keys.len(), plan.len());
        assert_eq!(scene_key(&plan[0].scene), plan[0].key);
    }

    #[test]
    fn a_courant_number_gives_each_scene_the_step_of_its_drift() {
        let resolution = Resolution::PAPER.with_courant(0.1, 5.0).unwrap();
        let scaled = plan_with(resolution);
        assert_eq!(scaled.len(), 4);
        // dt = C dx / V on 10 m cells, but at most 5 s (0.1 m/s: 10 s uncapped).
        for p in &scaled {
            let (_, expected) = [(0.1, 5.0), (0.2, 5.0), (0.5, 2.0), (1.0, 1.0)]
                .into_iter()
                .find(|&(v, _)| v == p.point.v)
                .expect("one of the paper's speeds");
            approx::assert_relative_eq!(p.scene.time.dt, expected, max_relative = 1e-15);
        }
        let fixed = plan_with(Resolution::PAPER);
        assert!(fixed.iter().all(|p| p.scene.time.dt == 1.0));
        assert!(Resolution::PAPER.describe().contains("dt = 1 s"));
        assert!(resolution.describe().contains("dt = min(0.1 x 10 m / V, 5 s)"));
        for bad in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            assert!(Resolution::PAPER.with_courant(bad, 5.0).is_err(), "{bad}");
            assert!(Resolution::PAPER.with_courant(0.1, bad).is_err(), "{bad}");
        }
    }

    fn plan_with(resolution: Resolution) -> Vec<PlannedScene> {
        plan(&StudySpec { shapes: vec![Shape::Circle], axes: vec![Axis::V], resolution, ..StudySpec::default() })
            .unwrap()
    }
}
