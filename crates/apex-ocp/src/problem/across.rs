//! A trapezoidal solution's multipliers for the same model's
//! Hermite-Simpson problem on the same mesh: the homotopy's cheap stages
//! solved on the trapezoid, the last on Hermite-Simpson
//! ([`Stage::scheme`](crate::Stage::scheme)).
//!
//! A multiplier of a row or bound imposed at a point is, to leading order
//! in the step, the point's quadrature weight times a density along `s`
//! (the continuous multiplier), so the Hermite-Simpson node takes the
//! trapezoid node's density at its own weight (`h/3` against `h`) and the
//! midpoint the mean of its two nodes' densities at its weight (`2h/3`).
//! The trapezoid's defect of interval `k`, `x_{k+1} - x_k - h/2 (f_k +
//! f_{k+1})`, has the form and scale of Simpson's, whose multiplier it
//! gives as it is. The Hermite rows' (`x_m - (x_k + x_{k+1})/2 - h/8 (f_k -
//! f_{k+1})`) follow from the stationarity in `x_m`: their multiplier is
//! `2h/3` times the midpoint's `lambda f_x - q_x - ...`, which the
//! trapezoid's stationarity in `x_k` gives at each node as `D_k =
//! (lambda_{k-1} - lambda_k) / w_k` (`w_k` the node's weight), so `mu_k =
//! h/3 (D_k + D_{k+1})`; on a uniform mesh `(lambda_{k-1} - lambda_{k+1}) / 3`.

use super::LapProblem;
use crate::error::OcpError;
use crate::scheme::{BlockKind, Scheme};
use apex_nlp::Multipliers;

