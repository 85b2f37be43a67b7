//! Collocation schemes as tables.
//!
//! Every scheme apex offers is a set of *evaluation points*, each a linear
//! combination of the NLP's variable blocks at which the model is evaluated,
//! and of *defect groups*, each a linear combination of variable blocks and
//! of model outputs at points that must vanish:
//!
//! ```text
//! point p:   z_p = sum_b a_pb V_b                       (states and controls)
//! defect g:  sum_b c_gb X_b + sum_p beta_gp (dx/ds)(z_p) = 0   (one row per state)
//! objective: J = sum_p gamma_p q(z_p),  q = t' + l      (quadrature of dt/ds and the running cost)
//! ```
//!
//! [`Scheme::HermiteSimpsonPenalised`] adds to the objective a quadratic
//! penalty on every interval's midpoint controls' departure from the mean
//! of its nodes' ([`MIDPOINT_PENALTY`]), a sum of per-interval terms in the
//! variables alone.
//!
//! The time state `t` is not an NLP variable: it enters no model output, so
//! `t(L)` is the quadrature of `dt/ds`, computed exactly as the scheme
//! integrates every other state, and `t(0) = 0` holds by construction.
//! Periodicity (every other state and every control) is built in: the
//! interval after the last node ends at node 0. A lap with an *open end*
//! (states that are not periodic, e.g. the battery's charge on a qualifying
//! lap or an energy counter) has one more state block, the states at
//! `s = L` (`BlockKind::EndStates`), at which the last interval ends
//! instead; the controls stay periodic, and the problem ties the end block's
//! periodic states to node 0's.
//!
//! Because every defect is a sum of per-point terms, the Lagrangian Hessian
//! is a sum of per-point blocks: one model Hessian per point and iteration.

use crate::mesh::Mesh;
use apex_model::RoadPoint;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The collocation scheme of the transcription.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// Trapezoidal rule, states and controls at the nodes (second order).
    /// The controls enter the dynamics only through sums of neighbouring
    /// node values, so an alternating component of them is nearly
    /// invisible to the dynamics (spec section 7, numerical notes).
    Trapezoidal,
    /// Hermite-Simpson collocation in separated form: states and controls at
    /// the nodes and the interval midpoints, Simpson quadrature (fourth order
    /// for smooth solutions). The midpoint controls are free: a control
    /// that enters a state's rate linearly has a mode the scheme does not
    /// see (nodes `+c`, midpoint `-c/2`), and on Mugello at 5 m the
    /// steering rate's midpoint sits at the opposite bound from its nodes in
    /// many intervals ([`Scheme::HermiteSimpsonPenalised`] damps this).
    HermiteSimpson,
    /// Hermite-Simpson collocation with the controls linear between the
    /// nodes: the midpoint control is the mean of its nodes' controls, so
    /// the only control variables are at the nodes.
    HermiteSimpsonLinear,
    /// Hermite-Simpson collocation with free midpoint controls whose
    /// departure from the mean of their nodes' controls is penalised in
    /// the objective: `w h sum_c ((u_m - (u_k + u_{k+1})/2) / r_c)^2` per
    /// interval, `r_c` the control's half range and `w` =
    /// [`MIDPOINT_PENALTY`] \[s/m\]. A control that is smooth departs by
    /// `O(h^2)`, so the penalty vanishes at the scheme's order, while the
    /// mode free midpoints allow (nodes `+c`, midpoint `-c/2`, invisible to
    /// the dynamics of a state whose rate is the control) costs in
    /// proportion to its square. The default: on Mugello at 5 m (ST-DQ,
    /// battery on) it cuts the intervals whose steering-angle change
    /// disagrees with the nodes' steering rates by more than 5 % of its
    /// range from 162 to 23 of 1049, the steering rate's zig-zag from 0.027
    /// to 0.002, and its lap is 0.0034 % above the mesh-converged one
    /// (free midpoints 0.0012 %, linear 0.022 %; docs/performance.md).
    #[default]
    HermiteSimpsonPenalised,
    /// Trapezoidal rule for the states with controls constant per
    /// interval: interval `k` evaluates the model at `(x_k, u_k)` and
    /// `(x_{k+1}, u_k)`. Every interval's control acts on that interval
    /// alone, so there is no invisible alternating mode. Path constraints are
    /// imposed at `(x_k, u_k)`, the interval's first node with its control.
    ConstantControls,
}

