//! The real solving layer: a [`CaseRunner`] on apex's own stack.
//!
//! One case becomes: the default car with the case's overrides
//! (`apex_model::Car`, validated), the track file (`apex_track::load`), a
//! uniform mesh, one vehicle model per homotopy stage, a quasi-steady-state
//! lap as the first guess, and the homotopy of `apex_ocp::solve_homotopy`
//! on apex-nlp's interior-point solver. `apex solve` and `apex run` both go
//! through [`ApexRunner`], so a single solve and an ensemble member are the
//! same computation.
//!
//! A case warm-started from another case's outcome (an ensemble member from
//! its nominal case) skips the lower-fidelity stages: it starts from the
//! reference's solution, and from its multipliers when the mesh, scheme and
//! model agree, at its homotopy's last stage, or at the wide-smoothing stage
//! before it when there is one (`warm_stages`).

use std::sync::{Arc, Mutex};
use std::time::Instant;

use apex_model::{Car, Kinematics, PointMass, VehicleModel, qss_lap};
use apex_nlp::{AnalysisCache, Settings};
use apex_ocp::homotopy::{HomotopyOptions, StageReport, status_name};
use apex_ocp::{Mesh, NamedMultipliers, Samples, Scheme, solve_homotopy};

use crate::case::{
    Case, CaseOutcome, CaseRunner, ModelChoice, Stage, StageOutcome, Status, WIDE_SMOOTHING_FACTOR,
};
use crate::error::StudyError;
use crate::overrides::apply_overrides;
use crate::sink::{IterationSink, SinkFactory};

/// Warm-start payload of an [`ApexRunner`] outcome.
#[derive(Debug)]
pub struct LapWarmStart {
    /// The solution as samples along `s`.
    pub samples: Samples,
    /// Its multipliers, keyed by row and variable names.
    pub multipliers: NamedMultipliers,
    /// Mesh intervals, scheme and model of the solution: multipliers carry
    /// over only when all three agree.
    pub signature: (usize, Scheme, String),
}

/// Everything a case needs, built and checked before any solve.
struct Prepared {
    car: Car,
    mesh: Mesh,
    scheme: Scheme,
    settings: Settings,
    qss: bool,
    stages: Vec<apex_ocp::Stage>,
}

/// The [`CaseRunner`] of apex: transcription (apex-ocp) and interior-point
/// solver (apex-nlp).
#[derive(Clone, Default)]
pub struct ApexRunner {
    sinks: Option<Arc<dyn SinkFactory>>,
    /// The last finished case's symbolic analysis of its final stage,
    /// handed to warm-started cases (ensemble members), whose stages (the
    /// model, with its wide-smoothing stage first) have that KKT pattern
    /// when mesh, scheme and model agree (the solver checks): one analysis
    /// fewer per member, the same iterates.
    analysis: Arc<Mutex<Option<Arc<AnalysisCache>>>>,
}

impl std::fmt::Debug for ApexRunner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ApexRunner")
            .field("sinks", &self.sinks.is_some())
            .finish()
    }
}

impl ApexRunner {
    /// A runner that solves without logging iterations.
    pub fn new() -> Self {
        Self::default()
    }

    /// A runner that sends every solver iteration of every case to a sink
    /// (e.g. a rerun recording).
    pub fn with_sinks(mut self, sinks: Arc<dyn SinkFactory>) -> Self {
        self.sinks = Some(sinks);
        self
    }
}

/// Where a node's lateral offset and speed live in the NLP variables:
/// (variable, coefficient) pairs, `None` when the model has no such state.
type Slot = Option<(usize, f64)>;

/// A node of the mesh as the sink draws it.
struct NodeDecode {
    s: f64,
    frame: apex_ocp::Frame,
    n: Slot,
    u: Slot,
}

/// Feeds an [`IterationSink`] from the solver: scalar series and, decoded
/// from the iterate, the car's path and speed profile.
struct SinkObserver {
    sink: Box<dyn IterationSink>,
    nodes: Vec<NodeDecode>,
    /// Iterations of earlier stages, so the sink's sequence is monotone.
    offset: u32,
    last: u32,
}

