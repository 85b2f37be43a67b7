//! Every scheme converges at its order on a lap whose optimum is smooth.
//!
//! A lap-time optimum is usually not smooth: the controls switch between
//! constraint arcs (adherence, power, track limits), and the lap times of
//! bench-a converge at about second order for every scheme (README, mesh
//! convergence). Here the mock point mass carries a heavy control
//! regularisation (`r = 100` instead of `1e-3`) on a wide S-bend (curvature
//! `0.005 sin(2 pi s / L)`, zero mean, so no inside line to hug): using grip
//! or power costs more than it gains, so every path constraint and every
//! bound but `t(0) = 0` is inactive at the optimum (checked below through the
//! multipliers), the optimum is smooth, and the lap time converges at the
//! order of the scheme. The difference between successive lap times shrinks
//! by `2^p` per halving of the step: measured 3.99-4.00 for the trapezoid
//! and constant controls (`p = 2`), 15.9-16.1 for Hermite-Simpson with free,
//! with linear and with penalised midpoint controls (`p = 4`; the penalty
//! of a smooth control's `O(h^2)` departure is `O(h^4)`), on 20 to 320
//! intervals.
//! (With `r = 10` a path constraint is active at the optimum; with a mean
//! curvature of 0.004 1/m the car touches the track limits.)

mod common;

use apex_model::{RoadPoint, VehicleModel};
use apex_nlp::{Nlp, Settings, Status};
use apex_ocp::{LapProblem, Mesh, Scheme, Trajectory};
use common::MockPointMass;
use std::sync::Arc;

const LENGTH: f64 = 400.0;

fn mesh(n: usize) -> Mesh {
    Mesh::uniform(LENGTH, LENGTH / n as f64, |s| RoadPoint {
        kappa: 0.005 * (2.0 * std::f64::consts::PI * s / LENGTH).sin(),
        w_left: 30.0,
        w_right: 30.0,
    })
    .unwrap()
}

/// Lap time on `n` intervals, and the largest multiplier of an inequality
/// row or of a bound of a variable that is not fixed.
fn lap(scheme: Scheme, n: usize) -> (f64, f64) {
    let model: Arc<dyn VehicleModel> = Arc::new(MockPointMass::new(100.0));
    let p = LapProblem::new(model, mesh(n), scheme, &|_s, _road, z| z[1] = 20.0).unwrap();
    let mut settings = Settings::default();
    // tight, so that the solver's error stays below Hermite-Simpson's
    // discretisation error (1e-8 s at n = 320)
    settings.tol = 1e-12;
    let sol = apex_nlp::solve(&p, &settings).unwrap();
    assert_eq!(sol.status, Status::Converged, "{scheme}, n = {n}");
    let d = p.dims();
    let (mut xl, mut xu) = (vec![0.0; d.n], vec![0.0; d.n]);
    let (mut gl, mut gu) = (vec![0.0; d.m], vec![0.0; d.m]);
    p.bounds(&mut xl, &mut xu, &mut gl, &mut gu);
    let rows = (0..d.m).filter(|&i| gl[i] != gu[i]).map(|i| sol.lambda[i]);
    let vars = (0..d.n)
        .filter(|&j| xl[j] != xu[j])
        .flat_map(|j| [sol.z_lower[j], sol.z_upper[j]]);
    let active = rows.chain(vars).map(f64::abs).fold(0.0, f64::max);
    (Trajectory::from_solution(&p, &sol.x).lap_time, active)
}

#[test]
fn lap_times_converge_at_the_order_of_the_scheme() {
    let meshes = [20, 40, 80, 160, 320];
    for (scheme, order) in [
        (Scheme::Trapezoidal, 2),
        (Scheme::ConstantControls, 2),
        (Scheme::HermiteSimpson, 4),
        (Scheme::HermiteSimpsonLinear, 4),
        (Scheme::HermiteSimpsonPenalised, 4),
    ] {
        let (laps, active): (Vec<f64>, Vec<f64>) = meshes.iter().map(|&n| lap(scheme, n)).unzip();
        let worst = active.iter().copied().fold(0.0, f64::max);
        assert!(worst < 1e-9, "{scheme}: an active constraint ({worst:e})");
        let diffs: Vec<f64> = laps.windows(2).map(|w| w[1] - w[0]).collect();
        let want = f64::from(1 << order);
        for w in diffs.windows(2) {
            let ratio = w[0] / w[1];
            assert!(
                (0.9 * want..1.1 * want).contains(&ratio),
                "{scheme}: lap differences {diffs:?} shrink by {ratio:.2}, want {want}"
            );
        }
    }
}
