//! The Kulluk claims known to fail, per resolution: each with its one-sentence reason and its
//! measured value pinned in a band, applied by [`mark`] with the rule of `icepic verify`
//! ([`crate::check::CheckResult::mark_known`]): `known` inside the band, a failure outside it,
//! an unexpected pass when the claim holds. The runs are deterministic, so a band says how far
//! the value may move before the finding counts as changed: each comment gives the value
//! measured (`icepic validate kulluk --resolution NAME --json`) and what sets the width.

use crate::check::{CheckResult, KnownMark};
use crate::study::plan::Resolution;

/// A pinned band at one resolution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pin {
    pub resolution: Resolution,
    pub low: f64,
    pub high: f64,
}

/// A Kulluk claim that fails, why, and where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnownFailure {
    pub id: &'static str,
    pub reason: &'static str,
    pub pins: &'static [Pin],
}

const PAPER: Resolution = Resolution::PAPER;
const STUDY: Resolution = Resolution::STUDY;
const TINY: Resolution = Resolution::TINY;

/// The known failures of the Kulluk validation.
pub const KNOWN_FAILURES: &[KnownFailure] = &[
    KnownFailure {
        id: "kulluk.eq44_estimate",
        reason: "The simulated peaks are 2-3 times below the paper's Eq. 4.4 estimate for the Kulluk (and below Eq. 4.4 scaled to the 70 m width), as the base case's peak is below the paper's Table 1.",
        pins: &[
            // Each band is the measured value a quarter either way, rounded outward: the peak
            // moves by 13 % between the study's 20 m and the paper's 10 m cells, and a peak that
            // reaches the estimate's 0.66 MN leaves every band.
            // Largest peak (V = 0.5 m/s) 0.364 MN at the paper's resolution (the default: 10 m,
            // 30 per cell, dt = 1 s, 300 s; every step converged).
            Pin { resolution: PAPER, low: 0.27, high: 0.46 },
            // 0.318 MN at the study resolution (20 m, 8 per cell, dt = 2 s, 300 s).
            Pin { resolution: STUDY, low: 0.23, high: 0.40 },
            // 0.184 MN at the tiny resolution (20 m, 4 per cell, dt = 2 s, 40 s: the peak is not
            // reached, a mechanics test).
            Pin { resolution: TINY, low: 0.13, high: 0.24 },
        ],
    },
    KnownFailure {
        id: "kulluk.trend.speed",
        reason: "The peak grows with the drift speed from 0.25 to 0.5 m/s by more than the 15 % that counts as the field's no clear effect, about as much as Eq. 4.3 says.",
        pins: &[
            // The measured change a quarter either way, rounded outward (the change is +39 and
            // +41 % at the two resolutions of a validation, Eq. 4.3's is +31 %).
            // +39 % (0.261 to 0.364 MN) at the paper's resolution.
            Pin { resolution: PAPER, low: 0.29, high: 0.50 },
            // +41 % (0.225 to 0.318 MN) at the study resolution.
            Pin { resolution: STUDY, low: 0.30, high: 0.52 },
            // +479 % at the tiny resolution (40 s: the slow runs have barely loaded the
            // structure, a mechanics test).
            Pin { resolution: TINY, low: 4.3, high: 7.3 },
        ],
    },
];

/// Whether two resolutions run the same numbers (`--resolution paper` and the default `kulluk`
/// differ only in name).
fn same(a: &Resolution, b: &Resolution) -> bool {
    Resolution { name: "", ..*a } == Resolution { name: "", ..*b }
}

/// Apply the table to the claims of a study run at `resolution`.
pub fn mark(results: &mut [CheckResult], resolution: &Resolution) {
    for r in results.iter_mut() {
        let pin = KNOWN_FAILURES
            .iter()
            .filter(|k| k.id == r.id)
            .find_map(|k| k.pins.iter().find(|p| same(&p.resolution, resolution)).map(|p| (k, p)));
        r.mark_known(pin.map(|(k, p)| KnownMark::new(k.reason, p.low, p.high)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::{Expected, Verdict};

    #[test]
    fn every_entry_is_a_claim_of_the_validation_with_a_band() {
        let ids = ["kulluk.magnitude", "kulluk.eq44_estimate", "kulluk.trend.thickness", "kulluk.trend.speed"];
        for k in KNOWN_FAILURES {
            assert!(ids.contains(&k.id), "{}", k.id);
            assert!(!k.pins.is_empty() && k.pins.iter().all(|p| p.low < p.high), "{}", k.id);
        }
    }

    #[test]
    fn a_pinned_failure_is_known_only_at_its_resolution() {
        let fail =
            || CheckResult::new("kulluk", "kulluk.trend.speed", "", "", 0.41, Expected::AtMost { bound: 0.15 }, "");
        let mut at_study = vec![fail()];
        mark(&mut at_study, &Resolution::STUDY);
        assert_eq!(at_study[0].verdict, Verdict::Known);
        let mut unpinned = vec![fail()];
        mark(&mut unpinned, &Resolution { cell_size: 40.0, ..Resolution::STUDY });
        assert_eq!(unpinned[0].verdict, Verdict::Fail);
        // The default resolution has the paper's numbers under its own name.
        let mut at_default = vec![fail()];
        mark(&mut at_default, &crate::validation::kulluk::KULLUK_RESOLUTION);
        assert_eq!(at_default[0].verdict, Verdict::Known);
    }
}
