//! Claims about the viscous-plastic Mohr-Coulomb law (Eq. 2.4-2.7).

use icepic_solver::rheology::MohrCoulomb;
use icepic_solver::scene::Rheology;
use icepic_solver::strain::Gradients;
use proptest::prelude::*;

proptest! {
    /// A cell deforming faster than the threshold has principal stresses in the passive ratio
    /// (1 + sin phi)/(1 - sin phi), for any strain-rate state without cross derivatives. The
    /// tolerance is round-off of a few operations on O(p) numbers.
    #[test]
    fn plastic_cell_principal_stresses_stand_in_the_passive_ratio(
        phi in 5.0f64..85.0, ux in -1e-2f64..1e-2, uy in -1e-2f64..1e-2, vx in -1e-2f64..1e-2, vy in -1e-2f64..1e-2, p in 1.0f64..1e5,
    ) {
        let r = Rheology { friction_angle_deg: phi, ..Rheology::default() };
        let mc = MohrCoulomb::new(&r, 0.0);
        let g = Gradients { ux, uy, vx, vy, hu: 0.0, hv: 0.0 };
        prop_assume!(g.delta() > 1e-8);
        let s = mc.stress(p, mc.eta(p, g.delta()), &g);
        let (big, small) = s.principal();
        let sin = phi.to_radians().sin();
        let kp = (1.0 + sin) / (1.0 - sin);
        prop_assert!((small / big - kp).abs() <= 1e-9 * kp, "ratio {} vs {}", small / big, kp);
        prop_assert!(big < 0.0, "both principal stresses compressive");
    }
}

#[test]
fn tension_cut_off_sets_the_largest_principal_stress_to_zero_when_eta_is_lagged() {
    let mc = MohrCoulomb::new(&Rheology::default(), 0.0);
    let g = Gradients { ux: 1e-3, ..Default::default() };
    // A viscosity ten times the plastic one would give -p + eta Delta > 0.
    let p = 1000.0;
    let s = mc.stress(p, 10.0 * mc.eta(p, g.delta()), &g);
    let (big, _) = s.principal();
    assert!(big.abs() < 1e-9 * p, "largest principal stress {big}");
    let off = MohrCoulomb { tension_cutoff: false, ..mc };
    assert!(off.stress(p, 10.0 * mc.eta(p, g.delta()), &g).principal().0 > 0.0);
}

#[test]
fn viscosity_is_capped_by_the_threshold_rate() {
    let r = Rheology { e0: 1e-20, ..Rheology::default() };
    let mc = MohrCoulomb::new(&r, 1e-12);
    assert_eq!(mc.delta_floor, 1e-12);
    assert_eq!(mc.eta(100.0, 0.0), 100.0 * r.sin_phi() / 1e-12);
    assert_eq!(mc.eta(100.0, 1e-3), 100.0 * r.sin_phi() / 1e-3);
}

/// A cell is plastic when Delta exceeds the floor max(e0, delta_min) times the margin, and only
/// then (the stress-ratio check classifies cells by it). Delta one part in 1e9 either side of
/// the bound decides it; the floor is delta_min = 1e-10 here, above e0 = 1e-20.
#[test]
fn a_cell_is_plastic_exactly_when_delta_exceeds_the_floor_times_the_margin() {
    let mc = MohrCoulomb::new(&Rheology::default(), 1e-10);
    assert_eq!(mc.delta_floor, 1e-10);
    let margin = 10.0;
    let bound = margin * mc.delta_floor;
    assert!(mc.is_plastic(bound * (1.0 + 1e-9), margin));
    assert!(!mc.is_plastic(bound, margin), "at the bound the cell is not plastic");
    assert!(!mc.is_plastic(bound * (1.0 - 1e-9), margin));
    assert!(mc.is_plastic(1e-3, margin) && !mc.is_plastic(0.0, margin));
}
