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
//!    4 of 22 sampled matrices; with `dc >= 1e-10` on none).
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

pub(crate) mod inertia;
pub(crate) mod pd;

use std::time::Instant;

use crate::error::SolverError;
use crate::linsolve::{Backend, FactorError, FactorMode, Inertia, LdlSolver};
use crate::setup::{NONE, RowKind, Setup};
use crate::solution::Statistics;

/// The augmented matrix `K`: its pattern, where each Hessian/Jacobian entry
/// goes, and the factorisation.
pub(crate) struct Kkt {
    pub n: usize,
    pub m: usize,
    ldl: Backend,
    nnz: usize,
    /// Hessian entries between free variables (others are dropped).
    hess: Vec<Entry>,
    /// Jacobian entries of free columns in active rows.
    jac: Vec<Entry>,
    diag_slot: Vec<usize>,
    /// Hessian contributions to the diagonal of the last assembly; the
    /// inertia-correction retries only rewrite the diagonal on top of them.
    base_diag: Vec<f64>,
}

/// One structural entry that enters `K`: its position `k` in the user's
/// value array, its (row, column) in `K`'s blocks and its value slot.
/// `u32` halves the memory traffic of the per-iteration passes.
#[derive(Clone, Copy, Debug)]
struct Entry {
    k: u32,
    r: u32,
    c: u32,
    slot: u32,
}

impl Kkt {
    /// Builds the pattern of `K` and runs the symbolic analysis (once per solve).
    pub fn new(
        setup: &Setup,
        mode: FactorMode,
        threads: usize,
        stats: &mut Statistics,
    ) -> Result<Self, SolverError> {
        let n = setup.free.len();
        let m = setup.m;
        let dim = n + m;
        let mut entries = Vec::with_capacity(dim + setup.hess_rows.len() + setup.jac_rows.len());
        for i in 0..dim {
            entries.push((i, i));
        }
        let idx = |v: usize| -> Result<u32, SolverError> {
            u32::try_from(v).map_err(|_| {
                SolverError::LinearSolver(format!("index {v} exceeds the 32-bit range"))
            })
        };
        // (k, row, col, position in `entries`)
        let mut hess_e = Vec::with_capacity(setup.hess_rows.len());
        for (k, (&r, &c)) in setup.hess_rows.iter().zip(&setup.hess_cols).enumerate() {
            let (fr, fc) = (setup.free_of[r], setup.free_of[c]);
            if fr != NONE && fc != NONE {
                hess_e.push((k, fr, fc, entries.len()));
                entries.push((fr.min(fc), fr.max(fc)));
            }
        }
        let mut jac_e = Vec::with_capacity(setup.jac_rows.len());
        for (k, (&i, &j)) in setup.jac_rows.iter().zip(&setup.jac_cols).enumerate() {
            let fj = setup.free_of[j];
            if fj != NONE && setup.row_kind[i] != RowKind::Free {
                jac_e.push((k, i, fj, entries.len()));
                entries.push((fj, n + i));
            }
        }
        let t = Instant::now();
        let (ldl, slot) = Backend::new(dim, &entries, mode, threads)
            .map_err(|e| SolverError::LinearSolver(e.to_string()))?;
        let nnz = ldl.nnz();
        stats.symbolic.record(t.elapsed());
        let map = |e: &[(usize, usize, usize, usize)]| -> Result<Vec<Entry>, SolverError> {
            e.iter()
                .map(|&(k, r, c, p)| {
                    Ok(Entry {
                        k: idx(k)?,
                        r: idx(r)?,
                        c: idx(c)?,
                        slot: idx(slot[p])?,
                    })
                })
                .collect()
        };
        Ok(Self {
            n,
            m,
            hess: map(&hess_e)?,
            jac: map(&jac_e)?,
            diag_slot: slot[..dim].to_vec(),
            base_diag: vec![0.0; dim],
            nnz,
            ldl,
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
    pub fn assemble(&mut self, hess: Option<&[f64]>, jac: &[f64]) {
        let v = self.ldl.values_mut();
        v.fill(0.0);
        if let Some(hess) = hess {
            for e in &self.hess {
                v[e.slot as usize] += hess[e.k as usize];
            }
        }
        for e in &self.jac {
            v[e.slot as usize] += jac[e.k as usize];
        }
        for (b, &s) in self.base_diag.iter_mut().zip(&self.diag_slot) {
            *b = v[s];
        }
    }

    /// Sets the diagonal of the assembled `K` to its Hessian part plus
    /// `diag_x` (first `n`) and `diag_c` (last `m`), and factorises.
    pub fn factor(
        &mut self,
        diag_x: &[f64],
        diag_c: &[f64],
        stats: &mut Statistics,
    ) -> Result<Inertia, FactorError> {
        let n = self.n;
        let v = self.ldl.values_mut();
        for (i, &d) in diag_x.iter().enumerate() {
            v[self.diag_slot[i]] = self.base_diag[i] + d;
        }
        for (i, &d) in diag_c.iter().enumerate() {
            v[self.diag_slot[n + i]] = self.base_diag[n + i] + d;
        }
        let t = Instant::now();
        let r = self.ldl.factor();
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
        for e in &self.hess {
            let (r, c) = (e.r as usize, e.c as usize);
            let h = hess[e.k as usize];
            out[r] += h * x[c];
            if r != c {
                out[c] += h * x[r];
            }
        }
    }

    /// `out_c += J x` and `out_w += J^T y` in one pass over the entries
    /// (the pass is memory-bound on large problems).
    pub fn jac_mv_both(
        &self,
        jac: &[f64],
        x: &[f64],
        y: &[f64],
        out_c: &mut [f64],
        out_w: &mut [f64],
    ) {
        for e in &self.jac {
            let v = jac[e.k as usize];
            let (r, c) = (e.r as usize, e.c as usize);
            out_c[r] += v * x[c];
            out_w[c] += v * y[r];
        }
    }

    /// `out += J^T y`.
    pub fn jac_t_mv(&self, jac: &[f64], y: &[f64], out: &mut [f64]) {
        for e in &self.jac {
            out[e.c as usize] += jac[e.k as usize] * y[e.r as usize];
        }
    }
}
