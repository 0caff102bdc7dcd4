//! The claims known to fail, each with its reason: the one place a failure is accepted, and
//! only as a failure. Tests assert that every listed claim still fails at its level (so a fix
//! shows up as a test to update: remove the entry) and that no other claim fails
//! ([`audit`]); the reviewed snapshot leaves the listed claims out and can hold no failure
//! ([`crate::check::snapshot_rows`]). `icepic verify` prints the reason beside the verdict.

use crate::check::runner::Level;
use crate::check::{CheckResult, Verdict};

/// A claim that fails at some levels, and why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnownFailure {
    /// The claim's id (`grid_convergence.grid.peak_fx`).
    pub id: &'static str,
    /// The levels at which it fails (at the others it passes, or is not run).
    pub levels: &'static [Level],
    /// What the failure shows and what would fix it.
    pub reason: &'static str,
}

const ALL: &[Level] = &[Level::Test, Level::Quick, Level::Standard, Level::Full];

/// The known failures. Remove an entry when its claim passes (the tests say which). Measured
/// values are those of `cargo run --release -p icepic-harness --example one_check --
/// grid_convergence test` (and `standard`).
pub const KNOWN_FAILURES: &[KnownFailure] = &[
    KnownFailure {
        id: "jam.fast.wall_force",
        levels: &[Level::Quick, Level::Standard, Level::Full],
        reason: "At V = 1 m/s the jam's wall force is 3.9, 2.9, 3.3 % below the model's exact jam on 20, 10, 5 m cells (oscillatory, uncertainty 1.25 x range = 1.3 %: the gap is the scheme's, not the grid's). The arrested ice has the model's mean concentration (within 0.005) and the incoming ice its speed (within 0.5 % until t = 30 s), but the front runs 4.7 % slower (5.72 against 6.00 m/s on 5 m cells): at t = 30 s the front is smeared over about six 5 m cells, in which the ice slows from 0.91 to 0.3 m/s, and the ice behind it creeps toward the wall at 0.008-0.019 m/s. Not the splitting error: on 10 m cells a step of 1, 0.5, 0.25, 0.125 s gives -2.9, -2.7, -2.6, -2.5 % with the arrested concentration converging to the model's (+0.0018 to +0.0001), the front still 3.2 % slow; on 5 m cells 1, 0.5, 0.25 s give -3.3, -2.8, -2.7 % (arrested A +0.0046, +0.0022, +0.0014 above the model's). More shock viscosity compacts less but decelerates the incoming ice more (10 m, c_q = 1, 2, 4: -2.9, -2.4, -3.5 %). With the momentum carried on the particles (solver.momentum_transport = \"particles\", solver/src/particle_momentum.rs) the gap is 2.4 %; its cause is open.",
    },
    KnownFailure {
        id: "jam.loose.wall_force",
        levels: &[Level::Quick, Level::Standard, Level::Full],
        reason: "At A0 = 0.7 the jam's wall force is 11.8, 3.2, 2.1 % below the model's exact jam on 20, 10, 5 m cells (monotone, GCI_fine 0.2 %), while the arrested concentration (within 0.0015) and the front speed (within 1 %) match: the area balance holds and the momentum balance does not. The grid-side (semi-Lagrangian) momentum advection lets the ice arriving at the nodes behind the front lose its momentum without a stress (solver/src/particle_momentum.rs, module docs); with the momentum carried on the particles (solver.momentum_transport = \"particles\") the force is 1.1 % (10 m) and 0.5 % (5 m) low. That option is not the default: on the grid study's channel (8 particles per cell) it raises the 2-D force by 8-17 % and does not change its grid dependence (README, \"Verification: the one-dimensional jam\").",
    },
    KnownFailure {
        id: "jam.slow.wall_force",
        levels: &[Level::Full],
        reason: "At V = 0.25 m/s the jam's wall force is 1.8, 6.4, 5.0 % above the model's exact jam on 20, 10, 5 m cells (oscillatory), with the arrested concentration within 0.001 of the model's: the shock viscosity's stress at the front is a larger share of the small front stress at this speed.",
    },
    KnownFailure {
        id: "jam.slow.wall_force_gci",
        levels: &[Level::Full],
        reason: "See jam.slow.wall_force: 1.8, 6.4, 5.0 % above the model's on 20, 10, 5 m cells, oscillatory, so the uncertainty is 1.25 x the range, 5.5 % (Celik's formula alone gives GCI_fine 0.6 % from an order that means nothing for oscillating solutions: check/gci.rs).",
    },
    KnownFailure {
        id: "jam.dense.wall_force",
        levels: &[Level::Full],
        reason: "At A0 = 0.85 the incoming ice's yield stress (1 + sin phi) p(A0) is 45 % of the front stress, so the strip decelerates strongly and the jam is far from the textbook one; the force is 9.5, 6.3, 4.0 % above the model's jam on 20, 10, 5 m cells (monotone but not in the asymptotic range, GCI_fine 6.6 %) and the front 28 % slower than the model's (4.36 against 6.09 m/s), with the arrested concentration within 0.003: the rigid-block model of the incoming strip (jam.rs, ModelJam) does not hold when the strip itself yields.",
    },
    KnownFailure {
        id: "jam.dense.front_speed",
        levels: &[Level::Full],
        reason: "See jam.dense.wall_force: at A0 = 0.85 the front runs 28 % slower than the model's on 5 m cells (bound 19 %), the rigid incoming block of the model being the part that does not hold.",
    },
    KnownFailure {
        id: "jam.dense.wall_force_gci",
        levels: &[Level::Full],
        reason: "See jam.dense.wall_force: 9.5, 6.3, 4.0 % above on 20, 10, 5 m cells, monotone but not yet asymptotic (GCI_fine 6.6 %).",
    },
    KnownFailure {
        id: "grid_convergence.grid.plateau_mean_fx",
        levels: ALL,
        reason: "The loaded-phase force is not grid-converged: with 30 particles per cell on every grid its mean over t in [50, 100] s falls with the cell, 0.259, 0.257, 0.238 MN on 40, 20, 10 m cells (test and quick levels) and 0.257, 0.238, 0.218 MN on 20, 10, 5 m (standard), -7 and -8 % a halving below 20 m (and 0.192 MN on 2.5 m cells, -12 %), so the differences do not shrink (R = e21/e32 = 10.4 and 1.08: divergent) and no asymptotic range is reached. The cell size dominates the discretisation error: on 10 m cells the time step moves it by < 0.1 % (dt 0.25-1 s; 0.1 % on 5 m) and the particles by 0.2 % between 30 and 60 per cell (1.9 % at 13; on 5 m cells 0.2 % and 3.7 %). At 8 particles per cell, the study's earlier count, the decline looked steeper (0.244, 0.219, 0.193 MN) because the particles' own error grows under refinement (5, 8, 12 % low on 20, 10, 5 m). The finer the grid the earlier the force falls (10 s means over 30-40 s: 0.232, 0.234, 0.230, 0.215 MN on 20, 10, 5, 2.5 m; the 5 m force falls from 50 s, the 2.5 m one from 30 s, the 10 m one at 90 s): the signature of an ill-posed problem (rate-independent Coulomb friction with zeta = 0). The fix is a regularised rheology, not the check: with rheology.relaxation_time = 40 s the same mean converges (grid_convergence.grid_viscoplastic.plateau_mean_fx), at a force 34-92 % higher, and the base case's peak then does not (README, Verification, Grid).",
    },
    KnownFailure {
        id: "grid_convergence.grid.loaded_peak_fx",
        levels: ALL,
        reason: "As the plateau: the largest force over t in [50, 100] s falls with the cell, 0.270, 0.268, 0.249 MN on 40, 20, 10 m cells (divergent, R = 7.5) and 0.268, 0.249, 0.228 MN on 20, 10, 5 m (divergent, R = 1.15), with 30 particles per cell.",
    },
    KnownFailure {
        id: "grid_convergence.grid_viscoplastic.loaded_peak_fx",
        levels: &[Level::Standard],
        reason: "With the viscoplastic regularisation (tau = 40 s) the largest loaded force converges, but slowly: 0.357, 0.370, 0.380 MN on 20, 10, 5 m cells, monotone with observed order 0.48, so GCI_fine is 8.0 % (on 40, 20, 10 m 4.2 %; with 2.5 m, 0.385 MN, the finest three give 2.0 %); its mean over the loaded phase converges at every level (3.1 % here). On the base case the same regularisation leaves the peak growing under refinement (0.505, 0.538, 0.562 MN on 20, 10, 5 m cells, GCI_fine 14 %; run with `icepic run --set rheology.relaxation_time=40`): no formulation here has yet both the base case's peak and its late force grid-converged.",
    },
    KnownFailure {
        id: "stress_ratio.balanced",
        levels: &[Level::Test],
        reason: "At the test level's last step (t = 10 s) Newton stops after 2 iterations with the residual (5.2e-6 m/s) below the 1e-5 tolerance, so eta lagged one iterate is that of the first Newton iterate: the ratio is more than 1 % off Kp in 7 % of the plastic cells (99th percentile 6 %, worst 12 %). The residual test is met before the viscosity field has settled to 1 % everywhere; the stress of the converged solution is checked by stress_ratio.yield_surface. At the quick and standard levels the last step takes 3 iterations and the claim passes.",
    },
];

