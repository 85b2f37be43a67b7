//! The vehicle model `st-map`: apex's single track with the map motor.

use apex_model::components::MotorModel;
use apex_model::{Car, ModelEntry, SingleTrack, VehicleModel, register_model};

use crate::map_motor::EfficiencyMapSpec;

/// The car as `st-map` sees it: its motor replaced by the shipped map
/// unless it already is an efficiency map (kept, with its own file).
pub fn with_map_motor(car: &Car) -> Car {
    let mut car = car.clone();
    if car
        .motor
        .as_any()
        .downcast_ref::<EfficiencyMapSpec>()
        .is_none()
    {
        let nominal_efficiency = car.motor.build().nominal_efficiency();
        let mut motor = EfficiencyMapSpec::default();
        motor.nominal_efficiency = nominal_efficiency;
        car.motor = Box::new(motor);
    }
    car
}

/// The registry entry of `st-map` (default homotopy `qss, pm, st-map-wide, st-map`).
pub fn st_map() -> ModelEntry {
    ModelEntry::new(
        "st-map",
        "single track with the efficiency-map motor (apex-plugin-example)",
        true,
        true,
        |car: &Car| -> Result<Box<dyn VehicleModel>, apex_model::ModelError> {
            Ok(Box::new(SingleTrack::new(car)?))
        },
    )
    .with_car(with_map_motor)
}

/// Registers this crate's models with apex (once; later calls do nothing).
/// Call it before the CLI or a manifest reads the registry.
pub fn register() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| register_model(st_map()).expect("st-map is a free name"));
}
