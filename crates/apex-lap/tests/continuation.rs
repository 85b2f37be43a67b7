//! Continuation over component fidelity: the default homotopy of a car with
//! Magic Formula tyres solves their linear relatives first, and reaches the
//! optimum a homotopy without them reaches (handling circuit, coarse mesh).

use apex_lap::{LapSolver, LapSpec, prepare};
use apex_model::registry::{ModelChoice, Stage};

fn spec(car: &str, homotopy: Option<&[&str]>) -> LapSpec {
    let model = ModelChoice::parse("st-dq").unwrap();
    LapSpec {
        track: concat!(env!("CARGO_MANIFEST_DIR"), "/../../tracks/handling.toml").into(),
        car: car.parse().unwrap(),
        homotopy: match homotopy {
            Some(names) => names.iter().map(|n| Stage::parse(n).unwrap()).collect(),
            None => model.default_homotopy(),
        },
        model,
        battery: true,
        ds_m: 10.0,
        scheme: "trapezoidal".into(),
        solver: toml::Table::new(),
        strategy: Default::default(),
    }
}

fn stage_names(spec: &LapSpec) -> Vec<String> {
    let prep = prepare(spec).unwrap();
    prep.stages.iter().map(|s| s.name.clone()).collect()
}

const MF: &str = "[tyres.front]\ntype = \"MagicFormula\"\n[tyres.rear]\ntype = \"MagicFormula\"\n";

#[test]
fn the_default_homotopy_inserts_the_simpler_relative_only_when_there_is_one() {
    assert_eq!(stage_names(&spec("", None)), ["pm", "st-dq-wide", "st-dq"]);
    assert_eq!(
        stage_names(&spec(MF, None)),
        ["pm", "st-dq-simple-wide", "st-dq-wide", "st-dq"]
    );
    // another homotopy is taken as written
    assert_eq!(
        stage_names(&spec(MF, Some(&["qss", "pm", "st-dq"]))),
        ["pm", "st-dq"]
    );
}

#[test]
fn continuation_reaches_the_optimum_of_the_direct_solve() {
    let solve = |s: &LapSpec| {
        let run = LapSolver::new()
            .solve(s, None, None, &mut |_| None)
            .unwrap();
        assert!(run.lap.converged(), "{:?}", run.lap.stages);
        run.lap.trajectory.lap_time
    };
    let continued = solve(&spec(MF, None));
    let direct = solve(&spec(MF, Some(&["qss", "pm", "st-dq"])));
    eprintln!("continued {continued} direct {direct}");
    // One optimum (the tyres' slips bounded below their peak), not two of
    // the flat region beyond it; 1.3e-4 s apart when measured, as the
    // linear tyres' cold solve ends apart from their homotopy's.
    assert!((continued - direct).abs() < 2e-4, "{continued} {direct}");
}
