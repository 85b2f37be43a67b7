//! The homotopy (continuation) driver: grow the problem from a
//! quasi-steady-state lap to the full 11-state car, one model per stage.
//!
//! Each stage collocates its model on the same mesh (and scheme, but for a
//! stage that only gives the next model a rough start: with a
//! Hermite-Simpson scheme the point mass and a car's simpler relative are
//! solved on the trapezoid, [`HomotopyOptions::rough_stage_scheme`]),
//! starts from the previous stage's solution ([`Samples`]: kinematics
//! mapped by the new model's [`guess`](apex_model::VehicleModel::guess),
//! same-named states and controls copied) and, with the multipliers of rows
//! and bounds that exist in both problems, warm-starts the interior-point
//! solver at a small barrier parameter (larger where the start had to guess
//! some of the model's variables, [`HomotopyOptions::warm_mu_init_guessed`]).
//! A stage that takes on a car's nonlinear component after its simpler
//! relative ([`Stage::after_relative`]) keeps its inertia correction's last
//! perturbation ([`HomotopyOptions::after_relative`]). Stages
//! before the last only need to reach that
//! barrier parameter ([`HomotopyOptions::intermediate_tol`]); the last is
//! solved to the full tolerance. A stage marked [`Stage::converge`] is
//! solved to the full tolerance too, and the next stage, a nearby problem
//! with the same variables, starts at the end of the barrier path
//! ([`HomotopyOptions::refine_mu_init`]): continuation on the smoothing of
//! the one-way efficiencies (spec section 3), the d-q model first with a
//! 10 kW smoothing, then with the spec's 500 W. Such a pair of stages has
//! one KKT pattern, and the second reuses the first's symbolic analysis
//! ([`apex_nlp::AnalysisCache`]: on Mugello the analysis of the
//! 60 841-row matrix costs about a sixth of the last stage). The driver owns
//! the loop the way argmin's executor does: every stage is timed, observed
//! and reported the same way, and the first stage that does not converge
//! stops the run with its status.

use crate::error::OcpError;
use crate::mesh::Mesh;
use crate::problem::{LapProblem, NamedMultipliers};
use crate::scheme::Scheme;
use crate::trajectory::Trajectory;
use crate::warm::{Samples, variable_names};
use apex_model::VehicleModel;
use apex_nlp::{AnalysisCache, Observer, Settings, Solution, Status};
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

/// Observes a homotopy: told when each stage's problem is set up, then
/// every solver iteration of that stage (the [`Observer`] methods).
pub trait HomotopyObserver: Observer {
    /// A stage begins; `problem` decodes the iterates that follow.
    fn begin_stage(&mut self, _name: &str, _problem: &LapProblem) {}
}

impl HomotopyObserver for apex_nlp::NoObserver {}

/// One stage of the homotopy.
#[derive(Clone, Debug)]
pub struct Stage {
    /// Name in reports (e.g. `"pm"`, `"st-ce"`).
    pub name: String,
    /// The model solved in this stage.
    pub model: Arc<dyn VehicleModel>,
    /// Solve this stage to the final tolerance even when stages follow,
    /// and start the next one at [`HomotopyOptions::refine_mu_init`]: for a
    /// stage whose successor is a nearby problem with the same variables
    /// (the same model with narrower smoothing, spec section 3), which then
    /// needs only the end of the barrier path. `false` for the usual
    /// climb in model fidelity.
    pub converge: bool,
    /// The stage's collocation scheme (`None`: [`HomotopyOptions::scheme`]).
    /// The scheme may change from the trapezoid to Hermite-Simpson, the
    /// multipliers carried by [`LapProblem::multipliers_from_trapezoid`]
    /// (through the earlier model on the new scheme when the models
    /// differ); a stage that copies every variable across the change
    /// starts at [`HomotopyOptions::scheme_change_mu_init`].
    pub scheme: Option<Scheme>,
    /// The stage's model takes on a component that the stage before
    /// solved with its simpler relative (the Magic Formula tyres after the
    /// linear tyres of their cornering stiffness). Its steps start where
    /// the exact Hessian is indefinite, and most of them need an inertia
    /// correction, so it solves with [`HomotopyOptions::after_relative`]
    /// and begins at [`HomotopyOptions::warm_mu_init`] on any scheme (it
    /// solves another problem than the stage before, whose scheme is
    /// [`HomotopyOptions::rough_stage_scheme`]). Ignored for the first
    /// stage of a run (a warm start's, which follows no stage).
    pub after_relative: bool,
}

