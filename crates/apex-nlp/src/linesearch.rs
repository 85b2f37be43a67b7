//! The line-search driver: what happens around the backtracking search of
//! [`crate::step`] (IPOPT's `BacktrackingLineSearch::FindAcceptableTrialPoint`).
//!
//! * **Tiny steps.** A primal step that is negligible relative to the
//!   iterate (and a nearly feasible point) is taken without a line search;
//!   two in a row with a small multiplier step force a decrease of `mu`.
//! * **Watchdog** (Waechter and Biegler 2006, Sec. 3.2; Chamberlain, Powell,
//!   Lemarechal and Pedersen, "The watchdog technique for forcing
//!   convergence in algorithms for constrained optimization", Math. Prog.
//!   Study 16 (1982)). After `ls_watchdog_shortened_iter_trigger`
//!   consecutive iterations whose first trial step was rejected, the current
//!   iterate and direction are stored and the next steps are taken at full
//!   length (to the fraction-to-the-boundary limit), tested against the
//!   stored point. If one of the next `ls_watchdog_trial_iter_max` trial
//!   points is acceptable to it, the watchdog ends successfully; otherwise
//!   the solver returns to the stored point and backtracks along the stored
//!   direction. This breaks the short-step pattern of nearly degenerate
//!   problems, where the filter rejects the Newton step only because of the
//!   curvature of the constraints along it.
//! * **Soft restoration** (IPOPT's `soft_resto_pderror_reduction_factor`):
//!   before the restoration phase proper, the step cut only by the
//!   fraction-to-the-boundary rule (the same length for primal and dual
//!   variables) is accepted if it decreases the primal-dual error of the
//!   barrier problem by the factor `ls_soft_resto_pderror_reduction_factor`;
//!   the solver continues that way (for at most
//!   `ls_max_soft_resto_iters` iterations) until a step is acceptable to
//!   the filter again. This keeps the iterate where it is instead of
//!   sending it through the l1 restoration problem, which on nearly
//!   feasible points throws away most of the progress made so far.
//! * **Filter reset** (IPOPT's `filter_reset_trigger`, `max_filter_resets`):
//!   when in `FILTER_RESET_TRIGGER` successive iterations the last
//!   rejected trial point was rejected by the filter only, the filter is
//!   emptied (at most `MAX_FILTER_RESETS` times per phase).

use crate::layout::{Iterate, amax, asum};
use crate::phase::{Context, Phase, Point, StepInfo};
use crate::step::{self, Backtrack, Reference};

/// IPOPT's `filter_reset_trigger` and `max_filter_resets`.
pub(crate) const FILTER_RESET_TRIGGER: u32 = 5;
pub(crate) const MAX_FILTER_RESETS: u32 = 5;
/// IPOPT's `tiny_step_y_tol`.
const TINY_STEP_Y_TOL: f64 = 1e-2;

/// Result of the line search.
pub(crate) enum LineSearch {
    Accepted(StepInfo),
    /// No acceptable step (or no direction): go to restoration. The filter
    /// has been augmented with the current point already.
    Failed,
}

/// The point and direction where the watchdog started.
#[derive(Clone, Debug)]
struct WatchdogStore {
    it: Iterate,
    cur: Point,
    rc: Vec<f64>,
    dir: Iterate,
    reference: Reference,
    /// Fraction-to-the-boundary step of the stored direction: the step
    /// size used in the switching and Armijo tests during the watchdog.
    alpha_test: f64,
}

/// Line-search state carried across iterations of one phase.
#[derive(Clone, Debug, Default)]
pub(crate) struct LsState {
    /// `mu` of the last line search (a change resets the watchdog).
    last_mu: f64,
    /// Consecutive iterations whose first trial point was rejected.
    shortened: u32,
    in_watchdog: bool,
    watchdog_trials: u32,
    store: Option<Box<WatchdogStore>>,
    in_soft_resto: bool,
    soft_resto_count: u32,
    /// The previous step was tiny and so was its multiplier step.
    tiny_last: bool,
    /// Filter-reset heuristic: the last rejected trial point of this line
    /// search was rejected by the filter (not by the current iterate).
    pub last_rejection_by_filter: bool,
    pub filter_rejections: u32,
    pub filter_resets: u32,
    /// Primal direction of the last accepted step (empty after a failure).
    last_dir: Vec<f64>,
    /// The current direction reverses the last one (see [`REVERSAL_COS`]).
    pub reversal: bool,
}

