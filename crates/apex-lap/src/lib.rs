//! One lap solve of apex, knowing the physics: the layer between the
//! transcription (apex-ocp, apex-nlp) and the workbench (apex-study).
//!
//! A [`LapSpec`] names everything a solve needs: the track file, the car as
//! overrides of the spec's car, the model (by its name in the registry,
//! [`apex_model::registry`]), the battery switch, the mesh, the scheme, the
//! solver options and the homotopy's stages. [`prepare`] checks and builds it
//! (a typo fails in a second, before any solve); [`LapSolver::solve`] runs
//! the homotopy from the quasi-steady-state lap, or from another solve's
//! [`LapWarmStart`].
//!
//! A solve warm-started from another one (an ensemble member from its
//! nominal case) skips the lower-fidelity stages: it starts from the
//! reference's solution, and from its multipliers when the mesh, scheme and
//! model agree, at the wide-smoothing stage before the last when the
//! homotopy has one ([`warm_stages`]), else at the last.
//!
//! A stint (`laps > 1`) starts from its single lap ([`Strategy::per_lap`])
//! laid end to end, solution and multipliers, at its last stage near the
//! end of the barrier path ([`STINT_MU_INIT`]; with a given end at the
//! wide stage, [`STINT_WIDE_MU_INIT`]).

#![warn(missing_docs)]

pub mod overrides;
pub mod sensitivity;
pub mod strategy;

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use apex_model::registry::{ModelChoice, Stage, WIDE_SMOOTHING_FACTOR};
use apex_model::{Car, Kinematics, PointMass, VehicleModel, qss_lap};
use apex_nlp::{AnalysisCache, Settings};
use apex_ocp::homotopy::{HomotopyOptions, InertiaRetry, LapSolution, StageReport};
use apex_ocp::{HomotopyObserver, Mesh, NamedMultipliers, Samples, Scheme, solve_homotopy};

use crate::overrides::apply_overrides;
pub use crate::strategy::{EnergyReport, SocEnd, Strategy};

/// A parameter of a solve that is wrong: its path and what was expected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct LapError {
    /// The parameter path (`car.battery.capacity_ah`, `mesh.ds_m` ...).
    pub field: String,
    /// What is wrong and what was expected.
    pub message: String,
}

impl LapError {
    /// The error of `field`.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// Everything one lap solve needs, by name and value.
#[derive(Clone, Debug, PartialEq)]
pub struct LapSpec {
    /// Track file.
    pub track: PathBuf,
    /// Overrides of the spec's car, as nested TOML tables by component
    /// (`{battery = {capacity_ah = 20.0}}`), applied by
    /// [`overrides::apply_overrides`].
    pub car: toml::Table,
    /// Vehicle model.
    pub model: ModelChoice,
    /// Battery enabled (ignored by a model without one).
    pub battery: bool,
    /// Mesh step \[m\].
    pub ds_m: f64,
    /// Collocation scheme name (`FromStr` of [`Scheme`]).
    pub scheme: String,
    /// Solver options ([`Settings`] fields).
    pub solver: toml::Table,
    /// Homotopy stages, ending with [`LapSpec::model`].
    pub homotopy: Vec<Stage>,
    /// Battery ends, budgets and laps ([`Strategy::default`]: the paper's
    /// charge-sustaining lap).
    pub strategy: Strategy,
}

/// Warm-start payload of a finished solve.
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

/// A spec built and checked, ready to solve.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The car (overrides applied, validated).
    pub car: Car,
    /// The mesh on the track.
    pub mesh: Mesh,
    /// The scheme.
    pub scheme: Scheme,
    /// Solver settings.
    pub settings: Settings,
    /// Whether the homotopy starts from the quasi-steady-state lap.
    pub qss: bool,
    /// The NLP stages (their models with the strategy applied).
    pub stages: Vec<apex_ocp::Stage>,
    /// The strategy.
    pub strategy: Strategy,
}

/// The default car as a TOML table (the base that overrides apply to).
pub fn default_car_table() -> toml::Table {
    toml::Table::try_from(Car::default()).expect("the default car serialises to TOML")
}

