//! The car description: defaults, TOML round trip, strict reading,
//! validation and model choice by name.

use apex_model::components::{
    ConstantEfficiencyMotor, DisabledBattery, MagicFormulaTyre, ShepherdBattery,
};
use apex_model::{BatteryModel, BatterySpec, Car, ModelError};

fn default_text() -> String {
    Car::default().to_toml_string().unwrap()
}

fn err_of(text: &str) -> String {
    Car::from_toml_str(text).unwrap_err().to_string()
}

#[test]
fn default_is_the_spec_car() {
    let c = Car::default();
    assert_eq!(c.chassis.mass_kg, 1050.0);
    assert_eq!(c.chassis.cog_height_m, 0.45);
    assert_eq!(c.chassis.drag_factor_kgpm, 0.378);
    assert_eq!(c.engine.max_power_w, 125e3);
    let t = apex_model::TransmissionModel::motor_speed(&c.transmission.build(), 1.0);
    assert_eq!(t, 9.0);
    let b = c.battery.build();
    assert_eq!(b.capacity_c(), 36000.0);
    assert_eq!(b.charge_window_c(), (7200.0, 32400.0));
    assert_eq!(c.numerics.smoothing_w, 500.0);
    assert_eq!(c.numerics.regularisation, 1e-3);
    c.validate().unwrap();
}

