//! Natural cubic splines and their tensor product, evaluated in any
//! [`Scalar`] so that derivatives through them are exact.
//!
//! A natural spline has zero second derivative at both ends; beyond them
//! it is continued by its tangent, which keeps it C2 everywhere (the
//! interior-point method may step outside the table).

use apex_model::Scalar;

/// Second derivatives `m` of the natural cubic spline through `(x, y)`
/// (`x` strictly increasing, at least two points).
pub fn natural_second_derivatives(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    // Tridiagonal system for m[1..n-1] (Thomas algorithm).
    let mut diag = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    let mut upper = vec![0.0; n];
    for i in 1..n - 1 {
        let (h0, h1) = (x[i] - x[i - 1], x[i + 1] - x[i]);
        let lower = h0 / 6.0;
        diag[i] = (h0 + h1) / 3.0;
        upper[i] = h1 / 6.0;
        rhs[i] = (y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0;
        if i > 1 {
            let w = lower / diag[i - 1];
            diag[i] -= w * upper[i - 1];
            rhs[i] -= w * rhs[i - 1];
        }
    }
    for i in (1..n - 1).rev() {
        let next = if i + 1 < n - 1 { m[i + 1] } else { 0.0 };
        m[i] = (rhs[i] - upper[i] * next) / diag[i];
    }
    m
}

/// The interval of `x` holding `t` (clamped to the first and last) and
/// where `t` lies: -1 left of the table, 0 inside, 1 right of it.
fn locate(x: &[f64], t: f64) -> (usize, i8) {
    let n = x.len();
    if t < x[0] {
        return (0, -1);
    }
    if t > x[n - 1] {
        return (n - 2, 1);
    }
    let i = x.partition_point(|&v| v <= t).saturating_sub(1);
    (i.min(n - 2), 0)
}

/// One interval `[x0, x0 + h]` of a cubic spline with end values `a`, `b`
/// and second derivatives `ma`, `mb`, at `t` (`side` from [`locate`]: the
/// tangent line outside the table).
#[inline]
fn cell<S: Scalar>(t: S, x0: f64, h: f64, side: i8, [a, b, ma, mb]: [S; 4]) -> S {
    let slope = (b - a) / h;
    match side {
        -1 => a + (slope - (ma * 2.0 + mb) * (h / 6.0)) * (t - x0),
        1 => b + (slope + (ma + mb * 2.0) * (h / 6.0)) * (t - (x0 + h)),
        _ => {
            let u = (t - x0) / h;
            let v = -u + 1.0;
            a * v + b * u + (ma * (v * v * v - v) + mb * (u * u * u - u)) * (h * h / 6.0)
        }
    }
}

/// The derivative in `t` of [`cell`].
#[inline]
fn cell_dt<S: Scalar>(t: S, x0: f64, h: f64, side: i8, [a, b, ma, mb]: [S; 4]) -> S {
    let slope = (b - a) / h;
    match side {
        -1 => slope - (ma * 2.0 + mb) * (h / 6.0),
        1 => slope + (ma + mb * 2.0) * (h / 6.0),
        _ => {
            let u = (t - x0) / h;
            let v = -u + 1.0;
            slope + (mb * (u * u * 3.0 - 1.0) - ma * (v * v * 3.0 - 1.0)) * (h / 6.0)
        }
    }
}

/// A natural cubic spline `y(x)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Spline {
    x: Vec<f64>,
    y: Vec<f64>,
    m: Vec<f64>,
}

impl Spline {
    /// The spline through `(x, y)` (`x` strictly increasing, two points or more).
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Self {
        assert!(x.len() >= 2 && x.len() == y.len());
        let m = natural_second_derivatives(&x, &y);
        Self { x, y, m }
    }

    /// The value at `t`.
    pub fn eval<S: Scalar>(&self, t: S) -> S {
        let (i, side) = locate(&self.x, t.re());
        let c = [self.y[i], self.y[i + 1], self.m[i], self.m[i + 1]].map(S::from);
        cell(t, self.x[i], self.x[i + 1] - self.x[i], side, c)
    }
}

/// The tensor product of natural cubic splines through `z[i][j] = f(x[i], y[j])`:
/// C2 in both variables, exact at the nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct Spline2 {
    x: Vec<f64>,
    y: Vec<f64>,
    /// `[f, f_xx, f_yy, f_xxyy]` at the nodes, row-major over `(x, y)`.
    c: Vec<[f64; 4]>,
}

