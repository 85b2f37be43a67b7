//! Components of the car: one file per role.
//!
//! The fixed stages (engine and generator, rectifier, DC/DC converter,
//! inverter, transmission, brakes, chassis) are plain parameter structs with
//! generic methods. The swappable ones (battery, motor, tyre) are open: a
//! component trait generic over the scalar ([`BatteryModel`],
//! [`MotorModel`], [`TyreModel`]) that any crate may implement, a handle
//! ([`Battery`], [`Motor`], [`Tyre`]) that owns any implementor behind an
//! object-safe companion trait (`crate::open`), and a `typetag`-registered
//! description trait ([`BatterySpec`], [`MotorSpec`], [`TyreSpec`]) that TOML
//! deserialises by its `type` key and that builds the handle.

pub mod battery;
pub mod chassis;
pub mod converters;
pub mod motor;
pub mod tyre;

pub use battery::{
    Battery, BatteryAt, BatteryModel, BatterySpec, DisabledBattery, DynBattery, ShepherdBattery,
};
pub use chassis::Chassis;
pub use converters::{
    Brakes, BrakesModel, BrakesSpec, ConstantEfficiencyDcDc, ConstantEfficiencyGenerator,
    ConstantEfficiencyInverter, DcDc, DcDcModel, DcDcSpec, Engine, FixedRatioTransmission,
    FixedSplitBrakes, Generator, GeneratorModel, GeneratorSpec, Inverter, InverterModel,
    InverterSpec, Rectifier, Transmission, TransmissionModel, TransmissionSpec,
};
pub use motor::{
    ConstantEfficiencyMotor, DqOperatingPoint, DqPms, DynMotor, MAX_MOTOR_LIMITS,
    MAX_MOTOR_SIGNALS, Motor, MotorAt, MotorModel, MotorOutput, MotorSpec,
};
pub use tyre::{
    Blend, BlendedTyre, DynTyre, LinearTyre, LoadSensitiveTyre, MagicFormulaTyre, Tyre, TyreAt,
    TyreModel, TyreSpec, Tyres,
};
