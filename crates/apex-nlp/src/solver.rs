//! The entry points: check the input, set up, run the original phase,
//! assemble the [`Solution`].

use std::cell::Cell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::error::SolverError;
use crate::eval::Evaluator;
use crate::kkt::cache::AnalysisCache;
use crate::kkt::inertia::PerturbParams;
use crate::kkt::pd::Refinement;
use crate::kkt::{FactorSettings, Kkt};
use crate::observe::{Control, IterRecord, NoObserver, Observer, Printer, ProblemInfo};
use crate::phase::{self, Context, End, Phase, unscaled_violation};
use crate::problem::{Multipliers, Nlp};
use crate::setup::{RowKind, Setup, read_problem};
use crate::solution::{Solution, Statistics};
use crate::{Settings, Status, init};

/// Solves `nlp` with `settings`; see [`solve_with_observer`].
pub fn solve(nlp: &dyn Nlp, settings: &Settings) -> Result<Solution, SolverError> {
    solve_with_observer(nlp, settings, &mut NoObserver)
}

/// Solves `nlp`, reporting every iterate to `observer` (and, if
/// `settings.print_level > 0`, to a [`Printer`] on stdout).
///
/// `Err` only for inconsistent input (settings, dimensions, structures,
/// bounds, warm-start multipliers); the outcome of the solve, including
/// failures, is [`Solution::status`].
///
/// The solve runs on a thread of the rayon pool: the calling thread if it
/// is one, else a worker of the global pool while the caller waits. The
/// parallel passes (the problem's evaluations if it parallelises them, the
/// two halves of each factorisation and solve) then split their work with
/// the thread that starts them; from any other thread each pass would be
/// handed to the pool and waited for, a round trip through the pool's
/// sleep and wake-up on every pass, hundreds per iteration. The arithmetic
/// is the same either way (no split depends on the thread), so are the
/// iterates. Measured with `apex solve --track
/// ../shared/tracks/Mugello.kappa.csv` (six runs each, alternating,
/// medians): ST-DQ 4.77 s from the main thread, 4.20 s on a worker; point
/// mass 0.278 / 0.256 s.
///
/// Called from outside the pool, the solve owns it, and with
/// [`Settings::active_wait`] one other worker polls for work for the whole
/// solve instead of sleeping between the parallel passes (see there).
/// Called from a pool thread (e.g. an ensemble's member) it does not: the
/// other threads have solves of their own.
pub fn solve_with_observer(
    nlp: &dyn Nlp,
    settings: &Settings,
    observer: &mut dyn Observer,
) -> Result<Solution, SolverError> {
    solve_on_pool(nlp, settings, observer, None)
}

/// As [`solve_with_observer`], reusing the symbolic analysis kept in
/// `cache` if the KKT matrix has its pattern, and keeping this solve's
/// analysis there for the next (see [`AnalysisCache`]). The iterates are
/// those of [`solve_with_observer`]: only the analysis's time is saved.
pub fn solve_with_cache(
    nlp: &dyn Nlp,
    settings: &Settings,
    observer: &mut dyn Observer,
    cache: &mut AnalysisCache,
) -> Result<Solution, SolverError> {
    solve_on_pool(nlp, settings, observer, Some(cache))
}

fn solve_on_pool(
    nlp: &dyn Nlp,
    settings: &Settings,
    observer: &mut dyn Observer,
    cache: Option<&mut AnalysisCache>,
) -> Result<Solution, SolverError> {
    if rayon::current_thread_index().is_some() {
        solve_here(nlp, settings, observer, cache)
    } else {
        let done = AtomicBool::new(false);
        rayon::scope(|scope| {
            if settings.active_wait && rayon::current_num_threads() > 1 {
                let done = &done;
                scope.spawn(move |_| poll_until(done));
            }
            // Set when the solve returns or unwinds: the scope waits for the
            // poller, which must not outlive a panic in a callback.
            let _done = SetOnDrop(&done);
            solve_here(nlp, settings, observer, cache)
        })
    }
}

/// Sets its flag when dropped.
struct SetOnDrop<'a>(&'a AtomicBool);

impl Drop for SetOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Release);
    }
}

thread_local! {
    /// Whether this thread is driving a solve (is inside [`solve_here`]).
    static DRIVING: Cell<bool> = const { Cell::new(false) };
}

/// Marks the current thread as driving a solve until dropped.
struct Driving(bool);

impl Driving {
    fn enter() -> Self {
        Self(DRIVING.replace(true))
    }
}

impl Drop for Driving {
    fn drop(&mut self) {
        DRIVING.set(self.0);
    }
}

