//! Scalable optimal-control problems with analytic optima
//! ([`apex_testproblems::scalable`]): the discrete optimum must match the
//! continuous one to the accuracy of trapezoidal collocation, `O(h^2)`.
//!
//! The tolerances are tightened (`tol = 1e-10`) and the bound relaxation is
//! switched off for these checks: at `N = 10 000` the discretisation error
//! (~4e-7) is of the size of the solver's own biases, namely the barrier
//! gap `(number of active bounds) * mu` and the shift of the optimum caused
//! by relaxing `x <= l` by `1e-8` (`dJ*/dl * 1e-8 = 3.6e-7` for
//! Bryson-Denham).

use apex_nlp::{Settings, Status, solve};
use apex_testproblems::scalable::{Brachistochrone, BrysonDenham};

fn tight() -> Settings {
    let mut s = Settings::default();
    s.tol = 1e-10;
    s.bound_relax_factor = 0.0;
    s
}

/// `(N, J_N - J*)`.
fn bryson_denham_error(n: usize) -> f64 {
    let p = BrysonDenham::new(n);
    let sol = solve(&p, &tight()).expect("setup");
    assert_eq!(sol.status, Status::Converged, "N = {n}");
    // The state bound holds at every node.
    for k in 0..=n {
        assert!(
            sol.x[3 * k] <= 1.0 / 9.0 + 1e-12,
            "x_{k} = {}",
            sol.x[3 * k]
        );
    }
    sol.objective - p.optimal_objective()
}

#[test]
fn bryson_denham_converges_at_second_order() {
    // Measured: (J_N - 4) N^2 = 36.35 (N = 10), 35.27 (100), 35.9 (1000),
    // ~41 (10 000, including the barrier gap of ~4e-8).
    for n in [10, 100, 10_000] {
        let err = bryson_denham_error(n);
        let scaled = err * (n * n) as f64;
        assert!(
            (30.0..=45.0).contains(&scaled),
            "N = {n}: J_N - J* = {err:e}, (J_N - J*) N^2 = {scaled}"
        );
    }
}

#[test]
fn brachistochrone_converges_at_second_order() {
    // Measured: (T_N - T*) N^2 = 0.0303 (N = 10), 0.0348 (100), 0.0353 (1000).
    for n in [10, 100, 1000] {
        let p = Brachistochrone::new(n);
        let sol = solve(&p, &tight()).expect("setup");
        assert_eq!(sol.status, Status::Converged, "N = {n}");
        let err = sol.objective - p.optimal_objective();
        let scaled = err * (n * n) as f64;
        assert!(
            (0.025..=0.040).contains(&scaled),
            "N = {n}: T_N - T* = {err:e}, (T_N - T*) N^2 = {scaled}"
        );
    }
    // At N = 10 000 the discretisation error (3.5e-10) is below the solver
    // tolerance: check the optimum to 1e-8 and the iteration count stays flat.
    let p = Brachistochrone::new(10_000);
    let sol = solve(&p, &Settings::default()).expect("setup");
    assert_eq!(sol.status, Status::Converged);
    assert!((sol.objective - p.optimal_objective()).abs() < 1e-8);
    assert!(sol.iterations <= 20, "{} iterations", sol.iterations);
}

#[test]
fn adaptive_mu_solves_large_instances_in_few_iterations() {
    // Mesh independence of the iteration count with the adaptive mu rule
    // (measured: 21 iterations at N = 100, 27 at N = 10 000). The default
    // monotone rule needs 119 at N = 10 000: the state-constraint
    // multipliers are O(h), and its superlinear decrease of mu leaves the
    // central path (see `MuStrategy`).
    let mut settings = Settings::default();
    settings.mu_strategy = apex_nlp::MuStrategy::Adaptive;
    for n in [100, 10_000] {
        let sol = solve(&BrysonDenham::new(n), &settings).expect("setup");
        assert_eq!(sol.status, Status::Converged);
        assert!(
            sol.iterations <= 40,
            "N = {n}: {} iterations",
            sol.iterations
        );
        // Derivatives at accepted points only: one Hessian per iteration
        // (plus the starting point); Jacobians likewise, plus one for the
        // scaling factors and one for the multipliers of the fixed variables.
        assert_eq!(sol.stats.hessian.count, u64::from(sol.iterations) + 1);
        assert_eq!(
            sol.stats.jacobian.count,
            sol.stats.hessian.count + 2,
            "{:?}",
            sol.stats
        );
    }
}

/// Bryson-Denham is a chain, where the multifrontal factorisation takes
/// the `2 x 2` pivots that pair each constraint row with a variable
/// (`Settings::linsolve_pivot_pairs`): the paired rows need no static
/// regularisation, so the solves need (almost) no refinement steps against
/// it. Same optimum either way. Refinement runs to IPOPT's residual ratio
/// of 1e-10 here: at apex's default of 1e-6 the first solves of both are
/// mostly accepted as they are.
#[test]
fn pivot_pairs_spare_refinement_on_bryson_denham() {
    let p = BrysonDenham::new(1000);
    let mut s = tight();
    s.linsolve_residual_ratio_max = 1e-10;
    let paired = solve(&p, &s).expect("setup");
    s.linsolve_pivot_pairs = false;
    let single = solve(&p, &s).expect("setup");
    for sol in [&paired, &single] {
        assert_eq!(sol.status, Status::Converged);
    }
    assert!(
        (paired.objective - single.objective).abs() < 1e-7,
        "{} vs {}",
        paired.objective,
        single.objective
    );
    let per_factor = |sol: &apex_nlp::Solution| {
        sol.stats.solve.count as f64 / sol.stats.factorization.count as f64
    };
    // Measured: 1.21 solves per factorisation with the pairs, 1.87 without
    // (1.24 and 2.13 in the whole-matrix order, before the bisection cut
    // was taken up to `CUT_MAX_EXTRA_COST` = 1.25 times its work).
    assert!(per_factor(&paired) < 1.5, "{}", per_factor(&paired));
    assert!(per_factor(&single) > 1.7, "{}", per_factor(&single));
}
