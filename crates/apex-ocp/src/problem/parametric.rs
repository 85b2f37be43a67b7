//! The lap NLP's data with another instance of its model, on the same mesh,
//! structure and scaling: what parametric sensitivities need.
//!
//! A car parameter changes the model (its outputs `y`, its bounds); the
//! NLP built around it stays the same. Keeping this problem's scales fixed
//! is a reparametrisation that leaves the optimal value alone, so the
//! derivatives of the perturbed data at the fixed primal-dual point are
//! the partial derivatives the envelope theorem and the sensitivity system
//! ([`apex_nlp::KktSensitivity`]) need, at the cost of one model pass over
//! the points instead of a new problem with its pattern and structure.

use super::{LapProblem, RowKind, with_scratch};
use crate::scheme::BlockKind;
use apex_model::{PathConstraint, RoadPoint, Variable, VehicleModel};
use apex_nlp::{Adjoint, DataDerivative, EvalError, Solution};
use rayon::prelude::*;

/// The bounds of the NLP (scaled by the problem's own scales).
#[derive(Clone, Debug, PartialEq)]
pub struct NlpBounds {
    /// Variable bounds.
    pub x_lower: Vec<f64>,
    /// See `x_lower`.
    pub x_upper: Vec<f64>,
    /// Constraint bounds.
    pub g_lower: Vec<f64>,
    /// See `g_lower`.
    pub g_upper: Vec<f64>,
}

/// `w b` into the sums of bound kind `kind`, for each weight `w` (finite
/// bounds, nonzero weights only).
#[inline(always)]
fn add_bound(sums: &mut [[f64; 4]; 2], kind: usize, w: [f64; 2], b: f64) {
    if b.is_finite() {
        for (s, w) in sums.iter_mut().zip(w) {
            if w != 0.0 {
                s[kind] += w * b;
            }
        }
    }
}

/// The NLP's data at one point with one model instance.
#[derive(Clone, Debug, PartialEq)]
pub struct NlpData {
    /// Lap-time part of the objective `T = t(L)` \[s\].
    pub lap_time: f64,
    /// The objective `J` \[s\].
    pub objective: f64,
    /// `grad f + J^T lambda` (scaled variables).
    pub grad_lagrangian: Vec<f64>,
    /// Constraint values.
    pub constraints: Vec<f64>,
    /// Bounds.
    pub bounds: NlpBounds,
}

impl NlpData {
    /// The central difference `(plus - minus) / (2 h)` of two evaluations,
    /// as the data derivative of [`apex_nlp::KktSensitivity`].
    pub fn central_difference(plus: &Self, minus: &Self, h: f64) -> DataDerivative {
        let d = |a: &[f64], b: &[f64]| -> Vec<f64> {
            a.iter()
                .zip(b)
                .map(|(p, m)| {
                    let v = (p - m) / (2.0 * h);
                    if v.is_finite() { v } else { 0.0 }
                })
                .collect()
        };
        DataDerivative {
            grad_lagrangian: d(&plus.grad_lagrangian, &minus.grad_lagrangian),
            constraints: d(&plus.constraints, &minus.constraints),
            x_lower: d(&plus.bounds.x_lower, &minus.bounds.x_lower),
            x_upper: d(&plus.bounds.x_upper, &minus.bounds.x_upper),
            g_lower: d(&plus.bounds.g_lower, &minus.bounds.g_lower),
            g_upper: d(&plus.bounds.g_upper, &minus.bounds.g_upper),
        }
    }
}

/// Two scalar functions of the model at the fixed primal-dual point whose
/// derivatives in a parameter are `dJ*/dp` (the Lagrangian, envelope
/// theorem) and `dT*/dp` (the lap time through the adjoint), so that every
/// parameter costs one model pass (the weights are built once).
pub struct Probe<'a> {
    problem: &'a LapProblem,
    x: Vec<f64>,
    /// Per point and output: weights of `y` in the Lagrangian.
    w_lagrangian: Vec<f64>,
    /// Per point and output: weights of `y` in the adjoint functional.
    w_adjoint: Vec<f64>,
    /// Per point: the adjoint's direction `-a_x` mapped to `z`.
    dz: Vec<f64>,
    /// Bound weights of the Lagrangian (finite bounds only).
    lagrangian_bounds: NlpBounds,
    /// Bound weights of the adjoint functional.
    adjoint_bounds: NlpBounds,
    /// The adjoint's weight on the penalty's gradient (`-a_x`).
    a_x: Vec<f64>,
    /// The bound sums with the problem's own model, for the models with
    /// its bounds ([`LapProblem::same_bounds`]).
    own_bound_sums: [f64; 2],
    /// The problem's own model's state bounds at each state block
    /// ([`LapProblem::state_block_bounds`]).
    own_states: Vec<f64>,
}

