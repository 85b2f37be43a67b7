//! Solver settings: one flat, serde-deserialisable struct with IPOPT's
//! defaults (option names in parentheses), grouped by prefix.
//!
//! Unknown fields are rejected (`deny_unknown_fields`), missing ones take
//! their default (`#[serde(default)]`), and [`Settings::validate`] checks
//! ranges before a solve starts, naming the offending field.

use serde::{Deserialize, Serialize};

use crate::error::SettingsError;
use crate::linsolve::FactorMode;

/// How the barrier parameter `mu` is driven to zero.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MuStrategy {
    /// Fiacco-McCormick: solve each barrier problem to `mu_barrier_tol_factor * mu`,
    /// then `mu <- max(mu_floor, min(kappa_mu mu, mu^theta_mu))` (Waechter and
    /// Biegler 2006, eq. (7); `mu_floor = min(tol, tol_compl_inf) /
    /// (mu_barrier_tol_factor + 1)` as in IPOPT, the complementarity
    /// tolerance converted to the scaled problem). IPOPT's default and
    /// apex's: on the minimum-lap-time problems (Mugello, 1049 nodes,
    /// `pm -> st-ce -> st-dq` homotopy) it needed 380 iterations against 521
    /// for the adaptive rule.
    #[default]
    Monotone,
    /// `mu` chosen every iteration by the LOQO rule from the spread of the
    /// complementarity products (Nocedal, Waechter and Waltz 2009, eq. (3.6)),
    /// safeguarded by a KKT-error progress test that falls back to monotone
    /// mode (their Sec. 4, "kkt-error" globalisation).
    ///
    /// Worth trying on discretised problems with long active bound arcs:
    /// there the bound multipliers scale with the mesh size `h`, and the
    /// monotone rule's superlinear decrease leaves the central path
    /// (Bryson-Denham with `N = 10 000`: 119 iterations monotone, 27
    /// adaptive). Both rules solve the same share of the Hock-Schittkowski
    /// collection.
    Adaptive,
}

/// Automatic scaling of objective and constraints.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScalingMethod {
    /// No scaling.
    None,
    /// Scale `f` and each `g_i` so that its gradient at the starting point
    /// has max-norm at most `scaling_max_gradient` (Waechter and Biegler 2006,
    /// Sec. 3.8; IPOPT's `nlp_scaling_method = gradient-based`).
    #[default]
    GradientBased,
}

/// Settings of the interior-point solver. Defaults are IPOPT's (3.14).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[non_exhaustive]
pub struct Settings {
    // ---------------------------------------------------------------- termination
    /// Tolerance on the scaled optimality error `E_0` (eq. (5) of Waechter
    /// and Biegler 2006, with the `s_d`, `s_c` multiplier scaling). Default `1e-8` (`tol`).
    pub tol: f64,
    /// Acceptable level of `E_0`: if reached `tol_acceptable_iter` times in a
    /// row (with the acceptable unscaled tolerances below), the solve stops
    /// with [`crate::Status::Acceptable`]. Default `1e-6` (`acceptable_tol`).
    pub tol_acceptable: f64,
    /// Consecutive acceptable iterations before stopping. `0` disables the
    /// acceptable test. Default `15` (`acceptable_iter`).
    pub tol_acceptable_iter: u32,
    /// Bound on the unscaled constraint violation `max_i dist(g_i(x), [g_l, g_u])`
    /// required for convergence. Default `1e-4` (`constr_viol_tol`).
    pub tol_constr_viol: f64,
    /// Bound on the unscaled dual infeasibility required for convergence.
    /// Default `1` (`dual_inf_tol`).
    pub tol_dual_inf: f64,
    /// Bound on the unscaled complementarity required for convergence.
    /// Default `1e-4` (`compl_inf_tol`).
    pub tol_compl_inf: f64,
    /// Acceptable unscaled constraint violation. Default `1e-2` (`acceptable_constr_viol_tol`).
    pub tol_acceptable_constr_viol: f64,
    /// Acceptable unscaled dual infeasibility. Default `1e10` (`acceptable_dual_inf_tol`).
    pub tol_acceptable_dual_inf: f64,
    /// Acceptable unscaled complementarity. Default `1e-2` (`acceptable_compl_inf_tol`).
    pub tol_acceptable_compl_inf: f64,

    // ---------------------------------------------------------------- limits
    /// Maximum number of iterations (restoration iterations included).
    /// Default `3000` (`max_iter`).
    pub max_iter: u32,
    /// Maximum wall-clock time of the solve \[s\]; `None` = unlimited.
    /// Checked once per iteration. Default `None` (`max_wall_time`).
    pub max_wall_time: Option<f64>,