impl SinkObserver {
    fn new(sink: Box<dyn IterationSink>, mesh: &Mesh) -> Self {
        let mut obs = Self {
            sink,
            nodes: Vec::new(),
            offset: 0,
            last: 0,
        };
        let (mut left, mut right) = (Vec::new(), Vec::new());
        for k in 0..mesh.intervals() {
            let (f, r) = (mesh.frame(k), mesh.road_node(k));
            let (sin, cos) = f.heading.sin_cos();
            left.push([(f.x - r.w_left * sin) as f32, (f.y + r.w_left * cos) as f32]);
            right.push([
                (f.x + r.w_right * sin) as f32,
                (f.y - r.w_right * cos) as f32,
            ]);
        }
        obs.sink.log_track(&left, &right);
        obs
    }
}

impl apex_nlp::Observer for SinkObserver {
    fn on_iter(&mut self, r: &apex_nlp::IterRecord, x: &[f64]) -> apex_nlp::Control {
        let value = |slot: Slot| slot.map_or(0.0, |(j, a)| a * x[j]);
        let mut path = Vec::with_capacity(self.nodes.len());
        let mut speed = Vec::with_capacity(self.nodes.len());
        for node in &self.nodes {
            let (n, f) = (value(node.n), &node.frame);
            let (sin, cos) = f.heading.sin_cos();
            path.push([(f.x - n * sin) as f32, (f.y + n * cos) as f32]);
            speed.push((node.s as f32, value(node.u) as f32));
        }
        let scalars = [
            ("objective", r.objective),
            ("inf_pr", r.inf_pr),
            ("inf_du", r.inf_du),
            ("mu", r.mu),
            ("alpha_pr", r.alpha_pr),
            ("alpha_du", r.alpha_du),
            ("delta_w", r.delta_w),
        ];
        self.last = self.offset + r.iter;
        self.sink.log_iteration(self.last, &scalars, &path, &speed);
        apex_nlp::Control::Continue
    }
}

impl apex_ocp::HomotopyObserver for SinkObserver {
    fn begin_stage(&mut self, name: &str, problem: &apex_ocp::LapProblem) {
        self.offset = if self.nodes.is_empty() {
            0
        } else {
            self.last + 1
        };
        self.sink.log_stage(name);
        let model = problem.model();
        let index = |name: &str| model.states().iter().position(|v| v.name == name);
        let (n_idx, u_idx) = (index("n_m"), index("u_mps"));
        let mesh = problem.mesh();
        self.nodes = (0..mesh.intervals())
            .map(|k| {
                let p = problem.node_point(k);
                let slot = |c: Option<usize>| {
                    c.and_then(|c| problem.point_variable(p, c))
                        .map(|j| (j, problem.variable_scale(j)))
                };
                NodeDecode {
                    s: mesh.s(k),
                    frame: *mesh.frame(k),
                    n: slot(n_idx),
                    u: slot(u_idx),
                }
            })
            .collect();
    }
}

/// The default car as a TOML table (the base that case overrides apply to).
pub fn default_car_table() -> toml::Table {
    toml::Table::try_from(Car::default()).expect("the default car serialises to TOML")
}

/// The default car with `overrides` applied strictly, then validated.
pub fn car_from_overrides(overrides: &toml::Table) -> Result<Car, StudyError> {
    let mut table = default_car_table();
    apply_overrides(&mut table, overrides, "car")?;
    let car: Car = table
        .try_into()
        .map_err(|e: toml::de::Error| StudyError::invalid("car", e.message().to_string()))?;
    car.validate()
        .map_err(|e| StudyError::invalid("car", e.to_string()))?;
    Ok(car)
}

/// Solver settings from a manifest's `[solver]` table (unknown keys are
/// errors), quiet by default.
pub fn settings_from_table(table: &toml::Table) -> Result<Settings, StudyError> {
    let mut with_default = toml::Table::new();
    with_default.insert("print_level".into(), toml::Value::Integer(0));
    for (k, v) in table {
        with_default.insert(k.clone(), v.clone());
    }
    let settings: Settings = with_default
        .try_into()
        .map_err(|e: toml::de::Error| StudyError::invalid("solver", e.message().to_string()))?;
    settings
        .validate()
        .map_err(|e| StudyError::invalid("solver", e.to_string()))?;
    Ok(settings)
}

