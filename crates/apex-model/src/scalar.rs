//! The scalar type the physics is written in.
//!
//! Every model function is generic over [`Scalar`], so the equations are
//! written once and evaluated in `f64` (values), first-order numbers
//! ([`crate::dual::Dual`], Jacobians) and second-order numbers
//! ([`crate::hyperdual::HyperDual`], Hessians; num-dual's `DualSVec64<N>`
//! and `Dual2SVec64<N>` for the reference paths that check them). The
//! trait lists only the operations the physics uses, so that apex's own
//! numbers implement it without the whole of num-dual's `DualNum`; every
//! num-dual number with `f64` parts has it through a blanket impl. `Copy`
//! restricts it to statically sized numbers, which carry no heap
//! allocation (dependencies.md section 3).

use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

use num_dual::DualNum;

/// A real number or a statically sized (hyper-)dual number over `f64`.
pub trait Scalar:
    Copy
    + 'static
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

impl<T: DualNum<Primitive = f64> + Copy + 'static> Scalar for T {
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

/// The operators with a real operand, negation and `From<f64>` of a
/// forward-mode number type `$t<K>` with a `re` field, a `constant(re)`
/// constructor and a `map_derivatives(&mut self, f)` that applies `f` to
/// every derivative entry of a non-constant number: as num-dual's, `+ x`
/// and `- x` change the value only, `* x` and `/ x` scale every part (the
/// derivatives are divided, not multiplied by `1 / x`).
macro_rules! impl_real_operand_ops {
    ($t:ident) => {
        impl<const K: usize> From<f64> for $t<K> {
            #[inline(always)]
            fn from(re: f64) -> Self {
                Self::constant(re)
            }
        }

        impl<const K: usize> std::ops::Add<f64> for $t<K> {
            type Output = Self;
            #[inline(always)]
            fn add(mut self, other: f64) -> Self {
                self.re += other;
                self
            }
        }

        impl<const K: usize> std::ops::Sub<f64> for $t<K> {
            type Output = Self;
            #[inline(always)]
            fn sub(mut self, other: f64) -> Self {
                self.re -= other;
                self
            }
        }

        impl<const K: usize> std::ops::Mul<f64> for $t<K> {
            type Output = Self;
            #[inline(always)]
            fn mul(mut self, other: f64) -> Self {
                self.re *= other;
                self.map_derivatives(|d| d * other);
                self
            }
        }

        impl<const K: usize> std::ops::Div<f64> for $t<K> {
            type Output = Self;
            #[inline(always)]
            fn div(mut self, other: f64) -> Self {
                self.re /= other;
                self.map_derivatives(|d| d / other);
                self
            }
        }

        impl<const K: usize> std::ops::Neg for $t<K> {
            type Output = Self;
            #[inline(always)]
            fn neg(mut self) -> Self {
                self.re = -self.re;
                self.map_derivatives(|d| -d);
                self
            }
        }
    };
}
pub(crate) use impl_real_operand_ops;

/// The constant `x` as a scalar (no derivative part).
#[inline(always)]
pub fn cst<S: Scalar>(x: f64) -> S {
    S::from(x)
}

/// What the tests of apex's forward-mode numbers share: one expression
/// over every operation of [`Scalar`], on variables and constants mixed,
/// compared bit for bit with num-dual's numbers at random points.
#[cfg(test)]
pub(crate) mod testing {
    use super::Scalar;

    /// Twelve outputs of the three variables `x` and the constant `c > 0`.
    pub fn expression<S: Scalar>(x: [S; 3], c: f64) -> [S; 12] {
        let [a, b, d] = x;
        let k = S::from(c);
        let (s, co) = (a * b).sin_cos();
        [
            a + b * d,
            a - b / d,
            (a * b - d) / (a + 1.5),
            (a * a + b * b).sqrt() * (k + a) - k * b,
            (b / a).atan() + (a - k).exp() * 0.25,
            (a * d).sin() / 3.0 - s * co,
            -(a.recip() * b) + k / d,
            (k - a) / (k + d),
            k * k + k.sqrt() - k.recip() * 2.0,
            (a * 2.0 - 1.0) / 7.0 + S::zero(),
            (d - b).sin_cos().1 * (a + b * b + d).sqrt(),
            ((a - b) * (a + b) / (d * d + 1.0)).atan(),
        ]
    }

    /// Bit for bit, or both zero (the sign of a zero entry may differ).
    pub fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a == 0.0 && b == 0.0)
    }

    /// `n` random points `x` (in the expression's domain) and constants `c`.
    pub fn points(seed: u64, n: usize) -> Vec<([f64; 3], f64)> {
        let mut state = seed;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| {
                let x = [0.2 + 3.0 * next(), -2.0 + 4.0 * next(), 0.5 + next()];
                (x, 0.1 + 4.0 * next())
            })
            .collect()
    }
}
