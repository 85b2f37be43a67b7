//! Symbolic analysis of the multifrontal `L D L^T` ([`super::Multifrontal`]):
//! elimination tree, postorder, column counts, fundamental supernodes,
//! relaxed amalgamation, supernode patterns and every index map the numeric
//! phase needs, so that the numeric factorisation does no index arithmetic
//! beyond following precomputed arrays.
//!
//! Algorithms: elimination tree with path compression (Liu 1990, "The role
//! of elimination trees in sparse factorization", SIAM J. Matrix Anal.
//! Appl. 11, Alg. 4.2); column counts from row subtrees (ibid., Sec. 5);
//! fundamental supernodes and relaxed amalgamation as in CHOLMOD (Chen,
//! Davis, Hager, Rajamanickam 2008, ACM TOMS 35(3), `cholmod_super`): a
//! child supernode is merged into its parent when they are adjacent in the
//! postorder and the explicit zeros added stay below a size-dependent
//! fraction; multifrontal update/extend-add bookkeeping after Liu 1992,
//! "The multifrontal method for sparse matrix solution: theory and
//! practice", SIAM Review 34(1).

use super::csc_from_entries;

const NONE: usize = usize::MAX;

/// When a child supernode is merged into its parent (relaxed
/// amalgamation). Merging adds explicit zeros (more flops) but removes one
/// front and one update matrix (less per-front overhead and extend-add).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Relaxation {
    /// Fundamental supernodes only.
    None,
    /// CHOLMOD's rule: merge when the merged supernode has at most
    /// `ncols[i]` columns and a fraction of explicit zeros below `zeros[i]`
    /// for some tier `i`, or fewer zeros than `zeros[2]` at any size.
    Zeros {
        /// Column limits of the three tiers.
        ncols: [usize; 3],
        /// Zero-fraction limits of the three tiers.
        zeros: [f64; 3],
        /// Never merge beyond this many columns.
        max_cols: usize,
    },
    /// Merge when the estimated time falls: with `F(k, p) = k^3/6 + p k^2/2
    /// + k p^2/2` the multiply-adds of a front with `k` columns and `p`
    /// pattern rows, merge child `c` into parent `s` when
    /// `F(k_c + k_s, p_s) < F(k_c, p_c) + F(k_s, p_s) + per_update * p_c^2/2
    /// + per_front`, costs in multiply-add units.
    Cost {
        /// Cost of one front (fixed overhead) [multiply-adds].
        per_front: f64,
        /// Cost of one extend-add entry [multiply-adds].
        per_update: f64,
        /// Never merge beyond this many columns.
        max_cols: usize,
    },
}

/// Cost of one front (fixed overhead) in multiply-add units, calibrated on
/// the lap-time KKT matrices with the kernels of [`super::Multifrontal`].
const PER_FRONT: f64 = 200.0;
/// Cost of one extend-add entry in multiply-add units (same calibration).
const PER_UPDATE: f64 = 4.0;

impl Default for Relaxation {
    /// The cost model with the calibrated per-front and per-update costs.
    fn default() -> Self {
        Self::Cost {
            per_front: PER_FRONT,
            per_update: PER_UPDATE,
            max_cols: 128,
        }
    }
}

impl Relaxation {
    /// CHOLMOD's defaults (nrelax = 4, 16, 48; zrelax = 0.8, 0.1, 0.05).
    pub fn cholmod() -> Self {
        Self::Zeros {
            ncols: [4, 16, 48],
            zeros: [0.8, 0.1, 0.05],
            max_cols: 256,
        }
    }

    /// Whether to merge a child of `kc` columns, `pc` pattern rows and `nzc`
    /// true entries into a parent of `ks`, `ps`, `nzs`.
    fn accepts(
        &self,
        (kc, pc, nzc): (usize, usize, usize),
        (ks, ps, nzs): (usize, usize, usize),
    ) -> bool {
        let k = kc + ks;
        match *self {
            Self::None => false,
            Self::Zeros {
                ncols,
                zeros,
                max_cols,
            } => {
                let stored = k * (k + 1) / 2 + k * ps;
                let z = (stored - nzc - nzs) as f64 / stored as f64;
                k <= max_cols
                    && (k <= ncols[0]
                        || (k <= ncols[1] && z < zeros[0])
                        || (k <= ncols[2] && z < zeros[1])
                        || z < zeros[2])
            }
            Self::Cost {
                per_front,
                per_update,
                max_cols,
            } => {
                let pcf = pc as f64;
                k <= max_cols
                    && front_flops(k, ps)
                        < front_flops(kc, pc)
                            + front_flops(ks, ps)
                            + per_update * pcf * (pcf + 1.0) / 2.0
                            + per_front
            }
        }
    }
}

/// Multiply-adds of the partial factorisation of a front with `k` columns
/// and `p` pattern rows (diagonal block, triangular solve, Schur update).
pub(crate) fn front_flops(k: usize, p: usize) -> f64 {
    let (k, p) = (k as f64, p as f64);
    k * k * k / 6.0 + p * k * k / 2.0 + k * p * (p + 1.0) / 2.0
}

