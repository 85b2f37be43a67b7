//! A rank-one Hessian correction for a factorisation with one negative
//! eigenvalue too many (the setting `reg_rank_one_solves`).
//!
//! With `K = [W A^T; A -D]` factorised and its inertia `(n - 1, m + 1, 0)`,
//! the reduced Hessian has one direction of negative curvature. Instead of
//! a larger `delta_w I`, which damps every direction (and on nearly flat
//! valleys slows the iterations to a crawl), the step is taken with
//!
//! ```text
//! K' = K + sigma u u^T,   u = [v; 0],   |v| = 1,
//! ```
//!
//! for a primal `v` with `gamma = u^T K^-1 u < 0` and `sigma = 2 / |gamma|`.
//! By the matrix determinant lemma `det K' = det K (1 + sigma gamma) =
//! -det K`, and a positive semidefinite rank-one update moves each
//! eigenvalue up by at most the gap to the next (interlacing), so exactly
//! one negative eigenvalue turns positive: `K'` has the inertia `(n, m, 0)`
//! that the line search needs, its reduced Hessian positive definite. For
//! `v` the eigenvector of the reduced Hessian's negative eigenvalue
//! `lambda`, the correction mirrors it to `|lambda|` and leaves every other
//! direction alone.
//!
//! `v` comes from a Rayleigh-Ritz search over the Krylov space of `P`, the
//! primal block of `K^-1`, from the last direction found (the same valley
//! from one iteration to the next): `k` solves `x_j = K^-1 [q_j; 0]` (`3 k`
//! if `k` find no negative Ritz value), the most negative eigenvalue of
//! `Q^T P Q`, and `w = K^-1 u` as the same combination of the `x_j` (no
//! further solve). Solves with `K'` follow
//! Sherman-Morrison-Woodbury: `K'^-1 r = K^-1 r - w sigma (u^T K^-1 r) /
//! (1 + sigma gamma)`. Measured in docs/performance.md ("The rank-one
//! correction").

/// A search that finds no direction in `k` solves goes on in the same
/// Krylov space to this many times `k`: cheaper than the larger `delta_w`
/// and its refactorisation that would follow (56 Magic Formula solves:
/// 0.6-3.3 % fewer iterations and 4.0-6.6 % fewer factorisations than
/// stopping at `k`; docs/performance.md, "The rank-one correction").
const EXTENSION: usize = 3;

/// Workspace and state of the correction (one per primal-dual system).
#[derive(Clone, Debug, Default)]
pub(crate) struct RankOne {
    /// Krylov basis, `k` vectors of the primal size `n`.
    q: Vec<f64>,
    /// Their solves `K^-1 [q_j; 0]`, `k` vectors of size `n + m`.
    x: Vec<f64>,
    /// `u` (primal part) and `w = K^-1 u` of the active correction.
    u: Vec<f64>,
    w: Vec<f64>,
    sigma: f64,
    denom: f64,
    active: bool,
    /// The last direction found (the next search's start), if any; the
    /// search's running vector.
    start: Vec<f64>,
    /// `Q^T P Q` and its eigenvectors (`k x k`).
    t: Vec<f64>,
    v: Vec<f64>,
}

impl RankOne {
    /// No correction for the next factorisation (until [`RankOne::search`]
    /// finds one).
    pub fn clear(&mut self) {
        self.active = false;
    }