/// The default car with `overrides` applied strictly, then validated.
pub fn car_from_overrides(overrides: &toml::Table) -> Result<Car, LapError> {
    let mut table = default_car_table();
    apply_overrides(&mut table, overrides, "car")?;
    let car: Car = table.clone().try_into().map_err(|e: toml::de::Error| {
        // a component table's error names no field: find the one at fault
        match apex_model::locate::failing_field(&table) {
            Some((field, message)) => LapError::invalid(format!("car.{field}"), message),
            None => LapError::invalid("car", e.message().trim().to_string()),
        }
    })?;
    car.validate()
        .map_err(|e| LapError::invalid("car", e.to_string()))?;
    Ok(car)
}

/// Solver settings from a `[solver]` table (unknown keys are errors), quiet
/// by default.
pub fn settings_from_table(table: &toml::Table) -> Result<Settings, LapError> {
    let mut with_default = toml::Table::new();
    with_default.insert("print_level".into(), toml::Value::Integer(0));
    for (k, v) in table {
        with_default.insert(k.clone(), v.clone());
    }
    let settings: Settings = with_default
        .try_into()
        .map_err(|e: toml::de::Error| LapError::invalid("solver", e.message().to_string()))?;
    settings
        .validate()
        .map_err(|e| LapError::invalid("solver", e.to_string()))?;
    Ok(settings)
}

/// The vehicle model of one stage, with the spec's battery choice and
/// strategy.
fn stage_model(
    model: &ModelChoice,
    battery: bool,
    car: &Car,
    strategy: &Strategy,
) -> Result<Arc<dyn VehicleModel>, LapError> {
    let built = model
        .entry()
        .build_with_battery(car, battery)
        .map_err(|e| LapError::invalid("car", e.to_string()))?;
    Ok(strategy.apply(Arc::from(built), car))
}

/// The mesh of `laps` repetitions of `track`: `round(L / ds)` equal
/// intervals per lap, so that every lap line is a node.
pub fn stint_mesh(track: &apex_track::Track, ds: f64, laps: u32) -> Result<Mesh, String> {
    let length = track.length();
    let per_lap = (length / ds).round().max(1.0);
    let road = |s: f64| {
        let p = track.at(s.rem_euclid(length));
        apex_model::RoadPoint {
            kappa: p.kappa,
            w_left: p.w_left,
            w_right: p.w_right,
        }
    };
    let mesh = Mesh::uniform(f64::from(laps) * length, length / per_lap, road)
        .map_err(|e| e.to_string())?;
    Ok(mesh.with_frames(|s| {
        let p = track.at(s.rem_euclid(length));
        apex_ocp::Frame {
            x: p.x,
            y: p.y,
            heading: p.heading,
        }
    }))
}