/// Counts describing a symbolic factorisation (for choosing orderings).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FactorStats {
    /// Dimension.
    pub dim: usize,
    /// Entries of `L` (diagonal included) without amalgamation zeros.
    pub nnz_l: usize,
    /// Entries stored by the supernodal layout (lower trapezoids, i.e.
    /// `nnz_l` plus the explicit zeros of amalgamation).
    pub stored: usize,
    /// Number of supernodes.
    pub supernodes: usize,
    /// Largest supernode (columns).
    pub max_cols: usize,
    /// Largest front (columns + pattern rows).
    pub max_front: usize,
    /// Multiply-add pairs of the scalar (simplicial) `L D L^T` with this
    /// ordering, `sum_j c_j (c_j - 1) / 2` with `c_j` the column counts.
    pub flops_simplicial: f64,
    /// Multiply-add pairs of the multifrontal factorisation on the stored
    /// layout (dense kernels include the amalgamation zeros).
    pub flops_supernodal: f64,
    /// Entries of all update matrices (lower triangles), i.e. the
    /// extend-add volume of the multifrontal method.
    pub update_volume: usize,
    /// Contiguous runs of the extend-add (over all child columns); the
    /// volume divided by this is the mean run length.
    pub update_runs: usize,
}

impl FactorStats {
    /// Predicted cost of one numeric factorisation in multiply-add units:
    /// the dense flops plus the extend-add volume and the per-front
    /// overhead, weighted as in [`Relaxation::default`].
    pub fn cost(&self) -> f64 {
        self.flops_supernodal
            + PER_UPDATE * self.update_volume as f64
            + PER_FRONT * self.supernodes as f64
    }
}

/// Everything the numeric phase needs, computed once per pattern.
#[derive(Clone, Debug)]
pub(crate) struct Symbolic {
    pub dim: usize,
    /// `perm[new] = old`.
    pub perm: Vec<usize>,
    /// Supernode `s` owns the (permuted) columns `begin\[s\]..begin[s + 1]`.
    pub begin: Vec<usize>,
    /// Rows of `L` below supernode `s`'s columns: `rows[row_ptr\[s\]..row_ptr[s + 1]]`, sorted.
    pub row_ptr: Vec<usize>,
    pub rows: Vec<u32>,
    /// Children of `s`: `child[child_ptr\[s\]..child_ptr[s + 1]]`, in postorder.
    pub child_ptr: Vec<usize>,
    pub child: Vec<usize>,
    /// Supernode `s` is a `(k + p) x k` column-major block at `val_ptr\[s\]`
    /// (`k` columns, `p` pattern rows).
    pub val_ptr: Vec<usize>,
    /// For every pattern row of `s` (same indexing as `rows`): its row in
    /// the parent's front (`0..k` the parent's columns, `k + i` its `i`-th
    /// pattern row).
    pub rel: Vec<u32>,
    /// Slots of the matrix values: permuted lower CSC (column `j`, rows
    /// `i >= j`); `slot_of_col[j]..slot_of_col[j + 1]` are column `j`.
    pub slot_of_col: Vec<usize>,
    /// Position of every slot in its supernode's front (column-major,
    /// leading dimension `k + p`).
    pub front_pos: Vec<u32>,
    /// Peak size of the update-matrix stack (`f64`s).
    pub stack_len: usize,
    /// `paired[j]`: columns `j` and `j + 1` (same supernode) are one `2 x 2`
    /// pivot. Empty when no pairs were asked for.
    pub paired: Vec<bool>,
    pub stats: FactorStats,
}

impl Symbolic {
    pub fn n_supernodes(&self) -> usize {
        self.begin.len() - 1
    }

    /// Columns `k` and pattern rows `p` of supernode `s`.
    #[inline]
    pub fn shape(&self, s: usize) -> (usize, usize) {
        (
            self.begin[s + 1] - self.begin[s],
            self.row_ptr[s + 1] - self.row_ptr[s],
        )
    }

    /// Length of the factor storage.
    pub fn len_val(&self) -> usize {
        *self.val_ptr.last().unwrap_or(&0)
    }
}

/// Error of the symbolic phase.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SymbolicError {
    /// A row/column index or the factor size exceeds the 32-bit index range.
    #[error("factor too large for 32-bit indices ({0} entries)")]
    TooLarge(usize),
    /// The ordering is not a permutation of `0..dim`.
    #[error("the ordering is not a permutation of 0..{0}")]
    BadPermutation(usize),
    /// The `2 x 2` pivot pairs are not a matching of `0..dim` along
    /// entries of the pattern.
    #[error("the pivot pairs are not a matching of 0..{0} along entries of the matrix")]
    BadPairs(usize),
}

/// The graph of a symmetric pattern: for every vertex the other end of
/// each off-diagonal entry, both triangles, in entry order (duplicates
/// kept; diagonal entries dropped), as CSR. Built once per symbolic
/// analysis and shared by its candidate orderings: the elimination tree
/// and the column counts of an order read it through the inverse
/// permutation, which needs neither a permuted copy of the pattern nor
/// sorted rows (duplicates and the order within a row change neither), and
/// the level structure of [`super::bisection_orders`] walks it.
pub(crate) struct Graph {
    ptr: Vec<usize>,
    adj: Vec<u32>,
}

impl Graph {
    /// The graph of `entries` (either triangle) on `0..dim`.
    pub(crate) fn new(dim: usize, entries: &[(usize, usize)]) -> Result<Self, SymbolicError> {
        if dim >= u32::MAX as usize {
            return Err(SymbolicError::TooLarge(dim));
        }
        let mut ptr = vec![0usize; dim + 1];
        for &(r, c) in entries {
            if r != c {
                ptr[r + 1] += 1;
                ptr[c + 1] += 1;
            }
        }
        for i in 0..dim {
            ptr[i + 1] += ptr[i];
        }
        let mut fill = ptr[..dim].to_vec();
        let mut adj = vec![0u32; ptr[dim]];
        for &(r, c) in entries {
            if r != c {
                adj[fill[r]] = c as u32;
                fill[r] += 1;
                adj[fill[c]] = r as u32;
                fill[c] += 1;
            }
        }
        Ok(Self { ptr, adj })
    }