impl Stage {
    /// A stage of the usual climb (`converge = false`).
    pub fn new(name: impl Into<String>, model: Arc<dyn VehicleModel>) -> Self {
        Self {
            name: name.into(),
            model,
            converge: false,
            scheme: None,
            after_relative: false,
        }
    }
}

/// The inertia correction's retry settings, which a stage may set apart
/// from the rest ([`Stage::after_relative`]): the solver's
/// [`Settings::reg_unperturbed_trial_period`],
/// [`Settings::reg_retry_last_perturbation`] and
/// [`Settings::reg_rank_one_solves`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InertiaRetry {
    /// [`Settings::reg_unperturbed_trial_period`].
    pub unperturbed_trial_period: u32,
    /// [`Settings::reg_retry_last_perturbation`].
    pub retry_last_perturbation: bool,
    /// [`Settings::reg_rank_one_solves`].
    pub rank_one_solves: u32,
}

impl InertiaRetry {
    /// Once a step needs a perturbation, never probe the unperturbed
    /// matrix again in the stage (a period longer than any stage), and
    /// retry the last perturbation before growing it: the smallest
    /// perturbation known to work, one factorisation more only when it
    /// fails. A factorisation with one negative eigenvalue too many is
    /// first corrected by a rank-one term found in three solves, nine
    /// when three find none (docs/performance.md, "The rank-one
    /// correction").
    pub const PERSISTENT: Self = Self {
        unperturbed_trial_period: u32::MAX,
        retry_last_perturbation: true,
        rank_one_solves: 3,
    };

    /// The retry settings of `settings`.
    pub fn of(settings: &Settings) -> Self {
        Self {
            unperturbed_trial_period: settings.reg_unperturbed_trial_period,
            retry_last_perturbation: settings.reg_retry_last_perturbation,
            rank_one_solves: settings.reg_rank_one_solves,
        }
    }

    fn apply(self, settings: &mut Settings) {
        settings.reg_unperturbed_trial_period = self.unperturbed_trial_period;
        settings.reg_retry_last_perturbation = self.retry_last_perturbation;
        settings.reg_rank_one_solves = self.rank_one_solves;
    }
}

/// What happened in one stage.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StageReport {
    /// Stage name.
    pub name: String,
    /// Solver status (`"converged"`, ...; `"qss"` stages report `"converged"`).
    pub status: String,
    /// Whether the stage converged (only then is `lap_time_s` set).
    pub converged: bool,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Wall time of the stage \[s\] (problem set-up and solve).
    pub time_s: f64,
    /// Lap time of the stage's solution \[s\], if it converged.
    pub lap_time_s: Option<f64>,
    /// Of the solve's wall time, the time in the model's callbacks and in
    /// the sparse linear algebra \[s\] (the solver's own timers,
    /// [`apex_nlp::Statistics::function_time`] and
    /// [`apex_nlp::Statistics::linear_algebra_time`]); `None` for a stage
    /// that is not an NLP solve.
    pub solver_split_s: Option<(f64, f64)>,
}

impl StageReport {
    /// A report for a stage that is not an NLP solve (e.g. the
    /// quasi-steady-state lap that gives the first guess).
    pub fn external(name: &str, time_s: f64, lap_time_s: Option<f64>) -> Self {
        Self {
            name: name.to_string(),
            status: "converged".into(),
            converged: lap_time_s.is_some(),
            iterations: 0,
            time_s,
            lap_time_s,
            solver_split_s: None,
        }
    }
}

