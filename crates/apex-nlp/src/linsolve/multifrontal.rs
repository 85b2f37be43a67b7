//! apex's own multifrontal `L D L^T` (unpivoted) with relaxed supernodes and
//! dense kernels on the fronts.
//!
//! Method (Duff and Reid 1983, "The multifrontal solution of indefinite
//! sparse symmetric linear equations", ACM TOMS 9(3); Liu 1992, SIAM Review
//! 34(1)): supernodes are processed in a postorder of the assembly tree.
//! The front of supernode `s` is `[F11 F21^T; F21 F22]` with `F11` its `k`
//! columns and `F22` its `p` pattern rows; it receives the entries of `A`
//! and the update matrices of its children (extend-add), then
//!
//! ```text
//! F11 = L11 D L11^T,   L21 = F21 L11^-T D^-1,   U_s = F22 - L21 D L21^T,
//! ```
//!
//! and `U_s` is passed to the parent on a stack. `[L11; L21]` is stored in
//! place as a `(k + p) x k` column-major block, `D` separately. A diagonal
//! shift (the interior-point method's `Sigma + delta_w I` and `-delta_c I`,
//! which the inertia correction varies on one assembled matrix) enters as
//! each front receives its entries of `A` ([`Multifrontal::factor_shifted`]).
//!
//! Inertia: Sylvester's law of inertia, as for the faer backend (see
//! [`super`]); the pivots are exactly the entries of `D`.
//!
//! Static `2 x 2` pivots ([`Multifrontal::new_paired`]): the pivot order
//! is fixed by the symbolic analysis, so there is no numerical pivoting,
//! but chosen pairs of indices (a constraint row and one of its variables)
//! can be eliminated together as a `2 x 2` block of `D`, the scheme of
//! static pivoting with structured `2 x 2` blocks (Duff and Pralet 2005,
//! "Strategies for scaling and pivoting for sparse symmetric indefinite
//! problems", SIAM J. Matrix Anal. Appl. 27(2)). The fill-reducing order
//! is computed without the pairs and each pair then moved to its later
//! index (on Bryson-Denham the same fill; AMD of the graph with each pair
//! one vertex, Duff and Pralet's choice, filled twice the flops there and
//! four times on the lap-time KKT matrices), the postorder keeps the
//! pair's first index (a child of the second) next to it, and the
//! amalgamation always merges a pair split between two supernodes; in the
//! numeric phase the block's `L` columns are `W D^-1` and its inertia comes
//! from its determinant.
//!
//! Why apex has its own: the fronts of the lap-time KKT matrices are small
//! (tens of rows), where faer's general dense kernels and per-supernode
//! overhead dominate. Measured on the dumped Mugello KKT matrices
//! (`benches/benches/kkt.rs`, a loaded 2-core machine, criterion means):
//! trapezoidal (dimension 30 420) factorisation 7-9 ms against faer's
//! 41 ms, solve 1.5 ms against 2.9 ms; Hermite-Simpson (60 841) 17-23 ms
//! against 56 ms, solve 3.8 ms against 4.7 ms. Whole st-dq lap solves
//! (`apex solve`, 5 m): trapezoidal 7.7-9.8 s in 196 iterations against
//! 16-17 s in 190 with faer, Hermite-Simpson 25-36 s in 321 iterations
//! against 48-50 s in 288; same lap times (142.1860 s, 142.2353 s) and the
//! same Hock-Schittkowski results. The iteration counts differ because the
//! rounding differs (faer's own supernodal mode took 373 iterations on
//! Hermite-Simpson where its simplicial mode took 319).
//!
//! Parallelism ([`Multifrontal::new_with`]): the assembly trees of the
//! lap-time KKT matrices are chains (AMD eliminates the ring of mesh nodes
//! from one place around), so there is no tree parallelism to take until
//! the ordering makes some: [`OrderingKind::Bisection`] cuts the ring at two
//! places into two arcs ordered first and a small separator ordered last.
//! The arcs are two subtrees whose updates meet only in the separator; they
//! are factorised on two rayon threads with their own update stacks, then
//! the second's leftover updates are copied above the first's, which leaves
//! the stack exactly as the sequential pass would, and the top is
//! factorised as usual: the factor is bit-for-bit the sequential one. The
//! forward solve accumulates the two halves' contributions to the top rows
//! in separate buffers (this changes the rounding), the backward solve
//! reads them. Measured speed-ups on the Mugello matrices are in
//! [`crate::Settings::linsolve_threads`].
//!
//! Memory: everything (factor, update stack, panels) is allocated once in
//! [`Multifrontal::new`]; [`LdlSolver::factor`] and
//! [`LdlSolver::solve_in_place`] allocate nothing (with the two-way split,
//! apex's buffers, including the second task's stack and front, are
//! allocated up front; handing the second task to rayon is rayon's own
//! bookkeeping, which the allocation test does not cover).

use pulp::{Simd, WithSimd};

use super::kernels::{Update, axpy_neg, dot, update};
use super::mm::{DumpRequest, write_matrix_market};
use super::ordering::{OrderingKind, bisection_candidates, order};
use super::symbolic::{
    FactorStats, Graph, Partition, Relaxation, Symbolic, SymbolicError, analyse, check_pairs,
    finish, partition,
};
use super::{FactorError, Inertia, LdlSolver};

/// Multifrontal `L D L^T` with a fixed pattern.
#[derive(Clone)]
pub struct Multifrontal {
    sym: Symbolic,
    /// Matrix values in slot order (permuted lower CSC).
    values: Vec<f64>,
    /// `[L11; L21]` blocks of all supernodes, `(k + p) x k` column-major
    /// (the diagonal holds `D`, the strict upper triangle is unused).
    l: Vec<f64>,
    /// `D` in the permuted order.
    d: Vec<f64>,
    /// Off-diagonal of the `2 x 2` pivots, at the first column of each
    /// pair (empty without pairs).
    d_off: Vec<f64>,
    /// Update-matrix stack (each `p x p`, column-major, lower triangle).
    stack: Vec<f64>,
    /// The current front, `(k + p) x (k + p)` column-major.
    front: Vec<f64>,
    /// Right-hand side in the permuted order.
    x: Vec<f64>,
    /// Gathered pattern entries of one supernode during the solve.
    tmp: Vec<f64>,
    /// Two independent subtrees processed side by side, if any.
    split: Option<Split>,
    /// The second subtree's stack, front, solve buffer and its
    /// contributions to the top rows (forward solve); the first subtree
    /// uses the main buffers and `acc_first`.
    second: Workspace,
    acc_first: Vec<f64>,
    factored: bool,
    dump: DumpRequest,
    /// Original `(row, col)` of every value slot, kept only when a dump is
    /// requested.
    dump_pairs: Vec<(usize, usize)>,
}

/// Supernodes `0..first_end` and `first_end..second_end` are two sets of
/// whole subtrees whose roots' parents are all in `second_end..` (the
/// top): the two sets are factorised (and solved) independently, in
/// parallel, and the top after them. Found by [`find_split`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Split {
    first_end: usize,
    second_end: usize,
}

/// Buffers of the second parallel task.
#[derive(Clone, Debug, Default)]
struct Workspace {
    stack: Vec<f64>,
    front: Vec<f64>,
    tmp: Vec<f64>,
    acc: Vec<f64>,
}

impl std::fmt::Debug for Multifrontal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Multifrontal")
            .field("stats", &self.sym.stats)
            .finish()
    }
}

impl Multifrontal {
    /// Symbolic analysis of the symmetric matrix with entries `entries`
    /// (either triangle; duplicates share a slot) and allocation of all
    /// buffers; returns the solver and the value slot of every entry.
    pub fn new(
        dim: usize,
        entries: &[(usize, usize)],
        ordering: OrderingKind,
        relax: Relaxation,
    ) -> Result<(Self, Vec<usize>), SymbolicError> {
        Self::new_with(dim, entries, ordering, relax, false)
    }

    /// As [`Multifrontal::new`]; with `parallel`, two independent subtrees
    /// of the assembly tree (if the ordering has them, e.g.
    /// [`OrderingKind::Bisection`]) are factorised and solved side by side
    /// on the rayon pool. The results do not depend on the number of
    /// threads (`rayon::join` runs both halves in turn when no thread is
    /// free), but differ in rounding from `parallel = false` (the top rows
    /// of the forward solve add the two halves' contributions separately).
    pub fn new_with(
        dim: usize,
        entries: &[(usize, usize)],
        ordering: OrderingKind,
        relax: Relaxation,
        parallel: bool,
    ) -> Result<(Self, Vec<usize>), SymbolicError> {
        Self::new_paired(dim, entries, ordering, relax, parallel, &[])
    }

