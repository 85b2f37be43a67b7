//! The fixed power-flow stages of the series hybrid powertrain (spec
//! section 4, paper eqs. 1-13): engine and generator, rectifier, DC/DC
//! converter, inverter, transmission and brakes.
//!
//! Powers are positive in the direction source -> wheels.

use serde::{Deserialize, Serialize};

use crate::error::{ModelError, check};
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
pub struct Generator {
    /// Efficiency `eta_g` [-] (spec [R3]: 0.96).
    pub efficiency: f64,
}

impl Default for Generator {
    fn default() -> Self {
        Self { efficiency: 0.96 }
    }
}

impl Generator {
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
    pub fn max_output_w(&self, engine: &Engine) -> f64 {
        self.efficiency * engine.max_power_w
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
pub struct DcDc {
    /// Efficiency `eta_dc` [-] (spec: 0.96).
    pub efficiency: f64,
}

impl Default for DcDc {
    fn default() -> Self {
        Self { efficiency: 0.96 }
    }
}

impl DcDc {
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
pub struct Inverter {
    /// Efficiency `eta_i` [-] (spec: 0.96).
    pub efficiency: f64,
}

impl Default for Inverter {
    fn default() -> Self {
        Self { efficiency: 0.96 }
    }
}

impl Inverter {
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
pub struct Transmission {
    /// Efficiency `eta_t` [-], tyre losses included (spec: 0.85).
    pub efficiency: f64,
    /// Motor speed per vehicle speed `tau` [rad/m], `omega = tau u`
    /// (spec: 9 rad/m, paper eq. 11).
    pub speed_ratio_radpm: f64,
}

impl Default for Transmission {
    fn default() -> Self {
        Self {
            efficiency: 0.85,
            speed_ratio_radpm: 9.0,
        }
    }
}

impl Transmission {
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
pub struct Brakes {
    /// Share `r_b` [-] of the braking force on the front axle (spec: 0.60).
    pub front_share: f64,
}

impl Default for Brakes {
    fn default() -> Self {
        Self { front_share: 0.6 }
    }
}

impl Brakes {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converters_far_from_zero() {
        let eps = 500.0;
        // DC/DC, discharging 10 kW on the link needs ~10/0.96 = 10.4167 kW
        // from the cells; charging 10 kW stores ~9.6 kW.
        let d = DcDc::default();
        assert!((d.battery_side::<f64>(1e6, eps) / (1e6 / 0.96) - 1.0).abs() < 1e-6);
        assert!((d.battery_side::<f64>(-1e6, eps) / (-0.96e6) - 1.0).abs() < 1e-6);
        // inverter, transmission: forward eta x, backward x/eta
        let i = Inverter::default();
        assert!((i.output::<f64>(1e6, eps) / 0.96e6 - 1.0).abs() < 1e-6);
        let t = Transmission::default();
        assert!((t.output::<f64>(-1e6, eps) / (-1e6 / 0.85) - 1.0).abs() < 1e-6);
        assert_eq!(t.motor_speed::<f64>(10.0), 90.0);
        assert_eq!(Rectifier::default().output::<f64>(1000.0), 960.0);
        let g = Generator::default();
        assert_eq!(g.max_output_w(&Engine::default()), 120e3);
        assert!((g.engine_power::<f64>(96e3) - 100e3).abs() < 1e-9);
    }

    #[test]
    fn brake_split() {
        let b = Brakes::default();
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
