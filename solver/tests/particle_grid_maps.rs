//! Claims about the bilinear maps of App. A and the ridging correction, and about the momentum
//! the particles carry with `solver.momentum_transport = "particles"`
//! (`icepic_solver::particle_momentum`): its two maps neither create nor destroy momentum.

use icepic_solver::grid::Grid;
use icepic_solver::momentum::NodeData;
use icepic_solver::momentum_advection::{Carried, MomentumAdvection};
use icepic_solver::particle_momentum::{momentum_to_cells, update_particle_velocities};
use icepic_solver::particle_to_grid::{particles_to_grid, IceFields};
use icepic_solver::particles::Particles;
use icepic_solver::ridging;
use icepic_solver::weights;
use icepic_solver::Transport;
use proptest::prelude::*;

/// Round-off allowance for sums of O(1e4) terms of size O(1): 1e-12 relative.
const ROUND_OFF: f64 = 1e-12;
/// Momentum sums of ~1e4 terms of size O(1e2) through two maps: 1e-11 of the total volume.
const MOMENTUM_ROUND_OFF: f64 = 1e-11;

proptest! {
    #[test]
    fn bilinear_weights_are_a_partition_of_unity(x in -5.0f64..105.0, y in -5.0f64..55.0) {
        for offset in [0.0, 5.0] {
            let (_, _, w) = weights::bilinear(x, y, 10.0, offset, 11, 6);
            prop_assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-15);
            prop_assert!(w.iter().all(|&wk| (0.0..=1.0).contains(&wk)));
        }
    }
}

/// Uniform draws in [0, 1) from a linear congruential generator (deterministic).
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn scattered(grid: &Grid, count: usize, seed: u64) -> Particles {
    // A deterministic scatter over the whole domain, walls included.
    let mut next = uniform(seed);
    let mut p = Particles::default();
    for _ in 0..count {
        p.x.push(next() * grid.length());
        p.y.push(next() * grid.width());
        let a = 1.0 + next() * 3.0;
        p.area.push(a);
        p.volume.push(a * (0.5 + next()));
    }
    p
}

/// The same particles with velocities of order 0.5 m/s, from their own deterministic draw.
fn with_velocities(mut p: Particles, seed: u64) -> Particles {
    let mut next = uniform(seed);
    p.u = (0..p.len()).map(|_| next() - 0.5).collect();
    p.v = (0..p.len()).map(|_| 0.3 * (next() - 0.5)).collect();
    p
}

#[test]
fn particles_to_grid_conserves_total_area_and_volume() {
    let grid = Grid::new(13, 5, 10.0);
    let p = scattered(&grid, 5000, 7);
    let mut f = IceFields::zeros(&grid);
    particles_to_grid(&grid, &p, &mut f);
    let area: f64 = f.concentration.iter().sum::<f64>() * grid.cell_area();
    assert!((area - p.total_area()).abs() <= ROUND_OFF * p.total_area());
    assert!((f.volume(&grid) - p.total_volume()).abs() <= ROUND_OFF * p.total_volume());
}

#[test]
fn ridging_caps_concentration_at_one_and_conserves_volume_on_grid_and_particles() {
    let grid = Grid::new(13, 5, 10.0);
    // About 3.4 times the area the grid can hold: ridging everywhere.
    let mut p = scattered(&grid, 3000, 11);
    let mut f = IceFields::zeros(&grid);
    particles_to_grid(&grid, &p, &mut f);
    let (volume, area) = (p.total_volume(), p.total_area());
    let before: Vec<f64> = p.area.clone();
    let report = ridging::correct(&grid, &mut f, &mut p);
    assert!(report.cells > 0);
    assert!(f.concentration.iter().all(|&c| c <= 1.0));
    assert!((f.volume(&grid) - volume).abs() <= ROUND_OFF * volume, "grid volume changed");
    assert_eq!(p.total_volume(), volume, "particle volumes are never touched");
    assert!(p.area.iter().zip(&before).all(|(a, b)| a <= b), "no particle area rises");
    assert!(p.total_area() < area);
}

