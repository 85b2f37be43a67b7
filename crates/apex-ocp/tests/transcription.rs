//! The transcription's derivatives and structure, on a small model.

mod common;

use apex_model::{RoadPoint, VehicleModel};
use apex_nlp::Nlp;
use apex_ocp::{LapProblem, Mesh, Scheme};
use common::{MockPointMass, derivative_errors};
use std::sync::Arc;

fn wiggly_mesh(n: usize) -> Mesh {
    let length = 400.0;
    Mesh::uniform(length, length / n as f64, |s| RoadPoint {
        kappa: 0.01 * (2.0 * std::f64::consts::PI * s / length).sin() + 0.004,
        w_left: 5.0 + 0.5 * (s / 50.0).cos(),
        w_right: 5.0,
    })
    .unwrap()
}

fn problem(scheme: Scheme, n: usize) -> LapProblem {
    let model: Arc<dyn VehicleModel> = Arc::new(MockPointMass::new(1e-3));
    LapProblem::new(model, wiggly_mesh(n), scheme, &|s, _road, z| {
        z[1] = 30.0 + 5.0 * (s / 40.0).sin();
        z[2] = 0.5 * (s / 30.0).cos();
        z[3] = 0.02 * (s / 20.0).sin();
        z[4] = 2000.0 * (s / 25.0).cos();
        z[5] = 3.0 * (s / 35.0).sin();
    })
    .unwrap()
}

#[test]
fn derivatives_match_finite_differences() {
    for scheme in [
        Scheme::Trapezoidal,
        Scheme::HermiteSimpson,
        Scheme::HermiteSimpsonPenalised,
        Scheme::ConstantControls,
    ] {
        let p = problem(scheme, 12);
        let d = p.dims();
        let mut x = vec![0.0; d.n];
        p.initial_point(&mut x);
        let lambda: Vec<f64> = (0..d.m)
            .map(|i| ((i * 7 % 11) as f64 - 5.0) / 3.0)
            .collect();
        let (eg, ej, eh) = derivative_errors(&p, &x, &lambda, 0.7);
        assert!(eg < 1e-6, "{scheme}: gradient error {eg:e}");
        assert!(ej < 1e-6, "{scheme}: Jacobian error {ej:e}");
        assert!(eh < 1e-5, "{scheme}: Hessian error {eh:e}");
    }
}

#[test]
fn sizes_follow_the_scheme() {
    let p = problem(Scheme::Trapezoidal, 20);
    let d = p.dims();
    // 3 states (t is a quadrature) + 2 controls per node; 3 defects + 2 path rows per node.
    assert_eq!(d.n, 20 * 5);
    assert_eq!(d.m, 20 * 5);
    let p = problem(Scheme::HermiteSimpson, 20);
    let d = p.dims();
    assert_eq!(d.n, 20 * 10);
    assert_eq!(d.m, 20 * (6 + 4));
}

#[test]
fn initial_time_and_bounds() {
    let p = problem(Scheme::Trapezoidal, 20);
    let d = p.dims();
    let (mut xl, mut xu) = (vec![0.0; d.n], vec![0.0; d.n]);
    let (mut gl, mut gu) = (vec![0.0; d.m], vec![0.0; d.m]);
    p.bounds(&mut xl, &mut xu, &mut gl, &mut gu);
    // n at node 0 is bounded by the track: w_left(0) = 5.5, w_car/2 = 0.9.
    assert!((xu[1] * 5.0 - 4.6).abs() < 1e-12);
    assert!((xl[1] * 5.0 + 4.1).abs() < 1e-12);
    // Objective of a constant-speed lap on the initial guess is ~ L / u.
    let mut x = vec![0.0; d.n];
    p.initial_point(&mut x);
    let f = p.objective(&x).unwrap();
    assert!(f > 400.0 / 40.0 && f < 400.0 / 20.0, "objective {f}");
}