    /// Searches with `k` calls of `solve` (`x <- K^-1 x` with the factorised
    /// matrix, `n` primal rows first, `dim` rows in all; [`EXTENSION`] times
    /// as many if these find nothing) for `u` with `u^T K^-1 u < 0` and, if
    /// one is found, activates the correction and returns `gamma`.
    pub fn search(
        &mut self,
        mut solve: impl FnMut(&mut [f64]),
        n: usize,
        dim: usize,
        k: usize,
    ) -> Option<f64> {
        self.active = false;
        if k == 0 || n == 0 {
            return None;
        }
        let most = EXTENSION * k;
        self.q.resize(most * n, 0.0);
        self.x.resize(most * dim, 0.0);
        self.u.resize(n, 0.0);
        self.w.resize(dim, 0.0);
        // The start: the last direction, else all ones.
        if self.start.len() != n {
            self.start.clear();
            self.start.resize(n, 1.0);
        }
        let mut limit = k;
        let mut size = self.grow_basis(&mut solve, n, dim, 0, limit);
        let best = loop {
            if size == 0 {
                return None;
            }
            let (theta, best) = self.smallest_ritz_pair(size, n, dim);
            if theta < 0.0 {
                break best;
            }
            if theta.is_nan() || size < limit || limit == most {
                // (the next search starts from this one's last vector)
                return None;
            }
            // Nothing in `k` solves: the same Krylov space, extended.
            limit = most;
            size = self.grow_basis(&mut solve, n, dim, size, limit);
        };
        self.u.fill(0.0);
        self.w.fill(0.0);
        for j in 0..size {
            let c = self.v[j * size + best];
            let qj = &self.q[j * n..(j + 1) * n];
            for (a, b) in self.u.iter_mut().zip(qj) {
                *a += c * b;
            }
            let xj = &self.x[j * dim..(j + 1) * dim];
            for (a, b) in self.w.iter_mut().zip(xj) {
                *a += c * b;
            }
        }
        let gamma = dot(&self.u, &self.w[..n]);
        if !(gamma < 0.0 && gamma.is_finite()) {
            return None;
        }
        self.start.clone_from(&self.u);
        self.sigma = 2.0 / gamma.abs();
        self.denom = 1.0 + self.sigma * gamma;
        self.active = true;
        Some(gamma)
    }

    /// Extends the orthonormal Krylov basis from `from` to `to` vectors
    /// (fewer if the space is exhausted), one solve each, the running
    /// vector in `start`; returns the basis size.
    fn grow_basis(
        &mut self,
        solve: &mut impl FnMut(&mut [f64]),
        n: usize,
        dim: usize,
        from: usize,
        to: usize,
    ) -> usize {
        let next = &mut self.start;
        for j in from..to {
            // Orthonormal against the basis so far (twice: Gram-Schmidt
            // loses orthogonality once).
            for _ in 0..2 {
                for i in 0..j {
                    let qi = &self.q[i * n..(i + 1) * n];
                    let c = dot(qi, next);
                    for (a, b) in next.iter_mut().zip(qi) {
                        *a -= c * b;
                    }
                }
            }
            let norm = dot(next, next).sqrt();
            if norm.is_nan() || norm <= 1e-12 {
                return j;
            }
            let x = &mut self.x[j * dim..(j + 1) * dim];
            for (xi, a) in x[..n].iter_mut().zip(next.iter()) {
                *xi = a / norm;
            }
            x[n..].fill(0.0);
            self.q[j * n..(j + 1) * n].copy_from_slice(&x[..n]);
            solve(x);
            next.copy_from_slice(&x[..n]);
        }
        to
    }

    /// The most negative eigenvalue of `T = Q^T P Q` (symmetrised) over the
    /// first `size` basis vectors, and the column of `v` holding its
    /// eigenvector.
    fn smallest_ritz_pair(&mut self, size: usize, n: usize, dim: usize) -> (f64, usize) {
        let t = &mut self.t;
        t.clear();
        t.resize(size * size, 0.0);
        for i in 0..size {
            for j in 0..size {
                let qi = &self.q[i * n..(i + 1) * n];
                let qj = &self.q[j * n..(j + 1) * n];
                let pi = &self.x[i * dim..i * dim + n];
                let pj = &self.x[j * dim..j * dim + n];
                t[i * size + j] = 0.5 * (dot(qi, pj) + dot(qj, pi));
            }
        }
        self.v.resize(size * size, 0.0);
        most_negative_eigenpair(t, size, &mut self.v)
    }

    /// `x <- K'^-1 r` from `x = K^-1 r` (Sherman-Morrison-Woodbury), if
    /// active.
    pub fn correct_solve(&self, x: &mut [f64]) {
        if !self.active {
            return;
        }
        let n = self.u.len();
        let t = self.sigma * dot(&self.u, &x[..n]) / self.denom;
        for (xi, wi) in x.iter_mut().zip(&self.w) {
            *xi -= t * wi;
        }
    }

