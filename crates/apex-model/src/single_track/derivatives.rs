//! Exact derivatives of the single-track outputs, two ways.
//!
//! **Blocks (the hot path).** Each output row is `y_r = a_r(z) t'(z)` (a
//! time-domain rate times `t'`), a constraint `c(z)`, or the running cost
//! `q(z) t'(z)`. The heavy rates and constraints depend on few variables:
//!
//! | block | local variables | outputs |
//! |---|---|---|
//! | kinematics | `u, v, n, alpha` | `t'`, `dn/dt` |
//! | powertrain | `p_dc = eta_r P_g + P_b, u` | `P_t`, motor limits |
//! | chassis | `u, v, Omega, delta, P_w = P_t + P_h` | `du/dt, dv/dt, dOmega/dt`, adherence |
//! | battery | `Q_b, P_b` | `i_b` |
//!
//! and the rest (`Omega`, `m u j`, `omega_delta`, `q`) are differentiated by
//! hand. Each block is one forward-mode pass in its own (static, 2 to 5)
//! local variables ([`Dual`] for the Jacobian, [`HyperDual`] for the
//! Hessian), mapped to `z` by a linear [`LocalMap`]. The chassis input
//! `P_w` is an intermediate: its gradient enters the chassis map (chain
//! rule, first order) and `dW/dP_w H(P_t)` is added in the powertrain's
//! variables (second order). With
//! `A = sum_r w_r a_r + w_l q` and `C = sum_c w_c c`, the weighted Hessian
//! is assembled by the product rule
//!
//! ```text
//! H(sum w_i y_i) = t' H(A) + A H(t') + grad A grad t'^T + grad t' grad A^T + H(C)
//! ```
//!
//! **Reference.** [`SingleTrack::eval_jacobian_reference`] and
//! [`SingleTrack::eval_hessian_reference`] run [`SingleTrack::outputs`]
//! once in `DualSVec64<n_z - 1>` / `Dual2SVec64<n_z - 1>` over every
//! variable but `t` (no output depends on `t`). Tests prove the two paths
//! equal; the benches compare their cost.

use num_dual::{Dual2SVec64, DualSVec64};

use crate::dual::Dual;
use crate::hyperdual::HyperDual;

use super::SingleTrack;
use super::layout::{MAX_NY, MAX_NZ};
use crate::ad::{
    LocalMap, dual1_gradient, dual2_hessian, grad1, grad2, hess2, seed1, seed2, symmetrize,
};
use crate::kinematics::{heading_per_metre, lateral_rate, time_per_metre};
use crate::scalar::Scalar;
use crate::vehicle::RoadPoint;

#[inline]
fn row(jac: &mut [f64], nz: usize, r: usize) -> &mut [f64] {
    &mut jac[r * nz..(r + 1) * nz]
}

/// Row of `y = a t'` for a rate `a` of a block: `t' grad a + a grad t'`;
/// returns the value.
#[inline]
fn rate_row<const K: usize>(
    jac_row: &mut [f64],
    map: &LocalMap<K>,
    a: &Dual<K>,
    kin: &LocalMap<4>,
    tau: f64,
    g_tau: &[f64; 4],
) -> f64 {
    map.add_gradient(&grad1(a), tau, jac_row);
    kin.add_gradient(g_tau, a.re, jac_row);
    a.re * tau
}

impl SingleTrack {
    /// Outputs and their derivative along `dz` by one forward-mode pass of
    /// [`SingleTrack::outputs`] in one direction (the path
    /// [`eval_directional`](crate::VehicleModel::eval_directional) takes).
    pub(super) fn directional(
        &self,
        z: &[f64],
        kappa: f64,
        dz: &[f64],
        y: &mut [f64],
        dy: &mut [f64],
    ) {
        let nz = self.layout.nz;
        let ny = self.layout.ny;
        let mut zs = [Dual::<1>::constant(0.0); MAX_NZ];
        for ((zs, &z), &d) in zs.iter_mut().zip(&z[..nz]).zip(&dz[..nz]) {
            *zs = Dual::with_gradient(z, [d]);
        }
        let mut ys = [Dual::<1>::constant(0.0); MAX_NY];
        self.outputs(&zs[..nz], kappa, &mut ys[..ny]);
        for ((y, dy), v) in y.iter_mut().zip(dy.iter_mut()).zip(&ys[..ny]) {
            *y = v.re;
            *dy = v.gradient()[0];
        }
    }

