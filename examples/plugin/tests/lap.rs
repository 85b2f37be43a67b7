//! A lap with the map motor against the ST-DQ lap it was generated from:
//! apex-handling, ds = 10 m, trapezoidal.

use apex_lap::{LapSolver, LapSpec};
use apex_model::ModelChoice;

fn lap(model: &str, car: toml::Table) -> f64 {
    apex_plugin_example::register();
    let model = ModelChoice::parse(model).unwrap();
    let spec = LapSpec {
        track: concat!(env!("CARGO_MANIFEST_DIR"), "/../../tracks/handling.toml").into(),
        car,
        homotopy: model.default_homotopy(),
        model,
        battery: true,
        ds_m: 10.0,
        scheme: "trapezoidal".into(),
        solver: toml::Table::new(),
        strategy: Default::default(),
    };
    let run = LapSolver::new()
        .solve(&spec, None, None, &mut |_| None)
        .unwrap();
    run.lap.lap_time().expect("the lap converges")
}

#[test]
fn the_map_motor_laps_within_0_2_percent_of_st_dq() {
    let dq = lap("st-dq", toml::Table::new());
    let registered = lap("st-map", toml::Table::new());
    // The model `st` with the car's motor set to the map by a car table.
    let car: toml::Table = toml::from_str(&format!(
        "[motor]\ntype = \"EfficiencyMap\"\nmap = \"{}\"\n",
        apex_plugin_example::DEFAULT_MAP
    ))
    .unwrap();
    let by_car = lap("st", car);
    for t in [registered, by_car] {
        let pct = 100.0 * (t - dq) / dq;
        eprintln!("ST-DQ {dq:.4} s, map motor {t:.4} s: {pct:+.5} %");
        assert!(pct.abs() < 0.2, "{pct} %");
    }
    assert!((registered - by_car).abs() < 1e-6);
}

#[test]
fn st_map_is_registered_with_its_homotopy() {
    apex_plugin_example::register();
    apex_plugin_example::register(); // idempotent
    let m = ModelChoice::parse("st-map").unwrap();
    let stages: Vec<String> = m
        .default_homotopy()
        .iter()
        .map(|s| s.name().to_string())
        .collect();
    assert_eq!(stages, ["qss", "pm", "st-map-wide", "st-map"]);
    assert!(m.has_battery());
}