impl Scheme {
    /// The names accepted by [`FromStr`].
    pub const NAMES: [&'static str; 5] = [
        "trapezoidal",
        "hermite-simpson",
        "hermite-simpson-linear",
        "hermite-simpson-penalised",
        "constant-controls",
    ];

    /// The scheme's name as accepted on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Scheme::Trapezoidal => "trapezoidal",
            Scheme::HermiteSimpson => "hermite-simpson",
            Scheme::HermiteSimpsonLinear => "hermite-simpson-linear",
            Scheme::HermiteSimpsonPenalised => "hermite-simpson-penalised",
            Scheme::ConstantControls => "constant-controls",
        }
    }
}

impl Scheme {
    /// Whether the scheme has interior collocation points (the interval
    /// midpoints of Hermite-Simpson), which `trajectory.csv` writes as rows
    /// of their own (`spec/outputs.md`, `point_kind`).
    pub fn has_midpoints(self) -> bool {
        matches!(
            self,
            Scheme::HermiteSimpson | Scheme::HermiteSimpsonLinear | Scheme::HermiteSimpsonPenalised
        )
    }

    /// Whether the midpoint controls are NLP variables of their own.
    fn free_midpoint_controls(self) -> bool {
        matches!(
            self,
            Scheme::HermiteSimpson | Scheme::HermiteSimpsonPenalised
        )
    }
}

/// Weight `w` \[s/m\] of [`Scheme::HermiteSimpsonPenalised`]'s penalty on
/// the midpoint controls' departure from the mean of their nodes'.
///
/// Measured on Mugello at 5 m (ST-DQ, battery on; lap against the
/// mesh-converged 142.2335 s; intervals over the 5 % steering criterion of
/// [`Scheme::HermiteSimpsonPenalised`]): `1e-4` +0.0024 %, 31; `2e-4`
/// +0.0029 %, 24; `3e-4` +0.0034 %, 23; `5e-4` +0.0042 %, 22; `1e-3`
/// +0.0052 %, 18 (free midpoints: +0.0012 %, 162). Past a few `1e-4` the
/// count falls slowly while the lap moves towards linear controls'; `3e-4`
/// keeps a third of the 0.005 % accuracy target in hand.
pub const MIDPOINT_PENALTY: f64 = 3e-4;

impl fmt::Display for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Scheme {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "trapezoidal" | "trapezoid" => Ok(Scheme::Trapezoidal),
            "hermite-simpson" | "hs" => Ok(Scheme::HermiteSimpson),
            "hermite-simpson-linear" => Ok(Scheme::HermiteSimpsonLinear),
            "hermite-simpson-penalised" => Ok(Scheme::HermiteSimpsonPenalised),
            "constant-controls" => Ok(Scheme::ConstantControls),
            other => Err(format!(
                "unknown collocation scheme '{other}', expected one of: {}",
                Scheme::NAMES.join(", ")
            )),
        }
    }
}

/// A linear term: (offset of a variable block, coefficient).
pub(crate) type Term = (usize, f64);

/// One evaluation point of the model.
#[derive(Clone, Debug)]
pub(crate) struct Point {
    /// Arc length of the point \[m\].
    pub s: f64,
    /// Track data at the point.
    pub road: RoadPoint,
    /// State part of `z_p`: terms over state blocks.
    pub states: Vec<Term>,
    /// Control part of `z_p`: terms over control blocks.
    pub controls: Vec<Term>,
    /// Whether the path constraints are imposed here.
    pub path: bool,
}

/// One defect group: `n_x - 1` equality rows (one per non-time state).
#[derive(Clone, Debug)]
pub(crate) struct Defect {
    /// Linear terms over state blocks.
    pub states: Vec<Term>,
    /// Terms (point index, coefficient) on the points' state derivatives.
    pub points: Vec<(usize, f64)>,
}