/// The vehicle model of one stage, with the case's battery choice.
fn stage_model(
    model: ModelChoice,
    battery: bool,
    car: &Car,
) -> Result<Arc<dyn VehicleModel>, StudyError> {
    let choice = apex_model::ModelChoice::parse(model.name())
        .map_err(|e| StudyError::invalid("model.name", e.to_string()))?;
    let choice = if model.has_battery() {
        choice.with_battery(battery)
    } else {
        choice
    };
    let built = choice
        .build(car)
        .map_err(|e| StudyError::invalid("car", e.to_string()))?;
    Ok(Arc::from(built))
}

fn prepare(case: &Case) -> Result<Prepared, StudyError> {
    let car = car_from_overrides(&case.car)?;
    let settings = settings_from_table(&case.solver)?;
    let scheme: Scheme = case
        .scheme
        .parse()
        .map_err(|e: String| StudyError::invalid("mesh.scheme", e))?;
    if !(case.ds_m.is_finite() && case.ds_m > 0.0) {
        return Err(StudyError::invalid(
            "mesh.ds_m",
            format!(
                "the mesh step must be a positive length in metres, got {}",
                case.ds_m
            ),
        ));
    }
    let track = apex_track::load(&case.track)
        .map_err(|e| StudyError::invalid("track.path", e.to_string()))?;
    if case.ds_m > track.length() / 8.0 {
        return Err(StudyError::invalid(
            "mesh.ds_m",
            format!(
                "ds = {} m leaves fewer than 8 intervals on a {:.1} m lap",
                case.ds_m,
                track.length()
            ),
        ));
    }
    let mesh = Mesh::from_track(&track, case.ds_m)
        .map_err(|e| StudyError::invalid("mesh.ds_m", e.to_string()))?;
    match case.homotopy.last() {
        Some(Stage::Model(m)) if *m == case.model => {}
        _ => {
            return Err(StudyError::invalid(
                "model.homotopy",
                format!(
                    "the homotopy must end with the case's model '{}'",
                    case.model
                ),
            ));
        }
    }
    let qss = case.homotopy.first() == Some(&Stage::Qss);
    let mut stages = Vec::new();
    for (i, stage) in case.homotopy.iter().enumerate() {
        match stage {
            Stage::Qss if i == 0 => {}
            Stage::Qss => {
                return Err(StudyError::invalid(
                    "model.homotopy",
                    "'qss' can only be the first stage (it is the initial guess)",
                ));
            }
            Stage::Model(m) => stages.push(apex_ocp::Stage::new(
                m.name(),
                stage_model(*m, case.battery, &car)?,
            )),
            Stage::WideSmoothing(m) => {
                let mut wide = car.clone();
                wide.numerics.smoothing_w *= WIDE_SMOOTHING_FACTOR;
                // Solved to the end only where the same model at the car's
                // smoothing follows, the problem it is refined into.
                let refined = case.homotopy.get(i + 1) == Some(&Stage::Model(*m));
                stages.push(apex_ocp::Stage {
                    converge: refined,
                    ..apex_ocp::Stage::new(stage.name(), stage_model(*m, case.battery, &wide)?)
                });
            }
        }
    }
    Ok(Prepared {
        car,
        mesh,
        scheme,
        settings,
        qss,
        stages,
    })
}

/// The stages a warm-started case solves from its reference's solution:
/// the last one, and the wide-smoothing stage before it if the homotopy
/// has one (the only stages `prepare` marks `converge`). A nearby
/// problem's optimum is no shortcut to the sharp problem's: started at the
/// warm `mu` the last stage retraces most of its barrier path (docs/
/// performance.md). Through the wide stage, at db5c9ce (`apex run
/// experiments/X.toml`, the three manifests with warm-started members, one
/// spell): sensitivity 1366 iterations and 35 s of wall time against 3726
/// and 102 s from the last stage alone, fidelity 795 / 11 s against 1123 /
/// 19 s, mesh 906 / 38 s against 1326 / 51 s; every member converged, to
/// the same lap within 1e-4 s, five of them to a faster one by 3-5e-4 s.
fn warm_stages(stages: &[apex_ocp::Stage]) -> &[apex_ocp::Stage] {
    let n = stages.len();
    let from = if n >= 2 && stages[n - 2].converge {
        n - 2
    } else {
        n - 1
    };
    &stages[from..]
}

