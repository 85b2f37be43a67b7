//! Synthetic tracks from straights, constant-radius arcs and clothoids,
//! closed exactly by a small Newton solve.
//!
//! A track is a cyclic list of segments. Curvature is 0 on a straight,
//! `+-1/R` on an arc (sign of its angle: positive turns left), and linear on
//! a clothoid, which ramps from the curvature at the end of the previous
//! segment to the curvature at the start of the next one. Curvature must be
//! continuous (the curvature-profile format is piecewise linear and
//! continuous), so two segments of different curvature must be joined by a
//! clothoid. The result is an exact curvature profile with a node at every
//! segment start.
//!
//! A hand-made list of segments never closes exactly. Exactly three of its
//! parameters (a straight or clothoid `length`, an arc `angle` or `radius`)
//! are named in `[closure] adjust`; Newton's method (central-difference
//! Jacobian, backtracking on the residual, parameters kept feasible) then
//! moves them until the end pose equals the start pose: position to
//! `1e-9` m and heading to `1e-12` rad of a whole turn. The parameters must
//! move the end point in independent directions (two parallel straights and
//! an arc, say, for an oval: a straight on each side of the loop plus one
//! angle). See `tracks/README.md` for the TOML format and
//! [`toml_spec`] for its parser.

pub mod toml_spec;

pub use toml_spec::read_synthetic_str;

use crate::error::TrackError;
use crate::profile::{Pose, ProfileNode};
use crate::quadrature::{displacement, heading};
use crate::track::{SourceFormat, Track};
use std::f64::consts::PI;

/// The shape of one segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// Straight of `length` \[m\].
    Straight {
        /// Length \[m\], > 0.
        length: f64,
    },
    /// Constant-radius arc.
    Arc {
        /// Radius \[m\], > 0.
        radius: f64,
        /// Signed turning angle \[rad\]: positive turns left.
        angle: f64,
    },
    /// Linear curvature transition between its neighbours.
    Clothoid {
        /// Length \[m\], > 0.
        length: f64,
    },
}

/// One segment of a synthetic track.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    /// Optional label, used by the closure.
    pub id: Option<String>,
    /// Geometry.
    pub shape: Shape,
    /// Left width at the end of the segment \[m\]; `None` keeps the width at
    /// its start. Widths vary linearly along a segment.
    pub w_left_end: Option<f64>,
    /// Right width at the end of the segment \[m\]; `None` keeps it.
    pub w_right_end: Option<f64>,
    /// Line of the segment in its TOML file (0 if built in code).
    pub line: usize,
}

/// A parameter that the closure may adjust.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Param {
    /// Length of a straight or clothoid.
    Length,
    /// Angle of an arc.
    Angle,
    /// Radius of an arc.
    Radius,
}

/// One adjusted parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Adjust {
    /// Index of the segment.
    pub segment: usize,
    /// Which of its parameters.
    pub param: Param,
}

/// A synthetic track description.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackSpec {
    /// Track name.
    pub name: String,
    /// Left width at `s = 0` \[m\].
    pub w_left: f64,
    /// Right width at `s = 0` \[m\].
    pub w_right: f64,
    /// Pose at `s = 0`.
    pub start: Pose,
    /// Segments in driving order.
    pub segments: Vec<Segment>,
    /// The three parameters solved for closure (empty: the segments must
    /// close as given).
    pub closure: Vec<Adjust>,
}

/// Closure tolerance on the end position \[m\].
pub const CLOSURE_TOL_POSITION: f64 = 1e-9;
/// Closure tolerance on the end heading \[rad\].
pub const CLOSURE_TOL_HEADING: f64 = 1e-12;
/// A track without `[closure]` must close to this \[m\] / \[rad\] as given.
const UNADJUSTED_TOL: f64 = 1e-6;

/// Curvature pieces of a resolved segment list: (length, kappa start, kappa end).
type Pieces = Vec<(f64, f64, f64)>;

impl TrackSpec {
    fn segment_label(&self, i: usize) -> String {
        match &self.segments[i].id {
            Some(id) => format!("segment {} (`{id}`)", i + 1),
            None => format!("segment {}", i + 1),
        }
    }

    fn spec_err(&self, file: &str, i: usize, message: String) -> TrackError {
        TrackError::Spec {
            file: file.to_string(),
            line: self.segments[i].line.max(1),
            message: format!("{}: {message}", self.segment_label(i)),
        }
    }

