//! Claims about the linear solvers of App. B: point SOR and the banded Cholesky.

use icepic_solver::grid::Grid;
use icepic_solver::grid::CENTRE;
use icepic_solver::linear::banded::BandedCholesky;
use icepic_solver::linear::{sor, LinearSolver, StopReason, SymmetricSystem};
use icepic_solver::settings::Factorisation;
use icepic_solver::stress_divergence::viscous_stencil;

/// A small App. B system: Q1 viscous operator with eta varying over `contrast` decades, plus
/// inertia and drag on the diagonal; the structure's nodes fixed.
fn system(contrast: f64) -> SymmetricSystem {
    system_from(1e6, contrast)
}

fn system_from(eta_min: f64, contrast: f64) -> SymmetricSystem {
    let grid = Grid::new(8, 6, 10.0);
    let eta: Vec<f64> =
        (0..grid.cells()).map(|c| eta_min * 10f64.powf(contrast * ((c * 7919) % 13) as f64 / 12.0)).collect();
    let mut stencil = vec![[0.0; 9]; grid.nodes()];
    viscous_stencil(&grid, &eta, &mut stencil);
    let mut sys = SymmetricSystem::new(grid, 1);
    for i in 0..grid.nx {
        for j in 0..grid.ny {
            sys.couple_cell(grid.corners(i, j));
        }
    }
    for n in 0..grid.nodes() {
        let (i, j) = grid.node_ij(n);
        sys.scale[n] = grid.node_area(i, j) * (910.0 / 1.0 + 2.8);
        sys.stencil_mut(n).copy_from_slice(&stencil[n]);
        sys.stencil_mut(n)[CENTRE] += sys.scale[n];
        sys.rhs[n] = 1e4 * ((n % 5) as f64 - 2.0);
        sys.fixed[n] = (3..=4).contains(&i) && (2..=3).contains(&j);
    }
    sys
}

/// Dense Gaussian elimination with partial pivoting: the reference.
fn dense_solve(sys: &SymmetricSystem) -> Vec<f64> {
    let n = sys.rhs.len();
    let mut a = vec![vec![0.0; n + 1]; n];
    for r in 0..n {
        if sys.fixed[r] {
            a[r][r] = 1.0;
            continue;
        }
        a[r][r] = sys.diagonal(r);
        let row = &mut a[r];
        sys.for_each_off_diagonal(r, |m, v| {
            if !sys.fixed[m] {
                row[m] = v;
            }
        });
        a[r][n] = sys.rhs[r];
    }
    for c in 0..n {
        let p = (c..n).max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs())).unwrap();
        a.swap(c, p);
        for r in c + 1..n {
            let f = a[r][c] / a[c][c];
            for k in c..=n {
                a[r][k] -= f * a[c][k];
            }
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r][k] * x[k]).sum();
        x[r] = (a[r][n] - s) / a[r][r];
    }
    x
}

#[test]
fn point_sor_solves_a_small_app_b_system_to_its_tolerance() {
    let sys = system(2.0);
    let exact = dense_solve(&sys);
    let mut x = vec![0.0; exact.len()];
    let tol = 1e-10;
    let out = sor::solve(&sys, &mut x, 1.5, tol, 20_000, None);
    assert_eq!(out.reason, StopReason::Converged);
    assert!(out.residual.is_some_and(|r| r < tol), "{out:?}");
    // The scaled residual bounds the error by (scale / smallest eigenvalue); for this system
    // (diagonally dominant by the inertia term) that is a factor ~1, so 10x the tolerance.
    let err = x.iter().zip(&exact).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(err < 10.0 * tol, "max error {err:e}");
}

#[test]
fn banded_cholesky_matches_the_dense_solve_to_round_off() {
    for contrast in [0.0, 6.0, 12.0] {
        let sys = system(contrast);
        let exact = dense_solve(&sys);
        let mut x = vec![0.0; exact.len()];
        BandedCholesky::new(Factorisation::RowDot).solve(&sys, &mut x).unwrap();
        let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let err = x.iter().zip(&exact).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        // Cholesky's error grows with the condition number (~10^contrast here).
        assert!(err <= 1e-14 * 10f64.powf(contrast) * scale.max(1.0), "contrast 1e{contrast}: error {err:e}");
    }
}

