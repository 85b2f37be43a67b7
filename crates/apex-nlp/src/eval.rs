//! The solver's only door to the user's [`Nlp`]: fixed variables, scaling,
//! finiteness checks, call counts and timings (argmin's counted-problem
//! pattern).
//!
//! The iteration works on the *free* variables only (IPOPT's
//! `fixed_variable_treatment = make_parameter`): fixed variables keep their
//! value in a full-length buffer that is passed to the callbacks. All values
//! returned are scaled: `f~ = s_f f`, `g~_i = s_c,i g_i` (Waechter and
//! Biegler 2006, Sec. 3.8).

use std::time::Instant;

use rayon::prelude::*;

use crate::problem::{EvalError, Nlp};
use crate::solution::{CallStats, Statistics};

/// A callback failed or returned a non-finite value.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct EvalFailure(pub String);

impl From<EvalError> for EvalFailure {
    fn from(e: EvalError) -> Self {
        Self(e.0)
    }
}

/// Entries from which the passes over an evaluation's values (the
/// finiteness check, the Jacobian's row scaling) run on the pool's
/// threads: on the lap problems they are scattered or streaming passes on
/// the thread that drives the solve while the other core would wait. The
/// point mass's Jacobian on Mugello (66 000 entries) is above it.
const PARALLEL_ENTRIES: usize = 1 << 15;
/// Entries per task of those passes.
const CHUNK: usize = 1 << 14;

fn finite(what: &str, v: &[f64]) -> Result<(), EvalFailure> {
    let ok = if v.len() >= PARALLEL_ENTRIES {
        v.par_chunks(CHUNK).all(all_finite)
    } else {
        all_finite(v)
    };
    if ok {
        return Ok(());
    }
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(EvalFailure(format!("{what}[{i}] = {} is not finite", v[i]))),
    }
}

/// Whether every entry is finite (neither infinite nor NaN).
///
/// Why not `iter().all(is_finite)`: its early exit keeps the loop scalar,
/// and the check runs over every Jacobian and Hessian value of every
/// evaluation (on the lap problems about a million entries per
/// iteration, on the thread that drives the solve). An entry is not
/// finite exactly when its exponent bits are all ones; OR-ing that test
/// over a block vectorises, and the block bounds the work after a bad
/// entry.
fn all_finite(v: &[f64]) -> bool {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    v.chunks(1024).all(|block| {
        block.iter().fold(0u64, |bad, x| {
            bad | u64::from(x.to_bits() & EXPONENT == EXPONENT)
        }) == 0
    })
}

/// Counted, scaled access to the user's problem.
pub(crate) struct Evaluator<'a> {
    nlp: &'a dyn Nlp,
    /// Free variable `k` is full variable `free[k]`.
    pub free: Vec<usize>,
    x_full: Vec<f64>,
    /// Objective scaling `s_f`.
    pub obj_scale: f64,
    /// Constraint scaling `s_c,i`.
    pub con_scale: Vec<f64>,
    jac_rows: Vec<usize>,
    grad_full: Vec<f64>,
    /// Unscaled constraint values of the last [`Evaluator::constraints`] call.
    pub g_raw: Vec<f64>,
    lambda_buf: Vec<f64>,
    /// Callback counts and times.
    pub stats: Statistics,
}

impl<'a> Evaluator<'a> {
    pub fn new(
        nlp: &'a dyn Nlp,
        x_full: Vec<f64>,
        free: Vec<usize>,
        m: usize,
        jac_rows: Vec<usize>,
    ) -> Self {
        let n_full = x_full.len();
        Self {
            nlp,
            free,
            x_full,
            obj_scale: 1.0,
            con_scale: vec![1.0; m],
            jac_rows,
            grad_full: vec![0.0; n_full],
            g_raw: vec![0.0; m],
            lambda_buf: vec![0.0; m],
            stats: Statistics::default(),
        }
    }

    fn load(&mut self, x: &[f64]) {
        for (k, &j) in self.free.iter().enumerate() {
            self.x_full[j] = x[k];
        }
    }

    /// The full-length point for free values `x` (fixed variables included).
    pub fn full_point(&mut self, x: &[f64]) -> &[f64] {
        self.load(x);
        &self.x_full
    }

    /// Scaled objective `s_f f(x)`.
    pub fn objective(&mut self, x: &[f64]) -> Result<f64, EvalFailure> {
        self.load(x);
        let t = Instant::now();
        let r = self.nlp.objective(&self.x_full);
        self.stats.objective.record(t.elapsed());
        let f = r?;
        if !f.is_finite() {
            return Err(EvalFailure(format!("objective = {f} is not finite")));
        }
        Ok(self.obj_scale * f)
    }

    /// Scaled constraints `s_c g(x)` into `out`; the unscaled values stay in
    /// [`Evaluator::g_raw`].
    pub fn constraints(&mut self, x: &[f64], out: &mut [f64]) -> Result<(), EvalFailure> {
        if out.is_empty() {
            return Ok(());
        }
        self.load(x);
        let t = Instant::now();
        let r = self.nlp.constraints(&self.x_full, &mut self.g_raw);
        self.stats.constraints.record(t.elapsed());
        r?;
        finite("constraints", &self.g_raw)?;
        for ((o, g), s) in out.iter_mut().zip(&self.g_raw).zip(&self.con_scale) {
            *o = s * g;
        }
        Ok(())
    }

