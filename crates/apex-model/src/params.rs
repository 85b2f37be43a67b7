//! The car: every parameter of the reference problem (spec section 2),
//! grouped by component, with TOML input and output.
//!
//! A car file has one table per component:
//!
//! ```toml
//! [chassis]       # Chassis: mass_kg, cog_height_m, ...
//! [tyres.front]   # type = "Linear" | "MagicFormula" | "LoadSensitive" | "Blend"
//! [tyres.rear]
//! [engine]        # max_power_w
//! [generator]     # type = "ConstantEfficiency": efficiency
//! [rectifier]     # efficiency
//! [battery]       # type = "Shepherd" | "Disabled"
//! [dcdc]          # type = "ConstantEfficiency": efficiency
//! [inverter]      # type = "ConstantEfficiency": efficiency
//! [motor]         # type = "DqPms" | "ConstantEfficiency"
//! [transmission]  # type = "FixedRatio": efficiency, speed_ratio_radpm
//! [brakes]        # type = "FixedSplit": front_share
//! [numerics]      # smoothing_w, regularisation, point_mass_regularisation
//! ```
//!
//! A field left out of a component's table takes its variant's default (the
//! variant its `type` names, or the spec's car's when there is no `type`);
//! an unknown field is an error naming it.

use serde::{Deserialize, Serialize};

use crate::components::{
    BatteryModel, BatterySpec, BrakesSpec, Chassis, ConstantEfficiencyDcDc,
    ConstantEfficiencyGenerator, ConstantEfficiencyInverter, DcDcModel, DcDcSpec, DqPms, Engine,
    FixedRatioTransmission, FixedSplitBrakes, GeneratorSpec, InverterSpec, MotorSpec, Rectifier,
    ShepherdBattery, TransmissionSpec, Tyres,
};
use crate::error::{ModelError, check};

/// Numerical choices that are not physics: smoothing and regularisation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Numerics {
    /// Smoothing width `eps` [W] of `flow` and `smin` (spec [R8]: 500 W).
    pub smoothing_w: f64,
    /// Weight `r` [-] of the single-track regularisation (spec [R14]: 1e-3):
    /// `l = r (omega_delta^2 + (j_g^2 + j_b^2 + j_h^2) / 100) t'`.
    pub regularisation: f64,
    /// Weight [-] of the optional point-mass running cost
    /// `l = w ((F_x / (mu m g))^2 + (a_y / (mu g))^2) t'` (default 0: the
    /// point mass minimises the lap time alone).
    pub point_mass_regularisation: f64,
    /// Bound on a tyre's `|slip|` in the single-track models, as a fraction
    /// [-] of its peak slip ([`crate::TyreModel::peak_slip`]; tyres without
    /// a peak, as the spec's linear ones, are not bounded). Default 0.95,
    /// where the Magic Formula's force is 99.96 % of its peak: beyond the
    /// peak lies a flat region with local optima, and at the peak itself
    /// the friction ellipse, whose gradient in the slip vanishes there, is
    /// active with the bound and the solver stalls (docs/performance.md,
    /// "nonlinear tyres"). `inf`: no bound.
    pub slip_limit_of_peak: f64,
}

impl Default for Numerics {
    fn default() -> Self {
        Self {
            smoothing_w: 500.0,
            regularisation: 1e-3,
            point_mass_regularisation: 0.0,
            slip_limit_of_peak: 0.95,
        }
    }
}

impl Numerics {
    /// Checks the parameters.
    pub fn validate(&self, section: &str) -> Result<(), ModelError> {
        check::positive(section, "smoothing_w", self.smoothing_w)?;
        check::non_negative(section, "regularisation", self.regularisation)?;
        check::non_negative(
            section,
            "point_mass_regularisation",
            self.point_mass_regularisation,
        )?;
        if self.slip_limit_of_peak.is_nan() || self.slip_limit_of_peak <= 0.0 {
            return Err(ModelError::invalid(
                format!("{section}.slip_limit_of_peak"),
                self.slip_limit_of_peak,
                "must be positive (inf: no bound)",
            ));
        }
        Ok(())
    }
}

