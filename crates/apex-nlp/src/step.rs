//! Search direction (with inertia correction) and the backtracking filter
//! line search with second-order corrections (Waechter and Biegler 2006,
//! Sec. 2.3-2.4, 3.1; IPOPT's `BacktrackingLineSearch` + `FilterLSAcceptor`).

use crate::kkt::pd::PoorSolve;
use crate::layout::{Iterate, Layout, amax, asum};
use crate::linesearch::{FILTER_RESET_TRIGGER, MAX_FILTER_RESETS};
use crate::phase::{Context, KAPPA_D, Phase, StepInfo};

/// `gamma_theta`, `gamma_phi` of the sufficient-decrease test (eq. (18)).
const GAMMA_THETA: f64 = 1e-5;
const GAMMA_PHI: f64 = 1e-8;
/// `delta`, `s_theta`, `s_phi` of the switching condition (eq. (19)).
const DELTA: f64 = 1.0;
const S_THETA: f64 = 1.1;
const S_PHI: f64 = 2.3;
/// `eta_phi` of the Armijo condition (eq. (20)).
const ETA_PHI: f64 = 1e-8;
/// `gamma_alpha` of the minimal step size (eq. (23)).
const GAMMA_ALPHA: f64 = 0.05;
/// IPOPT's `tiny_step_tol`.
const TINY_STEP_TOL: f64 = 10.0 * f64::EPSILON;
/// IPOPT's `obj_max_inc`.
const OBJ_MAX_INC: f64 = 5.0;
/// Hard cap on backtracking trials (`0.5^60 ~ 1e-18`).
const MAX_TRIALS: u32 = 60;

/// Builds the Newton right-hand side `-(r_w, r_c, r_zl, r_zu)` at the
/// current iterate (uses `grad_lag`, `rc` and the slacks of the last
/// `residuals` call).
fn build_rhs(ph: &mut Phase) {
    let mu = ph.mu;
    let lay = &ph.lay;
    let (it, grad_lag, rc) = (&ph.it, &ph.grad_lag, &ph.rc);
    let (s_lo, s_up) = (&ph.s_lo, &ph.s_up);
    let Iterate { w, y, zl, zu } = &mut ph.rhs;
    // The primal rows, and the constraint and complementarity rows: disjoint
    // outputs, each with the arithmetic of one pass.
    crate::layout::join_if(
        lay.split_bounds(),
        || {
            for (r, g) in w.iter_mut().zip(grad_lag) {
                *r = -g;
            }
            for (k, &j) in lay.lo_idx.iter().enumerate() {
                if lay.lo_only[k] {
                    w[j] -= KAPPA_D * mu;
                }
            }
            for (k, &j) in lay.up_idx.iter().enumerate() {
                if lay.up_only[k] {
                    w[j] += KAPPA_D * mu;
                }
            }
        },
        || {
            for (r, c) in y.iter_mut().zip(rc) {
                *r = -c;
            }
            for k in 0..it.zl.len() {
                zl[k] = mu - s_lo[k] * it.zl[k];
            }
            for k in 0..it.zu.len() {
                zu[k] = mu - s_up[k] * it.zu[k];
            }
        },
    );
}

