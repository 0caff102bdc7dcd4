//! `DIR/study.json`: the study as `icepic report --study DIR` draws it: the base-case peak per
//! shape (Table 1, Fig. 6), the one-at-a-time sweeps of the circle (Figs 7-9) and the fitted
//! shape coefficients (Table 2). `icepic study` writes it ([`StudyFile::of`]); the report reads
//! it with the same types, leniently: a key missing is empty, unknown keys are ignored, and a
//! number written as `null` (NaN) reads as missing. The layout is in the book's report page
//! ("The report's inputs").

use icepic_solver::scene::Shape;
use serde::{Deserialize, Serialize};

use super::plan::Point;
use super::StudyReport;
use crate::paper::{BASE_H, BASE_PHI, BASE_V};

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct StudyFile {
    /// One entry per shape run at base conditions.
    pub shapes: Vec<ShapeRun>,
    pub sweeps: Sweeps,
    /// S of Eq. 4.4 per shape, fitted.
    pub shape_coefficients: Vec<ShapeCoefficient>,
}

/// A shape at base conditions: its peak (Table 1) and optionally its force history (Fig. 6),
/// given inline or as a run file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ShapeRun {
    /// The shape's name in scene files (`square`, `rotated_square`, ...).
    pub shape: String,
    /// Peak Fx, mask reaction (N).
    pub peak_fx_n: Option<f64>,
    /// (t s, Fx N) pairs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub history: Option<Vec<(f64, f64)>>,
    /// A run file holding the history, relative to the study folder.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub run: Option<String>,
}

/// The sweeps of Figs 7-9; swept values are h in m, phi in degrees and V in m/s.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Sweeps {
    pub thickness: Option<Sweep>,
    pub friction_angle: Option<Sweep>,
    pub speed: Option<Sweep>,
}

/// One parameter varied for one shape, the others at base conditions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Sweep {
    pub shape: String,
    pub points: Vec<SweepPoint>,
}

impl Default for Sweep {
    /// The paper's sweeps are of the circle.
    fn default() -> Sweep {
        Sweep { shape: Shape::Circle.name().into(), points: Vec::new() }
    }
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SweepPoint {
    /// The swept value.
    pub value: Option<f64>,
    /// Peak Fx, mask reaction (N).
    pub peak_fx_n: Option<f64>,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ShapeCoefficient {
    pub shape: String,
    pub s: Option<f64>,
}

impl StudyFile {
    /// The study file of a report: the base peaks of the runs that finished, the circle's three
    /// sweeps sorted by the swept value, and the joint fit's S.
    pub fn of(rep: &StudyReport) -> StudyFile {
        let near = |a: f64, b: f64| (a - b).abs() < 1e-9;
        let base = |p: &Point| near(p.h, BASE_H) && near(p.phi, BASE_PHI) && near(p.v, BASE_V);
        let sweep = |vary: fn(&Point) -> f64, fixed: &dyn Fn(&Point) -> bool| {
            let mut points: Vec<(f64, f64)> = rep
                .results
                .iter()
                .filter(|r| r.point.shape == Shape::Circle && r.error.is_none() && fixed(&r.point))
                .map(|r| (vary(&r.point), r.peak_mn * 1e6))
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            let points = points.into_iter().map(|(x, f)| SweepPoint { value: Some(x), peak_fx_n: Some(f) }).collect();
            Some(Sweep { shape: Shape::Circle.name().into(), points })
        };
        StudyFile {
            shapes: rep
                .results
                .iter()
                .filter(|r| base(&r.point) && r.error.is_none())
                .map(|r| ShapeRun {
                    shape: r.point.shape.name().into(),
                    peak_fx_n: Some(r.peak_mn * 1e6),
                    ..ShapeRun::default()
                })
                .collect(),
            sweeps: Sweeps {
                thickness: sweep(|p| p.h, &|p| near(p.phi, BASE_PHI) && near(p.v, BASE_V)),
                friction_angle: sweep(|p| p.phi, &|p| near(p.h, BASE_H) && near(p.v, BASE_V)),
                speed: sweep(|p| p.v, &|p| near(p.h, BASE_H) && near(p.phi, BASE_PHI)),
            },
            shape_coefficients: rep
                .table2
                .iter()
                .map(|r| ShapeCoefficient { shape: r.shape.name().into(), s: Some(r.fitted) })
                .collect(),
        }
    }

    /// A sweep by its key: `thickness`, `friction_angle` or `speed`.
    pub fn sweep(&self, key: &str) -> Option<&Sweep> {
        match key {
            "thickness" => self.sweeps.thickness.as_ref(),
            "friction_angle" => self.sweeps.friction_angle.as_ref(),
            "speed" => self.sweeps.speed.as_ref(),
            _ => None,
        }
    }

    pub fn shape(&self, shape: &str) -> Option<&ShapeRun> {
        self.shapes.iter().find(|s| s.shape == shape)
    }

    pub fn shape_coefficient(&self, shape: &str) -> Option<f64> {
        self.shape_coefficients.iter().find(|c| c.shape == shape).and_then(|c| c.s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_readme_layout_ignoring_unknown_keys() {
        let text = r#"{"shapes": [{"shape": "square", "peak_fx_n": 5.0e5, "history": [[1.0, 2.0e5]], "note": 1}],
            "sweeps": {"speed": {"points": [{"value": 0.5, "peak_fx_n": 1.3e5}, {"value": 1.0, "peak_fx_n": null}]}},
            "shape_coefficients": [{"shape": "square", "s": 0.30}], "extra": true}"#;
        let f: StudyFile = serde_json::from_str(text).unwrap();
        assert_eq!(f.shape("square").unwrap().history.as_deref(), Some(&[(1.0, 2.0e5)][..]));
        let speed = f.sweep("speed").unwrap();
        assert_eq!(speed.shape, "circle", "a sweep without a shape is the circle's");
        assert_eq!(speed.points[1].peak_fx_n, None, "null reads as missing");
        assert!(f.sweep("thickness").is_none());
        assert_eq!(f.shape_coefficient("square"), Some(0.30));
    }
}
