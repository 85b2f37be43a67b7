//! Development aid: solve the whole Hock-Schittkowski set with settings from
//! environment variables (THETA, KMU, MINREF, MONOTONE, ADAPTIVE, PERIOD,
//! RETRY) and print a one-line summary
//! per failure plus total iterations.
fn main() {
    let mut s = apex_nlp::Settings::default();
    if let Some(t) = std::env::var("THETA").ok().and_then(|v| v.parse().ok()) {
        s.mu_superlinear_decrease_power = t;
    }
    if let Some(t) = std::env::var("KMU").ok().and_then(|v| v.parse().ok()) {
        s.mu_linear_decrease_factor = t;
    }
    if let Some(t) = std::env::var("MINREF").ok().and_then(|v| v.parse().ok()) {
        s.linsolve_min_refinement_steps = t;
    }
    if let Some(t) = std::env::var("PERIOD").ok().and_then(|v| v.parse().ok()) {
        s.reg_unperturbed_trial_period = t;
    }
    if std::env::var("RETRY").is_ok() {
        s.reg_retry_last_perturbation = true;
    }
    if std::env::var("MONOTONE").is_ok() {
        s.mu_strategy = apex_nlp::MuStrategy::Monotone;
    }
    if std::env::var("ADAPTIVE").is_ok() {
        s.mu_strategy = apex_nlp::MuStrategy::Adaptive;
    }
    let (mut solved, mut total, mut iters) = (0, 0, 0);
    for p in apex_testproblems::hs::all() {
        total += 1;
        let sol = apex_nlp::solve(&p, &s).expect("setup");
        iters += sol.iterations;
        if sol.stats.restoration_iterations > 0 {
            println!(
                "  HS{:03} used {} restoration iterations: {:?}",
                p.number, sol.stats.restoration_iterations, sol.status
            );
        }
        let f = p.optimal_objective;
        let ok = sol.status.is_converged() && (sol.objective - f).abs() <= 1e-6 * f.abs().max(1.0);
        if ok {
            solved += 1;
        } else {
            println!(
                "  HS{:03} {:?} f = {:.8e} (f* = {:.8e}) iters {}",
                p.number, sol.status, sol.objective, f, sol.iterations
            );
        }
    }
    println!("solved {solved}/{total}, total iterations {iters}");
}