/// Computes the search direction into `ph.dir`, correcting the inertia
/// (Algorithm IC). `false` if no admissible perturbation was found.
pub(crate) fn direction(ctx: &mut Context<'_>, ph: &mut Phase) -> bool {
    // `grad_lag`, `rc` and the slacks are those of the `residuals` call at
    // the top of the iteration; only the restoration phase's objective
    // changes with `mu` (its proximity weight), so only there recompute.
    if ph.is_restoration() {
        ph.residuals(&ctx.kkt);
    }
    build_rhs(ph);
    ph.pd.update_sigma(&ph.lay, &ph.it, &ph.hess_diag);
    let (n, m) = (ph.lay.n, ph.lay.m);
    let (mut dw, mut dc) = ph.perturb.first_trial();
    let mut first = true;
    loop {
        let values = first.then_some((Some(&ph.cur.hess[..]), &ph.cur.jac[..]));
        first = false;
        let r = ph
            .pd
            .factor(&mut ctx.kkt, &ph.lay, values, dw, dc, &mut ctx.la);
        let next = match r {
            Ok(inertia) if inertia.negative == m && inertia.positive == n => {
                match solve_direction(ctx, ph) {
                    Ok(()) => {
                        ph.perturb.accept(dw);
                        return true;
                    }
                    Err(PoorSolve(ratio)) => {
                        if ctx.s.print_level >= 3 {
                            println!(
                                "  poor solve (residual ratio {ratio:.2e}) dw={dw:.1e} dc={dc:.1e}"
                            );
                        }
                        ph.perturb.for_singularity(dw, dc, ph.mu)
                    }
                }
            }
            Ok(inertia)
                if inertia.negative == m + 1
                    && inertia.positive + 1 == n
                    && ctx.s.reg_rank_one_solves > 0
                    && ph.pd.correct_rank_one(
                        &mut ctx.kkt,
                        &ph.lay,
                        ctx.s.reg_rank_one_solves,
                        &mut ctx.la,
                    ) =>
            {
                if ctx.s.print_level >= 3 {
                    println!("  wrong inertia {inertia:?} dw={dw:.1e}: rank-one correction");
                }
                match solve_direction(ctx, ph) {
                    Ok(()) => {
                        ph.perturb.accept(dw);
                        ctx.la.rank_one_corrections += 1;
                        return true;
                    }
                    Err(PoorSolve(ratio)) => {
                        if ctx.s.print_level >= 3 {
                            println!("  poor solve with the rank-one correction ({ratio:.2e})");
                        }
                        ph.perturb.for_wrong_inertia(dw, dc)
                    }
                }
            }
            Ok(inertia) if inertia.negative > m => {
                if ctx.s.reg_neg_curv_test_tol > 0.0 && curvature_ok(ctx, ph, dw, dc) {
                    ph.perturb.accept(dw);
                    return true;
                }
                if ctx.s.print_level >= 3 {
                    println!("  wrong inertia {inertia:?} dw={dw:.1e}");
                }
                ph.perturb.for_wrong_inertia(dw, dc)
            }
            _ => ph.perturb.for_singularity(dw, dc, ph.mu),
        };
        match next {
            Some((a, b)) => {
                dw = a;
                dc = b;
            }
            None => return false,
        }
    }
}

/// Solves the factorised KKT system for the search direction `ph.dir` from
/// `ph.rhs` (with iterative refinement as `ctx.refine` says).
fn solve_direction(ctx: &mut Context<'_>, ph: &mut Phase) -> Result<(), PoorSolve> {
    ph.pd.solve(
        &mut ctx.kkt,
        &ph.lay,
        &ph.it,
        &ph.cur.hess,
        &ph.hess_diag,
        &ph.cur.jac,
        &ph.rhs,
        &mut ph.dir,
        ctx.refine,
        &mut ctx.la,
    )
}

/// Inertia-free acceptance (Chiang and Zavala 2016; IPOPT's
/// `neg_curv_test_tol`): with too many negative eigenvalues, solve anyway
/// and keep the step if it has sufficiently positive curvature,
/// `d^T (W + Sigma + dw I) d >= alpha_n d^T d`. The unpivoted `L D L^T`
/// can report wrong inertia from rounding (see [`crate::kkt`]); this test
/// only needs an accurate solve, which refinement verifies.
fn curvature_ok(ctx: &mut Context<'_>, ph: &mut Phase, dw: f64, dc: f64) -> bool {
    let solved = solve_direction(ctx, ph);
    if solved.is_err() {
        return false;
    }
    let (dwd, dd) = ph.pd.curvature(
        &ctx.kkt,
        &ph.lay,
        &ph.cur.hess,
        &ph.dir,
        ctx.s.reg_neg_curv_test_reg,
    );
    let ok = dwd >= ctx.s.reg_neg_curv_test_tol * dd;
    if ctx.s.print_level >= 3 {
        println!(
            "  curvature test dw={dw:.1e} dc={dc:.1e}: dWd = {dwd:.3e}, dd = {dd:.3e} -> {}",
            if ok { "accept" } else { "reject" }
        );
    }
    ok
}

