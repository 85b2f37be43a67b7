//! The solution of a lap-time problem as node-by-node signals, with the
//! interval midpoints of schemes that have them.
//!
//! The columns follow `spec/outputs.md`: track data, time, the car's
//! position, every state and control of the model, then the model's derived
//! signals. The time at the nodes is the scheme's own quadrature of `dt/ds`
//! (the time state is not an NLP variable), so `t` at the end of the lap is
//! exactly the lap time the objective minimised.
//!
//! Hermite-Simpson schemes evaluate the model at the interval midpoints
//! too, with states and controls of their own there (the midpoint states
//! satisfy the Hermite interpolation condition, the controls are free or,
//! for linear controls, the mean of the nodes'). [`Trajectory::midpoints`]
//! holds the same columns at those points, and [`Trajectory::write_csv`]
//! writes them as rows of their own between the nodes, marked by a
//! `point_kind` column (0 node, 1 midpoint), so that the file shows every
//! control value the solution uses. The time at a midpoint is the Hermite
//! interpolation of `t`, `(t_k + t_{k+1})/2 + h/8 (t'_k - t'_{k+1})`, as the
//! scheme interpolates every other state. The node columns alone are what
//! the plots and summaries read.

use crate::problem::LapProblem;
use std::io::{self, Write};

/// Node-by-node signals of one lap.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Lap length `L` \[m\].
    pub length: f64,
    /// Lap time `T = t(L)` \[s\].
    pub lap_time: f64,
    /// Objective `J = T + int l ds` \[s\] (the spec's, without a scheme's
    /// penalty on the midpoint controls).
    pub objective: f64,
    /// Column names (`s_m`, `t_s`, ... as in `spec/outputs.md`).
    pub names: Vec<String>,
    /// Column values, one vector per column, one entry per node.
    pub columns: Vec<Vec<f64>>,
    /// The same columns at the interval midpoints, one entry per interval
    /// (the interval from node `k` to the next), for schemes with interior
    /// collocation points ([`Scheme::has_midpoints`](crate::Scheme::has_midpoints));
    /// empty otherwise.
    pub midpoints: Vec<Vec<f64>>,
    /// Names of the model's controls (a subset of `names`).
    pub controls: Vec<String>,
    /// Every control at each of the scheme's control samples, in order
    /// along the lap: one entry per NLP variable that holds the control
    /// (the nodes, and for Hermite-Simpson the interval midpoints between
    /// them; for controls constant per interval, the intervals), so that a
    /// scheme's freedom between the nodes is seen too. Empty: the node
    /// columns stand in.
    pub control_samples: Vec<Vec<f64>>,
}

