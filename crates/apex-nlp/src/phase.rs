//! One run of the interior-point loop, for the original problem or for the
//! feasibility restoration problem (the same code; the phases differ in
//! their [`Layout`], their objective and their termination tests).
//!
//! The loop reads like Algorithm A of Waechter and Biegler (2006):
//!
//! ```text
//! loop {
//!     residuals and optimality error E_0            (eq. (5))
//!     report, termination tests                     (Sec. 3.2 / 3.3)
//!     barrier update                                (eq. (7) or adaptive)
//!     search direction with inertia correction      (eqs. (11)-(13), Sec. 3.1)
//!     filter line search with second-order corr.    (Sec. 2.3, 2.4)
//!     accept: multiplier safeguard, bound relaxation (eq. (16), Sec. 3.5)
//! }
//! ```
//!
//! Function values are evaluated at trial points (`f`, `g`), derivatives only
//! at accepted points (gradient, Jacobian, Hessian: once per iteration).

use std::time::Instant;

use crate::Settings;
use crate::eval::{EvalFailure, Evaluator};
use crate::filter::Filter;
use crate::kkt::Kkt;
use crate::kkt::inertia::{PerturbParams, Perturbation};
use crate::kkt::pd::{PdSystem, Refinement};
use crate::layout::{Iterate, Layout, amax, asum};
use crate::observe::{Control, IterRecord, Observer};
use crate::restoration::Resto;
use crate::setup::{RowKind, Setup};
use crate::solution::Statistics;
use crate::{barrier, linesearch, restoration, step};

/// `kappa_d`: weight of the linear damping term for one-sided bounds (Sec. 3.7).
pub(crate) const KAPPA_D: f64 = 1e-5;
/// Largest multiplier norm used in the `s_d`, `s_c` scaling of eq. (5).
const S_MAX: f64 = 100.0;

/// Everything shared by the phases of one solve.
pub(crate) struct Context<'a> {
    pub s: &'a Settings,
    pub setup: &'a Setup,
    pub ev: Evaluator<'a>,
    pub kkt: Kkt,
    /// Linear-algebra statistics (callback statistics live in `ev`).
    pub la: Statistics,
    pub observer: &'a mut dyn Observer,
    pub start: Instant,
    /// Iterations so far (all phases).
    pub iter: u32,
    pub resto_iters: u32,
    pub refine: Refinement,
    pub perturb_params: PerturbParams,
}

impl Context<'_> {
    pub fn elapsed_exceeded(&self) -> bool {
        match self.s.max_wall_time {
            Some(t) => self.start.elapsed().as_secs_f64() > t,
            None => false,
        }
    }
}

/// Function values and derivatives at a point.
#[derive(Clone, Debug)]
pub(crate) struct Point {
    /// Scaled phase objective on `x` (user `f~`, or the proximity term).
    pub f: f64,
    /// Scaled user constraints `g~(x)`.
    pub c: Vec<f64>,
    /// Gradient of `f` with respect to the free variables.
    pub grad: Vec<f64>,
    /// Scaled Jacobian values (structure order).
    pub jac: Vec<f64>,
    /// Hessian values of the phase Lagrangian (structure order).
    pub hess: Vec<f64>,
}

impl Point {
    pub fn new(n: usize, m: usize, nnz_j: usize, nnz_h: usize) -> Self {
        Self {
            f: 0.0,
            c: vec![0.0; m],
            grad: vec![0.0; n],
            jac: vec![0.0; nnz_j],
            hess: vec![0.0; nnz_h],
        }
    }
}

/// Which problem a phase solves.
pub(crate) enum PhaseKind {
    Original,
    Restoration(Box<Resto>),
}

/// How a phase ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum End {
    Converged,
    Acceptable,
    IterationLimit,
    TimeLimit,
    UserStop,
    NumericalError,
    LocallyInfeasible,
    RestorationFailed,
    EvaluationError,
    /// Restoration only: a point acceptable to the original filter was found.
    Returned,
}

