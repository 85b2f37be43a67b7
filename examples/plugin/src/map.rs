//! The efficiency map: the CSV table a dyno gives, checked, and what the
//! motor interpolates.
//!
//! # File format
//!
//! A CSV file; blank lines and lines starting with `#` are ignored. The
//! header is `speed_rad_s,max_torque_Nm,min_torque_Nm,` followed by the
//! shaft torques `T` [N m] of the columns (strictly increasing; negative
//! generating, positive motoring, none zero). Each row is a motor speed
//! `omega` [rad/s] (strictly increasing, positive), the torque envelope at
//! that speed (the largest motoring torque and the most negative generating
//! torque the motor can give) and the efficiency at each column's torque,
//! in (0, 1]: `P_m / P_i` motoring, `P_i / P_m` generating. Every cell must
//! be given, also beyond the envelope (extrapolate the measurements there:
//! the interior-point method may visit those points before it converges).
//!
//! # What is interpolated
//!
//! The table is turned into loss power `P_loss = P_i - P_m` \[W\] at its
//! nodes (`P_m (1/eta - 1)` motoring, `|P_m| (1 - eta)` generating, with
//! `P_m = omega T`), which is smooth across `T = 0` where the efficiency
//! is not, and interpolated over `(omega, T)` by the tensor product of
//! natural cubic splines (C2; continued linearly outside the table). The
//! motor solves `P_i = omega T + P_loss(omega, T)` for `T` by Newton's
//! method ([`EfficiencyMap::shaft_torque`]), then `P_m = omega T`.

use std::fmt;
use std::path::{Path, PathBuf};

use apex_model::{ModelError, Scalar};

use crate::spline::{Spline, Spline2};

/// The columns of the header before the torques.
pub const HEADER: [&str; 3] = ["speed_rad_s", "max_torque_Nm", "min_torque_Nm"];

/// The table as read from the file.
#[derive(Clone, Debug, PartialEq)]
pub struct MapTable {
    /// Motor speeds `omega` [rad/s] of the rows.
    pub speeds: Vec<f64>,
    /// Shaft torques `T` [N m] of the columns.
    pub torques: Vec<f64>,
    /// The largest motoring torque at each speed [N m].
    pub max_torque: Vec<f64>,
    /// The most negative generating torque at each speed [N m].
    pub min_torque: Vec<f64>,
    /// `efficiency[i][j]` at `(speeds[i], torques[j])`.
    pub efficiency: Vec<Vec<f64>>,
}

/// A bad table: where and why.
fn bad(origin: &str, line: usize, message: impl fmt::Display) -> ModelError {
    ModelError::Io {
        path: origin.to_string(),
        error: std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("efficiency map, line {line}: {message}"),
        ),
    }
}

fn strictly_increasing(v: &[f64]) -> Option<usize> {
    v.windows(2).position(|w| w[1] <= w[0]).map(|k| k + 1)
}

impl MapTable {
    /// Parses the CSV `text`; `origin` names it in errors (the file).
    pub fn parse(text: &str, origin: &str) -> Result<Self, ModelError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(k, l)| (k + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (hline, header) = lines
            .next()
            .ok_or_else(|| bad(origin, 1, "the file has no header line"))?;
        let cells: Vec<&str> = header.split(',').map(str::trim).collect();
        if cells.len() < HEADER.len() + 2 || cells[..3] != HEADER {
            return Err(bad(
                origin,
                hline,
                format!(
                    "the header must be `{}` and at least two torques [N m]",
                    HEADER.join(",")
                ),
            ));
        }
        let number = |line: usize, col: usize, s: &str, what: &str| -> Result<f64, ModelError> {
            if s.is_empty() {
                return Err(bad(origin, line, format!("column {col} ({what}) is empty")));
            }
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    bad(
                        origin,
                        line,
                        format!("column {col} ({what}): `{s}` is not a number"),
                    )
                })
        };
        let torques = cells[3..]
            .iter()
            .enumerate()
            .map(|(k, s)| number(hline, k + 4, s, "torque"))
            .collect::<Result<Vec<_>, _>>()?;
        if let Some(k) = strictly_increasing(&torques) {
            return Err(bad(
                origin,
                hline,
                format!(
                    "the torques must be strictly increasing: column {} ({} N m) follows {} N m",
                    k + 4,
                    torques[k],
                    torques[k - 1]
                ),
            ));
        }
        if let Some(k) = torques.iter().position(|&t| t == 0.0) {
            return Err(bad(
                origin,
                hline,
                format!(
                    "column {}: zero torque has no efficiency; leave it out (the map is interpolated across it)",
                    k + 4
                ),
            ));
        }
        let mut table = MapTable {
            speeds: Vec::new(),
            torques,
            max_torque: Vec::new(),
            min_torque: Vec::new(),
            efficiency: Vec::new(),
        };
        let width = table.torques.len() + 3;
        for (line, row) in lines {
            let cells: Vec<&str> = row.split(',').map(str::trim).collect();
            if cells.len() != width {
                return Err(bad(
                    origin,
                    line,
                    format!(
                        "{} values, expected {width} (speed, the envelope and one efficiency per torque); a missing value?",
                        cells.len()
                    ),
                ));
            }
            let speed = number(line, 1, cells[0], "speed")?;
            if speed <= 0.0 {
                return Err(bad(
                    origin,
                    line,
                    format!("the speed must be positive, got {speed} rad/s"),
                ));
            }
            if let Some(&last) = table.speeds.last()
                && speed <= last
            {
                return Err(bad(
                    origin,
                    line,
                    format!(
                        "the speeds must be strictly increasing: {speed} rad/s follows {last} rad/s"
                    ),
                ));
            }
            let tmax = number(line, 2, cells[1], "max_torque_Nm")?;
            let tmin = number(line, 3, cells[2], "min_torque_Nm")?;
            if tmin > tmax {
                return Err(bad(
                    origin,
                    line,
                    format!("min_torque_Nm {tmin} exceeds max_torque_Nm {tmax}"),
                ));
            }
            let mut etas = Vec::with_capacity(width - 3);
            for (k, s) in cells[3..].iter().enumerate() {
                let eta = number(line, k + 4, s, "efficiency")?;
                if !(eta > 0.0 && eta <= 1.0) {
                    return Err(bad(
                        origin,
                        line,
                        format!(
                            "column {} (T = {} N m): efficiency {eta} outside (0, 1]",
                            k + 4,
                            table.torques[k]
                        ),
                    ));
                }
                etas.push(eta);
            }
            table.speeds.push(speed);
            table.max_torque.push(tmax);
            table.min_torque.push(tmin);
            table.efficiency.push(etas);
        }
        if table.speeds.len() < 2 {
            return Err(bad(
                origin,
                text.lines().count(),
                "the table needs at least two speed rows",
            ));
        }
        Ok(table)
    }

    /// Reads and parses the file `path`.
    pub fn load(path: &Path) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|error| ModelError::Io {
            path: path.display().to_string(),
            error,
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Loss power `P_i - P_m` \[W\] at node `(i, j)`.
    pub fn loss_w(&self, i: usize, j: usize) -> f64 {
        let p_m = self.speeds[i] * self.torques[j];
        let eta = self.efficiency[i][j];
        if p_m > 0.0 {
            p_m * (1.0 / eta - 1.0)
        } else {
            -p_m * (1.0 - eta)
        }
    }
}

