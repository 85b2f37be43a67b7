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

/// The vehicle model of a solve (spec section 8).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum ModelChoice {
    /// Point mass: states `(t, u, n, alpha)`, controls `F_x, a_y`.
    #[serde(rename = "pm")]
    PointMass,
    /// Single track with the constant-efficiency motor.
    #[serde(rename = "st-ce")]
    SingleTrackConstantEfficiency,
    /// Single track with the d-q PMS motor: the reference model.
    #[serde(rename = "st-dq")]
    SingleTrackDq,
}

impl ModelChoice {
    /// All models, lowest fidelity first.
    pub const ALL: [ModelChoice; 3] = [
        ModelChoice::PointMass,
        ModelChoice::SingleTrackConstantEfficiency,
        ModelChoice::SingleTrackDq,
    ];

    /// The name used in manifests and file names.
    pub fn name(self) -> &'static str {
        match self {
            ModelChoice::PointMass => "pm",
            ModelChoice::SingleTrackConstantEfficiency => "st-ce",
            ModelChoice::SingleTrackDq => "st-dq",
        }
    }

    /// Parses a manifest name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Whether the model has a battery that can be switched on (the point
    /// mass is engine-only, spec section 8).
    pub fn has_battery(self) -> bool {
        self != ModelChoice::PointMass
    }

    /// The homotopy used when a manifest gives none: the quasi-steady-state
    /// guess, the point mass, then the model itself; a single-track model
    /// is solved first with wide smoothing ([`Stage::WideSmoothing`]).
    ///
    /// The constant-efficiency model is a stage only of its own homotopy
    /// (`--model st-ce`) or of one that names it: between the point mass
    /// and the d-q model it cost more than it saved. On the 28 solves of
    /// the README's robustness table (14 circuits, battery on and off, ds
    /// = 5 m; `apex solve --track T --battery B` against the same with
    /// `--homotopy qss,pm,st-ce,st-dq-wide,st-dq`, solve by solve in turn)
    /// `qss, pm, st-dq-wide, st-dq` took 2781 iterations in all against
    /// 3384 and 51.8 s against 65.9 s, every solve converging to the same
    /// lap within 3e-4 s (25 of the 28 faster; bench-a with the battery
    /// on, Catalunya and the Nuerburgring with it off slower). Without the
    /// point mass too (`qss, st-dq-wide, st-dq`) Mugello and Monza took
    /// about as long as through st-ce. The wide stage itself, measured
    /// when the chain still went through st-ce, took those homotopies from
    /// 2927 to 1638 iterations in all with the battery on and from 2056 to
    /// 1701 off. For the constant-efficiency model's own homotopy (`apex
    /// solve --track T --model st-ce --battery B` against the same with
    /// `--homotopy qss,pm,st-ce-wide,st-ce`, solve by solve in turn, at
    /// db5c9ce) the wide stage took the 14 battery-on solves from 3008 to
    /// 1464 iterations and the battery-off ones from 1581 to 1411, every
    /// solve converging to the same lap within 4e-4 s.
    pub fn default_homotopy(self) -> Vec<Stage> {
        let mut stages = vec![Stage::Qss, Stage::Model(ModelChoice::PointMass)];
        if self != ModelChoice::PointMass {
            stages.extend([Stage::WideSmoothing(self), Stage::Model(self)]);
        }
        stages
    }
}

impl fmt::Display for ModelChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One stage of the homotopy: each stage is solved warm-started from the
/// previous one (style guide, "the homotopy driver is an executor").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Quasi-steady-state speed profile (no NLP: the initial guess).
    Qss,
    /// A full solve of one model.
    Model(ModelChoice),
    /// A single-track model with the one-way efficiencies smoothed over
    /// [`WIDE_SMOOTHING_FACTOR`] times the car's `smoothing_w` (10 kW for
    /// the reference car, spec section 3). Followed by the same model at
    /// the car's smoothing, it is solved to the full tolerance and that
    /// stage starts from its solution at the end of the barrier path
    /// (`apex_ocp::HomotopyOptions::refine_mu_init`). Names `st-ce-wide`,
    /// `st-dq-wide`. Continuation on the smoothing: the sharp 500 W kinks
    /// make the d-q stage's Newton matrices slightly indefinite where a
    /// power flow crosses zero, and the inertia correction then damps every
    /// flat direction (docs/performance.md); with wide smoothing they do
    /// not, and from that solution the 500 W problem is a few Newton steps
    /// away (Mugello at 5 kW: 41 + 10 d-q iterations against 110).
    WideSmoothing(ModelChoice),
}

