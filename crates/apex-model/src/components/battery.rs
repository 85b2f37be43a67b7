//! Battery (spec section 4): the spec's Shepherd-type model and a disabled
//! variant.
//!
//! TOML (`[battery]`): `type = "Shepherd"` with the fields of
//! [`ShepherdBattery`], or `type = "Disabled"` with those of
//! [`DisabledBattery`]. A disabled battery removes `Q_b`, `P_b` and `j_b`
//! from the single-track problem (spec [R16], last note).

use serde::{Deserialize, Serialize};

use crate::dual::Dual;
use crate::error::{ModelError, check};
use crate::hyperdual::HyperDual;
use crate::open::{compose, dispatch, handle, spec_trait};
use crate::scalar::{Scalar, cst};

/// Coulomb per ampere-hour.
pub const COULOMB_PER_AH: f64 = 3600.0;

/// The physics of a battery, written once, generic over the scalar
/// (implement it with [`BatterySpec`] to add a battery from another crate).
pub trait BatteryModel {
    /// Whether the battery takes part in the problem (states `Q_b`, `P_b`).
    fn is_enabled(&self) -> bool;
    /// Capacity `Q_max` [C].
    fn capacity_c(&self) -> f64;
    /// Allowed charge window `(Q_lo, Q_hi)` [C] (spec [R5]).
    fn charge_window_c(&self) -> (f64, f64);
    /// Charge `Q_0` [C] at the start and end of the lap (spec [R5]).
    fn initial_charge_c(&self) -> f64;
    /// Current limits `(i_b,chg, i_b,dis)` [A], both `>= 0`: the battery
    /// current must stay in `[-i_b,chg, i_b,dis]` (spec [R10]).
    fn current_limits_a(&self) -> (f64, f64);
    /// Protective simple bound on `|P_b|` [W] (spec [R16]).
    fn power_bound_w(&self) -> f64;
    /// Open-circuit voltage `E_b(Q)` [V] at charge `Q` [C].
    fn open_circuit_voltage<S: Scalar>(&self, q_c: S) -> S;
    /// Battery current `i_b` [A] (positive discharging) delivering the
    /// cell-side power `P_bl` [W] at charge `Q` [C].
    fn current<S: Scalar>(&self, q_c: S, p_bl: S) -> S;
}

/// The spec's battery (a Shepherd/Tremblay-type equivalent circuit):
///
/// ```text
/// E_b(Q) = E_0 + K_b (1 - Q_max / Q) + A_b exp(B_b (Q - Q_max))       [R4]
/// v_b = E_b - R_b i_b,   P_bl = i_b v_b
/// i_b = 2 P_bl / (E_b + sqrt(E_b^2 - 4 R_b P_bl))                    [R16]
/// ```
///
/// The current is the smaller root of `R_b i^2 - E_b i + P_bl = 0`, in the
/// cancellation-free form of [R16] (exact at `P_bl = 0`). Beyond
/// `P_bl = E_b^2 / (4 R_b)` (about 46 kW here) the root is complex and the
/// current is NaN; the bound [`max_power_w`](Self::max_power_w) keeps the
/// solver away from there.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShepherdBattery {
    /// Nominal voltage `E_0` [V] (spec: 200).
    pub nominal_voltage_v: f64,
    /// Polarisation constant `K_b` [V] (spec [R4]: 2.0).
    pub polarisation_constant_v: f64,
    /// Exponential-zone amplitude `A_b` [V] (spec [R4]: 10.0).
    pub exp_amplitude_v: f64,
    /// Exponential-zone constant `B_b` [1/Ah] (spec [R4]: 1/3600 C^-1 = 1 Ah^-1).
    pub exp_constant_per_ah: f64,
    /// Internal resistance `R_b` [ohm] (spec: 0.200).
    pub internal_resistance_ohm: f64,
    /// Capacity `Q_max` [Ah] (spec: 10 Ah = 36 000 C).
    pub capacity_ah: f64,
    /// Maximum discharge current `i_b,dis` [A] (spec: 100).
    pub max_discharge_current_a: f64,
    /// Maximum charge current `i_b,chg` [A] (spec: 50).
    pub max_charge_current_a: f64,
    /// Lower end of the charge window `Q_lo / Q_max` [-] (spec [R5]: 0.2).
    pub soc_min: f64,
    /// Upper end of the charge window `Q_hi / Q_max` [-] (spec [R5]: 0.9).
    pub soc_max: f64,
    /// Charge at the start (and end) of the lap `Q_0 / Q_max` [-] (spec [R5]: 0.5).
    pub soc_initial: f64,
    /// Protective simple bound on `|P_b|` [W] (spec [R16]: 35 kW; the
    /// current limits allow about 17 kW, so it is inactive at a solution,
    /// but it keeps the square root of the current real at every iterate).
    pub max_power_w: f64,
}

