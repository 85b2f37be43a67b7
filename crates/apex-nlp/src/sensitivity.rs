//! Parametric sensitivities at a converged solution: the primal-dual system
//! of the barrier problem, factorised once at the final point, and its
//! solves for `dx*/dp` (one per parameter) or for an adjoint (one for every
//! parameter at once).
//!
//! # The system
//!
//! For an NLP whose data depend on a parameter `p`, differentiating the
//! barrier problem's primal-dual equations at the solution gives (bound and
//! slack multipliers eliminated as in [`crate::kkt`]; `Sigma = z / gap` of
//! every finite bound, the gap floored at `mu / z`, the central path)
//!
//! ```text
//! [ W + Sigma_x   J^T ] [dx     ]   [ -dgradL/dp + Sigma_xl dx_l/dp + Sigma_xu dx_u/dp           ]
//! [ J             -D  ] [dlambda] = [ -dg/dp + (Sigma_gl dg_l/dp + Sigma_gu dg_u/dp) / Sigma_s  ]
//! ```
//!
//! with `W` the Hessian of `L = f + lambda^T g`, `D = 1 / Sigma_s` for an
//! inequality row (`Sigma_s = Sigma_gl + Sigma_gu`) and `0` for an equality
//! (whose right-hand side is `-dg/dp + db/dp`). An active bound has a
//! huge `Sigma` and acts as an equality, an inactive one a tiny `Sigma` and
//! drops out, so for `mu -> 0` this is the sensitivity system of the NLP
//! under strict complementarity (the approach of sIPOPT, Pirnay, Lopez-Negrete
//! and Biegler, *Math. Prog. Comp.* 4 (2012)). Fixed variables
//! (`x_l == x_u`) move with their bound: `dx_j = dx_l/dp`.
//!
//! The matrix is the solver's `K` without its inertia-correcting shifts,
//! in the solver's own form (the free variables, then every row, the
//! entries in [`crate::kkt`]'s order), factorised once here; every solve is
//! refined on the unregularised matrix. Having the solver's pattern, it
//! reuses the symbolic analysis a solve kept ([`AnalysisCache`],
//! [`KktSensitivity::at_solution_with`]) and the pattern's entries kept
//! with it (checked against the structure as the values are put in their
//! order, `Pattern::values_in_order`): no ordering is computed and no
//! pattern built, only the factorisation (on Mugello the analysis was the
//! largest part of the sensitivities, see docs/performance.md).

use std::sync::Arc;

use crate::kkt::Pattern;
use crate::linsolve::{Backend, Inertia, LdlSolver, Multifrontal, OrderingKind, Relaxation};
use crate::setup::{NONE, RowKind, Setup, read_problem};
use crate::{AnalysisCache, Nlp, Solution};

/// Derivatives of an NLP's data in one parameter at fixed `(x, lambda)`.
#[derive(Clone, Debug, PartialEq)]
pub struct DataDerivative {
    /// `d/dp (grad f + J^T lambda)` (length `n`).
    pub grad_lagrangian: Vec<f64>,
    /// `dg/dp` (length `m`).
    pub constraints: Vec<f64>,
    /// `dx_l/dp`, `dx_u/dp` (length `n`; ignored where the bound is infinite).
    pub x_lower: Vec<f64>,
    /// See `x_lower`.
    pub x_upper: Vec<f64>,
    /// `dg_l/dp`, `dg_u/dp` (length `m`).
    pub g_lower: Vec<f64>,
    /// See `g_lower`.
    pub g_upper: Vec<f64>,
}

/// The sensitivity system could not be set up.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SensitivityError {
    /// The solution is not a converged one.
    #[error("sensitivities need a converged solution (status: {0})")]
    NotConverged(String),
    /// The problem could not be evaluated at the solution.
    #[error("evaluation at the solution failed: {0}")]
    Evaluation(String),
    /// The matrix is singular or has the wrong inertia even with a shift.
    #[error("the KKT matrix at the solution cannot be factorised: {0}")]
    Factorisation(String),
}

