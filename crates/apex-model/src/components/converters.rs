//! The power-flow stages of the series hybrid powertrain (spec section 4,
//! paper eqs. 1-13): engine and generator, rectifier, DC/DC converter,
//! inverter, transmission and brakes.
//!
//! Powers are positive in the direction source -> wheels. The engine and the
//! rectifier are parameter structs (the rectifier's efficiency is a
//! coefficient of the DC-link power, a linear map of the states). The
//! generator, DC/DC converter, inverter, transmission and brakes are open
//! components like the motor: a trait generic over the scalar
//! ([`GeneratorModel`], [`DcDcModel`], [`InverterModel`],
//! [`TransmissionModel`], [`BrakesModel`]), a handle ([`Generator`], ...)
//! and a `typetag` description ([`GeneratorSpec`], ...); apex's variants are
//! the spec's constant-efficiency stages, `type = "ConstantEfficiency"`
//! (generator, DC/DC, inverter), `"FixedRatio"` (transmission) and
//! `"FixedSplit"` (brakes), the defaults of a table without `type`.

use serde::{Deserialize, Serialize};

use crate::dual::Dual;
use crate::error::{ModelError, check};
use crate::hyperdual::HyperDual;
use crate::open::{compose, dispatch, handle, spec_trait};
use crate::scalar::Scalar;
use crate::smooth::{flow, smin};

/// Internal combustion engine (`[engine]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Engine {
    /// Maximum engine power `P_e,max` [W] (spec: 125 kW).
    pub max_power_w: f64,
}

impl Default for Engine {
    fn default() -> Self {
        Self { max_power_w: 125e3 }
    }
}

impl Engine {
    /// Checks the parameters (`section` names the TOML table).
    pub fn validate(&self, section: &str) -> Result<(), ModelError> {
        check::positive(section, "max_power_w", self.max_power_w)
    }
}

/// Generator driven by the engine (`[generator]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ConstantEfficiencyGenerator {
    /// Efficiency `eta_g` [-] (spec [R3]: 0.96).
    pub efficiency: f64,
}

impl Default for ConstantEfficiencyGenerator {
    fn default() -> Self {
        Self { efficiency: 0.96 }
    }
}

impl ConstantEfficiencyGenerator {
    /// Checks the parameters.
    pub fn validate(&self, section: &str) -> Result<(), ModelError> {
        check::efficiency(section, "efficiency", self.efficiency)
    }

    /// Engine power `P_e = P_g / eta_g` [W] for generator power `P_g` [W]
    /// (eq. 1; the generator only ever produces, `P_g >= 0`).
    pub fn engine_power<S: Scalar>(&self, p_g: S) -> S {
        p_g / self.efficiency
    }

    /// Largest generator output `eta_g P_e,max` [W], the upper bound on `P_g`.
    pub fn max_output_w(&self, max_engine_power_w: f64) -> f64 {
        self.efficiency * max_engine_power_w
    }
}

/// Rectifier between generator and DC link (`[rectifier]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Rectifier {
    /// Efficiency `eta_r` [-] (spec: 0.96).
    pub efficiency: f64,
}

impl Default for Rectifier {
    fn default() -> Self {
        Self { efficiency: 0.96 }
    }
}

impl Rectifier {
    /// Checks the parameters.
    pub fn validate(&self, section: &str) -> Result<(), ModelError> {
        check::efficiency(section, "efficiency", self.efficiency)
    }

    /// DC-link side power `P_r = eta_r P_g` [W] (power only flows forward,
    /// so no smoothing is needed).
    pub fn output<S: Scalar>(&self, p_g: S) -> S {
        p_g * self.efficiency
    }
}

/// DC/DC converter between battery and DC link (`[dcdc]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ConstantEfficiencyDcDc {
    /// Efficiency `eta_dc` [-] (spec: 0.96).
    pub efficiency: f64,
}

impl Default for ConstantEfficiencyDcDc {
    fn default() -> Self {
        Self { efficiency: 0.96 }
    }
}

impl ConstantEfficiencyDcDc {
    /// Checks the parameters.
    pub fn validate(&self, section: &str) -> Result<(), ModelError> {
        check::efficiency(section, "efficiency", self.efficiency)
    }