    /// Outputs and Jacobian by blocks (the path [`eval_jacobian`](crate::VehicleModel::eval_jacobian) takes).
    pub(super) fn jacobian_blocks(&self, z: &[f64], kappa: f64, y: &mut [f64], jac: &mut [f64]) {
        let l = &self.layout;
        let p = &self.phys;
        let nz = l.nz;
        jac[..l.ny * nz].fill(0.0);
        let kin = &self.kin_map;

        let [u, v, n, al] = seed1(kin.values(z));
        let tp = time_per_metre(u, v, n, al, kappa);
        let nd = lateral_rate(u, v, al);
        let tau = tp.re;
        let g_tau = grad1(&tp);

        let [x_pt, u_pt] = seed1(self.pt_map.values(z));
        let tr = p.pt.traction(x_pt, u_pt);
        let drv = &self.chassis_map(grad1(&tr.p_t));
        let [cu, cv, com, cde, cpw] =
            seed1([z[l.u], z[l.v], z[l.om], z[l.de], tr.p_t.re + z[l.ph]]);
        let d = p.chassis(cu, cv, com, cde, cpw);

        y[l.t] = tau;
        kin.add_gradient(&g_tau, 1.0, row(jac, nz, l.t));
        y[l.u] = rate_row(row(jac, nz, l.u), drv, &d.du, kin, tau, &g_tau);
        y[l.v] = rate_row(row(jac, nz, l.v), drv, &d.dv, kin, tau, &g_tau);
        y[l.om] = rate_row(row(jac, nz, l.om), drv, &d.dom, kin, tau, &g_tau);
        y[l.n] = rate_row(row(jac, nz, l.n), kin, &nd, kin, tau, &g_tau);

        // alpha' = Omega t' - kappa
        y[l.al] = heading_per_metre(z[l.om], tau, kappa);
        let r = row(jac, nz, l.al);
        r[l.om] += tau;
        kin.add_gradient(&g_tau, z[l.om], r);

        // power states: (m u j) t'
        let zu = z[l.u];
        let mut power = |state: usize, j: usize| {
            let a = p.power_rate(zu, z[j]);
            let r = row(jac, nz, state);
            r[l.u] += tau * p.m * z[j];
            r[j] += tau * p.m * zu;
            kin.add_gradient(&g_tau, a, r);
            y[state] = a * tau;
        };
        power(l.pg, l.jg);
        if let (Some(pb), Some(jb)) = (l.pb, l.jb) {
            power(pb, jb);
        }
        power(l.ph, l.jh);

        // steering: omega_delta t'
        y[l.de] = z[l.wd] * tau;
        let r = row(jac, nz, l.de);
        r[l.wd] += tau;
        kin.add_gradient(&g_tau, z[l.wd], r);

        // constraints of the drive block
        y[l.c_adh_f] = d.adh_f.re;
        drv.add_gradient(&grad1(&d.adh_f), 1.0, row(jac, nz, l.c_adh_f));
        y[l.c_adh_r] = d.adh_r.re;
        drv.add_gradient(&grad1(&d.adh_r), 1.0, row(jac, nz, l.c_adh_r));
        for (c, slip, limit) in self.slip_rows(&d) {
            y[c] = slip.re / limit;
            drv.add_gradient(&grad1(&slip), 1.0 / limit, row(jac, nz, c));
        }
        for (k, &c) in l.c_motor[..l.n_motor].iter().enumerate() {
            let limit = &tr.motor.limits[k];
            y[c] = limit.re;
            self.pt_map
                .add_gradient(&grad1(limit), 1.0, row(jac, nz, c));
        }

        // battery block
        if let (Some(q), Some(c), Some(bm)) = (l.q, l.c_ib, &self.battery_map) {
            let [bq, bp] = seed1(bm.values(z));
            let ib = p.battery_current(bq, bp);
            y[q] = rate_row(row(jac, nz, q), bm, &(-ib), kin, tau, &g_tau);
            let i_dis = self.max_discharge_current();
            y[c] = ib.re / i_dis;
            bm.add_gradient(&grad1(&ib), 1.0 / i_dis, row(jac, nz, c));
        }

        // running cost q t'
        let jb = l.jb.map_or(0.0, |i| z[i]);
        let qc = p.regularisation_rate(z[l.wd], z[l.jg], jb, z[l.jh]);
        y[l.l] = qc * tau;
        let r = row(jac, nz, l.l);
        r[l.wd] += tau * p.reg * 2.0 * z[l.wd];
        r[l.jg] += tau * p.reg * 0.02 * z[l.jg];
        if let Some(i) = l.jb {
            r[i] += tau * p.reg * 0.02 * z[i];
        }
        r[l.jh] += tau * p.reg * 0.02 * z[l.jh];
        kin.add_gradient(&g_tau, qc, r);
    }

