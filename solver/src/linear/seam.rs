//! The seam's types: the system a nonlinear method assembles, what a solve reports, how it
//! fails, and the trait every solver implements (module docs of [`super`]).

use crate::grid::{slot, Grid, CENTRE};

/// Nodes per parallel task of [`SymmetricSystem::add_cell_blocks`] (a fixed chunking: each
/// node's rows are its own, so the chunk sets only the grain).
const NODE_CHUNK: usize = 256;

/// Corner k of a cell sits at (DI[k], DJ[k]) from its lower-left node: the order of
/// [`Grid::corners`], (0,0), (1,0), (0,1), (1,1).
const DI: [i32; 4] = [0, 1, 0, 1];
const DJ: [i32; 4] = [0, 0, 1, 1];

/// A symmetric system on the node grid, stored by rows: for each dof, its couplings to the
/// dofs of the 9 nodes of its neighbourhood.
#[derive(Debug, Clone)]
pub struct SymmetricSystem {
    pub grid: Grid,
    /// 1 (one velocity component), 2 (u and v interleaved) or 3 (u, v, g).
    pub dofs_per_node: usize,
    /// Row r, neighbour slot k, component c at (r * 9 + k) * dofs_per_node + c.
    pub(super) entries: Vec<f64>,
    pub rhs: Vec<f64>,
    /// Dofs held at zero.
    pub fixed: Vec<bool>,
    /// Residual scale per dof, area (M/dt + D) (N per m/s): r / scale is a velocity (m/s), the
    /// velocity change the unbalanced force would make over one step against inertia and drag
    /// alone. Stopping on this scaled residual, not on the size of the last update, is what
    /// tells a converged solve from one that has stalled (see [`super::sor`]).
    pub scale: Vec<f64>,
    /// Nodes that are corners of a cell with stress (whose rows may couple to other nodes). The
    /// other nodes' rows are d x d blocks solved alone, and a direct solver leaves them out.
    pub(super) coupled: Vec<bool>,
}

/// Why a linear solve stopped.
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
    /// Iterations (sweeps) of an iterative solver; 0 for a direct one.
    pub iterations: u32,
    /// Largest scaled residual at the end (m/s) of an iterative solver, which stops on it. None
    /// for a direct one: it solves to round-off and does not evaluate the residual, a pass over
    /// the whole system that costs a noticeable share of a run and that nothing read;
    /// [`SymmetricSystem::scaled_residual`] gives it where a report wants it.
    pub residual: Option<f64>,
    pub reason: StopReason,
}

/// A linear solve that could not proceed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearError {
    /// The factorisation met a non-positive (or non-finite) pivot at this dof: the system is not
    /// positive definite in floating point.
    #[error("matrix not positive definite at unknown {dof}")]
    NotPositiveDefinite { dof: usize },
}

/// A linear solver. It may keep state between calls (a factorisation's storage, an analysed
/// sparsity pattern); its answer depends only on the system it is given.
pub trait LinearSolver: Send {
    /// Solve `sys` into `x` (which enters holding the initial guess of an iterative solver);
    /// fixed dofs come out as 0.
    fn solve(&mut self, sys: &SymmetricSystem, x: &mut [f64]) -> Result<LinearOutcome, LinearError>;
}

impl SymmetricSystem {
    pub fn new(grid: Grid, dofs_per_node: usize) -> SymmetricSystem {
        assert!((1..=3).contains(&dofs_per_node), "one to three dofs per node");
        let n = grid.nodes() * dofs_per_node;
        SymmetricSystem {
            grid,
            dofs_per_node,
            entries: vec![0.0; n * 9 * dofs_per_node],
            rhs: vec![0.0; n],
            fixed: vec![false; n],
            scale: vec![1.0; n],
            coupled: vec![false; grid.nodes()],
        }
    }

    /// Number of unknowns.
    pub fn dofs(&self) -> usize {
        self.rhs.len()
    }

    /// Zero the matrix and forget the couplings (rhs, fixed and scale are left as they are).
    pub fn clear(&mut self) {
        self.entries.iter_mut().for_each(|x| *x = 0.0);
        self.coupled.iter_mut().for_each(|c| *c = false);
    }

