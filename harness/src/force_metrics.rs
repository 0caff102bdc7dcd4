//! The numbers taken from a force history, one definition each: the peak of Fx, the plateau
//! mean and the relative L2 error against a reference. Every check, the study, the Kulluk
//! validation, the work-precision benchmark, the goldens' table and the figures use these.
//!
//! Fx is the force along the drift by the mask reaction (method a, `solver/src/force.rs`), the
//! force the paper tabulates.

use icepic_solver::{ForceSample, Scene};

/// The peak of a force component: its largest sample and the time of that sample (the first,
/// if several are equal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// N.
    pub value: f64,
    /// s.
    pub t: f64,
}

/// The peak of `component` over a history: the largest sample, NaN (value and time) for an
/// empty history. A history with only negative values has a negative peak: no floor at zero.
pub fn peak_of(forces: &[ForceSample], component: impl Fn(&ForceSample) -> f64) -> Peak {
    let mut peak = Peak { value: f64::NAN, t: f64::NAN };
    for f in forces {
        let x = component(f);
        if peak.value.is_nan() || x > peak.value {
            peak = Peak { value: x, t: f.t };
        }
    }
    peak
}

/// The peak of Fx (mask reaction, method a): the maximum force of the paper's Table 1.
pub fn peak_fx(forces: &[ForceSample]) -> Peak {
    peak_of(forces, |f| f.fx)
}

/// The plateau mean of Fx: the mean over the samples with T/2 <= t <= T, T the end of the
/// scene's run ([`end_time`]), the second half of the run, where the force has passed its peak (the
/// paper: "the force peaks near 120 s and then drops slightly"). NaN when no sample falls there
/// (a run that stopped before T/2). Times are compared with 1e-9 s of slack for the round-off
/// of t = k dt.
pub fn plateau_mean_fx(forces: &[ForceSample], scene: &Scene) -> f64 {
    let end = end_time(scene);
    let xs: Vec<f64> = forces.iter().filter(|f| f.t >= 0.5 * end - 1e-9 && f.t <= end + 1e-9).map(|f| f.fx).collect();
    if xs.is_empty() {
        return f64::NAN;
    }
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// The time a scene's run ends (s): steps x dt with a fixed time step (the duration rounded to
/// whole steps), the duration itself with the adaptive one (`time.adaptive`), whose last step
/// ends on it.
pub fn end_time(scene: &Scene) -> f64 {
    if scene.time.adaptive {
        scene.time.duration
    } else {
        scene.steps() as f64 * scene.time.dt
    }
}

/// The reference's Fx at time t, linearly interpolated between its samples (exactly its sample
/// at one of its own sample times; a ramp from 0 at t = 0 before its first sample, as at t = 0
/// the ice has not yet been stopped; its last value after its last sample).
pub fn interpolate_fx(reference: &[ForceSample], t: f64) -> f64 {
    if reference.is_empty() {
        return f64::NAN;
    }
    let k = reference.partition_point(|f| f.t < t);
    if k == reference.len() {
        return reference[k - 1].fx;
    }
    let b = &reference[k];
    if b.t == t {
        return b.fx;
    }
    if k == 0 {
        return if b.t <= 0.0 { b.fx } else { b.fx * (t / b.t).max(0.0) };
    }
    let a = &reference[k - 1];
    let w = (t - a.t) / (b.t - a.t);
    a.fx + w * (b.fx - a.fx)
}

/// The relative L2 error of a history's Fx against a reference,
/// sqrt(sum (Fx(t) - Fx_ref(t))^2 / sum Fx_ref(t)^2) over the history's sample times, the
/// reference interpolated to them ([`interpolate_fx`]), so that histories of different time steps
/// compare. NaN when either history is empty or the history stops before the reference's last
/// sample (a run that stopped early has no error over the run).
pub fn l2_relative_error(history: &[ForceSample], reference: &[ForceSample]) -> f64 {
    let (Some(last), Some(ref_last)) = (history.last(), reference.last()) else { return f64::NAN };
    if last.t < ref_last.t - 1e-9 {
        return f64::NAN;
    }
    let (mut num, mut den) = (0.0, 0.0);
    for f in history {
        let r = interpolate_fx(reference, f.t);
        num += (f.fx - r).powi(2);
        den += r * r;
    }
    (num / den).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn history(fx: &[f64], dt: f64) -> Vec<ForceSample> {
        fx.iter().enumerate().map(|(k, &fx)| ForceSample { t: (k + 1) as f64 * dt, fx, ..Default::default() }).collect()
    }

    #[test]
    fn peak_is_the_first_largest_sample_with_no_floor_at_zero() {
        let p = peak_fx(&history(&[1.0, 3.0, 2.0, 3.0], 1.0));
        assert_eq!((p.value, p.t), (3.0, 2.0));
        let p = peak_fx(&history(&[-2.0, -1.0], 1.0));
        assert_eq!((p.value, p.t), (-1.0, 2.0));
        assert!(peak_fx(&[]).value.is_nan());
    }

    #[test]
    fn plateau_is_the_mean_over_the_second_half_of_the_run() {
        let scene = Scene::default().with_override("time.duration=4").unwrap();
        assert_eq!(plateau_mean_fx(&history(&[1.0, 2.0, 4.0, 6.0], 1.0), &scene), 4.0, "t = 2, 3, 4");
        assert!(plateau_mean_fx(&history(&[1.0], 1.0), &scene).is_nan(), "stopped before T/2");
    }

    #[test]
    fn l2_error_on_a_common_time_axis_uses_the_reference_samples_exactly() {
        let reference = history(&[0.1, 0.7, 1.3], 1.0);
        assert_eq!(l2_relative_error(&reference, &reference), 0.0);
        let truncated = history(&[0.1, 0.7], 1.0);
        assert!(l2_relative_error(&truncated, &reference).is_nan());
    }

    fn samples(dt: f64, steps: usize, f: impl Fn(f64) -> f64) -> Vec<ForceSample> {
        (1..=steps).map(|k| ForceSample { t: k as f64 * dt, fx: f(k as f64 * dt), ..Default::default() }).collect()
    }

    #[test]
    fn l2_error_is_zero_against_itself_and_the_scale_error_for_a_scaled_history() {
        let reference = samples(0.5, 40, |t| 1e5 * t);
        assert_eq!(l2_relative_error(&reference, &reference), 0.0);
        let scaled = samples(0.5, 40, |t| 1.02e5 * t);
        assert!((l2_relative_error(&scaled, &reference) - 0.02).abs() < 1e-12);
    }

    #[test]
    fn l2_error_interpolates_the_reference_to_a_coarser_time_step() {
        // A linear history sampled at dt = 2 against the same line sampled at dt = 0.5: no error.
        let reference = samples(0.5, 40, |t| 3e4 * t + 1e4);
        let coarse = samples(2.0, 10, |t| 3e4 * t + 1e4);
        assert!(l2_relative_error(&coarse, &reference) < 1e-14);
    }
}
