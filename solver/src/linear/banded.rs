//! Banded Cholesky factorisation. With nodes numbered j fastest, every coupling lies within
//! `ny + 2` nodes of the diagonal, so an n-unknown system with half bandwidth b costs about
//! n b^2 / 2 multiply-adds and is solved to round-off. Only the node columns that hold a
//! coupled node are factorised; elsewhere there is no viscous coupling and each node's d x d
//! block is solved alone. (Hand-written: some 60 lines; no crate we know offers a banded SPD
//! factor without a large dependency.)

use super::seam::{LinearError, LinearOutcome, LinearSolver, StopReason, SymmetricSystem};
pub use crate::settings::Factorisation;

/// Rows per block of the tiled factorisation; every row stores `ROW_BLOCK - 1` zeros before its
/// band so that a block's rows can share one range of k (see `PAD`).
pub const ROW_BLOCK: usize = 4;
const COL_TILE: usize = 2;
/// Zeros stored before each row's band: ROW_BLOCK - 1 for the rows of a block to share k0, and
/// COL_TILE - 1 more for the first column tile, which may start one column before k0.
const PAD: usize = ROW_BLOCK + COL_TILE - 2;

/// A symmetric band matrix stored by rows of its lower part: row r holds columns
/// r - bw - PAD ..= r (the first PAD always zero). Factorised in place into its Cholesky
/// factor L. The rows are padded to a whole number of row blocks with identity rows.
#[derive(Debug, Clone)]
pub struct BandMatrix {
    pub n: usize,
    pub bw: usize,
    rows: usize,
    data: Vec<f64>,
}

impl BandMatrix {
    pub fn zeros(n: usize, bw: usize) -> BandMatrix {
        let rows = n.div_ceil(ROW_BLOCK) * ROW_BLOCK;
        let mut m = BandMatrix { n, bw, rows, data: vec![0.0; rows * (bw + 1 + PAD)] };
        m.clear();
        m
    }

    pub fn clear(&mut self) {
        self.data.iter_mut().for_each(|x| *x = 0.0);
        for r in self.n..self.rows {
            let k = self.at(r, r);
            self.data[k] = 1.0;
        }
    }

    /// Row r's base: entry (r, c) is at base + c.
    #[inline]
    fn base(&self, r: usize) -> usize {
        r * (self.bw + 1 + PAD) + self.bw + PAD - r
    }

    #[inline]
    fn at(&self, r: usize, c: usize) -> usize {
        self.base(r) + c
    }

    /// Add `value` at (r, c) of the lower part (c <= r, r - c <= bw).
    #[inline]
    pub fn add(&mut self, r: usize, c: usize, value: f64) {
        debug_assert!(c <= r && r - c <= self.bw);
        let k = self.at(r, c);
        self.data[k] += value;
    }

