//! Smoothing of a noisy closed centreline into a C2 reference line.
//!
//! # Method
//!
//! `x(t)` and `y(t)` are fitted separately by periodic cubic smoothing
//! splines (`crate::spline`) in the chord-length parameter `t` of the raw
//! polyline, with weights `w_i = (h_{i-1} + h_i) / 2` (the local spacing),
//! so that the objective approximates the continuous
//! `int (y - f)^2 dt + lambda int f''^2 dt` independently of the spacing.
//! Its transfer function on a straight is `H(omega) = 1 / (1 + (omega ell)^4)`
//! with the **smoothing length** `ell = lambda^(1/4)` \[m\]: features longer
//! than `2 pi ell` pass, shorter ones are damped. The smooth curve is then
//! re-parametrised by its own arc length (8-point Gauss-Legendre per
//! interval for the arc-length table, Newton for its inverse), and the
//! curvature is the exact curvature of the spline curve,
//! `kappa = (x' y'' - y' x'') / |r'|^3`.
//!
//! # Choice of the smoothing length (documented and tested choice)
//!
//! Independent point noise `sigma` at spacing `h` leaves, after the filter
//! above, a curvature noise of standard deviation
//!
//! ```text
//! sigma_kappa = sigma sqrt(I h / (2 pi)) ell^(-5/2),   I = int u^4 / (1 + u^4)^2 du = pi sqrt(2) / 8
//! ```
//!
//! (the integral over the real line; `kappa ~ f''` with gain `omega^2 H`).
//! We choose the smallest `ell` that brings `sigma_kappa` down to
//! [`TARGET_KAPPA_NOISE`] = 1e-4 1/m (the curvature of a 10 km radius, far
//! below any corner), clamped between [`MIN_LENGTH_SCALE`] and
//! [`MAX_LENGTH_SCALE`].
//! Smoothing more would only flatten corners: the bias of the filter grows
//! like `ell` at a corner entry. The point noise `sigma` is estimated from
//! the data as in the tracks README: with 3-point circumcircle curvatures
//! `kappa_i`, the jitter `j_i = kappa_i - (kappa_{i-1} + kappa_{i+1}) / 2` is a
//! fourth difference of the normal offsets with coefficients
//! `(-1/2, 2, -3, 2, -1/2) / h^2`, so `sigma = rms(j) h^2 / sqrt(17.5)`; the
//! rms leaves out the largest 1 % of `|j|` (see `estimate_point_noise`).
//! Measured (`tests/io_centerline.rs`): the TUMFTM files get `sigma` of
//! 3-7 mm and `ell` of 3.5-4.7 m (the Indianapolis oval 0.1 mm and 0.9 m);
//! the already smooth fastest-lap Mugello centreline 0.9 mm and 2.1 m; the
//! exact bench-a points (rounded to 0.1 mm) 0.03 mm and 0.44 m. On bench-a
//! with white noise of 2, 10 and 20 mm added at 4 m spacing, the rule gives
//! `ell` = 2.8, 5.1, 6.8 m and an rms curvature error 1.04, 1.05 and 1.26
//! times that of the best fixed `ell` of a scan (1.4e-4, 2.6e-4, 4.0e-4
//! 1/m, against 5.6e-4, 2.8e-3, 5.5e-3 1/m without smoothing).
//!
//! # Widths
//!
//! The raw widths are measured from the raw points. Each raw point lies at
//! a lateral offset `d_i` (positive left) from the smooth curve at its
//! parameter, so the widths are corrected to `w_left + d_i`,
//! `w_right - d_i` (the borders stay where they were) and interpolated
//! linearly in the smooth arc length. They are not smoothed further.

use crate::point::TrackPoint;
use crate::quadrature::gauss8;
use crate::spline::{PeriodicCubic, SmoothingSystem};
use std::f64::consts::PI;

/// Curvature noise the automatic smoothing aims for [1/m].
pub const TARGET_KAPPA_NOISE: f64 = 1e-4;
/// Smallest automatic smoothing length \[m\].
pub const MIN_LENGTH_SCALE: f64 = 0.2;
/// Largest automatic smoothing length \[m\] (the README's Monza figures show
/// that Gaussian smoothing beyond ~5 m visibly lowers chicane curvature).
pub const MAX_LENGTH_SCALE: f64 = 8.0;

