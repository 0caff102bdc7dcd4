//! The claims known to fail, each with its one-sentence reason, its measured value pinned in a
//! band per level, and the measurements behind it: the one place a failure is accepted, and
//! only as a failure. [`mark`] applies the table to a level's results
//! ([`CheckResult::mark_known`]): a listed failure with its value inside the level's band is
//! `known` (the gate passes), outside it a failure (the finding changed and needs a new
//! review), and a listed claim that passes an `unexpected pass` (remove or re-pin the entry).
//! `icepic verify` exits 1 on either; the reviewed snapshot holds every claim's value, the
//! known failures included ([`crate::check::snapshot_rows`]).
//!
//! The bands: every check here is deterministic, so a band does not absorb run-to-run noise;
//! it says how far the measured value may move before the finding counts as changed. Each
//! band's comment gives the value measured at its levels (`icepic verify --json`, `--quick`,
//! `--full`; the test level with `cargo run --release -p icepic-harness --example one_check --
//! NAME test`) and the spread that sets its width: the scatter of the same quantity over the
//! grids of the refinement behind it where that is known, else a quarter of the value, which
//! holds the change between neighbouring levels seen here and catches a finding that doubles
//! (the loose jam's error going from 2 % to 30 % leaves its band).

use crate::check::runner::Level;
use crate::check::{CheckResult, KnownMark, Verdict};

/// The band a known failure's measured value is pinned in at some levels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pin {
    pub levels: &'static [Level],
    pub low: f64,
    pub high: f64,
}

/// A claim that fails at some levels, and why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnownFailure {
    /// The claim's id (`grid_convergence.grid.peak_fx`).
    pub id: &'static str,
    /// What the failure is, in one sentence (printed beside the verdict).
    pub reason: &'static str,
    /// The measurements behind the reason, and what would fix it (in the JSON and the report).
    pub detail: &'static str,
    /// Where it fails and the band of its value there; at the other levels it passes, or is not
    /// run.
    pub pins: &'static [Pin],
}

impl KnownFailure {
    /// The band at `level`, if the claim is a known failure there.
    pub fn pin(&self, level: Level) -> Option<&'static Pin> {
        self.pins.iter().find(|p| p.levels.contains(&level))
    }
    /// The mark [`CheckResult::mark_known`] applies at `level`.
    pub fn mark(&self, level: Level) -> Option<KnownMark> {
        self.pin(level).map(|p| KnownMark::new(self.reason, p.low, p.high))
    }
}