    // ---------------------------------------------------------------- barrier parameter
    /// Update rule of the barrier parameter. Default [`MuStrategy::Monotone`]
    /// (see [`MuStrategy`] for when the adaptive rule is better).
    pub mu_strategy: MuStrategy,
    /// Initial barrier parameter `mu_0`. Default `0.1` (`mu_init`).
    pub mu_init: f64,
    /// Lower bound on `mu` in adaptive mode. Default `1e-11` (`mu_min`).
    pub mu_min: f64,
    /// Upper bound on `mu` in adaptive mode, as a multiple of the average
    /// complementarity at the start. Default `1e3` (`mu_max_fact`).
    pub mu_max_fact: f64,
    /// `kappa_mu` of the monotone update (eq. (7)). Default `0.2` (`mu_linear_decrease_factor`).
    pub mu_linear_decrease_factor: f64,
    /// `theta_mu` of the monotone update (eq. (7)). Default `1.5` (`mu_superlinear_decrease_power`).
    pub mu_superlinear_decrease_power: f64,
    /// `kappa_epsilon`: a barrier problem counts as solved when
    /// `E_mu <= kappa_epsilon mu`. Default `10` (`barrier_tol_factor`).
    pub mu_barrier_tol_factor: f64,
    /// `tau_min` of the fraction-to-the-boundary rule `tau = max(tau_min, 1 - mu)`
    /// (eq. (8)). Default `0.99` (`tau_min`).
    pub mu_tau_min: f64,
    /// `kappa_Sigma` of the bound-multiplier safeguard (eq. (16)): after each
    /// step `z_i` is projected into `[mu/(kappa s_i), kappa mu/s_i]`.
    /// Default `1e10` (`kappa_sigma`).
    pub mu_kappa_sigma: f64,
    /// Adaptive mode: required reduction factor of the KKT error relative to
    /// the last `mu_adaptive_ref_iters` free-mode iterates. Default `0.9999`
    /// (`adaptive_mu_kkterror_red_fact`).
    pub mu_adaptive_kkt_red_fact: f64,
    /// Adaptive mode: number of remembered free-mode KKT errors. Default `4`
    /// (`adaptive_mu_kkterror_red_iters`).
    pub mu_adaptive_ref_iters: u32,
    /// Adaptive mode: on falling back to monotone mode, `mu` is set to this
    /// factor times the average complementarity. Default `0.8`
    /// (`adaptive_mu_monotone_init_factor`).
    pub mu_adaptive_monotone_init_factor: f64,

    // ---------------------------------------------------------------- bounds and initial point
    /// `kappa_1`: minimal absolute distance of the initial point from its
    /// bounds, relative to `max(1, |bound|)` (eq. (14)). Default `1e-2` (`bound_push`).
    pub bound_push: f64,
    /// `kappa_2`: minimal distance of the initial point from its bounds as a
    /// fraction of the bound interval (eq. (14)). Default `1e-2` (`bound_frac`).
    pub bound_frac: f64,
    /// Initial value of the bound multipliers `z`. Default `1` (`bound_mult_init_val`).
    pub bound_mult_init_val: f64,
    /// Relative relaxation of all variable and inequality bounds before the
    /// solve (Sec. 3.5): `x_l <- x_l - eps max(1, |x_l|)`. Default `1e-8`
    /// (`bound_relax_factor`); `0` disables.
    pub bound_relax_factor: f64,
    /// Bounds with `|value| >= bound_infinity` are treated as absent.
    /// Default `1e19` (`nlp_lower_bound_inf`, `nlp_upper_bound_inf`).
    pub bound_infinity: f64,
    /// The least-squares initial constraint multipliers (eq. (36)) are
    /// discarded (set to zero) if their max-norm exceeds this; `0` always
    /// starts from `lambda = 0`. Default `1e3` (`constr_mult_init_max`).
    pub constr_mult_init_max: f64,

    // ---------------------------------------------------------------- warm start
    /// Use the multipliers of [`crate::Nlp::initial_multipliers`] and the smaller
    /// pushes below instead of the cold-start initialisation.
    /// Default `false` (`warm_start_init_point`).
    pub warm_start_init_point: bool,
    /// `bound_push` used in a warm start. Default `1e-3` (`warm_start_bound_push`).
    pub warm_start_bound_push: f64,
    /// `bound_frac` used in a warm start. Default `1e-3` (`warm_start_bound_frac`).
    pub warm_start_bound_frac: f64,
    /// Warm-start bound multipliers are raised to at least this value.
    /// Default `1e-3` (`warm_start_mult_bound_push`).
    pub warm_start_mult_bound_push: f64,

