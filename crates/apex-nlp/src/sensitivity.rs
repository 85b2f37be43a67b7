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
//! factorised once here (one symbolic analysis and one factorisation);
//! every solve is refined on the unregularised matrix.

use crate::linsolve::{Backend, Inertia, LdlSolver, Multifrontal, OrderingKind, Relaxation};
use crate::{Nlp, Solution};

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
    fixed: Vec<bool>,
    /// Rows with no finite bound: `dlambda = 0`, no Jacobian entries.
    free_row: Vec<bool>,
    equality: Vec<bool>,
    sigma_xl: Vec<f64>,
    sigma_xu: Vec<f64>,
    sigma_gl: Vec<f64>,
    sigma_gu: Vec<f64>,
    /// Entries `(row, col, value)` of the unshifted matrix, lower triangle.
    entries: Vec<(usize, usize, f64)>,
    /// Couplings of the fixed variables: `(row, fixed col, value)`.
    fixed_coupling: Vec<(usize, usize, f64)>,
    backend: Backend,
    inertia: Inertia,
    shift: f64,
}

impl std::fmt::Debug for KktSensitivity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("KktSensitivity")
            .field("n", &self.n)
            .field("m", &self.m)
            .field("inertia", &self.inertia)
            .field("shift", &self.shift)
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
    /// Builds and factorises the system at the converged `solution` of `nlp`.
    pub fn at_solution<P: Nlp + ?Sized>(
        nlp: &P,
        solution: &Solution,
    ) -> Result<Self, SensitivityError> {
        if !solution.status.is_converged() {
            return Err(SensitivityError::NotConverged(format!(
                "{:?}",
                solution.status
            )));
        }
        let dims = nlp.dims();
        let (n, m) = (dims.n, dims.m);
        let (mut xl, mut xu) = (vec![0.0; n], vec![0.0; n]);
        let (mut gl, mut gu) = (vec![0.0; m], vec![0.0; m]);
        nlp.bounds(&mut xl, &mut xu, &mut gl, &mut gu);
        let x = &solution.x;
        let mu = solution.mu.max(MU_FLOOR);
        let eval = |e: crate::EvalError| SensitivityError::Evaluation(e.0);
        let mut g = vec![0.0; m];
        nlp.constraints(x, &mut g).map_err(eval)?;
        let mut jr = vec![0; dims.nnz_jacobian];
        let mut jc = vec![0; dims.nnz_jacobian];
        nlp.jacobian_structure(&mut jr, &mut jc);
        let mut jv = vec![0.0; dims.nnz_jacobian];
        nlp.jacobian_values(x, &mut jv).map_err(eval)?;
        let mut hr = vec![0; dims.nnz_hessian];
        let mut hc = vec![0; dims.nnz_hessian];
        nlp.hessian_structure(&mut hr, &mut hc);
        let mut hv = vec![0.0; dims.nnz_hessian];
        nlp.hessian_values(x, 1.0, &solution.lambda, &mut hv)
            .map_err(eval)?;

        #[allow(clippy::float_cmp)]
        let fixed: Vec<bool> = (0..n).map(|j| xl[j] == xu[j]).collect();
        let sigma_xl: Vec<f64> = (0..n)
            .map(|j| sigma(solution.z_lower[j], x[j] - xl[j], mu))
            .collect();
        let sigma_xu: Vec<f64> = (0..n)
            .map(|j| sigma(solution.z_upper[j], xu[j] - x[j], mu))
            .collect();
        #[allow(clippy::float_cmp)]
        let equality: Vec<bool> = (0..m).map(|i| gl[i] == gu[i]).collect();
        let free_row: Vec<bool> = (0..m)
            .map(|i| !gl[i].is_finite() && !gu[i].is_finite())
            .collect();
        let lambda = &solution.lambda;
        let sigma_gl: Vec<f64> = (0..m)
            .map(|i| sigma((-lambda[i]).max(0.0), g[i] - gl[i], mu))
            .collect();
        let sigma_gu: Vec<f64> = (0..m)
            .map(|i| sigma(lambda[i].max(0.0), gu[i] - g[i], mu))
            .collect();

        let mut entries = Vec::with_capacity(hv.len() + jv.len() + n + m);
        let mut fixed_coupling = Vec::new();
        for k in 0..hv.len() {
            let (r, c) = (hr[k].max(hc[k]), hr[k].min(hc[k]));
            match (fixed[r], fixed[c]) {
                (false, false) => entries.push((r, c, hv[k])),
                (false, true) => fixed_coupling.push((r, c, hv[k])),
                (true, false) => fixed_coupling.push((c, r, hv[k])),
                (true, true) => {}
            }
        }
        for j in 0..n {
            let d = if fixed[j] {
                1.0
            } else {
                sigma_xl[j] + sigma_xu[j]
            };
            entries.push((j, j, d));
        }
        for k in 0..jv.len() {
            let (r, c) = (jr[k], jc[k]);
            if free_row[r] {
                continue;
            }
            if fixed[c] {
                fixed_coupling.push((n + r, c, jv[k]));
            } else {
                entries.push((n + r, c, jv[k]));
            }
        }
        for i in 0..m {
            let d = if free_row[i] {
                -1.0
            } else if equality[i] {
                0.0
            } else {
                let s = sigma_gl[i] + sigma_gu[i];
                if s > 0.0 { -1.0 / s } else { -1e30 }
            };
            entries.push((n + i, n + i, d));
        }

        let pairs: Vec<(usize, usize)> = entries.iter().map(|&(r, c, _)| (r, c)).collect();
        // One AMD analysis (the solver's `Cheapest` analyses two orders).
        let (backend, slot) =
            Multifrontal::new(n + m, &pairs, OrderingKind::Amd, Relaxation::default())
                .map(|(s, slot)| (Backend::Multifrontal(s), slot))
                .map_err(|e| SensitivityError::Factorisation(e.to_string()))?;
        let mut this = Self {
            n,
            m,
            fixed,
            free_row,
            equality,
            sigma_xl,
            sigma_xu,
            sigma_gl,
            sigma_gu,
            entries,
            fixed_coupling,
            backend,
            inertia: Inertia::default(),
            shift: 0.0,
        };
        this.factor(&slot)?;
        Ok(this)
    }

    /// Factorises `K + shift` for the smallest shift (0, then growing
    /// primal and dual shifts) that gives `n` positive and `m` negative
    /// pivots; the shift is only a preconditioner, refinement solves the
    /// unshifted system.
    fn factor(&mut self, slot: &[usize]) -> Result<(), SensitivityError> {
        let n = self.n;
        let mut last = String::new();
        for shift in [0.0f64, 1e-10, 1e-8, 1e-6, 1e-4] {
            let values = self.backend.values_mut();
            values.fill(0.0);
            for (&(r, c, v), &s) in self.entries.iter().zip(slot) {
                let reg = if r == c {
                    if r < n {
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
                Ok(inertia) if inertia.positive == n && inertia.negative == self.m => {
                    self.inertia = inertia;
                    self.shift = shift;
                    return Ok(());
                }
                Ok(inertia) => last = format!("inertia {inertia:?} (n = {n}, m = {})", self.m),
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

    /// `y = K v` with the unshifted matrix (fixed rows: identity).
    fn product(&self, v: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for &(r, c, a) in &self.entries {
            y[r] += a * v[c];
            if r != c {
                y[c] += a * v[r];
            }
        }
    }

    /// Solves `K w = rhs` in place, with up to five refinement steps on the
    /// unshifted matrix.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        let b = rhs.to_vec();
        self.solve_factored(rhs);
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
            self.solve_factored(&mut r);
            for (w, d) in rhs.iter_mut().zip(&r) {
                *w += d;
            }
        }
    }

    /// One solve with the factorisation.
    fn solve_factored(&mut self, v: &mut [f64]) {
        self.backend.solve_in_place(v);
    }

    /// The right-hand side of the system for the data derivative `d`
    /// (length `n + m`; the fixed variables' couplings moved to the right).
    pub fn rhs(&self, d: &DataDerivative) -> Vec<f64> {
        let (n, m) = (self.n, self.m);
        let mut rhs = vec![0.0; n + m];
        for j in 0..n {
            rhs[j] = if self.fixed[j] {
                d.x_lower[j]
            } else {
                -d.grad_lagrangian[j]
                    + bound_term(self.sigma_xl[j], d.x_lower[j])
                    + bound_term(self.sigma_xu[j], d.x_upper[j])
            };
        }
        for i in 0..m {
            rhs[n + i] = if self.free_row[i] {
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
        for j in 0..self.n {
            if self.fixed[j] {
                w[j] = d.x_lower[j];
            }
        }
        let lambda = w.split_off(self.n);
        (w, lambda)
    }

    /// The adjoint of the functional `phi(x)` with gradient `grad` (length
    /// `n`): `dphi(x*(p))/dp = (partial dphi/dp) + adjoint.apply(d)` for
    /// every data derivative `d`; one solve for all parameters.
    pub fn adjoint(&mut self, grad: &[f64]) -> Adjoint {
        let (n, m) = (self.n, self.m);
        let mut a = vec![0.0; n + m];
        for j in 0..n {
            if !self.fixed[j] {
                a[j] = grad[j];
            }
        }
        self.solve_in_place(&mut a);
        for j in 0..n {
            if self.fixed[j] {
                a[j] = 0.0;
            }
        }
        let mut out = Adjoint {
            grad_lagrangian: (0..n).map(|j| -a[j]).collect(),
            constraints: vec![0.0; m],
            x_lower: (0..n).map(|j| a[j] * self.sigma_xl[j]).collect(),
            x_upper: (0..n).map(|j| a[j] * self.sigma_xu[j]).collect(),
            g_lower: vec![0.0; m],
            g_upper: vec![0.0; m],
        };
        for i in 0..m {
            let ai = a[n + i];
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
            if self.fixed[j] {
                out.x_lower[j] = grad[j];
                out.x_upper[j] = 0.0;
            }
        }
        for &(r, c, v) in &self.fixed_coupling {
            out.x_lower[c] -= a[r] * v;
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
    use crate::{Dims, EvalError, Settings, solve};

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
}