/// Builds and checks everything a solve of `spec` needs.
pub fn prepare(spec: &LapSpec) -> Result<Prepared, LapError> {
    let car = car_from_overrides(&spec.car)?;
    spec.strategy
        .check_with_car(&car, spec.battery, "strategy")?;
    let settings = settings_from_table(&spec.solver)?;
    let scheme: Scheme = spec
        .scheme
        .parse()
        .map_err(|e: String| LapError::invalid("mesh.scheme", e))?;
    if !(spec.ds_m.is_finite() && spec.ds_m > 0.0) {
        return Err(LapError::invalid(
            "mesh.ds_m",
            format!(
                "the mesh step must be a positive length in metres, got {}",
                spec.ds_m
            ),
        ));
    }
    let track = apex_track::load(&spec.track)
        .map_err(|e| LapError::invalid("track.path", e.to_string()))?;
    if spec.ds_m > track.length() / 8.0 {
        return Err(LapError::invalid(
            "mesh.ds_m",
            format!(
                "ds = {} m leaves fewer than 8 intervals on a {:.1} m lap",
                spec.ds_m,
                track.length()
            ),
        ));
    }
    let mesh = if spec.strategy.laps > 1 {
        stint_mesh(&track, spec.ds_m, spec.strategy.laps)
            .map_err(|e| LapError::invalid("mesh.ds_m", e))?
    } else {
        Mesh::from_track(&track, spec.ds_m)
            .map_err(|e| LapError::invalid("mesh.ds_m", e.to_string()))?
    };
    match spec.homotopy.last() {
        Some(Stage::Model(m)) if *m == spec.model => {}
        _ => {
            return Err(LapError::invalid(
                "model.homotopy",
                format!(
                    "the homotopy must end with the case's model '{}'",
                    spec.model
                ),
            ));
        }
    }
    // The model's default homotopy, given or not, gains the stages the
    // car's components ask for (the simpler relatives of nonlinear tyres).
    let homotopy = if spec.homotopy == spec.model.default_homotopy() {
        spec.model.default_homotopy_for(&car)
    } else {
        spec.homotopy.clone()
    };
    let qss = homotopy.first() == Some(&Stage::Qss);
    let mut stages: Vec<apex_ocp::Stage> = Vec::new();
    for (i, stage) in homotopy.iter().enumerate() {
        let after_relative = i > 0 && matches!(homotopy[i - 1], Stage::SimplerWide(_));
        match stage {
            Stage::Qss if i == 0 => {}
            Stage::Qss => {
                return Err(LapError::invalid(
                    "model.homotopy",
                    "'qss' can only be the first stage (it is the initial guess)",
                ));
            }
            Stage::Model(m) => stages.push(apex_ocp::Stage::new(
                m.name(),
                stage_model(m, spec.battery, &car, &spec.strategy)?,
            )),
            Stage::WideSmoothing(m) => {
                let mut wide = car.clone();
                wide.numerics.smoothing_w *= WIDE_SMOOTHING_FACTOR;
                // Solved to the end only where the same model at the car's
                // smoothing follows, the problem it is refined into.
                let refined = homotopy.get(i + 1) == Some(&Stage::Model(m.clone()));
                stages.push(apex_ocp::Stage {
                    converge: refined,
                    ..apex_ocp::Stage::new(
                        stage.name(),
                        stage_model(m, spec.battery, &wide, &spec.strategy)?,
                    )
                });
            }
            Stage::SimplerWide(m) => {
                // The relative as the model sees the car (a motor the model
                // imposes is not replaced by the relative of the car's own).
                let seen = m.entry().car_for(&car, Some(spec.battery));
                let mut simple = seen.simpler_relative().unwrap_or(seen);
                simple.numerics.smoothing_w *= WIDE_SMOOTHING_FACTOR;
                stages.push(apex_ocp::Stage::new(
                    stage.name(),
                    stage_model(m, spec.battery, &simple, &spec.strategy)?,
                ));
            }
        }
        if let Some(last) = stages.last_mut() {
            last.after_relative = after_relative;
        }
    }
    Ok(Prepared {
        car,
        mesh,
        scheme,
        settings,
        qss,
        stages,
        strategy: spec.strategy.clone(),
    })
}

/// The stages a warm-started solve runs from its reference's solution: the
/// last one, and the wide-smoothing stage before it if the homotopy has one
/// (the only stages [`prepare`] marks `converge`). A nearby problem's optimum
/// is no shortcut to the sharp problem's: started at the warm `mu` the last
/// stage retraces most of its barrier path (docs/performance.md, "warm
/// starts").
pub fn warm_stages(stages: &[apex_ocp::Stage]) -> &[apex_ocp::Stage] {
    let n = stages.len();
    let from = if n >= 2 && stages[n - 2].converge {
        n - 2
    } else {
        n - 1
    };
    &stages[from..]
}