/// The values of the two functionals of a [`Probe`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbeValue {
    /// The Lagrangian `L(x*, y*; p)` (up to terms independent of `p`) \[s\].
    pub lagrangian: f64,
    /// `T(p) + a^T r(p)`: its derivative is `dT*/dp` \[s\].
    pub adjoint: f64,
}

impl LapProblem {
    /// The bounds of this NLP with `model` in place of its own (this
    /// problem's scales; `model` must have the same variables).
    pub fn bounds_with(&self, model: &dyn VehicleModel) -> NlpBounds {
        let d = self.d;
        let n = self.tables.n_vars;
        let mut b = NlpBounds {
            x_lower: vec![f64::NEG_INFINITY; n],
            x_upper: vec![f64::INFINITY; n],
            g_lower: Vec::with_capacity(self.rows.len()),
            g_upper: Vec::with_capacity(self.rows.len()),
        };
        let (mut lo, mut hi) = (vec![0.0; d.nx], vec![0.0; d.nx]);
        for bi in 0..self.tables.blocks.len() {
            let road = self.tables.blocks[bi].road;
            self.block_bounds(model, bi, &road, &mut lo, &mut hi, &mut |j, l, u| {
                b.x_lower[j] = l;
                b.x_upper[j] = u;
            });
        }
        let paths = model.path_constraints();
        for row in &self.rows {
            let (l, u) = match *row {
                RowKind::Defect { .. } | RowKind::Periodic { .. } => (0.0, 0.0),
                RowKind::Path { index, .. } => (
                    paths[index].lower / self.path_scale[index],
                    paths[index].upper / self.path_scale[index],
                ),
            };
            b.g_lower.push(l);
            b.g_upper.push(u);
        }
        b
    }

    /// `sum w b` over the finite bounds `b` of this NLP with `model`, for
    /// each of the two weights `w`: [`LapProblem::bounds_with`] and a dot
    /// product with each, in one pass without the bounds' arrays. The sums
    /// of the four kinds of bound are kept apart and added at the end, in
    /// the dot product's order; the defect and periodicity rows (bounds
    /// zero whatever the model) add nothing.
    fn bound_sums_with(&self, model: &dyn VehicleModel, weights: [&NlpBounds; 2]) -> [f64; 2] {
        let mut sums = [[0.0; 4]; 2];
        let d = self.d;
        let (mut lo, mut hi) = (vec![0.0; d.nx], vec![0.0; d.nx]);
        for bi in 0..self.tables.blocks.len() {
            let road = self.tables.blocks[bi].road;
            self.block_bounds(model, bi, &road, &mut lo, &mut hi, &mut |j, l, u| {
                let [a, b] = weights;
                add_bound(&mut sums, 0, [a.x_lower[j], b.x_lower[j]], l);
                add_bound(&mut sums, 1, [a.x_upper[j], b.x_upper[j]], u);
            });
        }
        let paths = model.path_constraints();
        for (r, row) in self.rows.iter().enumerate() {
            if let RowKind::Path { index, .. } = *row {
                let scale = self.path_scale[index];
                let [a, b] = weights;
                let (l, u) = (paths[index].lower / scale, paths[index].upper / scale);
                add_bound(&mut sums, 2, [a.g_lower[r], b.g_lower[r]], l);
                add_bound(&mut sums, 3, [a.g_upper[r], b.g_upper[r]], u);
            }
        }
        sums.map(|[xl, xu, gl, gu]| xl + xu + gl + gu)
    }

