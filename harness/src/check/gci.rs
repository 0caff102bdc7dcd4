//! Richardson extrapolation and the Grid Convergence Index of Celik et al. (2008), "Procedure
//! for estimation and reporting of uncertainty due to discretization in CFD applications",
//! J. Fluids Eng. 130, 078001.
//!
//! Three solutions f1, f2, f3 on steps h1 < h2 < h3 (fine to coarse), r21 = h2/h1, r32 = h3/h2,
//! e21 = f2 - f1, e32 = f3 - f2, s = sign(e32/e21). The observed order solves
//! p = |ln|e32/e21| + q(p)| / ln r21, q(p) = ln((r21^p - s)/(r32^p - s)), by fixed-point
//! iteration (q = 0 for constant r). Then f_ext = (r21^p f1 - f2)/(r21^p - 1),
//! e_a21 = |(f1 - f2)/f1|, e_ext21 = |(f_ext - f1)/f_ext|, GCI_fine = 1.25 e_a21/(r21^p - 1) and
//! GCI_32 = 1.25 e_a32/(r32^p - 1); the solutions are in the asymptotic range when
//! GCI_32 / (r21^p GCI_21) is close to 1.
//!
//! The uncertainty a claim bounds ([`Gci::uncertainty`]) depends on how the solutions converge.
//! Monotone: GCI_fine. Oscillatory (the differences change sign): the observed order of the
//! formula above is then no order of convergence (with |e21| close to |e32| it tends to 0 and
//! the GCI grows without bound however close the three solutions are), so the uncertainty is
//! taken from the range of the three, as Stern, Wilson, Coleman & Paterson (2001, "Comprehensive
//! approach to verification and validation of CFD simulations", J. Fluids Eng. 123, 793) do for
//! oscillatory convergence (their U = (max - min) / 2), here with Celik's safety factor on the
//! whole range: 1.25 (max - min) / |f1|, 2.5 times theirs. Divergent (the differences do not
//! shrink): no estimate; the formula's GCI_fine is reported, and a claim must fail whatever
//! its size.

use serde::{Deserialize, Serialize};

/// How the three solutions approach each other (the convergence ratio R = e21/e32).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Convergence {
    /// 0 < R < 1: monotone convergence (Richardson extrapolation applies).
    Monotone,
    /// R < 0: the differences change sign (Celik: oscillatory when e32/e21 < 0).
    Oscillatory,
    /// R >= 1: the differences do not shrink with refinement.
    Divergent,
    /// e21 = e32 = 0: the three solutions coincide.
    Exact,
}

