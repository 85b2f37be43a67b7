//! `trajectory.csv` with the interval midpoints (`spec/outputs.md`,
//! `point_kind`): a solved lap is written and read back, and the file alone
//! satisfies the scheme's conditions, as `check_trajectory.py` checks them:
//! Simpson's quadrature `x_{k+1} - x_k = h/6 (f_k + 4 f_m + f_{k+1})` and the
//! Hermite midpoint `x_m = (x_k + x_{k+1})/2 + h/8 (f_k - f_{k+1})`, with
//! `f = dx/ds` evaluated from each row's own states and controls; the time
//! column integrates `t'` by the same rules. Schemes without midpoints write
//! the nodes alone and no `point_kind` column.

mod common;

use apex_model::{RoadPoint, VehicleModel};
use apex_nlp::{Settings, Status};
use apex_ocp::{LapProblem, Mesh, Scheme, Trajectory};
use common::MockPointMass;
use std::sync::Arc;

const LENGTH: f64 = 400.0;

fn mesh(n: usize) -> Mesh {
    Mesh::uniform(LENGTH, LENGTH / n as f64, |s| RoadPoint {
        kappa: 0.01 * (2.0 * std::f64::consts::PI * s / LENGTH).sin() + 0.004,
        w_left: 5.0 + 0.5 * (s / 50.0).cos(),
        w_right: 5.0,
    })
    .unwrap()
}

/// The mock point mass solved on `n` intervals.
fn solve(scheme: Scheme, n: usize) -> (LapProblem, Vec<f64>, Trajectory) {
    let model: Arc<dyn VehicleModel> = Arc::new(MockPointMass::new(1e-3));
    let p = LapProblem::new(model, mesh(n), scheme, &|_s, _road, z| z[1] = 25.0).unwrap();
    let mut settings = Settings::default();
    settings.print_level = 0;
    let sol = apex_nlp::solve(&p, &settings).unwrap();
    assert_eq!(sol.status, Status::Converged, "{scheme}");
    let t = Trajectory::from_solution(&p, &sol.x);
    (p, sol.x, t)
}