/// Runs pool jobs as soon as they appear until `done`: the helper of
/// [`Settings::active_wait`]. A thread that drives a solve (its own
/// driver, or another solve's waiting for a pass) returns at once: it must
/// not be held here until this solve ends. So does the driver that runs
/// the job itself at the end of the scope (`done` is set by then).
fn poll_until(done: &AtomicBool) {
    if DRIVING.get() {
        return;
    }
    while !done.load(Ordering::Acquire) {
        if rayon::yield_now() != Some(rayon::Yield::Executed) {
            // Give the core to any other runnable thread (e.g. another
            // process's solve): a pure spin made two `apex solve` processes
            // side by side 35 % slower (see `Settings::active_wait`).
            std::thread::yield_now();
        }
    }
}

fn solve_here(
    nlp: &dyn Nlp,
    settings: &Settings,
    observer: &mut dyn Observer,
    mut cache: Option<&mut AnalysisCache>,
) -> Result<Solution, SolverError> {
    let _driving = Driving::enter();
    let start = Instant::now();
    settings.validate()?;
    let setup = read_problem(nlp, settings.bound_infinity)?;
    let warm = if settings.warm_start_init_point {
        Some(check_multipliers(nlp, &setup)?)
    } else {
        None
    };
    let mut la = Statistics::default();
    // The Jacobian at the starting point chooses the 2 x 2 pivot pairs (a
    // failed or non-finite evaluation: no pairs; the solve reports it
    // later), evaluated only if the factorisation tries pairs.
    let mut jac0 = || {
        if !settings.linsolve_pivot_pairs {
            return None;
        }
        let mut jac = vec![0.0; setup.jac_rows.len()];
        let ok =
            nlp.jacobian_values(&setup.x0, &mut jac).is_ok() && jac.iter().all(|v| v.is_finite());
        ok.then_some(jac)
    };
    let kkt = Kkt::new(
        &setup,
        FactorSettings {
            mode: settings.linsolve_mode,
            threads: settings.linsolve_threads,
            offer_pairs: settings.linsolve_pivot_pairs,
        },
        &mut jac0,
        &mut la,
        cache.as_deref_mut(),
    )?;
    let mut fan = Fanout {
        printer: (settings.print_level > 0).then(|| Printer::stdout(settings.print_level)),
        user: observer,
    };
    let info = ProblemInfo {
        n: setup.n_full,
        m: setup.m,
        n_fixed: setup.n_fixed(),
        m_equality: setup
            .row_kind
            .iter()
            .filter(|k| **k == RowKind::Equality)
            .count(),
        m_inequality: setup
            .row_kind
            .iter()
            .filter(|k| **k == RowKind::Inequality)
            .count(),
        kkt_dim: kkt.dim(),
        kkt_nnz: kkt.nnz(),
        factor_nnz: kkt.nnz_factor(),
        objective_scaling: 1.0,
    };
    let ev = Evaluator::new(
        nlp,
        setup.x0.clone(),
        setup.free.clone(),
        setup.m,
        setup.jac_rows.clone(),
    );
    let mut ctx = Context {
        s: settings,
        setup: &setup,
        ev,
        kkt,
        la,
        observer: &mut fan,
        start,
        iter: 0,
        resto_iters: 0,
        refine: Refinement {
            min_steps: settings.linsolve_min_refinement_steps,
            max_steps: settings.linsolve_max_refinement_steps,
            ratio_max: settings.linsolve_residual_ratio_max,
            ratio_singular: settings.linsolve_residual_ratio_singular,
        },
        perturb_params: PerturbParams {
            first: settings.reg_first_hessian_perturbation,
            min: settings.reg_min_hessian_perturbation,
            max: settings.reg_max_hessian_perturbation,
            dc_bar: settings.reg_jacobian_perturbation,
            dc_exp: settings.reg_jacobian_perturbation_exponent,
            unperturbed_period: settings.reg_unperturbed_trial_period,
            retry_last: settings.reg_retry_last_perturbation,
            decrease: settings.reg_hessian_perturbation_decrease,
        },
    };
    let solution = if setup.free.is_empty() {
        ctx.observer.on_start(&info);
        all_fixed(&mut ctx)
    } else {
        match init::original_phase(&mut ctx, warm.as_ref()) {
            Ok(mut ph) => {
                let info = ProblemInfo {
                    objective_scaling: ctx.ev.obj_scale,
                    ..info
                };
                ctx.observer.on_start(&info);
                let end = phase::run(&mut ctx, &mut ph);
                build_solution(&mut ctx, end, &mut ph)
            }
            Err(end) => {
                ctx.observer.on_start(&info);
                failed_start(&mut ctx, end)
            }
        }
    };
    ctx.observer.on_finish(&solution);
    if let (Some(cache), Some(kept)) = (cache, ctx.kkt.into_kept()) {
        cache.keep(kept);
    }
    Ok(solution)
}

