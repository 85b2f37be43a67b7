//! The contract between the workbench and the solving layer.
//!
//! The workbench turns a manifest into [`Case`]s, each a fully specified
//! solve, and hands them to a [`CaseRunner`]. The runner owns everything
//! physical: it builds the car from the default car plus [`Case::car`], loads
//! the track, transcribes and solves, and answers with a [`CaseOutcome`].
//! The workbench never looks inside the car, the solver options or the warm
//! start payload, so the solving layer can change without touching it.
//!
//! Protocol, per run: [`CaseRunner::validate`] on every case (before any
//! solve, so a typo fails in a second rather than after an hour), then
//! [`CaseRunner::run`] on the baseline, then on the other cases, in parallel,
//! each with its reference's outcome as the warm start.

use std::any::Any;
use std::fmt;
use std::path::PathBuf;
use std::sync::Arc;

use apex_ocp::Trajectory;
use serde::{Deserialize, Serialize};

use crate::error::StudyError;

pub use apex_model::registry::{ModelChoice, Stage, WIDE_SMOOTHING_FACTOR};

/// One fully specified solve.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// Unique name within the experiment; also the directory name of its
    /// results (`cases/<name>/`).
    pub name: String,
    /// Track file, resolved against the manifest's directory.
    pub track: PathBuf,
    /// Overrides of the default car, as nested TOML tables by component
    /// (`{battery = {capacity_ah = 20.0}}`); see
    /// [`apex_lap::overrides::apply_overrides`] to apply them strictly.
    pub car: toml::Table,
    /// Vehicle model.
    pub model: ModelChoice,
    /// Battery enabled (always `false` for the point mass).
    pub battery: bool,
    /// Mesh step \[m\].
    pub ds_m: f64,
    /// Collocation scheme name, as accepted by [`apex_ocp::Scheme`]'s
    /// `FromStr` (`trapezoidal`, `hermite-simpson`).
    pub scheme: String,
    /// Solver options, passed through to the NLP solver's settings.
    pub solver: toml::Table,
    /// Homotopy stages, ending with [`Case::model`].
    pub homotopy: Vec<Stage>,
    /// Battery ends, energy budgets and laps (the `[strategy]` table).
    pub strategy: apex_lap::Strategy,
    /// Name of the case whose outcome this one is warm-started from, if any
    /// (informative: the outcome itself is the `warm` argument of
    /// [`CaseRunner::run`]).
    pub warm_start_from: Option<String>,
}

impl Case {
    /// Whether two cases pose the same problem (everything but the name and
    /// the warm start): the second one need not be solved again.
    pub fn same_problem(&self, other: &Case) -> bool {
        self.track == other.track
            && self.car == other.car
            && self.model == other.model
            && self.battery == other.battery
            && self.ds_m.to_bits() == other.ds_m.to_bits()
            && self.scheme == other.scheme
            && self.solver == other.solver
            && self.homotopy == other.homotopy
            && self.strategy == other.strategy
    }

    /// `"on"` or `"off"`.
    pub fn battery_name(&self) -> &'static str {
        if self.battery { "on" } else { "off" }
    }
}

/// How a solve ended.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "status", content = "reason", rename_all = "kebab-case")]
pub enum Status {
    /// Converged to the requested tolerances.
    Converged,
    /// Stopped at a point that meets only the acceptable tolerances (IPOPT's
    /// "solved to acceptable level"): reported, but no lap time is claimed.
    Acceptable,
    /// No usable solution; the reason says why (iteration limit,
    /// infeasible, evaluation error, panic ...).
    Failed(String),
}

impl Status {
    /// Whether the solve converged (only converged cases have a lap time).
    pub fn is_converged(&self) -> bool {
        matches!(self, Status::Converged)
    }

    /// `converged`, `acceptable` or `failed`.
    pub fn name(&self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::Acceptable => "acceptable",
            Status::Failed(_) => "failed",
        }
    }

    /// The failure reason, if any.
    pub fn reason(&self) -> Option<&str> {
        match self {
            Status::Failed(r) => Some(r),
            _ => None,
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Failed(r) => write!(f, "failed: {r}"),
            other => f.write_str(other.name()),
        }
    }
}

/// One homotopy stage of a solve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageOutcome {
    /// Stage name (`qss`, `pm`, `st-ce`, `st-dq`).
    pub name: String,
    /// How the stage ended.
    #[serde(flatten)]
    pub status: Status,
    /// Solver iterations of the stage.
    pub iterations: u32,
    /// Wall time of the stage \[s\].
    pub time_s: f64,
    /// Lap time of the stage's solution \[s\], if it converged.
    pub lap_time_s: Option<f64>,
    /// Of `time_s`, the solver's time in the model's callbacks \[s\]
    /// (absent for stages that are not NLP solves, and in summaries
    /// written before it was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub function_time_s: Option<f64>,
    /// Of `time_s`, the solver's time in the sparse linear algebra
    /// (symbolic analysis, factorisations, solves, residual products) \[s\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_algebra_time_s: Option<f64>,
}

