//! Lap-time sensitivities and constraint prices of a converged solve.
//!
//! Every numeric field of the car file is a parameter `p`. At the final
//! stage's primal-dual point, with its model rebuilt from the car with `p`
//! moved (so the fields of any variant come for free), the problem's data
//! are differenced at the fixed point ([`apex_ocp::Probe`]): the
//! Lagrangian's partial derivative is `dJ*/dp` (envelope theorem), and the
//! adjoint of the lap time, one solve with the KKT matrix at the solution
//! ([`apex_nlp::KktSensitivity`], on the symbolic analysis the solve kept,
//! [`LapRun::analysis`]), gives `dT*/dp` for every parameter at once. The
//! models of all the differences are evaluated in one pass over the mesh
//! points ([`Probe::evaluate_all`]). The differences are central,
//! `h = 1e-4 |p|` (one-sided of second order where `p + h` or `p - h` is
//! not a valid car); their error is checked against Richardson
//! extrapolation in the tests. The price of track width comes from the
//! bound multipliers of the lateral offset.

use std::sync::Arc;
use std::time::Instant;

use apex_model::{Car, VehicleModel};
use apex_nlp::{Adjoint, KktSensitivity};
use apex_ocp::{LapProblem, NlpData, Probe};

use crate::{LapRun, LapSpec};

/// The sensitivity of the optimum to one car parameter.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ParameterSensitivity {
    /// The car file's path of the field (`chassis.mass_kg`).
    pub path: String,
    /// Its value.
    pub value: f64,
    /// Its unit (from the field name's suffix; `-` when dimensionless or unknown).
    pub unit: String,
    /// `dT*/dp`, the lap time's derivative \[s per unit\].
    #[serde(rename = "dT_dp")]
    pub dt_dp: f64,
    /// `dJ*/dp`, the objective's (lap time plus regularisation) \[s per unit\].
    #[serde(rename = "dJ_dp")]
    pub dj_dp: f64,
    /// The lap-time change of a 1 % increase, `0.01 p dT/dp` \[s\].
    pub effect_1pct_s: f64,
}

/// The price of track width at one point of the mesh.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WidthPrice {
    /// Arc length \[m\].
    pub s_m: f64,
    /// `dT/dw_left`: lap time per metre of extra width on the left at this
    /// point of the mesh alone \[s/m\] (negative: wider is faster).
    pub left_s_per_m: f64,
    /// The same on the right.
    pub right_s_per_m: f64,
}

/// The price of a limit of the car, in its engineering unit.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LimitPrice {
    /// The car file's path of the limit.
    pub path: String,
    /// The unit the price is per (`kW`, `A`, `V`).
    pub unit: String,
    /// `dT/dp` per unit \[s per unit\] (negative: a higher limit is faster).
    pub s_per_unit: f64,
}

/// Constraint prices of a solve.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Prices {
    /// Track width, point by point (nodes and, with Hermite-Simpson, midpoints).
    pub width: Vec<WidthPrice>,
    /// Power, current and voltage limits.
    pub limits: Vec<LimitPrice>,
}

/// The sensitivities of one converged solve.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SensitivityReport {
    /// The lap time `T` \[s\].
    pub lap_time_s: f64,
    /// The objective `J` \[s\].
    pub objective_s: f64,
    /// Every numeric car parameter, by `|effect_1pct_s|`, largest first.
    pub parameters: Vec<ParameterSensitivity>,
    /// Constraint prices.
    pub prices: Prices,
    /// Wall time of the sensitivities \[s\].
    pub time_s: f64,
    /// Primal shift the KKT factorisation at the solution needed (0 at a
    /// strict local minimum).
    pub kkt_shift: f64,
    /// The speed profile's derivative in the parameters asked for
    /// ([`sensitivities_with_speed`]); empty otherwise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub speed_derivatives: Vec<SpeedDerivative>,
}

/// How the optimal speed profile moves with one parameter, `du*/dp` at the
/// mesh nodes (one solve with the KKT factorisation at the solution): the
/// first-order prediction of the profile for `p + dp` is
/// `u_mps + du_dp dp`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpeedDerivative {
    /// The car file's path of the parameter.
    pub path: String,
    /// Its value.
    pub value: f64,
    /// Arc length of each node \[m\].
    pub s_m: Vec<f64>,
    /// The solution's speed at each node \[m/s\].
    pub u_mps: Vec<f64>,
    /// `du*/dp` at each node \[m/s per unit\].
    pub du_dp: Vec<f64>,
}

