//! The one registry of vehicle models: each model's name, description,
//! battery, default homotopy and how it is built from a car.
//!
//! Everything that names a model (the CLI's `--model` values and its help,
//! manifest validation and its "expected one of ..." messages, the stage
//! names of a homotopy) reads this registry. apex registers its own models
//! ([`builtin_models`]); another crate adds its own with [`register_model`]
//! before the CLI or a manifest reads the registry (its binary calls it
//! first; docs/extending.md).
//!
//! | name | model | motor | battery |
//! |---|---|---|---|
//! | `pm` | point mass (spec section 8) | | none |
//! | `st` | single track (spec sections 5-7) | the car's | on/off |
//! | `st-ce` | single track | constant efficiency (from the car's nominal efficiency) | on/off |
//! | `st-dq` | single track, the reference model | d-q PMS | on/off |
//!
//! A model with [`ModelEntry::wide_stage`] also has the stage `NAME-wide`:
//! the same model with the one-way efficiencies smoothed
//! [`WIDE_SMOOTHING_FACTOR`] times wider, a continuation step before it;
//! and `NAME-simple-wide`, that stage for the car's simpler relative
//! ([`Car::simpler_relative`]: the Magic Formula tyres' linear tyres), which
//! [`ModelChoice::default_homotopy_for`] puts before `NAME-wide` for a car
//! that has one.

use std::fmt;
use std::sync::{Arc, RwLock};

use crate::components::{
    ConstantEfficiencyMotor, DisabledBattery, DqPms, MotorModel, MotorSpec, ShepherdBattery,
};
use crate::error::ModelError;
use crate::params::Car;
use crate::point_mass::PointMass;
use crate::single_track::SingleTrack;
use crate::vehicle::VehicleModel;

/// How much wider than the car's `smoothing_w` a `NAME-wide` stage smooths
/// the one-way efficiencies (the measurements behind 20 are in
/// docs/performance.md, "wide smoothing").
pub const WIDE_SMOOTHING_FACTOR: f64 = 20.0;

/// Builds a model from a car (the car as the model sees it).
pub type BuildFn = dyn Fn(&Car) -> Result<Box<dyn VehicleModel>, ModelError> + Send + Sync;
/// The car as a model sees it (e.g. with the model's motor imposed).
pub type CarFn = dyn Fn(&Car) -> Car + Send + Sync;

/// One vehicle model of the registry.
#[derive(Clone)]
pub struct ModelEntry {
    /// Name in manifests, `--model` and stage lists (`st-dq`).
    pub name: String,
    /// One line for `--help` and the docs.
    pub description: String,
    /// Whether the model can carry the battery (cases may switch it on or off).
    pub has_battery: bool,
    /// Whether the model has the `NAME-wide` continuation stage.
    pub wide_stage: bool,
    /// The homotopy when a case gives none, first stage to last (the last
    /// is the model itself), e.g. `qss, pm, st-dq-wide, st-dq`.
    pub default_homotopy: Vec<String>,
    /// The car as this model sees it (the identity unless the model
    /// imposes a component, as `st-dq` imposes the d-q motor).
    pub car: Arc<CarFn>,
    /// The model of a car (as [`car`](Self::car) gives it).
    pub build: Arc<BuildFn>,
}

impl fmt::Debug for ModelEntry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ModelEntry")
            .field("name", &self.name)
            .field("has_battery", &self.has_battery)
            .field("default_homotopy", &self.default_homotopy)
            .finish()
    }
}

impl ModelEntry {
    /// An entry whose default homotopy is `qss, pm`, then `NAME-wide` if
    /// `wide_stage`, then the model (`qss, pm` alone for the point mass).
    pub fn new(
        name: impl Into<String>,
        description: impl Into<String>,
        has_battery: bool,
        wide_stage: bool,
        build: impl Fn(&Car) -> Result<Box<dyn VehicleModel>, ModelError> + Send + Sync + 'static,
    ) -> Self {
        let name = name.into();
        let mut default_homotopy = vec!["qss".to_string(), "pm".to_string()];
        if name != "pm" {
            if wide_stage {
                default_homotopy.push(format!("{name}-wide"));
            }
            default_homotopy.push(name.clone());
        }
        Self {
            name,
            description: description.into(),
            has_battery,
            wide_stage,
            default_homotopy,
            car: Arc::new(Car::clone),
            build: Arc::new(build),
        }
    }

