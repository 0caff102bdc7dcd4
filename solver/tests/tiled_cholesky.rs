//! Claims about the tiled banded Cholesky: it computes the same factor as the row-dot one (to
//! round-off), for any size and half bandwidth, including sizes that are not whole row blocks,
//! bands wider than the matrix and identity rows; and it reports the same failing row on a
//! matrix that is not positive definite.

use icepic_solver::linear::banded::{BandMatrix, Factorisation};

/// A deterministic pseudo-random symmetric diagonally dominant band matrix (SPD), its entries
/// in [-1, 1] off the diagonal, some rows replaced by identity rows (fixed unknowns).
fn matrix(n: usize, bw: usize, seed: u64) -> (BandMatrix, Vec<Vec<f64>>) {
    let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    let mut next = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut dense = vec![vec![0.0; n]; n];
    for r in 0..n {
        for c in r.saturating_sub(bw)..r {
            let x = next();
            dense[r][c] = x;
            dense[c][r] = x;
        }
    }
    for r in 0..n {
        let off: f64 = (0..n).filter(|&c| c != r).map(|c| dense[r][c].abs()).sum();
        dense[r][r] = off + 0.5 + next().abs();
    }
    let mut m = BandMatrix::zeros(n, bw);
    for r in 0..n {
        for c in r.saturating_sub(bw)..=r {
            m.add(r, c, dense[r][c]);
        }
    }
    for r in (0..n).filter(|r| r % 7 == 3) {
        m.set_identity_row(r);
        m.clear_column(r);
        for c in 0..n {
            dense[r][c] = f64::from(u8::from(r == c));
            dense[c][r] = f64::from(u8::from(r == c));
        }
    }
    (m, dense)
}

fn solve(m: &BandMatrix, b: &[f64]) -> Vec<f64> {
    let mut x = b.to_vec();
    m.solve_in_place(&mut x);
    x
}

#[test]
fn tiled_factor_solves_like_the_row_dot_factor() {
    for &(n, bw) in &[(1, 3), (5, 1), (9, 2), (13, 5), (40, 11), (63, 8), (101, 105), (230, 21), (331, 32)] {
        let (a, dense) = matrix(n, bw, (n * 31 + bw) as u64);
        let (mut row_dot, mut tiled) = (a.clone(), a.clone());
        row_dot.factor_with(Factorisation::RowDot).unwrap();
        tiled.factor_with(Factorisation::Tiled).unwrap();
        let b: Vec<f64> = (0..n).map(|k| ((k * 37) % 11) as f64 - 5.0).collect();
        let (x1, x2) = (solve(&row_dot, &b), solve(&tiled, &b));
        let scale = x1.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for k in 0..n {
            assert!((x1[k] - x2[k]).abs() <= 1e-12 * scale, "n {n} bw {bw} k {k}: {} vs {}", x1[k], x2[k]);
        }
        // And both solve the system: |A x - b| small against |A| |x|.
        for r in 0..n {
            let ax: f64 = (0..n).map(|c| dense[r][c] * x2[c]).sum();
            let size: f64 = (0..n).map(|c| (dense[r][c] * x2[c]).abs()).sum::<f64>() + b[r].abs();
            assert!((ax - b[r]).abs() <= 1e-12 * size, "n {n} bw {bw} row {r}: residual {}", ax - b[r]);
        }
    }
}

#[test]
fn tiled_factor_is_reproducible_bit_for_bit() {
    let (a, _) = matrix(230, 21, 5);
    let b: Vec<f64> = (0..230).map(|k| (k % 13) as f64).collect();
    let run = || {
        let mut m = a.clone();
        m.factor_with(Factorisation::Tiled).unwrap();
        solve(&m, &b)
    };
    let (x1, x2) = (run(), run());
    assert!(x1.iter().zip(&x2).all(|(p, q)| p.to_bits() == q.to_bits()));
}

#[test]
fn tiled_factor_reports_the_first_row_that_is_not_positive_definite() {
    let n = 50;
    let mut a = BandMatrix::zeros(n, 6);
    for r in 0..n {
        a.add(r, r, if r == 29 { -1.0 } else { 4.0 });
        if r > 0 {
            a.add(r, r - 1, 1.0);
        }
    }
    let (mut p, mut q) = (a.clone(), a);
    assert_eq!(p.factor_with(Factorisation::RowDot), Err(29));
    assert_eq!(q.factor_with(Factorisation::Tiled), Err(29));
}
