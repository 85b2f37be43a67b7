//! The full primal-dual system: elimination of bound multipliers and
//! auxiliaries, back-substitution, and iterative refinement on the
//! unreduced system (IPOPT's `PDFullSpaceSolver`).
//!
//! All buffers are allocated in [`PdSystem::new`]; nothing in the iteration
//! allocates.

use std::time::Instant;

use super::Kkt;
use super::rank_one::RankOne;
use crate::layout::{Iterate, Layout};
use crate::linsolve::{FactorError, Inertia};
use crate::solution::Statistics;

/// The refined solution still has a residual ratio above
/// `linsolve_residual_ratio_singular`: treat the matrix as singular.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PoorSolve(pub f64);

/// Refinement parameters (from the settings).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Refinement {
    pub min_steps: u32,
    pub max_steps: u32,
    pub ratio_max: f64,
    pub ratio_singular: f64,
}

/// Data of the current Newton matrix and work buffers.
pub(crate) struct PdSystem {
    /// `Sigma_x` + extra diagonal Hessian (restoration proximity term).
    pub sigma_x: Vec<f64>,
    /// `Sigma_a` of the auxiliaries.
    pub sigma_a: Vec<f64>,
    d_aux: Vec<f64>,
    /// Perturbations of the last factorisation (`dc` without the static part).
    pub dw: f64,
    pub dc: f64,
    /// Static constraint regularisation: present in the factorised matrix,
    /// absent from the system that refinement solves (see [`PdSystem::factor`]).
    dc_static: f64,
    s_lo: Vec<f64>,
    s_up: Vec<f64>,
    red: Vec<f64>,
    rhat_w: Vec<f64>,
    resid: Iterate,
    corr: Iterate,
    /// Residual ratio of the last solve.
    pub last_ratio: f64,
    /// `W dx` buffer of the curvature test.
    wx: Vec<f64>,
    /// The rank-one correction of the current factorisation, if any
    /// ([`PdSystem::correct_rank_one`]).
    rank_one: RankOne,
}

impl PdSystem {
    pub fn new(lay: &Layout, dc_static: f64) -> Self {
        Self {
            dc_static,
            sigma_x: vec![0.0; lay.n],
            sigma_a: vec![0.0; lay.na],
            d_aux: vec![0.0; lay.na],
            dw: 0.0,
            dc: 0.0,
            s_lo: vec![0.0; lay.lo_idx.len()],
            s_up: vec![0.0; lay.up_idx.len()],
            red: vec![0.0; lay.n + lay.m],
            rhat_w: vec![0.0; lay.nw()],
            resid: Iterate::zeros(lay),
            corr: Iterate::zeros(lay),
            last_ratio: 0.0,
            wx: vec![0.0; lay.n],
            rank_one: RankOne::default(),
        }
    }

    /// For a factorisation with one negative eigenvalue too many: searches
    /// with up to `solves` solves for the rank-one Hessian correction that
    /// gives the matrix the right inertia ([`super::rank_one`]); the
    /// solves and products that follow use it, until the next
    /// factorisation. Whether one was found.
    pub fn correct_rank_one(
        &mut self,
        kkt: &mut Kkt,
        lay: &Layout,
        solves: u32,
        stats: &mut Statistics,
    ) -> bool {
        self.rank_one
            .search(
                |x| kkt.solve(x, stats),
                lay.n,
                lay.n + lay.m,
                solves as usize,
            )
            .is_some()
    }

    /// Curvature of the primal part of `sol`: `(d^T (W + Sigma + dw I) d,
    /// d^T d)` over `d = sol.w` (the regularisation term only if `with_dw`).
    /// The inertia-free test of Chiang and Zavala ("An inertia-free filter
    /// line-search algorithm for large-scale nonlinear programming",
    /// Comput. Optim. Appl. 64 (2016), eq. (3.3)) accepts a step computed
    /// with the wrong inertia when the first is at least `alpha_n` times
    /// the second (IPOPT's `neg_curv_test_tol`, `neg_curv_test_reg`).
    pub fn curvature(
        &mut self,
        kkt: &Kkt,
        lay: &Layout,
        hess: &[f64],
        sol: &Iterate,
        with_dw: bool,
    ) -> (f64, f64) {
        let n = lay.n;
        self.wx.fill(0.0);
        kkt.hess_mv(hess, &sol.w[..n], &mut self.wx);
        let mut dwd = 0.0;
        let mut dd = 0.0;
        for j in 0..n {
            let d = sol.w[j];
            dwd += d * (self.wx[j] + self.sigma_x[j] * d);
            dd += d * d;
        }
        for k in 0..lay.na {
            let d = sol.w[n + k];
            dwd += self.sigma_a[k] * d * d;
            dd += d * d;
        }
        if with_dw {
            dwd += self.dw * dd;
        }
        (dwd, dd)
    }