    /// As [`Multifrontal::new_with`], with `2 x 2` pivots: `partner[i]`
    /// (`usize::MAX`: none) pairs index `i` with another along an entry of
    /// the matrix, both indices of a pair are eliminated together as one
    /// `2 x 2` block of `D` (empty `partner`: `1 x 1` pivots only). Meant
    /// for a constraint row of a KKT matrix and one of its variables: the
    /// row's own pivot is `-delta_c` (tiny) when it is eliminated before
    /// its variables, and the growth that follows costs digits (see
    /// [`crate::Settings::linsolve_pivot_pairs`]); the pair's block
    /// `[h a; a -delta_c]` has the size of `a`.
    pub fn new_paired(
        dim: usize,
        entries: &[(usize, usize)],
        ordering: OrderingKind,
        relax: Relaxation,
        parallel: bool,
        partner: &[usize],
    ) -> Result<(Self, Vec<usize>), SymbolicError> {
        check_pairs(dim, entries, partner)?;
        let mut given = || partner.to_vec();
        Self::new_paired_lazily(dim, entries, ordering, relax, parallel, &mut given)
    }

    /// As [`Multifrontal::new_paired`], with the pairs from `partner`,
    /// called only if they are tried: with [`OrderingKind::Cheapest`] only
    /// for very sparse factors (`PAIR_FLOPS_PER_COLUMN`), so that a caller
    /// whose pairs cost work to choose (the solver reads them off the
    /// Jacobian at the starting point) pays it only then. An empty
    /// `partner()`: no pairs.
    pub fn new_paired_lazily(
        dim: usize,
        entries: &[(usize, usize)],
        ordering: OrderingKind,
        relax: Relaxation,
        parallel: bool,
        partner: &mut dyn FnMut() -> Vec<usize>,
    ) -> Result<(Self, Vec<usize>), SymbolicError> {
        let graph = Graph::new(dim, entries)?;
        if ordering == OrderingKind::Cheapest {
            // Only the partitions (near-linear) are compared: the patterns
            // of a poor candidate cost O(nnz(L)), quadratic e.g. for the
            // input order of a matrix with a dense row eliminated early.
            // The candidates are independent and computed side by side on
            // the rayon pool (the same choice as one after the other).
            let cheaper = |a: Partition, b: Partition| {
                if b.stats.cost() < a.stats.cost() {
                    b
                } else {
                    a
                }
            };
            let of = |kind| partition(&graph, &order(dim, entries, kind), relax, &[]);
            // The cut comes with two orders of its parts
            // (`bisection_orders`); the cheaper is the candidate (the first
            // of equals). Without a cut, AMD of the whole matrix takes its
            // place beside the natural order.
            let cut_or_amd = || -> Result<Result<Partition, Partition>, SymbolicError> {
                let candidates = if parallel {
                    bisection_candidates(&graph, entries, |perm| {
                        partition(&graph, &perm, relax, &[])
                    })
                } else {
                    Vec::new()
                };
                if candidates.is_empty() {
                    return Ok(Err(of(OrderingKind::Amd)?));
                }
                let candidates: Vec<Partition> =
                    candidates.into_iter().collect::<Result<_, _>>()?;
                Ok(Ok(candidates
                    .into_iter()
                    .reduce(cheaper)
                    .expect("a cut has an order")))
            };
            let (natural, cut_or_amd) = rayon::join(|| of(OrderingKind::Natural), cut_or_amd);
            let natural = natural?;
            // The cut is taken when it costs at most `CUT_MAX_EXTRA_COST`
            // times the whole-matrix choice, the cheaper of AMD and the
            // natural order (see there). A cut no dearer than the natural
            // order is taken without analysing AMD of the whole matrix
            // (`CUT_BEFORE_AMD`).
            let mut part = match cut_or_amd? {
                Err(amd) => cheaper(amd, natural),
                Ok(cut) if cut.stats.cost() <= natural.stats.cost() => cut,
                Ok(cut) => {
                    let whole = cheaper(of(OrderingKind::Amd)?, natural);
                    if cut.stats.cost() <= CUT_MAX_EXTRA_COST * whole.stats.cost() {
                        cut
                    } else {
                        whole
                    }
                }
            };
            // The candidate with 2 x 2 pairs, only for very sparse factors
            // (`PAIR_FLOPS_PER_COLUMN`), up to `PAIR_MAX_EXTRA_COST`.
            let partner = if part.stats.flops_supernodal <= PAIR_FLOPS_PER_COLUMN * dim as f64 {
                partner()
            } else {
                Vec::new()
            };
            if !partner.is_empty() {
                check_pairs(dim, entries, &partner)?;
                // The chosen order with each pair moved to its later index:
                // one more partition, no other ordering (on Bryson-Denham
                // the same fill, where AMD of the graph with each pair one
                // vertex fills twice the flops).
                // (should the checked pairs still not fit, the 1 x 1
                // choice stands)
                if let Ok(paired) = partition(&graph, part.order(), relax, &partner)
                    && paired.stats.cost() <= PAIR_MAX_EXTRA_COST * part.stats.cost()
                {
                    part = paired;
                }
            }
            let (sym, slot) = finish(part, entries)?;
            return Ok(Self::from_symbolic(sym, slot, entries, parallel));
        }
        let partner = partner();
        check_pairs(dim, entries, &partner)?;
        let perm = order(dim, entries, ordering);
        let (sym, slot) = finish(partition(&graph, &perm, relax, &partner)?, entries)?;
        Ok(Self::from_symbolic(sym, slot, entries, parallel))
    }

    /// As [`Multifrontal::new`] with a given ordering (`perm[new] = old`).
    pub fn with_order(
        dim: usize,
        entries: &[(usize, usize)],
        perm: &[usize],
        relax: Relaxation,
    ) -> Result<(Self, Vec<usize>), SymbolicError> {
        let (sym, slot) = analyse(dim, entries, perm, relax)?;
        Ok(Self::from_symbolic(sym, slot, entries, false))
    }

    /// Allocates every buffer for the analysis `sym`.
    fn from_symbolic(
        sym: Symbolic,
        slot: Vec<usize>,
        entries: &[(usize, usize)],
        parallel: bool,
    ) -> (Self, Vec<usize>) {
        let dim = sym.dim;
        let (mut fmax, mut pmax) = (0, 0);
        for s in 0..sym.n_supernodes() {
            let (k, p) = sym.shape(s);
            fmax = fmax.max(k + p);
            pmax = pmax.max(p);
        }
        let dump = DumpRequest::from_env();
        let mut dump_pairs = Vec::new();
        if dump.enabled() {
            dump_pairs = vec![(0, 0); sym.front_pos.len()];
            for (&e, &k) in entries.iter().zip(&slot) {
                dump_pairs[k] = e;
            }
        }
        let split = if parallel { find_split(&sym) } else { None };
        let (second, acc_first) = match split {
            Some(sp) => {
                let top = sym.dim - sym.begin[sp.second_end];
                (
                    Workspace {
                        stack: vec![0.0; sym.stack_len],
                        front: vec![0.0; fmax * fmax],
                        tmp: vec![0.0; pmax],
                        acc: vec![0.0; top],
                    },
                    vec![0.0; top],
                )
            }
            None => (Workspace::default(), Vec::new()),
        };
        let me = Self {
            split,
            second,
            acc_first,
            dump,
            dump_pairs,
            values: vec![0.0; sym.front_pos.len()],
            l: vec![0.0; sym.len_val()],
            d: vec![0.0; dim],
            d_off: vec![0.0; if sym.paired.is_empty() { 0 } else { dim }],
            stack: vec![0.0; sym.stack_len],
            front: vec![0.0; fmax * fmax],
            x: vec![0.0; dim],
            tmp: vec![0.0; pmax],
            factored: false,
            sym,
        };
        (me, slot)
    }

    /// The same analysis with buffers of its own, zeroed (no factorisation):
    /// what a clone is without copying the factor.
    pub fn analysis_copy(&self) -> Self {
        let zeros = |v: &Vec<f64>| vec![0.0; v.len()];
        Self {
            sym: self.sym.clone(),
            values: zeros(&self.values),
            l: zeros(&self.l),
            d: zeros(&self.d),
            d_off: zeros(&self.d_off),
            stack: zeros(&self.stack),
            front: zeros(&self.front),
            x: zeros(&self.x),
            tmp: zeros(&self.tmp),
            split: self.split,
            second: Workspace {
                stack: zeros(&self.second.stack),
                front: zeros(&self.second.front),
                tmp: zeros(&self.second.tmp),
                acc: zeros(&self.second.acc),
            },
            acc_first: zeros(&self.acc_first),
            factored: false,
            dump: self.dump.clone(),
            dump_pairs: self.dump_pairs.clone(),
        }
    }

    /// Fill and flop counts of the symbolic factorisation.
    pub fn stats(&self) -> FactorStats {
        self.sym.stats
    }

    /// Whether the factorisation uses the `2 x 2` pivots asked for
    /// ([`Multifrontal::new_paired`]).
    pub fn is_paired(&self) -> bool {
        !self.sym.paired.is_empty()
    }

    /// Number of stored matrix entries (one triangle).
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    /// Number of stored factor entries (supernodal layout).
    pub fn nnz_factor(&self) -> usize {
        self.l.len()
    }