impl SpeedDerivative {
    /// The first-order predicted speed at each node for the parameter at
    /// `value`.
    pub fn predicted(&self, value: f64) -> Vec<f64> {
        let dp = value - self.value;
        self.u_mps
            .iter()
            .zip(&self.du_dp)
            .map(|(u, d)| u + d * dp)
            .collect()
    }
}

/// Every numeric field of `car` with its dotted path, in the file's order
/// (finite ones: an infinite value, such as a bound switched off, has no
/// derivative).
pub fn car_parameters(car: &Car) -> Vec<(String, f64)> {
    let table = toml::Table::try_from(car).expect("a car serialises to TOML");
    crate::overrides::flatten(&table)
        .into_iter()
        .filter_map(|(path, v)| match v {
            toml::Value::Float(x) if x.is_finite() => Some((path.join("."), x)),
            _ => None,
        })
        .collect()
}

/// `car` with the field `path` set to `value`, validated.
pub fn car_with(car: &Car, path: &str, value: f64) -> Result<Car, String> {
    let table = toml::Table::try_from(car).map_err(|e| e.to_string())?;
    car_from_table(table, path, value)
}

/// The car of the TOML `table` (a car serialised) with the field `path`
/// set to `value`, validated.
fn car_from_table(mut table: toml::Table, path: &str, value: f64) -> Result<Car, String> {
    let parts = crate::overrides::split_path(path)?;
    crate::overrides::set_path(&mut table, &parts, toml::Value::Float(value))?;
    let car: Car = table
        .try_into()
        .map_err(|e: toml::de::Error| e.to_string())?;
    car.validate().map_err(|e| e.to_string())?;
    Ok(car)
}

/// The unit of a car field, from its name's suffix.
pub fn unit_of(path: &str) -> &'static str {
    const SUFFIXES: [(&str, &str); 16] = [
        ("_kgm2", "kg m^2"),
        ("_kgpm", "kg/m"),
        ("_kg", "kg"),
        ("_radpm", "rad/m"),
        ("_per_rad", "1/rad"),
        ("_per_ah", "1/Ah"),
        ("_ah", "Ah"),
        ("_ohm", "Ohm"),
        ("_wb", "Wb"),
        ("_m", "m"),
        ("_w", "W"),
        ("_a", "A"),
        ("_v", "V"),
        ("_h", "H"),
        ("_s", "s"),
        ("_n", "N"),
    ];
    SUFFIXES
        .iter()
        .find(|(s, _)| path.ends_with(s))
        .map_or("-", |&(_, u)| u)
}

/// The final stage's problem, its solution and what a parameter moves.
pub struct SensitivityContext<'a> {
    run: &'a LapRun,
    problem: &'a LapProblem,
    solution: &'a apex_nlp::Solution,
    /// The car serialised once, for its variants.
    car_table: toml::Table,
    spec: &'a LapSpec,
    kkt: KktSensitivity,
    adjoint: Adjoint,
}

/// The default difference step of a parameter of value `value`:
/// `1e-4 |value|`, `1e-6` at 0.
pub fn default_step(value: f64) -> f64 {
    if value == 0.0 {
        1e-6
    } else {
        1e-4 * value.abs()
    }
}

/// A difference formula's terms: (coefficient, evaluation).
type Terms<T> = [(f64, T)];

/// The derivative of `f` at `value` by central differences of step `h`,
/// or of second-order one-sided ones where one side is not a valid car.
fn differentiate<T>(
    value: f64,
    h: f64,
    eval: &mut dyn FnMut(f64) -> Result<T, String>,
    combine: &mut dyn FnMut(&Terms<T>) -> f64,
) -> Result<f64, String> {
    match (eval(value + h), eval(value - h)) {
        (Ok(p), Ok(m)) => Ok(combine(&[(0.5 / h, p), (-0.5 / h, m)])),
        (Err(_), Ok(m)) => {
            let (c, m2) = (eval(value)?, eval(value - 2.0 * h)?);
            Ok(combine(&[(1.5 / h, c), (-2.0 / h, m), (0.5 / h, m2)]))
        }
        (Ok(p), Err(_)) => {
            let (c, p2) = (eval(value)?, eval(value + 2.0 * h)?);
            Ok(combine(&[(-1.5 / h, c), (2.0 / h, p), (-0.5 / h, p2)]))
        }
        (Err(e), Err(_)) => Err(e),
    }
}

