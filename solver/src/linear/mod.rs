//! Linear solvers for one decoupled system of App. B: (diag(area (M/dt + D)) + K) x = b on the
//! velocity nodes, with fixed (Dirichlet, x = 0) nodes at the structure mask and, for v, at the
//! walls. The operator is symmetric positive definite (K is the Q1 viscous operator).

pub mod banded;
pub mod sor;
pub mod sparse;

use crate::grid::Grid;
use crate::stress_divergence::{slot, CENTRE};

/// One assembled system on the node grid.
#[derive(Debug, Clone)]
pub struct NodeSystem {
    pub grid: Grid,
    /// 9-point stencil per node, including the diagonal inertia and drag.
    pub stencil: Vec<[f64; 9]>,
    pub rhs: Vec<f64>,
    /// Nodes held at zero.
    pub fixed: Vec<bool>,
    /// Residual scale per node, area (M/dt + D) (N per m/s): r / scale is a velocity (m/s),
    /// the velocity change the unbalanced force would make over one step against inertia and
    /// drag alone (NOTES.md, "stop on a scaled residual").
    pub scale: Vec<f64>,
}

/// Why an iterative solve stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    Converged,
    IterationLimit,
    /// A direct factorisation: solved to round-off.
    Direct,
}

/// What one linear solve did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearOutcome {
    pub sweeps: u32,
    /// Largest scaled residual at the end (m/s).
    pub residual: f64,
    pub reason: StopReason,
}

impl NodeSystem {
    /// The neighbours of node n as (flat index, stencil slot), in-grid only.
    #[inline]
    pub fn neighbours(&self, n: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let g = &self.grid;
        let (i, j) = g.node_ij(n);
        (-1i32..=1).flat_map(move |di| {
            (-1i32..=1).filter_map(move |dj| {
                let (ni, nj) = (i as i32 + di, j as i32 + dj);
                if (di, dj) == (0, 0) || ni < 0 || nj < 0 || ni > g.nx as i32 || nj > g.ny as i32 {
                    None
                } else {
                    Some((g.node(ni as usize, nj as usize), slot(di, dj)))
                }
            })
        })
    }

    /// Largest scaled residual |b - A x| / scale over free nodes (m/s), and where.
    pub fn scaled_residual(&self, x: &[f64]) -> (f64, usize) {
        let mut worst = (0.0, 0);
        for n in 0..x.len() {
            if self.fixed[n] {
                continue;
            }
            let r = (self.rhs[n] - self.apply_row(n, x)).abs() / self.scale[n];
            if r > worst.0 || r.is_nan() {
                worst = (r, n);
            }
        }
        worst
    }

    #[inline]
    pub fn apply_row(&self, n: usize, x: &[f64]) -> f64 {
        let s = &self.stencil[n];
        let mut acc = s[CENTRE] * x[n];
        for (m, k) in self.neighbours(n) {
            if !self.fixed[m] {
                acc += s[k] * x[m];
            }
        }
        acc
    }
}
