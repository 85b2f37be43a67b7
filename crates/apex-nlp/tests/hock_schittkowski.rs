//! The Hock-Schittkowski collection from the published starting points.
//!
//! Every problem of [`apex_testproblems::hs::all`] must converge with the
//! objective within `1e-6 max(1, |f*|)` of the published optimum, except the
//! known failures listed (with the reason) in [`KNOWN_FAILURES`]; a listed
//! problem that starts passing fails the test, so the list stays honest.

use apex_nlp::{MuStrategy, Settings, Status, solve};
use apex_testproblems::hs;

/// Problems the solver does not solve with the adaptive `mu` rule, with the
/// reason.
const KNOWN_FAILURES_ADAPTIVE: &[(u32, &str)] = &[
    (2, "converges to another local minimum, f = 4.94123"),
    (13, DEGENERATE_13),
    (
        16,
        "converges to the local minimum f = 23.1447 at (-0.5, 0.7071) on x1 + x2^2 = 0 \
         (f = 3.98206 at (-0.991, 0.995) was seen with other rounding)",
    ),
    (
        20,
        "converges to the local minimum f = 40.1987 at x1 = -0.5",
    ),
    (
        33,
        "converges to the first-order point (2, 0, 2), f = 2, which is an \
         inflection point (zero curvature) along the active constraint x3^2 = x1^2 + x2^2",
    ),
    (57, ESCAPE_57),
    (108, "converges to another local minimum, f = -0.674981"),
];

/// Problems the solver does not solve with the default settings (monotone
/// `mu`, as IPOPT), with the reason.
///
/// Most are convergence to another local minimum: a correct outcome for a
/// local solver, but the published value is the global one.
const KNOWN_FAILURES: &[(u32, &str)] = &[
    (2, "converges to another local minimum, f = 4.94123"),
    (13, DEGENERATE_13),
    (
        16,
        "converges to the local minimum f = 23.1447 at (-0.5, 0.7071) on x1 + x2^2 = 0 \
         (f = 3.98206 at (-0.991, 0.995) was seen with other rounding)",
    ),
    (
        20,
        "converges to the local minimum f = 40.1987 at x1 = -0.5",
    ),
    (44, "converges to another vertex local minimum, f = -13"),
    (
        55,
        "the feasible set is a segment x1 = t in [0, 1] on which \
         f = t/3 + 16/3 + exp(t - t^2) has local minima at both ends; \
         converges to t = 1 (f = 6.66667) instead of t = 0",
    ),
    (57, ESCAPE_57),
    (
        98,
        "converges to the local minimum f = 4.07124 of HS097/98 (HS097 itself reaches \
         f* = 3.13581; which of the two does is decided by rounding-level path differences)",
    ),
    (108, "converges to another local minimum, f = -0.674981"),
];

const DEGENERATE_13: &str = "degenerate: no constraint qualification holds at x* = (1, 0); \
     stops Acceptable at f = 0.99414 on the slightly infeasible side (violation ~1e-8)";

const ESCAPE_57: &str = "the iterates escape to x2 -> +inf, where f tends to its asymptote \
     0.0306476 (= the variance of the data): the barrier term of x1 >= 0.4 \
     pushes the early iterates onto the flat part of the model";

/// Outcome of one problem.
struct Outcome {
    number: u32,
    status: Status,
    objective: f64,
    f_star: f64,
    iterations: u32,
    ok: bool,
}

fn run_all(settings: &Settings) -> Vec<Outcome> {
    hs::all()
        .into_iter()
        .map(|p| {
            let f_star = p.optimal_objective;
            match solve(&p, settings) {
                Ok(sol) => {
                    let ok = sol.status.is_converged()
                        && (sol.objective - f_star).abs() <= 1e-6 * f_star.abs().max(1.0);
                    Outcome {
                        number: p.number,
                        status: sol.status,
                        objective: sol.objective,
                        f_star,
                        iterations: sol.iterations,
                        ok,
                    }
                }
                Err(e) => panic!("HS{:03}: setup error {e}", p.number),
            }
        })
        .collect()
}

