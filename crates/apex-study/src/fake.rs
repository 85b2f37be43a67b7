//! An analytic stand-in for the solver, to test and demonstrate the
//! workbench without solving anything.
//!
//! The "lap" is a fixed ellipse (600 m by 350 m semi-axes) driven with a
//! speed profile whose scale depends on a few car parameters, so that
//! sweeps, Monte Carlo ensembles and ablations give sensible, smooth,
//! deterministic lap times:
//!
//! ```text
//! v = 38 m/s (mu / 1.05)^0.45 (P_e / 125 kW)^0.2 (1050 kg / m)^0.2
//!       (1 + b) / f_model,        T = int ds / u,  u(s) = U g(s)
//! b = 0.011 (i_dis / 100 A)^0.5 (i_chg / 50 A)^0.25 (Q / 10 Ah)^0.1  (battery on)
//! T_mesh = T (1 + c ds^2),  c = 2e-6 (Hermite-Simpson), 3e-5 (trapezoidal)
//! ```
//!
//! with `f_model` 1 for st-dq, 0.998 for st-ce and 0.97 for the point mass.
//! The trajectory has the columns of `spec/outputs.md` for the model and
//! the derived signals the figures use; its `t(L)` equals the lap time.
//! The track file is only checked to exist. Nothing here is physics: the
//! numbers exist to exercise the workbench.

use std::sync::Arc;
use std::time::{Duration, Instant};

use apex_ocp::Trajectory;
use toml::Table;

use crate::case::{Case, CaseOutcome, CaseRunner, Stage, StageOutcome, Status};
use crate::error::StudyError;
use crate::sink::SinkFactory;
use apex_lap::overrides::{apply_overrides, get_path};

/// What a [`FakeRunner`] does to a chosen case instead of solving it.
#[derive(Clone, Debug, PartialEq)]
pub enum FakeFault {
    /// Report a failure with this reason.
    Fail(String),
    /// Stop at an acceptable point (no lap time).
    Acceptable,
    /// Panic with this message.
    Panic(String),
}

/// The analytic runner (module docs).
#[derive(Clone)]
pub struct FakeRunner {
    delay: Duration,
    sinks: Option<Arc<dyn SinkFactory>>,
    faults: Vec<(String, FakeFault)>,
}

impl std::fmt::Debug for FakeRunner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FakeRunner")
            .field("delay", &self.delay)
            .field("faults", &self.faults)
            .finish()
    }
}

impl Default for FakeRunner {
    fn default() -> Self {
        Self::new()
    }
}

/// Warm-start payload of the fake: the speed scale of the solution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FakeWarmStart {
    /// Speed scale `U` [m/s].
    pub speed_scale: f64,
}

/// Solver options the fake accepts (a stand-in for apex-nlp's settings).
pub const FAKE_SOLVER_OPTIONS: [&str; 6] = [
    "tol",
    "acceptable_tol",
    "max_iter",
    "mu_init",
    "print_level",
    "max_wall_time_s",
];

const A: f64 = 600.0;
const B: f64 = 350.0;

impl FakeRunner {
    /// A fake that answers at once.
    pub fn new() -> Self {
        Self {
            delay: Duration::ZERO,
            sinks: None,
            faults: Vec::new(),
        }
    }

    /// Sleeps this long per case, to make parallel speed-up visible.
    pub fn with_delay(mut self, delay: Duration) -> Self {
        self.delay = delay;
        self
    }

    /// Logs synthetic iterations of every case to these sinks.
    pub fn with_sinks(mut self, sinks: Arc<dyn SinkFactory>) -> Self {
        self.sinks = Some(sinks);
        self
    }

    /// Makes the case called `case` misbehave.
    pub fn with_fault(mut self, case: &str, fault: FakeFault) -> Self {
        self.faults.push((case.to_string(), fault));
        self
    }

