//! The Newton (primal-dual) system and its reduction to the symmetric
//! augmented system that is factorised.
//!
//! # The system
//!
//! With `w = (x, a)` (free variables and slack-like auxiliaries), bound slacks `S_L = W_L - w_L`,
//! `S_U = w_U - W_U`, the perturbed Newton system of the barrier problem
//! (Waechter and Biegler 2006, eqs. (11) and (13)) is
//!
//! ```text
//! [ W + dw I   A^T    -P_L    P_U ] [dw ]   [r_w ]
//! [ A          -dc I   0      0   ] [dy ] = [r_c ]
//! [ Z_L P_L^T   0      S_L    0   ] [dzl]   [r_zl]
//! [-Z_U P_U^T   0      0      S_U ] [dzu]   [r_zu]
//! ```
//!
//! The bound-multiplier rows are eliminated (`Sigma = P_L S_L^-1 Z_L P_L^T +
//! P_U S_U^-1 Z_U P_U^T`), then the auxiliary variables `a` (diagonal
//! `D_a = Sigma_a + dw`, one unit column each), leaving the `(n + m)` square
//!
//! ```text
//! K = [ W + Sigma_x + dw I    J^T                  ]
//!     [ J                     -(dc I + E)          ],   E_ii = sum_{k in row i} 1 / D_a,k,
//! ```
//!
//! the same pattern in the original and in the restoration phase. Free rows
//! (no finite bound) keep a `-1` diagonal and no Jacobian entries.
//!
//! # Why an unpivoted `L D L^T` is sound here
//!
//! Both backends ([`FactorMode`]: faer's and apex's multifrontal one,
//! the default) factorise without pivoting across supernodes (faer offers
//! none; the multifrontal one does not pivot at all). We therefore rely on
//! three facts:
//!
//! 1. If `K` is nonsingular and an `L D L^T` factorisation exists in the
//!    chosen (AMD) order, the signs of `D` equal the inertia of `K`
//!    (Sylvester's law), so IPOPT's inertia test "`n` positive, `m`
//!    negative" (Sec. 3.1) can be read off `D`.
//! 2. If `W + Sigma_x + dw I` is positive definite and `dc + E > 0`, `K` is
//!    *quasi-definite*, and a quasi-definite matrix has an `L D L^T`
//!    factorisation for **every** symmetric ordering (Vanderbei 1995,
//!    "Symmetric quasidefinite matrices", SIAM J. Optim. 5). To make the
//!    second condition hold for equality rows, a small `dc =
//!    reg_static_jacobian` (default `1e-9`) is always present in the
//!    factorised matrix; refinement solves the unregularised system, so it
//!    does not change the step (`pd::PdSystem::factor`). Its size matters
//!    for the accuracy of the *inertia*: an equality row eliminated before
//!    its variables turns into a penalty term of size `1 / dc` on them, and
//!    with `dc = 1e-11` that swamped the small curvature of the lap-time
//!    problems enough to flip pivot signs (MUMPS with pivoting disagreed on
//!    4 of 22 sampled matrices; with `dc >= 1e-10` on none). The same
//!    growth limits the factorisation's accuracy: its backward error on the
//!    Hermite-Simpson Mugello KKT matrix of the st-dq stage's second
//!    factorisation is 1.5e-6 (with `dc` about 1e-8, 1.5e-9; a development
//!    probe on the matrix written by `APEX_NLP_DUMP_KKT`, random right-hand
//!    side), so that nearly every solve takes one refinement step.
//!
//!    The exception: with `linsolve_pivot_pairs` (default) and a factor
//!    sparse enough, the multifrontal backend eliminates a constraint row
//!    together with one of its variables as a `2 x 2` pivot `[h a; a -dc]`
//!    (its inertia, one positive and one negative eigenvalue when `a != 0`,
//!    read off the block's determinant). Such a row needs no static `dc`
//!    and gets none; a singular block counts as a zero pivot.
//! 3. When the inertia is right but `W + Sigma_x` is indefinite (possible
//!    for nonconvex problems), the factorisation still exists generically,
//!    but may be unstable. Instability shows up as a poor residual of the
//!    full system after iterative refinement; that is treated exactly like
//!    a singular matrix (IPOPT's `residual_ratio_singular` logic): first
//!    `dc` is raised to `reg_jacobian_perturbation * mu^kappa_c`, then
//!    `dw` is increased until, at worst, the matrix is quasi-definite.
//!
//! Zero or non-finite pivots ([`FactorError::ZeroPivot`]) also count as
//! singular.
//!
//! A check of (1) on a real case: on the st-ce stage of the Mugello lap
//! problem (KKT dimension 56 645) faer's intranode Bunch-Kaufman `L B L^T`
//! (pivoting within supernodes) counted exactly the same negative
//! eigenvalues as the unpivoted `L D L^T` for `delta_w = 0, 1e-4, 1e-2`
//! (27 527, 27 514, 27 336 against `m = 27 274`): the inertia corrections
//! there reflect the problem's nonconvexity, not pivoting error.
//! The price of this design compared with a pivoting solver (MA27/MA57) is
//! occasionally a larger `dw` than strictly needed; the benefit is a pure
//! Rust, allocation-free, reusable-symbolic factorisation.

