//! Least-squares fits in log space of Eq. 4.4,
//! ln F = ln S_shape + a ln h + b ln(sin phi / sin 40 deg) + c V,
//! with one S per shape (Table 2) and common exponents (the paper: a = 1.67, b = 1.8, c = 1.07,
//! Eqs. 4.1-4.3; [`crate::paper`]), and the one-axis fits of Figs. 7-9 (one shape, one parameter varied, the
//! others at the base case). No constant is tuned: the numbers come from the runs.

use icepic_solver::scene::Shape;
use serde::{Deserialize, Serialize};

use super::plan::{Axis, Point};
use crate::paper::{self, eq44, phi_ratio, BASE_H, BASE_PHI, BASE_V};

/// The paper's exponent of an axis (Eqs. 4.1-4.3).
pub fn paper_exponent(axis: Axis) -> f64 {
    match axis {
        Axis::H => paper::H_EXPONENT,
        Axis::Phi => paper::PHI_EXPONENT,
        Axis::V => paper::V_COEFFICIENT,
    }
}

/// The regressor of an axis: ln h, ln(sin phi / sin 40), V.
pub fn regressor(axis: Axis, p: &Point) -> f64 {
    match axis {
        Axis::H => p.h.ln(),
        Axis::Phi => phi_ratio(p.phi).ln(),
        Axis::V => p.v,
    }
}

/// A fitted observation: the point, the force (MN), the fit's value and the relative residual
/// (F - fit) / fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Residual {
    pub point: Point,
    pub force_mn: f64,
    pub fitted_mn: f64,
    pub relative: f64,
}

/// The joint fit of Eq. 4.4.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointFit {
    /// S per shape present (MN), in [`Shape::ALL`] order.
    pub shape_coefficients: Vec<(Shape, f64)>,
    /// The exponent of each axis that varies in the data (a, b, c); axes without variation are
    /// absent.
    pub exponents: Vec<(Axis, f64)>,
    /// Root mean square of the log residuals, and the largest |relative residual|.
    pub rms_log_residual: f64,
    pub max_relative_residual: f64,
    pub observations: usize,
    pub residuals: Vec<Residual>,
}

impl JointFit {
    pub fn exponent(&self, axis: Axis) -> Option<f64> {
        self.exponents.iter().find(|(a, _)| *a == axis).map(|(_, x)| *x)
    }
    pub fn shape(&self, shape: Shape) -> Option<f64> {
        self.shape_coefficients.iter().find(|(s, _)| *s == shape).map(|(_, x)| *x)
    }
}

/// One-axis fit (Figs. 7-9): ln F = ln F0 + k x over one shape's points with the other
/// parameters at the base case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisFit {
    pub shape: Shape,
    pub axis: Axis,
    pub exponent: f64,
    pub points: usize,
    pub rms_log_residual: f64,
}

