//! Simple bounds shared by the vehicle models.
//!
//! The spec's bounds ([`MIN_SPEED_MPS`], [`MAX_STEER_RATE_RADPS`],
//! [`MAX_JERK_MPS3`]) are part of the reference problem. The others are
//! *generous* bounds that no sensible solution touches; they only keep an
//! interior-point iterate out of regions where the equations degenerate
//! (e.g. `u cos(alpha) - v sin(alpha) -> 0`, where `t'` blows up).

/// Minimum speed `u >= 1 m/s` (spec section 6).
pub const MIN_SPEED_MPS: f64 = 1.0;
/// Generous: maximum speed [m/s] (the d-q car tops out near 52 m/s, the
/// constant-efficiency one near 66 m/s).
pub const MAX_SPEED_MPS: f64 = 100.0;
/// Generous: `|v|` [m/s] (sensible laps stay below about 1 m/s).
pub const MAX_LATERAL_SPEED_MPS: f64 = 15.0;
/// Generous: `|Omega|` [rad/s] (a 10 m hairpin at 10 m/s is 1 rad/s).
pub const MAX_YAW_RATE_RADPS: f64 = 5.0;
/// Generous: `|alpha|` \[rad\] relative to the track tangent (57 degrees).
pub const MAX_HEADING_RAD: f64 = 1.0;
/// Generous: `|delta|` \[rad\] (29 degrees).
pub const MAX_STEER_RAD: f64 = 0.5;
/// `|omega_delta| <= 1 rad/s` (spec section 7).
pub const MAX_STEER_RATE_RADPS: f64 = 1.0;
/// `|j_*| <= 50 m/s^3` (spec section 7).
pub const MAX_JERK_MPS3: f64 = 50.0;
