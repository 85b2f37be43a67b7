//! Race energy strategy on the shipped handling circuit (ST-DQ, battery on,
//! trapezoidal, ds = 10 m): stints, qualifying laps, budgets and their
//! prices, and the energy bookkeeping.

use apex_lap::{EnergyReport, LapRun, LapSolver, LapSpec, SocEnd, Strategy, prepare};
use apex_model::ModelChoice;

fn spec(strategy: Strategy) -> LapSpec {
    let model = ModelChoice::parse("st-dq").unwrap();
    LapSpec {
        track: concat!(env!("CARGO_MANIFEST_DIR"), "/../../tracks/handling.toml").into(),
        car: toml::Table::new(),
        homotopy: model.default_homotopy(),
        model,
        battery: true,
        ds_m: 10.0,
        scheme: "trapezoidal".into(),
        solver: toml::Table::new(),
        strategy,
    }
}

fn solve(strategy: Strategy) -> (LapRun, EnergyReport) {
    let run = LapSolver::new()
        .solve(&spec(strategy.clone()), None, None, &mut |_| None)
        .expect("the solve runs");
    assert!(run.lap.converged(), "{strategy:?} converges");
    let report = run.energy().expect("st-dq has an engine");
    (run, report)
}

fn engine_budget(mj: f64) -> Strategy {
    Strategy {
        engine_energy_per_lap_mj: Some(mj),
        ..Strategy::default()
    }
}

#[test]
fn a_two_lap_charge_sustaining_stint_takes_twice_the_lap() {
    let (one, _) = solve(Strategy::default());
    let (two, report) = solve(Strategy {
        laps: 2,
        ..Strategy::default()
    });
    let (t1, t2) = (one.lap.trajectory.lap_time, two.lap.trajectory.lap_time);
    assert!(
        ((t2 - 2.0 * t1) / (2.0 * t1)).abs() < 2e-4,
        "stint {t2} against twice {t1}"
    );
    assert_eq!(report.lap_times_s.len(), 2);
    let sum: f64 = report.lap_times_s.iter().sum();
    assert!((sum - t2).abs() < 1e-9);
    for lap in &report.lap_times_s {
        assert!((lap - t1).abs() / t1 < 1e-3, "lap {lap} against {t1}");
    }
    let traj = &two.lap.trajectory;
    let laps = traj.column("lap").expect("a stint has a lap column");
    let s = traj.column("s_m").unwrap();
    assert_eq!(laps.first(), Some(&1.0));
    assert_eq!(laps.last(), Some(&2.0));
    assert!(
        s.last().unwrap() > &(0.9 * traj.length) && traj.length > 1.9 * one.lap.trajectory.length
    );
    assert_eq!(report.soc_start, report.soc_end);
}

#[test]
fn a_qualifying_lap_spends_the_battery_and_is_faster() {
    let (cs, cs_report) = solve(Strategy::default());
    for start in [None, Some(0.9)] {
        let (q, report) = solve(Strategy {
            soc_start: start,
            soc_end: SocEnd::Free,
            ..Strategy::default()
        });
        let (soc0, soc1) = (report.soc_start.unwrap(), report.soc_end.unwrap());
        assert!((soc0 - start.unwrap_or(0.5)).abs() < 1e-12);
        assert!(soc1 < soc0 - 0.01, "ends lower: {soc0} -> {soc1}");
        // Inside the window, not emptied: the current limits bound one lap.
        assert!(soc1 > 0.2 + 0.05, "{soc1}");
        assert!(
            q.lap.trajectory.lap_time < cs.lap.trajectory.lap_time - 0.05,
            "{} against {}",
            q.lap.trajectory.lap_time,
            cs.lap.trajectory.lap_time
        );
        assert!(report.deploy_energy_mj > cs_report.deploy_energy_mj);
    }
}

#[test]
fn a_biting_engine_budget_is_met_with_equality_at_its_price() {
    let (free, free_report) = solve(Strategy::default());
    let (b0, delta) = (7.0, 0.05);
    assert!(b0 < free_report.engine_energy_mj - 1.0);
    let (mid, report) = solve(engine_budget(b0));
    let budget = &report.budgets[0];
    assert_eq!(budget.name, "engine-energy-per-lap");
    assert!((budget.use_mj - b0).abs() < 1e-6, "{budget:?}");
    assert!((report.engine_energy_mj - b0).abs() < 1e-6, "{report:?}");
    assert!(mid.lap.trajectory.lap_time > free.lap.trajectory.lap_time + 0.1);
    // The price against the central difference of two budget solves, on
    // the objective (the multiplier's function; the lap time differs by
    // the small running cost).
    let (lo, _) = solve(engine_budget(b0 - delta));
    let (hi, _) = solve(engine_budget(b0 + delta));
    let fd = (lo.lap.solution.objective - hi.lap.solution.objective) / (2.0 * delta);
    let price = budget.price_s_per_mj;
    assert!(price > 0.5, "{price}");
    assert!((price - fd).abs() < 0.02 * fd, "price {price} against {fd}");
    let fd_lap = (lo.lap.trajectory.lap_time - hi.lap.trajectory.lap_time) / (2.0 * delta);
    assert!(
        (price - fd_lap).abs() < 0.02 * fd_lap,
        "price {price} against lap {fd_lap}"
    );
}