    /// Battery-side power `P_bl = flow(P_b, 1/eta_dc)` [W] from the DC-link
    /// side power `P_b` [W] (spec [R9]: discharging draws more than it
    /// delivers, charging stores less). `eps` [W] is the smoothing width.
    pub fn battery_side<S: Scalar>(&self, p_b: S, eps: f64) -> S {
        flow(p_b, 1.0 / self.efficiency, eps)
    }
}

/// Inverter between DC link and motor (`[inverter]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ConstantEfficiencyInverter {
    /// Efficiency `eta_i` [-] (spec: 0.96).
    pub efficiency: f64,
}

impl Default for ConstantEfficiencyInverter {
    fn default() -> Self {
        Self { efficiency: 0.96 }
    }
}

impl ConstantEfficiencyInverter {
    /// Checks the parameters.
    pub fn validate(&self, section: &str) -> Result<(), ModelError> {
        check::efficiency(section, "efficiency", self.efficiency)
    }

    /// Motor-side power `P_i = flow(P_r + P_b, eta_i)` [W] from the DC-link
    /// power `P_r + P_b` [W] (spec [R11]).
    pub fn output<S: Scalar>(&self, p_dc: S, eps: f64) -> S {
        flow(p_dc, self.efficiency, eps)
    }
}

/// Transmission from motor shaft to wheels, tyres included (`[transmission]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FixedRatioTransmission {
    /// Efficiency `eta_t` [-], tyre losses included (spec: 0.85).
    pub efficiency: f64,
    /// Motor speed per vehicle speed `tau` [rad/m], `omega = tau u`
    /// (spec: 9 rad/m, paper eq. 11).
    pub speed_ratio_radpm: f64,
}

impl Default for FixedRatioTransmission {
    fn default() -> Self {
        Self {
            efficiency: 0.85,
            speed_ratio_radpm: 9.0,
        }
    }
}

impl FixedRatioTransmission {
    /// Checks the parameters.
    pub fn validate(&self, section: &str) -> Result<(), ModelError> {
        check::efficiency(section, "efficiency", self.efficiency)?;
        check::positive(section, "speed_ratio_radpm", self.speed_ratio_radpm)
    }

    /// Wheel-side power `P_t = flow(P_m, eta_t)` [W] from shaft power `P_m` [W].
    pub fn output<S: Scalar>(&self, p_m: S, eps: f64) -> S {
        flow(p_m, self.efficiency, eps)
    }

    /// Motor speed `omega = tau u` [rad/s] at vehicle speed `u` [m/s].
    pub fn motor_speed<S: Scalar>(&self, u: S) -> S {
        u * self.speed_ratio_radpm
    }
}

/// Brakes and the split of the longitudinal force between the axles (`[brakes]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FixedSplitBrakes {
    /// Share `r_b` [-] of the braking force on the front axle (spec: 0.60).
    pub front_share: f64,
}

impl Default for FixedSplitBrakes {
    fn default() -> Self {
        Self { front_share: 0.6 }
    }
}

impl FixedSplitBrakes {
    /// Checks the parameters.
    pub fn validate(&self, section: &str) -> Result<(), ModelError> {
        check::within(section, "front_share", self.front_share, 0.0, 1.0)
    }

    /// Longitudinal tyre forces `(S_f, S_r)` [N] from wheel power `P_w` [W]
    /// at speed `u` [m/s] (spec section 5): the rear-wheel-drive car brakes
    /// with both axles, the smooth negative part `smin(P_w)` of the power
    /// going to the front in the share `r_b`:
    /// `S_f = r_b smin(P_w) / u`, `S_r = (P_w - r_b smin(P_w)) / u`.
    pub fn split<S: Scalar>(&self, p_w: S, u: S, eps: f64) -> (S, S) {
        let front = smin(p_w, eps) * self.front_share;
        let inv_u = u.recip();
        (front * inv_u, (p_w - front) * inv_u)
    }
}