    /// Weighted Hessian by blocks (the path [`eval_hessian`](crate::VehicleModel::eval_hessian) takes).
    pub(super) fn hessian_blocks(&self, z: &[f64], kappa: f64, w: &[f64], hess: &mut [f64]) {
        let l = &self.layout;
        let p = &self.phys;
        let nz = l.nz;
        hess[..nz * nz].fill(0.0);
        let kin = &self.kin_map;

        // A = sum_r w_r a_r + w_l q (value a, gradient ga); t' H(A) goes
        // into `hess` as the terms are met, the rest at the end.
        let mut a = 0.0;
        let mut ga = [0.0; MAX_NZ];

        let [u, v, n, al] = seed2(kin.values(z));
        let tp = time_per_metre(u, v, n, al, kappa);
        let tau = tp.re;
        a += w[l.t];

        let nd = lateral_rate(u, v, al);
        a += w[l.n] * nd.re;
        kin.add_gradient(&grad2(&nd), w[l.n], &mut ga);
        kin.add_hessian(&hess2(&nd), tau * w[l.n], hess, nz);

        // powertrain, then chassis on P_w = P_t + P_h
        let [x_pt, u_pt] = seed2(self.pt_map.values(z));
        let tr = p.pt.traction(x_pt, u_pt);
        let drv = self.chassis_map(grad2(&tr.p_t));
        let [cu, cv, com, cde, cpw] =
            seed2([z[l.u], z[l.v], z[l.om], z[l.de], tr.p_t.re + z[l.ph]]);
        let d = p.chassis(cu, cv, com, cde, cpw);
        let rates: HyperDual<5> = d.du * w[l.u] + d.dv * w[l.v] + d.dom * w[l.om];
        let mut cons = d.adh_f * w[l.c_adh_f] + d.adh_r * w[l.c_adh_r];
        for (c, slip, limit) in self.slip_rows(&d) {
            cons = cons + slip * (w[c] / limit);
        }
        a += rates.re;
        drv.add_gradient(&grad2(&rates), 1.0, &mut ga);
        let chassis = rates * tau + cons;
        drv.add_hessian(&hess2(&chassis), 1.0, hess, nz);
        // second order through P_w, and the motor limits, in (p_dc, u)
        let mut h_pt = scaled(&hess2(&tr.p_t), grad2(&chassis)[4]);
        for (k, &c) in l.c_motor[..l.n_motor].iter().enumerate() {
            add_scaled(&mut h_pt, &hess2(&tr.motor.limits[k]), w[c]);
        }
        self.pt_map.add_hessian(&h_pt, 1.0, hess, nz);

        if let (Some(q), Some(c), Some(bm)) = (l.q, l.c_ib, &self.battery_map) {
            let [bq, bp] = seed2(bm.values(z));
            let ib = p.battery_current(bq, bp);
            a -= w[q] * ib.re;
            bm.add_gradient(&grad2(&ib), -w[q], &mut ga);
            let scale = -tau * w[q] + w[c] / self.max_discharge_current();
            bm.add_hessian(&hess2(&ib), scale, hess, nz);
        }

        // alpha: a = Omega
        a += w[l.al] * z[l.om];
        ga[l.om] += w[l.al];

        // power states: a = m u j
        let zu = z[l.u];
        let mut power = |state: usize, j: usize| {
            let ws = w[state] * p.m;
            a += ws * zu * z[j];
            ga[l.u] += ws * z[j];
            ga[j] += ws * zu;
            hess[l.u * nz + j] += tau * ws;
            hess[j * nz + l.u] += tau * ws;
        };
        power(l.pg, l.jg);
        if let (Some(pb), Some(jb)) = (l.pb, l.jb) {
            power(pb, jb);
        }
        power(l.ph, l.jh);

        // steering: a = omega_delta
        a += w[l.de] * z[l.wd];
        ga[l.wd] += w[l.de];

        // running cost: q = r (omega_delta^2 + (j_g^2 + j_b^2 + j_h^2) / 100)
        let wl = w[l.l] * p.reg;
        let jb = l.jb.map_or(0.0, |i| z[i]);
        a += w[l.l] * p.regularisation_rate(z[l.wd], z[l.jg], jb, z[l.jh]);
        ga[l.wd] += wl * 2.0 * z[l.wd];
        hess[l.wd * nz + l.wd] += tau * wl * 2.0;
        for j in [Some(l.jg), l.jb, Some(l.jh)].into_iter().flatten() {
            ga[j] += wl * 0.02 * z[j];
            hess[j * nz + j] += tau * wl * 0.02;
        }

        // the t' terms: A H(t') + grad A grad t'^T + grad t' grad A^T
        kin.add_hessian(&hess2(&tp), a, hess, nz);
        let g_tau = grad2(&tp);
        for (k, &gk) in g_tau.iter().enumerate() {
            if gk == 0.0 {
                continue;
            }
            let i = kin.index(k);
            for (j, &gj) in ga[..nz].iter().enumerate() {
                hess[i * nz + j] += gk * gj;
                hess[j * nz + i] += gk * gj;
            }
        }
        symmetrize(hess, nz);
    }

