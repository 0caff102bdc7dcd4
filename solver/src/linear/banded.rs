//! Banded Cholesky factorisation. With nodes numbered j fastest, every coupling lies within
//! `ny + 2` nodes of the diagonal, so an n-unknown system with half bandwidth b costs about
//! n b^2 / 2 multiply-adds and is solved to round-off. Only the node columns that touch ice
//! are factorised; elsewhere there is no viscous coupling and each node is solved alone.
//! (Hand-written: some 60 lines; no crate we know offers a banded SPD factor without a large
//! dependency.)

use super::{LinearOutcome, NodeSystem, StopReason};
use crate::stress_divergence::CENTRE;

/// A symmetric band matrix stored by rows of its lower part: row r holds columns
/// r - bw ..= r at positions 0 ..= bw. Factorised in place into its Cholesky factor L.
#[derive(Debug, Clone)]
pub struct BandMatrix {
    pub n: usize,
    pub bw: usize,
    data: Vec<f64>,
}

impl BandMatrix {
    pub fn zeros(n: usize, bw: usize) -> BandMatrix {
        BandMatrix { n, bw, data: vec![0.0; n * (bw + 1)] }
    }

    pub fn clear(&mut self) {
        self.data.iter_mut().for_each(|x| *x = 0.0);
    }

    #[inline]
    fn at(&self, r: usize, c: usize) -> usize {
        r * (self.bw + 1) + self.bw + c - r
    }

    /// Add `value` at (r, c) of the lower part (c <= r, r - c <= bw).
    #[inline]
    pub fn add(&mut self, r: usize, c: usize, value: f64) {
        debug_assert!(c <= r && r - c <= self.bw);
        let k = self.at(r, c);
        self.data[k] += value;
    }

    pub fn set_identity_row(&mut self, r: usize) {
        let w = self.bw + 1;
        self.data[r * w..(r + 1) * w].iter_mut().for_each(|x| *x = 0.0);
        let k = self.at(r, r);
        self.data[k] = 1.0;
    }

    /// Zero column c below the diagonal (for a fixed unknown whose row is the identity).
    pub fn clear_column(&mut self, c: usize) {
        for r in c + 1..(c + self.bw + 1).min(self.n) {
            let k = self.at(r, c);
            self.data[k] = 0.0;
        }
    }

    /// Cholesky in place; Err(row) where the matrix is not positive definite.
    pub fn factor(&mut self) -> Result<(), usize> {
        let (bw, w) = (self.bw, self.bw + 1);
        for r in 0..self.n {
            let lo = r.saturating_sub(bw);
            for c in lo..=r {
                let k0 = lo.max(c.saturating_sub(bw));
                let (ri, ci) = (r * w + bw - r, c * w + bw - c);
                let mut s = self.data[ri + c];
                s -= dot(&self.data[ri + k0..ri + c], &self.data[ci + k0..ci + c]);
                if c == r {
                    if !(s > 0.0 && s.is_finite()) {
                        return Err(r);
                    }
                    self.data[ri + c] = s.sqrt();
                } else {
                    self.data[ri + c] = s / self.data[ci + c];
                }
            }
        }
        Ok(())
    }

    /// Solve L L^T x = b in place, after [`BandMatrix::factor`].
    pub fn solve_in_place(&self, x: &mut [f64]) {
        let (bw, w) = (self.bw, self.bw + 1);
        for r in 0..self.n {
            let lo = r.saturating_sub(bw);
            let ri = r * w + bw - r;
            let s = dot(&self.data[ri + lo..ri + r], &x[lo..r]);
            x[r] = (x[r] - s) / self.data[ri + r];
        }
        for r in (0..self.n).rev() {
            let ri = r * w + bw - r;
            x[r] /= self.data[ri + r];
            let xr = x[r];
            let lo = r.saturating_sub(bw);
            for (k, l) in (lo..r).zip(&self.data[ri + lo..ri + r]) {
                x[k] -= l * xr;
            }
        }
    }
}

/// Dot product with four independent partial sums, so that the compiler can vectorise it
/// (a single running sum cannot be reordered). The order is fixed, so results are the same on
/// every run and thread count.
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let chunks = n / 4;
    for k in 0..chunks {
        for l in 0..4 {
            acc[l] += a[4 * k + l] * b[4 * k + l];
        }
    }
    let mut tail = 0.0;
    for k in 4 * chunks..n {
        tail += a[k] * b[k];
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Factor and solve one node system; Err(node) if it is not positive definite.
pub fn solve(sys: &NodeSystem, x: &mut [f64], active_columns: Option<(usize, usize)>) -> Result<LinearOutcome, usize> {
    let stride = sys.grid.ny + 1;
    for n in 0..x.len() {
        x[n] = if sys.fixed[n] { 0.0 } else { sys.rhs[n] / sys.stencil[n][CENTRE] };
    }
    if let Some((i0, i1)) = active_columns {
        let (start, end) = (i0 * stride, (i1 + 1) * stride);
        let mut a = BandMatrix::zeros(end - start, stride + 1);
        for node in start..end {
            let r = node - start;
            if sys.fixed[node] {
                a.set_identity_row(r);
                continue;
            }
            a.add(r, r, sys.stencil[node][CENTRE]);
            for (m, k) in sys.neighbours(node) {
                if m < node && m >= start && !sys.fixed[m] {
                    a.add(r, m - start, sys.stencil[node][k]);
                }
            }
        }
        a.factor().map_err(|r| start + r)?;
        let y = &mut x[start..end];
        for (r, yr) in y.iter_mut().enumerate() {
            *yr = if sys.fixed[start + r] { 0.0 } else { sys.rhs[start + r] };
        }
        a.solve_in_place(y);
    }
    let residual = sys.scaled_residual(x).0;
    Ok(LinearOutcome { sweeps: 0, residual, reason: StopReason::Direct })
}
