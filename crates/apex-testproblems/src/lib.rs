//! Test problems for `apex-nlp`, each an [`apex_nlp::Nlp`] with a known answer.
//!
//! - [`hs`]: the Hock-Schittkowski collection (published definitions,
//!   starting points and optimal objective values).
//! - [`scalable`]: discretised optimal-control problems whose size is a
//!   parameter and whose optimum is known analytically.
//! - [`alloc`]: test support, a counting allocator and an observer that
//!   reads it per solver iteration.
#![warn(missing_docs)]

pub mod alloc;
pub mod hs;
pub mod scalable;
