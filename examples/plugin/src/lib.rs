//! An apex plugin, as a user would write one (docs/extending.md): a motor
//! driven by an efficiency map (`type = "EfficiencyMap"` in a car's
//! `[motor]`) and the vehicle model `st-map`, the single track with that
//! motor imposed.

#![warn(missing_docs)]

pub mod generate;
pub mod map;
pub mod map_motor;
pub mod model;
pub mod spline;

pub use map::{EfficiencyMap, MapTable};
pub use map_motor::{DEFAULT_MAP, EfficiencyMapSpec, MapMotor};
pub use model::register;
