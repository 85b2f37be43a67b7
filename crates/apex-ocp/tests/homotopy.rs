//! The homotopy driver: stages before the last are stopped once the barrier
//! problem the next stage starts from is solved, and the last stage still
//! meets the full tolerance and finds the same lap; a stage that has to
//! guess some of its variables starts at its own barrier parameter; a stage
//! marked `converge` is solved to the end and the next starts at the end of
//! the barrier path.

mod pm_lap;

use apex_model::Car;
use apex_nlp::Status;
use apex_ocp::{HomotopyOptions, LapSolution, Scheme, Stage};
use pm_lap::{StageStarts, handling_mesh, solve_from_qss, solve_from_qss_observed};
use std::sync::Arc;

/// The stages `names` (model names of `apex_model::registry::build`) of the default car.
fn stages(names: &[&str]) -> Vec<Stage> {
    let car = Car::default();
    names
        .iter()
        .map(|&name| {
            Stage::new(
                name,
                Arc::from(apex_model::registry::build(name, &car).unwrap()),
            )
        })
        .collect()
}

/// Point mass then single track with the constant-efficiency motor.
fn solve(intermediate_tol: Option<f64>) -> LapSolution {
    let options = HomotopyOptions {
        scheme: Scheme::HermiteSimpson,
        intermediate_tol,
        // the single-track stage starts where the point mass ended, as
        // each stage did before this option: the tolerance's effect alone
        warm_mu_init_guessed: HomotopyOptions::default().warm_mu_init,
        ..HomotopyOptions::default()
    };
    let lap = solve_from_qss(&handling_mesh(), &stages(&["pm", "st-ce"]), &options);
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

#[test]
fn a_stage_that_guesses_variables_starts_at_its_own_barrier_parameter() {
    let options = HomotopyOptions::default();
    let mut observer = StageStarts::default();
    let lap = solve_from_qss_observed(
        &handling_mesh(),
        &stages(&["pm", "st-ce", "st-dq"]),
        &options,
        &mut observer,
    );
    assert!(lap.converged(), "{:?}", lap.solution.status);
    let first: Vec<(&str, f64)> = observer
        .stages
        .iter()
        .map(|(name, _, mu)| (name.as_str(), mu.unwrap()))
        .collect();
    // the point mass starts cold; the single track guesses its sideslip,
    // yaw rate, steering and powers from the point mass's kinematics; the
    // d-q motor stage copies every variable of the constant-efficiency one
    assert_eq!(
        first,
        [
            ("pm", options.settings.mu_init),
            ("st-ce", options.warm_mu_init_guessed),
            ("st-dq", options.warm_mu_init),
        ]
    );
}

#[test]
fn a_converged_stage_is_refined_from_the_end_of_the_barrier_path() {
    // the d-q model at twenty times the spec's smoothing, solved to the full
    // tolerance, then at the spec's 500 W from it
    let car = Car::default();
    let mut wide = car.clone();
    wide.numerics.smoothing_w *= 20.0;
    let dq = |car: &Car| -> Arc<dyn apex_model::VehicleModel> {
        Arc::from(apex_model::registry::build("st-dq", car).unwrap())
    };
    let mut all = stages(&["pm", "st-ce"]);
    all.push(Stage {
        converge: true,
        ..Stage::new("st-dq-wide", dq(&wide))
    });
    all.push(Stage::new("st-dq", dq(&car)));
    let options = HomotopyOptions::default();
    let mut observer = StageStarts::default();
    let lap = solve_from_qss_observed(&handling_mesh(), &all, &options, &mut observer);
    assert!(lap.converged(), "{:?}", lap.solution.status);
    let first: Vec<f64> = observer
        .stages
        .iter()
        .map(|(_, _, mu)| mu.unwrap())
        .collect();
    assert_eq!(first[2], options.warm_mu_init);
    assert_eq!(first[3], options.refine_mu_init);
    // the wide stage met the full tolerance although a stage followed, so
    // its lap is a result of its own, close to the 500 W one
    let wide_lap = lap.stages[2].lap_time_s.unwrap();
    let lap_time = lap.lap_time().unwrap();
    assert!(
        (wide_lap - lap_time).abs() < 1e-3 * lap_time,
        "{wide_lap} against {lap_time}"
    );
    // and the 500 W problem is a few Newton steps from it, on the wide
    // stage's symbolic analysis (the same KKT pattern)
    assert!(lap.stages[3].iterations <= 20, "{:?}", lap.stages[3]);
    assert!(lap.solution.stats.analysis_reused);
    // the same lap as the climb without the wide stage, to a nearby local optimum
    let plain = solve_from_qss(
        &handling_mesh(),
        &stages(&["pm", "st-ce", "st-dq"]),
        &options,
    );
    let plain_lap = plain.lap_time().unwrap();
    // (st-ce has fewer constraints than st-dq: a pattern of its own)
    assert!(!plain.solution.stats.analysis_reused);
    assert!(
        (plain_lap - lap_time).abs() < 1e-5 * lap_time,
        "{plain_lap} against {lap_time}"
    );
}
