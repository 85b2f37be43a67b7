//! Degenerate and bad cases: infeasibility, evaluation errors, bad input,
//! special problem shapes, inertia correction, control flow.

use std::sync::atomic::{AtomicUsize, Ordering};

use apex_nlp::{
    Control, Dims, EvalError, IterRecord, Multipliers, Nlp, Observer, Settings, SolverError,
    Status, StepClock, solve, solve_with_observer,
};

/// A small dense problem given by closures, for the cases below.
struct Dense {
    n: usize,
    m: usize,
    xl: Vec<f64>,
    xu: Vec<f64>,
    gl: Vec<f64>,
    gu: Vec<f64>,
    x0: Vec<f64>,
    f: fn(&[f64]) -> Result<f64, EvalError>,
    grad: fn(&[f64], &mut [f64]),
    g: fn(&[f64], &mut [f64]),
    /// Dense Jacobian, row-major.
    jac: fn(&[f64], &mut [f64]),
    /// Dense lower triangle of sigma * H_f + sum lambda_i H_gi, row by row.
    hess: fn(&[f64], f64, &[f64], &mut [f64]),
    multipliers: Option<Multipliers>,
}

impl Nlp for Dense {
    fn dims(&self) -> Dims {
        Dims {
            n: self.n,
            m: self.m,
            nnz_jacobian: self.n * self.m,
            nnz_hessian: self.n * (self.n + 1) / 2,
        }
    }
    fn bounds(&self, xl: &mut [f64], xu: &mut [f64], gl: &mut [f64], gu: &mut [f64]) {
        xl.copy_from_slice(&self.xl);
        xu.copy_from_slice(&self.xu);
        gl.copy_from_slice(&self.gl);
        gu.copy_from_slice(&self.gu);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x0);
    }
    fn initial_multipliers(&self) -> Option<Multipliers> {
        self.multipliers.clone()
    }
    fn jacobian_structure(&self, rows: &mut [usize], cols: &mut [usize]) {
        for k in 0..self.n * self.m {
            rows[k] = k / self.n;
            cols[k] = k % self.n;
        }
    }
    fn hessian_structure(&self, rows: &mut [usize], cols: &mut [usize]) {
        let mut k = 0;
        for i in 0..self.n {
            for j in 0..=i {
                rows[k] = i;
                cols[k] = j;
                k += 1;
            }
        }
    }
    fn objective(&self, x: &[f64]) -> Result<f64, EvalError> {
        (self.f)(x)
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        (self.grad)(x, g);
        Ok(())
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        (self.g)(x, g);
        Ok(())
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        (self.jac)(x, v);
        Ok(())
    }
    fn hessian_values(&self, x: &[f64], s: f64, l: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        (self.hess)(x, s, l, v);
        Ok(())
    }
}

const INF: f64 = f64::INFINITY;

fn no_g(_: &[f64], _: &mut [f64]) {}
fn no_jac(_: &[f64], _: &mut [f64]) {}

/// min x^2 + y^2 s.t. x + y = 1 (equalities only; x* = (1/2, 1/2)).
fn equality_only() -> Dense {
    Dense {
        n: 2,
        m: 1,
        xl: vec![-INF; 2],
        xu: vec![INF; 2],
        gl: vec![1.0],
        gu: vec![1.0],
        x0: vec![3.0, -1.0],
        f: |x| Ok(x[0] * x[0] + x[1] * x[1]),
        grad: |x, g| {
            g[0] = 2.0 * x[0];
            g[1] = 2.0 * x[1];
        },
        g: |x, g| g[0] = x[0] + x[1],
        jac: |_, v| v.copy_from_slice(&[1.0, 1.0]),
        hess: |_, s, _, v| v.copy_from_slice(&[2.0 * s, 0.0, 2.0 * s]),
        multipliers: None,
    }
}

fn settings() -> Settings {
    Settings::default()
}

#[test]
fn equality_constraints_only() {
    let sol = solve(&equality_only(), &settings()).expect("setup");
    assert_eq!(sol.status, Status::Converged);
    assert!(
        (sol.x[0] - 0.5).abs() < 1e-8 && (sol.x[1] - 0.5).abs() < 1e-8,
        "{:?}",
        sol.x
    );
    // L = f + lambda g: 2 x + lambda = 0 => lambda = -1.
    assert!((sol.lambda[0] + 1.0).abs() < 1e-7, "{:?}", sol.lambda);
    assert!((sol.objective - 0.5).abs() < 1e-9);
}

