//! Ice pressure, Eq. 2.5: p = P* h exp(-K (1 - A)), a vertically integrated mean normal
//! stress (N/m), compressive positive. Zero where there is no ice.

use crate::particle_to_grid::IceFields;
use crate::scene::Rheology;

pub fn pressure(r: &Rheology, fields: &IceFields, out: &mut [f64]) {
    let (p_star, k) = (r.p_star, r.k);
    for (c, p) in out.iter_mut().enumerate() {
        let (a, h) = (fields.concentration[c], fields.thickness[c]);
        *p = if a > 0.0 { p_star * h * (-k * (1.0 - a)).exp() } else { 0.0 };
    }
}

/// The splitting-error estimate of a step (dimensionless): the pressure-weighted mean of
/// |ln(p_after / p_before)| over the cells that carry at least a tenth of the largest pressure
/// before the step (and still carry some after it). The momentum solve holds the pressure fixed
/// over the step while the advection changes it (section 2.3 splits transport from momentum);
/// this is the relative change it holds fixed, so the stress error of the split is of this
/// order (the plastic-wave limit of such splittings: Williams, Tremblay & Lemieux, J. Comput.
/// Phys. 2017). On the loaded base case it grows linearly with dt at a rate set by the fronts,
/// so as 1/dx (measured rates: the book's Convergence page). Weak cells (below a tenth) are left out
/// because the relative change of a near-zero pressure says nothing about the force. 0 when
/// no cell carries pressure before the step.
pub fn relative_change(before: &[f64], after: &[f64]) -> f64 {
    let largest = before.iter().copied().fold(0.0, f64::max);
    let (mut weight, mut sum) = (0.0, 0.0);
    for (&a, &b) in before.iter().zip(after) {
        if a > 0.0 && a >= 0.1 * largest && b > 0.0 {
            weight += a;
            sum += a * (b / a).ln().abs();
        }
    }
    if weight > 0.0 {
        sum / weight
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::relative_change;

    #[test]
    fn the_change_is_the_pressure_weighted_mean_log_ratio_over_the_loaded_cells() {
        // Cells 0 and 1 are loaded (>= a tenth of 1000); cell 2 is below a tenth and left out,
        // however much it changes; cell 3 empties and is left out.
        let before = [1000.0, 500.0, 50.0, 400.0];
        let after = [2000.0, 250.0, 5000.0, 0.0];
        let expected = (1000.0 * 2f64.ln() + 500.0 * 2f64.ln()) / 1500.0;
        assert!((relative_change(&before, &after) - expected).abs() < 1e-15);
        assert_eq!(relative_change(&before, &before), 0.0);
        assert_eq!(relative_change(&[0.0; 3], &[1.0; 3]), 0.0);
    }
}
