//! Lap-time sensitivities against finite differences of converged,
//! warm-started re-solves (the handling circuit, ST-DQ with the battery,
//! a 20 m mesh, tolerance 1e-10).

use apex_lap::sensitivity::{SensitivityContext, car_with, default_step, sensitivities};
use apex_lap::{LapRun, LapSolver, LapSpec};
use apex_model::registry::ModelChoice;
use apex_ocp::{HomotopyOptions, Mesh, Samples, solve_homotopy};

fn spec(car: toml::Table) -> LapSpec {
    let model = ModelChoice::parse("st-dq").unwrap();
    let mut solver = toml::Table::new();
    solver.insert("tol".into(), toml::Value::Float(1e-10));
    LapSpec {
        track: concat!(env!("CARGO_MANIFEST_DIR"), "/../../tracks/handling.toml").into(),
        car,
        homotopy: model.default_homotopy(),
        model,
        battery: true,
        ds_m: 20.0,
        scheme: "hermite-simpson-penalised".into(),
        solver,
        strategy: Default::default(),
    }
}

fn solve(solver: &LapSolver, spec: &LapSpec, warm: Option<&LapRun>) -> LapRun {
    let w = warm.and_then(LapRun::warm_start);
    let run = solver.solve(spec, w.as_ref(), None, &mut |_| None).unwrap();
    assert!(run.lap.converged(), "{:?}", run.lap.solution.status);
    run
}

/// The lap time of the nominal car with `path` at `value`, warm-started.
fn lap_time_with(solver: &LapSolver, run: &LapRun, path: &str, value: f64) -> f64 {
    let car = car_with(&run.prepared.car, path, value).unwrap();
    let table = toml::Table::try_from(car).unwrap();
    solve(solver, &spec(table), Some(run))
        .lap
        .trajectory
        .lap_time
}

/// Twelve parameters over chassis, tyres, engine and generator,
/// converters, transmission, motor, battery and brakes: the adjoint's
/// `dT/dp` within 1 % of central differences of re-solves (step 1e-3
/// relative), or within 2e-4 s of effect per 1 % where the effect is
/// below 2e-3 s.
#[test]
fn lap_time_derivatives_match_finite_differences_of_re_solves() {
    let solver = LapSolver::new();
    let s0 = spec(toml::Table::new());
    let mut run = solve(&solver, &s0, None);
    let report = sensitivities(&run, &s0).unwrap();
    // With an analysis of its own instead of the solve's (another order,
    // other rounding): the same values to 1e-8 of the largest effect.
    let kept = run.analysis.take();
    assert!(kept.is_some());
    let own = sensitivities(&run, &s0).unwrap();
    run.analysis = kept;
    let largest = report.parameters[0].effect_1pct_s.abs();
    for p in &report.parameters {
        let q = own.parameters.iter().find(|q| q.path == p.path).unwrap();
        assert!(
            (p.effect_1pct_s - q.effect_1pct_s).abs() <= 1e-8 * largest,
            "{}: {} against {}",
            p.path,
            p.effect_1pct_s,
            q.effect_1pct_s
        );
    }
    let paths = [
        "chassis.mass_kg",
        "chassis.drag_factor_kgpm",
        "chassis.cog_height_m",
        "tyres.front.friction_coefficient",
        "tyres.rear.friction_coefficient",
        "engine.max_power_w",
        "generator.efficiency",
        "inverter.efficiency",
        "transmission.speed_ratio_radpm",
        "motor.max_current_a",
        "battery.max_charge_current_a",
        "brakes.front_share",
    ];
    for path in paths {
        let p = report.parameters.iter().find(|p| p.path == path).unwrap();
        let h = 1e-3 * p.value.abs();
        let fd = (lap_time_with(&solver, &run, path, p.value + h)
            - lap_time_with(&solver, &run, path, p.value - h))
            / (2.0 * h);
        let (effect, effect_fd) = (0.01 * p.value * p.dt_dp, 0.01 * p.value * fd);
        println!(
            "{path:40} dT/dp {:12.5e} fd {fd:12.5e} effect {effect:9.2e} s",
            p.dt_dp
        );
        if effect_fd.abs() > 2e-3 {
            assert!(
                ((p.dt_dp - fd) / fd).abs() < 0.01,
                "{path}: {} against {fd}",
                p.dt_dp
            );
        } else {
            assert!(
                (effect - effect_fd).abs() < 2e-4,
                "{path}: {effect} against {effect_fd}"
            );
        }
    }
    // A limit the lap never reaches (the battery's power bound) and the
    // state-of-charge window the lap stays inside: derivatives of about 0.
    for path in ["battery.max_power_w", "battery.soc_max", "battery.soc_min"] {
        let p = report.parameters.iter().find(|p| p.path == path).unwrap();
        assert!(p.effect_1pct_s.abs() < 1e-9, "{path}: {}", p.effect_1pct_s);
        assert!(p.dj_dp.abs() * p.value < 1e-6, "{path}: dJ/dp {}", p.dj_dp);
    }
    // Sorted by the effect of 1 %.
    for w in report.parameters.windows(2) {
        assert!(w[0].effect_1pct_s.abs() >= w[1].effect_1pct_s.abs());
    }
}

