//! Traction motor (spec section 4): the full d-q permanent-magnet
//! synchronous machine and the constant-efficiency variant.
//!
//! TOML (`[motor]`): `type = "DqPms"` with the fields of [`DqPms`], or
//! `type = "ConstantEfficiency"` with those of [`ConstantEfficiencyMotor`];
//! a field left out takes the variant's default. Other crates add variants
//! by implementing [`MotorModel`] and [`MotorSpec`] (docs/extending.md).

use serde::{Deserialize, Serialize};

use crate::dual::Dual;
use crate::error::{ModelError, check};
use crate::hyperdual::HyperDual;
use crate::open::{compose, dispatch, handle, spec_trait};
use crate::scalar::Scalar;
use crate::smooth::flow;
use crate::vehicle::PathConstraint;

/// The most path constraints a motor may add ([`MotorModel::limits`]).
pub const MAX_MOTOR_LIMITS: usize = 2;
/// The most derived signals a motor may write ([`MotorModel::signal_names`]).
pub const MAX_MOTOR_SIGNALS: usize = 4;

/// The electrical operating point of a d-q machine with `i_d = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DqOperatingPoint<S> {
    /// Electromagnetic torque `T_em` [N m].
    pub t_em: S,
    /// Quadrature current `i_q` [A] (positive motoring).
    pub i_q: S,
    /// Direct-axis voltage `v_d = -p omega L_q i_q` [V].
    pub v_d: S,
    /// Quadrature-axis voltage `v_q = R_s i_q + p omega lambda` [V].
    pub v_q: S,
    /// `i_q / i_q,max` [-]: the current limit is `|.| <= 1`.
    pub current_ratio: S,
    /// `(v_d^2 + v_q^2) / (v_dc^2 / 3)` [-]: the voltage limit is `<= 1`.
    pub voltage_ratio: S,
}

/// What a motor delivers for a given inverter output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorOutput<S> {
    /// Shaft power `P_m` [W] (positive motoring).
    pub p_m: S,
    /// The values of the motor's path constraints, in the order of
    /// [`MotorModel::limits`] (the entries past them are unused).
    pub limits: [S; MAX_MOTOR_LIMITS],
}

impl MotorOutput<HyperDual<2>> {
    /// The output in the caller's number type from its jet in `(P_i, omega)`
    /// (see [`crate::open`]).
    pub fn compose<S: Scalar>(self, x: [S; 2]) -> MotorOutput<S> {
        MotorOutput {
            p_m: compose(x, self.p_m),
            limits: self.limits.map(|l| compose(x, l)),
        }
    }
}

/// The physics of a motor, written once, generic over the scalar.
///
/// Implement it (with [`MotorSpec`] for the TOML side) to add a motor from
/// another crate; the single-track model adds the motor's
/// [`limits`](Self::limits) as path constraints and writes its
/// [`signals`](Self::signals) to `trajectory.csv`.
pub trait MotorModel {
    /// Shaft power and the values of the limits for inverter output `P_i`
    /// [W] at motor speed `omega` [rad/s]; `eps` [W] is the smoothing width
    /// of the one-way efficiencies.
    fn evaluate<S: Scalar>(&self, p_i: S, omega: S, eps: f64) -> MotorOutput<S>;
    /// The constant efficiency used by the point-mass power limit (spec
    /// section 8: `P_w,max = eta_g eta_r eta_i eta_m eta_t P_e,max`).
    fn nominal_efficiency(&self) -> f64;
    /// The motor's path constraints `lower <= limits[k] <= upper`, at most
    /// [`MAX_MOTOR_LIMITS`], dimensionless and of order one (none by default).
    fn limits(&self) -> Vec<PathConstraint> {
        Vec::new()
    }
    /// Names of the derived signals (`trajectory.csv` columns with units,
    /// e.g. `"T_m_Nm"`), at most [`MAX_MOTOR_SIGNALS`] (none by default).
    fn signal_names(&self) -> Vec<&'static str> {
        Vec::new()
    }
    /// The derived signals at `(P_i, omega)`, in the order of the names.
    fn signals(&self, p_i: f64, omega: f64, eps: f64) -> [f64; MAX_MOTOR_SIGNALS] {
        let _ = (p_i, omega, eps);
        [0.0; MAX_MOTOR_SIGNALS]
    }
}

/// [`MotorModel::evaluate`] in one number type (object safe).
pub trait MotorAt<S> {
    /// `evaluate(x[0], x[1], eps)`.
    fn evaluate_at(&self, x: [S; 2], eps: f64) -> MotorOutput<S>;
}