    /// Number of vertices.
    pub(crate) fn dim(&self) -> usize {
        self.ptr.len() - 1
    }

    /// The neighbours of `v` (with multiplicity).
    #[inline]
    pub(crate) fn neighbours(&self, v: usize) -> impl Iterator<Item = usize> + '_ {
        self.adj[self.ptr[v]..self.ptr[v + 1]]
            .iter()
            .map(|&w| w as usize)
    }
}

/// Elimination tree of the graph in the order `order` (`order[new] =
/// old`, `inv[old] = new`), in new labels: column `j`'s entries are the
/// neighbours of `order[j]` numbered before `j`.
fn etree(graph: &Graph, order: &[usize], inv: &[usize]) -> Vec<usize> {
    let dim = graph.dim();
    let mut parent = vec![NONE; dim];
    let mut ancestor = vec![NONE; dim];
    for (j, &old) in order.iter().enumerate() {
        for i in graph.neighbours(old) {
            let mut r = inv[i];
            while r < j {
                let next = ancestor[r];
                ancestor[r] = j;
                if next == NONE {
                    parent[r] = j;
                    break;
                }
                r = next;
            }
        }
    }
    parent
}

/// Column counts of `L` (diagonal included) in `O(nnz(A) alpha(n))` time
/// (Gilbert, Ng, Peyton 1994, "An efficient algorithm to compute row and
/// column counts for sparse Cholesky factorization", SIAM J. Matrix Anal.
/// Appl. 15(4)): the count of column `j` is the number of row subtrees
/// that contain `j`, i.e. the subtree sum of `+1` at every leaf of a row
/// subtree, `-1` at the least common ancestor of consecutive leaves (in
/// postorder) and `-1` at the parent of the subtree's root. Leaves are
/// detected with the first descendants, the ancestors with a disjoint-set
/// forest (Tarjan's offline LCA). Column `j` of the strict lower triangle
/// is the neighbours of `order[j]` numbered after `j` (through `inv`), in
/// any order and with repeats (a repeat finds its row's previous leaf in
/// `j` itself and is skipped); `post[k]` is the `k`-th node of a postorder
/// of `parent`.
fn col_counts(
    graph: &Graph,
    order: &[usize],
    inv: &[usize],
    parent: &[usize],
    post: &[usize],
) -> Vec<usize> {
    let dim = graph.dim();
    let mut pos = vec![0usize; dim];
    for (k, &j) in post.iter().enumerate() {
        pos[j] = k;
    }
    // first[j]: smallest postorder position in the subtree of j.
    let mut first = vec![NONE; dim];
    for (k, &j0) in post.iter().enumerate() {
        let mut j = j0;
        while j != NONE && first[j] == NONE {
            first[j] = k;
            j = parent[j];
        }
    }
    let mut delta: Vec<isize> = (0..dim).map(|j| isize::from(first[j] == pos[j])).collect();
    let mut prev_leaf = vec![NONE; dim];
    let mut ancestor: Vec<usize> = (0..dim).collect();
    for &j in post {
        if parent[j] != NONE {
            delta[parent[j]] -= 1;
        }
        for i in graph.neighbours(order[j]).map(|i| inv[i]) {
            if i <= j {
                continue;
            }
            let prev = prev_leaf[i];
            // j is a leaf of row subtree i unless an earlier node of that
            // row lies in j's subtree (postorder positions first[j]..pos[j]).
            if prev != NONE && pos[prev] >= first[j] {
                continue;
            }
            delta[j] += 1;
            if prev != NONE {
                let mut q = prev;
                while ancestor[q] != q {
                    q = ancestor[q];
                }
                let mut s = prev;
                while s != q {
                    let up = ancestor[s];
                    ancestor[s] = q;
                    s = up;
                }
                delta[q] -= 1;
            }
            prev_leaf[i] = j;
        }
        if parent[j] != NONE {
            ancestor[j] = parent[j];
        }
    }
    for &j in post {
        if parent[j] != NONE {
            delta[parent[j]] += delta[j];
        }
    }
    delta.into_iter().map(|d| d as usize).collect()
}

/// Items `0..owner.len()` grouped by owner (`NONE`: no owner) in
/// compressed form, increasing within each group: the items of `o` are
/// `items[ptr[o]..ptr[o + 1]]`. Replaces `Vec<Vec<usize>>` (one allocation
/// per node).
fn group_by(n_owners: usize, owner: &[usize]) -> (Vec<usize>, Vec<usize>) {
    let mut ptr = vec![0usize; n_owners + 1];
    for &o in owner {
        if o != NONE {
            ptr[o + 1] += 1;
        }
    }
    for o in 0..n_owners {
        ptr[o + 1] += ptr[o];
    }
    let mut next = ptr.clone();
    let mut items = vec![0usize; ptr[n_owners]];
    for (i, &o) in owner.iter().enumerate() {
        if o != NONE {
            items[next[o]] = i;
            next[o] += 1;
        }
    }
    (ptr, items)
}