    /// Computes the bound slacks and `Sigma` at the iterate `it`; `hess_diag`
    /// is an extra diagonal Hessian term on `x` (zero in the original phase).
    pub fn update_sigma(&mut self, lay: &Layout, it: &Iterate, hess_diag: &[f64]) {
        let (s_lo, s_up) = (&mut self.s_lo, &mut self.s_up);
        crate::layout::join_if(
            lay.split_bounds(),
            || lay.slack_lo(&it.w, s_lo),
            || lay.slack_up(&it.w, s_up),
        );
        let n = lay.n;
        self.sigma_x.copy_from_slice(hess_diag);
        self.sigma_a.fill(0.0);
        for (k, &j) in lay.lo_idx.iter().enumerate() {
            let s = it.zl[k] / self.s_lo[k];
            if j < n {
                self.sigma_x[j] += s;
            } else {
                self.sigma_a[j - n] += s;
            }
        }
        for (k, &j) in lay.up_idx.iter().enumerate() {
            let s = it.zu[k] / self.s_up[k];
            if j < n {
                self.sigma_x[j] += s;
            } else {
                self.sigma_a[j - n] += s;
            }
        }
    }

    /// Factorises `K` for perturbations `dw`, `dc`; with `Some((hess, jac))`
    /// the Hessian (`None`: zero) and Jacobian values are assembled first
    /// (needed once per matrix, not for the inertia-correction retries).
    ///
    /// The factorised `(2,2)` block is `-(dc + dc_static) I - E`, but the
    /// system that [`PdSystem::solve`] refines against has `-dc I - E`: the
    /// static part only stabilises the unpivoted `L D L^T` (a primal-dual
    /// regularisation removed by iterative refinement, as in Altman and
    /// Gondzio, "Regularized symmetric indefinite systems in interior point
    /// methods for linear and quadratic optimization", Optim. Methods Softw.
    /// 11 (1999)), so it does not bias the Newton step. Where refinement
    /// cannot remove it (nearly dependent constraints), the residual test
    /// fails and the matrix is treated as singular: `dc` proper is raised.
    pub fn factor(
        &mut self,
        kkt: &mut Kkt,
        lay: &Layout,
        values: Option<(Option<&[f64]>, &[f64])>,
        dw: f64,
        dc: f64,
        stats: &mut Statistics,
    ) -> Result<Inertia, FactorError> {
        self.rank_one.clear();
        if let Some((hess, jac)) = values {
            kkt.assemble(hess, jac);
        }
        self.dw = dw;
        self.dc = dc;
        let ((diag_x, diag_c), paired) = kkt.shift_mut();
        for (d, s) in diag_x.iter_mut().zip(&self.sigma_x) {
            *d = s + dw;
        }
        for (d, s) in self.d_aux.iter_mut().zip(&self.sigma_a) {
            *d = s + dw;
        }
        let dc_factor = dc + self.dc_static;
        for (i, (d, &active)) in diag_c.iter_mut().zip(&lay.row_active).enumerate() {
            // A row in a 2 x 2 pivot needs no static regularisation (its
            // block [h a; a -dc] is nonsingular with a != 0): the factorised
            // matrix is then the system itself, its solve needs no refinement.
            let in_pair = paired.get(i).copied().unwrap_or(false);
            *d = match (active, in_pair) {
                (false, _) => -1.0,
                (true, true) => -dc,
                (true, false) => -dc_factor,
            };
        }
        for k in 0..lay.na {
            diag_c[lay.aux_row[k]] -= 1.0 / self.d_aux[k];
        }
        kkt.factor(stats)
    }