/// A written trajectory read back: the header, and every row by name.
struct Csv {
    length: f64,
    lap_time: f64,
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Csv {
    fn of(t: &Trajectory) -> Self {
        let mut bytes = Vec::new();
        t.write_csv(&mut bytes, &["a comment".into()]).unwrap();
        let text = String::from_utf8(bytes).unwrap();
        let value = |key: &str| -> f64 {
            let line = text
                .lines()
                .find(|l| l.starts_with(&format!("# {key} = ")))
                .unwrap();
            line.split('=').nth(1).unwrap().trim().parse().unwrap()
        };
        let mut data = text.lines().filter(|l| !l.starts_with('#'));
        let header = data.next().unwrap().split(',').map(String::from).collect();
        let rows = data
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        Self {
            length: value("length_m"),
            lap_time: value("lap_time_s"),
            header,
            rows,
        }
    }

    fn get(&self, row: usize, name: &str) -> f64 {
        let c = self.header.iter().position(|h| h == name).unwrap();
        self.rows[row][c]
    }
}

/// `dt/ds` and `dx/ds` of the model's states (`t` first) at a row, from
/// the row's own columns.
fn rates(model: &MockPointMass, csv: &Csv, row: usize) -> Vec<f64> {
    let names = model.states().iter().chain(model.controls());
    let z: Vec<f64> = names.map(|v| csv.get(row, v.name)).collect();
    let road = RoadPoint {
        kappa: csv.get(row, "kappa_radpm"),
        w_left: csv.get(row, "w_left_m"),
        w_right: csv.get(row, "w_right_m"),
    };
    let mut y = vec![0.0; model.states().len() + model.path_constraints().len() + 1];
    model.eval(&z, &road, &mut y);
    y.truncate(model.states().len());
    y
}

#[test]
fn hermite_simpson_files_hold_every_collocation_point() {
    let n = 40;
    let model = MockPointMass::new(1e-3);
    for scheme in [
        Scheme::HermiteSimpson,
        Scheme::HermiteSimpsonLinear,
        Scheme::HermiteSimpsonPenalised,
    ] {
        let (p, x, t) = solve(scheme, n);
        assert!(t.has_midpoints(), "{scheme}");
        let csv = Csv::of(&t);
        assert_eq!(csv.header.last().unwrap(), "point_kind", "{scheme}");
        assert_eq!(csv.header[..csv.header.len() - 1], t.names[..], "{scheme}");
        assert_eq!(
            csv.rows.len(),
            2 * n,
            "{scheme}: a node and a midpoint per interval"
        );
        for (r, _) in csv.rows.iter().enumerate() {
            let kind = csv.get(r, "point_kind");
            assert_eq!(kind, (r % 2) as f64, "{scheme}: row {r}");
        }
        // The node rows are the node columns; the midpoint rows hold the
        // NLP's midpoint values (for linear controls the mean of the nodes').
        for (c, name) in t.names.iter().enumerate() {
            for k in 0..n {
                assert_eq!(csv.rows[2 * k][c], t.columns[c][k], "{scheme} {name}");
                assert_eq!(csv.rows[2 * k + 1][c], t.midpoints[c][k], "{scheme} {name}");
            }
        }
        // The midpoint controls are those the NLP evaluates the model with.
        let nx = model.states().len();
        let mut z = vec![0.0; nx + model.controls().len()];
        for k in 0..n {
            p.point_z(&x, p.mid_point(k).unwrap(), &mut z);
            for (c, v) in model.controls().iter().enumerate() {
                assert_eq!(csv.get(2 * k + 1, v.name), z[nx + c], "{scheme} {}", v.name);
            }
        }
        let names: Vec<&str> = model.states().iter().map(|v| v.name).collect();
        let scale: Vec<f64> = names
            .iter()
            .map(|&name| {
                let col: Vec<f64> = (0..2 * n).map(|r| csv.get(r, name)).collect();
                let (lo, hi) = col
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                        (l.min(v), h.max(v))
                    });
                (hi - lo).max(1e-3)
            })
            .collect();
        let mut worst: f64 = 0.0;
        for k in 0..n {
            let (a, m) = (2 * k, 2 * k + 1);
            let b = (2 * k + 2) % (2 * n);
            let s0 = csv.get(a, "s_m");
            let s1 = if k + 1 < n {
                csv.get(b, "s_m")
            } else {
                csv.length
            };
            let h = s1 - s0;
            assert!(
                (csv.get(m, "s_m") - (s0 + 0.5 * h)).abs() < 1e-9,
                "{scheme}"
            );
            let (f0, fm, f1) = (
                rates(&model, &csv, a),
                rates(&model, &csv, m),
                rates(&model, &csv, b),
            );
            for (i, name) in names.iter().enumerate() {
                let x0 = csv.get(a, name);
                let xm = csv.get(m, name);
                // the lap closes on node 0, at t = T
                let x1 = if *name == "t_s" && k + 1 == n {
                    csv.lap_time
                } else {
                    csv.get(b, name)
                };
                let simpson = x1 - x0 - h / 6.0 * (f0[i] + 4.0 * fm[i] + f1[i]);
                let hermite = xm - 0.5 * (x0 + x1) - h / 8.0 * (f0[i] - f1[i]);
                worst = worst
                    .max(simpson.abs() / scale[i])
                    .max(hermite.abs() / scale[i]);
            }
        }
        assert!(worst < 1e-7, "{scheme}: worst residual {worst:e}");
    }
}

#[test]
fn other_schemes_write_the_nodes_alone() {
    let n = 20;
    for scheme in [Scheme::Trapezoidal, Scheme::ConstantControls] {
        let (_, _, t) = solve(scheme, n);
        assert!(!t.has_midpoints(), "{scheme}");
        let csv = Csv::of(&t);
        assert!(!csv.header.iter().any(|h| h == "point_kind"), "{scheme}");
        assert_eq!(csv.rows.len(), n, "{scheme}");
        assert_eq!(csv.header, t.names, "{scheme}");
    }
}
