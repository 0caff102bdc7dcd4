//! Sparse Cholesky factorisation of a symmetric positive definite system on the node grid with
//! `dofs_per_node` unknowns per node and the Q1 coupling of App. B (each node with its 8
//! neighbours), over a set of "active" unknowns (the others, fixed or solved elsewhere, are
//! left out). A fill-reducing ordering makes the factor cheaper than the band of
//! [`super::banded`]: on an m x n node grid banded Cholesky costs ~ m n^3 and nested dissection
//! ~ n^3 for n ~ m (George 1973, "Nested dissection of a regular finite element mesh", SIAM J.
//! Numer. Anal. 10; George & Liu 1981, "Computer Solution of Large Sparse Positive Definite
//! Systems", ch. 8).
//!
//! The symbolic analysis (ordering, elimination tree, supernodes) depends only on the active
//! set; it is done once and kept until the set changes. Each factorisation then only fills the
//! values in place (no allocation) and calls faer's supernodal numeric Cholesky (Ng & Peyton
//! 1993; faer's `SymbolicCholesky::factorize_numeric_llt`).
//!
//! Determinism: faer is built without its `rayon` feature and called with `Par::Seq`, so it runs
//! on the calling thread alone; its kernels sum in an order fixed by the matrix dimensions and
//! the symbolic structure (checked bit for bit, for factor storage at different addresses, in
//! this module's tests). They pick their SIMD width (up to AVX2 with FMA) once per machine, so
//! results are bit-identical run to run and for any thread count on one machine, but may
//! differ in the last bits between x86-64 machines with and without FMA.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::linalg::{amd, SupernodalThreshold};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side, Spec};

use crate::grid::Grid;

/// Fill-reducing ordering of the active unknowns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SparseOrdering {
    /// Geometric nested dissection of the node grid (see [`nested_dissection`]). Default: on
    /// the base-case tangent its factor has fewer nonzeros and factorises faster than AMD's
    /// (solver/benches/factorisation.rs).
    #[default]
    NestedDissection,
    /// Approximate minimum degree (Amestoy, Davis & Duff 1996), faer's implementation.
    Amd,
}

const NONE: u32 = u32::MAX;
/// Node sets of at most this many nodes are not dissected further: their dense block is small
/// and a separator there saves less than it costs in supernode overhead (tried 4-64 on the
/// base case; 16 was fastest, solver/benches/factorisation.rs).
pub const LEAF_NODES: usize = 16;

/// What one symbolic analysis found, for reports and benches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SparseStats {
    /// Active unknowns.
    pub unknowns: usize,
    /// Stored entries of the lower triangle of the matrix.
    pub matrix_nonzeros: usize,
    /// Stored values of the factor (supernodal: including the zeros inside supernodes).
    pub factor_values: usize,
    /// Whether faer chose the supernodal factorisation (else simplicial).
    pub supernodal: bool,
}

/// The cached analysis of one active set.
struct Analysis {
    nx: usize,
    ny: usize,
    dofs_per_node: usize,
    /// The key: which global unknowns are active.
    active: Vec<bool>,
    /// Ordered index -> global unknown.
    dof_of: Vec<u32>,
    /// Lower triangle of the ordered matrix, compressed by column, rows sorted.
    col_ptr: Vec<u32>,
    row_idx: Vec<u32>,
    values: Vec<f64>,
    /// Position in `values` of the coupling of unknown r with component b of its neighbour in
    /// stencil slot k, at [(r * 9 + k) * dofs_per_node + b] (NONE if either is not active).
    position: Vec<u32>,
    symbolic: SymbolicCholesky<u32>,
    factor: Vec<f64>,
    mem: MemBuffer,
    rhs: Vec<f64>,
    factored: bool,
}

/// Sparse Cholesky with a cached symbolic analysis; see the module docs.
#[derive(Default)]
pub struct SparseCholesky {
    pub ordering: SparseOrdering,
    /// faer's choice between its simplicial and supernodal factorisations (default: by the
    /// flops per factor entry).
    pub supernodal: SupernodalThreshold,
    analysis: Option<Box<Analysis>>,
    /// Symbolic analyses done so far (one per distinct active set seen in a row).
    pub analyses: u64,
}

