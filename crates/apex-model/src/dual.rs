//! First-order forward-mode numbers for the model Jacobians.
//!
//! [`Dual<K>`] carries a value and its gradient in `K` variables as a plain
//! array, the first-order sibling of [`crate::hyperdual::HyperDual`]: the
//! single-track Jacobian blocks and the point mass's Jacobian pass are
//! evaluated in it instead of num-dual's `DualSVec64<K>` (an optional
//! nalgebra vector). Every rule evaluates num-dual's `DualVec`
//! floating-point expressions in num-dual's order, so the gradients are the
//! same bit for bit up to the sign of zero entries
//! (`tests::matches_num_dual_bit_for_bit`), and a constant is flagged as
//! num-dual's absent part is (see the `hyperdual` module). `cargo bench -p
//! apex-benches --bench model -- st-dq` measures the Jacobians
//! (`eval_jacobian`, and `eval_jacobian_reference`, one num-dual pass).

use std::ops::{Add, Div, Mul, Sub};

use crate::scalar::{Scalar, impl_real_operand_ops};

/// A value with its gradient in `K` variables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const K: usize> {
    /// The value.
    pub re: f64,
    /// The gradient ([`Dual::gradient`]; private, so that it stays zero
    /// for a constant).
    grad: [f64; K],
    /// Whether the gradient is zero by construction.
    constant: bool,
}

impl<const K: usize> Dual<K> {
    /// The constant `re`.
    #[inline(always)]
    pub const fn constant(re: f64) -> Self {
        Self {
            re,
            grad: [0.0; K],
            constant: true,
        }
    }

    /// Variable `index` at the value `re` (gradient the unit vector).
    #[inline(always)]
    pub fn variable(re: f64, index: usize) -> Self {
        let mut x = Self::constant(re);
        x.grad[index] = 1.0;
        x.constant = false;
        x
    }

    /// `re` with the gradient `grad` (a constant if `grad` is zero).
    #[inline(always)]
    pub fn with_gradient(re: f64, grad: [f64; K]) -> Self {
        Self {
            re,
            grad,
            constant: grad.iter().all(|&g| g == 0.0),
        }
    }

    /// The gradient.
    #[inline(always)]
    pub fn gradient(&self) -> [f64; K] {
        self.grad
    }

    /// Applies `f` to every gradient entry of a non-constant number.
    #[inline(always)]
    fn map_derivatives(&mut self, f: impl Fn(f64) -> f64) {
        if !self.constant {
            for g in &mut self.grad {
                *g = f(*g);
            }
        }
    }

    /// `f(x)` from `f0 = f(re)` and `f1 = f'(re)`.
    #[inline(always)]
    fn chain(&self, f0: f64, f1: f64) -> Self {
        let mut r = *self;
        r.re = f0;
        if !self.constant {
            for g in &mut r.grad {
                *g *= f1;
            }
        }
        r
    }

    /// `re` with the gradient `op(self.grad, other.grad)`, num-dual's
    /// absent parts passing the other part on as it is (right for `+`, and
    /// for `-` with a constant on the right).
    #[inline(always)]
    fn zip(self, other: Self, re: f64, op: impl Fn(f64, f64) -> f64) -> Self {
        let mut r = Self::constant(re);
        match (self.constant, other.constant) {
            (true, true) => {}
            (false, true) => r.grad = self.grad,
            (true, false) => r.grad = other.grad,
            (false, false) => {
                for i in 0..K {
                    r.grad[i] = op(self.grad[i], other.grad[i]);
                }
            }
        }
        r.constant = self.constant && other.constant;
        r
    }
}

impl_real_operand_ops!(Dual);

impl<const K: usize> Add for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn add(self, other: Self) -> Self {
        self.zip(other, self.re + other.re, |x, y| x + y)
    }
}

impl<const K: usize> Sub for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        // num-dual negates the right-hand part when the left is absent.
        if self.constant && !other.constant {
            let mut r = -other;
            r.re = self.re - other.re;
            return r;
        }
        self.zip(other, self.re - other.re, |x, y| x - y)
    }
}