pub(crate) mod cache;
pub(crate) mod inertia;
pub(crate) mod pd;
pub(crate) mod rank_one;

use std::sync::Arc;
use std::time::Instant;

use self::cache::{AnalysisCache, Kept, Key};
use crate::error::SolverError;
use crate::linsolve::{Backend, FactorError, FactorMode, Inertia, LdlSolver};
use crate::setup::{NONE, RowKind, Setup};
use crate::solution::Statistics;

/// Entries of `J` and `W` from which [`Kkt::products_in_parallel`] splits
/// the KKT products, the residuals and the assembly over two threads. The
/// point mass on Mugello (a KKT matrix of 109 000 entries) is above it: its
/// residuals took 5.1-5.8 ms per solve split against 7.0-7.3 ms in one pass
/// (development timers; docs/performance.md).
const PARALLEL_PRODUCT_ENTRIES: usize = 50_000;

/// How `K` is factorised ([`crate::Settings`]' `linsolve_mode`,
/// `linsolve_threads`, `linsolve_pivot_pairs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct FactorSettings {
    pub mode: FactorMode,
    pub threads: usize,
    pub offer_pairs: bool,
}

/// The augmented matrix `K`: its pattern, where each Hessian/Jacobian entry
/// goes, and the factorisation.
pub(crate) struct Kkt {
    pub n: usize,
    pub m: usize,
    ldl: Backend,
    nnz: usize,
    /// Hessian entries between free variables (others are dropped).
    hess: Block,
    /// Jacobian entries of free columns in active rows.
    jac: Block,
    diag_slot: Vec<usize>,
    /// Hessian contributions to the diagonal of the last assembly, for
    /// backends that write the shifted diagonal into the values
    /// ([`Backend::needs_base_diagonal`]; empty otherwise).
    base_diag: Vec<f64>,
    /// The diagonal shift of the next factorisation ([`Kkt::shift_mut`]).
    shift: Vec<f64>,
    /// Constraint rows eliminated in a `2 x 2` pivot with one of their
    /// variables (empty: none), which need no static regularisation.
    paired_rows: Vec<bool>,
    /// The assembly split between two threads (`None`: sequential).
    split: Option<SplitAssembly>,
    /// What the analysis was computed for and the value slot of every
    /// entry, to hand the analysis on ([`Kkt::into_kept`]); `None` when
    /// no cache was given or the analysis depends on values (pairs).
    key: Option<(Key, Arc<Vec<usize>>)>,
}