/// Residual norms at the current iterate.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Residuals {
    /// `||c||_inf` (scaled).
    pub inf_pr: f64,
    /// `||c||_1`: the filter's `theta`.
    pub theta: f64,
    /// `||grad L||_inf` (scaled, undamped).
    pub inf_du: f64,
    /// `max |s z|`.
    pub compl: f64,
    /// Average complementarity `s^T z / (#bounds)`.
    pub avg_compl: f64,
    /// Smallest complementarity product.
    pub min_compl: f64,
    pub s_d: f64,
    pub s_c: f64,
    /// `E_0`.
    pub e0: f64,
}

/// Step quantities for the iteration record.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct StepInfo {
    pub d_norm: f64,
    pub delta_w: f64,
    pub alpha_pr: f64,
    pub alpha_du: f64,
    pub ls_trials: u32,
    pub f_type: bool,
    pub soc: bool,
}

/// The state of one phase.
pub(crate) struct Phase {
    pub kind: PhaseKind,
    pub lay: Layout,
    pub it: Iterate,
    pub cur: Point,
    pub trial_pt: Point,
    pub trial: Iterate,
    pub dir: Iterate,
    pub dir_soc: Iterate,
    pub rhs: Iterate,
    /// Constraint residual `c(w)` at the current and the trial point.
    pub rc: Vec<f64>,
    pub rc_trial: Vec<f64>,
    /// Extra diagonal of the Hessian on `x` (restoration proximity term).
    pub hess_diag: Vec<f64>,
    pub grad_lag: Vec<f64>,
    pub s_lo: Vec<f64>,
    pub s_up: Vec<f64>,
    pub mu: f64,
    pub tau: f64,
    pub filter: Filter,
    pub pd: PdSystem,
    pub perturb: Perturbation,
    pub mu_ctl: barrier::MuControl,
    /// Set by the line search after two tiny steps: forces a `mu` decrease.
    pub tiny_step: bool,
    /// Watchdog, soft restoration and filter-reset state of the line search.
    pub ls: crate::linesearch::LsState,
    /// Unscaled objective for reports (NaN if unknown).
    pub report_objective: f64,
    /// The barrier function at the last trial point evaluated.
    pub barrier_memo: BarrierMemo,
}

/// The barrier function's value at the last trial point evaluated, with a
/// bitwise copy of everything it depends on (`w`, `f`, `mu`, the bounds).
/// The line search's reference value at the point just accepted is that
/// trial's value; reading it here spares one of the two barrier
/// evaluations per iteration, whose logarithms are the cost (about 2 % of
/// the driving thread's time in a point-mass lap solve, `perf` at
/// a0f93d0). A lookup that finds anything changed (a new `mu`, a relaxed
/// bound, a restored point) recomputes, so the value read is always the
/// one [`Phase::barrier_value`] would return.
#[derive(Clone, Debug, Default)]
pub(crate) struct BarrierMemo {
    w: Vec<f64>,
    lo_val: Vec<f64>,
    up_val: Vec<f64>,
    f: u64,
    mu: u64,
    phi: Option<f64>,
}

impl BarrierMemo {
    fn with_capacity(lay: &Layout) -> Self {
        Self {
            w: Vec::with_capacity(lay.nw()),
            lo_val: Vec::with_capacity(lay.lo_val.len()),
            up_val: Vec::with_capacity(lay.up_val.len()),
            ..Self::default()
        }
    }

    /// Records `phi = barrier_value(lay, w, f, mu)`.
    pub fn store(&mut self, lay: &Layout, w: &[f64], f: f64, mu: f64, phi: f64) {
        for (dst, src) in [
            (&mut self.w, w),
            (&mut self.lo_val, &lay.lo_val[..]),
            (&mut self.up_val, &lay.up_val[..]),
        ] {
            dst.clear();
            dst.extend_from_slice(src);
        }
        self.f = f.to_bits();
        self.mu = mu.to_bits();
        self.phi = Some(phi);
    }