/// Largest `alpha in (0, 1]` keeping `w + alpha dw` a fraction `tau` inside the bounds.
pub(crate) fn frac_to_boundary_w(
    lay: &Layout,
    s_lo: &[f64],
    s_up: &[f64],
    dw: &[f64],
    tau: f64,
) -> f64 {
    // (a minimum: the same on two halves as in one pass)
    let (a, b) = lay.bound_halves(|lo, up| {
        let mut a: f64 = 1.0;
        for k in lo {
            let j = lay.lo_idx[k];
            if dw[j] < 0.0 {
                a = a.min(-tau * s_lo[k] / dw[j]);
            }
        }
        for k in up {
            let j = lay.up_idx[k];
            if dw[j] > 0.0 {
                a = a.min(tau * s_up[k] / dw[j]);
            }
        }
        a
    });
    a.min(b)
}

/// Diagnostics: the components that limit the primal step most.
fn print_blocking(ctx: &Context<'_>, ph: &Phase, tau: f64) {
    let lay = &ph.lay;
    let dw = &ph.dir.w;
    let mut v: Vec<(f64, usize, bool)> = Vec::new();
    for (k, &j) in lay.lo_idx.iter().enumerate() {
        if dw[j] < 0.0 {
            v.push((-tau * ph.s_lo[k] / dw[j], k, true));
        }
    }
    for (k, &j) in lay.up_idx.iter().enumerate() {
        if dw[j] > 0.0 {
            v.push((tau * ph.s_up[k] / dw[j], k, false));
        }
    }
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    for &(a, k, lower) in v.iter().take(5) {
        let (j, s, z) = if lower {
            (lay.lo_idx[k], ph.s_lo[k], ph.it.zl[k])
        } else {
            (lay.up_idx[k], ph.s_up[k], ph.it.zu[k])
        };
        let what = if j < lay.n {
            format!("x{}", ctx.setup.free[j])
        } else {
            format!("slack of row {}", lay.aux_row[j - lay.n])
        };
        println!(
            "    blocking {what} ({}) alpha {a:.2e}: slack {s:.2e} z {z:.2e} step {:.2e}",
            if lower { "lower" } else { "upper" },
            dw[j]
        );
    }
}

/// Same for the bound multipliers.
pub(crate) fn frac_to_boundary_z(it: &Iterate, d: &Iterate, tau: f64) -> f64 {
    let mut a: f64 = 1.0;
    for (z, dz) in it.zl.iter().zip(&d.zl).chain(it.zu.iter().zip(&d.zu)) {
        if *dz < 0.0 {
            a = a.min(-tau * z / dz);
        }
    }
    a
}

fn le_tol(a: f64, b: f64) -> bool {
    a - b <= 10.0 * f64::EPSILON * b.abs().max(1.0)
}

/// Reference values of the current iterate for the acceptance tests.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Reference {
    pub theta: f64,
    pub phi: f64,
    /// `grad phi^T d`.
    pub gd: f64,
}

impl Reference {
    fn switching(&self, alpha: f64) -> bool {
        self.gd < 0.0 && alpha * (-self.gd).powf(S_PHI) > DELTA * self.theta.powf(S_THETA)
    }

    fn armijo(&self, alpha: f64, phi: f64) -> bool {
        le_tol(phi, self.phi + ETA_PHI * alpha * self.gd)
    }

    /// `Some(f_type)` if `(theta, phi)` passes the tests of Sec. 2.3 for the
    /// trial step size `alpha` (the filter is checked by the caller).
    fn accept(&self, theta_min: f64, alpha: f64, theta: f64, phi: f64) -> Option<bool> {
        let sw = self.switching(alpha);
        if sw && self.theta <= theta_min {
            return self.armijo(alpha, phi).then_some(true);
        }
        // IPOPT's obj_max_inc: reject a barrier function that grows by more
        // than OBJ_MAX_INC orders of magnitude.
        if phi > self.phi {
            let base = if self.phi.abs() > 10.0 {
                self.phi.abs().log10()
            } else {
                1.0
            };
            if (phi - self.phi).log10() > OBJ_MAX_INC + base {
                return None;
            }
        }
        let ok = theta <= (1.0 - GAMMA_THETA) * self.theta
            || le_tol(phi, self.phi - GAMMA_PHI * self.theta);
        ok.then_some(sw && self.armijo(alpha, phi))
    }