impl Convergence {
    pub fn name(self) -> &'static str {
        match self {
            Convergence::Monotone => "monotone",
            Convergence::Oscillatory => "oscillatory",
            Convergence::Divergent => "divergent",
            Convergence::Exact => "exact",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gci {
    pub r21: f64,
    pub r32: f64,
    pub e21: f64,
    pub e32: f64,
    /// Convergence ratio e21 / e32.
    pub ratio: f64,
    pub convergence: Convergence,
    /// Observed order p (NaN when it cannot be formed).
    pub order: f64,
    /// Richardson-extrapolated value f_ext^21.
    pub extrapolated: f64,
    /// e_a^21 = |(f1 - f2)/f1|.
    pub approx_rel_error: f64,
    /// e_ext^21 = |(f_ext - f1)/f_ext|.
    pub extrapolated_rel_error: f64,
    /// GCI_fine^21 = 1.25 e_a21 / (r21^p - 1).
    pub gci_fine: f64,
    /// GCI^32 = 1.25 e_a32 / (r32^p - 1).
    pub gci_coarse: f64,
    /// GCI_32 / (r21^p GCI_21): close to 1 in the asymptotic range.
    pub asymptotic_ratio: f64,
    /// Fixed-point iterations used for p.
    pub iterations: u32,
    /// 1.25 (max - min) / |f1| over the three solutions: the uncertainty of oscillatory
    /// convergence (module docs).
    pub oscillation: f64,
}

impl Gci {
    /// The discretisation uncertainty of the finest solution (relative) by the rule of the
    /// module docs: GCI_fine if monotone, [`Gci::oscillation`] if oscillatory, 0 if exact. If
    /// divergent it is the formula's GCI_fine, which estimates nothing: a claim must also
    /// require `convergence != Divergent`.
    pub fn uncertainty(&self) -> f64 {
        match self.convergence {
            Convergence::Monotone | Convergence::Divergent => self.gci_fine,
            Convergence::Oscillatory => self.oscillation,
            Convergence::Exact => 0.0,
        }
    }

    /// How [`Gci::uncertainty`] was formed, for reports.
    pub fn uncertainty_rule(&self) -> &'static str {
        match self.convergence {
            Convergence::Monotone => "GCI_fine",
            Convergence::Oscillatory => "1.25 x range / |f_fine| (oscillatory)",
            Convergence::Exact => "0 (the three solutions coincide)",
            Convergence::Divergent => "GCI_fine (divergent: no estimate)",
        }
    }
}

/// Safety factor of Celik et al. for three grids.
pub const SAFETY_FACTOR: f64 = 1.25;

/// The GCI of three solutions `f` on steps `h`, both ordered fine to coarse (`h[0] < h[1] < h[2]`).
pub fn gci(h: [f64; 3], f: [f64; 3]) -> Gci {
    let (r21, r32) = (h[1] / h[0], h[2] / h[1]);
    let (e21, e32) = (f[1] - f[0], f[2] - f[1]);
    let ratio = e21 / e32;
    let convergence = if e21 == 0.0 && e32 == 0.0 {
        Convergence::Exact
    } else if ratio < 0.0 {
        Convergence::Oscillatory
    } else if ratio >= 1.0 || !ratio.is_finite() {
        Convergence::Divergent
    } else {
        Convergence::Monotone
    };
    let s = (e32 / e21).signum();
    let base = (e32 / e21).abs().ln();
    let mut p = (base / r21.ln()).abs();
    let mut iterations = 0;
    if (r21 - r32).abs() > 1e-12 * r21 {
        for _ in 0..200 {
            iterations += 1;
            let q = ((r21.powf(p) - s) / (r32.powf(p) - s)).ln();
            let next = ((base + q) / r21.ln()).abs();
            let done = (next - p).abs() <= 1e-14 * p.abs().max(1.0);
            p = next;
            if done || !p.is_finite() {
                break;
            }
        }
    }
    let order = if p.is_finite() && e21 != 0.0 { p } else { f64::NAN };
    let rp21 = r21.powf(order);
    let rp32 = r32.powf(order);
    let extrapolated = (rp21 * f[0] - f[1]) / (rp21 - 1.0);
    let approx_rel_error = ((f[0] - f[1]) / f[0]).abs();
    let ea32 = ((f[1] - f[2]) / f[1]).abs();
    let gci_fine = SAFETY_FACTOR * approx_rel_error / (rp21 - 1.0);
    let gci_coarse = SAFETY_FACTOR * ea32 / (rp32 - 1.0);
    let range = f.iter().copied().fold(f64::MIN, f64::max) - f.iter().copied().fold(f64::MAX, f64::min);
    Gci {
        r21,
        r32,
        e21,
        e32,
        ratio,
        convergence,
        order,
        extrapolated,
        approx_rel_error,
        extrapolated_rel_error: ((extrapolated - f[0]) / extrapolated).abs(),
        gci_fine,
        gci_coarse,
        asymptotic_ratio: gci_coarse / (rp21 * gci_fine),
        iterations,
        oscillation: SAFETY_FACTOR * range / f[0].abs(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Celik et al. (2008) Table 1, column phi = 1: a 2-D case with N = 18000, 8000, 4500
    /// cells, h = N^(-1/2), f = 6.063, 5.972, 5.863. The paper prints p = 1.53 (1.53397
    /// unrounded), f_ext = 6.1685, e_a = 1.5 %, e_ext = 1.7 %, GCI_fine = 2.2 %. A GCI of
    /// 2.18 % is the one with p rounded to 1.53 (1.25 e_a / (1.5^1.53 - 1) = 2.183 %); with the
    /// unrounded p it is 2.175 %, which also prints as 2.2 %. Tolerances: half a unit in the last
    /// printed place.
    #[test]
    fn gci_matches_celik_worked_example() {
        let h = [18000f64.powf(-0.5), 8000f64.powf(-0.5), 4500f64.powf(-0.5)];
        let g = gci(h, [6.063, 5.972, 5.863]);
        assert_relative_eq!(g.r21, 1.5, max_relative = 1e-12);
        assert_relative_eq!(g.r32, 4.0 / 3.0, max_relative = 1e-12);
        assert_eq!(g.convergence, Convergence::Monotone);
        assert!((g.order - 1.53397).abs() <= 0.5e-5, "p = {}", g.order);
        assert!((g.extrapolated - 6.1685).abs() <= 0.5e-4, "f_ext = {}", g.extrapolated);
        assert!((g.approx_rel_error - 0.0150).abs() <= 0.5e-4, "e_a = {}", g.approx_rel_error);
        assert!((g.extrapolated_rel_error - 0.017).abs() <= 0.5e-3, "e_ext = {}", g.extrapolated_rel_error);
        assert!((g.gci_fine - 0.022).abs() <= 0.5e-3, "GCI = {}", g.gci_fine);
        let with_printed_p = SAFETY_FACTOR * g.approx_rel_error / (g.r21.powf(1.53) - 1.0);
        assert!((with_printed_p - 0.0218).abs() <= 0.5e-4, "GCI with p = 1.53: {with_printed_p}");
    }

    /// With constant r and f = f0 + C h^2 the order is exactly 2 and the extrapolation exact;
    /// the asymptotic ratio GCI_32/(r^p GCI_21) is then f1/f2 (each e_a is relative to its own
    /// finer solution), which tends to 1 as h -> 0.
    #[test]
    fn gci_recovers_second_order_exactly() {
        let f = |h: f64| 1.0 + 0.3 * h * h;
        let h = [0.25, 0.5, 1.0];
        let g = gci(h, [f(h[0]), f(h[1]), f(h[2])]);
        assert_relative_eq!(g.order, 2.0, max_relative = 1e-10);
        assert_relative_eq!(g.extrapolated, 1.0, max_relative = 1e-12);
        assert_relative_eq!(g.asymptotic_ratio, f(h[0]) / f(h[1]), max_relative = 1e-10);
        assert_eq!(g.iterations, 0, "no iteration for constant r");
    }

    /// Three solutions within 0.7 % whose differences change sign with near-equal size (the
    /// thick jam's 1.023, 1.030, 1.024 MN): the formula's order is 0.2 and its GCI_fine 6 %,
    /// the range rule 0.86 %. A divergent sequence can have a small GCI_fine: only its class
    /// says that it estimates nothing.
    #[test]
    fn oscillatory_uncertainty_is_the_range_and_divergent_has_none() {
        let g = gci([5.0, 10.0, 20.0], [1.023, 1.030, 1.024]);
        assert_eq!(g.convergence, Convergence::Oscillatory);
        assert!(g.gci_fine > 0.05, "the formula's GCI_fine {}", g.gci_fine);
        assert_relative_eq!(g.uncertainty(), 1.25 * 0.007 / 1.023, max_relative = 1e-12);
        // Differences growing under refinement: the formula alone would give GCI_fine 2.5 %.
        let d = gci([1.0, 2.0, 4.0], [1.0, 1.1, 1.12]);
        assert_eq!(d.convergence, Convergence::Divergent);
        assert!(d.uncertainty() < 0.05, "small, yet no estimate: {}", d.uncertainty());
        assert_eq!(gci([1.0, 2.0, 4.0], [2.0, 2.0, 2.0]).uncertainty(), 0.0);
    }

    #[test]
    fn gci_classifies_oscillation_and_divergence() {
        assert_eq!(gci([1.0, 2.0, 4.0], [1.0, 1.1, 1.0]).convergence, Convergence::Oscillatory);
        assert_eq!(gci([1.0, 2.0, 4.0], [1.0, 1.2, 1.3]).convergence, Convergence::Divergent);
        assert_eq!(gci([1.0, 2.0, 4.0], [2.0, 2.0, 2.0]).convergence, Convergence::Exact);
    }
}
