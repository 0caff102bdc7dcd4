//! Validation against the Kulluk field data (paper section 4, after Wright 1999): a circular
//! unit 70 m wide at the waterline in "managed ice with good clearance", h = 2 m, drift
//! 0.25-0.50 m/s; mooring forces "less than 0.8 to 1.0 MN". The paper applied Eq. 4.4 with the
//! 100 m circle's S = 0.25 unchanged (Eq. 4.4 has no width term) and phi = 30 deg, and got
//! 0.66-0.86 MN. Here the scenes themselves are run: the base case's domain and concentration
//! (0.8) with a 70 m circle, h = 2 m, phi = 30 deg, at V = 0.25, 0.375 and 0.5 m/s.
//!
//! Wright's three qualitative observations become measured trends around V = 0.375 m/s (the
//! middle of the field's range): force against thickness (1, 2, 3 m; field: linear), against
//! speed (0.1 to 0.5 m/s; field: no clear effect) and against concentration (0.6 to 0.9; field:
//! increases).
//!
//! The force is the peak of Fx by the mask reaction (method a); the plateau is the mean of Fx
//! over t in [T/2, T], the same definition as the grid-convergence check.

use std::fmt::Write as _;

use icepic_solver::scene::{Shape, Structure, Structures};
use icepic_solver::Scene;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::check::runner::Level;
use crate::check::{num, CheckResult, Expected, Table, Verdict};
use crate::force_metrics::{peak_fx, plateau_mean_fx};
use crate::paper::{self, eq44, table2_shape_coefficient};
use crate::study::fit::{exp_coefficient, power_exponent};
use crate::study::plan::Resolution;

/// The Kulluk's waterline diameter (m), its ice and the paper's friction angle
/// ([`crate::paper::kulluk`]); the base case's concentration.
pub const WIDTH: f64 = paper::kulluk::WIDTH_M;
pub const THICKNESS: f64 = paper::kulluk::THICKNESS_M;
pub const FRICTION_ANGLE: f64 = paper::kulluk::FRICTION_ANGLE_DEG;
pub const CONCENTRATION: f64 = 0.8;
/// The field's drift speeds (m/s): the range 0.25-0.50 and its middle.
pub const SPEEDS: [f64; 3] = [paper::kulluk::SPEED_RANGE.0, 0.375, paper::kulluk::SPEED_RANGE.1];
/// The field's range of mooring forces: "less than 0.8 to 1.0 MN" (MN).
pub const FIELD_LOW_MN: f64 = paper::kulluk::FORCE_RANGE_MN.0;
pub const FIELD_HIGH_MN: f64 = paper::kulluk::FORCE_RANGE_MN.1;
pub const FIELD_SOURCE: &str = paper::kulluk::FIELD_SOURCE;
/// The trends: around V = 0.375 m/s, h = 2 m, A = 0.8.
pub const TREND_SPEED: f64 = 0.375;
pub const TREND_THICKNESSES: [f64; 3] = [1.0, 2.0, 3.0];
pub const TREND_SPEEDS: [f64; 4] = [0.1, 0.25, 0.375, 0.5];
pub const TREND_CONCENTRATIONS: [f64; 4] = [0.6, 0.7, 0.8, 0.9];

/// The resolution of `icepic validate kulluk` and of the standard check: the study's 20 m cells
/// and 8 particles per cell, but dt = 1 s: at dt = 2 s the dense case (A = 0.9) diverges
/// (step 127, residual 0.6 m/s), at 1 s it runs.
pub const KULLUK_RESOLUTION: Resolution = Resolution { name: "kulluk", dt: 1.0, ..Resolution::STUDY };

/// The resolution of the Kulluk runs at each level.
pub fn resolution(level: Level) -> Resolution {
    match level {
        Level::Test => Resolution { dt: 1.0, ..Resolution::TINY },
        Level::Quick => Resolution { name: "quick", particles_per_cell: 4.0, duration: 100.0, ..KULLUK_RESOLUTION },
        Level::Standard | Level::Full => KULLUK_RESOLUTION,
    }
}