#[test]
fn ridging_leaves_unpacked_ice_alone() {
    let grid = Grid::new(13, 5, 10.0);
    let mut p = scattered(&grid, 100, 3);
    let mut f = IceFields::zeros(&grid);
    particles_to_grid(&grid, &p, &mut f);
    assert!(f.concentration.iter().all(|&c| c < 1.0));
    let before = (p.clone(), f.clone());
    let report = ridging::correct(&grid, &mut f, &mut p);
    assert_eq!(report.cells, 0);
    assert_eq!((p, f), before);
}

/// The correction's bookkeeping: the area it reports removed is the grid's excess over
/// concentration 1, sum over cells of (c - 1)+ times the cell area, and the particles lose
/// exactly that area. The second follows from the deposit: sum_c (c - 1) A_cell = sum_c sum_n
/// w_nc a_n (1 - 1/c) = sum_n a_n (1 - f_n), f_n the particle's weighted factor (all f_n <= 1,
/// so the cap at 1 never acts). Tolerance: round-off of sums of ~3000 terms of O(1e2).
#[test]
fn ridging_removes_from_the_particles_exactly_the_area_it_reports_removed_from_the_grid() {
    let grid = Grid::new(13, 5, 10.0);
    // Ridging in some cells only: half the particles crowd the first three columns.
    let mut p = scattered(&grid, 3000, 11);
    for n in 0..p.len() / 2 {
        p.x[n] *= 3.0 / 13.0;
    }
    let mut f = IceFields::zeros(&grid);
    particles_to_grid(&grid, &p, &mut f);
    let excess: f64 = f.concentration.iter().map(|&c| (c - 1.0).max(0.0)).sum::<f64>() * grid.cell_area();
    let capped = f.concentration.iter().filter(|&&c| c > 1.0).count();
    assert!(capped > 0 && capped < grid.cells(), "some cells ridge, not all: {capped}");
    let area = p.total_area();
    let report = ridging::correct(&grid, &mut f, &mut p);
    assert_eq!(report.cells, capped);
    assert!((report.area_removed - excess).abs() <= ROUND_OFF * area, "{} vs {excess}", report.area_removed);
    let lost = area - p.total_area();
    assert!((lost - excess).abs() <= ROUND_OFF * area, "particles lost {lost} m^2, the grid {excess} m^2");
}

/// Node momentum per unit density, sum_i (M_i / rho_i) area_i u_i, with the node mass of
/// section 2.3 without its floor (every node here has ice around it).
fn grid_momentum(grid: &Grid, fields: &IceFields, u: &[f64]) -> f64 {
    (0..grid.nodes())
        .map(|n| {
            let (i, j) = grid.node_ij(n);
            let cells: Vec<_> = grid.cells_around(i, j).collect();
            let h: f64 = cells.iter().map(|&(ci, cj)| fields.mean_thickness(grid.cell(ci, cj))).sum::<f64>();
            h / cells.len() as f64 * grid.node_area(i, j) * u[n]
        })
        .sum()
}