impl std::fmt::Debug for SparseCholesky {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseCholesky")
            .field("ordering", &self.ordering)
            .field("analyses", &self.analyses)
            .field("stats", &self.stats())
            .finish()
    }
}

impl SparseCholesky {
    pub fn new(ordering: SparseOrdering) -> SparseCholesky {
        SparseCholesky { ordering, supernodal: SupernodalThreshold::AUTO, analysis: None, analyses: 0 }
    }

    /// Get ready for the values of a system on `grid` whose active unknowns (global index
    /// `node * dofs_per_node + component`) are those marked in `active`, and zero its values.
    /// The symbolic analysis is redone only if the active set differs from the last one.
    pub fn prepare(&mut self, grid: &Grid, dofs_per_node: usize, active: &[bool]) {
        assert_eq!(active.len(), grid.nodes() * dofs_per_node, "one active flag per unknown");
        let same = self.analysis.as_ref().is_some_and(|a| {
            a.nx == grid.nx && a.ny == grid.ny && a.dofs_per_node == dofs_per_node && a.active == active
        });
        if !same {
            let old = self.analysis.take();
            self.analysis =
                Some(Box::new(Analysis::new(grid, dofs_per_node, active, self.ordering, self.supernodal, old)));
            self.analyses += 1;
        }
        let a = self.analysis.as_mut().expect("analysed");
        a.values.iter_mut().for_each(|v| *v = 0.0);
        a.factored = false;
    }

    /// The analysis of the last [`SparseCholesky::prepare`].
    pub fn stats(&self) -> Option<SparseStats> {
        self.analysis.as_ref().map(|a| SparseStats {
            unknowns: a.dof_of.len(),
            matrix_nonzeros: a.row_idx.len(),
            factor_values: a.factor.len(),
            supernodal: matches!(a.symbolic.raw(), faer::sparse::linalg::cholesky::SymbolicCholeskyRaw::Supernodal(_)),
        })
    }

    /// Add `value` to the entry (r, c) (and so (c, r)) of the matrix, for active unknowns r, c
    /// of neighbouring (or the same) nodes. Give each off-diagonal pair once.
    #[inline]
    pub fn add(&mut self, r: usize, c: usize, value: f64) {
        let a = self.analysis.as_mut().expect("prepare before add");
        let k = a.slot_position(r, c);
        debug_assert!(k != NONE, "entry ({r}, {c}) is not in the pattern");
        a.values[k as usize] += value;
    }

    /// Factorise the assembled matrix. Err(global unknown) where it is not positive definite.
    pub fn factor(&mut self) -> Result<(), usize> {
        let a = self.analysis.as_mut().expect("prepare before factor");
        a.factor()
    }

    /// Solve A y = x[active] in place: the active entries of `x` (global numbering) are
    /// replaced by the solution, the others are left as they are.
    pub fn solve_in_place(&mut self, x: &mut [f64]) {
        let a = self.analysis.as_mut().expect("prepare before solve");
        assert!(a.factored, "factor before solve");
        a.solve_in_place(x);
    }
}