impl LsState {
    /// After a restoration phase (IPOPT resets these counters there).
    pub fn after_restoration(&mut self) {
        self.last_dir.clear();
        self.shortened = 0;
        self.in_soft_resto = false;
        self.soft_resto_count = 0;
        self.in_watchdog = false;
    }

    /// After a change of `mu` (together with the filter).
    pub fn on_filter_reset(&mut self) {
        self.last_rejection_by_filter = false;
        self.filter_rejections = 0;
    }
}

/// Reference values of the current iterate and direction.
fn current_reference(ph: &Phase) -> Reference {
    Reference {
        theta: asum(&ph.rc),
        phi: ph
            .barrier_memo
            .barrier_value(&ph.lay, &ph.it.w, ph.cur.f, ph.mu),
        gd: ph.barrier_slope(&ph.dir.w),
    }
}

fn start_watchdog(ph: &mut Phase, reference: Reference, alpha_max: f64) {
    let fresh = || {
        Box::new(WatchdogStore {
            it: ph.it.clone(),
            cur: ph.cur.clone(),
            rc: ph.rc.clone(),
            dir: ph.dir.clone(),
            reference,
            alpha_test: alpha_max,
        })
    };
    match &mut ph.ls.store {
        Some(st) => {
            st.it.copy_from(&ph.it);
            st.cur.clone_from(&ph.cur);
            st.rc.copy_from_slice(&ph.rc);
            st.dir.copy_from(&ph.dir);
            st.reference = reference;
            st.alpha_test = alpha_max;
        }
        None => ph.ls.store = Some(fresh()),
    }
    ph.ls.in_watchdog = true;
    ph.ls.watchdog_trials = 0;
}

/// Returns to the stored point and direction; the reference values to use.
fn stop_watchdog(ph: &mut Phase) -> Reference {
    ph.ls.in_watchdog = false;
    ph.ls.shortened = 0;
    let st = ph.ls.store.as_ref().expect("watchdog store");
    ph.it.copy_from(&st.it);
    ph.cur.clone_from(&st.cur);
    ph.rc.copy_from_slice(&st.rc);
    ph.dir.copy_from(&st.dir);
    let r = st.reference;
    ph.lay.slack_lo(&ph.it.w, &mut ph.s_lo);
    ph.lay.slack_up(&ph.it.w, &mut ph.s_up);
    r
}

/// `cos` of the angle between consecutive primal directions below which the
/// new direction counts as a reversal of the last step (a two-cycle).
const REVERSAL_COS: f64 = -0.5;

/// The search along the current direction, or restoration of the stored
/// watchdog point. `have_direction`: [`step::direction`] succeeded.
pub(crate) fn line_search(
    ctx: &mut Context<'_>,
    ph: &mut Phase,
    have_direction: bool,
) -> LineSearch {
    ph.ls.reversal = have_direction && reverses(&ph.ls.last_dir, &ph.dir.w);
    let r = line_search_inner(ctx, ph, have_direction);
    match r {
        LineSearch::Accepted(_) => {
            ph.ls.last_dir.clear();
            ph.ls.last_dir.extend_from_slice(&ph.dir.w);
        }
        LineSearch::Failed => ph.ls.last_dir.clear(),
    }
    r
}

/// The direction `d` points back along the last accepted one.
fn reverses(last: &[f64], d: &[f64]) -> bool {
    if last.len() != d.len() {
        return false;
    }
    let (mut dot, mut a, mut b) = (0.0, 0.0, 0.0);
    for (x, y) in last.iter().zip(d) {
        dot += x * y;
        a += x * x;
        b += y * y;
    }
    a > 0.0 && b > 0.0 && dot < REVERSAL_COS * (a * b).sqrt()
}