    /// Whether `model` gives this NLP the bounds `reference` gives it, bit
    /// for bit: the same variable and constraint bounds, initial and
    /// terminal conditions, and the same track-dependent state bounds at
    /// every state block (`reference_states`, its
    /// [`LapProblem::state_block_bounds`], computed once). Cheaper than the
    /// bounds themselves (no scaling, no weights): most parameters leave
    /// the bounds alone.
    fn same_bounds(
        &self,
        model: &dyn VehicleModel,
        reference: &dyn VehicleModel,
        reference_states: &[f64],
    ) -> bool {
        let bits = |l: f64, u: f64| (l.to_bits(), u.to_bits());
        let variables = |a: &[Variable], b: &[Variable]| {
            a.len() == b.len()
                && a.iter()
                    .zip(b)
                    .all(|(a, b)| bits(a.lower, a.upper) == bits(b.lower, b.upper))
        };
        let paths = |a: &[PathConstraint], b: &[PathConstraint]| {
            a.len() == b.len()
                && a.iter()
                    .zip(b)
                    .all(|(a, b)| bits(a.lower, a.upper) == bits(b.lower, b.upper))
        };
        let initial = |m: &dyn VehicleModel| -> Vec<(usize, u64)> {
            m.initial_conditions()
                .into_iter()
                .map(|(i, v)| (i, v.to_bits()))
                .collect()
        };
        let terminal = |m: &dyn VehicleModel| -> Vec<(usize, (u64, u64))> {
            m.terminal_bounds()
                .into_iter()
                .map(|(i, l, u)| (i, bits(l, u)))
                .collect()
        };
        if !(variables(model.states(), reference.states())
            && variables(model.controls(), reference.controls())
            && paths(model.path_constraints(), reference.path_constraints())
            && initial(model) == initial(reference)
            && terminal(model) == terminal(reference))
        {
            return false;
        }
        let nx = self.d.nx;
        let (mut lo, mut hi) = (vec![0.0; nx], vec![0.0; nx]);
        let mut reference = reference_states.chunks(2 * nx);
        self.tables.blocks.iter().all(|block| {
            if matches!(block.kind, BlockKind::NodeControls | BlockKind::MidControls) {
                return true;
            }
            let Some(r) = reference.next() else {
                return false;
            };
            Self::state_bounds_of(model, &block.road, &mut lo, &mut hi);
            let (lo_ref, hi_ref) = r.split_at(nx);
            (0..nx).all(|i| bits(lo[i], hi[i]) == bits(lo_ref[i], hi_ref[i]))
        })
    }

    /// The simple and track-dependent state bounds of `model` at `road`.
    fn state_bounds_of(model: &dyn VehicleModel, road: &RoadPoint, lo: &mut [f64], hi: &mut [f64]) {
        for (i, v) in model.states().iter().enumerate() {
            lo[i] = v.lower;
            hi[i] = v.upper;
        }
        model.state_bounds_at(road, lo, hi);
    }

    /// Per state block, the state bounds of `model` there (`n_x` lower,
    /// then `n_x` upper): what [`LapProblem::same_bounds`] compares with.
    fn state_block_bounds(&self, model: &dyn VehicleModel) -> Vec<f64> {
        let nx = self.d.nx;
        let mut out = Vec::new();
        let (mut lo, mut hi) = (vec![0.0; nx], vec![0.0; nx]);
        for block in &self.tables.blocks {
            if !matches!(block.kind, BlockKind::NodeControls | BlockKind::MidControls) {
                Self::state_bounds_of(model, &block.road, &mut lo, &mut hi);
                out.extend_from_slice(&lo);
                out.extend_from_slice(&hi);
            }
        }
        out
    }

