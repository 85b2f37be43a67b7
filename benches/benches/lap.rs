//! Whole lap solves, as `apex solve` runs them: quasi-steady-state guess,
//! homotopy and interior-point solves on Mugello (`../shared/tracks`);
//! and the transcription's share of one solver iteration on its own
//! (`nlp_calls`: problem set-up and each NLP evaluation the solver makes,
//! the model evaluated at every collocation point and the values
//! assembled).
//!
//! The full group also times Magic Formula tyres beside the linear ones
//! (`st-dq-mf-homotopy`, `st-dq-mf-e-0.5-homotopy`) and an ensemble member
//! warm-started from the nominal solve (`st-dq-warm-member`).
//!
//! `cargo bench -p apex-benches --bench lap` (filter e.g. `-- nlp_calls`;
//! `APEX_BENCH_SOLVER='linsolve_threads = 1'` passes solver options, here
//! the sequential factorisation).

use apex_model::{Car, PointMass, VehicleModel, qss_lap};
use apex_nlp::Nlp;
use apex_ocp::{LapProblem, Mesh, Samples, Scheme};
use apex_study::case::{Case, CaseRunner, ModelChoice};
use apex_study::runner::ApexRunner;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

fn mugello() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/tracks/Mugello.kappa.csv"
    ))
}

fn case(model: ModelChoice, battery: bool, scheme: &str) -> Case {
    Case {
        name: format!("{}-{}", model.name(), scheme),
        track: mugello(),
        car: toml::Table::new(),
        model: model.clone(),
        battery,
        ds_m: 5.0,
        scheme: scheme.into(),
        solver: solver_options(),
        homotopy: model.default_homotopy(),
        strategy: Default::default(),
        warm_start_from: None,
    }
}

/// Car overrides: Magic Formula tyres on both axles, `B = 14.65, C = 1.3,
/// mu = 1.05` (the linear tyre's cornering stiffness, 20 /rad) and
/// curvature factor `e`.
fn magic_formula_tyres(e: f64) -> toml::Table {
    let tyre = format!(
        "type = \"MagicFormula\"\nstiffness_factor = 14.65\nshape_factor = 1.3\n\
         curvature_factor = {e:?}\nfriction_coefficient = 1.05\n"
    );
    format!("[tyres.front]\n{tyre}[tyres.rear]\n{tyre}")
        .parse()
        .expect("car overrides")
}

/// Solver options of every case: `APEX_BENCH_SOLVER` (TOML, e.g.
/// `linsolve_threads = 1`), default none.
fn solver_options() -> toml::Table {
    match std::env::var("APEX_BENCH_SOLVER") {
        Ok(text) => text
            .parse()
            .expect("APEX_BENCH_SOLVER: solver options as TOML"),
        Err(_) => toml::Table::new(),
    }
}

fn solve(case: &Case) -> f64 {
    let outcome = ApexRunner::new().run(case, None);
    assert!(
        outcome.status.is_converged(),
        "{}: {}",
        case.name,
        outcome.status
    );
    outcome.lap_time_s.expect("converged")
}

fn laps(c: &mut Criterion) {
    let mut group = c.benchmark_group("mugello_ds5");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    for scheme in ["hermite-simpson", "trapezoidal"] {
        let pm = case(ModelChoice::parse("pm").unwrap(), false, scheme);
        group.bench_function(format!("pm/{scheme}"), |b| b.iter(|| solve(&pm)));
    }
    group.finish();
    let mut group = c.benchmark_group("mugello_ds5_full");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(60));
    for scheme in [
        "hermite-simpson",
        "trapezoidal",
        "hermite-simpson-penalised",
    ] {
        let dq = case(ModelChoice::parse("st-dq").unwrap(), true, scheme);
        group.bench_function(format!("st-dq-homotopy/{scheme}"), |b| {
            b.iter(|| solve(&dq))
        });
    }
    // The Magic Formula tyres of the linear ones' cornering stiffness
    // (`E = 0` and `E = -0.5`) beside them: the default homotopy solves
    // their linear relatives first (`st-dq-simple-wide`).
    for (name, curvature) in [("mf", 0.0), ("mf-e-0.5", -0.5)] {
        for scheme in ["hermite-simpson-penalised", "trapezoidal"] {
            let mut mf = case(ModelChoice::parse("st-dq").unwrap(), true, scheme);
            mf.car = magic_formula_tyres(curvature);
            group.bench_function(format!("st-dq-{name}-homotopy/{scheme}"), |b| {
                b.iter(|| solve(&mf))
            });
        }
    }
    // An ensemble member: the car 50 kg heavier, warm-started from the
    // nominal car's solution as `apex run` does (the wide-smoothing stage,
    // then the model; the reference's analysis reused).
    let runner = ApexRunner::new();
    let nominal = case(
        ModelChoice::parse("st-dq").unwrap(),
        true,
        "hermite-simpson",
    );
    let reference = runner.run(&nominal, None);
    assert!(reference.status.is_converged(), "{}", reference.status);
    let mut heavier = nominal.clone();
    heavier.name = "mass-1100".into();
    heavier.car = "chassis.mass_kg = 1100.0".parse().expect("car overrides");
    group.bench_function("st-dq-warm-member/hermite-simpson", |b| {
        b.iter(|| {
            let outcome = runner.run(&heavier, Some(&reference));
            assert!(outcome.status.is_converged(), "{}", outcome.status);
            outcome.lap_time_s
        })
    });
    group.finish();
}