impl Default for ShepherdBattery {
    fn default() -> Self {
        Self {
            nominal_voltage_v: 200.0,
            polarisation_constant_v: 2.0,
            exp_amplitude_v: 10.0,
            exp_constant_per_ah: 1.0,
            internal_resistance_ohm: 0.2,
            capacity_ah: 10.0,
            max_discharge_current_a: 100.0,
            max_charge_current_a: 50.0,
            soc_min: 0.2,
            soc_max: 0.9,
            soc_initial: 0.5,
            max_power_w: 35e3,
        }
    }
}

impl BatteryModel for ShepherdBattery {
    fn is_enabled(&self) -> bool {
        true
    }
    fn capacity_c(&self) -> f64 {
        self.capacity_ah * COULOMB_PER_AH
    }
    fn charge_window_c(&self) -> (f64, f64) {
        let q = self.capacity_c();
        (self.soc_min * q, self.soc_max * q)
    }
    fn initial_charge_c(&self) -> f64 {
        self.soc_initial * self.capacity_c()
    }
    fn current_limits_a(&self) -> (f64, f64) {
        (self.max_charge_current_a, self.max_discharge_current_a)
    }
    fn power_bound_w(&self) -> f64 {
        self.max_power_w
    }
    fn open_circuit_voltage<S: Scalar>(&self, q_c: S) -> S {
        let q_max = self.capacity_c();
        let b = self.exp_constant_per_ah / COULOMB_PER_AH;
        (cst::<S>(1.0) - q_c.recip() * q_max) * self.polarisation_constant_v
            + ((q_c - q_max) * b).exp() * self.exp_amplitude_v
            + self.nominal_voltage_v
    }
    fn current<S: Scalar>(&self, q_c: S, p_bl: S) -> S {
        let e = self.open_circuit_voltage(q_c);
        let r = self.internal_resistance_ohm;
        p_bl * 2.0 / (e + (e * e - p_bl * (4.0 * r)).sqrt())
    }
}

impl ShepherdBattery {
    /// Checks the parameters: positive constants, `0 < soc_min < soc_max <= 1`
    /// and `soc_initial` inside the window.
    pub fn validate(&self, section: &str) -> Result<(), ModelError> {
        check::positive(section, "nominal_voltage_v", self.nominal_voltage_v)?;
        check::non_negative(
            section,
            "polarisation_constant_v",
            self.polarisation_constant_v,
        )?;
        check::non_negative(section, "exp_amplitude_v", self.exp_amplitude_v)?;
        check::non_negative(section, "exp_constant_per_ah", self.exp_constant_per_ah)?;
        check::positive(
            section,
            "internal_resistance_ohm",
            self.internal_resistance_ohm,
        )?;
        check::positive(section, "capacity_ah", self.capacity_ah)?;
        check::positive(
            section,
            "max_discharge_current_a",
            self.max_discharge_current_a,
        )?;
        check::positive(section, "max_charge_current_a", self.max_charge_current_a)?;
        check::positive(section, "max_power_w", self.max_power_w)?;
        if !(self.soc_min.is_finite() && self.soc_min > 0.0 && self.soc_min < 1.0) {
            return Err(ModelError::invalid(
                format!("{section}.soc_min"),
                self.soc_min,
                "the charge window must lie inside (0, Q_max]: need 0 < soc_min < 1",
            ));
        }
        if !(self.soc_max.is_finite() && self.soc_max > self.soc_min && self.soc_max <= 1.0) {
            return Err(ModelError::invalid(
                format!("{section}.soc_max"),
                self.soc_max,
                format!(
                    "the charge window must lie inside (0, Q_max]: need soc_min = {} < soc_max <= 1",
                    self.soc_min
                ),
            ));
        }
        if !(self.soc_initial >= self.soc_min && self.soc_initial <= self.soc_max) {
            return Err(ModelError::invalid(
                format!("{section}.soc_initial"),
                self.soc_initial,
                format!(
                    "must lie in the charge window [soc_min, soc_max] = [{}, {}]",
                    self.soc_min, self.soc_max
                ),
            ));
        }
        let e_lo = self.open_circuit_voltage(self.charge_window_c().0);
        if e_lo.is_nan() || e_lo <= 0.0 {
            return Err(ModelError::invalid(
                format!("{section}.soc_min"),
                self.soc_min,
                format!(
                    "the open-circuit voltage at the bottom of the window is {e_lo} V, not positive"
                ),
            ));
        }
        Ok(())
    }
}