    /// The fake's default car: the spec's car (section 2), in the layout of
    /// apex-model's `Car` for the parameters the fake uses.
    pub fn default_car() -> Table {
        let text = r#"
            [chassis]
            mass_kg = 1050.0
            cog_height_m = 0.45
            cog_to_front_axle_m = 1.15
            cog_to_rear_axle_m = 1.0
            drag_factor_kgpm = 0.378
            width_m = 1.8
            [tyres.front]
            type = "Linear"
            cornering_stiffness_per_rad = 20.0
            friction_coefficient = 1.05
            [tyres.rear]
            type = "Linear"
            cornering_stiffness_per_rad = 20.0
            friction_coefficient = 1.05
            [engine]
            max_power_w = 125000.0
            [battery]
            type = "Shepherd"
            nominal_voltage_v = 200.0
            internal_resistance_ohm = 0.2
            capacity_ah = 10.0
            max_discharge_current_a = 100.0
            max_charge_current_a = 50.0
            soc_initial = 0.5
            [motor]
            type = "DqPms"
            pole_pairs = 6
            max_current_a = 250.0
            [transmission]
            efficiency = 0.85
            speed_ratio_radpm = 9.0
            [brakes]
            front_share = 0.6
        "#;
        // A constant, known-good text.
        toml::from_str(text).unwrap_or_default()
    }

    fn car(&self, case: &Case) -> Result<Table, StudyError> {
        let mut car = Self::default_car();
        apply_overrides(&mut car, &case.car, "car")?;
        Ok(car)
    }

    /// The analytic lap time of a case \[s\] (module docs), or why it has none.
    pub fn lap_time(&self, case: &Case) -> Result<f64, String> {
        let car = self.car(case).map_err(|e| e.to_string())?;
        let p = Params::of(&car);
        if p.power_w < 20e3 {
            return Err(format!(
                "infeasible: {:.0} W of engine power cannot lap (fake runner)",
                p.power_w
            ));
        }
        let mut v = 38.0
            * (p.mu / 1.05).powf(0.45)
            * (p.power_w / 125e3).powf(0.2)
            * (1050.0 / p.mass_kg).powf(0.2);
        if case.battery {
            v *= 1.0
                + 0.011
                    * (p.i_dis.min(200.0) / 100.0).powf(0.5)
                    * (p.i_chg.min(100.0) / 50.0).powf(0.25)
                    * (p.capacity_ah.min(40.0) / 10.0).powf(0.1);
        }
        v /= match case.model.name() {
            "pm" => 0.97,
            "st-ce" => 0.998,
            _ => 1.0,
        };
        let c = if case.scheme == "trapezoidal" {
            3e-5
        } else {
            2e-6
        };
        Ok(ellipse_length() / v * (1.0 + c * case.ds_m * case.ds_m))
    }
}

/// The car parameters the fake uses.
struct Params {
    mass_kg: f64,
    mu: f64,
    power_w: f64,
    i_dis: f64,
    i_chg: f64,
    capacity_ah: f64,
    soc0: f64,
    a: f64,
    b: f64,
    h: f64,
    drag: f64,
    front_share: f64,
}

impl Params {
    fn of(car: &Table) -> Self {
        let f = |path: &str, default: f64| {
            let parts: Vec<&str> = path.split('.').collect();
            get_path(car, &parts)
                .and_then(crate::manifest::number)
                .unwrap_or(default)
        };
        Self {
            mass_kg: f("chassis.mass_kg", 1050.0),
            mu: 0.5
                * (f("tyres.front.friction_coefficient", 1.05)
                    + f("tyres.rear.friction_coefficient", 1.05)),
            power_w: f("engine.max_power_w", 125e3),
            i_dis: f("battery.max_discharge_current_a", 100.0),
            i_chg: f("battery.max_charge_current_a", 50.0),
            capacity_ah: f("battery.capacity_ah", 10.0),
            soc0: f("battery.soc_initial", 0.5),
            a: f("chassis.cog_to_front_axle_m", 1.15),
            b: f("chassis.cog_to_rear_axle_m", 1.0),
            h: f("chassis.cog_height_m", 0.45),
            drag: f("chassis.drag_factor_kgpm", 0.378),
            front_share: f("brakes.front_share", 0.6),
        }
    }
}

/// Perimeter of the fake's ellipse \[m\] (dense polygon).
fn ellipse_length() -> f64 {
    arc_table().last().copied().unwrap_or(0.0)
}

const DENSE: usize = 20_000;