    /// The same entry seeing the car through `car` (e.g. imposing a motor).
    pub fn with_car(mut self, car: impl Fn(&Car) -> Car + Send + Sync + 'static) -> Self {
        self.car = Arc::new(car);
        self
    }

    /// The car as this model sees it, the battery switched on or off if
    /// `battery` says so and the model has one.
    pub fn car_for(&self, car: &Car, battery: Option<bool>) -> Car {
        match battery {
            Some(on) if self.has_battery => (self.car)(&with_battery(car, on)),
            _ => (self.car)(car),
        }
    }

    /// The same entry with another default homotopy.
    pub fn with_homotopy(mut self, stages: &[&str]) -> Self {
        self.default_homotopy = stages.iter().map(|s| s.to_string()).collect();
        self
    }

    /// The model of `car` with the battery switched `on` or off (ignored by
    /// a model without one).
    pub fn build_with_battery(
        &self,
        car: &Car,
        battery: bool,
    ) -> Result<Box<dyn VehicleModel>, ModelError> {
        (self.build)(&self.car_for(car, Some(battery)))
    }

    /// The model's states and controls (names, bounds), of the spec's car
    /// with the battery on.
    pub fn variables(&self) -> Result<(Vec<String>, Vec<String>), ModelError> {
        let m = self.build_with_battery(&Car::default(), true)?;
        let names = |v: &[crate::Variable]| v.iter().map(|v| v.name.to_string()).collect();
        Ok((names(m.states()), names(m.controls())))
    }
}

/// `car` with the battery switched on (a disabled battery becomes the
/// spec's Shepherd battery with its capacity and charge) or off (the
/// capacity and charge carry over to the disabled battery).
pub fn with_battery(car: &Car, on: bool) -> Car {
    let mut car = car.clone();
    let any = car.battery.as_any();
    if let (false, Some(b)) = (on, any.downcast_ref::<ShepherdBattery>()) {
        car.battery = Box::new(DisabledBattery {
            capacity_ah: b.capacity_ah,
            soc: b.soc_initial,
        });
    } else if let (true, Some(b)) = (on, any.downcast_ref::<DisabledBattery>()) {
        car.battery = Box::new(ShepherdBattery {
            capacity_ah: b.capacity_ah,
            soc_initial: b.soc,
            ..ShepherdBattery::default()
        });
    }
    car
}

/// `car` with the motor `motor` unless it already has one of that type.
fn with_motor<M: MotorSpec + Clone>(car: &Car, motor: impl FnOnce(f64) -> M) -> Car {
    let mut car = car.clone();
    if car.motor.as_any().downcast_ref::<M>().is_none() {
        car.motor = Box::new(motor(car.motor.build().nominal_efficiency()));
    }
    car
}

/// apex's own models, in the order of the table above.
pub fn builtin_models() -> Vec<ModelEntry> {
    let single_track = |car: &Car| -> Result<Box<dyn VehicleModel>, ModelError> {
        Ok(Box::new(SingleTrack::new(car)?))
    };
    vec![
        ModelEntry::new(
            "pm",
            "point mass: speed, offset and heading; no yaw, no load transfer, engine only",
            false,
            false,
            |car: &Car| -> Result<Box<dyn VehicleModel>, ModelError> {
                Ok(Box::new(PointMass::new(car)?))
            },
        ),
        ModelEntry::new(
            "st",
            "single track with load transfer, every component as the car gives it",
            true,
            true,
            single_track,
        ),
        ModelEntry::new(
            "st-ce",
            "single track with a constant-efficiency motor",
            true,
            true,
            single_track,
        )
        .with_car(|car| with_motor(car, |efficiency| ConstantEfficiencyMotor { efficiency })),
        ModelEntry::new(
            "st-dq",
            "single track with the d-q PMS motor and its current and voltage limits (the reference model)",
            true,
            true,
            single_track,
        )
        .with_car(|car| {
            with_motor(car, |nominal_efficiency| DqPms {
                nominal_efficiency,
                ..DqPms::default()
            })
        }),
    ]
}

