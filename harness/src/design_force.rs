//! The design force of a run: which of the two force methods of `solver/src/force.rs` is the
//! load to design for, the other beside it, the sign convention, and whether the history shows
//! the peak at all (a run that ends while the load still builds has no peak, only a lower bound).
//!
//! The design load is method (a), the mask reaction: the resultant of every ice stress on the
//! structure's whole outline (the stress-divergence forces that the no-slip mask cancels,
//! summed over all structure nodes), the force the discrete momentum balance puts on the
//! structure. Method (b), the paper's (section 3), takes -sigma_xx in one column of cells
//! just upstream of the face, averaged across the presented width: it leaves out the shear
//! and the oblique normal stress on the shoulders and flanks, and reads the stress half a cell
//! off the face. It is kept for comparison with the paper's figures; on the paper's shapes it
//! is 6-22 % below (a) (README, "Results at the paper's resolution"), so (a) is also the larger,
//! the conservative one.

use icepic_solver::ForceSample;
use serde::{Deserialize, Serialize};

use crate::force_metrics::{peak_of, Peak};

/// The share of the simulated time at the end of a run over which the trend is taken.
pub const FINAL_WINDOW: f64 = 0.1;
/// The fewest samples the trend is taken over (the window widens to hold them).
pub const MIN_WINDOW_SAMPLES: usize = 3;
/// A run still rises when its final force is at least this share of the peak (and trends up).
pub const NEAR_PEAK: f64 = 0.9;

/// The sign convention, as printed and written.
pub const SIGN_CONVENTION: &str = "the ice drifts toward -x; Fx > 0 is a load on the structure in the drift \
     direction (-x), Fy > 0 a load toward +y";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignForce {
    /// `mask_reaction` (method a).
    pub method: String,
    /// Why this method is the design load.
    pub why: String,
    /// Peak Fx by the design method (N) and its time (s).
    pub peak_newtons: f64,
    pub peak_time_seconds: f64,
    /// `face_line` (method b).
    pub other_method: String,
    /// Peak Fx by the other method (N) and its time (s).
    pub other_peak_newtons: f64,
    pub other_peak_time_seconds: f64,
    /// (other - design) / design.
    pub other_relative_difference: f64,
    pub sign_convention: String,
    /// Fx at the last step (N) and its time (s).
    pub final_newtons: f64,
    pub final_time_seconds: f64,
    /// Least-squares slope of Fx over the final [`FINAL_WINDOW`] of the run, or its last
    /// [`MIN_WINDOW_SAMPLES`] samples if that holds fewer (N/s); NaN for a run of fewer steps.
    pub final_trend_newtons_per_second: f64,
    /// The peak is the last sample.
    pub peak_at_last_step: bool,
    /// The force trends up over the final [`FINAL_WINDOW`] of the run (at least its last
    /// [`MIN_WINDOW_SAMPLES`] samples) and ends at [`NEAR_PEAK`] of the peak or above: the run
    /// stopped while the load was still building, and it may yet pass the peak.
    pub still_rising: bool,
}

impl DesignForce {
    /// Whether the printed peak may not be the run's maximum: run longer (`time.duration`).
    pub fn peak_not_bracketed(&self) -> bool {
        self.peak_at_last_step || self.still_rising
    }

    /// The warning to print when [`Self::peak_not_bracketed`], else `None`.
    pub fn warning(&self) -> Option<String> {
        if !self.peak_not_bracketed() {
            return None;
        }
        let what = if self.peak_at_last_step {
            format!("the peak is at the last step (t = {} s)", self.peak_time_seconds)
        } else {
            format!(
                "the force still rises at the end ({:+.2e} MN/s over the last {:.0} % of the run, ending at {:.0} % of the peak)",
                self.final_trend_newtons_per_second * 1e-6,
                100.0 * FINAL_WINDOW,
                100.0 * self.final_newtons / self.peak_newtons
            )
        };
        Some(format!("{what}: the peak is a lower bound, not the maximum load; run longer (time.duration)"))
    }
}