#[test]
fn bounds_only() {
    // min sum (x_i - i)^2, 0.5 <= x <= 1.5: x* = (0.5, 1, 1.5, 1.5).
    let p = Dense {
        n: 4,
        m: 0,
        xl: vec![0.5; 4],
        xu: vec![1.5; 4],
        gl: vec![],
        gu: vec![],
        x0: vec![1.0; 4],
        f: |x| Ok((0..4).map(|i| (x[i] - i as f64).powi(2)).sum()),
        grad: |x, g| {
            for i in 0..4 {
                g[i] = 2.0 * (x[i] - i as f64);
            }
        },
        g: no_g,
        jac: no_jac,
        hess: |_, s, _, v| {
            v.fill(0.0);
            for i in 0..4 {
                v[i * (i + 1) / 2 + i] = 2.0 * s;
            }
        },
        multipliers: None,
    };
    let sol = solve(&p, &settings()).expect("setup");
    assert_eq!(sol.status, Status::Converged);
    for (x, want) in sol.x.iter().zip([0.5, 1.0, 1.5, 1.5]) {
        assert!((x - want).abs() < 1e-7, "{:?}", sol.x);
    }
    // Bound multipliers balance the gradient: 2 (0.5 - 0) = z_l[0],
    // 2 (1.5 - 2) = -z_u[2], 2 (1.5 - 3) = -z_u[3].
    assert!((sol.z_lower[0] - 1.0).abs() < 1e-6, "{:?}", sol.z_lower);
    assert!((sol.z_upper[3] - 3.0).abs() < 1e-6, "{:?}", sol.z_upper);
    assert!((sol.z_upper[2] - 1.0).abs() < 1e-6, "{:?}", sol.z_upper);
}

#[test]
fn redundant_equality_constraints() {
    // x + y = 1 three times (one scaled): the Jacobian has rank 1.
    let p = Dense {
        n: 2,
        m: 3,
        xl: vec![-INF; 2],
        xu: vec![INF; 2],
        gl: vec![1.0, 1.0, 2.0],
        gu: vec![1.0, 1.0, 2.0],
        x0: vec![3.0, -1.0],
        f: |x| Ok(x[0] * x[0] + x[1] * x[1]),
        grad: |x, g| {
            g[0] = 2.0 * x[0];
            g[1] = 2.0 * x[1];
        },
        g: |x, g| {
            g[0] = x[0] + x[1];
            g[1] = x[0] + x[1];
            g[2] = 2.0 * x[0] + 2.0 * x[1];
        },
        jac: |_, v| v.copy_from_slice(&[1.0, 1.0, 1.0, 1.0, 2.0, 2.0]),
        hess: |_, s, _, v| v.copy_from_slice(&[2.0 * s, 0.0, 2.0 * s]),
        multipliers: None,
    };
    let sol = solve(&p, &settings()).expect("setup");
    assert!(sol.status.is_converged(), "{:?}", sol.status);
    assert!(
        (sol.x[0] - 0.5).abs() < 1e-6 && (sol.x[1] - 0.5).abs() < 1e-6,
        "{:?}",
        sol.x
    );
    // Multipliers are not unique, but J^T lambda must equal -grad f = (-1, -1).
    let jt = sol.lambda[0] + sol.lambda[1] + 2.0 * sol.lambda[2];
    assert!((jt + 1.0).abs() < 1e-6, "{:?}", sol.lambda);
}

/// Records whether any iteration used a Hessian perturbation.
#[derive(Default)]
struct MaxDeltaW(f64);

impl Observer for MaxDeltaW {
    fn on_iter(&mut self, r: &IterRecord, _x: &[f64]) -> Control {
        self.0 = self.0.max(r.delta_w);
        Control::Continue
    }
}

