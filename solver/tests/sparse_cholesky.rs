//! Claims about the sparse Cholesky solver of the linear seam: it solves the same systems as the
//! banded Cholesky, reproducibly, and keeps its symbolic analyses.

use icepic_solver::grid::Grid;
use icepic_solver::linear::banded::BandedCholesky;
use icepic_solver::linear::sparse::SupernodalThreshold;
use icepic_solver::linear::sparse::{SparseCholesky, SparseOrdering};
use icepic_solver::linear::{LinearError, LinearSolver, SymmetricSystem};
use icepic_solver::settings::Factorisation;

/// SplitMix64 (Steele, Lea & Flood 2014): a fixed stream of uniform numbers in [-1, 1).
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49eb_133b_111f);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// A random SPD system shaped like Newton's tangent (or, with one dof per node, an App. B
/// level): on a patch of "ice" cells, a random positive semi-definite element matrix G^T G
/// (G 4 x 4d, as the strain operator B) with a stiffness spread over `decades`; on every node
/// a positive definite d x d mass block; a block of structure nodes and, for v, the side walls
/// fixed. Nodes outside the patch are uncoupled.
fn random_system(grid: Grid, d: usize, decades: f64, seed: u64) -> SymmetricSystem {
    let mut rng = Stream(seed);
    let mut sys = SymmetricSystem::new(grid, d);
    let ice = |i: usize, j: usize| i >= 3 && i + 4 < grid.nx && (i + 2 * j) % 11 != 0;
    for i in 0..grid.nx {
        for j in 0..grid.ny {
            if !ice(i, j) {
                continue;
            }
            let corners = grid.corners(i, j);
            sys.couple_cell(corners);
            let dofs: Vec<usize> = (0..4 * d).map(|k| d * corners[k % 4] + k / 4).collect();
            let stiffness = 10f64.powf(decades * 0.5 * (rng.next() + 1.0));
            let g: Vec<Vec<f64>> = (0..4).map(|_| (0..4 * d).map(|_| rng.next()).collect()).collect();
            for a in 0..4 * d {
                for b in 0..=a {
                    let v: f64 = stiffness * (0..4).map(|q| g[q][a] * g[q][b]).sum::<f64>();
                    sys.add_symmetric(dofs[a], dofs[b], v);
                }
            }
        }
    }
    for n in 0..grid.nodes() {
        let (i, j) = grid.node_ij(n);
        let mass = 1.0 + 0.5 * (rng.next() + 1.0);
        for c in 0..d {
            let r = d * n + c;
            sys.add(r, r, mass);
            sys.scale[r] = mass;
            sys.rhs[r] = rng.next();
            let structure = (grid.nx / 2..grid.nx / 2 + 3).contains(&i) && (grid.ny / 3..grid.ny / 3 + 4).contains(&j);
            let wall = c == 1 && (j == 0 || j == grid.ny);
            sys.fixed[r] = structure || wall;
        }
        if d == 2 {
            sys.add_symmetric(2 * n + 1, 2 * n, 0.3 * mass * rng.next());
        }
    }
    sys
}

fn solve(solver: &mut dyn LinearSolver, sys: &SymmetricSystem) -> Vec<f64> {
    let mut x = vec![0.0; sys.dofs()];
    solver.solve(sys, &mut x).expect("SPD");
    x
}

fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

#[test]
fn sparse_and_banded_cholesky_give_the_same_solution_to_round_off() {
    let grid = Grid::new(40, 17, 10.0);
    for d in [1, 2] {
        for (seed, decades) in [(1, 0.0), (2, 3.0), (3, 6.0)] {
            let sys = random_system(grid, d, decades, seed);
            let banded = solve(&mut BandedCholesky::new(Factorisation::Tiled), &sys);
            for ordering in [SparseOrdering::NestedDissection, SparseOrdering::Amd] {
                let sparse = solve(&mut SparseCholesky::new(ordering), &sys);
                // Both are backward stable: each differs from the exact solution by about
                // cond(A) * 1e-16, and cond(A) <~ 10^decades * 1e2 here, so 1e-10 holds with
                // a margin up to 6 decades of stiffness contrast.
                let diff = relative_difference(&sparse, &banded);
                assert!(diff < 1e-10, "d = {d}, {decades} decades, {ordering:?}: relative difference {diff:e}");
                for (r, (&x, &fixed)) in sparse.iter().zip(&sys.fixed).enumerate() {
                    if fixed {
                        assert_eq!(x, 0.0, "fixed dof {r}");
                    }
                }
            }
        }
    }
}

#[test]
fn sparse_cholesky_gives_the_same_bits_fresh_reused_and_on_another_thread() {
    let grid = Grid::new(60, 25, 10.0);
    let sys = random_system(grid, 2, 4.0, 7);
    let fresh = solve(&mut SparseCholesky::default(), &sys);
    let mut reused = SparseCholesky::default();
    solve(&mut reused, &random_system(grid, 2, 4.0, 8));
    let again = solve(&mut reused, &sys);
    let other = std::thread::scope(|s| s.spawn(|| solve(&mut SparseCholesky::default(), &sys)).join().unwrap());
    for (name, x) in [("reused", &again), ("other thread", &other)] {
        assert!(fresh.iter().zip(x).all(|(a, b)| a.to_bits() == b.to_bits()), "{name} differs");
    }
}

/// The Zhang-Hibler levels alternate between the u and v systems (different fixed dofs at the
/// walls): one analysis each, not one per solve.
#[test]
fn sparse_cholesky_keeps_the_analyses_of_the_u_and_v_systems() {
    let grid = Grid::new(30, 12, 10.0);
    let u = random_system(grid, 1, 2.0, 11);
    let mut v = random_system(grid, 1, 2.0, 12);
    for n in 0..grid.nodes() {
        let (_, j) = grid.node_ij(n);
        v.fixed[n] = u.fixed[n] || j == 0 || j == grid.ny;
    }
    let mut s = SparseCholesky::default();
    for _ in 0..3 {
        solve(&mut s, &u);
        solve(&mut s, &v);
    }
    assert_eq!(s.analyses, 2);
}

#[test]
fn sparse_cholesky_names_the_dof_where_the_matrix_is_not_positive_definite() {
    let grid = Grid::new(30, 12, 10.0);
    let mut sys = random_system(grid, 2, 1.0, 5);
    let bad = 2 * grid.node(10, 5) + 1;
    assert!(!sys.fixed[bad] && sys.is_coupled(bad / 2));
    sys.add(bad, bad, -1e6);
    for supernodal in [SupernodalThreshold::FORCE_SIMPLICIAL, SupernodalThreshold::FORCE_SUPERNODAL] {
        let mut s = SparseCholesky::default();
        s.supernodal = supernodal;
        let mut x = vec![0.0; sys.dofs()];
        let err = s.solve(&sys, &mut x).unwrap_err();
        assert_eq!(err, LinearError::NotPositiveDefinite { dof: bad }, "{supernodal:?}");
    }
}
