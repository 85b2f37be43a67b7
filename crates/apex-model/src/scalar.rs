//! The scalar type the physics is written in.
//!
//! Every model function is generic over [`Scalar`], so the equations are
//! written once and evaluated in `f64` (values), first-order duals
//! (`num_dual::DualSVec64<N>`, Jacobians) and second-order numbers
//! ([`crate::hyperdual::HyperDual`], Hessians; num-dual's `Dual2SVec64<N>`
//! for the reference path that checks them). The trait lists the few
//! operations the physics uses; every num-dual number with `f64` parts has
//! it. `Copy` restricts it to statically sized numbers, which carry no heap
//! allocation (dependencies.md section 3).

use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

use num_dual::DualNum;

/// A real number or a statically sized (hyper-)dual number over `f64`.
pub trait Scalar:
    Copy
    + Debug
    + From<f64>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// Zero (no derivative part).
    #[inline(always)]
    fn zero() -> Self {
        Self::from(0.0)
    }
    /// The real part.
    fn re(&self) -> f64;
    /// `1 / x`.
    fn recip(&self) -> Self;
    /// Square root.
    fn sqrt(&self) -> Self;
    /// Exponential.
    fn exp(&self) -> Self;
    /// Sine.
    fn sin(&self) -> Self;
    /// Sine and cosine.
    fn sin_cos(&self) -> (Self, Self);
    /// Arctangent.
    fn atan(&self) -> Self;
}

impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {
    #[inline(always)]
    fn re(&self) -> f64 {
        num_dual::DualStruct::re(self)
    }
    #[inline(always)]
    fn recip(&self) -> Self {
        DualNum::recip(self)
    }
    #[inline(always)]
    fn sqrt(&self) -> Self {
        DualNum::sqrt(self)
    }
    #[inline(always)]
    fn exp(&self) -> Self {
        DualNum::exp(self)
    }
    #[inline(always)]
    fn sin(&self) -> Self {
        DualNum::sin(self)
    }
    #[inline(always)]
    fn sin_cos(&self) -> (Self, Self) {
        DualNum::sin_cos(self)
    }
    #[inline(always)]
    fn atan(&self) -> Self {
        DualNum::atan(self)
    }
}

/// The constant `x` as a scalar (no derivative part).
#[inline(always)]
pub fn cst<S: Scalar>(x: f64) -> S {
    S::from(x)
}