#[test]
fn nonconvex_needs_inertia_correction() {
    // min -(x - 1)^2 + 0.1 x over [0, 3], starting near the maximiser x = 1:
    // the Hessian is -2 everywhere, so every step needs delta_w > 0.
    // Minimisers are the ends; from x0 = 1.2 the descent goes to x = 3
    // (f = -4 + 0.3 = -3.7).
    let p = Dense {
        n: 1,
        m: 0,
        xl: vec![0.0],
        xu: vec![3.0],
        gl: vec![],
        gu: vec![],
        x0: vec![1.2],
        f: |x| Ok(-(x[0] - 1.0).powi(2) + 0.1 * x[0]),
        grad: |x, g| g[0] = -2.0 * (x[0] - 1.0) + 0.1,
        g: no_g,
        jac: no_jac,
        hess: |_, s, _, v| v[0] = -2.0 * s,
        multipliers: None,
    };
    let mut obs = MaxDeltaW::default();
    let sol = solve_with_observer(&p, &settings(), &mut obs).expect("setup");
    assert_eq!(sol.status, Status::Converged);
    assert!((sol.x[0] - 3.0).abs() < 1e-7, "{:?}", sol.x);
    assert!(obs.0 > 0.0, "expected a Hessian perturbation");
}

#[test]
fn nonconvex_with_constraint() {
    // min -x y s.t. x^2 + y^2 = 2: maxima of x y on the circle at (1, 1), (-1, -1).
    let p = Dense {
        n: 2,
        m: 1,
        xl: vec![-INF; 2],
        xu: vec![INF; 2],
        gl: vec![2.0],
        gu: vec![2.0],
        x0: vec![2.0, 0.5],
        f: |x| Ok(-x[0] * x[1]),
        grad: |x, g| {
            g[0] = -x[1];
            g[1] = -x[0];
        },
        g: |x, g| g[0] = x[0] * x[0] + x[1] * x[1],
        jac: |x, v| v.copy_from_slice(&[2.0 * x[0], 2.0 * x[1]]),
        hess: |_, s, l, v| v.copy_from_slice(&[2.0 * l[0], -s, 2.0 * l[0]]),
        multipliers: None,
    };
    let sol = solve(&p, &settings()).expect("setup");
    assert_eq!(sol.status, Status::Converged);
    assert!((sol.objective + 1.0).abs() < 1e-8, "{}", sol.objective);
}

#[test]
fn infeasible_problem_reports_local_infeasibility() {
    // x^2 + 1 <= 0 has no solution; the violation is minimal at x = 0.
    let p = Dense {
        n: 1,
        m: 1,
        xl: vec![-INF],
        xu: vec![INF],
        gl: vec![-INF],
        gu: vec![-1.0],
        x0: vec![2.0],
        f: |x| Ok(x[0]),
        grad: |_, g| g[0] = 1.0,
        g: |x, g| g[0] = x[0] * x[0],
        jac: |x, v| v[0] = 2.0 * x[0],
        hess: |_, _, l, v| v[0] = 2.0 * l[0],
        multipliers: None,
    };
    let sol = solve(&p, &settings()).expect("setup");
    assert_eq!(sol.status, Status::LocallyInfeasible, "{sol:?}");
    assert!(!sol.status.is_converged());
    assert!(sol.x[0].abs() < 1e-3, "{:?}", sol.x);
    assert!(sol.primal_infeasibility > 0.9);
}

#[test]
fn inconsistent_linear_equalities_are_infeasible() {
    // x + y = 1 and x + y = 2.
    let p = Dense {
        n: 2,
        m: 2,
        xl: vec![-INF; 2],
        xu: vec![INF; 2],
        gl: vec![1.0, 2.0],
        gu: vec![1.0, 2.0],
        x0: vec![0.0, 0.0],
        f: |x| Ok(x[0] * x[0] + x[1] * x[1]),
        grad: |x, g| {
            g[0] = 2.0 * x[0];
            g[1] = 2.0 * x[1];
        },
        g: |x, g| {
            g[0] = x[0] + x[1];
            g[1] = x[0] + x[1];
        },
        jac: |_, v| v.copy_from_slice(&[1.0, 1.0, 1.0, 1.0]),
        hess: |_, s, _, v| v.copy_from_slice(&[2.0 * s, 0.0, 2.0 * s]),
        multipliers: None,
    };
    let sol = solve(&p, &settings()).expect("setup");
    assert_eq!(sol.status, Status::LocallyInfeasible, "{sol:?}");
    // Every x + y in [1, 2] minimises the l1 violation |x + y - 1| + |x +
    // y - 2| that the restoration phase reduces; which one is reached
    // depends on the path.
    let sum = sol.x[0] + sol.x[1];
    assert!((1.0 - 1e-3..=2.0 + 1e-3).contains(&sum), "{:?}", sol.x);
}