impl Analysis {
    fn new(
        grid: &Grid,
        dpn: usize,
        active: &[bool],
        ordering: SparseOrdering,
        supernodal: SupernodalThreshold,
        old: Option<Box<Analysis>>,
    ) -> Analysis {
        let nodes = grid.nodes();
        let ndof = nodes * dpn;
        // Active nodes: those with at least one active unknown.
        let mut active_nodes: Vec<usize> = (0..nodes).filter(|&n| (0..dpn).any(|c| active[n * dpn + c])).collect();
        let dof_of: Vec<u32> = match ordering {
            SparseOrdering::NestedDissection => {
                let mut order = Vec::with_capacity(active_nodes.len());
                nested_dissection(grid, &mut active_nodes, &mut order);
                order
                    .iter()
                    .flat_map(|&n| (0..dpn).map(move |c| n * dpn + c))
                    .filter(|&d| active[d])
                    .map(|d| d as u32)
                    .collect()
            }
            SparseOrdering::Amd => amd_order(grid, dpn, active),
        };
        let mut index_of = vec![NONE; ndof];
        for (p, &d) in dof_of.iter().enumerate() {
            index_of[d as usize] = p as u32;
        }
        // Lower triangle by column (row >= column in the ordered numbering), and where each
        // (unknown, slot, component) coupling and its mirror land in it.
        let n = dof_of.len();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(9 * dpn * n / 2 + n);
        let (mut position, mut factor) = old.map(|o| (o.position, o.factor)).unwrap_or_default();
        position.clear();
        position.resize(ndof * 9 * dpn, NONE);
        col_ptr.push(0u32);
        let mut rows: Vec<(u32, u32)> = Vec::with_capacity(9 * dpn);
        for p in 0..n {
            rows.clear();
            let d = dof_of[p] as usize;
            for (k, m) in neighbours(grid, d / dpn).into_iter().enumerate() {
                let Some(m) = m else { continue };
                for b in 0..dpn {
                    let q = index_of[m * dpn + b];
                    if q != NONE && q as usize >= p {
                        rows.push((q, (k * dpn + b) as u32));
                    }
                }
            }
            rows.sort_unstable();
            for &(q, kb) in &rows {
                let (k, b) = (kb as usize / dpn, kb as usize % dpn);
                let at = row_idx.len() as u32;
                let e = dof_of[q as usize] as usize;
                position[d * 9 * dpn + kb as usize] = at;
                position[(e * 9 + 8 - k) * dpn + d % dpn] = at;
                debug_assert_eq!(e, (neighbours(grid, d / dpn)[k].unwrap()) * dpn + b);
                row_idx.push(q);
            }
            col_ptr.push(row_idx.len() as u32);
        }
        // The ordering is ours (already applied): faer keeps it and picks simplicial or
        // supernodal by its flop-per-entry heuristic. Without a permutation to apply, its
        // symbolic analysis reads the upper triangle whatever the side named, so it is given
        // the transpose of our lower one.
        let (up_ptr, up_idx) = transpose(n, &col_ptr, &row_idx);
        let pattern = SymbolicSparseColMatRef::new_checked(n, n, &up_ptr, None, &up_idx);
        let symbolic = factorize_symbolic_cholesky(
            pattern,
            Side::Upper,
            SymmetricOrdering::Identity,
            CholeskySymbolicParams { supernodal_flop_ratio_threshold: supernodal, ..Default::default() },
        )
        .expect("symbolic Cholesky of a grid pattern");
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Spec::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        // Storage kept from the last analysis where there is one (no fresh pages to fault in).
        factor.clear();
        factor.resize(symbolic.len_val(), 0.0);
        let nnz = row_idx.len();
        Analysis {
            nx: grid.nx,
            ny: grid.ny,
            dofs_per_node: dpn,
            active: active.to_vec(),
            dof_of,
            col_ptr,
            row_idx,
            values: vec![0.0; nnz],
            position,
            symbolic,
            factor,
            mem: MemBuffer::new(req),
            rhs: vec![0.0; n],
            factored: false,
        }
    }

    #[inline]
    fn slot_position(&self, r: usize, c: usize) -> u32 {
        let dpn = self.dofs_per_node;
        let stride = self.ny + 1;
        let (nr, nc) = (r / dpn, c / dpn);
        let (ir, jr) = (nr / stride, nr % stride);
        let (ic, jc) = (nc / stride, nc % stride);
        let (di, dj) = (ic as isize - ir as isize, jc as isize - jr as isize);
        if di.abs() > 1 || dj.abs() > 1 {
            return NONE;
        }
        let k = ((di + 1) * 3 + (dj + 1)) as usize;
        self.position[(r * 9 + k) * dpn + c % dpn]
    }

    fn factor(&mut self) -> Result<(), usize> {
        let stack = MemStack::new(&mut self.mem);
        match numeric(&self.symbolic, &self.col_ptr, &self.row_idx, &self.values, &mut self.factor, stack) {
            Ok(()) => {
                self.factored = true;
                Ok(())
            }
            Err(index) => Err(self.dof_of[index] as usize),
        }
    }