impl Trajectory {
    /// Extracts the trajectory from scaled NLP variables `x`.
    pub fn from_solution(problem: &LapProblem, x: &[f64]) -> Self {
        let model = problem.model();
        let mesh = problem.mesh();
        let d_states = model.states();
        let d_controls = model.controls();
        let derived_names = model.derived_names();
        let nx = d_states.len();
        let nz = nx + d_controls.len();
        let time = model.time_index();
        let np = problem.n_points();
        let ny = nx + model.path_constraints().len() + 1;

        // Model outputs at every point: dt/ds and the running cost.
        let mut z = vec![0.0; nz];
        let mut y = vec![0.0; ny];
        let mut t_prime = vec![0.0; np];
        let mut cost = vec![0.0; np];
        for p in 0..np {
            let (_, road) = problem.point_location(p);
            problem.point_z(x, p, &mut z);
            model.eval(&z, &road, &mut y);
            t_prime[p] = y[time];
            cost[p] = y[ny - 1];
        }

        let control_samples = control_samples(problem, x);
        let n = mesh.intervals();
        let mut names: Vec<String> = [
            "s_m",
            "kappa_radpm",
            "w_left_m",
            "w_right_m",
            "t_s",
            "x_m",
            "y_m",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        // Every state and control but t, which has its own column.
        let model_names: Vec<String> = d_states
            .iter()
            .chain(d_controls)
            .enumerate()
            .filter(|&(c, _)| c != time)
            .map(|(_, v)| v.name.to_string())
            .collect();
        names.extend(model_names.iter().cloned());
        names.extend(derived_names.iter().map(|s| s.to_string()));
        let mut columns = vec![Vec::with_capacity(n); names.len()];
        let mut midpoints = if problem.scheme().has_midpoints() {
            vec![Vec::with_capacity(n); names.len()]
        } else {
            Vec::new()
        };

        let mut derived = vec![0.0; derived_names.len()];
        let nidx = d_states.iter().position(|v| v.name == "n_m");
        // The row of point `p` at time `t`, the reference line at `frame`.
        let mut push_row = |p: usize, frame: &crate::Frame, t: f64, out: &mut Vec<Vec<f64>>| {
            let (s, road) = problem.point_location(p);
            problem.point_z(x, p, &mut z);
            z[time] = t;
            model.derived(&z, &road, &mut derived);
            let lateral = nidx.map_or(0.0, |i| z[i]);
            let (sin, cos) = frame.heading.sin_cos();
            let mut row = vec![
                s,
                road.kappa,
                road.w_left,
                road.w_right,
                t,
                frame.x - lateral * sin,
                frame.y + lateral * cos,
            ];
            row.extend((0..nz).filter(|&c| c != time).map(|c| z[c]));
            row.extend_from_slice(&derived);
            for (col, v) in out.iter_mut().zip(row) {
                col.push(v);
            }
        };
        let mut t = 0.0;
        let mut objective = 0.0;
        for k in 0..n {
            let p = problem.node_point(k);
            push_row(p, mesh.frame(k), t, &mut columns);
            let t0 = t;
            for &(q, w) in problem.interval_quadrature(k) {
                t += w * t_prime[q];
                objective += w * (t_prime[q] + cost[q]);
            }
            if let Some(pm) = problem.mid_point(k) {
                let p1 = problem.node_point(mesh.next(k));
                let h = mesh.step(k);
                let tm = 0.5 * (t0 + t) + h / 8.0 * (t_prime[p] - t_prime[p1]);
                push_row(pm, mesh.frame_mid(k), tm, &mut midpoints);
            }
        }
        Self {
            length: mesh.length(),
            lap_time: t,
            objective,
            names,
            columns,
            midpoints,
            controls: d_controls.iter().map(|v| v.name.to_string()).collect(),
            control_samples,
        }
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// Whether the trajectory has no nodes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Sample-to-sample zig-zag of every control, between 0 (none) and 1
    /// (the control alternates between its extremes from one sample to the
    /// next), over the scheme's control samples
    /// ([`Trajectory::control_samples`]: for Hermite-Simpson nodes and
    /// midpoints in turn, so a midpoint control that swings against its
    /// nodes counts).
    ///
    /// With `a_k = (u_{k-1} - 2 u_k + u_{k+1}) / 4` (periodic), zig-zag at
    /// sample `k` is `min |a_j|` over `j = k-1 .. k+2` when those four `a_j`
    /// alternate in sign, else 0; the measure is its RMS over the lap divided
    /// by half the control's range. Sustained odd/even alternation (spec
    /// section 7, numerical notes) counts in full, while the genuine
    /// features of a bang-bang optimum do not: a step of the control makes
    /// two alternating `a_j`, an isolated one-sample impulse three.
    pub fn control_zigzag(&self) -> Vec<(String, f64)> {
        self.controls
            .iter()
            .enumerate()
            .filter_map(|(c, name)| {
                let samples = match self.control_samples.get(c) {
                    Some(v) if !v.is_empty() => Some(v.as_slice()),
                    _ => self.column(name),
                };
                samples.map(|u| (name.clone(), zigzag(u)))
            })
            .collect()
    }

    /// Whether the trajectory holds the interval midpoints too
    /// ([`Trajectory::midpoints`]).
    pub fn has_midpoints(&self) -> bool {
        !self.midpoints.is_empty()
    }

    /// The column called `name` at the interval midpoints (`None` without
    /// midpoints).
    pub fn midpoint_column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .and_then(|i| self.midpoints.get(i))
            .map(Vec::as_slice)
    }

    /// Writes the trajectory as CSV (`spec/outputs.md`): comment lines, a
    /// header, one row per node; with midpoints
    /// ([`Trajectory::has_midpoints`]) a last column `point_kind` and
    /// node and midpoint rows in turn (0 for a node, 1 for the midpoint of
    /// the interval from it to the next node), ending with the midpoint of
    /// the interval that closes the lap.
    pub fn write_csv(&self, mut w: impl Write, comments: &[String]) -> io::Result<()> {
        writeln!(w, "# length_m = {}", self.length)?;
        writeln!(w, "# lap_time_s = {}", self.lap_time)?;
        for c in comments {
            writeln!(w, "# {c}")?;
        }
        let mid = self.has_midpoints();
        let kind = if mid { ",point_kind" } else { "" };
        writeln!(w, "{}{kind}", self.names.join(","))?;
        let mut line = String::new();
        let mut write_row = |columns: &[Vec<f64>], k: usize, kind: &str| {
            use std::fmt::Write as _;
            line.clear();
            for (i, c) in columns.iter().enumerate() {
                let sep = if i == 0 { "" } else { "," };
                let _ = write!(line, "{sep}{}", c[k]);
            }
            writeln!(w, "{line}{kind}")
        };
        for k in 0..self.len() {
            write_row(&self.columns, k, if mid { ",0" } else { "" })?;
            if mid {
                write_row(&self.midpoints, k, ",1")?;
            }
        }
        Ok(())
    }
}

/// The controls at the scheme's control samples, in order along the lap
/// (see [`Trajectory::control_samples`]): for each control, every NLP
/// variable that holds it at some evaluation point, once, in the order the
/// intervals' quadratures meet them (interval by interval, from its first
/// node on). Points whose control is a combination of variables (the
/// midpoints of Hermite-Simpson with linear controls) add no sample.
fn control_samples(problem: &LapProblem, x: &[f64]) -> Vec<Vec<f64>> {
    let model = problem.model();
    let nx = model.states().len();
    let nz = nx + model.controls().len();
    let mut seen = vec![false; x.len()];
    let mut samples = vec![Vec::new(); nz - nx];
    let mut z = vec![0.0; nz];
    for k in 0..problem.mesh().intervals() {
        for &(p, _) in problem.interval_quadrature(k) {
            problem.point_z(x, p, &mut z);
            for (c, u) in (nx..nz).zip(&mut samples) {
                if let Some(v) = problem.point_variable(p, c)
                    && !seen[v]
                {
                    seen[v] = true;
                    u.push(z[c]);
                }
            }
        }
    }
    samples
}

/// See [`Trajectory::control_zigzag`].
pub fn zigzag(u: &[f64]) -> f64 {
    let n = u.len();
    if n < 4 {
        return 0.0;
    }
    let (lo, hi) = u
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let half_range = 0.5 * (hi - lo);
    if half_range <= 0.0 {
        return 0.0;
    }
    let a: Vec<f64> = (0..n)
        .map(|k| 0.25 * (u[(k + n - 1) % n] - 2.0 * u[k] + u[(k + 1) % n]))
        .collect();
    let sum_sq: f64 = (0..n)
        .map(|k| {
            let w = [a[(k + n - 1) % n], a[k], a[(k + 1) % n], a[(k + 2) % n]];
            let alternates = w.windows(2).all(|p| p[0] * p[1] < 0.0);
            let z = if alternates {
                w.iter().fold(f64::INFINITY, |m, v| m.min(v.abs()))
            } else {
                0.0
            };
            z * z
        })
        .sum();
    (sum_sq / n as f64).sqrt() / half_range
}

#[cfg(test)]
mod tests {
    use super::zigzag;

