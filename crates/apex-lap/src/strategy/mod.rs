//! Race energy strategy: the battery's boundary conditions, energy budgets
//! per lap and multi-lap stints.
//!
//! A [`Strategy`] turns each homotopy stage's model into a
//! [`StrategyModel`] (the battery's ends, one counter state per budget) and
//! the mesh into `laps` repetitions of the track. After the solve,
//! [`EnergyReport::of`] reads the lap times at the lap lines, the state of
//! charge at both ends, the energies per lap (the scheme's own quadrature
//! over the solution, budget or not) and every budget's use and price.

pub mod model;

use std::sync::Arc;

use apex_model::hyperdual::HyperDual;
use apex_model::{BatteryModel, Car, GeneratorModel, Powertrain, VehicleModel};
use apex_ocp::LapProblem;
use serde::{Deserialize, Serialize};

use crate::LapError;
pub use model::{ChargeEnds, Counter, PowerFn, StrategyModel};

/// The battery's charge at the end of the run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum SocEnd {
    /// Back to the start (charge-sustaining; the paper's lap).
    #[default]
    Sustain,
    /// Free inside the battery's window (qualifying: spend what helps).
    Free,
    /// This state of charge, a fraction of `Q_max`.
    Given(f64),
}

/// How a solve may use its energy (the defaults: one charge-sustaining lap
/// from the car's `soc_initial`, no budget).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Strategy {
    /// Laps solved as one problem (a stint), `>= 1`.
    pub laps: u32,
    /// State of charge at the start, a fraction of `Q_max` (`None`: the
    /// car's `battery.soc_initial`).
    pub soc_start: Option<f64>,
    /// State of charge at the end.
    pub soc_end: SocEnd,
    /// Budget of engine energy per lap `int P_e dt` \[MJ\] (divided by
    /// [`Strategy::engine_efficiency`] when given: a fuel budget).
    pub engine_energy_per_lap_mj: Option<f64>,
    /// Budget of battery energy deployed per lap, `int max(P_b, 0) dt`
    /// (DC-link side, smoothed over [`DEPLOY_SMOOTHING_SHARE`] of the car's `smoothing_w`) \[MJ\].
    pub deploy_per_lap_mj: Option<f64>,
    /// Engine thermal efficiency, to state the engine budget and energy as
    /// fuel energy (`None`: engine output energy).
    pub engine_efficiency: Option<f64>,
}

impl Default for Strategy {
    fn default() -> Self {
        Self {
            laps: 1,
            soc_start: None,
            soc_end: SocEnd::Sustain,
            engine_energy_per_lap_mj: None,
            deploy_per_lap_mj: None,
            engine_efficiency: None,
        }
    }
}

/// The budget names of the JSON and the manifests.
pub const ENGINE_BUDGET: &str = "engine-energy-per-lap";
/// See [`ENGINE_BUDGET`].
pub const DEPLOY_BUDGET: &str = "deploy-per-lap";

impl Strategy {
    /// Whether this is the default (the paper's lap, nothing added).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Checks what needs no car: laps, fractions and budgets
    /// (`prefix` names the fields, e.g. `strategy`).
    pub fn check(&self, prefix: &str) -> Result<(), LapError> {
        let field = |f: &str| format!("{prefix}.{f}");
        if self.laps < 1 {
            return Err(LapError::invalid(
                field("laps"),
                format!("a run has at least 1 lap, got {}", self.laps),
            ));
        }
        let fraction = |name: &str, v: f64| {
            if (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(LapError::invalid(
                    field(name),
                    format!("a state of charge is a fraction of Q_max in [0, 1], got {v}"),
                ))
            }
        };
        if let Some(v) = self.soc_start {
            fraction("soc_start", v)?;
        }
        if let SocEnd::Given(v) = self.soc_end {
            fraction("soc_end", v)?;
        }
        for (name, v) in [
            ("engine_energy_per_lap_mj", self.engine_energy_per_lap_mj),
            ("deploy_per_lap_mj", self.deploy_per_lap_mj),
        ] {
            if let Some(v) = v.filter(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(LapError::invalid(
                    field(name),
                    format!("a budget is a positive energy in MJ, got {v}"),
                ));
            }
        }
        if let Some(e) = self
            .engine_efficiency
            .filter(|e| !(e.is_finite() && *e > 0.0 && *e <= 1.0))
        {
            return Err(LapError::invalid(
                field("engine_efficiency"),
                format!("an efficiency is in (0, 1], got {e}"),
            ));
        }
        Ok(())
    }

