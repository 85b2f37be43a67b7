//! The real solving layer: a [`CaseRunner`] on apex's own stack.
//!
//! A case is one lap solve of [`apex_lap`] (the car from overrides, the
//! homotopy's stages from the model registry, the quasi-steady-state start,
//! warm starts); this adapter turns the case into an [`apex_lap::LapSpec`],
//! logs the iterations to the case's sink, and turns the lap into a
//! [`CaseOutcome`]. `apex solve` and `apex run` both go through
//! [`ApexRunner`], so a single solve and an ensemble member are the same
//! computation.

use std::collections::BTreeMap;
use std::sync::Arc;

use apex_lap::{LapSolver, LapSpec, LapWarmStart};
use apex_ocp::homotopy::{StageReport, status_name};
use apex_ocp::{HomotopyObserver, Mesh};

use crate::case::{Case, CaseOutcome, CaseRunner, StageOutcome, Status};
use crate::error::StudyError;
use crate::sink::{IterationSink, SinkFactory};

pub use apex_lap::{car_from_overrides, default_car_table, settings_from_table};

/// The [`CaseRunner`] of apex: [`apex_lap`] on apex-ocp and apex-nlp.
#[derive(Clone, Default)]
pub struct ApexRunner {
    sinks: Option<Arc<dyn SinkFactory>>,
    solver: LapSolver,
    sensitivities: bool,
    /// Case name -> car fields whose speed-profile derivative it reports.
    speed_paths: BTreeMap<String, Vec<String>>,
}

impl std::fmt::Debug for ApexRunner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ApexRunner")
            .field("sinks", &self.sinks.is_some())
            .field("sensitivities", &self.sensitivities)
            .field("speed_paths", &self.speed_paths)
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

    /// A runner that also computes every converged case's lap-time
    /// sensitivities and constraint prices ([`apex_lap::sensitivity`]).
    pub fn with_sensitivities(mut self) -> Self {
        self.sensitivities = true;
        self
    }

    /// With the sensitivities, the speed profile's derivative in the given
    /// car fields for the named cases (case name -> `chassis.mass_kg`, ...;
    /// see [`crate::Study::speed_derivative_requests`]).
    pub fn with_speed_derivatives(mut self, requests: BTreeMap<String, Vec<String>>) -> Self {
        self.speed_paths = requests;
        self
    }
}

/// The lap solve a case asks for.
pub fn lap_spec(case: &Case) -> LapSpec {
    LapSpec {
        track: case.track.clone(),
        car: case.car.clone(),
        model: case.model.clone(),
        battery: case.battery,
        ds_m: case.ds_m,
        scheme: case.scheme.clone(),
        solver: case.solver.clone(),
        homotopy: case.homotopy.clone(),
        strategy: case.strategy.clone(),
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

/// The recording ends with the solve (the observer is dropped then).
impl Drop for SinkObserver {
    fn drop(&mut self) {
        self.sink.finish();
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
        let warm = warm
            .and_then(|o| o.warm_start.as_ref())
            .and_then(|w| w.downcast_ref::<LapWarmStart>());
        let mut observer = |mesh: &Mesh| -> Option<Box<dyn HomotopyObserver>> {
            let factory = self.sinks.as_ref()?;
            Some(Box::new(SinkObserver::new(factory.sink(case), mesh)))
        };
        let spec = lap_spec(case);
        let run = self
            .solver
            .solve(&spec, warm, case.warm_start_from.as_deref(), &mut observer);
        let run = run?;
        let lap = &run.lap;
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
        let warm_start = run
            .warm_start()
            .map(|w| Arc::new(w) as crate::case::WarmStart);
        let prep = &run.prepared;
        let mut notes = run.notes.clone();
        let sensitivities = if self.sensitivities && status.is_converged() {
            let speed_paths = self.speed_paths.get(&case.name).map_or(&[][..], |p| p);
            match apex_lap::sensitivity::sensitivities_with_speed(&run, &spec, speed_paths) {
                Ok(r) => Some(Arc::new(r)),
                Err(e) => {
                    notes.push(format!("no sensitivities: {e}"));
                    None
                }
            }
        } else {
            None
        };
        Ok(CaseOutcome {
            lap_time_s: status.is_converged().then_some(lap.trajectory.lap_time),
            status,
            objective: lap
                .solution
                .objective
                .is_finite()
                .then_some(lap.solution.objective),
            iterations: lap.stages.iter().map(|s| s.iterations).sum(),
            solve_time_s: run.solve_time_s,
            n_nodes: prep.mesh.intervals(),
            n_variables: dims.n,
            n_constraints: dims.m,
            max_violation: Some(lap.solution.primal_infeasibility),
            stages: lap.stages.iter().map(stage_outcome).collect(),
            zigzag: lap.trajectory.control_zigzag(),
            shape: crate::shape::LapShape::of(&lap.trajectory, &prep.car, case.battery),
            trajectory: Some(Arc::new(run.lap.trajectory.clone())),
            energy: run.energy(),
            warm_start,
            notes,
            sensitivities,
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
        apex_lap::prepare(&lap_spec(case))
            .map(|_| ())
            .map_err(|e| StudyError::invalid(e.field, e.message))
    }

    fn run(&self, case: &Case, warm: Option<&CaseOutcome>) -> CaseOutcome {
        match self.solve(case, warm) {
            Ok(outcome) => outcome,
            Err(reason) => CaseOutcome::failed(reason),
        }
    }
}
