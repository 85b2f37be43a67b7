//! Control zig-zag on Mugello at ds = 5 m (spec section 7, numerical
//! notes), measured over every scheme's control samples (for
//! Hermite-Simpson the nodes and the interval midpoints in turn,
//! `Trajectory::control_zigzag`).
//!
//! The full model: the default scheme does not zig-zag where the trapezoid
//! with nodal controls does. The point mass shows why the midpoints must be
//! in the measure: its lateral acceleration enters the dynamics linearly and
//! carries no regularisation, and Hermite-Simpson with free midpoint
//! controls has a mode the dynamics do not see (nodes `+c`, midpoints
//! `-c/2`: the Simpson sum `(c + c)/6 - 4 (c/2)/6` and the Hermite
//! difference `c - c` both vanish), which the point mass's corners excite;
//! with the midpoint control the mean of its nodes
//! (`hermite-simpson-linear`) the mode is gone, and with the departure
//! from that mean penalised (`hermite-simpson-penalised`, the default) it
//! is damped.

mod pm_lap;

use apex_model::{Car, PointMass, VehicleModel};
use apex_ocp::{HomotopyOptions, Mesh, Scheme, Stage};
use pm_lap::{solve_from_qss, solve_point_mass};
use std::sync::Arc;

const MUGELLO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/tracks/Mugello.kappa.csv"
);

fn mugello() -> apex_track::Track {
    apex_track::load(std::path::Path::new(MUGELLO)).unwrap()
}

fn worst(z: &[(String, f64)]) -> f64 {
    z.iter().map(|(_, v)| *v).fold(0.0, f64::max)
}

/// Zig-zag of every control of the full model (the default homotopy's
/// stages after the quasi-steady-state lap) with `scheme`.
fn st_dq_zigzag(scheme: Scheme) -> Vec<(String, f64)> {
    let mesh = Mesh::from_track(&mugello(), 5.0).unwrap();
    let car = Car::default();
    let stage = |name: &str| {
        Stage::new(
            name,
            Arc::from(apex_model::registry::build(name, &car).unwrap()),
        )
    };
    let stages = [
        Stage::new(
            "pm",
            Arc::new(PointMass::new(&car).unwrap()) as Arc<dyn VehicleModel>,
        ),
        stage("st-ce"),
        stage("st-dq"),
    ];
    let options = HomotopyOptions {
        scheme,
        ..HomotopyOptions::default()
    };
    let lap = solve_from_qss(&mesh, &stages, &options);
    assert!(lap.converged(), "{scheme}: {:?}", lap.solution.status);
    lap.trajectory.control_zigzag()
}

#[test]
fn the_default_scheme_does_not_zig_zag_on_mugello() {
    let trapezoid = st_dq_zigzag(Scheme::Trapezoidal);
    let default = st_dq_zigzag(Scheme::default());
    // Measured with the homotopy pm, st-ce, st-dq of this test: the
    // trapezoid's steering rate 0.153 (power rates 0.012-0.021), the
    // default's 0.002 (0.002-0.006); free midpoints' 0.027 (0.003-0.010).
    assert!(worst(&trapezoid) > 0.1, "trapezoid {trapezoid:?}");
    assert!(worst(&default) < 0.05, "{}: {default:?}", Scheme::default());
}

#[test]
fn free_midpoint_controls_let_the_point_mass_zig_zag() {
    let track = mugello();
    let pm = |scheme| solve_point_mass(&track, scheme).trajectory.control_zigzag();
    // Measured (lateral acceleration): trapezoid 0.170, Hermite-Simpson
    // 0.130, Hermite-Simpson with linear controls 0.009, penalised 0.001.
    assert!(worst(&pm(Scheme::Trapezoidal)) > 0.1);
    assert!(worst(&pm(Scheme::HermiteSimpson)) > 0.1);
    let linear = pm(Scheme::HermiteSimpsonLinear);
    assert!(worst(&linear) < 0.05, "{linear:?}");
    // Measured: 0.001.
    let penalised = pm(Scheme::HermiteSimpsonPenalised);
    assert!(worst(&penalised) < 0.05, "{penalised:?}");
}