impl LapProblem {
    /// Multipliers for this Hermite-Simpson problem from the solver's
    /// multipliers `m` of `trap`, the same model's trapezoidal problem on
    /// the same mesh (see the module documentation). An error unless the
    /// schemes are those two and the models have the same states,
    /// controls and path constraints.
    pub fn multipliers_from_trapezoid(
        &self,
        trap: &LapProblem,
        m: &Multipliers,
    ) -> Result<Multipliers, OcpError> {
        self.check_trapezoid_source(trap)?;
        let n = self.mesh.intervals();
        let nxv = self.d.nxv();
        let nu = self.d.nu;
        let nc = self.d.nc;
        let prev = |k: usize| if k == 0 { n - 1 } else { k - 1 };
        let open = self.tables.end_block.is_some();
        // The trapezoid's weight of node `k`'s point (`n`: the end's).
        let tw = |k: usize| {
            let p = if k == n {
                trap.tables.end_point
            } else {
                trap.tables.node_point[k]
            };
            trap.gamma[p]
        };
        let trap_defect = |k: usize, vi: usize| {
            m.lambda[trap.defect_row0[trap.tables.interval_rows[k].0[0]] + vi]
        };
        // `D_k` per state slot: the trapezoid's multipliers' change at node
        // `k`; with an open end, nodes 0 and `n` take their neighbours'.
        let density_change = |k: usize, vi: usize| {
            let k = match (open, k) {
                (true, 0) => 1.min(n - 1),
                (true, k) if k == n => n - 1,
                (_, k) => k % n,
            };
            (trap_defect(prev(k), vi) - trap_defect(k, vi)) / tw(k)
        };

        let mut lambda = vec![0.0; self.rows.len()];
        for k in 0..n {
            let groups = &self.tables.interval_rows[k].0;
            let (hermite, simpson) = (self.defect_row0[groups[0]], self.defect_row0[groups[1]]);
            let h = self.mesh.step(k);
            let end = if open && k + 1 == n {
                n
            } else {
                self.mesh.next(k)
            };
            for vi in 0..nxv {
                lambda[simpson + vi] = trap_defect(k, vi);
                lambda[hermite + vi] = h / 3.0 * (density_change(k, vi) + density_change(end, vi));
            }
            let trap_path = |node: usize, j: usize| {
                let p = trap.tables.node_point[node];
                m.lambda[trap.path_row0[p] + j] / trap.gamma[p]
            };
            let (node, mid) = (self.tables.node_point[k], self.tables.mid_point[k]);
            let next = self.mesh.next(k);
            for j in 0..nc {
                lambda[self.path_row0[node] + j] = self.gamma[node] * trap_path(k, j);
                lambda[self.path_row0[mid] + j] =
                    self.gamma[mid] * 0.5 * (trap_path(k, j) + trap_path(next, j));
            }
        }
        let periodic = |state| {
            trap.rows
                .iter()
                .position(|r| *r == super::RowKind::Periodic { state })
        };
        for (r, row) in self.rows.iter().enumerate() {
            if let super::RowKind::Periodic { state } = *row {
                lambda[r] = periodic(state).map_or(0.0, |t| m.lambda[t]);
            }
        }

        // The trapezoid's state and control blocks by node (`n`: the end).
        let mut trap_states = vec![usize::MAX; n + 1];
        let mut trap_controls = vec![usize::MAX; n];
        for b in &trap.tables.blocks {
            match b.kind {
                BlockKind::NodeStates => trap_states[b.index] = b.offset,
                BlockKind::EndStates => trap_states[n] = b.offset,
                BlockKind::NodeControls => trap_controls[b.index] = b.offset,
                BlockKind::MidStates | BlockKind::MidControls => {}
            }
        }
        let mut z_lower = vec![0.0; self.x0.len()];
        let mut z_upper = vec![0.0; self.x0.len()];
        for b in &self.tables.blocks {
            let k = b.index;
            let end = if open && k + 1 == n {
                n
            } else {
                self.mesh.next(k)
            };
            // (source offsets and their weights, this block's weight, length)
            let (sources, weight, len): (Vec<(usize, f64)>, f64, usize) = match b.kind {
                BlockKind::NodeStates => (
                    vec![(trap_states[k], tw(k))],
                    self.gamma[self.tables.node_point[k]],
                    nxv,
                ),
                BlockKind::NodeControls => (
                    vec![(trap_controls[k], tw(k))],
                    self.gamma[self.tables.node_point[k]],
                    nu,
                ),
                // Bounds at `s = L` (a terminal bound's multiplier is no
                // density): carried as they are.
                BlockKind::EndStates => (vec![(trap_states[n], 1.0)], 1.0, nxv),
                BlockKind::MidStates => (
                    vec![(trap_states[k], tw(k)), (trap_states[end], tw(end))],
                    self.gamma[self.tables.mid_point[k]],
                    nxv,
                ),
                BlockKind::MidControls => {
                    let next = self.mesh.next(k);
                    (
                        vec![(trap_controls[k], tw(k)), (trap_controls[next], tw(next))],
                        self.gamma[self.tables.mid_point[k]],
                        nu,
                    )
                }
            };
            let share = weight / sources.len() as f64;
            for i in 0..len {
                let (lo, up) = sources.iter().fold((0.0, 0.0), |(lo, up), &(off, w)| {
                    (lo + m.z_lower[off + i] / w, up + m.z_upper[off + i] / w)
                });
                z_lower[b.offset + i] = share * lo;
                z_upper[b.offset + i] = share * up;
            }
        }
        Ok(Multipliers {
            lambda,
            z_lower,
            z_upper,
        })
    }

    /// Whether `other`'s model has this one's states, controls and path
    /// constraints, with the same names and scales.
    pub fn has_variables_of(&self, other: &LapProblem) -> bool {
        let names = |p: &LapProblem| -> Vec<(&'static str, f64)> {
            let model = p.model.as_ref();
            model
                .states()
                .iter()
                .chain(model.controls())
                .map(|v| (v.name, v.scale))
                .chain(model.path_constraints().iter().map(|c| (c.name, c.scale)))
                .collect()
        };
        names(self) == names(other)
    }

    /// Whether `trap` can give this problem its multipliers
    /// ([`LapProblem::multipliers_from_trapezoid`]).
    fn check_trapezoid_source(&self, trap: &LapProblem) -> Result<(), OcpError> {
        if trap.scheme != Scheme::Trapezoidal || !self.scheme.has_midpoints() {
            return Err(OcpError::Model(format!(
                "a warm start across schemes goes from the trapezoid to Hermite-Simpson, \
                 not from {} to {}",
                trap.scheme, self.scheme
            )));
        }
        if !self.has_variables_of(trap)
            || self.mesh.nodes() != trap.mesh.nodes()
            || self.tables.end_block.is_some() != trap.tables.end_block.is_some()
        {
            return Err(OcpError::Model(format!(
                "the scheme changes from {} to {} between models or meshes that differ \
                 ('{}' to '{}'): change it between stages with the same variables",
                trap.scheme,
                self.scheme,
                trap.model.name(),
                self.model.name()
            )));
        }
        Ok(())
    }
}
