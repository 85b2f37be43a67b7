//! The homotopy driver's intermediate tolerance: stages before the last are
//! stopped once the barrier problem the next stage starts from is solved,
//! and the last stage still meets the full tolerance and finds the same lap.

mod pm_lap;

use apex_model::{Car, ModelChoice, PointMass, VehicleModel};
use apex_nlp::Status;
use apex_ocp::{HomotopyOptions, LapSolution, Mesh, Scheme, Stage};
use pm_lap::solve_from_qss;
use std::sync::Arc;

/// The shipped handling circuit, point mass then single track with the
/// constant-efficiency motor, at ds = 10 m.
fn solve(intermediate_tol: Option<f64>) -> LapSolution {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tracks/handling.kappa.csv"
    );
    let track = apex_track::load(std::path::Path::new(path)).unwrap();
    let mesh = Mesh::from_track(&track, 10.0).unwrap();
    let car = Car::default();
    let pm = PointMass::new(&car).unwrap();
    let st_ce = ModelChoice::parse("st-ce").unwrap().build(&car).unwrap();
    let stages = [
        Stage {
            name: "pm".into(),
            model: Arc::new(pm) as Arc<dyn VehicleModel>,
        },
        Stage {
            name: "st-ce".into(),
            model: Arc::from(st_ce),
        },
    ];
    let options = HomotopyOptions {
        scheme: Scheme::HermiteSimpson,
        intermediate_tol,
        ..HomotopyOptions::default()
    };
    let lap = solve_from_qss(&mesh, &stages, &options);
    assert!(lap.converged(), "{:?}", lap.solution.status);
    lap
}

#[test]
fn loose_intermediate_stages_end_at_the_same_lap() {
    let tight = solve(None);
    let loose = solve(Some(1e-3));
    let (t, l) = (tight.lap_time().unwrap(), loose.lap_time().unwrap());
    assert!((t - l).abs() < 1e-6 * t, "lap {t} against {l}");
    // the last stage is converged to the full tolerance either way
    assert_eq!(loose.solution.status, Status::Converged);
    assert!(
        loose.solution.kkt_error <= 1e-8,
        "{}",
        loose.solution.kkt_error
    );
    let its = |lap: &LapSolution| -> Vec<u32> { lap.stages.iter().map(|s| s.iterations).collect() };
    let (ti, li) = (its(&tight), its(&loose));
    assert!(
        li[0] < ti[0],
        "point-mass stage {} against {}",
        li[0],
        ti[0]
    );
    assert!(
        li.iter().sum::<u32>() < ti.iter().sum::<u32>(),
        "{li:?} against {ti:?}"
    );
}