    /// `barrier_value(lay, w, f, mu)`, from the record if its inputs are
    /// the same bit for bit.
    pub fn barrier_value(&self, lay: &Layout, w: &[f64], f: f64, mu: f64) -> f64 {
        // (without an early exit the comparison vectorises: several times
        // faster on the usual hit)
        let same = |a: &[f64], b: &[f64]| {
            a.len() == b.len()
                && a.iter()
                    .zip(b)
                    .fold(0, |d, (x, y)| d | (x.to_bits() ^ y.to_bits()))
                    == 0
        };
        match self.phi {
            Some(phi)
                if self.f == f.to_bits()
                    && self.mu == mu.to_bits()
                    && same(&self.w, w)
                    && same(&self.lo_val, &lay.lo_val)
                    && same(&self.up_val, &lay.up_val) =>
            {
                phi
            }
            _ => Phase::barrier_value(lay, w, f, mu),
        }
    }
}

impl Phase {
    /// Allocates a phase for layout `lay` (all buffers sized once here).
    pub fn new(kind: PhaseKind, lay: Layout, ctx: &Context<'_>, mu: f64) -> Self {
        let (n, m) = (lay.n, lay.m);
        let nj = ctx.setup.jac_rows.len();
        let nh = ctx.setup.hess_rows.len();
        let it = Iterate::zeros(&lay);
        let s = ctx.s;
        let adaptive =
            matches!(kind, PhaseKind::Original) && s.mu_strategy == crate::MuStrategy::Adaptive;
        Self {
            kind,
            cur: Point::new(n, m, nj, nh),
            trial_pt: Point::new(n, m, nj, nh),
            trial: it.clone(),
            dir: it.clone(),
            dir_soc: it.clone(),
            rhs: it.clone(),
            it,
            rc: vec![0.0; m],
            rc_trial: vec![0.0; m],
            hess_diag: vec![0.0; n],
            grad_lag: vec![0.0; lay.nw()],
            s_lo: vec![0.0; lay.lo_idx.len()],
            s_up: vec![0.0; lay.up_idx.len()],
            mu,
            tau: s.mu_tau_min.max(1.0 - mu),
            filter: Filter::new(0.0),
            pd: PdSystem::new(&lay, ctx.s.reg_static_jacobian),
            perturb: Perturbation::new(ctx.perturb_params),
            mu_ctl: barrier::MuControl::new(adaptive),
            tiny_step: false,
            ls: crate::linesearch::LsState::default(),
            report_objective: f64::NAN,
            barrier_memo: BarrierMemo::with_capacity(&lay),
            lay,
        }
    }

    pub fn is_restoration(&self) -> bool {
        matches!(self.kind, PhaseKind::Restoration(_))
    }