/// The pattern of `K`: its entries in the order the symbolic analysis (and
/// an [`AnalysisCache`]'s key) takes them, the diagonal first, then the
/// kept Hessian entries, then the kept Jacobian entries.
pub(crate) struct Pattern {
    /// `(row, col)` of every entry, upper triangle.
    pub entries: Vec<(usize, usize)>,
    /// `(position in the Hessian values, free row, free col, position in
    /// entries)` of the Hessian entries between free variables.
    pub hess: Vec<(usize, usize, usize, usize)>,
    /// `(position in the Jacobian values, row, free col, position in
    /// entries)` of the Jacobian entries of free columns in active rows.
    pub jac: Vec<(usize, usize, usize, usize)>,
}

impl Pattern {
    /// The pattern of `K` for `setup` (free variables, then all rows).
    pub fn of(setup: &Setup) -> Self {
        let n = setup.free.len();
        let dim = n + setup.m;
        let mut entries = Vec::with_capacity(dim + setup.hess_rows.len() + setup.jac_rows.len());
        for i in 0..dim {
            entries.push((i, i));
        }
        let mut hess = Vec::with_capacity(setup.hess_rows.len());
        for (k, (&r, &c)) in setup.hess_rows.iter().zip(&setup.hess_cols).enumerate() {
            let (fr, fc) = (setup.free_of[r], setup.free_of[c]);
            if fr != NONE && fc != NONE {
                hess.push((k, fr, fc, entries.len()));
                entries.push((fr.min(fc), fr.max(fc)));
            }
        }
        let mut jac = Vec::with_capacity(setup.jac_rows.len());
        for (k, (&i, &j)) in setup.jac_rows.iter().zip(&setup.jac_cols).enumerate() {
            let fj = setup.free_of[j];
            if fj != NONE && setup.row_kind[i] != RowKind::Free {
                jac.push((k, i, fj, entries.len()));
                entries.push((fj, n + i));
            }
        }
        Self { entries, hess, jac }
    }

    /// The values of `K`'s entries in the pattern's order for `setup`:
    /// `diag` (the `n + m` diagonal entries), then the kept Hessian values
    /// of `hess`, then the kept Jacobian values of `jac` (structure order),
    /// if `entries` is this setup's pattern ([`Pattern::of`]), checked entry
    /// for entry as the values are written (without building the
    /// pattern); `None` otherwise.
    pub fn values_in_order(
        setup: &Setup,
        entries: &[(usize, usize)],
        diag: &[f64],
        hess: &[f64],
        jac: &[f64],
    ) -> Option<Vec<f64>> {
        let n = setup.free.len();
        let dim = n + setup.m;
        if diag.len() != dim
            || entries.len() < dim
            || !entries[..dim].iter().enumerate().all(|(i, &e)| e == (i, i))
        {
            return None;
        }
        let mut values = Vec::with_capacity(entries.len());
        values.extend_from_slice(diag);
        let mut rest = entries[dim..].iter();
        for ((&r, &c), &h) in setup.hess_rows.iter().zip(&setup.hess_cols).zip(hess) {
            let (fr, fc) = (setup.free_of[r], setup.free_of[c]);
            if fr != NONE && fc != NONE {
                if rest.next() != Some(&(fr.min(fc), fr.max(fc))) {
                    return None;
                }
                values.push(h);
            }
        }
        for ((&i, &j), &a) in setup.jac_rows.iter().zip(&setup.jac_cols).zip(jac) {
            let fj = setup.free_of[j];
            if fj != NONE && setup.row_kind[i] != RowKind::Free {
                if rest.next() != Some(&(fj, n + i)) {
                    return None;
                }
                values.push(a);
            }
        }
        rest.next().is_none().then_some(values)
    }
}