/// The entry for claim `id` at `level`, if it is a known failure there.
pub fn known(id: &str, level: Level) -> Option<&'static KnownFailure> {
    KNOWN_FAILURES.iter().find(|k| k.id == id && k.levels.contains(&level))
}

/// Compare `results` (run at `level`) with the table: every failing claim must be listed for
/// the level, and every listed claim among the results must fail. The messages say what to
/// change.
pub fn audit(results: &[CheckResult], level: Level) -> Result<(), Vec<String>> {
    let mut out = Vec::new();
    for r in results {
        match (r.verdict == Verdict::Fail, known(&r.id, level)) {
            (true, None) => out.push(format!(
                "{} fails at the {} level and is not a known failure: fix it (a failure is a finding), or list it with its reason in KNOWN_FAILURES; notes: {}",
                r.id,
                level.name(),
                r.notes.join("; ")
            )),
            (false, Some(_)) => out.push(format!(
                "{} is listed in KNOWN_FAILURES for the {} level but now gives {}: remove the entry (and update the tests that assert it fails)",
                r.id,
                level.name(),
                r.verdict.label()
            )),
            _ => {}
        }
    }
    if out.is_empty() {
        Ok(())
    } else {
        Err(out)
    }
}

/// Add its reason, as a note, to every failing claim that is a known failure at `level` (for
/// `icepic verify`, its JSON and the report).
pub fn annotate(results: &mut [CheckResult], level: Level) {
    for r in results.iter_mut().filter(|r| r.verdict == Verdict::Fail) {
        if let Some(k) = known(&r.id, level) {
            r.notes.push(format!("known failure: {}", k.reason));
        }
    }
}