impl<T: MotorModel, S: Scalar> MotorAt<S> for T {
    #[inline(always)]
    fn evaluate_at(&self, x: [S; 2], eps: f64) -> MotorOutput<S> {
        self.evaluate(x[0], x[1], eps)
    }
}

/// The object-safe side of a [`MotorModel`] (implemented for every one).
pub trait DynMotor:
    MotorAt<f64>
    + MotorAt<Dual<2>>
    + MotorAt<HyperDual<2>>
    + MotorAt<Dual<5>>
    + MotorAt<HyperDual<5>>
    + std::fmt::Debug
    + Send
    + Sync
{
    /// [`MotorModel::nominal_efficiency`].
    fn nominal_efficiency_dyn(&self) -> f64;
    /// [`MotorModel::limits`].
    fn limits_dyn(&self) -> Vec<PathConstraint>;
    /// [`MotorModel::signal_names`].
    fn signal_names_dyn(&self) -> Vec<&'static str>;
    /// [`MotorModel::signals`].
    fn signals_dyn(&self, p_i: f64, omega: f64, eps: f64) -> [f64; MAX_MOTOR_SIGNALS];
}

impl<T: MotorModel + std::fmt::Debug + Send + Sync> DynMotor for T {
    fn nominal_efficiency_dyn(&self) -> f64 {
        MotorModel::nominal_efficiency(self)
    }
    fn limits_dyn(&self) -> Vec<PathConstraint> {
        MotorModel::limits(self)
    }
    fn signal_names_dyn(&self) -> Vec<&'static str> {
        MotorModel::signal_names(self)
    }
    fn signals_dyn(&self, p_i: f64, omega: f64, eps: f64) -> [f64; MAX_MOTOR_SIGNALS] {
        MotorModel::signals(self, p_i, omega, eps)
    }
}

handle! {
    /// A motor of any crate, ready to evaluate ([`MotorSpec::build`]).
    Motor: DynMotor, MotorModel, FastMotor [DqPms, ConstantEfficiencyMotor]
}

/// `$e` with `$m` bound to apex's own variant, or `$open` for another crate's.
macro_rules! by_variant {
    ($self:ident, $m:ident => $e:expr, open => $open:expr) => {
        match &$self.fast {
            FastMotor::DqPms($m) => $e,
            FastMotor::ConstantEfficiencyMotor($m) => $e,
            FastMotor::Open => $open,
        }
    };
}

impl MotorModel for Motor {
    #[inline(always)]
    fn evaluate<S: Scalar>(&self, p_i: S, omega: S, eps: f64) -> MotorOutput<S> {
        by_variant!(self, m => m.evaluate(p_i, omega, eps), open => dispatch!(
            S,
            &*self.open,
            MotorAt::evaluate_at,
            [p_i, omega],
            [eps],
            |x, o: MotorOutput<HyperDual<2>>| o.compose(x)
        ))
    }
    fn nominal_efficiency(&self) -> f64 {
        by_variant!(self, m => MotorModel::nominal_efficiency(m), open => self.open.nominal_efficiency_dyn())
    }
    fn limits(&self) -> Vec<PathConstraint> {
        by_variant!(self, m => MotorModel::limits(m), open => self.open.limits_dyn())
    }
    fn signal_names(&self) -> Vec<&'static str> {
        by_variant!(self, m => MotorModel::signal_names(m), open => self.open.signal_names_dyn())
    }
    fn signals(&self, p_i: f64, omega: f64, eps: f64) -> [f64; MAX_MOTOR_SIGNALS] {
        by_variant!(self, m => MotorModel::signals(m, p_i, omega, eps), open => self.open.signals_dyn(p_i, omega, eps))
    }
}