    /// Whether two subtrees are factorised in parallel, and their shares of
    /// the factorisation flops.
    pub fn parallel_shares(&self) -> Option<(f64, f64)> {
        let sp = self.split?;
        let flops = |r: std::ops::Range<usize>| -> f64 {
            r.map(|s| {
                let (k, p) = self.sym.shape(s);
                super::symbolic::front_flops(k, p)
            })
            .sum()
        };
        let total = flops(0..self.sym.n_supernodes());
        Some((
            flops(0..sp.first_end) / total,
            flops(sp.first_end..sp.second_end) / total,
        ))
    }
}

/// Below this many flops the factorisation is not split (thread hand-over
/// costs more than it saves). With a polling partner (`active_wait`) the
/// hand-over costs a few microseconds, and the point mass's KKT matrices
/// on Mugello (Hermite-Simpson 2.0e6 flops in 3 152 supernodes, trapezoid
/// 8.4e5 in 1 049) gain from the split although their time is per-front
/// overhead more than flops: 46 factorisations 0.082 -> 0.050 s and 70
/// solves 0.038 -> 0.025 s (four alternating runs, 2e6 against this 5e5).
const MIN_SPLIT_FLOPS: f64 = 5e5;

/// A two-way split of the supernodes (see [`Split`]) with each side at
/// least 20 % of the flops and the top at most 20 %, or `None`.
///
/// From the root, descend into the child that holds most of the work
/// while one does; at the first node `v` whose children share it, cut the
/// children (in postorder) into the prefix and the rest that balance
/// best. Everything before the cut (including light subtrees hanging off
/// the path above `v`) is the first set, the rest of `v`'s subtree the
/// second, `v` and above the top. The subtree property is then checked
/// directly: every supernode's parent lies in its own set or in the top.
fn find_split(sym: &Symbolic) -> Option<Split> {
    let ns = sym.n_supernodes();
    let own: Vec<f64> = (0..ns)
        .map(|s| {
            let (k, p) = sym.shape(s);
            super::symbolic::front_flops(k, p)
        })
        .collect();
    let total: f64 = own.iter().sum();
    if ns < 3 || total < MIN_SPLIT_FLOPS {
        return None;
    }
    let mut parent = vec![usize::MAX; ns];
    for s in 0..ns {
        for &c in &sym.child[sym.child_ptr[s]..sym.child_ptr[s + 1]] {
            parent[c] = s;
        }
    }
    let mut work = own.clone();
    for s in 0..ns {
        if parent[s] != usize::MAX {
            work[parent[s]] += work[s];
        }
    }
    // prefix[i] = flops of supernodes 0..i.
    let mut prefix = vec![0.0; ns + 1];
    for s in 0..ns {
        prefix[s + 1] = prefix[s] + own[s];
    }
    let mut v = (0..ns)
        .filter(|&s| parent[s] == usize::MAX)
        .max_by(|&a, &b| work[a].total_cmp(&work[b]))?;
    loop {
        let kids = &sym.child[sym.child_ptr[v]..sym.child_ptr[v + 1]];
        let heavy = kids
            .iter()
            .copied()
            .max_by(|&a, &b| work[a].total_cmp(&work[b]))?;
        if work[heavy] > 0.8 * (work[v] - own[v]) {
            v = heavy;
            continue;
        }
        // Cut after child kids[j]: first = 0..=kids[j], second = kids[j]+1..v.
        let (mut best, mut best_min) = (None, 0.0);
        for &c in &kids[..kids.len() - 1] {
            let w1 = prefix[c + 1];
            let w2 = prefix[v] - prefix[c + 1];
            if w1.min(w2) > best_min {
                best_min = w1.min(w2);
                best = Some(c + 1);
            }
        }
        let first_end = best?;
        let split = Split {
            first_end,
            second_end: v,
        };
        let (w1, w2) = (prefix[first_end], prefix[v] - prefix[first_end]);
        let balanced = w1.min(w2) >= 0.2 * total && total - w1 - w2 <= 0.2 * total;
        let side = |s: usize| {
            if s < first_end {
                0
            } else if s < v {
                1
            } else {
                2
            }
        };
        let closed = (0..v).all(|s| {
            parent[s] == usize::MAX || {
                let sp = side(parent[s]);
                sp == side(s) || sp == 2
            }
        });
        return (balanced && closed).then_some(split);
    }
}

/// The numeric factorisation of the supernodes `range`, run through
/// [`pulp::Arch::dispatch`]: `l` and `d` are the factor storage of exactly
/// these supernodes, `top` the stack height they start on. Returns the
/// inertia of their pivots and the stack height they leave.
struct FactorOp<'a> {
    sym: &'a Symbolic,
    values: &'a [f64],
    /// Added to the diagonal (indexed like the matrix), if any.
    shift: Option<&'a [f64]>,
    range: std::ops::Range<usize>,
    l: &'a mut [f64],
    d: &'a mut [f64],
    /// Like `d`, for the off-diagonals of `2 x 2` pivots (empty without).
    d_off: &'a mut [f64],
    stack: &'a mut [f64],
    front: &'a mut [f64],
    top: usize,
}

/// Eliminates the `2 x 2` pivot of front columns `j, j + 1` (front `fr`,
/// leading dimension `f`): `accept(a, off, c)` checks the block
/// `[a off; off c]` and returns its determinant; the columns `j + 2..j1`
/// of the panel are updated, the block's `L` columns (`W D^-1`, zero in
/// the pair's own off-diagonal) and diagonal go to `blk`.
#[inline(always)]
fn pivot_2x2<S: Simd>(
    simd: S,
    fr: &mut [f64],
    blk: &mut [f64],
    f: usize,
    j: usize,
    j1: usize,
    accept: impl FnOnce(f64, f64, f64) -> Result<f64, FactorError>,
) -> Result<(), FactorError> {
    let (a, off, c) = (fr[j * f + j], fr[j * f + j + 1], fr[(j + 1) * f + j + 1]);
    let det = accept(a, off, c)?;
    // D^-1 = [ia ib; ib ic]
    let (ia, ib, ic) = (c / det, -off / det, a / det);
    let (left, right) = fr.split_at_mut((j + 2) * f);
    let (w0, w1) = (&left[j * f..(j + 1) * f], &left[(j + 1) * f..(j + 2) * f]);
    for cc in j + 2..j1 {
        let (l0, l1) = (w0[cc] * ia + w1[cc] * ib, w0[cc] * ib + w1[cc] * ic);
        let col = &mut right[(cc - j - 2) * f + cc..][..f - cc];
        axpy_neg(simd, col, l0, &w0[cc..f]);
        axpy_neg(simd, col, l1, &w1[cc..f]);
    }
    blk[j * f + j] = a;
    blk[j * f + j + 1] = 0.0;
    blk[(j + 1) * f + j + 1] = c;
    for i in j + 2..f {
        blk[j * f + i] = w0[i] * ia + w1[i] * ib;
        blk[(j + 1) * f + i] = w0[i] * ib + w1[i] * ic;
    }
    Ok(())
}

/// The `2 x 2` pivot pairs ([`Multifrontal::new_paired`]) are tried only
/// for factors this sparse (supernodal multiply-adds per column of the
/// best `1 x 1` order of the whole matrix): there, as in the chain of
/// Bryson-Denham (30 per column), a pair's two columns have nearly the
/// same pattern and pairing adds no fill. The brachistochrone has 71 per
/// column (pairs would cost 15 % more), the lap-time KKT matrices 80-95
/// (point mass) and 340-590 (single track; pairs fill 2.7-4 times the
/// flops there); not trying them keeps their symbolic analysis as fast as
/// without pairs. (Figures from a development build that printed the
/// candidates' statistics.)
const PAIR_FLOPS_PER_COLUMN: f64 = 64.0;

/// The bisection cut ([`OrderingKind::Bisection`]) is taken when its
/// predicted cost is at most this many times the whole-matrix choice's:
/// its two subtrees run side by side in 0.5-0.7 of the time of one pass
/// (measured on the lap-time KKT matrices), so a cut with somewhat more
/// work still factorises and solves faster on two cores. On Bryson-Denham
/// (a chain; the cut costs 1.19 times the whole order) taking it kept the
/// iterations (27 / 25 at N = 10 000 / 100 000) and cut the solve from
/// 0.210 to 0.175 s and from 2.85 to 2.59 s (`ADAPTIVE=1 cargo run
/// --release -p apex-nlp --example scalable_run -- bd 10000 100000`); with
/// `1 x 1` pivots only (before [`Multifrontal::new_paired`]) it had cost
/// iterations there, hence the earlier limit of 1.1. Of the lap-time
/// matrices scanned with a development build that printed each ratio (the
/// default homotopy on the 14 circuits with Hermite-Simpson, battery on and
/// off, and the trapezoid, battery on; bench-a at 10-1.25 m) every
/// Hermite-Simpson cut costs at most 1.0025 times the whole order; the
/// trapezoidal single-track matrices of the handling circuit and bench-a
/// 1.10-1.16 (and Mugello's with the battery off), which the limit now
/// takes.
const CUT_MAX_EXTRA_COST: f64 = 1.25;

