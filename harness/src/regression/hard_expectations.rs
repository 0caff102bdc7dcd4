//! What each hard case must show, machine-readable: the claims of each `scenes/hard/*.toml`
//! file's opening comment as a table keyed by the file's stem ([`EXPECTATIONS`]), and the
//! judgement of a run against them ([`judge`]). Scene files reject unknown keys, so the claims
//! live here, each beside the words of the comment it encodes.
//!
//! Every file must complete with the invariants of [`super::hard_cases`] and converge; only a
//! file marked `may_stop` (large-dt) may instead stop with a clear `RunError`. Comparisons
//! ("a force below the phi = 40 case") run the same scene with the named keys changed, at the
//! same resolution. A claim known to fail is a finding, listed with its reason and its measured
//! value pinned in a band: it is `known` while it fails inside the band, a failure outside it,
//! and an unexpected pass when it holds, so that a fix or a change shows up as a failure
//! (`check::CheckResult::mark_known`, the rule of `icepic verify`).

use std::fmt;

use icepic_solver::Scene;

use super::hard_cases::{run_hard_case, HardCase, HardCaseReport, Outcome};
use crate::check::{CheckResult, Expected, KnownMark, Verdict};
use crate::force_metrics::l2_relative_error;

/// One measurable claim of a file's comment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Test {
    /// low < peak Fx / peak Fx of the same scene with `reference` set < high.
    PeakRatio { reference: &'static [&'static str], low: f64, high: f64 },
    /// The Fx history equals that of the same scene with `reference` set, to `tolerance`
    /// (relative L2 over the samples).
    SameForceAs { reference: &'static [&'static str], tolerance: f64 },
    /// No particle at any time and Fx = Fy = 0 after every step.
    NoIceNoForce,
    /// The largest grid concentration over the run reaches at least this (the ice piles up or
    /// jams).
    ConcentrationReaches(f64),
    /// The ridging correction capped some cell (concentration held at 1 by thickening).
    Ridges,
    /// Fx >= 0 after every step.
    FxNeverNegative,
    /// No node moves faster than `factor` times the drift speed V (no spurious motion).
    SpeedAtMost { factor: f64 },
    /// max |Fy| >= `fraction` x peak Fx (one-sided loading).
    FyAtLeast { fraction: f64 },
    /// max |Fy| <= `fraction` x peak Fx (symmetric loading).
    FyAtMost { fraction: f64 },
    /// At the end the ice has stopped in the given boxes [x0, x1, y0, y1] (m): the mean speed of
    /// the nodes inside them with ice in an adjacent cell is at most `fraction` x V (a jam).
    IceStopsIn { boxes: &'static [[f64; 4]], fraction: f64 },
    /// Fy <= 0 after every step: the ice turned toward +y pushes the structure toward -y.
    FyNeverPositive,
}

/// A claim, the words of the comment it encodes, and, if it is known to fail, where and why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FileClaim {
    pub words: &'static str,
    pub test: Test,
    pub known_failure: Option<Known>,
}

/// A known failure: the cell sizes (m) at which it fails (the files' 10 m, the 20 m of
/// `cargo test` and of `--set domain.cell_size=20`, the 5 m of `icepic verify --hard --set
/// domain.cell_size=5`), the band its measured value is pinned in at those sizes, what it is in
/// one sentence, and the measurements behind it. At other sizes the claim must hold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Known {
    pub cell_sizes: &'static [f64],
    pub low: f64,
    pub high: f64,
    pub reason: &'static str,
    pub detail: &'static str,
}

impl Known {
    fn applies(&self, case: &HardCase) -> bool {
        self.cell_sizes.contains(&case.scene.domain.cell_size)
    }
    fn mark(&self) -> KnownMark {
        KnownMark::new(self.reason, self.low, self.high)
    }
}

/// What one catalogue file must show.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Expectation {
    /// The file's stem (`phi-20` for scenes/hard/phi-20.toml).
    pub file: &'static str,
    /// Whether stopping with a clear `RunError` is an acceptable outcome.
    pub may_stop: bool,
    pub claims: &'static [FileClaim],
    /// Every file must converge at every step; where a file is known not to, where and why.
    pub unconverged: Option<Known>,
}