/// Postorder of the forest `parent`, children visited in increasing order
/// of `weight` (so the heaviest child comes last, next to its parent, where
/// amalgamation can absorb it; an empty `weight` keeps the index order).
/// Returns `post[new] = old`.
fn postorder(parent: &[usize], weight: &[usize]) -> Vec<usize> {
    let n = parent.len();
    let (kp, mut kids) = group_by(n, parent);
    if !weight.is_empty() {
        for v in 0..n {
            kids[kp[v]..kp[v + 1]].sort_by_key(|&c| (weight[c], c));
        }
    }
    let mut post = Vec::with_capacity(n);
    let mut stack: Vec<(usize, usize)> = Vec::new();
    for r in (0..n).filter(|&j| parent[j] == NONE) {
        stack.push((r, kp[r]));
        while let Some(&mut (v, ref mut next)) = stack.last_mut() {
            if *next < kp[v + 1] {
                let c = kids[*next];
                *next += 1;
                stack.push((c, kp[c]));
            } else {
                post.push(v);
                stack.pop();
            }
        }
    }
    post
}

/// Steps 1-3 of the analysis (elimination tree, counts, supernodes and
/// their amalgamation) and the statistics they determine: enough to
/// predict the cost of an ordering ([`Partition::stats`]) in time
/// near-linear in `nnz(A)`, without building the factor's patterns (which
/// costs `O(nnz(L))` and is quadratic for a poor ordering).
#[derive(Clone, Debug)]
pub(crate) struct Partition {
    dim: usize,
    /// Final order, `perm[new] = old`, supernodes contiguous.
    perm: Vec<usize>,
    /// `inv[old] = new`.
    inv: Vec<usize>,
    /// Supernode `s` owns the columns `begin\[s\]..begin[s + 1]`.
    begin: Vec<usize>,
    /// Pattern rows of every supernode (predicted; checked in debug builds).
    npat: Vec<usize>,
    /// See [`Symbolic::paired`].
    paired: Vec<bool>,
    /// Every statistic but [`FactorStats::update_runs`].
    pub stats: FactorStats,
}

impl Partition {
    /// Its order (`perm[new] = old`; supernodes contiguous).
    pub(crate) fn order(&self) -> &[usize] {
        &self.perm
    }
}

/// Full symbolic analysis of the symmetric matrix with entries `entries`
/// (either triangle) in the fill-reducing order `order` (`order[new] =
/// old`); the order is refined by a postorder of the elimination tree.
/// Also returns the value slot of every entry.
pub(crate) fn analyse(
    dim: usize,
    entries: &[(usize, usize)],
    order: &[usize],
    relax: Relaxation,
) -> Result<(Symbolic, Vec<usize>), SymbolicError> {
    let graph = Graph::new(dim, entries)?;
    finish(partition(&graph, order, relax, &[])?, entries)
}

/// `order` with the two indices of every pair next to each other, at the
/// position of the one that comes later (the earlier one waits for it).
/// Moving an index later keeps a nested-dissection order valid: a part's
/// index joins its partner in the separator, never the other part.
fn pair_adjacent(order: &[usize], partner: &[usize]) -> Vec<usize> {
    let mut waiting = vec![false; order.len()];
    let mut out = Vec::with_capacity(order.len());
    for &i in order {
        let q = partner[i];
        if q == NONE {
            out.push(i);
        } else if waiting[q] {
            out.push(q);
            out.push(i);
        } else {
            waiting[i] = true;
        }
    }
    out
}

/// Checks that `partner` is a symmetric matching of `0..dim` whose pairs
/// are entries of the pattern (so that each pair is one `2 x 2` block of
/// the factor's diagonal). Empty: no pairs.
pub(crate) fn check_pairs(
    dim: usize,
    entries: &[(usize, usize)],
    partner: &[usize],
) -> Result<(), SymbolicError> {
    if partner.is_empty() {
        return Ok(());
    }
    let bad = || SymbolicError::BadPairs(dim);
    if partner.len() != dim {
        return Err(bad());
    }
    for (i, &q) in partner.iter().enumerate() {
        if q != NONE && (q >= dim || q == i || partner[q] != i) {
            return Err(bad());
        }
    }
    let mut linked = vec![false; dim];
    for &(r, c) in entries {
        if r < dim && c < dim && r != c && partner[r] == c {
            linked[r] = true;
            linked[c] = true;
        }
    }
    if (0..dim).any(|i| partner[i] != NONE && !linked[i]) {
        return Err(bad());
    }
    Ok(())
}