#[test]
fn the_particles_momentum_reaches_the_nodes_whole() {
    // sum_i M_i area_i u_c,i = sum_p m_p u_p: the node velocity the step starts from carries
    // exactly the particles' momentum, walls and open edges included.
    let grid = Grid::new(13, 5, 10.0);
    let p = with_velocities(scattered(&grid, 5000, 3), 4);
    let mut fields = IceFields::zeros(&grid);
    particles_to_grid(&grid, &p, &mut fields);
    let (mut mu, mut mv) = (vec![0.0; grid.cells()], vec![0.0; grid.cells()]);
    momentum_to_cells(&grid, &p, &mut mu, &mut mv);
    let mut nodes = NodeData::new(&grid, &vec![false; grid.nodes()]);
    let (u, v) = (vec![0.0; grid.nodes()], vec![0.0; grid.nodes()]);
    nodes.update_mass(&grid, &fields, 1.0, 1e-9);
    let mut advection = MomentumAdvection::zeros(grid.nodes());
    advection.update(Transport::Particles, &grid, &nodes, Carried { fields: &fields, mu: &mu, mv: &mv }, (&u, &v), 1.0);
    let particles_u: f64 = (0..p.len()).map(|k| p.volume[k] * p.u[k]).sum();
    let particles_v: f64 = (0..p.len()).map(|k| p.volume[k] * p.v[k]).sum();
    let (gu, gv) =
        (grid_momentum(&grid, &fields, &advection.start_u), grid_momentum(&grid, &fields, &advection.start_v));
    let scale: f64 = p.volume.iter().sum();
    assert!((gu - particles_u).abs() <= MOMENTUM_ROUND_OFF * scale, "u: grid {gu} vs particles {particles_u}");
    assert!((gv - particles_v).abs() <= MOMENTUM_ROUND_OFF * scale, "v: grid {gv} vs particles {particles_v}");
}

#[test]
fn the_grids_momentum_change_reaches_the_particles_whole() {
    // After a solve the particles gain exactly the nodes' momentum change,
    // sum_p m_p du_p = sum_i M_i area_i (u_i - u_c,i), for FLIP (1), PIC (0) and a blend: the
    // transpose of the same weights.
    let grid = Grid::new(13, 5, 10.0);
    for flip in [1.0, 0.0, 0.95] {
        let mut p = with_velocities(scattered(&grid, 5000, 5), 6);
        let mut fields = IceFields::zeros(&grid);
        particles_to_grid(&grid, &p, &mut fields);
        let (mut mu, mut mv) = (vec![0.0; grid.cells()], vec![0.0; grid.cells()]);
        momentum_to_cells(&grid, &p, &mut mu, &mut mv);
        let mut nodes = NodeData::new(&grid, &vec![false; grid.nodes()]);
        let zero = vec![0.0; grid.nodes()];
        nodes.update_mass(&grid, &fields, 1.0, 1e-9);
        let mut advection = MomentumAdvection::zeros(grid.nodes());
        let carried = Carried { fields: &fields, mu: &mu, mv: &mv };
        advection.update(Transport::Particles, &grid, &nodes, carried, (&zero, &zero), 1.0);
        // A solved velocity field: anything, here a shear and a bump.
        let (u, v): (Vec<f64>, Vec<f64>) = (0..grid.nodes())
            .map(|n| {
                let (i, j) = grid.node_ij(n);
                (0.1 * j as f64 - 0.2, 0.05 * ((i as f64) - 6.0).abs())
            })
            .unzip();
        let before: f64 = (0..p.len()).map(|k| p.volume[k] * p.u[k]).sum();
        let before_v: f64 = (0..p.len()).map(|k| p.volume[k] * p.v[k]).sum();
        update_particle_velocities(&grid, &mut p, (&u, &v), (&advection.start_u, &advection.start_v), flip);
        let after: f64 = (0..p.len()).map(|k| p.volume[k] * p.u[k]).sum();
        let after_v: f64 = (0..p.len()).map(|k| p.volume[k] * p.v[k]).sum();
        let du: Vec<f64> = u.iter().zip(&advection.start_u).map(|(a, b)| a - b).collect();
        let dv: Vec<f64> = v.iter().zip(&advection.start_v).map(|(a, b)| a - b).collect();
        let scale: f64 = p.volume.iter().sum();
        let (gu, gv) = (grid_momentum(&grid, &fields, &du), grid_momentum(&grid, &fields, &dv));
        assert!((after - before - gu).abs() <= MOMENTUM_ROUND_OFF * scale, "flip {flip}: u {} vs {gu}", after - before);
        assert!(
            (after_v - before_v - gv).abs() <= MOMENTUM_ROUND_OFF * scale,
            "flip {flip}: v {} vs {gv}",
            after_v - before_v
        );
    }
}