impl<'a> SensitivityContext<'a> {
    /// Factorises the KKT matrix at the solution of `run` and solves for
    /// the lap time's adjoint.
    pub fn new(run: &'a LapRun, spec: &'a LapSpec) -> Result<Self, String> {
        let problem = &run.lap.problem;
        let solution = &run.lap.solution;
        if !run.lap.converged() {
            return Err("sensitivities need a converged solve".into());
        }
        let kkt = match &run.analysis {
            Some(analysis) => KktSensitivity::at_solution_with(problem, solution, analysis),
            None => KktSensitivity::at_solution(problem, solution),
        };
        let mut kkt = kkt.map_err(|e| e.to_string())?;
        let grad_t = problem
            .lap_time_gradient(&solution.x)
            .map_err(|e| e.0.clone())?;
        let adjoint = kkt.adjoint(&grad_t);
        Ok(Self {
            run,
            problem,
            solution,
            car_table: toml::Table::try_from(&run.prepared.car).map_err(|e| e.to_string())?,
            spec,
            kkt,
            adjoint,
        })
    }

    /// The final stage's model for `car`, with the case's strategy.
    pub fn model(&self, car: &Car) -> Result<Arc<dyn VehicleModel>, String> {
        let built = self
            .spec
            .model
            .entry()
            .build_with_battery(car, self.spec.battery)
            .map_err(|e| e.to_string())?;
        // The case's strategy too: its counters and ends are the NLP's.
        Ok(self.spec.strategy.apply(Arc::from(built), car))
    }

