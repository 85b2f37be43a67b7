//! The full model (ST-DQ) converges from the default homotopy, with the
//! default scheme and solver settings and no per-track tuning, on a few of
//! the circuits in `../shared/tracks/` (the README's robustness table covers
//! all of them: `apex solve --track T --battery on|off --json F`), and so
//! does the constant-efficiency model from its own (`--model st-ce`). Each
//! solution passes the checks every result must: converged, finite lap time
//! within 1 % of the value measured when the test was written, a small constraint violation, and a
//! state of charge closing the lap.

use std::path::PathBuf;

use apex_study::case::{Case, CaseRunner, ModelChoice};
use apex_study::runner::ApexRunner;

fn track(file: &str) -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/tracks/"
    ))
    .join(file)
}

fn solve(file: &str, battery: bool, lap_range: (f64, f64)) {
    solve_model(
        ModelChoice::parse("st-dq").unwrap(),
        file,
        battery,
        lap_range,
    );
}

fn solve_model(model: ModelChoice, file: &str, battery: bool, lap_range: (f64, f64)) {
    let case = Case {
        name: format!("{model}-{file}-{}", if battery { "on" } else { "off" }),
        track: track(file),
        car: toml::Table::new(),
        model: model.clone(),
        battery,
        ds_m: 5.0,
        scheme: apex_ocp::Scheme::default().name().into(),
        solver: toml::Table::new(),
        homotopy: model.default_homotopy(),
        strategy: Default::default(),
        warm_start_from: None,
    };
    let out = ApexRunner::new().run(&case, None);
    let stages: Vec<String> = out
        .stages
        .iter()
        .map(|s| format!("{} {} {}", s.name, s.status.name(), s.iterations))
        .collect();
    eprintln!(
        "{}: {} lap {:?} its {} time {:.1} s viol {:?} [{}]",
        case.name,
        out.status,
        out.lap_time_s,
        out.iterations,
        out.solve_time_s,
        out.max_violation,
        stages.join(", ")
    );
    assert!(out.status.is_converged(), "{}: {}", case.name, out.status);
    let lap = out.lap_time_s.expect("a converged case has a lap time");
    assert!(
        (lap_range.0..lap_range.1).contains(&lap),
        "{}: lap {lap}",
        case.name
    );
    assert!(
        out.max_violation.is_some_and(|v| v < 1e-6),
        "{:?}",
        out.max_violation
    );
    let shape = out.shape.expect("single-track models have a lap shape");
    assert!((shape.soc_end - shape.soc_start).abs() < 0.01);
}

#[test]
fn bench_a_battery_on() {
    // Measured 105.152 s (Hermite-Simpson, 5 m); the ranges are +-1 %.
    solve("bench/bench-a.kappa.csv", true, (104.1, 106.2));
}

#[test]
fn mugello_battery_off() {
    // Measured 143.431 s.
    solve("Mugello.kappa.csv", false, (142.0, 144.9));
}

#[test]
fn catalunya_battery_on() {
    // Measured 136.680 s.
    solve("Catalunya.csv", true, (135.3, 138.1));
}

#[test]
fn mugello_constant_efficiency_battery_on() {
    // Measured 142.029 s (`qss, pm, st-ce-wide, st-ce`).
    solve_model(
        ModelChoice::parse("st-ce").unwrap(),
        "Mugello.kappa.csv",
        true,
        (140.6, 143.5),
    );
}
