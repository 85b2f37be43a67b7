//! The internal problem seen by one phase of the interior-point method.
//!
//! Variables are `w = (x, a)`: the free variables `x` of the user problem
//! and *auxiliary* variables `a`, each of which appears linearly in exactly
//! one constraint row with coefficient `+1` or `-1`, has a linear objective
//! coefficient, no Hessian, and at least one bound. Row `i` reads
//!
//! ```text
//! c_i(w) = g~_i(x) + sum_{k: row(k) = i} sign_k a_k - b_i = 0.
//! ```
//!
//! In the original problem the auxiliaries are the slacks of the
//! inequalities (`g~_i(x) - s_i = 0`, `d_l <= s_i <= d_u`; Waechter and
//! Biegler 2006, Sec. 3.4). The restoration phase adds `-p_i + n_i` with
//! `p, n >= 0` to every row (eq. (29)). Because auxiliaries have diagonal
//! barrier blocks they are eliminated from the Newton system, so both
//! phases factorise a matrix of the same pattern (see [`crate::kkt`]).

/// Structure and bounds of one phase.
#[derive(Clone, Debug)]
pub(crate) struct Layout {
    /// Free user variables.
    pub n: usize,
    /// Constraint rows.
    pub m: usize,
    /// Auxiliary variables.
    pub na: usize,
    /// Row of each auxiliary.
    pub aux_row: Vec<usize>,
    /// Coefficient (+1 or -1) of each auxiliary in its row.
    pub aux_sign: Vec<f64>,
    /// Linear objective coefficient of each auxiliary.
    pub aux_cost: Vec<f64>,
    /// Right-hand side `b_i` (scaled lower bound of equalities, 0 otherwise).
    pub rhs: Vec<f64>,
    /// Rows taking part in the iteration (free rows do not).
    pub row_active: Vec<bool>,
    /// Components of `w` with a lower bound, and the bounds.
    pub lo_idx: Vec<usize>,
    pub lo_val: Vec<f64>,
    /// The component has no upper bound (gets the linear damping term, Sec. 3.7).
    pub lo_only: Vec<bool>,
    /// Components of `w` with an upper bound, and the bounds.
    pub up_idx: Vec<usize>,
    pub up_val: Vec<f64>,
    pub up_only: Vec<bool>,
}

impl Layout {
    /// Length of `w`.
    pub fn nw(&self) -> usize {
        self.n + self.na
    }

    /// Recomputes `lo_only` / `up_only` from the index lists.
    pub fn finish(&mut self) {
        let nw = self.nw();
        let mut has_lo = vec![false; nw];
        let mut has_up = vec![false; nw];
        for &j in &self.lo_idx {
            has_lo[j] = true;
        }
        for &j in &self.up_idx {
            has_up[j] = true;
        }
        self.lo_only = self.lo_idx.iter().map(|&j| !has_up[j]).collect();
        self.up_only = self.up_idx.iter().map(|&j| !has_lo[j]).collect();
    }

    /// Constraint residual `c(w)` from the scaled user constraints `g`.
    pub fn residual(&self, g: &[f64], w: &[f64], out: &mut [f64]) {
        for i in 0..self.m {
            out[i] = if self.row_active[i] {
                g[i] - self.rhs[i]
            } else {
                0.0
            };
        }
        for k in 0..self.na {
            out[self.aux_row[k]] += self.aux_sign[k] * w[self.n + k];
        }
    }

    /// Distances to the lower bounds.
    pub fn slack_lo(&self, w: &[f64], out: &mut [f64]) {
        for (o, (&j, &b)) in out.iter_mut().zip(self.lo_idx.iter().zip(&self.lo_val)) {
            *o = w[j] - b;
        }
    }

    /// Distances to the upper bounds.
    pub fn slack_up(&self, w: &[f64], out: &mut [f64]) {
        for (o, (&j, &b)) in out.iter_mut().zip(self.up_idx.iter().zip(&self.up_val)) {
            *o = b - w[j];
        }
    }

    /// Whether passes over the bounds run on two threads
    /// ([`SPLIT_BOUNDS`]).
    pub fn split_bounds(&self) -> bool {
        self.lo_idx.len() + self.up_idx.len() >= SPLIT_BOUNDS
    }

    /// `f` over the first and the second half of the lower and of the
    /// upper bounds (`f(lower range, upper range)`), side by side on the
    /// pool when there are at least [`SPLIT_BOUNDS`] bounds. The halves
    /// depend only on the bound counts, so a sum combined from them has the
    /// same rounding on any number of threads.
    pub fn bound_halves<T: Send>(
        &self,
        f: impl Fn(std::ops::Range<usize>, std::ops::Range<usize>) -> T + Sync,
    ) -> (T, T) {
        let (nl, nu) = (self.lo_idx.len(), self.up_idx.len());
        join_if(
            self.split_bounds(),
            || f(0..nl / 2, 0..nu / 2),
            || f(nl / 2..nl, nu / 2..nu),
        )
    }
}