/// Declares, for a converter kind, its companion trait with the native
/// instantiations of its one- or two-input scalar methods, the blanket impl,
/// the handle and the description trait (as `motor.rs` spells out for the
/// motor).
macro_rules! open_converter {
    (
        $(#[$doc:meta])* $Model:ident, $At:ident, $Dyn:ident, $Handle:ident, $Spec:ident,
        $Fast:ident [$V:ident];
        scalar { $( $(#[$mdoc:meta])* fn $m:ident / $m_at:ident ( $($a:ident),+ ; $($p:ident : $pt:ty),* ) -> $Out:ty, $lift:expr; )+ }
        info { $( $(#[$idoc:meta])* fn $i:ident / $i_dyn:ident ( $($ia:ident : $iat:ty),* ) -> $iout:ty; )* }
    ) => {
        $(#[$doc])*
        pub trait $Model {
            $( $(#[$mdoc])* fn $m<S: Scalar>(&self, $($a: S),+ $(, $p: $pt)*) -> $Out; )+
            $( $(#[$idoc])* fn $i(&self $(, $ia: $iat)*) -> $iout; )*
        }

        #[doc = concat!("The scalar methods of [`", stringify!($Model), "`] in one number type (object safe).")]
        pub trait $At<S> {
            $( #[doc = concat!("`", stringify!($m), "` with the scalar inputs as one array.")]
               fn $m_at(&self, x: [S; [$(stringify!($a)),+].len()] $(, $p: $pt)*) -> $Out; )+
        }

        impl<T: $Model, S: Scalar> $At<S> for T {
            $( #[inline(always)]
               fn $m_at(&self, x: [S; [$(stringify!($a)),+].len()] $(, $p: $pt)*) -> $Out {
                   let mut k = 0;
                   $( let $a = x[k]; k += 1; )+
                   let _ = k;
                   self.$m($($a),+ $(, $p)*)
               } )+
        }

        #[doc = concat!("The object-safe side of a [`", stringify!($Model), "`] (implemented for every one).")]
        pub trait $Dyn:
            $At<f64> + $At<Dual<2>> + $At<HyperDual<2>> + $At<Dual<5>> + $At<HyperDual<5>>
            + std::fmt::Debug + Send + Sync
        {
            $( #[doc = concat!("[`", stringify!($Model), "::", stringify!($i), "`].")]
               fn $i_dyn(&self $(, $ia: $iat)*) -> $iout; )*
        }

        impl<T: $Model + std::fmt::Debug + Send + Sync> $Dyn for T {
            $( fn $i_dyn(&self $(, $ia: $iat)*) -> $iout { $Model::$i(self $(, $ia)*) } )*
        }

        handle! {
            #[doc = concat!("A handle of any crate's [`", stringify!($Model), "`] ([`", stringify!($Spec), "::build`]).")]
            $Handle: $Dyn, $Model, $Fast [$V]
        }

        impl $Model for $Handle {
            $( #[inline(always)]
               fn $m<S: Scalar>(&self, $($a: S),+ $(, $p: $pt)*) -> $Out {
                   match &self.fast {
                       $Fast::$V(m) => m.$m($($a),+ $(, $p)*),
                       $Fast::Open => dispatch!(S, &*self.open, $At::$m_at, [$($a),+], [$($p),*], $lift),
                   }
               } )+
            $( fn $i(&self $(, $ia: $iat)*) -> $iout {
                   match &self.fast {
                       $Fast::$V(m) => $Model::$i(m $(, $ia)*),
                       $Fast::Open => self.open.$i_dyn($($ia),*),
                   }
               } )*
        }

        spec_trait! {
            #[doc = concat!("Description of a [`", stringify!($Handle), "`] as read from TOML (tagged by `type`).")]
            $Spec => $Handle
        }
    };
}

open_converter! {
    /// The generator driven by the engine, generic over the scalar.
    GeneratorModel, GeneratorAt, DynGenerator, Generator, GeneratorSpec,
    FastGenerator [ConstantEfficiencyGenerator];
    scalar {
        /// Engine power `P_e` [W] for generator power `P_g` [W].
        fn engine_power / engine_power_at (p_g;) -> S, compose;
    }
    info {
        /// Largest generator output [W] (the upper bound on `P_g`) for an
        /// engine of maximum power `max_engine_power_w` [W].
        fn max_output_w / max_output_w_dyn (max_engine_power_w: f64) -> f64;
        /// The constant efficiency of the point mass's power limit.
        fn nominal_efficiency / nominal_efficiency_dyn () -> f64;
    }
}

open_converter! {
    /// The DC/DC converter between the battery and the DC link.
    DcDcModel, DcDcAt, DynDcDc, DcDc, DcDcSpec,
    FastDcDc [ConstantEfficiencyDcDc];
    scalar {
        /// Cell-side power `P_bl` [W] for DC-link side power `P_b` [W];
        /// `eps` [W] smooths the one-way efficiencies.
        fn battery_side / battery_side_at (p_b; eps: f64) -> S, compose;
    }
    info {
        /// The nominal efficiency (the battery's power bound is checked with it).
        fn nominal_efficiency / nominal_efficiency_dyn () -> f64;
    }
}

open_converter! {
    /// The inverter between the DC link and the motor.
    InverterModel, InverterAt, DynInverter, Inverter, InverterSpec,
    FastInverter [ConstantEfficiencyInverter];
    scalar {
        /// Motor-side power `P_i` [W] from the DC-link power `p_dc` [W].
        fn output / output_at (p_dc; eps: f64) -> S, compose;
    }
    info {
        /// The constant efficiency of the point mass's power limit.
        fn nominal_efficiency / nominal_efficiency_dyn () -> f64;
    }
}

open_converter! {
    /// The transmission from the motor shaft to the wheels.
    TransmissionModel, TransmissionAt, DynTransmission, Transmission, TransmissionSpec,
    FastTransmission [FixedRatioTransmission];
    scalar {
        /// Wheel-side power `P_t` [W] from shaft power `P_m` [W].
        fn output / output_at (p_m; eps: f64) -> S, compose;
        /// Motor speed `omega` [rad/s] at vehicle speed `u` [m/s].
        fn motor_speed / motor_speed_at (u;) -> S, compose;
    }
    info {
        /// The constant efficiency of the point mass's power limit.
        fn nominal_efficiency / nominal_efficiency_dyn () -> f64;
    }
}

open_converter! {
    /// The brakes: how the longitudinal force splits between the axles.
    BrakesModel, BrakesAt, DynBrakes, Brakes, BrakesSpec,
    FastBrakes [FixedSplitBrakes];
    scalar {
        /// Front and rear longitudinal forces `(S_f, S_r)` [N] for wheel
        /// power `P_w` [W] at speed `u` [m/s].
        fn split / split_at (p_w, u; eps: f64) -> (S, S),
            |x, (f, r): (HyperDual<2>, HyperDual<2>)| (compose(x, f), compose(x, r));
    }
    info {}
}

macro_rules! builtin {
    ($Spec:ident, $Handle:ident, $T:ident, $tag:literal) => {
        #[typetag::serde(name = $tag)]
        impl $Spec for $T {
            fn build(&self) -> $Handle {
                $Handle::new(self.clone())
            }
            fn validate(&self, section: &str) -> Result<(), ModelError> {
                $T::validate(self, section)
            }
            crate::spec_common!($Spec);
        }
    };
}

builtin!(
    GeneratorSpec,
    Generator,
    ConstantEfficiencyGenerator,
    "ConstantEfficiency"
);
builtin!(DcDcSpec, DcDc, ConstantEfficiencyDcDc, "ConstantEfficiency");
builtin!(
    InverterSpec,
    Inverter,
    ConstantEfficiencyInverter,
    "ConstantEfficiency"
);
builtin!(
    TransmissionSpec,
    Transmission,
    FixedRatioTransmission,
    "FixedRatio"
);
builtin!(BrakesSpec, Brakes, FixedSplitBrakes, "FixedSplit");

impl GeneratorModel for ConstantEfficiencyGenerator {
    fn engine_power<S: Scalar>(&self, p_g: S) -> S {
        ConstantEfficiencyGenerator::engine_power(self, p_g)
    }
    fn max_output_w(&self, max_engine_power_w: f64) -> f64 {
        ConstantEfficiencyGenerator::max_output_w(self, max_engine_power_w)
    }
    fn nominal_efficiency(&self) -> f64 {
        self.efficiency
    }
}

impl DcDcModel for ConstantEfficiencyDcDc {
    fn battery_side<S: Scalar>(&self, p_b: S, eps: f64) -> S {
        ConstantEfficiencyDcDc::battery_side(self, p_b, eps)
    }
    fn nominal_efficiency(&self) -> f64 {
        self.efficiency
    }
}

impl InverterModel for ConstantEfficiencyInverter {
    fn output<S: Scalar>(&self, p_dc: S, eps: f64) -> S {
        ConstantEfficiencyInverter::output(self, p_dc, eps)
    }
    fn nominal_efficiency(&self) -> f64 {
        self.efficiency
    }
}

impl TransmissionModel for FixedRatioTransmission {
    fn output<S: Scalar>(&self, p_m: S, eps: f64) -> S {
        FixedRatioTransmission::output(self, p_m, eps)
    }
    fn motor_speed<S: Scalar>(&self, u: S) -> S {
        FixedRatioTransmission::motor_speed(self, u)
    }
    fn nominal_efficiency(&self) -> f64 {
        self.efficiency
    }
}

impl BrakesModel for FixedSplitBrakes {
    fn split<S: Scalar>(&self, p_w: S, u: S, eps: f64) -> (S, S) {
        FixedSplitBrakes::split(self, p_w, u, eps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converters_far_from_zero() {
        let eps = 500.0;
        // DC/DC, discharging 10 kW on the link needs ~10/0.96 = 10.4167 kW
        // from the cells; charging 10 kW stores ~9.6 kW.
        let d = ConstantEfficiencyDcDc::default();
        assert!((d.battery_side::<f64>(1e6, eps) / (1e6 / 0.96) - 1.0).abs() < 1e-6);
        assert!((d.battery_side::<f64>(-1e6, eps) / (-0.96e6) - 1.0).abs() < 1e-6);
        // inverter, transmission: forward eta x, backward x/eta
        let i = ConstantEfficiencyInverter::default();
        assert!((i.output::<f64>(1e6, eps) / 0.96e6 - 1.0).abs() < 1e-6);
        let t = FixedRatioTransmission::default();
        assert!((t.output::<f64>(-1e6, eps) / (-1e6 / 0.85) - 1.0).abs() < 1e-6);
        assert_eq!(t.motor_speed::<f64>(10.0), 90.0);
        assert_eq!(Rectifier::default().output::<f64>(1000.0), 960.0);
        let g = ConstantEfficiencyGenerator::default();
        assert_eq!(g.max_output_w(Engine::default().max_power_w), 120e3);
        assert!((g.engine_power::<f64>(96e3) - 100e3).abs() < 1e-9);
    }

    #[test]
    fn brake_split() {
        let b = FixedSplitBrakes::default();
        // strong braking: P_w = -100 kW at 20 m/s, smin = (-1e5 - sqrt(1e10 + 2.5e5))/2
        let pw: f64 = -1e5;
        let sm = (pw - (pw * pw + 2.5e5).sqrt()) / 2.0; // -100000.6249961
        let (sf, sr) = b.split(pw, 20.0, 500.0);
        assert!((sf - 0.6 * sm / 20.0).abs() < 1e-9);
        assert!((sr - (pw - 0.6 * sm) / 20.0).abs() < 1e-9);
        // S_f = 0.6 * smin / 20 = -3000.01874988, S_r = (-1e5 - 0.6 smin) / 20 = -1999.98125012
        assert!((sf + 3000.01874988).abs() < 1e-7 && (sr + 1999.98125012).abs() < 1e-7);
        // driving: all the force (but a smoothing residue) on the rear axle
        let (sf, sr) = b.split::<f64>(1e5, 20.0, 500.0);
        // smin(1e5) = (1e5 - 100001.25)/2 = -0.62499609: S_f = -0.01874988, S_r = 5000.01874988
        assert!((sf + 0.01874988).abs() < 1e-7 && (sr - 5000.01874988).abs() < 1e-7);
    }
}