/// Pairs constraint rows with variables for `2 x 2` pivots
/// ([`crate::linsolve::Multifrontal::new_paired`]), from the Jacobian
/// values `jac0` at the starting point: equality rows first, then the
/// inequality rows, each with the free variable of largest `|J_ij|` not
/// yet taken (the block `[h a; a 0]` is as well conditioned as `a` is
/// large). Returns `partner` over the `n + m` indices of `K`.
fn choose_pairs(setup: &Setup, n: usize, jac0: &[f64]) -> Vec<usize> {
    let m = setup.m;
    let mut best = vec![(0.0_f64, NONE); m];
    let mut partner = vec![NONE; n + m];
    for kind in [RowKind::Equality, RowKind::Inequality] {
        best.fill((0.0, NONE));
        for ((&i, &j), &v) in setup.jac_rows.iter().zip(&setup.jac_cols).zip(jac0) {
            let fj = setup.free_of[j];
            if fj == NONE || setup.row_kind[i] != kind || partner[fj] != NONE {
                continue;
            }
            let a = v.abs();
            // ties: the first entry of the row in the structure order
            if a > best[i].0 {
                best[i] = (a, fj);
            }
        }
        for (i, &(a, fj)) in best.iter().enumerate() {
            // a column may be the best of several rows: first come, first served
            if a > 0.0 && a.is_finite() && setup.row_kind[i] == kind && partner[fj] == NONE {
                partner[fj] = n + i;
                partner[n + i] = fj;
            }
        }
    }
    partner
}

/// The entries of one block (Hessian or Jacobian) that enter `K`, as
/// parallel arrays: each per-iteration pass reads only what it needs, and
/// the products stream the user's values instead of gathering them.
///
/// The kept entries are runs of consecutive positions in the user's value
/// array (entries are dropped only for fixed variables and free rows, so
/// there are few runs); entry `i` of the arrays is the `i`-th kept value.
/// The products with `K` in the residual test are memory-bound on large
/// problems: this layout moves 16 bytes per entry (value, row, column)
/// instead of the 24 of an array of `(k, row, column, slot)` records plus
/// the gathered value. `u32` indices halve the traffic of `usize` ones.
#[derive(Debug, Default)]
struct Block {
    /// `(first position in the value array, length)` of each run.
    runs: Vec<(usize, usize)>,
    /// `(row, column)` in `K`'s blocks.
    rc: Vec<(u32, u32)>,
    /// Value slot in the factorisation.
    slot: Vec<u32>,
}

impl Block {
    /// From `(position in the value array, row, column, position in the
    /// entry list)` in increasing position order; `slot` maps entry-list
    /// positions to value slots.
    fn new(entries: &[(usize, usize, usize, usize)], slot: &[usize]) -> Result<Self, SolverError> {
        let idx = |v: usize| -> Result<u32, SolverError> {
            u32::try_from(v).map_err(|_| {
                SolverError::LinearSolver(format!("index {v} exceeds the 32-bit range"))
            })
        };
        let mut b = Block::default();
        for &(k, r, c, p) in entries {
            match b.runs.last_mut() {
                Some((start, len)) if *start + *len == k => *len += 1,
                _ => b.runs.push((k, 1)),
            }
            b.rc.push((idx(r)?, idx(c)?));
            b.slot.push(idx(slot[p])?);
        }
        Ok(b)
    }

    /// Calls `f(value, row, column)` for every kept entry, in entry order.
    #[inline(always)]
    fn for_each(&self, vals: &[f64], mut f: impl FnMut(f64, usize, usize)) {
        let mut i = 0;
        for &(start, len) in &self.runs {
            let rc = &self.rc[i..i + len];
            for (&v, &(r, c)) in vals[start..start + len].iter().zip(rc) {
                f(v, r as usize, c as usize);
            }
            i += len;
        }
    }

    /// Calls `f(value, slot)` for every kept entry.
    #[inline(always)]
    fn for_each_slot(&self, vals: &[f64], mut f: impl FnMut(f64, usize)) {
        let mut i = 0;
        for &(start, len) in &self.runs {
            let slots = &self.slot[i..i + len];
            for (&v, &s) in vals[start..start + len].iter().zip(slots) {
                f(v, s as usize);
            }
            i += len;
        }
    }
}

/// Whether passes over the kept entries of `W` and `J` are worth splitting
/// over two threads ([`PARALLEL_PRODUCT_ENTRIES`]).
fn large_enough_to_split(hess: &Block, jac: &Block) -> bool {
    hess.rc.len() + jac.rc.len() >= PARALLEL_PRODUCT_ENTRIES
}