/// `a` and `b`, side by side on the pool when `parallel`, else one after
/// the other (each computes what it would alone: the same results).
pub(crate) fn join_if<A: Send, B: Send>(
    parallel: bool,
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    if parallel {
        rayon::join(a, b)
    } else {
        (a(), b())
    }
}

/// `f(0..len / 2)` and `f(len / 2..len)`, side by side on the pool from
/// [`SPLIT_BOUNDS`] entries (fixed halves, as [`Layout::bound_halves`]).
pub(crate) fn halves<T: Send>(
    len: usize,
    f: impl Fn(std::ops::Range<usize>) -> T + Sync,
) -> (T, T) {
    join_if(len >= SPLIT_BOUNDS, || f(0..len / 2), || f(len / 2..len))
}

/// Bounds from which the passes over them ([`Layout::bound_halves`]) run
/// on two threads (a threshold chosen, not tuned: the point mass on Mugello
/// has 25 000 bounds, a pass over them takes 20-70 us and handing half of
/// it to the polling worker 2-3 us, see `Settings::active_wait`).
pub(crate) const SPLIT_BOUNDS: usize = 8192;

/// A primal-dual point (or a step of the same shape).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Iterate {
    /// Primal `w = (x, a)`.
    pub w: Vec<f64>,
    /// Constraint multipliers.
    pub y: Vec<f64>,
    /// Lower-bound multipliers (order of `Layout::lo_idx`).
    pub zl: Vec<f64>,
    /// Upper-bound multipliers (order of `Layout::up_idx`).
    pub zu: Vec<f64>,
}

impl Iterate {
    pub fn zeros(lay: &Layout) -> Self {
        Self {
            w: vec![0.0; lay.nw()],
            y: vec![0.0; lay.m],
            zl: vec![0.0; lay.lo_idx.len()],
            zu: vec![0.0; lay.up_idx.len()],
        }
    }

    pub fn copy_from(&mut self, o: &Iterate) {
        self.w.copy_from_slice(&o.w);
        self.y.copy_from_slice(&o.y);
        self.zl.copy_from_slice(&o.zl);
        self.zu.copy_from_slice(&o.zu);
    }

    /// `self += a * o`.
    pub fn axpy(&mut self, a: f64, o: &Iterate) {
        axpy(&mut self.w, a, &o.w);
        axpy(&mut self.y, a, &o.y);
        axpy(&mut self.zl, a, &o.zl);
        axpy(&mut self.zu, a, &o.zu);
    }

    /// Max-norm over all parts.
    pub fn amax(&self) -> f64 {
        amax(&self.w)
            .max(amax(&self.y))
            .max(amax(&self.zl))
            .max(amax(&self.zu))
    }
}

pub(crate) fn axpy(y: &mut [f64], a: f64, x: &[f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

/// `max |v_i|` (0 for an empty slice), NaN if any entry is NaN.
///
/// `f64::max` ignores NaN, which would let a NaN solution pass the residual
/// test; and its NaN rules keep the compiler from vectorising the fold.
/// Four running maxima with a plain comparison vectorise, and the NaN check
/// rides along (`x != x`).
pub(crate) fn amax(v: &[f64]) -> f64 {
    let mut m = [0.0f64; 4];
    let mut nan = false;
    let chunks = v.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for (mi, &x) in m.iter_mut().zip(c) {
            let a = x.abs();
            nan |= a.is_nan();
            *mi = if a > *mi { a } else { *mi };
        }
    }
    for &x in rest {
        let a = x.abs();
        nan |= a.is_nan();
        m[0] = if a > m[0] { a } else { m[0] };
    }
    if nan {
        f64::NAN
    } else {
        m.into_iter().fold(0.0, f64::max)
    }
}

pub(crate) fn asum(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).sum()
}

#[cfg(test)]
// The maxima are entries of the input: exact equality is meant.
#[allow(clippy::float_cmp)]
mod tests {
    use super::amax;

    #[test]
    fn amax_is_the_largest_magnitude_and_propagates_nan() {
        assert_eq!(amax(&[]), 0.0);
        let v: Vec<f64> = (0..11).map(|i| (i as f64 - 7.5) * 0.5).collect();
        assert_eq!(amax(&v), 3.75);
        for at in [0, 5, 10] {
            let mut w = v.clone();
            w[at] = f64::NAN;
            assert!(amax(&w).is_nan(), "NaN at {at}");
            w[at] = f64::NEG_INFINITY;
            assert_eq!(amax(&w), f64::INFINITY);
        }
    }
}
