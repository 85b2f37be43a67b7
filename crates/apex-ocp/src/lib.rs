//! The minimum-lap-time optimal control problem of apex.
//!
//! A vehicle model ([`apex_model::VehicleModel`]) in the s domain is
//! collocated on a periodic mesh ([`Mesh`]) with a [`Scheme`] into a sparse
//! NLP ([`LapProblem`], an [`apex_nlp::Nlp`]):
//!
//! ```text
//! minimise   J = t(L) + int_0^L l(x, u) ds
//! subject to dx/ds = f(x, u; kappa(s)),  c_l <= c(x, u) <= c_u,
//!            x(L) = x(0) for all states but t,  u(L) = u(0),
//!            t(0) = 0,  Q_b(0) = Q_0 (spec, section 7)
//! ```
#![warn(missing_docs)]

mod dims;
pub mod error;
pub mod homotopy;
pub mod mesh;
mod pattern;
pub mod problem;
pub mod scheme;
pub mod trajectory;
pub mod warm;

pub use error::OcpError;
pub use homotopy::{
    HomotopyObserver, HomotopyOptions, InertiaRetry, LapSolution, Stage, StageReport,
    solve_homotopy,
};
pub use mesh::{Frame, Mesh};
pub use problem::{LapProblem, NamedMultipliers, NlpBounds, NlpData, Probe, ProbeValue, RowKind};
pub use scheme::Scheme;
pub use trajectory::Trajectory;
pub use warm::{Columns, Samples};