    // ---------------------------------------------------------------- scaling
    /// Objective/constraint scaling. Default [`ScalingMethod::GradientBased`].
    pub scaling_method: ScalingMethod,
    /// Target max-norm of the scaled gradients at the starting point.
    /// Default `100` (`nlp_scaling_max_gradient`).
    pub scaling_max_gradient: f64,
    /// Smallest scaling factor. Default `1e-8` (`nlp_scaling_min_value`).
    pub scaling_min_value: f64,

    // ---------------------------------------------------------------- line search
    /// Maximum number of second-order corrections per iteration (`p_max`,
    /// Sec. 2.4). Default `4` (`max_soc`).
    pub ls_max_soc: u32,
    /// Required infeasibility reduction factor of a second-order correction
    /// (`kappa_soc`). Default `0.99` (`kappa_soc`).
    pub ls_kappa_soc: f64,
    /// Backtracking factor of the step size. Default `0.5` (`alpha_red_factor`).
    pub ls_alpha_red_factor: f64,
    /// Also try second-order corrections when the first trial point is
    /// acceptable but did not reduce the constraint violation and the
    /// direction reverses the last step (cosine below -0.5), and take the
    /// corrected point if it is acceptable with a smaller violation. IPOPT
    /// (Waechter and Biegler 2006, Sec. 2.4) corrects rejected points only;
    /// on the lap-time problems full Newton steps then alternate between
    /// two points whose violation the linearisation misses (e.g. the
    /// battery power crossing zero) for tens of iterations until the filter
    /// happens to reject one. `false` gives IPOPT's rule. Default `true`.
    pub ls_soc_on_accept: bool,
    /// Consecutive shortened iterations (first trial point rejected) that
    /// start the watchdog procedure (Waechter and Biegler 2006, Sec. 3.2);
    /// `0` disables it. Default `10` (`watchdog_shortened_iter_trigger`).
    pub ls_watchdog_shortened_iter_trigger: u32,
    /// Relaxed watchdog iterations before returning to the stored point.
    /// Default `3` (`watchdog_trial_iter_max`).
    pub ls_watchdog_trial_iter_max: u32,
    /// Soft restoration: a step cut only by the fraction-to-the-boundary
    /// rule is accepted if it reduces the primal-dual error by this factor;
    /// `0` disables soft restoration. Default `0.9999`
    /// (`soft_resto_pderror_reduction_factor`).
    pub ls_soft_resto_pderror_reduction_factor: f64,
    /// Soft restoration iterations in a row before the restoration phase
    /// proper. Default `10` (`max_soft_resto_iters`).
    pub ls_max_soft_resto_iters: u32,