/// Steps 1-3 of [`analyse`]. `partner[i]` (or [`NONE`]) pairs index `i`
/// with another for a `2 x 2` pivot (empty: none; checked by the caller
/// with [`check_pairs`]); the pairs are kept adjacent and in one supernode.
pub(crate) fn partition(
    graph: &Graph,
    order: &[usize],
    relax: Relaxation,
    partner: &[usize],
) -> Result<Partition, SymbolicError> {
    let dim = graph.dim();
    if order.len() != dim {
        return Err(SymbolicError::BadPermutation(dim));
    }
    let mut inv = vec![NONE; dim];
    for (new, &old) in order.iter().enumerate() {
        if old >= dim || inv[old] != NONE {
            return Err(SymbolicError::BadPermutation(dim));
        }
        inv[old] = new;
    }
    let adjusted;
    let order = if partner.is_empty() {
        order
    } else {
        adjusted = pair_adjacent(order, partner);
        for (new, &old) in adjusted.iter().enumerate() {
            inv[old] = new;
        }
        &adjusted[..]
    };
    if dim >= u32::MAX as usize {
        return Err(SymbolicError::TooLarge(dim));
    }
    // 1. Etree and counts in the given order, then a postorder weighted by
    // the counts. A postorder is an equivalent ordering (Liu 1990, Sec. 6):
    // the tree and the counts are only relabelled.
    let parent0 = etree(graph, order, &inv);
    let cc0 = col_counts(graph, order, &inv, &parent0, &postorder(&parent0, &[]));
    // The first index of a pair is a child of the second (their entry is
    // the first below the diagonal); visited last, it stays next to it.
    let mut weight = cc0.clone();
    for (j, w) in weight.iter_mut().enumerate() {
        let q = partner.get(order[j]).copied().unwrap_or(NONE);
        if q != NONE && inv[q] == j + 1 {
            debug_assert_eq!(parent0[j], j + 1, "a pair is parent and child");
            *w = usize::MAX;
        }
    }
    let post = postorder(&parent0, &weight);
    let perm: Vec<usize> = post.iter().map(|&p| order[p]).collect();
    let mut pos = vec![0usize; dim];
    for (new, &old) in post.iter().enumerate() {
        pos[old] = new;
    }
    let parent: Vec<usize> = post
        .iter()
        .map(|&j| {
            let p = parent0[j];
            if p == NONE { NONE } else { pos[p] }
        })
        .collect();
    let cc: Vec<usize> = post.iter().map(|&j| cc0[j]).collect();
    // `pair_next[j]`: column `j + 1` is `j`'s partner (postorder labels).
    let pair_next: Vec<bool> = if partner.is_empty() {
        Vec::new()
    } else {
        (0..dim)
            .map(|j| {
                let q = partner[perm[j]];
                q != NONE && j + 1 < dim && perm[j + 1] == q
            })
            .collect()
    };

    // 2. Fundamental supernodes.
    let mut nchild = vec![0usize; dim];
    for &p in &parent {
        if p != NONE {
            nchild[p] += 1;
        }
    }
    let mut fbegin = vec![0usize];
    for j in 1..dim {
        if !(parent[j - 1] == j && nchild[j] == 1 && cc[j - 1] == cc[j] + 1) {
            fbegin.push(j);
        }
    }
    if dim > 0 {
        fbegin.push(dim);
    }
    let nf = fbegin.len().saturating_sub(1);
    let mut fsup = vec![0usize; dim];
    for s in 0..nf {
        fsup[fbegin[s]..fbegin[s + 1]].fill(s);
    }
    let fparent: Vec<usize> = (0..nf)
        .map(|s| {
            let p = parent[fbegin[s + 1] - 1];
            if p == NONE { NONE } else { fsup[p] }
        })
        .collect();

    // 3. Relaxed amalgamation. Unlike CHOLMOD, any child (not only the one
    // adjacent in the postorder) may be merged into its parent: the columns
    // are then re-emitted in a topological order of the elimination tree
    // that makes every group contiguous, which leaves the fill unchanged
    // (equivalent orderings, Liu 1990, Sec. 6). A group's pattern is its
    // top node's (a child's pattern minus the parent's columns is contained
    // in the parent's pattern).
    let fk: Vec<usize> = (0..nf).map(|s| fbegin[s + 1] - fbegin[s]).collect();
    let fpat: Vec<usize> = (0..nf).map(|s| cc[fbegin[s]] - fk[s]).collect();
    let mut gk = fk.clone();
    let mut gnz: Vec<usize> = (0..nf)
        .map(|s| cc[fbegin[s]..fbegin[s + 1]].iter().sum())
        .collect();
    let (fkp, fkids) = group_by(nf, &fparent);
    // Candidates by the flops the merge adds, cheapest first.
    let mut merged_into = vec![NONE; nf];
    let mut cand: Vec<(f64, usize)> = Vec::new();
    let forced = |c: usize| {
        let last = fbegin[c + 1] - 1;
        !pair_next.is_empty() && pair_next[last]
    };
    for p in 0..nf {
        cand.clear();
        // A pair split between a child and its parent: always merged.
        for &c in &fkids[fkp[p]..fkp[p + 1]] {
            if forced(c) {
                merged_into[c] = p;
                gk[p] += gk[c];
                gnz[p] += gnz[c];
            }
        }
        cand.extend(
            fkids[fkp[p]..fkp[p + 1]]
                .iter()
                .filter(|&&c| !forced(c))
                .map(|&c| {
                    (
                        front_flops(gk[c] + gk[p], fpat[p]) - front_flops(gk[c], fpat[c]),
                        c,
                    )
                }),
        );
        cand.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for &(_, c) in &cand {
            if relax.accepts((gk[c], fpat[c], gnz[c]), (gk[p], fpat[p], gnz[p])) {
                merged_into[c] = p;
                gk[p] += gk[c];
                gnz[p] += gnz[c];
            }
        }
    }
    // Group of every fundamental supernode (its top node).
    let mut top = vec![NONE; nf];
    for s in (0..nf).rev() {
        top[s] = if merged_into[s] == NONE {
            s
        } else {
            top[merged_into[s]]
        };
    }
    let (mp, members) = group_by(nf, &top);
    let gowner: Vec<usize> = (0..nf)
        .map(|s| {
            if merged_into[s] == NONE && fparent[s] != NONE {
                top[fparent[s]]
            } else {
                NONE
            }
        })
        .collect();
    let (gp, gkids) = group_by(nf, &gowner);
    // Emit: every group after its child groups, members in postorder.
    let mut new_of_old = Vec::with_capacity(dim); // position -> perm1 column
    let mut begin = Vec::new();
    let mut npat = Vec::new();
    let mut dfs: Vec<(usize, usize)> = Vec::new();
    for r in (0..nf).filter(|&s| merged_into[s] == NONE && fparent[s] == NONE) {
        dfs.push((r, gp[r]));
        while let Some(&mut (g, ref mut next)) = dfs.last_mut() {
            if *next < gp[g + 1] {
                let h = gkids[*next];
                *next += 1;
                dfs.push((h, gp[h]));
            } else {
                begin.push(new_of_old.len());
                npat.push(fpat[g]);
                for &m in &members[mp[g]..mp[g + 1]] {
                    new_of_old.extend(fbegin[m]..fbegin[m + 1]);
                }
                dfs.pop();
            }
        }
    }
    begin.push(dim);
    let paired: Vec<bool> = if pair_next.is_empty() {
        Vec::new()
    } else {
        (0..dim)
            .map(|j| {
                j + 1 < dim && new_of_old[j + 1] == new_of_old[j] + 1 && pair_next[new_of_old[j]]
            })
            .collect()
    };
    let perm: Vec<usize> = new_of_old.iter().map(|&c| perm[c]).collect();
    for (new, &old) in perm.iter().enumerate() {
        inv[old] = new;
    }
    let ns = begin.len() - 1;
    if !pair_next.is_empty() {
        // Every pair adjacent and inside one supernode.
        let n_pairs = partner.iter().filter(|&&q| q != NONE).count() / 2;
        let mut sup_of = vec![0usize; dim];
        for s in 0..ns {
            sup_of[begin[s]..begin[s + 1]].fill(s);
        }
        let ok = (0..dim)
            .filter(|&j| paired[j])
            .all(|j| sup_of[j] == sup_of[j + 1]);
        if !ok || paired.iter().filter(|&&b| b).count() != n_pairs {
            return Err(SymbolicError::BadPairs(dim));
        }
    }
    let mut stats = FactorStats {
        dim,
        nnz_l: cc.iter().sum(),
        supernodes: ns,
        flops_simplicial: cc.iter().map(|&c| (c * (c - 1) / 2) as f64).sum(),
        ..Default::default()
    };
    for s in 0..ns {
        let (k, p) = (begin[s + 1] - begin[s], npat[s]);
        stats.stored += k * (k + 1) / 2 + k * p;
        stats.max_cols = stats.max_cols.max(k);
        stats.max_front = stats.max_front.max(k + p);
        stats.update_volume += p * (p + 1) / 2;
        stats.flops_supernodal += front_flops(k, p);
    }
    Ok(Partition {
        dim,
        perm,
        inv,
        begin,
        npat,
        paired,
        stats,
    })
}