/// All parameters of the car. `Car::default()` is the spec's car (section 2)
/// with the d-q motor and the battery enabled.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Car {
    /// Mass, geometry, inertia, drag.
    pub chassis: Chassis,
    /// Front and rear tyres.
    pub tyres: Tyres,
    /// Engine.
    pub engine: Engine,
    /// Generator.
    pub generator: Box<dyn GeneratorSpec>,
    /// Rectifier.
    pub rectifier: Rectifier,
    /// Battery (`type = "Shepherd"` or `"Disabled"`).
    pub battery: Box<dyn BatterySpec>,
    /// DC/DC converter.
    pub dcdc: Box<dyn DcDcSpec>,
    /// Inverter.
    pub inverter: Box<dyn InverterSpec>,
    /// Traction motor (`type = "DqPms"` or `"ConstantEfficiency"`).
    pub motor: Box<dyn MotorSpec>,
    /// Transmission.
    pub transmission: Box<dyn TransmissionSpec>,
    /// Brakes.
    pub brakes: Box<dyn BrakesSpec>,
    /// Smoothing and regularisation.
    pub numerics: Numerics,
}

/// Equal when their TOML forms are (every section, the `type`-tagged ones
/// with their variant).
impl PartialEq for Car {
    fn eq(&self, o: &Self) -> bool {
        toml::Value::try_from(self).ok() == toml::Value::try_from(o).ok()
    }
}

impl Default for Car {
    fn default() -> Self {
        Self {
            chassis: Chassis::default(),
            tyres: Tyres::default(),
            engine: Engine::default(),
            generator: Box::new(ConstantEfficiencyGenerator::default()),
            rectifier: Rectifier::default(),
            battery: Box::new(ShepherdBattery::default()),
            dcdc: Box::new(ConstantEfficiencyDcDc::default()),
            inverter: Box::new(ConstantEfficiencyInverter::default()),
            motor: Box::new(DqPms::default()),
            transmission: Box::new(FixedRatioTransmission::default()),
            brakes: Box::new(FixedSplitBrakes::default()),
            numerics: Numerics::default(),
        }
    }
}