    // ---------------------------------------------------------------- inertia correction
    /// `delta_w^0`: first trial Hessian perturbation (Sec. 3.1, IC-3).
    /// Default `1e-4` (`first_hessian_perturbation`).
    pub reg_first_hessian_perturbation: f64,
    /// `delta_w^min`. Default `1e-20` (`min_hessian_perturbation`).
    pub reg_min_hessian_perturbation: f64,
    /// `delta_w^max`: beyond this the step is declared impossible and the
    /// restoration phase is tried. Default `1e20` (`max_hessian_perturbation`).
    pub reg_max_hessian_perturbation: f64,
    /// `delta_c` bar: constraint regularisation `delta_c = bar * mu^kappa_c`
    /// applied when the KKT matrix is found singular. Default `1e-8`
    /// (`jacobian_regularization_value`).
    pub reg_jacobian_perturbation: f64,
    /// `kappa_c`. Default `0.25` (`jacobian_regularization_exponent`).
    pub reg_jacobian_perturbation_exponent: f64,
    /// Constraint regularisation always present in the factorised matrix
    /// (but for rows in a `2 x 2` pivot, [`Settings::linsolve_pivot_pairs`]),
    /// so that its `(2,2)` block is negative definite and the unpivoted
    /// `L D L^T` exists whenever `W + Sigma + delta_w I` is positive definite
    /// (see [`crate::kkt`]). Iterative refinement solves the system without
    /// it, so it does not bias the step. Not an IPOPT option. Default `1e-9`:
    /// with `1e-11` the unpivoted factorisation reported spurious negative
    /// eigenvalues on the lap-time KKT matrices (4 of 22 sampled, checked
    /// against MUMPS), with `1e-10` and above none did.
    pub reg_static_jacobian: f64,
    /// `alpha_n` of the inertia-free curvature test (Chiang and Zavala 2016):
    /// when the factorisation reports too many negative eigenvalues, the
    /// step is computed anyway and accepted if `d^T (W + Sigma) d >=
    /// alpha_n d^T d`. `0` disables the test (inertia decides alone).
    /// Default `0` (`neg_curv_test_tol`).
    pub reg_neg_curv_test_tol: f64,
    /// Include `delta_w d^T d` in the curvature of the test. Default `true`
    /// (`neg_curv_test_reg`).
    pub reg_neg_curv_test_reg: bool,
    /// After an iteration whose step needed `delta_w > 0`, the unperturbed
    /// matrix (IC-1) is tried only every `k`-th iteration; the others start
    /// directly at `kappa_w^- delta_w^last` (IC-4), saving the factorisation
    /// that would only report the wrong inertia again. Once an unperturbed
    /// matrix is accepted it is tried every iteration until it fails. `1` =
    /// every iteration (Waechter and Biegler 2006, IPOPT); `0` = only after
    /// a step whose perturbation fell below the one before (after a failed
    /// `kappa_w^- delta_w^last` the unperturbed matrix fails too: the
    /// negative eigenvalues do not increase with `delta_w`). Default `2`. On
    /// the ST-DQ homotopy on Mugello (Hermite-Simpson, all stages to
    /// `tol`) `2` needed 21 % fewer factorisations than `1` for 341
    /// iterations against 346; `3` and `5` keep a perturbation on where none
    /// is needed and took 359 and 403 iterations (`apex solve --track
    /// ../shared/tracks/Mugello.kappa.csv --solver F`, `F` setting this and
    /// `print_level = 1`). Over the 14 circuits (default homotopy, battery
    /// on, `apex solve --track T --json F` per track) `2` took 1.7 % fewer
    /// iterations. `0` with [`Settings::reg_retry_last_perturbation`]:
    /// docs/performance.md, "The inertia correction's retry". A period
    /// longer than the solve (`4294967295`) never probes once a step was
    /// perturbed: apex-ocp's homotopy uses it where a stage takes on a
    /// nonlinear component (`apex_ocp::InertiaRetry::PERSISTENT`).
    pub reg_unperturbed_trial_period: u32,
    /// When the first perturbation tried, `kappa_w^- delta_w^last`, gives
    /// the wrong inertia, try `delta_w^last` itself before growing by
    /// `kappa_w^+` (IC-5): the step then keeps the smallest perturbation
    /// known to work, not `kappa_w^+ kappa_w^-` (8/3) times it, which damps
    /// the Newton step. Default `false` (Algorithm IC): with a period that
    /// never probes it saved 3-6 % of the iterations over the 14 circuits
    /// but cost the energy-budget cases 11 %; with the period `0` as built
    /// it is about neutral, 1-2 % fewer iterations (docs/performance.md,
    /// "The inertia correction's retry").
    pub reg_retry_last_perturbation: bool,
    /// `kappa_w^-`: after a step that needed `delta_w^last > 0`, the first
    /// perturbation tried is `kappa_w^- delta_w^last` (IC-4). Default `1/3`
    /// (IPOPT's `perturb_dec_fact`).
    pub reg_hessian_perturbation_decrease: f64,
    /// A factorisation with exactly one negative eigenvalue too many is
    /// used with a rank-one Hessian correction along its direction of
    /// negative curvature, found by a Krylov search of this many solves
    /// (three times as many when these find none), instead of a larger
    /// `delta_w` (`0`: off, Algorithm IC; see the module `kkt::rank_one`).
    /// The correction is exact in inertia (matrix determinant lemma); when
    /// the search finds no direction, the perturbation grows as before.
    /// Default `0`: apex-ocp's homotopy turns it on where a stage takes on
    /// a nonlinear component (`apex_ocp::InertiaRetry::PERSISTENT`;
    /// docs/performance.md, "The rank-one correction").
    pub reg_rank_one_solves: u32,