/// Opaque warm-start data produced by a runner and handed back to it when an
/// ensemble member starts from this case's solution. The workbench only
/// passes it along.
pub type WarmStart = Arc<dyn Any + Send + Sync>;

/// The result of one [`Case`].
#[derive(Clone, Debug)]
pub struct CaseOutcome {
    /// How the solve ended.
    pub status: Status,
    /// Lap time `t(L)` \[s\]; `None` unless converged (the workbench clears it
    /// otherwise).
    pub lap_time_s: Option<f64>,
    /// Objective `J = t(L) + int l ds` \[s\], when a point was reached.
    pub objective: Option<f64>,
    /// Total solver iterations over all stages.
    pub iterations: u32,
    /// Wall time of the solve \[s\], file I/O excluded.
    pub solve_time_s: f64,
    /// Mesh nodes.
    pub n_nodes: usize,
    /// NLP variables.
    pub n_variables: usize,
    /// NLP constraints.
    pub n_constraints: usize,
    /// Largest constraint violation at the returned point (unscaled).
    pub max_violation: Option<f64>,
    /// Homotopy stages in the order they ran.
    pub stages: Vec<StageOutcome>,
    /// Control zig-zag measures (see [`apex_ocp::Trajectory::control_zigzag`]).
    pub zigzag: Vec<(String, f64)>,
    /// How the lap uses the car (single-track models with a solution).
    pub shape: Option<crate::shape::LapShape>,
    /// The solution, node by node.
    pub trajectory: Option<Arc<Trajectory>>,
    /// Lap times, states of charge, energies and budgets (models with an
    /// engine, converged or not).
    pub energy: Option<apex_lap::EnergyReport>,
    /// Warm-start data for cases that start from this one.
    pub warm_start: Option<WarmStart>,
    /// Remarks of the runner worth keeping in the summary (e.g. "cold start:
    /// the warm start was for another mesh").
    pub notes: Vec<String>,
    /// Lap-time sensitivities and constraint prices, when the runner was
    /// asked for them and the solve converged.
    pub sensitivities: Option<Arc<apex_lap::sensitivity::SensitivityReport>>,
}

impl CaseOutcome {
    /// An outcome with no solution: `status` is [`Status::Failed`].
    pub fn failed(reason: impl Into<String>) -> Self {
        Self {
            status: Status::Failed(reason.into()),
            lap_time_s: None,
            objective: None,
            iterations: 0,
            solve_time_s: 0.0,
            n_nodes: 0,
            n_variables: 0,
            n_constraints: 0,
            max_violation: None,
            stages: Vec::new(),
            zigzag: Vec::new(),
            shape: None,
            trajectory: None,
            energy: None,
            warm_start: None,
            notes: Vec::new(),
            sensitivities: None,
        }
    }
}

/// The solving layer, as the workbench sees it.
///
/// Implementations must be deterministic (the same case and warm start give
/// the same outcome) for an experiment to give the same lap times whatever
/// the thread count. `run` is called from the worker threads of a rayon pool
/// of `--threads` threads; a runner that parallelises internally (faer) runs
/// inside that pool. A panic in `run` is caught and recorded as a failed
/// case.
pub trait CaseRunner: Send + Sync {
    /// A short description recorded in the summary (e.g. "apex-ocp
    /// 0.1.0 + apex-nlp interior point").
    fn name(&self) -> String {
        "unnamed runner".to_string()
    }

    /// Checks a case before anything is solved: the car overrides against
    /// the real parameter struct, the solver options, the track file's
    /// contents. Return [`StudyError::invalid`] with the parameter path
    /// (`car.battery.capacity_ah`) so that the workbench can point at the
    /// manifest line it came from.
    fn validate(&self, case: &Case) -> Result<(), StudyError>;

    /// Solves a case. `warm` is the outcome of the case's reference (the
    /// baseline unless the manifest says otherwise) when the case is
    /// warm-started and the reference did not fail.
    fn run(&self, case: &Case, warm: Option<&CaseOutcome>) -> CaseOutcome;
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send_sync<T: Send + Sync + ?Sized>() {}

    #[test]
    fn contract_types_cross_threads() {
        assert_send_sync::<Case>();
        assert_send_sync::<CaseOutcome>();
        assert_send_sync::<dyn CaseRunner>();
    }

    #[test]
    fn status_serialises_with_its_reason() {
        let s = serde_json::to_string(&Status::Failed("infeasible".into())).unwrap();
        assert_eq!(s, r#"{"status":"failed","reason":"infeasible"}"#);
        let s = serde_json::to_string(&Status::Converged).unwrap();
        assert_eq!(s, r#"{"status":"converged"}"#);
    }
}