static LOG_ERRORS: AtomicUsize = AtomicUsize::new(0);

#[test]
fn evaluation_errors_cut_the_step_back() {
    // min x - ln x (x* = 1) with no bound: the first Newton step from x = 10
    // lands at x = -80, where ln is undefined.
    let p = Dense {
        n: 1,
        m: 0,
        xl: vec![-INF],
        xu: vec![INF],
        gl: vec![],
        gu: vec![],
        x0: vec![10.0],
        f: |x| {
            if x[0] <= 0.0 {
                LOG_ERRORS.fetch_add(1, Ordering::Relaxed);
                Err(EvalError("ln of a non-positive number".into()))
            } else {
                Ok(x[0] - x[0].ln())
            }
        },
        grad: |x, g| g[0] = 1.0 - 1.0 / x[0],
        g: no_g,
        jac: no_jac,
        hess: |x, s, _, v| v[0] = s / (x[0] * x[0]),
        multipliers: None,
    };
    let sol = solve(&p, &settings()).expect("setup");
    assert_eq!(sol.status, Status::Converged);
    assert!((sol.x[0] - 1.0).abs() < 1e-7, "{:?}", sol.x);
    assert!(
        LOG_ERRORS.load(Ordering::Relaxed) > 0,
        "the test must trigger an error"
    );
}

#[test]
fn nan_at_trial_points_is_cut_back_too() {
    // Same, but the callback returns NaN instead of an error.
    let p = Dense {
        n: 1,
        m: 0,
        xl: vec![-INF],
        xu: vec![INF],
        gl: vec![],
        gu: vec![],
        x0: vec![10.0],
        f: |x| Ok(x[0] - x[0].ln()),
        grad: |x, g| g[0] = 1.0 - 1.0 / x[0],
        g: no_g,
        jac: no_jac,
        hess: |x, s, _, v| v[0] = s / (x[0] * x[0]),
        multipliers: None,
    };
    let sol = solve(&p, &settings()).expect("setup");
    assert_eq!(sol.status, Status::Converged);
    assert!((sol.x[0] - 1.0).abs() < 1e-7);
}

#[test]
fn nan_at_the_start_is_reported() {
    let mut p = equality_only();
    p.f = |_| Ok(f64::NAN);
    let sol = solve(&p, &settings()).expect("setup");
    assert_eq!(sol.status, Status::EvaluationError);
    assert!(sol.objective.is_nan());
}