/// A block's values and the `(position, slot)` list of one half.
type Contributions<'a> = (&'a [f64], &'a [(u32, u32)]);

/// [`Kkt::assemble`] on two threads: the value slots below `mid` are
/// written by one, the others by the other, each half zeroed by its own
/// thread. Every slot still receives its contributions in the sequential
/// order (Hessian entries, then Jacobian entries, each in entry order), so
/// the assembled values are the same bit for bit.
#[derive(Debug)]
struct SplitAssembly {
    mid: usize,
    /// `(position in the user's values, slot)` of the Hessian entries whose
    /// slot is below `mid` (`[0]`) or not (`[1]`, slot less `mid`).
    hess: [Vec<(u32, u32)>; 2],
    /// The same for the Jacobian entries.
    jac: [Vec<(u32, u32)>; 2],
}

impl SplitAssembly {
    fn new(hess: &Block, jac: &Block, n_values: usize) -> Self {
        let mid = n_values / 2;
        let halves = |b: &Block| {
            let mut h: [Vec<(u32, u32)>; 2] = [Vec::new(), Vec::new()];
            let mut i = 0;
            for &(start, len) in &b.runs {
                for (k, &s) in (start..start + len).zip(&b.slot[i..i + len]) {
                    // positions and slots fit in u32: `Block::new` checked them
                    let k = k as u32;
                    if (s as usize) < mid {
                        h[0].push((k, s));
                    } else {
                        h[1].push((k, s - mid as u32));
                    }
                }
                i += len;
            }
            h
        };
        Self {
            mid,
            hess: halves(hess),
            jac: halves(jac),
        }
    }

    /// Zeroes `out` (one half of the values) and adds this half's entries.
    fn fill(out: &mut [f64], hess: Option<Contributions<'_>>, jac: Contributions<'_>) {
        out.fill(0.0);
        if let Some((vals, list)) = hess {
            for &(k, s) in list {
                out[s as usize] += vals[k as usize];
            }
        }
        let (vals, list) = jac;
        for &(k, s) in list {
            out[s as usize] += vals[k as usize];
        }
    }
}

impl Kkt {
    /// Builds the pattern of `K` and runs the symbolic analysis (once per
    /// solve, or not at all when `cache` has it).
    ///
    /// With `jac0` (the Jacobian values at the starting point, structure
    /// order; `None`: no pairs) the multifrontal backend is offered `2 x 2`
    /// pivot pairs ([`choose_pairs`]) and takes them when they cost at most
    /// 10 % more predicted work. It calls `jac0` only if it tries pairs
    /// (very sparse factors), so the other solves skip that evaluation.
    /// `factor.offer_pairs == false` means that `jac0` returns `None`.
    ///
    /// With `cache`, the analysis kept there is reused if it was computed
    /// for the same pattern and settings, and this one is made ready to be
    /// kept ([`Kkt::into_kept`]) unless it took its pairs from values.
    pub fn new(
        setup: &Setup,
        factor: FactorSettings,
        jac0: &mut dyn FnMut() -> Option<Vec<f64>>,
        stats: &mut Statistics,
        cache: Option<&mut AnalysisCache>,
    ) -> Result<Self, SolverError> {
        let n = setup.free.len();
        let m = setup.m;
        let dim = n + m;
        let Pattern {
            entries,
            hess: hess_e,
            jac: jac_e,
        } = Pattern::of(setup);
        let t = Instant::now();
        let key = Key {
            dim,
            entries: Arc::new(entries),
            factor,
        };
        let mut partner = Vec::new();
        let mut pairs_tried = false;
        // the symbolic timer leaves out the evaluation of `jac0`
        let mut evaluating = std::time::Duration::ZERO;
        let keeps = cache.is_some();
        let reused = cache.and_then(|c| c.take(&key));
        stats.analysis_reused = reused.is_some();
        let (ldl, slot) = match reused {
            Some(kept) => (kept.ldl, kept.slot),
            None => {
                let mut pairs = || {
                    pairs_tried = true;
                    let te = Instant::now();
                    let jac = jac0();
                    evaluating = te.elapsed();
                    partner = jac.map(|j| choose_pairs(setup, n, &j)).unwrap_or_default();
                    partner.clone()
                };
                Backend::new(dim, &key.entries, factor.mode, factor.threads, &mut pairs)
                    .map(|(ldl, slot)| (ldl, Arc::new(slot)))
                    .map_err(|e| SolverError::LinearSolver(e.to_string()))?
            }
        };
        let paired_rows = if ldl.is_paired() {
            partner[n..].iter().map(|&q| q != NONE).collect()
        } else {
            Vec::new()
        };
        let nnz = ldl.nnz();
        stats
            .symbolic
            .record(t.elapsed().saturating_sub(evaluating));
        let hess = Block::new(&hess_e, &slot)?;
        let jac = Block::new(&jac_e, &slot)?;
        let mut ldl = ldl;
        let split = (factor.threads != 1 && large_enough_to_split(&hess, &jac))
            .then(|| SplitAssembly::new(&hess, &jac, ldl.values_mut().len()));
        Ok(Self {
            n,
            m,
            hess,
            jac,
            split,
            diag_slot: slot[..dim].to_vec(),
            base_diag: if ldl.needs_base_diagonal() {
                vec![0.0; dim]
            } else {
                Vec::new()
            },
            shift: vec![0.0; dim],
            paired_rows,
            nnz,
            ldl,
            key: (keeps && !(pairs_tried && factor.offer_pairs)).then_some((key, slot)),
        })
    }