/// Options of the driver.
#[derive(Clone, Debug)]
pub struct HomotopyOptions {
    /// Collocation scheme of every stage.
    pub scheme: Scheme,
    /// Solver settings of the first NLP stage (cold start).
    pub settings: Settings,
    /// Barrier parameter at which warm-started stages begin. The previous
    /// stage ends near the optimum of a nearby problem, so starting with a
    /// small `mu` keeps its complementarity instead of re-centring.
    pub warm_mu_init: f64,
    /// Barrier parameter at which a warm-started stage begins when the
    /// start lacks some of its model's states or controls (point mass to
    /// single track: sideslip, yaw rate, steering and the powers come from
    /// the model's [`guess`](apex_model::VehicleModel::guess), not from a
    /// solution). Such a start is far from the stage's optimum (on Mugello
    /// the single-track stage starts with a primal infeasibility of 5.8,
    /// the d-q stage after it with 0.2) and its first steps at
    /// `warm_mu_init` are cut to a few per cent by the
    /// fraction-to-the-boundary rule. With `1e-3` (default) instead of
    /// `1e-4` the intermediate st-ce stage took 17-39 iterations instead of
    /// 28-49 on the 14 circuits and the whole homotopy 8.9 % (battery on)
    /// and 7.4 % (off) fewer iterations, with the same laps (`1e-2`: 7.6 %,
    /// `3e-3`: 4.5 %, battery on). As the last stage (`--model st-ce`) it
    /// neither gains nor loses (1152 iterations against 1147 on five
    /// circuits). For the wide d-q stage straight after the point mass
    /// (apex-study's default homotopy) `1e-3` is as good as any: the 28
    /// solves of the README's robustness table took 1386 / 1395
    /// iterations (battery on / off) against 1476 / 1415 at `1e-2`, 1443
    /// / 1412 at `3e-3` and 1384 / 1349 at `3e-4`.
    pub warm_mu_init_guessed: f64,
    /// Carry constraint and bound multipliers between stages.
    pub carry_multipliers: bool,
    /// Convergence tolerance of every stage but the last (`None`: the
    /// settings' `tol`). An intermediate stage only supplies the next one's
    /// starting point, which begins at `warm_mu_init`; solving it past the
    /// barrier problem of that `mu` polishes a solution the next stage
    /// moves away from. `10 * warm_mu_init` (default `1e-3`) stops it about
    /// there: the barrier problem of `mu` is solved to `kappa_eps mu` with
    /// `kappa_eps = 10`, and the stage ends once the overall error is below
    /// this and the complementarity below `tol_compl_inf` (`1e-4`). On the
    /// 14 circuits this took 42 % fewer iterations than solving every
    /// stage to `1e-8` (Hermite-Simpson, battery on), with the same laps.
    /// With apex-study's default homotopy, where the point mass is the
    /// only intermediate stage, the 28 solves of the README's robustness
    /// table took 1386 / 1395 iterations (battery on / off) against 1359 /
    /// 1379 at `1e-2`, 1385 / 1393 at `3e-3` and 1388 / 1398 at `3e-4`:
    /// flat.
    pub intermediate_tol: Option<f64>,
    /// Barrier parameter at which a stage begins after a stage solved to
    /// the final tolerance ([`Stage::converge`]) with the same variables.
    /// On Mugello the d-q stage at the spec's 500 W smoothing took 10
    /// iterations from the converged solution at 5 kW started at `1e-9`
    /// (`1e-8`: 14), against 110 for the d-q stage after st-ce (a
    /// development example; docs/performance.md).
    pub refine_mu_init: f64,
    /// Barrier parameter at which a stage begins whose scheme differs from
    /// the stage before's ([`Stage::scheme`]) and which has all its
    /// variables (but for a [`Stage::after_relative`]). On Mugello at 5 m
    /// the d-q stage continued from its own trapezoidal solution took 33
    /// Hermite-Simpson iterations from `1e-9`
    /// (`1e-10`: 34, `1e-8` and `1e-7`: 38, `1e-6`: 66, `1e-4`: 120):
    /// the two schemes' optima are further apart than the two smoothings'
    /// (docs/performance.md, issue 30).
    pub scheme_change_mu_init: f64,
    /// Scheme of a stage whose successor has variables it lacks (the point
    /// mass before the single track) or is marked [`Stage::after_relative`]
    /// (the linear tyres before the Magic Formula's), when
    /// [`HomotopyOptions::scheme`] has midpoints (`None`: that scheme).
    /// Such a stage only gives its successor a start, which begins at
    /// `warm_mu_init_guessed` with some variables guessed or at
    /// `warm_mu_init` on another model, so its own midpoints buy nothing.
    /// For the point mass: the same laps, a few per cent fewer iterations
    /// over the 14 circuits with either tyre and 4.5 % less work on
    /// Mugello (docs/performance.md, "Mixed-scheme homotopies"); for the
    /// Magic Formula's relative 6.2 % less work on Mugello
    /// (docs/performance.md, "The stage after the relative").
    pub rough_stage_scheme: Option<Scheme>,
    /// Inertia correction of a stage marked [`Stage::after_relative`]
    /// (`None`: [`HomotopyOptions::settings`]' own). The default,
    /// [`InertiaRetry::PERSISTENT`], took 1.7 % fewer iterations and 4.2 %
    /// fewer factorisations over the 14 circuits with Magic Formula tyres
    /// (default scheme, battery on; -2.2 % / -3.7 % battery off,
    /// trapezoidal -2.4 % / -4.7 %), the same laps; on Mugello 126
    /// iterations instead of 147 (docs/performance.md, "The stage after
    /// the relative"); its rank-one correction took 3-9 % fewer
    /// iterations and 9-17 % fewer factorisations more (both schemes,
    /// battery on and off; Mugello 117 instead of 130, "The rank-one
    /// correction"). Only such a stage: as a global setting the retry
    /// cost the energy-budget cases iterations (docs/performance.md, "The
    /// inertia correction's retry"), so the spec's car keeps Algorithm IC.
    pub after_relative: Option<InertiaRetry>,
    /// Symbolic analyses from an earlier homotopy (its
    /// [`LapSolution::analysis`]) for the first stage to reuse if it has
    /// their KKT pattern: an ensemble's members, started from their
    /// reference case's solution on the same mesh, scheme and model, skip
    /// that analysis. Copied, not consumed, so members on other threads
    /// can share it (`None`: every stage analyses its own matrix or the
    /// stage before's).
    pub analysis: Option<Arc<AnalysisCache>>,
}