#[test]
fn bad_structures_are_rejected() {
    struct BadJac(Dense);
    impl Nlp for BadJac {
        fn dims(&self) -> Dims {
            self.0.dims()
        }
        fn bounds(&self, a: &mut [f64], b: &mut [f64], c: &mut [f64], d: &mut [f64]) {
            self.0.bounds(a, b, c, d)
        }
        fn initial_point(&self, x: &mut [f64]) {
            self.0.initial_point(x)
        }
        fn jacobian_structure(&self, rows: &mut [usize], cols: &mut [usize]) {
            self.0.jacobian_structure(rows, cols);
            cols[1] = 7;
        }
        fn hessian_structure(&self, rows: &mut [usize], cols: &mut [usize]) {
            self.0.hessian_structure(rows, cols)
        }
        fn objective(&self, x: &[f64]) -> Result<f64, EvalError> {
            self.0.objective(x)
        }
        fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
            self.0.gradient(x, g)
        }
        fn constraints(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
            self.0.constraints(x, g)
        }
        fn jacobian_values(&self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
            self.0.jacobian_values(x, v)
        }
        fn hessian_values(
            &self,
            x: &[f64],
            s: f64,
            l: &[f64],
            v: &mut [f64],
        ) -> Result<(), EvalError> {
            self.0.hessian_values(x, s, l, v)
        }
    }
    let err = solve(&BadJac(equality_only()), &settings()).expect_err("bad jacobian");
    assert!(matches!(
        err,
        SolverError::JacobianEntryOutOfRange {
            index: 1,
            col: 7,
            ..
        }
    ));
    assert!(
        err.to_string().contains("jacobian_structure entry 1"),
        "{err}"
    );

    struct UpperHess(Dense);
    impl Nlp for UpperHess {
        fn dims(&self) -> Dims {
            self.0.dims()
        }
        fn bounds(&self, a: &mut [f64], b: &mut [f64], c: &mut [f64], d: &mut [f64]) {
            self.0.bounds(a, b, c, d)
        }
        fn initial_point(&self, x: &mut [f64]) {
            self.0.initial_point(x)
        }
        fn jacobian_structure(&self, rows: &mut [usize], cols: &mut [usize]) {
            self.0.jacobian_structure(rows, cols)
        }
        fn hessian_structure(&self, rows: &mut [usize], cols: &mut [usize]) {
            self.0.hessian_structure(rows, cols);
            rows[1] = 0;
            cols[1] = 1;
        }
        fn objective(&self, x: &[f64]) -> Result<f64, EvalError> {
            self.0.objective(x)
        }
        fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
            self.0.gradient(x, g)
        }
        fn constraints(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
            self.0.constraints(x, g)
        }
        fn jacobian_values(&self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
            self.0.jacobian_values(x, v)
        }
        fn hessian_values(
            &self,
            x: &[f64],
            s: f64,
            l: &[f64],
            v: &mut [f64],
        ) -> Result<(), EvalError> {
            self.0.hessian_values(x, s, l, v)
        }
    }
    let err = solve(&UpperHess(equality_only()), &settings()).expect_err("upper triangle");
    assert!(matches!(
        err,
        SolverError::HessianUpperTriangle { index: 1, .. }
    ));
    assert!(err.to_string().contains("lower triangle"), "{err}");
}

#[test]
fn bad_bounds_and_settings_are_rejected() {
    let mut p = equality_only();
    p.xl = vec![1.0, 0.0];
    p.xu = vec![0.0, 1.0];
    let err = solve(&p, &settings()).expect_err("x_l > x_u");
    assert!(matches!(
        err,
        SolverError::InconsistentBounds {
            what: "variable",
            index: 0,
            ..
        }
    ));

    let mut p = equality_only();
    p.gl = vec![f64::NAN];
    let err = solve(&p, &settings()).expect_err("NaN bound");
    assert!(matches!(
        err,
        SolverError::NanBound {
            what: "constraint",
            index: 0,
            ..
        }
    ));

    let mut p = equality_only();
    p.x0 = vec![f64::NAN, 0.0];
    assert!(matches!(
        solve(&p, &settings()),
        Err(SolverError::NonFiniteInitialPoint { index: 0, .. })
    ));

    let mut s = settings();
    s.tol = -1.0;
    let err = solve(&equality_only(), &s).expect_err("bad tol");
    assert!(err.to_string().contains("`tol`"), "{err}");

    let mut s = settings();
    s.warm_start_init_point = true;
    let err = solve(&equality_only(), &s).expect_err("no multipliers");
    assert!(matches!(err, SolverError::InitialMultipliers(_)));
}

struct StopAt(u32);

impl Observer for StopAt {
    fn on_iter(&mut self, r: &IterRecord, _x: &[f64]) -> Control {
        if r.iter >= self.0 {
            Control::Stop
        } else {
            Control::Continue
        }
    }
}

#[test]
fn observer_can_stop_and_limits_hold() {
    let p = apex_testproblems::hs::problem(71).expect("HS071");
    let sol = solve_with_observer(&p, &settings(), &mut StopAt(2)).expect("setup");
    assert_eq!(sol.status, Status::UserStop);
    assert_eq!(sol.iterations, 2);

    let mut s = settings();
    s.max_iter = 3;
    let sol = solve(&p, &s).expect("setup");
    assert_eq!(sol.status, Status::IterationLimit);
    assert_eq!(sol.iterations, 3);

    let mut s = settings();
    s.max_wall_time = Some(1e-9);
    let sol = solve(&p, &s).expect("setup");
    assert_eq!(sol.status, Status::TimeLimit);
}