    /// `alpha_min` of eq. (23).
    fn alpha_min(&self, theta_min: f64) -> f64 {
        if self.gd < 0.0 {
            let a = GAMMA_THETA.min(GAMMA_PHI * self.theta / (-self.gd));
            if self.theta <= theta_min {
                GAMMA_ALPHA * a.min(DELTA * self.theta.powf(S_THETA) / (-self.gd).powf(S_PHI))
            } else {
                GAMMA_ALPHA * a
            }
        } else {
            GAMMA_ALPHA * GAMMA_THETA
        }
    }
}

/// Evaluates `f`, `g` at `ph.trial.w`; returns `(theta, phi)`.
pub(crate) fn eval_trial(ctx: &mut Context<'_>, ph: &mut Phase) -> Option<(f64, f64)> {
    let n = ph.lay.n;
    let f = ph.objective(&mut ctx.ev, &ph.trial.w[..n]).ok()?;
    ctx.ev
        .constraints(&ph.trial.w[..n], &mut ph.trial_pt.c)
        .ok()?;
    ph.trial_pt.f = f;
    ph.lay
        .residual(&ph.trial_pt.c, &ph.trial.w, &mut ph.rc_trial);
    let theta = asum(&ph.rc_trial);
    let phi = Phase::barrier_value(&ph.lay, &ph.trial.w, f, ph.mu);
    ph.barrier_memo.store(&ph.lay, &ph.trial.w, f, ph.mu, phi);
    (theta.is_finite() && phi.is_finite()).then_some((theta, phi))
}

/// Sets the trial multipliers: `y` with `alpha_y`, `z` with `alpha_z`.
fn trial_duals(ph: &mut Phase, alpha_y: f64, alpha_z: f64, soc: bool) {
    let d = if soc { &ph.dir_soc } else { &ph.dir };
    let step = |t: &mut [f64], v: &[f64], dv: &[f64], alpha: f64| {
        for (t, (v, dv)) in t.iter_mut().zip(v.iter().zip(dv)) {
            *t = v + alpha * dv;
        }
    };
    let (it, trial) = (&ph.it, &mut ph.trial);
    crate::layout::join_if(
        ph.lay.split_bounds(),
        || {
            step(&mut trial.y, &it.y, &d.y, alpha_y);
            step(&mut trial.zl, &it.zl, &d.zl, alpha_z);
        },
        || step(&mut trial.zu, &it.zu, &d.zu, alpha_z),
    );
}

/// Makes the evaluated trial point current (derivatives evaluated there)
/// without the safeguards; [`undo_tentative`] reverts, [`finish_commit`]
/// completes. `None` if a derivative could not be evaluated.
pub(crate) fn commit_tentative(
    ctx: &mut Context<'_>,
    ph: &mut Phase,
    alpha_y: f64,
    alpha_z: f64,
) -> Option<()> {
    trial_duals(ph, alpha_y, alpha_z, false);
    ph.eval_derivatives_trial(&mut ctx.ev).ok()?;
    swap_trial(ph);
    Some(())
}

fn swap_trial(ph: &mut Phase) {
    std::mem::swap(&mut ph.cur, &mut ph.trial_pt);
    std::mem::swap(&mut ph.rc, &mut ph.rc_trial);
    std::mem::swap(&mut ph.it, &mut ph.trial);
}

/// Reverts [`commit_tentative`].
pub(crate) fn undo_tentative(ph: &mut Phase) {
    swap_trial(ph);
}

/// Safeguards after a step: multiplier projection (eq. (16)), bound relaxation (Sec. 3.5).
pub(crate) fn finish_commit(ctx: &Context<'_>, ph: &mut Phase) {
    ph.reset_multipliers(ctx.s.mu_kappa_sigma);
    ph.relax_tiny_slacks();
}