    // ---------------------------------------------------------------- linear solver
    /// Threads of the sparse factorisation: `1` = sequential (right for
    /// ensembles run in parallel), `0` = all rayon threads, `k` = `k`
    /// rayon threads (faer's backend). For the multifrontal backend any
    /// value but `1` orders the KKT matrix by one level of nested
    /// dissection when that costs at most 25 % more work and factorises
    /// and solves the two halves side by side (`cargo bench -p
    /// apex-benches --bench kkt -- /mf`: Mugello Hermite-Simpson KKT
    /// factorisation 12.7 -> 7.7 ms, trapezoidal 4.6 -> 2.3 ms). The
    /// iterates are deterministic either way (they do not depend on how
    /// many threads the rayon pool has: with no free thread the two halves
    /// run in turn, the arithmetic is the same) but `1` differs in
    /// rounding, hence in iteration counts. Default `0`.
    pub linsolve_threads: usize,
    /// While a solve called from outside the rayon pool runs, keep one
    /// other pool thread polling for work (OpenMP's active wait policy)
    /// instead of letting it sleep between parallel passes. A sleeping
    /// worker takes 60-130 us on this machine to start its half of a
    /// factorisation (a development probe timing the start of the second
    /// half of each factorisation of the Mugello ST-DQ stage), against
    /// 2-3 us when polling, and every factorisation, triangular solve and
    /// model evaluation waits for it. The polling thread keeps its core
    /// busy for the length of the solve, yielding it to the OS between
    /// polls; solves called from a pool thread (an ensemble's members)
    /// never poll. Two `apex solve` processes side by side (`apex solve
    /// --track ../shared/tracks/Mugello.kappa.csv & apex solve --track
    /// ../shared/tracks/Catalunya.csv; wait`, two runs) took 10.6 / 11.4 s
    /// of wall time with it and 10.3 / 10.2 s without (13.7 / 14.1 s when
    /// the poller spun without yielding): turn it off when other work
    /// shares the cores. Programs that start several solves at once from threads of
    /// their own may prefer it off too: a poller may run another solve's
    /// work, and its own solve then returns only when that work is done.
    /// The iterates are the same either way. Default `true`.
    pub active_wait: bool,
    /// Simplicial or supernodal factorisation. Default [`FactorMode::Auto`].
    pub linsolve_mode: FactorMode,
    /// Offer the multifrontal factorisation `2 x 2` pivots that pair each
    /// constraint row with one of its variables (the one of largest
    /// `|J_ij|` at the starting point). It tries them only for very sparse
    /// factors (chains like Bryson-Denham) and takes them when they cost at
    /// most 10 % more predicted work than its `1 x 1` candidates. A paired
    /// row needs no `reg_static_jacobian`, so the factorised matrix is the
    /// system itself: with `1 x 1` pivots every solve of Bryson-Denham
    /// needed refinement steps against the regularisation (3.3 solves per
    /// factorisation at N = 10 000), with pairs 1.5 (`ADAPTIVE=1 cargo run
    /// --release -p apex-nlp --example scalable_run -- bd 10000`, its
    /// timers; `NOPAIRS=1` for the other). The pairs also remove the
    /// growth of a row eliminated before its variables (pivot `-dc`, then
    /// terms of size `1 / dc`): the backward error of the Bryson-Denham
    /// N = 100 000 factorisation drops from 4.6e-7 to 2e-16 at the same
    /// fill (a development probe on the matrix written by
    /// `APEX_NLP_DUMP_KKT`). On the lap-time KKT matrices they would cost 1.6 (point mass)
    /// to 2.7-4 (single track) times the predicted work (measured with the
    /// pairs moved together in AMD's order and with AMD of the graph with
    /// each pair one vertex) and are not tried. Default `true`.
    pub linsolve_pivot_pairs: bool,
    /// Minimum number of iterative-refinement steps on the full primal-dual
    /// system per solve. The residual is computed after every solve either
    /// way and refinement continues while the residual ratio exceeds
    /// `linsolve_residual_ratio_max`; a forced step only polishes solves that
    /// are already accurate, at the price of one triangular solve and one
    /// memory-bound product with the full system per iteration. Default `0`
    /// (IPOPT's `min_refinement_steps` defaults to 1; the Hock-Schittkowski
    /// results are the same with both).
    pub linsolve_min_refinement_steps: u32,
    /// Maximum number of iterative-refinement steps. Default `10` (`max_refinement_steps`).
    pub linsolve_max_refinement_steps: u32,
    /// Refinement stops once the residual ratio is below this. Default
    /// `1e-6` (IPOPT's `residual_ratio_max` is `1e-10`). apex factorises
    /// without pivoting and with `-reg_static_jacobian = -1e-9` on the
    /// constraint rows, so the first solve of a single-track lap-time
    /// system has a residual ratio of about `1e-7 .. 1e-6` (growth in the
    /// unpivoted factor), and a refinement step to `1e-9` or `1e-10` costs
    /// a triangular solve and a product with the full system without
    /// changing the iteration: such a direction is an inexact Newton step
    /// whose relative residual (the forcing term) is at most `1e-6`. On
    /// Mugello (ST-DQ homotopy) `1e-6` takes 93 triangular solves against
    /// 166 at `1e-9`, the same 90 iterations and lap; on the robustness
    /// sweep (14 circuits, battery on and off) 1650 / 1734 iterations
    /// against 1639 / 1695, every solve converging to the same lap within
    /// 2e-4 s, and 10 % less time in all; the Hock-Schittkowski count and
    /// the scalable problems' iterates are unchanged (docs/performance.md).
    pub linsolve_residual_ratio_max: f64,
    /// A residual ratio above this after refinement counts as a singular
    /// matrix (the perturbation is increased). Default `1e-5` (`residual_ratio_singular`).
    pub linsolve_residual_ratio_singular: f64,