/// Steps 4-5 of [`analyse`]: patterns, index maps and storage of the
/// partition `part`, in `O(nnz(L))` time.
pub(crate) fn finish(
    part: Partition,
    entries: &[(usize, usize)],
) -> Result<(Symbolic, Vec<usize>), SymbolicError> {
    let Partition {
        dim,
        perm,
        inv,
        begin,
        npat,
        paired,
        stats: predicted,
    } = part;
    let ns = begin.len() - 1;
    let mut sup = vec![0usize; dim];
    for s in 0..ns {
        sup[begin[s]..begin[s + 1]].fill(s);
    }

    // 4. Patterns, bottom-up: A's rows below the supernode plus the
    // children's patterns, restricted to rows after the supernode.
    let lower: Vec<(usize, usize)> = entries
        .iter()
        .map(|&(r, c)| {
            let (a, b) = (inv[r], inv[c]);
            (a.max(b), a.min(b))
        })
        .collect();
    let (lcp, lri, slot) = csc_from_entries(dim, &lower);
    let mut row_ptr = vec![0usize; ns + 1];
    let mut rows: Vec<u32> = Vec::with_capacity(npat.iter().sum());
    // Children lists during the bottom-up pass (appended in increasing
    // order, as `group_by` lists them afterwards).
    let mut sparent = vec![NONE; ns];
    let mut head = vec![NONE; ns];
    let mut tail = vec![NONE; ns];
    let mut next = vec![NONE; ns];
    let mut mark = vec![NONE; dim];
    let mut buf: Vec<usize> = Vec::new();
    for s in 0..ns {
        let (b, e) = (begin[s], begin[s + 1]);
        buf.clear();
        for j in b..e {
            for &i in &lri[lcp[j]..lcp[j + 1]] {
                if i >= e && mark[i] != s {
                    mark[i] = s;
                    buf.push(i);
                }
            }
        }
        let mut c = head[s];
        while c != NONE {
            for &i in &rows[row_ptr[c]..row_ptr[c + 1]] {
                let i = i as usize;
                if i >= e && mark[i] != s {
                    mark[i] = s;
                    buf.push(i);
                }
            }
            c = next[c];
        }
        buf.sort_unstable();
        rows.extend(buf.iter().map(|&i| i as u32));
        row_ptr[s + 1] = rows.len();
        debug_assert_eq!(buf.len(), npat[s], "pattern of supernode {s}");
        if let Some(&first) = buf.first() {
            let p = sup[first];
            sparent[s] = p;
            if head[p] == NONE {
                head[p] = s;
            } else {
                next[tail[p]] = s;
            }
            tail[p] = s;
        }
    }
    drop((head, tail, next));
    let (child_ptr, child) = group_by(ns, &sparent);

    // 5. Storage, relative indices, stack size, statistics.
    let mut val_ptr = vec![0usize; ns + 1];
    for s in 0..ns {
        let k = begin[s + 1] - begin[s];
        let p = row_ptr[s + 1] - row_ptr[s];
        val_ptr[s + 1] = val_ptr[s] + (k + p) * k;
    }
    let len_val = val_ptr[ns];
    if len_val >= u32::MAX as usize {
        return Err(SymbolicError::TooLarge(len_val));
    }
    let mut local = vec![0u32; dim];
    let mut rel = vec![0u32; rows.len()];
    for s in 0..ns {
        let (b, e) = (begin[s], begin[s + 1]);
        for j in b..e {
            local[j] = (j - b) as u32;
        }
        for (i, &r) in rows[row_ptr[s]..row_ptr[s + 1]].iter().enumerate() {
            local[r as usize] = (e - b + i) as u32;
        }
        for &c in &child[child_ptr[s]..child_ptr[s + 1]] {
            for q in row_ptr[c]..row_ptr[c + 1] {
                rel[q] = local[rows[q] as usize];
            }
        }
    }
    // Value slots: lower CSC order; position in the front (column-major,
    // leading dimension k + p).
    let mut slot_of_col = vec![0usize; dim + 1];
    let mut front_pos = Vec::with_capacity(lri.len());
    for s in 0..ns {
        let (b, e) = (begin[s], begin[s + 1]);
        let k = e - b;
        let ld = k + row_ptr[s + 1] - row_ptr[s];
        for j in b..e {
            local[j] = (j - b) as u32;
        }
        for (i, &r) in rows[row_ptr[s]..row_ptr[s + 1]].iter().enumerate() {
            local[r as usize] = (k + i) as u32;
        }
        for j in b..e {
            for &i in &lri[lcp[j]..lcp[j + 1]] {
                front_pos.push(((j - b) * ld + local[i] as usize) as u32);
            }
            slot_of_col[j + 1] = front_pos.len();
        }
    }
    // Stack simulation: the children's updates (top of the stack) are
    // extend-added into the front, then U_s (p x p) is written over them.
    let mut top = 0usize;
    let mut peak = 0usize;
    let mut sizes = vec![0usize; ns];
    let mut max_front = 0usize;
    for s in 0..ns {
        let p = row_ptr[s + 1] - row_ptr[s];
        let k = begin[s + 1] - begin[s];
        max_front = max_front.max(k + p);
        sizes[s] = p * p;
        let freed: usize = child[child_ptr[s]..child_ptr[s + 1]]
            .iter()
            .map(|&c| sizes[c])
            .sum();
        top = top - freed + sizes[s];
        peak = peak.max(top);
    }
    let mut stats = FactorStats {
        dim,
        nnz_l: predicted.nnz_l,
        supernodes: ns,
        flops_simplicial: predicted.flops_simplicial,
        ..Default::default()
    };
    for s in 0..ns {
        let k = begin[s + 1] - begin[s];
        let p = row_ptr[s + 1] - row_ptr[s];
        stats.stored += k * (k + 1) / 2 + k * p;
        stats.max_cols = stats.max_cols.max(k);
        stats.max_front = stats.max_front.max(k + p);
        stats.update_volume += p * (p + 1) / 2;
        let rel_s = &rel[row_ptr[s]..row_ptr[s + 1]];
        let mut runs_from_end = 0;
        for j in (0..p).rev() {
            if j + 1 == p || rel_s[j + 1] != rel_s[j] + 1 {
                runs_from_end += 1;
            }
            stats.update_runs += runs_from_end;
        }
        // Diagonal LDL^T, triangular solve, Schur update (lower half).
        stats.flops_supernodal += front_flops(k, p);
    }
    Ok((
        Symbolic {
            dim,
            perm,
            begin,
            row_ptr,
            rows,
            child_ptr,
            child,
            val_ptr,
            rel,
            slot_of_col,
            front_pos,
            stack_len: peak,
            paired,
            stats,
        },
        slot,
    ))
}

