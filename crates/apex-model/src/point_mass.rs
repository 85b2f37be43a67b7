//! The point-mass car (spec section 8), the lowest fidelity of the
//! homotopy and the model of the quasi-steady-state lap.
//!
//! States `t_s, u_mps, n_m, alpha_rad`, controls `F_x_N` (net tyre force
//! along the velocity) and `a_y_mps2` (lateral acceleration):
//!
//! ```text
//! m du/dt = F_x - c_D u^2,   ds/dt = u cos(alpha) / (1 - n kappa),
//! dn/dt = u sin(alpha),      dalpha/dt = a_y / u - kappa ds/dt
//! ```
//!
//! Constraints: the friction ellipse `(F_x/(mu m g))^2 + (a_y/(mu g))^2 <= 1`
//! with `mu` the smaller of the two tyres' friction coefficients (1.05 for
//! the spec's car) and the wheel power `F_x u / P_w,max <= 1` with
//! `P_w,max = eta_g eta_r eta_i eta_m eta_t P_e,max` (engine only, constant
//! efficiencies; 89.3 kW for the spec's car).
//!
//! Running cost: `l = w ((F_x/(mu m g))^2 + (a_y/(mu g))^2) t'` with the
//! weight `numerics.point_mass_regularisation` (default 0, so the point
//! mass minimises `t(L)` alone; a small weight, e.g. 1e-3, damps control
//! chatter at the price of a slightly slower lap).
//!
//! Bounds: `1 <= u <= 100 m/s`, `|alpha| <= 1 rad`, generous
//! `|F_x| <= 2 mu m g`, `|a_y| <= 2 mu g` (the ellipse is the real limit).

use num_dual::Dual2SVec64;

use crate::ad::{dual2_hessian, grad1, symmetrize};
use crate::bounds::*;
use crate::components::TyreModel;
use crate::dual::Dual;
use crate::error::ModelError;
use crate::kinematics::{heading_per_metre, lateral_rate, time_per_metre};
use crate::params::Car;
use crate::powertrain::Powertrain;
use crate::scalar::Scalar;
use crate::vehicle::{Kinematics, PathConstraint, RoadPoint, Variable, VehicleModel};

const NZ: usize = 6;
const NY: usize = 7;
const NV: usize = NZ - 1;
const T: usize = 0;
const U: usize = 1;
const N: usize = 2;
const AL: usize = 3;
const FX: usize = 4;
const AY: usize = 5;

/// The point-mass vehicle model (implements [`VehicleModel`]).
#[derive(Clone, Debug)]
pub struct PointMass {
    /// Mass `m` [kg].
    pub mass_kg: f64,
    /// Friction coefficient `mu` [-].
    pub friction: f64,
    /// Gravity `g` [m/s^2].
    pub gravity_mps2: f64,
    /// Drag factor `c_D` [kg/m].
    pub drag_factor_kgpm: f64,
    /// Wheel power limit `P_w,max` [W].
    pub max_power_w: f64,
    /// Vehicle width \[m\] (track limits).
    pub width_m: f64,
    /// Running-cost weight [-].
    pub regularisation: f64,
    states: Vec<Variable>,
    controls: Vec<Variable>,
    constraints: Vec<PathConstraint>,
}

impl PointMass {
    /// The point mass of `car` (validated here).
    pub fn new(car: &Car) -> Result<Self, ModelError> {
        car.validate()?;
        let c = &car.chassis;
        let mu = car
            .tyres
            .front
            .build()
            .friction_coefficient()
            .min(car.tyres.rear.build().friction_coefficient());
        let max_power_w = Powertrain::from_car(car).point_mass_power_limit_w();
        let inf = f64::INFINITY;
        let var = |name, lower, upper, scale, periodic| Variable {
            name,
            lower,
            upper,
            scale,
            periodic,
        };
        let fmax = 2.0 * mu * c.mass_kg * c.gravity_mps2;
        let amax = 2.0 * mu * c.gravity_mps2;
        Ok(Self {
            mass_kg: c.mass_kg,
            friction: mu,
            gravity_mps2: c.gravity_mps2,
            drag_factor_kgpm: c.drag_factor_kgpm,
            max_power_w,
            width_m: c.width_m,
            regularisation: car.numerics.point_mass_regularisation,
            states: vec![
                var("t_s", -inf, inf, 100.0, false),
                var("u_mps", MIN_SPEED_MPS, MAX_SPEED_MPS, 50.0, true),
                var("n_m", -inf, inf, 5.0, true),
                var("alpha_rad", -MAX_HEADING_RAD, MAX_HEADING_RAD, 0.2, true),
            ],
            controls: vec![
                var("F_x_N", -fmax, fmax, c.mass_kg * c.gravity_mps2, true),
                var("a_y_mps2", -amax, amax, 10.0, true),
            ],
            constraints: vec![
                PathConstraint {
                    name: "friction ellipse (F_x/(mu m g))^2 + (a_y/(mu g))^2",
                    lower: -inf,
                    upper: 1.0,
                    scale: 1.0,
                },
                PathConstraint {
                    name: "wheel power F_x u / P_w,max",
                    lower: -inf,
                    upper: 1.0,
                    scale: 1.0,
                },
            ],
        })
    }