#[test]
fn toml_round_trip() {
    let text = default_text();
    assert!(text.contains("type = \"DqPms\""), "{text}");
    assert!(text.contains("type = \"Shepherd\""));
    assert!(text.contains("type = \"Linear\""));
    let back = Car::from_toml_str(&text).unwrap();
    assert_eq!(back, Car::default());
    assert_eq!(back.to_toml_string().unwrap(), text);

    // other variants round-trip too
    let mut c = Car {
        motor: Box::new(ConstantEfficiencyMotor { efficiency: 0.9 }),
        battery: Box::new(DisabledBattery::default()),
        ..Default::default()
    };
    c.tyres.rear = Box::new(MagicFormulaTyre::default());
    c.chassis.mass_kg = 1234.5;
    let back = Car::from_toml_str(&c.to_toml_string().unwrap()).unwrap();
    assert_eq!(back, c);
    assert_ne!(back, Car::default());

    // and through a file
    let dir = std::env::temp_dir().join(format!("apex-model-car-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("car.toml");
    c.save(&path).unwrap();
    assert_eq!(Car::load(&path).unwrap(), c);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The workbench applies overrides by merging TOML values into the default.
#[test]
fn overrides_merge_into_the_default_value() {
    let mut v = toml::Value::try_from(Car::default()).unwrap();
    v["chassis"]["mass_kg"] = toml::Value::Float(1100.0);
    v["motor"] = toml::Value::try_from(ConstantEfficiencyMotor { efficiency: 0.93 }).unwrap();
    // typetag adds the tag when serialising through the trait object only
    v["motor"].as_table_mut().unwrap().insert(
        "type".into(),
        toml::Value::String("ConstantEfficiency".into()),
    );
    let c: Car = v.try_into().unwrap();
    c.validate().unwrap();
    assert_eq!(c.chassis.mass_kg, 1100.0);
    assert!(apex_model::MotorModel::limits(&c.motor.build()).is_empty());
}

#[test]
fn unknown_field_is_named() {
    let text = default_text().replace("mass_kg = 1050.0", "mass_kg = 1050.0\nmass_lb = 2314.9");
    let e = err_of(&text);
    assert!(e.contains("mass_lb"), "{e}");
    // inside a type-tagged section as well
    let text = default_text().replace("rotor_flux_wb = 0.2", "rotor_flux_wb = 0.2\nflux = 1.0");
    let e = err_of(&text);
    assert!(e.contains("flux"), "{e}");
    // an unknown section
    let e = err_of(&(default_text() + "\n[aero]\ncl = 1.0\n"));
    assert!(e.contains("aero"), "{e}");
}

#[test]
fn missing_fields_take_the_variants_defaults() {
    // a field left out of a section takes the default
    let text = default_text().replace("cog_height_m = 0.45\n", "");
    assert_eq!(Car::from_toml_str(&text).unwrap(), Car::default());
    // a car file may give only what it changes
    let c = Car::from_toml_str("[chassis]\nmass_kg = 1100.0\n").unwrap();
    assert_eq!(c.chassis.mass_kg, 1100.0);
    assert_eq!(c.chassis.cog_height_m, 0.45);
    // a table without `type` keeps the default variant
    let c = Car::from_toml_str("[motor]\nmax_current_a = 300.0\n").unwrap();
    let dq = c
        .motor
        .as_any()
        .downcast_ref::<apex_model::components::DqPms>();
    assert_eq!(dq.unwrap().max_current_a, 300.0);
    // a variant switch takes that variant's defaults
    let c = Car::from_toml_str("[tyres.front]\ntype = \"MagicFormula\"\n").unwrap();
    let mf = c.tyres.front.as_any().downcast_ref::<MagicFormulaTyre>();
    assert_eq!(mf, Some(&MagicFormulaTyre::default()));
    let c = Car::from_toml_str("[tyres.rear]\ntype = \"LoadSensitive\"\nload_sensitivity = -0.2\n")
        .unwrap();
    let ls = c
        .tyres
        .rear
        .as_any()
        .downcast_ref::<apex_model::components::LoadSensitiveTyre>()
        .unwrap();
    assert_eq!(ls.load_sensitivity, -0.2);
    assert_eq!(ls.nominal_load_n, 5000.0);
    assert_eq!(ls.curve(), MagicFormulaTyre::default());
    let e = err_of("[tyres.rear]\ntype = \"LoadSensitive\"\nload_sensitivity = -1.5\n");
    assert!(e.contains("tyres.rear.load_sensitivity"), "{e}");
    // the car of its components' simpler relatives: the linear tyre of the
    // Magic Formula's cornering stiffness; the spec's car has none
    assert!(Car::default().simpler_relative().is_none());
    let relative = c.simpler_relative().unwrap();
    let lin = relative
        .tyres
        .rear
        .as_any()
        .downcast_ref::<apex_model::components::LinearTyre>()
        .unwrap();
    assert!((lin.cornering_stiffness_per_rad - 20.0).abs() < 1e-12);
    assert_eq!(lin.friction_coefficient, 1.05);
    // an ill-typed field is named with its line
    let e = err_of("[chassis]\nmass_kg = \"heavy\"\n");
    assert!(e.contains("mass_kg") && e.contains("line 2"), "{e}");
}

#[test]
fn unknown_type_is_named_with_the_known_ones() {
    let text = default_text().replace("type = \"DqPms\"", "type = \"Induction\"");
    let e = err_of(&text);
    assert!(e.contains("Induction"), "{e}");
    assert!(
        e.contains("DqPms") && e.contains("ConstantEfficiency"),
        "{e}"
    );
    let text = default_text().replace("type = \"Shepherd\"", "type = \"LeadAcid\"");
    let e = err_of(&text);
    assert!(
        e.contains("LeadAcid") && e.contains("Shepherd") && e.contains("Disabled"),
        "{e}"
    );
    let text = default_text().replacen("type = \"Linear\"", "type = \"Brush\"", 1);
    let e = err_of(&text);
    assert!(
        e.contains("Brush") && e.contains("Linear") && e.contains("MagicFormula"),
        "{e}"
    );
}

#[test]
fn impossible_values_are_named() {
    let cases = [
        (
            "mass_kg = 1050.0",
            "mass_kg = -5.0",
            "chassis.mass_kg",
            "-5",
        ),
        ("mass_kg = 1050.0", "mass_kg = 0.0", "chassis.mass_kg", "0"),
        ("width_m = 1.8", "width_m = -1.8", "chassis.width_m", "-1.8"),
        (
            "capacity_ah = 10.0",
            "capacity_ah = 0.0",
            "battery.capacity_ah",
            "0",
        ),
        ("soc_min = 0.2", "soc_min = 0.0", "battery.soc_min", "0"),
        ("soc_max = 0.9", "soc_max = 1.5", "battery.soc_max", "1.5"),
        (
            "soc_initial = 0.5",
            "soc_initial = 0.95",
            "battery.soc_initial",
            "0.95",
        ),
        (
            "max_power_w = 35000.0",
            "max_power_w = 60000.0",
            "battery.max_power_w",
            "60000",
        ),
        (
            "front_share = 0.6",
            "front_share = 1.2",
            "brakes.front_share",
            "1.2",
        ),
        (
            "smoothing_w = 500.0",
            "smoothing_w = 0.0",
            "numerics.smoothing_w",
            "0",
        ),
        ("pole_pairs = 6", "pole_pairs = 0", "motor.pole_pairs", "0"),
    ];
    for (from, to, field, value) in cases {
        let text = default_text();
        assert!(text.contains(from), "{from} not in\n{text}");
        let e = err_of(&text.replacen(from, to, 1));
        assert!(e.contains(field) && e.contains(value), "{to}: {e}");
    }
    // efficiencies in (0, 1]
    let text = default_text();
    let i = text.find("[inverter]").unwrap();
    let bad = format!(
        "{}{}",
        &text[..i],
        text[i..].replacen("efficiency = 0.96", "efficiency = 1.2", 1)
    );
    let e = err_of(&bad);
    assert!(
        e.contains("inverter.efficiency") && e.contains("1.2"),
        "{e}"
    );
    // friction must be positive
    let bad = text.replacen(
        "friction_coefficient = 1.05",
        "friction_coefficient = -1.0",
        1,
    );
    let e = err_of(&bad);
    assert!(e.contains("tyres.front.friction_coefficient"), "{e}");
    // and the error type says which field
    let mut c = Car::default();
    c.chassis.yaw_inertia_kgm2 = f64::NAN;
    match c.validate() {
        Err(ModelError::InvalidParameter { field, .. }) => {
            assert_eq!(field, "chassis.yaw_inertia_kgm2")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn model_choice_by_name() {
    let car = Car::default();
    let expect = [
        ("pm", 4, 2, 2, "pm"),
        ("st-dq", 11, 4, 5, "st-dq (battery on)"),
        ("st-ce", 11, 4, 3, "st-ce (battery on)"),
        ("st-dq-battery", 11, 4, 5, "st-dq (battery on)"),
        ("st-ce-battery", 11, 4, 3, "st-ce (battery on)"),
        ("st-dq-nobattery", 9, 3, 4, "st-dq (battery off)"),
        ("st-ce-nobattery", 9, 3, 2, "st-ce (battery off)"),
    ];
    for (name, nx, nu, nc, label) in expect {
        let m = apex_model::registry::build(name, &car).unwrap();
        assert_eq!(
            (
                m.states().len(),
                m.controls().len(),
                m.path_constraints().len(),
                m.name()
            ),
            (nx, nu, nc, label),
            "{name}"
        );
    }
    let e = apex_model::registry::build("st-xx", &car)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("st-xx") && e.contains("pm, st, st-ce, st-dq"),
        "{e}"
    );
    assert!(apex_model::registry::resolve("pm-battery", &car).is_err());

    // the battery flag and the car's battery
    let off = apex_model::registry::resolve("st-dq-nobattery", &car)
        .unwrap()
        .1;
    assert!(!off.battery.build().is_enabled());
    assert_eq!(off.battery.build().initial_charge_c(), 18000.0);
    let on = apex_model::registry::resolve("st-dq-battery", &off)
        .unwrap()
        .1;
    assert_eq!(on.battery.build(), ShepherdBattery::default().build());
    // the model `st` keeps the car's variants
    let m = apex_model::registry::build("st", &off).unwrap();
    assert_eq!(m.name(), "st-dq (battery off)");
    assert!(
        m.states()
            .iter()
            .all(|v| v.name != "Q_b_C" && v.name != "P_b_W")
    );
    assert!(m.controls().iter().all(|v| v.name != "j_b_mps3"));
}

/// An inverter from another crate whose fields have no defaults.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct StrictInverter {
    efficiency: f64,
    loss_w: f64,
}

impl apex_model::InverterModel for StrictInverter {
    fn output<S: apex_model::Scalar>(&self, p_dc: S, _eps: f64) -> S {
        p_dc * self.efficiency - self.loss_w
    }
    fn nominal_efficiency(&self) -> f64 {
        self.efficiency
    }
}

#[apex_model::typetag::serde(name = "Strict")]
impl apex_model::InverterSpec for StrictInverter {
    fn build(&self) -> apex_model::Inverter {
        apex_model::Inverter::new(self.clone())
    }
    fn validate(&self, _section: &str) -> Result<(), ModelError> {
        Ok(())
    }
    apex_model::spec_common!(InverterSpec);
}

#[test]
fn a_component_field_is_located_only_when_it_fails_alone() {
    // the field at fault, with its own line
    let e = err_of("[inverter]\ntype = \"Strict\"\nefficiency = 0.9\nloss_w = \"x\"\n");
    assert!(
        e.contains("line 4") && e.contains("`inverter.loss_w` (Strict)"),
        "{e}"
    );
    // a variant without defaults fails every lone key with "missing field":
    // the missing field is reported, not the first key tried
    let e = err_of("[inverter]\ntype = \"Strict\"\nefficiency = 0.9\n");
    assert!(e.contains("missing field `loss_w`"), "{e}");
    assert!(!e.contains("`inverter.efficiency`"), "{e}");
}