fn registry() -> &'static RwLock<Vec<ModelEntry>> {
    static REGISTRY: std::sync::OnceLock<RwLock<Vec<ModelEntry>>> = std::sync::OnceLock::new();
    REGISTRY.get_or_init(|| RwLock::new(builtin_models()))
}

/// Adds a model; a name already taken (or ending in `-wide` or `-simple`,
/// or `qss`) is an error.
pub fn register_model(entry: ModelEntry) -> Result<(), ModelError> {
    let mut models = registry().write().unwrap_or_else(|e| e.into_inner());
    let taken = models.iter().any(|m| {
        m.name == entry.name || (m.wide_stage && format!("{}-wide", m.name) == entry.name)
    });
    let reserved = entry.name == "qss"
        || entry.name.ends_with("-wide")
        || entry.name.ends_with("-simple")
        || entry.name.is_empty();
    if taken || reserved {
        return Err(ModelError::invalid(
            "model.name",
            f64::NAN,
            format!("the model name '{}' is taken or reserved", entry.name),
        ));
    }
    models.push(entry);
    Ok(())
}

/// Every registered model, apex's first.
pub fn models() -> Vec<ModelEntry> {
    registry().read().unwrap_or_else(|e| e.into_inner()).clone()
}

/// The names of the registered models.
pub fn model_names() -> Vec<String> {
    models().into_iter().map(|m| m.name).collect()
}

/// The model called `name`; an unknown name is an error listing the known ones.
pub fn model(name: &str) -> Result<ModelEntry, ModelError> {
    let models = registry().read().unwrap_or_else(|e| e.into_inner());
    if let Some(m) = models.iter().find(|m| m.name == name) {
        return Ok(m.clone());
    }
    Err(ModelError::UnknownModel {
        name: name.to_string(),
        valid: models
            .iter()
            .map(|m| m.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
    })
}

/// A model name with an optional `-battery` / `-nobattery` suffix
/// (`st-dq-nobattery`): the entry and the car it sees.
pub fn resolve(name: &str, car: &Car) -> Result<(ModelEntry, Car), ModelError> {
    let (base, battery) = if let Some(b) = name.strip_suffix("-nobattery") {
        (b, Some(false))
    } else if let Some(b) = name.strip_suffix("-battery") {
        (b, Some(true))
    } else {
        (name, None)
    };
    let entry = model(base)?;
    if battery.is_some() && !entry.has_battery {
        return Err(ModelError::UnknownModel {
            name: name.to_string(),
            valid: format!("{base} (it has no battery to switch)"),
        });
    }
    let car = entry.car_for(car, battery);
    Ok((entry, car))
}

/// The model `name` (with an optional battery suffix, see [`resolve`]) of `car`.
pub fn build(name: &str, car: &Car) -> Result<Box<dyn VehicleModel>, ModelError> {
    let (entry, car) = resolve(name, car)?;
    (entry.build)(&car)
}

/// A registered model, by name: what a case or a stage solves.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ModelChoice(String);

impl ModelChoice {
    /// The model called `name`; an unknown name is an error listing the
    /// registered ones.
    pub fn parse(name: &str) -> Result<Self, ModelError> {
        model(name).map(|m| Self(m.name))
    }

    /// Every registered model, apex's first.
    pub fn all() -> Vec<Self> {
        model_names().into_iter().map(Self).collect()
    }

    /// The name used in manifests, `--model` and file names.
    pub fn name(&self) -> &str {
        &self.0
    }

    /// The registry's entry (the registry never forgets a model).
    pub fn entry(&self) -> ModelEntry {
        model(&self.0).expect("a ModelChoice names a registered model")
    }

    /// Whether the model carries a battery that can be switched on or off.
    pub fn has_battery(&self) -> bool {
        self.entry().has_battery
    }

    /// The homotopy when a case gives none, ending with this model (for
    /// any car: [`default_homotopy_for`](Self::default_homotopy_for) adds
    /// the stages a car's components ask for).
    pub fn default_homotopy(&self) -> Vec<Stage> {
        self.entry()
            .default_homotopy
            .iter()
            .map(|s| Stage::parse(s).expect("a registered homotopy names registered stages"))
            .collect()
    }

    /// The default homotopy for `car`: for a car with a simpler relative
    /// ([`Car::simpler_relative`], as the model sees the car), each
    /// `NAME-wide` stage is preceded by `NAME-simple-wide`, which solves the
    /// relative first (the Magic Formula tyres from the linear tyres of
    /// their cornering stiffness; docs/performance.md, "nonlinear tyres").
    /// The spec's car has none: its homotopy is [`default_homotopy`](Self::default_homotopy).
    pub fn default_homotopy_for(&self, car: &Car) -> Vec<Stage> {
        let stages = self.default_homotopy();
        let entry = self.entry();
        if entry.car_for(car, None).simpler_relative().is_none() {
            return stages;
        }
        let mut out = Vec::with_capacity(stages.len() + 1);
        for stage in stages {
            if let Stage::WideSmoothing(m) = &stage {
                out.push(Stage::SimplerWide(m.clone()));
            }
            out.push(stage);
        }
        out
    }
}

impl fmt::Display for ModelChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl serde::Serialize for ModelChoice {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.0)
    }
}

