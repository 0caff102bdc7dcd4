//! Claims about the momentum advection stage (`solver/src/momentum_advection.rs`): the terms
//! of App. B in semi-Lagrangian form, and the force of the momentum the particles carry
//! (`solver.momentum_transport = "particles"`).

use icepic_solver::grid::Grid;
use icepic_solver::momentum::NodeData;
use icepic_solver::momentum_advection::{Carried, MomentumAdvection};
use icepic_solver::particle_to_grid::IceFields;
use icepic_solver::Transport;

fn nodes(g: &Grid) -> NodeData {
    let mut nd = NodeData::new(g, &vec![false; g.nodes()]);
    nd.mass.iter_mut().enumerate().for_each(|(n, m)| *m = 45.5 + 10.0 * (n % 7) as f64);
    nd
}

/// The node's Lagrangian old velocity u^n - adv dt / M is u^n interpolated at the departure
/// point: a convex combination of node values, so it lies within [min u^n, max u^n] however
/// rough the field and however large the Courant number (here up to 3 |u| dt / dx = 15).
/// This is what makes the term stable. Tolerance: round-off of values of size 5 m/s.
#[test]
fn the_departure_value_stays_within_the_range_of_the_velocities() {
    let g = Grid::new(20, 12, 10.0);
    let nd = nodes(&g);
    // A deterministic rough field: a checkerboard on a shear, speeds up to 5 m/s.
    let (u, v): (Vec<f64>, Vec<f64>) = (0..g.nodes())
        .map(|n| {
            let (i, j) = g.node_ij(n);
            let sign = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
            (-2.0 + 3.0 * sign + 0.1 * j as f64, 1.5 * sign - 0.05 * i as f64)
        })
        .unzip();
    let dt = 10.0;
    let mut adv = MomentumAdvection::zeros(g.nodes());
    adv.semi_lagrangian(&g, &nd, (&u, &v), dt);
    let range = |f: &[f64]| f.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| (lo.min(x), hi.max(x)));
    let ((ulo, uhi), (vlo, vhi)) = (range(&u), range(&v));
    for n in 0..g.nodes() {
        let ud = u[n] - adv.adv_u[n] * dt / nd.mass[n];
        let vd = v[n] - adv.adv_v[n] * dt / nd.mass[n];
        assert!(ud >= ulo - 1e-12 && ud <= uhi + 1e-12, "node {n}: departure u {ud}");
        assert!(vd >= vlo - 1e-12 && vd <= vhi + 1e-12, "node {n}: departure v {vd}");
    }
}

/// For the linear field u = s x, v = 0 (bilinear interpolation is exact), the midpoint trace
/// gives the departure point x (1 - s dt (1 - s dt / 2)), so adv / M = s^2 x (1 - s dt / 2):
/// u u_x = s^2 x to first order in s dt. Checked to round-off at every node whose departure
/// point is inside the domain (all of them: the flow is toward +x, the trace toward x = 0).
#[test]
fn the_term_is_u_grad_u_to_first_order_in_dt() {
    let g = Grid::new(20, 4, 10.0);
    let nd = nodes(&g);
    let s = 0.01;
    let u: Vec<f64> = (0..g.nodes()).map(|n| s * g.node_xy(g.node_ij(n).0, 0).0).collect();
    let v = vec![0.0; g.nodes()];
    for dt in [1.0, 0.1] {
        let mut adv = MomentumAdvection::zeros(g.nodes());
        adv.semi_lagrangian(&g, &nd, (&u, &v), dt);
        for n in 0..g.nodes() {
            let x = g.node_xy(g.node_ij(n).0, 0).0;
            let expected = s * s * x * (1.0 - 0.5 * s * dt);
            let got = adv.adv_u[n] / nd.mass[n];
            assert!((got - expected).abs() <= 1e-12 * (s * s * x).max(1e-12), "x = {x}: {got} vs {expected}");
            assert_eq!(adv.adv_v[n], 0.0);
        }
    }
}