/// The central differences of the model functions at the fixed point are
/// exact to 1e-6 relative: against Richardson's extrapolation of steps
/// `h` and `h / 2` for every parameter whose derivative is not tiny (where
/// rounding dominates, small effects, the error of the effect of 1 % is
/// below 1e-10 s), and within 1e-5 of the difference of step `4 h`.
#[test]
fn model_differences_are_exact_to_one_part_in_a_million() {
    let solver = LapSolver::new();
    let s0 = spec(toml::Table::new());
    let run = solve(&solver, &s0, None);
    let ctx = SensitivityContext::new(&run, &s0).unwrap();
    assert!(ctx.analysis_reused(), "the solve's analysis serves");
    let probe = ctx.probe().unwrap();
    let t0 = run.lap.trajectory.lap_time;
    let fields = apex_lap::sensitivity::car_parameters(&run.prepared.car);
    // all the fields' model passes in one: the same as one by one
    let together = ctx.parameters(&probe, &fields).unwrap();
    let mut checked = 0;
    for ((path, value), together) in fields.into_iter().zip(together) {
        let h = default_step(value);
        let d = |h: f64| ctx.parameter(&probe, &path, value, h).unwrap();
        let alone = d(h);
        for (a, b) in [(alone.0, together.0), (alone.1, together.1)] {
            assert!(
                (a - b).abs() <= 1e-12 * a.abs(),
                "{path}: {a} alone, {b} together"
            );
        }
        let (d1, d2) = (d(h), d(0.5 * h));
        let richardson = |a: f64, b: f64| (4.0 * b - a) / 3.0;
        let (rt, rj) = (richardson(d1.0, d2.0), richardson(d1.1, d2.1));
        // Tiny: below 1e-9 of the lap time per 1 % of the parameter.
        if (0.01 * value * rt).abs() < 1e-9 * t0 {
            continue;
        }
        let rel_t = ((d1.0 - rt) / rt).abs();
        let rel_j = ((d1.1 - rj) / rj).abs();
        let rel_big = ((d(4.0 * h).0 - d1.0) / d1.0).abs();
        println!("{path:40} {rel_t:9.2e} {rel_j:9.2e} {rel_big:9.2e}");
        let small = |d: f64, r: f64| (0.01 * value * (d - r)).abs() < 1e-10;
        assert!(
            (rel_t < 1e-6 || small(d1.0, rt)) && (rel_j < 1e-6 || small(d1.1, rj)),
            "{path}: {rel_t:e} {rel_j:e}"
        );
        assert!(
            rel_big < 1e-5 || small(d(4.0 * h).0, d1.0),
            "{path}: {rel_big:e}"
        );
        checked += 1;
    }
    assert!(checked >= 30, "{checked} parameters checked");
}

