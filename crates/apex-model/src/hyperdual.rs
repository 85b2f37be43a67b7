//! Second-order forward-mode numbers for the per-block Hessians.
//!
//! [`HyperDual<K>`] carries a value, its gradient and its Hessian in `K`
//! local variables as plain arrays. It is the number the single-track
//! Hessian blocks are evaluated in (`single_track/derivatives.rs`), where
//! num-dual's `Dual2SVec64<K>`, whose derivative parts are optional
//! nalgebra matrices, took 3.9 us for the chassis block (five variables)
//! against 1.2 us in `HyperDual<5>` (`cargo bench -p apex-benches --bench
//! model -- st-dq`, row `chassis_dual2_5` before and after the switch; the
//! row `chassis_num_dual2_5` keeps num-dual's figure: 3.4-3.8 us against
//! 1.6-2.7 us for `chassis_dual2_5` in a slower, noisier phase).
//!
//! Every rule evaluates the same floating-point expressions, in the same
//! order, as num-dual's `Dual2Vec` (an absent part there is a zero array
//! here), so the derivatives are those of num-dual's numbers bit for bit up
//! to the sign of zero entries (`tests::matches_num_dual_bit_for_bit`), and
//! the lap solves keep their iterates. A constant (no derivative part, as
//! num-dual's absent parts) is flagged, so that a function whose derivative
//! is not finite at the point (`sqrt` at zero) leaves a constant's
//! derivatives zero instead of `0 * inf`.

use std::ops::{Add, Div, Mul, Sub};

use crate::scalar::{Scalar, impl_real_operand_ops};

/// A value with its gradient and Hessian in `K` variables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HyperDual<const K: usize> {
    /// The value.
    pub re: f64,
    /// The gradient ([`HyperDual::gradient`]; private, so that it stays
    /// zero for a constant).
    grad: [f64; K],
    /// The Hessian ([`HyperDual::hessian`]).
    hess: [[f64; K]; K],
    /// Whether the derivative parts are zero by construction.
    constant: bool,
}

impl<const K: usize> HyperDual<K> {
    /// The constant `re`.
    #[inline(always)]
    pub const fn constant(re: f64) -> Self {
        Self {
            re,
            grad: [0.0; K],
            hess: [[0.0; K]; K],
            constant: true,
        }
    }

    /// Local variable `index` at the value `re` (gradient the unit vector).
    #[inline(always)]
    pub fn variable(re: f64, index: usize) -> Self {
        let mut x = Self::constant(re);
        x.grad[index] = 1.0;
        x.constant = false;
        x
    }

    /// The gradient.
    #[inline(always)]
    pub fn gradient(&self) -> [f64; K] {
        self.grad
    }

    /// The Hessian (row-major; symmetric up to rounding, as num-dual's).
    #[inline(always)]
    pub fn hessian(&self) -> [[f64; K]; K] {
        self.hess
    }

    /// `f(x)` from `f0 = f(re)`, `f1 = f'(re)`, `f2 = f''(re)`.
    #[inline(always)]
    fn chain(&self, f0: f64, f1: f64, f2: f64) -> Self {
        if self.constant {
            return Self::constant(f0);
        }
        let mut r = Self::constant(f0);
        r.constant = false;
        for i in 0..K {
            r.grad[i] = self.grad[i] * f1;
        }
        for i in 0..K {
            for j in 0..K {
                r.hess[i][j] = self.hess[i][j] * f1 + self.grad[i] * self.grad[j] * f2;
            }
        }
        r
    }

    /// Applies `f` to every gradient and Hessian entry of a non-constant
    /// number.
    #[inline(always)]
    fn map_derivatives(&mut self, f: impl Fn(f64) -> f64) {
        if !self.constant {
            for g in &mut self.grad {
                *g = f(*g);
            }
            for row in &mut self.hess {
                for h in row {
                    *h = f(*h);
                }
            }
        }
    }
}

impl_real_operand_ops!(HyperDual);

impl<const K: usize> Add for HyperDual<K> {
    type Output = Self;
    #[inline(always)]
    fn add(self, other: Self) -> Self {
        if other.constant {
            return self + other.re;
        }
        if self.constant {
            let mut r = other;
            r.re = self.re + other.re;
            return r;
        }
        let mut r = self;
        r.re = self.re + other.re;
        for i in 0..K {
            r.grad[i] = self.grad[i] + other.grad[i];
        }
        for i in 0..K {
            for j in 0..K {
                r.hess[i][j] = self.hess[i][j] + other.hess[i][j];
            }
        }
        r
    }
}