/// The linear functional `a^T rhs(dp)` of an adjoint `a`, as weights on
/// each piece of a [`DataDerivative`]: `dphi/dp = grad_lagrangian . d_gl +
/// constraints . d_g + x_lower . d_xl + ...`, so that `dphi/dp` needs only
/// weighted sums of the data's derivatives (no solve per parameter).
#[derive(Clone, Debug, PartialEq)]
pub struct Adjoint {
    /// Weights of `d(grad L)/dp` (`-a_x`; zero at fixed variables).
    pub grad_lagrangian: Vec<f64>,
    /// Weights of `dg/dp` (`-a_lambda`).
    pub constraints: Vec<f64>,
    /// Weights of `dx_l/dp`, `dx_u/dp`.
    pub x_lower: Vec<f64>,
    /// See `x_lower`.
    pub x_upper: Vec<f64>,
    /// Weights of `dg_l/dp`, `dg_u/dp`.
    pub g_lower: Vec<f64>,
    /// See `g_lower`.
    pub g_upper: Vec<f64>,
}

impl Adjoint {
    /// `a^T rhs` for the data derivative `d`.
    pub fn apply(&self, d: &DataDerivative) -> f64 {
        let dot = |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).map(|(x, y)| x * y).sum() };
        dot(&self.grad_lagrangian, &d.grad_lagrangian)
            + dot(&self.constraints, &d.constraints)
            + dot(&self.x_lower, &d.x_lower)
            + dot(&self.x_upper, &d.x_upper)
            + dot(&self.g_lower, &d.g_lower)
            + dot(&self.g_upper, &d.g_upper)
    }
}

/// The primal-dual system at a solution, factorised (see the module
/// documentation).
pub struct KktSensitivity {
    n: usize,
    m: usize,
    /// Free variable `k` is variable `free[k]`; the matrix has the free
    /// variables first, then every row (the solver's `K`).
    free: Vec<usize>,
    /// Variable `j` is free variable `free_of[j]`, or [`NONE`] if fixed.
    free_of: Vec<usize>,
    /// Rows with no finite bound: `dlambda = 0`, no Jacobian entries.
    free_row: Vec<bool>,
    equality: Vec<bool>,
    sigma_xl: Vec<f64>,
    sigma_xu: Vec<f64>,
    sigma_gl: Vec<f64>,
    sigma_gu: Vec<f64>,
    /// Entries `(row, col)` of the matrix (one triangle), in the order of
    /// the pattern ([`Pattern`]; the kept analysis's own, not copied).
    entries: Arc<Vec<(usize, usize)>>,
    /// The unshifted matrix's value of every entry.
    values: Vec<f64>,
    /// The value slot of every entry.
    slot: Arc<Vec<usize>>,
    /// Couplings of the fixed variables: `(row of the matrix, fixed
    /// variable, value)`.
    fixed_coupling: Vec<(usize, usize, f64)>,
    backend: Backend,
    inertia: Inertia,
    shift: f64,
    analysis_reused: bool,
}

impl std::fmt::Debug for KktSensitivity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("KktSensitivity")
            .field("n", &self.n)
            .field("m", &self.m)
            .field("inertia", &self.inertia)
            .field("shift", &self.shift)
            .field("analysis_reused", &self.analysis_reused)
            .finish_non_exhaustive()
    }
}

/// The static dual regularisation of the factorisation, as the solver's
/// `reg_static_jacobian` (refinement removes it from the solves).
const DUAL_REGULARISATION: f64 = 1e-9;

/// The floor of `mu` used for the gaps (a solution with `mu` below it has
/// gaps at the solver's own floor).
const MU_FLOOR: f64 = 1e-12;

/// `z / gap` on the central path: `z` floored at `mu / gap`, the gap at
/// `mu / z` (0 for an infinite bound).
fn sigma(z: f64, gap: f64, mu: f64) -> f64 {
    if !gap.is_finite() {
        return 0.0;
    }
    let gap = gap.max(0.0);
    let z = if gap > 0.0 {
        z.max(mu / gap)
    } else {
        z.max(mu.sqrt())
    };
    z / gap.max(mu / z)
}

impl KktSensitivity {
    /// Builds and factorises the system at the converged `solution` of
    /// `nlp`, with a symbolic analysis of its own.
    pub fn at_solution(nlp: &dyn Nlp, solution: &Solution) -> Result<Self, SensitivityError> {
        Self::build(nlp, solution, None)
    }