/// One Kulluk scene: the base case with a 70 m circle, phi = 30 deg and the given h, V, A.
pub fn scene(h: f64, v: f64, a: f64, res: &Resolution) -> Scene {
    let mut s = Scene::default();
    s.structure = Structures::One(Structure { shape: Shape::Circle, width: WIDTH, ..Structure::default() });
    s.ice.thickness = h;
    s.ice.concentration = a;
    s.drift.speed = v;
    s.rheology.friction_angle_deg = FRICTION_ANGLE;
    s.domain.cell_size = res.cell_size;
    s.ice.particles_per_cell = res.particles_per_cell;
    s.time.dt = res.dt;
    s.time.duration = res.duration;
    if let Err(e) = s.validate() {
        panic!("Kulluk scene: {e}");
    }
    s
}

/// One run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KullukRun {
    pub h: f64,
    pub v: f64,
    pub a: f64,
    pub peak_mn: f64,
    pub peak_time_seconds: f64,
    pub plateau_mn: f64,
    pub unconverged_solves: usize,
    pub error: Option<String>,
    pub wall_seconds: f64,
}

/// All runs of the validation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KullukStudy {
    pub resolution: Resolution,
    pub runs: Vec<KullukRun>,
}

/// Where a simulated force stands against the field's band.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Standing {
    /// Within 0.8-1.0 MN.
    InBand,
    /// Below 0.8 MN: consistent with the field's "less than", but not at its level.
    Below,
    /// Above 1.0 MN: more than the field ever measured.
    Above,
}

pub fn standing(f_mn: f64) -> (Standing, String) {
    if f_mn > FIELD_HIGH_MN {
        (Standing::Above, format!("above the field range by {:.0} % of 1.0 MN", 100.0 * (f_mn / FIELD_HIGH_MN - 1.0)))
    } else if f_mn >= FIELD_LOW_MN {
        (Standing::InBand, "in the field range".into())
    } else {
        (Standing::Below, format!("below the field range by {:.0} % of 0.8 MN", 100.0 * (1.0 - f_mn / FIELD_LOW_MN)))
    }
}

/// The distinct (h, V, A) of the validation, in a fixed order.
pub fn cases() -> Vec<(f64, f64, f64)> {
    let mut out: Vec<(f64, f64, f64)> = Vec::new();
    let mut add = |c: (f64, f64, f64)| {
        if !out.contains(&c) {
            out.push(c);
        }
    };
    for v in SPEEDS {
        add((THICKNESS, v, CONCENTRATION));
    }
    for h in TREND_THICKNESSES {
        add((h, TREND_SPEED, CONCENTRATION));
    }
    for v in TREND_SPEEDS {
        add((THICKNESS, v, CONCENTRATION));
    }
    for a in TREND_CONCENTRATIONS {
        add((THICKNESS, TREND_SPEED, a));
    }
    out
}

/// Run every case (in parallel on the rayon pool; each run is single-threaded and deterministic).
pub fn run(res: &Resolution) -> KullukStudy {
    let runs = cases()
        .par_iter()
        .with_max_len(1)
        .map(|&(h, v, a)| {
            let clock = std::time::Instant::now();
            let scene = scene(h, v, a, res);
            let out = icepic_solver::Simulation::run(&scene, |_, _| {});
            let wall_seconds = clock.elapsed().as_secs_f64();
            match out {
                Ok(o) => KullukRun {
                    h,
                    v,
                    a,
                    peak_mn: peak_fx(&o.forces).value / 1e6,
                    peak_time_seconds: peak_fx(&o.forces).t,
                    plateau_mn: plateau_mean_fx(&o.forces, &scene) / 1e6,
                    unconverged_solves: o.summary.unconverged_solves,
                    error: None,
                    wall_seconds,
                },
                Err(e) => KullukRun {
                    h,
                    v,
                    a,
                    peak_mn: f64::NAN,
                    peak_time_seconds: f64::NAN,
                    plateau_mn: f64::NAN,
                    unconverged_solves: 0,
                    error: Some(e.to_string()),
                    wall_seconds,
                },
            }
        })
        .collect();
    KullukStudy { resolution: *res, runs }
}

