//! The interior-point solver on the scalable problems of
//! `apex_testproblems::scalable` at N = 1 000, 10 000, 100 000 intervals.
//!
//! In the groups `bryson_denham` and `brachistochrone` each benchmark is
//! one full solve, with default settings for the brachistochrone and the
//! adaptive `mu` rule for Bryson-Denham (whose iteration count is mesh
//! independent only with that rule). The throughput is set to the number of
//! iterations of that solve, so criterion's "elem/s" is iterations per
//! second; its inverse still carries the one-off work of a solve (setup,
//! symbolic analysis, first touch of the factor's memory).
//!
//! The groups `bryson_denham_iteration` and `brachistochrone_iteration`
//! time one interior-point iteration itself: the wall time of the steps
//! after the first of each solve ([`apex_nlp::StepClock`]), summed over as
//! many solves as criterion asks iterations for. This is the figure that
//! must grow linearly with N.
//!
//! `cargo bench -p apex-benches --bench nlp`; `APEX_BENCH_N=10000` (a
//! comma-separated list) restricts the sizes, e.g. for profiling.

use std::time::Duration;

use apex_nlp::{Nlp, Settings, Solution, StepClock, solve, solve_with_observer};
use apex_testproblems::scalable::{Brachistochrone, BrysonDenham};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

fn run(p: &dyn Nlp, s: &Settings) -> Solution {
    let sol = solve(p, s).expect("valid problem");
    assert!(sol.status.is_converged(), "{:?}", sol.status);
    sol
}

fn describe(name: &str, n: usize, sol: &Solution) {
    let st = &sol.stats;
    let it = f64::from(sol.iterations.max(1));
    eprintln!(
        "{name} N = {n}: {} iterations, {:.1} ms total, {:.3} ms/iteration \
         (functions {:.1} ms, factorisation {:.1} ms in {} calls, solves {:.1} ms in {} calls, \
         residuals {:.1} ms in {} calls, symbolic {:.1} ms in {} calls)",
        sol.iterations,
        1e3 * st.total_time.as_secs_f64(),
        1e3 * st.total_time.as_secs_f64() / it,
        1e3 * st.function_time().as_secs_f64(),
        1e3 * st.factorization.time.as_secs_f64(),
        st.factorization.count,
        1e3 * st.solve.time.as_secs_f64(),
        st.solve.count,
        1e3 * st.residual.time.as_secs_f64(),
        st.residual.count,
        1e3 * st.symbolic.time.as_secs_f64(),
        st.symbolic.count,
    );
}

/// The sizes to run: `APEX_BENCH_N` or 1 000, 10 000, 100 000.
fn sizes() -> Vec<usize> {
    match std::env::var("APEX_BENCH_N") {
        Ok(v) => v
            .split(',')
            .map(|t| {
                t.trim()
                    .parse()
                    .expect("APEX_BENCH_N: comma-separated sizes")
            })
            .collect(),
        Err(_) => vec![1_000, 10_000, 100_000],
    }
}

/// Wall time of `iters` steady iterations (the steps after each solve's
/// first), taken from as many solves as that needs.
fn steady_iterations(p: &dyn Nlp, s: &Settings, iters: u64) -> Duration {
    let mut clock = StepClock::default();
    let mut total = Duration::ZERO;
    let mut done = 0;
    while done < iters {
        let sol = solve_with_observer(p, s, &mut clock).expect("valid problem");
        assert!(sol.status.is_converged(), "{:?}", sol.status);
        assert!(!clock.steady(1).is_empty(), "a solve of one step");
        for &d in clock.steady(1).iter().take((iters - done) as usize) {
            total += d;
            done += 1;
        }
    }
    total
}

/// Builds a scalable problem with `N` intervals.
type Make = fn(usize) -> Box<dyn Nlp>;

fn problems() -> [(&'static str, Make); 2] {
    [
        (
            "bryson_denham",
            (|n| Box::new(BrysonDenham::new(n)) as Box<dyn Nlp>) as Make,
        ),
        ("brachistochrone", |n| Box::new(Brachistochrone::new(n))),
    ]
}

fn settings_for(name: &str) -> Settings {
    let mut settings = Settings::default();
    if name == "bryson_denham" {
        settings.mu_strategy = apex_nlp::MuStrategy::Adaptive;
    }
    settings
}

fn per_iteration(c: &mut Criterion) {
    for (name, make) in problems() {
        let settings = settings_for(name);
        let mut group = c.benchmark_group(format!("{name}_iteration"));
        group.sample_size(10).warm_up_time(Duration::from_secs(1));
        for n in sizes() {
            let p = make(n);
            if n >= 100_000 {
                group.measurement_time(Duration::from_secs(30));
            }
            group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
                b.iter_custom(|iters| steady_iterations(p.as_ref(), &settings, iters))
            });
        }
        group.finish();
    }
}

fn scalable(c: &mut Criterion) {
    for (name, make) in problems() {
        let settings = settings_for(name);
        let mut group = c.benchmark_group(name);
        group.sample_size(10).warm_up_time(Duration::from_secs(1));
        for n in sizes() {
            let p = make(n);
            let sol = run(p.as_ref(), &settings);
            describe(name, n, &sol);
            group.throughput(Throughput::Elements(u64::from(sol.iterations)));
            if n >= 100_000 {
                group.measurement_time(Duration::from_secs(30));
            }
            group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
                b.iter(|| run(p.as_ref(), &settings))
            });
        }
        group.finish();
    }
}

criterion_group! {
    name = benches;
    // No plots: the plotters backend needs a system font this machine lacks.
    config = Criterion::default().without_plots();
    targets = scalable, per_iteration
}
criterion_main!(benches);