/// A battery that takes no part: `P_b = 0`, `Q_b` constant (spec section 4,
/// "battery disabled"). Its capacity and charge are only reported
/// (`Q_b_C`, `soc` columns of `trajectory.csv`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DisabledBattery {
    /// Capacity `Q_max` [Ah] of the idle battery (spec: 10).
    pub capacity_ah: f64,
    /// Its constant state of charge `Q_0 / Q_max` [-] (spec: 0.5).
    pub soc: f64,
}

impl Default for DisabledBattery {
    fn default() -> Self {
        Self {
            capacity_ah: 10.0,
            soc: 0.5,
        }
    }
}

impl DisabledBattery {
    /// Checks the parameters.
    pub fn validate(&self, section: &str) -> Result<(), ModelError> {
        check::positive(section, "capacity_ah", self.capacity_ah)?;
        check::within(section, "soc", self.soc, 0.0, 1.0)
    }
}

impl BatteryModel for DisabledBattery {
    fn is_enabled(&self) -> bool {
        false
    }
    fn capacity_c(&self) -> f64 {
        self.capacity_ah * COULOMB_PER_AH
    }
    fn charge_window_c(&self) -> (f64, f64) {
        let q = self.initial_charge_c();
        (q, q)
    }
    fn initial_charge_c(&self) -> f64 {
        self.soc * self.capacity_c()
    }
    fn current_limits_a(&self) -> (f64, f64) {
        (0.0, 0.0)
    }
    fn power_bound_w(&self) -> f64 {
        0.0
    }
    /// Not modelled: 0.
    fn open_circuit_voltage<S: Scalar>(&self, _q_c: S) -> S {
        S::zero()
    }
    /// No current flows: 0.
    fn current<S: Scalar>(&self, _q_c: S, _p_bl: S) -> S {
        S::zero()
    }
}

/// The scalar methods of [`BatteryModel`] in one number type (object safe).
pub trait BatteryAt<S> {
    /// `open_circuit_voltage(x[0])`.
    fn open_circuit_voltage_at(&self, x: [S; 1]) -> S;
    /// `current(x[0], x[1])`.
    fn current_at(&self, x: [S; 2]) -> S;
}

impl<T: BatteryModel, S: Scalar> BatteryAt<S> for T {
    #[inline(always)]
    fn open_circuit_voltage_at(&self, x: [S; 1]) -> S {
        self.open_circuit_voltage(x[0])
    }
    #[inline(always)]
    fn current_at(&self, x: [S; 2]) -> S {
        self.current(x[0], x[1])
    }
}

/// The object-safe side of a [`BatteryModel`] (implemented for every one).
pub trait DynBattery:
    BatteryAt<f64>
    + BatteryAt<Dual<2>>
    + BatteryAt<HyperDual<2>>
    + BatteryAt<Dual<5>>
    + BatteryAt<HyperDual<5>>
    + std::fmt::Debug
    + Send
    + Sync
{
    /// [`BatteryModel::is_enabled`].
    fn is_enabled_dyn(&self) -> bool;
    /// [`BatteryModel::capacity_c`].
    fn capacity_c_dyn(&self) -> f64;
    /// [`BatteryModel::charge_window_c`].
    fn charge_window_c_dyn(&self) -> (f64, f64);
    /// [`BatteryModel::initial_charge_c`].
    fn initial_charge_c_dyn(&self) -> f64;
    /// [`BatteryModel::current_limits_a`].
    fn current_limits_a_dyn(&self) -> (f64, f64);
    /// [`BatteryModel::power_bound_w`].
    fn power_bound_w_dyn(&self) -> f64;
}