    /// The probe of the solution (weights built once).
    pub fn probe(&self) -> Result<Probe<'a>, String> {
        self.problem
            .probe(self.solution, &self.adjoint)
            .map_err(|e| e.0)
    }

    /// `(dT*/dp, dJ*/dp)` of the car field `path` of value `value`, by
    /// differences of step `h` ([`default_step`]).
    pub fn parameter(
        &self,
        probe: &Probe<'_>,
        path: &str,
        value: f64,
        h: f64,
    ) -> Result<(f64, f64), String> {
        let mut eval = |v: f64| -> Result<apex_ocp::ProbeValue, String> {
            let model = self.model(&car_from_table(self.car_table.clone(), path, v)?)?;
            probe.evaluate(model.as_ref()).map_err(|e| e.0)
        };
        let mut dt = 0.0;
        let mut combine = |terms: &[(f64, apex_ocp::ProbeValue)]| -> f64 {
            dt = terms.iter().map(|(c, v)| c * v.adjoint).sum();
            terms.iter().map(|(c, v)| c * v.lagrangian).sum()
        };
        let dj = differentiate(value, h, &mut eval, &mut combine)?;
        Ok((dt, dj))
    }

    /// `(dT*/dp, dJ*/dp)` of each car field `(path, value)` of `fields`,
    /// as [`SensitivityContext::parameter`] with the [`default_step`]: the
    /// central differences' models in one pass over the points
    /// ([`Probe::evaluate_all`]); a field with a side that is not a valid
    /// car or cannot be evaluated, one by one (one-sided differences).
    pub fn parameters(
        &self,
        probe: &Probe<'_>,
        fields: &[(String, f64)],
    ) -> Result<Vec<(f64, f64)>, String> {
        let mut central = Vec::new();
        let mut models = Vec::new();
        for (i, (path, value)) in fields.iter().enumerate() {
            let h = default_step(*value);
            let side = |v: f64| -> Result<Arc<dyn VehicleModel>, String> {
                self.model(&car_from_table(self.car_table.clone(), path, v)?)
            };
            if let (Ok(plus), Ok(minus)) = (side(value + h), side(value - h)) {
                central.push((i, h));
                models.extend([plus, minus]);
            }
        }
        let refs: Vec<&dyn VehicleModel> = models.iter().map(|m| m.as_ref()).collect();
        let mut values = probe.evaluate_all(&refs).into_iter();
        let mut out = vec![None; fields.len()];
        for (i, h) in central {
            // (a side that cannot be evaluated: one-sided, below)
            if let (Some(Ok(plus)), Some(Ok(minus))) = (values.next(), values.next()) {
                let (cp, cm) = (0.5 / h, -0.5 / h);
                out[i] = Some((
                    cp * plus.adjoint + cm * minus.adjoint,
                    cp * plus.lagrangian + cm * minus.lagrangian,
                ));
            }
        }
        fields
            .iter()
            .zip(out)
            .map(|((path, value), done)| match done {
                Some(d) => Ok(d),
                None => self
                    .parameter(probe, path, *value, default_step(*value))
                    .map_err(|e| format!("{path}: {e}")),
            })
            .collect()
    }

    /// `dx*/dp` (scaled NLP variables) of the car field `path`: one solve
    /// with the factorisation at the solution.
    pub fn trajectory_derivative(&mut self, path: &str, value: f64) -> Result<Vec<f64>, String> {
        let h = default_step(value);
        let data = |v: f64| -> Result<NlpData, String> {
            let model = self.model(&car_from_table(self.car_table.clone(), path, v)?)?;
            self.problem
                .data_with(model.as_ref(), &self.solution.x, &self.solution.lambda)
                .map_err(|e| e.0)
        };
        let (plus, minus) = (data(value + h)?, data(value - h)?);
        let d = NlpData::central_difference(&plus, &minus, h);
        Ok(self.kkt.directional(&d).0)
    }

    /// `du*/dp` at the nodes of the car field `path` ([`SpeedDerivative`]).
    pub fn speed_derivative(&mut self, path: &str) -> Result<SpeedDerivative, String> {
        let run = self.run;
        let value = car_parameters(&run.prepared.car)
            .into_iter()
            .find(|(p, _)| p == path)
            .map(|(_, v)| v)
            .ok_or_else(|| format!("`{path}` is not a numeric field of the car"))?;
        let dx = self
            .trajectory_derivative(path, value)
            .map_err(|e| format!("{path}: {e}"))?;
        let problem = self.problem;
        let u = problem
            .model()
            .states()
            .iter()
            .position(|v| v.name == "u_mps")
            .ok_or("the model has no speed state u_mps")?;
        let mesh = &run.prepared.mesh;
        let mut out = SpeedDerivative {
            path: path.to_string(),
            value,
            s_m: Vec::new(),
            u_mps: Vec::new(),
            du_dp: Vec::new(),
        };
        for k in 0..mesh.intervals() {
            let Some(j) = problem.point_variable(problem.node_point(k), u) else {
                continue;
            };
            let scale = problem.variable_scale(j);
            out.s_m.push(mesh.nodes()[k]);
            out.u_mps.push(self.solution.x[j] * scale);
            out.du_dp.push(dx[j] * scale);
        }
        Ok(out)
    }

    /// The shift the factorisation needed.
    pub fn kkt_shift(&self) -> f64 {
        self.kkt.shift()
    }

    /// Whether the factorisation reused the solve's symbolic analysis.
    pub fn analysis_reused(&self) -> bool {
        self.kkt.analysis_reused()
    }
}

/// Whether the field `path` is a power, current or voltage limit, and the
/// unit of its price (`kW` for watts).
fn limit_unit(path: &str) -> Option<(&'static str, f64)> {
    let leaf = path.rsplit('.').next().unwrap_or(path);
    let is_limit = leaf.starts_with("max_") || leaf.starts_with("min_") || leaf.contains("limit");
    // The d-q motor's voltage limit is the DC link's voltage.
    if !(is_limit || leaf == "dc_link_voltage_v") {
        return None;
    }
    match unit_of(path) {
        "W" => Some(("kW", 1e3)),
        "A" => Some(("A", 1.0)),
        "V" => Some(("V", 1.0)),
        _ => None,
    }
}

/// The sensitivities of the converged solve `run` of `spec`.
pub fn sensitivities(run: &LapRun, spec: &LapSpec) -> Result<SensitivityReport, String> {
    sensitivities_with_speed(run, spec, &[])
}