    // ---------------------------------------------------------------- restoration
    /// `rho`: penalty on the l1 constraint violation in the restoration
    /// problem (Sec. 3.3, eq. (29)). Default `1000` (`resto_penalty_parameter`).
    pub resto_penalty: f64,
    /// Weight of the proximity term `zeta = weight * sqrt(mu)` (eq. (29)).
    /// Default `1` (`resto_proximity_weight`).
    pub resto_proximity_weight: f64,
    /// The restoration phase returns when the constraint violation is below
    /// this fraction of its value at the start and the point is acceptable
    /// to the filter. Default `0.9` (`required_infeasibility_reduction`).
    pub resto_required_infeasibility_reduction: f64,
    /// After restoration, bound multipliers are reset to 1 if their max-norm
    /// exceeds this. Default `1000` (`bound_mult_reset_threshold`).
    pub resto_bound_mult_reset_threshold: f64,

    // ---------------------------------------------------------------- output
    /// `0`: silent; `1`: one-line summary at the end; `2`: plus the IPOPT-style
    /// iteration table; `3`: plus line-search/inertia diagnostics. Printing
    /// goes to stdout through [`crate::Printer`]. Default `0`.
    pub print_level: u8,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            tol: 1e-8,
            tol_acceptable: 1e-6,
            tol_acceptable_iter: 15,
            tol_constr_viol: 1e-4,
            tol_dual_inf: 1.0,
            tol_compl_inf: 1e-4,
            tol_acceptable_constr_viol: 1e-2,
            tol_acceptable_dual_inf: 1e10,
            tol_acceptable_compl_inf: 1e-2,
            max_iter: 3000,
            max_wall_time: None,
            mu_strategy: MuStrategy::Monotone,
            mu_init: 0.1,
            mu_min: 1e-11,
            mu_max_fact: 1e3,
            mu_linear_decrease_factor: 0.2,
            mu_superlinear_decrease_power: 1.5,
            mu_barrier_tol_factor: 10.0,
            mu_tau_min: 0.99,
            mu_kappa_sigma: 1e10,
            mu_adaptive_kkt_red_fact: 0.9999,
            mu_adaptive_ref_iters: 4,
            mu_adaptive_monotone_init_factor: 0.8,
            bound_push: 1e-2,
            bound_frac: 1e-2,
            bound_mult_init_val: 1.0,
            bound_relax_factor: 1e-8,
            bound_infinity: 1e19,
            constr_mult_init_max: 1e3,
            warm_start_init_point: false,
            warm_start_bound_push: 1e-3,
            warm_start_bound_frac: 1e-3,
            warm_start_mult_bound_push: 1e-3,
            scaling_method: ScalingMethod::GradientBased,
            scaling_max_gradient: 100.0,
            scaling_min_value: 1e-8,
            ls_max_soc: 4,
            ls_kappa_soc: 0.99,
            ls_alpha_red_factor: 0.5,
            ls_soc_on_accept: true,
            ls_watchdog_shortened_iter_trigger: 10,
            ls_watchdog_trial_iter_max: 3,
            ls_soft_resto_pderror_reduction_factor: 1.0 - 1e-4,
            ls_max_soft_resto_iters: 10,
            reg_first_hessian_perturbation: 1e-4,
            reg_min_hessian_perturbation: 1e-20,
            reg_max_hessian_perturbation: 1e20,
            reg_jacobian_perturbation: 1e-8,
            reg_jacobian_perturbation_exponent: 0.25,
            reg_static_jacobian: 1e-9,
            reg_neg_curv_test_tol: 0.0,
            reg_neg_curv_test_reg: true,
            reg_unperturbed_trial_period: 2,
            reg_retry_last_perturbation: false,
            reg_hessian_perturbation_decrease: 1.0 / 3.0,
            reg_rank_one_solves: 0,
            linsolve_threads: 0,
            active_wait: true,
            linsolve_mode: FactorMode::Auto,
            linsolve_pivot_pairs: true,
            linsolve_min_refinement_steps: 0,
            linsolve_max_refinement_steps: 10,
            linsolve_residual_ratio_max: 1e-6,
            linsolve_residual_ratio_singular: 1e-5,
            resto_penalty: 1000.0,
            resto_proximity_weight: 1.0,
            resto_required_infeasibility_reduction: 0.9,
            resto_bound_mult_reset_threshold: 1000.0,
            print_level: 0,
        }
    }
}