impl KullukStudy {
    pub fn find(&self, h: f64, v: f64, a: f64) -> Option<&KullukRun> {
        self.runs.iter().find(|r| r.h == h && r.v == v && r.a == a)
    }

    fn failed(&self, keys: &[(f64, f64, f64)]) -> usize {
        keys.iter().filter(|k| self.find(k.0, k.1, k.2).is_none_or(|r| r.error.is_some())).count()
    }

    fn series(&self, keys: &[(f64, f64, f64)], x: impl Fn(&(f64, f64, f64)) -> f64) -> (Vec<f64>, Vec<f64>) {
        keys.iter()
            .filter_map(|k| {
                self.find(k.0, k.1, k.2).filter(|r| r.error.is_none() && r.peak_mn > 0.0).map(|r| (x(k), r.peak_mn))
            })
            .unzip()
    }

    /// (thickness exponent, speed coefficient, concentration coefficient) with their series.
    pub fn trends(&self) -> Vec<Trend> {
        let th: Vec<_> = TREND_THICKNESSES.iter().map(|&h| (h, TREND_SPEED, CONCENTRATION)).collect();
        let sp: Vec<_> = TREND_SPEEDS.iter().map(|&v| (THICKNESS, v, CONCENTRATION)).collect();
        let co: Vec<_> = TREND_CONCENTRATIONS.iter().map(|&a| (THICKNESS, TREND_SPEED, a)).collect();
        let (hx, hf) = self.series(&th, |k| k.0);
        let (vx, vf) = self.series(&sp, |k| k.1);
        let (ax, af) = self.series(&co, |k| k.2);
        let change = |f: &[f64]| if f.len() >= 2 { f[f.len() - 1] / f[0] - 1.0 } else { f64::NAN };
        vec![
            Trend {
                name: "thickness",
                law: "F ~ h^k",
                xs: hx.clone(),
                forces: hf.clone(),
                coefficient: if hx.len() >= 2 { power_exponent(&hx, &hf).unwrap_or(f64::NAN) } else { f64::NAN },
                change: change(&hf),
                field: "linear (k = 1)",
                paper: format!("Eq. 4.1: k = {}", paper::H_EXPONENT),
                failed: self.failed(&th),
            },
            Trend {
                name: "speed",
                law: "F ~ exp(k V)",
                xs: vx.clone(),
                forces: vf.clone(),
                coefficient: if vx.len() >= 2 { exp_coefficient(&vx, &vf).unwrap_or(f64::NAN) } else { f64::NAN },
                change: change(&vf),
                field: "no clear effect up to 0.5 m/s (k = 0)",
                paper: format!("Eq. 4.3: k = {}", paper::V_COEFFICIENT),
                failed: self.failed(&sp),
            },
            Trend {
                name: "concentration",
                law: "F ~ exp(k A)",
                xs: ax.clone(),
                forces: af.clone(),
                coefficient: if ax.len() >= 2 { exp_coefficient(&ax, &af).unwrap_or(f64::NAN) } else { f64::NAN },
                change: change(&af),
                field: "increases (k > 0)",
                paper: "not studied (A = 0.8 throughout)".into(),
                failed: self.failed(&co),
            },
        ]
    }