/// The width price summed over a short stretch against the lap-time
/// difference of widening the track there (left side, the stretch of the
/// largest price, +-5 cm), and `dx/dp` of the mass against re-solves.
#[test]
fn width_prices_and_trajectory_derivatives_match_re_solves() {
    let solver = LapSolver::new();
    let s0 = spec(toml::Table::new());
    let run = solve(&solver, &s0, None);
    let report = sensitivities(&run, &s0).unwrap();
    let width = &report.prices.width;
    let k = (0..width.len())
        .min_by(|&a, &b| width[a].left_s_per_m.total_cmp(&width[b].left_s_per_m))
        .unwrap();
    let (s_a, s_b) = (width[k].s_m - 45.0, width[k].s_m + 45.0);
    let predicted: f64 = width
        .iter()
        .filter(|w| w.s_m >= s_a && w.s_m <= s_b)
        .map(|w| w.left_s_per_m)
        .sum();
    let mesh = &run.prepared.mesh;
    let widened = |delta: f64| -> f64 {
        let nodes = mesh.nodes().to_vec();
        let road = |s: f64| {
            let k = nodes.partition_point(|&n| n <= s) - 1;
            #[allow(clippy::float_cmp)]
            let mut r = if nodes[k] == s {
                *mesh.road_node(k)
            } else {
                *mesh.road_mid(k)
            };
            if s >= s_a && s <= s_b {
                r.w_left += delta;
            }
            r
        };
        let wide = Mesh::from_nodes(mesh.length(), nodes.clone(), road).unwrap();
        let stage = run.prepared.stages.last().unwrap().clone();
        let options = HomotopyOptions {
            scheme: run.prepared.scheme,
            settings: run.prepared.settings.clone(),
            ..HomotopyOptions::default()
        };
        let start = Samples::from_solution(&run.lap.problem, &run.lap.solution.x);
        let warm = run.warm_start().unwrap();
        let lap = solve_homotopy(
            &wide,
            start,
            Some(&warm.multipliers),
            Vec::new(),
            &[stage],
            &options,
            &mut apex_nlp::NoObserver,
        )
        .unwrap();
        assert!(lap.converged());
        lap.trajectory.lap_time
    };
    let delta = 0.05;
    let fd = (widened(delta) - widened(-delta)) / (2.0 * delta);
    println!("width price over [{s_a:.0}, {s_b:.0}] m: {predicted:e} s/m, re-solves {fd:e} s/m");
    assert!(predicted < 0.0);
    assert!(
        ((predicted - fd) / fd).abs() < 0.02,
        "{predicted} against {fd}"
    );

    // dx/dp of the mass: the node speeds against central differences of
    // re-solves, to 5 % of their largest change (measured: 2.2 %).
    let mut ctx = SensitivityContext::new(&run, &s0).unwrap();
    let m = run.prepared.car.chassis.mass_kg;
    let dx = ctx.trajectory_derivative("chassis.mass_kg", m).unwrap();
    let h = 1e-3 * m;
    let table = |v: f64| {
        toml::Table::try_from(car_with(&run.prepared.car, "chassis.mass_kg", v).unwrap()).unwrap()
    };
    let (rp, rm) = (
        solve(&solver, &spec(table(m + h)), Some(&run)),
        solve(&solver, &spec(table(m - h)), Some(&run)),
    );
    let problem = &run.lap.problem;
    let u = problem
        .model()
        .states()
        .iter()
        .position(|v| v.name == "u_mps")
        .unwrap();
    let (mut worst, mut largest) = (0.0f64, 0.0f64);
    for k in 0..mesh.intervals() {
        let j = problem.point_variable(problem.node_point(k), u).unwrap();
        let sc = problem.variable_scale(j);
        let fd = (rp.lap.solution.x[j] - rm.lap.solution.x[j]) * sc / (2.0 * h);
        worst = worst.max((dx[j] * sc - fd).abs());
        largest = largest.max(fd.abs());
    }
    println!("du/dm: largest {largest:e} m/s/kg, worst error {worst:e}");
    assert!(
        largest > 0.0 && worst < 0.05 * largest,
        "{worst} of {largest}"
    );
}