/// Fit Eq. 4.4 to (point, force in MN) pairs with positive, finite forces. `None` when there are
/// fewer observations than unknowns.
pub fn joint_fit(data: &[(Point, f64)]) -> Option<JointFit> {
    let data: Vec<(Point, f64)> = data.iter().copied().filter(|(_, f)| f.is_finite() && *f > 0.0).collect();
    let shapes: Vec<Shape> = Shape::ALL.iter().copied().filter(|s| data.iter().any(|(p, _)| p.shape == *s)).collect();
    let axes: Vec<Axis> = Axis::ALL
        .iter()
        .copied()
        .filter(|&a| {
            let x0 = data.first().map(|(p, _)| regressor(a, p));
            data.iter().any(|(p, _)| Some(regressor(a, p)) != x0)
        })
        .collect();
    let unknowns = shapes.len() + axes.len();
    if data.len() < unknowns || unknowns == 0 {
        return None;
    }
    let rows: Vec<Vec<f64>> = data
        .iter()
        .map(|(p, _)| {
            let mut r: Vec<f64> = shapes.iter().map(|s| f64::from(u8::from(*s == p.shape))).collect();
            r.extend(axes.iter().map(|&a| regressor(a, p)));
            r
        })
        .collect();
    let y: Vec<f64> = data.iter().map(|(_, f)| f.ln()).collect();
    let beta = least_squares(&rows, &y)?;
    let residuals: Vec<Residual> = data
        .iter()
        .zip(&rows)
        .map(|((p, f), r)| {
            let fitted = dot(r, &beta).exp();
            Residual { point: *p, force_mn: *f, fitted_mn: fitted, relative: (f - fitted) / fitted }
        })
        .collect();
    let rms = (rows.iter().zip(&y).map(|(r, y)| (y - dot(r, &beta)).powi(2)).sum::<f64>() / y.len() as f64).sqrt();
    Some(JointFit {
        shape_coefficients: shapes.iter().zip(&beta).map(|(s, b)| (*s, b.exp())).collect(),
        exponents: axes.iter().zip(&beta[shapes.len()..]).map(|(a, b)| (*a, *b)).collect(),
        rms_log_residual: rms,
        max_relative_residual: residuals.iter().map(|r| r.relative.abs()).fold(0.0, f64::max),
        observations: data.len(),
        residuals,
    })
}

/// S per shape with the exponents held at the paper's (1.67, 1.8, 1.07): the least-squares S in
/// log space, exp(mean of ln F - 1.67 ln h - 1.8 ln(sin phi/sin 40) - 1.07 V) over the shape's
/// runs. This is the S that Table 2 would hold if the paper's exponents were right for these
/// runs; comparing it with the paper isolates the level of the forces from their trends.
pub fn shape_coefficients_at_paper_exponents(data: &[(Point, f64)]) -> Vec<(Shape, f64)> {
    Shape::ALL
        .iter()
        .filter_map(|&shape| {
            let logs: Vec<f64> = data
                .iter()
                .filter(|(p, f)| p.shape == shape && f.is_finite() && *f > 0.0)
                .map(|(p, f)| (f / eq44(1.0, p.h, p.phi, p.v)).ln())
                .collect();
            (!logs.is_empty()).then(|| (shape, (logs.iter().sum::<f64>() / logs.len() as f64).exp()))
        })
        .collect()
}

/// The one-axis fits for every shape and axis with at least two values at base conditions of the
/// other axes.
pub fn axis_fits(data: &[(Point, f64)]) -> Vec<AxisFit> {
    let mut out = Vec::new();
    for shape in Shape::ALL {
        for axis in Axis::ALL {
            let on_axis = |p: &Point| {
                p.shape == shape
                    && (axis == Axis::H || p.h == BASE_H)
                    && (axis == Axis::Phi || p.phi == BASE_PHI)
                    && (axis == Axis::V || p.v == BASE_V)
            };
            let pts: Vec<(f64, f64)> = data
                .iter()
                .filter(|(p, f)| on_axis(p) && f.is_finite() && *f > 0.0)
                .map(|(p, f)| (regressor(axis, p), f.ln()))
                .collect();
            let mut xs: Vec<f64> = pts.iter().map(|(x, _)| *x).collect();
            xs.sort_by(f64::total_cmp);
            xs.dedup();
            if xs.len() < 2 {
                continue;
            }
            let rows: Vec<Vec<f64>> = pts.iter().map(|(x, _)| vec![1.0, *x]).collect();
            let y: Vec<f64> = pts.iter().map(|(_, y)| *y).collect();
            let Some(beta) = least_squares(&rows, &y) else { continue };
            let rms =
                (rows.iter().zip(&y).map(|(r, y)| (y - dot(r, &beta)).powi(2)).sum::<f64>() / y.len() as f64).sqrt();
            out.push(AxisFit { shape, axis, exponent: beta[1], points: pts.len(), rms_log_residual: rms });
        }
    }
    out
}