impl<const K: usize> Sub for HyperDual<K> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        if other.constant {
            return self - other.re;
        }
        if self.constant {
            let mut r = -other;
            r.re = self.re - other.re;
            return r;
        }
        let mut r = self;
        r.re = self.re - other.re;
        for i in 0..K {
            r.grad[i] = self.grad[i] - other.grad[i];
        }
        for i in 0..K {
            for j in 0..K {
                r.hess[i][j] = self.hess[i][j] - other.hess[i][j];
            }
        }
        r
    }
}

impl<const K: usize> Mul for HyperDual<K> {
    type Output = Self;
    /// The product rule: `grad = b.grad a + a.grad b`, `hess = b.hess a +
    /// a.grad b.grad^T + b.grad a.grad^T + a.hess b`.
    #[inline(always)]
    fn mul(self, other: Self) -> Self {
        let (a, b) = (self, other);
        if a.constant {
            let mut r = b * a.re;
            r.re = a.re * b.re;
            return r;
        }
        if b.constant {
            return a * b.re;
        }
        let mut r = Self::constant(a.re * b.re);
        r.constant = false;
        for i in 0..K {
            r.grad[i] = b.grad[i] * a.re + a.grad[i] * b.re;
        }
        for i in 0..K {
            for j in 0..K {
                r.hess[i][j] = b.hess[i][j] * a.re
                    + a.grad[i] * b.grad[j]
                    + b.grad[i] * a.grad[j]
                    + a.hess[i][j] * b.re;
            }
        }
        r
    }
}

impl<const K: usize> Div for HyperDual<K> {
    type Output = Self;
    /// The quotient rule with `inv = 1 / b`: `grad = (a.grad b - b.grad a)
    /// inv^2`, `hess = a.hess inv - (b.hess a + a.grad b.grad^T + b.grad
    /// a.grad^T) inv^2 + b.grad b.grad^T 2 a inv^3`.
    #[inline(always)]
    fn div(self, other: Self) -> Self {
        let (a, b) = (self, other);
        let inv = b.re.recip();
        let inv2 = inv * inv;
        let mut r = Self::constant(a.re * inv);
        if a.constant && b.constant {
            return r;
        }
        r.constant = false;
        if b.constant {
            // num-dual's absent parts of `b`: `a.grad b inv^2`, `a.hess inv`.
            for i in 0..K {
                r.grad[i] = a.grad[i] * b.re * inv2;
            }
            for i in 0..K {
                for j in 0..K {
                    r.hess[i][j] = a.hess[i][j] * inv;
                }
            }
            return r;
        }
        let c = 2.0 * a.re * inv2 * inv;
        if a.constant {
            // num-dual's absent parts of `a`: `-(b.grad a) inv^2` and
            // `-(b.hess a) inv^2 + b.grad b.grad^T c`.
            for i in 0..K {
                r.grad[i] = -(b.grad[i] * a.re) * inv2;
            }
            for i in 0..K {
                for j in 0..K {
                    r.hess[i][j] = -(b.hess[i][j] * a.re) * inv2 + b.grad[i] * b.grad[j] * c;
                }
            }
            return r;
        }
        for i in 0..K {
            r.grad[i] = (a.grad[i] * b.re - b.grad[i] * a.re) * inv2;
        }
        for i in 0..K {
            for j in 0..K {
                r.hess[i][j] = a.hess[i][j] * inv
                    - (b.hess[i][j] * a.re + a.grad[i] * b.grad[j] + b.grad[i] * a.grad[j]) * inv2
                    + b.grad[i] * b.grad[j] * c;
            }
        }
        r
    }
}

impl<const K: usize> Scalar for HyperDual<K> {
    #[inline(always)]
    fn re(&self) -> f64 {
        self.re
    }

    #[inline(always)]
    fn recip(&self) -> Self {
        let f0 = self.re.recip();
        let f1 = -f0 * f0;
        let f2 = -f1 * f0 * 2.0;
        self.chain(f0, f1, f2)
    }

