//! The single-track car with load transfer (spec sections 5-7): ST-CE and
//! ST-DQ, each with the battery enabled or disabled.
//!
//! States `t_s, Q_b_C, u_mps, v_mps, omega_radps, n_m, alpha_rad, P_g_W,
//! P_b_W, P_h_W, delta_rad` (spec order) and controls `omega_delta_radps,
//! j_g_mps3, j_b_mps3, j_h_mps3`; with the battery disabled `Q_b_C`,
//! `P_b_W` and `j_b_mps3` are removed (spec [R16], last note).
//!
//! Path constraints, all dimensionless and of order one:
//! - front / rear adherence (friction ellipse, spec section 5), written
//!   `(F^2 + S^2) / (mu N_0)^2 - (N / N_0)^2 <= 0` with the static axle load
//!   `N_0`: polynomial in the forces, so it stays finite at every iterate
//!   (a ratio form would divide by `N`); a load-sensitive tyre puts its
//!   grip load `N mu(N) / mu` for `N` ([`TyreModel::grip_load`]);
//! - battery current `-i_chg / i_dis <= i_b / i_dis <= 1` (battery on, [R10]);
//! - motor current `-1 <= i_q / i_q,max <= 1` and voltage
//!   `(v_d^2 + v_q^2) / (v_dc^2 / 3) <= 1` (d-q motor).
//!
//! Simple bounds: the spec's (`u >= 1`, `|omega_delta| <= 1`, `|j| <= 50`,
//! `0 <= P_g <= eta_g P_e,max`, `P_h <= 0`, `Q_lo <= Q_b <= Q_hi`), the
//! protective `|P_b| <= 35 kW` of [R16] (the current limit allows about
//! 17 kW, so it is inactive at a solution; it keeps the battery current
//! real at every iterate) and the generous ones of [`crate::bounds`].

mod derivatives;
mod guess;
pub mod layout;
pub mod physics;

use crate::ad::LocalMap;
use crate::bounds::*;
use crate::components::{
    BatteryModel, GeneratorModel, MAX_MOTOR_LIMITS, MAX_MOTOR_SIGNALS, MotorModel,
    TransmissionModel, TyreModel,
};
use crate::error::ModelError;
use crate::kinematics::{heading_per_metre, lateral_rate, time_per_metre};
use crate::params::Car;
use crate::scalar::Scalar;
use crate::vehicle::{Kinematics, PathConstraint, RoadPoint, Variable, VehicleModel};

pub use layout::Layout;
pub use physics::{Body, Drive, Physics};

/// The single-track vehicle model (implements [`VehicleModel`]).
#[derive(Clone, Debug)]
pub struct SingleTrack {
    name: String,
    phys: Physics,
    layout: Layout,
    states: Vec<Variable>,
    controls: Vec<Variable>,
    constraints: Vec<PathConstraint>,
    derived_names: Vec<&'static str>,
    /// How many of the motor's signals are derived columns.
    n_motor_signals: usize,
    /// `(u, v, n, alpha)`: the kinematics block.
    kin_map: LocalMap<4>,
    /// `(eta_r P_g + P_b, u)`: the powertrain block.
    pt_map: LocalMap<2>,
    /// `(Q_b, P_b)`: the battery block (battery on).
    battery_map: Option<LocalMap<2>>,
}

fn var(name: &'static str, lower: f64, upper: f64, scale: f64, periodic: bool) -> Variable {
    Variable {
        name,
        lower,
        upper,
        scale,
        periodic,
    }
}