    /// As [`KktSensitivity::at_solution`], with the symbolic analysis kept
    /// in `analysis` by the solve of `nlp` ([`crate::solve_with_cache`])
    /// when it has this matrix's pattern: the system is the solver's `K`
    /// (free variables, then the rows), so no ordering is computed. With
    /// another pattern (or an empty cache) it analyses its own.
    pub fn at_solution_with(
        nlp: &dyn Nlp,
        solution: &Solution,
        analysis: &AnalysisCache,
    ) -> Result<Self, SensitivityError> {
        Self::build(nlp, solution, Some(analysis))
    }

    fn build(
        nlp: &dyn Nlp,
        solution: &Solution,
        analysis: Option<&AnalysisCache>,
    ) -> Result<Self, SensitivityError> {
        if !solution.status.is_converged() {
            return Err(SensitivityError::NotConverged(format!(
                "{:?}",
                solution.status
            )));
        }
        let eval = |e: crate::EvalError| SensitivityError::Evaluation(e.0);
        // Infinite bounds only: the bounds as the solution's multipliers see them.
        let setup = read_problem(nlp, f64::INFINITY)
            .map_err(|e| SensitivityError::Evaluation(e.to_string()))?;
        let (n, m) = (setup.n_full, setup.m);
        let (xl, xu, gl, gu) = (&setup.x_l, &setup.x_u, &setup.g_l, &setup.g_u);
        let x = &solution.x;
        let mu = solution.mu.max(MU_FLOOR);
        let mut g = vec![0.0; m];
        nlp.constraints(x, &mut g).map_err(eval)?;
        let mut jv = vec![0.0; setup.jac_rows.len()];
        nlp.jacobian_values(x, &mut jv).map_err(eval)?;
        let mut hv = vec![0.0; setup.hess_rows.len()];
        nlp.hessian_values(x, 1.0, &solution.lambda, &mut hv)
            .map_err(eval)?;

        let sigma_xl: Vec<f64> = (0..n)
            .map(|j| sigma(solution.z_lower[j], x[j] - xl[j], mu))
            .collect();
        let sigma_xu: Vec<f64> = (0..n)
            .map(|j| sigma(solution.z_upper[j], xu[j] - x[j], mu))
            .collect();
        let equality: Vec<bool> = setup
            .row_kind
            .iter()
            .map(|&k| k == RowKind::Equality)
            .collect();
        let free_row: Vec<bool> = setup.row_kind.iter().map(|&k| k == RowKind::Free).collect();
        let lambda = &solution.lambda;
        let sigma_gl: Vec<f64> = (0..m)
            .map(|i| sigma((-lambda[i]).max(0.0), g[i] - gl[i], mu))
            .collect();
        let sigma_gu: Vec<f64> = (0..m)
            .map(|i| sigma(lambda[i].max(0.0), gu[i] - g[i], mu))
            .collect();

        let nf = setup.free.len();
        let mut diag = Vec::with_capacity(nf + m);
        diag.extend(setup.free.iter().map(|&j| sigma_xl[j] + sigma_xu[j]));
        diag.extend((0..m).map(|i| {
            if free_row[i] {
                -1.0
            } else if equality[i] {
                0.0
            } else {
                let s = sigma_gl[i] + sigma_gu[i];
                if s > 0.0 { -1.0 / s } else { -1e30 }
            }
        }));
        let mut fixed_coupling = Vec::new();
        for (k, (&r, &c)) in setup.hess_rows.iter().zip(&setup.hess_cols).enumerate() {
            match (setup.free_of[r], setup.free_of[c]) {
                (NONE, NONE) => {}
                (fr, NONE) => fixed_coupling.push((fr, c, hv[k])),
                (NONE, fc) => fixed_coupling.push((fc, r, hv[k])),
                _ => {}
            }
        }
        for (k, (&i, &j)) in setup.jac_rows.iter().zip(&setup.jac_cols).enumerate() {
            if setup.free_of[j] == NONE && !free_row[i] {
                fixed_coupling.push((nf + i, j, jv[k]));
            }
        }

        let dim = nf + m;
        // The kept analysis if its pattern is this matrix's (checked as the
        // values are put in its order), else one AMD analysis of its own
        // (the solver's `Cheapest` analyses two orders).
        let kept = analysis.and_then(|a| a.analysis_for(dim)).and_then(|k| {
            let values = Pattern::values_in_order(&setup, &k.entries, &diag, &hv, &jv)?;
            Some((k, values))
        });
        let analysis_reused = kept.is_some();
        let (backend, entries, slot, values) = match kept {
            Some((k, values)) => (k.ldl, k.entries, k.slot, values),
            None => {
                let entries = Pattern::of(&setup).entries;
                let values = Pattern::values_in_order(&setup, &entries, &diag, &hv, &jv)
                    .expect("the setup's own pattern");
                let (s, slot) =
                    Multifrontal::new(dim, &entries, OrderingKind::Amd, Relaxation::default())
                        .map_err(|e| SensitivityError::Factorisation(e.to_string()))?;
                (
                    Backend::Multifrontal(s),
                    Arc::new(entries),
                    Arc::new(slot),
                    values,
                )
            }
        };
        let Setup { free, free_of, .. } = setup;
        let mut this = Self {
            n,
            m,
            free,
            free_of,
            free_row,
            equality,
            sigma_xl,
            sigma_xu,
            sigma_gl,
            sigma_gu,
            entries,
            values,
            slot,
            fixed_coupling,
            backend,
            inertia: Inertia::default(),
            shift: 0.0,
            analysis_reused,
        };
        this.factor()?;
        Ok(this)
    }

