//! A stint's start from its single lap laid end to end: a free-end lap's
//! charge and energy counter continue from lap to lap, and its multipliers
//! land on the rows and variables of the interval each stint interval
//! repeats (rescaled where the stint scales a quantity otherwise).

use std::sync::Arc;

use apex_lap::strategy::{ChargeEnds, Counter, StrategyModel, engine_power_mw};
use apex_model::{BatteryModel, Car, Kinematics, RoadPoint, VehicleModel};
use apex_nlp::{Multipliers, Nlp};
use apex_ocp::{LapProblem, Mesh, RowKind, Samples, Scheme};

const LAP_M: f64 = 300.0;

fn road(s: f64) -> RoadPoint {
    RoadPoint {
        kappa: 0.01 * (2.0 * std::f64::consts::PI * s / LAP_M).sin(),
        w_left: 5.0,
        w_right: 5.0,
    }
}

/// ST-CE with a free end of charge and an engine-energy budget of
/// `laps * 10` MJ (its counter scaled by the budget).
fn model(car: &Car, laps: f64) -> Arc<dyn VehicleModel> {
    let inner: Arc<dyn VehicleModel> =
        Arc::from(apex_model::registry::build("st-ce", car).unwrap());
    let index = |name: &str| inner.states().iter().position(|v| v.name == name).unwrap();
    let bat = car.battery.build();
    let charge = ChargeEnds {
        state: index("Q_b_C"),
        start_c: 0.9 * bat.capacity_c(),
        end_c: Some(bat.charge_window_c()),
    };
    let counter = Counter {
        name: "E_engine_MJ",
        state: index("P_g_W"),
        power: engine_power_mw(car, None),
        limit_mj: 10.0 * laps,
    };
    Arc::new(StrategyModel::new(inner, Some(charge), vec![counter]))
}

fn problem(
    car: &Car,
    laps: usize,
    start: &(dyn Fn(f64, &RoadPoint, &mut [f64]) + Sync),
) -> LapProblem {
    let mesh = Mesh::uniform(laps as f64 * LAP_M, 10.0, road).unwrap();
    let m = model(car, laps as f64);
    LapProblem::new(m, mesh, Scheme::Trapezoidal, &|s, r, z| start(s, r, z)).unwrap()
}

/// The lap's guess, with the charge falling and the counter growing along
/// the lap (as a free-end lap's solution does).
fn lap_guess(model: &dyn VehicleModel) -> impl Fn(f64, &RoadPoint, &mut [f64]) + Sync + '_ {
    let q = model
        .states()
        .iter()
        .position(|v| v.name == "Q_b_C")
        .unwrap();
    let e = model.states().len() - 1;
    move |s, r, z| {
        let k = Kinematics {
            u: 20.0,
            t: s / 20.0,
            ..Default::default()
        };
        model.guess(&k, r, z);
        z[q] -= 100.0 * s / LAP_M;
        z[e] = 7.0 * s / LAP_M;
    }
}

#[test]
fn a_free_end_lap_laid_end_to_end_continues_its_charge_and_counter() {
    let car = Car::default();
    let m = model(&car, 1.0);
    let lap = problem(&car, 1, &lap_guess(m.as_ref()));
    let x = lap.initial_point_scaled().to_vec();
    let laid = Samples::from_solution(&lap, &x).laid_end_to_end(3);
    let q = m.states().iter().position(|v| v.name == "Q_b_C").unwrap();
    let e = m.states().len() - 1;
    let lap_start = {
        let mut z = vec![0.0; m.states().len() + m.controls().len()];
        laid.guess(m.as_ref(), 0.0, &road(0.0), &mut z);
        z
    };
    for (s, laps_done) in [(LAP_M, 1.0), (2.5 * LAP_M, 2.5), (3.0 * LAP_M, 3.0)] {
        let mut z = vec![0.0; lap_start.len()];
        laid.guess(m.as_ref(), s, &road(s), &mut z);
        assert!(
            (z[q] - (lap_start[q] - 100.0 * laps_done)).abs() < 1e-6,
            "charge at {s}: {}",
            z[q]
        );
        assert!(
            (z[e] - 7.0 * laps_done).abs() < 1e-9,
            "counter at {s}: {}",
            z[e]
        );
    }
}

#[test]
fn a_stint_takes_the_lap_multipliers_of_the_interval_it_repeats() {
    let car = Car::default();
    let m = model(&car, 1.0);
    let lap = problem(&car, 1, &lap_guess(m.as_ref()));
    let stint = problem(&car, 3, &lap_guess(m.as_ref()));
    let (d, ds) = (lap.dims(), stint.dims());
    let v = |i: usize| (i + 1) as f64;
    let mult = Multipliers {
        lambda: (0..d.m).map(v).collect(),
        z_lower: (0..d.n).map(v).collect(),
        z_upper: (0..d.n).map(|i| -v(i)).collect(),
    };
    let tiled = stint.warm_multipliers(&lap.named_multipliers_repeated(&mult, 3));

    // Rows: every interval's as its lap interval's; the periodicity rows
    // (an open end) once, at the end.
    let periodic = |p: &LapProblem| {
        p.rows()
            .iter()
            .filter(|r| matches!(r, RowKind::Periodic { .. }))
            .count()
    };
    assert!(periodic(&lap) > 0);
    let rows = d.m - periodic(&lap);
    assert_eq!(ds.m, 3 * rows + periodic(&lap));
    let counter = m.states().len() - 1;
    for (i, row) in stint.rows().iter().enumerate() {
        let expected = match row {
            RowKind::Periodic { .. } => mult.lambda[i - 2 * rows],
            _ => mult.lambda[i % rows],
        };
        // The counter's rows are scaled by the budget: 3 times the lap's.
        let expected = match row {
            RowKind::Defect { state, .. } if *state == counter => 3.0 * expected,
            _ => expected,
        };
        assert!(
            (tiled.lambda[i] - expected).abs() <= 1e-12 * expected.abs(),
            "row {i} {row:?}: {} against {expected}",
            tiled.lambda[i]
        );
    }

    // Variables: the end block once, at the end; the lap's fixed
    // variables (the initial charge and counter) only at node 0.
    // (the end block holds every state but the time)
    let n = d.n - (m.states().len() - 1);
    assert_eq!(ds.n, 3 * n + (d.n - n));
    let (mut x_lower, mut x_upper) = (vec![0.0; d.n], vec![0.0; d.n]);
    let (mut g_lower, mut g_upper) = (vec![0.0; d.m], vec![0.0; d.m]);
    lap.bounds(&mut x_lower, &mut x_upper, &mut g_lower, &mut g_upper);
    let fixed: Vec<usize> = (0..n).filter(|&j| x_lower[j] == x_upper[j]).collect();
    assert!(!fixed.is_empty(), "the initial charge is fixed");
    for j in 0..ds.n {
        let (lap_var, lap_line) = if j >= 3 * n {
            (j - 2 * n, false)
        } else {
            (j % n, j >= n)
        };
        let scale = stint.variable_scale(j) / lap.variable_scale(lap_var);
        let expected = if lap_line && fixed.contains(&lap_var) {
            0.0
        } else {
            mult.z_lower[lap_var] * scale
        };
        assert!(
            (tiled.z_lower[j] - expected).abs() <= 1e-12 * expected.abs(),
            "variable {j}: {} against {expected}",
            tiled.z_lower[j]
        );
    }
}