    /// Calls `f(j, lower, upper)` with the bounds of the variables of
    /// block `bi` with track data `road`.
    fn block_bounds(
        &self,
        model: &dyn VehicleModel,
        bi: usize,
        road: &RoadPoint,
        lo: &mut [f64],
        hi: &mut [f64],
        f: &mut impl FnMut(usize, f64, f64),
    ) {
        let d = self.d;
        let block = &self.tables.blocks[bi];
        match block.kind {
            BlockKind::NodeStates | BlockKind::MidStates | BlockKind::EndStates => {
                Self::state_bounds_of(model, road, lo, hi);
                if block.kind == BlockKind::NodeStates && block.index == 0 {
                    for (i, value) in model.initial_conditions() {
                        lo[i] = value;
                        hi[i] = value;
                    }
                }
                if block.kind == BlockKind::EndStates {
                    for (i, l, h) in model.terminal_bounds() {
                        lo[i] = lo[i].max(l);
                        hi[i] = hi[i].min(h);
                    }
                }
                for vi in 0..d.nxv() {
                    let (si, j) = (d.slot_state(vi), block.offset + vi);
                    f(j, lo[si] / self.var_scale[j], hi[si] / self.var_scale[j]);
                }
            }
            BlockKind::NodeControls | BlockKind::MidControls => {
                for (ui, v) in model.controls().iter().enumerate() {
                    let j = block.offset + ui;
                    f(j, v.lower / self.var_scale[j], v.upper / self.var_scale[j]);
                }
            }
        }
    }

    /// Per penalty term, `k` with `model`'s control ranges.
    fn penalty_k_with(&self, model: &dyn VehicleModel) -> Vec<f64> {
        let controls = model.controls();
        self.penalty
            .iter()
            .enumerate()
            .map(|(t, term)| {
                let v = &controls[t % self.d.nu];
                let half_range = 0.5 * (v.upper - v.lower);
                let r = if half_range.is_finite() && half_range > 0.0 {
                    half_range
                } else {
                    v.scale
                };
                self.var_scale[term.vars[0]] / r
            })
            .collect()
    }

    /// The NLP's data at `x` with `model` in place of its own and the
    /// constraint multipliers `lambda` (one derivative pass).
    pub fn data_with(
        &self,
        model: &dyn VehicleModel,
        x: &[f64],
        lambda: &[f64],
    ) -> Result<NlpData, EvalError> {
        let d = self.d;
        let np = self.n_points();
        let nnz = self.jac_dense.len().max(1);
        let mut y = vec![0.0; np * d.ny];
        let mut jac = vec![0.0; np * nnz];
        let bad = y
            .par_chunks_mut(d.ny)
            .zip(jac.par_chunks_mut(nnz))
            .enumerate()
            .map(|(p, (yp, jp))| {
                with_scratch(d.nz + d.ny * d.nz, |buf| {
                    let (z, dense) = buf.split_at_mut(d.nz);
                    self.point_z(x, p, z);
                    model.eval_jacobian(z, &self.tables.points[p].road, yp, dense);
                    let ok = super::gather_finite(dense, &self.jac_dense, jp)
                        && yp.iter().all(|v| v.is_finite());
                    (!ok).then_some(p)
                })
            })
            .flatten()
            .min();
        if let Some(p) = bad {
            return Err(self.not_finite(p, "outputs or derivatives"));
        }
        let n = self.tables.n_vars;
        let mut grad = vec![0.0; n];
        self.grad_gather.apply(&jac, &mut grad);
        let ks = self.penalty_k_with(model);
        let mut penalty = 0.0;
        for (term, &k) in self.penalty.iter().zip(&ks) {
            let dep = term.departure(x);
            penalty += term.w * (k * dep).powi(2);
            let slope = 2.0 * term.w * k * k * dep;
            for (&v, a) in term.vars.iter().zip(super::DEPARTURE) {
                grad[v] += a * slope;
            }
        }
        let mut jv = vec![0.0; self.jac_rows.len()];
        self.jac_gather.apply(&jac, &mut jv);
        for ((&r, &c), &v) in self.jac_rows.iter().zip(&self.jac_cols).zip(&jv) {
            grad[c] += v * lambda[r];
        }
        let constraints = self.constraints_from(x, &y);
        let lap_time: f64 = y
            .chunks(d.ny)
            .zip(&self.gamma)
            .map(|(yp, g)| g * yp[d.time])
            .sum();
        Ok(NlpData {
            lap_time,
            objective: self.objective_from(&y) + penalty,
            grad_lagrangian: grad,
            constraints,
            bounds: self.bounds_with(model),
        })
    }