const fn claim(words: &'static str, test: Test) -> FileClaim {
    FileClaim { words, test, known_failure: None }
}

/// "Well above" and "well below" a reference: a factor 2. "Far above" / "far below": a factor
/// 4 (thick ice: 8 m against 1 m; thin ice: 0.1 m against 1 m, where Eq. 4.1's h^1.67 gives a
/// factor 50).
const WELL: f64 = 2.0;
const FAR: f64 = 4.0;

/// Mirror symmetry of the forces holds to round-off amplified by the systems' condition: the
/// mirror-symmetry check's 1e-6 of the peak Fx.
const SYMMETRIC_FY: f64 = 1e-6;

/// The catalogue's claims, by file.
pub const EXPECTATIONS: &[Expectation] = &[
    Expectation {
        file: "e0-tiny",
        may_stop: false,
        unconverged: None,
        claims: &[claim(
            "matches the e0 = 1e-20 force (solver.delta_min bounds the viscosity)",
            // Both e0 lie below delta_min = 1e-10, so the floor max(e0, delta_min) and every
            // operation are the same: identical histories, to the last bit.
            Test::SameForceAs { reference: &["rheology.e0=1e-20"], tolerance: 0.0 },
        )],
    },
    Expectation {
        file: "fast-drift",
        may_stop: false,
        unconverged: None,
        claims: &[claim(
            "the ice piles up against the structure within the 20 s",
            // "Piles up": the ice against the structure compacts at least halfway from its
            // initial 0.8 to the cap of 1.
            Test::ConcentrationReaches(0.9),
        )],
    },
    Expectation {
        file: "full-concentration",
        may_stop: false,
        unconverged: None,
        claims: &[claim("keeps concentration <= 1 (ridging thickens instead)", Test::Ridges)],
    },
    Expectation { file: "large-dt", may_stop: true, unconverged: None, claims: &[] },
    Expectation {
        file: "no-ice",
        may_stop: false,
        unconverged: None,
        claims: &[claim("completes with zero particles, zero volume and zero force on the structure", Test::NoIceNoForce)],
    },
    Expectation {
        file: "opposing-wind",
        may_stop: false,
        unconverged: None,
        claims: &[claim(
            "gives a force below the no-wind case",
            Test::PeakRatio { reference: &["drift.wind_speed=0"], low: 0.0, high: 1.0 },
        )],
    },
    Expectation {
        file: "p-star-high",
        may_stop: false,
        unconverged: None,
        claims: &[claim(
            "gives a force well above the P* = 15 kPa case",
            Test::PeakRatio { reference: &["rheology.p_star=15000"], low: WELL, high: f64::INFINITY },
        )],
    },
    Expectation {
        file: "p-star-low",
        may_stop: false,
        unconverged: None,
        claims: &[claim(
            "gives a force well below the P* = 15 kPa case",
            Test::PeakRatio { reference: &["rheology.p_star=15000"], low: 0.0, high: 1.0 / WELL },
        )],
    },
    Expectation {
        file: "phi-20",
        may_stop: false,
        unconverged: None,
        claims: &[FileClaim {
            words: "gives a force below the phi = 40 case",
            test: Test::PeakRatio { reference: &["rheology.friction_angle_deg=40"], low: 0.0, high: 1.0 },
            known_failure: None,
        }],
    },
    Expectation {
        file: "phi-50",
        may_stop: false,
        unconverged: None,
        claims: &[FileClaim {
            words: "gives a force above the phi = 40 case",
            test: Test::PeakRatio { reference: &["rheology.friction_angle_deg=40"], low: 1.0, high: f64::INFINITY },
            known_failure: None,
        }],
    },
    Expectation {
        file: "slow-drift",
        may_stop: false,
        unconverged: None,
        claims: &[
            claim(
                "gives a small, non-negative force",
                // V is 50 times below the base case's 0.5 m/s; "small": a tenth of its force.
                Test::PeakRatio { reference: &["drift.speed=0.5"], low: 0.0, high: 0.1 },
            ),
            claim("gives a small, non-negative force", Test::FxNeverNegative),
            FileClaim {
                words: "without spurious motion",
                // The ice starts at the current's V and the structure can only slow it.
                test: Test::SpeedAtMost { factor: 1.5 },
                known_failure: Some(Known {
                    cell_sizes: &[5.0, 10.0, 20.0],
                    // Largest node speed measured: 0.302 m/s on the file's 10 m cells, 0.240 at
                    // 20 m (6 particles per cell, cargo test), 0.236 at 20 m (16 per cell),
                    // 0.284 at 5 m. The band holds them with the spread over the cell sizes,
                    // 0.066 m/s, on each side: a pack that spreads twice as fast leaves it.
                    low: 0.17,
                    high: 0.37,
                    reason: "The pack spreads at its free edges, pushed by its own pressure, which the drag at V = 0.01 m/s cannot hold.",
                    detail: "the pack spreads at its free edges, pushed by its own pressure (275 N/m at A = 0.8) that the drag at V = 0.01 m/s cannot hold: by 20 s the open upstream end moves out against the current at 0.30 m/s on the file's 10 m cells (0.24 m/s at 20 m, 0.28 m/s at 5 m) and the downstream edge beside the structure at ~0.15 m/s, 15-30 V. The motion follows from the model's pressure at a free edge (the free-drift check lowers P* to avoid it), not from round-off; whether a pressure-driven spreading counts as spurious is open",
                }),
            },
        ],
    },
    Expectation {
        file: "sparse-ice",
        may_stop: false,
        unconverged: None,
        claims: &[claim(
            "gives a force near zero until the ice compacts",
            // p ~ 1e-6 P* h at A = 0.3: within the 20 s the ice does not compact, so the force
            // stays below 1 % of the A = 0.8 case.
            Test::PeakRatio { reference: &["ice.concentration=0.8"], low: 0.0, high: 0.01 },
        )],
    },
    Expectation {
        file: "structure-at-ice-edge",
        may_stop: false,
        unconverged: None,
        claims: &[claim(
            "gives a finite, nonzero Fy from the one-sided loading",
            // The ice covers one half of the structure's face: its Fy is a sizeable part of
            // Fx, here at least 5 %.
            Test::FyAtLeast { fraction: 0.05 },
        )],
    },
    Expectation {
        file: "structure-at-wall",
        may_stop: false,
        unconverged: None,
        claims: &[claim(
            "ice flows only past the open side",
            // Ice turned toward the open side (+y) pushes the structure toward the wall: Fy <= 0
            // after every step.
            Test::FyNeverPositive,
        )],
    },
    Expectation {
        file: "thick-ice",
        may_stop: false,
        unconverged: None,
        claims: &[claim(
            "gives a force far above the 1 m case",
            Test::PeakRatio { reference: &["ice.thickness=1"], low: FAR, high: f64::INFINITY },
        )],
    },
    Expectation {
        file: "thin-ice",
        may_stop: false,
        unconverged: None,
        claims: &[claim(
            "gives a force far below the 1 m case",
            Test::PeakRatio { reference: &["ice.thickness=1"], low: 0.0, high: 1.0 / FAR },
        )],
    },
    Expectation {
        file: "tight-domain",
        may_stop: false,
        unconverged: None,
        claims: &[FileClaim {
            words: "the ice jams between structure and walls",
            // The 20 m gaps between the circle (y = 20-80 m, x = 10-70 m) and the walls; "jams":
            // the ice there has stopped, its mean speed below a tenth of V.
            test: Test::IceStopsIn { boxes: &[[10.0, 70.0, 0.0, 20.0], [10.0, 70.0, 80.0, 100.0]], fraction: 0.1 },
            known_failure: Some(Known {
                cell_sizes: &[5.0, 10.0, 20.0],
                // Mean gap speed measured: 0.573 m/s on the file's 10 m cells, 0.425 at 20 m (6
                // particles per cell, cargo test), 0.421 at 20 m (16 per cell), 0.595 at 5 m.
                // The band holds them with the spread over the cell sizes, 0.174 m/s, on
                // each side, and stays above the bound 0.05 m/s.
                low: 0.247,
                high: 0.77,
                reason: "The ice does not jam: at A = 0.8 it is too weak in the model to arch across the 20 m gaps and flows through them at about the current's speed.",
                detail: "the ice does not jam: it flows through the two 20 m gaps faster than the current (mean 0.62 m/s against V = 0.5 m/s at 20 s on the file's 10 m cells, 0.47 m/s at 20 m, 0.60 m/s at 5 m; concentration stays near 0.85). At A = 0.8 the pressure is 1.8 % of P* h, too weak to arch across the gap in the continuum model",
            }),
        }],
    },
    Expectation {
        file: "two-structures",
        may_stop: false,
        unconverged: None,
        claims: &[
            FileClaim {
                words: "ice jams in the gap rather than leaking through it",
                // The 10 m gap between the circles' edges (y = 95-105 m) along their length
                // (x = 90-150 m); "jams": the ice there has stopped, below a tenth of V.
                test: Test::IceStopsIn { boxes: &[[90.0, 150.0, 95.0, 105.0]], fraction: 0.1 },
                known_failure: Some(Known {
                    cell_sizes: &[5.0, 10.0, 20.0],
                    // Mean gap speed measured: 0.573 m/s on the file's 10 m cells, 0.642 at 20 m
                    // (6 particles per cell, cargo test), 0.632 at 20 m (16 per cell), 0.598 at
                    // 5 m. The band holds them with the spread over the cell sizes, 0.069 m/s,
                    // on each side.
                    low: 0.50,
                    high: 0.71,
                    reason: "The ice does not jam: at A = 0.8 it is too weak in the model to arch across the 10 m gap and flows through it at about the current's speed.",
                    detail: "the ice does not jam: it flows through the 10 m gap at or above the current's speed (mean 0.59 m/s against V = 0.5 m/s at 20 s on the file's 10 m cells, one node wide; 0.68 m/s at 20 m, 0.60 m/s at 5 m). As in tight-domain, ice at A = 0.8 is too weak in the model to arch across the gap",
                }),
            },
            claim(
                "both structures feel a force (Fy of the pair near zero by symmetry)",
                // The scene is mirror-symmetric about y = 100 m: with Fy of the pair at
                // round-off, a positive Fx of the pair is shared equally.
                Test::FyAtMost { fraction: SYMMETRIC_FY },
            ),
        ],
    },
];