    /// Mark the corner nodes of a cell with stress as coupled (see the field's docs).
    pub fn couple_cell(&mut self, corners: [usize; 4]) {
        for n in corners {
            self.coupled[n] = true;
        }
    }

    pub fn is_coupled(&self, node: usize) -> bool {
        self.coupled[node]
    }

    /// The entry index of (r, c); c must be a dof of r's 9-point neighbourhood.
    #[inline]
    pub(super) fn at(&self, r: usize, c: usize) -> usize {
        let d = self.dofs_per_node;
        let (nr, nc) = (r / d, c / d);
        let s = self.grid.ny + 1;
        let (ir, jr) = (nr / s, nr % s);
        let (ic, jc) = (nc / s, nc % s);
        let (di, dj) = (ic as i32 - ir as i32, jc as i32 - jr as i32);
        debug_assert!(di.abs() <= 1 && dj.abs() <= 1, "dof {c} is not a neighbour of dof {r}");
        (r * 9 + slot(di, dj)) * d + c % d
    }

    /// Add `value` at (r, c) only (for assembly row by row).
    #[inline]
    pub fn add(&mut self, r: usize, c: usize, value: f64) {
        let k = self.at(r, c);
        self.entries[k] += value;
    }

    /// Finite-element assembly of a cell: add `value` at (r, c) and, if they differ, (c, r),
    /// where r and c are the cell's local dofs (corner k % 4 of [`Grid::corners`], component
    /// k / 4, 0 = u, 1 = v) of a system with two or three dofs a node. The same entries as [`SymmetricSystem::add_symmetric`] on the
    /// global dofs, without the index arithmetic (the corners' relative slots are fixed).
    #[inline]
    pub fn add_cell_pair(&mut self, corners: &[usize; 4], r: usize, c: usize, value: f64) {
        let d = self.dofs_per_node;
        debug_assert!(d >= 2);
        // Slot of corner b seen from corner a.
        let (a, b) = (r % 4, c % 4);
        let (ra, cb) = (d * corners[a] + r / 4, d * corners[b] + c / 4);
        let forward = slot(DI[b] - DI[a], DJ[b] - DJ[a]);
        self.entries[(ra * 9 + forward) * d + c / 4] += value;
        if ra != cb {
            let back = slot(DI[a] - DI[b], DJ[a] - DJ[b]);
            self.entries[(cb * 9 + back) * d + r / 4] += value;
        }
    }

    /// Finite-element assembly of every cell's block at once: `blocks[c]` holds cell c's values
    /// for the local pairs `pairs` (as [`SymmetricSystem::add_cell_pair`] takes them, each
    /// global entry of the cell once), None for a cell without stress. Gathered row by row in
    /// parallel (rayon, fixed chunks of nodes, each writing only its own rows): a node's rows add
    /// the blocks of its up to four cells in increasing cell order, the order in which
    /// `add_cell_pair` over the cells in order adds them, so every entry sums the same terms in
    /// the same order as that scatter, whatever the thread count. Zero values are skipped, as
    /// the scatter skips them. Marks the corners of each cell with a block as coupled.
    pub fn add_cell_blocks<const P: usize>(&mut self, blocks: &[Option<[f64; P]>], pairs: &[(usize, usize); P]) {
        use rayon::prelude::*;
        let d = self.dofs_per_node;
        let g = self.grid;
        assert!(d >= 2 && blocks.len() == g.cells(), "a block per cell of a system with u and v");
        // For each corner, the entries of the block in that corner's rows: (pair, row
        // component, neighbour slot, column component).
        let mut rows_of: [Vec<(usize, usize, usize, usize)>; 4] = Default::default();
        for (k, &(r, c)) in pairs.iter().enumerate() {
            let (a, b) = (r % 4, c % 4);
            rows_of[a].push((k, r / 4, slot(DI[b] - DI[a], DJ[b] - DJ[a]), c / 4));
            if r != c {
                rows_of[b].push((k, c / 4, slot(DI[a] - DI[b], DJ[a] - DJ[b]), r / 4));
            }
        }
        let stride = 9 * d * d;
        self.entries
            .par_chunks_mut(NODE_CHUNK * stride)
            .zip(self.coupled.par_chunks_mut(NODE_CHUNK))
            .enumerate()
            .for_each(|(chunk, (rows, coupled))| {
                for (local, flag) in coupled.iter_mut().enumerate() {
                    let (i, j) = g.node_ij(chunk * NODE_CHUNK + local);
                    // The node's cells in increasing cell index (i ny + j), and its corner in each.
                    let cells = [
                        (i.wrapping_sub(1), j.wrapping_sub(1), 3),
                        (i.wrapping_sub(1), j, 1),
                        (i, j.wrapping_sub(1), 2),
                        (i, j, 0),
                    ];
                    for (ci, cj, corner) in cells {
                        if ci >= g.nx || cj >= g.ny {
                            continue;
                        }
                        let Some(block) = &blocks[g.cell(ci, cj)] else { continue };
                        *flag = true;
                        let base = local * stride;
                        for &(k, rc, s, cc) in &rows_of[corner] {
                            if block[k] != 0.0 {
                                rows[base + (rc * 9 + s) * d + cc] += block[k];
                            }
                        }
                    }
                }
            });
    }