fn line_search_inner(ctx: &mut Context<'_>, ph: &mut Phase, have_direction: bool) -> LineSearch {
    let s = ctx.s;
    if ph.mu.to_bits() != ph.ls.last_mu.to_bits() {
        ph.ls.in_watchdog = false;
        ph.ls.shortened = 0;
        ph.ls.last_mu = ph.mu;
    }
    let mut reference = if ph.ls.in_watchdog {
        ph.ls.store.as_ref().expect("watchdog store").reference
    } else {
        current_reference(ph)
    };
    let mut goto_resto = !have_direction;
    let mut tiny = have_direction && step::is_tiny(ph, amax(&ph.rc));
    if ph.ls.in_watchdog && (goto_resto || tiny) {
        reference = stop_watchdog(ph);
        goto_resto = false;
        tiny = false;
        if s.print_level >= 3 {
            println!("  watchdog stopped (no direction or tiny step): back to the stored point");
        }
    }
    let alpha_max = step::frac_to_boundary_w(&ph.lay, &ph.s_lo, &ph.s_up, &ph.dir.w, ph.tau);
    if s.ls_watchdog_shortened_iter_trigger > 0
        && !ph.ls.in_watchdog
        && !goto_resto
        && !tiny
        && !ph.ls.in_soft_resto
        && ph.ls.shortened >= s.ls_watchdog_shortened_iter_trigger
    {
        if s.print_level >= 3 {
            println!("  watchdog started");
        }
        start_watchdog(ph, reference, alpha_max);
    }

    if tiny && let Some(info) = step::tiny_step(ctx, ph, alpha_max) {
        // Two tiny steps in a row with small multiplier steps: no
        // progress is possible at this `mu` (IPOPT's tiny_step_flag).
        if ph.ls.tiny_last {
            ph.tiny_step = true;
        }
        ph.ls.tiny_last = amax(&ph.dir.y) < TINY_STEP_Y_TOL;
        ph.ls.shortened = 0;
        return LineSearch::Accepted(info);
    }
    ph.ls.tiny_last = false;

    let mut accepted: Option<(StepInfo, bool)> = None;
    if !goto_resto {
        if ph.ls.in_soft_resto {
            ph.ls.soft_resto_count += 1;
            if ph.ls.soft_resto_count <= s.ls_max_soft_resto_iters {
                let (info, original) = soft_resto_step(ctx, ph, &reference);
                if info.is_some() && original {
                    ph.ls.in_soft_resto = false;
                    ph.ls.soft_resto_count = 0;
                }
                if let Some(info) = info {
                    return LineSearch::Accepted(info);
                }
            }
        } else {
            let mut skip_first = false;
            loop {
                let in_wd = ph.ls.in_watchdog;
                let alpha_test = if in_wd {
                    ph.ls.store.as_ref().map(|st| st.alpha_test)
                } else {
                    None
                };
                let bt = step::backtrack(ctx, ph, &reference, alpha_test, in_wd, skip_first);
                match bt {
                    Backtrack::Accepted { info, first } => {
                        if in_wd {
                            ph.ls.in_watchdog = false;
                            if s.print_level >= 3 {
                                println!("  watchdog successful");
                            }
                        }
                        accepted = Some((info, first));
                        break;
                    }
                    Backtrack::Rejected { eval_error } if in_wd => {
                        ph.ls.watchdog_trials += 1;
                        if eval_error || ph.ls.watchdog_trials > s.ls_watchdog_trial_iter_max {
                            if s.print_level >= 3 {
                                println!("  watchdog failed: back to the stored point");
                            }
                            reference = stop_watchdog(ph);
                            skip_first = true;
                            continue;
                        }
                        // Take the full step unchecked and try again from there.
                        match step::take_unchecked(ctx, ph) {
                            Some(info) => return LineSearch::Accepted(info),
                            None => {
                                reference = stop_watchdog(ph);
                                skip_first = true;
                                continue;
                            }
                        }
                    }
                    Backtrack::Rejected { .. } => break,
                }
            }
        }
    }

    if let Some((info, first)) = accepted {
        if first {
            ph.ls.shortened = 0;
        } else {
            ph.ls.shortened += 1;
        }
        return LineSearch::Accepted(info);
    }

    // No acceptable step: soft restoration first, then the real one.
    if !ph.ls.in_soft_resto {
        step::augment_filter(ph, &reference);
        if !goto_resto && s.ls_soft_resto_pderror_reduction_factor > 0.0 {
            let (info, original) = soft_resto_step(ctx, ph, &reference);
            if let Some(info) = info {
                if !original {
                    ph.ls.in_soft_resto = true;
                    ph.ls.soft_resto_count = 0;
                }
                return LineSearch::Accepted(info);
            }
        }
    }
    if s.print_level >= 3 {
        println!("  line search failed: restoration phase");
    }
    LineSearch::Failed
}

