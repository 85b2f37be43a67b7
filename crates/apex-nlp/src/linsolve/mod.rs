//! Sparse symmetric indefinite linear solvers behind one small trait.
//!
//! # Protocol
//!
//! 1. The caller lists the (row, column) pairs of one triangle of its
//!    symmetric matrix (duplicates allowed; they share a value slot and are
//!    summed). A backend ([`Multifrontal::new`], the default, or
//!    [`FaerLdl::new`]; [`Backend`] picks one from [`FactorMode`]) does everything that depends on
//!    the structure only: the fill-reducing ordering (AMD), the symbolic
//!    factorisation and the sizing of one scratch buffer, and reports, for
//!    every input pair, the slot of the value array it writes to.
//! 2. The matrix is stored *already permuted* into the AMD order, so the
//!    numeric factorisation does not re-permute it every iteration (in faer
//!    that copy cost more than the factorisation itself on banded KKT
//!    matrices); only right-hand sides are permuted, in `O(n)`.
//! 3. Every interior-point iteration the caller writes values through
//!    [`LdlSolver::values_mut`] (in slot order), calls [`LdlSolver::factor`]
//!    and then [`LdlSolver::solve_in_place`] as often as it needs. Neither
//!    allocates.
//!
//! The factorisation is an *unpivoted* `L D L^T` (faer has no pivoting
//! across supernodes, the multifrontal backend none at all: its order is
//! fixed by the symbolic analysis, including the static `2 x 2` pivots it
//! may be given, [`Multifrontal::new_paired`]), so the signs of `D` (of
//! its `2 x 2` blocks' eigenvalues) are the inertia of the matrix
//! (Sylvester's law of inertia) whenever the factorisation exists. Why that
//! is a sound basis for IPOPT's inertia correction is explained in
//! [`crate::kkt`].

mod backend;
mod faer_ldl;
mod kernels;
pub mod mm;
mod multifrontal;
mod ordering;
mod symbolic;
pub mod synthetic;

pub use backend::{Backend, BackendError};
pub use faer_ldl::FaerLdl;
pub use multifrontal::{Multifrontal, analyse_ordering};
pub use ordering::{OrderingKind, bisection_orders, order as ordering_of};
pub use symbolic::{FactorStats, Relaxation, SymbolicError as AnalysisError};

/// Number of positive, negative and zero pivots of an `L D L^T` factor, i.e.
/// the inertia of the factorised matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Inertia {
    /// Number of positive pivots.
    pub positive: usize,
    /// Number of negative pivots.
    pub negative: usize,
    /// Number of zero pivots.
    pub zero: usize,
}

/// The factorisation could not be completed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FactorError {
    /// A pivot was exactly zero or not finite (the matrix is singular to
    /// working precision in the elimination order used, or has NaN entries).
    #[error("zero or non-finite pivot at elimination step {0}")]
    ZeroPivot(usize),
}

/// A symmetric sparse direct solver with a fixed pattern.
pub trait LdlSolver {
    /// Dimension of the (square) matrix.
    fn dim(&self) -> usize;
    /// Matrix values in slot order (the slots returned at construction);
    /// the caller overwrites them before each [`LdlSolver::factor`].
    fn values_mut(&mut self) -> &mut [f64];
    /// Numeric factorisation of the current values; returns the inertia.
    fn factor(&mut self) -> Result<Inertia, FactorError>;
    /// Solves `A x = rhs` in place with the last successful factorisation.
    fn solve_in_place(&mut self, rhs: &mut [f64]);
}

/// Compressed-column pattern of one triangle, built from `(row, col)`
/// pairs already in that triangle; returns `(col_ptr, row_idx, slot)` where
/// `slot[k]` is the position of entry `k` (duplicates share a slot). Rows are
/// sorted within columns.
///
/// One counting pass by column scatters `(row, k)` pairs, each column's few
/// pairs are sorted in place, and a last pass merges duplicates: two passes
/// with scattered writes instead of the three of a row-then-column counting
/// sort (the symbolic analysis calls this once per candidate ordering, on
/// every entry of the KKT matrix). `O(nnz log(nnz per column) + dim)`.
pub(crate) fn csc_from_entries(
    dim: usize,
    entries: &[(usize, usize)],
) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
    let mut ptr = vec![0usize; dim + 1];
    for &(_, c) in entries {
        ptr[c + 1] += 1;
    }
    for j in 0..dim {
        ptr[j + 1] += ptr[j];
    }
    let mut next = ptr.clone();
    let mut by_col = vec![(0usize, 0usize); entries.len()];
    for (k, &(r, c)) in entries.iter().enumerate() {
        by_col[next[c]] = (r, k);
        next[c] += 1;
    }
    let mut col_ptr = vec![0usize; dim + 1];
    let mut row_idx = Vec::with_capacity(entries.len());
    let mut slot = vec![0usize; entries.len()];
    for c in 0..dim {
        let col = &mut by_col[ptr[c]..ptr[c + 1]];
        // (row, k) pairs are distinct: an unstable sort is a stable sort by row.
        col.sort_unstable();
        let mut last = usize::MAX;
        for &(r, k) in col.iter() {
            if r != last {
                row_idx.push(r);
                last = r;
            }
            slot[k] = row_idx.len() - 1;
        }
        col_ptr[c + 1] = row_idx.len();
    }
    (col_ptr, row_idx, slot)
}