/// The expectation of catalogue file `stem`.
pub fn expectation(stem: &str) -> Option<&'static Expectation> {
    EXPECTATIONS.iter().find(|e| e.file == stem)
}

/// What one claim measured.
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimResult {
    pub claim: FileClaim,
    pub holds: bool,
    /// The measured value in words ("ratio 0.45 (peak 12 kN against 27 kN)").
    pub measured: String,
}

/// The judgement of a file's run: the run's classification under the file's expectation, each
/// claim, and the claims as the typed results of `icepic verify --hard` (the file's claims and
/// its convergence, each with its verdict: pass, fail, known or unexpected pass).
#[derive(Debug, Clone, PartialEq)]
pub struct Judgement {
    pub outcome: Judged,
    pub claims: Vec<ClaimResult>,
    pub results: Vec<CheckResult>,
}

/// A file's outcome.
#[derive(Debug, Clone, PartialEq)]
pub enum Judged {
    /// Completed, every invariant and every claim held.
    Pass,
    /// Stopped with a clear error where the file allows it.
    Stopped(String),
    /// Everything held but claims known to fail, which failed inside their pinned bands (what
    /// they measured; the reasons are in [`EXPECTATIONS`]). Not a failure of the gate.
    KnownFailure(Vec<String>),
    /// Anything else: each reason says what failed (a known failure outside its band, or one
    /// that now holds, included).
    Fail(Vec<String>),
}