// `CUT_BEFORE_AMD`: a cut that costs no more than the natural order is
// taken without the AMD ordering of the whole matrix, which is then only
// a veto: the cut is AMD on both sides of a small separator, and on the
// lap-time KKT matrices every Hermite-Simpson cut costs at most 1.0025
// times the whole matrix's AMD (see `CUT_MAX_EXTRA_COST`), which in turn
// costs about half the natural order (Mugello ST-DQ: cut 4.72e7, AMD
// 4.82e7, natural 9.56e7). The choice differs from comparing with AMD
// only where AMD of the whole matrix would beat such a cut by more than
// the 25 % margin. Skipping it saves a quarter of the analysis there
// (AMD and its partition: 418 of 1648 million instructions, callgrind, on
// Mugello's ST-DQ matrix). The trapezoidal matrices, whose cuts cost
// 1.10-1.16 times the natural order, still analyse AMD, after the other
// two.

/// The candidate with `2 x 2` pivot pairs is taken when its predicted cost
/// is at most this many times the `1 x 1` choice's: its paired rows need no
/// static regularisation, which saves refinement steps (see
/// [`crate::Settings::linsolve_pivot_pairs`]).
const PAIR_MAX_EXTRA_COST: f64 = 1.1;

/// Panel block width of the partial factorisation of a front.
const PANEL: usize = 8;

impl WithSimd for FactorOp<'_> {
    type Output = Result<(Inertia, usize), FactorError>;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
        let FactorOp {
            sym,
            values,
            shift,
            range,
            l,
            d,
            d_off,
            stack,
            front,
            mut top,
        } = self;
        let paired = &sym.paired[..];
        let l_off = sym.val_ptr[range.start];
        let d_base = sym.begin[range.start];
        let mut inertia = Inertia::default();
        for s in range {
            let b = sym.begin[s];
            let (k, p) = sym.shape(s);
            let f = k + p;
            let fr = &mut front[..f * f];
            // 1. Zero the lower triangle of the front, assemble A.
            for j in 0..f {
                fr[j * f + j..(j + 1) * f].fill(0.0);
            }
            let (q0, q1) = (sym.slot_of_col[b], sym.slot_of_col[b + k]);
            for (&pos, &v) in sym.front_pos[q0..q1].iter().zip(&values[q0..q1]) {
                fr[pos as usize] += v;
            }
            if let Some(shift) = shift {
                for (j, &old) in sym.perm[b..b + k].iter().enumerate() {
                    fr[j * f + j] += shift[old];
                }
            }
            // 2. Extend-add the children's updates (top of the stack).
            let kids = &sym.child[sym.child_ptr[s]..sym.child_ptr[s + 1]];
            let used: usize = kids
                .iter()
                .map(|&c| {
                    let pc = sym.row_ptr[c + 1] - sym.row_ptr[c];
                    pc * pc
                })
                .sum();
            let base = top - used;
            let mut off = base;
            for &c in kids {
                let (r0, r1) = (sym.row_ptr[c], sym.row_ptr[c + 1]);
                let pc = r1 - r0;
                let uc = &stack[off..off + pc * pc];
                let rel = &sym.rel[r0..r1];
                for j in 0..pc {
                    let col = &mut fr[rel[j] as usize * f..][..f];
                    for (&r, &v) in rel[j..].iter().zip(&uc[j * pc + j..(j + 1) * pc]) {
                        col[r as usize] += v;
                    }
                }
                off += pc * pc;
            }
            // 3. Panel: blocked right-looking L D L^T of the first k
            // columns. The front keeps W = L D (unscaled) below the
            // diagonal, the factor storage receives L.
            let blk = &mut l[sym.val_ptr[s] - l_off..sym.val_ptr[s + 1] - l_off];
            let mut j0 = 0;
            while j0 < k {
                let mut j1 = (j0 + PANEL).min(k);
                if !paired.is_empty() && j1 < k && paired[b + j1 - 1] {
                    j1 += 1; // a pair stays in one panel
                }
                let mut j = j0;
                while j < j1 {
                    if !paired.is_empty() && paired[b + j] {
                        pivot_2x2(simd, fr, blk, f, j, j1, |a, off, c| {
                            let det = a * c - off * off;
                            if det == 0.0 || !det.is_finite() {
                                return Err(FactorError::ZeroPivot(b + j));
                            }
                            if det < 0.0 {
                                inertia.positive += 1;
                                inertia.negative += 1;
                            } else if a > 0.0 {
                                inertia.positive += 2;
                            } else {
                                inertia.negative += 2;
                            }
                            d[b + j - d_base] = a;
                            d[b + j + 1 - d_base] = c;
                            d_off[b + j - d_base] = off;
                            Ok(det)
                        })?;
                        j += 2;
                        continue;
                    }
                    let dj = fr[j * f + j];
                    if dj == 0.0 || !dj.is_finite() {
                        return Err(FactorError::ZeroPivot(b + j));
                    }
                    d[b + j - d_base] = dj;
                    if dj > 0.0 {
                        inertia.positive += 1;
                    } else {
                        inertia.negative += 1;
                    }
                    let inv = 1.0 / dj;
                    let (left, right) = fr.split_at_mut((j + 1) * f);
                    let wj = &left[j * f..];
                    for c in j + 1..j1 {
                        let lc = wj[c] * inv;
                        axpy_neg(
                            simd,
                            &mut right[(c - j - 1) * f + c..][..f - c],
                            lc,
                            &wj[c..f],
                        );
                    }
                    blk[j * f + j] = dj;
                    for (o, &w) in blk[j * f + j + 1..(j + 1) * f]
                        .iter_mut()
                        .zip(&wj[j + 1..f])
                    {
                        *o = w * inv;
                    }
                    j += 1;
                }
                if j1 < k {
                    let (left, right) = fr.split_at_mut(j1 * f);
                    let op = Update {
                        kk: j1 - j0,
                        a: &left[j0 * f + j1..],
                        lda: f,
                        w: &blk[j0 * f + j1..],
                        ldw: f,
                        src: None,
                    };
                    update(simd, &op, f - j1, k - j1, true, &mut right[j1..], f);
                }
                j0 = j1;
            }
            // 4. U_s = F22 - L21 W21^T, written over the consumed children.
            if p > 0 {
                let op = Update {
                    kk: k,
                    a: &blk[k..],
                    lda: f,
                    w: &fr[k..],
                    ldw: f,
                    src: Some((&fr[k * f + k..], f)),
                };
                update(simd, &op, p, p, true, &mut stack[base..base + p * p], p);
            }
            top = base + p * p;
        }
        Ok((inertia, top))
    }
}

/// Where the solution entries a range of supernodes touches live: its own
/// columns `own_start..` in `own`, and the top rows `top_start..` (columns
/// of later supernodes) in `top`. Without a split, `own` is the whole
/// vector and `top` is empty.
struct View<'a, T> {
    own: &'a mut [f64],
    own_start: usize,
    top: T,
    top_start: usize,
}

/// Forward substitution `L y = b` over the supernodes `range`; the
/// contributions to rows at or after `top_start` are added into `top`.
struct ForwardOp<'a, 'v> {
    sym: &'a Symbolic,
    l: &'a [f64],
    range: std::ops::Range<usize>,
    x: View<'v, &'v mut [f64]>,
    tmp: &'a mut [f64],
}

impl WithSimd for ForwardOp<'_, '_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let ForwardOp {
            sym,
            l,
            range,
            x,
            tmp,
        } = self;
        let View {
            own,
            own_start,
            top,
            top_start,
        } = x;
        for s in range {
            let b = sym.begin[s];
            let (k, p) = sym.shape(s);
            let f = k + p;
            let blk = &l[sym.val_ptr[s]..sym.val_ptr[s + 1]];
            let rows = &sym.rows[sym.row_ptr[s]..sym.row_ptr[s + 1]];
            let t = &mut tmp[..p];
            t.fill(0.0);
            let xs = &mut own[b - own_start..b - own_start + k];
            for j in 0..k {
                let xj = xs[j];
                let col = &blk[j * f..(j + 1) * f];
                axpy_neg(simd, &mut xs[j + 1..], xj, &col[j + 1..k]);
                axpy_neg(simd, t, xj, &col[k..]);
            }
            for (&r, &v) in rows.iter().zip(t.iter()) {
                let r = r as usize;
                if r < top_start {
                    own[r - own_start] += v;
                } else {
                    top[r - top_start] += v;
                }
            }
        }
    }
}

/// Backward substitution `L^T x = y` over the supernodes `range` (in
/// reverse), reading the already solved rows at or after `top_start` from
/// `top`.
struct BackwardOp<'a, 'v> {
    sym: &'a Symbolic,
    l: &'a [f64],
    range: std::ops::Range<usize>,
    x: View<'v, &'v [f64]>,
    tmp: &'a mut [f64],
}