/// The inertia retry of a stage after its car's simpler relative
/// ([`apex_ocp::Stage::after_relative`]): apex-ocp's default, unless the
/// case's `[solver]` sets the retry settings, which then hold in every stage.
fn after_relative_retry(settings: &Settings) -> Option<InertiaRetry> {
    let defaults = HomotopyOptions::default();
    let own = InertiaRetry::of(settings) != InertiaRetry::of(&defaults.settings);
    defaults.after_relative.filter(|_| !own)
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

/// A finished homotopy with what was built for it.
pub struct LapRun {
    /// What was solved.
    pub prepared: Prepared,
    /// The homotopy's result (stages, final problem and solution, trajectory).
    pub lap: LapSolution,
    /// Wall time of the solve \[s\].
    pub solve_time_s: f64,
    /// What the solve started from (`warm start from ...`).
    pub notes: Vec<String>,
    /// Mesh, scheme and final model: the signature of [`LapWarmStart`].
    pub signature: (usize, Scheme, String),
    /// The symbolic analysis of the final stage's KKT matrix (`None` if
    /// the solve kept none), which the sensitivities reuse.
    pub analysis: Option<Arc<AnalysisCache>>,
}

impl LapRun {
    /// Lap times, states of charge, energies per lap and every budget's
    /// use and price (its multiplier, `-dT/dE`), for models with an engine.
    pub fn energy(&self) -> Option<EnergyReport> {
        let lap = &self.lap;
        EnergyReport::of(
            &lap.problem,
            &lap.solution.x,
            &lap.solution.z_upper,
            &lap.trajectory,
            &self.prepared.strategy,
            &self.prepared.car,
        )
    }

    /// The warm start other solves can take from this one (converged only).
    pub fn warm_start(&self) -> Option<LapWarmStart> {
        let lap = &self.lap;
        lap.solution.status.is_converged().then(|| LapWarmStart {
            samples: Samples::from_solution(&lap.problem, &lap.solution.x),
            multipliers: lap.problem.named_multipliers(&apex_nlp::Multipliers {
                lambda: lap.solution.lambda.clone(),
                z_lower: lap.solution.z_lower.clone(),
                z_upper: lap.solution.z_upper.clone(),
            }),
            signature: self.signature.clone(),
        })
    }
}

/// Barrier parameter at which a stint starts at its last stage from its
/// single lap laid end to end, with the lap's multipliers: the end of the
/// barrier path, as a refinement starts
/// ([`HomotopyOptions::refine_mu_init`]). On Mugello at 5 m (3 laps from
/// SoC 0.9, free end) the stint took 27 iterations at `1e-9`, 28 at
/// `1e-8`, 35 at `1e-7`, 113 at `1e-6` and 244 at `1e-4`
/// (docs/performance.md, "Stints and energy budgets").
pub const STINT_MU_INIT: f64 = 1e-9;

/// Barrier parameter at which a stint with a given end starts at the
/// wide-smoothing stage (then the last) from its single lap laid end to
/// end: on Mugello at 5 m (3 laps from SoC 0.9 to 0.75) 34 + 15 iterations
/// at `1e-6` against 37 + 15 at `1e-4`; the last stage alone at `1e-9`
/// took 49, and 106 to SoC 0.6.
pub const STINT_WIDE_MU_INIT: f64 = 1e-6;

/// Where a stint starts: its single lap's solution and multipliers laid
/// end to end, the single lap's stage reports, and the stages to run.
struct StintStart {
    samples: Samples,
    multipliers: NamedMultipliers,
    prior: Vec<StageReport>,
    stages: Vec<apex_ocp::Stage>,
    mu_init: f64,
}

/// Solves laps, keeping the symbolic analysis of the last one's final stage
/// for the warm-started solves after it.
#[derive(Clone, Default)]
pub struct LapSolver {
    /// The last finished solve's symbolic analysis of its final stage,
    /// handed to warm-started solves (ensemble members), whose stages (the
    /// model, with its wide-smoothing stage first) have that KKT pattern
    /// when mesh, scheme and model agree (the solver checks): one analysis
    /// fewer per member, the same iterates.
    analysis: Arc<Mutex<Option<Arc<AnalysisCache>>>>,
}

impl std::fmt::Debug for LapSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LapSolver").finish_non_exhaustive()
    }
}

impl LapSolver {
    /// A solver with no kept analysis.
    pub fn new() -> Self {
        Self::default()
    }