/// Takes the step: duals (`z` with `alpha_du`, or the fraction-to-the-boundary
/// step of the multipliers if `None`), derivatives at the new point,
/// safeguards. Returns the dual step size; `None` if a derivative could not
/// be evaluated (the caller backtracks).
pub(crate) fn commit(
    ctx: &mut Context<'_>,
    ph: &mut Phase,
    alpha_pr: f64,
    alpha_du: Option<f64>,
    soc: bool,
) -> Option<f64> {
    let alpha_du = alpha_du.unwrap_or_else(|| {
        let d = if soc { &ph.dir_soc } else { &ph.dir };
        frac_to_boundary_z(&ph.it, d, ph.tau)
    });
    trial_duals(ph, alpha_pr, alpha_du, soc);
    if ph.eval_derivatives_trial(&mut ctx.ev).is_err() {
        return None;
    }
    swap_trial(ph);
    finish_commit(ctx, ph);
    Some(alpha_du)
}

pub(crate) fn set_trial_w(ph: &mut Phase, alpha: f64, soc: bool) {
    let d = if soc { &ph.dir_soc.w } else { &ph.dir.w };
    for (t, (w, dw)) in ph.trial.w.iter_mut().zip(ph.it.w.iter().zip(d)) {
        *t = w + alpha * dw;
    }
}

/// IPOPT's tiny-step test (`DetectTinyStep`): the primal step is
/// negligible relative to the iterate and the point is nearly feasible.
pub(crate) fn is_tiny(ph: &Phase, inf_pr: f64) -> bool {
    if inf_pr > 1e-4 {
        return false;
    }
    ph.it
        .w
        .iter()
        .zip(&ph.dir.w)
        .all(|(w, d)| d.abs() <= TINY_STEP_TOL * (1.0 + w.abs()))
}

/// Takes a tiny step of length `alpha_max` without a line search.
pub(crate) fn tiny_step(ctx: &mut Context<'_>, ph: &mut Phase, alpha_max: f64) -> Option<StepInfo> {
    set_trial_w(ph, alpha_max, false);
    eval_trial(ctx, ph)?;
    let alpha_du = commit(ctx, ph, alpha_max, None, false)?;
    Some(StepInfo {
        d_norm: amax(&ph.dir.w),
        delta_w: ph.pd.dw,
        alpha_pr: alpha_max,
        alpha_du,
        ls_trials: 1,
        f_type: false,
        soc: false,
    })
}

/// Acceptability of a trial point (IPOPT's `CheckAcceptabilityOfTrialPoint`):
/// the tests of Sec. 2.3 against `reference` with step size `alpha_test`,
/// then the filter; also keeps the counters of the filter-reset heuristic.
/// `Some(f_type)` if acceptable.
pub(crate) fn check_acceptable(
    ph: &mut Phase,
    reference: &Reference,
    alpha_test: f64,
    theta: f64,
    phi: f64,
) -> Option<bool> {
    let theta_min = ph.filter.theta_min;
    let Some(f_type) = reference.accept(theta_min, alpha_test, theta, phi) else {
        ph.ls.last_rejection_by_filter = false;
        return None;
    };
    if !ph.filter.acceptable(theta, phi) {
        ph.ls.last_rejection_by_filter = true;
        return None;
    }
    if ph.ls.filter_resets < MAX_FILTER_RESETS {
        if ph.ls.last_rejection_by_filter {
            ph.ls.filter_rejections += 1;
            if ph.ls.filter_rejections >= FILTER_RESET_TRIGGER {
                ph.filter.reset();
                ph.ls.filter_rejections = 0;
                ph.ls.filter_resets += 1;
            }
        } else {
            ph.ls.filter_rejections = 0;
        }
    }
    ph.ls.last_rejection_by_filter = false;
    Some(f_type)
}

/// Adds the margin-shifted reference point to the filter (h-type steps,
/// and before a restoration phase: IPOPT's `AugmentFilter`).
pub(crate) fn augment_filter(ph: &mut Phase, reference: &Reference) {
    ph.filter.add(
        (1.0 - GAMMA_THETA) * reference.theta,
        reference.phi - GAMMA_PHI * reference.theta,
    );
}

/// Outcome of one backtracking search.
pub(crate) enum Backtrack {
    /// `first`: the first trial point (or its second-order correction) was accepted.
    Accepted {
        info: StepInfo,
        first: bool,
    },
    Rejected {
        eval_error: bool,
    },
}