impl<T: BatteryModel + std::fmt::Debug + Send + Sync> DynBattery for T {
    fn is_enabled_dyn(&self) -> bool {
        BatteryModel::is_enabled(self)
    }
    fn capacity_c_dyn(&self) -> f64 {
        BatteryModel::capacity_c(self)
    }
    fn charge_window_c_dyn(&self) -> (f64, f64) {
        BatteryModel::charge_window_c(self)
    }
    fn initial_charge_c_dyn(&self) -> f64 {
        BatteryModel::initial_charge_c(self)
    }
    fn current_limits_a_dyn(&self) -> (f64, f64) {
        BatteryModel::current_limits_a(self)
    }
    fn power_bound_w_dyn(&self) -> f64 {
        BatteryModel::power_bound_w(self)
    }
}

handle! {
    /// A battery of any crate, ready to evaluate ([`BatterySpec::build`]).
    Battery: DynBattery, BatteryModel, FastBattery [ShepherdBattery, DisabledBattery]
}

/// `$e` with `$m` bound to apex's own variant, or `$open` for another crate's.
macro_rules! by_variant {
    ($self:ident, $m:ident => $e:expr, open => $open:expr) => {
        match &$self.fast {
            FastBattery::ShepherdBattery($m) => $e,
            FastBattery::DisabledBattery($m) => $e,
            FastBattery::Open => $open,
        }
    };
}

impl BatteryModel for Battery {
    fn is_enabled(&self) -> bool {
        by_variant!(self, m => BatteryModel::is_enabled(m), open => self.open.is_enabled_dyn())
    }
    fn capacity_c(&self) -> f64 {
        by_variant!(self, m => BatteryModel::capacity_c(m), open => self.open.capacity_c_dyn())
    }
    fn charge_window_c(&self) -> (f64, f64) {
        by_variant!(self, m => BatteryModel::charge_window_c(m), open => self.open.charge_window_c_dyn())
    }
    fn initial_charge_c(&self) -> f64 {
        by_variant!(self, m => BatteryModel::initial_charge_c(m), open => self.open.initial_charge_c_dyn())
    }
    fn current_limits_a(&self) -> (f64, f64) {
        by_variant!(self, m => BatteryModel::current_limits_a(m), open => self.open.current_limits_a_dyn())
    }
    fn power_bound_w(&self) -> f64 {
        by_variant!(self, m => BatteryModel::power_bound_w(m), open => self.open.power_bound_w_dyn())
    }
    #[inline(always)]
    fn open_circuit_voltage<S: Scalar>(&self, q_c: S) -> S {
        by_variant!(self, m => m.open_circuit_voltage(q_c), open => dispatch!(
            S,
            &*self.open,
            BatteryAt::open_circuit_voltage_at,
            [q_c],
            [],
            compose
        ))
    }
    #[inline(always)]
    fn current<S: Scalar>(&self, q_c: S, p_bl: S) -> S {
        by_variant!(self, m => m.current(q_c, p_bl), open => dispatch!(
            S,
            &*self.open,
            BatteryAt::current_at,
            [q_c, p_bl],
            [],
            compose
        ))
    }
}

spec_trait! {
    /// Description of a battery as read from TOML (`[battery]`, tagged by `type`).
    BatterySpec => Battery
}

#[typetag::serde(name = "Shepherd")]
impl BatterySpec for ShepherdBattery {
    fn build(&self) -> Battery {
        Battery::new(self.clone())
    }
    fn validate(&self, section: &str) -> Result<(), ModelError> {
        ShepherdBattery::validate(self, section)
    }
    crate::spec_common!(BatterySpec);
}

