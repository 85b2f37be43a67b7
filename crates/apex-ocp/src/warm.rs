//! Starting points from earlier solutions: the homotopy's warm starts.
//!
//! A [`Samples`] holds a lap as values along `s`: a model-independent
//! [`Kinematics`] summary and, when it comes from a solve, the model's own
//! named states and controls. A new problem (another model, mesh or scheme)
//! starts from it by
//!
//! 1. asking its model for a guess from the interpolated kinematics
//!    ([`VehicleModel::guess`]: e.g. yaw rate from lateral acceleration and
//!    speed, powers from force times speed), then
//! 2. overwriting every state and control whose name the earlier model also
//!    had with that model's interpolated value (ST-CE to ST-DQ keeps all).

use crate::problem::LapProblem;
use apex_model::{Kinematics, RoadPoint, VehicleModel};

/// The names of `model`'s states, then its controls, in the model's order
/// (the columns of `z`).
pub(crate) fn variable_names(model: &dyn VehicleModel) -> impl Iterator<Item = &'static str> + '_ {
    model
        .states()
        .iter()
        .chain(model.controls())
        .map(|v| v.name)
}

/// A lap as samples along `s` (periodic), for warm starts.
#[derive(Clone, Debug, PartialEq)]
pub struct Samples {
    length: f64,
    s: Vec<f64>,
    kinematics: Vec<Kinematics>,
    names: Vec<&'static str>,
    /// Per sample, the values of `names`.
    values: Vec<Vec<f64>>,
}

impl Samples {
    /// Samples of a kinematic description only (e.g. a quasi-steady-state
    /// lap). `s` must be strictly increasing in `[0, length)`.
    pub fn from_kinematics(length: f64, s: Vec<f64>, kinematics: Vec<Kinematics>) -> Self {
        assert_eq!(s.len(), kinematics.len(), "one kinematic sample per s");
        let values = vec![Vec::new(); s.len()];
        Self {
            length,
            s,
            kinematics,
            names: Vec::new(),
            values,
        }
    }

    /// Samples of a solution at every evaluation point of its problem.
    pub fn from_solution(problem: &LapProblem, x: &[f64]) -> Self {
        let model = problem.model();
        let names: Vec<&'static str> = variable_names(model.as_ref()).collect();
        // Along `s`; where two points share an `s` (controls constant per
        // interval: the end of interval k - 1 and node k), the node last,
        // so that from `s_k` on the samples hold interval k's control.
        let mut is_node = vec![false; problem.n_points()];
        for k in 0..problem.mesh().intervals() {
            is_node[problem.node_point(k)] = true;
        }
        let mut order: Vec<usize> = (0..problem.n_points()).collect();
        order.sort_by(|&a, &b| {
            let (sa, sb) = (problem.point_location(a).0, problem.point_location(b).0);
            sa.total_cmp(&sb).then(is_node[a].cmp(&is_node[b]))
        });
        let mut s = Vec::with_capacity(order.len());
        let mut kinematics = Vec::with_capacity(order.len());
        let mut values = Vec::with_capacity(order.len());
        for p in order {
            let (sp, road) = problem.point_location(p);
            let mut z = vec![0.0; names.len()];
            problem.point_z(x, p, &mut z);
            s.push(sp);
            kinematics.push(model.kinematics(&z, &road));
            values.push(z);
        }
        Self {
            length: problem.mesh().length(),
            s,
            kinematics,
            names,
            values,
        }
    }

    /// Lap length \[m\].
    pub fn length(&self) -> f64 {
        self.length
    }

    /// These samples repeated `laps` times along `s`, each lap continuing
    /// from where the one before ended: a sample at `s = L` (an open end's,
    /// e.g. the charge of a qualifying lap) gives every column's change over
    /// the lap, which each later lap adds (the charge falls lap after lap,
    /// an energy counter grows); samples of a closed lap repeat as they are.
    /// The start of a stint on the lap's mesh repeated.
    pub fn laid_end_to_end(&self, laps: usize) -> Samples {
        if self.s.is_empty() {
            return self.clone();
        }
        let end = (self.s.last() == Some(&self.length)).then(|| self.s.len() - 1);
        let drift = |first: f64, last: f64| if end.is_some() { last - first } else { 0.0 };
        let (k0, k_end) = (&self.kinematics[0], &self.kinematics[end.unwrap_or(0)]);
        let dt = drift(k0.t, k_end.t);
        let dv: Vec<f64> = self.values[0]
            .iter()
            .zip(&self.values[end.unwrap_or(0)])
            .map(|(&a, &b)| drift(a, b))
            .collect();
        let mut out = Samples {
            length: laps as f64 * self.length,
            s: Vec::new(),
            kinematics: Vec::new(),
            names: self.names.clone(),
            values: Vec::new(),
        };
        for j in 0..laps {
            let last_lap = j + 1 == laps;
            for i in (0..self.s.len()).filter(|&i| last_lap || Some(i) != end) {
                let jf = j as f64;
                out.s.push(jf * self.length + self.s[i]);
                out.kinematics.push(Kinematics {
                    t: self.kinematics[i].t + jf * dt,
                    ..self.kinematics[i]
                });
                let v = self.values[i].iter().zip(&dv).map(|(&v, &d)| v + jf * d);
                out.values.push(v.collect());
            }
        }
        out
    }