fn report(label: &str, outcomes: &[Outcome]) -> usize {
    let solved = outcomes.iter().filter(|o| o.ok).count();
    println!(
        "{label}: solved {solved} of {} Hock-Schittkowski problems",
        outcomes.len()
    );
    for o in outcomes.iter().filter(|o| !o.ok) {
        println!(
            "  HS{:03}: {:?} after {} iterations, f = {:.10e}, f* = {:.10e}",
            o.number, o.status, o.iterations, o.objective, o.f_star
        );
    }
    solved
}

fn check(label: &str, settings: &Settings, known_failures: &[(u32, &str)]) {
    let outcomes = run_all(settings);
    report(label, &outcomes);
    let mut unexpected = Vec::new();
    for o in &outcomes {
        let known = known_failures.iter().find(|(n, _)| *n == o.number);
        match (o.ok, known) {
            (false, None) => unexpected.push(format!(
                "HS{:03} failed: {:?}, f = {:e} vs f* = {:e}",
                o.number, o.status, o.objective, o.f_star
            )),
            (true, Some((_, why))) => unexpected.push(format!(
                "HS{:03} now passes; remove it from the known failures ({why})",
                o.number
            )),
            _ => {}
        }
    }
    assert!(unexpected.is_empty(), "{label}:\n{}", unexpected.join("\n"));
}

#[test]
fn hock_schittkowski_default_settings() {
    check(
        "default (monotone mu)",
        &Settings::default(),
        KNOWN_FAILURES,
    );
}

#[test]
fn hock_schittkowski_adaptive_mu() {
    let mut settings = Settings::default();
    settings.mu_strategy = MuStrategy::Adaptive;
    check("adaptive mu", &settings, KNOWN_FAILURES_ADAPTIVE);
}

#[test]
fn hock_schittkowski_ipopt_second_order_correction_rule() {
    // Second-order corrections of rejected trial points only (IPOPT's rule):
    // the same problems solve.
    let mut settings = Settings::default();
    settings.ls_soc_on_accept = false;
    check("IPOPT's SOC rule", &settings, KNOWN_FAILURES);
}

#[test]
fn a_loose_tolerance_ends_converged_not_stalled() {
    // With `tol = 1e-2` the monotone rule must still take `mu` below the
    // absolute complementarity tolerance (1e-4); a floor of `tol / 10`
    // stalled at `mu = 1e-3` and ended in a numerical error or a failed
    // restoration on every problem with active bounds.
    let mut settings = Settings::default();
    settings.tol = 1e-2;
    let outcomes = run_all(&settings);
    let stalled: Vec<String> = outcomes
        .iter()
        .filter(|o| !KNOWN_FAILURES.iter().any(|(n, _)| *n == o.number))
        .filter(|o| !o.status.is_converged())
        .map(|o| format!("HS{:03}: {:?}", o.number, o.status))
        .collect();
    assert!(stalled.is_empty(), "{}", stalled.join("\n"));
}

#[test]
fn hock_schittkowski_rank_one_correction() {
    // The rank-one correction of a factorisation with one negative
    // eigenvalue too many (the setting apex-ocp's homotopy turns on after
    // a component's simpler relative): every problem the default settings
    // solve still solves, and the correction is used on some.
    let mut settings = Settings::default();
    settings.reg_rank_one_solves = 3;
    let mut used = Vec::new();
    let mut unexpected = Vec::new();
    for p in hs::all() {
        let sol = solve(&p, &settings).expect("setup");
        let ok = sol.status.is_converged()
            && (sol.objective - p.optimal_objective).abs()
                <= 1e-6 * p.optimal_objective.abs().max(1.0);
        let known = KNOWN_FAILURES.iter().any(|(n, _)| *n == p.number);
        if !ok && !known {
            unexpected.push(format!(
                "HS{:03} failed: {:?}, f = {:e} vs f* = {:e}",
                p.number, sol.status, sol.objective, p.optimal_objective
            ));
        }
        if sol.stats.rank_one_corrections > 0 {
            used.push(p.number);
        }
    }
    println!("rank-one corrections used on HS{used:03?}");
    assert!(unexpected.is_empty(), "{}", unexpected.join("\n"));
    assert!(!used.is_empty(), "the correction was never used");
}