    #[inline(always)]
    fn sqrt(&self) -> Self {
        let rec = self.re.recip();
        let f0 = self.re.sqrt();
        let f1 = f0 * rec * 0.5;
        let f2 = -f1 * rec * 0.5;
        self.chain(f0, f1, f2)
    }

    #[inline(always)]
    fn exp(&self) -> Self {
        let f = self.re.exp();
        self.chain(f, f, f)
    }

    #[inline(always)]
    fn sin(&self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.chain(s, c, -s)
    }

    #[inline(always)]
    fn sin_cos(&self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (self.chain(s, c, -s), self.chain(c, -s, -c))
    }

    #[inline(always)]
    fn atan(&self) -> Self {
        let rec = (1.0 + self.re * self.re).recip();
        let f1 = rec;
        let f2 = -self.re * f1 * rec * 2.0;
        self.chain(self.re.atan(), f1, f2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scalar::testing::{expression, points, same};
    use num_dual::Dual2SVec64;

    /// `HyperDual` and num-dual's `Dual2SVec64` side by side.
    fn pair<const K: usize>(x: [f64; K]) -> ([HyperDual<K>; K], [Dual2SVec64<K>; K]) {
        (
            std::array::from_fn(|i| HyperDual::variable(x[i], i)),
            std::array::from_fn(|i| Dual2SVec64::from_re(x[i]).derivative(i)),
        )
    }

    fn parts<const K: usize>(d: &Dual2SVec64<K>) -> (f64, [f64; K], [[f64; K]; K]) {
        (
            d.re,
            crate::ad::dual2_gradient(d),
            crate::ad::dual2_hessian(d),
        )
    }

    #[test]
    fn matches_num_dual_bit_for_bit() {
        for (x, c) in points(0x2545_f491_4f6c_dd1d_u64, 500) {
            let (h, d) = pair(x);
            let (rh, rd) = (expression(h, c), expression(d, c));
            for (k, (a, b)) in rh.iter().zip(&rd).enumerate() {
                let (re, g, hs) = parts(b);
                assert!(same(a.re, re), "value {k} at {x:?}: {} vs {re}", a.re);
                for i in 0..3 {
                    assert!(same(a.grad[i], g[i]), "gradient {k}[{i}] at {x:?}");
                    for (j, (&ours, &theirs)) in a.hess[i].iter().zip(&hs[i]).enumerate() {
                        assert!(
                            same(ours, theirs),
                            "Hessian {k}[{i}][{j}] at {x:?}: {ours} vs {theirs}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn constants_stay_constant_where_the_derivative_is_singular() {
        // sqrt'(0) is infinite: a constant's derivatives stay zero, as
        // num-dual's absent ones.
        let z = HyperDual::<2>::constant(0.0).sqrt();
        assert_eq!(z.re, 0.0);
        assert!(z.grad.iter().all(|&g| g == 0.0));
        assert!(z.hess.iter().flatten().all(|&h| h == 0.0));
        let x = HyperDual::<2>::variable(4.0, 1);
        let y = x * z + z;
        assert!(
            y.grad
                .iter()
                .chain(y.hess.iter().flatten())
                .all(|v| v.is_finite())
        );
    }

    #[test]
    fn derivatives_match_finite_differences() {
        // f(a, b) = atan(a b) / sqrt(a^2 + b) at (0.7, 1.3)
        let f = |a: f64, b: f64| (a * b).atan() / (a * a + b).sqrt();
        let x = [0.7, 1.3];
        let v: [HyperDual<2>; 2] = std::array::from_fn(|i| HyperDual::variable(x[i], i));
        let y = (v[0] * v[1]).atan() / (v[0] * v[0] + v[1]).sqrt();
        let h = 1e-4;
        for i in 0..2 {
            let mut p = x;
            let mut m = x;
            p[i] += h;
            m[i] -= h;
            let fd = (f(p[0], p[1]) - f(m[0], m[1])) / (2.0 * h);
            assert!((y.grad[i] - fd).abs() < 1e-7, "gradient {i}");
            for j in 0..2 {
                let e = |di: f64, dj: f64| {
                    let mut q = x;
                    q[i] += di;
                    q[j] += dj;
                    f(q[0], q[1])
                };
                let fd2 = (e(h, h) - e(h, -h) - e(-h, h) + e(-h, -h)) / (4.0 * h * h);
                assert!((y.hess[i][j] - fd2).abs() < 1e-5, "Hessian {i}{j}");
            }
        }
    }
}
