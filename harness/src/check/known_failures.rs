//! The claims known to fail, each with its one-sentence reason, its measured value pinned in a
//! band per level, and the measurements behind it: the one place a failure is accepted, and
//! only as a failure. [`mark`] applies the table to a level's results
//! ([`CheckResult::mark_known`]): a listed failure with its value inside the level's band is
//! `known` (the gate passes), outside it a failure (the finding changed and needs a new
//! review), and a listed claim that passes an `unexpected pass` (remove or re-pin the entry).
//! `icepic verify` exits 1 on either; the reviewed snapshot holds every claim's value, the
//! known failures included ([`crate::check::snapshot_rows`]).
//!
//! The bands: each is the value measured at its levels (the comment beside it: `icepic verify
//! --json`, `--quick`, `--full`; the test level with `cargo run --release -p icepic-harness
//! --example one_check -- NAME test`) a quarter of the value either way, rounded outward to two
//! digits. The checks are deterministic, so a band absorbs no run-to-run noise; it says how far
//! the value may move before the finding counts as changed. A quarter is the size of the
//! scatter that the grid alone puts into these values (the fast jam's error 2.9-3.9 % over 20,
//! 10, 5 m cells, the slow jam's 1.8-6.4 %), and a finding that doubles or halves leaves its
//! band (the loose jam's error going from 2 % to 30 % fails; falling under its bound it passes,
//! unexpectedly).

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
            // measured 0.0388 (20 m cells); over the standard level's 20, 10, 5 m cells it scatters over 0.029-0.039. Band: a quarter of the value either way.
            Pin { levels: &[Level::Quick], low: 0.029, high: 0.049 },
            // measured 0.0333 (5 m cells, the finest of 20, 10, 5 m, which scatter over 0.029-0.039). Band: a quarter of the value either way.
            Pin { levels: &[Level::Standard, Level::Full], low: 0.024, high: 0.042 },
        ],
    },
    KnownFailure {
        id: "jam.loose.wall_force",
        reason: "At A0 = 0.7 the area balance holds and the momentum balance does not: the grid-side momentum advection loses the momentum of the ice arriving behind the front.",
        detail: "At A0 = 0.7 the jam's wall force is 11.8, 3.2, 2.1 % below the model's exact jam on 20, 10, 5 m cells (monotone, GCI_fine 0.2 %), while the arrested concentration (within 0.0015) and the front speed (within 1 %) match: the area balance holds and the momentum balance does not. The grid-side (semi-Lagrangian) momentum advection lets the ice arriving at the nodes behind the front lose its momentum without a stress (solver/src/particle_momentum.rs, module docs); with the momentum carried on the particles (solver.momentum_transport = \"particles\") the force is 1.1 % (10 m) and 0.5 % (5 m) low. That option is not the default: on the grid study's channel (8 particles per cell) it raises the 2-D force by 8-17 % and does not change its grid dependence (README, \"Verification: the one-dimensional jam\").",
        pins: &[
            // measured 0.118 (20 m cells; 0.032 and 0.021 on 10 and 5 m). Band: a quarter of the value either way.
            Pin { levels: &[Level::Quick], low: 0.088, high: 0.15 },
            // measured 0.0207 (5 m cells; 0.118 and 0.032 on 20 and 10 m, monotone): below its band it passes (unexpected pass), the -30 % of a worse scheme leaves it. Band: a quarter of the value either way.
            Pin { levels: &[Level::Standard, Level::Full], low: 0.015, high: 0.026 },
        ],
    },
    KnownFailure {
        id: "jam.slow.wall_force",
        reason: "At V = 0.25 m/s the shock viscosity's stress is a larger share of the small front stress, so the force is above the model's jam.",
        detail: "At V = 0.25 m/s the jam's wall force is 1.8, 6.4, 5.0 % above the model's exact jam on 20, 10, 5 m cells (oscillatory), with the arrested concentration within 0.001 of the model's: the shock viscosity's stress at the front is a larger share of the small front stress at this speed.",
        pins: &[
            // measured 0.0503 (5 m cells; +1.8 and +6.4 % on 20 and 10 m, oscillatory). Band: a quarter of the value either way.
            Pin { levels: &[Level::Full], low: 0.037, high: 0.063 },
        ],
    },
    KnownFailure {
        id: "jam.slow.wall_force_gci",
        reason: "The slow jam's force oscillates under refinement, so its uncertainty (1.25 x the range) exceeds 5 %.",
        detail: "See jam.slow.wall_force: 1.8, 6.4, 5.0 % above the model's on 20, 10, 5 m cells, oscillatory, so the uncertainty is 1.25 x the range, 5.5 % (Celik's formula alone gives GCI_fine 0.6 % from an order that means nothing for oscillating solutions: check/gci.rs).",
        pins: &[
            // measured 0.0547 (1.25 x the range of +1.8, +6.4, +5.0 %). Band: a quarter of the value either way.
            Pin { levels: &[Level::Full], low: 0.041, high: 0.069 },
        ],
    },
    KnownFailure {
        id: "jam.dense.wall_force",
        reason: "At A0 = 0.85 the incoming strip itself yields, so the model's rigid incoming block does not hold and the force is above its jam.",
        detail: "At A0 = 0.85 the incoming ice's yield stress (1 + sin phi) p(A0) is 45 % of the front stress, so the strip decelerates strongly and the jam is far from the textbook one; the force is 9.5, 6.3, 4.0 % above the model's jam on 20, 10, 5 m cells (monotone but not in the asymptotic range, GCI_fine 6.6 %) and the front 28 % slower than the model's (4.36 against 6.09 m/s), with the arrested concentration within 0.003: the rigid-block model of the incoming strip (jam.rs, ModelJam) does not hold when the strip itself yields.",
        pins: &[
            // measured 0.0402 (5 m cells; 9.5 and 6.3 % on 20 and 10 m, monotone). Band: a quarter of the value either way.
            Pin { levels: &[Level::Full], low: 0.03, high: 0.051 },
        ],
    },
    KnownFailure {
        id: "jam.dense.front_speed",
        reason: "At A0 = 0.85 the front runs far slower than the model's rigid-block front.",
        detail: "See jam.dense.wall_force: at A0 = 0.85 the front runs 28 % slower than the model's on 5 m cells (bound 19 %), the rigid incoming block of the model being the part that does not hold.",
        pins: &[
            // measured 0.284 (5 m cells). Band: a quarter of the value either way.
            Pin { levels: &[Level::Full], low: 0.21, high: 0.36 },
        ],
    },
    KnownFailure {
        id: "jam.dense.wall_force_gci",
        reason: "The dense jam's force converges monotonically but is not yet in the asymptotic range on 20, 10, 5 m cells.",
        detail: "See jam.dense.wall_force: 9.5, 6.3, 4.0 % above on 20, 10, 5 m cells, monotone but not yet asymptotic (GCI_fine 6.6 %).",
        pins: &[
            // measured 0.0662 (GCI_fine over 20, 10, 5 m cells, monotone). Band: a quarter of the value either way.
            Pin { levels: &[Level::Full], low: 0.049, high: 0.083 },
        ],
    },
    KnownFailure {
        id: "grid_convergence.grid.plateau_mean_fx",
        reason: "The loaded-phase mean force falls with every halving of the cell (divergent): Coulomb friction with zeta = 0 is ill-posed, and the regularised rheology converges instead.",
        detail: "The loaded-phase force is not grid-converged: with 30 particles per cell on every grid its mean over t in [50, 100] s falls with the cell, 0.259, 0.257, 0.238 MN on 40, 20, 10 m cells (test and quick levels) and 0.257, 0.238, 0.218 MN on 20, 10, 5 m (standard), -7 and -8 % a halving below 20 m (and 0.192 MN on 2.5 m cells, -12 %), so the differences do not shrink (R = e21/e32 = 10.4 and 1.08: divergent) and no asymptotic range is reached. The cell size dominates the discretisation error: on 10 m cells the time step moves it by < 0.1 % (dt 0.25-1 s; 0.1 % on 5 m) and the particles by 0.2 % between 30 and 60 per cell (1.9 % at 13; on 5 m cells 0.2 % and 3.7 %). At 8 particles per cell, the study's earlier count, the decline looked steeper (0.244, 0.219, 0.193 MN) because the particles' own error grows under refinement (5, 8, 12 % low on 20, 10, 5 m). The finer the grid the earlier the force falls (10 s means over 30-40 s: 0.232, 0.234, 0.230, 0.215 MN on 20, 10, 5, 2.5 m; the 5 m force falls from 50 s, the 2.5 m one from 30 s, the 10 m one at 90 s): the signature of an ill-posed problem (rate-independent Coulomb friction with zeta = 0). The fix is a regularised rheology, not the check: with rheology.relaxation_time = 40 s the same mean converges (grid_convergence.grid_viscoplastic.plateau_mean_fx), at a force 34-92 % higher, and the base case's peak then does not (README, Verification, Grid).",
        pins: &[
            // measured 0.0104 on 10, 20, 40 m cells (0.238, 0.257, 0.259 MN). The GCI of a divergent triple is no error estimate: with R = e21/e32 > 1 it is 1.25 e_a / (R - 1), so the band, a quarter of the value either way, holds R within 8.5-13.6 (measured 10.4) at the fine change e_a = 7.8 %.
            Pin { levels: &[Level::Test, Level::Quick], low: 0.0077, high: 0.013 },
            // measured 1.41 on 5, 10, 20 m cells (0.218, 0.238, 0.257 MN): 1.25 e_a / (R - 1) with e_a = 9.2 %, R = 1.081; the band, a quarter either way, holds R within 1.064-1.115.
            Pin { levels: &[Level::Standard], low: 1.0, high: 1.8 },
            // measured 0.556 on 2.5, 5, 10 m cells (0.192, 0.218, 0.238 MN): 1.25 e_a / (R - 1) with e_a = 13.6 %, R = 1.307; the band, a quarter either way, holds R within 1.24-1.41. Band: a quarter of the value either way.
            Pin { levels: &[Level::Full], low: 0.41, high: 0.70 },
        ],
    },
    KnownFailure {
        id: "grid_convergence.grid.loaded_peak_fx",
        reason: "As the plateau: the largest loaded force falls with every halving of the cell, divergent on 40-10 and 20-5 m cells and, on 10-2.5 m, monotone with an observed order of only 0.13.",
        detail: "As the plateau: the largest force over t in [50, 100] s falls with the cell, 0.270, 0.268, 0.249 MN on 40, 20, 10 m cells (divergent, R = 7.5) and 0.268, 0.249, 0.228 MN on 20, 10, 5 m (divergent, R = 1.15), with 30 particles per cell.",
        pins: &[
            // measured 0.0144 on 10, 20, 40 m cells (0.249, 0.268, 0.270 MN): 1.25 e_a / (R - 1) with e_a = 7.5 %, R = 7.5; the band, a quarter either way, holds R within 5.9-10.4.
            Pin { levels: &[Level::Test, Level::Quick], low: 0.01, high: 0.019 },
            // measured 0.788 on 5, 10, 20 m cells (0.228, 0.249, 0.268 MN): 1.25 e_a / (R - 1) with e_a = 9.4 %, R = 1.149; the band, a quarter either way, holds R within 1.12-1.20.
            Pin { levels: &[Level::Standard], low: 0.59, high: 0.99 },
            // measured 1.28 on 2.5, 5, 10 m cells (0.208, 0.228, 0.249 MN): monotone (R = 0.916) but so close to R = 1 that the observed order is 0.13 and GCI_fine 128 %. Band: a quarter of the value either way.
            Pin { levels: &[Level::Full], low: 0.95, high: 1.6 },
        ],
    },
    KnownFailure {
        id: "grid_convergence.grid_viscoplastic.loaded_peak_fx",
        reason: "With the viscoplastic regularisation the largest loaded force converges, but slowly (observed order 0.5), so GCI_fine on 20, 10, 5 m cells exceeds 5 %.",
        detail: "With the viscoplastic regularisation (tau = 40 s) the largest loaded force converges, but slowly: 0.357, 0.370, 0.380 MN on 20, 10, 5 m cells, monotone with observed order 0.48, so GCI_fine is 8.0 % (on 40, 20, 10 m 4.2 %; with 2.5 m, 0.385 MN, the finest three give 2.0 %); its mean over the loaded phase converges at every level (3.1 % here). On the base case the same regularisation leaves the peak growing under refinement (0.505, 0.538, 0.562 MN on 20, 10, 5 m cells, GCI_fine 14 %; run with `icepic run --set rheology.relaxation_time=40`): no formulation here has yet both the base case's peak and its late force grid-converged.",
        pins: &[
            // measured 0.0795 (GCI_fine over 5, 10, 20 m cells: 0.380, 0.370, 0.357 MN, order 0.48). Band: a quarter of the value either way.
            Pin { levels: &[Level::Standard], low: 0.059, high: 0.1 },
        ],
    },
    KnownFailure {
        id: "grid_convergence.particles_per_cell.loaded_peak_fx",
        reason: "On 2.5 m cells the loaded peak is not converged in the particle count: it oscillates over 60, 30, 13 particles per cell, and the 13-per-cell run has unconverged steps.",
        detail: "Measured at the full level (icepic verify --full --check grid_convergence --json): on 2.5 m cells the largest loaded force is 0.2072, 0.2082, 0.1961 MN with 60, 30, 13 particles per cell, oscillatory, so the uncertainty is 1.25 x the range over the finest value, 7.3 % (bound 5 %); the 13-per-cell run has 2 steps whose pseudo-time loop ended at a residual of 0.011 m/s (tolerance 1e-5). On 5 m cells (standard level) the same study gives 0.41 % and converges. Cause open: too few particles per cell at 2.5 m for the loaded phase, or the unconverged steps.",
        pins: &[
            // measured 0.0733 on 2.5 m cells with 60, 30, 13 particles per cell (0.2072, 0.2082, 0.1961 MN, oscillatory: 1.25 x range). Band: a quarter of the value either way.
            Pin { levels: &[Level::Full], low: 0.054, high: 0.092 },
        ],
    },
    KnownFailure {
        id: "grid_convergence.particles_per_cell.plateau_mean_fx",
        reason: "On 2.5 m cells the 13-per-cell run of the particle study ends two steps above the solver tolerance.",
        detail: "Measured at the full level: the loaded-phase mean on 2.5 m cells is 0.1932, 0.1920, 0.1858 MN with 60, 30, 13 particles per cell (monotone, GCI_fine 0.32 %, inside the bound), but the 13-per-cell run has 2 unconverged steps (final residual 0.011 m/s against 1e-5), which the claim requires to be none.",
        pins: &[
            // measured 0.00319 (GCI_fine over 60, 30, 13 per cell: 0.1932, 0.1920, 0.1858 MN, monotone), inside the 5 % bound: the claim fails on the 2 unconverged steps of the 13-per-cell run. Band: a quarter of the value either way.
            Pin { levels: &[Level::Full], low: 0.0023, high: 0.0040 },
        ],
    },
    KnownFailure {
        id: "tension_cutoff.structure_feels_reported_stress",
        reason: "With the viscoplastic regularisation (tau > 0) the momentum solve applies no tension cut-off to the rate part of eta while the reported stress does, so ice drawn away from a structure pulls on it with a stress the report shows as zero.",
        detail: "On the downstream face of a wall-to-wall square, ice drifting away at u_x = 0.024 1/s with tau = 40 s (above (1 - sin phi)/tau = 0.0089 1/s): the reported stress (MohrCoulomb::stress, used by the line force and the recorded fields) caps eta at p/Delta_c, so sigma_xx = 0 in every face cell, while the mask reaction is Fx = 2094 N at t = 1 s, 0.603 of dx sum p (3472 N), equal to the uncapped closed form dx sum p (sin phi + tau u_x - 1) to 3e-16 (metric fx_vs_uncapped): the momentum solve's eta (rheology::viscosities) is p sin phi/Delta + p tau with no cap, as the rheology's module docs state for the rate part. With the paper's law (tau = 0) the cut-off cannot bind and the two agree (force_methods.wall_to_wall). The fix is a choice of model: cap the rate part in the solve (its potential then continues linearly past the cut-off, as the floe-length law's does) or report the stress the solve applies.",
        pins: &[
            // measured 0.6032 (t = 1 s: 2094 N against dx sum p = 3472 N), the same scene at every level. Band: a quarter of the value either way.
            Pin { levels: &[Level::Test, Level::Quick, Level::Standard, Level::Full], low: 0.45, high: 0.76 },
        ],
    },
    KnownFailure {
        id: "stress_ratio.balanced",
        reason: "At the test level's last step Newton stops after 2 iterations, before the lagged viscosity has settled to 1 % in every plastic cell.",
        detail: "At the test level's last step (t = 10 s) Newton stops after 2 iterations with the residual (5.2e-6 m/s) below the 1e-5 tolerance, so eta lagged one iterate is that of the first Newton iterate: the ratio is more than 1 % off Kp in 7 % of the plastic cells (99th percentile 6 %, worst 12 %). The residual test is met before the viscosity field has settled to 1 % everywhere; the stress of the converged solution is checked by stress_ratio.yield_surface. At the quick and standard levels the last step takes 3 iterations and the claim passes.",
        pins: &[
            // measured 0.0622 (99th percentile of |ratio / Kp - 1| over the plastic cells at t = 10 s, the same for a cap of 2 to 16 iterations; 0.0024 at the quick level, where the step takes 3). Band: a quarter of the value either way.
            Pin { levels: &[Level::Test], low: 0.046, high: 0.078 },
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
