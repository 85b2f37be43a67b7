//! Vehicle and powertrain models of apex: the physics of the reference
//! problem (`spec/model.md`) as swappable models with exact derivatives.
//!
//! # What is modelled
//!
//! A series hybrid electric car (Lot and Evangelou, "Lap Time Optimization
//! of a Sports Series Hybrid Electric Vehicle") in the arc-length domain:
//! for each collocation point `z = [x; u]` a [`VehicleModel`] returns
//!
//! ```text
//! y = [ dx/ds = (dx/dt) t' ;  path constraints c ;  running cost l ],
//! t' = (1 - n kappa) / (u cos(alpha) - v sin(alpha))
//! ```
//!
//! with the Jacobian `dy/dz` and the weighted Hessian of `sum_i w_i y_i`.
//! The models are named in one registry ([`registry`]): `pm` ([`PointMass`],
//! spec section 8; 4 states, 2 controls), `st` (the [`SingleTrack`] with the
//! car's own components), `st-ce` and `st-dq` (the single track with the
//! constant-efficiency or the d-q motor imposed; 11 states and 4 controls
//! with the battery, 9 and 3 without). Build one by name with
//! [`model`]`(name)?.build_with_battery(&car, on)`; [`qss_lap`] gives a first
//! lap time and guess. Other crates add models with [`register_model`].
//!
//! # Design: generic physics, open components, typetag descriptions
//!
//! Every equation is written once, generic over [`Scalar`] (`f64`, a
//! statically sized num-dual number, or apex's [`hyperdual::HyperDual`]),
//! and evaluated in `f64` for values, apex's [`dual::Dual`] for Jacobians
//! and `HyperDual` for Hessians (num-dual's `DualSVec64` and `Dual2SVec64`
//! in the reference paths that check them). Methods generic in the scalar
//! make a trait non-object-safe, so:
//!
//! - the **component traits** ([`BatteryModel`], [`MotorModel`],
//!   [`TyreModel`]) have generic methods; any crate implements them, and a
//!   handle ([`Battery`], [`Motor`], [`Tyre`]) holds the implementor behind
//!   an object-safe companion that instantiates the methods for the number
//!   types of apex's hot paths ([`open`]): the physics of a component from
//!   another crate is evaluated by the same monomorphised code as apex's own;
//! - **`typetag`** goes on small object-safe *description* traits
//!   ([`BatterySpec`], [`MotorSpec`], [`TyreSpec`]): the TOML table's
//!   `type` key picks the variant (from any crate linked into the binary)
//!   and `build()` returns the handle. Tags: battery `"Shepherd"` /
//!   `"Disabled"`, motor `"DqPms"` / `"ConstantEfficiency"`, tyre `"Linear"`
//!   / `"MagicFormula"`. An unknown tag is an error naming it and listing
//!   the known ones.
//!
//! # Derivatives
//!
//! No output depends on the time state `t`, so it is left out of the AD.
//! The point mass runs one `Dual<5>` pass for its Jacobian and has a
//! hand-written Hessian (checked against one `Dual2SVec64<5>` pass). The
//! single track differentiates by blocks of 2 to 5 local variables and
//! assembles with the product rule for `y = a t'` (see
//! `single_track/derivatives.rs`); a one-pass reference over all 14 (11)
//! variables is kept and tested equal.
//!
//! # Example
//!
//! ```
//! use apex_model::{Car, RoadPoint};
//! let car = Car::default();
//! let model = apex_model::model("st-dq")?.build_with_battery(&car, false)?;
//! assert_eq!(model.states().len(), 9);
//! let road = RoadPoint { kappa: 0.0, w_left: 5.0, w_right: 5.0 };
//! let mut z = vec![0.0; model.states().len() + model.controls().len()];
//! model.guess(&apex_model::Kinematics { u: 30.0, ..Default::default() }, &road, &mut z);
//! let mut y = vec![0.0; model.states().len() + model.path_constraints().len() + 1];
//! model.eval(&z, &road, &mut y);
//! assert!((y[0] - 1.0 / 30.0).abs() < 1e-12); // t' = 1/u on the centreline
//! # Ok::<(), apex_model::ModelError>(())
//! ```
#![warn(missing_docs)]
// Units (`[W]`, `[rad/s]`) and the spec's resolutions (`[R16]`) are written
// in brackets, as the style guide asks; rustdoc would take them for links.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod ad;
pub mod bounds;
pub mod components;
pub mod dual;
pub mod error;
pub mod hyperdual;
pub mod kinematics;
pub mod locate;
pub mod open;
pub mod params;
pub mod point_mass;
pub mod powertrain;
pub mod qss;
pub mod registry;
pub mod scalar;
pub mod single_track;
pub mod smooth;
pub mod vehicle;

pub use components::{
    Battery, BatteryModel, BatterySpec, Brakes, BrakesModel, BrakesSpec, DcDc, DcDcModel, DcDcSpec,
    Generator, GeneratorModel, GeneratorSpec, Inverter, InverterModel, InverterSpec, Motor,
    MotorModel, MotorOutput, MotorSpec, Transmission, TransmissionModel, TransmissionSpec, Tyre,
    TyreModel, TyreSpec,
};
pub use error::ModelError;
pub use params::{Car, Numerics};
pub use point_mass::PointMass;
pub use powertrain::Powertrain;
pub use qss::{QssLap, qss_lap};
pub use registry::{ModelChoice, ModelEntry, Stage, model, model_names, register_model};
pub use scalar::Scalar;
pub use single_track::SingleTrack;
/// Re-exported so that a crate adding components names the same `typetag`.
pub use typetag;
pub use vehicle::{Kinematics, PathConstraint, RoadPoint, Variable, VehicleModel};
