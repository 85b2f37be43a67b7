//! Gauss-Legendre quadrature and the integration of a heading that is
//! quadratic in arc length (the position along a clothoid piece).
//!
//! With curvature linear on `[0, len]`, `kappa(u) = k0 + (k1 - k0) u / len`,
//! the heading is `theta(u) = theta0 + k0 u + (k1 - k0) u^2 / (2 len)` and the
//! position is the Fresnel-type integral `int_0^d (cos theta, sin theta) du`,
//! which has no elementary closed form. It is integrated with 8-point
//! Gauss-Legendre on pieces over which the heading changes by at most
//! [`MAX_PIECE_TURN`] rad: the integrand is then a polynomial to far below
//! round-off (the 8-point rule is exact to degree 15, and the Taylor remainder
//! of `cos` over 0.1 rad at degree 16 is ~1e-33), so positions are accurate to
//! machine precision.

/// 8-point Gauss-Legendre abscissae on `[-1, 1]` (positive half; the rule is
/// symmetric). Abramowitz & Stegun, table 25.4.
const GL_X: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
/// Matching weights.
const GL_W: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// Largest heading change over one quadrature piece \[rad\].
pub(crate) const MAX_PIECE_TURN: f64 = 0.1;

/// `int_a^b f(u) du` by the 8-point Gauss-Legendre rule.
pub(crate) fn gauss8(a: f64, b: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
    let mid = 0.5 * (a + b);
    let half = 0.5 * (b - a);
    let mut sum = 0.0;
    for (x, w) in GL_X.iter().zip(GL_W.iter()) {
        sum += w * (f(mid - half * x) + f(mid + half * x));
    }
    sum * half
}

/// Heading at `u` of a piece starting with heading `theta0` \[rad\] and
/// curvature `k0` [1/m], whose curvature changes at the rate `dk` [1/m^2].
#[inline]
pub(crate) fn heading(theta0: f64, k0: f64, dk: f64, u: f64) -> f64 {
    theta0 + u * (k0 + 0.5 * dk * u)
}

/// Displacement `(dx, dy)` \[m\] after arc length `d` \[m\] from a point with
/// heading `theta0` \[rad\] and curvature `k0` [1/m], curvature rate `dk`
/// [1/m^2].
pub(crate) fn displacement(theta0: f64, k0: f64, dk: f64, d: f64) -> (f64, f64) {
    if d == 0.0 {
        return (0.0, 0.0);
    }
    // |theta'| is linear in u, so its maximum over [0, d] is at an end.
    let turn = k0.abs().max((k0 + dk * d).abs()) * d.abs();
    let pieces = ((turn / MAX_PIECE_TURN).ceil() as usize).max(1);
    let step = d / pieces as f64;
    let (mut dx, mut dy) = (0.0, 0.0);
    for p in 0..pieces {
        let a = p as f64 * step;
        let b = a + step;
        let mid = 0.5 * (a + b);
        let half = 0.5 * step;
        let mut sx = 0.0;
        let mut sy = 0.0;
        for (x, w) in GL_X.iter().zip(GL_W.iter()) {
            for u in [mid - half * x, mid + half * x] {
                let (s, c) = heading(theta0, k0, dk, u).sin_cos();
                sx += w * c;
                sy += w * s;
            }
        }
        dx += sx * half;
        dy += sy * half;
    }
    (dx, dy)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss8_is_exact_for_degree_15() {
        let f = |u: f64| u.powi(15) + 3.0 * u.powi(14) - u;
        let exact = |u: f64| u.powi(16) / 16.0 + 3.0 * u.powi(15) / 15.0 - u * u / 2.0;
        let got = gauss8(-0.3, 1.7, f);
        let want = exact(1.7) - exact(-0.3);
        assert!((got - want).abs() < 1e-12 * want.abs(), "{got} vs {want}");
    }

    #[test]
    fn displacement_on_a_circle_matches_the_chord() {
        // Constant curvature: closed form (sin, 1 - cos) / k.
        let r = 37.0;
        let k = 1.0 / r;
        for d in [0.5, 10.0, 100.0, 2.0 * std::f64::consts::PI * r] {
            let (dx, dy) = displacement(0.3, k, 0.0, d);
            let ex = r * ((0.3 + k * d).sin() - 0.3f64.sin());
            let ey = r * (0.3f64.cos() - (0.3 + k * d).cos());
            assert!(
                (dx - ex).abs() < 1e-11 && (dy - ey).abs() < 1e-11,
                "d = {d}"
            );
        }
    }

    #[test]
    fn displacement_of_a_clothoid_matches_fine_trapezoid() {
        let (theta0, k0, dk, d) = (0.2, -0.01, 4e-4, 150.0);
        let (dx, dy) = displacement(theta0, k0, dk, d);
        let n = 2_000_000;
        let h = d / n as f64;
        let (mut ex, mut ey) = (0.0, 0.0);
        for i in 0..=n {
            let w = if i == 0 || i == n { 0.5 } else { 1.0 };
            let t = heading(theta0, k0, dk, i as f64 * h);
            ex += w * t.cos() * h;
            ey += w * t.sin() * h;
        }
        // Trapezoid error ~ h^2 |theta'|^2 d / 12 ~ 1e-9.
        assert!((dx - ex).abs() < 1e-8 && (dy - ey).abs() < 1e-8);
    }
}