    /// Residuals at the current iterate (also fills `rc`, `grad_lag`, slacks).
    pub fn residuals(&mut self, kkt: &Kkt) -> Residuals {
        let lay = &self.lay;
        let it = &self.it;
        let n = lay.n;
        // The dual residual (with its `J^T y`) and the primal residual with
        // the slacks and complementarity read the iterate and write disjoint
        // vectors: on large problems they run on the two cores, each with
        // the arithmetic of the sequential pass.
        let (grad_lag, cur) = (&mut self.grad_lag, &self.cur);
        let mut dual = move || {
            grad_lag[..n].copy_from_slice(&cur.grad);
            kkt.jac_t_mv(&cur.jac, &it.y, &mut grad_lag[..n]);
            for k in 0..lay.na {
                grad_lag[n + k] = lay.aux_cost[k] + lay.aux_sign[k] * it.y[lay.aux_row[k]];
            }
            for (k, &j) in lay.lo_idx.iter().enumerate() {
                grad_lag[j] -= it.zl[k];
            }
            for (k, &j) in lay.up_idx.iter().enumerate() {
                grad_lag[j] += it.zu[k];
            }
            amax(grad_lag)
        };
        let (rc, s_lo, s_up) = (&mut self.rc, &mut self.s_lo, &mut self.s_up);
        let mut primal = move || {
            lay.residual(&cur.c, &it.w, rc);
            lay.slack_lo(&it.w, s_lo);
            lay.slack_up(&it.w, s_up);
            let mut compl: f64 = 0.0;
            let mut min_compl = f64::INFINITY;
            let mut sum_compl = 0.0;
            for (s, z) in s_lo.iter().zip(&it.zl).chain(s_up.iter().zip(&it.zu)) {
                let p = s * z;
                compl = compl.max(p.abs());
                min_compl = min_compl.min(p);
                sum_compl += p;
            }
            (compl, min_compl, sum_compl, amax(rc), asum(rc))
        };
        let (inf_du, (compl, min_compl, sum_compl, inf_pr, theta)) = if kkt.products_in_parallel() {
            rayon::join(dual, primal)
        } else {
            (dual(), primal())
        };
        let nb = it.zl.len() + it.zu.len();
        let sum_z = asum(&it.zl) + asum(&it.zu);
        let n_mult = nb + it.y.len();
        let s_d = if n_mult == 0 {
            1.0
        } else {
            S_MAX.max((sum_z + asum(&it.y)) / n_mult as f64) / S_MAX
        };
        let s_c = if nb == 0 {
            1.0
        } else {
            S_MAX.max(sum_z / nb as f64) / S_MAX
        };
        let e0 = (inf_du / s_d).max(inf_pr).max(compl / s_c);
        Residuals {
            inf_pr,
            theta,
            inf_du,
            compl,
            avg_compl: if nb == 0 { 0.0 } else { sum_compl / nb as f64 },
            min_compl: if nb == 0 { 0.0 } else { min_compl },
            s_d,
            s_c,
            e0,
        }
    }

    /// `E_mu` for barrier parameter `mu` (uses the slacks of the last
    /// [`Phase::residuals`] call).
    pub fn e_mu(&self, r: &Residuals, mu: f64) -> f64 {
        let (du, pr, co) = self.e_mu_parts(r, mu);
        du.max(pr).max(co)
    }

    /// The three terms of [`Phase::e_mu`] (dual, primal, complementarity).
    pub fn e_mu_parts(&self, r: &Residuals, mu: f64) -> (f64, f64, f64) {
        let worst = |s: &[f64], z: &[f64]| {
            s.iter()
                .zip(z)
                .fold(0.0_f64, |c, (s, z)| c.max((s * z - mu).abs()))
        };
        let (lo, up) = crate::layout::join_if(
            self.lay.split_bounds(),
            || worst(&self.s_lo, &self.it.zl),
            || worst(&self.s_up, &self.it.zu),
        );
        (r.inf_du / r.s_d, r.inf_pr, lo.max(up) / r.s_c)
    }

    /// Barrier function `phi_mu(w)` with the linear damping term (Sec. 3.7).
    pub fn barrier_value(lay: &Layout, w: &[f64], f: f64, mu: f64) -> f64 {
        let mut phi = f;
        for k in 0..lay.na {
            phi += lay.aux_cost[k] * w[lay.n + k];
        }
        // `None`: a bound is violated
        let part = |lo: std::ops::Range<usize>, up: std::ops::Range<usize>| {
            let mut logs = LogSum::default();
            let mut damp = 0.0;
            for k in lo {
                let s = w[lay.lo_idx[k]] - lay.lo_val[k];
                if s <= 0.0 {
                    return None;
                }
                logs.add(s);
                if lay.lo_only[k] {
                    damp += s;
                }
            }
            for k in up {
                let s = lay.up_val[k] - w[lay.up_idx[k]];
                if s <= 0.0 {
                    return None;
                }
                logs.add(s);
                if lay.up_only[k] {
                    damp += s;
                }
            }
            Some((logs.total(), damp))
        };
        match lay.bound_halves(part) {
            (Some((l1, d1)), Some((l2, d2))) => phi - mu * (l1 + l2) + KAPPA_D * mu * (d1 + d2),
            _ => f64::INFINITY,
        }
    }