    /// The printed table of `icepic validate kulluk`.
    pub fn render(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "Kulluk validation: circle {WIDTH} m, h = {THICKNESS} m, phi = {FRICTION_ANGLE} deg, A = {CONCENTRATION}, base-case domain"
        );
        let _ = writeln!(out, "resolution {}", self.resolution.describe());
        let _ = writeln!(
            out,
            "peak = largest Fx (mask reaction, method a); plateau = mean Fx over t in [T/2, T]; field = {FIELD_LOW_MN}-{FIELD_HIGH_MN} MN (Wright 1999)"
        );
        let _ = writeln!(
            out,
            "Eq. 4.4 = S exp(1.07 V) h^1.67 (sin phi/sin 40)^1.8 with the 100 m circle's S = 0.25 unchanged (as the paper did); \
             scaled by width 70/100 in the last column\n"
        );
        let mut t = Table::new(&[
            "V (m/s)",
            "peak (MN)",
            "t_peak (s)",
            "plateau (MN)",
            "field (MN)",
            "Eq. 4.4 (MN)",
            "Eq. 4.4 x 0.7",
            "verdict",
        ]);
        for &v in &SPEEDS {
            let e = eq44(table2_shape_coefficient(Shape::Circle), THICKNESS, FRICTION_ANGLE, v);
            let Some(r) = self.find(THICKNESS, v, CONCENTRATION) else { continue };
            let verdict = match &r.error {
                Some(e) => format!("run failed: {}", e.chars().take(40).collect::<String>()),
                None => standing(r.peak_mn).1,
            };
            t.push(vec![
                num(v).into(),
                format!("{:.3}", r.peak_mn).into(),
                num(r.peak_time_seconds).into(),
                format!("{:.3}", r.plateau_mn).into(),
                format!("< {FIELD_LOW_MN}-{FIELD_HIGH_MN}").into(),
                format!("{e:.3}").into(),
                format!("{:.3}", e * WIDTH / 100.0).into(),
                verdict.into(),
            ]);
        }
        out.push_str(&t.render());
        let _ =
            writeln!(out, "\nField observations as measured trends (around V = {TREND_SPEED} m/s, h = 2 m, A = 0.8)");
        let mut t =
            Table::new(&["trend", "values", "peaks (MN)", "law", "fitted k", "change over range", "field", "paper"]);
        for tr in self.trends() {
            let xs: Vec<String> = tr.xs.iter().map(|x| num(*x)).collect();
            let fs: Vec<String> = tr.forces.iter().map(|f| format!("{f:.3}")).collect();
            t.push(vec![
                tr.name.into(),
                xs.join(",").into(),
                fs.join(",").into(),
                tr.law.into(),
                format!("{:.2}", tr.coefficient).into(),
                format!("{:+.0} %", 100.0 * tr.change).into(),
                tr.field.into(),
                tr.paper.into(),
            ]);
        }
        out.push_str(&t.render());
        let failed: Vec<&KullukRun> = self.runs.iter().filter(|r| r.error.is_some()).collect();
        for r in failed {
            let _ = writeln!(out, "  run h={} V={} A={} failed: {}", r.h, r.v, r.a, r.error.as_deref().unwrap_or(""));
        }
        out
    }
}

/// A measured trend.
#[derive(Debug, Clone, PartialEq)]
pub struct Trend {
    pub name: &'static str,
    pub law: &'static str,
    pub xs: Vec<f64>,
    pub forces: Vec<f64>,
    pub coefficient: f64,
    /// Last / first - 1.
    pub change: f64,
    pub field: &'static str,
    pub paper: String,
    /// Runs of the series that failed (left out of the fit).
    pub failed: usize,
}