    /// A sequential factorisation without pairs or cache (unit tests).
    #[cfg(test)]
    pub(crate) fn sequential(setup: &Setup, stats: &mut Statistics) -> Self {
        let sequential = FactorSettings {
            mode: FactorMode::Auto,
            threads: 1,
            offer_pairs: false,
        };
        Self::new(setup, sequential, &mut || None, stats, None).expect("kkt")
    }

    /// The analysis, for a later solve of the same pattern (`None` if it
    /// cannot be reused: see [`AnalysisCache`]).
    pub fn into_kept(self) -> Option<Kept> {
        let (key, slot) = self.key?;
        Some(Kept {
            key,
            ldl: self.ldl,
            slot,
        })
    }

    /// Dimension `n + m` of `K`.
    pub fn dim(&self) -> usize {
        self.n + self.m
    }

    /// Stored entries of the upper triangle of `K`.
    pub fn nnz(&self) -> usize {
        self.nnz
    }

    /// Stored entries of the factor.
    pub fn nnz_factor(&self) -> usize {
        self.ldl.nnz_factor()
    }

    /// Writes the Hessian (`None`: zero) and Jacobian values (structure
    /// order) into `K`. Done once per matrix: the retries of the inertia
    /// correction change only the diagonal ([`Kkt::factor`]).
    ///
    /// On matrices as large as the products' split
    /// ([`Kkt::products_in_parallel`]) the two halves of the value array are
    /// zeroed and filled on two threads ([`SplitAssembly`]): it is a
    /// scattered pass over every entry on the thread that drives the solve
    /// while the other core would wait (on the Mugello Hermite-Simpson
    /// matrices 577 000 entries, about 1 ms, 91 times per homotopy).
    pub fn assemble(&mut self, hess: Option<&[f64]>, jac: &[f64]) {
        let v = self.ldl.values_mut();
        if let Some(split) = &self.split {
            let (lo, hi) = v.split_at_mut(split.mid);
            let part = |i: usize| {
                (
                    hess.map(|h| (h, &split.hess[i][..])),
                    (jac, &split.jac[i][..]),
                )
            };
            let ((h0, j0), (h1, j1)) = (part(0), part(1));
            rayon::join(
                || SplitAssembly::fill(lo, h0, j0),
                || SplitAssembly::fill(hi, h1, j1),
            );
        } else {
            v.fill(0.0);
            if let Some(hess) = hess {
                self.hess.for_each_slot(hess, |h, s| v[s] += h);
            }
            self.jac.for_each_slot(jac, |a, s| v[s] += a);
        }
        // empty unless the backend needs it
        for (b, &s) in self.base_diag.iter_mut().zip(&self.diag_slot) {
            *b = v[s];
        }
    }

