//! Validation against the Kulluk field data (paper section 4, after Wright 1999): a circular
//! unit 70 m wide at the waterline in "managed ice with good clearance", h = 2 m, drift
//! 0.25-0.50 m/s; mooring forces "less than 0.8 to 1.0 MN" (an upper bound). The paper applied Eq. 4.4 with the
//! 100 m circle's S = 0.25 unchanged (Eq. 4.4 has no width term) and phi = 30 deg, and got
//! 0.66-0.86 MN. Here the scenes themselves are run: the base case's domain and concentration
//! (0.8) with a 70 m circle, h = 2 m, phi = 30 deg, at V = 0.25, 0.375 and 0.5 m/s.
//!
//! Validation, not verification: `icepic validate kulluk` runs it, `icepic verify` does not. A
//! failed claim is a finding about the model against the field; the ones found so far are
//! listed, with their values pinned per resolution, in [`super::kulluk_known`], so that the
//! command's exit status gates like `icepic verify`'s. The claims, as their sources state them:
//! - `magnitude`: the largest peak over the field's speeds at most the field's upper bound,
//!   1.0 MN (the forces were "less than 0.8 to 1.0 MN");
//! - `eq44_estimate`: the same peak within the paper's own Eq. 4.4 estimate for the Kulluk,
//!   0.66-0.86 MN (a comparison with the paper's model, not with the field), shown beside
//!   Eq. 4.4 scaled to the 70 m width;
//! - `trend.thickness`: force linear in thickness (h = 1, 2, 3 m at V = 0.375 m/s): the fitted
//!   k in F ~ h^k within [`THICKNESS_EXPONENT_BAND`];
//! - `trend.speed`: no clear speed effect up to 0.5 m/s: the relative change of the peak from
//!   0.25 to 0.5 m/s within -+ [`SPEED_CHANGE_BAND`];
//! - `trend.concentration`: force rising with concentration (0.6-0.9): k > 0 in F ~ exp(k A).
//!
//! The force is the peak of Fx by the mask reaction (method a); the plateau is the mean of Fx
//! over t in [T/2, T] ([`crate::force_metrics`]).

use std::fmt::Write as _;

use icepic_solver::scene::{Shape, Structure, Structures};
use icepic_solver::Scene;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::check::runner::Level;
use crate::check::{num, CheckResult, Expected, Table};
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

/// The resolution of `icepic validate kulluk` and of the standard check: the paper's (10 m cells,
/// 30 particles per cell, dt = 1 s, 300 s), at which every Kulluk scene runs through with the
/// adaptive step (the h = 2 m, V = 0.25 m/s scene used to stop at t = 163 s at the upstream edge
/// of the ice with a fixed step before the semi-Lagrangian momentum advection).
pub const KULLUK_RESOLUTION: Resolution = Resolution { name: "kulluk", ..Resolution::PAPER };

/// The resolution of the Kulluk runs at each level.
pub fn resolution(level: Level) -> Resolution {
    match level {
        Level::Test => Resolution { dt: 1.0, ..Resolution::TINY },
        Level::Quick => Resolution {
            name: "quick",
            cell_size: 20.0,
            particles_per_cell: 4.0,
            dt: 1.0,
            courant: None,
            duration: 100.0,
        },
        Level::Standard | Level::Full => KULLUK_RESOLUTION,
    }
}