impl WithSimd for BackwardOp<'_, '_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let BackwardOp {
            sym,
            l,
            range,
            x,
            tmp,
        } = self;
        let View {
            own,
            own_start,
            top,
            top_start,
        } = x;
        for s in range.rev() {
            let b = sym.begin[s];
            let (k, p) = sym.shape(s);
            let f = k + p;
            let blk = &l[sym.val_ptr[s]..sym.val_ptr[s + 1]];
            let rows = &sym.rows[sym.row_ptr[s]..sym.row_ptr[s + 1]];
            let t = &mut tmp[..p];
            for (v, &r) in t.iter_mut().zip(rows) {
                let r = r as usize;
                *v = if r < top_start {
                    own[r - own_start]
                } else {
                    top[r - top_start]
                };
            }
            let xs = &mut own[b - own_start..b - own_start + k];
            for j in (0..k).rev() {
                let col = &blk[j * f..(j + 1) * f];
                let acc = dot(simd, &col[k..], t) + dot(simd, &col[j + 1..k], &xs[j + 1..]);
                xs[j] -= acc;
            }
        }
    }
}

impl LdlSolver for Multifrontal {
    fn dim(&self) -> usize {
        self.sym.dim
    }

    fn values_mut(&mut self) -> &mut [f64] {
        self.factored = false;
        &mut self.values
    }

    fn factor(&mut self) -> Result<Inertia, FactorError> {
        self.factor_with(None)
    }

    fn solve_in_place(&mut self, rhs: &mut [f64]) {
        self.solve(rhs);
    }
}

impl Multifrontal {
    /// Factorises the current values plus `diag(shift)` (`shift` indexed like
    /// the matrix). The values stay as they are, so the retries of an
    /// inertia correction, which change only the diagonal, need not rewrite
    /// them: writing the diagonal into the values touches one cache line per
    /// column of a matrix that may not fit in the caches, while the front
    /// assembly reads those lines anyway. The result is bitwise that of
    /// writing `value + shift` into the diagonal slots and calling
    /// [`LdlSolver::factor`] (the front starts at zero, takes the value, then
    /// the shift, then the children's updates).
    pub fn factor_shifted(&mut self, shift: &[f64]) -> Result<Inertia, FactorError> {
        assert_eq!(shift.len(), self.sym.dim, "one shift per row");
        self.factor_with(Some(shift))
    }

    fn factor_with(&mut self, shift: Option<&[f64]>) -> Result<Inertia, FactorError> {
        self.factored = false;
        let sym = &self.sym;
        let arch = pulp::Arch::new();
        let r = match self.split {
            None => arch
                .dispatch(FactorOp {
                    sym,
                    values: &self.values,
                    shift,
                    range: 0..sym.n_supernodes(),
                    l: &mut self.l,
                    d: &mut self.d,
                    d_off: &mut self.d_off,
                    stack: &mut self.stack,
                    front: &mut self.front,
                    top: 0,
                })
                .map(|(inertia, _)| inertia),
            Some(Split {
                first_end,
                second_end,
            }) => {
                let (l1, rest) = self.l.split_at_mut(sym.val_ptr[first_end]);
                let (l2, l3) = rest.split_at_mut(sym.val_ptr[second_end] - sym.val_ptr[first_end]);
                let (d1, rest) = self.d.split_at_mut(sym.begin[first_end]);
                let (d2, d3) = rest.split_at_mut(sym.begin[second_end] - sym.begin[first_end]);
                let (o1, o2, o3) =
                    split3(&mut self.d_off, sym.begin[first_end], sym.begin[second_end]);
                let values = &self.values;
                let (stack, front) = (&mut self.stack, &mut self.front);
                let ws = &mut self.second;
                let (r1, r2) = rayon::join(
                    || {
                        arch.dispatch(FactorOp {
                            sym,
                            values,
                            shift,
                            range: 0..first_end,
                            l: l1,
                            d: d1,
                            d_off: o1,
                            stack: &mut stack[..],
                            front: &mut front[..],
                            top: 0,
                        })
                    },
                    || {
                        arch.dispatch(FactorOp {
                            sym,
                            values,
                            shift,
                            range: first_end..second_end,
                            l: l2,
                            d: d2,
                            d_off: o2,
                            stack: &mut ws.stack,
                            front: &mut ws.front,
                            top: 0,
                        })
                    },
                );
                match (r1, r2) {
                    (Ok((i1, top1)), Ok((i2, top2))) => {
                        // The stack as the sequential pass leaves it: the
                        // first set's updates, then the second's.
                        stack[top1..top1 + top2].copy_from_slice(&ws.stack[..top2]);
                        arch.dispatch(FactorOp {
                            sym,
                            values,
                            shift,
                            range: second_end..sym.n_supernodes(),
                            l: l3,
                            d: d3,
                            d_off: o3,
                            stack,
                            front,
                            top: top1 + top2,
                        })
                        .map(|(i3, _)| Inertia {
                            positive: i1.positive + i2.positive + i3.positive,
                            negative: i1.negative + i2.negative + i3.negative,
                            zero: 0,
                        })
                    }
                    (Err(e), _) | (Ok(_), Err(e)) => Err(e),
                }
            }
        };
        self.factored = r.is_ok();
        if let Some(path) = self.dump.next(self.sym.dim) {
            let entries = self
                .dump_pairs
                .iter()
                .zip(&self.values)
                .map(|(&(i, j), &v)| {
                    let d = match shift {
                        Some(sh) if i == j => sh[i],
                        _ => 0.0,
                    };
                    (i, j, v + d)
                });
            match write_matrix_market(&path, self.sym.dim, entries, r.ok()) {
                Ok(()) => eprintln!("apex-nlp: KKT matrix written to {}", path.display()),
                Err(e) => eprintln!("apex-nlp: cannot write {}: {e}", path.display()),
            }
        }
        r
    }

    fn solve(&mut self, rhs: &mut [f64]) {
        assert!(
            self.factored,
            "solve_in_place called without a valid factorisation"
        );
        let sym = &self.sym;
        for (xi, &o) in self.x.iter_mut().zip(&sym.perm) {
            *xi = rhs[o];
        }
        let arch = pulp::Arch::new();
        let ns = sym.n_supernodes();
        let (l, tmp) = (&self.l[..], &mut self.tmp[..]);
        match self.split {
            None => {
                arch.dispatch(ForwardOp {
                    sym,
                    l,
                    range: 0..ns,
                    x: View {
                        own: &mut self.x,
                        own_start: 0,
                        top: &mut [],
                        top_start: sym.dim,
                    },
                    tmp,
                });
                diag_solve(&mut self.x, &self.d, &self.d_off, &sym.paired);
                arch.dispatch(BackwardOp {
                    sym,
                    l,
                    range: 0..ns,
                    x: View {
                        own: &mut self.x,
                        own_start: 0,
                        top: &[],
                        top_start: sym.dim,
                    },
                    tmp,
                });
            }
            Some(Split {
                first_end,
                second_end,
            }) => {
                let (c1, c2) = (sym.begin[first_end], sym.begin[second_end]);
                let (x1, rest) = self.x.split_at_mut(c1);
                let (x2, x3) = rest.split_at_mut(c2 - c1);
                let (acc1, ws) = (&mut self.acc_first, &mut self.second);
                acc1.fill(0.0);
                ws.acc.fill(0.0);
                rayon::join(
                    || {
                        arch.dispatch(ForwardOp {
                            sym,
                            l,
                            range: 0..first_end,
                            x: View {
                                own: &mut x1[..],
                                own_start: 0,
                                top: &mut acc1[..],
                                top_start: c2,
                            },
                            tmp: &mut tmp[..],
                        })
                    },
                    || {
                        arch.dispatch(ForwardOp {
                            sym,
                            l,
                            range: first_end..second_end,
                            x: View {
                                own: &mut x2[..],
                                own_start: c1,
                                top: &mut ws.acc[..],
                                top_start: c2,
                            },
                            tmp: &mut ws.tmp,
                        })
                    },
                );
                for ((x, a1), a2) in x3.iter_mut().zip(acc1.iter()).zip(&ws.acc) {
                    *x += a1 + a2;
                }
                arch.dispatch(ForwardOp {
                    sym,
                    l,
                    range: second_end..ns,
                    x: View {
                        own: &mut x3[..],
                        own_start: c2,
                        top: &mut [],
                        top_start: sym.dim,
                    },
                    tmp: &mut tmp[..],
                });
                // Pairs never straddle the parts (one supernode each).
                for (x, r) in [
                    (&mut *x1, 0..c1),
                    (&mut *x2, c1..c2),
                    (&mut *x3, c2..sym.dim),
                ] {
                    let (o, p) = if sym.paired.is_empty() {
                        (&[][..], &[][..])
                    } else {
                        (&self.d_off[r.clone()], &sym.paired[r.clone()])
                    };
                    diag_solve(x, &self.d[r], o, p);
                }
                arch.dispatch(BackwardOp {
                    sym,
                    l,
                    range: second_end..ns,
                    x: View {
                        own: &mut x3[..],
                        own_start: c2,
                        top: &[],
                        top_start: sym.dim,
                    },
                    tmp: &mut tmp[..],
                });
                let x3 = &x3[..];
                rayon::join(
                    || {
                        arch.dispatch(BackwardOp {
                            sym,
                            l,
                            range: 0..first_end,
                            x: View {
                                own: x1,
                                own_start: 0,
                                top: x3,
                                top_start: c2,
                            },
                            tmp,
                        })
                    },
                    || {
                        arch.dispatch(BackwardOp {
                            sym,
                            l,
                            range: first_end..second_end,
                            x: View {
                                own: x2,
                                own_start: c1,
                                top: x3,
                                top_start: c2,
                            },
                            tmp: &mut ws.tmp,
                        })
                    },
                );
            }
        }
        for (xi, &o) in self.x.iter().zip(&sym.perm) {
            rhs[o] = *xi;
        }
    }
}

