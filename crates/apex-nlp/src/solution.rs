//! What a solve returns: the point, the multipliers, the residuals and where
//! the time went.

use std::time::Duration;

use crate::Status;

/// Number of calls and time spent in one kind of callback.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CallStats {
    /// Number of calls.
    pub count: u64,
    /// Total wall time of the calls.
    pub time: Duration,
}

impl CallStats {
    pub(crate) fn record(&mut self, t: Duration) {
        self.count += 1;
        self.time += t;
    }
}

/// Counts and timings of a solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Statistics {
    /// Total wall time of [`crate::solve`].
    pub total_time: Duration,
    /// [`crate::Nlp::objective`] calls.
    pub objective: CallStats,
    /// [`crate::Nlp::constraints`] calls.
    pub constraints: CallStats,
    /// [`crate::Nlp::gradient`] calls.
    pub gradient: CallStats,
    /// [`crate::Nlp::jacobian_values`] calls.
    pub jacobian: CallStats,
    /// [`crate::Nlp::hessian_values`] calls.
    pub hessian: CallStats,
    /// Symbolic analysis of the KKT pattern (ordering, elimination tree), done once.
    pub symbolic: CallStats,
    /// Whether the symbolic analysis was an earlier solve's
    /// ([`crate::solve_with_cache`]; `symbolic` then timed only the lookup).
    pub analysis_reused: bool,
    /// Numeric `L D L^T` factorisations (inertia-correction retries included).
    pub factorization: CallStats,
    /// Triangular solves (iterative-refinement steps included).
    pub solve: CallStats,
    /// Products with the full primal-dual matrix: the residual test after
    /// every solve and each iterative-refinement step.
    pub residual: CallStats,
    /// Number of iterations spent in the restoration phase.
    pub restoration_iterations: u32,
    /// Steps taken with the rank-one Hessian correction
    /// ([`crate::Settings::reg_rank_one_solves`]) instead of a larger
    /// `delta_w`.
    pub rank_one_corrections: u32,
}

impl Statistics {
    /// Total time in the problem's callbacks.
    pub fn function_time(&self) -> Duration {
        self.objective.time
            + self.constraints.time
            + self.gradient.time
            + self.jacobian.time
            + self.hessian.time
    }

    /// Total time in the sparse linear algebra (symbolic, factor, solve,
    /// residual products).
    pub fn linear_algebra_time(&self) -> Duration {
        self.symbolic.time + self.factorization.time + self.solve.time + self.residual.time
    }
}

/// The result of a solve. Multipliers follow the sign convention of
/// [`crate::Multipliers`]: `L = f + lambda^T g - z_l^T (x - x_l) + z_u^T (x - x_u)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// Why the solver stopped; check [`Status::is_converged`] before trusting `x`.
    pub status: Status,
    /// Final primal point (length `n`; fixed variables at their value).
    pub x: Vec<f64>,
    /// Constraint multipliers (length `m`, unscaled).
    pub lambda: Vec<f64>,
    /// Lower-bound multipliers (length `n`, unscaled, zero where unbounded).
    pub z_lower: Vec<f64>,
    /// Upper-bound multipliers (length `n`, unscaled, zero where unbounded).
    pub z_upper: Vec<f64>,
    /// Unscaled objective `f(x)` (NaN if it could not be evaluated).
    pub objective: f64,
    /// Unscaled constraint values `g(x)` (length `m`).
    pub constraints: Vec<f64>,
    /// Maximum unscaled violation of the constraint bounds `g_l <= g(x) <= g_u`.
    pub primal_infeasibility: f64,
    /// Max-norm of the unscaled gradient of the Lagrangian.
    pub dual_infeasibility: f64,
    /// Max-norm of the unscaled complementarity products `(x - x_l) z_l`, ...
    pub complementarity: f64,
    /// Scaled optimality error `E_0` of the final iterate (the quantity `tol` bounds).
    pub kkt_error: f64,
    /// Barrier parameter at the end.
    pub mu: f64,
    /// Number of iterations (restoration included).
    pub iterations: u32,
    /// Objective scaling factor used (`s_f`).
    pub objective_scaling: f64,
    /// Counts and timings.
    pub stats: Statistics,
}