    pub fn set_identity_row(&mut self, r: usize) {
        let w = self.bw + 1 + PAD;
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

    /// Cholesky in place by the row-dot method; Err(row) where the matrix is not positive
    /// definite.
    pub fn factor(&mut self) -> Result<(), usize> {
        self.factor_with(Factorisation::RowDot)
    }

    pub fn factor_with(&mut self, method: Factorisation) -> Result<(), usize> {
        match method {
            Factorisation::RowDot => self.factor_row_dot(),
            Factorisation::Tiled => self.factor_tiled(),
        }
    }

    fn factor_row_dot(&mut self) -> Result<(), usize> {
        let bw = self.bw;
        for r in 0..self.n {
            let lo = r.saturating_sub(bw);
            let ri = self.base(r);
            for c in lo..=r {
                let k0 = lo.max(c.saturating_sub(bw));
                let ci = self.base(c);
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

    /// The tiled factorisation (see [`Factorisation::Tiled`]). For a block of rows r0..r0+4,
    /// every entry (r, c) is A(r, c) - sum_k L(r, k) L(c, k) over k from the block's first band
    /// column k0 = r0 - bw (the padding makes the extra terms exact zeros) to c: the part
    /// k < c0 of a 4 x 2 tile of columns c0, c0 + 1 in [`tile`], the few k in c0..c
    /// afterwards, in a fixed order.
    fn factor_tiled(&mut self) -> Result<(), usize> {
        let bw = self.bw;
        for r0 in (0..self.rows).step_by(ROW_BLOCK) {
            let k0 = r0.saturating_sub(bw);
            let rb: [usize; ROW_BLOCK] = std::array::from_fn(|i| self.base(r0 + i));
            // Off-diagonal tiles, aligned so that the last one ends at r0.
            let mut c0 = r0 - (r0 - k0).div_ceil(COL_TILE) * COL_TILE;
            while c0 < r0 {
                let cb: [usize; COL_TILE] = std::array::from_fn(|j| self.base(c0 + j));
                let acc = tile(&self.data, &rb, &cb, k0, c0.max(k0));
                for (i, &ri) in rb.iter().enumerate() {
                    for (j, &ci) in cb.iter().enumerate() {
                        let c = c0 + j;
                        let mut s = self.data[ri + c] - acc[i][j];
                        for k in c0..c {
                            s -= self.data[ri + k] * self.data[ci + k];
                        }
                        self.data[ri + c] = s / self.data[ci + c];
                    }
                }
                c0 += COL_TILE;
            }
            // The diagonal block: two 4 x 2 tiles for k < r0, then column by column.
            let lo: [usize; 2] = [self.base(r0), self.base(r0 + 1)];
            let hi: [usize; 2] = [self.base(r0 + 2), self.base(r0 + 3)];
            let a0 = tile(&self.data, &rb, &lo, k0, r0);
            let a1 = tile(&self.data, &rb, &hi, k0, r0);
            for j in 0..ROW_BLOCK {
                let c = r0 + j;
                let ci = rb[j];
                for i in j..ROW_BLOCK {
                    let ri = rb[i];
                    let common = if j < 2 { a0[i][j] } else { a1[i][j - 2] };
                    let mut s = self.data[ri + c] - common;
                    for k in r0..c {
                        s -= self.data[ri + k] * self.data[ci + k];
                    }
                    if i == j {
                        if !(s > 0.0 && s.is_finite()) {
                            return Err(c);
                        }
                        self.data[ri + c] = s.sqrt();
                    } else {
                        self.data[ri + c] = s / self.data[ci + c];
                    }
                }
            }
        }
        Ok(())
    }

    /// Solve L L^T x = b in place, after [`BandMatrix::factor`].
    pub fn solve_in_place(&self, x: &mut [f64]) {
        let bw = self.bw;
        for r in 0..self.n {
            let lo = r.saturating_sub(bw);
            let ri = self.base(r);
            let s = dot(&self.data[ri + lo..ri + r], &x[lo..r]);
            x[r] = (x[r] - s) / self.data[ri + r];
        }
        for r in (0..self.n).rev() {
            let ri = self.base(r);
            x[r] /= self.data[ri + r];
            let xr = x[r];
            let lo = r.saturating_sub(bw);
            for (k, l) in (lo..r).zip(&self.data[ri + lo..ri + r]) {
                x[k] -= l * xr;
            }
        }
    }
}

/// acc[i][j] = sum over k in k0..k1 of L(row i, k) L(col j, k), rows and columns given by their
/// bases. Two partial sums per entry (even and odd k - k0, one SSE2 register), added at the end
/// with the odd tail: a fixed order, the same in [`pair_sums`] on every target.
#[inline(always)]
fn tile(
    data: &[f64],
    rows: &[usize; ROW_BLOCK],
    cols: &[usize; COL_TILE],
    k0: usize,
    k1: usize,
) -> [[f64; COL_TILE]; ROW_BLOCK] {
    let n = k1.saturating_sub(k0);
    let a: [&[f64]; ROW_BLOCK] = std::array::from_fn(|i| &data[rows[i] + k0..rows[i] + k0 + n]);
    let b: [&[f64]; COL_TILE] = std::array::from_fn(|j| &data[cols[j] + k0..cols[j] + k0 + n]);
    let acc = pair_sums(&a, &b, n / 2);
    let mut out = [[0.0; COL_TILE]; ROW_BLOCK];
    for i in 0..ROW_BLOCK {
        for j in 0..COL_TILE {
            let mut s = acc[i][j][0] + acc[i][j][1];
            if n % 2 == 1 {
                s += a[i][n - 1] * b[j][n - 1];
            }
            out[i][j] = s;
        }
    }
    out
}

/// acc[i][j][l] = sum over p < pairs of a[i][2p + l] b[j][2p + l], in order of p. On x86-64 with
/// SSE2 (part of the baseline target, so no run-time detection and no machine-specific path):
/// one 2-lane register per (i, j); each lane's multiply and add are the same IEEE operations,
/// in the same order, as the portable loop below, so both give the same bits.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn pair_sums(a: &[&[f64]; ROW_BLOCK], b: &[&[f64]; COL_TILE], pairs: usize) -> [[[f64; 2]; COL_TILE]; ROW_BLOCK] {
    use std::arch::x86_64::{__m128d, _mm_add_pd, _mm_loadu_pd, _mm_mul_pd, _mm_setzero_pd, _mm_storeu_pd};
    assert!(a.iter().chain(b.iter()).all(|s| s.len() >= 2 * pairs));
    let pa: [*const f64; ROW_BLOCK] = std::array::from_fn(|i| a[i].as_ptr());
    let pb: [*const f64; COL_TILE] = std::array::from_fn(|j| b[j].as_ptr());
    let mut acc: [[__m128d; COL_TILE]; ROW_BLOCK] = [[unsafe { _mm_setzero_pd() }; COL_TILE]; ROW_BLOCK];
    for p in 0..pairs {
        // SAFETY: every slice holds at least 2 * pairs values (asserted above) and 2p + 1 <
        // 2 * pairs; unaligned loads.
        let bv: [__m128d; COL_TILE] = std::array::from_fn(|j| unsafe { _mm_loadu_pd(pb[j].add(2 * p)) });
        for i in 0..ROW_BLOCK {
            let av = unsafe { _mm_loadu_pd(pa[i].add(2 * p)) };
            for j in 0..COL_TILE {
                // SAFETY: SSE2 is part of every x86-64 target.
                acc[i][j] = unsafe { _mm_add_pd(acc[i][j], _mm_mul_pd(av, bv[j])) };
            }
        }
    }
    let mut out = [[[0.0; 2]; COL_TILE]; ROW_BLOCK];
    for i in 0..ROW_BLOCK {
        for j in 0..COL_TILE {
            // SAFETY: out[i][j] has room for two f64.
            unsafe { _mm_storeu_pd(out[i][j].as_mut_ptr(), acc[i][j]) };
        }
    }
    out
}

#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
fn pair_sums(a: &[&[f64]; ROW_BLOCK], b: &[&[f64]; COL_TILE], pairs: usize) -> [[[f64; 2]; COL_TILE]; ROW_BLOCK] {
    let mut acc = [[[0.0f64; 2]; COL_TILE]; ROW_BLOCK];
    for p in 0..pairs {
        for i in 0..ROW_BLOCK {
            for j in 0..COL_TILE {
                for l in 0..2 {
                    acc[i][j][l] += a[i][2 * p + l] * b[j][2 * p + l];
                }
            }
        }
    }
    acc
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

/// The banded direct solver of the seam in [`super`]: the band spans the node columns from the
/// first to the last coupled node; nodes outside it are solved as independent d x d blocks.
/// The band's storage is kept between calls of the same size.
#[derive(Debug, Clone)]
pub struct BandedCholesky {
    method: Factorisation,
    band: Option<BandMatrix>,
}

impl BandedCholesky {
    pub fn new(method: Factorisation) -> BandedCholesky {
        BandedCholesky { method, band: None }
    }
}

impl LinearSolver for BandedCholesky {
    fn solve(&mut self, sys: &SymmetricSystem, x: &mut [f64]) -> Result<LinearOutcome, LinearError> {
        let d = sys.dofs_per_node;
        let g = sys.grid;
        let stride = g.ny + 1;
        for n in 0..g.nodes() {
            solve_node_block(sys, n, &mut x[d * n..d * (n + 1)]);
        }
        if let Some((i0, i1)) = coupled_columns(sys) {
            let (start, end) = (d * i0 * stride, d * (i1 + 1) * stride);
            let bw = d * (stride + 2) - 1;
            let a = match &mut self.band {
                Some(a) if a.n == end - start && a.bw == bw => {
                    a.clear();
                    a
                }
                slot => slot.insert(BandMatrix::zeros(end - start, bw)),
            };
            for dof in start..end {
                let r = dof - start;
                if sys.fixed[dof] {
                    a.set_identity_row(r);
                    continue;
                }
                a.add(r, r, sys.diagonal(dof));
                sys.for_each_off_diagonal(dof, |c, v| {
                    if c < dof && c >= start && !sys.fixed[c] {
                        a.add(r, c - start, v);
                    }
                });
            }
            a.factor_with(self.method).map_err(|r| LinearError::NotPositiveDefinite { dof: start + r })?;
            let y = &mut x[start..end];
            for (r, yr) in y.iter_mut().enumerate() {
                *yr = if sys.fixed[start + r] { 0.0 } else { sys.rhs[start + r] };
            }
            a.solve_in_place(y);
        }
        Ok(LinearOutcome { iterations: 0, residual: None, reason: StopReason::Direct })
    }
}

/// The first and last node column holding a coupled node, or `None` if none is.
fn coupled_columns(sys: &SymmetricSystem) -> Option<(usize, usize)> {
    let g = sys.grid;
    let stride = g.ny + 1;
    let coupled = |i: usize| (0..stride).any(|j| sys.is_coupled(i * stride + j));
    let lo = (0..=g.nx).find(|&i| coupled(i))?;
    let hi = (0..=g.nx).rev().find(|&i| coupled(i))?;
    Some((lo, hi))
}

/// Node n's d x d diagonal block solved alone into `x` (fixed components are 0). A node that
/// is not coupled has no cell with stress, so a third (g) dof there is fixed.
pub(super) fn solve_node_block(sys: &SymmetricSystem, n: usize, x: &mut [f64]) {
    let fixed = |r: usize| sys.fixed[r];
    let d = sys.dofs_per_node;
    if d == 1 {
        x[0] = if fixed(n) { 0.0 } else { sys.rhs[n] / sys.diagonal(n) };
        return;
    }
    let (ru, rv) = (d * n, d * n + 1);
    let (huu, hvv, huv) = (sys.diagonal(ru), sys.diagonal(rv), sys.get(rv, ru));
    let (bu, bv) = (sys.rhs[ru], sys.rhs[rv]);
    (x[0], x[1]) = match (fixed(ru), fixed(rv)) {
        (true, true) => (0.0, 0.0),
        (true, false) => (0.0, bv / hvv),
        (false, true) => (bu / huu, 0.0),
        (false, false) => {
            let det = huu * hvv - huv * huv;
            ((hvv * bu - huv * bv) / det, (huu * bv - huv * bu) / det)
        }
    };
    if d == 3 {
        debug_assert!(fixed(d * n + 2), "a node without stress has no free g");
        x[2] = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The SSE2 kernel and the portable loop sum the same products in the same order.
    #[test]
    fn pair_sums_are_the_same_bits_as_the_portable_loop() {
        let n = 37;
        let rows: Vec<Vec<f64>> = (0..ROW_BLOCK + COL_TILE)
            .map(|i| (0..n).map(|k| (((i * 131 + k * 71) % 97) as f64 / 7.0 - 6.5) * 1.1f64.powi(k as i32)).collect())
            .collect();
        let a: [&[f64]; ROW_BLOCK] = std::array::from_fn(|i| rows[i].as_slice());
        let b: [&[f64]; COL_TILE] = std::array::from_fn(|j| rows[ROW_BLOCK + j].as_slice());
        let fast = pair_sums(&a, &b, n / 2);
        let mut slow = [[[0.0f64; 2]; COL_TILE]; ROW_BLOCK];
        for p in 0..n / 2 {
            for i in 0..ROW_BLOCK {
                for j in 0..COL_TILE {
                    for l in 0..2 {
                        slow[i][j][l] += a[i][2 * p + l] * b[j][2 * p + l];
                    }
                }
            }
        }
        for i in 0..ROW_BLOCK {
            for j in 0..COL_TILE {
                for l in 0..2 {
                    assert_eq!(fast[i][j][l].to_bits(), slow[i][j][l].to_bits());
                }
            }
        }
    }
}