    /// Checks the states of charge against `car`'s battery window.
    pub fn check_with_car(&self, car: &Car, battery: bool, prefix: &str) -> Result<(), LapError> {
        self.check(prefix)?;
        let bat = car.battery.build();
        let asks_battery = self.soc_start.is_some()
            || self.soc_end != SocEnd::Sustain
            || self.deploy_per_lap_mj.is_some();
        if asks_battery && !(battery && bat.is_enabled()) {
            return Err(LapError::invalid(
                prefix,
                "a state of charge or a deploy budget needs the battery on",
            ));
        }
        if !bat.is_enabled() {
            return Ok(());
        }
        let (lo, hi) = bat.charge_window_c();
        let cap = bat.capacity_c();
        let (lo, hi) = (lo / cap, hi / cap);
        let inside = |name: &str, v: f64| {
            if v >= lo - 1e-12 && v <= hi + 1e-12 {
                Ok(())
            } else {
                Err(LapError::invalid(
                    format!("{prefix}.{name}"),
                    format!(
                        "state of charge {v} is outside the battery's window \
                         [{lo}, {hi}] (car battery.soc_min, battery.soc_max)"
                    ),
                ))
            }
        };
        if let Some(v) = self.soc_start {
            inside("soc_start", v)?;
        }
        if let SocEnd::Given(v) = self.soc_end {
            inside("soc_end", v)?;
        }
        Ok(())
    }

    /// The single lap a stint of this strategy starts from, for `car`
    /// (laid end to end, [`apex_ocp::Samples::laid_end_to_end`]): from the
    /// stint's start, with its budgets per lap and its end, a given end's
    /// change of charge shared out equally over the laps.
    pub fn per_lap(&self, car: &Car) -> Strategy {
        let laps = f64::from(self.laps.max(1));
        let soc_end = match self.soc_end {
            SocEnd::Given(end) => {
                let bat = car.battery.build();
                let initial = bat.initial_charge_c() / bat.capacity_c();
                let start = self.soc_start.unwrap_or(initial);
                SocEnd::Given(start + (end - start) / laps)
            }
            other => other,
        };
        Strategy {
            laps: 1,
            soc_end,
            ..self.clone()
        }
    }

    /// `model` with this strategy's battery ends and budgets, for a solve
    /// of `car`. A model without the states a part of the strategy needs
    /// (the point mass has no battery, no generator) is left without it:
    /// such stages only supply the start of the next.
    pub fn apply(&self, model: Arc<dyn VehicleModel>, car: &Car) -> Arc<dyn VehicleModel> {
        if self.is_default() {
            return model;
        }
        let index = |name: &str| model.states().iter().position(|v| v.name == name);
        let bat = car.battery.build();
        let laps = f64::from(self.laps);
        let charge = index("Q_b_C").map(|state| {
            let cap = bat.capacity_c();
            let start_c = self.soc_start.map_or(bat.initial_charge_c(), |f| f * cap);
            let end_c = match self.soc_end {
                SocEnd::Sustain => None,
                SocEnd::Free => Some(bat.charge_window_c()),
                SocEnd::Given(f) => Some((f * cap, f * cap)),
            };
            ChargeEnds {
                state,
                start_c,
                end_c,
            }
        });
        let mut counters = Vec::new();
        if let (Some(limit), Some(state)) = (self.engine_energy_per_lap_mj, index("P_g_W")) {
            counters.push(Counter {
                name: "E_engine_MJ",
                state,
                power: engine_power_mw(car, self.engine_efficiency),
                limit_mj: limit * laps,
            });
        }
        if let (Some(limit), Some(state)) = (self.deploy_per_lap_mj, index("P_b_W")) {
            counters.push(Counter {
                name: "E_deploy_MJ",
                state,
                power: deploy_power_mw(car.numerics.smoothing_w * DEPLOY_SMOOTHING_SHARE),
                limit_mj: limit * laps,
            });
        }
        if charge.is_none() && counters.is_empty() {
            return model;
        }
        Arc::new(StrategyModel::new(model, charge, counters))
    }
}

