//! Chassis parameters (`[chassis]`, spec section 2).

use serde::{Deserialize, Serialize};

use crate::error::{ModelError, check};

/// Rigid-body and aerodynamic parameters of the car.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Chassis {
    /// Mass `m` [kg] (spec: 1050).
    pub mass_kg: f64,
    /// Height `h` of the centre of gravity \[m\] (spec: 0.450).
    pub cog_height_m: f64,
    /// Distance `a` from the centre of gravity to the front axle \[m\] (spec: 1.150).
    pub cog_to_front_axle_m: f64,
    /// Distance `b` from the centre of gravity to the rear axle \[m\] (spec: 1.000).
    pub cog_to_rear_axle_m: f64,
    /// Yaw inertia `I_z` [kg m^2] (spec: 800).
    pub yaw_inertia_kgm2: f64,
    /// Drag factor `c_D = rho C_D A / 2` [kg/m], drag force `c_D u^2` (spec: 0.378).
    pub drag_factor_kgpm: f64,
    /// Vehicle width `w_car` \[m\] (spec [R2]: 1.8).
    pub width_m: f64,
    /// Gravitational acceleration `g` [m/s^2] (spec: 9.81).
    pub gravity_mps2: f64,
}

impl Default for Chassis {
    fn default() -> Self {
        Self {
            mass_kg: 1050.0,
            cog_height_m: 0.450,
            cog_to_front_axle_m: 1.150,
            cog_to_rear_axle_m: 1.000,
            yaw_inertia_kgm2: 800.0,
            drag_factor_kgpm: 0.378,
            width_m: 1.8,
            gravity_mps2: 9.81,
        }
    }
}

impl Chassis {
    /// Checks the parameters.
    pub fn validate(&self, section: &str) -> Result<(), ModelError> {
        check::positive(section, "mass_kg", self.mass_kg)?;
        check::non_negative(section, "cog_height_m", self.cog_height_m)?;
        check::positive(section, "cog_to_front_axle_m", self.cog_to_front_axle_m)?;
        check::positive(section, "cog_to_rear_axle_m", self.cog_to_rear_axle_m)?;
        check::positive(section, "yaw_inertia_kgm2", self.yaw_inertia_kgm2)?;
        check::non_negative(section, "drag_factor_kgpm", self.drag_factor_kgpm)?;
        check::non_negative(section, "width_m", self.width_m)?;
        check::positive(section, "gravity_mps2", self.gravity_mps2)
    }

    /// Wheelbase `a + b` \[m\].
    pub fn wheelbase_m(&self) -> f64 {
        self.cog_to_front_axle_m + self.cog_to_rear_axle_m
    }

    /// Static axle loads `(N_f, N_r)` [N]: `(b m g, a m g) / (a + b)`.
    pub fn static_loads_n(&self) -> (f64, f64) {
        let w = self.mass_kg * self.gravity_mps2 / self.wheelbase_m();
        (w * self.cog_to_rear_axle_m, w * self.cog_to_front_axle_m)
    }
}
