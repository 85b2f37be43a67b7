//! A primal-dual interior-point solver for large sparse nonlinear programs.
//!
//! # Problem
//!
//! ```text
//! minimise    f(x)                       x in R^n
//! subject to  g_l <= g(x) <= g_u         (m general constraints)
//!             x_l <=  x   <= x_u
//! ```
//!
//! with `f`, `g` twice continuously differentiable, any bound possibly
//! infinite, `g_l[i] == g_u[i]` an equality and `x_l[j] == x_u[j]` a fixed
//! variable. The problem is handed over as an [`Nlp`] (structure once,
//! values many times; exact first and second derivatives, sparse, the
//! Hessian of the Lagrangian as its lower triangle).
//!
//! # Algorithm
//!
//! The method is the one of IPOPT, following A. Waechter and L. T. Biegler,
//! "On the implementation of an interior-point filter line-search algorithm
//! for large-scale nonlinear programming", *Math. Program.* 106 (2006) 25-57
//! (cited as WB06):
//!
//! * **Reformulation.** Fixed variables are removed; each inequality gets a
//!   slack, `g_i(x) - s_i = 0`, `g_l <= s <= g_u` (WB06 Sec. 3.4); objective
//!   and constraints are scaled so that their gradients at the start have
//!   max-norm at most 100 (Sec. 3.8); bounds are relaxed by `1e-8`
//!   relative (Sec. 3.5) and the final point is projected back into them.
//! * **Barrier subproblems** `min f - mu sum ln(slacks)` with a linear
//!   damping term for one-sided bounds (Sec. 3.7), solved by Newton's method
//!   on the primal-dual equations (eqs. (4), (11)). The barrier parameter is
//!   driven to zero by the monotone rule (eq. (7), the default) or the
//!   adaptive LOQO rule with a KKT-error safeguard (Nocedal, Waechter and
//!   Waltz, *SIAM J. Optim.* 19 (2009)); see [`MuStrategy`].
//! * **Linear algebra.** Bound multipliers and slacks are eliminated, so the
//!   factorised matrix is the `(n + m)` square augmented system
//!   `[W + Sigma + dw I, J^T; J, -dc I - D]` (eq. (13)); an unpivoted sparse
//!   `L D L^T` (apex's own multifrontal factorisation by default, faer's as
//!   the alternative: [`linsolve::FactorMode`]) with a fill-reducing
//!   ordering and a symbolic analysis computed once per solve (or kept
//!   from an earlier solve of the same pattern: [`AnalysisCache`]) gives the
//!   inertia from the signs of `D` (and, where the multifrontal backend
//!   pairs a constraint row with a variable in a static `2 x 2` pivot,
//!   from the block's determinant: [`Settings::linsolve_pivot_pairs`]). Wrong inertia or
//!   singularity is corrected by IPOPT's `delta_w`/`delta_c` heuristic
//!   (Sec. 3.1, Algorithm IC; optionally the last step's `delta_w` is
//!   retried before it grows: [`Settings::reg_retry_last_perturbation`]);
//!   every solve is checked, and refined if needed,
//!   on the full primal-dual system. Why an unpivoted factorisation is sound
//!   here is explained in [`kkt`].
//! * **Globalisation.** A backtracking line search with the filter of
//!   Sec. 2.3 (switching condition (19), Armijo condition (20), sufficient
//!   decrease (18), minimal step (23)), second-order corrections (Sec. 2.4),
//!   the fraction-to-the-boundary rule (eqs. (8), (15)) with
//!   `tau = max(0.99, 1 - mu)`, the multiplier safeguard `kappa_sigma`
//!   (eq. (16)), and a feasibility restoration phase that minimises the l1
//!   violation with a proximity term (Sec. 3.3, eqs. (29)-(30)) by the same
//!   interior-point loop. A point where restoration converges without
//!   becoming feasible is reported as [`Status::LocallyInfeasible`].
//!   Around the search, IPOPT's heuristics: the watchdog procedure
//!   (Sec. 3.2), soft restoration steps before the restoration phase,
//!   filter resets and tiny steps (`linesearch` module). One deviation
//!   from IPOPT: a second-order correction is also tried when a full step
//!   is acceptable but reverses the last direction without reducing the
//!   infeasibility (`Settings::ls_soc_on_accept`), which ends the
//!   two-cycles of full Newton steps seen on lap-time problems.
//! * **Evaluation errors.** [`EvalError`] or a non-finite value at a trial
//!   point cuts the step back; at the starting point the solve ends with
//!   [`Status::EvaluationError`].
//! * **Termination.** The scaled optimality error `E_0` of eq. (5) below
//!   `tol` (with IPOPT's unscaled tolerances), or the acceptable level for
//!   several iterations in a row.
//!
//! Function values are computed at trial points, derivatives (gradient,
//! Jacobian, one Hessian) only at accepted points. Nothing is allocated in
//! the iteration loop apart from the restoration phase's own buffers.
//!
//! # Threads
//!
//! The solve runs on a thread of the rayon pool ([`solve_with_observer`]
//! moves it onto a worker of the global pool when it is called from
//! elsewhere), so the parallel passes (the two halves of each
//! factorisation and solve, see [`Settings::linsolve_threads`], and the
//! problem's own evaluations if it parallelises them) share their work
//! with the thread that starts them. Called from outside the pool, the
//! solve also keeps one other worker polling for those passes instead of
//! sleeping between them ([`Settings::active_wait`]). The iterates do not
//! depend on the number of threads in the pool or on the polling
//! (`linsolve_threads = 1`, the sequential factorisation, rounds
//! differently).
//!
//! # Example
//!
//! Project `(1, 2)` onto `{x >= 0, x1 + x2 <= 2}`:
//!
//! ```
//! use apex_nlp::{Dims, EvalError, Nlp, Settings, Status, solve};
//!
//! struct Projection;
//!
//! impl Nlp for Projection {
//!     fn dims(&self) -> Dims {
//!         Dims { n: 2, m: 1, nnz_jacobian: 2, nnz_hessian: 2 }
//!     }
//!     fn bounds(&self, xl: &mut [f64], xu: &mut [f64], gl: &mut [f64], gu: &mut [f64]) {
//!         xl.fill(0.0);
//!         xu.fill(f64::INFINITY);
//!         gl[0] = f64::NEG_INFINITY;
//!         gu[0] = 2.0;
//!     }
//!     fn initial_point(&self, x: &mut [f64]) {
//!         x.fill(0.0);
//!     }
//!     fn jacobian_structure(&self, rows: &mut [usize], cols: &mut [usize]) {
//!         rows.copy_from_slice(&[0, 0]);
//!         cols.copy_from_slice(&[0, 1]);
//!     }
//!     fn hessian_structure(&self, rows: &mut [usize], cols: &mut [usize]) {
//!         rows.copy_from_slice(&[0, 1]); // the diagonal: lower triangle
//!         cols.copy_from_slice(&[0, 1]);
//!     }
//!     fn objective(&self, x: &[f64]) -> Result<f64, EvalError> {
//!         Ok((x[0] - 1.0).powi(2) + (x[1] - 2.0).powi(2))
//!     }
//!     fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
//!         g[0] = 2.0 * (x[0] - 1.0);
//!         g[1] = 2.0 * (x[1] - 2.0);
//!         Ok(())
//!     }
//!     fn constraints(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
//!         g[0] = x[0] + x[1];
//!         Ok(())
//!     }
//!     fn jacobian_values(&self, _x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
//!         v.copy_from_slice(&[1.0, 1.0]);
//!         Ok(())
//!     }
//!     fn hessian_values(
//!         &self,
//!         _x: &[f64],
//!         obj_factor: f64,
//!         _lambda: &[f64],
//!         v: &mut [f64],
//!     ) -> Result<(), EvalError> {
//!         v.copy_from_slice(&[2.0 * obj_factor, 2.0 * obj_factor]);
//!         Ok(())
//!     }
//! }
//!
//! let solution = solve(&Projection, &Settings::default())?;
//! assert_eq!(solution.status, Status::Converged);
//! assert!((solution.x[0] - 0.5).abs() < 1e-7 && (solution.x[1] - 1.5).abs() < 1e-7);
//! assert!((solution.lambda[0] - 1.0).abs() < 1e-6); // L = f + lambda g
//! # Ok::<(), apex_nlp::SolverError>(())
//! ```
//!
//! Settings deserialise from TOML/JSON with defaults for every missing field
//! ([`Settings`]); [`solve_with_observer`] reports every iterate to an
//! [`Observer`] (print level 2 adds an IPOPT-style table on stdout);
//! [`Solution::stats`] splits the time into callbacks and linear algebra.
//!
//! # Modules
//!
//! `problem` (the [`Nlp`] interface), `settings`, `solver` (entry points),
//! `phase` (the iteration loop), `step` (direction and filter line search),
//! `barrier` (`mu` updates), `restoration`, `init` (starting point,
//! scaling), [`kkt`] (the Newton system, inertia correction, refinement),
//! [`linsolve`] (the only place that knows faer).
#![warn(missing_docs)]
#![deny(clippy::float_cmp)]
// Index loops over several parallel arrays read like the formulas they
// implement; iterator zips of four arrays would not.
#![allow(clippy::needless_range_loop)]

mod barrier;
mod error;
mod eval;
mod filter;
mod init;
pub mod kkt;
mod layout;
mod linesearch;
pub mod linsolve;
mod observe;
mod phase;
pub mod problem;
mod restoration;
pub mod sensitivity;
mod settings;
mod setup;
mod solution;
mod solver;
mod status;
mod step;

pub use error::{SettingsError, SolverError};
pub use kkt::cache::AnalysisCache;
pub use observe::{Control, IterRecord, NoObserver, Observer, Printer, ProblemInfo, StepClock};
pub use problem::{Dims, EvalError, Multipliers, Nlp};
pub use sensitivity::{Adjoint, DataDerivative, KktSensitivity, SensitivityError};
pub use settings::{MuStrategy, ScalingMethod, Settings};
pub use solution::{CallStats, Solution, Statistics};
pub use solver::{solve, solve_with_cache, solve_with_observer};
pub use status::Status;