/// The known failures. Remove an entry when its claim passes (the gate says which); re-pin it,
/// with the new measurement in its comment, when a reviewed change moves its value.
pub const KNOWN_FAILURES: &[KnownFailure] = &[
    KnownFailure {
        id: "jam.fast.wall_force",
        reason: "At V = 1 m/s the jam's wall force is 3-4 % below the model's exact jam on every grid, the front 5 % slow; not the splitting error, cause open.",
        detail: "At V = 1 m/s the jam's wall force is 3.9, 2.9, 3.3 % below the model's exact jam on 20, 10, 5 m cells (oscillatory, uncertainty 1.25 x range = 1.3 %: the gap is the scheme's, not the grid's). The arrested ice has the model's mean concentration (within 0.005) and the incoming ice its speed (within 0.5 % until t = 30 s), but the front runs 4.7 % slower (5.72 against 6.00 m/s on 5 m cells): at t = 30 s the front is smeared over about six 5 m cells, in which the ice slows from 0.91 to 0.3 m/s, and the ice behind it creeps toward the wall at 0.008-0.019 m/s. Not the splitting error: on 10 m cells a step of 1, 0.5, 0.25, 0.125 s gives -2.9, -2.7, -2.6, -2.5 % with the arrested concentration converging to the model's (+0.0018 to +0.0001), the front still 3.2 % slow; on 5 m cells 1, 0.5, 0.25 s give -3.3, -2.8, -2.7 % (arrested A +0.0046, +0.0022, +0.0014 above the model's). More shock viscosity compacts less but decelerates the incoming ice more (10 m, c_q = 1, 2, 4: -2.9, -2.4, -3.5 %). With the momentum carried on the particles (solver.momentum_transport = \"particles\", solver/src/particle_momentum.rs) the gap is 2.4 %; its cause is open.",
        pins: &[
            // measured 0.0388 (20 m); the finest three grids scatter over 0.029-0.039 (oscillatory), so the band is 0.0388 -+ that range, 0.010.
            Pin { levels: &[Level::Quick], low: 0.029, high: 0.049 },
        ],
    },
    KnownFailure {
        id: "jam.loose.wall_force",
        reason: "At A0 = 0.7 the area balance holds and the momentum balance does not: the grid-side momentum advection loses the momentum of the ice arriving behind the front.",
        detail: "At A0 = 0.7 the jam's wall force is 11.8, 3.2, 2.1 % below the model's exact jam on 20, 10, 5 m cells (monotone, GCI_fine 0.2 %), while the arrested concentration (within 0.0015) and the front speed (within 1 %) match: the area balance holds and the momentum balance does not. The grid-side (semi-Lagrangian) momentum advection lets the ice arriving at the nodes behind the front lose its momentum without a stress (solver/src/particle_momentum.rs, module docs); with the momentum carried on the particles (solver.momentum_transport = \"particles\") the force is 1.1 % (10 m) and 0.5 % (5 m) low. That option is not the default: on the grid study's channel (8 particles per cell) it raises the 2-D force by 8-17 % and does not change its grid dependence (README, \"Verification: the one-dimensional jam\").",
        pins: &[
            // measured 0.1177 (20 m); -+ 20 %.
            Pin { levels: &[Level::Quick], low: 0.094, high: 0.141 },
        ],
    },
    KnownFailure {
        id: "grid_convergence.grid.plateau_mean_fx",
        reason: "The loaded-phase mean force falls with every halving of the cell (divergent): Coulomb friction with zeta = 0 is ill-posed, and the regularised rheology converges instead.",
        detail: "The loaded-phase force is not grid-converged: with 30 particles per cell on every grid its mean over t in [50, 100] s falls with the cell, 0.259, 0.257, 0.238 MN on 40, 20, 10 m cells (test and quick levels) and 0.257, 0.238, 0.218 MN on 20, 10, 5 m (standard), -7 and -8 % a halving below 20 m (and 0.192 MN on 2.5 m cells, -12 %), so the differences do not shrink (R = e21/e32 = 10.4 and 1.08: divergent) and no asymptotic range is reached. The cell size dominates the discretisation error: on 10 m cells the time step moves it by < 0.1 % (dt 0.25-1 s; 0.1 % on 5 m) and the particles by 0.2 % between 30 and 60 per cell (1.9 % at 13; on 5 m cells 0.2 % and 3.7 %). At 8 particles per cell, the study's earlier count, the decline looked steeper (0.244, 0.219, 0.193 MN) because the particles' own error grows under refinement (5, 8, 12 % low on 20, 10, 5 m). The finer the grid the earlier the force falls (10 s means over 30-40 s: 0.232, 0.234, 0.230, 0.215 MN on 20, 10, 5, 2.5 m; the 5 m force falls from 50 s, the 2.5 m one from 30 s, the 10 m one at 90 s): the signature of an ill-posed problem (rate-independent Coulomb friction with zeta = 0). The fix is a regularised rheology, not the check: with rheology.relaxation_time = 40 s the same mean converges (grid_convergence.grid_viscoplastic.plateau_mean_fx), at a force 34-92 % higher, and the base case's peak then does not (README, Verification, Grid).",
        pins: &[
            // measured 0.01036 (40, 20, 10 m) -+ 25 %.
            Pin { levels: &[Level::Test, Level::Quick], low: 0.0078, high: 0.013 },
        ],
    },
    KnownFailure {
        id: "grid_convergence.grid.loaded_peak_fx",
        reason: "As the plateau: the largest loaded force falls with every halving of the cell (divergent).",
        detail: "As the plateau: the largest force over t in [50, 100] s falls with the cell, 0.270, 0.268, 0.249 MN on 40, 20, 10 m cells (divergent, R = 7.5) and 0.268, 0.249, 0.228 MN on 20, 10, 5 m (divergent, R = 1.15), with 30 particles per cell.",
        pins: &[
            // measured 0.01441 -+ 25 %.
            Pin { levels: &[Level::Test, Level::Quick], low: 0.011, high: 0.018 },
        ],
    },
];