/// `x = D^-1 x` for the block diagonal `D` (`d` its diagonal, `d_off` the
/// off-diagonals of the `2 x 2` blocks at `paired` columns; both empty
/// without pairs).
fn diag_solve(x: &mut [f64], d: &[f64], d_off: &[f64], paired: &[bool]) {
    if paired.is_empty() {
        for (xi, &di) in x.iter_mut().zip(d) {
            *xi /= di;
        }
        return;
    }
    let mut j = 0;
    while j < x.len() {
        if paired[j] {
            let (a, off, c) = (d[j], d_off[j], d[j + 1]);
            let det = a * c - off * off;
            let (y0, y1) = (x[j], x[j + 1]);
            x[j] = (c * y0 - off * y1) / det;
            x[j + 1] = (a * y1 - off * y0) / det;
            j += 2;
        } else {
            x[j] /= d[j];
            j += 1;
        }
    }
}

/// `v` split at `a` and `b`, or three empty slices if `v` is empty.
fn split3(v: &mut [f64], a: usize, b: usize) -> (&mut [f64], &mut [f64], &mut [f64]) {
    if v.is_empty() {
        return (&mut [], &mut [], &mut []);
    }
    let (v1, rest) = v.split_at_mut(a);
    let (v2, v3) = rest.split_at_mut(b - a);
    (v1, v2, v3)
}

/// Fill and flops of an ordering without allocating a solver.
pub fn analyse_ordering(
    dim: usize,
    entries: &[(usize, usize)],
    perm: &[usize],
    relax: Relaxation,
) -> Result<FactorStats, SymbolicError> {
    Ok(analyse(dim, entries, perm, relax)?.0.stats)
}

#[cfg(test)]
mod tests {
    use super::super::FactorMode;
    use super::super::FaerLdl;
    use super::super::synthetic::RingKkt;
    use super::*;

    /// Normwise backward error `|b - A x| / (|A| |x| + |b|)` (max norms).
    fn residual(m: &super::super::mm::SymmetricTriplets, x: &[f64], b: &[f64]) -> f64 {
        let mut r = b.to_vec();
        let mut row_abs = vec![0.0f64; m.dim];
        for (&(i, j), &v) in m.entries.iter().zip(&m.values) {
            r[i] -= v * x[j];
            row_abs[i] += v.abs();
            if i != j {
                r[j] -= v * x[i];
                row_abs[j] += v.abs();
            }
        }
        let amax = |v: &[f64]| v.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        amax(&r) / (amax(&row_abs) * amax(x) + amax(b))
    }

    /// The two-way parallel factorisation of a bisection-ordered ring (the
    /// lap-time KKT structure) and of a chain, with both orders of the
    /// parts: same factor bit for bit as the sequential pass over the same
    /// analysis, same inertia, solution as accurate.
    #[test]
    fn parallel_split_matches_sequential() {
        for (nodes, periodic, shift) in [(400, true, 4.0), (400, false, 4.0), (300, true, -1.0)] {
            let m = RingKkt {
                nodes,
                periodic,
                shift,
                ..Default::default()
            }
            .build();
            let orders = super::super::bisection_orders(m.dim, &m.entries);
            assert_eq!(orders.len(), 2, "parts alone and with the separator clique");
            for (variant, perm) in orders.iter().enumerate() {
                let mut seen = vec![false; m.dim];
                for &v in perm {
                    assert!(!seen[v], "not a permutation");
                    seen[v] = true;
                }
                assert_eq!(perm.len(), m.dim);
                check_split(&m, perm, variant == 0);
            }
        }
    }

    /// A copy of the analysis factorises and solves bit for bit as the
    /// original (split and sequential), whatever the original held.
    #[test]
    fn analysis_copy_factorises_as_the_original() {
        let m = RingKkt {
            nodes: 300,
            periodic: true,
            shift: 4.0,
            ..Default::default()
        }
        .build();
        for parallel in [false, true] {
            let analyse = || {
                let (cheapest, relax) = (OrderingKind::Cheapest, Relaxation::default());
                Multifrontal::new_with(m.dim, &m.entries, cheapest, relax, parallel).unwrap()
            };
            let (mut original, slot) = analyse();
            load(&mut original, &slot, &m.values);
            original.factor().unwrap();
            let mut copy = original.analysis_copy();
            // the original factorised once more with other values
            let other: Vec<f64> = m.values.iter().map(|v| 2.0 * v).collect();
            load(&mut original, &slot, &other);
            original.factor().unwrap();
            load(&mut copy, &slot, &m.values);
            let (mut fresh, fresh_slot) = analyse();
            assert_eq!(fresh_slot, slot);
            load(&mut fresh, &slot, &m.values);
            assert_eq!(copy.factor().unwrap(), fresh.factor().unwrap());
            let b: Vec<f64> = (0..m.dim).map(|i| 1.0 + (i % 7) as f64).collect();
            let (mut x, mut y) = (b.clone(), b.clone());
            copy.solve_in_place(&mut x);
            fresh.solve_in_place(&mut y);
            assert!(x.iter().zip(&y).all(|(a, b)| a.to_bits() == b.to_bits()));
        }
    }

    /// `factor_shifted(shift)` is bitwise `factor()` on the values with the
    /// shift written into the diagonal, sequential and split, and leaves the
    /// values as they were (a second shift needs no reassembly).
    #[test]
    fn shifted_factorisation_is_the_written_diagonal_bit_for_bit() {
        let mut rng = Lcg(11);
        let ring = RingKkt {
            nodes: 300,
            periodic: true,
            shift: 4.0,
            ..Default::default()
        }
        .build();
        let mut cases = vec![ring];
        for case in 0..20 {
            let dim = 1 + rng.below(120);
            let per_row = 1 + rng.below(4);
            cases.push(random_matrix(&mut rng, dim, per_row, case % 2 == 0).0);
        }
        for m in &cases {
            for parallel in [false, true] {
                let build = || {
                    Multifrontal::new_with(
                        m.dim,
                        &m.entries,
                        OrderingKind::Cheapest,
                        Relaxation::default(),
                        parallel,
                    )
                    .expect("mf")
                };
                let ((mut a, slot), (mut b, _)) = (build(), build());
                let rhs: Vec<f64> = (0..m.dim).map(|_| rng.next() - 0.5).collect();
                load(&mut b, &slot, &m.values);
                let assembled = b.values.clone();
                for round in 0..2 {
                    let shift: Vec<f64> = (0..m.dim)
                        .map(|_| round as f64 * (rng.next() - 0.3))
                        .collect();
                    let mut written = m.values.clone();
                    for (&(i, j), v) in m.entries.iter().zip(written.iter_mut()) {
                        if i == j {
                            *v += shift[i];
                        }
                    }
                    load(&mut a, &slot, &written);
                    let (ia, ib) = (a.factor(), b.factor_shifted(&shift));
                    assert_eq!(ia, ib, "dim {} parallel {parallel} round {round}", m.dim);
                    assert_eq!(b.values, assembled, "the values are left alone");
                    if ia.is_ok() {
                        assert_eq!(a.l, b.l);
                        assert_eq!(a.d, b.d);
                        let (mut xa, mut xb) = (rhs.clone(), rhs.clone());
                        a.solve_in_place(&mut xa);
                        b.solve_in_place(&mut xb);
                        assert_eq!(xa, xb);
                    }
                }
            }
        }
    }

    /// For one order: the split (required with `must_split`) gives the
    /// sequential factor bit for bit and as accurate a solution.
    fn check_split(m: &super::super::mm::SymmetricTriplets, perm: &[usize], must_split: bool) {
        let (sym_p, slot) =
            analyse(m.dim, &m.entries, perm, Relaxation::default()).expect("analysis");
        let (sym_s, _) = analyse(m.dim, &m.entries, perm, Relaxation::default()).expect("analysis");
        let (mut par, _) = Multifrontal::from_symbolic(sym_p, slot.clone(), &m.entries, true);
        let (mut seq, _) = Multifrontal::from_symbolic(sym_s, slot.clone(), &m.entries, false);
        let Some((a, b)) = par.parallel_shares() else {
            assert!(!must_split, "the bisection order splits");
            return;
        };
        assert!(a > 0.2 && b > 0.2, "shares {a} {b}");
        load(&mut par, &slot, &m.values);
        load(&mut seq, &slot, &m.values);
        let ip = par.factor().expect("parallel factor");
        let is = seq.factor().expect("sequential factor");
        assert_eq!(ip, is);
        assert!(par.l == seq.l && par.d == seq.d, "factors differ");
        let rhs: Vec<f64> = (0..m.dim).map(|i| (0.7 * i as f64).sin()).collect();
        let (mut xp, mut xs) = (rhs.clone(), rhs.clone());
        par.solve_in_place(&mut xp);
        seq.solve_in_place(&mut xs);
        // The rounding differs (the top rows sum the two halves'
        // contributions separately): compare residuals, not solutions.
        let (rp, rs) = (residual(m, &xp, &rhs), residual(m, &xs, &rhs));
        assert!(rp <= 10.0 * rs.max(1e-15), "residual {rp:e} against {rs:e}");
    }