#[cfg(test)]
mod tests {
    use super::super::upper_pattern;
    use super::*;

    /// The elimination tree by its definition: the parent of `j` is the
    /// first row below the diagonal of column `j` of `L`, whose pattern is
    /// column `j` of `A` merged with the patterns of `j`'s children.
    fn etree_naive(dim: usize, cp: &[usize], ri: &[usize]) -> Vec<usize> {
        let mut below: Vec<std::collections::BTreeSet<usize>> = vec![Default::default(); dim];
        for j in 0..dim {
            for &i in &ri[cp[j]..cp[j + 1]] {
                if i < j {
                    below[i].insert(j);
                }
            }
        }
        let mut parent = vec![NONE; dim];
        for j in 0..dim {
            if let Some(&p) = below[j].iter().next() {
                parent[j] = p;
                let rest: Vec<usize> = below[j].iter().copied().filter(|&i| i > p).collect();
                below[p].extend(rest);
            }
        }
        parent
    }

    /// Column counts by walking every row subtree (`O(nnz(L))`).
    fn col_counts_naive(dim: usize, cp: &[usize], ri: &[usize], parent: &[usize]) -> Vec<usize> {
        let mut cc = vec![1usize; dim];
        let mut mark = vec![NONE; dim];
        for i in 0..dim {
            mark[i] = i;
            for &k in &ri[cp[i]..cp[i + 1]] {
                let mut j = k;
                while mark[j] != i {
                    mark[j] = i;
                    cc[j] += 1;
                    j = parent[j];
                }
            }
        }
        cc
    }

