//! The single-track equations (spec sections 5-7), written once, generic
//! over the scalar, and split into blocks by the variables they depend on
//! so that the derivative code can differentiate each block in few
//! variables (see `single_track/derivatives.rs`).

use crate::components::{Brakes, BrakesModel, Tyre, TyreModel};
use crate::params::Car;
use crate::powertrain::{Powertrain, Traction};
use crate::scalar::Scalar;

/// Parameters of the single-track car, flattened for evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct Physics {
    /// Mass `m` [kg].
    pub m: f64,
    /// CoG height `h` \[m\].
    pub h: f64,
    /// CoG to front axle `a` \[m\].
    pub a: f64,
    /// CoG to rear axle `b` \[m\].
    pub b: f64,
    /// Yaw inertia `I_z` [kg m^2].
    pub iz: f64,
    /// Drag factor `c_D` [kg/m].
    pub cd: f64,
    /// Gravity `g` [m/s^2].
    pub g: f64,
    /// Vehicle width \[m\].
    pub width: f64,
    /// Front tyre.
    pub front: Tyre,
    /// Rear tyre.
    pub rear: Tyre,
    /// Brake split.
    pub brakes: Brakes,
    /// Powertrain.
    pub pt: Powertrain,
    /// Static front load `b m g / (a + b)` [N] (scales the adherence constraint).
    pub n_f0: f64,
    /// Static rear load `a m g / (a + b)` [N].
    pub n_r0: f64,
    /// Regularisation weight `r` (spec [R14]).
    pub reg: f64,
    /// Largest `|slip|` of the front and rear tyres \[rad\]: the fraction
    /// `slip_limit_of_peak` of their peak slips ([`TyreModel::peak_slip`]);
    /// `None` for a tyre without a peak, or for no bound.
    pub slip_limits: [Option<f64>; 2],
}

/// What the chassis block computes (time domain, vehicle frame).
#[derive(Clone, Copy, Debug)]
pub struct Body<S> {
    /// Front longitudinal force `S_f` [N].
    pub s_f: S,
    /// Rear longitudinal force `S_r` [N].
    pub s_r: S,
    /// Front load `N_f` [N].
    pub n_f: S,
    /// Rear load `N_r` [N].
    pub n_r: S,
    /// Front lateral force `F_f` [N].
    pub f_f: S,
    /// Rear lateral force `F_r` [N].
    pub f_r: S,
    /// Longitudinal acceleration, vehicle frame, `du/dt - Omega v` [m/s^2].
    pub ax: S,
    /// Lateral acceleration, vehicle frame, `dv/dt + Omega u` [m/s^2].
    pub ay: S,
    /// `du/dt` [m/s^2].
    pub du: S,
    /// `dv/dt` [m/s^2].
    pub dv: S,
    /// `dOmega/dt` [rad/s^2].
    pub dom: S,
    /// Front adherence `(F_f^2 + S_f^2)/(mu_f N_f0)^2 - (G_f/N_f0)^2` [-],
    /// `<= 0`, with the grip load `G_f` ([`TyreModel::grip_load`], `N_f`
    /// for a load-independent friction).
    pub adh_f: S,
    /// Rear adherence, likewise.
    pub adh_r: S,
    /// Front slip angle \[rad\].
    pub slip_f: S,
    /// Rear slip angle \[rad\].
    pub slip_r: S,
}

/// Everything the drive block (powertrain, then chassis) computes.
#[derive(Clone, Copy, Debug)]
pub struct Drive<S> {
    /// DC link to wheels.
    pub traction: Traction<S>,
    /// Wheel power `P_w = P_t + P_h` [W].
    pub p_w: S,
    /// Forces and accelerations.
    pub body: Body<S>,
}

impl Physics {
    /// The single-track parameters of `car` (which should be validated).
    pub fn from_car(car: &Car) -> Self {
        let c = &car.chassis;
        let (n_f0, n_r0) = c.static_loads_n();
        let (front, rear) = (car.tyres.front.build(), car.tyres.rear.build());
        let fraction = car.numerics.slip_limit_of_peak;
        let slip_limits = [front.peak_slip(), rear.peak_slip()]
            .map(|peak| peak.filter(|_| fraction.is_finite()).map(|p| p * fraction));
        Self {
            m: c.mass_kg,
            h: c.cog_height_m,
            a: c.cog_to_front_axle_m,
            b: c.cog_to_rear_axle_m,
            iz: c.yaw_inertia_kgm2,
            cd: c.drag_factor_kgpm,
            g: c.gravity_mps2,
            width: c.width_m,
            front,
            rear,
            brakes: car.brakes.build(),
            pt: Powertrain::from_car(car),
            n_f0,
            n_r0,
            reg: car.numerics.regularisation,
            slip_limits,
        }
    }

