//! Small tools for assembling exact derivatives from low-dimensional
//! forward-mode passes (static sizes, no heap allocation).
//!
//! A block of the model that depends on `K` quantities, each a linear
//! combination of at most two entries of `z` ([`LocalMap`]), is evaluated
//! with [`Dual<K>`] / [`HyperDual<K>`]; its gradient and
//! Hessian are then scattered into the full `n_z` space by the chain rule,
//! which for a linear map `l = M z` is exact: `grad_z = M^T grad_l`,
//! `H_z = M^T H_l M`.

use num_dual::{Dual2SVec64, DualSVec64};

use crate::dual::Dual;
use crate::hyperdual::HyperDual;

/// `K` first-order numbers seeded with the unit directions.
#[inline]
pub fn seed1<const K: usize>(x: [f64; K]) -> [Dual<K>; K] {
    std::array::from_fn(|i| Dual::variable(x[i], i))
}

/// `K` second-order numbers seeded with the unit directions.
#[inline]
pub fn seed2<const K: usize>(x: [f64; K]) -> [HyperDual<K>; K] {
    std::array::from_fn(|i| HyperDual::variable(x[i], i))
}

/// Gradient of a first-order number.
#[inline(always)]
pub fn grad1<const K: usize>(d: &Dual<K>) -> [f64; K] {
    d.gradient()
}

/// Gradient of num-dual's first-order dual (the reference paths).
#[inline]
pub fn dual1_gradient<const K: usize>(d: &DualSVec64<K>) -> [f64; K] {
    match &d.eps.0 {
        Some(m) => std::array::from_fn(|k| m[k]),
        None => [0.0; K],
    }
}

/// Gradient of a second-order number.
#[inline(always)]
pub fn grad2<const K: usize>(d: &HyperDual<K>) -> [f64; K] {
    d.gradient()
}

/// Hessian of a second-order number (row-major `K x K`).
#[inline(always)]
pub fn hess2<const K: usize>(d: &HyperDual<K>) -> [[f64; K]; K] {
    d.hessian()
}

/// Gradient of num-dual's second-order dual (the reference paths).
#[inline]
pub fn dual2_gradient<const K: usize>(d: &Dual2SVec64<K>) -> [f64; K] {
    match &d.v1.0 {
        Some(m) => std::array::from_fn(|k| m[k]),
        None => [0.0; K],
    }
}

/// Hessian of num-dual's second-order dual (row-major `K x K`; the
/// reference paths).
#[inline]
pub fn dual2_hessian<const K: usize>(d: &Dual2SVec64<K>) -> [[f64; K]; K] {
    match &d.v2.0 {
        Some(m) => std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])),
        None => [[0.0; K]; K],
    }
}

/// Averages the two triangles of the row-major `n x n` matrix `h`, so it
/// is exactly symmetric (num-dual's second-order parts are symmetric only
/// up to rounding).
#[inline]
pub fn symmetrize(h: &mut [f64], n: usize) {
    for i in 0..n {
        for j in 0..i {
            let m = 0.5 * (h[i * n + j] + h[j * n + i]);
            h[i * n + j] = m;
            h[j * n + i] = m;
        }
    }
}

/// Most terms of one local variable in a [`LocalMap`].
pub const MAX_TERMS: usize = 4;

/// A linear map from `z` to `K` local variables: local variable `k` is
/// `sum coeff * z[index]` over at most [`MAX_TERMS`] terms. (A block's
/// inputs may also be intermediates; mapping their *gradient* this way is
/// the first-order chain rule, and the caller adds the second-order term.)
#[derive(Clone, Copy, Debug)]
pub struct LocalMap<const K: usize> {
    terms: [[(usize, f64); MAX_TERMS]; K],
    len: [usize; K],
}

impl<const K: usize> LocalMap<K> {
    /// Each local variable is one entry of `z` (a selection).
    pub fn select(index: [usize; K]) -> Self {
        Self {
            terms: index.map(|i| [(i, 1.0); MAX_TERMS]),
            len: [1; K],
        }
    }

    /// Replaces local variable `k` by `sum coeff * z[index]` (one to
    /// [`MAX_TERMS`] terms).
    #[inline]
    pub fn with_combination(mut self, k: usize, terms: &[(usize, f64)]) -> Self {
        assert!(!terms.is_empty() && terms.len() <= MAX_TERMS);
        self.len[k] = terms.len();
        for (slot, t) in self.terms[k].iter_mut().zip(terms) {
            *slot = *t;
        }
        self
    }

    /// The local variables at `z`.
    #[inline]
    pub fn values(&self, z: &[f64]) -> [f64; K] {
        std::array::from_fn(|k| {
            self.terms[k][..self.len[k]]
                .iter()
                .map(|&(i, c)| c * z[i])
                .sum()
        })
    }

    /// `row += scale * M^T g_local` (a gradient or a Jacobian row over `z`).
    #[inline]
    pub fn add_gradient(&self, g_local: &[f64; K], scale: f64, row: &mut [f64]) {
        for ((terms, &len), &g) in self.terms.iter().zip(&self.len).zip(g_local) {
            let gk = scale * g;
            for &(i, c) in &terms[..len] {
                row[i] += c * gk;
            }
        }
    }

    /// `H += scale * M^T H_local M`, `H` row-major `nz x nz`.
    #[inline]
    pub fn add_hessian(&self, h_local: &[[f64; K]; K], scale: f64, h: &mut [f64], nz: usize) {
        for (k, h_row) in h_local.iter().enumerate() {
            for (l, &hkl) in h_row.iter().enumerate() {
                let hkl = scale * hkl;
                if hkl == 0.0 {
                    continue;
                }
                for &(i, ci) in &self.terms[k][..self.len[k]] {
                    for &(j, cj) in &self.terms[l][..self.len[l]] {
                        h[i * nz + j] += ci * cj * hkl;
                    }
                }
            }
        }
    }

    /// The `z` index of a local variable that is a plain selection.
    pub fn index(&self, k: usize) -> usize {
        debug_assert!(self.len[k] == 1 && self.terms[k][0].1 == 1.0);
        self.terms[k][0].0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pullback_of_a_linear_map_is_exact() {
        // f(l0, l1) = l0^2 l1 with l0 = 2 z1 + z2, l1 = z0
        let z = [1.5, -0.7, 0.4];
        let map = LocalMap::<2>::select([1, 0]).with_combination(0, &[(1, 2.0), (2, 1.0)]);
        let [l0, l1] = seed2(map.values(&z));
        let f = l0 * l0 * l1;
        let mut g = [0.0; 3];
        map.add_gradient(&grad2(&f), 1.0, &mut g);
        let mut h = [0.0; 9];
        map.add_hessian(&hess2(&f), 1.0, &mut h, 3);
        // direct: f = (2 z1 + z2)^2 z0 ; s = 2 z1 + z2 = -1.0
        let s: f64 = 2.0 * z[1] + z[2];
        let g_exact = [s * s, 4.0 * s * z[0], 2.0 * s * z[0]];
        let h_exact = [
            0.0,
            4.0 * s,
            2.0 * s,
            4.0 * s,
            8.0 * z[0],
            4.0 * z[0],
            2.0 * s,
            4.0 * z[0],
            2.0 * z[0],
        ];
        for k in 0..3 {
            assert!((g[k] - g_exact[k]).abs() < 1e-14);
        }
        for k in 0..9 {
            assert!(
                (h[k] - h_exact[k]).abs() < 1e-14,
                "{k}: {} {}",
                h[k],
                h_exact[k]
            );
        }
    }
}
