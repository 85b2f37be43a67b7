//! Lap solves the integration tests share: a homotopy from the point-mass
//! quasi-steady-state lap on the centreline (as `apex solve` starts), and
//! the point-mass lap the circle and smoothness tests solve.

use apex_model::{Car, PointMass, VehicleModel, qss_lap};
use apex_nlp::Settings;
use apex_ocp::{
    HomotopyObserver, HomotopyOptions, LapProblem, LapSolution, Mesh, Samples, Scheme, Stage,
    solve_homotopy,
};
use std::sync::Arc;

/// Runs `stages` on `mesh` from the default car's quasi-steady-state lap.
pub fn solve_from_qss(mesh: &Mesh, stages: &[Stage], options: &HomotopyOptions) -> LapSolution {
    solve_from_qss_observed(mesh, stages, options, &mut apex_nlp::NoObserver)
}

/// [`solve_from_qss`] with an observer of every stage.
pub fn solve_from_qss_observed(
    mesh: &Mesh,
    stages: &[Stage],
    options: &HomotopyOptions,
    observer: &mut dyn HomotopyObserver,
) -> LapSolution {
    let pm = PointMass::new(&Car::default()).unwrap();
    let kappa: Vec<f64> = (0..mesh.intervals())
        .map(|k| mesh.road_node(k).kappa)
        .collect();
    let qss = qss_lap(&pm, &kappa, mesh.step(0)).unwrap();
    let start = Samples::from_kinematics(mesh.length(), mesh.nodes().to_vec(), qss.kinematics());
    solve_homotopy(mesh, start, None, vec![], stages, options, observer).unwrap()
}

/// Solves the default car's point mass on `track` at ds = 5 m with `scheme`;
/// panics unless it converges.
#[allow(dead_code)] // not every test binary that includes this module uses it
pub fn solve_point_mass(track: &apex_track::Track, scheme: Scheme) -> LapSolution {
    let mesh = Mesh::from_track(track, 5.0).unwrap();
    let pm = PointMass::new(&Car::default()).unwrap();
    let stages = [Stage::new("pm", Arc::new(pm) as Arc<dyn VehicleModel>)];
    let mut settings = Settings::default();
    settings.print_level = 0;
    let options = HomotopyOptions {
        scheme,
        settings,
        ..HomotopyOptions::default()
    };
    let lap = solve_from_qss(&mesh, &stages, &options);
    assert!(lap.converged(), "{scheme}: {:?}", lap.solution.status);
    lap
}

/// The shipped handling circuit at ds = 10 m.
#[allow(dead_code)]
pub fn handling_mesh() -> Mesh {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tracks/handling.kappa.csv"
    );
    let track = apex_track::load(std::path::Path::new(path)).unwrap();
    Mesh::from_track(&track, 10.0).unwrap()
}

/// Records each stage's name, scheme and the barrier parameter of its first
/// iterate.
#[allow(dead_code)]
#[derive(Default)]
pub struct StageStarts {
    pub stages: Vec<(String, Scheme, Option<f64>)>,
}

impl apex_nlp::Observer for StageStarts {
    fn on_iter(&mut self, record: &apex_nlp::IterRecord, _x: &[f64]) -> apex_nlp::Control {
        if let Some((_, _, mu @ None)) = self.stages.last_mut() {
            *mu = Some(record.mu);
        }
        apex_nlp::Control::Continue
    }
}

impl HomotopyObserver for StageStarts {
    fn begin_stage(&mut self, name: &str, problem: &LapProblem) {
        self.stages.push((name.to_string(), problem.scheme(), None));
    }
}
