//! A lap's multipliers for a stint: the problem of the same lap repeated
//! on the mesh laid end to end (`laps` times the lap's intervals), which
//! starts from the lap's solution ([`Samples::laid_end_to_end`]).
//!
//! Every table of a scheme is built interval by interval with the same
//! number of defect groups, path points and variable blocks in each, so
//! interval `k + j N` of the stint has the rows and blocks of the lap's
//! interval `k`, shifted by `j` times the lap's counts. The blocks and
//! rows of the end of the lap (an open end's state block and periodicity
//! rows) are the stint's end's.
//!
//! [`Samples::laid_end_to_end`]: crate::Samples::laid_end_to_end

use super::{LapProblem, NamedMultipliers};
use apex_nlp::Multipliers;

impl LapProblem {
    /// The multipliers `m` of this lap's solution keyed for the problem of
    /// `laps` of it laid end to end (see the module documentation): each
    /// interval's rows and bounds take those of the lap's interval it
    /// repeats. A variable the lap fixes (an initial condition, at node 0)
    /// is free at the later lap lines, where it gets none.
    pub fn named_multipliers_repeated(&self, m: &Multipliers, laps: usize) -> NamedMultipliers {
        let lap = self.named_multipliers(m);
        let groups = self.tables.defects.len();
        // Path rows sit at node and midpoint points, numbered interval by
        // interval before any other point.
        let points = self.tables.node_point.len() + self.tables.mid_point.len();
        let end_block = self.tables.end_block.map(|_| self.tables.blocks.len() - 1);
        let blocks = self.tables.blocks.len() - usize::from(end_block.is_some());
        let mut rows = Vec::with_capacity(lap.rows.len() * laps);
        for &((path, index, name), value) in &lap.rows {
            if !path && index == usize::MAX {
                rows.push(((path, index, name), value));
                continue;
            }
            let period = if path { points } else { groups };
            rows.extend((0..laps).map(|j| ((path, index + j * period, name), value)));
        }
        let mut bounds = Vec::with_capacity(lap.bounds.len() * laps);
        for (var, &((block, name), value)) in lap.bounds.iter().enumerate() {
            if Some(block) == end_block {
                bounds.push(((laps * blocks, name), value));
                continue;
            }
            let fixed = self.x_lower[var] == self.x_upper[var];
            let copies = if fixed { 1 } else { laps };
            bounds.extend((0..copies).map(|j| ((block + j * blocks, name), value)));
        }
        NamedMultipliers { rows, bounds }
    }
}

#[cfg(test)]
mod tests {
    use crate::{LapProblem, Mesh, Scheme};
    use apex_model::{Car, RoadPoint, SingleTrack, VehicleModel};
    use apex_nlp::{Multipliers, Nlp};
    use std::sync::Arc;

    fn road(s: f64) -> RoadPoint {
        RoadPoint {
            kappa: 0.01 * (s / 20.0).sin(),
            w_left: 5.0,
            w_right: 5.0,
        }
    }

    fn problem(model: &Arc<dyn VehicleModel>, laps: usize, scheme: Scheme) -> LapProblem {
        let lap = 200.0;
        let mesh = Mesh::uniform(laps as f64 * lap, 10.0, road).unwrap();
        LapProblem::new(model.clone(), mesh, scheme, &|s, road, z| {
            model.guess(
                &apex_model::Kinematics {
                    u: 20.0,
                    t: s / 20.0,
                    ..Default::default()
                },
                road,
                z,
            )
        })
        .unwrap()
    }

    /// Distinct multipliers for every row and variable: `sign (index + 1)`.
    fn numbered(p: &LapProblem) -> Multipliers {
        let d = p.dims();
        let v = |i: usize| (i + 1) as f64;
        Multipliers {
            lambda: (0..d.m).map(v).collect(),
            z_lower: (0..d.n).map(v).collect(),
            z_upper: (0..d.n).map(|i| -v(i)).collect(),
        }
    }

    #[test]
    fn a_stint_takes_the_multipliers_of_the_interval_it_repeats() {
        let car = Car::default();
        let model: Arc<dyn VehicleModel> = Arc::new(SingleTrack::new(&car).unwrap());
        for scheme in [
            Scheme::Trapezoidal,
            Scheme::HermiteSimpsonPenalised,
            Scheme::ConstantControls,
        ] {
            let lap = problem(&model, 1, scheme);
            let stint = problem(&model, 3, scheme);
            let m = numbered(&lap);
            let tiled = stint.warm_multipliers(&lap.named_multipliers_repeated(&m, 3));
            // Lap k's rows and variables repeat with the lap's counts.
            let (n, rows) = (lap.dims().n, lap.dims().m);
            assert_eq!(stint.dims().n, 3 * n);
            assert_eq!(stint.dims().m, 3 * rows);
            for j in 0..3 {
                assert_eq!(
                    tiled.lambda[j * rows..(j + 1) * rows],
                    m.lambda[..],
                    "{scheme}"
                );
                let z = &tiled.z_lower[j * n..(j + 1) * n];
                for (i, (&a, &b)) in z.iter().zip(&m.z_lower).enumerate() {
                    // The lap's fixed variables (none in this model) aside.
                    assert!(a == b || lap.x_lower[i] == lap.x_upper[i], "{scheme} {i}");
                }
            }
        }
    }
}