impl Backtrack {
    /// A second-order correction of the first trial point was accepted:
    /// its step info with the direction's norm and perturbation, and the
    /// trials spent before it.
    fn accepted_correction(mut soc: StepInfo, direction: &StepInfo, trials: u32) -> Self {
        soc.d_norm = direction.d_norm;
        soc.delta_w = direction.delta_w;
        soc.ls_trials += trials;
        Self::Accepted {
            info: soc,
            first: true,
        }
    }
}

/// Backtracking filter line search along `ph.dir` (IPOPT's
/// `DoBacktrackingLineSearch`). In watchdog mode only the full step is
/// tried, against the watchdog's reference and step size `alpha_test`;
/// `skip_first` starts from the first reduced step (after a failed watchdog).
pub(crate) fn backtrack(
    ctx: &mut Context<'_>,
    ph: &mut Phase,
    reference: &Reference,
    alpha_test: Option<f64>,
    in_watchdog: bool,
    skip_first: bool,
) -> Backtrack {
    let s = ctx.s;
    let tau = ph.tau;
    let alpha_max = frac_to_boundary_w(&ph.lay, &ph.s_lo, &ph.s_up, &ph.dir.w, tau);
    if s.print_level >= 4 && alpha_max < 1.0 {
        print_blocking(ctx, ph, tau);
    }
    let mut info = StepInfo {
        d_norm: amax(&ph.dir.w),
        delta_w: ph.pd.dw,
        ..StepInfo::default()
    };
    let theta_min = ph.filter.theta_min;
    let alpha_min = if in_watchdog {
        alpha_max
    } else {
        reference.alpha_min(theta_min)
    };
    let mut alpha = if skip_first {
        alpha_max * s.ls_alpha_red_factor
    } else {
        alpha_max
    };
    let mut trials = 0;
    let mut eval_error = false;
    loop {
        if trials > 0 && (alpha <= alpha_min || trials >= MAX_TRIALS) {
            if s.print_level >= 3 && !in_watchdog {
                println!(
                    "  line search failed: alpha {alpha:.2e} < alpha_min {alpha_min:.2e} \
                     (theta {:.2e}, gd {:.2e})",
                    reference.theta, reference.gd
                );
            }
            return Backtrack::Rejected { eval_error };
        }
        trials += 1;
        set_trial_w(ph, alpha, false);
        let a_test = alpha_test.unwrap_or(alpha);
        let Some((theta, phi)) = eval_trial(ctx, ph) else {
            // Evaluation error at the trial point: cut back (IPOPT).
            eval_error = true;
            if in_watchdog {
                return Backtrack::Rejected { eval_error };
            }
            alpha *= s.ls_alpha_red_factor;
            continue;
        };
        if s.print_level >= 4 {
            println!(
                "    trial alpha {alpha:.3e} (max {alpha_max:.3e}): theta {theta:.6e} phi {phi:.10e} | ref theta {:.6e} phi {:.10e} gd {:.3e} | accept {:?} filter {}",
                reference.theta,
                reference.phi,
                reference.gd,
                reference.accept(theta_min, a_test, theta, phi),
                ph.filter.acceptable(theta, phi)
            );
        }
        if let Some(f_type) = check_acceptable(ph, reference, a_test, theta, phi) {
            // Accepted full step that did not reduce the infeasibility: a
            // second-order correction may do better (see `ls_soc_on_accept`).
            if trials == 1
                && !skip_first
                && !in_watchdog
                && s.ls_soc_on_accept
                && ph.ls.reversal
                && s.ls_max_soc > 0
                && theta >= reference.theta
            {
                if let Some(soc_info) =
                    second_order_correction(ctx, ph, reference, a_test, theta, Some(theta))
                {
                    return Backtrack::accepted_correction(soc_info, &info, trials);
                }
                // Restore the trial point of the accepted step.
                set_trial_w(ph, alpha, false);
                if eval_trial(ctx, ph).is_none() {
                    eval_error = true;
                    alpha *= s.ls_alpha_red_factor;
                    continue;
                }
            }
            if let Some(alpha_du) = commit(ctx, ph, alpha, None, false) {
                if !f_type {
                    augment_filter(ph, reference);
                }
                info.alpha_pr = alpha;
                info.alpha_du = alpha_du;
                info.ls_trials = trials;
                info.f_type = f_type;
                return Backtrack::Accepted {
                    info,
                    first: trials == 1 && !skip_first,
                };
            }
            eval_error = true;
            if in_watchdog {
                return Backtrack::Rejected { eval_error };
            }
            alpha *= s.ls_alpha_red_factor;
            continue;
        }
        if in_watchdog {
            return Backtrack::Rejected { eval_error };
        }
        if trials == 1
            && !skip_first
            && theta >= reference.theta
            && s.ls_max_soc > 0
            && let Some(soc_info) = second_order_correction(ctx, ph, reference, a_test, theta, None)
        {
            return Backtrack::accepted_correction(soc_info, &info, trials);
        }
        alpha *= s.ls_alpha_red_factor;
    }
}