    #[test]
    fn ring_matches_faer() {
        for (periodic, shift, dc) in [
            (true, 4.0, 1e-4),
            (false, 4.0, 1e-4),
            (true, -1.0, 1e-4),
            (true, 4.0, 1e-11),
        ] {
            let m = RingKkt {
                nodes: 40,
                periodic,
                shift,
                dc,
                ..Default::default()
            }
            .build();
            let (mut faer, fs) =
                FaerLdl::new(m.dim, &m.entries, FactorMode::Auto, 1).expect("faer");
            for relax in [
                Relaxation::None,
                Relaxation::cholmod(),
                Relaxation::default(),
            ] {
                let (mut mf, slot) =
                    Multifrontal::new(m.dim, &m.entries, OrderingKind::Amd, relax).expect("mf");
                for (s, v) in [(&mut faer as &mut dyn LdlSolver, &fs), (&mut mf, &slot)] {
                    let vals = s.values_mut();
                    vals.fill(0.0);
                    for (&k, &x) in v.iter().zip(&m.values) {
                        vals[k] += x;
                    }
                }
                let i_faer = faer.factor().expect("faer factor");
                let i_mf = mf.factor().expect("mf factor");
                assert_eq!(i_faer, i_mf, "periodic {periodic} shift {shift}");
                let b: Vec<f64> = (0..m.dim).map(|i| (0.3 * i as f64).cos()).collect();
                let mut x = b.clone();
                mf.solve_in_place(&mut x);
                let r = residual(&m, &x, &b);
                let mut y = b.clone();
                faer.solve_in_place(&mut y);
                let rf = residual(&m, &y, &b);
                assert!(
                    r < 1e-14 || r < 10.0 * rf,
                    "residual {r} (faer {rf}), periodic {periodic} shift {shift} dc {dc} {relax:?}"
                );
                eprintln!(
                    "periodic {periodic} shift {shift} dc {dc}: {i_mf:?} backward error {r:.1e} (faer {rf:.1e})"
                );
            }
        }
    }

    /// `partner` pairing each defect row of a [`RingKkt`] with the
    /// variable it weights most (`x0 + d % nv`, coefficient ~1).
    fn ring_pairs(r: &RingKkt) -> Vec<usize> {
        let n = r.n();
        let mut partner = vec![usize::MAX; r.n() + r.m()];
        for node in 0..r.nodes {
            for d in 0..r.nd {
                let (row, var) = (n + node * (r.nd + r.np) + d, node * r.nv + d % r.nv);
                partner[row] = var;
                partner[var] = row;
            }
        }
        partner
    }

    /// Equality rows with an exactly zero diagonal (no static
    /// regularisation): `1 x 1` pivots break down, the `2 x 2` pairs give
    /// the quasi-definite inertia `(n, m)` and an accurate solve (backward
    /// error measured up to 2.6e-12, with the indefinite `W`), for every
    /// relaxation, for the nested-dissection order with the two halves side
    /// by side, and with an indefinite `W` (inertia as faer's with a tiny
    /// `dc`).
    #[test]
    fn pairs_factorise_unregularised_equality_rows() {
        for (periodic, shift) in [(true, 4.0), (false, 4.0), (true, -1.0)] {
            let ring = RingKkt {
                nodes: 300,
                periodic,
                shift,
                dc: 0.0,
                ..Default::default()
            };
            let m = ring.build();
            let partner = ring_pairs(&ring);
            let (mut single, slot1) =
                Multifrontal::new(m.dim, &m.entries, OrderingKind::Amd, Relaxation::None)
                    .expect("symbolic");
            load(&mut single, &slot1, &m.values);
            assert!(single.factor().is_err(), "a zero pivot without pairs");
            // Reference inertia: faer with dc = 1e-12 (same inertia when W
            // is positive definite; for the indefinite W the check of
            // `ring_matches_faer` at dc = 1e-11).
            let reg = RingKkt { dc: 1e-12, ..ring }.build();
            let (mut faer, fs) =
                FaerLdl::new(reg.dim, &reg.entries, FactorMode::Auto, 1).expect("faer");
            load(&mut faer, &fs, &reg.values);
            let want = faer.factor().expect("faer factor");
            if shift > 0.0 {
                assert_eq!((want.positive, want.negative), (ring.n(), ring.m()));
            }
            for (ordering, parallel) in
                [(OrderingKind::Amd, false), (OrderingKind::Bisection, true)]
            {
                for relax in [Relaxation::None, Relaxation::default()] {
                    let (mut mf, slot) = Multifrontal::new_paired(
                        m.dim, &m.entries, ordering, relax, parallel, &partner,
                    )
                    .expect("symbolic with pairs");
                    assert!(mf.is_paired());
                    assert_eq!(
                        mf.sym.paired.iter().filter(|&&p| p).count(),
                        ring.nodes * ring.nd
                    );
                    if ordering == OrderingKind::Bisection {
                        assert!(mf.split.is_some(), "the ring is cut in two");
                    }
                    load(&mut mf, &slot, &m.values);
                    let got = mf.factor().expect("2 x 2 pivots");
                    assert_eq!(
                        got, want,
                        "{ordering:?} {relax:?} periodic {periodic} shift {shift}"
                    );
                    let b: Vec<f64> = (0..m.dim).map(|i| (0.3 * i as f64).cos()).collect();
                    let mut x = b.clone();
                    mf.solve_in_place(&mut x);
                    let r = residual(&m, &x, &b);
                    // below the solver's refinement target (1e-10)
                    assert!(
                        r < 1e-11,
                        "backward error {r:e}, {ordering:?} {relax:?} shift {shift}"
                    );
                }
            }
        }
    }

    /// The cheapest-order analysis asks for pairs only when it tries them:
    /// not for the lap-sized ring (hundreds of multiply-adds per column),
    /// once for a chain of one variable and one defect per node.
    #[test]
    fn pairs_are_asked_for_only_when_tried() {
        let sparse = RingKkt {
            nodes: 400,
            nv: 1,
            nd: 1,
            np: 0,
            bw: 0,
            ..Default::default()
        };
        for (ring, tried) in [(RingKkt::default(), false), (sparse, true)] {
            let m = ring.build();
            let mut calls = 0;
            let mut partner = || {
                calls += 1;
                ring_pairs(&ring)
            };
            let (mf, _) = Multifrontal::new_paired_lazily(
                m.dim,
                &m.entries,
                OrderingKind::Cheapest,
                Relaxation::default(),
                true,
                &mut partner,
            )
            .expect("symbolic");
            assert_eq!(calls, usize::from(tried), "{ring:?}");
            assert!(tried || !mf.is_paired(), "{ring:?}");
        }
    }