impl<'de> serde::Deserialize<'de> for ModelChoice {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        Self::parse(&name).map_err(serde::de::Error::custom)
    }
}

/// One stage of a homotopy, by name: the quasi-steady-state guess, a
/// model, or a model's wide-smoothing stage.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Quasi-steady-state speed profile (no NLP: the initial guess).
    Qss,
    /// A full solve of the model.
    Model(ModelChoice),
    /// The model with the one-way efficiencies smoothed
    /// [`WIDE_SMOOTHING_FACTOR`] times wider than the car's `smoothing_w`.
    /// Followed by the same model, it is solved to the full tolerance and
    /// that stage starts from its solution at the end of the barrier path:
    /// the sharp kinks make the Newton matrices slightly indefinite where a
    /// power flow crosses zero, and from the smooth solution the sharp
    /// problem is a few Newton steps away (docs/performance.md).
    WideSmoothing(ModelChoice),
    /// [`WideSmoothing`](Self::WideSmoothing) of the car's simpler relative
    /// ([`Car::simpler_relative`]; the car itself when it has none), solved
    /// to the intermediate tolerance before the wide stage of the car.
    SimplerWide(ModelChoice),
}

impl Stage {
    /// Parses a stage name against the registry (`qss`, a model's name, or
    /// `NAME-wide` of a model that has one); an unknown name is an error
    /// listing the accepted ones.
    pub fn parse(name: &str) -> Result<Self, ModelError> {
        if name == "qss" {
            return Ok(Stage::Qss);
        }
        let models = models();
        if models.iter().any(|m| m.name == name) {
            return Ok(Stage::Model(ModelChoice(name.to_string())));
        }
        if let Some(base) = name.strip_suffix("-simple-wide")
            && models.iter().any(|m| m.name == base && m.wide_stage)
        {
            return Ok(Stage::SimplerWide(ModelChoice(base.to_string())));
        }
        if let Some(base) = name.strip_suffix("-wide")
            && models.iter().any(|m| m.name == base && m.wide_stage)
        {
            return Ok(Stage::WideSmoothing(ModelChoice(base.to_string())));
        }
        Err(ModelError::UnknownStage {
            name: name.to_string(),
            valid: stage_names().join(", "),
        })
    }

    /// The stage's name.
    pub fn name(&self) -> String {
        match self {
            Stage::Qss => "qss".to_string(),
            Stage::Model(m) => m.name().to_string(),
            Stage::WideSmoothing(m) => format!("{m}-wide"),
            Stage::SimplerWide(m) => format!("{m}-simple-wide"),
        }
    }

