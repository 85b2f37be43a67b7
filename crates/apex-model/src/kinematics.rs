//! Curvilinear kinematics relative to the reference line and the change
//! from the time domain to the arc-length domain (spec section 6, paper
//! eqs. 21, 24, 25).
//!
//! ```text
//! ds/dt     = (u cos(alpha) - v sin(alpha)) / (1 - n kappa)
//! dn/dt     = u sin(alpha) + v cos(alpha)
//! dalpha/dt = Omega - kappa ds/dt
//! x'        = (dx/dt) t',   t' = (1 - n kappa) / (u cos(alpha) - v sin(alpha))
//! ```
//!
//! so that `alpha' = Omega t' - kappa` exactly.

use crate::scalar::Scalar;

/// `t' = dt/ds` [s/m] for longitudinal and lateral speeds `u`, `v` [m/s],
/// offset `n` \[m\], heading `alpha` \[rad\] and curvature `kappa` [1/m].
#[inline]
pub fn time_per_metre<S: Scalar>(u: S, v: S, n: S, alpha: S, kappa: f64) -> S {
    let (sin, cos) = alpha.sin_cos();
    (-n * kappa + 1.0) / (u * cos - v * sin)
}

/// Lateral drift `dn/dt = u sin(alpha) + v cos(alpha)` [m/s].
#[inline]
pub fn lateral_rate<S: Scalar>(u: S, v: S, alpha: S) -> S {
    let (sin, cos) = alpha.sin_cos();
    u * sin + v * cos
}

/// `alpha' = Omega t' - kappa` [rad/m] for yaw (or heading) rate `rate`
/// [rad/s] and `t'` [s/m].
#[inline]
pub fn heading_per_metre<S: Scalar>(rate: S, t_prime: S, kappa: f64) -> S {
    rate * t_prime - kappa
}
