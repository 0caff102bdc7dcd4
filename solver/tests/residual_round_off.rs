//! The round-off floor of the momentum residual (`momentum::residual`), in closed form: the
//! loop stops on |R| less the bound on the round-off of R's own evaluation, so a wrong bound
//! moves where every step stops.
//!
//! The node values below are dyadic (sums of powers of two), so that every residual term and
//! the floor are exact in floating point and the claims can be stated to the last bit.

use icepic_solver::grid::Grid;
use icepic_solver::momentum::residual::{round_off_forces, ROUND_OFF_ALLOWANCE, ROUND_OFF_FACTOR};
use icepic_solver::momentum::{Forcing, Momentum, NodeData, Work};
use icepic_solver::momentum_advection::MomentumAdvection;
use icepic_solver::rheology::MohrCoulomb;
use icepic_solver::settings::SolverSettings;

const EPS: f64 = f64::EPSILON;

#[test]
fn each_node_is_given_the_round_off_of_the_stress_terms_of_its_cells() {
    // Three cells in a row: a stressed one, a stress-free one (skipped), one with pressure but
    // no viscosity. The bound of a cell, 16 eps (eta sum of corner |u| + |v| + p dx), goes to
    // each of its four corners.
    let g = Grid::new(3, 1, 10.0);
    let p = [1000.0, 0.0, 500.0];
    let eta = [5e6, 0.0, 0.0];
    let u: Vec<f64> = (0..g.nodes()).map(|n| 0.1 * (n as f64 + 1.0)).collect();
    let v: Vec<f64> = (0..g.nodes()).map(|n| -0.05 * n as f64).collect();
    let mut out = vec![f64::NAN; g.nodes()];
    round_off_forces(&g, &p, &eta, &u, &v, &mut out);
    let speed = |c: [usize; 4]| c.iter().map(|&n| u[n].abs() + v[n].abs()).sum::<f64>();
    let cell0 = ROUND_OFF_FACTOR * EPS * (eta[0] * speed(g.corners(0, 0)) + p[0] * g.dx);
    let cell2 = ROUND_OFF_FACTOR * EPS * (p[2] * g.dx);
    // Cell k has the corners i = k and k + 1; cell 1 adds nothing.
    for i in 0..=3 {
        for j in 0..=1 {
            let expected = if i <= 1 { cell0 } else { cell2 };
            let n = g.node(i, j);
            assert!((out[n] - expected).abs() <= 1e-15 * expected, "node ({i}, {j}): {:e} vs {expected:e}", out[n]);
        }
    }
    assert!(cell0 > 1e3 * cell2, "the viscous part dominates a stressed cell's bound");
}

/// A one-by-two-cell grid with no stress and one free node, (0, 1), whose u and v residuals
/// are A delta and 3 A delta (N); every other node is held.
struct FreeNode {
    grid: Grid,
    nodes: NodeData,
    advection: MomentumAdvection,
    u: Vec<f64>,
    v: Vec<f64>,
    u_old: Vec<f64>,
    v_old: Vec<f64>,
    free: usize,
}

const AREA: f64 = 64.0;
const MASS: f64 = 4.0;
/// Half a second, so that a dt multiplied where it should divide shows.
const DT: f64 = 0.5;
/// c_w rho_w (kg/m^3): with |U_w - u| = |(0.375, 0.5)| = 0.625 m/s, D = 5 kg/(m^2 s).
const WATER_DRAG: f64 = 8.0;
const WATER: [f64; 2] = [1.375, 1.0];

fn free_node(delta: f64) -> FreeNode {
    let grid = Grid::new(1, 2, 8.0);
    let mut nodes = NodeData::new(&grid, &vec![false; grid.nodes()]);
    let free = grid.node(0, 1);
    nodes.area.iter_mut().for_each(|a| *a = AREA);
    nodes.mass.iter_mut().for_each(|m| *m = MASS);
    nodes.fixed_u.iter_mut().enumerate().for_each(|(n, f)| *f = n != free);
    nodes.fixed_v.iter_mut().enumerate().for_each(|(n, f)| *f = n != free);
    let (mut u, mut v) = (vec![0.0; grid.nodes()], vec![0.0; grid.nodes()]);
    let (mut u_old, mut v_old) = (u.clone(), v.clone());
    (u[free], u_old[free], v[free], v_old[free]) = (1.0, 0.75, 0.5, -0.25);
    // Per unit area, u: M (u - u^n)/dt = 2, D (u - U_w) = -1.875; v: 6 and -2.5.
    let mut advection = MomentumAdvection::zeros(grid.nodes());
    advection.adv_u[free] = -0.125 + delta;
    advection.adv_v[free] = -3.5 + 3.0 * delta;
    FreeNode { grid, nodes, advection, u, v, u_old, v_old, free }
}