/// Printer plus the caller's observer.
struct Fanout<'a> {
    printer: Option<Printer<std::io::Stdout>>,
    user: &'a mut dyn Observer,
}

impl Observer for Fanout<'_> {
    fn on_start(&mut self, info: &ProblemInfo) {
        if let Some(p) = &mut self.printer {
            p.on_start(info);
        }
        self.user.on_start(info);
    }
    fn on_iter(&mut self, r: &IterRecord, x: &[f64]) -> Control {
        if let Some(p) = &mut self.printer {
            p.on_iter(r, x);
        }
        self.user.on_iter(r, x)
    }
    fn on_finish(&mut self, s: &Solution) {
        if let Some(p) = &mut self.printer {
            p.on_finish(s);
        }
        self.user.on_finish(s);
    }
}

fn check_multipliers(nlp: &dyn Nlp, setup: &Setup) -> Result<Multipliers, SolverError> {
    let m = nlp.initial_multipliers().ok_or_else(|| {
        SolverError::InitialMultipliers(
            "warm_start_init_point is set but initial_multipliers() returned None".into(),
        )
    })?;
    let check = |name: &str, len: usize, want: usize| {
        if len == want {
            Ok(())
        } else {
            Err(SolverError::InitialMultipliers(format!(
                "{name} has length {len}, expected {want}"
            )))
        }
    };
    check("lambda", m.lambda.len(), setup.m)?;
    check("z_lower", m.z_lower.len(), setup.n_full)?;
    check("z_upper", m.z_upper.len(), setup.n_full)?;
    for (name, v) in [
        ("lambda", &m.lambda),
        ("z_lower", &m.z_lower),
        ("z_upper", &m.z_upper),
    ] {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(SolverError::InitialMultipliers(format!(
                "{name}[{i}] = {} is not finite",
                v[i]
            )));
        }
    }
    Ok(m)
}

fn status_of(end: End) -> Status {
    match end {
        End::Converged => Status::Converged,
        End::Acceptable => Status::Acceptable,
        End::IterationLimit => Status::IterationLimit,
        End::TimeLimit => Status::TimeLimit,
        End::UserStop => Status::UserStop,
        End::NumericalError => Status::NumericalError,
        End::LocallyInfeasible => Status::LocallyInfeasible,
        End::RestorationFailed | End::Returned => Status::RestorationFailed,
        End::EvaluationError => Status::EvaluationError,
    }
}

fn finish_stats(ctx: &Context<'_>) -> Statistics {
    let mut st = ctx.la;
    ctx.ev.merge_stats(&mut st);
    st.restoration_iterations = ctx.resto_iters;
    st.total_time = ctx.start.elapsed();
    st
}

/// IPOPT's `honor_original_bounds`: the relaxed bounds (Sec. 3.5) may leave
/// the final point outside the user's bounds by about `bound_relax_factor`;
/// project it back and re-evaluate `f` and `g` there.
fn honor_original_bounds(ctx: &mut Context<'_>, ph: &mut Phase) {
    let setup = ctx.setup;
    let n = ph.lay.n;
    let mut moved = false;
    for (k, &j) in setup.free.iter().enumerate() {
        let v = ph.it.w[k].clamp(setup.x_l[j], setup.x_u[j]);
        if v.to_bits() != ph.it.w[k].to_bits() {
            ph.it.w[k] = v;
            moved = true;
        }
    }
    if moved {
        let x = ph.it.w[..n].to_vec();
        let mut c = vec![0.0; setup.m];
        if let (Ok(f), Ok(())) = (ctx.ev.objective(&x), ctx.ev.constraints(&x, &mut c)) {
            ph.cur.f = f;
            ph.cur.c = c;
        }
    }
}