/// The design force of a history (empty: NaN values, nothing flagged).
pub fn design_force(forces: &[ForceSample]) -> DesignForce {
    let a = peak_of(forces, |f| f.fx);
    let b: Peak = peak_of(forces, |f| f.fx_line);
    let last = forces.last();
    let (t_end, fx_end) = last.map_or((f64::NAN, f64::NAN), |f| (f.t, f.fx));
    // Every run starts at t = 0; a short run's window still holds three samples.
    let from = (1.0 - FINAL_WINDOW) * t_end;
    let in_window = forces.iter().filter(|f| f.t >= from - 1e-9).count().max(MIN_WINDOW_SAMPLES).min(forces.len());
    let window: Vec<(f64, f64)> = forces[forces.len() - in_window..].iter().map(|f| (f.t, f.fx)).collect();
    let trend = slope(&window);
    let peak_at_last_step = last.is_some_and(|f| f.t == a.t);
    DesignForce {
        method: "mask_reaction".into(),
        why: "method (a): the resultant of all ice stresses on the structure's outline (front, shoulders and \
              flanks, normal and shear), which the discrete momentum balance puts on the structure; method (b) \
              samples -sigma_xx on one cell column upstream of the face only"
            .into(),
        peak_newtons: a.value,
        peak_time_seconds: a.t,
        other_method: "face_line".into(),
        other_peak_newtons: b.value,
        other_peak_time_seconds: b.t,
        other_relative_difference: (b.value - a.value) / a.value,
        sign_convention: SIGN_CONVENTION.into(),
        final_newtons: fx_end,
        final_time_seconds: t_end,
        final_trend_newtons_per_second: trend,
        peak_at_last_step,
        still_rising: trend > 0.0 && fx_end >= NEAR_PEAK * a.value,
    }
}

/// Least-squares slope of y on x; NaN with fewer than three points.
fn slope(pts: &[(f64, f64)]) -> f64 {
    if pts.len() < 3 {
        return f64::NAN;
    }
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

#[cfg(test)]
mod tests {
    use super::*;

    fn history(fx: impl Fn(f64) -> f64, n: usize) -> Vec<ForceSample> {
        (1..=n)
            .map(|k| {
                let t = k as f64;
                ForceSample { t, fx: fx(t), fy: 0.0, fx_line: 0.8 * fx(t), fy_line: 0.0, max_stress: 0.0 }
            })
            .collect()
    }

    #[test]
    fn a_force_that_peaks_and_falls_is_bracketed() {
        let d = design_force(&history(|t| 1e6 * (-((t - 50.0) / 20.0).powi(2)).exp(), 100));
        assert_eq!(d.peak_time_seconds, 50.0);
        assert!(!d.peak_at_last_step && !d.still_rising && d.warning().is_none());
        assert!((d.other_relative_difference + 0.2).abs() < 1e-12);
    }

    #[test]
    fn a_monotone_rise_has_its_peak_at_the_last_step() {
        let d = design_force(&history(|t| 1e4 * t, 120));
        assert!(d.peak_at_last_step && d.still_rising, "{d:?}");
        assert!(d.warning().unwrap().contains("last step (t = 120 s)"));
    }

    /// The peak one step before the end, the force still trending up over the last 10 %: the
    /// last-step test alone would miss it.
    #[test]
    fn a_rise_with_a_dip_at_the_end_is_still_rising() {
        let d = design_force(&history(|t| if t == 100.0 { 0.98e6 } else { 1e4 * t }, 100));
        assert!(!d.peak_at_last_step, "{d:?}");
        assert!(d.still_rising && d.warning().unwrap().contains("still rises"), "{d:?}");
    }

    /// A late rise well below an earlier peak does not flag: it cannot be the maximum soon.
    #[test]
    fn a_late_rise_far_below_the_peak_is_not_flagged() {
        let d = design_force(&history(|t| if t == 20.0 { 2e6 } else { 1e4 * t }, 100));
        assert!(d.final_trend_newtons_per_second > 0.0 && !d.still_rising && d.warning().is_none());
    }
}