/// Power-law exponent k of F = c x^k by least squares in log space (x, F > 0).
pub fn power_exponent(xs: &[f64], fs: &[f64]) -> Option<f64> {
    let rows: Vec<Vec<f64>> = xs.iter().map(|x| vec![1.0, x.ln()]).collect();
    let y: Vec<f64> = fs.iter().map(|f| f.ln()).collect();
    least_squares(&rows, &y).map(|b| b[1])
}

/// Coefficient k of F = c exp(k x) by least squares in log space.
pub fn exp_coefficient(xs: &[f64], fs: &[f64]) -> Option<f64> {
    let rows: Vec<Vec<f64>> = xs.iter().map(|x| vec![1.0, *x]).collect();
    let y: Vec<f64> = fs.iter().map(|f| f.ln()).collect();
    least_squares(&rows, &y).map(|b| b[1])
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Least squares by the normal equations, solved by Gaussian elimination with partial
/// pivoting (at most eight unknowns here); `None` when they are singular or non-finite.
pub fn least_squares(rows: &[Vec<f64>], y: &[f64]) -> Option<Vec<f64>> {
    let n = rows.first()?.len();
    if rows.len() < n || y.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut a = vec![vec![0.0; n + 1]; n];
    for (r, yk) in rows.iter().zip(y) {
        for i in 0..n {
            for j in 0..n {
                a[i][j] += r[i] * r[j];
            }
            a[i][n] += r[i] * yk;
        }
    }
    let scale = (0..n).map(|i| a[i][i].abs()).fold(0.0, f64::max);
    for col in 0..n {
        let piv = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[piv][col].abs() <= 1e-12 * scale {
            return None;
        }
        a.swap(col, piv);
        // The pivot row, which the elimination of the other rows leaves unchanged.
        let pivot = a[col].clone();
        for (i, row) in a.iter_mut().enumerate() {
            if i != col {
                let f = row[col] / pivot[col];
                for (x, p) in row[col..=n].iter_mut().zip(&pivot[col..=n]) {
                    *x -= f * p;
                }
            }
        }
    }
    let x: Vec<f64> = (0..n).map(|i| a[i][n] / a[i][i]).collect();
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::table2_shape_coefficient;
    use crate::study::plan::{points, Design, StudySpec};

    /// Tolerance 1e-9: data made exactly by Eq. 4.4 must be fitted back to round-off.
    #[test]
    fn joint_fit_recovers_the_papers_constants_from_eq44_data() {
        for design in [Design::OneAtATime, Design::Full] {
            let spec = StudySpec { design, ..StudySpec::default() };
            let data: Vec<(Point, f64)> =
                points(&spec).iter().map(|p| (*p, eq44(table2_shape_coefficient(p.shape), p.h, p.phi, p.v))).collect();
            let fit = joint_fit(&data).unwrap();
            for s in Shape::ALL {
                assert!((fit.shape(s).unwrap() - table2_shape_coefficient(s)).abs() < 1e-9, "{s:?}");
            }
            for a in Axis::ALL {
                assert!((fit.exponent(a).unwrap() - paper_exponent(a)).abs() < 1e-9, "{a:?}");
            }
            assert!(fit.max_relative_residual < 1e-9);
            let circle: Vec<AxisFit> = axis_fits(&data).into_iter().filter(|f| f.shape == Shape::Circle).collect();
            assert_eq!(circle.len(), 3);
            for f in circle {
                assert!((f.exponent - paper_exponent(f.axis)).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn power_and_exponential_fits_are_exact_on_exact_data() {
        let xs = [1.0, 2.0, 3.0];
        let f: Vec<f64> = xs.iter().map(|x: &f64| 0.3 * x.powf(1.3)).collect();
        assert!((power_exponent(&xs, &f).unwrap() - 1.3).abs() < 1e-12);
        let f: Vec<f64> = xs.iter().map(|x: &f64| 0.3 * (0.7 * x).exp()).collect();
        assert!((exp_coefficient(&xs, &f).unwrap() - 0.7).abs() < 1e-12);
    }
}
