//! Sparse Cholesky factorisation of the symmetric positive definite systems of the seam in
//! [`super`], over the free dofs of the coupled nodes (the other nodes' d x d blocks are solved
//! alone, as in [`super::banded`]). A fill-reducing ordering makes the factor cheaper than the
//! band: on a square grid of N nodes banded Cholesky costs ~ N^2 and nested dissection
//! ~ N^1.5 (George 1973, "Nested dissection of a regular finite element mesh", SIAM J. Numer.
//! Anal. 10; George & Liu 1981, "Computer Solution of Large Sparse Positive Definite Systems",
//! ch. 8).
//!
//! The symbolic analysis (ordering, elimination tree, supernodes, where each matrix entry goes)
//! depends only on the set of active dofs; it is kept for the last two sets seen (the
//! Zhang-Hibler levels alternate between the u and v systems, whose fixed dofs differ), so each
//! solve with a known set only copies the values and calls faer's numeric supernodal Cholesky
//! (Ng & Peyton 1993, faer's `SymbolicCholesky::factorize_numeric_llt`) into the kept storage.
//!
//! Determinism: faer is built without its `rayon` feature and called with `Par::Seq`, so it runs
//! on the calling thread alone; its kernels sum in an order fixed by the matrix dimensions and
//! the symbolic structure (checked bit for bit, for factor storage at different addresses, in
//! this module's tests). They pick their instruction set at run time, once per machine (FMA,
//! AVX2, AVX-512 in the matrix-multiply kernels), so results are bit-identical run to run and
//! for any thread count on one machine, but may differ in the last bits between x86-64
//! machines of different instruction sets; the banded solver, plain SSE2, does not.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization};
use faer::sparse::linalg::amd;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymbolicCholeskyRaw,
    SymmetricOrdering,
};
pub use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side, Spec};

use super::banded::solve_node_block;
use super::seam::{LinearError, LinearOutcome, LinearSolver, StopReason, SymmetricSystem};
use crate::grid::{slot, Grid};

/// Fill-reducing ordering of the active dofs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SparseOrdering {
    /// Geometric nested dissection of the node grid (see [`nested_dissection`]). Default: on
    /// the base-case tangent its factor is smaller and faster than AMD's
    /// (`cargo bench -p icepic-solver --bench stages -- tangent`; the book's Performance page).
    #[default]
    NestedDissection,
    /// Approximate minimum degree (Amestoy, Davis & Duff 1996), faer's implementation.
    Amd,
}

const NONE: u32 = u32::MAX;
/// Node sets of at most this many nodes are not dissected further: their dense block is small
/// and a separator there saves less than it costs in supernode overhead (4 to 32 took the same
/// time on the base-case grid within the noise of the shared machine, 64 and more longer).
pub const LEAF_NODES: usize = 8;
/// Analyses kept (see the module docs).
const KEPT: usize = 2;

/// What one symbolic analysis found, for reports and benches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SparseStats {
    /// Active dofs (the order of the factorised matrix).
    pub unknowns: usize,
    /// Stored entries of the lower triangle of the matrix.
    pub matrix_nonzeros: usize,
    /// Stored values of the factor (supernodal: including the zeros inside supernodes).
    pub factor_values: usize,
    /// Whether faer chose its supernodal factorisation (else simplicial).
    pub supernodal: bool,
}

/// The analysis of one active set.
struct Analysis {
    grid: Grid,
    dofs_per_node: usize,
    /// The key: which dofs are active (free dofs of coupled nodes).
    active: Vec<bool>,
    /// Ordered index -> global dof.
    dof_of: Vec<u32>,
    /// Lower triangle of the ordered matrix, compressed by column, rows sorted.
    col_ptr: Vec<u32>,
    row_idx: Vec<u32>,
    /// Index into the system's entries of each stored value: the entry (r, c) with r >= c in
    /// the global numbering, the same triangle the banded solver reads.
    source: Vec<u32>,
    values: Vec<f64>,
    symbolic: SymbolicCholesky<u32>,
    factor: Vec<f64>,
    mem: MemBuffer,
    rhs: Vec<f64>,
}

/// The sparse direct solver of the seam in [`super`]; see the module docs.
pub struct SparseCholesky {
    pub ordering: SparseOrdering,
    /// faer's choice between its simplicial and supernodal factorisations (default: always
    /// supernodal, see [`SparseCholesky::new`]).
    pub supernodal: SupernodalThreshold,
    /// The analyses kept, most recently used first.
    kept: Vec<Analysis>,
    /// Symbolic analyses done so far.
    pub analyses: u64,
}

impl Default for SparseCholesky {
    fn default() -> SparseCholesky {
        SparseCholesky::new(SparseOrdering::default())
    }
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
    /// faer's supernodal factorisation whatever its heuristic says: the simplicial one took 2-3
    /// times as long on the base-case tangents at 20 m and 10 m, where the heuristic picks it
    /// at 20 m.
    pub fn new(ordering: SparseOrdering) -> SparseCholesky {
        SparseCholesky { ordering, supernodal: SupernodalThreshold::FORCE_SUPERNODAL, kept: Vec::new(), analyses: 0 }
    }