/// With stiff viscosities a node's update is omega r / diag with a huge
/// diagonal, so max|du| is tiny after a couple of sweeps while the residual (scaled to a
/// velocity) is still large. A max|du| stopping test would have stopped there.
#[test]
fn max_update_test_would_stop_early_where_the_residual_test_does_not() {
    // A rigid zone: eta ~ 1e20 N s/m everywhere (p ~ 1e4 N/m over Delta ~ 1e-16 1/s).
    let sys = system_from(1e20, 0.0);
    let mut x = vec![0.0; sys.rhs.len()];
    let mut trace = sor::SorTrace::default();
    let out = sor::solve(&sys, &mut x, 1.5, 1e-6, 400, Some(&mut trace));
    let early = trace.max_update.iter().position(|&du| du < 1e-6).expect("updates become tiny");
    assert!(early < 10, "max|du| < 1e-6 after {early} sweeps");
    assert!(trace.residual[early] > 1e-3, "residual still {:e} m/s there", trace.residual[early]);
    assert!(out.iterations as usize > early + 1, "the residual test keeps sweeping");
}

/// `for_each_off_diagonal` lists every in-grid neighbour dof but the row's own, in slot then
/// component order, with the entry `get` reads by its own index arithmetic; and `apply_row`
/// (the residual's row product) is the sum over the free ones in that order, to the last bit:
/// on one- and two-dof systems with boundary rows and fixed dofs.
#[test]
fn a_row_product_sums_the_free_columns_of_its_stencil() {
    let one = system(4.0);
    let grid = Grid::new(5, 4, 10.0);
    let mut two = SymmetricSystem::new(grid, 2);
    for r in 0..two.dofs() {
        let (i, j) = grid.node_ij(r / 2);
        two.add(r, r, 10.0 + r as f64);
        for (di, dj) in [(1, 0), (0, 1), (1, 1), (1, -1)] {
            let (ni, nj) = (i as i32 + di, j as i32 + dj);
            if ni < 0 || nj < 0 || ni > grid.nx as i32 || nj > grid.ny as i32 {
                continue;
            }
            let c = 2 * grid.node(ni as usize, nj as usize) + (r + 1) % 2;
            two.add_symmetric(r, c, 0.1 * ((r * 31 + c * 17) % 11) as f64 - 0.5);
        }
        two.fixed[r] = (r * 7) % 9 == 0;
    }
    for sys in [&one, &two] {
        let x: Vec<f64> = (0..sys.dofs()).map(|r| 1.0 + 0.37 * ((r * 13) % 7) as f64).collect();
        for r in 0..sys.dofs() {
            let d = sys.dofs_per_node;
            let g = sys.grid;
            let (i, j) = g.node_ij(r / d);
            let mut listed = Vec::new();
            sys.for_each_off_diagonal(r, |c, a| listed.push((c, a.to_bits())));
            let mut reference = Vec::new();
            let mut expected = sys.diagonal(r) * x[r];
            for di in -1i32..=1 {
                for dj in -1i32..=1 {
                    let (ni, nj) = (i as i32 + di, j as i32 + dj);
                    if ni < 0 || nj < 0 || ni > g.nx as i32 || nj > g.ny as i32 {
                        continue;
                    }
                    for k in 0..d {
                        let c = g.node(ni as usize, nj as usize) * d + k;
                        if c == r {
                            continue;
                        }
                        reference.push((c, sys.get(r, c).to_bits()));
                        if !sys.fixed[c] {
                            expected += sys.get(r, c) * x[c];
                        }
                    }
                }
            }
            assert_eq!(listed, reference, "row {r} of a {d}-dof system");
            assert_eq!(
                sys.apply_row(r, &x).to_bits(),
                expected.to_bits(),
                "row {r} of a {}-dof system",
                sys.dofs_per_node
            );
        }
    }
}
