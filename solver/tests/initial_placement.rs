//! Claims about the initial particle placement (section 3: particles at approximately equal
//! intervals in each cell, fewer for lower concentration).

use icepic_solver::grid::Grid;
use icepic_solver::particle_to_grid::{particles_to_grid, IceFields};
use icepic_solver::particles::{cell_pattern, Particles};
use icepic_solver::scene::{Scene, Structure, Structures};

/// A channel of 30 x 12 cells of 10 m with ice from x = 60 to 250 m, wall to wall, and no
/// structure in the ice.
fn scene(ppc: f64, concentration: f64) -> Scene {
    let mut s = Scene::default();
    s.domain.length = 300.0;
    s.domain.width = 120.0;
    s.domain.cell_size = 10.0;
    s.structure = Structures::One(Structure { width: 20.0, center: [20.0, 60.0], ..Structure::default() });
    s.ice.x_min = 60.0;
    s.ice.x_max = 250.0;
    s.ice.particles_per_cell = ppc;
    s.ice.concentration = concentration;
    s
}

#[test]
fn initial_concentration_is_uniform_for_any_particle_count() {
    for ppc in [5.0, 7.0, 8.0, 13.0, 30.0] {
        for a in [0.8, 0.5, 1.0] {
            let s = scene(ppc, a);
            let (nx, ny) = s.cells();
            let grid = Grid::new(nx, ny, s.domain.cell_size);
            let p = Particles::initial(&s);
            let mut f = IceFields::zeros(&grid);
            particles_to_grid(&grid, &p, &mut f);
            let per_cell = (ppc * a).round().max(1.0);
            // Each cell's value is a sum of at most 9 n tent-weighted areas (n per cell), each
            // product and sum rounded once (relative eps), and the weights themselves carry a few
            // eps: 16 eps per term bounds it with room. This is round-off, nothing else.
            let tol = 16.0 * 9.0 * per_cell * f64::EPSILON;
            // Interior: cells whose neighbours along x are ice cells too (columns 7..=23 of
            // the ice's 6..=24), every row, the wall rows included.
            for i in 7..=23 {
                for j in 0..ny {
                    let c = f.concentration[grid.cell(i, j)];
                    assert!(
                        (c - a).abs() <= tol,
                        "ppc {ppc}, A {a}: cell ({i}, {j}) has concentration {c}, expected {a} within {tol:e}"
                    );
                    let h = f.thickness[grid.cell(i, j)];
                    assert!((h - s.ice.thickness).abs() <= tol, "ppc {ppc}: cell ({i}, {j}) thickness {h}");
                }
            }
            // Equal counts per cell: the total is the cell count times round(ppc A).
            assert_eq!(p.len(), 19 * ny * per_cell as usize, "ppc {ppc}, A {a}");
            // The rectangle holds exactly A times its area.
            let expected = a * 190.0 * 120.0;
            assert!((p.total_area() - expected).abs() <= 1e-12 * expected);
        }
    }
}

#[test]
fn partial_cells_hold_the_concentration_times_their_overlap() {
    let mut s = scene(8.0, 0.8);
    s.ice.x_min = 63.0;
    s.ice.x_max = 247.5;
    s.ice.y_min = Some(4.0);
    s.ice.y_max = Some(116.0);
    let p = Particles::initial(&s);
    let expected = 0.8 * (247.5 - 63.0) * 112.0;
    assert!((p.total_area() - expected).abs() <= 1e-12 * expected, "{} vs {expected}", p.total_area());
    // Symmetric about the channel's centre line y = 60: the mirrored set is the same set.
    let mut a: Vec<(i64, i64)> =
        (0..p.len()).map(|k| ((p.x[k] * 1e6).round() as i64, (p.y[k] * 1e6).round() as i64)).collect();
    let mut b: Vec<(i64, i64)> = a.iter().map(|&(x, y)| (x, 120_000_000 - y)).collect();
    a.sort_unstable();
    b.sort_unstable();
    assert_eq!(a, b);
}

#[test]
fn cell_pattern_is_symmetric_about_both_centre_lines() {
    for n in 1..=40 {
        let pts = cell_pattern(n, 10.0, 10.0);
        assert_eq!(pts.len(), n);
        let key = |x: f64, y: f64| ((x * 1e9).round() as i64, (y * 1e9).round() as i64);
        let mut a: Vec<_> = pts.iter().map(|&(x, y)| key(x, y)).collect();
        let mut mx: Vec<_> = pts.iter().map(|&(x, y)| key(1.0 - x, y)).collect();
        let mut my: Vec<_> = pts.iter().map(|&(x, y)| key(x, 1.0 - y)).collect();
        a.sort_unstable();
        mx.sort_unstable();
        my.sort_unstable();
        assert_eq!(a, mx, "n = {n}");
        assert_eq!(a, my, "n = {n}");
        assert!(pts.iter().all(|&(x, y)| x > 0.0 && x < 1.0 && y > 0.0 && y < 1.0));
    }
}