/// A variable block of the layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BlockKind {
    /// States at a node.
    NodeStates,
    /// Controls at a node.
    NodeControls,
    /// States at an interval midpoint.
    MidStates,
    /// Controls at an interval midpoint.
    MidControls,
    /// States at the end of the lap, `s = L` (open end only).
    EndStates,
}

/// A variable block: `len` consecutive NLP variables.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Block {
    pub kind: BlockKind,
    /// Node or interval index.
    pub index: usize,
    pub offset: usize,
    /// Track data where the block's variables live (for node-dependent bounds).
    pub road: RoadPoint,
}

/// The tables of a scheme on a mesh.
#[derive(Clone, Debug)]
pub(crate) struct Tables {
    pub blocks: Vec<Block>,
    pub n_vars: usize,
    pub points: Vec<Point>,
    pub defects: Vec<Defect>,
    /// Per interval: the quadrature (point, weight \[m\]) of `int_{s_k}^{s_{k+1}} q ds`.
    pub quadrature: Vec<Vec<(usize, f64)>>,
    /// Per node: the point that represents the node in the output.
    pub node_point: Vec<usize>,
    /// Per interval: the defect groups that belong to it, and the path points.
    pub interval_rows: Vec<(Vec<usize>, Vec<usize>)>,
    /// Per interval: its midpoint (schemes with midpoints; empty otherwise).
    pub mid_point: Vec<usize>,
    /// Per interval of a scheme that penalises the midpoint controls'
    /// departure: the midpoint control block, the control blocks of the
    /// interval's two nodes, and the penalty's weight `w h` \[s\].
    pub departures: Vec<Departure>,
    /// The point at `s = L` (the end block's with an open end, node 0's
    /// otherwise; for constant controls the last interval's right point).
    pub end_point: usize,
    /// Offset of the end state block (open end only).
    pub end_block: Option<usize>,
}

/// A penalised departure of an interval's midpoint controls from the mean
/// of its nodes' controls.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Departure {
    /// Offset of the midpoint control block.
    pub mid: usize,
    /// Offsets of the control blocks of the interval's first and last node.
    pub nodes: [usize; 2],
    /// `w h` \[s\].
    pub weight: f64,
}