    /// Where each state and control of `model` (in the model's order) is
    /// held in the samples; computed once per problem, for
    /// [`Samples::guess_with`].
    pub fn columns_of(&self, model: &dyn VehicleModel) -> Columns {
        Columns(
            variable_names(model)
                .map(|name| self.names.iter().position(|&n| n == name))
                .collect(),
        )
    }

    /// Whether the samples hold every state and control of `model` (they
    /// come from a solve of a model with all of them), so that a start
    /// from them copies every variable instead of guessing some.
    pub fn has_every_variable_of(&self, model: &dyn VehicleModel) -> bool {
        self.columns_of(model).every()
    }

    /// The two samples around `s` and the weight of the second.
    fn bracket(&self, s: f64) -> (usize, usize, f64) {
        let n = self.s.len();
        // `s = L` itself is the end (an open end's sample, if there is one).
        let s = if s == self.length {
            s
        } else {
            s.rem_euclid(self.length)
        };
        let j = self.s.partition_point(|&v| v <= s);
        let (i0, i1) = if j == 0 || j == n {
            (n - 1, 0)
        } else {
            (j - 1, j)
        };
        let s0 = self.s[i0];
        let mut s1 = self.s[i1];
        let mut sv = s;
        if i1 == 0 {
            s1 += self.length;
            if sv < s0 {
                sv += self.length;
            }
        }
        let w = if s1 > s0 { (sv - s0) / (s1 - s0) } else { 0.0 };
        (i0, i1, w.clamp(0.0, 1.0))
    }

    /// Kinematics at `s`, linearly interpolated (periodic).
    pub fn kinematics_at(&self, s: f64) -> Kinematics {
        let (i0, i1, w) = self.bracket(s);
        let (a, b) = (&self.kinematics[i0], &self.kinematics[i1]);
        let mix = |x: f64, y: f64| x + w * (y - x);
        Kinematics {
            t: mix(a.t, b.t),
            u: mix(a.u, b.u),
            v: mix(a.v, b.v),
            yaw_rate: mix(a.yaw_rate, b.yaw_rate),
            n: mix(a.n, b.n),
            alpha: mix(a.alpha, b.alpha),
            ax: mix(a.ax, b.ax),
            ay: mix(a.ay, b.ay),
        }
    }

    /// Fills a starting point `z` of `model` at `s` (see the module docs).
    /// Maps the model's variables to the sample columns on every call; a
    /// loop over a problem's points maps them once ([`Samples::columns_of`])
    /// and calls [`Samples::guess_with`].
    pub fn guess(&self, model: &dyn VehicleModel, s: f64, road: &RoadPoint, z: &mut [f64]) {
        self.guess_with(model, &self.columns_of(model), s, road, z);
    }

    /// [`Samples::guess`] with `model`'s columns from
    /// [`Samples::columns_of`]. When the samples hold every variable, all
    /// of `z` is copied and the model's guess (the single track's solves a
    /// quasi-steady trim per point) is skipped: it would be overwritten.
    pub fn guess_with(
        &self,
        model: &dyn VehicleModel,
        columns: &Columns,
        s: f64,
        road: &RoadPoint,
        z: &mut [f64],
    ) {
        if !columns.every() {
            model.guess(&self.kinematics_at(s), road, z);
        }
        if self.names.is_empty() {
            return;
        }
        let (i0, i1, w) = self.bracket(s);
        for (c, k) in columns.0.iter().enumerate() {
            if let Some(k) = *k {
                let (a, b) = (self.values[i0][k], self.values[i1][k]);
                z[c] = a + w * (b - a);
            }
        }
    }
}

/// The sample column of each state and control of a model (`None`: not
/// sampled), from [`Samples::columns_of`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Columns(Vec<Option<usize>>);

impl Columns {
    /// Whether every variable is sampled.
    pub fn every(&self) -> bool {
        self.0.iter().all(Option::is_some)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_is_periodic() {
        let k = |u: f64| Kinematics {
            u,
            ..Default::default()
        };
        let s =
            Samples::from_kinematics(10.0, vec![0.0, 4.0, 8.0], vec![k(10.0), k(14.0), k(12.0)]);
        assert!((s.kinematics_at(2.0).u - 12.0).abs() < 1e-12);
        assert!((s.kinematics_at(9.0).u - 11.0).abs() < 1e-12);
        assert!((s.kinematics_at(19.0).u - 11.0).abs() < 1e-12);
        assert!((s.kinematics_at(8.0).u - 12.0).abs() < 1e-12);
        assert!((s.kinematics_at(0.0).u - 10.0).abs() < 1e-12);
    }

    #[test]
    fn a_closed_lap_laid_end_to_end_repeats() {
        let k = |u: f64| Kinematics {
            u,
            ..Default::default()
        };
        let lap =
            Samples::from_kinematics(10.0, vec![0.0, 4.0, 8.0], vec![k(10.0), k(14.0), k(12.0)]);
        let stint = lap.laid_end_to_end(3);
        assert_eq!(stint.length(), 30.0);
        for s in [0.0, 2.0, 9.0, 10.0, 17.0, 29.0, 30.0] {
            let (a, b) = (stint.kinematics_at(s).u, lap.kinematics_at(s).u);
            assert!((a - b).abs() < 1e-12, "{s}: {a} against {b}");
        }
    }
}