#[test]
fn step_clock_times_every_step_once() {
    let p = apex_testproblems::hs::problem(71).expect("HS071");
    let mut clock = StepClock::default();
    let sol = solve_with_observer(&p, &settings(), &mut clock).expect("setup");
    assert!(sol.status.is_converged());
    assert_eq!(clock.steps().len(), sol.iterations as usize);
    assert_eq!(clock.steady(1).len(), sol.iterations as usize - 1);
    assert!(clock.steady(1000).is_empty());
    let stepped: std::time::Duration = clock.steps().iter().sum();
    assert!(
        stepped <= sol.stats.total_time,
        "{stepped:?} > {:?}",
        sol.stats.total_time
    );
    // A second solve starts a new record.
    let sol = solve_with_observer(&p, &settings(), &mut clock).expect("setup");
    assert_eq!(clock.steps().len(), sol.iterations as usize);
}

#[test]
fn warm_start_from_a_solution_is_quick() {
    let p = apex_testproblems::hs::problem(71).expect("HS071");
    let cold = solve(&p, &settings()).expect("setup");
    assert_eq!(cold.status, Status::Converged);

    struct Warm<'a>(&'a apex_testproblems::hs::HsProblem, Vec<f64>, Multipliers);
    impl Nlp for Warm<'_> {
        fn dims(&self) -> Dims {
            self.0.dims()
        }
        fn bounds(&self, a: &mut [f64], b: &mut [f64], c: &mut [f64], d: &mut [f64]) {
            self.0.bounds(a, b, c, d)
        }
        fn initial_point(&self, x: &mut [f64]) {
            x.copy_from_slice(&self.1)
        }
        fn initial_multipliers(&self) -> Option<Multipliers> {
            Some(self.2.clone())
        }
        fn jacobian_structure(&self, rows: &mut [usize], cols: &mut [usize]) {
            self.0.jacobian_structure(rows, cols)
        }
        fn hessian_structure(&self, rows: &mut [usize], cols: &mut [usize]) {
            self.0.hessian_structure(rows, cols)
        }
        fn objective(&self, x: &[f64]) -> Result<f64, EvalError> {
            self.0.objective(x)
        }
        fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
            self.0.gradient(x, g)
        }
        fn constraints(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
            self.0.constraints(x, g)
        }
        fn jacobian_values(&self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
            self.0.jacobian_values(x, v)
        }
        fn hessian_values(
            &self,
            x: &[f64],
            s: f64,
            l: &[f64],
            v: &mut [f64],
        ) -> Result<(), EvalError> {
            self.0.hessian_values(x, s, l, v)
        }
    }
    let warm = Warm(
        &p,
        cold.x.clone(),
        Multipliers {
            lambda: cold.lambda.clone(),
            z_lower: cold.z_lower.clone(),
            z_upper: cold.z_upper.clone(),
        },
    );
    let mut s = settings();
    s.warm_start_init_point = true;
    s.mu_init = 1e-6;
    s.warm_start_bound_push = 1e-9;
    s.warm_start_bound_frac = 1e-9;
    s.warm_start_mult_bound_push = 1e-9;
    let sol = solve(&warm, &s).expect("setup");
    assert_eq!(sol.status, Status::Converged);
    assert!((sol.objective - cold.objective).abs() < 1e-7);
    assert!(
        sol.iterations * 2 <= cold.iterations,
        "warm {} vs cold {} iterations",
        sol.iterations,
        cold.iterations
    );
}

/// Records whether any iterate belonged to the restoration phase.
#[derive(Default)]
struct SawRestoration(bool);

impl Observer for SawRestoration {
    fn on_iter(&mut self, r: &IterRecord, _x: &[f64]) -> Control {
        self.0 |= r.restoration;
        Control::Continue
    }
}

