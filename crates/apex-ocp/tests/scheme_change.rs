//! A homotopy whose stages change scheme: the trapezoidal solution's
//! multipliers carried onto Hermite-Simpson by their quadrature weights
//! approximate Hermite-Simpson's own, a stage continued from its model's
//! trapezoidal solution ends at the lap Hermite-Simpson finds alone, and the
//! point mass before the single track is solved on the trapezoid without
//! moving the lap.

mod pm_lap;

use apex_model::Car;
use apex_nlp::Multipliers;
use apex_ocp::{HomotopyOptions, Scheme, Stage};
use pm_lap::{StageStarts, handling_mesh, solve_from_qss, solve_from_qss_observed};
use std::sync::Arc;

fn stage(name: &str, scheme: Option<Scheme>) -> Stage {
    let model = apex_model::registry::build(name, &Car::default()).unwrap();
    Stage {
        scheme,
        ..Stage::new(name, Arc::from(model))
    }
}

fn multipliers(solution: &apex_nlp::Solution) -> Multipliers {
    Multipliers {
        lambda: solution.lambda.clone(),
        z_lower: solution.z_lower.clone(),
        z_upper: solution.z_upper.clone(),
    }
}

/// `|a - b| / |b|` over the entries `keep` selects.
fn relative_difference(a: &[f64], b: &[f64], keep: impl Fn(usize) -> bool) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for i in (0..a.len()).filter(|&i| keep(i)) {
        num += (a[i] - b[i]).powi(2);
        den += b[i].powi(2);
    }
    (num / den).sqrt()
}

#[test]
fn trapezoidal_multipliers_carried_by_their_weights_approximate_hermite_simpsons() {
    let mesh = handling_mesh();
    let solve = |scheme| {
        let options = HomotopyOptions {
            scheme,
            ..HomotopyOptions::default()
        };
        solve_from_qss(&mesh, &[stage("pm", None)], &options)
    };
    let trap = solve(Scheme::Trapezoidal);
    let hs = solve(Scheme::HermiteSimpson);
    assert!(trap.converged() && hs.converged());
    let mapped = hs
        .problem
        .multipliers_from_trapezoid(&trap.problem, &multipliers(&trap.solution))
        .unwrap();
    let own = multipliers(&hs.solution);
    let rows = hs.problem.rows();
    let defect = |i: usize, group| matches!(rows[i], apex_ocp::RowKind::Defect { defect, .. } if defect % 2 == group);
    let path = |i: usize| matches!(rows[i], apex_ocp::RowKind::Path { .. });
    let simpson = relative_difference(&mapped.lambda, &own.lambda, |i| defect(i, 1));
    let hermite = relative_difference(&mapped.lambda, &own.lambda, |i| defect(i, 0));
    let paths = relative_difference(&mapped.lambda, &own.lambda, path);
    // Bound multipliers: the track's edge is touched at a few points, each
    // an impulse the schemes place at different nodes or midpoints, so
    // their sums.
    let sum = |m: &Multipliers| m.z_lower.iter().chain(&m.z_upper).sum::<f64>();
    let bounds = sum(&mapped) / sum(&own);
    // The same costates and constraint densities at each scheme's weights
    // (a copy without them would put three times the multiplier at the
    // nodes). Measured: Simpson's rows 0.03, the path rows 0.10.
    assert!(simpson < 0.05, "Simpson rows {simpson}");
    assert!(paths < 0.3, "path rows {paths}");
    assert!((0.8..1.25).contains(&bounds), "bounds {bounds}");
    // The Hermite rows' multipliers are a difference of the costates;
    // carried to within half (measured 0.34).
    assert!(hermite < 0.5, "Hermite rows {hermite}");
}

#[test]
fn a_stage_continued_from_its_trapezoidal_solution_ends_at_hermite_simpsons_lap() {
    let mesh = handling_mesh();
    let options = HomotopyOptions::default();
    let alone = solve_from_qss(&mesh, &[stage("pm", None)], &options);
    let mut begins = StageStarts::default();
    let stages = [stage("pm", Some(Scheme::Trapezoidal)), stage("pm", None)];
    let continued = solve_from_qss_observed(&mesh, &stages, &options, &mut begins);
    assert!(alone.converged() && continued.converged());
    let (a, c) = (alone.lap_time().unwrap(), continued.lap_time().unwrap());
    // (a nearby local optimum: 92.07584 s against 92.07625 s alone)
    assert!((a - c).abs() < 1e-5 * a, "{c} against {a}");
    assert_eq!(
        (begins.stages[1].1, begins.stages[1].2),
        (Scheme::default(), Some(options.scheme_change_mu_init))
    );
    assert_eq!(begins.stages[0].1, Scheme::Trapezoidal);
}

#[test]
fn the_point_mass_before_the_single_track_is_solved_on_the_trapezoid() {
    let mesh = handling_mesh();
    let stages = [stage("pm", None), stage("st-ce", None)];
    let solve = |rough_stage_scheme| {
        let options = HomotopyOptions {
            rough_stage_scheme,
            ..HomotopyOptions::default()
        };
        let mut begins = StageStarts::default();
        let lap = solve_from_qss_observed(&mesh, &stages, &options, &mut begins);
        assert!(lap.converged(), "{:?}", lap.solution.status);
        let schemes: Vec<Scheme> = begins.stages.iter().map(|s| s.1).collect();
        (lap.lap_time().unwrap(), schemes)
    };
    let (rough, schemes) = solve(Some(Scheme::Trapezoidal));
    assert_eq!(schemes, [Scheme::Trapezoidal, Scheme::default()]);
    let (same, schemes) = solve(None);
    assert_eq!(schemes, [Scheme::default(), Scheme::default()]);
    assert!((rough - same).abs() < 1e-6 * same, "{rough} against {same}");
}

#[test]
fn a_scheme_change_from_hermite_simpson_is_an_error() {
    let mesh = handling_mesh();
    let stages = [stage("pm", None), stage("pm", Some(Scheme::Trapezoidal))];
    let pm = apex_model::PointMass::new(&Car::default()).unwrap();
    let kappa: Vec<f64> = (0..mesh.intervals())
        .map(|k| mesh.road_node(k).kappa)
        .collect();
    let qss = apex_model::qss_lap(&pm, &kappa, mesh.step(0)).unwrap();
    let start =
        apex_ocp::Samples::from_kinematics(mesh.length(), mesh.nodes().to_vec(), qss.kinematics());
    let err = apex_ocp::solve_homotopy(
        &mesh,
        start,
        None,
        vec![],
        &stages,
        &HomotopyOptions::default(),
        &mut apex_nlp::NoObserver,
    )
    .err()
    .expect("an error");
    let text = err.to_string();
    assert!(
        text.contains("from the trapezoid to Hermite-Simpson") && text.contains("stage pm"),
        "{text}"
    );
}