/// How a centreline is smoothed.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Smoothing {
    /// Estimate the point noise from the data and choose the length scale
    /// from it (the default; see the module documentation).
    Auto,
    /// Take this point noise standard deviation \[m\] instead of estimating it.
    PointNoise(f64),
    /// Use this smoothing length `ell` \[m\] (`lambda = ell^4`); 0 interpolates.
    LengthScale(f64),
}

/// Options for reading a centreline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CenterlineOptions {
    /// Smoothing choice; default [`Smoothing::Auto`].
    pub smoothing: Smoothing,
    /// Curvature noise the automatic choice aims for [1/m]; default
    /// [`TARGET_KAPPA_NOISE`].
    pub target_kappa_noise: f64,
}

impl Default for CenterlineOptions {
    fn default() -> Self {
        Self {
            smoothing: Smoothing::Auto,
            target_kappa_noise: TARGET_KAPPA_NOISE,
        }
    }
}

/// What the smoothing did (shown by `apex track info`).
#[derive(Clone, Debug, PartialEq)]
pub struct SmoothingReport {
    /// Smoothing length `ell` \[m\].
    pub length_scale: f64,
    /// Penalty weight `lambda = ell^4` [m^4].
    pub lambda: f64,
    /// Point noise used to choose `ell` \[m\] (estimated or given); `None` when
    /// `ell` was given directly.
    pub point_noise: Option<f64>,
    /// Whether `point_noise` was estimated from the data.
    pub noise_estimated: bool,
    /// Median spacing of the raw points \[m\].
    pub median_spacing: f64,
    /// Predicted curvature noise after smoothing [1/m] (formula of the module
    /// documentation; `None` without a noise figure).
    pub predicted_kappa_noise: Option<f64>,
    /// Rms lateral distance of the raw points from the smooth line \[m\].
    pub residual_rms: f64,
    /// Largest lateral distance of a raw point from the smooth line \[m\].
    pub residual_max: f64,
}

impl std::fmt::Display for SmoothingReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "periodic cubic smoothing spline of x(t), y(t), smoothing length {:.3} m (lambda = {:.4e} m^4)",
            self.length_scale, self.lambda
        )?;
        if let Some(sigma) = self.point_noise {
            let how = if self.noise_estimated {
                "estimated"
            } else {
                "given"
            };
            write!(f, ", {how} point noise {:.2} mm", sigma * 1e3)?;
        }
        if let Some(k) = self.predicted_kappa_noise {
            write!(f, ", predicted curvature noise {k:.1e} 1/m")?;
        }
        write!(
            f,
            "; raw points lie {:.1} mm rms, {:.1} mm max from the smooth line",
            self.residual_rms * 1e3,
            self.residual_max * 1e3
        )
    }
}

/// `int_R u^4 / (1 + u^4)^2 du`.
const NOISE_INTEGRAL: f64 = PI * std::f64::consts::SQRT_2 / 8.0;

/// Curvature noise [1/m] left by smoothing length `ell` for point noise
/// `sigma` at spacing `h`.
pub(crate) fn predicted_kappa_noise(sigma: f64, h: f64, ell: f64) -> f64 {
    sigma * (NOISE_INTEGRAL * h / (2.0 * PI)).sqrt() * ell.powf(-2.5)
}

/// Smallest `ell` giving curvature noise `target`, clamped.
pub(crate) fn length_scale_for(sigma: f64, h: f64, target: f64) -> f64 {
    let ell = (sigma * (NOISE_INTEGRAL * h / (2.0 * PI)).sqrt() / target).powf(0.4);
    ell.clamp(MIN_LENGTH_SCALE, MAX_LENGTH_SCALE)
}

/// Fraction of the largest jitter values left out of the noise estimate.
pub const NOISE_TRIM: f64 = 0.01;

/// `sqrt(E[X^2 | |X| < q])` for a standard normal `X` and its 99 % quantile
/// of `|X|`, `q = 2.5758`: `1 - 2 q phi(q) / 0.99 = 0.92484`. Dividing the
/// trimmed rms by it makes the estimate unbiased for Gaussian noise.
const TRIMMED_RMS_GAUSS: f64 = 0.961_686;