    /// Directional derivative of the barrier function along `dw`.
    pub fn barrier_slope(&self, dw: &[f64]) -> f64 {
        let lay = &self.lay;
        let n = lay.n;
        let mu = self.mu;
        let grad = &self.cur.grad;
        let (a, b) = crate::layout::halves(n, |r| {
            let mut g = 0.0;
            for j in r {
                g += grad[j] * dw[j];
            }
            g
        });
        let mut g = a + b;
        for k in 0..lay.na {
            g += lay.aux_cost[k] * dw[n + k];
        }
        let (s_lo, s_up) = (&self.s_lo, &self.s_up);
        let (g1, g2) = lay.bound_halves(|lo, up| {
            let mut g = 0.0;
            for k in lo {
                let j = lay.lo_idx[k];
                g -= mu * dw[j] / s_lo[k];
                if lay.lo_only[k] {
                    g += KAPPA_D * mu * dw[j];
                }
            }
            for k in up {
                let j = lay.up_idx[k];
                g += mu * dw[j] / s_up[k];
                if lay.up_only[k] {
                    g -= KAPPA_D * mu * dw[j];
                }
            }
            g
        });
        g + (g1 + g2)
    }

    /// Phase objective on `x` (the user objective or the restoration
    /// proximity term).
    pub fn objective(&self, ev: &mut Evaluator<'_>, x: &[f64]) -> Result<f64, EvalFailure> {
        match &self.kind {
            PhaseKind::Original => ev.objective(x),
            PhaseKind::Restoration(r) => Ok(r.proximity(x)),
        }
    }

    /// Gradient, Jacobian and Hessian at (`trial.w`, `trial.y`) into `trial_pt`.
    pub fn eval_derivatives_trial(&mut self, ev: &mut Evaluator<'_>) -> Result<(), EvalFailure> {
        let n = self.lay.n;
        let x = &self.trial.w[..n];
        match &self.kind {
            PhaseKind::Original => {
                ev.gradient(x, &mut self.trial_pt.grad)?;
                ev.jacobian(x, &mut self.trial_pt.jac)?;
                ev.hessian(x, 1.0, &self.trial.y, &mut self.trial_pt.hess)?;
            }
            PhaseKind::Restoration(r) => {
                r.proximity_gradient(x, &mut self.trial_pt.grad);
                ev.jacobian(x, &mut self.trial_pt.jac)?;
                ev.hessian(x, 0.0, &self.trial.y, &mut self.trial_pt.hess)?;
            }
        }
        Ok(())
    }

    /// Evaluates everything at the current iterate (start of a phase).
    pub fn eval_all_current(&mut self, ev: &mut Evaluator<'_>) -> Result<(), EvalFailure> {
        self.trial.copy_from(&self.it);
        let n = self.lay.n;
        self.trial_pt.f = self.objective(ev, &self.trial.w[..n])?;
        ev.constraints(&self.trial.w[..n], &mut self.trial_pt.c)?;
        self.eval_derivatives_trial(ev)?;
        std::mem::swap(&mut self.cur, &mut self.trial_pt);
        Ok(())
    }