/// The interpolated map a [`MapMotor`](crate::MapMotor) evaluates.
#[derive(Clone, PartialEq)]
pub struct EfficiencyMap {
    /// The file it was read from.
    pub origin: PathBuf,
    /// The table.
    pub table: MapTable,
    /// Loss power `P_loss(omega, T)` \[W\].
    loss: Spline2,
    /// The envelope [N m] over `omega`.
    max_torque: Spline,
    min_torque: Spline,
    /// The largest torque of the envelope [N m] (scales the limits).
    pub peak_torque: f64,
}

impl fmt::Debug for EfficiencyMap {
    // Short, and different for different tables (handles compare Debug forms).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let t = &self.table;
        let sum: f64 = t
            .efficiency
            .iter()
            .flatten()
            .enumerate()
            .map(|(k, e)| e * (1.0 + k as f64).sqrt())
            .sum();
        write!(
            f,
            "EfficiencyMap({}, {}x{} points, checksum {sum:.12e}, envelope {:?} {:?})",
            self.origin.display(),
            t.speeds.len(),
            t.torques.len(),
            t.max_torque,
            t.min_torque
        )
    }
}

/// Newton steps in `f64` before the two in the caller's scalar.
const NEWTON_F64: usize = 50;

impl EfficiencyMap {
    /// The interpolated map of `table` (read from `origin`).
    pub fn new(table: MapTable, origin: PathBuf) -> Self {
        let (w, tq) = (&table.speeds, &table.torques);
        let loss: Vec<Vec<f64>> = (0..w.len())
            .map(|i| (0..tq.len()).map(|j| table.loss_w(i, j)).collect())
            .collect();
        let peak_torque = table
            .max_torque
            .iter()
            .chain(&table.min_torque)
            .fold(0.0f64, |m, t| m.max(t.abs()))
            .max(1.0);
        Self {
            loss: Spline2::new(w.clone(), tq.clone(), &loss),
            max_torque: Spline::new(w.clone(), table.max_torque.clone()),
            min_torque: Spline::new(w.clone(), table.min_torque.clone()),
            peak_torque,
            origin,
            table,
        }
    }

    /// Loss power \[W\] at speed `omega` [rad/s] and shaft torque `t` [N m].
    #[inline]
    pub fn loss_at_torque<S: Scalar>(&self, omega: S, t: S) -> S {
        self.loss.eval(omega, t)
    }

    /// The shaft torque `T` [N m] at inverter output `p_i` \[W\] and speed
    /// `omega` [rad/s] (> 0): the root of
    /// `g(T) = omega T + P_loss(omega, T) - P_i`. Newton's method in `f64`
    /// to round-off, then two Newton steps in `S` from that root: the first carries the exact first
    /// derivatives (implicit function theorem), the second the exact second
    /// derivatives (the first step's error is of second order and vanishes
    /// with its first derivatives at the root). Non-finite if `g` is not
    /// increasing there (a map whose losses grow faster than the power).
    pub fn shaft_torque<S: Scalar>(&self, p_i: S, omega: S) -> S {
        let (p, w) = (p_i.re(), omega.re());
        let mut t = p / w;
        for _ in 0..NEWTON_F64 {
            let (l, lt) = self.loss.eval_dt(w, t);
            let step = (w * t + l - p) / (w + lt);
            t -= step;
            let converged = step.abs() <= 1e-13 * (1.0 + t.abs());
            if converged || !step.is_finite() {
                break;
            }
        }
        let mut ts = S::from(t);
        for _ in 0..2 {
            let (l, lt) = self.loss.eval_dt(omega, ts);
            ts = ts - (omega * ts + l - p_i) / (omega + lt);
        }
        ts
    }

    /// The largest motoring torque at `omega` [N m].
    pub fn max_torque<S: Scalar>(&self, omega: S) -> S {
        self.max_torque.eval(omega)
    }

    /// The most negative generating torque at `omega` [N m].
    pub fn min_torque<S: Scalar>(&self, omega: S) -> S {
        self.min_torque.eval(omega)
    }
}