impl Judged {
    /// Whether the outcome fails the gate (`icepic verify --hard` exits 1).
    pub fn is_failure(&self) -> bool {
        matches!(self, Judged::Fail(_))
    }
    /// The short label printed by `icepic verify --hard`.
    pub fn label(&self) -> &'static str {
        match self {
            Judged::Pass => "PASS",
            Judged::Stopped(_) => "STOPPED",
            Judged::KnownFailure(_) => "KNOWN FAILURE",
            Judged::Fail(_) => "FAIL",
        }
    }
}

impl fmt::Display for Judged {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Judged::Pass => f.write_str("PASS"),
            Judged::Stopped(e) => write!(f, "STOPPED (clean error, allowed for this file): {e}"),
            Judged::KnownFailure(r) => write!(f, "KNOWN FAILURE: {}", r.join("; ")),
            Judged::Fail(r) => write!(f, "FAIL: {}", r.join("; ")),
        }
    }
}

/// Reference runs shared between the files of one catalogue run (several files compare with the
/// same scene).
#[derive(Default)]
pub struct References {
    runs: Vec<(Scene, HardCaseReport)>,
}

impl References {
    fn get(&mut self, scene: &Scene) -> &HardCaseReport {
        if let Some(k) = self.runs.iter().position(|(s, _)| s == scene) {
            return &self.runs[k].1;
        }
        let report = run_hard_case(scene);
        self.runs.push((scene.clone(), report));
        &self.runs.last().expect("just pushed").1
    }
}