    /// Multiplier safeguard of eq. (16): `z_i` into `[mu/(k s_i), k mu/s_i]`.
    pub fn reset_multipliers(&mut self, kappa_sigma: f64) {
        let mu = self.mu;
        let clamp = |zs: &mut [f64], slacks: &[f64]| {
            for (z, s) in zs.iter_mut().zip(slacks) {
                *z = z.min(kappa_sigma * mu / s).max(mu / (kappa_sigma * s));
            }
        };
        let (lay, w) = (&self.lay, &self.it.w);
        let (zl, zu) = (&mut self.it.zl, &mut self.it.zu);
        let (s_lo, s_up) = (&mut self.s_lo, &mut self.s_up);
        crate::layout::join_if(
            lay.split_bounds(),
            || {
                lay.slack_lo(w, s_lo);
                clamp(zl, s_lo);
            },
            || {
                lay.slack_up(w, s_up);
                clamp(zu, s_up);
            },
        );
    }

    /// Bound relaxation of Sec. 3.5: a slack below `eps mu` moves its bound
    /// by `eps^(3/4) max(1, |bound|)` so that the iterate stays interior.
    pub fn relax_tiny_slacks(&mut self) {
        let eps = f64::EPSILON;
        let tiny = eps * self.mu;
        let shift = eps.powf(0.75);
        let parallel = self.lay.split_bounds();
        let w = &self.it.w;
        let Layout {
            lo_idx,
            lo_val,
            up_idx,
            up_val,
            ..
        } = &mut self.lay;
        crate::layout::join_if(
            parallel,
            || {
                for (b, &j) in lo_val.iter_mut().zip(lo_idx.iter()) {
                    if w[j] - *b < tiny {
                        *b -= shift * b.abs().max(1.0);
                    }
                }
            },
            || {
                for (b, &j) in up_val.iter_mut().zip(up_idx.iter()) {
                    if *b - w[j] < tiny {
                        *b += shift * b.abs().max(1.0);
                    }
                }
            },
        );
    }
}

/// Unscaled constraint violation of the user problem at scaled values `c`.
pub(crate) fn unscaled_violation(setup: &Setup, con_scale: &[f64], c: &[f64]) -> f64 {
    let mut v: f64 = 0.0;
    for i in 0..setup.m {
        let g = c[i] / con_scale[i];
        let d = match setup.row_kind[i] {
            RowKind::Free => 0.0,
            RowKind::Equality => (g - setup.g_l[i]).abs(),
            RowKind::Inequality => (setup.g_l[i] - g).max(g - setup.g_u[i]).max(0.0),
        };
        v = v.max(d);
    }
    v
}