    #[test]
    fn pairs_must_be_a_matching_along_entries() {
        let e = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2)];
        let none = usize::MAX;
        let bad = [
            vec![1, none, none], // not symmetric
            vec![2, none, 0],    // (0, 2) is not an entry
            vec![1, 0],          // wrong length
            vec![0, none, none], // paired with itself
        ];
        for partner in bad {
            let r = Multifrontal::new_paired(
                3,
                &e,
                OrderingKind::Amd,
                Relaxation::None,
                false,
                &partner,
            );
            assert!(matches!(r, Err(SymbolicError::BadPairs(3))), "{partner:?}");
        }
        let (mf, _) = Multifrontal::new_paired(
            3,
            &e,
            OrderingKind::Amd,
            Relaxation::None,
            false,
            &[1, 0, none],
        )
        .expect("a valid pair");
        assert!(mf.is_paired());
    }

    /// Counts the heap allocations of the current thread (the tests run on
    /// several threads at once), to check that `factor` and
    /// `solve_in_place` allocate nothing.
    mod alloc_count {
        use std::alloc::{GlobalAlloc, Layout, System};
        use std::cell::Cell;

        thread_local! {
            static COUNT: Cell<usize> = const { Cell::new(0) };
        }

        struct Counting;

        fn bump() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }

        // SAFETY: forwards to the system allocator unchanged.
        unsafe impl GlobalAlloc for Counting {
            unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
                bump();
                unsafe { System.alloc(layout) }
            }
            unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
                bump();
                unsafe { System.alloc_zeroed(layout) }
            }
            unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
                bump();
                unsafe { System.realloc(ptr, layout, new_size) }
            }
            unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
                unsafe { System.dealloc(ptr, layout) }
            }
        }

        #[global_allocator]
        static ALLOCATOR: Counting = Counting;

        pub fn count() -> usize {
            COUNT.with(Cell::get)
        }
    }

    /// Tiny deterministic generator (64-bit LCG, Knuth's MMIX constants).
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn below(&mut self, n: usize) -> usize {
            ((self.next() * n as f64) as usize).min(n - 1)
        }
    }

    /// Random sparse symmetric matrix (upper triangle, every diagonal
    /// present). `dominant`: the diagonal is `+-(1 + row sum of |a_ij|)`
    /// with random signs, so the matrix is strictly diagonally dominant and
    /// its inertia is the count of diagonal signs (the off-diagonal part can
    /// be scaled to zero without singularity, so no eigenvalue crosses 0).
    /// Otherwise quasi-definite: `[H + 3I, B; B^T, -(C + 0.1I)]` with `H`,
    /// `C` random sparse, inertia `(n1, dim - n1, 0)` (Vanderbei 1995).
    fn random_matrix(
        rng: &mut Lcg,
        dim: usize,
        per_row: usize,
        dominant: bool,
    ) -> (super::super::mm::SymmetricTriplets, Inertia) {
        let n1 = dim / 2 + rng.below(dim / 4 + 1);
        let mut entries = Vec::new();
        let mut values = Vec::new();
        let mut rowsum = vec![0.0f64; dim];
        for i in 0..dim {
            for _ in 0..per_row {
                let j = rng.below(dim);
                if j == i {
                    continue;
                }
                let v = 2.0 * rng.next() - 1.0;
                entries.push((i.min(j), i.max(j)));
                values.push(v);
                rowsum[i] += v.abs();
                rowsum[j] += v.abs();
            }
        }
        let mut inertia = Inertia::default();
        for (i, &r) in rowsum.iter().enumerate() {
            let positive = if dominant { rng.next() < 0.5 } else { i < n1 };
            let d = if dominant {
                1.0 + r + rng.next()
            } else if positive {
                3.0 + 2.0 * rng.next()
            } else {
                0.1 + rng.next()
            };
            entries.push((i, i));
            values.push(if positive { d } else { -d });
            if positive {
                inertia.positive += 1;
            } else {
                inertia.negative += 1;
            }
        }
        // Without dominance, make the (1,1) block positive definite and
        // the (2,2) block negative definite: drop off-diagonals whose
        // values would break it and scale the rest by the diagonal.
        if !dominant {
            let diag: Vec<f64> = values[values.len() - dim..].to_vec();
            for (k, &(i, j)) in entries.iter().enumerate() {
                if i != j {
                    let same_block = (i < n1) == (j < n1);
                    let scale = if same_block {
                        // Gershgorin within the block: |a_ij| sum < |d|.
                        0.9 * diag[i].abs().min(diag[j].abs()) / (per_row as f64 * 2.0 + 1.0)
                    } else {
                        1.0
                    };
                    values[k] *= scale;
                }
            }
        }
        (
            super::super::mm::SymmetricTriplets {
                dim,
                entries,
                values,
                inertia: None,
            },
            inertia,
        )
    }

    fn load<S: LdlSolver + ?Sized>(s: &mut S, slot: &[usize], values: &[f64]) {
        let v = s.values_mut();
        v.fill(0.0);
        for (&k, &x) in slot.iter().zip(values) {
            v[k] += x;
        }
    }

    #[test]
    fn random_indefinite_matches_faer() {
        let mut rng = Lcg(7);
        for case in 0..60 {
            let dim = 1 + rng.below(150);
            let per_row = 1 + rng.below(4);
            let dominant = case % 2 == 0;
            let (m, expected) = random_matrix(&mut rng, dim, per_row, dominant);
            let (mut faer, fs) =
                FaerLdl::new(m.dim, &m.entries, FactorMode::Faer, 1).expect("faer");
            load(&mut faer, &fs, &m.values);
            let i_faer = faer.factor().expect("faer factor");
            assert_eq!(i_faer, expected, "case {case}: faer");
            let b: Vec<f64> = (0..dim).map(|_| rng.next() - 0.5).collect();
            let mut y = b.clone();
            faer.solve_in_place(&mut y);
            let rf = residual(&m, &y, &b);
            for ordering in [
                OrderingKind::Amd,
                OrderingKind::Natural,
                OrderingKind::Cheapest,
            ] {
                for relax in [
                    Relaxation::None,
                    Relaxation::cholmod(),
                    Relaxation::default(),
                ] {
                    let (mut mf, slot) =
                        Multifrontal::new(m.dim, &m.entries, ordering, relax).expect("mf");
                    load(&mut mf, &slot, &m.values);
                    let i_mf = mf.factor().expect("mf factor");
                    assert_eq!(i_mf, expected, "case {case} {ordering:?} {relax:?}");
                    let mut x = b.clone();
                    mf.solve_in_place(&mut x);
                    let r = residual(&m, &x, &b);
                    assert!(
                        r < 1e-14 && r < 10.0 * rf.max(1e-16),
                        "case {case} dim {dim} {ordering:?} {relax:?}: backward error {r:.1e} (faer {rf:.1e})"
                    );
                }
            }
        }
    }

    #[test]
    fn singular_and_non_finite_pivots() {
        // [1 1; 1 1]: the second pivot is exactly zero.
        let e = [(0, 0), (0, 1), (1, 1)];
        let (mut mf, slot) =
            Multifrontal::new(2, &e, OrderingKind::Natural, Relaxation::None).expect("mf");
        load(&mut mf, &slot, &[1.0, 1.0, 1.0]);
        assert_eq!(mf.factor(), Err(FactorError::ZeroPivot(1)));
        // A zero row and column.
        load(&mut mf, &slot, &[0.0, 0.0, 2.0]);
        assert!(matches!(mf.factor(), Err(FactorError::ZeroPivot(_))));
        // NaN off the diagonal propagates into a pivot.
        load(&mut mf, &slot, &[1.0, f64::NAN, 1.0]);
        assert!(matches!(mf.factor(), Err(FactorError::ZeroPivot(_))));
        // Infinite diagonal.
        load(&mut mf, &slot, &[f64::INFINITY, 0.0, 1.0]);
        assert!(matches!(mf.factor(), Err(FactorError::ZeroPivot(_))));
        // The same solver recovers with regular values.
        load(&mut mf, &slot, &[2.0, 1.0, -3.0]);
        let i = mf.factor().expect("regular");
        assert_eq!((i.positive, i.negative, i.zero), (1, 1, 0));
        // A singular ring KKT: a defect row with all entries zero.
        let ring = RingKkt {
            nodes: 12,
            dc: 0.0,
            ..Default::default()
        };
        let mut m = ring.build();
        let row = ring.n() + 3;
        for (v, &(i, j)) in m.values.iter_mut().zip(&m.entries) {
            if i == row || j == row {
                *v = 0.0;
            }
        }
        let (mut mf, slot) =
            Multifrontal::new(m.dim, &m.entries, OrderingKind::Amd, Relaxation::default())
                .expect("mf");
        load(&mut mf, &slot, &m.values);
        assert!(matches!(mf.factor(), Err(FactorError::ZeroPivot(_))));
    }

    #[test]
    fn refactor_reuses_symbolic_and_does_not_allocate() {
        let ring = RingKkt {
            nodes: 30,
            dc: 1e-9,
            ..Default::default()
        };
        let m1 = ring.build();
        let m2 = RingKkt {
            seed: 99,
            shift: -0.5,
            ..ring
        }
        .build();
        assert_eq!(m1.entries, m2.entries);
        let (mut mf, slot) = Multifrontal::new(
            m1.dim,
            &m1.entries,
            OrderingKind::Amd,
            Relaxation::default(),
        )
        .expect("mf");
        let b: Vec<f64> = (0..m1.dim).map(|i| (0.7 * i as f64).sin()).collect();
        let mut x = b.clone();
        for m in [&m1, &m2, &m1] {
            load(&mut mf, &slot, &m.values);
            let before = alloc_count::count();
            let i_re = mf.factor();
            x.copy_from_slice(&b);
            if i_re.is_ok() {
                mf.solve_in_place(&mut x);
            }
            assert_eq!(alloc_count::count(), before, "factor/solve allocated");
            // A fresh analysis gives bit-identical results.
            let (mut fresh, fslot) =
                Multifrontal::new(m.dim, &m.entries, OrderingKind::Amd, Relaxation::default())
                    .expect("mf");
            load(&mut fresh, &fslot, &m.values);
            let i_fresh = fresh.factor();
            assert_eq!(i_re, i_fresh);
            if i_fresh.is_ok() {
                let mut y = b.clone();
                fresh.solve_in_place(&mut y);
                assert_eq!(x, y);
                // As accurate as faer's (same unpivoted elimination).
                let (mut faer, fs) =
                    FaerLdl::new(m.dim, &m.entries, FactorMode::Faer, 1).expect("faer");
                load(&mut faer, &fs, &m.values);
                assert_eq!(faer.factor(), i_fresh);
                let mut z = b.clone();
                faer.solve_in_place(&mut z);
                let (r, rf) = (residual(m, &x, &b), residual(m, &z, &b));
                assert!(
                    r < 1e-14 || r < 10.0 * rf,
                    "backward error {r:.1e}, faer {rf:.1e}"
                );
            }
        }
    }
}