/// The quasi-steady-state lap on the reference line as the first guess.
fn qss_start(prep: &Prepared) -> Result<(Samples, StageReport), String> {
    let clock = Instant::now();
    let pm = PointMass::new(&prep.car).map_err(|e| e.to_string())?;
    let mesh = &prep.mesh;
    let kappa: Vec<f64> = (0..mesh.intervals())
        .map(|k| mesh.road_node(k).kappa)
        .collect();
    let lap = qss_lap(&pm, &kappa, mesh.length() / mesh.intervals() as f64)
        .map_err(|e| format!("quasi-steady-state lap: {e}"))?;
    let samples = Samples::from_kinematics(mesh.length(), mesh.nodes().to_vec(), lap.kinematics());
    let lap_time = lap.lap_time.is_finite().then_some(lap.lap_time);
    Ok((
        samples,
        StageReport::external("qss", clock.elapsed().as_secs_f64(), lap_time),
    ))
}

/// A constant-speed guess on the reference line, when there is no QSS stage.
fn constant_speed_start(mesh: &Mesh) -> Samples {
    let u = 20.0;
    let kin = mesh
        .nodes()
        .iter()
        .enumerate()
        .map(|(k, &s)| Kinematics {
            t: s / u,
            u,
            yaw_rate: u * mesh.road_node(k).kappa,
            ay: u * u * mesh.road_node(k).kappa,
            ..Default::default()
        })
        .collect();
    Samples::from_kinematics(mesh.length(), mesh.nodes().to_vec(), kin)
}

fn stage_outcome(r: &StageReport) -> StageOutcome {
    StageOutcome {
        name: r.name.clone(),
        status: if r.status == "converged" {
            Status::Converged
        } else if r.status == "acceptable" {
            Status::Acceptable
        } else {
            Status::Failed(r.status.clone())
        },
        iterations: r.iterations,
        time_s: r.time_s,
        lap_time_s: r.lap_time_s,
        function_time_s: r.solver_split_s.map(|(f, _)| f),
        linear_algebra_time_s: r.solver_split_s.map(|(_, la)| la),
    }
}

impl ApexRunner {
    fn solve(&self, case: &Case, warm: Option<&CaseOutcome>) -> Result<CaseOutcome, String> {
        let prep = prepare(case).map_err(|e| e.to_string())?;
        let clock = Instant::now();
        let final_model = prep
            .stages
            .last()
            .expect("prepare checks the last stage")
            .model
            .name()
            .to_string();
        let warm = warm
            .and_then(|o| o.warm_start.as_ref())
            .and_then(|w| w.downcast_ref::<LapWarmStart>());
        let signature = (prep.mesh.intervals(), prep.scheme, final_model);
        let mut notes = Vec::new();
        let (start, multipliers, prior, stages) = match warm {
            Some(w) => {
                let carry = w.signature == signature;
                notes.push(format!(
                    "warm start from {}{}",
                    case.warm_start_from
                        .as_deref()
                        .unwrap_or("the reference case"),
                    if carry {
                        " (solution and multipliers)"
                    } else {
                        " (solution only)"
                    }
                ));
                let mult = carry.then_some(&w.multipliers);
                let stages = warm_stages(&prep.stages).to_vec();
                (w.samples.clone(), mult, Vec::new(), stages)
            }
            None if prep.qss => {
                let (samples, report) = qss_start(&prep)?;
                (samples, None, vec![report], prep.stages.clone())
            }
            None => (
                constant_speed_start(&prep.mesh),
                None,
                Vec::new(),
                prep.stages.clone(),
            ),
        };
        let options = HomotopyOptions {
            scheme: prep.scheme,
            settings: prep.settings.clone(),
            analysis: warm.and_then(|_| self.analysis.lock().ok()?.clone()),
            ..HomotopyOptions::default()
        };
        let mut sink_observer = self
            .sinks
            .as_ref()
            .map(|factory| SinkObserver::new(factory.sink(case), &prep.mesh));
        let mut no_observer = apex_nlp::NoObserver;
        let observer: &mut dyn apex_ocp::HomotopyObserver = match sink_observer.as_mut() {
            Some(o) => o,
            None => &mut no_observer,
        };
        let lap = solve_homotopy(
            &prep.mesh,
            start,
            multipliers,
            prior,
            &stages,
            &options,
            observer,
        );
        if let Some(mut o) = sink_observer {
            o.sink.finish();
        }
        let mut lap = lap.map_err(|e| e.to_string())?;
        // (an empty cache, e.g. of faer's backend, leaves the kept one)
        if let (false, Ok(mut kept)) = (lap.analysis.is_empty(), self.analysis.lock()) {
            *kept = Some(Arc::new(std::mem::take(&mut lap.analysis)));
        }
        let solve_time_s = clock.elapsed().as_secs_f64();
        let final_status = lap.solution.status;
        let status = match final_status {
            apex_nlp::Status::Converged if lap.converged() => Status::Converged,
            apex_nlp::Status::Acceptable if lap.converged() => Status::Acceptable,
            _ => {
                let failed = lap.stages.iter().find(|s| !s.converged).map_or_else(
                    || status_name(final_status).to_string(),
                    |s| format!("stage {} ended with {}", s.name, s.status),
                );
                Status::Failed(failed)
            }
        };
        let dims = apex_nlp::Nlp::dims(&lap.problem);
        let converged_point = lap.solution.status.is_converged();
        let warm_start: Option<crate::case::WarmStart> = converged_point.then(|| {
            Arc::new(LapWarmStart {
                samples: Samples::from_solution(&lap.problem, &lap.solution.x),
                multipliers: lap.problem.named_multipliers(&apex_nlp::Multipliers {
                    lambda: lap.solution.lambda.clone(),
                    z_lower: lap.solution.z_lower.clone(),
                    z_upper: lap.solution.z_upper.clone(),
                }),
                signature,
            }) as crate::case::WarmStart
        });
        Ok(CaseOutcome {
            lap_time_s: status.is_converged().then_some(lap.trajectory.lap_time),
            status,
            objective: lap
                .solution
                .objective
                .is_finite()
                .then_some(lap.solution.objective),
            iterations: lap.stages.iter().map(|s| s.iterations).sum(),
            solve_time_s,
            n_nodes: prep.mesh.intervals(),
            n_variables: dims.n,
            n_constraints: dims.m,
            max_violation: Some(lap.solution.primal_infeasibility),
            stages: lap.stages.iter().map(stage_outcome).collect(),
            zigzag: lap.trajectory.control_zigzag(),
            shape: crate::shape::LapShape::of(&lap.trajectory, &prep.car, case.battery),
            trajectory: Some(Arc::new(lap.trajectory)),
            warm_start,
            notes,
        })
    }
}