/// Width of the smoothed `max(P_b, 0)` of the deploy counter as a share of
/// the car's `smoothing_w` (100 W of the spec's 500 W; it counts at most
/// half of that too much, at idle). A share, so that the wide homotopy
/// stage gets a wide counter too.
pub const DEPLOY_SMOOTHING_SHARE: f64 = 0.2;

/// The engine's power \[MW\] from the generator's `P_g` (its fuel power with
/// a thermal efficiency), with derivatives.
pub fn engine_power_mw(car: &Car, thermal_efficiency: Option<f64>) -> PowerFn {
    let pt = Powertrain::from_car(car);
    let k = 1e-6 / thermal_efficiency.unwrap_or(1.0);
    Arc::new(move |p_g| {
        let e = pt.generator.engine_power(HyperDual::<1>::variable(p_g, 0));
        [k * e.re, k * e.gradient()[0], k * e.hessian()[0][0]]
    })
}

/// The battery's discharge power \[MW\] from `P_b`: `max(P_b, 0)` smoothed
/// as `(P_b + sqrt(P_b^2 + eps^2)) / 2`, with derivatives.
pub fn deploy_power_mw(eps: f64) -> PowerFn {
    Arc::new(move |p| {
        let r = (p * p + eps * eps).sqrt();
        [
            0.5e-6 * (p + r),
            0.5e-6 * (1.0 + p / r),
            0.5e-6 * eps * eps / (r * r * r),
        ]
    })
}

/// One budget's outcome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BudgetReport {
    /// [`ENGINE_BUDGET`] or [`DEPLOY_BUDGET`].
    pub name: String,
    /// The budget per lap \[MJ\].
    pub limit_mj: f64,
    /// What the solution uses per lap (the counter at the end over the
    /// laps) \[MJ\].
    pub use_mj: f64,
    /// Seconds per lap one more MJ of budget per lap would save,
    /// `-dT/dE` (the counter's terminal-bound multiplier, unscaled; `>= 0`,
    /// zero when the budget does not bite; the objective's, which is the
    /// lap time up to the small running cost).
    pub price_s_per_mj: f64,
}

/// How a solved run used its energy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnergyReport {
    /// Time of every lap \[s\] (one for a single lap).
    pub lap_times_s: Vec<f64>,
    /// State of charge at the start and at the end (fractions of `Q_max`;
    /// `None` without a battery).
    pub soc_start: Option<f64>,
    /// See [`EnergyReport::soc_start`].
    pub soc_end: Option<f64>,
    /// Engine energy per lap `int P_e dt` \[MJ\] (fuel energy with an engine
    /// efficiency), averaged over the laps.
    pub engine_energy_mj: f64,
    /// Battery energy deployed per lap `int max(P_b, 0) dt` \[MJ\].
    pub deploy_energy_mj: Option<f64>,
    /// Battery energy recovered per lap `int max(-P_b, 0) dt` \[MJ\].
    pub recovered_energy_mj: Option<f64>,
    /// Every budget's limit, use and price.
    pub budgets: Vec<BudgetReport>,
}

/// `int f(z) dt` over the run, by the scheme's own quadrature of
/// `f(z) dt/ds` (the one that gives the lap time).
pub fn time_integral(problem: &LapProblem, x: &[f64], f: &dyn Fn(&[f64]) -> f64) -> f64 {
    let model = problem.model();
    let nz = model.states().len() + model.controls().len();
    let ny = model.states().len() + model.path_constraints().len() + 1;
    let t = model.time_index();
    let (mut z, mut y) = (vec![0.0; nz], vec![0.0; ny]);
    let mut per_point = vec![0.0; problem.n_points()];
    for (p, v) in per_point.iter_mut().enumerate() {
        let (_, road) = problem.point_location(p);
        problem.point_z(x, p, &mut z);
        model.eval(&z, &road, &mut y);
        *v = f(&z) * y[t];
    }
    (0..problem.mesh().intervals())
        .flat_map(|k| problem.interval_quadrature(k).iter())
        .map(|&(p, w)| w * per_point[p])
        .sum()
}

