//! Updating the barrier parameter `mu`.
//!
//! * Monotone (Fiacco-McCormick): when the barrier problem is solved to
//!   `E_mu <= kappa_epsilon mu`, set `mu <- max(mu_floor, min(kappa_mu mu,
//!   mu^theta_mu))` (the paper's `mu_floor = tol/10`; apex takes IPOPT's
//!   refinement, see `monotone_floor`) and `tau <- max(tau_min, 1 - mu)`, possibly several times
//!   in one iteration; reset the filter (Waechter and Biegler 2006, eqs. (7),
//!   (8), Sec. 3.2).
//! * Adaptive: in *free mode* `mu = sigma * avg(s z)` with the LOQO rule
//!   `sigma = 0.1 min(0.05 (1 - xi)/xi, 2)^3`, `xi = min(s z)/avg(s z)`
//!   (Nocedal, Waechter and Waltz 2009, "Adaptive barrier update strategies
//!   for nonlinear interior methods", SIAM J. Optim. 19, eq. (3.6)). Free mode
//!   lasts while the optimality error `E_0` decreases by the factor
//!   `mu_adaptive_kkt_red_fact` relative to the largest of the last
//!   `mu_adaptive_ref_iters` free-mode values (their "KKT-error"
//!   globalisation, Sec. 4); otherwise the solver falls back to monotone
//!   mode from `mu = mu_adaptive_monotone_init_factor * avg(s z)` and
//!   returns to free mode once that progress test passes again. Since `mu`
//!   changes every free iteration, the filter is reset each time.

use crate::phase::{Context, End, Phase, Residuals};
use crate::restoration;

/// Adaptive-mode state.
#[derive(Clone, Debug)]
pub(crate) struct MuControl {
    adaptive: bool,
    free_mode: bool,
    refs: Vec<f64>,
    next_ref: usize,
    mu_max: f64,
    initialised: bool,
}

impl MuControl {
    pub fn new(adaptive: bool) -> Self {
        Self {
            adaptive,
            free_mode: true,
            refs: Vec::new(),
            next_ref: 0,
            mu_max: f64::INFINITY,
            initialised: false,
        }
    }

    fn progress(&self, e: f64, red: f64, l_max: usize) -> bool {
        if self.refs.len() < l_max {
            return true;
        }
        let worst = self.refs.iter().fold(0.0_f64, |m, &v| m.max(v));
        e <= red * worst
    }

    fn remember(&mut self, e: f64, l_max: usize) {
        if self.refs.len() < l_max {
            self.refs.push(e);
        } else {
            self.refs[self.next_ref] = e;
            self.next_ref = (self.next_ref + 1) % l_max;
        }
    }
}

fn set_mu(ctx: &Context<'_>, ph: &mut Phase, mu: f64) {
    // Exact comparison: an unchanged mu must not reset the filter.
    if mu.to_bits() != ph.mu.to_bits() {
        ph.mu = mu;
        ph.tau = ctx.s.mu_tau_min.max(1.0 - mu);
        ph.filter.reset();
        ph.ls.on_filter_reset();
        restoration::on_mu_change(ph);
    }
}

/// Monotone decrease loop; `floor` is the smallest admissible `mu`.
fn monotone(ctx: &Context<'_>, ph: &mut Phase, res: &Residuals, floor: f64) -> Result<(), End> {
    let s = ctx.s;
    loop {
        let solved = ph.e_mu(res, ph.mu) <= s.mu_barrier_tol_factor * ph.mu;
        if s.print_level >= 4 {
            let (du, pr, co) = ph.e_mu_parts(res, ph.mu);
            println!(
                "  E_mu parts: dual {du:.3e} primal {pr:.3e} compl {co:.3e} (target {:.3e})",
                s.mu_barrier_tol_factor * ph.mu
            );
        }
        if !(solved || ph.tiny_step) {
            return Ok(());
        }
        let new = floor.max(
            (s.mu_linear_decrease_factor * ph.mu).min(ph.mu.powf(s.mu_superlinear_decrease_power)),
        );
        if new >= ph.mu {
            if ph.tiny_step {
                // IPOPT's STOP_AT_TINY_STEP: no progress is possible.
                return Err(if res.e0 <= s.tol_acceptable {
                    End::Acceptable
                } else {
                    End::NumericalError
                });
            }
            return Ok(());
        }
        ph.tiny_step = false;
        set_mu(ctx, ph, new);
    }
}

/// Smallest `mu` of the monotone rule: IPOPT's `min(tol, compl_inf_tol) /
/// (barrier_tol_factor + 1)`, with `compl_inf_tol` (a test on the
/// unscaled complementarity) converted to the scaled problem. The barrier
/// problem of that `mu`, solved to `kappa_eps mu`, then meets the overall
/// tolerance and the absolute complementarity test. (The paper's `tol / 10`
/// stalls at a `mu` whose complementarity fails `tol_compl_inf` whenever
/// `tol` is loose, e.g. for the intermediate stages of a homotopy.)
fn monotone_floor(ctx: &Context<'_>) -> f64 {
    let s = ctx.s;
    s.tol.min(s.tol_compl_inf * ctx.ev.obj_scale) / (s.mu_barrier_tol_factor + 1.0)
}

/// Updates `mu` (and `tau`) at the start of an iteration.
pub(crate) fn update(ctx: &Context<'_>, ph: &mut Phase, res: &Residuals) -> Result<(), End> {
    let s = ctx.s;
    let n_bounds = ph.it.zl.len() + ph.it.zu.len();
    if !ph.mu_ctl.adaptive || n_bounds == 0 {
        return monotone(ctx, ph, res, monotone_floor(ctx));
    }
    let l_max = s.mu_adaptive_ref_iters as usize;
    let red = s.mu_adaptive_kkt_red_fact;
    let floor = s.mu_min;
    if !ph.mu_ctl.initialised {
        ph.mu_ctl.initialised = true;
        ph.mu_ctl.mu_max = s.mu_max_fact * res.avg_compl.max(s.mu_init);
    }
    let e = res.e0;
    let ctl = &mut ph.mu_ctl;
    if ctl.free_mode {
        if !ctl.progress(e, red, l_max) {
            ctl.free_mode = false;
            let mu = (s.mu_adaptive_monotone_init_factor * res.avg_compl).clamp(floor, ctl.mu_max);
            set_mu(ctx, ph, mu);
            return Ok(());
        }
        ctl.remember(e, l_max);
    } else if ctl.progress(e, red, l_max) {
        ctl.free_mode = true;
        ctl.remember(e, l_max);
    } else {
        return monotone(ctx, ph, res, floor);
    }
    // LOQO oracle.
    let xi = if res.avg_compl > 0.0 {
        (res.min_compl / res.avg_compl).clamp(1e-300, 1.0)
    } else {
        1.0
    };
    let sigma = 0.1 * (0.05 * (1.0 - xi) / xi).min(2.0).powi(3);
    let mu = (sigma * res.avg_compl).clamp(floor, ph.mu_ctl.mu_max);
    if ph.tiny_step && mu >= ph.mu {
        return monotone(ctx, ph, res, floor);
    }
    ph.tiny_step = false;
    set_mu(ctx, ph, mu);
    Ok(())
}