impl CaseRunner for ApexRunner {
    fn name(&self) -> String {
        format!(
            "apex {} (apex-ocp collocation, apex-nlp interior point)",
            env!("CARGO_PKG_VERSION")
        )
    }

    fn validate(&self, case: &Case) -> Result<(), StudyError> {
        prepare(case).map(|_| ())
    }

    fn run(&self, case: &Case, warm: Option<&CaseOutcome>) -> CaseOutcome {
        match self.solve(case, warm) {
            Ok(outcome) => outcome,
            Err(reason) => CaseOutcome::failed(reason),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case(model: ModelChoice, homotopy: Vec<Stage>) -> Case {
        Case {
            name: "warm".into(),
            track: concat!(env!("CARGO_MANIFEST_DIR"), "/../../tracks/oval.toml").into(),
            car: toml::Table::new(),
            model,
            battery: true,
            ds_m: 10.0,
            scheme: "hermite-simpson".into(),
            solver: toml::Table::new(),
            homotopy,
            warm_start_from: None,
        }
    }

    fn warm_names(case: &Case) -> Vec<String> {
        let prep = prepare(case).expect("a valid case");
        warm_stages(&prep.stages)
            .iter()
            .map(|s| s.name.clone())
            .collect()
    }

    #[test]
    fn warm_starts_begin_at_the_wide_stage_before_the_last() {
        let dq = ModelChoice::SingleTrackDq;
        let ce = ModelChoice::SingleTrackConstantEfficiency;
        let pm = ModelChoice::PointMass;
        let default = |m: ModelChoice| warm_names(&case(m, m.default_homotopy()));
        assert_eq!(default(dq), ["st-dq-wide", "st-dq"]);
        assert_eq!(default(ce), ["st-ce-wide", "st-ce"]);
        assert_eq!(default(pm), ["pm"]);
        // A wide stage of another model is not refined into the last one.
        let other_wide = vec![
            Stage::Qss,
            Stage::Model(pm),
            Stage::WideSmoothing(ce),
            Stage::Model(dq),
        ];
        assert_eq!(warm_names(&case(dq, other_wide)), ["st-dq"]);
        assert_eq!(warm_names(&case(dq, vec![Stage::Model(dq)])), ["st-dq"]);
    }
}