    /// The constraint values at `x` from the point outputs `y`.
    fn constraints_from(&self, x: &[f64], y: &[f64]) -> Vec<f64> {
        self.rows
            .iter()
            .map(|row| self.row_value(row, x, y))
            .collect()
    }

    /// The gradient of the lap time `T = t(L)` (without the running cost
    /// and the penalty) in the scaled variables at `x`.
    pub fn lap_time_gradient(&self, x: &[f64]) -> Result<Vec<f64>, EvalError> {
        let d = self.d;
        let mut grad = vec![0.0; self.tables.n_vars];
        let mut y = vec![0.0; d.ny];
        let mut dense = vec![0.0; d.ny * d.nz];
        let mut z = vec![0.0; d.nz];
        for p in 0..self.n_points() {
            self.point_z(x, p, &mut z);
            self.model
                .eval_jacobian(&z, &self.tables.points[p].road, &mut y, &mut dense);
            for c in 0..d.nz {
                let dt = dense[d.time * d.nz + c];
                if dt != 0.0 {
                    for &(v, a) in self.zterms(p, c) {
                        grad[v] += self.gamma[p] * dt * a;
                    }
                }
            }
        }
        if grad.iter().any(|g| !g.is_finite()) {
            return Err(EvalError("lap-time gradient not finite".into()));
        }
        Ok(grad)
    }

    /// Per point, the weights of `y` in `sum lambda_r g_r` (defect and
    /// path rows; `lambda` per constraint row).
    fn row_weights(&self, lambda: &[f64], w: &mut [f64]) {
        let d = self.d;
        for (p, wp) in w.chunks_mut(d.ny).enumerate() {
            for &(g, beta) in &self.point_defects[p] {
                let r0 = self.defect_row0[g];
                for vi in 0..d.nxv() {
                    let si = d.slot_state(vi);
                    wp[si] += beta * lambda[r0 + vi] / self.state_scale[si];
                }
            }
            if self.tables.points[p].path {
                let r0 = self.path_row0[p];
                for j in 0..d.nc {
                    wp[d.nx + j] += lambda[r0 + j] / self.path_scale[j];
                }
            }
        }
    }

    /// The bound weights of the Lagrangian: `z_l x_l - z_u x_u` for the
    /// variables (at a fixed variable `z_l - z_u` is its Lagrangian
    /// gradient `grad_l`), `-lambda b` for the rows with `b` the bound
    /// `lambda` presses on.
    fn lagrangian_bound_weights(&self, solution: &Solution, grad_l: &[f64]) -> NlpBounds {
        let own = self.bounds_with(self.model.as_ref());
        let n = self.tables.n_vars;
        let finite = |b: f64, w: f64| if b.is_finite() { w } else { 0.0 };
        let mut out = NlpBounds {
            x_lower: vec![0.0; n],
            x_upper: vec![0.0; n],
            g_lower: vec![0.0; self.rows.len()],
            g_upper: vec![0.0; self.rows.len()],
        };
        #[allow(clippy::needless_range_loop)] // five arrays indexed alike
        for j in 0..n {
            #[allow(clippy::float_cmp)]
            if own.x_lower[j] == own.x_upper[j] {
                out.x_lower[j] = grad_l[j];
            } else {
                out.x_lower[j] = finite(own.x_lower[j], solution.z_lower[j]);
                out.x_upper[j] = finite(own.x_upper[j], -solution.z_upper[j]);
            }
        }
        for (r, &l) in solution.lambda.iter().enumerate() {
            #[allow(clippy::float_cmp)]
            if own.g_lower[r] == own.g_upper[r] || l < 0.0 {
                out.g_lower[r] = finite(own.g_lower[r], -l);
            } else {
                out.g_upper[r] = finite(own.g_upper[r], -l);
            }
        }
        out
    }