fn check(ok: bool, field: &'static str, reason: &str) -> Result<(), SettingsError> {
    if ok {
        Ok(())
    } else {
        Err(SettingsError {
            field,
            reason: reason.to_owned(),
        })
    }
}

impl Settings {
    /// Checks every field against its admissible range; the error names the field.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let pos = |v: f64| v > 0.0 && v.is_finite();
        let nonneg = |v: f64| v >= 0.0 && v.is_finite();
        let open01 = |v: f64| v > 0.0 && v < 1.0;
        check(pos(self.tol), "tol", "must be positive and finite")?;
        check(
            pos(self.tol_acceptable),
            "tol_acceptable",
            "must be positive and finite",
        )?;
        check(
            pos(self.tol_constr_viol),
            "tol_constr_viol",
            "must be positive and finite",
        )?;
        check(
            pos(self.tol_dual_inf),
            "tol_dual_inf",
            "must be positive and finite",
        )?;
        check(
            pos(self.tol_compl_inf),
            "tol_compl_inf",
            "must be positive and finite",
        )?;
        check(
            pos(self.tol_acceptable_constr_viol),
            "tol_acceptable_constr_viol",
            "must be positive and finite",
        )?;
        check(
            self.tol_acceptable_dual_inf > 0.0,
            "tol_acceptable_dual_inf",
            "must be positive",
        )?;
        check(
            pos(self.tol_acceptable_compl_inf),
            "tol_acceptable_compl_inf",
            "must be positive and finite",
        )?;
        if let Some(t) = self.max_wall_time {
            check(
                t > 0.0 && !t.is_nan(),
                "max_wall_time",
                "must be positive [s]",
            )?;
        }
        check(pos(self.mu_init), "mu_init", "must be positive and finite")?;
        check(pos(self.mu_min), "mu_min", "must be positive and finite")?;
        check(
            pos(self.mu_max_fact),
            "mu_max_fact",
            "must be positive and finite",
        )?;
        check(
            open01(self.mu_linear_decrease_factor),
            "mu_linear_decrease_factor",
            "must lie in (0, 1)",
        )?;
        check(
            self.mu_superlinear_decrease_power > 1.0 && self.mu_superlinear_decrease_power < 2.0,
            "mu_superlinear_decrease_power",
            "must lie in (1, 2)",
        )?;
        check(
            pos(self.mu_barrier_tol_factor),
            "mu_barrier_tol_factor",
            "must be positive",
        )?;
        check(open01(self.mu_tau_min), "mu_tau_min", "must lie in (0, 1)")?;
        check(
            self.mu_kappa_sigma >= 1.0,
            "mu_kappa_sigma",
            "must be at least 1",
        )?;
        check(
            open01(self.mu_adaptive_kkt_red_fact),
            "mu_adaptive_kkt_red_fact",
            "must lie in (0, 1)",
        )?;
        check(
            self.mu_adaptive_ref_iters >= 1,
            "mu_adaptive_ref_iters",
            "must be at least 1",
        )?;
        check(
            open01(self.mu_adaptive_monotone_init_factor),
            "mu_adaptive_monotone_init_factor",
            "must lie in (0, 1)",
        )?;
        check(
            pos(self.bound_push),
            "bound_push",
            "must be positive and finite",
        )?;
        check(
            self.bound_frac > 0.0 && self.bound_frac <= 0.5,
            "bound_frac",
            "must lie in (0, 0.5]",
        )?;
        check(
            pos(self.bound_mult_init_val),
            "bound_mult_init_val",
            "must be positive",
        )?;
        check(
            nonneg(self.bound_relax_factor),
            "bound_relax_factor",
            "must be non-negative",
        )?;
        check(
            self.bound_infinity > 0.0,
            "bound_infinity",
            "must be positive",
        )?;
        check(
            nonneg(self.constr_mult_init_max),
            "constr_mult_init_max",
            "must be non-negative",
        )?;
        check(
            pos(self.warm_start_bound_push),
            "warm_start_bound_push",
            "must be positive",
        )?;
        check(
            self.warm_start_bound_frac > 0.0 && self.warm_start_bound_frac <= 0.5,
            "warm_start_bound_frac",
            "must lie in (0, 0.5]",
        )?;
        check(
            pos(self.warm_start_mult_bound_push),
            "warm_start_mult_bound_push",
            "must be positive",
        )?;
        check(
            pos(self.scaling_max_gradient),
            "scaling_max_gradient",
            "must be positive",
        )?;
        check(
            self.scaling_min_value > 0.0 && self.scaling_min_value <= 1.0,
            "scaling_min_value",
            "must lie in (0, 1]",
        )?;
        check(
            open01(self.ls_kappa_soc),
            "ls_kappa_soc",
            "must lie in (0, 1)",
        )?;
        check(
            open01(self.ls_alpha_red_factor),
            "ls_alpha_red_factor",
            "must lie in (0, 1)",
        )?;
        check(
            self.ls_watchdog_trial_iter_max >= 1,
            "ls_watchdog_trial_iter_max",
            "must be at least 1",
        )?;
        check(
            nonneg(self.ls_soft_resto_pderror_reduction_factor),
            "ls_soft_resto_pderror_reduction_factor",
            "must be non-negative",
        )?;
        check(
            pos(self.reg_first_hessian_perturbation),
            "reg_first_hessian_perturbation",
            "must be positive",
        )?;
        check(
            pos(self.reg_min_hessian_perturbation),
            "reg_min_hessian_perturbation",
            "must be positive",
        )?;
        check(
            self.reg_max_hessian_perturbation > self.reg_first_hessian_perturbation,
            "reg_max_hessian_perturbation",
            "must exceed reg_first_hessian_perturbation",
        )?;
        check(
            pos(self.reg_jacobian_perturbation),
            "reg_jacobian_perturbation",
            "must be positive",
        )?;
        check(
            nonneg(self.reg_jacobian_perturbation_exponent),
            "reg_jacobian_perturbation_exponent",
            "must be non-negative",
        )?;
        check(
            nonneg(self.reg_static_jacobian) && self.reg_static_jacobian < 1e-4,
            "reg_static_jacobian",
            "must lie in [0, 1e-4)",
        )?;
        check(
            self.reg_hessian_perturbation_decrease > 0.0
                && self.reg_hessian_perturbation_decrease <= 1.0,
            "reg_hessian_perturbation_decrease",
            "must lie in (0, 1]",
        )?;
        check(
            self.reg_rank_one_solves <= 32,
            "reg_rank_one_solves",
            "must be at most 32 (each is a triangular solve)",
        )?;
        check(
            nonneg(self.reg_neg_curv_test_tol),
            "reg_neg_curv_test_tol",
            "must be non-negative",
        )?;
        check(
            self.linsolve_min_refinement_steps <= self.linsolve_max_refinement_steps,
            "linsolve_min_refinement_steps",
            "must not exceed linsolve_max_refinement_steps",
        )?;
        check(
            pos(self.linsolve_residual_ratio_max),
            "linsolve_residual_ratio_max",
            "must be positive",
        )?;
        check(
            self.linsolve_residual_ratio_singular >= self.linsolve_residual_ratio_max,
            "linsolve_residual_ratio_singular",
            "must be at least linsolve_residual_ratio_max",
        )?;
        check(pos(self.resto_penalty), "resto_penalty", "must be positive")?;
        check(
            nonneg(self.resto_proximity_weight),
            "resto_proximity_weight",
            "must be non-negative",
        )?;
        check(
            open01(self.resto_required_infeasibility_reduction),
            "resto_required_infeasibility_reduction",
            "must lie in (0, 1)",
        )?;
        check(
            pos(self.resto_bound_mult_reset_threshold),
            "resto_bound_mult_reset_threshold",
            "must be positive",
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        Settings::default().validate().expect("defaults valid");
    }