impl Default for HomotopyOptions {
    fn default() -> Self {
        Self {
            scheme: Scheme::default(),
            settings: Settings::default(),
            warm_mu_init: 1e-4,
            warm_mu_init_guessed: 1e-3,
            carry_multipliers: true,
            intermediate_tol: Some(1e-3),
            refine_mu_init: 1e-9,
            scheme_change_mu_init: 1e-9,
            rough_stage_scheme: Some(Scheme::Trapezoidal),
            after_relative: Some(InertiaRetry::PERSISTENT),
            analysis: None,
        }
    }
}

/// The final stage's problem and solution, with the reports of all stages.
pub struct LapSolution {
    /// The last stage's problem (its model, mesh and scheme).
    pub problem: LapProblem,
    /// The solver's result for it.
    pub solution: Solution,
    /// Its trajectory.
    pub trajectory: Trajectory,
    /// Reports of every stage run, in order (the failing one last).
    pub stages: Vec<StageReport>,
    /// The last stage's symbolic analysis, for another homotopy with its
    /// pattern ([`HomotopyOptions::analysis`]).
    pub analysis: AnalysisCache,
}

impl LapSolution {
    /// Whether every stage converged.
    pub fn converged(&self) -> bool {
        self.stages.iter().all(|s| s.converged)
    }

    /// The lap time, only if the solve converged.
    pub fn lap_time(&self) -> Option<f64> {
        self.converged().then_some(self.trajectory.lap_time)
    }
}

/// The scheme of stage `i` when it names none: [`HomotopyOptions::rough_stage_scheme`]
/// for a stage before one that must guess some of its variables (its model
/// has variables stage `i`'s lacks) or that follows a simpler relative
/// ([`Stage::after_relative`]), with a scheme that has midpoints, else
/// [`HomotopyOptions::scheme`].
fn stage_scheme(stages: &[Stage], i: usize, options: &HomotopyOptions) -> Scheme {
    let lacks_some = |next: &Stage| {
        let have: Vec<&str> = variable_names(stages[i].model.as_ref()).collect();
        variable_names(next.model.as_ref()).any(|n| !have.contains(&n))
    };
    match (options.rough_stage_scheme, stages.get(i + 1)) {
        (Some(rough), Some(next))
            if options.scheme.has_midpoints() && (next.after_relative || lacks_some(next)) =>
        {
            rough
        }
        _ => options.scheme,
    }
}

/// Builds the problem of one stage from `start`.
fn stage_problem(
    stage: &Stage,
    mesh: &Mesh,
    scheme: Scheme,
    start: &Samples,
) -> Result<LapProblem, OcpError> {
    let model = stage.model.clone();
    let columns = start.columns_of(model.as_ref());
    LapProblem::new(stage.model.clone(), mesh.clone(), scheme, &|s, road, z| {
        start.guess_with(model.as_ref(), &columns, s, road, z)
    })
}