/// The entry for claim `id` at `level`, if it is a known failure there.
pub fn known(id: &str, level: Level) -> Option<&'static KnownFailure> {
    KNOWN_FAILURES.iter().find(|k| k.id == id && k.pin(level).is_some())
}

/// Apply the table to `results` run at `level` (see the module doc).
pub fn mark(results: &mut [CheckResult], level: Level) {
    for r in results.iter_mut() {
        r.mark_known(known(&r.id, level).and_then(|k| k.mark(level)));
    }
}

/// Judge `results` (run at `level`) against the table: every claim that fails the gate, with
/// what to change.
pub fn audit(results: &[CheckResult], level: Level) -> Result<(), Vec<String>> {
    let mut judged = results.to_vec();
    mark(&mut judged, level);
    let out: Vec<String> = judged
        .iter()
        .filter(|r| r.verdict.fails_gate())
        .map(|r| match (r.verdict, &r.known) {
            (Verdict::UnexpectedPass, _) => format!(
                "{} is listed in KNOWN_FAILURES for the {} level but now passes (measured {:e}): remove its pin (and update the tests that assert it fails)",
                r.id,
                level.name(),
                r.measured
            ),
            (_, Some(_)) => format!("{} at the {} level: {}", r.id, level.name(), r.why()),
            _ => format!(
                "{} fails at the {} level and is not a known failure: fix it (a failure is a finding), or list it with its reason and measured band in KNOWN_FAILURES; {}; notes: {}",
                r.id,
                level.name(),
                r.why(),
                r.notes.join("; ")
            ),
        })
        .collect();
    if out.is_empty() {
        Ok(())
    } else {
        Err(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::Expected;

    #[test]
    fn every_entry_has_a_reason_a_pinned_band_and_a_unique_id() {
        for (k, e) in KNOWN_FAILURES.iter().enumerate() {
            assert!(!e.reason.trim().is_empty() && !e.detail.trim().is_empty() && !e.pins.is_empty(), "{}", e.id);
            assert!(KNOWN_FAILURES[..k].iter().all(|o| o.id != e.id), "{} listed twice", e.id);
            for p in e.pins {
                assert!(p.low.is_finite() && p.high.is_finite() && p.low < p.high, "{}: band", e.id);
            }
            for (i, p) in e.pins.iter().enumerate() {
                for q in &e.pins[..i] {
                    assert!(p.levels.iter().all(|l| !q.levels.contains(l)), "{}: a level pinned twice", e.id);
                }
            }
        }
    }

    /// A reason is one sentence (the detail holds the measurements).
    #[test]
    fn every_reason_is_one_sentence() {
        for e in KNOWN_FAILURES {
            let inner = e.reason.trim_end_matches('.');
            assert!(e.reason.ends_with('.') && !inner.contains(". "), "{}: {}", e.id, e.reason);
        }
    }

    #[test]
    fn an_unlisted_failure_a_listed_pass_and_a_value_outside_its_band_are_reported() {
        let fail = CheckResult::new("c", "c.unlisted", "", "", 2.0, Expected::AtMost { bound: 1.0 }, "");
        let errors = audit(&[fail], Level::Test).unwrap_err();
        assert!(errors[0].contains("c.unlisted") && errors[0].contains("not a known failure"));
        let k = KNOWN_FAILURES.first().expect("an entry");
        let (level, pin) = (k.pins[0].levels[0], k.pins[0]);
        let pass = CheckResult::new("c", k.id, "", "", pin.low, Expected::AtLeast { bound: 0.0 }, "");
        let errors = audit(&[pass], level).unwrap_err();
        assert!(errors[0].contains("now passes"), "{errors:?}");
        let worse = CheckResult::new("c", k.id, "", "", 2.0 * pin.high, Expected::AtMost { bound: 0.0 }, "");
        let errors = audit(&[worse], level).unwrap_err();
        assert!(errors[0].contains("left its pinned band"), "{errors:?}");
        let inside = CheckResult::new("c", k.id, "", "", pin.low, Expected::AtMost { bound: -1.0 }, "");
        assert!(audit(&[inside], level).is_ok());
    }
}