/// The control samples the zig-zag measure runs over: one per NLP variable
/// that holds a control, along the lap; for Hermite-Simpson the nodes and
/// the midpoints in turn, for the others (midpoint controls that are means,
/// controls constant per interval) one per node or interval.
#[test]
fn control_samples_follow_the_scheme() {
    let n = 12;
    for (scheme, per_node) in [
        (Scheme::Trapezoidal, 1),
        (Scheme::HermiteSimpson, 2),
        (Scheme::HermiteSimpsonLinear, 1),
        (Scheme::HermiteSimpsonPenalised, 2),
        (Scheme::ConstantControls, 1),
    ] {
        let p = problem(scheme, n);
        let mut x = vec![0.0; p.dims().n];
        p.initial_point(&mut x);
        let tr = apex_ocp::Trajectory::from_solution(&p, &x);
        assert_eq!(tr.control_samples.len(), 2, "{scheme}: F_x and a_y");
        for (c, name) in tr.controls.iter().enumerate() {
            let samples = &tr.control_samples[c];
            assert_eq!(samples.len(), per_node * n, "{scheme} {name}");
            let nodes = tr.column(name).unwrap();
            let at_nodes: Vec<f64> = samples.iter().step_by(per_node).copied().collect();
            assert_eq!(
                at_nodes, nodes,
                "{scheme} {name}: every sample at a node first"
            );
        }
    }
}

/// A warm start from a solution of the same model, mesh and scheme gives
/// that point back: every state and control of every variable block (for
/// controls constant per interval, each interval's own control, not its
/// neighbour's, at the node where two samples share `s`).
#[test]
fn a_warm_start_on_the_same_problem_gives_the_point_back() {
    for scheme in [
        Scheme::Trapezoidal,
        Scheme::HermiteSimpson,
        Scheme::HermiteSimpsonLinear,
        Scheme::HermiteSimpsonPenalised,
        Scheme::ConstantControls,
    ] {
        let p = problem(scheme, 12);
        let mut x = vec![0.0; p.dims().n];
        p.initial_point(&mut x);
        let samples = apex_ocp::Samples::from_solution(&p, &x);
        let model: Arc<dyn VehicleModel> = Arc::new(MockPointMass::new(1e-3));
        let again = LapProblem::new(model.clone(), wiggly_mesh(12), scheme, &|s, road, z| {
            samples.guess(model.as_ref(), s, road, z)
        })
        .unwrap();
        let mut y = vec![0.0; x.len()];
        again.initial_point(&mut y);
        for (j, (a, b)) in x.iter().zip(&y).enumerate() {
            assert!(
                (a - b).abs() < 1e-12,
                "{scheme}: variable {j}: {a} against {b}"
            );
        }
    }
}

/// Between problems of one layout (the same model type at other
/// parameters) the multipliers are copied as they are: the same vectors as
/// through the name maps.
#[test]
fn multipliers_of_one_layout_are_carried_as_through_the_names() {
    let layout = |reg: f64| {
        let model: Arc<dyn VehicleModel> = Arc::new(MockPointMass::new(reg));
        LapProblem::new(
            model,
            wiggly_mesh(10),
            Scheme::HermiteSimpson,
            &|_s, _road, z| z[1] = 30.0,
        )
        .unwrap()
    };
    let (a, b) = (layout(1e-3), layout(2e-3));
    let dims = a.dims();
    let wave =
        |len: usize, k: f64| -> Vec<f64> { (0..len).map(|i| (k * i as f64).sin()).collect() };
    let m = apex_nlp::Multipliers {
        lambda: wave(dims.m, 0.7),
        z_lower: wave(dims.n, 0.3).iter().map(|v| v.abs()).collect(),
        z_upper: wave(dims.n, 1.1).iter().map(|v| v.abs()).collect(),
    };
    let carried = b.multipliers_from(&a, &m);
    assert_eq!(carried, b.warm_multipliers(&a.named_multipliers(&m)));
    assert_eq!(carried, m);
}