/// Permanent-magnet synchronous machine in the d-q frame, `i_d = 0`, in
/// steady state (spec section 4, paper eqs. 7-12):
///
/// ```text
/// T_em = (3/2) p lambda i_q,   P_i = omega T_em + (3/2) R_s i_q^2
/// => T_em = 2 P_i / (omega + sqrt(omega^2 + 4 c P_i)),  c = (2/3) R_s / (p lambda)^2   [R16]
/// T_m = T_em - T_d(omega),  T_d = d_0 + d_1 omega + d_2 omega^2                        [R7]
/// P_m = omega T_m
/// v_d = -p omega L_q i_q,  v_q = R_s i_q + p omega lambda,  v_d^2 + v_q^2 <= v_dc^2 / 3
/// ```
///
/// With `i_d = 0` the voltage limit caps the speed at
/// `omega < v_dc / (sqrt 3 p lambda)` whatever the current ([R16]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DqPms {
    /// Pole pairs `p` [-] (spec: 6).
    pub pole_pairs: u32,
    /// Stator resistance `R_s` [ohm] (spec: 0.040).
    pub stator_resistance_ohm: f64,
    /// Stator inductance `L_q = L_d` [H] (spec [R6]: 450 uH).
    pub inductance_h: f64,
    /// Rotor flux linkage `lambda` [Wb] (spec: 0.20).
    pub rotor_flux_wb: f64,
    /// Maximum quadrature current `i_q,max` [A] (spec: 250).
    pub max_current_a: f64,
    /// Dissipation torque constant `d_0` [N m] (spec [R7]: 0.4).
    pub dissipation_d0_nm: f64,
    /// Dissipation torque, linear coefficient `d_1` [N m s] (spec [R7]: 1.0e-3).
    pub dissipation_d1_nms: f64,
    /// Dissipation torque, quadratic coefficient `d_2` [N m s^2] (spec [R7]: 2.0e-6).
    pub dissipation_d2_nms2: f64,
    /// DC-link voltage `v_dc` [V] available to the inverter (spec: 1000).
    pub dc_link_voltage_v: f64,
    /// Efficiency [-] the point-mass model assumes for this motor (spec
    /// section 8 uses `eta_m = 0.95`); not used by the d-q model itself.
    pub nominal_efficiency: f64,
}

impl Default for DqPms {
    fn default() -> Self {
        Self {
            pole_pairs: 6,
            stator_resistance_ohm: 0.040,
            inductance_h: 450e-6,
            rotor_flux_wb: 0.20,
            max_current_a: 250.0,
            dissipation_d0_nm: 0.4,
            dissipation_d1_nms: 1.0e-3,
            dissipation_d2_nms2: 2.0e-6,
            dc_link_voltage_v: 1000.0,
            nominal_efficiency: 0.95,
        }
    }
}

impl DqPms {
    /// Checks the parameters.
    pub fn validate(&self, section: &str) -> Result<(), ModelError> {
        if self.pole_pairs == 0 {
            return Err(ModelError::invalid(
                format!("{section}.pole_pairs"),
                0.0,
                "must be at least 1",
            ));
        }
        check::positive(section, "stator_resistance_ohm", self.stator_resistance_ohm)?;
        check::non_negative(section, "inductance_h", self.inductance_h)?;
        check::positive(section, "rotor_flux_wb", self.rotor_flux_wb)?;
        check::positive(section, "max_current_a", self.max_current_a)?;
        check::non_negative(section, "dissipation_d0_nm", self.dissipation_d0_nm)?;
        check::non_negative(section, "dissipation_d1_nms", self.dissipation_d1_nms)?;
        check::non_negative(section, "dissipation_d2_nms2", self.dissipation_d2_nms2)?;
        check::positive(section, "dc_link_voltage_v", self.dc_link_voltage_v)?;
        check::efficiency(section, "nominal_efficiency", self.nominal_efficiency)
    }

    /// `c = (2/3) R_s / (p lambda)^2` [W/(N m)^2]: the copper loss is `c T_em^2`.
    pub fn copper_loss_constant(&self) -> f64 {
        let pl = f64::from(self.pole_pairs) * self.rotor_flux_wb;
        (2.0 / 3.0) * self.stator_resistance_ohm / (pl * pl)
    }

    /// Dissipation torque `T_d(omega)` [N m] (spec [R7]).
    pub fn dissipation_torque<S: Scalar>(&self, omega: S) -> S {
        (omega * self.dissipation_d2_nms2 + self.dissipation_d1_nms) * omega
            + self.dissipation_d0_nm
    }

    /// Motor speed [rad/s] above which the voltage limit cannot be met even
    /// at zero current: `v_dc / (sqrt 3 p lambda)`.
    pub fn no_load_speed_limit(&self) -> f64 {
        self.dc_link_voltage_v / (3f64.sqrt() * f64::from(self.pole_pairs) * self.rotor_flux_wb)
    }
}