/// IPOPT's `TrySoftRestoStep`: the step cut by the fraction-to-the-boundary
/// rule only (equal primal and dual step sizes). Returns the step if it is
/// acceptable to the filter (`true`: the original criterion holds) or if it
/// decreases the primal-dual error of the barrier problem enough.
fn soft_resto_step(
    ctx: &mut Context<'_>,
    ph: &mut Phase,
    reference: &Reference,
) -> (Option<StepInfo>, bool) {
    let s = ctx.s;
    let alpha_pr = step::frac_to_boundary_w(&ph.lay, &ph.s_lo, &ph.s_up, &ph.dir.w, ph.tau);
    let alpha_du = step::frac_to_boundary_z(&ph.it, &ph.dir, ph.tau);
    let alpha = alpha_pr.min(alpha_du);
    step::set_trial_w(ph, alpha, false);
    let Some((theta, phi)) = step::eval_trial(ctx, ph) else {
        return (None, false);
    };
    let info = StepInfo {
        d_norm: amax(&ph.dir.w),
        delta_w: ph.pd.dw,
        alpha_pr: alpha,
        alpha_du: alpha,
        ls_trials: 1,
        f_type: false,
        soc: false,
    };
    if step::check_acceptable(ph, reference, 0.0, theta, phi).is_some() {
        if step::commit(ctx, ph, alpha, Some(alpha), false).is_some() {
            step::augment_filter(ph, reference);
            if s.print_level >= 3 {
                println!("  soft restoration step acceptable to the filter");
            }
            return (Some(info), true);
        }
        return (None, false);
    }
    let mu = ph.mu;
    let e_curr = pd_error(ctx, ph, mu);
    // Tentatively take the step to evaluate the error there.
    if step::commit_tentative(ctx, ph, alpha, alpha).is_none() {
        return (None, false);
    }
    let e_trial = pd_error(ctx, ph, mu);
    if e_trial <= s.ls_soft_resto_pderror_reduction_factor * e_curr {
        step::finish_commit(ctx, ph);
        if s.print_level >= 3 {
            println!("  soft restoration step: pd error {e_curr:.3e} -> {e_trial:.3e}");
        }
        (Some(info), false)
    } else {
        step::undo_tentative(ph);
        ph.residuals(&ctx.kkt);
        (None, false)
    }
}

/// IPOPT's primal-dual system error: `||grad L||_1 / n_w + ||c||_1 / m +
/// ||S z - mu||_1 / n_bounds` at the current iterate (also refreshes the
/// residual buffers of the phase).
fn pd_error(ctx: &Context<'_>, ph: &mut Phase, mu: f64) -> f64 {
    ph.residuals(&ctx.kkt);
    let nw = ph.grad_lag.len().max(1) as f64;
    let mut e = asum(&ph.grad_lag) / nw;
    if !ph.rc.is_empty() {
        e += asum(&ph.rc) / ph.rc.len() as f64;
    }
    let nb = ph.s_lo.len() + ph.s_up.len();
    if nb > 0 {
        let mut c = 0.0;
        for (s, z) in ph
            .s_lo
            .iter()
            .zip(&ph.it.zl)
            .chain(ph.s_up.iter().zip(&ph.it.zu))
        {
            c += (s * z - mu).abs();
        }
        e += c / nb as f64;
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reversal_needs_an_opposite_direction() {
        assert!(reverses(&[1.0, 0.0], &[-1.0, 0.1]));
        assert!(!reverses(&[1.0, 0.0], &[0.0, 1.0]), "orthogonal");
        assert!(!reverses(&[1.0, 0.0], &[1.0, 0.0]), "same direction");
        assert!(!reverses(&[], &[-1.0, 0.0]), "no last step");
        assert!(!reverses(&[0.0, 0.0], &[-1.0, 0.0]), "zero step");
    }
}