#[typetag::serde(name = "Disabled")]
impl BatterySpec for DisabledBattery {
    fn build(&self) -> Battery {
        Battery::new(self.clone())
    }
    fn validate(&self, section: &str) -> Result<(), ModelError> {
        DisabledBattery::validate(self, section)
    }
    crate::spec_common!(BatterySpec);
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    // Expected values computed independently (Python, spec formulas):
    // Q = 18000 C: E_b = 200 + 2 (1 - 2) + 10 exp(-5) = 198.06737946999087 V
    // i_b = (E - sqrt(E^2 - 4 R P)) / (2 R):
    //   P_bl = 10 kW  -> 53.36329641531478 A   (discharge)
    //   P_bl = -5 kW  -> -24.631313313409535 A (charge)
    // Q = 7200 C (soc 0.2): E_b = 192.00335462627902 V, P_bl = 17 kW -> 98.68431025605233 A
    // Q = 32400 C (soc 0.9): E_b = 203.4565721894922 V, P_bl = -8 kW -> -37.907839761225404 A
    #[test]
    fn hand_computed_operating_points() {
        let b = ShepherdBattery::default();
        assert!((b.open_circuit_voltage::<f64>(18000.0) - 198.06737946999087).abs() < 1e-12);
        assert!((b.current::<f64>(18000.0, 10e3) - 53.36329641531478).abs() < 1e-11);
        assert!((b.current::<f64>(18000.0, -5e3) - -24.631313313409535).abs() < 1e-11);
        assert!((b.open_circuit_voltage::<f64>(7200.0) - 192.00335462627902).abs() < 1e-12);
        assert!((b.current::<f64>(7200.0, 17e3) - 98.68431025605233).abs() < 1e-11);
        assert!((b.current::<f64>(32400.0, -8e3) - -37.907839761225404).abs() < 1e-11);
        assert_eq!(b.current::<f64>(18000.0, 0.0), 0.0);
        assert_eq!(b.capacity_c(), 36000.0);
        assert_eq!(b.charge_window_c(), (7200.0, 32400.0));
        assert_eq!(b.initial_charge_c(), 18000.0);
    }

    #[test]
    fn current_is_nan_beyond_the_maximum_power() {
        let b = ShepherdBattery::default();
        // E^2/(4R) at Q = 18000: 198.067^2 / 0.8 = 49038 W
        assert!(b.current::<f64>(18000.0, 49.1e3).is_nan());
        assert!(b.current::<f64>(18000.0, 48.9e3).is_finite());
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let b = ShepherdBattery::default();
        for &(q, p) in &[(18000.0, 10e3), (7300.0, -12e3), (30000.0, 0.0)] {
            let dq = b.current(Dual64::from(q).derivative(), Dual64::from(p)).eps;
            let dp = b.current(Dual64::from(q), Dual64::from(p).derivative()).eps;
            let hq = 1e-2;
            let hp = 1e-2;
            let fq = (b.current(q + hq, p) - b.current(q - hq, p)) / (2.0 * hq);
            let fp = (b.current(q, p + hp) - b.current(q, p - hp)) / (2.0 * hp);
            assert!((dq - fq).abs() <= 1e-7 * (1.0 + fq.abs()), "{dq} {fq}");
            assert!((dp - fp).abs() <= 1e-7 * (1.0 + fp.abs()), "{dp} {fp}");
        }
    }

    #[test]
    fn disabled_battery() {
        let d = DisabledBattery::default();
        assert!(!d.is_enabled());
        assert_eq!(d.initial_charge_c(), 18000.0);
        assert_eq!(d.current::<f64>(18000.0, 5e3), 0.0);
    }

    #[test]
    fn validation_names_the_field() {
        let mut b = ShepherdBattery {
            capacity_ah: 0.0,
            ..Default::default()
        };
        let e = b.validate("battery").unwrap_err().to_string();
        assert!(e.contains("battery.capacity_ah") && e.contains('0'), "{e}");
        b.capacity_ah = 10.0;
        b.soc_max = 1.2;
        let e = b.validate("battery").unwrap_err().to_string();
        assert!(e.contains("battery.soc_max") && e.contains("1.2"), "{e}");
        b.soc_max = 0.9;
        b.soc_initial = 0.95;
        let e = b.validate("battery").unwrap_err().to_string();
        assert!(e.contains("battery.soc_initial"), "{e}");
    }
}