impl DqPms {
    /// The electrical operating point for inverter output `P_i` [W] at
    /// motor speed `omega` [rad/s].
    #[inline(always)]
    pub fn operating_point<S: Scalar>(&self, p_i: S, omega: S) -> (S, DqOperatingPoint<S>) {
        let p = f64::from(self.pole_pairs);
        let c = self.copper_loss_constant();
        let t_em = p_i * 2.0 / (omega + (omega * omega + p_i * (4.0 * c)).sqrt());
        let i_q = t_em / (1.5 * p * self.rotor_flux_wb);
        let p_m = omega * (t_em - self.dissipation_torque(omega));
        let pw = omega * p;
        let v_d = -pw * i_q * self.inductance_h;
        let v_q = i_q * self.stator_resistance_ohm + pw * self.rotor_flux_wb;
        let v_max_sq = self.dc_link_voltage_v * self.dc_link_voltage_v / 3.0;
        let dq = DqOperatingPoint {
            t_em,
            i_q,
            v_d,
            v_q,
            current_ratio: i_q / self.max_current_a,
            voltage_ratio: (v_d * v_d + v_q * v_q) / v_max_sq,
        };
        (p_m, dq)
    }
}

impl MotorModel for DqPms {
    #[inline(always)]
    fn evaluate<S: Scalar>(&self, p_i: S, omega: S, _eps: f64) -> MotorOutput<S> {
        let (p_m, dq) = self.operating_point(p_i, omega);
        MotorOutput {
            p_m,
            limits: [dq.current_ratio, dq.voltage_ratio],
        }
    }
    fn nominal_efficiency(&self) -> f64 {
        self.nominal_efficiency
    }
    fn limits(&self) -> Vec<PathConstraint> {
        let inf = f64::INFINITY;
        vec![
            PathConstraint {
                name: "motor current i_q / i_q,max",
                lower: -1.0,
                upper: 1.0,
                scale: 1.0,
            },
            PathConstraint {
                name: "motor voltage (v_d^2+v_q^2) / (v_dc^2/3)",
                lower: -inf,
                upper: 1.0,
                scale: 1.0,
            },
        ]
    }
    fn signal_names(&self) -> Vec<&'static str> {
        vec!["i_q_A", "v_motor_V", "T_em_Nm"]
    }
    fn signals(&self, p_i: f64, omega: f64, _eps: f64) -> [f64; MAX_MOTOR_SIGNALS] {
        let (_, dq) = self.operating_point(p_i, omega);
        [dq.i_q, dq.v_d.hypot(dq.v_q), dq.t_em, 0.0]
    }
}

/// Constant-efficiency motor: `P_m = flow(P_i, eta_m)`, no electrical
/// constraints (spec section 4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ConstantEfficiencyMotor {
    /// Efficiency `eta_m` [-] (spec: 0.95).
    pub efficiency: f64,
}

impl Default for ConstantEfficiencyMotor {
    fn default() -> Self {
        Self { efficiency: 0.95 }
    }
}

impl ConstantEfficiencyMotor {
    /// Checks the parameters.
    pub fn validate(&self, section: &str) -> Result<(), ModelError> {
        check::efficiency(section, "efficiency", self.efficiency)
    }
}

impl MotorModel for ConstantEfficiencyMotor {
    fn evaluate<S: Scalar>(&self, p_i: S, _omega: S, eps: f64) -> MotorOutput<S> {
        MotorOutput {
            p_m: flow(p_i, self.efficiency, eps),
            limits: [S::zero(); MAX_MOTOR_LIMITS],
        }
    }
    fn nominal_efficiency(&self) -> f64 {
        self.efficiency
    }
}

spec_trait! {
    /// Description of a motor as read from TOML (`[motor]`, tagged by `type`).
    MotorSpec => Motor
}

#[typetag::serde(name = "DqPms")]
impl MotorSpec for DqPms {
    fn build(&self) -> Motor {
        Motor::new(self.clone())
    }
    fn validate(&self, section: &str) -> Result<(), ModelError> {
        DqPms::validate(self, section)
    }
    crate::spec_common!(MotorSpec);
}

