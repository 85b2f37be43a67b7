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
//! The variants are
//!
//! | name | model | states / controls |
//! |---|---|---|
//! | `pm` | [`PointMass`] (spec section 8) | 4 / 2 |
//! | `st-ce`, `st-dq` | [`SingleTrack`] with the constant-efficiency or d-q motor, battery on | 11 / 4 |
//! | the same, battery off | [`SingleTrack`] without `Q_b`, `P_b`, `j_b` | 9 / 3 |
//!
//! Build them with [`build_vehicle`] (`Fidelity::PointMass` or
//! `Fidelity::SingleTrack`, motor and battery from the [`Car`]) or by name
//! with [`ModelChoice::parse`] (`"pm"`, `"st-ce"`, `"st-dq"`, with
//! `-battery` / `-nobattery` suffixes). [`qss_lap`] gives a first lap time
//! and guess.
//!
//! # Design: generic physics, statically dispatched components, typetag descriptions
//!
//! Every equation is written once, generic over [`Scalar`] (`f64`, a
//! statically sized num-dual number, or apex's [`hyperdual::HyperDual`]),
//! and evaluated in `f64` for values, apex's [`dual::Dual`] for Jacobians
//! and `HyperDual` for Hessians (num-dual's `DualSVec64` and `Dual2SVec64`
//! in the reference paths that check them, bit for bit). Methods
//! generic in the scalar make a trait non-object-safe, so (style guide,
//! "Model traits", option 2):
//!
//! - the **component traits** ([`BatteryModel`], [`MotorModel`],
//!   [`TyreModel`]) have generic methods and are statically dispatched:
//!   each variant implements the trait, and a closed enum ([`Battery`],
//!   [`Motor`], [`Tyre`]) implements it by `match`, so the vehicle models
//!   hold enums and never a `dyn` component;
//! - **`typetag`** goes on small object-safe *description* traits
//!   ([`BatterySpec`], [`MotorSpec`], [`TyreSpec`]): the TOML table's
//!   `type` key picks the variant and `build()` turns it into the enum.
//!   Tags: battery `"Shepherd"` / `"Disabled"`, motor `"DqPms"` /
//!   `"ConstantEfficiency"`, tyre `"Linear"` / `"MagicFormula"`. An unknown
//!   tag is an error naming it and listing the known ones.
//!
//! Adding a variant means a struct, its two trait impls and an enum arm.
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
//! use apex_model::{Car, ModelChoice, RoadPoint};
//! let car = Car::default();
//! let model = ModelChoice::parse("st-dq-nobattery")?.build(&car)?;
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
pub mod factory;
pub mod hyperdual;
pub mod kinematics;
pub mod params;
pub mod point_mass;
pub mod powertrain;
pub mod qss;
pub mod scalar;
pub mod single_track;
pub mod smooth;
pub mod vehicle;

pub use components::{
    Battery, BatteryModel, BatterySpec, Motor, MotorModel, MotorSpec, Tyre, TyreModel, TyreSpec,
};
pub use error::ModelError;
pub use factory::{Fidelity, ModelChoice, MotorKind, build_vehicle};
pub use params::{Car, Numerics};
pub use point_mass::PointMass;
pub use powertrain::Powertrain;
pub use qss::{QssLap, qss_lap};
pub use scalar::Scalar;
pub use single_track::SingleTrack;
pub use vehicle::{Kinematics, PathConstraint, RoadPoint, Variable, VehicleModel};