/// Fixed components get no advection force (they are not solved for).
#[test]
fn fixed_nodes_get_no_advection() {
    let g = Grid::new(6, 6, 10.0);
    let mut mask = vec![false; g.nodes()];
    mask[g.node(3, 3)] = true;
    let mut nd = NodeData::new(&g, &mask);
    nd.mass.iter_mut().for_each(|m| *m = 100.0);
    let u: Vec<f64> = (0..g.nodes()).map(|n| 0.1 * (n % 5) as f64 - 0.5).collect();
    let v: Vec<f64> = (0..g.nodes()).map(|n| 0.07 * (n % 3) as f64).collect();
    let mut adv = MomentumAdvection::zeros(g.nodes());
    adv.semi_lagrangian(&g, &nd, (&u, &v), 1.0);
    for n in 0..g.nodes() {
        if nd.fixed_u[n] {
            assert_eq!(adv.adv_u[n], 0.0);
        }
        if nd.fixed_v[n] {
            assert_eq!(adv.adv_v[n], 0.0);
        }
    }
    assert!(adv.adv_u.iter().any(|&a| a != 0.0));
}

/// The same in both components: for u = s x, v = s y (a diverging flow, bilinear
/// interpolation still exact) each component's trace is that of the one-dimensional field,
/// adv_u / M = s^2 x (1 - s dt / 2) and adv_v / M = s^2 y (1 - s dt / 2), at steps of 1 and
/// 0.1 s (so that a dt that multiplies where it should divide shows); v is fixed at the side
/// walls.
#[test]
fn the_term_is_u_grad_u_in_both_components_of_a_diverging_flow() {
    let g = Grid::new(12, 10, 10.0);
    let nd = nodes(&g);
    let s = 0.01;
    let xy = |n: usize| {
        let (i, j) = g.node_ij(n);
        g.node_xy(i, j)
    };
    let u: Vec<f64> = (0..g.nodes()).map(|n| s * xy(n).0).collect();
    let v: Vec<f64> = (0..g.nodes()).map(|n| s * xy(n).1).collect();
    for dt in [1.0, 0.1] {
        let mut adv = MomentumAdvection::zeros(g.nodes());
        adv.semi_lagrangian(&g, &nd, (&u, &v), dt);
        for n in 0..g.nodes() {
            let (x, y) = xy(n);
            let shrink = 1.0 - 0.5 * s * dt;
            // The side walls fix v (full slip): no advection force there.
            let (eu, ev) = (s * s * x * shrink, if nd.fixed_v[n] { 0.0 } else { s * s * y * shrink });
            let (gu, gv) = (adv.adv_u[n] / nd.mass[n], adv.adv_v[n] / nd.mass[n]);
            assert!((gu - eu).abs() <= 1e-12 * (s * s * x).max(1e-12), "u at ({x}, {y}), dt {dt}: {gu} vs {eu}");
            assert!((gv - ev).abs() <= 1e-12 * (s * s * y).max(1e-12), "v at ({x}, {y}), dt {dt}: {gv} vs {ev}");
        }
    }
}

/// The carried form (`Transport::Particles`) on a 6 x 4 grid of 10 m cells: ice in the first
/// three columns of cells (h A = 0.5, 0.75 and 1 m), moving at u_c = 0.25 m/s in the first two
/// and 0.5 m/s in the third (v_c = -0.125 m/s everywhere); open water beyond. The node's
/// velocity u^n is a ramp, so u^n - u_c differs from node to node, and dt = 0.5 s, so that a
/// dt that multiplies where it should divide shows.
struct CarriedCase {
    g: Grid,
    nd: NodeData,
    fields: IceFields,
    mu: Vec<f64>,
    mv: Vec<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    dt: f64,
}