    #[test]
    fn invalid_field_is_named() {
        let s = Settings {
            mu_tau_min: 1.5,
            ..Settings::default()
        };
        let err = s.validate().expect_err("invalid");
        assert_eq!(err.field, "mu_tau_min");
    }

    #[test]
    fn perturbation_decrease_lies_in_zero_one() {
        for bad in [0.0, -0.5, 1.5, f64::NAN] {
            let s = Settings {
                reg_hessian_perturbation_decrease: bad,
                ..Settings::default()
            };
            let err = s.validate().expect_err("invalid");
            assert_eq!(err.field, "reg_hessian_perturbation_decrease");
        }
        let s = Settings {
            reg_hessian_perturbation_decrease: 1.0,
            ..Settings::default()
        };
        s.validate().expect("1 keeps delta_w^last");
    }

    #[test]
    fn toml_partial_and_unknown_fields() {
        let s: Settings =
            toml::from_str("tol = 1e-6\nmu_strategy = \"adaptive\"\n").expect("parse");
        assert!((s.tol - 1e-6).abs() < 1e-20);
        assert_eq!(s.mu_strategy, MuStrategy::Adaptive);
        assert_eq!(s.max_iter, 3000);
        let err = toml::from_str::<Settings>("tolerance = 1e-6\n").expect_err("unknown field");
        assert!(err.to_string().contains("tolerance"), "{err}");
    }
}