/// The watchdog's relaxed step: the full step of the last (rejected) trial
/// point at the fraction-to-the-boundary limit, taken without a test.
pub(crate) fn take_unchecked(ctx: &mut Context<'_>, ph: &mut Phase) -> Option<StepInfo> {
    let alpha = frac_to_boundary_w(&ph.lay, &ph.s_lo, &ph.s_up, &ph.dir.w, ph.tau);
    let alpha_du = commit(ctx, ph, alpha, None, false)?;
    Some(StepInfo {
        d_norm: amax(&ph.dir.w),
        delta_w: ph.pd.dw,
        alpha_pr: alpha,
        alpha_du,
        ls_trials: 1,
        f_type: false,
        soc: false,
    })
}

/// Second-order corrections (Sec. 2.4): re-solve with the constraint
/// residual `c_soc = alpha c(w_k) + c(w_k + alpha d)` to counter the Maratos effect.
/// With `beat = Some(t)` (the uncorrected trial point was acceptable) a
/// corrected point is taken only if its infeasibility is below `t`.
fn second_order_correction(
    ctx: &mut Context<'_>,
    ph: &mut Phase,
    reference: &Reference,
    alpha: f64,
    theta_trial: f64,
    beat: Option<f64>,
) -> Option<StepInfo> {
    let s = ctx.s;
    // c_soc lives in rhs.y (negated); restored before returning.
    for i in 0..ph.rc.len() {
        ph.rhs.y[i] = -(alpha * ph.rc[i] + ph.rc_trial[i]);
    }
    let mut theta_old = theta_trial;
    let mut result = None;
    for p in 1..=s.ls_max_soc {
        if ph
            .pd
            .solve(
                &mut ctx.kkt,
                &ph.lay,
                &ph.it,
                &ph.cur.hess,
                &ph.hess_diag,
                &ph.cur.jac,
                &ph.rhs,
                &mut ph.dir_soc,
                ctx.refine,
                &mut ctx.la,
            )
            .is_err()
        {
            break;
        }
        let alpha_soc = frac_to_boundary_w(&ph.lay, &ph.s_lo, &ph.s_up, &ph.dir_soc.w, ph.tau);
        set_trial_w(ph, alpha_soc, true);
        let Some((theta, phi)) = eval_trial(ctx, ph) else {
            break;
        };
        let better = beat.is_none_or(|t| theta < t);
        if better && let Some(f_type) = check_acceptable(ph, reference, alpha, theta, phi) {
            if let Some(alpha_du) = commit(ctx, ph, alpha_soc, None, true) {
                if !f_type {
                    augment_filter(ph, reference);
                }
                result = Some(StepInfo {
                    alpha_pr: alpha_soc,
                    alpha_du,
                    ls_trials: p,
                    f_type,
                    soc: true,
                    ..StepInfo::default()
                });
            }
            break;
        }
        if p == s.ls_max_soc || theta > s.ls_kappa_soc * theta_old {
            break;
        }
        theta_old = theta;
        for i in 0..ph.rc.len() {
            ph.rhs.y[i] = alpha_soc * ph.rhs.y[i] - ph.rc_trial[i];
        }
    }
    // Restore the regular right-hand side (rc refers to the current point,
    // which after a successful commit is the new one; rhs is rebuilt by the
    // next `direction` anyway).
    for i in 0..ph.rc.len() {
        ph.rhs.y[i] = -ph.rc[i];
    }
    result
}