/// The claims of a finished validation.
pub fn results(study: &KullukStudy, level: Level) -> Vec<CheckResult> {
    let mut out = Vec::new();
    let small = level == Level::Test;
    let mut evidence = Table::new(&["h (m)", "V (m/s)", "A", "peak (MN)", "t_peak (s)", "plateau (MN)", "status"]);
    for r in &study.runs {
        evidence.push(vec![
            r.h.into(),
            r.v.into(),
            r.a.into(),
            r.peak_mn.into(),
            r.peak_time_seconds.into(),
            r.plateau_mn.into(),
            r.error.clone().unwrap_or_else(|| "ok".into()).into(),
        ]);
    }
    let (v0, v1) = paper::kulluk::SPEED_RANGE;
    let (e0, e1) = paper::kulluk::EQ44_ESTIMATE_MN;
    for (v, estimate) in [(v0, e0), (v1, e1)] {
        let e = eq44(table2_shape_coefficient(Shape::Circle), THICKNESS, FRICTION_ANGLE, v);
        out.push(CheckResult::new(
            "kulluk",
            &format!("kulluk.eq44.v{v}"),
            &format!("Eq. 4.4 with S = 0.25 (no width term), h = 2 m, phi = 30 deg, V = {v} m/s gives the paper's {estimate} MN"),
            "Eq. 4.4 (MN)",
            e,
            Expected::Near { value: estimate, tolerance: 0.005 },
            "paper section 4: 'the predicted force ranges from 0.66 MN to 0.86 MN', printed to two digits (half a unit of the last digit)",
        ));
    }
    for &v in &SPEEDS {
        let Some(r) = study.find(THICKNESS, v, CONCENTRATION) else { continue };
        let e = eq44(table2_shape_coefficient(Shape::Circle), THICKNESS, FRICTION_ANGLE, v);
        let (_, words) = standing(r.peak_mn);
        let mut c = CheckResult::new(
            "kulluk",
            &format!("kulluk.peak.v{v}"),
            &format!("the simulated Kulluk peak at V = {v} m/s does not exceed the field's largest mooring force"),
            "peak Fx, mask reaction (MN)",
            r.peak_mn,
            Expected::AtMost { bound: FIELD_HIGH_MN },
            FIELD_SOURCE,
        )
        .note(format!("{words} ({FIELD_LOW_MN}-{FIELD_HIGH_MN} MN); Eq. 4.4 gives {e:.3} MN"))
        .metric("plateau_mn", r.plateau_mn)
        .metric("eq44_mn", e)
        .metric("ratio_to_eq44", r.peak_mn / e)
        .metric("ratio_to_field_low", r.peak_mn / FIELD_LOW_MN)
        .with_evidence(evidence.clone())
        .require(r.error.is_none(), format!("run failed: {}", r.error.as_deref().unwrap_or("")));
        if r.unconverged_solves > 0 {
            c = c.note(format!("{} step(s) ended above the solver tolerance", r.unconverged_solves));
        }
        if small {
            c = c.note(format!("resolution {}: a mechanics test, not a validation", study.resolution.name));
        }
        out.push(c);
    }
    for tr in study.trends() {
        let expected = if tr.name == "concentration" { Expected::AtLeast { bound: 0.0 } } else { Expected::Report };
        let claim = match tr.name {
            "thickness" => "force against thickness (field: linear); the fitted exponent is reported",
            "speed" => "force against speed 0.1-0.5 m/s (field: no clear effect); the fitted coefficient is reported",
            _ => "force increases with concentration 0.6-0.9, as observed in the field",
        };
        let mut c = CheckResult::new(
            "kulluk",
            &format!("kulluk.trend.{}", tr.name),
            claim,
            &format!("k in {}", tr.law),
            tr.coefficient,
            expected,
            "Wright (1999) field observations (i)-(iii) as quoted in Sayed et al. (2000) section 4; the field gives a direction, not a number",
        )
        .note(format!("field: {}; paper: {}; change over the range {:+.0} %", tr.field, tr.paper, 100.0 * tr.change))
        .metric("change_over_range", tr.change)
        .with_evidence(evidence.clone())
        .require(tr.failed == 0, format!("{} run(s) of the series failed (see the evidence)", tr.failed));
        if tr.failed > 0 {
            // A failed run fails the claim even where the value is only reported.
            c.verdict = Verdict::Fail;
        }
        if small {
            c = c.note(format!("resolution {}: a mechanics test, not a validation", study.resolution.name));
        }
        out.push(c);
    }
    out
}

/// The check of `icepic verify`.
pub fn check(level: Level) -> Vec<CheckResult> {
    let study = run(&resolution(level));
    results(&study, level)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standing_against_the_field_band() {
        assert_eq!(standing(0.9).0, Standing::InBand);
        assert_eq!(standing(0.4).0, Standing::Below);
        assert!(standing(0.4).1.contains("50 %"));
        assert_eq!(standing(1.2).0, Standing::Above);
    }

    #[test]
    fn nine_distinct_runs() {
        assert_eq!(cases().len(), 9);
    }
}