/// Runs `stages` in order on `mesh`, the first starting from `start`.
///
/// `start_multipliers` warm-starts the first stage's multipliers (e.g.
/// from the nominal case of an ensemble on the same mesh and scheme).
/// `prior` holds reports of stages run before (e.g. the quasi-steady-state
/// lap), listed first in the result. `observer` sees every solver iteration
/// of every stage.
pub fn solve_homotopy(
    mesh: &Mesh,
    start: Samples,
    start_multipliers: Option<&NamedMultipliers>,
    prior: Vec<StageReport>,
    stages: &[Stage],
    options: &HomotopyOptions,
    observer: &mut dyn HomotopyObserver,
) -> Result<LapSolution, OcpError> {
    if stages.is_empty() {
        return Err(OcpError::Model("the homotopy has no solver stage".into()));
    }
    let mut reports = prior;
    let mut samples = start;
    let mut previous: Option<(LapProblem, Solution)> = None;
    // Stages on one set of variables whose models share their sparsity
    // (a wide stage and its refinement) have the same KKT pattern.
    let mut analysis = options.analysis.as_deref().cloned().unwrap_or_default();
    for (i, stage) in stages.iter().enumerate() {
        let clock = Instant::now();
        let scheme = stage
            .scheme
            .unwrap_or_else(|| stage_scheme(stages, i, options));
        let mut problem = stage_problem(stage, mesh, scheme, &samples)?;
        let guessed = !samples.has_every_variable_of(stage.model.as_ref());
        let last = i + 1 == stages.len();
        let refine = i > 0 && stages[i - 1].converge && !guessed;
        let mut settings = options.settings.clone();
        if let (false, false, Some(tol)) = (last, stage.converge, options.intermediate_tol) {
            settings.tol = settings.tol.max(tol);
        }
        // (the first stage of a run, e.g. a warm-started member's, follows
        // no stage)
        let after_relative = i > 0 && stage.after_relative;
        if let (true, Some(retry)) = (after_relative, options.after_relative) {
            retry.apply(&mut settings);
        }
        let scheme_changed = previous.as_ref().is_some_and(|(p, _)| p.scheme() != scheme);
        let warm = match (&previous, options.carry_multipliers) {
            (_, false) => None,
            (Some((prev_problem, prev_solution)), true) => {
                let m = apex_nlp::Multipliers {
                    lambda: prev_solution.lambda.clone(),
                    z_lower: prev_solution.z_lower.clone(),
                    z_upper: prev_solution.z_upper.clone(),
                };
                Some(if scheme_changed {
                    let context =
                        |e: OcpError| OcpError::Model(format!("stage {}: {e}", stage.name));
                    if problem.has_variables_of(prev_problem) {
                        problem
                            .multipliers_from_trapezoid(prev_problem, &m)
                            .map_err(context)?
                    } else {
                        // Through the previous model on this scheme.
                        let bridge = stage_problem(
                            &Stage::new(&stage.name, prev_problem.model().clone()),
                            mesh,
                            scheme,
                            &samples,
                        )?;
                        let m = bridge
                            .multipliers_from_trapezoid(prev_problem, &m)
                            .map_err(context)?;
                        problem.multipliers_from(&bridge, &m)
                    }
                } else {
                    problem.multipliers_from(prev_problem, &m)
                })
            }
            (None, true) => start_multipliers.map(|named| problem.warm_multipliers(named)),
        };
        if let Some(warm) = warm {
            settings.mu_init = if guessed {
                options.warm_mu_init_guessed
            } else if after_relative {
                options.warm_mu_init
            } else if scheme_changed {
                options.scheme_change_mu_init
            } else if refine {
                options.refine_mu_init
            } else {
                options.warm_mu_init
            };
            problem.set_warm_start(Some(warm));
            settings.warm_start_init_point = true;
        }
        observer.begin_stage(&stage.name, &problem);
        let solution = apex_nlp::solve_with_cache(&problem, &settings, observer, &mut analysis)
            .map_err(|e| OcpError::Solver(format!("stage {}: {e}", stage.name)))?;
        let trajectory = Trajectory::from_solution(&problem, &solution.x);
        let converged = solution.status.is_converged();
        reports.push(StageReport {
            name: stage.name.clone(),
            status: status_name(solution.status).into(),
            converged,
            iterations: solution.iterations,
            time_s: clock.elapsed().as_secs_f64(),
            lap_time_s: converged.then_some(trajectory.lap_time),
            solver_split_s: Some((
                solution.stats.function_time().as_secs_f64(),
                solution.stats.linear_algebra_time().as_secs_f64(),
            )),
        });
        if last || !converged {
            return Ok(LapSolution {
                problem,
                solution,
                trajectory,
                stages: reports,
                analysis,
            });
        }
        samples = Samples::from_solution(&problem, &solution.x);
        previous = Some((problem, solution));
    }
    unreachable!("the loop returns at the last stage")
}

/// The machine-readable name of a solver status.
pub fn status_name(status: Status) -> &'static str {
    match status {
        Status::Converged => "converged",
        Status::Acceptable => "acceptable",
        Status::IterationLimit => "iteration_limit",
        Status::TimeLimit => "time_limit",
        Status::LocallyInfeasible => "locally_infeasible",
        Status::RestorationFailed => "restoration_failed",
        Status::NumericalError => "numerical_error",
        Status::UserStop => "user_stop",
        Status::EvaluationError => "evaluation_error",
    }
}