impl EnergyReport {
    /// The report of a solution `x` of `problem` (the last stage's) under
    /// `strategy`, for `car`; `z_upper` the solver's upper-bound multipliers.
    /// `None` for a model without an engine (the point mass).
    pub fn of(
        problem: &LapProblem,
        x: &[f64],
        z_upper: &[f64],
        trajectory: &apex_ocp::Trajectory,
        strategy: &Strategy,
        car: &Car,
    ) -> Option<Self> {
        let model = problem.model();
        let index = |name: &str| model.states().iter().position(|v| v.name == name);
        let pg = index("P_g_W")?;
        let laps = strategy.laps.max(1) as usize;
        let nz = model.states().len() + model.controls().len();
        let end = problem.end_point();
        let mut z_end = vec![0.0; nz];
        problem.point_z(x, end, &mut z_end);
        let mut z0 = vec![0.0; nz];
        problem.point_z(x, problem.node_point(0), &mut z0);

        let engine = engine_power_mw(car, strategy.engine_efficiency);
        let per_lap = 1.0 / laps as f64;
        let engine_energy_mj = per_lap * time_integral(problem, x, &|z| engine(z[pg])[0]);
        let (mut soc_start, mut soc_end, mut deploy, mut recovered) = (None, None, None, None);
        if let (Some(q), Some(pb)) = (index("Q_b_C"), index("P_b_W")) {
            let cap = car.battery.build().capacity_c();
            soc_start = Some(z0[q] / cap);
            soc_end = Some(z_end[q] / cap);
            deploy = Some(per_lap * 1e-6 * time_integral(problem, x, &|z| z[pb].max(0.0)));
            recovered = Some(per_lap * 1e-6 * time_integral(problem, x, &|z| (-z[pb]).max(0.0)));
        }

        let mut budgets = Vec::new();
        for (name, limit, state) in [
            (
                ENGINE_BUDGET,
                strategy.engine_energy_per_lap_mj,
                "E_engine_MJ",
            ),
            (DEPLOY_BUDGET, strategy.deploy_per_lap_mj, "E_deploy_MJ"),
        ] {
            let (Some(limit), Some(si)) = (limit, index(state)) else {
                continue;
            };
            let j = problem
                .point_variable(end, si)
                .expect("a counter's end value is a variable");
            // NLP variable E / scale <= limit / scale: dJ/d(limit) = -z_U / scale
            // for the run's budget, which is also d(mean lap)/d(budget per lap).
            let price = z_upper[j] / problem.variable_scale(j);
            budgets.push(BudgetReport {
                name: name.to_string(),
                limit_mj: limit,
                use_mj: z_end[si] * per_lap,
                price_s_per_mj: price,
            });
        }
        Some(Self {
            lap_times_s: lap_times(trajectory, laps),
            soc_start,
            soc_end,
            engine_energy_mj,
            deploy_energy_mj: deploy,
            recovered_energy_mj: recovered,
            budgets,
        })
    }
}

/// The time of each of `laps` equal laps of `trajectory`, from `t` at the
/// lap lines (mesh nodes: every lap has the same number of intervals).
pub fn lap_times(trajectory: &apex_ocp::Trajectory, laps: usize) -> Vec<f64> {
    let t = trajectory.column("t_s").unwrap_or(&[]);
    let n = t.len() / laps.max(1);
    let mut lines: Vec<f64> = (0..laps)
        .map(|k| t.get(k * n).copied().unwrap_or(0.0))
        .collect();
    lines.push(trajectory.lap_time);
    lines.windows(2).map(|w| w[1] - w[0]).collect()
}

/// Adds the column `lap` (1, 2, ...) to a stint's trajectory, node rows and
/// midpoint rows alike (`s_m` runs over the whole stint).
pub fn add_lap_column(trajectory: &mut apex_ocp::Trajectory, laps: u32) {
    let n = trajectory.len();
    let per_lap = (n / laps.max(1) as usize).max(1);
    let lap_of = |k: usize| (k / per_lap + 1) as f64;
    trajectory.names.push("lap".into());
    trajectory.columns.push((0..n).map(lap_of).collect());
    if !trajectory.midpoints.is_empty() {
        trajectory.midpoints.push((0..n).map(lap_of).collect());
    }
}