/// Cumulative arc length at `theta = 2 pi k / DENSE`, k = 0..=DENSE.
fn arc_table() -> Vec<f64> {
    let point = |k: usize| {
        let th = std::f64::consts::TAU * k as f64 / DENSE as f64;
        (A * th.cos(), B * th.sin())
    };
    let mut acc = vec![0.0; DENSE + 1];
    for k in 1..=DENSE {
        let (p, q) = (point(k - 1), point(k));
        acc[k] = acc[k - 1] + ((q.0 - p.0).powi(2) + (q.1 - p.1).powi(2)).sqrt();
    }
    acc
}

/// Periodic central difference of `y` with step `h`.
fn derivative(y: &[f64], h: f64) -> Vec<f64> {
    let n = y.len();
    (0..n)
        .map(|k| (y[(k + 1) % n] - y[(k + n - 1) % n]) / (2.0 * h))
        .collect()
}

impl FakeRunner {
    fn trajectory(&self, case: &Case, car: &Table, lap_time: f64) -> (Trajectory, f64) {
        let p = Params::of(car);
        let table = arc_table();
        let length = *table.last().unwrap_or(&1.0);
        let n = ((length / case.ds_m).round() as usize).max(8);
        let ds = length / n as f64;
        // theta at equal arc-length steps, by inverting the table.
        let mut theta = Vec::with_capacity(n);
        let mut j = 0;
        for k in 0..n {
            let s = k as f64 * ds;
            while j + 1 < table.len() && table[j + 1] < s {
                j += 1;
            }
            let f = if table[j + 1] > table[j] {
                (s - table[j]) / (table[j + 1] - table[j])
            } else {
                0.0
            };
            theta.push(std::f64::consts::TAU * (j as f64 + f) / DENSE as f64);
        }
        let g: Vec<f64> = theta.iter().map(|t| 1.0 - 0.3 * (2.0 * t).cos()).collect();
        // u = U g with the trapezoidal time of the lap equal to lap_time.
        let inv_sum: f64 = g.iter().map(|g| 1.0 / g).sum::<f64>() * ds;
        let scale = inv_sum / lap_time;
        let u: Vec<f64> = g.iter().map(|g| scale * g).collect();
        let mut t = vec![0.0; n];
        for k in 1..n {
            t[k] = t[k - 1] + 0.5 * ds * (1.0 / u[k - 1] + 1.0 / u[k]);
        }
        let kappa: Vec<f64> = theta
            .iter()
            .map(|th| A * B / (A * A * th.sin().powi(2) + B * B * th.cos().powi(2)).powf(1.5))
            .collect();
        let lateral: Vec<f64> = theta
            .iter()
            .map(|th| 3.5 * (2.0 * th + 0.3).sin())
            .collect();
        let dn = derivative(&lateral, ds);
        let alpha: Vec<f64> = dn.iter().map(|d| d.atan()).collect();
        let (mut x, mut y) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for k in 0..n {
            let th = theta[k];
            let (tx, ty) = (-A * th.sin(), B * th.cos());
            let norm = (tx * tx + ty * ty).sqrt();
            let (nx, ny) = (-ty / norm, tx / norm);
            x.push(A * th.cos() + lateral[k] * nx);
            y.push(B * th.sin() + lateral[k] * ny);
        }
        let du = derivative(&u, ds);
        let ax: Vec<f64> = (0..n).map(|k| u[k] * du[k]).collect();
        let ay: Vec<f64> = (0..n).map(|k| u[k] * u[k] * kappa[k]).collect();
        let m = p.mass_kg;
        let gravity = 9.81;
        let l = p.a + p.b;
        let mut cols: Vec<(&str, Vec<f64>)> = vec![
            ("s_m", (0..n).map(|k| k as f64 * ds).collect()),
            ("kappa_radpm", kappa.clone()),
            ("w_left_m", vec![6.0; n]),
            ("w_right_m", vec![6.0; n]),
            ("t_s", t),
            ("x_m", x),
            ("y_m", y),
            ("n_m", lateral),
            ("alpha_rad", alpha),
            ("u_mps", u.clone()),
        ];
        let f_x: Vec<f64> = (0..n).map(|k| m * ax[k] + p.drag * u[k] * u[k]).collect();
        let p_w: Vec<f64> = (0..n).map(|k| f_x[k] * u[k]).collect();
        let controls: Vec<String>;
        if case.model.name() == "pm" {
            cols.push(("F_x_N", f_x.clone()));
            cols.push(("a_y_mps2", ay.clone()));
            controls = vec!["F_x_N".into(), "a_y_mps2".into()];
            cols.push(("ax_mps2", ax.clone()));
            cols.push(("ay_mps2", ay.clone()));
            cols.push((
                "P_e_W",
                p_w.iter()
                    .map(|&w| (w / 0.82).clamp(0.0, p.power_w))
                    .collect(),
            ));
            cols.push(("P_w_W", p_w.clone()));
        } else {
            let v: Vec<f64> = ay.iter().map(|a| 0.005 * a).collect();
            let omega: Vec<f64> = (0..n).map(|k| u[k] * kappa[k]).collect();
            let delta: Vec<f64> = kappa.iter().map(|k| k * l + 0.002).collect();
            let (mut p_e, mut p_b, mut p_h, mut p_m, mut p_g) = (
                vec![0.0; n],
                vec![0.0; n],
                vec![0.0; n],
                vec![0.0; n],
                vec![0.0; n],
            );
            let p_b_max = 200.0 * p.i_dis;
            let p_b_min = -200.0 * p.i_chg;
            for k in 0..n {
                if p_w[k] >= 0.0 {
                    p_m[k] = p_w[k] / 0.85;
                    p_b[k] = if case.battery {
                        (0.3 * p_m[k]).min(p_b_max)
                    } else {
                        0.0
                    };
                    p_g[k] = p_m[k] - p_b[k];
                } else {
                    p_h[k] = -p_w[k] * 0.5;
                    p_m[k] = p_w[k] * 0.5 * 0.85;
                    p_b[k] = if case.battery {
                        p_m[k].max(p_b_min)
                    } else {
                        0.0
                    };
                    p_g[k] = 0.0;
                }
                p_e[k] = (p_g[k] / 0.96).min(p.power_w);
            }
            // Charge: dQ/dt = -P_b / E_0, made periodic by removing the drift.
            let q_max = p.capacity_ah * 3600.0;
            let mut q = vec![p.soc0 * q_max; n];
            for k in 1..n {
                let dt = 0.5 * ds * (1.0 / u[k - 1] + 1.0 / u[k]);
                q[k] = q[k - 1] - 0.5 * (p_b[k - 1] + p_b[k]) / 200.0 * dt;
            }
            let dt_last = 0.5 * ds * (1.0 / u[n - 1] + 1.0 / u[0]);
            let end = q[n - 1] - 0.5 * (p_b[n - 1] + p_b[0]) / 200.0 * dt_last;
            let drift = end - q[0];
            for (k, qk) in q.iter_mut().enumerate() {
                *qk -= drift * k as f64 / n as f64;
            }
            let omega_delta: Vec<f64> = derivative(&delta, ds)
                .iter()
                .zip(&u)
                .map(|(d, u)| d * u)
                .collect();
            let jerk = |pw: &[f64]| -> Vec<f64> {
                derivative(pw, ds)
                    .iter()
                    .zip(&u)
                    .map(|(d, u)| d * u / (m * u.max(1.0)))
                    .collect()
            };
            let (j_g, j_b, j_h) = (jerk(&p_g), jerk(&p_b), jerk(&p_h));
            cols.extend([
                ("v_mps", v),
                ("omega_radps", omega),
                ("delta_rad", delta),
                ("P_g_W", p_g),
                ("P_b_W", p_b.clone()),
                ("P_h_W", p_h),
                ("Q_b_C", q.clone()),
                ("omega_delta_radps", omega_delta),
                ("j_g_mps3", j_g),
                ("j_b_mps3", j_b),
                ("j_h_mps3", j_h),
            ]);
            controls = ["omega_delta_radps", "j_g_mps3", "j_b_mps3", "j_h_mps3"]
                .iter()
                .map(|s| s.to_string())
                .collect();
            let n_f: Vec<f64> = ax
                .iter()
                .map(|a| m * gravity * p.b / l - m * a * p.h / l)
                .collect();
            let n_r: Vec<f64> = ax
                .iter()
                .map(|a| m * gravity * p.a / l + m * a * p.h / l)
                .collect();
            let fx_f: Vec<f64> = f_x
                .iter()
                .map(|f| if *f < 0.0 { p.front_share * f } else { 0.0 })
                .collect();
            let fx_r: Vec<f64> = f_x
                .iter()
                .map(|f| {
                    if *f < 0.0 {
                        (1.0 - p.front_share) * f
                    } else {
                        *f
                    }
                })
                .collect();
            let fy_f: Vec<f64> = ay.iter().map(|a| m * a * p.b / l).collect();
            let fy_r: Vec<f64> = ay.iter().map(|a| m * a * p.a / l).collect();
            let ratio = |f: &[f64], nn: &[f64]| -> Vec<f64> {
                f.iter().zip(nn).map(|(f, n)| f / n).collect()
            };
            let (xf, yf, xr, yr) = (
                ratio(&fx_f, &n_f),
                ratio(&fy_f, &n_f),
                ratio(&fx_r, &n_r),
                ratio(&fy_r, &n_r),
            );
            let adherence = |x: &[f64], y: &[f64]| -> Vec<f64> {
                x.iter()
                    .zip(y)
                    .map(|(x, y)| (x * x + y * y).sqrt() / p.mu)
                    .collect()
            };
            cols.extend([
                ("ax_mps2", ax.clone()),
                ("ay_mps2", ay.clone()),
                ("P_e_W", p_e),
                ("P_m_W", p_m),
                ("P_w_W", p_w),
                ("soc", q.iter().map(|q| q / q_max).collect()),
                ("i_b_A", p_b.iter().map(|p| p / 200.0).collect()),
                ("N_f_N", n_f),
                ("N_r_N", n_r),
                ("adherence_front", adherence(&xf, &yf)),
                ("adherence_rear", adherence(&xr, &yr)),
                ("Fx_f_over_N", xf),
                ("Fy_f_over_N", yf),
                ("Fx_r_over_N", xr),
                ("Fy_r_over_N", yr),
            ]);
        }
        let dt_last = 0.5 * ds * (1.0 / u[n - 1] + 1.0 / u[0]);
        let traj_lap = cols[4].1[n - 1] + dt_last;
        let traj = Trajectory {
            length,
            lap_time: traj_lap,
            objective: traj_lap * 1.0001,
            names: cols.iter().map(|(n, _)| n.to_string()).collect(),
            columns: cols.into_iter().map(|(_, c)| c).collect(),
            controls,
            control_samples: Vec::new(),
            midpoints: Vec::new(),
        };
        (traj, scale)
    }
}