    /// Outputs and Jacobian by one `DualSVec64` pass of [`outputs`](Self::outputs)
    /// over all variables but `t` (reference for tests and benches).
    pub fn eval_jacobian_reference(
        &self,
        z: &[f64],
        road: &RoadPoint,
        y: &mut [f64],
        jac: &mut [f64],
    ) {
        match self.layout.nz {
            15 => self.jacobian_reference::<14>(z, road.kappa, y, jac),
            12 => self.jacobian_reference::<11>(z, road.kappa, y, jac),
            nz => unreachable!("single-track layout with n_z = {nz}"),
        }
    }

    /// Weighted Hessian by one `Dual2SVec64` pass of [`outputs`](Self::outputs)
    /// over all variables but `t` (reference for tests and benches).
    pub fn eval_hessian_reference(&self, z: &[f64], road: &RoadPoint, w: &[f64], hess: &mut [f64]) {
        match self.layout.nz {
            15 => self.hessian_reference::<14>(z, road.kappa, w, hess),
            12 => self.hessian_reference::<11>(z, road.kappa, w, hess),
            nz => unreachable!("single-track layout with n_z = {nz}"),
        }
    }

    fn jacobian_reference<const NV: usize>(
        &self,
        z: &[f64],
        kappa: f64,
        y: &mut [f64],
        jac: &mut [f64],
    ) {
        let (nz, ny) = (self.layout.nz, self.layout.ny);
        assert_eq!(NV + 1, nz);
        let zs = seeded(z, nz, |x, i| DualSVec64::<NV>::from_re(x).derivative(i));
        let mut ys = [DualSVec64::<NV>::from_re(0.0); MAX_NY];
        self.outputs(&zs[..nz], kappa, &mut ys[..ny]);
        for r in 0..ny {
            y[r] = ys[r].re;
            let g = dual1_gradient(&ys[r]);
            jac[r * nz] = 0.0;
            jac[r * nz + 1..(r + 1) * nz].copy_from_slice(&g);
        }
    }

    fn hessian_reference<const NV: usize>(
        &self,
        z: &[f64],
        kappa: f64,
        w: &[f64],
        hess: &mut [f64],
    ) {
        let (nz, ny) = (self.layout.nz, self.layout.ny);
        assert_eq!(NV + 1, nz);
        let zs = seeded(z, nz, |x, i| Dual2SVec64::<NV>::from_re(x).derivative(i));
        let mut ys = [Dual2SVec64::<NV>::from_re(0.0); MAX_NY];
        self.outputs(&zs[..nz], kappa, &mut ys[..ny]);
        let mut sum = Dual2SVec64::<NV>::from_re(0.0);
        for r in 0..ny {
            sum += ys[r] * w[r];
        }
        let h = dual2_hessian(&sum);
        hess[..nz * nz].fill(0.0);
        for i in 0..NV {
            hess[(i + 1) * nz + 1..(i + 2) * nz].copy_from_slice(&h[i]);
        }
        symmetrize(hess, nz);
    }
}

fn scaled<const K: usize>(h: &[[f64; K]; K], s: f64) -> [[f64; K]; K] {
    h.map(|r| r.map(|x| x * s))
}

fn add_scaled<const K: usize>(acc: &mut [[f64; K]; K], h: &[[f64; K]; K], s: f64) {
    for (ra, rh) in acc.iter_mut().zip(h) {
        for (a, x) in ra.iter_mut().zip(rh) {
            *a += s * x;
        }
    }
}

/// `z` as duals: entry 0 (the time `t`) constant, entry `i >= 1` seeded
/// with direction `i - 1`.
fn seeded<S: Scalar>(z: &[f64], nz: usize, seed: impl Fn(f64, usize) -> S) -> [S; MAX_NZ] {
    let mut zs = [S::zero(); MAX_NZ];
    zs[0] = S::from(z[0]);
    for i in 1..nz {
        zs[i] = seed(z[i], i - 1);
    }
    zs
}