/// The scaled residual the loop would stop on, with tolerance `tol`, and its node.
fn residual(f: &FreeNode, tol: f64) -> (f64, usize) {
    let g = f.grid;
    let rheology =
        MohrCoulomb { sin_phi: 0.64, delta_floor: 2e-9, tension_cutoff: true, relaxation_time: 0.0, floe_length: 0.0 };
    let settings = SolverSettings { pseudo_tolerance: tol, ..SolverSettings::default() };
    let zero = vec![0.0; g.cells()];
    let m = Momentum {
        grid: &g,
        rheology: &rheology,
        settings: &settings,
        dt: DT,
        pressure: &zero,
        shock_viscosity: &zero,
        nodes: &f.nodes,
        advection: &f.advection,
        forcing: Forcing { water: WATER, water_drag: WATER_DRAG, air_stress: None },
        u_old: &f.u_old,
        v_old: &f.v_old,
    };
    let mut eta = vec![0.0; g.cells()];
    let mut work = Work::new(&g);
    let worst = m.residual(&f.u, &f.v, &mut eta, &mut work);
    let (adv_u, adv_v) = (f.advection.adv_u[f.free], f.advection.adv_v[f.free]);
    if adv_u.is_finite() && adv_v.is_finite() {
        assert_eq!((work.ru[f.free], work.rv[f.free]), (AREA * (adv_u + 0.125), AREA * (adv_v + 3.5)));
    }
    worst
}

/// The node's floor, 16 eps times the size of its terms:
/// A [M/dt (|u| + |u^n| + |v| + |v^n|) + D (|u| + |v| + |U_w| + |V_w|)] = 64 (8 x 2.5 + 5 x 3.875).
const NODE_TERMS: f64 = AREA * (MASS / DT * 2.5 + 5.0 * 3.875);
/// The residual's scale A (M/dt + D) (N per m/s).
const SCALE: f64 = AREA * (MASS / DT + 5.0);

#[test]
fn a_residual_reads_as_its_excess_over_the_round_off_of_its_terms() {
    let delta = 2f64.powi(-44);
    let f = free_node(delta);
    let (r, node) = residual(&f, 1e-5);
    let rv = AREA * 3.0 * delta;
    let floor = ROUND_OFF_FACTOR * EPS * NODE_TERMS;
    assert!(floor > 0.5 * rv && floor < rv, "the floor is a sizeable share of the residual");
    assert_eq!(node, f.free);
    assert_eq!(r, (rv - floor) / SCALE, "{r:e}");
}

#[test]
fn a_residual_within_the_round_off_of_its_terms_reads_zero() {
    let f = free_node(2f64.powi(-46));
    assert_eq!(residual(&f, 1e-5).0, 0.0);
}

#[test]
fn the_floor_never_exceeds_the_allowance_times_the_tolerance() {
    // At a tolerance of 5e-16 m/s the cap, 10 x tol x scale = 4.2e-12 N, is below the node's
    // round-off bound (9.0e-12 N), so only the cap is subtracted.
    let delta = 2f64.powi(-44);
    let f = free_node(delta);
    let tol = 5e-16;
    let cap = ROUND_OFF_ALLOWANCE * tol * SCALE;
    assert!(cap < ROUND_OFF_FACTOR * EPS * NODE_TERMS);
    let (r, _) = residual(&f, tol);
    let rv = AREA * 3.0 * delta;
    assert!((r - (rv - cap) / SCALE).abs() <= 4.0 * EPS * rv / SCALE, "{r:e} vs {:e}", (rv - cap) / SCALE);
}

#[test]
fn a_node_with_one_residual_component_not_finite_reads_nan() {
    // f64::max drops a NaN: max(|NaN|, |rv|) is |rv|, so each component is tested on its own.
    for component in [0, 1] {
        let mut f = free_node(2f64.powi(-44));
        let adv = if component == 0 { &mut f.advection.adv_u } else { &mut f.advection.adv_v };
        adv[f.free] = f64::NAN;
        let (r, node) = residual(&f, 1e-5);
        assert!(r.is_nan() && node == f.free, "component {component}: {r:e} at node {node}");
    }
}