/// One Kulluk scene: the base case with a 70 m circle, phi = 30 deg and the given h, V, A.
pub fn scene(h: f64, v: f64, a: f64, res: &Resolution) -> Scene {
    let mut s = Scene {
        structure: Structures::One(Structure { shape: Shape::Circle, width: WIDTH, ..Structure::default() }),
        ..Scene::default()
    };
    s.ice.thickness = h;
    s.ice.concentration = a;
    s.drift.speed = v;
    s.rheology.friction_angle_deg = FRICTION_ANGLE;
    s.domain.cell_size = res.cell_size;
    s.ice.particles_per_cell = res.particles_per_cell;
    s.time.dt = res.dt_for(v);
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

/// Run every case (in parallel on the rayon pool; each run is deterministic, the same bits for
/// any thread count).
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

/// The band of the thickness exponent k in F ~ h^k that counts as the field's "linear": 1 -+ 0.3.
/// The paper's own Eq. 4.1 exponent, 1.67, lies outside it, so a pass separates the field's law
/// from the paper's.
pub const THICKNESS_EXPONENT_BAND: (f64, f64) = (0.7, 1.3);

/// The band of the relative change of the peak from V = 0.25 to 0.5 m/s (the field's range)
/// that counts as the field's "no clear effect": -+ 15 %, half the 31 % that Eq. 4.3
/// (exp(1.07 V)) gives over that range, so a pass separates no clear effect from the paper's
/// speed law.
pub const SPEED_CHANGE_BAND: f64 = 0.15;

/// The claims of a finished validation. Validation, not verification: a failed claim is a
/// finding about the model against the field (shown by `icepic validate kulluk`, the report and
/// the book), not a defect of the solver that CI gates on.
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
    let mechanics = |c: CheckResult| {
        if small {
            c.note(format!("resolution {}: a mechanics test, not a validation", study.resolution.name))
        } else {
            c
        }
    };

    // The magnitude: the largest peak over the field's speed range against the field's largest
    // mooring forces, beside Eq. 4.4 as the paper applied it and scaled to the 70 m width.
    let mut mag =
        Table::new(&["V (m/s)", "peak (MN)", "plateau (MN)", "Eq. 4.4 (MN)", "Eq. 4.4 x 70/100 (MN)", "status"]);
    let mut largest = f64::NAN;
    let mut failed = 0;
    let mut metrics = Vec::new();
    for &v in &SPEEDS {
        let e = eq44(table2_shape_coefficient(Shape::Circle), THICKNESS, FRICTION_ANGLE, v);
        let Some(r) = study.find(THICKNESS, v, CONCENTRATION) else {
            failed += 1;
            continue;
        };
        failed += usize::from(r.error.is_some());
        // Replaced unless it is at most the largest so far (a NaN on either side replaces).
        let at_most =
            matches!(r.peak_mn.partial_cmp(&largest), Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal));
        if r.error.is_none() && !at_most {
            largest = r.peak_mn;
        }
        mag.push(vec![
            v.into(),
            r.peak_mn.into(),
            r.plateau_mn.into(),
            e.into(),
            (e * WIDTH / 100.0).into(),
            r.error.clone().unwrap_or_else(|| "ok".into()).into(),
        ]);
        metrics.push((format!("peak_mn_v{v}"), r.peak_mn));
        metrics.push((format!("ratio_to_eq44_70m_v{v}"), r.peak_mn / (e * WIDTH / 100.0)));
    }
    let (words, e_low, e_high) = (
        standing(largest).1,
        eq44(table2_shape_coefficient(Shape::Circle), THICKNESS, FRICTION_ANGLE, SPEEDS[0]),
        eq44(table2_shape_coefficient(Shape::Circle), THICKNESS, FRICTION_ANGLE, SPEEDS[2]),
    );
    let (est_low, est_high) = paper::kulluk::EQ44_ESTIMATE_MN;
    let failed_note = format!("{failed} run(s) of the field's speeds failed");
    let with_metrics = |mut c: CheckResult| {
        c = c
            .metric("eq44_mn_low", e_low)
            .metric("eq44_mn_high", e_high)
            .metric("eq44_70m_mn_low", e_low * WIDTH / 100.0)
            .metric("eq44_70m_mn_high", e_high * WIDTH / 100.0)
            .with_evidence(mag.clone())
            .require(failed == 0, failed_note.clone());
        for (k, x) in &metrics {
            c = c.metric(k, *x);
        }
        c
    };
    let magnitude = CheckResult::new(
        "kulluk",
        "kulluk.magnitude",
        &format!(
            "The largest simulated Kulluk peak over V = {}-{} m/s is at most the field's largest mooring force, {FIELD_HIGH_MN} MN: the field forces were 'less than {FIELD_LOW_MN} to {FIELD_HIGH_MN} MN'.",
            SPEEDS[0], SPEEDS[2]
        ),
        "largest peak Fx over the field's speeds, mask reaction (MN)",
        largest,
        Expected::AtMost { bound: FIELD_HIGH_MN },
        FIELD_SOURCE,
    )
    .note(format!("against the field's {FIELD_LOW_MN}-{FIELD_HIGH_MN} MN: {words}"));
    out.push(mechanics(with_metrics(magnitude)));
    let estimate = CheckResult::new(
        "kulluk",
        "kulluk.eq44_estimate",
        &format!(
            "The largest simulated Kulluk peak over V = {}-{} m/s lies in the paper's Eq. 4.4 estimate for the Kulluk, {est_low}-{est_high} MN.",
            SPEEDS[0], SPEEDS[2]
        ),
        "largest peak Fx over the field's speeds, mask reaction (MN)",
        largest,
        Expected::Within { low: est_low, high: est_high },
        "Sayed et al. (2000) section 4: Eq. 4.4 with the 100 m circle's S = 0.25 unchanged and phi = 30 deg, 0.66 MN at 0.25 m/s to 0.86 MN at 0.5 m/s; a comparison with the paper's fitted model, not with the field",
    )
    .note(format!(
        "Eq. 4.4 as the paper applied it: {e_low:.2}-{e_high:.2} MN; scaled to the 70 m width: {:.2}-{:.2} MN; the peak is {:.2} x the paper's high end",
        e_low * WIDTH / 100.0,
        e_high * WIDTH / 100.0,
        largest / est_high
    ));
    out.push(mechanics(with_metrics(estimate)));

    for tr in study.trends() {
        let (id, claim, quantity, measured, expected, source) = match tr.name {
            "thickness" => (
                "kulluk.trend.thickness",
                format!("The force is linear in thickness, as observed in the field: the exponent k of F ~ h^k fitted over h = {:?} m lies in [{}, {}].", TREND_THICKNESSES, THICKNESS_EXPONENT_BAND.0, THICKNESS_EXPONENT_BAND.1),
                "k in F ~ h^k (least squares in log space)".to_string(),
                tr.coefficient,
                Expected::Within { low: THICKNESS_EXPONENT_BAND.0, high: THICKNESS_EXPONENT_BAND.1 },
                "Wright (1999) via Sayed et al. (2000) section 4: force linear in thickness; the band 1 -+ 0.3 excludes Eq. 4.1's 1.67",
            ),
            "speed" => {
                let f = |v: f64| study.find(THICKNESS, v, CONCENTRATION).filter(|r| r.error.is_none()).map_or(f64::NAN, |r| r.peak_mn);
                (
                    "kulluk.trend.speed",
                    format!("The speed has no clear effect up to 0.5 m/s, as observed in the field: the peak changes by at most {:.0} % from V = {} to {} m/s.", 100.0 * SPEED_CHANGE_BAND, SPEEDS[0], SPEEDS[2]),
                    format!("peak(V = {}) / peak(V = {}) - 1", SPEEDS[2], SPEEDS[0]),
                    f(SPEEDS[2]) / f(SPEEDS[0]) - 1.0,
                    Expected::Within { low: -SPEED_CHANGE_BAND, high: SPEED_CHANGE_BAND },
                    "Wright (1999) via Sayed et al. (2000) section 4: no clear speed effect up to 0.5 m/s; the band is half the +31 % of Eq. 4.3 over 0.25-0.5 m/s",
                )
            }
            _ => (
                "kulluk.trend.concentration",
                format!("The force rises with concentration, as observed in the field: k > 0 in F ~ exp(k A) fitted over A = {:?}.", TREND_CONCENTRATIONS),
                "k in F ~ exp(k A) (least squares in log space)".to_string(),
                tr.coefficient,
                Expected::AtLeast { bound: 0.0 },
                "Wright (1999) via Sayed et al. (2000) section 4: force increases with concentration; the field gives the direction only",
            ),
        };
        let c = CheckResult::new("kulluk", id, &claim, &quantity, measured, expected, source)
            .note(format!(
                "field: {}; paper: {}; change over the series {:+.0} %",
                tr.field,
                tr.paper,
                100.0 * tr.change
            ))
            .metric("fitted_coefficient", tr.coefficient)
            .metric("change_over_series", tr.change)
            .with_evidence(evidence.clone())
            .require(tr.failed == 0, format!("{} run(s) of the series failed (see the evidence)", tr.failed));
        out.push(mechanics(c));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::Verdict;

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

    /// A study with peaks from `law(h, V, A)` (MN) and no failed run.
    fn synthetic(law: impl Fn(f64, f64, f64) -> f64) -> KullukStudy {
        let runs = cases()
            .into_iter()
            .map(|(h, v, a)| KullukRun {
                h,
                v,
                a,
                peak_mn: law(h, v, a),
                peak_time_seconds: 100.0,
                plateau_mn: 0.8 * law(h, v, a),
                unconverged_solves: 0,
                error: None,
                wall_seconds: 0.0,
            })
            .collect();
        KullukStudy { resolution: KULLUK_RESOLUTION, runs }
    }

    fn verdicts(s: &KullukStudy) -> Vec<(String, Verdict)> {
        results(s, Level::Standard).into_iter().map(|r| (r.id, r.verdict)).collect()
    }

    fn verdict(s: &KullukStudy, id: &str) -> Verdict {
        verdicts(s).into_iter().find(|(i, _)| i == id).unwrap_or_else(|| panic!("no claim {id}")).1
    }

    /// The field's laws (linear in h, no speed effect, rising with A, 0.8 MN at h = 2 m: under
    /// the field's bound and inside the paper's estimate) pass every claim.
    #[test]
    fn a_model_with_the_fields_laws_passes_every_claim() {
        let s = synthetic(|h, _, a| 0.4 * h * (4.0 * (a - 0.8)).exp());
        for (id, v) in verdicts(&s) {
            assert_eq!(v, Verdict::Pass, "{id}");
        }
    }

    /// Each claim fails on the law it excludes: the paper's h^1.67, the paper's exp(1.07 V),
    /// force falling with concentration, a peak above the field's 1.0 MN, and peaks outside the
    /// paper's 0.66-0.86 MN estimate; a peak below 0.8 MN is under the field's bound.
    #[test]
    fn each_claim_fails_on_the_law_it_excludes() {
        let paper_h = synthetic(|h, _, _| 0.9 * (h / 2.0).powf(1.67));
        assert_eq!(verdict(&paper_h, "kulluk.trend.thickness"), Verdict::Fail);
        let paper_v = synthetic(|h, v, _| 0.6 * h / 2.0 * (1.07 * v).exp());
        assert_eq!(verdict(&paper_v, "kulluk.trend.speed"), Verdict::Fail);
        let falling = synthetic(|h, _, a| 0.45 * h * (-a).exp());
        assert_eq!(verdict(&falling, "kulluk.trend.concentration"), Verdict::Fail);
        assert_eq!(verdict(&synthetic(|h, _, _| 0.6 * h), "kulluk.magnitude"), Verdict::Fail);
        assert_eq!(verdict(&synthetic(|h, _, _| 0.2 * h), "kulluk.magnitude"), Verdict::Pass);
        assert_eq!(verdict(&synthetic(|h, _, _| 0.2 * h), "kulluk.eq44_estimate"), Verdict::Fail);
        assert_eq!(verdict(&synthetic(|h, _, _| 0.45 * h), "kulluk.eq44_estimate"), Verdict::Fail);
    }

    /// A failed run fails the claims that need it, whatever the other runs show.
    #[test]
    fn a_failed_run_fails_its_claims() {
        let mut s = synthetic(|h, _, a| 0.4 * h * (4.0 * (a - 0.8)).exp());
        let r = s.runs.iter_mut().find(|r| r.h == 3.0).unwrap();
        r.error = Some("diverged".into());
        r.peak_mn = f64::NAN;
        assert_eq!(verdict(&s, "kulluk.trend.thickness"), Verdict::Fail);
        assert_eq!(verdict(&s, "kulluk.magnitude"), Verdict::Pass);
    }
}