/// A 3-lap stint from a full battery (SoC 0.9, free end) against the
/// single charge-sustaining lap, ST-DQ on Mugello at 5 m, trapezoidal: the
/// stint's time includes the single lap it starts from (laid end to end).
fn stint(c: &mut Criterion) {
    let mut group = c.benchmark_group("mugello_ds5_stint");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(60));
    let lap = case(ModelChoice::parse("st-dq").unwrap(), true, "trapezoidal");
    let mut three = lap.clone();
    three.name = "stint-3".into();
    three.strategy = apex_lap::Strategy {
        laps: 3,
        soc_start: Some(0.9),
        soc_end: apex_lap::SocEnd::Free,
        ..Default::default()
    };
    group.bench_function("st-dq-lap/trapezoidal", |b| b.iter(|| solve(&lap)));
    group.bench_function("st-dq-stint-3/trapezoidal", |b| b.iter(|| solve(&three)));
    group.finish();
}

/// The problem of one stage on Mugello at ds = 5 m, from the
/// quasi-steady-state lap (as the homotopy's first stage starts).
fn mugello_problem(model: &str) -> (Mesh, Samples, Arc<dyn VehicleModel>) {
    let track = apex_track::load(&mugello()).expect("Mugello track");
    let mesh = Mesh::from_track(&track, 5.0).expect("mesh");
    let car = Car::default();
    let pm = PointMass::new(&car).expect("point mass");
    let kappa: Vec<f64> = (0..mesh.intervals())
        .map(|k| mesh.road_node(k).kappa)
        .collect();
    let qss = qss_lap(&pm, &kappa, mesh.step(0)).expect("qss lap");
    let samples = Samples::from_kinematics(mesh.length(), mesh.nodes().to_vec(), qss.kinematics());
    let model: Arc<dyn VehicleModel> =
        Arc::from(apex_model::registry::build(model, &car).expect("model"));
    (mesh, samples, model)
}

fn build(
    mesh: &Mesh,
    samples: &Samples,
    model: &Arc<dyn VehicleModel>,
    scheme: Scheme,
) -> LapProblem {
    let m = model.clone();
    let columns = samples.columns_of(m.as_ref());
    LapProblem::new(model.clone(), mesh.clone(), scheme, &|s, road, z| {
        samples.guess_with(m.as_ref(), &columns, s, road, z)
    })
    .expect("problem")
}

fn nlp_calls(c: &mut Criterion) {
    let mut group = c.benchmark_group("nlp_calls");
    group.sample_size(20);
    for (model, scheme) in [
        ("pm", Scheme::HermiteSimpson),
        ("st-dq", Scheme::Trapezoidal),
        ("st-dq", Scheme::HermiteSimpson),
    ] {
        let (mesh, samples, m) = mugello_problem(model);
        let id = format!("{model}/{scheme}");
        group.bench_function(format!("{id}/new"), |b| {
            b.iter(|| build(&mesh, &samples, &m, scheme))
        });
        let problem = build(&mesh, &samples, &m, scheme);
        let d = problem.dims();
        let mut x0 = vec![0.0; d.n];
        problem.initial_point(&mut x0);
        // two nearby points, alternated, so that no call hits the cache
        let mut x1 = x0.clone();
        x1[0] += 1e-9;
        let xs = [x0, x1];
        let lambda: Vec<f64> = (0..d.m).map(|i| (i % 13) as f64 * 0.1 - 0.6).collect();
        let (mut g, mut grad) = (vec![0.0; d.m], vec![0.0; d.n]);
        let (mut jac, mut hess) = (vec![0.0; d.nnz_jacobian], vec![0.0; d.nnz_hessian]);
        let mut k = 0;
        group.bench_function(format!("{id}/objective+constraints"), |b| {
            b.iter(|| {
                k ^= 1;
                let f = problem.objective(&xs[k]).expect("objective");
                problem.constraints(&xs[k], &mut g).expect("constraints");
                black_box(f)
            })
        });
        group.bench_function(format!("{id}/gradient+jacobian"), |b| {
            b.iter(|| {
                k ^= 1;
                problem.gradient(&xs[k], &mut grad).expect("gradient");
                problem.jacobian_values(&xs[k], &mut jac).expect("jacobian");
                black_box(jac[0])
            })
        });
        group.bench_function(format!("{id}/hessian"), |b| {
            b.iter(|| {
                k ^= 1;
                problem
                    .hessian_values(&xs[k], 1.0, &lambda, &mut hess)
                    .expect("hessian");
                black_box(hess[0])
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    // no plots: the plotting backend finds no font on this machine
    config = Criterion::default().without_plots();
    targets = nlp_calls, laps, stint
}
criterion_main!(benches);
