//! Development aid: solve the scalable problems at several sizes and print
//! errors, iterations and timings.
//! `cargo run --release -p apex-nlp --example scalable_run -- [bd|brach] N...`
//!
//! Settings from the environment: `PL` print level, `THETA`
//! (`mu_superlinear_decrease_power`), `KMU` (`mu_linear_decrease_factor`),
//! `TOL`, `RELAX` (`bound_relax_factor`), `THREADS` (`linsolve_threads`),
//! `DC` (`reg_static_jacobian`), `NOPAIRS` (no `2 x 2` pivot pairs),
//! `MONOTONE` / `ADAPTIVE` (`mu_strategy`), `MAXIT` (`max_iter`).
use std::time::Instant;

use apex_nlp::{Nlp, Settings, StepClock, solve_with_observer};
use apex_testproblems::scalable::{Brachistochrone, BrysonDenham};

/// Median and mean of the steps after the first (which carries the first
/// touch of the factor's memory), in milliseconds.
fn steady_ms(clock: &StepClock) -> (f64, f64) {
    let mut v: Vec<f64> = clock
        .steady(1)
        .iter()
        .map(|d| 1e3 * d.as_secs_f64())
        .collect();
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], mean)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).cloned().unwrap_or_else(|| "bd".into());
    let sizes: Vec<usize> = args[2..].iter().filter_map(|a| a.parse().ok()).collect();
    let mut s = Settings::default();
    s.print_level = std::env::var("PL")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1);
    if let Some(t) = std::env::var("THETA").ok().and_then(|v| v.parse().ok()) {
        s.mu_superlinear_decrease_power = t;
    }
    if let Some(t) = std::env::var("KMU").ok().and_then(|v| v.parse().ok()) {
        s.mu_linear_decrease_factor = t;
    }
    if let Some(t) = std::env::var("TOL").ok().and_then(|v| v.parse().ok()) {
        s.tol = t;
    }
    if let Some(t) = std::env::var("RELAX").ok().and_then(|v| v.parse().ok()) {
        s.bound_relax_factor = t;
    }
    if let Some(t) = std::env::var("THREADS").ok().and_then(|v| v.parse().ok()) {
        s.linsolve_threads = t;
    }
    if let Some(t) = std::env::var("DC").ok().and_then(|v| v.parse().ok()) {
        s.reg_static_jacobian = t;
    }
    if let Some(t) = std::env::var("MAXIT").ok().and_then(|v| v.parse().ok()) {
        s.max_iter = t;
    }
    if std::env::var("NOPAIRS").is_ok() {
        s.linsolve_pivot_pairs = false;
    }
    if std::env::var("MONOTONE").is_ok() {
        s.mu_strategy = apex_nlp::MuStrategy::Monotone;
    }
    if std::env::var("ADAPTIVE").is_ok() {
        s.mu_strategy = apex_nlp::MuStrategy::Adaptive;
    }
    for n in sizes {
        let (p, jstar): (Box<dyn Nlp>, f64) = if which == "bd" {
            let p = BrysonDenham::new(n);
            let j = p.optimal_objective();
            (Box::new(p), j)
        } else {
            let p = Brachistochrone::new(n);
            let j = p.optimal_objective();
            (Box::new(p), j)
        };
        let mut clock = StepClock::default();
        let t0 = Instant::now();
        let sol = solve_with_observer(p.as_ref(), &s, &mut clock).expect("setup");
        let wall = t0.elapsed().as_secs_f64();
        let (median, mean) = steady_ms(&clock);
        let first = clock
            .steps()
            .first()
            .map_or(f64::NAN, |d| 1e3 * d.as_secs_f64());
        let err = sol.objective - jstar;
        println!(
            "{which} N = {n}: {:?} iters {} J = {:.12} J* = {:.12} err = {:.3e} err*N^2 = {:.4} time {:.3} s ({:.2} ms/iter)",
            sol.status,
            sol.iterations,
            sol.objective,
            jstar,
            err,
            err * (n * n) as f64,
            sol.stats.total_time.as_secs_f64(),
            1e3 * sol.stats.total_time.as_secs_f64() / sol.iterations.max(1) as f64
        );
        println!(
            "  wall {:.3} s (symbolic {:.1} ms); first step {:.2} ms; the others: median {:.3} ms, mean {:.3} ms",
            wall,
            1e3 * sol.stats.symbolic.time.as_secs_f64(),
            first,
            median,
            mean
        );
    }
}
