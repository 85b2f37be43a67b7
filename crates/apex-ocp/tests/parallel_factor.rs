//! The two-way parallel KKT factorisation (`linsolve_threads = 0`, the
//! default) on a lap problem: same lap as the sequential factorisation,
//! both converged. The
//! trapezoidal point mass at ds = 1 m is large enough (3e6 flops per
//! factorisation) for the split to be taken; at 2.5 m it is not (checked
//! with a debug print of the split when this test was written).

mod pm_lap;

use apex_model::{Car, PointMass, VehicleModel};
use apex_ocp::{HomotopyOptions, Mesh, Scheme, Stage};
use pm_lap::solve_from_qss;
use std::sync::Arc;

#[test]
fn parallel_factorisation_finds_the_same_lap() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tracks/handling.kappa.csv"
    );
    let track = apex_track::load(std::path::Path::new(path)).unwrap();
    let mesh = Mesh::from_track(&track, 1.0).unwrap();
    let pm = PointMass::new(&Car::default()).unwrap();
    let stages = [Stage::new("pm", Arc::new(pm) as Arc<dyn VehicleModel>)];
    let lap = |threads: usize| {
        let mut options = HomotopyOptions {
            scheme: Scheme::Trapezoidal,
            ..HomotopyOptions::default()
        };
        options.settings.linsolve_threads = threads;
        let lap = solve_from_qss(&mesh, &stages, &options);
        assert!(
            lap.converged(),
            "threads {threads}: {:?}",
            lap.solution.status
        );
        lap.lap_time().unwrap()
    };
    let (sequential, parallel) = (lap(1), lap(0));
    assert!(
        (sequential - parallel).abs() < 1e-6 * sequential,
        "lap {sequential} against {parallel}"
    );
}