impl<const K: usize> Mul for Dual<K> {
    type Output = Self;
    /// The product rule, `grad = a.grad b + b.grad a`.
    #[inline(always)]
    fn mul(self, other: Self) -> Self {
        let (a, b) = (self, other);
        let mut r = Self::constant(a.re * b.re);
        match (a.constant, b.constant) {
            (true, true) => {}
            (false, true) => r.grad = a.grad.map(|g| g * b.re),
            (true, false) => r.grad = b.grad.map(|g| g * a.re),
            (false, false) => {
                for i in 0..K {
                    r.grad[i] = a.grad[i] * b.re + b.grad[i] * a.re;
                }
            }
        }
        r.constant = a.constant && b.constant;
        r
    }
}

impl<const K: usize> Div for Dual<K> {
    type Output = Self;
    /// The quotient rule with `inv = 1 / b`: `grad = (a.grad b - b.grad a)
    /// inv inv`.
    #[inline(always)]
    fn div(self, other: Self) -> Self {
        let (a, b) = (self, other);
        let inv = b.re.recip();
        let mut r = Self::constant(a.re * inv);
        match (a.constant, b.constant) {
            (true, true) => {}
            (false, true) => r.grad = a.grad.map(|g| g * b.re * inv * inv),
            (true, false) => r.grad = b.grad.map(|g| -(g * a.re) * inv * inv),
            (false, false) => {
                for i in 0..K {
                    r.grad[i] = (a.grad[i] * b.re - b.grad[i] * a.re) * inv * inv;
                }
            }
        }
        r.constant = a.constant && b.constant;
        r
    }
}

impl<const K: usize> Scalar for Dual<K> {
    #[inline(always)]
    fn re(&self) -> f64 {
        self.re
    }

    #[inline(always)]
    fn recip(&self) -> Self {
        let f0 = self.re.recip();
        self.chain(f0, -f0 * f0)
    }

    #[inline(always)]
    fn sqrt(&self) -> Self {
        let rec = self.re.recip();
        let f0 = self.re.sqrt();
        self.chain(f0, f0 * rec * 0.5)
    }

    #[inline(always)]
    fn exp(&self) -> Self {
        let f = self.re.exp();
        self.chain(f, f)
    }

    #[inline(always)]
    fn sin(&self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.chain(s, c)
    }

    #[inline(always)]
    fn sin_cos(&self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }

    #[inline(always)]
    fn atan(&self) -> Self {
        let rec = (1.0 + self.re * self.re).recip();
        self.chain(self.re.atan(), rec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scalar::testing::{expression, points, same};
    use num_dual::DualSVec64;

    #[test]
    fn matches_num_dual_bit_for_bit() {
        for (x, c) in points(0x9e37_79b9_7f4a_7c15_u64, 500) {
            let ours = expression::<Dual<3>>(std::array::from_fn(|i| Dual::variable(x[i], i)), c);
            let theirs = expression::<DualSVec64<3>>(
                std::array::from_fn(|i| DualSVec64::from_re(x[i]).derivative(i)),
                c,
            );
            for (k, (a, b)) in ours.iter().zip(&theirs).enumerate() {
                assert!(same(a.re, b.re), "value {k} at {x:?}");
                let g = crate::ad::dual1_gradient(b);
                for (i, (&o, &t)) in a.grad.iter().zip(&g).enumerate() {
                    assert!(same(o, t), "gradient {k}[{i}] at {x:?}: {o} vs {t}");
                }
            }
        }
    }

    #[test]
    fn constants_stay_constant_where_the_derivative_is_singular() {
        let z = Dual::<2>::constant(0.0).sqrt();
        assert!(z.grad.iter().all(|&g| g == 0.0));
        let y = Dual::<2>::variable(4.0, 0) * z + z;
        assert!(y.grad.iter().all(|g| g.is_finite()));
    }
}
