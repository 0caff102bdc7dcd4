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
        id: "threshold_rate.insensitive_below",
        levels: &[Level::Test, Level::Quick],
        reason: "With the shock viscosity and the semi-Lagrangian momentum advection no floor below the default delta_min = 1e-10 converges at every step of the reduced base case (1e-12: 1 step, 1e-16: 10 steps end above the tolerance; 1e-20 and 1e-24 stop with a non-positive-definite tangent), so there is no converged run to compare the default with. The peaks that were computed agree within 3e-7; the fix is a momentum solve that converges at small floors, not the check.",
    },
    KnownFailure {
        id: "threshold_rate.default_floor",
        levels: &[Level::Test, Level::Quick],
        reason: "Needs a converged reference below the default floor, which the reduced base case no longer has (see threshold_rate.insensitive_below).",
    },
    KnownFailure {
        id: "stress_ratio.balanced",
        levels: &[Level::Test],
        reason: "With the shock viscosity the last step of the reduced base case converges in 2 Newton iterations, so eta lagged one iterate is that of the first Newton iterate, not of a point near the fixed point: 93 % of plastic cells are within 1 %, the 99th percentile is 6 %. The claim's premise (a slowly converging lagged loop) does not hold for this step; the stress of the converged solution is checked by stress_ratio.yield_surface.",
    },
    KnownFailure {
        id: "grid_convergence.grid.plateau_mean_fx",
        levels: ALL,
        reason: "The loaded-phase force is not grid-converged: its mean over t in [50, 100] s falls with the cell, 0.242, 0.239, 0.216 MN on 40, 20, 10 m cells (test and quick levels) and 0.239, 0.216, 0.191 MN on 20, 10, 5 m (standard), -10 to -12 % a halving below 20 m, so the differences do not shrink (R = e21/e32 = 5.9 and 1.1: divergent) and no asymptotic range is reached. The cell size dominates the discretisation error (the time step moves the force by < 0.1 %, particles by < 2 %); the fix is in the discretisation, not in the check.",
    },
    KnownFailure {
        id: "grid_convergence.grid.loaded_peak_fx",
        levels: ALL,
        reason: "As the plateau: the largest force over t in [50, 100] s falls with the cell, 0.263, 0.247, 0.225 MN on 40, 20, 10 m cells (divergent, R = 1.4) and 0.247, 0.225, 0.205 MN on 20, 10, 5 m (monotone, R = 0.95, GCI_fine 220 %).",
    },
    KnownFailure {
        id: "grid_convergence.particles_per_cell.loaded_peak_fx",
        levels: ALL,
        reason: "On 20 m cells (the same runs at every level) the largest loaded-phase force is 0.247, 0.267, 0.265, 0.263 MN at 8, 16, 32, 64 particles per cell: the finest three agree within 1.4 %, but their differences (0.5 %, 0.8 %) do not shrink (R = e21/e32 = 1.6), which the check counts as divergent. At this level the differences are the particles' noise, not a trend; the study's 8 particles per cell are 7 % low.",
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