    fn solve_in_place(&mut self, x: &mut [f64]) {
        for (y, &d) in self.rhs.iter_mut().zip(&self.dof_of) {
            *y = x[d as usize];
        }
        let n = self.rhs.len();
        let llt = LltRef::<u32, f64>::new(&self.symbolic, &self.factor);
        let stack = MemStack::new(&mut self.mem);
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut self.rhs, n, 1),
            Par::Seq,
            stack,
        );
        for (y, &d) in self.rhs.iter().zip(&self.dof_of) {
            x[d as usize] = *y;
        }
    }
}

/// faer's numeric supernodal (or simplicial) LL^T of the lower triangle given by column, in
/// the ordering of `symbolic`, into `factor`. Err(column) at a pivot that is not positive.
fn numeric(
    symbolic: &SymbolicCholesky<u32>,
    col_ptr: &[u32],
    row_idx: &[u32],
    values: &[f64],
    factor: &mut [f64],
    stack: &mut MemStack,
) -> Result<(), usize> {
    let n = col_ptr.len() - 1;
    let a = SparseColMatRef::new(SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx), values);
    symbolic
        .factorize_numeric_llt(factor, a, Side::Lower, LltRegularization::default(), Par::Seq, stack, Spec::default())
        .map(|_| ())
        .map_err(|LltError::NonPositivePivot { index }| index)
}

/// The transpose of an n x n pattern given by column (rows sorted): its rows come out sorted.
fn transpose(n: usize, col_ptr: &[u32], row_idx: &[u32]) -> (Vec<u32>, Vec<u32>) {
    let mut ptr = vec![0u32; n + 1];
    for &r in row_idx {
        ptr[r as usize + 1] += 1;
    }
    for k in 0..n {
        ptr[k + 1] += ptr[k];
    }
    let mut next = ptr.clone();
    let mut idx = vec![0u32; row_idx.len()];
    for c in 0..n {
        for &r in &row_idx[col_ptr[c] as usize..col_ptr[c + 1] as usize] {
            idx[next[r as usize] as usize] = c as u32;
            next[r as usize] += 1;
        }
    }
    (ptr, idx)
}

/// The 9 nodes around node n (itself included) in stencil-slot order (slot = (di+1) 3 + (dj+1),
/// as [`crate::stress_divergence::slot`]), None outside the grid.
#[inline]
fn neighbours(grid: &Grid, n: usize) -> [Option<usize>; 9] {
    let (i, j) = grid.node_ij(n);
    std::array::from_fn(|k| {
        let (ni, nj) = ((i + k / 3).checked_sub(1), (j + k % 3).checked_sub(1));
        match (ni, nj) {
            (Some(ni), Some(nj)) if ni <= grid.nx && nj <= grid.ny => Some(grid.node(ni, nj)),
            _ => None,
        }
    })
}

/// Geometric nested dissection of a set of grid nodes (George 1973): split the bounding
/// rectangle of the set along its longer side by the grid line through its middle; that line's
/// nodes separate the two halves (the 9-point coupling reaches one node across, no further),
/// so order each half recursively and the separator last. Sets of at most [`LEAF_NODES`] nodes
/// stay in grid order. Appends the nodes to `order`; `nodes` is reordered in the process.
pub fn nested_dissection(grid: &Grid, nodes: &mut [usize], order: &mut Vec<usize>) {
    if nodes.len() <= LEAF_NODES {
        nodes.sort_unstable();
        order.extend_from_slice(nodes);
        return;
    }
    let stride = grid.ny + 1;
    let (mut i0, mut i1, mut j0, mut j1) = (usize::MAX, 0, usize::MAX, 0);
    for &n in nodes.iter() {
        let (i, j) = (n / stride, n % stride);
        (i0, i1, j0, j1) = (i0.min(i), i1.max(i), j0.min(j), j1.max(j));
    }
    let along_i = i1 - i0 >= j1 - j0;
    let key = |n: usize| if along_i { n / stride } else { n % stride };
    let mid = if along_i { (i0 + i1) / 2 } else { (j0 + j1) / 2 };
    // Three-way partition into [below mid | on mid | above mid] (Dijkstra's flag).
    let (mut lt, mut at, mut gt) = (0, 0, nodes.len());
    while at < gt {
        let k = key(nodes[at]);
        if k < mid {
            nodes.swap(lt, at);
            lt += 1;
            at += 1;
        } else if k > mid {
            gt -= 1;
            nodes.swap(at, gt);
        } else {
            at += 1;
        }
    }
    let (lo, rest) = nodes.split_at_mut(lt);
    let (sep, hi) = rest.split_at_mut(at - lt);
    nested_dissection(grid, lo, order);
    nested_dissection(grid, hi, order);
    sep.sort_unstable();
    order.extend_from_slice(sep);
}