    /// Factorises `K + shift` for the smallest shift (0, then growing
    /// primal and dual shifts) that gives one positive pivot per free
    /// variable and `m` negative ones; the shift is only a preconditioner,
    /// refinement solves the unshifted system.
    fn factor(&mut self) -> Result<(), SensitivityError> {
        let nf = self.free.len();
        let mut last = String::new();
        for shift in [0.0f64, 1e-10, 1e-8, 1e-6, 1e-4] {
            let values = self.backend.values_mut();
            values.fill(0.0);
            let entries = self.entries.iter().zip(&self.values);
            for ((&(r, c), &v), &s) in entries.zip(self.slot.iter()) {
                let reg = if r == c {
                    if r < nf {
                        shift
                    } else {
                        -shift.max(DUAL_REGULARISATION)
                    }
                } else {
                    0.0
                };
                values[s] += v + reg;
            }
            match self.backend.factor() {
                Ok(inertia) if inertia.positive == nf && inertia.negative == self.m => {
                    self.inertia = inertia;
                    self.shift = shift;
                    return Ok(());
                }
                Ok(inertia) => last = format!("inertia {inertia:?} (n = {nf}, m = {})", self.m),
                Err(e) => last = e.to_string(),
            }
        }
        Err(SensitivityError::Factorisation(last))
    }

    /// Number of variables `n` and constraints `m` of the NLP.
    pub fn dims(&self) -> (usize, usize) {
        (self.n, self.m)
    }

    /// The primal shift that the factorisation needed (0 at a strict
    /// local minimum with linearly independent active constraints).
    pub fn shift(&self) -> f64 {
        self.shift
    }

    /// Whether the symbolic analysis came from the solver's cache
    /// ([`KktSensitivity::at_solution_with`]).
    pub fn analysis_reused(&self) -> bool {
        self.analysis_reused
    }

    /// `y = K v` with the unshifted matrix.
    fn product(&self, v: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for (&(r, c), &a) in self.entries.iter().zip(&self.values) {
            y[r] += a * v[c];
            if r != c {
                y[c] += a * v[r];
            }
        }
    }