/// Runs the interior-point loop of one phase until it ends.
pub(crate) fn run(ctx: &mut Context<'_>, ph: &mut Phase) -> End {
    let s = ctx.s;
    let mut acceptable_count = 0u32;
    let mut step_info = StepInfo::default();
    let resto = ph.is_restoration();
    loop {
        // ------------------------------------------------ residuals and report
        let res = ph.residuals(&ctx.kkt);
        if !resto {
            ph.report_objective = ph.cur.f / ctx.ev.obj_scale;
        }
        let inf_pr_unscaled = unscaled_violation(ctx.setup, &ctx.ev.con_scale, &ph.cur.c);
        let rec = IterRecord {
            iter: ctx.iter,
            objective: ph.report_objective,
            inf_pr: inf_pr_unscaled,
            inf_du: res.inf_du,
            mu: ph.mu,
            d_norm: step_info.d_norm,
            delta_w: step_info.delta_w,
            alpha_pr: step_info.alpha_pr,
            alpha_du: step_info.alpha_du,
            ls_trials: step_info.ls_trials,
            restoration: resto,
            f_type: step_info.f_type,
            soc: step_info.soc,
        };
        let n = ph.lay.n;
        let x_full = ctx.ev.full_point(&ph.it.w[..n]);
        if ctx.observer.on_iter(&rec, x_full) == Control::Stop {
            return End::UserStop;
        }

        // ------------------------------------------------ termination
        let mut acceptable_now = false;
        if !resto {
            let obj = ctx.ev.obj_scale;
            let dual_unscaled = res.inf_du / obj;
            let compl_unscaled = res.compl / obj;
            if res.e0 <= s.tol
                && inf_pr_unscaled <= s.tol_constr_viol
                && dual_unscaled <= s.tol_dual_inf
                && compl_unscaled <= s.tol_compl_inf
            {
                return End::Converged;
            }
            acceptable_now = res.e0 <= s.tol_acceptable
                && inf_pr_unscaled <= s.tol_acceptable_constr_viol
                && dual_unscaled <= s.tol_acceptable_dual_inf
                && compl_unscaled <= s.tol_acceptable_compl_inf;
            if s.tol_acceptable_iter > 0 && acceptable_now {
                acceptable_count += 1;
                if acceptable_count >= s.tol_acceptable_iter {
                    return End::Acceptable;
                }
            } else {
                acceptable_count = 0;
            }
        } else if let Some(end) = restoration::converged(ctx, ph, &res, &mut acceptable_count) {
            return end;
        }
        if ctx.iter >= s.max_iter {
            return End::IterationLimit;
        }
        if ctx.elapsed_exceeded() {
            return End::TimeLimit;
        }

        // ------------------------------------------------ barrier parameter
        if let Err(end) = barrier::update(ctx, ph, &res) {
            return end;
        }

        // ------------------------------------------------ search direction
        let ok = step::direction(ctx, ph);
        match linesearch::line_search(ctx, ph, ok) {
            linesearch::LineSearch::Accepted(info) => {
                step_info = info;
            }
            linesearch::LineSearch::Failed => {
                if resto {
                    return End::RestorationFailed;
                }
                // No progress possible at a point that already meets the
                // acceptable tolerances: stop there (IPOPT's "solved to an
                // acceptable level" exit) rather than leave it for restoration.
                if acceptable_now && s.tol_acceptable_iter > 0 {
                    return End::Acceptable;
                }
                // IPOPT: restoration cannot help at an almost feasible point.
                let res = ph.residuals(&ctx.kkt);
                if res.theta <= 1e-2 * s.tol {
                    return End::RestorationFailed;
                }
                // Sec. 3.3 (the line search has augmented the filter).
                match restoration::restore(ctx, ph) {
                    Ok(()) => {
                        ph.ls.after_restoration();
                        step_info = StepInfo {
                            alpha_pr: 1.0,
                            alpha_du: 1.0,
                            ..StepInfo::default()
                        };
                        continue;
                    }
                    Err(end) => return end,
                }
            }
        }
        ctx.iter += 1;
        if resto {
            ctx.resto_iters += 1;
            if restoration::can_return(ctx, ph) {
                return End::Returned;
            }
        }
    }
}

/// `sum ln(s_i)` of positive numbers as `ln 2` times the sum of their
/// binary exponents plus one logarithm per block of mantissa products: the
/// barrier value, mostly its logarithms, was a tenth of the point mass's
/// line search (docs/performance.md). Four products of at most
/// [`LogSum::BLOCK`] mantissas in `[1, 2)` each cannot overflow, and each
/// product's logarithm is off by at most about `BLOCK` roundings (1e-14),
/// no more than summing the logarithms one by one loses. Zero, subnormal,
/// negative and non-finite `s` take `f64::ln` directly.
struct LogSum {
    exponents: i64,
    products: [f64; 4],
    count: usize,
    sum: f64,
}

impl Default for LogSum {
    fn default() -> Self {
        Self {
            exponents: 0,
            products: [1.0; 4],
            count: 0,
            sum: 0.0,
        }
    }
}

impl LogSum {
    /// Mantissas per product before its logarithm is taken.
    const BLOCK: usize = 64;
    const MANTISSA: u64 = (1 << 52) - 1;
    const ONE: u64 = 1023 << 52;

    #[inline(always)]
    fn add(&mut self, s: f64) {
        let bits = s.to_bits();
        let biased = (bits >> 52) & 0x7ff;
        if biased == 0 || biased == 0x7ff || bits >> 63 == 1 {
            self.sum += s.ln();
            return;
        }
        self.exponents += biased as i64 - 1023;
        self.products[self.count % 4] *= f64::from_bits((bits & Self::MANTISSA) | Self::ONE);
        self.count += 1;
        if self.count == 4 * Self::BLOCK {
            self.flush();
        }
    }