/// How much wider than the car's `smoothing_w` a
/// [`Stage::WideSmoothing`] stage smooths the one-way efficiencies. On the
/// 28 solves of the README's robustness table (iterations in all, battery
/// on / off): 10 (5 kW) 1884 / 1776, 20 (10 kW) 1638 / 1701, 40 (20 kW)
/// 1646 / 1654; 20 is the narrower of the two best. With the homotopy
/// straight from the point mass (`qss, pm, st-dq-wide, st-dq`, the
/// default since the constant-efficiency stage left it): 10: 1601 / 1406,
/// 20: 1386 / 1395, 40: 1353 / 1371, 80: 1526 / 1449, every solve
/// converging; 40's 2 % fewer iterations are within the counts' chaotic
/// spread, so 20 stays.
pub const WIDE_SMOOTHING_FACTOR: f64 = 20.0;

impl Stage {
    /// The name used in manifests (`qss`, `pm`, `st-ce`, `st-dq`,
    /// `st-ce-wide`, `st-dq-wide`).
    pub fn name(self) -> &'static str {
        match self {
            Stage::Qss => "qss",
            Stage::Model(m) => m.name(),
            Stage::WideSmoothing(ModelChoice::PointMass) => "pm-wide",
            Stage::WideSmoothing(ModelChoice::SingleTrackConstantEfficiency) => "st-ce-wide",
            Stage::WideSmoothing(ModelChoice::SingleTrackDq) => "st-dq-wide",
        }
    }

    /// Parses a manifest name.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "qss" => Some(Stage::Qss),
            "st-ce-wide" => Some(Stage::WideSmoothing(
                ModelChoice::SingleTrackConstantEfficiency,
            )),
            "st-dq-wide" => Some(Stage::WideSmoothing(ModelChoice::SingleTrackDq)),
            _ => ModelChoice::from_name(name).map(Stage::Model),
        }
    }

    /// Every accepted stage name.
    pub const NAMES: [&'static str; 6] =
        ["qss", "pm", "st-ce", "st-dq", "st-ce-wide", "st-dq-wide"];
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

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
    /// [`crate::overrides::apply_overrides`] to apply them strictly.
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
    /// Warm-start data for cases that start from this one.
    pub warm_start: Option<WarmStart>,
    /// Remarks of the runner worth keeping in the summary (e.g. "cold start:
    /// the warm start was for another mesh").
    pub notes: Vec<String>,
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
            warm_start: None,
            notes: Vec::new(),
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
    fn default_homotopy_goes_from_the_point_mass_to_the_model() {
        let names: Vec<_> = ModelChoice::SingleTrackDq
            .default_homotopy()
            .iter()
            .map(|s| s.name())
            .collect();
        assert_eq!(names, ["qss", "pm", "st-dq-wide", "st-dq"]);
        assert_eq!(
            ModelChoice::SingleTrackConstantEfficiency.default_homotopy(),
            [
                Stage::Qss,
                Stage::Model(ModelChoice::PointMass),
                Stage::WideSmoothing(ModelChoice::SingleTrackConstantEfficiency),
                Stage::Model(ModelChoice::SingleTrackConstantEfficiency)
            ]
        );
        assert_eq!(
            ModelChoice::PointMass.default_homotopy(),
            [Stage::Qss, Stage::Model(ModelChoice::PointMass)]
        );
    }

    #[test]
    fn names_round_trip() {
        for name in Stage::NAMES {
            assert_eq!(Stage::from_name(name).map(Stage::name), Some(name));
        }
        assert_eq!(ModelChoice::from_name("st"), None);
    }

    #[test]
    fn status_serialises_with_its_reason() {
        let s = serde_json::to_string(&Status::Failed("infeasible".into())).unwrap();
        assert_eq!(s, r#"{"status":"failed","reason":"infeasible"}"#);
        let s = serde_json::to_string(&Status::Converged).unwrap();
        assert_eq!(s, r#"{"status":"converged"}"#);
    }
}