impl Car {
    /// Rejects physically impossible values; the error names the field
    /// (e.g. `chassis.mass_kg`) and the value.
    pub fn validate(&self) -> Result<(), ModelError> {
        self.chassis.validate("chassis")?;
        self.tyres.front.validate("tyres.front")?;
        self.tyres.rear.validate("tyres.rear")?;
        self.engine.validate("engine")?;
        self.generator.validate("generator")?;
        self.rectifier.validate("rectifier")?;
        self.battery.validate("battery")?;
        self.dcdc.validate("dcdc")?;
        self.inverter.validate("inverter")?;
        self.motor.validate("motor")?;
        self.transmission.validate("transmission")?;
        self.brakes.validate("brakes")?;
        self.numerics.validate("numerics")?;
        // The protective power bound must keep the battery current real in
        // the whole charge window ([R16]): E_b(Q_lo)^2 > 4 R_b P_bl,max.
        if let Some(b) = self.battery.as_any().downcast_ref::<ShepherdBattery>() {
            let e_lo: f64 = b.open_circuit_voltage(b.charge_window_c().0);
            let p_bl = b.max_power_w / self.dcdc.build().nominal_efficiency();
            if e_lo * e_lo <= 4.0 * b.internal_resistance_ohm * p_bl {
                return Err(ModelError::invalid(
                    "battery.max_power_w",
                    b.max_power_w,
                    format!(
                        "too large: the battery current has no real value at the bottom of the \
                         charge window above {:.0} W on the DC-link side",
                        e_lo * e_lo / (4.0 * b.internal_resistance_ohm)
                            * self.dcdc.build().nominal_efficiency()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The car with every component that names a simpler relative it
    /// continues from (`continues_from` of its description, e.g.
    /// [`TyreSpec::continues_from`](crate::TyreSpec::continues_from))
    /// replaced by it; `None` when no component names one (the spec's car).
    pub fn simpler_relative(&self) -> Option<Car> {
        let mut car = self.clone();
        let mut any = false;
        macro_rules! relative {
            ($($field:expr),*) => {$(
                if let Some(r) = $field.continues_from() {
                    $field = r;
                    any = true;
                }
            )*};
        }
        relative!(
            car.tyres.front,
            car.tyres.rear,
            car.generator,
            car.battery,
            car.dcdc,
            car.inverter,
            car.motor,
            car.transmission,
            car.brakes
        );
        any.then_some(car)
    }

    /// The car whose tyres that name a simpler relative are the blend
    /// `(1 - weight) relative + weight tyre` ([`BlendedTyre`](crate::components::BlendedTyre));
    /// `None` when no tyre names one.
    pub fn with_blended_tyres(&self, weight: f64) -> Option<Car> {
        let mut car = self.clone();
        let mut any = false;
        for tyre in [&mut car.tyres.front, &mut car.tyres.rear] {
            if let Some(simple) = tyre.continues_from() {
                *tyre = Box::new(crate::components::BlendedTyre {
                    simple,
                    full: tyre.clone(),
                    weight,
                });
                any = true;
            }
        }
        any.then_some(car)
    }

    /// Parses a car from TOML text and validates it.
    pub fn from_toml_str(text: &str) -> Result<Self, ModelError> {
        Self::parse(text, None)
    }

    /// Reads a car file and validates it.
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<Self, ModelError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|error| ModelError::Io {
            path: path.display().to_string(),
            error,
        })?;
        Self::parse(&text, Some(path.display().to_string()))
    }

    fn parse(text: &str, origin: Option<String>) -> Result<Self, ModelError> {
        // Straight from the text first, so that an error names its line; a
        // component table without `type` then gets the default car's variant.
        let car: Car = match toml::from_str(text) {
            Ok(car) => car,
            Err(error) => {
                let typed = toml::from_str::<toml::Table>(text)
                    .ok()
                    .and_then(|mut table| {
                        Self::fill_variant_tags(&mut table);
                        table.try_into::<Car>().ok()
                    });
                let Some(car) = typed else {
                    return Err(match crate::locate::field_error(text, &error) {
                        Some(at) => ModelError::Field { origin, at },
                        None => ModelError::Parse { origin, error },
                    });
                };
                car
            }
        };
        car.validate()?;
        Ok(car)
    }

    /// Gives every component table of `table` that has no `type` the variant
    /// of the default car's (`[motor]` without `type` is a `DqPms`).
    pub fn fill_variant_tags(table: &mut toml::Table) {
        fn fill(table: &mut toml::Table, defaults: &toml::Table) {
            for (key, default) in defaults {
                let (Some(toml::Value::Table(sub)), toml::Value::Table(dsub)) =
                    (table.get_mut(key), default)
                else {
                    continue;
                };
                if let (false, Some(tag)) = (sub.contains_key("type"), dsub.get("type")) {
                    sub.insert("type".into(), tag.clone());
                }
                fill(sub, dsub);
            }
        }
        if let Ok(defaults) = toml::Table::try_from(Car::default()) {
            fill(table, &defaults);
        }
    }

    /// The car as TOML text (every field written; reads back to an equal car).
    pub fn to_toml_string(&self) -> Result<String, ModelError> {
        Ok(toml::to_string(self)?)
    }

    /// Writes the car file.
    pub fn save(&self, path: impl AsRef<std::path::Path>) -> Result<(), ModelError> {
        let path = path.as_ref();
        std::fs::write(path, self.to_toml_string()?).map_err(|error| ModelError::Io {
            path: path.display().to_string(),
            error,
        })
    }
}