/// Point-noise estimate \[m\] of a closed polyline (module docs): the rms of
/// the curvature jitter without its largest [`NOISE_TRIM`] share.
///
/// Why trimmed, neither plain nor median: the plain rms is dominated by a
/// few real kinks (clothoid joints, chicane entries: in Spa and Catalunya
/// the largest 1 % of values make it 3.6 and 2.3 times the trimmed one),
/// while the median ignores the wiggles that TUMFTM centrelines have inside
/// corners only (less than half of a lap), reporting 0.001-0.1 mm where the
/// corners carry millimetres. On white noise added to an exact centreline
/// the trimmed estimate is within 10 % of the truth
/// (`tests/io_centerline.rs`).
pub(crate) fn estimate_point_noise(px: &[f64], py: &[f64], h: f64) -> f64 {
    let n = px.len();
    let kappa: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b, c) = ((i + n - 1) % n, i, (i + 1) % n);
            let (ux, uy) = (px[b] - px[a], py[b] - py[a]);
            let (vx, vy) = (px[c] - px[b], py[c] - py[b]);
            let (wx, wy) = (px[c] - px[a], py[c] - py[a]);
            let denom = ux.hypot(uy) * vx.hypot(vy) * wx.hypot(wy);
            2.0 * (ux * vy - uy * vx) / denom
        })
        .collect();
    let mut jitter2: Vec<f64> = (0..n)
        .map(|i| (kappa[i] - 0.5 * (kappa[(i + n - 1) % n] + kappa[(i + 1) % n])).powi(2))
        .collect();
    jitter2.sort_by(f64::total_cmp);
    let keep = (((1.0 - NOISE_TRIM) * n as f64).round() as usize).clamp(1, n);
    let rms = (jitter2[..keep].iter().sum::<f64>() / keep as f64).sqrt() / TRIMMED_RMS_GAUSS;
    rms * h * h / 17.5f64.sqrt()
}

/// Median (reorders the slice).
pub(crate) fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// A raw centreline point (already validated: finite, distinct
/// consecutive points, positive widths).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CenterlinePoint {
    /// x \[m\] (east).
    pub x: f64,
    /// y \[m\] (north).
    pub y: f64,
    /// Distance to the left border \[m\].
    pub w_left: f64,
    /// Distance to the right border \[m\].
    pub w_right: f64,
}

/// The smooth reference line of a centreline, parametrised by arc length.
#[derive(Clone, Debug)]
pub(crate) struct SplineGeometry {
    x: PeriodicCubic,
    y: PeriodicCubic,
    /// Smooth arc length at the knots \[m\] (`s_knot[0] = 0`).
    s_knot: Vec<f64>,
    /// Unwrapped heading at the knots, and at the end of the lap (index n).
    theta_knot: Vec<f64>,
    w_left: Vec<f64>,
    w_right: Vec<f64>,
    length: f64,
}

/// Why smoothing failed (the caller adds the file name).
pub(crate) enum SmoothError {
    /// The spline system is not positive definite.
    Singular,
    /// A corrected width is not positive.
    Width {
        index: usize,
        left: bool,
        value: f64,
    },
}