#[typetag::serde(name = "ConstantEfficiency")]
impl MotorSpec for ConstantEfficiencyMotor {
    fn build(&self) -> Motor {
        Motor::new(self.clone())
    }
    fn validate(&self, section: &str) -> Result<(), ModelError> {
        ConstantEfficiencyMotor::validate(self, section)
    }
    crate::spec_common!(MotorSpec);
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + b.abs())
    }

    // Expected values computed independently (Python, spec formulas):
    // c = (2/3) 0.04 / (6 * 0.2)^2 = 0.01851851851851851
    // motoring, omega = 270 rad/s (u = 30 m/s), P_i = 50 kW:
    //   T_em = 1e5 / (270 + sqrt(72900 + 3703.7)) = 182.8910068326301 N m
    //   i_q = T_em / 1.8 = 101.60611490701672 A
    //   T_d = 0.4 + 0.27 + 0.1458 = 0.8158 N m, P_m = 270 (T_em - T_d) = 49160.30584481013 W
    //   v_d = -6*270*450e-6*i_q = -74.07085776721519 V, v_q = 0.04 i_q + 324 = 328.0642445962807 V
    //   (v_d^2 + v_q^2) / (1e6/3) = 0.3393379216586979
    //   check: omega T_em + 1.5 R_s i_q^2 = 50000 W
    // regenerating, omega = 270 rad/s, P_i = -30 kW:
    //   T_em = -111.97102262745112 N m, i_q = -62.20612368191729 A,
    //   P_m = -30452.4421094118 W (the machine must take more from the shaft)
    //   v_d = 45.3482641641177 V, v_q = 321.5117550527233 V, ratio 0.31627882109934286
    // near the voltage limit, omega = 450 rad/s, P_i = 20 kW:
    //   T_em = 44.36345202159373, i_q = 24.64636223421874, P_m = 19398.803409717177,
    //   ratio 0.8806872526597902
    #[test]
    fn dq_hand_computed_operating_points() {
        let m = DqPms::default();
        assert!(close(m.copper_loss_constant(), 0.01851851851851851, 1e-15));
        let cases = [
            (
                270.0,
                50e3,
                182.8910068326301,
                101.60611490701672,
                49160.30584481013,
                -74.07085776721519,
                328.0642445962807,
                0.3393379216586979,
            ),
            (
                270.0,
                -30e3,
                -111.97102262745112,
                -62.20612368191729,
                -30452.4421094118,
                45.3482641641177,
                321.5117550527233,
                0.31627882109934286,
            ),
            (
                450.0,
                20e3,
                44.36345202159373,
                24.64636223421874,
                19398.803409717177,
                -29.945330114575764,
                540.9858544893688,
                0.8806872526597902,
            ),
        ];
        for (w, p, t, iq, pm, vd, vq, vr) in cases {
            let (p_m, dq) = m.operating_point(p, w);
            let o = MotorOutput {
                p_m,
                limits: [0.0; 2],
            };
            assert!(close(dq.t_em, t, 1e-13), "{} {t}", dq.t_em);
            assert!(close(dq.i_q, iq, 1e-13));
            assert!(close(o.p_m, pm, 1e-13));
            assert!(close(dq.v_d, vd, 1e-13));
            assert!(close(dq.v_q, vq, 1e-13));
            assert!(close(dq.voltage_ratio, vr, 1e-13));
            assert!(close(dq.current_ratio, iq / 250.0, 1e-13));
        }
        // v_dc / (sqrt(3) * 6 * 0.2) = 481.125 rad/s = 53.458 m/s at tau = 9 ([R16])
        assert!(close(m.no_load_speed_limit() / 9.0, 53.4583, 1e-5));
    }

    #[test]
    fn constant_efficiency_far_from_zero() {
        let m = ConstantEfficiencyMotor::default();
        let o = m.evaluate(1e6, 100.0, 500.0);
        assert!(m.limits().is_empty());
        assert!(close(o.p_m, 0.95e6, 1e-6));
        assert!(close(m.evaluate(-1e6, 100.0, 500.0).p_m, -1e6 / 0.95, 1e-6));
    }

    #[test]
    fn dq_derivatives_match_finite_differences() {
        let m = DqPms::default();
        for &(w, p) in &[(270.0, 50e3), (200.0, -40e3), (400.0, 1e3)] {
            let f = |w: f64, p: f64| {
                let o = m.evaluate(p, w, 500.0);
                [o.p_m, o.limits[1]]
            };
            let ow = m.evaluate(Dual64::from(p), Dual64::from(w).derivative(), 500.0);
            let op = m.evaluate(Dual64::from(p).derivative(), Dual64::from(w), 500.0);
            let (hw, hp) = (1e-4, 1e-2);
            let fw: Vec<f64> = (0..2)
                .map(|k| (f(w + hw, p)[k] - f(w - hw, p)[k]) / (2.0 * hw))
                .collect();
            let fp: Vec<f64> = (0..2)
                .map(|k| (f(w, p + hp)[k] - f(w, p - hp)[k]) / (2.0 * hp))
                .collect();
            let adw = [ow.p_m.eps, ow.limits[1].eps];
            let adp = [op.p_m.eps, op.limits[1].eps];
            for k in 0..2 {
                assert!(close(adw[k], fw[k], 1e-6), "{k}: {} {}", adw[k], fw[k]);
                assert!(close(adp[k], fp[k], 1e-6), "{k}: {} {}", adp[k], fp[k]);
            }
            assert!(ow.p_m.re == f(w, p)[0]);
        }
    }
}