fn build_solution(ctx: &mut Context<'_>, end: End, ph: &mut Phase) -> Solution {
    let res = ph.residuals(&ctx.kkt);
    if !ph.is_restoration() {
        honor_original_bounds(ctx, ph);
    }
    let setup = ctx.setup;
    let n = ph.lay.n;
    let sf = ctx.ev.obj_scale;
    let sc = ctx.ev.con_scale.clone();
    let x = ctx.ev.full_point(&ph.it.w[..n]).to_vec();
    let mut lambda = vec![0.0; setup.m];
    for i in 0..setup.m {
        if ph.lay.row_active[i] {
            lambda[i] = ph.it.y[i] * sc[i] / sf;
        }
    }
    let mut z_lower = vec![0.0; setup.n_full];
    let mut z_upper = vec![0.0; setup.n_full];
    for (k, &j) in ph.lay.lo_idx.iter().enumerate() {
        if j < n {
            z_lower[setup.free[j]] = ph.it.zl[k] / sf;
        }
    }
    for (k, &j) in ph.lay.up_idx.iter().enumerate() {
        if j < n {
            z_upper[setup.free[j]] = ph.it.zu[k] / sf;
        }
    }
    if setup.n_fixed() > 0 {
        fixed_multipliers(ctx, &x, &lambda, &mut z_lower, &mut z_upper);
    }
    let constraints: Vec<f64> = ph.cur.c.iter().zip(&sc).map(|(c, s)| c / s).collect();
    Solution {
        status: status_of(end),
        lambda,
        z_lower,
        z_upper,
        objective: ph.cur.f / sf,
        primal_infeasibility: unscaled_violation(setup, &sc, &ph.cur.c),
        dual_infeasibility: res.inf_du / sf,
        complementarity: res.compl / sf,
        constraints,
        kkt_error: res.e0,
        mu: ph.mu,
        iterations: ctx.iter,
        objective_scaling: sf,
        stats: finish_stats(ctx),
        x,
    }
}

/// Multipliers of fixed variables from the Lagrangian gradient.
fn fixed_multipliers(
    ctx: &mut Context<'_>,
    x: &[f64],
    lambda: &[f64],
    z_lower: &mut [f64],
    z_upper: &mut [f64],
) {
    let setup = ctx.setup;
    let free: Vec<f64> = setup.free.iter().map(|&j| x[j]).collect();
    let Ok(g) = ctx.ev.gradient_full(&free) else {
        return;
    };
    let mut r = g.to_vec();
    let mut jac = vec![0.0; setup.jac_rows.len()];
    if ctx.ev.jacobian_raw(&free, &mut jac).is_err() {
        return;
    }
    for ((&i, &j), v) in setup.jac_rows.iter().zip(&setup.jac_cols).zip(&jac) {
        r[j] += v * lambda[i];
    }
    for j in 0..setup.n_full {
        if setup.free_of[j] == crate::setup::NONE {
            z_lower[j] = r[j].max(0.0);
            z_upper[j] = (-r[j]).max(0.0);
        }
    }
}

fn failed_start(ctx: &mut Context<'_>, end: End) -> Solution {
    let setup = ctx.setup;
    Solution {
        status: status_of(end),
        x: setup.x0.clone(),
        lambda: vec![0.0; setup.m],
        z_lower: vec![0.0; setup.n_full],
        z_upper: vec![0.0; setup.n_full],
        objective: f64::NAN,
        constraints: vec![f64::NAN; setup.m],
        primal_infeasibility: f64::NAN,
        dual_infeasibility: f64::NAN,
        complementarity: f64::NAN,
        kkt_error: f64::NAN,
        mu: ctx.s.mu_init,
        iterations: 0,
        objective_scaling: ctx.ev.obj_scale,
        stats: finish_stats(ctx),
    }
}

/// Every variable is fixed: evaluate and check feasibility.
fn all_fixed(ctx: &mut Context<'_>) -> Solution {
    let setup = ctx.setup;
    let f = ctx.ev.objective(&[]);
    let mut c = vec![0.0; setup.m];
    let g = ctx.ev.constraints(&[], &mut c);
    let (Ok(f), Ok(())) = (f, g) else {
        return failed_start(ctx, End::EvaluationError);
    };
    let viol = unscaled_violation(setup, &ctx.ev.con_scale, &c);
    let status = if viol <= ctx.s.tol_constr_viol {
        Status::Converged
    } else {
        Status::LocallyInfeasible
    };
    let mut z_lower = vec![0.0; setup.n_full];
    let mut z_upper = vec![0.0; setup.n_full];
    let lambda = vec![0.0; setup.m];
    let x = setup.x0.clone();
    fixed_multipliers(ctx, &x, &lambda, &mut z_lower, &mut z_upper);
    Solution {
        status,
        x,
        lambda,
        z_lower,
        z_upper,
        objective: f,
        constraints: c,
        primal_infeasibility: viol,
        dual_infeasibility: 0.0,
        complementarity: 0.0,
        kkt_error: viol,
        mu: 0.0,
        iterations: 0,
        objective_scaling: 1.0,
        stats: finish_stats(ctx),
    }
}