    /// The model the stage solves (`None` for `qss`).
    pub fn model(&self) -> Option<&ModelChoice> {
        match self {
            Stage::Qss => None,
            Stage::Model(m) | Stage::WideSmoothing(m) | Stage::SimplerWide(m) => Some(m),
        }
    }
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

/// Every accepted stage name: `qss`, each model, each `NAME-wide` and
/// `NAME-simple-wide`.
pub fn stage_names() -> Vec<String> {
    let models = models();
    let mut names = vec!["qss".to_string()];
    names.extend(models.iter().map(|m| m.name.clone()));
    for suffix in ["wide", "simple-wide"] {
        names.extend(
            models
                .iter()
                .filter(|m| m.wide_stage)
                .map(|m| format!("{}-{suffix}", m.name)),
        );
    }
    names
}

/// The registry as a Markdown table (for `--help` and the docs).
pub fn models_table() -> String {
    let mut out =
        String::from("| model | battery | default homotopy | description |\n|---|---|---|---|\n");
    for m in models() {
        out.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            m.name,
            if m.has_battery { "on/off" } else { "none" },
            m.default_homotopy.join(" -> "),
            m.description
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_homotopies_go_through_the_point_mass_and_the_wide_stage() {
        assert_eq!(
            model("st-dq").unwrap().default_homotopy,
            ["qss", "pm", "st-dq-wide", "st-dq"]
        );
        assert_eq!(
            model("st-ce").unwrap().default_homotopy,
            ["qss", "pm", "st-ce-wide", "st-ce"]
        );
        assert_eq!(model("pm").unwrap().default_homotopy, ["qss", "pm"]);
        let m = |n| ModelChoice::parse(n).unwrap();
        assert_eq!(
            m("st-dq").default_homotopy(),
            [
                Stage::Qss,
                Stage::Model(m("pm")),
                Stage::WideSmoothing(m("st-dq")),
                Stage::Model(m("st-dq"))
            ]
        );
    }

    #[test]
    fn a_car_with_simpler_relatives_continues_from_them() {
        let m = |n| ModelChoice::parse(n).unwrap();
        let spec = Car::default();
        assert_eq!(
            m("st-dq").default_homotopy_for(&spec),
            m("st-dq").default_homotopy()
        );
        let mut mf = Car::default();
        mf.tyres.rear = Box::new(crate::components::MagicFormulaTyre::default());
        let names: Vec<String> = m("st-dq")
            .default_homotopy_for(&mf)
            .iter()
            .map(Stage::name)
            .collect();
        assert_eq!(
            names,
            ["qss", "pm", "st-dq-simple-wide", "st-dq-wide", "st-dq"]
        );
        assert_eq!(
            m("pm").default_homotopy_for(&mf),
            m("pm").default_homotopy()
        );
        let mut named = model("pm").unwrap();
        named.name = "st-dq-simple".into();
        assert!(register_model(named).is_err());
    }

    #[test]
    fn names_parse_and_unknown_ones_list_the_known() {
        for name in stage_names() {
            assert_eq!(Stage::parse(&name).unwrap().name(), name);
        }
        assert!(Stage::parse("pm-wide").is_err());
        let e = model("st-xx").unwrap_err().to_string();
        assert!(
            e.contains("st-xx") && e.contains("st-dq") && e.contains("pm"),
            "{e}"
        );
        assert!(register_model(model("pm").unwrap()).is_err());
    }

    #[test]
    fn models_impose_their_motor_and_carry_the_battery_switch() {
        let car = Car::default();
        let dq = model("st-dq").unwrap();
        assert_eq!(
            dq.build_with_battery(&car, true).unwrap().states().len(),
            11
        );
        assert_eq!(
            dq.build_with_battery(&car, false).unwrap().states().len(),
            9
        );
        let ce = model("st-ce")
            .unwrap()
            .build_with_battery(&car, true)
            .unwrap();
        assert_eq!(ce.path_constraints().len(), 3);
        let pm = model("pm").unwrap().build_with_battery(&car, true).unwrap();
        assert_eq!(pm.states().len(), 4);
        let off = with_battery(&car, false);
        assert_eq!(with_battery(&off, true), car);
    }
}