/// Judge `report` (a run of `case`) against the file's expectation, running the references it
/// compares with through `refs`.
pub fn judge(case: &HardCase, report: &HardCaseReport, refs: &mut References) -> Judgement {
    let Some(exp) = expectation(&case.name) else {
        return Judgement {
            outcome: Judged::Fail(vec![format!(
                "{}: no expectation for this file in harness/src/regression/hard_expectations.rs",
                case.name
            )]),
            claims: Vec::new(),
            results: Vec::new(),
        };
    };
    let mut fails = report.invariant_failures();
    let mut known = Vec::new();
    let mut results = Vec::new();
    let mut converged = CheckResult::new(
        "hard",
        &format!("hard.{}.converged", case.name),
        "Every pseudo-time loop of the run converged.",
        "steps whose nonlinear loop ended above solver.pseudo_tolerance",
        report.unconverged_solves as f64,
        Expected::AtMost { bound: 0.0 },
        "every catalogue file must converge (harness/src/regression/hard_cases.rs)",
    );
    converged.mark_known(exp.unconverged.filter(|k| k.applies(case)).map(|k| k.mark()));
    sort(
        &mut fails,
        &mut known,
        &converged,
        report.convergence_failure().unwrap_or_else(|| "every step converged".into()),
    );
    results.push(converged);
    if let (Outcome::StoppedCleanly(e), false) = (report.outcome(), exp.may_stop) {
        fails.push(format!(
            "stopped after {} of {} steps, which this file does not allow: {e}",
            report.steps, report.steps_planned
        ));
    }
    let stopped = report.error.as_ref().map(|e| e.to_string());
    let mut claims = Vec::new();
    if stopped.is_none() && report.panic.is_none() {
        for c in exp.claims {
            let m = evaluate(&c.test, case, report, refs);
            let mut r = CheckResult::new(
                "hard",
                &format!("hard.{}.{}", case.name, m.name),
                c.words,
                m.quantity,
                m.value,
                m.expected,
                &format!("the opening comment of scenes/hard/{}.toml", case.name),
            )
            .note(m.words.clone());
            // The claim's own test decides (some are strict inequalities, some need more than
            // the value: a reference run that completed).
            r.verdict = Verdict::from_bool(m.holds);
            r.mark_known(c.known_failure.filter(|k| k.applies(case)).map(|k| k.mark()));
            sort(&mut fails, &mut known, &r, format!("'{}': {}", c.words, m.words));
            claims.push(ClaimResult { claim: *c, holds: m.holds, measured: m.words });
            results.push(r);
        }
    }
    let outcome = if !fails.is_empty() {
        Judged::Fail(fails)
    } else if let Some(e) = stopped {
        Judged::Stopped(e)
    } else if !known.is_empty() {
        Judged::KnownFailure(known)
    } else {
        Judged::Pass
    };
    Judgement { outcome, claims, results }
}