    /// Add `value` at (r, c) and, if c != r, at (c, r).
    #[inline]
    pub fn add_symmetric(&mut self, r: usize, c: usize, value: f64) {
        self.add(r, c, value);
        if r != c {
            self.add(c, r, value);
        }
    }

    #[inline]
    pub fn get(&self, r: usize, c: usize) -> f64 {
        self.entries[self.at(r, c)]
    }

    /// Row r of a one-dof system as its 9-point stencil (slot order of [`crate::grid::slot`]).
    pub fn stencil_mut(&mut self, r: usize) -> &mut [f64] {
        assert_eq!(self.dofs_per_node, 1, "a stencil row is a one-dof system's");
        &mut self.entries[r * 9..r * 9 + 9]
    }

    /// The diagonal entry of row r.
    #[inline]
    pub fn diagonal(&self, r: usize) -> f64 {
        let d = self.dofs_per_node;
        self.entries[(r * 9 + CENTRE) * d + r % d]
    }

    /// Call `f(column dof, value)` for each off-diagonal entry of row r, in-grid neighbours
    /// only, in slot order then component order. Explicit loops rather than an iterator of
    /// nested `flat_map`s, which profiled markedly slower in the row product; the SOR sweep and
    /// the band fill walk every row the same way.
    #[inline]
    pub fn for_each_off_diagonal(&self, r: usize, mut f: impl FnMut(usize, f64)) {
        let d = self.dofs_per_node;
        let g = self.grid;
        let (i, j) = g.node_ij(r / d);
        for di in -1i32..=1 {
            let ni = i as i32 + di;
            if ni < 0 || ni > g.nx as i32 {
                continue;
            }
            for dj in -1i32..=1 {
                let nj = j as i32 + dj;
                if nj < 0 || nj > g.ny as i32 {
                    continue;
                }
                let node = g.node(ni as usize, nj as usize);
                let base = (r * 9 + slot(di, dj)) * d;
                for c in 0..d {
                    let col = node * d + c;
                    if col != r {
                        f(col, self.entries[base + c]);
                    }
                }
            }
        }
    }

    /// (A x)_r over the free columns: the diagonal term, then the off-diagonal ones in the order
    /// of [`SymmetricSystem::for_each_off_diagonal`].
    #[inline]
    pub fn apply_row(&self, r: usize, x: &[f64]) -> f64 {
        let mut acc = self.diagonal(r) * x[r];
        self.for_each_off_diagonal(r, |c, a| {
            if !self.fixed[c] {
                acc += a * x[c];
            }
        });
        acc
    }

    /// Largest scaled residual |b - A x| / scale over free dofs (m/s), and where.
    pub fn scaled_residual(&self, x: &[f64]) -> (f64, usize) {
        let mut worst = (0.0, 0);
        for r in 0..x.len() {
            if self.fixed[r] {
                continue;
            }
            let res = (self.rhs[r] - self.apply_row(r, x)).abs() / self.scale[r];
            if res > worst.0 || res.is_nan() {
                worst = (res, r);
            }
        }
        worst
    }
}