    /// The start of a stint (`laps > 1`): its single lap ([`Strategy::per_lap`])
    /// solved and laid end to end, with its multipliers
    /// ([`Samples::laid_end_to_end`],
    /// [`apex_ocp::LapProblem::named_multipliers_repeated`]).
    fn stint_start(&self, spec: &LapSpec, prep: &Prepared) -> Result<StintStart, String> {
        let single = LapSpec {
            strategy: prep.strategy.per_lap(&prep.car),
            ..spec.clone()
        };
        let lap = self.solve(&single, None, None, &mut |_| None)?.lap;
        if !lap.converged() {
            return Err(format!(
                "the single lap that starts the stint did not converge ({})",
                apex_ocp::homotopy::status_name(lap.solution.status)
            ));
        }
        let laps = prep.strategy.laps as usize;
        let solution = &lap.solution;
        let multipliers = lap.problem.named_multipliers_repeated(
            &apex_nlp::Multipliers {
                lambda: solution.lambda.clone(),
                z_lower: solution.z_lower.clone(),
                z_upper: solution.z_upper.clone(),
            },
            laps,
        );
        let samples = Samples::from_solution(&lap.problem, &solution.x).laid_end_to_end(laps);
        let prior = lap
            .stages
            .into_iter()
            .map(|r| StageReport {
                name: format!("lap:{}", r.name),
                ..r
            })
            .collect();
        // A given end's equal shares are not the stint's split of the
        // charge (the laps at a higher charge deploy more): the charge moves
        // between the laps along the wide stage. A free end or a sustained
        // charge gives laps that are nearly the stint's already.
        let (stages, mu_init) = if matches!(prep.strategy.soc_end, SocEnd::Given(_)) {
            (warm_stages(&prep.stages).to_vec(), STINT_WIDE_MU_INIT)
        } else {
            let last = prep.stages.len() - 1;
            (prep.stages[last..].to_vec(), STINT_MU_INIT)
        };
        Ok(StintStart {
            samples,
            multipliers,
            prior,
            stages,
            mu_init,
        })
    }