    /// Least-squares multipliers (Waechter and Biegler 2006, eq. (36)): solves
    /// `[I A^T; A 0] [d; y] = [rhs_w; 0]` (with the static `dc`, not refined) and writes `y`.
    pub fn least_squares(
        &mut self,
        kkt: &mut Kkt,
        lay: &Layout,
        jac: &[f64],
        rhs_w: &[f64],
        y: &mut [f64],
        stats: &mut Statistics,
    ) -> Result<(), FactorError> {
        self.sigma_x.fill(1.0);
        self.sigma_a.fill(1.0);
        let inertia = self.factor(kkt, lay, Some((None, jac)), 0.0, 0.0, stats)?;
        if inertia.negative != lay.m {
            return Err(FactorError::ZeroPivot(0));
        }
        let n = lay.n;
        self.red[..n].copy_from_slice(&rhs_w[..n]);
        self.red[n..].fill(0.0);
        for k in 0..lay.na {
            self.red[n + lay.aux_row[k]] -= lay.aux_sign[k] * rhs_w[n + k] / self.d_aux[k];
        }
        kkt.solve(&mut self.red, stats);
        y.copy_from_slice(&self.red[n..]);
        Ok(())
    }

    /// One solve of `M sol = rhs` with the current factorisation (no refinement).
    fn solve_once(
        &mut self,
        kkt: &mut Kkt,
        lay: &Layout,
        it: &Iterate,
        rhs: &Iterate,
        sol: &mut Iterate,
        stats: &mut Statistics,
    ) {
        let n = lay.n;
        self.rhat_w.copy_from_slice(&rhs.w);
        for (k, &j) in lay.lo_idx.iter().enumerate() {
            self.rhat_w[j] += rhs.zl[k] / self.s_lo[k];
        }
        for (k, &j) in lay.up_idx.iter().enumerate() {
            self.rhat_w[j] -= rhs.zu[k] / self.s_up[k];
        }
        self.red[..n].copy_from_slice(&self.rhat_w[..n]);
        self.red[n..].copy_from_slice(&rhs.y);
        for k in 0..lay.na {
            self.red[n + lay.aux_row[k]] -= lay.aux_sign[k] * self.rhat_w[n + k] / self.d_aux[k];
        }
        kkt.solve(&mut self.red, stats);
        self.rank_one.correct_solve(&mut self.red);
        sol.w[..n].copy_from_slice(&self.red[..n]);
        sol.y.copy_from_slice(&self.red[n..]);
        for k in 0..lay.na {
            sol.w[n + k] =
                (self.rhat_w[n + k] - lay.aux_sign[k] * sol.y[lay.aux_row[k]]) / self.d_aux[k];
        }
        let Iterate { w, zl, zu, .. } = sol;
        let (s_lo, s_up) = (&self.s_lo, &self.s_up);
        crate::layout::join_if(
            lay.split_bounds(),
            || {
                for (k, &j) in lay.lo_idx.iter().enumerate() {
                    zl[k] = (rhs.zl[k] - it.zl[k] * w[j]) / s_lo[k];
                }
            },
            || {
                for (k, &j) in lay.up_idx.iter().enumerate() {
                    zu[k] = (rhs.zu[k] + it.zu[k] * w[j]) / s_up[k];
                }
            },
        );
    }

    /// `out = M v` for the full (perturbed) primal-dual matrix.
    #[allow(clippy::too_many_arguments)]
    fn apply(
        &self,
        kkt: &Kkt,
        lay: &Layout,
        it: &Iterate,
        hess: &[f64],
        hess_diag: &[f64],
        jac: &[f64],
        v: &Iterate,
        out: &mut Iterate,
    ) {
        let n = lay.n;
        let (dw, dc) = (self.dw, self.dc);
        let Iterate { w, y, zl, zu } = out;
        // The primal rows and the constraint and bound rows read `v` and
        // write disjoint outputs, each in the order of the one-pass product
        // it replaces (bitwise the same), so they run on the two cores.
        let mut primal_rows = || {
            for j in 0..n {
                w[j] = (hess_diag[j] + dw) * v.w[j];
            }
            for k in 0..lay.na {
                w[n + k] = dw * v.w[n + k] + lay.aux_sign[k] * v.y[lay.aux_row[k]];
            }
            kkt.hess_mv(hess, &v.w[..n], &mut w[..n]);
            for (k, &j) in lay.lo_idx.iter().enumerate() {
                w[j] -= v.zl[k];
            }
            for (k, &j) in lay.up_idx.iter().enumerate() {
                w[j] += v.zu[k];
            }
            kkt.jac_t_mv(jac, &v.y, &mut w[..n]);
            self.rank_one.add_product(&v.w[..n], &mut w[..n]);
        };
        let mut constraint_and_bound_rows = || {
            for i in 0..lay.m {
                y[i] = if lay.row_active[i] {
                    -dc * v.y[i]
                } else {
                    -v.y[i]
                };
            }
            kkt.jac_mv(jac, &v.w[..n], y);
            for k in 0..lay.na {
                y[lay.aux_row[k]] += lay.aux_sign[k] * v.w[n + k];
            }
            for (k, &j) in lay.lo_idx.iter().enumerate() {
                zl[k] = it.zl[k] * v.w[j] + self.s_lo[k] * v.zl[k];
            }
            for (k, &j) in lay.up_idx.iter().enumerate() {
                zu[k] = -it.zu[k] * v.w[j] + self.s_up[k] * v.zu[k];
            }
        };
        if kkt.products_in_parallel() {
            rayon::join(primal_rows, constraint_and_bound_rows);
        } else {
            primal_rows();
            constraint_and_bound_rows();
        }
    }