    #[test]
    fn pairs_move_to_the_later_partner() {
        let none = NONE;
        // pairs (0, 3) and (1, 4)
        let partner = [3, 4, none, 0, 1];
        assert_eq!(
            pair_adjacent(&[2, 0, 1, 3, 4], &partner),
            vec![2, 0, 3, 1, 4]
        );
        assert_eq!(
            pair_adjacent(&[4, 3, 2, 1, 0], &partner),
            vec![2, 4, 1, 3, 0]
        );
    }

    /// A xorshift generator of integers in `0..m` (deterministic test data).
    fn xorshift(mut seed: u64) -> impl FnMut(usize) -> usize {
        move |m: usize| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % m as u64) as usize
        }
    }

    /// A random pattern of dimension `1..=max_n`: the diagonal, about
    /// `fill * n` random entries and, if `dense_row`, one full row.
    fn random_pattern(
        rnd: &mut impl FnMut(usize) -> usize,
        max_n: usize,
        fill: usize,
        dense_row: bool,
    ) -> (usize, Vec<(usize, usize)>) {
        let n = 1 + rnd(max_n);
        let mut e: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
        for _ in 0..rnd(fill * n + 1) {
            e.push((rnd(n), rnd(n)));
        }
        if dense_row {
            let d = rnd(n);
            e.extend((0..n).map(|i| (i, d)));
        }
        (n, e)
    }

    /// Random symmetric patterns, with and without a dense row.
    #[test]
    fn counts_match_row_subtrees() {
        let mut rnd = xorshift(0x2545_f491_4f6c_dd1d);
        for case in 0..60 {
            let (n, e) = random_pattern(&mut rnd, 80, 3, case % 3 == 0);
            let inv: Vec<usize> = (0..n).collect();
            let graph = Graph::new(n, &e).expect("graph");
            let parent = etree(&graph, &inv, &inv);
            let post = postorder(&parent, &vec![0; n]);
            let (cp, ri) = upper_pattern(n, || e.iter().copied());
            assert_eq!(parent, etree_naive(n, &cp, &ri), "case {case}");
            assert_eq!(
                col_counts(&graph, &inv, &inv, &parent, &post),
                col_counts_naive(n, &cp, &ri, &parent),
                "case {case}"
            );
        }
    }

    /// Arrow matrix: last row/column dense, diagonal elsewhere.
    #[test]
    fn arrow_counts() {
        let n = 6;
        let mut e: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
        e.extend((0..n - 1).map(|i| (i, n - 1)));
        let order: Vec<usize> = (0..n).collect();
        let s = analyse(n, &e, &order, Relaxation::None)
            .expect("symbolic")
            .0;
        // L has the diagonal plus the last row: 2n - 1 entries.
        assert_eq!(s.stats.nnz_l, 2 * n - 1);
        // Reversed order (dense column first) fills completely.
        let rev: Vec<usize> = (0..n).rev().collect();
        let s = analyse(n, &e, &rev, Relaxation::None).expect("symbolic").0;
        assert_eq!(s.stats.nnz_l, n * (n + 1) / 2);
        assert_eq!(s.n_supernodes(), 1);
    }

    #[test]
    fn tridiagonal_chain_is_one_path() {
        let n = 10;
        let mut e: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
        e.extend((0..n - 1).map(|i| (i, i + 1)));
        let order: Vec<usize> = (0..n).collect();
        let s = analyse(n, &e, &order, Relaxation::None)
            .expect("symbolic")
            .0;
        assert_eq!(s.stats.nnz_l, 2 * n - 1);
        for j in 0..s.n_supernodes() {
            let (_, p) = s.shape(j);
            assert!(p <= 1);
        }
        // With amalgamation everything merges (zeros allowed for small k).
        let s = analyse(n, &e, &order, Relaxation::default())
            .expect("symbolic")
            .0;
        assert!(s.n_supernodes() < n);
        assert!(s.stats.stored >= s.stats.nnz_l);
    }

    /// The partition predicts every statistic of the full analysis (the
    /// pattern of a merged supernode is its top node's).
    #[test]
    fn partition_predicts_the_layout() {
        let mut rnd = xorshift(0x9e37_79b9_7f4a_7c15);
        for case in 0..60 {
            let (n, e) = random_pattern(&mut rnd, 120, 2, case % 2 == 0);
            let order: Vec<usize> = (0..n).collect();
            for relax in [
                Relaxation::None,
                Relaxation::default(),
                Relaxation::cholmod(),
            ] {
                let graph = Graph::new(n, &e).expect("graph");
                let part = partition(&graph, &order, relax, &[]).expect("partition");
                let npat = part.npat.clone();
                let predicted = part.stats;
                let sym = finish(part, &e).expect("finish").0;
                for (s, &p) in npat.iter().enumerate() {
                    assert_eq!(sym.shape(s).1, p, "case {case}, supernode {s}");
                }
                let actual = FactorStats {
                    update_runs: 0,
                    ..sym.stats
                };
                assert_eq!(predicted, actual, "case {case}");
            }
        }
    }

    #[test]
    fn rejects_bad_permutation() {
        let e = [(0, 0), (1, 1)];
        assert!(analyse(2, &e, &[0, 0], Relaxation::None).is_err());
    }
}