    /// The drive block: powertrain from the DC link to the wheels, then the
    /// chassis (spec sections 4-5). Inputs: `u`, `v` [m/s], `Omega` [rad/s],
    /// `delta` \[rad\], DC-link power `p_dc = eta_r P_g + P_b` [W], brake
    /// power `P_h` [W].
    #[inline]
    pub fn drive<S: Scalar>(&self, u: S, v: S, om: S, delta: S, p_dc: S, p_h: S) -> Drive<S> {
        let traction = self.pt.traction(p_dc, u);
        let p_w = traction.p_t + p_h;
        Drive {
            traction,
            p_w,
            body: self.chassis(u, v, om, delta, p_w),
        }
    }

    /// The chassis block: tyre forces, loads and the rigid-body
    /// accelerations for wheel power `P_w` [W] (spec section 5, eqs. 14-19
    /// with [R12]).
    #[inline]
    pub fn chassis<S: Scalar>(&self, u: S, v: S, om: S, delta: S, p_w: S) -> Body<S> {
        let (s_f, s_r) = self.brakes.split(p_w, u, self.pt.eps);
        let l = self.a + self.b;
        let s_h = (s_f + s_r) * (self.h / l);
        let n_r = s_h + self.a * self.m * self.g / l;
        let n_f = -s_h + self.b * self.m * self.g / l;
        let inv_u = u.recip();
        let slip_f = delta - (v + om * self.a) * inv_u;
        let slip_r = (om * self.b - v) * inv_u;
        let f_f = self.front.lateral_force(slip_f, n_f);
        let f_r = self.rear.lateral_force(slip_r, n_r);
        let (sd, cd) = delta.sin_cos();
        let fx = s_r + s_f * cd - f_f * sd - u * u * self.cd;
        let fy_front = f_f * cd + s_f * sd;
        let ax = fx / self.m;
        let ay = (f_r + fy_front) / self.m;
        let du = ax + om * v;
        let dv = ay - om * u;
        let dom = (fy_front * self.a - f_r * self.b) / self.iz;
        let adh = |f: S, s: S, grip: S, n0: f64, mu: f64| {
            let lim = mu * n0;
            let rel = grip / n0;
            (f * f + s * s) / (lim * lim) - rel * rel
        };
        let (mu_f, mu_r) = (
            self.front.friction_coefficient(),
            self.rear.friction_coefficient(),
        );
        let adh_f = adh(f_f, s_f, self.front.grip_load(n_f), self.n_f0, mu_f);
        let adh_r = adh(f_r, s_r, self.rear.grip_load(n_r), self.n_r0, mu_r);
        Body {
            s_f,
            s_r,
            n_f,
            n_r,
            f_f,
            f_r,
            ax,
            ay,
            du,
            dv,
            dom,
            adh_f,
            adh_r,
            slip_f,
            slip_r,
        }
    }

    /// The battery block: current `i_b` [A] at charge `q` [C] for DC-link
    /// side power `p_b` [W].
    #[inline]
    pub fn battery_current<S: Scalar>(&self, q: S, p_b: S) -> S {
        self.pt.battery_current(q, p_b)
    }

    /// Rate of a power state `dP/dt = m u j` [W/s] (spec [R13]).
    #[inline]
    pub fn power_rate<S: Scalar>(&self, u: S, j: S) -> S {
        u * j * self.m
    }

    /// Time-domain integrand of the regularisation (spec [R14]):
    /// `r (omega_delta^2 + (j_g^2 + j_b^2 + j_h^2) / 100)` [1/s]; the
    /// running cost per metre is this times `t'`.
    #[inline]
    pub fn regularisation_rate<S: Scalar>(&self, wd: S, jg: S, jb: S, jh: S) -> S {
        (wd * wd + (jg * jg + jb * jb + jh * jh) * 0.01) * self.reg
    }
}