    /// The most recent analysis.
    pub fn stats(&self) -> Option<SparseStats> {
        self.kept.first().map(|a| SparseStats {
            unknowns: a.dof_of.len(),
            matrix_nonzeros: a.row_idx.len(),
            factor_values: a.factor.len(),
            supernodal: matches!(a.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_)),
        })
    }

    /// The analysis of `sys`'s active set, moved to the front of `kept` (done now if not kept).
    fn analysis_for(&mut self, sys: &SymmetricSystem) -> &mut Analysis {
        let d = sys.dofs_per_node;
        let active: Vec<bool> = (0..sys.dofs()).map(|r| !sys.fixed[r] && sys.is_coupled(r / d)).collect();
        let found = self.kept.iter().position(|a| a.grid == sys.grid && a.dofs_per_node == d && a.active == active);
        match found {
            Some(k) => self.kept[..=k].rotate_right(1),
            None => {
                // The least recently used analysis gives its storage to the new one.
                let old = if self.kept.len() >= KEPT { self.kept.pop() } else { None };
                let a = Analysis::new(&sys.grid, d, active, self.ordering, self.supernodal, old);
                self.kept.insert(0, a);
                self.analyses += 1;
            }
        }
        &mut self.kept[0]
    }
}

impl LinearSolver for SparseCholesky {
    fn solve(&mut self, sys: &SymmetricSystem, x: &mut [f64]) -> Result<LinearOutcome, LinearError> {
        let d = sys.dofs_per_node;
        for n in 0..sys.grid.nodes() {
            if !sys.is_coupled(n) {
                solve_node_block(sys, n, &mut x[d * n..d * (n + 1)]);
            }
        }
        for (xr, &fixed) in x.iter_mut().zip(&sys.fixed) {
            if fixed {
                *xr = 0.0;
            }
        }
        let a = self.analysis_for(sys);
        if !a.dof_of.is_empty() {
            for (v, &e) in a.values.iter_mut().zip(&a.source) {
                *v = sys.entries[e as usize];
            }
            a.factor().map_err(|dof| LinearError::NotPositiveDefinite { dof })?;
            for (y, &r) in a.rhs.iter_mut().zip(&a.dof_of) {
                *y = sys.rhs[r as usize];
            }
            a.solve_in_place();
            for (y, &r) in a.rhs.iter().zip(&a.dof_of) {
                x[r as usize] = *y;
            }
        }
        Ok(LinearOutcome { iterations: 0, residual: None, reason: StopReason::Direct })
    }
}

impl Analysis {
    fn new(
        grid: &Grid,
        dpn: usize,
        active: Vec<bool>,
        ordering: SparseOrdering,
        supernodal: SupernodalThreshold,
        old: Option<Analysis>,
    ) -> Analysis {
        let nodes = grid.nodes();
        let ndof = nodes * dpn;
        let mut active_nodes: Vec<usize> = (0..nodes).filter(|&n| (0..dpn).any(|c| active[n * dpn + c])).collect();
        let dof_of: Vec<u32> = match ordering {
            SparseOrdering::NestedDissection => {
                let mut order = Vec::with_capacity(active_nodes.len());
                nested_dissection(grid, &mut active_nodes, &mut order);
                let dofs = order.iter().flat_map(|&n| (0..dpn).map(move |c| n * dpn + c));
                dofs.filter(|&r| active[r]).map(|r| r as u32).collect()
            }
            SparseOrdering::Amd => amd_order(grid, dpn, &active),
        };
        let mut index_of = vec![NONE; ndof];
        for (p, &r) in dof_of.iter().enumerate() {
            index_of[r as usize] = p as u32;
        }
        // Lower triangle by column (row >= column in the ordered numbering), each value's
        // source entry: row max(r, c), column min(r, c) of the global numbering.
        let n = dof_of.len();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(9 * dpn * n / 2 + n);
        let mut source = Vec::with_capacity(row_idx.capacity());
        col_ptr.push(0u32);
        let mut rows: Vec<(u32, u32)> = Vec::with_capacity(9 * dpn);
        let stride = grid.ny + 1;
        for (p, &r) in dof_of.iter().enumerate() {
            rows.clear();
            let r = r as usize;
            for m in neighbours(grid, r / dpn).into_iter().flatten() {
                for b in 0..dpn {
                    let c = m * dpn + b;
                    let q = index_of[c];
                    if q != NONE && q as usize >= p {
                        let (hi, lo) = (r.max(c), r.min(c));
                        let (nh, nl) = (hi / dpn, lo / dpn);
                        let di = (nl / stride) as i32 - (nh / stride) as i32;
                        let dj = (nl % stride) as i32 - (nh % stride) as i32;
                        rows.push((q, ((hi * 9 + slot(di, dj)) * dpn + lo % dpn) as u32));
                    }
                }
            }
            rows.sort_unstable();
            for &(q, e) in &rows {
                row_idx.push(q);
                source.push(e);
            }
            col_ptr.push(row_idx.len() as u32);
        }
        // The ordering is ours (already applied): faer keeps it and picks simplicial or
        // supernodal by its flop-per-entry heuristic. Without a permutation to apply, its
        // symbolic analysis reads the upper triangle whatever the side named, so it is given
        // the transpose of our lower one.
        let (up_ptr, up_idx) = transpose(n, &col_ptr, &row_idx);
        let pattern = SymbolicSparseColMatRef::new_checked(n, n, &up_ptr, None, &up_idx);
        let params = CholeskySymbolicParams { supernodal_flop_ratio_threshold: supernodal, ..Default::default() };
        let symbolic = factorize_symbolic_cholesky(pattern, Side::Upper, SymmetricOrdering::Identity, params)
            .expect("symbolic Cholesky of a grid pattern");
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Spec::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        // Storage from the analysis this one replaces (no fresh pages to fault in).
        let (mut factor, mut values) = old.map(|o| (o.factor, o.values)).unwrap_or_default();
        factor.clear();
        factor.resize(symbolic.len_val(), 0.0);
        values.clear();
        values.resize(row_idx.len(), 0.0);
        Analysis {
            grid: *grid,
            dofs_per_node: dpn,
            active,
            dof_of,
            col_ptr,
            row_idx,
            source,
            values,
            symbolic,
            factor,
            mem: MemBuffer::new(req),
            rhs: vec![0.0; n],
        }
    }