#[test]
fn waechter_biegler_example_ends_in_an_l1_stationary_point() {
    // Waechter and Biegler (2000), "Failure of global convergence for a class
    // of interior point methods for nonlinear programming", Math. Program. 88:
    // min x1 s.t. x1^2 - x2 - 1 = 0, x1 - x3 - 1/2 = 0, x2, x3 >= 0 from
    // (-2, 1, 1); the solution is (1, 0, 1/2). Newton steps cut by the
    // fraction-to-the-boundary rule stall at an infeasible point, and the
    // filter method enters restoration. Restoration minimises the *l1*
    // violation |c1| + |c2|, which has a strict local minimiser at
    // (-1, 0, 0): there c1 = 0 and, with x2 = 0 at its bound, moving x1 up
    // costs 2 per unit in |c1| and gains 1 in |c2|. So from this start an
    // l1 restoration phase (ours, as IPOPT's) can only report local
    // infeasibility at that point; what matters is that it says so instead
    // of claiming convergence.
    let p = wb_example();
    for strategy in [
        apex_nlp::MuStrategy::Adaptive,
        apex_nlp::MuStrategy::Monotone,
    ] {
        let mut s = settings();
        s.mu_strategy = strategy;
        let mut saw = SawRestoration::default();
        let sol = solve_with_observer(&p, &s, &mut saw).expect("setup");
        assert_eq!(sol.status, Status::LocallyInfeasible, "{strategy:?}");
        assert!(
            saw.0 && sol.stats.restoration_iterations > 0,
            "{strategy:?}"
        );
        let want = [-1.0, 0.0, 0.0];
        for (x, w) in sol.x.iter().zip(want) {
            assert!((x - w).abs() < 1e-6, "{strategy:?}: {:?}", sol.x);
        }
        assert!((sol.primal_infeasibility - 1.5).abs() < 1e-6);
    }
}

fn wb_example() -> Dense {
    Dense {
        n: 3,
        m: 2,
        xl: vec![-INF, 0.0, 0.0],
        xu: vec![INF; 3],
        gl: vec![1.0, 0.5],
        gu: vec![1.0, 0.5],
        x0: vec![-2.0, 1.0, 1.0],
        f: |x| Ok(x[0]),
        grad: |_, g| {
            g[0] = 1.0;
            g[1] = 0.0;
            g[2] = 0.0;
        },
        g: |x, g| {
            g[0] = x[0] * x[0] - x[1];
            g[1] = x[0] - x[2];
        },
        jac: |x, v| v.copy_from_slice(&[2.0 * x[0], -1.0, 0.0, 1.0, 0.0, -1.0]),
        hess: |_, _, l, v| {
            v.fill(0.0);
            v[0] = 2.0 * l[0];
        },
        multipliers: None,
    }
}

#[test]
fn waechter_biegler_example_from_a_feasible_side_start_converges() {
    // From x0 = (2, 1, 1) (right of the l1 trap) the same problem solves.
    let mut p = wb_example();
    p.x0 = vec![2.0, 1.0, 1.0];
    let sol = solve(&p, &settings()).expect("setup");
    assert_eq!(sol.status, Status::Converged);
    assert!(
        (sol.x[0] - 1.0).abs() < 1e-7 && (sol.x[2] - 0.5).abs() < 1e-7,
        "{:?}",
        sol.x
    );
}

#[test]
fn restoration_returns_to_the_main_phase() {
    // Path-dependent regression test: HS012 with adaptive mu, and HS027
    // with monotone mu and the unperturbed matrix tried every iteration
    // (IPOPT's rule), take a restoration step and then converge, which
    // exercises the return to the original filter with least-squares
    // multipliers. If a change of the algorithm alters the path, pick
    // another case that still enters restoration (`cargo run --release -p
    // apex-nlp --example hs_all` lists them).
    let cases = [
        (12, apex_nlp::MuStrategy::Adaptive, 2),
        (27, apex_nlp::MuStrategy::Monotone, 1),
    ];
    for (number, strategy, period) in cases {
        let p = apex_testproblems::hs::problem(number).expect("HS problem");
        let mut s = settings();
        s.mu_strategy = strategy;
        s.reg_unperturbed_trial_period = period;
        let sol = solve(&p, &s).expect("setup");
        assert_eq!(sol.status, Status::Converged, "HS{number:03}");
        assert!(
            sol.stats.restoration_iterations > 0,
            "HS{number:03}: no restoration"
        );
        let f = p.optimal_objective;
        assert!(
            (sol.objective - f).abs() <= 1e-6 * f.abs().max(1.0),
            "HS{number:03}"
        );
    }
}