    /// The diagonal that [`Kkt::factor`] adds to the assembled `K`: the
    /// first `n` entries (variables) and the last `m` (constraints). The
    /// caller writes it in place before each factorisation.
    /// Also returns which constraint rows are in a `2 x 2` pivot (empty:
    /// none).
    pub fn shift_mut(&mut self) -> ((&mut [f64], &mut [f64]), &[bool]) {
        (self.shift.split_at_mut(self.n), &self.paired_rows)
    }

    /// Factorises the assembled `K` with the shift of [`Kkt::shift_mut`]
    /// added to its diagonal. The inertia-correction retries call this
    /// again with other shifts on the same assembly.
    pub fn factor(&mut self, stats: &mut Statistics) -> Result<Inertia, FactorError> {
        let t = Instant::now();
        let r = self
            .ldl
            .factor_shifted(&self.shift, &self.diag_slot, &self.base_diag);
        stats.factorization.record(t.elapsed());
        r
    }

    /// Solves with the last factorisation, in place.
    pub fn solve(&mut self, rhs: &mut [f64], stats: &mut Statistics) {
        let t = Instant::now();
        self.ldl.solve_in_place(rhs);
        stats.solve.record(t.elapsed());
    }

    /// `out += W x` for the lower-triangle Hessian values `hess`.
    pub fn hess_mv(&self, hess: &[f64], x: &[f64], out: &mut [f64]) {
        self.hess.for_each(hess, |h, r, c| {
            out[r] += h * x[c];
            if r != c {
                out[c] += h * x[r];
            }
        });
    }

    /// `out += J x`.
    pub fn jac_mv(&self, jac: &[f64], x: &[f64], out: &mut [f64]) {
        // Consecutive entries of one row accumulate in a register: the
        // read-modify-write of `out[r]` otherwise serialises the pass.
        let (mut row, mut acc) = (usize::MAX, 0.0);
        self.jac.for_each(jac, |v, r, c| {
            if r != row {
                if row != usize::MAX {
                    out[row] += acc;
                }
                (row, acc) = (r, 0.0);
            }
            acc += v * x[c];
        });
        if row != usize::MAX {
            out[row] += acc;
        }
    }

    /// Whether the KKT products are large enough to split over two threads
    /// (below this a `rayon::join` costs more than it saves).
    pub fn products_in_parallel(&self) -> bool {
        large_enough_to_split(&self.hess, &self.jac)
    }