/// File a judged claim's message under the failures or the known failures.
fn sort(fails: &mut Vec<String>, known: &mut Vec<String>, r: &CheckResult, words: String) {
    match r.verdict {
        Verdict::Known => known.push(words),
        Verdict::UnexpectedPass => fails.push(format!("{words}: {}", r.why())),
        Verdict::Fail if r.known.is_some() => fails.push(format!("{words}: {}", r.why())),
        Verdict::Fail => fails.push(words),
        _ => {}
    }
}

/// What a claim's test measured.
struct Measured {
    /// The claim's name in its id (`hard.<file>.<name>`).
    name: &'static str,
    quantity: &'static str,
    holds: bool,
    value: f64,
    expected: Expected,
    words: String,
}

fn evaluate(test: &Test, case: &HardCase, r: &HardCaseReport, refs: &mut References) -> Measured {
    let reference = |keys: &[&str]| {
        case.scene.with_overrides(keys).unwrap_or_else(|e| panic!("{}: reference {keys:?}: {e}", case.name))
    };
    let max_abs_fy = || r.forces.iter().map(|f| f.fy.abs()).fold(0.0, f64::max);
    match *test {
        Test::PeakRatio { reference: keys, low, high } => {
            let other = refs.get(&reference(keys));
            let ratio = r.peak_fx / other.peak_fx;
            let ok = other.error.is_none() && low < ratio && ratio < high;
            Measured {
                name: "peak_ratio",
                quantity: "peak Fx / peak Fx of the reference scene",
                holds: ok,
                value: ratio,
                expected: Expected::Within { low, high },
                words: format!(
                    "peak Fx {:.4e} N against {:.4e} N with {}: ratio {ratio:.4} (needs {low} < ratio < {high}){}",
                    r.peak_fx,
                    other.peak_fx,
                    keys.join(", "),
                    if other.error.is_some() { "; the reference run stopped" } else { "" }
                ),
            }
        }
        Test::SameForceAs { reference: keys, tolerance } => {
            let other = refs.get(&reference(keys));
            let d = l2_relative_error(&r.forces, &other.forces);
            let ok = other.error.is_none() && r.forces.len() == other.forces.len() && d <= tolerance;
            Measured {
                name: "same_force",
                quantity: "relative L2 difference of the Fx history from the reference scene's",
                holds: ok,
                value: d,
                expected: Expected::AtMost { bound: tolerance },
                words: format!(
                    "relative L2 difference of Fx from {}: {d:.3e} (needs <= {tolerance:e})",
                    keys.join(", ")
                ),
            }
        }
        Test::NoIceNoForce => {
            let force = r.forces.iter().map(|f| f.fx.abs().max(f.fy.abs())).fold(0.0, f64::max);
            let ok = r.steps > 0 && r.initial_volume == 0.0 && r.final_particles == 0 && force == 0.0;
            Measured {
                name: "no_ice_no_force",
                quantity: "largest |Fx|, |Fy| over the run (N), with no particle",
                holds: ok,
                value: force,
                expected: Expected::AtMost { bound: 0.0 },
                words: format!(
                    "initial volume {:e} m^3, {} particles at the end, largest |F| {force:e} N",
                    r.initial_volume, r.final_particles
                ),
            }
        }
        Test::ConcentrationReaches(c) => Measured {
            name: "concentration_reaches",
            quantity: "largest grid concentration over the run",
            holds: r.max_concentration >= c,
            value: r.max_concentration,
            expected: Expected::AtLeast { bound: c },
            words: format!("largest concentration {:.4} (needs >= {c})", r.max_concentration),
        },
        Test::Ridges => Measured {
            name: "ridges",
            quantity: "cell-steps the ridging correction capped",
            holds: r.ridged_cells > 0,
            value: r.ridged_cells as f64,
            expected: Expected::AtLeast { bound: 1.0 },
            words: format!("{} cell-steps ridged", r.ridged_cells),
        },
        Test::FxNeverNegative => {
            let min = r.forces.iter().map(|f| f.fx).fold(f64::INFINITY, f64::min);
            Measured {
                name: "fx_never_negative",
                quantity: "smallest Fx over the run (N)",
                holds: min >= 0.0,
                value: min,
                expected: Expected::AtLeast { bound: 0.0 },
                words: format!("smallest Fx {min:.3e} N"),
            }
        }
        Test::SpeedAtMost { factor } => {
            let v = case.scene.drift.speed;
            Measured {
                name: "speed_at_most",
                quantity: "largest node speed over the run (m/s)",
                holds: r.max_speed <= factor * v,
                value: r.max_speed,
                expected: Expected::AtMost { bound: factor * v },
                words: format!("largest node speed {:.4e} m/s against V = {v} m/s (needs <= {factor} V)", r.max_speed),
            }
        }
        Test::FyAtLeast { fraction } => {
            let fy = max_abs_fy();
            Measured {
                name: "fy_at_least",
                quantity: "max |Fy| / peak Fx",
                holds: fy >= fraction * r.peak_fx,
                value: fy / r.peak_fx,
                expected: Expected::AtLeast { bound: fraction },
                words: format!("max |Fy| {fy:.4e} N = {:.3} x peak Fx", fy / r.peak_fx),
            }
        }
        Test::FyAtMost { fraction } => {
            let fy = max_abs_fy();
            Measured {
                name: "fy_at_most",
                quantity: "max |Fy| / peak Fx",
                holds: r.peak_fx > 0.0 && fy <= fraction * r.peak_fx,
                value: fy / r.peak_fx,
                expected: Expected::AtMost { bound: fraction },
                words: format!(
                    "max |Fy| {fy:.3e} N, peak Fx {:.4e} N (needs Fx > 0, |Fy| <= {fraction:e} Fx)",
                    r.peak_fx
                ),
            }
        }
        Test::IceStopsIn { boxes, fraction } => {
            let v = case.scene.drift.speed;
            let (mean, words) = match &r.last {
                None => (f64::NAN, "no step completed".to_string()),
                Some(l) => {
                    let g = l.grid;
                    let (mut sum, mut n) = (0.0, 0usize);
                    for i in 0..=g.nx {
                        for j in 0..=g.ny {
                            let (x, y) = (i as f64 * g.dx, j as f64 * g.dx);
                            let inside = boxes.iter().any(|b| (b[0]..=b[1]).contains(&x) && (b[2]..=b[3]).contains(&y));
                            let wet = g.cells_around(i, j).any(|(ci, cj)| l.concentration[g.cell(ci, cj)] > 0.0);
                            if inside && wet {
                                let k = g.node(i, j);
                                sum += l.u[k].hypot(l.v[k]);
                                n += 1;
                            }
                        }
                    }
                    let mean = if n > 0 { sum / n as f64 } else { f64::NAN };
                    (
                        mean,
                        format!(
                            "mean ice speed {mean:.3} m/s over {n} nodes in the gap(s) at the end (needs <= {fraction} V = {:.3} m/s)",
                            fraction * v
                        ),
                    )
                }
            };
            Measured {
                name: "ice_stops_in_gap",
                quantity: "mean speed of the wet nodes in the gap(s) at the end (m/s)",
                holds: mean <= fraction * v,
                value: mean,
                expected: Expected::AtMost { bound: fraction * v },
                words,
            }
        }
        Test::FyNeverPositive => {
            let max = r.forces.iter().map(|f| f.fy).fold(f64::NEG_INFINITY, f64::max);
            Measured {
                name: "fy_never_positive",
                quantity: "largest Fy over the run (N)",
                holds: max <= 0.0,
                value: max,
                expected: Expected::AtMost { bound: 0.0 },
                words: format!("largest Fy {max:.3e} N (needs <= 0)"),
            }
        }
    }
}