fn carried_case() -> CarriedCase {
    let g = Grid::new(6, 4, 10.0);
    let nd = nodes(&g);
    let mut fields = IceFields::zeros(&g);
    let (mut mu, mut mv) = (vec![0.0; g.cells()], vec![0.0; g.cells()]);
    for c in 0..g.cells() {
        let (i, _) = g.cell_ij(c);
        if i < 3 {
            fields.concentration[c] = 0.5;
            fields.thickness[c] = 1.0 + 0.5 * i as f64;
            let h = fields.mean_thickness(c);
            mu[c] = h * if i < 2 { 0.25 } else { 0.5 };
            mv[c] = h * -0.125;
        }
    }
    let u: Vec<f64> = (0..g.nodes()).map(|n| 0.03 * n as f64 - 0.4).collect();
    let v: Vec<f64> = (0..g.nodes()).map(|n| 0.2 - 0.01 * n as f64).collect();
    CarriedCase { g, nd, fields, mu, mv, u, v, dt: 0.5 }
}

impl CarriedCase {
    fn run(&self) -> MomentumAdvection {
        let mut adv = MomentumAdvection::zeros(self.g.nodes());
        let carried = Carried { fields: &self.fields, mu: &self.mu, mv: &self.mv };
        adv.update(Transport::Particles, &self.g, &self.nd, carried, (&self.u, &self.v), self.dt);
        adv
    }
}

/// Where ice is around a node the step starts from the mass-weighted velocity of that ice,
/// u_c = sum h A u / sum h A over the node's cells, and the force is M (u^n - u_c) / dt (v fixed
/// at the side walls: none there). Tolerance: round-off of sums of four terms of size 1.
#[test]
fn with_carried_momentum_the_force_is_the_node_mass_times_u_minus_the_carried_velocity_over_dt() {
    let case = carried_case();
    let CarriedCase { g, nd, fields, u, v, dt, .. } = &case;
    let adv = case.run();
    let mut with_ice = 0;
    for n in 0..g.nodes() {
        let (i, j) = g.node_ij(n);
        let cells: Vec<usize> = g.cells_around(i, j).map(|(ci, cj)| g.cell(ci, cj)).collect();
        let h: f64 = cells.iter().map(|&c| fields.mean_thickness(c)).sum();
        if h == 0.0 {
            continue;
        }
        with_ice += 1;
        // Cells of columns 0-1 carry 0.25 m/s, column 2 0.5 m/s (open water carries nothing).
        let carried_u = |c: usize| if g.cell_ij(c).0 < 2 { 0.25 } else { 0.5 };
        let uc = cells.iter().map(|&c| fields.mean_thickness(c) * carried_u(c)).sum::<f64>() / h;
        let vc = -0.125;
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * b.abs().max(1.0);
        assert!(
            close(adv.start_u[n], uc) && close(adv.start_v[n], vc),
            "node ({i}, {j}): start ({}, {})",
            adv.start_u[n],
            adv.start_v[n]
        );
        let k = nd.mass[n] / dt;
        assert!(close(adv.adv_u[n], k * (u[n] - uc)), "node ({i}, {j}): adv_u {}", adv.adv_u[n]);
        let ev = if nd.fixed_v[n] { 0.0 } else { k * (v[n] - vc) };
        assert!(close(adv.adv_v[n], ev), "node ({i}, {j}): adv_v {}", adv.adv_v[n]);
    }
    assert_eq!(with_ice, 4 * (g.ny + 1), "the nodes of columns 0-3 have ice around them");
}

/// A node with no ice in its cells has no carried velocity: it starts from its own u^n, and so
/// gets no advection force (rather than the 0 / 0 of an empty mass-weighted mean).
#[test]
fn a_node_without_ice_around_it_starts_from_its_own_velocity_with_no_advection_force() {
    let case = carried_case();
    let adv = case.run();
    let g = &case.g;
    for n in 0..g.nodes() {
        if g.node_ij(n).0 >= 4 {
            assert_eq!((adv.start_u[n], adv.start_v[n]), (case.u[n], case.v[n]), "node {n}");
            assert_eq!((adv.adv_u[n], adv.adv_v[n]), (0.0, 0.0), "node {n}");
        }
    }
}