/// Compressed-column pattern of one triangle of the symmetric matrix whose
/// entries (either triangle) `entries()` lists, twice (e.g. relabelled or
/// filtered on the fly): entry `(a, b)` is row `min(a, b)` of column
/// `max(a, b)`. Returns `(col_ptr, row_idx)`, rows sorted and unique within
/// columns: the pattern of [`csc_from_entries`] without the slots.
///
/// For the symbolic analysis, which builds such a pattern for every
/// candidate ordering: it writes one index per entry (where
/// [`csc_from_entries`] writes the mapped pairs, `(row, entry)` pairs and
/// the slots, four times the memory), which matters once the matrix
/// leaves the cache (Bryson-Denham at N = 1e5-1e6).
pub(crate) fn upper_pattern<I: Iterator<Item = (usize, usize)>>(
    dim: usize,
    entries: impl Fn() -> I,
) -> (Vec<usize>, Vec<usize>) {
    let mut ptr = vec![0usize; dim + 1];
    for (a, b) in entries() {
        ptr[a.max(b) + 1] += 1;
    }
    for j in 0..dim {
        ptr[j + 1] += ptr[j];
    }
    let mut next = ptr[..dim].to_vec();
    let mut rows = vec![0usize; ptr[dim]];
    for (a, b) in entries() {
        let col = a.max(b);
        rows[next[col]] = a.min(b);
        next[col] += 1;
    }
    drop(next);
    // Sort each column, drop duplicates, compact in place.
    let mut w = 0;
    let mut start = 0;
    for c in 0..dim {
        let end = ptr[c + 1];
        rows[start..end].sort_unstable();
        let mut last = usize::MAX;
        for q in start..end {
            let r = rows[q];
            if r != last {
                rows[w] = r;
                w += 1;
                last = r;
            }
        }
        ptr[c + 1] = w;
        start = end;
    }
    rows.truncate(w);
    (ptr, rows)
}

/// Which backend factorises the KKT matrix, and how.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FactorMode {
    /// The recommended backend: currently [`FactorMode::Multifrontal`]
    /// (faster than faer on the lap-time KKT matrices, same inertia and
    /// backward error; measurements in [`Multifrontal`]).
    #[default]
    Auto,
    /// faer, simplicial or supernodal chosen by faer from the flop count.
    Faer,
    /// faer, column by column (good for very sparse factors, e.g. banded).
    Simplicial,
    /// faer, dense blocks (good when the factor fills in).
    Supernodal,
    /// apex's multifrontal `L D L^T` ([`Multifrontal`]) with
    /// [`OrderingKind::Cheapest`] (AMD or the input order) and the default
    /// relaxed amalgamation.
    Multifrontal,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both triangles, duplicates, empty columns: the pattern of
    /// `upper_pattern` is `csc_from_entries`' of the upper triangle.
    #[test]
    fn upper_pattern_is_the_pattern_of_csc_from_entries() {
        let dim = 50;
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) as usize
        };
        let mut entries: Vec<(usize, usize)> =
            (0..400).map(|_| (next() % dim, next() % dim)).collect();
        entries.extend(entries.clone()[..40].iter().map(|&(r, c)| (c, r)));
        let upper: Vec<(usize, usize)> =
            entries.iter().map(|&(r, c)| (r.min(c), r.max(c))).collect();
        let (cp, ri, _) = csc_from_entries(dim, &upper);
        assert_eq!(upper_pattern(dim, || entries.iter().copied()), (cp, ri));
        // relabelled on the fly, as the symbolic analysis does
        let inv: Vec<usize> = (0..dim).map(|i| (i * 7) % dim).collect();
        let moved: Vec<(usize, usize)> = entries
            .iter()
            .map(|&(r, c)| (inv[r].min(inv[c]), inv[r].max(inv[c])))
            .collect();
        let (cp, ri, _) = csc_from_entries(dim, &moved);
        assert_eq!(
            upper_pattern(dim, || entries.iter().map(|&(r, c)| (inv[r], inv[c]))),
            (cp, ri)
        );
    }
}