impl SplineGeometry {
    /// Fits the smooth line through validated points (at least 6).
    pub(crate) fn fit(
        points: &[CenterlinePoint],
        options: &CenterlineOptions,
    ) -> Result<(Self, SmoothingReport), SmoothError> {
        let n = points.len();
        let px: Vec<f64> = points.iter().map(|p| p.x).collect();
        let py: Vec<f64> = points.iter().map(|p| p.y).collect();
        let h: Vec<f64> = (0..n)
            .map(|i| (px[(i + 1) % n] - px[i]).hypot(py[(i + 1) % n] - py[i]))
            .collect();
        let mut t = Vec::with_capacity(n);
        let mut acc = 0.0;
        for hi in &h[..n] {
            t.push(acc);
            acc += hi;
        }
        let period = acc;
        let median_spacing = median(&mut h.clone());
        let (ell, sigma, estimated) = match options.smoothing {
            Smoothing::LengthScale(ell) => (ell, None, false),
            Smoothing::PointNoise(sigma) => (
                length_scale_for(sigma, median_spacing, options.target_kappa_noise),
                Some(sigma),
                false,
            ),
            Smoothing::Auto => {
                let sigma = estimate_point_noise(&px, &py, median_spacing);
                (
                    length_scale_for(sigma, median_spacing, options.target_kappa_noise),
                    Some(sigma),
                    true,
                )
            }
        };
        let lambda = ell.powi(4);
        let w: Vec<f64> = (0..n).map(|i| 0.5 * (h[(i + n - 1) % n] + h[i])).collect();
        let sys = SmoothingSystem::new(&t, period, &w, lambda).ok_or(SmoothError::Singular)?;
        let xs = sys.fit(&px);
        let ys = sys.fit(&py);

        // Arc length and unwrapped heading at the knots.
        let speed = |i: usize, u: f64| {
            let (_, dx, _) = xs.eval_local(i, u);
            let (_, dy, _) = ys.eval_local(i, u);
            dx.hypot(dy)
        };
        let angle = |i: usize, u: f64| {
            let (_, dx, _) = xs.eval_local(i, u);
            let (_, dy, _) = ys.eval_local(i, u);
            dy.atan2(dx)
        };
        let mut s_knot = Vec::with_capacity(n);
        let mut theta_knot = Vec::with_capacity(n + 1);
        let mut s = 0.0;
        let mut theta = angle(0, 0.0);
        for i in 0..n {
            s_knot.push(s);
            theta_knot.push(theta);
            let hi = xs.interval(i);
            s += gauss8(0.0, hi, |u| speed(i, u));
            // Unwrap through the midpoint: the heading turns by far less
            // than pi over half an interval.
            for u in [0.5 * hi, hi] {
                theta += wrap_pi(angle(i, u) - theta);
            }
        }
        theta_knot.push(theta);
        let length = s;

        // Widths corrected by the lateral offset of the raw points.
        let mut w_left = Vec::with_capacity(n);
        let mut w_right = Vec::with_capacity(n);
        let mut sum2 = 0.0;
        let mut max_off: f64 = 0.0;
        for (i, p) in points.iter().enumerate() {
            let (nx, ny) = (-theta_knot[i].sin(), theta_knot[i].cos());
            let d = (p.x - xs.value_at_knot(i)) * nx + (p.y - ys.value_at_knot(i)) * ny;
            sum2 += d * d;
            max_off = max_off.max(d.abs());
            let (wl, wr) = (p.w_left + d, p.w_right - d);
            if wl <= 0.0 {
                return Err(SmoothError::Width {
                    index: i,
                    left: true,
                    value: wl,
                });
            }
            if wr <= 0.0 {
                return Err(SmoothError::Width {
                    index: i,
                    left: false,
                    value: wr,
                });
            }
            w_left.push(wl);
            w_right.push(wr);
        }
        let report = SmoothingReport {
            length_scale: ell,
            lambda,
            point_noise: sigma,
            noise_estimated: estimated,
            median_spacing,
            predicted_kappa_noise: sigma.map(|sg| predicted_kappa_noise(sg, median_spacing, ell)),
            residual_rms: (sum2 / n as f64).sqrt(),
            residual_max: max_off,
        };
        Ok((
            Self {
                x: xs,
                y: ys,
                s_knot,
                theta_knot,
                w_left,
                w_right,
                length,
            },
            report,
        ))
    }

    pub(crate) fn length(&self) -> f64 {
        self.length
    }

    pub(crate) fn knots(&self) -> usize {
        self.s_knot.len()
    }

    pub(crate) fn total_heading_change(&self) -> f64 {
        self.theta_knot[self.s_knot.len()] - self.theta_knot[0]
    }

    /// Arc length from the start of interval `i` to local parameter `u`.
    fn arc(&self, i: usize, u: f64) -> f64 {
        gauss8(0.0, u, |v| self.speed(i, v))
    }

    fn speed(&self, i: usize, u: f64) -> f64 {
        let (_, dx, _) = self.x.eval_local(i, u);
        let (_, dy, _) = self.y.eval_local(i, u);
        dx.hypot(dy)
    }

