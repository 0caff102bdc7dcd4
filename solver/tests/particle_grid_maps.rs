//! Claims about the bilinear maps of App. A and the ridging correction.

use icepic_solver::grid::Grid;
use icepic_solver::particle_to_grid::{particles_to_grid, IceFields};
use icepic_solver::particles::Particles;
use icepic_solver::ridging;
use icepic_solver::weights;
use proptest::prelude::*;

/// Round-off allowance for sums of O(1e4) terms of size O(1): 1e-12 relative.
const ROUND_OFF: f64 = 1e-12;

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

fn scattered(grid: &Grid, count: usize, seed: u64) -> Particles {
    // A deterministic scatter (linear congruential) over the whole domain, walls included.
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
    }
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