    /// `out += J^T y`.
    pub fn jac_t_mv(&self, jac: &[f64], y: &[f64], out: &mut [f64]) {
        self.jac.for_each(jac, |v, r, c| out[c] += v * y[r]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four variables, the second fixed; three rows, the last free (no
    /// bounds): the entries of column 1 and of row 2 are dropped, so the
    /// kept ones form several runs of the value arrays.
    fn setup() -> Setup {
        Setup {
            n_full: 4,
            m: 3,
            x_l: vec![0.0, 1.0, f64::NEG_INFINITY, f64::NEG_INFINITY],
            x_u: vec![f64::INFINITY, 1.0, f64::INFINITY, f64::INFINITY],
            g_l: vec![1.0, 0.0, f64::NEG_INFINITY],
            g_u: vec![1.0, 2.0, f64::INFINITY],
            x0: vec![1.0; 4],
            free: vec![0, 2, 3],
            free_of: vec![0, NONE, 1, 2],
            row_kind: vec![RowKind::Equality, RowKind::Inequality, RowKind::Free],
            jac_rows: vec![0, 0, 0, 1, 1, 1, 2, 2],
            jac_cols: vec![0, 1, 2, 1, 2, 3, 0, 3],
            hess_rows: vec![0, 1, 2, 2, 3, 3],
            hess_cols: vec![0, 0, 1, 2, 0, 3],
        }
    }

    #[test]
    fn split_assembly_writes_the_sequential_values_bit_for_bit() {
        let s = setup();
        let mut stats = Statistics::default();
        let mut kkt = Kkt::sequential(&s, &mut stats);
        let hess: Vec<f64> = (0..s.hess_rows.len())
            .map(|k| 0.1 + 0.7 * k as f64)
            .collect();
        let jac: Vec<f64> = (0..s.jac_rows.len())
            .map(|k| 1.0 / (1.0 + k as f64))
            .collect();
        for with_hess in [true, false] {
            let h = with_hess.then_some(&hess[..]);
            kkt.split = None;
            kkt.assemble(h, &jac);
            let sequential = kkt.ldl.values_mut().to_vec();
            let n_values = sequential.len();
            for n_split in [n_values, 2, 5] {
                // `mid` at the middle of `n_split` values: every half, empty ones too
                let split = SplitAssembly::new(&kkt.hess, &kkt.jac, n_split.min(n_values));
                kkt.split = Some(split);
                kkt.ldl.values_mut().fill(f64::NAN);
                kkt.assemble(h, &jac);
                let v = kkt.ldl.values_mut();
                assert!(
                    v.iter()
                        .zip(&sequential)
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "{v:?} against {sequential:?}"
                );
            }
        }
    }

    #[test]
    fn products_match_dense_reference_with_dropped_entries() {
        let s = setup();
        let mut stats = Statistics::default();
        let kkt = Kkt::sequential(&s, &mut stats);
        assert!(kkt.jac.runs.len() > 1 && kkt.hess.runs.len() > 1);
        let hess: Vec<f64> = (0..s.hess_rows.len()).map(|k| 0.5 + k as f64).collect();
        let jac: Vec<f64> = (0..s.jac_rows.len())
            .map(|k| 1.0 - 0.3 * k as f64)
            .collect();
        let (n, m) = (s.free.len(), s.m);
        // Dense W (free variables) and J (active rows, free columns).
        let mut w = vec![vec![0.0; n]; n];
        for (k, (&r, &c)) in s.hess_rows.iter().zip(&s.hess_cols).enumerate() {
            let (fr, fc) = (s.free_of[r], s.free_of[c]);
            if fr != NONE && fc != NONE {
                w[fr][fc] += hess[k];
                if fr != fc {
                    w[fc][fr] += hess[k];
                }
            }
        }
        let mut a = vec![vec![0.0; n]; m];
        for (k, (&i, &j)) in s.jac_rows.iter().zip(&s.jac_cols).enumerate() {
            if s.free_of[j] != NONE && s.row_kind[i] != RowKind::Free {
                a[i][s.free_of[j]] += jac[k];
            }
        }
        let x = [0.7, -1.3, 2.1];
        let y = [0.4, -0.9, 5.0];
        let mut wx = vec![0.0; n];
        kkt.hess_mv(&hess, &x, &mut wx);
        let (mut jx, mut jty) = (vec![0.0; m], vec![0.0; n]);
        kkt.jac_mv(&jac, &x, &mut jx);
        kkt.jac_t_mv(&jac, &y, &mut jty);
        for i in 0..n {
            let wx_ref: f64 = (0..n).map(|j| w[i][j] * x[j]).sum();
            let jty_ref: f64 = (0..m).map(|r| a[r][i] * y[r]).sum();
            assert!((wx[i] - wx_ref).abs() < 1e-14, "W x [{i}]");
            assert!((jty[i] - jty_ref).abs() < 1e-14, "J^T y [{i}]");
        }
        for r in 0..m {
            let jx_ref: f64 = (0..n).map(|j| a[r][j] * x[j]).sum();
            assert!((jx[r] - jx_ref).abs() < 1e-14, "J x [{r}]");
        }
    }
}