    /// Solves `M sol = rhs` with iterative refinement on the full system.
    /// `Err` if the residual stays above `ratio_singular`.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        kkt: &mut Kkt,
        lay: &Layout,
        it: &Iterate,
        hess: &[f64],
        hess_diag: &[f64],
        jac: &[f64],
        rhs: &Iterate,
        sol: &mut Iterate,
        refine: Refinement,
        stats: &mut Statistics,
    ) -> Result<(), PoorSolve> {
        self.solve_once(kkt, lay, it, rhs, sol, stats);
        let nrm_rhs = rhs.amax();
        let mut steps = 0;
        let t = Instant::now();
        let mut ratio = self.residual_ratio(kkt, lay, it, hess, hess_diag, jac, rhs, sol, nrm_rhs);
        stats.residual.record(t.elapsed());
        loop {
            if steps >= refine.min_steps && ratio <= refine.ratio_max {
                break;
            }
            if steps >= refine.max_steps {
                break;
            }
            // Correction: M corr = resid.
            let mut corr = std::mem::take(&mut self.corr);
            let resid = std::mem::take(&mut self.resid);
            self.solve_once(kkt, lay, it, &resid, &mut corr, stats);
            self.resid = resid;
            sol.axpy(1.0, &corr);
            self.corr = corr;
            steps += 1;
            let t = Instant::now();
            let new_ratio =
                self.residual_ratio(kkt, lay, it, hess, hess_diag, jac, rhs, sol, nrm_rhs);
            stats.residual.record(t.elapsed());
            let stalled = new_ratio > 0.999_999_999 * ratio;
            ratio = new_ratio;
            if stalled && steps >= refine.min_steps {
                break;
            }
        }
        self.last_ratio = ratio;
        if ratio.is_finite() && ratio <= refine.ratio_singular {
            Ok(())
        } else {
            Err(PoorSolve(ratio))
        }
    }

    /// Computes `resid = rhs - M sol` and IPOPT's residual ratio
    /// `|resid| / (min(|sol|, 1e6 |rhs|) + |rhs|)`.
    #[allow(clippy::too_many_arguments)]
    fn residual_ratio(
        &mut self,
        kkt: &Kkt,
        lay: &Layout,
        it: &Iterate,
        hess: &[f64],
        hess_diag: &[f64],
        jac: &[f64],
        rhs: &Iterate,
        sol: &Iterate,
        nrm_rhs: f64,
    ) -> f64 {
        let mut resid = std::mem::take(&mut self.resid);
        self.apply(kkt, lay, it, hess, hess_diag, jac, sol, &mut resid);
        // resid = rhs - M sol
        for (r, b) in [
            (&mut resid.w, &rhs.w),
            (&mut resid.y, &rhs.y),
            (&mut resid.zl, &rhs.zl),
            (&mut resid.zu, &rhs.zu),
        ] {
            for (ri, bi) in r.iter_mut().zip(b.iter()) {
                *ri = bi - *ri;
            }
        }
        let nrm_resid = resid.amax();
        self.resid = resid;
        let nrm_sol = sol.amax();
        let denom = nrm_sol.min(1e6 * nrm_rhs) + nrm_rhs;
        if nrm_resid == 0.0 {
            0.0
        } else if denom == 0.0 || !nrm_sol.is_finite() || !nrm_resid.is_finite() {
            f64::INFINITY
        } else {
            nrm_resid / denom
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::setup::{RowKind, Setup};

    /// A tiny problem: n = 3 free variables, m = 2 rows (one equality, one
    /// inequality with a slack), bounds on x0 (lower) and the slack (both).
    fn fixture() -> (Setup, Layout) {
        let setup = Setup {
            n_full: 3,
            m: 2,
            x_l: vec![0.0, f64::NEG_INFINITY, f64::NEG_INFINITY],
            x_u: vec![f64::INFINITY; 3],
            g_l: vec![1.0, 0.0],
            g_u: vec![1.0, 2.0],
            x0: vec![1.0; 3],
            free: vec![0, 1, 2],
            free_of: vec![0, 1, 2],
            row_kind: vec![RowKind::Equality, RowKind::Inequality],
            jac_rows: vec![0, 0, 1, 1],
            jac_cols: vec![0, 1, 1, 2],
            hess_rows: vec![0, 1, 2, 2],
            hess_cols: vec![0, 0, 1, 2],
        };
        let mut lay = Layout {
            n: 3,
            m: 2,
            na: 1,
            aux_row: vec![1],
            aux_sign: vec![-1.0],
            aux_cost: vec![0.0],
            rhs: vec![1.0, 0.0],
            row_active: vec![true, true],
            lo_idx: vec![0, 3],
            lo_val: vec![0.0, 0.0],
            lo_only: vec![],
            up_idx: vec![3],
            up_val: vec![2.0],
            up_only: vec![],
        };
        lay.finish();
        (setup, lay)
    }

    #[test]
    fn full_system_residual_is_small_and_inertia_right() {
        let (setup, lay) = fixture();
        let mut stats = Statistics::default();
        let mut kkt = Kkt::sequential(&setup, &mut stats);
        let hess = [2.0, 0.5, -0.3, 1.5];
        let jac = [1.0, 2.0, -1.0, 0.7];
        let it = Iterate {
            w: vec![0.5, 1.0, -1.0, 0.8],
            y: vec![0.3, -0.2],
            zl: vec![1.0, 0.5],
            zu: vec![0.25],
        };
        let mut pd = PdSystem::new(&lay, 1e-9);
        pd.update_sigma(&lay, &it, &[0.0; 3]);
        let inertia = pd
            .factor(
                &mut kkt,
                &lay,
                Some((Some(&hess[..]), &jac[..])),
                1e-3,
                0.0,
                &mut stats,
            )
            .expect("factor");
        assert_eq!((inertia.positive, inertia.negative), (3, 2));
        let rhs = Iterate {
            w: vec![1.0, -2.0, 0.5, 0.1],
            y: vec![0.3, 1.0],
            zl: vec![0.2, -0.1],
            zu: vec![0.4],
        };
        let mut sol = Iterate::zeros(&lay);
        let refine = Refinement {
            min_steps: 1,
            max_steps: 10,
            ratio_max: 1e-14,
            ratio_singular: 1e-5,
        };
        pd.solve(
            &mut kkt, &lay, &it, &hess, &[0.0; 3], &jac, &rhs, &mut sol, refine, &mut stats,
        )
        .expect("solve");
        let mut out = Iterate::zeros(&lay);
        pd.apply(&kkt, &lay, &it, &hess, &[0.0; 3], &jac, &sol, &mut out);
        out.axpy(-1.0, &rhs);
        assert!(out.amax() < 1e-13, "residual {}", out.amax());
    }

    #[test]
    fn negative_curvature_gives_wrong_inertia() {
        let (setup, lay) = fixture();
        let mut stats = Statistics::default();
        let mut kkt = Kkt::sequential(&setup, &mut stats);
        // Strongly negative curvature in x0 and x2; x0 is barely bounded.
        let hess = [-50.0, 0.0, 0.0, -50.0];
        let jac = [1.0, 2.0, -1.0, 0.7];
        let it = Iterate {
            w: vec![10.0, 1.0, -1.0, 0.8],
            y: vec![0.0, 0.0],
            zl: vec![1e-3, 0.5],
            zu: vec![0.25],
        };
        let mut pd = PdSystem::new(&lay, 1e-9);
        pd.update_sigma(&lay, &it, &[0.0; 3]);
        let inertia = pd
            .factor(
                &mut kkt,
                &lay,
                Some((Some(&hess[..]), &jac[..])),
                0.0,
                0.0,
                &mut stats,
            )
            .expect("factor");
        assert!(inertia.negative > 2, "{inertia:?}");
        // A large enough dw restores it.
        let inertia = pd
            .factor(&mut kkt, &lay, None, 100.0, 0.0, &mut stats)
            .expect("factor");
        assert_eq!((inertia.positive, inertia.negative), (3, 2));
    }
}