    fn flush(&mut self) {
        for p in &mut self.products {
            self.sum += p.ln();
            *p = 1.0;
        }
        self.count = 0;
    }

    fn total(mut self) -> f64 {
        self.flush();
        self.sum + self.exponents as f64 * std::f64::consts::LN_2
    }
}

#[cfg(test)]
// The memo returns a stored value: exact equality is meant.
#[allow(clippy::float_cmp)]
mod tests {
    use super::{BarrierMemo, Layout, LogSum, Phase};

    #[test]
    fn log_sum_matches_the_sum_of_logarithms() {
        // Spread over many binades, with zero, subnormal and huge entries.
        let mut v: Vec<f64> = (0..5000)
            .map(|i| {
                let x = (i as f64 * 0.618_033_988_7).fract() + 1e-3;
                x * 10f64.powi((i % 41) - 20)
            })
            .collect();
        v.extend([5e-320, 1e300, 1.0, 2.0, 0.5]);
        let mut logs = LogSum::default();
        let mut plain = 0.0;
        for &s in &v {
            logs.add(s);
            plain += s.ln();
        }
        let fast = logs.total();
        assert!(
            (fast - plain).abs() <= 1e-12 * plain.abs().max(1.0),
            "{fast} vs {plain}"
        );
        let mut with_zero = LogSum::default();
        with_zero.add(0.0);
        assert_eq!(with_zero.total(), f64::NEG_INFINITY);
    }

    fn layout() -> Layout {
        let mut lay = Layout {
            n: 3,
            m: 1,
            na: 1,
            aux_row: vec![0],
            aux_sign: vec![-1.0],
            aux_cost: vec![0.25],
            rhs: vec![0.0],
            row_active: vec![true],
            lo_idx: vec![0, 1, 3],
            lo_val: vec![0.0, -1.0, 0.5],
            lo_only: Vec::new(),
            up_idx: vec![1, 2],
            up_val: vec![2.0, 4.0],
            up_only: Vec::new(),
        };
        lay.finish();
        lay
    }

    /// The memo returns the stored value only for the same inputs, bit for
    /// bit, and otherwise what `Phase::barrier_value` returns.
    #[test]
    fn barrier_memo_is_the_barrier_value() {
        let mut lay = layout();
        let w = [0.5, 0.25, 3.0, 1.5];
        let (f, mu) = (1.75, 1e-3);
        let mut memo = BarrierMemo::with_capacity(&lay);
        let fresh = Phase::barrier_value(&lay, &w, f, mu);
        assert_eq!(
            memo.barrier_value(&lay, &w, f, mu).to_bits(),
            fresh.to_bits()
        );
        // A sentinel shows which branch answered.
        memo.store(&lay, &w, f, mu, 123.0);
        assert_eq!(memo.barrier_value(&lay, &w, f, mu), 123.0);
        let mut moved = w;
        moved[2] = 3.0 + 1e-15;
        let changed = [
            memo.barrier_value(&lay, &moved, f, mu),
            memo.barrier_value(&lay, &w, f + 1e-15, mu),
            memo.barrier_value(&lay, &w, f, mu * 0.2),
        ];
        assert!(changed.iter().all(|&v| v != 123.0), "{changed:?}");
        assert_eq!(
            changed[0].to_bits(),
            Phase::barrier_value(&lay, &moved, f, mu).to_bits()
        );
        // A relaxed bound (Sec. 3.5) is a different barrier function.
        lay.up_val[0] += 1e-12;
        assert_eq!(
            memo.barrier_value(&lay, &w, f, mu).to_bits(),
            Phase::barrier_value(&lay, &w, f, mu).to_bits()
        );
    }
}
