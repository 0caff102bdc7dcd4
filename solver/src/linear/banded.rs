//! Banded Cholesky factorisation of the node systems. With nodes numbered j fastest, every
//! coupling lies within `ny + 2` of the diagonal, so the factor of an n-node system costs about
//! n (ny+2)^2 / 2 multiply-adds and is exact to round-off. Only the columns of nodes that touch
//! ice are factorised; the rest of the grid has no viscous coupling and is solved node by node.
//! (Hand-written: 50 lines, and no crate we know offers a banded SPD factor without a large
//! dependency.)

use super::{LinearOutcome, NodeSystem, StopReason};
use crate::stress_divergence::CENTRE;

/// Factor and solve; returns an error naming the node if the matrix is not positive definite.
pub fn solve(sys: &NodeSystem, x: &mut [f64], active_columns: Option<(usize, usize)>) -> Result<LinearOutcome, usize> {
    let g = sys.grid;
    let stride = g.ny + 1;
    for n in 0..x.len() {
        x[n] = if sys.fixed[n] { 0.0 } else { sys.rhs[n] / sys.stencil[n][CENTRE] };
    }
    if let Some((i0, i1)) = active_columns {
        let (start, end) = (i0 * stride, (i1 + 1) * stride);
        let n = end - start;
        let bw = stride + 1;
        let w = bw + 1;
        // Row r holds columns r - bw ..= r at positions 0 ..= bw.
        let mut l = vec![0.0; n * w];
        for r in 0..n {
            let node = start + r;
            let row = &mut l[r * w..(r + 1) * w];
            if sys.fixed[node] {
                row[bw] = 1.0;
                continue;
            }
            row[bw] = sys.stencil[node][CENTRE];
            for (m, k) in sys.neighbours(node) {
                if m < node && m >= start && !sys.fixed[m] {
                    row[bw - (node - m)] = sys.stencil[node][k];
                }
            }
        }
        for r in 0..n {
            let lo = r.saturating_sub(bw);
            for c in lo..=r {
                let k0 = lo.max(c.saturating_sub(bw));
                let (ri, ci) = (r * w + bw - r, c * w + bw - c);
                let mut s = l[ri + c];
                for k in k0..c {
                    s -= l[ri + k] * l[ci + k];
                }
                if c == r {
                    if !(s > 0.0) {
                        return Err(start + r);
                    }
                    l[ri + c] = s.sqrt();
                } else {
                    l[ri + c] = s / l[ci + c];
                }
            }
        }
        let mut y: Vec<f64> = (0..n).map(|r| if sys.fixed[start + r] { 0.0 } else { sys.rhs[start + r] }).collect();
        for r in 0..n {
            let lo = r.saturating_sub(bw);
            let ri = r * w + bw - r;
            let mut s = y[r];
            for k in lo..r {
                s -= l[ri + k] * y[k];
            }
            y[r] = s / l[ri + r];
        }
        for r in (0..n).rev() {
            y[r] /= l[r * w + bw];
            let yr = y[r];
            let lo = r.saturating_sub(bw);
            let ri = r * w + bw - r;
            for k in lo..r {
                y[k] -= l[ri + k] * yr;
            }
        }
        x[start..end].copy_from_slice(&y);
    }
    let residual = sys.scaled_residual(x).0;
    Ok(LinearOutcome { sweeps: 0, residual, reason: StopReason::Direct })
}