impl CaseRunner for FakeRunner {
    fn name(&self) -> String {
        "fake (analytic stand-in, apex-study::fake)".to_string()
    }

    fn validate(&self, case: &Case) -> Result<(), StudyError> {
        if !case.track.is_file() {
            return Err(StudyError::invalid(
                "track.path",
                format!("no such track file {}", case.track.display()),
            ));
        }
        for key in case.solver.keys() {
            if !FAKE_SOLVER_OPTIONS.contains(&key.as_str()) {
                return Err(StudyError::invalid(
                    format!("solver.{key}"),
                    format!(
                        "unknown solver option, expected one of: {}",
                        FAKE_SOLVER_OPTIONS.join(", ")
                    ),
                ));
            }
        }
        let car = self.car(case)?;
        for path in [
            "chassis.mass_kg",
            "engine.max_power_w",
            "tyres.front.friction_coefficient",
            "tyres.rear.friction_coefficient",
            "battery.capacity_ah",
            "battery.max_discharge_current_a",
            "battery.max_charge_current_a",
        ] {
            let parts: Vec<&str> = path.split('.').collect();
            if let Some(v) = get_path(&car, &parts).and_then(crate::manifest::number)
                && !(v.is_finite() && v > 0.0)
            {
                return Err(StudyError::invalid(
                    format!("car.{path}"),
                    format!("must be > 0, got {v}"),
                ));
            }
        }
        Ok(())
    }