    #[test]
    fn zigzag_tells_smooth_from_alternating() {
        let n = 200;
        let smooth: Vec<f64> = (0..n)
            .map(|k| (k as f64 * 2.0 * std::f64::consts::PI / n as f64).sin())
            .collect();
        let alternating: Vec<f64> = (0..n)
            .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        assert!(zigzag(&smooth) < 1e-3);
        assert!((zigzag(&alternating) - 1.0).abs() < 1e-12);
        let mut impulse = vec![0.0; n];
        impulse[50] = 1.0;
        assert_eq!(zigzag(&impulse), 0.0);
        let step: Vec<f64> = (0..n).map(|k| if k < n / 2 { -1.0 } else { 1.0 }).collect();
        assert_eq!(zigzag(&step), 0.0);
        // Alternation over a quarter of the lap counts as sqrt(1/4) of it.
        let partly: Vec<f64> = (0..n)
            .map(|k| {
                if k < n / 4 && k % 2 == 0 {
                    1.0
                } else if k < n / 4 {
                    -1.0
                } else {
                    0.0
                }
            })
            .collect();
        assert!((zigzag(&partly) - 0.5).abs() < 0.05, "{}", zigzag(&partly));
        assert_eq!(zigzag(&[1.0; 10]), 0.0);
    }
}