    /// The probe of the converged `solution` with the adjoint `adjoint` of
    /// the lap time ([`apex_nlp::KktSensitivity::adjoint`] of
    /// [`LapProblem::lap_time_gradient`]).
    pub fn probe(&self, solution: &Solution, adjoint: &Adjoint) -> Result<Probe<'_>, EvalError> {
        let d = self.d;
        let np = self.n_points();
        let x = solution.x.clone();
        let own = self.data_with(self.model.as_ref(), &x, &solution.lambda)?;
        let mut w_lagrangian = vec![0.0; np * d.ny];
        self.row_weights(&solution.lambda, &mut w_lagrangian);
        let mut w_adjoint = vec![0.0; np * d.ny];
        self.row_weights(&adjoint.constraints, &mut w_adjoint);
        for p in 0..np {
            w_lagrangian[p * d.ny + d.time] += self.gamma[p];
            w_lagrangian[p * d.ny + d.cost_row()] += self.gamma[p];
            w_adjoint[p * d.ny + d.time] += self.gamma[p];
        }
        let mut dz = vec![0.0; np * d.nz];
        for (p, dzp) in dz.chunks_mut(d.nz).enumerate() {
            self.point_z(&adjoint.grad_lagrangian, p, dzp);
        }
        let finite_weights = |w: &[f64], b: &[f64]| -> Vec<f64> {
            w.iter()
                .zip(b)
                .map(|(&w, &b)| if b.is_finite() { w } else { 0.0 })
                .collect()
        };
        let adjoint_bounds = NlpBounds {
            x_lower: finite_weights(&adjoint.x_lower, &own.bounds.x_lower),
            x_upper: finite_weights(&adjoint.x_upper, &own.bounds.x_upper),
            g_lower: finite_weights(&adjoint.g_lower, &own.bounds.g_lower),
            g_upper: finite_weights(&adjoint.g_upper, &own.bounds.g_upper),
        };
        let lagrangian_bounds = self.lagrangian_bound_weights(solution, &own.grad_lagrangian);
        let own_bound_sums =
            self.bound_sums_with(self.model.as_ref(), [&lagrangian_bounds, &adjoint_bounds]);
        Ok(Probe {
            problem: self,
            lagrangian_bounds,
            x,
            w_lagrangian,
            w_adjoint,
            dz,
            adjoint_bounds,
            a_x: adjoint.grad_lagrangian.clone(),
            own_bound_sums,
            own_states: self.state_block_bounds(self.model.as_ref()),
        })
    }
}

