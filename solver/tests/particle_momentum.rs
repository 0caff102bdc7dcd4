//! Claims about the momentum the particles carry (`solver.momentum_transport = "particles"`):
//! the two maps of `icepic_solver::particle_momentum` neither create nor destroy momentum.

use icepic_solver::grid::Grid;
use icepic_solver::momentum::NodeData;
use icepic_solver::particle_momentum::{momentum_to_cells, update_particle_velocities};
use icepic_solver::particle_to_grid::{particles_to_grid, IceFields};
use icepic_solver::particles::Particles;

/// Sums of ~1e4 terms of size O(1e2): 1e-11 of the largest sum is above their round-off.
const ROUND_OFF: f64 = 1e-11;

fn scattered(grid: &Grid, count: usize, seed: u64) -> Particles {
    let mut s = seed;
    let mut next = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut p = Particles::default();
    for _ in 0..count {
        p.x.push(next() * grid.length());
        p.y.push(next() * grid.width());
        let a = 1.0 + next() * 3.0;
        p.area.push(a);
        p.volume.push(a * (0.5 + next()));
        p.u.push(next() - 0.5);
        p.v.push(0.3 * (next() - 0.5));
    }
    p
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
    let p = scattered(&grid, 5000, 3);
    let mut fields = IceFields::zeros(&grid);
    particles_to_grid(&grid, &p, &mut fields);
    let (mut mu, mut mv) = (vec![0.0; grid.cells()], vec![0.0; grid.cells()]);
    momentum_to_cells(&grid, &p, &mut mu, &mut mv);
    let mut nodes = NodeData::new(&grid, &vec![false; grid.nodes()]);
    let (u, v) = (vec![0.0; grid.nodes()], vec![0.0; grid.nodes()]);
    nodes.update(&grid, &fields, 1.0, 1e-9, true, Some((&mu, &mv)), &u, &v, 1.0);
    let particles_u: f64 = (0..p.len()).map(|k| p.volume[k] * p.u[k]).sum();
    let particles_v: f64 = (0..p.len()).map(|k| p.volume[k] * p.v[k]).sum();
    let (gu, gv) = (grid_momentum(&grid, &fields, &nodes.start_u), grid_momentum(&grid, &fields, &nodes.start_v));
    let scale: f64 = p.volume.iter().sum();
    assert!((gu - particles_u).abs() <= ROUND_OFF * scale, "u: grid {gu} vs particles {particles_u}");
    assert!((gv - particles_v).abs() <= ROUND_OFF * scale, "v: grid {gv} vs particles {particles_v}");
}

#[test]
fn the_grids_momentum_change_reaches_the_particles_whole() {
    // After a solve the particles gain exactly the nodes' momentum change,
    // sum_p m_p du_p = sum_i M_i area_i (u_i - u_c,i), for FLIP (1), PIC (0) and a blend: the
    // transpose of the same weights.
    let grid = Grid::new(13, 5, 10.0);
    for flip in [1.0, 0.0, 0.95] {
        let mut p = scattered(&grid, 5000, 5);
        let mut fields = IceFields::zeros(&grid);
        particles_to_grid(&grid, &p, &mut fields);
        let (mut mu, mut mv) = (vec![0.0; grid.cells()], vec![0.0; grid.cells()]);
        momentum_to_cells(&grid, &p, &mut mu, &mut mv);
        let mut nodes = NodeData::new(&grid, &vec![false; grid.nodes()]);
        let zero = vec![0.0; grid.nodes()];
        nodes.update(&grid, &fields, 1.0, 1e-9, true, Some((&mu, &mv)), &zero, &zero, 1.0);
        // A solved velocity field: anything, here a shear and a bump.
        let (u, v): (Vec<f64>, Vec<f64>) = (0..grid.nodes())
            .map(|n| {
                let (i, j) = grid.node_ij(n);
                (0.1 * j as f64 - 0.2, 0.05 * ((i as f64) - 6.0).abs())
            })
            .unzip();
        let before: f64 = (0..p.len()).map(|k| p.volume[k] * p.u[k]).sum();
        let before_v: f64 = (0..p.len()).map(|k| p.volume[k] * p.v[k]).sum();
        update_particle_velocities(&grid, &mut p, (&u, &v), (&nodes.start_u, &nodes.start_v), flip);
        let after: f64 = (0..p.len()).map(|k| p.volume[k] * p.u[k]).sum();
        let after_v: f64 = (0..p.len()).map(|k| p.volume[k] * p.v[k]).sum();
        let du: Vec<f64> = u.iter().zip(&nodes.start_u).map(|(a, b)| a - b).collect();
        let dv: Vec<f64> = v.iter().zip(&nodes.start_v).map(|(a, b)| a - b).collect();
        let scale: f64 = p.volume.iter().sum();
        let (gu, gv) = (grid_momentum(&grid, &fields, &du), grid_momentum(&grid, &fields, &dv));
        assert!((after - before - gu).abs() <= ROUND_OFF * scale, "flip {flip}: u {} vs {gu}", after - before);
        assert!((after_v - before_v - gv).abs() <= ROUND_OFF * scale, "flip {flip}: v {} vs {gv}", after_v - before_v);
    }
}
