//! The structural sparsity of a vehicle model's Jacobian and Hessian.
//!
//! The model interface returns dense derivative blocks; the NLP must only
//! carry the entries that can be nonzero, or the KKT matrix fills with
//! structural zeros. The pattern is found by evaluating the model at several
//! pseudo-random points spread over its bounds (with random Hessian
//! weights) and taking the union of the nonzeros. An entry that is zero at
//! every such point but not identically zero would need a coincidence of
//! measure zero; the test `pattern_contains_the_solution_path` in
//! `tests/` checks it along real solves.

use crate::dims::ModelDims;
use crate::error::OcpError;
use apex_model::{RoadPoint, VehicleModel};
use rayon::prelude::*;

/// Nonzeros seen so far, and at how many finite points.
struct Union {
    good: usize,
    jac: Vec<bool>,
    hess: Vec<bool>,
}

impl Union {
    fn new(jac: usize, hess: usize) -> Self {
        Self {
            good: 0,
            jac: vec![false; jac],
            hess: vec![false; hess],
        }
    }
}

/// Entries of a model's derivative blocks that can be nonzero.
#[derive(Clone, Debug)]
pub(crate) struct ModelPattern {
    /// Jacobian entries (output row, z column), row-major order.
    pub jacobian: Vec<(usize, usize)>,
    /// Hessian entries (a, b), both triangles.
    pub hessian: Vec<(usize, usize)>,
}

/// A small deterministic generator (xorshift64*), so that patterns and
/// therefore the NLP structure are reproducible.
pub(crate) struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let r = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (r >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A random point inside the model's simple bounds.
fn sample_point(model: &dyn VehicleModel, road: &RoadPoint, rng: &mut Rng, z: &mut [f64]) {
    let d = ModelDims::of(model);
    let mut lo: Vec<f64> = model.states().iter().map(|v| v.lower).collect();
    let mut hi: Vec<f64> = model.states().iter().map(|v| v.upper).collect();
    model.state_bounds_at(road, &mut lo, &mut hi);
    for (i, var) in model.states().iter().chain(model.controls()).enumerate() {
        let (l, h) = if i < d.nx {
            (lo[i], hi[i])
        } else {
            (var.lower, var.upper)
        };
        let scale = var.scale.abs().max(1e-12);
        // Stay inside the box, away from its edges, within a few scales of
        // the origin (bounds such as |P_b| <= 35 kW protect the domain).
        let l = if l.is_finite() { l } else { -scale };
        let h = if h.is_finite() { h } else { scale };
        let (l, h) = if h - l > 4.0 * scale {
            let c = 0.5 * (l.max(-2.0 * scale) + h.min(2.0 * scale));
            ((c - scale).max(l), (c + scale).min(h))
        } else {
            (l, h)
        };
        z[i] = l + (0.1 + 0.8 * rng.uniform()) * (h - l);
    }
}

impl ModelPattern {
    /// Discovers the pattern from `samples` random points and the given
    /// representative points (e.g. an initial guess).
    pub fn discover(
        model: &dyn VehicleModel,
        roads: &[RoadPoint],
        representative: &[Vec<f64>],
    ) -> Result<Self, OcpError> {
        const SAMPLES: usize = 8;
        let d = ModelDims::of(model);
        let mut rng = Rng::new(0x0A9E_C5EE);
        // The points and weights are drawn in order, the evaluations run in
        // parallel: the union does not depend on the order.
        let total = SAMPLES + representative.len();
        let mut points = Vec::with_capacity(total);
        for i in 0..total {
            let road = roads[i % roads.len()];
            let mut z = vec![0.0; d.nz];
            if i < SAMPLES {
                sample_point(model, &road, &mut rng, &mut z);
            } else {
                z.copy_from_slice(&representative[i - SAMPLES]);
            }
            let w: Vec<f64> = (0..d.ny).map(|_| 0.5 + rng.uniform()).collect();
            points.push((road, z, w));
        }
        let union = |mut a: Union, b: Union| {
            a.good += b.good;
            for (f, g) in a.jac.iter_mut().zip(&b.jac) {
                *f |= *g;
            }
            for (f, g) in a.hess.iter_mut().zip(&b.hess) {
                *f |= *g;
            }
            a
        };
        let empty = || Union::new(d.ny * d.nz, d.nz * d.nz);
        let Union {
            good,
            jac: jac_nz,
            hess: hess_nz,
        } = points
            .par_iter()
            .fold(
                || {
                    (
                        empty(),
                        vec![0.0; d.ny],
                        vec![0.0; d.ny * d.nz],
                        vec![0.0; d.nz * d.nz],
                    )
                },
                |(mut acc, mut y, mut jac, mut hess), (road, z, w)| {
                    model.eval_jacobian(z, road, &mut y, &mut jac);
                    model.eval_hessian(z, road, w, &mut hess);
                    if y.iter().chain(&jac).chain(&hess).all(|v| v.is_finite()) {
                        acc.good += 1;
                        for (f, v) in acc.jac.iter_mut().zip(&jac) {
                            *f |= *v != 0.0;
                        }
                        for (f, v) in acc.hess.iter_mut().zip(&hess) {
                            *f |= *v != 0.0;
                        }
                    }
                    (acc, y, jac, hess)
                },
            )
            .map(|(acc, ..)| acc)
            .reduce(empty, union);
        if good < 3 {
            return Err(OcpError::Model(format!(
                "model '{}' gives non-finite derivatives at {} of {total} sample points; \
                 cannot determine its sparsity",
                model.name(),
                total - good
            )));
        }
        // The time column must be empty: t is a quadrature, not a variable.
        if (0..d.ny).any(|r| jac_nz[r * d.nz + d.time]) {
            return Err(OcpError::Model(format!(
                "model '{}' has outputs that depend on the time state",
                model.name()
            )));
        }
        let jacobian = (0..d.ny * d.nz)
            .filter(|&e| jac_nz[e])
            .map(|e| (e / d.nz, e % d.nz))
            .collect();
        let hessian = (0..d.nz * d.nz)
            .filter(|&e| hess_nz[e] || hess_nz[(e % d.nz) * d.nz + e / d.nz])
            .map(|e| (e / d.nz, e % d.nz))
            .collect();
        Ok(Self { jacobian, hessian })
    }
}
