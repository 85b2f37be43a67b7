//! The series hybrid powertrain assembled from its components (spec
//! section 4, paper eqs. 1-13):
//!
//! ```text
//! engine -> generator -> rectifier --P_r--+
//!                                          +--(DC link)--> inverter --P_i--> motor --P_m--> transmission --P_t--> wheels (+ brakes P_h)
//! battery <-> DC/DC ----------------P_b---+
//! ```

use crate::components::{
    Battery, BatteryModel, DcDc, DcDcModel, Engine, Generator, GeneratorModel, Inverter,
    InverterModel, Motor, MotorModel, MotorOutput, Rectifier, Transmission, TransmissionModel,
};
use crate::params::Car;
use crate::scalar::Scalar;

/// The powertrain of a car, ready to evaluate.
#[derive(Clone, Debug, PartialEq)]
pub struct Powertrain {
    /// Engine.
    pub engine: Engine,
    /// Generator.
    pub generator: Generator,
    /// Rectifier.
    pub rectifier: Rectifier,
    /// DC/DC converter.
    pub dcdc: DcDc,
    /// Inverter.
    pub inverter: Inverter,
    /// Motor.
    pub motor: Motor,
    /// Transmission.
    pub transmission: Transmission,
    /// Battery.
    pub battery: Battery,
    /// Smoothing width `eps` [W] of the one-way efficiencies.
    pub eps: f64,
}

/// Powers from the DC link to the wheels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Traction<S> {
    /// Inverter output `P_i` [W].
    pub p_i: S,
    /// Motor output (shaft power, electrical state).
    pub motor: MotorOutput<S>,
    /// Transmission output `P_t` [W] (wheel power before the brakes).
    pub p_t: S,
}

impl Powertrain {
    /// The powertrain of `car` (which should be validated).
    pub fn from_car(car: &Car) -> Self {
        Self {
            engine: car.engine.clone(),
            generator: car.generator.build(),
            rectifier: car.rectifier.clone(),
            dcdc: car.dcdc.build(),
            inverter: car.inverter.build(),
            motor: car.motor.build(),
            transmission: car.transmission.build(),
            battery: car.battery.build(),
            eps: car.numerics.smoothing_w,
        }
    }

    /// Power into the inverter `P_r + P_b = eta_r P_g + P_b` [W] (spec [R11]).
    #[inline]
    pub fn dc_link_power<S: Scalar>(&self, p_g: S, p_b: S) -> S {
        self.rectifier.output(p_g) + p_b
    }

    /// From the DC-link power `p_dc` [W] to the wheels at speed `u` [m/s].
    #[inline]
    pub fn traction<S: Scalar>(&self, p_dc: S, u: S) -> Traction<S> {
        let p_i = self.inverter.output(p_dc, self.eps);
        let omega = self.transmission.motor_speed(u);
        let motor = self.motor.evaluate(p_i, omega, self.eps);
        let p_t = self.transmission.output(motor.p_m, self.eps);
        Traction { p_i, motor, p_t }
    }

    /// Battery current `i_b` [A] at charge `q` [C] for DC-link side battery
    /// power `p_b` [W] (spec [R9], [R16]).
    #[inline]
    pub fn battery_current<S: Scalar>(&self, q: S, p_b: S) -> S {
        self.battery
            .current(q, self.dcdc.battery_side(p_b, self.eps))
    }

    /// Upper bound of the generator power `eta_g P_e,max` [W].
    pub fn max_generator_power_w(&self) -> f64 {
        self.generator.max_output_w(self.engine.max_power_w)
    }

    /// The point mass's wheel power limit (spec section 8):
    /// `P_w,max = eta_g eta_r eta_i eta_m eta_t P_e,max` [W], engine only,
    /// constant efficiencies (`eta_m` from [`MotorModel::nominal_efficiency`]).
    pub fn point_mass_power_limit_w(&self) -> f64 {
        self.generator.nominal_efficiency()
            * self.rectifier.efficiency
            * self.inverter.nominal_efficiency()
            * self.motor.nominal_efficiency()
            * self.transmission.nominal_efficiency()
            * self.engine.max_power_w
    }
}