    /// Current values of the adjusted parameters.
    fn params(&self) -> Vec<f64> {
        self.closure
            .iter()
            .map(|a| match (self.segments[a.segment].shape, a.param) {
                (Shape::Straight { length } | Shape::Clothoid { length }, _) => length,
                (Shape::Arc { angle, .. }, Param::Angle) => angle,
                (Shape::Arc { radius, .. }, _) => radius,
            })
            .collect()
    }

    fn with_params(&self, p: &[f64]) -> Vec<Shape> {
        let mut shapes: Vec<Shape> = self.segments.iter().map(|s| s.shape).collect();
        for (a, v) in self.closure.iter().zip(p) {
            let sh = &mut shapes[a.segment];
            match (sh, a.param) {
                (Shape::Straight { length } | Shape::Clothoid { length }, _) => *length = *v,
                (Shape::Arc { angle, .. }, Param::Angle) => *angle = *v,
                (Shape::Arc { radius, .. }, _) => *radius = *v,
            }
        }
        shapes
    }

    /// Curvature pieces, checking continuity.
    fn pieces(&self, shapes: &[Shape], file: &str) -> Result<Pieces, TrackError> {
        let n = shapes.len();
        let fixed = |sh: &Shape| match *sh {
            Shape::Straight { .. } => Some(0.0),
            Shape::Arc { radius, angle } => Some(angle.signum() / radius),
            Shape::Clothoid { .. } => None,
        };
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let prev = &shapes[(i + n - 1) % n];
            let next = &shapes[(i + 1) % n];
            match shapes[i] {
                Shape::Clothoid { length } => {
                    let (Some(k0), Some(k1)) = (fixed(prev), fixed(next)) else {
                        return Err(self.spec_err(
                            file,
                            i,
                            "a clothoid must sit between two straights or arcs".into(),
                        ));
                    };
                    out.push((length, k0, k1));
                }
                Shape::Straight { length } => out.push((length, 0.0, 0.0)),
                Shape::Arc { radius, angle } => {
                    let k = angle.signum() / radius;
                    out.push((radius * angle.abs(), k, k));
                }
            }
        }
        for i in 0..n {
            let (_, _, k_end) = out[i];
            let (_, k_start, _) = out[(i + 1) % n];
            if (k_end - k_start).abs() > 1e-12 * (1.0 + k_end.abs()) {
                return Err(self.spec_err(
                    file,
                    (i + 1) % n,
                    format!(
                        "curvature jumps from {k_end:.6} to {k_start:.6} 1/m at its start: \
                         join segments of different curvature with a clothoid"
                    ),
                ));
            }
        }
        Ok(out)
    }

    /// End pose minus start pose (heading relative to the nearest whole
    /// turn `2 pi k`) and the total length.
    fn residual(&self, pieces: &Pieces, turns: f64) -> ([f64; 3], f64) {
        let (mut x, mut y, mut th) = (self.start.x, self.start.y, self.start.heading);
        let mut total = 0.0;
        for &(len, k0, k1) in pieces {
            let dk = (k1 - k0) / len;
            let (dx, dy) = displacement(th, k0, dk, len);
            x += dx;
            y += dy;
            th = heading(th, k0, dk, len);
            total += len;
        }
        (
            [
                x - self.start.x,
                y - self.start.y,
                th - self.start.heading - 2.0 * PI * turns,
            ],
            total,
        )
    }

    fn feasible(&self, p: &[f64]) -> bool {
        self.closure.iter().zip(p).all(|(a, &v)| {
            v.is_finite()
                && match (self.segments[a.segment].shape, a.param) {
                    (Shape::Arc { angle, .. }, Param::Angle) => v * angle > 0.0,
                    _ => v > 0.0,
                }
        })
    }

    /// Validates, closes and integrates the track; `file` labels errors.
    pub fn build(&self, file: &str) -> Result<Track, TrackError> {
        self.validate(file)?;
        let mut p = self.params();
        let base = self.pieces(&self.with_params(&p), file)?;
        let (r0, _) = self.residual(&base, 0.0);
        let turns = (r0[2] / (2.0 * PI)).round();
        if turns.abs() > 1.0 {
            return Err(TrackError::Closure {
                file: file.to_string(),
                message: format!(
                    "the segments turn by {:.1} deg in total; a track turns by +-360 deg (or 0 for a figure-of-eight)",
                    r0[2].to_degrees()
                ),
            });
        }
        let mut notes = Vec::new();
        if self.closure.is_empty() {
            let (r, _) = self.residual(&base, turns);
            if r[0].hypot(r[1]) > UNADJUSTED_TOL || r[2].abs() > UNADJUSTED_TOL {
                return Err(TrackError::Closure {
                    file: file.to_string(),
                    message: format!(
                        "the segments end ({:.4} m, {:.4} m) from the start with a heading error of {:.3e} rad, \
                         and no [closure] adjust = [three parameters] is given",
                        r[0], r[1], r[2]
                    ),
                });
            }
        } else {
            p = self.solve_closure(file, p, turns)?;
            for (a, (v0, v)) in self.closure.iter().zip(self.params().iter().zip(&p)) {
                let (name, unit, f) = match a.param {
                    Param::Length => ("length", "m", 1.0),
                    Param::Radius => ("radius", "m", 1.0),
                    Param::Angle => ("angle", "deg", 180.0 / PI),
                };
                notes.push(format!(
                    "closure: {} {name} {:.6} -> {:.6} {unit}",
                    self.segment_label(a.segment),
                    v0 * f,
                    v * f
                ));
            }
        }
        let pieces = self.pieces(&self.with_params(&p), file)?;
        // Nodes at segment starts; widths linear along segments.
        let mut nodes = Vec::with_capacity(pieces.len());
        let (mut s, mut wl, mut wr) = (0.0, self.w_left, self.w_right);
        for (seg, &(len, k0, _)) in self.segments.iter().zip(&pieces) {
            nodes.push(ProfileNode {
                s,
                kappa: k0,
                w_left: wl,
                w_right: wr,
            });
            s += len;
            wl = seg.w_left_end.unwrap_or(wl);
            wr = seg.w_right_end.unwrap_or(wr);
        }
        let last = self.segments.len() - 1;
        if (wl - self.w_left).abs() > 1e-12 || (wr - self.w_right).abs() > 1e-12 {
            return Err(self.spec_err(
                file,
                last,
                format!(
                    "the widths at the end of the lap ({wl} m, {wr} m) must equal the track's \
                     widths at s = 0 ({} m, {} m)",
                    self.w_left, self.w_right
                ),
            ));
        }
        let mut track = Track::from_profile_checked(
            self.name.clone(),
            SourceFormat::SyntheticToml,
            file,
            nodes,
            s,
            self.start,
        )?;
        track.set_source_points(self.segments.len());
        for n in notes {
            track.push_note(n);
        }
        track.push_note(format!(
            "{} segments; integrated closure gap {:.3e} m",
            self.segments.len(),
            track.closure_gap()
        ));
        Ok(track)
    }

    fn validate(&self, file: &str) -> Result<(), TrackError> {
        let top = |message: String| TrackError::Spec {
            file: file.to_string(),
            line: 1,
            message,
        };
        if self.segments.len() < 2 {
            return Err(top("a track needs at least two [[segment]]s".into()));
        }
        for (name, w) in [("w_left_m", self.w_left), ("w_right_m", self.w_right)] {
            if !(w.is_finite() && w > 0.0) {
                return Err(top(format!("{name} = {w} must be positive")));
            }
        }
        for (i, seg) in self.segments.iter().enumerate() {
            let bad = |what: &str, v: f64| {
                self.spec_err(file, i, format!("{what} = {v} must be positive and finite"))
            };
            match seg.shape {
                Shape::Straight { length } | Shape::Clothoid { length } => {
                    if !(length.is_finite() && length > 0.0) {
                        return Err(bad("length", length));
                    }
                }
                Shape::Arc { radius, angle } => {
                    if !(radius.is_finite() && radius > 0.0) {
                        return Err(bad("arc_radius", radius));
                    }
                    if !(angle.is_finite() && angle != 0.0) {
                        return Err(self.spec_err(
                            file,
                            i,
                            format!("arc angle {angle} must be non-zero and finite"),
                        ));
                    }
                }
            }
            for (name, w) in [("w_left_m", seg.w_left_end), ("w_right_m", seg.w_right_end)] {
                if let Some(w) = w
                    && !(w.is_finite() && w > 0.0)
                {
                    return Err(bad(name, w));
                }
            }
        }
        if !self.closure.is_empty() && self.closure.len() != 3 {
            return Err(top(format!(
                "[closure] adjust names {} parameters; exactly 3 are needed (end x, end y, end heading)",
                self.closure.len()
            )));
        }
        for (k, a) in self.closure.iter().enumerate() {
            if a.segment >= self.segments.len() {
                return Err(top(format!(
                    "[closure] refers to segment {} of {}",
                    a.segment + 1,
                    self.segments.len()
                )));
            }
            if self.closure[..k].contains(a) {
                return Err(top(format!(
                    "[closure] names the same parameter of {} twice",
                    self.segment_label(a.segment)
                )));
            }
            let ok = matches!(
                (self.segments[a.segment].shape, a.param),
                (
                    Shape::Straight { .. } | Shape::Clothoid { .. },
                    Param::Length
                ) | (Shape::Arc { .. }, Param::Angle | Param::Radius)
            );
            if !ok {
                return Err(self.spec_err(
                    file,
                    a.segment,
                    "only a straight's or clothoid's `length` and an arc's `angle` or `radius` can be adjusted".into(),
                ));
            }
        }
        Ok(())
    }

    fn solve_closure(
        &self,
        file: &str,
        mut p: Vec<f64>,
        turns: f64,
    ) -> Result<Vec<f64>, TrackError> {
        let fail = |message: String| TrackError::Closure {
            file: file.to_string(),
            message,
        };
        let eval = |q: &[f64]| -> Result<([f64; 3], f64), TrackError> {
            let pieces = self.pieces(&self.with_params(q), file)?;
            Ok(self.residual(&pieces, turns))
        };
        let (mut r, total) = eval(&p)?;
        let scale = total / (2.0 * PI);
        let merit = |r: &[f64; 3]| r[0] * r[0] + r[1] * r[1] + (scale * r[2]).powi(2);
        for _ in 0..60 {
            if r[0].hypot(r[1]) < CLOSURE_TOL_POSITION && r[2].abs() < CLOSURE_TOL_HEADING {
                return Ok(p);
            }
            let mut jac = [[0.0; 3]; 3];
            for j in 0..3 {
                let h = 1e-6 * p[j].abs().max(1e-3);
                let mut up = p.clone();
                let mut dn = p.clone();
                up[j] += h;
                dn[j] -= h;
                let (ru, _) = eval(&up)?;
                let (rd, _) = eval(&dn)?;
                for i in 0..3 {
                    jac[i][j] = (ru[i] - rd[i]) / (2.0 * h);
                }
            }
            let step = solve3(jac, [-r[0], -r[1], -r[2]]).ok_or_else(|| {
                fail(
                    "the adjusted parameters cannot move the end point and heading independently \
                     (singular Jacobian): pick parameters on differently oriented parts of the loop"
                        .into(),
                )
            })?;
            let m0 = merit(&r);
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..40 {
                let q: Vec<f64> = p.iter().zip(&step).map(|(a, b)| a + alpha * b).collect();
                if self.feasible(&q) {
                    let (rq, _) = eval(&q)?;
                    if merit(&rq) < m0 {
                        p = q;
                        r = rq;
                        accepted = true;
                        break;
                    }
                }
                alpha *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        if r[0].hypot(r[1]) < 1e3 * CLOSURE_TOL_POSITION && r[2].abs() < 1e3 * CLOSURE_TOL_HEADING {
            return Ok(p);
        }
        Err(fail(format!(
            "Newton stopped {:.4} m from the start with a heading error of {:.3e} rad; \
             start from a design closer to closing, or adjust other parameters",
            r[0].hypot(r[1]),
            r[2]
        )))
    }
}

/// Solves a 3x3 system by Gaussian elimination with partial pivoting.
#[allow(clippy::needless_range_loop)]
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    let scale = a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    if scale == 0.0 {
        return None;
    }
    for c in 0..3 {
        let piv = (c..3).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[piv][c].abs() < 1e-10 * scale {
            return None;
        }
        a.swap(c, piv);
        b.swap(c, piv);
        for r in c + 1..3 {
            let f = a[r][c] / a[c][c];
            for k in c..3 {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..3).rev() {
        let mut v = b[r];
        for k in r + 1..3 {
            v -= a[r][k] * x[k];
        }
        x[r] = v / a[r][r];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve3_solves() {
        let a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        let x = solve3(a, [5.0, 3.0, 6.0]).unwrap();
        for (row, b) in a.iter().zip([5.0, 3.0, 6.0]) {
            let v: f64 = row.iter().zip(&x).map(|(p, q)| p * q).sum();
            assert!((v - b).abs() < 1e-12);
        }
        assert!(
            solve3(
                [[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]],
                [1.0; 3]
            )
            .is_none()
        );
    }
}