    /// `out[..n] += sigma u (u^T v)` for the primal part `v`, if active.
    pub fn add_product(&self, v: &[f64], out: &mut [f64]) {
        if !self.active {
            return;
        }
        let t = self.sigma * dot(&self.u, v);
        for (o, ui) in out.iter_mut().zip(&self.u) {
            *o += t * ui;
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The smallest eigenvalue of the symmetric `k x k` matrix `t` (row-major,
/// destroyed) and the column of `v` (`k x k`, overwritten with the
/// eigenvectors) that holds its unit eigenvector.
fn most_negative_eigenpair(t: &mut [f64], k: usize, v: &mut [f64]) -> (f64, usize) {
    jacobi_eigen(t, k, v);
    let best = (0..k)
        .min_by(|&a, &b| t[a * k + a].total_cmp(&t[b * k + b]))
        .expect("k > 0");
    (t[best * k + best], best)
}

/// Cyclic Jacobi rotations of the symmetric `k x k` matrix `t` (row-major):
/// its eigenvalues are left on the diagonal, the eigenvectors (columns) in
/// `v`.
fn jacobi_eigen(t: &mut [f64], k: usize, v: &mut [f64]) {
    v.fill(0.0);
    for i in 0..k {
        v[i * k + i] = 1.0;
    }
    for _sweep in 0..64 {
        let off: f64 = (0..k)
            .flat_map(|i| (0..k).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| t[i * k + j] * t[i * k + j])
            .sum();
        let diag: f64 = (0..k).map(|i| t[i * k + i] * t[i * k + i]).sum();
        if off <= 1e-30 * diag.max(f64::MIN_POSITIVE) {
            break;
        }
        for p in 0..k {
            for q in p + 1..k {
                let apq = t[p * k + q];
                if apq == 0.0 {
                    continue;
                }
                let theta = (t[q * k + q] - t[p * k + p]) / (2.0 * apq);
                let tan = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let tan = if theta == 0.0 { 1.0 } else { tan };
                let c = 1.0 / (tan * tan + 1.0).sqrt();
                let s = tan * c;
                for r in 0..k {
                    let (a, b) = (t[r * k + p], t[r * k + q]);
                    t[r * k + p] = c * a - s * b;
                    t[r * k + q] = s * a + c * b;
                }
                for r in 0..k {
                    let (a, b) = (t[p * k + r], t[q * k + r]);
                    t[p * k + r] = c * a - s * b;
                    t[q * k + r] = s * a + c * b;
                }
                for r in 0..k {
                    let (a, b) = (v[r * k + p], v[r * k + q]);
                    v[r * k + p] = c * a - s * b;
                    v[r * k + q] = s * a + c * b;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_finds_the_smallest_eigenpair() {
        // [[2, 1, 0], [1, -3, 1], [0, 1, 4]]
        let a = [2.0, 1.0, 0.0, 1.0, -3.0, 1.0, 0.0, 1.0, 4.0];
        let mut t = a;
        let mut vs = [0.0; 9];
        let (lam, best) = most_negative_eigenpair(&mut t, 3, &mut vs);
        let v: Vec<f64> = (0..3).map(|r| vs[r * 3 + best]).collect();
        // A v = lambda v, |v| = 1
        for i in 0..3 {
            let av: f64 = (0..3).map(|j| a[i * 3 + j] * v[j]).sum();
            assert!(
                (av - lam * v[i]).abs() < 1e-12,
                "row {i}: {av} vs {}",
                lam * v[i]
            );
        }
        assert!((dot(&v, &v) - 1.0).abs() < 1e-12);
        // the characteristic polynomial's smallest root
        let p = |x: f64| (2.0 - x) * ((-3.0 - x) * (4.0 - x) - 1.0) - (4.0 - x);
        assert!(p(lam).abs() < 1e-9 && lam < -3.0, "{lam}");
    }

    /// Solves the dense `k x k` system `a x = b` (Gaussian elimination with
    /// partial pivoting; `b` overwritten by `x`).
    fn dense_solve(a: &[f64], k: usize, b: &mut [f64]) {
        let mut m = a.to_vec();
        for c in 0..k {
            let p = (c..k)
                .max_by(|&i, &j| m[i * k + c].abs().total_cmp(&m[j * k + c].abs()))
                .unwrap();
            for j in 0..k {
                m.swap(c * k + j, p * k + j);
            }
            b.swap(c, p);
            for r in c + 1..k {
                let f = m[r * k + c] / m[c * k + c];
                for j in c..k {
                    m[r * k + j] -= f * m[c * k + j];
                }
                b[r] -= f * b[c];
            }
        }
        for c in (0..k).rev() {
            let s: f64 = (c + 1..k).map(|j| m[c * k + j] * b[j]).sum();
            b[c] = (b[c] - s) / m[c * k + c];
        }
    }

    fn inertia(a: &[f64], k: usize) -> (usize, usize) {
        let mut t = a.to_vec();
        jacobi_eigen(&mut t, k, &mut vec![0.0; k * k]);
        let pos = (0..k).filter(|&i| t[i * k + i] > 0.0).count();
        let neg = (0..k).filter(|&i| t[i * k + i] < 0.0).count();
        (pos, neg)
    }

    #[test]
    fn the_correction_gives_the_right_inertia_and_solves_the_corrected_system() {
        // W = diag(2, -0.5, 1) + coupling, one row a = (1, 0, 1): the null
        // space of a is spanned by (0, 1, 0) and (1, 0, -1), on which W has
        // the curvatures -0.5 and 3 - 2 * 0.3: one negative direction.
        let (n, dim) = (3, 4);
        #[rustfmt::skip]
        let k = [
            2.0, 0.1, -0.3, 1.0,
            0.1, -0.5, 0.2, 0.0,
            -0.3, 0.2, 1.0, 1.0,
            1.0, 0.0, 1.0, 0.0,
        ];
        assert_eq!(
            inertia(&k, dim),
            (n - 1, 2),
            "one negative eigenvalue too many"
        );
        let mut r1 = RankOne::default();
        let gamma = r1
            .search(|x| dense_solve(&k, dim, x), n, dim, 3)
            .expect("a direction of negative u^T K^-1 u");
        assert!(gamma < 0.0);
        // K' = K + sigma u u^T
        let mut kp = k;
        for i in 0..n {
            for j in 0..n {
                kp[i * dim + j] += r1.sigma * r1.u[i] * r1.u[j];
            }
        }
        assert_eq!(
            inertia(&kp, dim),
            (n, 1),
            "the right inertia after the correction"
        );
        // The corrected solve is K'^-1 b, and the product is K' x.
        let b = [0.3, -1.0, 0.7, 2.0];
        let mut x = b;
        dense_solve(&k, dim, &mut x);
        r1.correct_solve(&mut x);
        for i in 0..dim {
            let mut kx: f64 = (0..dim).map(|j| k[i * dim + j] * x[j]).sum();
            if i < n {
                let mut out = [0.0; 3];
                r1.add_product(&x[..n], &mut out);
                kx += out[i];
            }
            assert!((kx - b[i]).abs() < 1e-12, "row {i}: {kx} against {}", b[i]);
        }
        // The direction is the negative curvature's: mostly (0, 1, 0).
        assert!(r1.u[1].abs() > 0.9, "{:?}", r1.u);
    }

    #[test]
    fn a_search_that_finds_nothing_in_k_solves_goes_on() {
        // K = W = diag(-1, 1, 1, 1, 1, 1) (no constraints): from the start
        // (all ones) one solve sees the curvature (-1 + 5) / 6 > 0; the
        // extended Krylov space holds e1 and its eigenvalue -1.
        let n = 6;
        let diag = [-1.0, 1.0, 1.0, 1.0, 1.0, 1.0];
        let solve = |x: &mut [f64]| {
            for (xi, d) in x.iter_mut().zip(&diag) {
                *xi /= d;
            }
        };
        let mut r1 = RankOne::default();
        let mut solves = 0;
        let found = r1.search(
            |x| {
                solves += 1;
                solve(x)
            },
            n,
            n,
            1,
        );
        let gamma = found.expect("a direction in the extended space");
        assert!((gamma + 1.0).abs() < 1e-12, "gamma of e1: {gamma}");
        assert_eq!(solves, 2, "the second solve exhausts the Krylov space");
        assert!((r1.u[0].abs() - 1.0).abs() < 1e-12, "{:?}", r1.u);
    }
}