impl Probe<'_> {
    /// Both functionals with `model` (one derivative pass over the points).
    pub fn evaluate(&self, model: &dyn VehicleModel) -> Result<ProbeValue, EvalError> {
        self.evaluate_all(&[model])
            .pop()
            .expect("one model, one value")
    }

    /// Both functionals with each of `models`, in one pass over the points
    /// (each point's `z` and weights read once for all the models, one
    /// parallel pass instead of one per model); the same values as
    /// [`Probe::evaluate`] of each.
    pub fn evaluate_all(&self, models: &[&dyn VehicleModel]) -> Vec<Result<ProbeValue, EvalError>> {
        let pr = self.problem;
        let d = pr.d;
        let k = models.len();
        // per point and model: (lagrangian, adjoint, directional), `None`
        // where not finite
        let mut per_point: Vec<Option<[f64; 3]>> = vec![None; pr.n_points() * k];
        if k > 0 {
            per_point
                .par_chunks_mut(k)
                .enumerate()
                .for_each(|(p, out)| {
                    with_scratch(d.nz + 2 * d.ny, |buf| {
                        let (z, rest) = buf.split_at_mut(d.nz);
                        let (y, dy) = rest.split_at_mut(d.ny);
                        pr.point_z(&self.x, p, z);
                        let road = &pr.tables.points[p].road;
                        let wl = &self.w_lagrangian[p * d.ny..(p + 1) * d.ny];
                        let wa = &self.w_adjoint[p * d.ny..(p + 1) * d.ny];
                        let dz = &self.dz[p * d.nz..(p + 1) * d.nz];
                        for (model, out) in models.iter().zip(out) {
                            model.eval_directional(z, road, dz, y, dy);
                            let lagrangian: f64 = wl.iter().zip(y.iter()).map(|(w, v)| w * v).sum();
                            let adjoint: f64 = wa.iter().zip(y.iter()).map(|(w, v)| w * v).sum();
                            let directional: f64 =
                                wl.iter().zip(dy.iter()).map(|(w, v)| w * v).sum();
                            let v = [lagrangian, adjoint, directional];
                            *out = v.iter().all(|v| v.is_finite()).then_some(v);
                        }
                    })
                });
        }
        models
            .par_iter()
            .enumerate()
            .map(|(i, &model)| {
                let mut sums = [0.0; 3];
                for (p, v) in per_point.iter().skip(i).step_by(k).enumerate() {
                    let v = v.ok_or_else(|| pr.not_finite(p, "outputs or derivatives"))?;
                    for (s, v) in sums.iter_mut().zip(v) {
                        *s += v;
                    }
                }
                Ok(self.finish(model, sums))
            })
            .collect()
    }

    /// The functionals from the sums over the points: the penalty's share
    /// (its value in `L`, its slope along `-a_x` in the adjoint's
    /// directional term) and the bounds' added.
    fn finish(&self, model: &dyn VehicleModel, sums: [f64; 3]) -> ProbeValue {
        let pr = self.problem;
        let ks = pr.penalty_k_with(model);
        let (mut penalty, mut penalty_dir) = (0.0, 0.0);
        for (term, &k) in pr.penalty.iter().zip(&ks) {
            let dep = term.departure(&self.x);
            penalty += term.w * (k * dep).powi(2);
            penalty_dir += 2.0 * term.w * k * k * dep * term.departure(&self.a_x);
        }
        let [bound_l, bound_a] = if pr.same_bounds(model, pr.model.as_ref(), &self.own_states) {
            self.own_bound_sums
        } else {
            pr.bound_sums_with(model, [&self.lagrangian_bounds, &self.adjoint_bounds])
        };
        ProbeValue {
            lagrangian: sums[0] + penalty + bound_l,
            adjoint: sums[1] + sums[2] + penalty_dir + bound_a,
        }
    }

    /// Per state block, the derivatives `(dJ/dw, dT/dw)` of the optimum in
    /// the track's width on the left and on the right at that block only
    /// (s per metre of width): `(s, [dJ/dw_left, dT/dw_left, dJ/dw_right,
    /// dT/dw_right])`. The widths enter through the state bounds.
    pub fn width_prices(&self) -> Vec<(f64, [f64; 4])> {
        let pr = self.problem;
        let model = pr.model.as_ref();
        let d = pr.d;
        let h = 1e-3;
        let (mut lo, mut hi) = (vec![0.0; d.nx], vec![0.0; d.nx]);
        let mut out = Vec::new();
        for (bi, block) in pr.tables.blocks.iter().enumerate() {
            if !matches!(block.kind, BlockKind::NodeStates | BlockKind::MidStates) {
                continue;
            }
            let s = match block.kind {
                BlockKind::NodeStates => pr.mesh.s(block.index),
                _ => pr.mesh.s(block.index) + 0.5 * pr.mesh.step(block.index),
            };
            let mut prices = [0.0; 4];
            for side in 0..2 {
                let mut bounds_at = |delta: f64| -> Vec<(f64, f64)> {
                    let mut road = block.road;
                    if side == 0 {
                        road.w_left += delta;
                    } else {
                        road.w_right += delta;
                    }
                    let mut bounds = Vec::with_capacity(d.nxv());
                    pr.block_bounds(model, bi, &road, &mut lo, &mut hi, &mut |_, l, u| {
                        bounds.push((l, u));
                    });
                    bounds
                };
                let (plus, minus) = (bounds_at(h), bounds_at(-h));
                let (mut dj, mut dt) = (0.0, 0.0);
                for (vi, ((pl, pu), (ml, mu))) in plus.into_iter().zip(minus).enumerate() {
                    let j = block.offset + vi;
                    if pl.is_finite() && ml.is_finite() {
                        let db = (pl - ml) / (2.0 * h);
                        dj += self.lagrangian_bounds.x_lower[j] * db;
                        dt += self.adjoint_bounds.x_lower[j] * db;
                    }
                    if pu.is_finite() && mu.is_finite() {
                        let db = (pu - mu) / (2.0 * h);
                        dj += self.lagrangian_bounds.x_upper[j] * db;
                        dt += self.adjoint_bounds.x_upper[j] * db;
                    }
                }
                prices[2 * side] = dj;
                prices[2 * side + 1] = dt;
            }
            out.push((s, prices));
        }
        out
    }
}
