//! A single-track starting point from a kinematic summary (homotopy warm
//! start, e.g. from the point mass or the QSS lap).
//!
//! The summary gives the speed, the direction of travel and the
//! acceleration. The guess solves the quasi-steady single track for the
//! rest: with constant yaw rate and sideslip (`dOmega/dt = 0`,
//! `dbeta/dt = 0`) the force and moment balances
//!
//! ```text
//! m a_x = S_r + S_f cos(delta) - F_f sin(delta) - c_D u^2
//! m a_y = F_r + S_f sin(delta) + F_f cos(delta)
//! 0     = a (F_f cos(delta) + S_f sin(delta)) - b F_r
//! ```
//!
//! fix the axle forces; the tyre law inverted gives the slips and hence
//! `v` and `delta`; the wheel power follows from the first line. A short
//! fixed-point iteration settles the couplings (loads depend on the power,
//! the frame rotation on `v`). The wheel power is then split through the
//! powertrain into the generator power (inverting the efficiencies, clipped
//! to its bounds) and the brake power (the negative remainder), `P_b = 0`.
//! Controls are zero. To warm start one single-track variant from another,
//! copying variables by name is exact and better than this guess.

use super::SingleTrack;
use crate::bounds::*;
use crate::components::{BatteryModel, BrakesModel, TyreModel};
use crate::vehicle::{Kinematics, RoadPoint};

impl SingleTrack {
    pub(super) fn quasi_steady_guess(&self, k: &Kinematics, _road: &RoadPoint, z: &mut [f64]) {
        let l = &self.layout;
        let p = &self.phys;
        let eps = p.pt.eps;
        let len = p.a + p.b;

        // speed, direction of travel and acceleration along / across it
        let speed = k.u.hypot(k.v).max(MIN_SPEED_MPS);
        let beta_k = k.v.atan2(k.u.max(1e-9));
        let chi = k.alpha + beta_k;
        let (sb, cb) = beta_k.sin_cos();
        let a_t = k.ax * cb + k.ay * sb;
        let a_n = -k.ax * sb + k.ay * cb;
        let om = (a_n / speed).clamp(-MAX_YAW_RATE_RADPS, MAX_YAW_RATE_RADPS);

        let mut v: f64 = 0.0;
        let mut delta: f64 = 0.0;
        let mut p_w = (p.m * a_t + p.cd * speed * speed) * speed;
        let mut u = speed;
        for _ in 0..30 {
            u = (speed * speed - v * v)
                .max(MIN_SPEED_MPS * MIN_SPEED_MPS)
                .sqrt();
            let beta = v.atan2(u);
            let (sb, cb) = beta.sin_cos();
            let ax = a_t * cb - a_n * sb;
            let ay = a_t * sb + a_n * cb;
            let (s_f, _s_r) = p.brakes.split(p_w, u, eps);
            let s_h = p_w / u * p.h / len;
            let n_r = (s_h + p.a * p.m * p.g / len).max(0.05 * p.n_r0);
            let n_f = (-s_h + p.b * p.m * p.g / len).max(0.05 * p.n_f0);
            let f_r = p.a * p.m * ay / len;
            let fy_f = p.b * p.m * ay / len;
            let slip_r = p.rear.slip_for_force(f_r, n_r);
            v = (om * p.b - u * slip_r).clamp(-MAX_LATERAL_SPEED_MPS, MAX_LATERAL_SPEED_MPS);
            let (sd, cd) = delta.sin_cos();
            let f_f = (fy_f - s_f * sd) / cd;
            let slip_f = p.front.slip_for_force(f_f, n_f);
            delta = (slip_f + (v + p.a * om) / u).clamp(-MAX_STEER_RAD, MAX_STEER_RAD);
            let (sd, cd) = delta.sin_cos();
            p_w = u * (p.m * ax + p.cd * u * u + f_f * sd + s_f * (1.0 - cd));
        }
        let alpha = (chi - v.atan2(u)).clamp(-MAX_HEADING_RAD, MAX_HEADING_RAD);

        // powertrain: P_t(eta_r P_g, u) = P_w with P_b = 0, else brakes
        let p_t = |p_g: f64| p.pt.traction(p.pt.dc_link_power(p_g, 0.0), u).p_t;
        let pg_max = p.pt.max_generator_power_w();
        let (p_g, p_h) = if p_w <= p_t(0.0) {
            (0.0, (p_w - p_t(0.0)).min(0.0))
        } else if p_w >= p_t(pg_max) {
            (pg_max, 0.0)
        } else {
            let (mut lo, mut hi) = (0.0, pg_max);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if p_t(mid) < p_w {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            (0.5 * (lo + hi), 0.0)
        };

        z[..l.nz].fill(0.0);
        z[l.t] = k.t;
        if let Some(q) = l.q {
            z[q] = p.pt.battery.initial_charge_c();
        }
        z[l.u] = u;
        z[l.v] = v;
        z[l.om] = om;
        z[l.n] = k.n;
        z[l.al] = alpha;
        z[l.pg] = p_g;
        if let Some(pb) = l.pb {
            z[pb] = 0.0;
        }
        z[l.ph] = p_h;
        z[l.de] = delta;
    }
}
