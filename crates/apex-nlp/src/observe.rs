//! Observing a solve: argmin-style hooks with no-op defaults, fed the
//! quantities of IPOPT's iteration summary (`intermediate_callback`).

use std::io::Write;
use std::time::{Duration, Instant};

use crate::{Solution, Status};

/// Sizes of the problem as the solver sees it, given to [`Observer::on_start`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProblemInfo {
    /// Number of variables of the problem.
    pub n: usize,
    /// Number of constraints.
    pub m: usize,
    /// Variables fixed by equal bounds (removed from the iteration).
    pub n_fixed: usize,
    /// Equality constraints.
    pub m_equality: usize,
    /// Inequality constraints (each gets a slack variable).
    pub m_inequality: usize,
    /// Dimension of the factorised KKT matrix.
    pub kkt_dim: usize,
    /// Stored entries of the upper triangle of the KKT matrix.
    pub kkt_nnz: usize,
    /// Stored entries of its `L` factor.
    pub factor_nnz: usize,
    /// Objective scaling factor `s_f`.
    pub objective_scaling: f64,
}

/// One row of the iteration table, for the iterate reached at `iter`
/// (the step quantities describe the step that led to it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterRecord {
    /// Iteration number (0 = starting point).
    pub iter: u32,
    /// Unscaled objective of the original problem (NaN if unknown).
    pub objective: f64,
    /// Unscaled constraint violation (max-norm).
    pub inf_pr: f64,
    /// Scaled dual infeasibility (max-norm).
    pub inf_du: f64,
    /// Barrier parameter.
    pub mu: f64,
    /// Max-norm of the primal step.
    pub d_norm: f64,
    /// Hessian regularisation `delta_w` used for the step.
    pub delta_w: f64,
    /// Primal step size.
    pub alpha_pr: f64,
    /// Dual step size.
    pub alpha_du: f64,
    /// Number of line-search trial points.
    pub ls_trials: u32,
    /// The iterate belongs to the feasibility restoration phase.
    pub restoration: bool,
    /// Whether the step was accepted by the filter as an "f-type" (objective
    /// decrease, Armijo) step; `false` for "h-type" (infeasibility) steps.
    pub f_type: bool,
    /// A second-order correction was used.
    pub soc: bool,
}

/// What an observer asks the solver to do next.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Control {
    /// Carry on.
    #[default]
    Continue,
    /// Stop now with [`Status::UserStop`].
    Stop,
}

/// Hooks called by [`crate::solve_with_observer`]. All have no-op defaults.
///
/// `Send` because the solve runs on a thread of the rayon pool
/// ([`crate::solve_with_observer`]), which calls the observer.
pub trait Observer: Send {
    /// Once, after setup and before iteration 0.
    fn on_start(&mut self, _info: &ProblemInfo) {}
    /// Once per iterate, with the current primal point (length `n`,
    /// fixed variables included).
    fn on_iter(&mut self, _record: &IterRecord, _x: &[f64]) -> Control {
        Control::Continue
    }
    /// Once, with the final solution.
    fn on_finish(&mut self, _solution: &Solution) {}
}

/// The observer that does nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoObserver;

impl Observer for NoObserver {}

/// Fans out to two observers (nest for more); stops if either asks to.
impl<A: Observer, B: Observer> Observer for (A, B) {
    fn on_start(&mut self, info: &ProblemInfo) {
        self.0.on_start(info);
        self.1.on_start(info);
    }
    fn on_iter(&mut self, record: &IterRecord, x: &[f64]) -> Control {
        let a = self.0.on_iter(record, x);
        let b = self.1.on_iter(record, x);
        if a == Control::Stop || b == Control::Stop {
            Control::Stop
        } else {
            Control::Continue
        }
    }
    fn on_finish(&mut self, solution: &Solution) {
        self.0.on_finish(solution);
        self.1.on_finish(solution);
    }
}

/// Records the wall time of every step: from one iterate's report to the
/// next (restoration iterations included).
///
/// Why: the solve's total time mixes one-off work (setup, the symbolic
/// analysis, the first evaluations, the first factorisation touching the
/// factor's memory) with the cost of an iteration, and only the latter
/// should grow linearly with the problem's size. [`StepClock::steady`]
/// leaves out the first steps; the `nlp` bench reports it per iteration.
#[derive(Clone, Debug, Default)]
pub struct StepClock {
    last: Option<Instant>,
    steps: Vec<Duration>,
}

impl StepClock {
    /// The steps of the solve observed last, in order; empty before a solve.
    pub fn steps(&self) -> &[Duration] {
        &self.steps
    }

    /// The steps after the first `skip` (the warm-up of the solve).
    pub fn steady(&self, skip: usize) -> &[Duration] {
        &self.steps[skip.min(self.steps.len())..]
    }
}