    /// The point at `s` in `[0, L)`.
    pub(crate) fn at(&self, s: f64) -> TrackPoint {
        let n = self.s_knot.len();
        let i = match self.s_knot.partition_point(|&k| k <= s) {
            0 => 0,
            k => k - 1,
        };
        let s_end = if i + 1 < n {
            self.s_knot[i + 1]
        } else {
            self.length
        };
        let h = self.x.interval(i);
        let q = s - self.s_knot[i];
        // Newton on arc(u) = q; arc is increasing with derivative speed(u).
        let mut u = (q / (s_end - self.s_knot[i]) * h).clamp(0.0, h);
        for _ in 0..30 {
            let g = self.arc(i, u) - q;
            let step = g / self.speed(i, u);
            u = (u - step).clamp(0.0, h);
            if step.abs() < 1e-13 * h.max(1.0) {
                break;
            }
        }
        let (x, dx, ddx) = self.x.eval_local(i, u);
        let (y, dy, ddy) = self.y.eval_local(i, u);
        let v = dx.hypot(dy);
        let th0 = self.theta_knot[i];
        let heading = th0 + wrap_pi(dy.atan2(dx) - th0);
        let r = (q / (s_end - self.s_knot[i])).clamp(0.0, 1.0);
        let j = (i + 1) % n;
        TrackPoint {
            s,
            x,
            y,
            heading,
            kappa: (dx * ddy - dy * ddx) / (v * v * v),
            w_left: self.w_left[i] + (self.w_left[j] - self.w_left[i]) * r,
            w_right: self.w_right[i] + (self.w_right[j] - self.w_right[i]) * r,
        }
    }
}

/// Wraps an angle difference into `(-pi, pi]`.
pub(crate) fn wrap_pi(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w == -PI { PI } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(r: f64, n: usize, ccw: bool, noise: f64) -> Vec<CenterlinePoint> {
        (0..n)
            .map(|i| {
                let a = 2.0 * PI * i as f64 / n as f64;
                let a = if ccw { a } else { -a };
                // Deterministic "noise": a high-frequency radial wobble.
                let rr = r + noise * ((i * 7919 % 13) as f64 / 6.0 - 1.0);
                CenterlinePoint {
                    x: rr * a.cos(),
                    y: rr * a.sin(),
                    w_left: 5.0,
                    w_right: 6.0,
                }
            })
            .collect()
    }

    #[test]
    fn noise_estimate_of_exact_circle_is_tiny() {
        let pts = circle(100.0, 200, true, 0.0);
        let px: Vec<f64> = pts.iter().map(|p| p.x).collect();
        let py: Vec<f64> = pts.iter().map(|p| p.y).collect();
        assert!(estimate_point_noise(&px, &py, 3.0) < 1e-9);
    }

    #[test]
    fn length_scale_rule_inverts_the_noise_formula() {
        let ell = length_scale_for(0.005, 5.0, 1e-4);
        assert!((predicted_kappa_noise(0.005, 5.0, ell) - 1e-4).abs() < 1e-12);
    }

    #[test]
    fn circle_gives_inverse_radius_and_arc_length() {
        let r = 80.0;
        for ccw in [true, false] {
            let pts = circle(r, 150, ccw, 0.0);
            let (g, _) = SplineGeometry::fit(&pts, &CenterlineOptions::default())
                .ok()
                .unwrap();
            assert!((g.length() - 2.0 * PI * r).abs() < 1e-3, "{}", g.length());
            let sign = if ccw { 1.0 } else { -1.0 };
            for k in 0..97 {
                let p = g.at(k as f64 * g.length() / 97.0);
                // Interpolating-spline bias: relative (h / R)^2 / 12 at knots.
                let h = 2.0 * PI * r / 150.0;
                assert!(
                    (p.kappa - sign / r).abs() < (h / r).powi(2) / 6.0 / r,
                    "{}",
                    p.kappa
                );
                assert!((p.x.hypot(p.y) - r).abs() < 1e-4);
            }
            assert!((g.total_heading_change() - sign * 2.0 * PI).abs() < 1e-12);
            // The arc-length parametrisation is exact: heading grows as s / r.
            let p = g.at(10.0);
            let q = g.at(30.0);
            assert!((q.heading - p.heading - sign * 20.0 / r).abs() < 1e-6);
        }
    }

    #[test]
    fn wrap_pi_range() {
        for a in [-7.0, -PI, -1.0, 0.0, 1.0, PI, 4.0, 13.0] {
            let w = wrap_pi(a);
            assert!(w > -PI && w <= PI);
            assert!(
                ((a - w) / (2.0 * PI)).fract().abs() < 1e-12
                    || ((a - w) / (2.0 * PI)).fract().abs() > 1.0 - 1e-12
            );
        }
    }
}
