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
        reason: "At V = 1 m/s the jam's wall force is 3.9, 2.9, 3.3 % below the model's exact jam on 20, 10, 5 m cells (GCI_fine 0.4 %: the gap is the scheme's, not the grid's). The arrested ice has the model's mean concentration (within 0.005) and the incoming ice its speed (within 0.5 % until t = 30 s), but the front runs 4.7 % slower (5.72 against 6.00 m/s on 5 m cells): at t = 30 s the front is smeared over about six 5 m cells, in which the ice slows from 0.91 to 0.3 m/s, and the ice behind it creeps toward the wall at 0.008-0.019 m/s. Not the splitting error: on 10 m cells a step of 1, 0.5, 0.25, 0.125 s gives -2.9, -2.7, -2.6, -2.5 % with the arrested concentration converging to the model's (+0.0018 to +0.0001), the front still 3.2 % slow. With the momentum carried on the particles (solver.momentum_transport = \"particles\", solver/src/particle_momentum.rs) the gap is 2.4 %; its cause is open.",
    },
    KnownFailure {
        id: "jam.thick.wall_force_gci",
        levels: &[Level::Standard, Level::Full],
        reason: "For h = 2 m the mean wall force over 10-50 s is 1.024, 1.030, 1.023 MN on 20, 10, 5 m cells (the model's jam: 1.013 MN; all within 1.7 % of it), so the differences (+0.6 %, -0.7 %) change sign and the oscillatory GCI is 6.6 % (4.0 % before the secant tangent of the Newton solve, which changes the solves and so the adaptive steps taken): at this spread the three grids differ by the ringing of the force and the step sequence, not by a trend in the cell.",
    },
    KnownFailure {
        id: "jam.loose.wall_force",
        levels: &[Level::Quick, Level::Standard, Level::Full],
        reason: "At A0 = 0.7 the jam's wall force is 11.8, 3.2, 2.1 % below the model's exact jam on 20, 10, 5 m cells (monotone, GCI_fine 0.2 %), while the arrested concentration (within 0.0015) and the front speed (within 1 %) match: the area balance holds and the momentum balance does not. The grid-side (semi-Lagrangian) momentum advection lets the ice arriving at the nodes behind the front lose its momentum without a stress (solver/src/particle_momentum.rs, module docs); with the momentum carried on the particles (solver.momentum_transport = \"particles\") the force is 1.1 % (10 m) and 0.5 % (5 m) low. That option is not the default: on the grid study's channel it raises the 2-D force by 8-17 % and does not change its grid dependence (README, \"Verification: the one-dimensional jam\").",
    },
    KnownFailure {
        id: "jam.slow.wall_force",
        levels: &[Level::Full],
        reason: "At V = 0.25 m/s the jam's wall force is 1.8, 6.4, 5.0 % above the model's exact jam on 20, 10, 5 m cells (oscillatory; GCI_fine 0.6 %), with the arrested concentration within 0.001 of the model's: the shock viscosity's stress at the front is a larger share of the small front stress at this speed.",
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
        id: "jam.paper.steady_force",
        levels: &[Level::Standard, Level::Full],
        reason: "After the whole strip is arrested (t* = 72 s) the wall force passes the relaxed steady value (0.1175 MN) at 240 s and goes on falling: 0.113-0.115 MN over 260-300 s (mean 3.3 % low), so the ice at rest holds less than the least stress the rheology allows it at rest, (1 - sin phi) p, integrated over the relaxed length. Measured at t = 300 s (20 m cells): the ice is not at rest. Within 70 m of the wall it is, but beyond that it still spreads away from the wall against the current, at 0.0006 m/s 100 m out rising to 0.024 m/s at its upstream end, and it has reached the channel's upstream end, 360 m from the wall, beyond the relaxed length of 347 m, with a tail at A = 0.2-0.7 over the last 50 m. The relaxed steady state of jam.rs assumes ice at rest in an unbounded channel; the run has neither, and why its force falls below that state's is not explained.",
    },
    KnownFailure {
        id: "grid_convergence.grid.plateau_mean_fx",
        levels: ALL,
        reason: "The loaded-phase force is not grid-converged: its mean over t in [50, 100] s falls with the cell, 0.253, 0.244, 0.219 MN on 40, 20, 10 m cells (test and quick levels) and 0.244, 0.219, 0.193 MN on 20, 10, 5 m (standard), -10 to -12 % a halving below 20 m, so the differences do not shrink (R = e21/e32 = 2.8 and 1.04: divergent) and no asymptotic range is reached. The cell size dominates the discretisation error (the time step moves the force by < 0.1 %, particles by < 2 %; dt 0.5 s against 1 s: +0.1 % on 10 m and +0.6 % on 5 m cells); on 2.5 m cells the mean is 0.163 MN, so the decline grows, and the finer the grid the earlier the force falls (the grids agree within 3 % until 40 s): the signature of an ill-posed problem (rate-independent Coulomb friction with zeta = 0). The fix is a regularised rheology, not the check. At the standard level one step of the 5 m run also ends above the solver tolerance (residual 4.9e-3 m/s).",
    },
    KnownFailure {
        id: "grid_convergence.grid.loaded_peak_fx",
        levels: ALL,
        reason: "As the plateau: the largest force over t in [50, 100] s falls with the cell, 0.274, 0.253, 0.227 MN on 40, 20, 10 m cells (divergent, R = 1.2) and 0.253, 0.227, 0.205 MN on 20, 10, 5 m (monotone, R = 0.88, GCI_fine 100 %).",
    },
    KnownFailure {
        id: "grid_convergence.particles_per_cell.loaded_peak_fx",
        levels: ALL,
        reason: "On 20 m cells (the same runs at every level) the largest loaded-phase force is 0.253, 0.270, 0.268, 0.266 MN at 8, 16, 32, 64 particles per cell: the finest three agree within 1.5 %, but their differences (0.7 %, 0.7 %) do not shrink (R = e21/e32 = 0.98), so Richardson's estimate puts the error at GCI_fine = 55 %. At this level the differences are the particles' noise, not a trend; the study's 8 particles per cell are 5 % low.",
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