impl Observer for StepClock {
    fn on_start(&mut self, _info: &ProblemInfo) {
        self.steps.clear();
        self.last = Some(Instant::now());
    }
    fn on_iter(&mut self, record: &IterRecord, _x: &[f64]) -> Control {
        let now = Instant::now();
        // Iteration 0's report closes the evaluation of the starting point,
        // not a step.
        if let (Some(t), true) = (self.last, record.iter > 0) {
            self.steps.push(now - t);
        }
        self.last = Some(now);
        Control::Continue
    }
}

/// Prints an IPOPT-like iteration table and summary to a writer.
///
/// `level` as [`crate::Settings::print_level`]: 1 = summary, 2 = + table.
pub struct Printer<W: Write> {
    out: W,
    level: u8,
}

impl Printer<std::io::Stdout> {
    /// A printer on stdout.
    pub fn stdout(level: u8) -> Self {
        Self {
            out: std::io::stdout(),
            level,
        }
    }
}

impl<W: Write> Printer<W> {
    /// A printer on any writer (e.g. a `Vec<u8>` in tests, a log file).
    pub fn new(out: W, level: u8) -> Self {
        Self { out, level }
    }

    /// Gives the writer back.
    pub fn into_inner(self) -> W {
        self.out
    }
}

fn lg(v: f64) -> String {
    if v > 0.0 {
        format!("{:5.1}", v.log10())
    } else {
        "    -".to_owned()
    }
}

impl<W: Write + Send> Observer for Printer<W> {
    fn on_start(&mut self, info: &ProblemInfo) {
        if self.level >= 2 {
            // Output errors are deliberately ignored: printing must never
            // change the outcome of a solve.
            let _ = writeln!(
                self.out,
                "apex-nlp: n = {} ({} fixed), m = {} ({} eq, {} ineq), KKT {} x {} with {} nnz, L {} nnz, s_f = {:.2e}",
                info.n,
                info.n_fixed,
                info.m,
                info.m_equality,
                info.m_inequality,
                info.kkt_dim,
                info.kkt_dim,
                info.kkt_nnz,
                info.factor_nnz,
                info.objective_scaling
            );
        }
    }

    fn on_iter(&mut self, r: &IterRecord, _x: &[f64]) -> Control {
        if self.level >= 2 {
            if r.iter.is_multiple_of(10) {
                let _ = writeln!(
                    self.out,
                    "iter    objective    inf_pr   inf_du lg(mu)  ||d||  lg(rg) alpha_du alpha_pr  ls"
                );
            }
            let kind = if r.iter == 0 {
                ' '
            } else if r.soc {
                if r.f_type { 'F' } else { 'H' }
            } else if r.f_type {
                'f'
            } else {
                'h'
            };
            let _ = writeln!(
                self.out,
                "{:4}{} {:14.7e} {:8.2e} {:8.2e} {} {:8.2e} {} {:8.2e} {:8.2e}{} {:2}",
                r.iter,
                if r.restoration { 'r' } else { ' ' },
                r.objective,
                r.inf_pr,
                r.inf_du,
                lg(r.mu),
                r.d_norm,
                lg(r.delta_w),
                r.alpha_du,
                r.alpha_pr,
                kind,
                r.ls_trials
            );
        }
        Control::Continue
    }

    fn on_finish(&mut self, s: &Solution) {
        if self.level >= 1 {
            let st = &s.stats;
            let _ = writeln!(
                self.out,
                "apex-nlp: {} ({:?}) after {} iterations ({} in restoration), f = {:.10e}, \
                 inf_pr = {:.2e}, inf_du = {:.2e}, compl = {:.2e}",
                s.status,
                s.status,
                s.iterations,
                st.restoration_iterations,
                s.objective,
                s.primal_infeasibility,
                s.dual_infeasibility,
                s.complementarity
            );
            let _ = writeln!(
                self.out,
                "  time {:.3} s: functions {:.3} s (f {} / g {} / grad {} / jac {} / hess {} calls), \
                 linear algebra {:.3} s ({} factorisations {:.3} s, {} solves {:.3} s, {} residuals {:.3} s, \
                 symbolic {:.3} s{}){}",
                st.total_time.as_secs_f64(),
                st.function_time().as_secs_f64(),
                st.objective.count,
                st.constraints.count,
                st.gradient.count,
                st.jacobian.count,
                st.hessian.count,
                st.linear_algebra_time().as_secs_f64(),
                st.factorization.count,
                st.factorization.time.as_secs_f64(),
                st.solve.count,
                st.solve.time.as_secs_f64(),
                st.residual.count,
                st.residual.time.as_secs_f64(),
                st.symbolic.time.as_secs_f64(),
                if st.analysis_reused { ", reused" } else { "" },
                match st.rank_one_corrections {
                    0 => String::new(),
                    k => format!(", {k} rank-one corrections"),
                }
            );
            if s.status == Status::LocallyInfeasible {
                let _ = writeln!(self.out, "  the problem appears to be locally infeasible");
            }
        }
    }
}