impl Tables {
    /// Builds the tables; `nx` counts the NLP state variables per block
    /// (states without `t`), `nu` the controls; `open_end` adds the end
    /// state block (see the module documentation).
    pub fn build(scheme: Scheme, mesh: &Mesh, nx: usize, nu: usize, open_end: bool) -> Self {
        let n = mesh.intervals();
        let mut blocks = Vec::new();
        let mut offset = 0;
        let mut push = |kind, index, len: usize, road: RoadPoint, blocks: &mut Vec<Block>| {
            blocks.push(Block {
                kind,
                index,
                offset,
                road,
            });
            offset += len;
            offset - len
        };
        let mut xs = Vec::with_capacity(n);
        let mut us = Vec::with_capacity(n);
        let mut xm = Vec::new();
        let mut um = Vec::new();
        let simpson = scheme.has_midpoints();
        for k in 0..n {
            let rn = *mesh.road_node(k);
            xs.push(push(BlockKind::NodeStates, k, nx, rn, &mut blocks));
            us.push(push(BlockKind::NodeControls, k, nu, rn, &mut blocks));
            if simpson {
                let rm = *mesh.road_mid(k);
                xm.push(push(BlockKind::MidStates, k, nx, rm, &mut blocks));
                if scheme.free_midpoint_controls() {
                    um.push(push(BlockKind::MidControls, k, nu, rm, &mut blocks));
                }
            }
        }
        let end_block =
            open_end.then(|| push(BlockKind::EndStates, n, nx, *mesh.road_node(0), &mut blocks));
        let n_vars = offset;
        // The state block at the end of interval `k`.
        let x_end = |k: usize| match end_block {
            Some(e) if k + 1 == n => e,
            _ => xs[mesh.next(k)],
        };

        let mut points = Vec::new();
        let mut node_point = Vec::with_capacity(n);
        let mut mid_point = Vec::new();
        for k in 0..n {
            node_point.push(points.len());
            points.push(Point {
                s: mesh.s(k),
                road: *mesh.road_node(k),
                states: vec![(xs[k], 1.0)],
                controls: vec![(us[k], 1.0)],
                path: true,
            });
            if simpson {
                let controls = if scheme.free_midpoint_controls() {
                    vec![(um[k], 1.0)]
                } else {
                    vec![(us[k], 0.5), (us[mesh.next(k)], 0.5)]
                };
                mid_point.push(points.len());
                points.push(Point {
                    s: mesh.s(k) + 0.5 * mesh.step(k),
                    road: *mesh.road_mid(k),
                    states: vec![(xm[k], 1.0)],
                    controls,
                    path: true,
                });
            }
        }

        let mut right_point = Vec::new();
        if scheme == Scheme::ConstantControls {
            for (k, &u_block) in us.iter().enumerate() {
                let j = mesh.next(k);
                right_point.push(points.len());
                let open_last = k + 1 == n && end_block.is_some();
                points.push(Point {
                    s: if open_last { mesh.length() } else { mesh.s(j) },
                    road: *mesh.road_node(j),
                    states: vec![(x_end(k), 1.0)],
                    controls: vec![(u_block, 1.0)],
                    path: false,
                });
            }
        }
        // The point at s = L: its own with an open end (the end states with
        // node 0's controls), else node 0's.
        let end_point = if scheme == Scheme::ConstantControls {
            right_point[n - 1]
        } else if let Some(e) = end_block {
            points.push(Point {
                s: mesh.length(),
                road: *mesh.road_node(0),
                states: vec![(e, 1.0)],
                controls: vec![(us[0], 1.0)],
                path: false,
            });
            points.len() - 1
        } else {
            node_point[0]
        };
        // The point at the end of interval `k`.
        let p_end = |k: usize| {
            if k + 1 == n {
                end_point
            } else {
                node_point[mesh.next(k)]
            }
        };

        let mut defects = Vec::new();
        let mut quadrature = Vec::with_capacity(n);
        let mut interval_rows = Vec::with_capacity(n);
        for k in 0..n {
            let xj = x_end(k);
            let h = mesh.step(k);
            let (p0, p1) = (node_point[k], p_end(k));
            let first = defects.len();
            match scheme {
                Scheme::Trapezoidal => {
                    defects.push(Defect {
                        states: vec![(xj, 1.0), (xs[k], -1.0)],
                        points: vec![(p0, -0.5 * h), (p1, -0.5 * h)],
                    });
                    quadrature.push(vec![(p0, 0.5 * h), (p1, 0.5 * h)]);
                    interval_rows.push(((first..defects.len()).collect(), vec![p0]));
                }
                Scheme::ConstantControls => {
                    let pr = right_point[k];
                    defects.push(Defect {
                        states: vec![(xj, 1.0), (xs[k], -1.0)],
                        points: vec![(p0, -0.5 * h), (pr, -0.5 * h)],
                    });
                    quadrature.push(vec![(p0, 0.5 * h), (pr, 0.5 * h)]);
                    interval_rows.push(((first..defects.len()).collect(), vec![p0]));
                }
                Scheme::HermiteSimpson
                | Scheme::HermiteSimpsonLinear
                | Scheme::HermiteSimpsonPenalised => {
                    let pm = mid_point[k];
                    // x_m = (x_k + x_{k+1})/2 + h/8 (f_k - f_{k+1})
                    defects.push(Defect {
                        states: vec![(xm[k], 1.0), (xs[k], -0.5), (xj, -0.5)],
                        points: vec![(p0, -h / 8.0), (p1, h / 8.0)],
                    });
                    // x_{k+1} = x_k + h/6 (f_k + 4 f_m + f_{k+1})
                    defects.push(Defect {
                        states: vec![(xj, 1.0), (xs[k], -1.0)],
                        points: vec![(p0, -h / 6.0), (pm, -4.0 * h / 6.0), (p1, -h / 6.0)],
                    });
                    quadrature.push(vec![(p0, h / 6.0), (pm, 4.0 * h / 6.0), (p1, h / 6.0)]);
                    interval_rows.push(((first..defects.len()).collect(), vec![p0, pm]));
                }
            }
        }
        let departures = if scheme == Scheme::HermiteSimpsonPenalised {
            (0..n)
                .map(|k| Departure {
                    mid: um[k],
                    nodes: [us[k], us[mesh.next(k)]],
                    weight: MIDPOINT_PENALTY * mesh.step(k),
                })
                .collect()
        } else {
            Vec::new()
        };
        Tables {
            blocks,
            n_vars,
            points,
            defects,
            quadrature,
            node_point,
            interval_rows,
            mid_point,
            departures,
            end_point,
            end_block,
        }
    }

