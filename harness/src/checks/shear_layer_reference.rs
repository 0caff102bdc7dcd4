//! The plane shear layer of the floe-length law in closed form up to one eigenvalue, computed
//! independently of the solver (no grid, no Newton, no linear algebra of the solver's).
//!
//! A layer 0 <= y <= H sheared by its walls, u(0) = U, u(H) = 0, v = 0, with a pressure
//! p(y) = p0 (1 + y / y_p) fixed, no inertia and no drag. The law of
//! [`icepic_solver::momentum::floe_length`] in one dimension minimises
//!   int_0^H p s [u'^2 / (2 g) + g / 2 + l^2 g'^2 / (2 g)] dy,
//! with g'(0) = g'(H) = 0 (the zero-flux condition at the walls). Stationarity in u makes the
//! shear stress T s = p s u' / g constant (the force the layer transmits per unit length, in
//! units of s); stationarity in g, with g = C phi^2, turns the Riccati equation for g'/g into
//! the linear Sturm-Liouville problem
//!   (p phi')' = (p - T^2 / p) phi / (4 l^2),   phi'(0) = phi'(H) = 0,
//! whose ground state (phi > 0) gives T^2 as its lowest eigenvalue. The velocity fixes C:
//! int T C phi^2 / (p s) dy = U. Then u' = -T g / (p s), and the band width (the width a uniform
//! band at the peak rate would need to carry U) is W = U / max |u'| = int phi^2/p / max phi^2/p.
//! With l -> 0 the local law yields only at the weakest point, y = 0: T -> p0 and W -> 0.
//!
//! Solved by shooting from y = 0 (phi = 1, phi' = 0) with classical fourth-order Runge-Kutta on
//! a fine uniform mesh, the eigenvalue bracketed where phi'(H) first changes sign as T grows
//! (Sturm's oscillation theorem: the ground state is the first) and found by bisection.

/// The layer's data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layer {
    /// Width H (m).
    pub width: f64,
    /// Wall speed U (m/s).
    pub speed: f64,
    /// Pressure at y = 0 (N/m) and the length over which it doubles, y_p (m).
    pub p0: f64,
    pub p_length: f64,
    /// Floe length l (m).
    pub length: f64,
}

/// The reference answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution {
    /// Shear stress over the local law's weakest-point value, T / p0.
    pub force_ratio: f64,
    /// Band width W (m).
    pub band_width: f64,
}

/// Runge-Kutta steps over the width.
const STEPS: usize = 20_000;

impl Layer {
    fn p(&self, y: f64) -> f64 {
        self.p0 * (1.0 + y / self.p_length)
    }

    /// Shoot with shear T: (phi(H), phi'(H), int phi^2/p, max phi^2/p, whether phi stayed > 0).
    fn shoot(&self, t: f64) -> (f64, f64, f64, f64, bool) {
        let h = self.width / STEPS as f64;
        let k = 1.0 / (4.0 * self.length * self.length);
        // State (phi, q = p phi'): phi' = q / p, q' = (p - T^2/p) phi k.
        let rhs = |y: f64, phi: f64, q: f64| {
            let p = self.p(y);
            (q / p, (p - t * t / p) * phi * k)
        };
        let (mut phi, mut q, mut y) = (1.0, 0.0, 0.0);
        let weight = |y: f64, phi: f64| phi * phi / self.p(y);
        let (mut integral, mut peak, mut positive) = (0.0, weight(0.0, 1.0), true);
        for _ in 0..STEPS {
            let w0 = weight(y, phi);
            let (a1, b1) = rhs(y, phi, q);
            let (a2, b2) = rhs(y + h / 2.0, phi + h / 2.0 * a1, q + h / 2.0 * b1);
            let (a3, b3) = rhs(y + h / 2.0, phi + h / 2.0 * a2, q + h / 2.0 * b2);
            let (a4, b4) = rhs(y + h, phi + h * a3, q + h * b3);
            phi += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            q += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
            y += h;
            let w1 = weight(y, phi);
            // Trapezoidal rule: second order, 2e4 steps put its error far below the grids'.
            integral += 0.5 * h * (w0 + w1);
            peak = peak.max(w1);
            positive &= phi > 0.0;
        }
        (phi, q / self.p(self.width), integral, peak, positive)
    }

    /// The ground state: T from the first sign change of phi'(H), then W.
    pub fn solve(&self) -> Solution {
        let slope = |t: f64| self.shoot(t).1;
        // phi'(H) > 0 below the ground state's T (p - T^2/p > 0 near y = 0 pushes phi up).
        let (mut lo, mut hi) = (0.0, self.p0);
        let step = 1e-3 * self.p0;
        while slope(hi) > 0.0 {
            lo = hi;
            hi += step;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if slope(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo <= 1e-14 * hi {
                break;
            }
        }
        let t = 0.5 * (lo + hi);
        let (_, _, integral, peak, positive) = self.shoot(t);
        assert!(positive, "the shooting found an excited state (phi changed sign)");
        Solution { force_ratio: t / self.p0, band_width: integral / peak }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layer(length: f64) -> Layer {
        Layer { width: 100.0, speed: 0.5, p0: 1e4, p_length: 50.0, length }
    }

    /// A uniform pressure has the uniform deformation as its solution: phi constant, T = p,
    /// W = H (the eigenvalue problem's ground state is the constant). Tolerance: the bracket's
    /// bisection to 1e-14 and the trapezoidal rule on a constant (exact).
    #[test]
    fn a_uniform_layer_deforms_uniformly() {
        let mut l = layer(10.0);
        l.p_length = f64::INFINITY;
        let s = l.solve();
        assert!((s.force_ratio - 1.0).abs() < 1e-9, "T / p0 = {}", s.force_ratio);
        assert!((s.band_width - 100.0).abs() < 1e-6, "W = {}", s.band_width);
    }

    /// The band narrows with the length and the force tends to the local law's p0 as l -> 0;
    /// both grow with l (the layer's longer length scale costs more to shear).
    #[test]
    fn the_band_width_and_force_grow_with_the_length() {
        let (a, b, c) = (layer(2.0).solve(), layer(5.0).solve(), layer(10.0).solve());
        assert!(a.band_width < b.band_width && b.band_width < c.band_width, "{a:?} {b:?} {c:?}");
        assert!(1.0 < a.force_ratio && a.force_ratio < b.force_ratio && b.force_ratio < c.force_ratio);
    }
}