    fn run(&self, case: &Case, warm: Option<&CaseOutcome>) -> CaseOutcome {
        let start = Instant::now();
        if let Some((_, fault)) = self.faults.iter().find(|(n, _)| *n == case.name) {
            match fault {
                FakeFault::Panic(msg) => panic!("{msg}"),
                FakeFault::Fail(reason) => {
                    let mut o = CaseOutcome::failed(reason.clone());
                    o.solve_time_s = start.elapsed().as_secs_f64();
                    return o;
                }
                FakeFault::Acceptable => {}
            }
        }
        let lap_time = match self.lap_time(case) {
            Ok(t) => t,
            Err(reason) => {
                let mut o = CaseOutcome::failed(reason);
                o.iterations = 500;
                o.solve_time_s = start.elapsed().as_secs_f64();
                return o;
            }
        };
        let car = self.car(case).unwrap_or_else(|_| Self::default_car());
        let (traj, scale) = self.trajectory(case, &car, lap_time);
        let warm_scale = warm
            .and_then(|w| w.warm_start.as_ref())
            .and_then(|w| w.downcast_ref::<FakeWarmStart>())
            .map(|w| w.speed_scale);
        let mut notes = Vec::new();
        // A warm start close to the solution saves iterations.
        let iterations = match warm_scale {
            Some(s) => {
                notes.push(format!("warm start from speed scale {s:.3} m/s"));
                12 + (8.0 * ((scale - s) / scale).abs().min(1.0) * 10.0) as u32
            }
            None => 40,
        };
        let n_nodes = traj.len();
        let per_node = if case.model.name() == "pm" { 6 } else { 17 };
        if let Some(factory) = &self.sinks {
            let mut sink = factory.sink(case);
            let path: Vec<[f32; 2]> = traj
                .column("x_m")
                .unwrap_or(&[])
                .iter()
                .zip(traj.column("y_m").unwrap_or(&[]))
                .map(|(&x, &y)| [x as f32, y as f32])
                .collect();
            for it in 0..iterations {
                let shrink = 0.5f64.powi(it as i32);
                let speed: Vec<(f32, f32)> = traj
                    .column("s_m")
                    .unwrap_or(&[])
                    .iter()
                    .zip(traj.column("u_mps").unwrap_or(&[]))
                    .map(|(&s, &u)| (s as f32, (u * (1.0 - 0.3 * shrink)) as f32))
                    .collect();
                let scalars = [
                    ("objective", lap_time * (1.0 + shrink)),
                    ("inf_pr", 10f64.powf(-(it as f64) / 4.0)),
                    ("inf_du", 10f64.powf(1.0 - it as f64 / 3.0)),
                    ("mu", 0.1 * shrink),
                    ("alpha_pr", if it < 3 { 0.5 } else { 1.0 }),
                    ("alpha_du", 1.0),
                ];
                sink.log_iteration(it, &scalars, &path, &speed);
            }
            sink.finish();
        }
        if !self.delay.is_zero() {
            std::thread::sleep(self.delay);
        }
        let acceptable = self
            .faults
            .iter()
            .any(|(n, f)| *n == case.name && *f == FakeFault::Acceptable);
        let status = if acceptable {
            Status::Acceptable
        } else {
            Status::Converged
        };
        let total = start.elapsed().as_secs_f64();
        let stage_count = case.homotopy.len().max(1);
        let stages = case
            .homotopy
            .iter()
            .enumerate()
            .map(|(k, stage)| {
                let last = k + 1 == stage_count;
                StageOutcome {
                    name: stage.name().to_string(),
                    status: if last {
                        status.clone()
                    } else {
                        Status::Converged
                    },
                    iterations: if *stage == Stage::Qss {
                        0
                    } else {
                        iterations / stage_count as u32
                    },
                    time_s: total / stage_count as f64,
                    lap_time_s: match stage {
                        Stage::Qss => None,
                        _ if last && acceptable => None,
                        _ => Some(lap_time * (1.0 + 0.01 * (stage_count - 1 - k) as f64)),
                    },
                    function_time_s: None,
                    linear_algebra_time_s: None,
                }
            })
            .collect();
        CaseOutcome {
            lap_time_s: (!acceptable).then_some(traj.lap_time),
            objective: Some(traj.objective),
            iterations,
            solve_time_s: total,
            n_nodes,
            n_variables: n_nodes * per_node * if case.scheme == "trapezoidal" { 1 } else { 2 },
            n_constraints: n_nodes
                * (per_node - 2)
                * if case.scheme == "trapezoidal" { 1 } else { 2 },
            max_violation: Some(1e-9),
            stages,
            zigzag: traj.control_zigzag(),
            shape: None,
            status,
            trajectory: Some(Arc::new(traj)),
            energy: None,
            warm_start: Some(Arc::new(FakeWarmStart { speed_scale: scale })),
            notes,
            sensitivities: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn case() -> Case {
        Case {
            name: "c".into(),
            track: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml"),
            car: Table::new(),
            model: crate::case::ModelChoice::parse("st-dq").unwrap(),
            battery: true,
            ds_m: 5.0,
            scheme: "hermite-simpson".into(),
            solver: Table::new(),
            homotopy: crate::case::ModelChoice::parse("st-dq")
                .unwrap()
                .default_homotopy(),
            strategy: Default::default(),
            warm_start_from: None,
        }
    }

    #[test]
    fn the_trajectory_times_the_lap_it_claims() {
        let r = FakeRunner::new();
        let o = r.run(&case(), None);
        assert!(o.status.is_converged());
        let t = o.trajectory.as_ref().unwrap();
        let lap = r.lap_time(&case()).unwrap();
        assert!(
            (t.lap_time - lap).abs() < 1e-9 * lap,
            "{} {lap}",
            t.lap_time
        );
        assert_eq!(o.lap_time_s, Some(t.lap_time));
        for col in [
            "s_m",
            "x_m",
            "u_mps",
            "P_b_W",
            "Q_b_C",
            "soc",
            "Fx_f_over_N",
            "j_h_mps3",
        ] {
            assert!(t.column(col).is_some(), "{col}");
        }
        // Periodic charge.
        let q = t.column("Q_b_C").unwrap();
        assert!((q[0] - 18000.0).abs() < 1e-9);
        assert_eq!(o.zigzag.len(), 4);
        assert!(o.zigzag.iter().all(|(_, z)| *z < 0.5), "{:?}", o.zigzag);
    }

    #[test]
    fn the_battery_and_power_help() {
        let r = FakeRunner::new();
        let on = r.lap_time(&case()).unwrap();
        let mut off = case();
        off.battery = false;
        let off = r.lap_time(&off).unwrap();
        assert!(off > on);
        let mut weak = case();
        weak.car = toml::from_str("engine.max_power_w = 10e3").unwrap();
        assert!(r.lap_time(&weak).unwrap_err().contains("infeasible"));
        assert!(r.validate(&weak).is_ok());
        let mut bad = case();
        bad.car = toml::from_str("chassis.mass_kg = -1.0").unwrap();
        let e = r.validate(&bad).unwrap_err().to_string();
        assert_eq!(e, "car.chassis.mass_kg: must be > 0, got -1");
        let mut bad = case();
        bad.solver = toml::from_str("tol2 = 1.0").unwrap();
        assert!(
            r.validate(&bad)
                .unwrap_err()
                .to_string()
                .starts_with("solver.tol2")
        );
    }

    #[test]
    fn warm_starts_save_iterations() {
        let r = FakeRunner::new();
        let cold = r.run(&case(), None);
        let mut other = case();
        other.car = toml::from_str("chassis.mass_kg = 1100.0").unwrap();
        let warm = r.run(&other, Some(&cold));
        assert!(warm.iterations < cold.iterations);
    }

    #[test]
    fn the_point_mass_has_its_own_columns() {
        let mut c = case();
        c.model = crate::case::ModelChoice::parse("pm").unwrap();
        c.battery = false;
        c.homotopy = crate::case::ModelChoice::parse("pm")
            .unwrap()
            .default_homotopy();
        let o = FakeRunner::new().run(&c, None);
        let t = o.trajectory.unwrap();
        assert!(t.column("F_x_N").is_some());
        assert!(t.column("P_b_W").is_none());
    }
}