/// faer's AMD ordering of the active unknowns' full 9-point pattern.
fn amd_order(grid: &Grid, dpn: usize, active: &[bool]) -> Vec<u32> {
    let dofs: Vec<usize> = (0..active.len()).filter(|&d| active[d]).collect();
    let mut compact = vec![NONE; active.len()];
    for (p, &d) in dofs.iter().enumerate() {
        compact[d] = p as u32;
    }
    let n = dofs.len();
    let mut col_ptr = vec![0u32];
    let mut row_idx = Vec::new();
    for &d in &dofs {
        let mut rows: Vec<u32> = neighbours(grid, d / dpn)
            .into_iter()
            .flatten()
            .flat_map(|m| (0..dpn).map(move |c| m * dpn + c))
            .filter_map(|e| (compact[e] != NONE && e != d).then_some(compact[e]))
            .collect();
        rows.sort_unstable();
        row_idx.extend_from_slice(&rows);
        col_ptr.push(row_idx.len() as u32);
    }
    let pattern = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
    let (mut perm, mut perm_inv) = (vec![0u32; n], vec![0u32; n]);
    let mut mem = MemBuffer::new(amd::order_scratch::<u32>(n, row_idx.len()));
    amd::order(&mut perm, &mut perm_inv, pattern, amd::Control::default(), MemStack::new(&mut mem))
        .expect("AMD ordering");
    perm.iter().map(|&p| dofs[p as usize] as u32).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random-looking SPD system with the full 9-point pattern over the free unknowns of a
    /// small grid: lower entries in [-1, 1], diagonal 20 (diagonally dominant: 17 neighbours).
    fn assemble(s: &mut SparseCholesky, grid: &Grid, dpn: usize, active: &[bool]) {
        s.prepare(grid, dpn, active);
        for r in 0..active.len() {
            if !active[r] {
                continue;
            }
            for m in neighbours(grid, r / dpn).into_iter().flatten() {
                for b in 0..dpn {
                    let c = m * dpn + b;
                    if c < r && active[c] {
                        s.add(r, c, (((r * 31 + c * 17) % 23) as f64 - 11.0) / 11.0);
                    }
                }
            }
            s.add(r, r, 20.0);
        }
    }

    /// The factor's bits do not depend on where its storage or faer's scratch lies in memory:
    /// SIMD kernels that peel by alignment would sum in an address-dependent order. Both of
    /// faer's factorisations.
    #[test]
    fn factor_bits_do_not_depend_on_storage_address() {
        let grid = Grid::new(40, 30, 1.0);
        let active: Vec<bool> = (0..2 * grid.nodes()).map(|d| d % 7 != 3).collect();
        for threshold in [SupernodalThreshold::FORCE_SUPERNODAL, SupernodalThreshold::FORCE_SIMPLICIAL] {
            let mut s = SparseCholesky::new(SparseOrdering::NestedDissection);
            s.supernodal = threshold;
            assemble(&mut s, &grid, 2, &active);
            s.factor().unwrap();
            let a = s.analysis.as_ref().unwrap();
            let len = a.factor.len();
            let req = a.symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Spec::default());
            for shift in 1..8 {
                let mut storage = vec![0.0; len + shift];
                let mut mem = MemBuffer::new(req.and(StackReq::new::<u8>(64)));
                let stack = MemStack::new(&mut mem[8 * shift..]);
                numeric(&a.symbolic, &a.col_ptr, &a.row_idx, &a.values, &mut storage[shift..], stack).unwrap();
                let same = a.factor.iter().zip(&storage[shift..]).all(|(x, y)| x.to_bits() == y.to_bits());
                assert!(same, "{threshold:?}: factor at an offset of {shift} values differs");
            }
        }
    }
}