    /// The outputs `y = [dx/ds; c; l]` in any scalar (spec section 8).
    pub fn outputs<S: Scalar>(&self, z: &[S], kappa: f64, y: &mut [S]) {
        let (u, n, al, fx, ay) = (z[U], z[N], z[AL], z[FX], z[AY]);
        let tp = time_per_metre(u, S::zero(), n, al, kappa);
        let g_lim = self.friction * self.gravity_mps2;
        let ex = fx / (g_lim * self.mass_kg);
        let ey = ay / g_lim;
        let ellipse = ex * ex + ey * ey;
        y[T] = tp;
        y[U] = (fx - u * u * self.drag_factor_kgpm) / self.mass_kg * tp;
        y[N] = lateral_rate(u, S::zero(), al) * tp;
        y[AL] = heading_per_metre(ay / u, tp, kappa);
        y[4] = ellipse;
        y[5] = fx * u / self.max_power_w;
        y[6] = ellipse * self.regularisation * tp;
    }

    /// Largest speed [m/s] the point mass can hold on a curve of curvature
    /// `kappa` [1/m] with the friction ellipse alone: the force that
    /// balances drag, `c_D u^2`, and the lateral force `m u^2 |kappa|` must
    /// fit the ellipse, `u^4 ((c_D/(mu m g))^2 + (kappa/(mu g))^2) = 1`.
    pub fn cornering_speed_limit(&self, kappa: f64) -> f64 {
        let g_lim = self.friction * self.gravity_mps2;
        let a = self.drag_factor_kgpm / (g_lim * self.mass_kg);
        let b = kappa / g_lim;
        (a * a + b * b).powf(-0.25)
    }

    /// Top speed [m/s] on a straight, power limited: `c_D u^3 = P_w,max`.
    pub fn top_speed(&self) -> f64 {
        (self.max_power_w / self.drag_factor_kgpm).cbrt()
    }

    /// Weighted Hessian by one `Dual2SVec64<5>` pass of [`outputs`](Self::outputs)
    /// over all variables but `t` (reference for tests and benches).
    pub fn eval_hessian_reference(&self, z: &[f64], road: &RoadPoint, w: &[f64], hess: &mut [f64]) {
        let mut zs = [Dual2SVec64::<NV>::from_re(z[T]); NZ];
        for i in 1..NZ {
            zs[i] = Dual2SVec64::from_re(z[i]).derivative(i - 1);
        }
        let mut ys = [Dual2SVec64::<NV>::from_re(0.0); NY];
        self.outputs(&zs, road.kappa, &mut ys);
        let mut sum = Dual2SVec64::<NV>::from_re(0.0);
        for r in 0..NY {
            sum += ys[r] * w[r];
        }
        let h = dual2_hessian(&sum);
        hess[..NZ * NZ].fill(0.0);
        for i in 0..NV {
            hess[(i + 1) * NZ + 1..(i + 2) * NZ].copy_from_slice(&h[i]);
        }
        symmetrize(hess, NZ);
    }