    /// Objective weight `gamma_p` of every point (sum over intervals).
    pub fn point_weights(&self) -> Vec<f64> {
        let mut w = vec![0.0; self.points.len()];
        for q in &self.quadrature {
            for &(p, wt) in q {
                w[p] += wt;
            }
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mesh() -> Mesh {
        Mesh::uniform(10.0, 1.0, |_| RoadPoint {
            kappa: 0.0,
            w_left: 1.0,
            w_right: 1.0,
        })
        .unwrap()
    }

    #[test]
    fn quadrature_weights_sum_to_the_lap_length() {
        for scheme in [
            Scheme::Trapezoidal,
            Scheme::HermiteSimpson,
            Scheme::HermiteSimpsonPenalised,
            Scheme::ConstantControls,
        ] {
            let t = Tables::build(scheme, &mesh(), 3, 2, false);
            let total: f64 = t.point_weights().iter().sum();
            assert!((total - 10.0).abs() < 1e-12, "{scheme}");
        }
    }

    #[test]
    fn layout_sizes() {
        let t = Tables::build(Scheme::Trapezoidal, &mesh(), 3, 2, false);
        assert_eq!(t.n_vars, 10 * 5);
        assert_eq!(t.defects.len(), 10);
        let t = Tables::build(Scheme::HermiteSimpson, &mesh(), 3, 2, false);
        assert_eq!(t.n_vars, 10 * 10);
        assert_eq!(t.defects.len(), 20);
        assert_eq!(t.points.len(), 20);
    }

    #[test]
    fn an_open_end_adds_the_end_states_and_ends_the_last_interval_there() {
        for scheme in [
            Scheme::Trapezoidal,
            Scheme::HermiteSimpson,
            Scheme::HermiteSimpsonPenalised,
            Scheme::ConstantControls,
        ] {
            let closed = Tables::build(scheme, &mesh(), 3, 2, false);
            let t = Tables::build(scheme, &mesh(), 3, 2, true);
            let end = t.end_block.expect("an end block");
            assert_eq!(t.n_vars, closed.n_vars + 3, "{scheme}");
            assert_eq!(t.defects.len(), closed.defects.len(), "{scheme}");
            let total: f64 = t.point_weights().iter().sum();
            assert!((total - 10.0).abs() < 1e-12, "{scheme}");
            // Node 0's states appear in the first interval only, the end
            // block in the last one only.
            let uses = |off: usize| {
                t.defects
                    .iter()
                    .filter(|d| d.states.iter().any(|&(o, _)| o == off))
                    .count()
            };
            let per_interval = t.defects.len() / 10;
            assert_eq!(uses(end), per_interval, "{scheme}");
            assert_eq!(uses(0), per_interval, "{scheme}");
            assert_eq!(t.points[t.end_point].states, vec![(end, 1.0)], "{scheme}");
            assert_eq!(t.points[t.end_point].s, 10.0, "{scheme}");
        }
    }

    #[test]
    fn scheme_names_round_trip() {
        for name in Scheme::NAMES {
            assert_eq!(name.parse::<Scheme>().unwrap().name(), name);
        }
        assert!(
            "euler"
                .parse::<Scheme>()
                .unwrap_err()
                .contains("hermite-simpson")
        );
    }
}