    /// Solves `K w = rhs` in place (free variables, then rows), with up to
    /// five refinement steps on the unshifted matrix.
    fn solve_in_place(&mut self, rhs: &mut [f64]) {
        let b = rhs.to_vec();
        self.backend.solve_in_place(rhs);
        let norm_b = b.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1e-300);
        let mut r = vec![0.0; b.len()];
        for _ in 0..5 {
            self.product(rhs, &mut r);
            for (ri, bi) in r.iter_mut().zip(&b) {
                *ri = bi - *ri;
            }
            let norm_r = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if norm_r <= 1e-14 * norm_b {
                break;
            }
            self.backend.solve_in_place(&mut r);
            for (w, d) in rhs.iter_mut().zip(&r) {
                *w += d;
            }
        }
    }

    /// The right-hand side of the system for the data derivative `d`
    /// (free variables, then rows; the fixed variables' couplings moved to
    /// the right).
    fn rhs(&self, d: &DataDerivative) -> Vec<f64> {
        let nf = self.free.len();
        let mut rhs = vec![0.0; nf + self.m];
        for (k, &j) in self.free.iter().enumerate() {
            rhs[k] = -d.grad_lagrangian[j]
                + bound_term(self.sigma_xl[j], d.x_lower[j])
                + bound_term(self.sigma_xu[j], d.x_upper[j]);
        }
        for i in 0..self.m {
            rhs[nf + i] = if self.free_row[i] {
                0.0
            } else if self.equality[i] {
                -d.constraints[i] + d.g_lower[i]
            } else {
                let s = self.sigma_gl[i] + self.sigma_gu[i];
                let b = bound_term(self.sigma_gl[i], d.g_lower[i])
                    + bound_term(self.sigma_gu[i], d.g_upper[i]);
                -d.constraints[i] + if s > 0.0 { b / s } else { 0.0 }
            };
        }
        for &(r, c, a) in &self.fixed_coupling {
            rhs[r] -= a * d.x_lower[c];
        }
        rhs
    }

    /// `(dx/dp, dlambda/dp)` for the data derivative `d`: one solve.
    pub fn directional(&mut self, d: &DataDerivative) -> (Vec<f64>, Vec<f64>) {
        let mut w = self.rhs(d);
        self.solve_in_place(&mut w);
        let dx = (0..self.n)
            .map(|j| match self.free_of[j] {
                NONE => d.x_lower[j],
                k => w[k],
            })
            .collect();
        let lambda = w.split_off(self.free.len());
        (dx, lambda)
    }

    /// The adjoint of the functional `phi(x)` with gradient `grad` (length
    /// `n`): `dphi(x*(p))/dp = (partial dphi/dp) + adjoint.apply(d)` for
    /// every data derivative `d`; one solve for all parameters.
    pub fn adjoint(&mut self, grad: &[f64]) -> Adjoint {
        let (n, m) = (self.n, self.m);
        let nf = self.free.len();
        let mut w: Vec<f64> = self.free.iter().map(|&j| grad[j]).collect();
        w.resize(nf + m, 0.0);
        self.solve_in_place(&mut w);
        // the adjoint over all variables, zero at the fixed ones
        let a: Vec<f64> = (0..n)
            .map(|j| match self.free_of[j] {
                NONE => 0.0,
                k => w[k],
            })
            .collect();
        let a_row = &w[nf..];
        let mut out = Adjoint {
            grad_lagrangian: a.iter().map(|v| -v).collect(),
            constraints: vec![0.0; m],
            x_lower: (0..n).map(|j| a[j] * self.sigma_xl[j]).collect(),
            x_upper: (0..n).map(|j| a[j] * self.sigma_xu[j]).collect(),
            g_lower: vec![0.0; m],
            g_upper: vec![0.0; m],
        };
        for i in 0..m {
            let ai = a_row[i];
            if self.free_row[i] {
                continue;
            }
            out.constraints[i] = -ai;
            if self.equality[i] {
                out.g_lower[i] = ai;
            } else {
                let s = self.sigma_gl[i] + self.sigma_gu[i];
                if s > 0.0 {
                    out.g_lower[i] = ai * self.sigma_gl[i] / s;
                    out.g_upper[i] = ai * self.sigma_gu[i] / s;
                }
            }
        }
        // A fixed variable moves with its bound: its own gradient entry,
        // and its couplings moved to the right-hand side.
        for j in 0..n {
            if self.free_of[j] == NONE {
                out.x_lower[j] = grad[j];
                out.x_upper[j] = 0.0;
            }
        }
        for &(r, c, v) in &self.fixed_coupling {
            out.x_lower[c] -= w[r] * v;
        }
        out
    }
}