/// `results` without the known failures of `level` (for the snapshot).
pub fn without_known(results: &[CheckResult], level: Level) -> Vec<CheckResult> {
    results.iter().filter(|r| known(&r.id, level).is_none()).cloned().collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::Expected;

    #[test]
    fn every_entry_has_a_reason_a_level_and_a_unique_id() {
        for (k, e) in KNOWN_FAILURES.iter().enumerate() {
            assert!(!e.reason.trim().is_empty() && !e.levels.is_empty(), "{}", e.id);
            assert!(KNOWN_FAILURES[..k].iter().all(|o| o.id != e.id), "{} listed twice", e.id);
        }
    }

    #[test]
    fn an_unlisted_failure_and_a_listed_pass_are_both_reported() {
        let fail = CheckResult::new("c", "c.unlisted", "", "", 2.0, Expected::AtMost { bound: 1.0 }, "");
        let errors = audit(&[fail], Level::Test).unwrap_err();
        assert!(errors[0].contains("c.unlisted") && errors[0].contains("not a known failure"));
        if let Some(k) = KNOWN_FAILURES.first() {
            let level = k.levels[0];
            let pass = CheckResult::new("c", k.id, "", "", 0.0, Expected::AtMost { bound: 1.0 }, "");
            let errors = audit(&[pass], level).unwrap_err();
            assert!(errors[0].contains("remove the entry"), "{errors:?}");
        }
    }
}