    /// Solves `spec`, from `warm` when given (`warm_from` names it in the
    /// notes); `observer` builds the homotopy's observer for the prepared mesh.
    pub fn solve(
        &self,
        spec: &LapSpec,
        warm: Option<&LapWarmStart>,
        warm_from: Option<&str>,
        observer: &mut dyn FnMut(&Mesh) -> Option<Box<dyn HomotopyObserver>>,
    ) -> Result<LapRun, String> {
        let prep = prepare(spec).map_err(|e| e.to_string())?;
        let clock = Instant::now();
        let final_model = prep
            .stages
            .last()
            .expect("prepare checks the last stage")
            .model
            .name()
            .to_string();
        let signature = (prep.mesh.intervals(), prep.scheme, final_model);
        let mut notes = Vec::new();
        let stint = (warm.is_none() && prep.strategy.laps > 1)
            .then(|| self.stint_start(spec, &prep))
            .transpose()?;
        let stint_mu = stint.as_ref().map(|st| st.mu_init);
        let (start, multipliers, prior, stages) = match (warm, &stint) {
            (Some(w), _) => {
                let carry = w.signature == signature;
                notes.push(format!(
                    "warm start from {}{}",
                    warm_from.unwrap_or("the reference case"),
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
            (None, Some(st)) => {
                notes.push(
                    "stint started from its single lap laid end to end (solution and multipliers)"
                        .into(),
                );
                let (samples, prior) = (st.samples.clone(), st.prior.clone());
                (samples, Some(&st.multipliers), prior, st.stages.clone())
            }
            (None, None) if prep.qss => {
                let (samples, report) = qss_start(&prep)?;
                (samples, None, vec![report], prep.stages.clone())
            }
            (None, None) => (
                constant_speed_start(&prep.mesh),
                None,
                Vec::new(),
                prep.stages.clone(),
            ),
        };
        let defaults = HomotopyOptions::default();
        let options = HomotopyOptions {
            scheme: prep.scheme,
            settings: prep.settings.clone(),
            analysis: warm.and_then(|_| self.analysis.lock().ok()?.clone()),
            warm_mu_init: stint_mu.unwrap_or(defaults.warm_mu_init),
            after_relative: after_relative_retry(&prep.settings),
            ..defaults
        };
        let mut custom = observer(&prep.mesh);
        let mut no_observer = apex_nlp::NoObserver;
        let obs: &mut dyn HomotopyObserver = match custom.as_mut() {
            Some(o) => o.as_mut(),
            None => &mut no_observer,
        };
        let lap = solve_homotopy(
            &prep.mesh,
            start,
            multipliers,
            prior,
            &stages,
            &options,
            obs,
        );
        drop(custom);
        let mut lap = lap.map_err(|e| e.to_string())?;
        if prep.strategy.laps > 1 {
            strategy::add_lap_column(&mut lap.trajectory, prep.strategy.laps);
        }
        // (an empty cache, e.g. of faer's backend, leaves the kept one)
        let analysis =
            (!lap.analysis.is_empty()).then(|| Arc::new(std::mem::take(&mut lap.analysis)));
        if let (Some(analysis), Ok(mut kept)) = (&analysis, self.analysis.lock()) {
            *kept = Some(analysis.clone());
        }
        Ok(LapRun {
            prepared: prep,
            lap,
            solve_time_s: clock.elapsed().as_secs_f64(),
            notes,
            signature,
            analysis,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_case_that_sets_the_retry_keeps_it_after_the_relative() {
        let mut settings = Settings::default();
        assert_eq!(
            after_relative_retry(&settings),
            Some(InertiaRetry::PERSISTENT)
        );
        settings.reg_retry_last_perturbation = true;
        assert_eq!(after_relative_retry(&settings), None);
        settings = Settings::default();
        settings.reg_unperturbed_trial_period = 3;
        assert_eq!(after_relative_retry(&settings), None);
    }

    fn spec(model: &str, homotopy: Vec<Stage>) -> LapSpec {
        LapSpec {
            track: concat!(env!("CARGO_MANIFEST_DIR"), "/../../tracks/oval.toml").into(),
            car: toml::Table::new(),
            model: ModelChoice::parse(model).unwrap(),
            battery: true,
            ds_m: 10.0,
            scheme: "hermite-simpson".into(),
            solver: toml::Table::new(),
            homotopy,
            strategy: Strategy::default(),
        }
    }

    fn warm_names(spec: &LapSpec) -> Vec<String> {
        let prep = prepare(spec).expect("a valid spec");
        warm_stages(&prep.stages)
            .iter()
            .map(|s| s.name.clone())
            .collect()
    }

    #[test]
    fn warm_starts_begin_at_the_wide_stage_before_the_last() {
        let m = |n: &str| ModelChoice::parse(n).unwrap();
        let default = |n: &str| warm_names(&spec(n, m(n).default_homotopy()));
        assert_eq!(default("st-dq"), ["st-dq-wide", "st-dq"]);
        assert_eq!(default("st-ce"), ["st-ce-wide", "st-ce"]);
        assert_eq!(default("pm"), ["pm"]);
        // A wide stage of another model is not refined into the last one.
        let other_wide = vec![
            Stage::Qss,
            Stage::Model(m("pm")),
            Stage::WideSmoothing(m("st-ce")),
            Stage::Model(m("st-dq")),
        ];
        assert_eq!(warm_names(&spec("st-dq", other_wide)), ["st-dq"]);
        assert_eq!(
            warm_names(&spec("st-dq", vec![Stage::Model(m("st-dq"))])),
            ["st-dq"]
        );
    }

    #[test]
    fn bad_specs_name_the_field() {
        let mut s = spec(
            "st-dq",
            ModelChoice::parse("st-dq").unwrap().default_homotopy(),
        );
        s.ds_m = -1.0;
        assert_eq!(prepare(&s).unwrap_err().field, "mesh.ds_m");
        let mut s = spec(
            "st-dq",
            vec![Stage::Model(ModelChoice::parse("pm").unwrap())],
        );
        s.battery = false;
        assert_eq!(prepare(&s).unwrap_err().field, "model.homotopy");
    }
}