    /// Unscaled gradient on the full variable vector (for scaling and for the
    /// multipliers of fixed variables).
    pub fn gradient_full(&mut self, x: &[f64]) -> Result<&[f64], EvalFailure> {
        self.load(x);
        let t = Instant::now();
        let r = self.nlp.gradient(&self.x_full, &mut self.grad_full);
        self.stats.gradient.record(t.elapsed());
        r?;
        finite("gradient", &self.grad_full)?;
        Ok(&self.grad_full)
    }

    /// Scaled gradient with respect to the free variables.
    pub fn gradient(&mut self, x: &[f64], out: &mut [f64]) -> Result<(), EvalFailure> {
        self.gradient_full(x)?;
        for (o, &j) in out.iter_mut().zip(&self.free) {
            *o = self.obj_scale * self.grad_full[j];
        }
        Ok(())
    }

    /// Unscaled Jacobian values in structure order.
    pub fn jacobian_raw(&mut self, x: &[f64], out: &mut [f64]) -> Result<(), EvalFailure> {
        if out.is_empty() {
            return Ok(());
        }
        self.load(x);
        let t = Instant::now();
        let r = self.nlp.jacobian_values(&self.x_full, out);
        self.stats.jacobian.record(t.elapsed());
        r?;
        finite("jacobian_values", out)
    }

    /// Scaled Jacobian values `s_c,i dg_i/dx_j` in structure order.
    pub fn jacobian(&mut self, x: &[f64], out: &mut [f64]) -> Result<(), EvalFailure> {
        self.jacobian_raw(x, out)?;
        let scale = |vals: &mut [f64], rows: &[usize]| {
            for (v, &i) in vals.iter_mut().zip(rows) {
                *v *= self.con_scale[i];
            }
        };
        if out.len() >= PARALLEL_ENTRIES {
            out.par_chunks_mut(CHUNK)
                .zip(self.jac_rows.par_chunks(CHUNK))
                .for_each(|(vals, rows)| scale(vals, rows));
        } else {
            scale(out, &self.jac_rows);
        }
        Ok(())
    }

    /// Hessian of the scaled Lagrangian `obj_factor f~ + y^T g~` in structure order.
    pub fn hessian(
        &mut self,
        x: &[f64],
        obj_factor: f64,
        y: &[f64],
        out: &mut [f64],
    ) -> Result<(), EvalFailure> {
        if out.is_empty() {
            return Ok(());
        }
        self.load(x);
        for ((l, yi), s) in self.lambda_buf.iter_mut().zip(y).zip(&self.con_scale) {
            *l = yi * s;
        }
        let t = Instant::now();
        let r = self.nlp.hessian_values(
            &self.x_full,
            obj_factor * self.obj_scale,
            &self.lambda_buf,
            out,
        );
        self.stats.hessian.record(t.elapsed());
        r?;
        finite("hessian_values", out)
    }

    /// Adds the callback statistics into `into`.
    pub fn merge_stats(&self, into: &mut Statistics) {
        let add = |a: &mut CallStats, b: &CallStats| {
            a.count += b.count;
            a.time += b.time;
        };
        add(&mut into.objective, &self.stats.objective);
        add(&mut into.constraints, &self.stats.constraints);
        add(&mut into.gradient, &self.stats.gradient);
        add(&mut into.jacobian, &self.stats.jacobian);
        add(&mut into.hessian, &self.stats.hessian);
    }
}

#[cfg(test)]
mod finite_tests {
    use super::{all_finite, finite};

    #[test]
    fn non_finite_entries_are_found_anywhere() {
        let v: Vec<f64> = (0..3000).map(|i| (i as f64 - 1500.0) * 1e300).collect();
        assert!(all_finite(&v) && finite("v", &v).is_ok());
        assert!(all_finite(&[]) && all_finite(&[f64::MAX, f64::MIN_POSITIVE, -0.0, 5e-324]));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -f64::NAN] {
            for at in [0, 1023, 1024, 2999] {
                let mut w = v.clone();
                w[at] = bad;
                assert!(!all_finite(&w), "{bad} at {at}");
                let err = finite("v", &w).expect_err("not finite");
                assert!(err.0.contains(&format!("v[{at}]")), "{}", err.0);
            }
        }
        // long enough for the parallel check
        let mut long = vec![1.5; 3 * super::PARALLEL_ENTRIES];
        assert!(finite("long", &long).is_ok());
        for at in [0, super::PARALLEL_ENTRIES + 7, long.len() - 1] {
            long[at] = f64::NAN;
            let err = finite("long", &long).expect_err("not finite");
            assert!(err.0.contains(&format!("long[{at}]")), "{}", err.0);
            long[at] = 1.5;
        }
    }
}
