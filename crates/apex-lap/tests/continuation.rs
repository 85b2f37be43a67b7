//! Continuation over component fidelity: the default homotopy of a car with
//! Magic Formula tyres solves their linear relatives first, and reaches the
//! optimum a homotopy without them reaches (handling circuit, coarse mesh).

use apex_lap::{LapSolver, LapSpec, prepare};
use apex_model::registry::{ModelChoice, Stage};
use apex_ocp::{HomotopyObserver, LapProblem, Scheme};
use std::sync::{Arc, Mutex};

/// Each stage's name, scheme and the barrier parameter of its first iterate.
type Starts = Arc<Mutex<Vec<(String, Scheme, Option<f64>)>>>;

struct StageStarts(Starts);

impl apex_nlp::Observer for StageStarts {
    fn on_iter(&mut self, record: &apex_nlp::IterRecord, _x: &[f64]) -> apex_nlp::Control {
        if let Some((_, _, mu @ None)) = self.0.lock().unwrap().last_mut() {
            *mu = Some(record.mu);
        }
        apex_nlp::Control::Continue
    }
}

impl HomotopyObserver for StageStarts {
    fn begin_stage(&mut self, name: &str, problem: &LapProblem) {
        let mut starts = self.0.lock().unwrap();
        starts.push((name.to_string(), problem.scheme(), None));
    }
}

/// The converged lap of `spec`, and its stages' starts.
fn solve_observed(spec: &LapSpec) -> (f64, Vec<(String, Scheme, Option<f64>)>) {
    let starts = Starts::default();
    let run = LapSolver::new()
        .solve(spec, None, None, &mut |_| {
            Some(Box::new(StageStarts(starts.clone())) as Box<dyn HomotopyObserver>)
        })
        .unwrap();
    assert!(run.lap.converged(), "{:?}", run.lap.stages);
    let starts = starts.lock().unwrap().clone();
    (run.lap.trajectory.lap_time, starts)
}

fn spec(car: &str, homotopy: Option<&[&str]>) -> LapSpec {
    spec_on("trapezoidal", car, homotopy)
}

fn spec_on(scheme: &str, car: &str, homotopy: Option<&[&str]>) -> LapSpec {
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
        scheme: scheme.into(),
        solver: toml::Table::new(),
        strategy: Default::default(),
    }
}

fn stage_names(spec: &LapSpec) -> Vec<String> {
    let prep = prepare(spec).unwrap();
    prep.stages.iter().map(|s| s.name.clone()).collect()
}

/// The stages marked as taking on the components of a simpler relative.
fn after_relative(spec: &LapSpec) -> Vec<String> {
    let prep = prepare(spec).unwrap();
    let marked = prep.stages.iter().filter(|s| s.after_relative);
    marked.map(|s| s.name.clone()).collect()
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
    // the stage after the relative solves with its own inertia retry
    assert!(after_relative(&spec("", None)).is_empty());
    assert_eq!(after_relative(&spec(MF, None)), ["st-dq-wide"]);
    let written = ["qss", "pm", "st-dq-simple-wide", "st-dq"];
    assert_eq!(after_relative(&spec(MF, Some(&written))), ["st-dq"]);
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

#[test]
fn with_midpoints_the_relative_is_solved_on_the_trapezoid() {
    let hs = "hermite-simpson-penalised";
    let (continued, starts) = solve_observed(&spec_on(hs, MF, None));
    let schemes: Vec<_> = starts.iter().map(|s| (s.0.as_str(), s.1)).collect();
    let own = Scheme::HermiteSimpsonPenalised;
    assert_eq!(
        schemes,
        [
            ("pm", Scheme::Trapezoidal),
            ("st-dq-simple-wide", Scheme::Trapezoidal),
            ("st-dq-wide", own),
            ("st-dq", own)
        ]
    );
    // the Magic Formula's stage solves another problem than the relative's:
    // it starts where a warm start on the same scheme would
    let warm = apex_ocp::HomotopyOptions::default().warm_mu_init;
    assert_eq!(starts[2].2, Some(warm));
    let (direct, _) = solve_observed(&spec_on(hs, MF, Some(&["qss", "pm", "st-dq"])));
    eprintln!("continued {continued} direct {direct}");
    // Measured 94.738152 against 94.738355 s (the relative on the default
    // scheme: 94.738182 s): the cold path's sharp smoothing ends at a
    // slower local optimum, as the linear tyres' cold solve ends 3.3e-4 s
    // from their homotopy's.
    assert!(continued < direct + 1e-6, "{continued} {direct}");
    assert!(direct - continued < 4e-4, "{continued} {direct}");
}