    /// The weighted Hessian of [`outputs`](Self::outputs) by the product
    /// rule. With `t' = (1 - n kappa) / (u cos alpha)` and
    /// `A = w_t + w_u (F_x - c_D u^2)/m + w_n u sin(alpha) + w_alpha a_y/u + w_l r E`
    /// (`E` the ellipse), `sum w_i y_i = A t' + w_e E + w_p F_x u / P_max`
    /// up to a constant, so
    /// `H = t' H(A) + A H(t') + grad A grad t'^T + grad t' grad A^T + w_e H(E) + w_p H(F_x u)/P_max`.
    ///
    /// Equal to [`eval_hessian_reference`](Self::eval_hessian_reference) to
    /// rounding (test `hand_hessian_equals_the_dual_reference`) at some 1/7
    /// of its cost; the model's [`VehicleModel::eval_hessian`].
    pub fn eval_hessian_by_hand(&self, z: &[f64], road: &RoadPoint, w: &[f64], hess: &mut [f64]) {
        let kappa = road.kappa;
        let (u, n, al, fx, ay) = (z[U], z[N], z[AL], z[FX], z[AY]);
        let (m, cd) = (self.mass_kg, self.drag_factor_kgpm);
        let g_lim = self.friction * self.gravity_mps2;
        let (a1, a2) = (1.0 / (g_lim * m), 1.0 / g_lim);
        let (sin, cos) = al.sin_cos();
        let den = u * cos;
        let tp = (1.0 - n * kappa) / den;
        let tan = sin / cos;
        // local order (u, n, alpha, F_x, a_y) = z[1..6]
        let gt = [-tp / u, -kappa / den, tp * tan, 0.0, 0.0];
        let mut ht = [[0.0; NV]; NV];
        ht[0][0] = 2.0 * tp / (u * u);
        ht[1][0] = kappa / (u * den);
        ht[2][0] = -gt[2] / u;
        ht[2][1] = -kappa * tan / den;
        ht[2][2] = tp * (1.0 + 2.0 * tan * tan);

        let (wu, wn, wa, we, wp, wl) = (w[U], w[N], w[AL], w[4], w[5], w[6]);
        let wr = wl * self.regularisation;
        let ellipse = (fx * a1) * (fx * a1) + (ay * a2) * (ay * a2);
        let big_a = w[T] + wu * (fx - cd * u * u) / m + wn * u * sin + wa * ay / u + wr * ellipse;
        let ga = [
            -2.0 * wu * cd * u / m + wn * sin - wa * ay / (u * u),
            0.0,
            wn * u * cos,
            wu / m + wr * 2.0 * fx * a1 * a1,
            wa / u + wr * 2.0 * ay * a2 * a2,
        ];
        let mut ha = [[0.0; NV]; NV];
        ha[0][0] = -2.0 * wu * cd / m + 2.0 * wa * ay / (u * u * u);
        ha[2][0] = wn * cos;
        ha[4][0] = -wa / (u * u);
        ha[2][2] = -wn * u * sin;
        ha[3][3] = wr * 2.0 * a1 * a1;
        ha[4][4] = wr * 2.0 * a2 * a2;
        // terms outside the product A t'
        let mut extra = [[0.0; NV]; NV];
        extra[3][3] = we * 2.0 * a1 * a1;
        extra[4][4] = we * 2.0 * a2 * a2;
        extra[3][0] = wp / self.max_power_w;

        hess[..NZ * NZ].fill(0.0);
        for i in 0..NV {
            for j in 0..=i {
                let h =
                    tp * ha[i][j] + big_a * ht[i][j] + ga[i] * gt[j] + gt[i] * ga[j] + extra[i][j];
                hess[(i + 1) * NZ + j + 1] = h;
                hess[(j + 1) * NZ + i + 1] = h;
            }
        }
    }
}

impl VehicleModel for PointMass {
    fn name(&self) -> &str {
        "pm"
    }

    fn states(&self) -> &[Variable] {
        &self.states
    }

    fn controls(&self) -> &[Variable] {
        &self.controls
    }

    fn path_constraints(&self) -> &[PathConstraint] {
        &self.constraints
    }

    fn time_index(&self) -> usize {
        T
    }

    fn initial_conditions(&self) -> Vec<(usize, f64)> {
        vec![(T, 0.0)]
    }

    /// Track limits `-(w_right - w_car/2) <= n <= w_left - w_car/2` ([R2]).
    fn state_bounds_at(&self, road: &RoadPoint, lower: &mut [f64], upper: &mut [f64]) {
        let half = 0.5 * self.width_m;
        lower[N] = -(road.w_right - half);
        upper[N] = road.w_left - half;
    }

    fn eval(&self, z: &[f64], road: &RoadPoint, y: &mut [f64]) {
        self.outputs(z, road.kappa, y);
    }

    /// One `Dual<5>` pass over all variables but `t`.
    fn eval_jacobian(&self, z: &[f64], road: &RoadPoint, y: &mut [f64], jac: &mut [f64]) {
        let mut zs = [Dual::<NV>::constant(z[T]); NZ];
        for i in 1..NZ {
            zs[i] = Dual::variable(z[i], i - 1);
        }
        let mut ys = [Dual::<NV>::constant(0.0); NY];
        self.outputs(&zs, road.kappa, &mut ys);
        for r in 0..NY {
            y[r] = ys[r].re;
            jac[r * NZ] = 0.0;
            jac[r * NZ + 1..(r + 1) * NZ].copy_from_slice(&grad1(&ys[r]));
        }
    }