/// `int v dt` over the nodes by the trapezoidal scheme's quadrature
/// `h/2 (v_k t'_k + v_k+1 t'_k+1)`, from the trajectory's columns.
fn node_integral(traj: &apex_ocp::Trajectory, name: &str, end: f64) -> f64 {
    let v = traj.column(name).unwrap();
    let tp = traj.column("t_prime_spm").unwrap();
    let s = traj.column("s_m").unwrap();
    let n = v.len();
    (0..n)
        .map(|k| {
            let j = (k + 1) % n;
            let h = if k + 1 < n {
                s[k + 1] - s[k]
            } else {
                traj.length - s[k]
            };
            let right = if k + 1 < n { v[j] * tp[j] } else { end };
            0.5 * h * (v[k] * tp[k] + right)
        })
        .sum()
}

#[test]
fn the_energy_bookkeeping_closes() {
    // A free end, so that the charge changes, and a budget that does not
    // bite, so that the counter runs beside the quadrature.
    let (run, report) = solve(Strategy {
        soc_end: SocEnd::Free,
        engine_energy_per_lap_mj: Some(100.0),
        ..Strategy::default()
    });
    let traj = &run.lap.trajectory;
    let lap = &run.lap;
    let model = lap.problem.model();
    let nz = model.states().len() + model.controls().len();
    let mut z_end = vec![0.0; nz];
    lap.problem
        .point_z(&lap.solution.x, lap.problem.end_point(), &mut z_end);
    let mut derived = vec![0.0; model.derived_names().len()];
    let (_, road) = lap.problem.point_location(lap.problem.end_point());
    model.derived(&z_end, &road, &mut derived);
    let at_end = |name: &str| {
        let i = model
            .derived_names()
            .iter()
            .position(|n| *n == name)
            .unwrap();
        derived[i]
    };
    let tp_end = at_end("t_prime_spm");

    // Engine: the report, the counter state and the nodes' quadrature.
    let engine = node_integral(traj, "P_e_W", at_end("P_e_W") * tp_end) * 1e-6;
    assert!(
        (report.engine_energy_mj - engine).abs() < 1e-9 * engine,
        "{engine}"
    );
    let budget = &report.budgets[0];
    assert!((budget.use_mj - engine).abs() < 1e-8 * engine, "{budget:?}");
    assert!(budget.price_s_per_mj.abs() < 1e-6, "a slack budget is free");

    // Battery: the charge change is the integral of the current.
    let cap = run.prepared.car.battery.build();
    let cap = apex_model::BatteryModel::capacity_c(&cap);
    let dq = (report.soc_end.unwrap() - report.soc_start.unwrap()) * cap;
    let current = node_integral(traj, "i_b_A", at_end("i_b_A") * tp_end);
    assert!(dq < -100.0, "the qualifying lap spends charge: {dq}");
    assert!(
        (dq + current).abs() < 1e-6 * current.abs(),
        "{dq} against {current}"
    );

    // Deployed minus recovered is the net DC-link energy of the battery.
    let net = node_integral(
        traj,
        "P_b_W",
        z_end[model
            .states()
            .iter()
            .position(|v| v.name == "P_b_W")
            .unwrap()]
            * tp_end,
    ) * 1e-6;
    let (d, r) = (
        report.deploy_energy_mj.unwrap(),
        report.recovered_energy_mj.unwrap(),
    );
    assert!(
        (d - r - net).abs() < 1e-9 + 1e-9 * net.abs(),
        "{d} - {r} against {net}"
    );
}

#[test]
fn impossible_strategies_name_their_field() {
    let field = |s: Strategy| prepare(&spec(s)).unwrap_err().field;
    assert_eq!(
        field(Strategy {
            soc_start: Some(0.95),
            ..Strategy::default()
        }),
        "strategy.soc_start"
    );
    assert_eq!(
        field(Strategy {
            soc_end: SocEnd::Given(0.1),
            ..Strategy::default()
        }),
        "strategy.soc_end"
    );
    assert_eq!(
        field(engine_budget(0.0)),
        "strategy.engine_energy_per_lap_mj"
    );
    assert_eq!(
        field(Strategy {
            deploy_per_lap_mj: Some(-1.0),
            ..Strategy::default()
        }),
        "strategy.deploy_per_lap_mj"
    );
    assert_eq!(
        field(Strategy {
            laps: 0,
            ..Strategy::default()
        }),
        "strategy.laps"
    );
    let mut off = spec(Strategy {
        soc_end: SocEnd::Free,
        ..Strategy::default()
    });
    off.battery = false;
    assert_eq!(prepare(&off).unwrap_err().field, "strategy");
}