impl SingleTrack {
    /// The single-track model of `car` (validated here); motor and battery
    /// variants come from the car.
    pub fn new(car: &Car) -> Result<Self, ModelError> {
        car.validate()?;
        let phys = Physics::from_car(car);
        let battery = phys.pt.battery.is_enabled();
        let motor_limits = phys.pt.motor.limits();
        let motor_signals = phys.pt.motor.signal_names();
        if motor_limits.len() > MAX_MOTOR_LIMITS || motor_signals.len() > MAX_MOTOR_SIGNALS {
            return Err(ModelError::invalid(
                "motor",
                motor_limits.len() as f64,
                format!(
                    "a motor may add at most {MAX_MOTOR_LIMITS} limits and \
                     {MAX_MOTOR_SIGNALS} signals"
                ),
            ));
        }
        let slip_limits = phys.slip_limits;
        let layout = Layout::new(
            battery,
            motor_limits.len(),
            slip_limits.map(|limit| limit.is_some()),
        );
        let inf = f64::INFINITY;

        let mut states = vec![var("t_s", -inf, inf, 100.0, false)];
        if battery {
            let (lo, hi) = phys.pt.battery.charge_window_c();
            states.push(var("Q_b_C", lo, hi, 1e4, true));
        }
        states.extend([
            var("u_mps", MIN_SPEED_MPS, MAX_SPEED_MPS, 50.0, true),
            var(
                "v_mps",
                -MAX_LATERAL_SPEED_MPS,
                MAX_LATERAL_SPEED_MPS,
                1.0,
                true,
            ),
            var(
                "omega_radps",
                -MAX_YAW_RATE_RADPS,
                MAX_YAW_RATE_RADPS,
                1.0,
                true,
            ),
            var("n_m", -inf, inf, 5.0, true),
            var("alpha_rad", -MAX_HEADING_RAD, MAX_HEADING_RAD, 0.2, true),
            var("P_g_W", 0.0, phys.pt.max_generator_power_w(), 1e5, true),
        ]);
        if battery {
            let pb = phys.pt.battery.power_bound_w();
            states.push(var("P_b_W", -pb, pb, 2e4, true));
        }
        states.extend([
            var("P_h_W", -inf, 0.0, 1e5, true),
            var("delta_rad", -MAX_STEER_RAD, MAX_STEER_RAD, 0.05, true),
        ]);
        let jerk = |name| var(name, -MAX_JERK_MPS3, MAX_JERK_MPS3, 10.0, true);
        let mut controls = vec![
            var(
                "omega_delta_radps",
                -MAX_STEER_RATE_RADPS,
                MAX_STEER_RATE_RADPS,
                0.5,
                true,
            ),
            jerk("j_g_mps3"),
        ];
        if battery {
            controls.push(jerk("j_b_mps3"));
        }
        controls.push(jerk("j_h_mps3"));

        let pc = |name, lower, upper| PathConstraint {
            name,
            lower,
            upper,
            scale: 1.0,
        };
        let mut constraints = vec![
            pc(
                "front adherence (F_f^2+S_f^2)/(mu_f N_f0)^2 - (N_f/N_f0)^2",
                -inf,
                0.0,
            ),
            pc(
                "rear adherence (F_r^2+S_r^2)/(mu_r N_r0)^2 - (N_r/N_r0)^2",
                -inf,
                0.0,
            ),
        ];
        if battery {
            let (chg, dis) = phys.pt.battery.current_limits_a();
            constraints.push(pc("battery current i_b / i_b,dis", -chg / dis, 1.0));
        }
        constraints.extend(motor_limits);
        if slip_limits[0].is_some() {
            constraints.push(pc("front slip / peak slip", -1.0, 1.0));
        }
        if slip_limits[1].is_some() {
            constraints.push(pc("rear slip / peak slip", -1.0, 1.0));
        }

        let mut derived_names = vec!["ax_mps2", "ay_mps2", "i_b_A"];
        let motor_signals_len = motor_signals.len();
        derived_names.extend(motor_signals);
        derived_names.extend([
            "N_f_N",
            "N_r_N",
            "F_f_N",
            "F_r_N",
            "S_f_N",
            "S_r_N",
            "adherence_front",
            "adherence_rear",
            "P_e_W",
            "P_i_W",
            "P_m_W",
            "P_w_W",
            "soc",
            "t_prime_spm",
        ]);
        if !battery {
            derived_names.extend(["Q_b_C", "P_b_W", "j_b_mps3"]);
        }

        let l = &layout;
        let kin_map = LocalMap::select([l.u, l.v, l.n, l.al]);
        let eta_r = phys.pt.rectifier.efficiency;
        let pt_map = LocalMap::select([l.pg, l.u]);
        let pt_map = match l.pb {
            Some(pb) => pt_map.with_combination(0, &[(l.pg, eta_r), (pb, 1.0)]),
            None => pt_map.with_combination(0, &[(l.pg, eta_r)]),
        };
        let battery_map = l.q.zip(l.pb).map(|(q, pb)| LocalMap::select([q, pb]));

        let motor = match crate::open::variant_name(&car.motor).as_str() {
            "DqPms" => "st-dq".to_string(),
            "ConstantEfficiency" => "st-ce".to_string(),
            other => format!("st, {other} motor"),
        };
        let name = format!("{motor} (battery {})", if battery { "on" } else { "off" });
        Ok(Self {
            name,
            phys,
            layout,
            states,
            controls,
            constraints,
            derived_names,
            n_motor_signals: motor_signals_len,
            kin_map,
            pt_map,
            battery_map,
        })
    }

