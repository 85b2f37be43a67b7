//! All lap-time sensitivities of one solve against that solve, in one run:
//! the full ST-DQ homotopy on Mugello at ds = 5 m (`solve`), and every car
//! parameter's `dT/dp` and `dJ/dp` with the width prices from its
//! converged solution (`sensitivities`: the KKT matrix at the solution,
//! its analysis and factorisation, one adjoint solve, one model pass per
//! parameter and difference side).
//!
//! `cargo bench -p apex-benches --bench sensitivity`

use apex_lap::sensitivity::sensitivities;
use apex_lap::{LapSolver, LapSpec};
use apex_model::registry::ModelChoice;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;

fn spec() -> LapSpec {
    let model = ModelChoice::parse("st-dq").unwrap();
    LapSpec {
        track: concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../shared/tracks/Mugello.kappa.csv"
        )
        .into(),
        car: toml::Table::new(),
        homotopy: model.default_homotopy(),
        model,
        battery: true,
        ds_m: 5.0,
        scheme: "hermite-simpson-penalised".into(),
        solver: toml::Table::new(),
        strategy: Default::default(),
    }
}

fn bench(c: &mut Criterion) {
    let spec = spec();
    let solve = || {
        LapSolver::new()
            .solve(&spec, None, None, &mut |_| None)
            .unwrap()
    };
    let run = solve();
    assert!(run.lap.converged());
    let mut group = c.benchmark_group("mugello_ds5_sensitivity");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(30));
    group.bench_function("solve", |b| {
        b.iter(|| black_box(solve().lap.trajectory.lap_time))
    });
    group.bench_function("sensitivities", |b| {
        b.iter(|| black_box(sensitivities(&run, &spec).unwrap().parameters.len()))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