    /// One `Dual<1>` pass in the direction `dz`.
    fn eval_directional(
        &self,
        z: &[f64],
        road: &RoadPoint,
        dz: &[f64],
        y: &mut [f64],
        dy: &mut [f64],
    ) {
        let zs: [Dual<1>; NZ] = std::array::from_fn(|i| Dual::with_gradient(z[i], [dz[i]]));
        let mut ys = [Dual::<1>::constant(0.0); NY];
        self.outputs(&zs, road.kappa, &mut ys);
        for r in 0..NY {
            y[r] = ys[r].re;
            dy[r] = ys[r].gradient()[0];
        }
    }

    /// The product-rule Hessian ([`PointMass::eval_hessian_by_hand`]),
    /// equal to the `Dual2SVec64<5>` reference to rounding (tested) at some
    /// 1/7 of its cost.
    fn eval_hessian(&self, z: &[f64], road: &RoadPoint, w: &[f64], hess: &mut [f64]) {
        self.eval_hessian_by_hand(z, road, w, hess);
    }

    fn derived_names(&self) -> Vec<&'static str> {
        vec!["ax_mps2", "ay_mps2", "P_w_W", "adherence", "t_prime_spm"]
    }

    fn derived(&self, z: &[f64], road: &RoadPoint, out: &mut [f64]) {
        let mut y = [0.0; NY];
        self.outputs(z, road.kappa, &mut y);
        out[0] = (z[FX] - self.drag_factor_kgpm * z[U] * z[U]) / self.mass_kg;
        out[1] = z[AY];
        out[2] = z[FX] * z[U];
        out[3] = y[4].sqrt();
        out[4] = y[T];
    }

    fn kinematics(&self, z: &[f64], _road: &RoadPoint) -> Kinematics {
        Kinematics {
            t: z[T],
            u: z[U],
            v: 0.0,
            yaw_rate: z[AY] / z[U],
            n: z[N],
            alpha: z[AL],
            ax: (z[FX] - self.drag_factor_kgpm * z[U] * z[U]) / self.mass_kg,
            ay: z[AY],
        }
    }

    /// Speed, direction of travel and accelerations along and across it.
    fn guess(&self, k: &Kinematics, _road: &RoadPoint, z: &mut [f64]) {
        let speed = k.u.hypot(k.v).max(MIN_SPEED_MPS);
        let beta = k.v.atan2(k.u.max(1e-9));
        let (sb, cb) = beta.sin_cos();
        let a_t = k.ax * cb + k.ay * sb;
        let a_n = -k.ax * sb + k.ay * cb;
        z[T] = k.t;
        z[U] = speed;
        z[N] = k.n;
        z[AL] = (k.alpha + beta).clamp(-MAX_HEADING_RAD, MAX_HEADING_RAD);
        z[FX] = self.mass_kg * a_t + self.drag_factor_kgpm * speed * speed;
        z[AY] = a_n;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hand-written Hessian equals the one-pass `Dual2` reference (to
    /// rounding) over a grid of points, weights and curvatures, with and
    /// without the running cost.
    #[test]
    fn hand_hessian_equals_the_dual_reference() {
        let mut car = Car::default();
        for reg in [0.0, 1e-3] {
            car.numerics.point_mass_regularisation = reg;
            let pm = PointMass::new(&car).unwrap();
            let mut k = 0u32;
            let mut next = || {
                // a low-discrepancy sequence in [0, 1)
                k += 1;
                (f64::from(k) * 0.618_033_988_749_895).fract()
            };
            for _ in 0..50 {
                let z = [
                    10.0 * next(),
                    5.0 + 80.0 * next(),
                    -4.0 + 8.0 * next(),
                    -0.8 + 1.6 * next(),
                    -2e4 + 4e4 * next(),
                    -20.0 + 40.0 * next(),
                ];
                let road = RoadPoint {
                    kappa: -0.02 + 0.04 * next(),
                    w_left: 6.0,
                    w_right: 6.0,
                };
                let w: Vec<f64> = (0..NY).map(|_| -1.0 + 2.0 * next()).collect();
                let (mut h, mut h_ref) = ([0.0; NZ * NZ], [0.0; NZ * NZ]);
                pm.eval_hessian_by_hand(&z, &road, &w, &mut h);
                pm.eval_hessian_reference(&z, &road, &w, &mut h_ref);
                let scale = h_ref.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                for e in 0..NZ * NZ {
                    assert!(
                        (h[e] - h_ref[e]).abs() <= 1e-13 * scale,
                        "H[{}][{}]: {} vs {}",
                        e / NZ,
                        e % NZ,
                        h[e],
                        h_ref[e]
                    );
                    assert_eq!(h[e], h[(e % NZ) * NZ + e / NZ]);
                }
            }
        }
    }
}