    /// Where each variable and output sits.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The parameters as evaluated.
    pub fn physics(&self) -> &Physics {
        &self.phys
    }

    /// The outputs `y = [dx/ds; c; l]` at `z`, in any scalar: the one
    /// definition of the model, from which every derivative path starts.
    pub fn outputs<S: Scalar>(&self, z: &[S], kappa: f64, y: &mut [S]) {
        let l = &self.layout;
        let p = &self.phys;
        let (u, v, om, n, al) = (z[l.u], z[l.v], z[l.om], z[l.n], z[l.al]);
        let pb = l.pb.map_or(S::zero(), |i| z[i]);
        let jb = l.jb.map_or(S::zero(), |i| z[i]);
        let tp = time_per_metre(u, v, n, al, kappa);
        let nd = lateral_rate(u, v, al);
        let d = p.drive(u, v, om, z[l.de], p.pt.dc_link_power(z[l.pg], pb), z[l.ph]);
        let b = &d.body;
        y[l.t] = tp;
        y[l.u] = b.du * tp;
        y[l.v] = b.dv * tp;
        y[l.om] = b.dom * tp;
        y[l.n] = nd * tp;
        y[l.al] = heading_per_metre(om, tp, kappa);
        y[l.pg] = p.power_rate(u, z[l.jg]) * tp;
        if let Some(i) = l.pb {
            y[i] = p.power_rate(u, jb) * tp;
        }
        y[l.ph] = p.power_rate(u, z[l.jh]) * tp;
        y[l.de] = z[l.wd] * tp;
        y[l.c_adh_f] = b.adh_f;
        y[l.c_adh_r] = b.adh_r;
        if let (Some(q), Some(c)) = (l.q, l.c_ib) {
            let ib = p.battery_current(z[q], pb);
            y[q] = -ib * tp;
            y[c] = ib / self.max_discharge_current();
        }
        for (k, &c) in l.c_motor[..l.n_motor].iter().enumerate() {
            y[c] = d.traction.motor.limits[k];
        }
        for (c, slip, limit) in self.slip_rows(b) {
            y[c] = slip / limit;
        }
        y[l.l] = p.regularisation_rate(z[l.wd], z[l.jg], jb, z[l.jh]) * tp;
    }

    /// `(u, v, Omega, delta, P_w)`, the chassis block, with the gradient
    /// `(dP_t/dp_dc, dP_t/du)` of the transmission output: `P_w = P_t + P_h`.
    fn chassis_map(&self, dpt: [f64; 2]) -> LocalMap<5> {
        let l = &self.layout;
        let eta_r = self.phys.pt.rectifier.efficiency;
        let m = LocalMap::select([l.u, l.v, l.om, l.de, l.ph]);
        match l.pb {
            Some(pb) => m.with_combination(
                4,
                &[
                    (l.u, dpt[1]),
                    (l.pg, eta_r * dpt[0]),
                    (pb, dpt[0]),
                    (l.ph, 1.0),
                ],
            ),
            None => m.with_combination(4, &[(l.u, dpt[1]), (l.pg, eta_r * dpt[0]), (l.ph, 1.0)]),
        }
    }

    /// The slip-limit rows with the slip they bound and its limit.
    fn slip_rows<'a, S: Copy>(
        &'a self,
        b: &'a Body<S>,
    ) -> impl Iterator<Item = (usize, S, f64)> + 'a {
        let l = &self.layout;
        let [front, rear] = self.phys.slip_limits;
        [(l.c_slip_f, b.slip_f, front), (l.c_slip_r, b.slip_r, rear)]
            .into_iter()
            .filter_map(|(c, slip, limit)| Some((c?, slip, limit?)))
    }

    fn max_discharge_current(&self) -> f64 {
        self.phys.pt.battery.current_limits_a().1
    }

    /// The drive block in `f64` at `z`.
    fn drive_f64(&self, z: &[f64]) -> Drive<f64> {
        let l = &self.layout;
        let p = &self.phys;
        let pb = l.pb.map_or(0.0, |i| z[i]);
        p.drive(
            z[l.u],
            z[l.v],
            z[l.om],
            z[l.de],
            p.pt.dc_link_power(z[l.pg], pb),
            z[l.ph],
        )
    }
}