/// `sigma * db`, zero where the bound is infinite (`sigma = 0`) whatever `db`.
fn bound_term(sigma: f64, db: f64) -> f64 {
    if sigma == 0.0 { 0.0 } else { sigma * db }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Dims, EvalError, NoObserver, Settings, solve, solve_with_cache};

    /// `min (x0 - p)^2 + (x1 - 2)^2 + x0 x1 / 4` s.t. `x0 + x1 <= p + 1`,
    /// `x1 >= q`: an active constraint, an active bound, a parameter in
    /// the objective, the constraint and the bound.
    struct Param {
        p: f64,
        q: f64,
    }

    impl Nlp for Param {
        fn dims(&self) -> Dims {
            Dims {
                n: 2,
                m: 1,
                nnz_jacobian: 2,
                nnz_hessian: 3,
            }
        }
        fn bounds(&self, xl: &mut [f64], xu: &mut [f64], gl: &mut [f64], gu: &mut [f64]) {
            xl[0] = f64::NEG_INFINITY;
            xl[1] = self.q;
            xu.fill(f64::INFINITY);
            gl[0] = f64::NEG_INFINITY;
            gu[0] = self.p + 1.0;
        }
        fn initial_point(&self, x: &mut [f64]) {
            x.copy_from_slice(&[0.0, self.q + 1.0]);
        }
        fn jacobian_structure(&self, r: &mut [usize], c: &mut [usize]) {
            r.copy_from_slice(&[0, 0]);
            c.copy_from_slice(&[0, 1]);
        }
        fn hessian_structure(&self, r: &mut [usize], c: &mut [usize]) {
            r.copy_from_slice(&[0, 1, 1]);
            c.copy_from_slice(&[0, 0, 1]);
        }
        fn objective(&self, x: &[f64]) -> Result<f64, EvalError> {
            Ok((x[0] - self.p).powi(2) + (x[1] - 2.0).powi(2) + 0.25 * x[0] * x[1])
        }
        fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
            g[0] = 2.0 * (x[0] - self.p) + 0.25 * x[1];
            g[1] = 2.0 * (x[1] - 2.0) + 0.25 * x[0];
            Ok(())
        }
        fn constraints(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
            g[0] = x[0] + x[1];
            Ok(())
        }
        fn jacobian_values(&self, _x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
            v.copy_from_slice(&[1.0, 1.0]);
            Ok(())
        }
        fn hessian_values(
            &self,
            _x: &[f64],
            s: f64,
            _l: &[f64],
            v: &mut [f64],
        ) -> Result<(), EvalError> {
            v.copy_from_slice(&[2.0 * s, 0.25 * s, 2.0 * s]);
            Ok(())
        }
    }

    /// `Param` without the `x0 x1` coupling: the same dimensions, another
    /// pattern of `K` (no off-diagonal Hessian entry).
    struct Uncoupled(Param);

    impl Nlp for Uncoupled {
        fn dims(&self) -> Dims {
            Dims {
                nnz_hessian: 2,
                ..self.0.dims()
            }
        }
        fn bounds(&self, xl: &mut [f64], xu: &mut [f64], gl: &mut [f64], gu: &mut [f64]) {
            self.0.bounds(xl, xu, gl, gu);
        }
        fn initial_point(&self, x: &mut [f64]) {
            self.0.initial_point(x);
        }
        fn jacobian_structure(&self, r: &mut [usize], c: &mut [usize]) {
            self.0.jacobian_structure(r, c);
        }
        fn hessian_structure(&self, r: &mut [usize], c: &mut [usize]) {
            r.copy_from_slice(&[0, 1]);
            c.copy_from_slice(&[0, 1]);
        }
        fn objective(&self, x: &[f64]) -> Result<f64, EvalError> {
            Ok((x[0] - self.0.p).powi(2) + (x[1] - 2.0).powi(2))
        }
        fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
            g[0] = 2.0 * (x[0] - self.0.p);
            g[1] = 2.0 * (x[1] - 2.0);
            Ok(())
        }
        fn constraints(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
            self.0.constraints(x, g)
        }
        fn jacobian_values(&self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
            self.0.jacobian_values(x, v)
        }
        fn hessian_values(
            &self,
            _x: &[f64],
            s: f64,
            _l: &[f64],
            v: &mut [f64],
        ) -> Result<(), EvalError> {
            v.copy_from_slice(&[2.0 * s, 2.0 * s]);
            Ok(())
        }
    }

    fn solved(p: f64, q: f64) -> Solution {
        let settings = Settings {
            tol: 1e-12,
            print_level: 0,
            ..Settings::default()
        };
        let s = solve(&Param { p, q }, &settings).unwrap();
        assert!(s.status.is_converged());
        s
    }

    /// The data derivative of `Param` in `p` (`dq = 0`) or in `q`.
    fn derivative(in_p: bool) -> DataDerivative {
        let dp = if in_p { 1.0 } else { 0.0 };
        DataDerivative {
            grad_lagrangian: vec![-2.0 * dp, 0.0],
            constraints: vec![0.0],
            x_lower: vec![0.0, 1.0 - dp],
            x_upper: vec![0.0, 0.0],
            g_lower: vec![0.0],
            g_upper: vec![dp],
        }
    }

    #[test]
    fn directional_and_adjoint_match_finite_differences_of_solves() {
        let (p, q) = (3.0, 1.5);
        let s0 = solved(p, q);
        let h = 1e-5;
        let mut kkt = KktSensitivity::at_solution(&Param { p, q }, &s0).unwrap();
        assert!(kkt.shift() <= 0.0, "shift {}", kkt.shift());
        for in_p in [true, false] {
            let (dpp, dqq) = if in_p { (h, 0.0) } else { (0.0, h) };
            let (sp, sm) = (solved(p + dpp, q + dqq), solved(p - dpp, q - dqq));
            let d = derivative(in_p);
            let (dx, dl) = kkt.directional(&d);
            for j in 0..2 {
                let fd = (sp.x[j] - sm.x[j]) / (2.0 * h);
                assert!((dx[j] - fd).abs() < 1e-6, "dx{j}: {} vs {fd}", dx[j]);
            }
            let fd = (sp.lambda[0] - sm.lambda[0]) / (2.0 * h);
            assert!((dl[0] - fd).abs() < 1e-6, "dlambda: {} vs {fd}", dl[0]);
            // phi = x0: its adjoint gives the same derivative.
            let adj = kkt.adjoint(&[1.0, 0.0]);
            assert!(
                (adj.apply(&d) - dx[0]).abs() < 1e-7,
                "{} {}",
                adj.apply(&d),
                dx[0]
            );
        }
    }

    #[test]
    fn the_solvers_kept_analysis_gives_the_standalone_sensitivities() {
        let (p, q) = (3.0, 1.5);
        let nlp = Param { p, q };
        // pairs chosen from values are not kept: none offered
        let settings = Settings {
            tol: 1e-12,
            print_level: 0,
            linsolve_pivot_pairs: false,
            ..Settings::default()
        };
        let mut cache = AnalysisCache::new();
        let s0 = solve_with_cache(&nlp, &settings, &mut NoObserver, &mut cache).unwrap();
        assert!(!cache.is_empty());
        let mut own = KktSensitivity::at_solution(&nlp, &s0).unwrap();
        let mut kept = KktSensitivity::at_solution_with(&nlp, &s0, &cache).unwrap();
        assert!(!own.analysis_reused() && kept.analysis_reused());
        for in_p in [true, false] {
            let d = derivative(in_p);
            let ((dx0, dl0), (dx1, dl1)) = (own.directional(&d), kept.directional(&d));
            for (a, b) in dx0.iter().chain(&dl0).zip(dx1.iter().chain(&dl1)) {
                assert!((a - b).abs() <= 1e-12 * (1.0 + a.abs()), "{a} against {b}");
            }
        }
        // another pattern of the same dimension analyses its own
        let other = Uncoupled(Param { p, q });
        let s1 = solve(&other, &settings).unwrap();
        let theirs = KktSensitivity::at_solution_with(&other, &s1, &cache).unwrap();
        assert!(!theirs.analysis_reused());
        let (a0, a1) = (own.adjoint(&[1.0, 0.0]), kept.adjoint(&[1.0, 0.0]));
        for in_p in [true, false] {
            let d = derivative(in_p);
            assert!((a0.apply(&d) - a1.apply(&d)).abs() < 1e-12);
        }
        // an empty cache: an analysis of its own
        let other = AnalysisCache::new();
        assert!(
            !KktSensitivity::at_solution_with(&nlp, &s0, &other)
                .unwrap()
                .analysis_reused()
        );
    }
}
