//! The steering rate's midpoint chatter of Hermite-Simpson, by issue 30's
//! criterion, and the default scheme's accuracy, with the full model (ST-DQ,
//! battery on) and the default homotopy (point mass, the d-q model with
//! twenty times the smoothing solved to the end, then the spec's smoothing).
//!
//! Criterion: an interval chatters when its steering-angle change
//! disagrees with the trapezoid of its nodes' steering rates,
//! `|delta_{k+1} - delta_k - h/2 (f_k + f_{k+1})|` with `f = omega_delta t'`,
//! by more than 5 % of the steering angle's range over the nodes. Free
//! midpoint controls put the steering rate at the opposite bound from its
//! nodes in many intervals; the penalty on their departure from the mean
//! of the nodes' (the default scheme) removes most, and what remains are
//! fast steering reversals, where the midpoint of a smooth rate departs
//! from the mean of its nodes too.

mod pm_lap;

use apex_model::{Car, PointMass, VehicleModel};
use apex_ocp::{HomotopyOptions, LapSolution, Mesh, Scheme, Stage, Trajectory};
use pm_lap::solve_from_qss;
use std::path::Path;
use std::sync::Arc;

/// The mesh-converged Mugello lap \[s\]: Hermite-Simpson at ds = 1.25 m
/// (142.23354 s; 142.23352 s at 2.5 m), through which the penalised
/// scheme's laps at 5 / 2.5 / 1.25 m (with a 30 times heavier penalty on
/// the steering rate alone: 142.2430 / 142.2357 / 142.2339 s) extrapolate
/// to 142.2333 s, between the trapezoid's 142.2314 s and linear controls'
/// 142.2344 s at 1.25 m, which approach it from below and from above.
const MUGELLO_CONVERGED_LAP_S: f64 = 142.23354;

fn solve(track: &str, scheme: Scheme) -> LapSolution {
    let track = apex_track::load(Path::new(track)).unwrap();
    let mesh = Mesh::from_track(&track, 5.0).unwrap();
    let car = Car::default();
    let mut wide = car.clone();
    wide.numerics.smoothing_w *= 20.0;
    let st_dq = |car: &Car| -> Arc<dyn VehicleModel> {
        Arc::from(apex_model::registry::build("st-dq", car).unwrap())
    };
    let stages = [
        Stage::new(
            "pm",
            Arc::new(PointMass::new(&car).unwrap()) as Arc<dyn VehicleModel>,
        ),
        Stage {
            converge: true,
            ..Stage::new("st-dq-wide", st_dq(&wide))
        },
        Stage::new("st-dq", st_dq(&car)),
    ];
    let mut options = HomotopyOptions {
        scheme,
        ..HomotopyOptions::default()
    };
    options.settings.print_level = 0;
    let lap = solve_from_qss(&mesh, &stages, &options);
    assert!(lap.converged(), "{scheme}: {:?}", lap.solution.status);
    lap
}

/// Intervals whose steering-angle change disagrees with the trapezoid of
/// the nodes' steering rates by more than 5 % of the angle's range.
fn chattering_intervals(t: &Trajectory) -> usize {
    let (s, delta, rate, tp) = (
        t.column("s_m").unwrap(),
        t.column("delta_rad").unwrap(),
        t.column("omega_delta_radps").unwrap(),
        t.column("t_prime_spm").unwrap(),
    );
    let n = s.len();
    let (lo, hi) = delta
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    (0..n)
        .filter(|&k| {
            let j = (k + 1) % n;
            let h = if j == 0 { t.length - s[k] } else { s[j] - s[k] };
            let trapezoid = 0.5 * h * (rate[k] * tp[k] + rate[j] * tp[j]);
            ((delta[j] - delta[k]) - trapezoid).abs() > 0.05 * (hi - lo)
        })
        .count()
}

const MUGELLO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/tracks/Mugello.kappa.csv"
);

const HANDLING: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tracks/handling.kappa.csv"
);

#[test]
fn the_default_scheme_steers_without_midpoint_chatter_on_the_handling_circuit() {
    let free = solve(HANDLING, Scheme::HermiteSimpson);
    let default = solve(HANDLING, Scheme::default());
    let (f, d) = (
        chattering_intervals(&free.trajectory),
        chattering_intervals(&default.trajectory),
    );
    eprintln!(
        "handling: free midpoints {f}, {} {d} of {} intervals; laps {:.4} / {:.4} s",
        Scheme::default(),
        free.trajectory.len(),
        free.trajectory.lap_time,
        default.trajectory.lap_time
    );
    // Measured: 63 and 6 of 752.
    assert!(f > 40, "free midpoints: {f}");
    assert!(d < 15, "{}: {d} against {f}", Scheme::default());
}

#[test]
fn the_default_scheme_is_accurate_and_steers_smoothly_on_mugello() {
    let lap = solve(MUGELLO, Scheme::default());
    let t = &lap.trajectory;
    let error = (t.lap_time - MUGELLO_CONVERGED_LAP_S) / MUGELLO_CONVERGED_LAP_S;
    let chatter = chattering_intervals(t);
    eprintln!(
        "mugello {}: lap {:.5} s ({:+.4} %), {chatter} of {} intervals chatter",
        Scheme::default(),
        t.lap_time,
        100.0 * error,
        t.len()
    );
    // Measured: +0.0034 %, 23 of 1049 (free midpoints: +0.0012 %, 162).
    assert!(error.abs() < 5e-5, "lap {} s", t.lap_time);
    assert!(chatter < 40, "{chatter} intervals chatter");
}
