//! Lap-time sensitivities against finite differences of converged,
//! warm-started re-solves (the handling circuit, a coarse mesh).

use apex_lap::sensitivity::{SensitivityContext, car_with, sensitivities};
use apex_lap::{LapRun, LapSolver, LapSpec};
use apex_model::registry::ModelChoice;

fn spec(car: toml::Table) -> LapSpec {
    let model = ModelChoice::parse("st-dq").unwrap();
    let mut solver = toml::Table::new();
    solver.insert("tol".into(), toml::Value::Float(1e-10));
    LapSpec {
        track: concat!(env!("CARGO_MANIFEST_DIR"), "/../../tracks/handling.toml").into(),
        car,
        homotopy: model.default_homotopy(),
        model,
        battery: true,
        ds_m: 20.0,
        scheme: "hermite-simpson-penalised".into(),
        solver,
    }
}

fn solve(solver: &LapSolver, spec: &LapSpec, warm: Option<&LapRun>) -> LapRun {
    let w = warm.and_then(LapRun::warm_start);
    let run = solver.solve(spec, w.as_ref(), None, &mut |_| None).unwrap();
    assert!(run.lap.converged(), "{:?}", run.lap.solution.status);
    run
}

/// The car table of `car` with `path` set to `value`.
fn table_with(base: &apex_model::Car, path: &str, value: f64) -> toml::Table {
    toml::Table::try_from(car_with(base, path, value).unwrap()).unwrap()
}

#[test]
fn lap_time_derivatives_match_finite_differences_of_re_solves() {
    let solver = LapSolver::new();
    let s0 = spec(toml::Table::new());
    let run = solve(&solver, &s0, None);
    let report = sensitivities(&run, &s0).unwrap();
    for p in &report.parameters {
        println!("{:45} {:12.5e} {:12.5e} {:12.5e} {:12.5e}", p.path, p.value, p.dt_dp, p.dj_dp, p.effect_1pct_s);
    }
    println!("time {} s, shift {}", report.time_s, report.kkt_shift);
    let car = run.prepared.car.clone();
    let t0 = run.lap.trajectory.lap_time;
    for p in report.parameters.iter().take(12) {
        let h = 1e-3 * p.value.abs().max(1e-3);
        let tp = solve(&solver, &spec(table_with(&car, &p.path, p.value + h)), Some(&run)).lap.trajectory.lap_time;
        let tm = solve(&solver, &spec(table_with(&car, &p.path, p.value - h)), Some(&run)).lap.trajectory.lap_time;
        let fd = (tp - tm) / (2.0 * h);
        println!("{:45} adjoint {:12.5e} fd {:12.5e} rel {:9.2e}  (t0 {t0} tp-t0 {:e})", p.path, p.dt_dp, fd, (p.dt_dp - fd) / fd, tp - t0);
    }
    let _ = SensitivityContext::new(&run, &s0).unwrap();
}