/// [`sensitivities`], and the speed profile's derivative in each car field
/// of `speed_paths` (`chassis.mass_kg`; one more solve each).
pub fn sensitivities_with_speed(
    run: &LapRun,
    spec: &LapSpec,
    speed_paths: &[String],
) -> Result<SensitivityReport, String> {
    let clock = Instant::now();
    let mut ctx = SensitivityContext::new(run, spec)?;
    let probe = ctx.probe()?;
    let fields = car_parameters(&run.prepared.car);
    let derivatives = ctx.parameters(&probe, &fields)?;
    let mut parameters = Vec::new();
    for ((path, value), (dt, dj)) in fields.into_iter().zip(derivatives) {
        parameters.push(ParameterSensitivity {
            unit: unit_of(&path).to_string(),
            effect_1pct_s: 0.01 * value * dt,
            path,
            value,
            dt_dp: dt,
            dj_dp: dj,
        });
    }
    let limits = parameters
        .iter()
        .filter_map(|p| {
            let (unit, per) = limit_unit(&p.path)?;
            Some(LimitPrice {
                path: p.path.clone(),
                unit: unit.to_string(),
                s_per_unit: p.dt_dp * per,
            })
        })
        .collect();
    parameters.sort_by(|a, b| b.effect_1pct_s.abs().total_cmp(&a.effect_1pct_s.abs()));
    let width = probe
        .width_prices()
        .into_iter()
        .map(|(s, p)| WidthPrice {
            s_m: s,
            left_s_per_m: p[1],
            right_s_per_m: p[3],
        })
        .collect();
    let speed_derivatives = speed_paths
        .iter()
        .map(|path| ctx.speed_derivative(path))
        .collect::<Result<_, _>>()?;
    Ok(SensitivityReport {
        lap_time_s: run.lap.trajectory.lap_time,
        objective_s: run.lap.solution.objective,
        parameters,
        prices: Prices { width, limits },
        time_s: clock.elapsed().as_secs_f64(),
        kkt_shift: ctx.kkt_shift(),
        speed_derivatives,
    })
}

impl SensitivityReport {
    /// A ranked table of the `top` parameters whose 1 % change moves the
    /// lap most, and the limits' prices, as Markdown.
    pub fn to_markdown(&self, top: usize) -> String {
        let mut out = format!(
            "# Lap-time sensitivities\n\nLap time {:.3} s. The parameters whose 1 % increase moves the lap most \
             (first-order, from the converged solution):\n\n\
             | parameter | value | unit | dT/dp [s/unit] | effect of +1 % [s] |\n|---|---:|---|---:|---:|\n",
            self.lap_time_s
        );
        for p in self.parameters.iter().take(top) {
            out.push_str(&format!(
                "| `{}` | {} | {} | {:.4e} | {:+.4} |\n",
                p.path, p.value, p.unit, p.dt_dp, p.effect_1pct_s
            ));
        }
        out.push_str("\nPrices of the limits:\n\n| limit | price |\n|---|---:|\n");
        for l in &self.prices.limits {
            out.push_str(&format!(
                "| `{}` | {:.4e} s/{} |\n",
                l.path, l.s_per_unit, l.unit
            ));
        }
        if let Some(w) = self.prices.width.iter().min_by(|a, b| {
            (a.left_s_per_m + a.right_s_per_m).total_cmp(&(b.left_s_per_m + b.right_s_per_m))
        }) {
            out.push_str(&format!(
                "\nTrack width is worth most at s = {:.0} m ({:.4} s/m on the left, {:.4} s/m on the right, \
                 per metre of width at that mesh point alone).\n",
                w.s_m, w.left_s_per_m, w.right_s_per_m
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_are_the_finite_numeric_fields() {
        let mut car = Car::default();
        let all = car_parameters(&car);
        assert!(all.iter().any(|(p, _)| p == "numerics.slip_limit_of_peak"));
        car.numerics.slip_limit_of_peak = f64::INFINITY;
        let finite = car_parameters(&car);
        assert_eq!(finite.len() + 1, all.len());
        assert!(finite.iter().all(|(_, v)| v.is_finite()));
    }
}