impl VehicleModel for SingleTrack {
    fn name(&self) -> &str {
        &self.name
    }

    fn states(&self) -> &[Variable] {
        &self.states
    }

    fn controls(&self) -> &[Variable] {
        &self.controls
    }

    fn path_constraints(&self) -> &[PathConstraint] {
        &self.constraints
    }

    fn time_index(&self) -> usize {
        self.layout.t
    }

    fn initial_conditions(&self) -> Vec<(usize, f64)> {
        let mut ic = vec![(self.layout.t, 0.0)];
        if let Some(q) = self.layout.q {
            ic.push((q, self.phys.pt.battery.initial_charge_c()));
        }
        ic
    }

    /// Track limits `-(w_right - w_car/2) <= n <= w_left - w_car/2` ([R2]).
    fn state_bounds_at(&self, road: &RoadPoint, lower: &mut [f64], upper: &mut [f64]) {
        let half = 0.5 * self.phys.width;
        lower[self.layout.n] = -(road.w_right - half);
        upper[self.layout.n] = road.w_left - half;
    }

    fn eval(&self, z: &[f64], road: &RoadPoint, y: &mut [f64]) {
        self.outputs(z, road.kappa, y);
    }

    fn eval_jacobian(&self, z: &[f64], road: &RoadPoint, y: &mut [f64], jac: &mut [f64]) {
        self.jacobian_blocks(z, road.kappa, y, jac);
    }

    /// One [`Dual<1>`](crate::dual::Dual) pass of [`SingleTrack::outputs`].
    fn eval_directional(
        &self,
        z: &[f64],
        road: &RoadPoint,
        dz: &[f64],
        y: &mut [f64],
        dy: &mut [f64],
    ) {
        self.directional(z, road.kappa, dz, y, dy);
    }

    fn eval_hessian(&self, z: &[f64], road: &RoadPoint, w: &[f64], hess: &mut [f64]) {
        self.hessian_blocks(z, road.kappa, w, hess);
    }

    fn derived_names(&self) -> Vec<&'static str> {
        self.derived_names.clone()
    }

    fn derived(&self, z: &[f64], road: &RoadPoint, out: &mut [f64]) {
        let l = &self.layout;
        let p = &self.phys;
        let dr = self.drive_f64(z);
        let d = &dr.body;
        let pb = l.pb.map_or(0.0, |i| z[i]);
        let q = l.q.map_or(p.pt.battery.initial_charge_c(), |i| z[i]);
        let ib = l.q.map_or(0.0, |_| p.battery_current(q, pb));
        let tp = time_per_metre(z[l.u], z[l.v], z[l.n], z[l.al], road.kappa);
        let mut k = 0;
        let mut put = |x: f64| {
            out[k] = x;
            k += 1;
        };
        put(d.ax);
        put(d.ay);
        put(ib);
        let omega = p.pt.transmission.motor_speed(z[l.u]);
        let signals = p.pt.motor.signals(dr.traction.p_i, omega, p.pt.eps);
        for &x in &signals[..self.n_motor_signals] {
            put(x);
        }
        put(d.n_f);
        put(d.n_r);
        put(d.f_f);
        put(d.f_r);
        put(d.s_f);
        put(d.s_r);
        put(d.f_f.hypot(d.s_f) / (p.front.friction_coefficient() * p.front.grip_load(d.n_f)));
        put(d.f_r.hypot(d.s_r) / (p.rear.friction_coefficient() * p.rear.grip_load(d.n_r)));
        put(p.pt.generator.engine_power(z[l.pg]));
        put(dr.traction.p_i);
        put(dr.traction.motor.p_m);
        put(dr.p_w);
        put(q / p.pt.battery.capacity_c());
        put(tp);
        if l.q.is_none() {
            put(q);
            put(0.0);
            put(0.0);
        }
        debug_assert_eq!(k, self.derived_names.len());
    }

    fn kinematics(&self, z: &[f64], _road: &RoadPoint) -> Kinematics {
        let l = &self.layout;
        let d = self.drive_f64(z).body;
        Kinematics {
            t: z[l.t],
            u: z[l.u],
            v: z[l.v],
            yaw_rate: z[l.om],
            n: z[l.n],
            alpha: z[l.al],
            ax: d.ax,
            ay: d.ay,
        }
    }

    fn guess(&self, k: &Kinematics, road: &RoadPoint, z: &mut [f64]) {
        self.quasi_steady_guess(k, road, z);
    }
}