impl Spline2 {
    /// The spline through `z` (`x.len()` rows of `y.len()` values; both axes
    /// strictly increasing with two points or more).
    pub fn new(x: Vec<f64>, y: Vec<f64>, z: &[Vec<f64>]) -> Self {
        let (nx, ny) = (x.len(), y.len());
        assert!(nx >= 2 && ny >= 2 && z.len() == nx && z.iter().all(|r| r.len() == ny));
        let column = |g: &dyn Fn(usize) -> f64| (0..nx).map(g).collect::<Vec<_>>();
        let mut fxx = vec![vec![0.0; ny]; nx];
        for j in 0..ny {
            let m = natural_second_derivatives(&x, &column(&|i| z[i][j]));
            for i in 0..nx {
                fxx[i][j] = m[i];
            }
        }
        let mut c = Vec::with_capacity(nx * ny);
        for i in 0..nx {
            let fyy = natural_second_derivatives(&y, &z[i]);
            let fxxyy = natural_second_derivatives(&y, &fxx[i]);
            for j in 0..ny {
                c.push([z[i][j], fxx[i][j], fyy[j], fxxyy[j]]);
            }
        }
        Self { x, y, c }
    }

    /// The value at `(s, t)`.
    pub fn eval<S: Scalar>(&self, s: S, t: S) -> S {
        self.eval_dt(s, t).0
    }

    /// The value at `(s, t)` and its derivative in `t`.
    pub fn eval_dt<S: Scalar>(&self, s: S, t: S) -> (S, S) {
        let (i, sx) = locate(&self.x, s.re());
        let (j, sy) = locate(&self.y, t.re());
        let (hy, y0) = (self.y[j + 1] - self.y[j], self.y[j]);
        let ny = self.y.len();
        // f and f_xx along y at the two x nodes of the cell (with their
        // t-derivatives), then along x (a cell is linear in its data).
        let along_y = |i: usize| {
            let (p, q) = (self.c[i * ny + j], self.c[i * ny + j + 1]);
            let f = [p[0], q[0], p[2], q[2]].map(S::from);
            let fxx = [p[1], q[1], p[3], q[3]].map(S::from);
            [
                cell(t, y0, hy, sy, f),
                cell(t, y0, hy, sy, fxx),
                cell_dt(t, y0, hy, sy, f),
                cell_dt(t, y0, hy, sy, fxx),
            ]
        };
        let ([a, ma, at, mat], [b, mb, bt, mbt]) = (along_y(i), along_y(i + 1));
        let (x0, hx) = (self.x[i], self.x[i + 1] - self.x[i]);
        (
            cell(s, x0, hx, sx, [a, b, ma, mb]),
            cell(s, x0, hx, sx, [at, bt, mat, mbt]),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_cubics_and_nodes() {
        // A natural spline reproduces a straight line exactly, and any data at the nodes.
        let x = vec![0.0, 0.5, 1.7, 2.0, 3.5];
        let s = Spline::new(x.clone(), x.iter().map(|v| 2.0 * v - 1.0).collect());
        for t in [-1.0f64, 0.3, 1.9, 3.5, 5.0] {
            assert!((s.eval(t) - (2.0 * t - 1.0)).abs() < 1e-12);
        }
        let y = vec![-2.0, 0.0, 0.5, 1.0];
        let z: Vec<Vec<f64>> = x
            .iter()
            .map(|a| y.iter().map(|b| (a * b).sin() + a).collect())
            .collect();
        let s2 = Spline2::new(x.clone(), y.clone(), &z);
        for (i, a) in x.iter().enumerate() {
            for (j, b) in y.iter().enumerate() {
                assert!((s2.eval(*a, *b) - z[i][j]).abs() < 1e-12);
            }
        }
        // The t-derivative against central differences, inside and outside.
        for (a, b) in [(0.7f64, 0.2f64), (2.9, -1.5), (-0.5, 0.7), (4.0, 1.4)] {
            let (_, dt): (f64, f64) = s2.eval_dt(a, b);
            let fd = (s2.eval(a, b + 1e-6) - s2.eval(a, b - 1e-6)) / 2e-6;
            assert!((dt - fd).abs() < 1e-7, "{dt} {fd}");
        }
    }
}