    /// Factorise `values`; Err(global dof) at a pivot that is not positive.
    fn factor(&mut self) -> Result<(), usize> {
        let stack = MemStack::new(&mut self.mem);
        numeric(&self.symbolic, &self.col_ptr, &self.row_idx, &self.values, &mut self.factor, stack)
            .map_err(|p| self.dof_of[p] as usize)
    }

    /// Solve with the factor, `rhs` in place (ordered numbering).
    fn solve_in_place(&mut self) {
        let n = self.rhs.len();
        let llt = LltRef::<u32, f64>::new(&self.symbolic, &self.factor);
        let stack = MemStack::new(&mut self.mem);
        let rhs = MatMut::from_column_major_slice_mut(&mut self.rhs, n, 1);
        llt.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, stack);
    }
}

/// faer's numeric supernodal (or simplicial) LL^T of the lower triangle given by column, in
/// the ordering of `symbolic`, into `factor`. Err(column, from 0) at a pivot that is not
/// positive.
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
        .map_err(|LltError::NonPositivePivot { index }| match symbolic.raw() {
            // faer 0.24's simplicial factorisation counts the failed column from 1, its
            // supernodal one from 0.
            SymbolicCholeskyRaw::Simplicial(_) => index - 1,
            SymbolicCholeskyRaw::Supernodal(_) => index,
        })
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

    /// A random-looking SPD system with the full 9-point pattern over a grid, two dofs per
    /// node: off-diagonal entries in [-1, 1], diagonal 20 (diagonally dominant: at most 17
    /// neighbours), every node coupled, every seventh dof fixed.
    fn system(grid: Grid) -> SymmetricSystem {
        let mut sys = SymmetricSystem::new(grid, 2);
        for n in 0..grid.nodes() {
            sys.couple_cell([n; 4]);
        }
        for r in 0..sys.dofs() {
            sys.fixed[r] = r % 7 == 3;
            sys.rhs[r] = (r % 5) as f64 - 2.0;
            for m in neighbours(&grid, r / 2).into_iter().flatten() {
                for c in [2 * m, 2 * m + 1] {
                    if c < r {
                        sys.add_symmetric(r, c, (((r * 31 + c * 17) % 23) as f64 - 11.0) / 11.0);
                    }
                }
            }
            sys.add(r, r, 20.0);
        }
        sys
    }

    /// The factor's bits do not depend on where its storage or faer's scratch lies in memory:
    /// SIMD kernels that peel by alignment would sum in an address-dependent order. Both of
    /// faer's factorisations.
    #[test]
    fn factor_bits_do_not_depend_on_storage_address() {
        let sys = system(Grid::new(40, 30, 1.0));
        for threshold in [SupernodalThreshold::FORCE_SUPERNODAL, SupernodalThreshold::FORCE_SIMPLICIAL] {
            let mut s = SparseCholesky::new(SparseOrdering::NestedDissection);
            s.supernodal = threshold;
            let mut x = vec![0.0; sys.dofs()];
            s.solve(&sys, &mut x).unwrap();
            let a = &s.kept[0];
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

    /// Nested dissection lists every node once.
    #[test]
    fn nested_dissection_is_a_permutation_of_the_nodes() {
        let grid = Grid::new(37, 23, 1.0);
        let mut nodes: Vec<usize> = (0..grid.nodes()).filter(|n| n % 5 != 0).collect();
        let mut order = Vec::new();
        nested_dissection(&grid, &mut nodes.clone(), &mut order);
        order.sort_unstable();
        nodes.sort_unstable();
        assert_eq!(order, nodes);
    }
}
