//! The exact curvature-profile geometry (spec section 1, format 2).
//!
//! Curvature and widths are linear in `s` between nodes and periodic; the
//! heading is their exact integral (quadratic on each interval), and the
//! position the integral of `(cos, sin)` of the heading, evaluated to machine
//! precision by [`crate::quadrature::displacement`]. Node headings and
//! positions are integrated once at construction; `at(s)` integrates only
//! from the node before `s`.
//!
//! The loop need not close in `x, y` (a profile that was rounded when it
//! was written, or that came from another tool); the gap is reported by
//! [`ProfileGeometry::closure_gap`], not corrected.

use crate::point::TrackPoint;
use crate::quadrature::{displacement, heading};

/// Nodes of a periodic piecewise-linear curvature profile.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileNode {
    /// Arc length \[m\], `0 <= s < L`.
    pub s: f64,
    /// Signed curvature [1/m], positive for a left turn.
    pub kappa: f64,
    /// Distance to the left border \[m\].
    pub w_left: f64,
    /// Distance to the right border \[m\].
    pub w_right: f64,
}

/// Initial pose of a profile: where `s = 0` lies and where it points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// x \[m\] (east).
    pub x: f64,
    /// y \[m\] (north).
    pub y: f64,
    /// Heading \[rad\], counter-clockwise from the x axis.
    pub heading: f64,
}

impl Pose {
    /// The origin, heading along +x.
    pub const ORIGIN: Pose = Pose {
        x: 0.0,
        y: 0.0,
        heading: 0.0,
    };
}

/// Piecewise-linear curvature profile with integrated poses at the nodes.
#[derive(Clone, Debug)]
pub(crate) struct ProfileGeometry {
    nodes: Vec<ProfileNode>,
    length: f64,
    /// Heading at each node, and at `s = L` (index `n`) \[rad\].
    theta: Vec<f64>,
    /// Position at each node and at `s = L` \[m\].
    x: Vec<f64>,
    y: Vec<f64>,
}

impl ProfileGeometry {
    /// Integrates the profile. The caller has validated the nodes (`s`
    /// strictly increasing from 0, below `length`, finite values).
    pub(crate) fn new(nodes: Vec<ProfileNode>, length: f64, start: Pose) -> Self {
        let n = nodes.len();
        assert!(n >= 1 && nodes[0].s == 0.0 && nodes[n - 1].s < length);
        let mut theta = Vec::with_capacity(n + 1);
        let mut x = Vec::with_capacity(n + 1);
        let mut y = Vec::with_capacity(n + 1);
        theta.push(start.heading);
        x.push(start.x);
        y.push(start.y);
        for i in 0..n {
            let (k0, k1, len) = interval(&nodes, length, i);
            let dk = (k1 - k0) / len;
            let (dx, dy) = displacement(theta[i], k0, dk, len);
            theta.push(heading(theta[i], k0, dk, len));
            x.push(x[i] + dx);
            y.push(y[i] + dy);
        }
        Self {
            nodes,
            length,
            theta,
            x,
            y,
        }
    }

    pub(crate) fn length(&self) -> f64 {
        self.length
    }

    pub(crate) fn nodes(&self) -> &[ProfileNode] {
        &self.nodes
    }

    /// `heading(L) - heading(0)` \[rad\], exactly the trapezoid sum of kappa.
    pub(crate) fn total_heading_change(&self) -> f64 {
        self.theta[self.nodes.len()] - self.theta[0]
    }

    /// Distance between the integrated end point and the start \[m\].
    pub(crate) fn closure_gap(&self) -> f64 {
        let n = self.nodes.len();
        (self.x[n] - self.x[0]).hypot(self.y[n] - self.y[0])
    }

    /// The point at `s` in `[0, L)` (already wrapped by the caller).
    pub(crate) fn at(&self, s: f64) -> TrackPoint {
        let i = match self.nodes.partition_point(|nd| nd.s <= s) {
            0 => 0,
            k => k - 1,
        };
        let a = &self.nodes[i];
        let b = &self.nodes[(i + 1) % self.nodes.len()];
        let (k0, k1, len) = interval(&self.nodes, self.length, i);
        let d = s - a.s;
        let r = d / len;
        let dk = (k1 - k0) / len;
        let (dx, dy) = displacement(self.theta[i], k0, dk, d);
        TrackPoint {
            s,
            x: self.x[i] + dx,
            y: self.y[i] + dy,
            heading: heading(self.theta[i], k0, dk, d),
            kappa: k0 + (k1 - k0) * r,
            w_left: a.w_left + (b.w_left - a.w_left) * r,
            w_right: a.w_right + (b.w_right - a.w_right) * r,
        }
    }
}

/// `(kappa at start, kappa at end, length)` of interval `i` (the last one
/// wraps to the first node at `s = L`).
/// `int |kappa| ds` over the lap, bounded from above by the larger
/// end-curvature of each interval \[rad\]: what the heading integration
/// costs (its pieces turn at most a fixed angle each).
pub(crate) fn absolute_turning(nodes: &[ProfileNode], length: f64) -> f64 {
    (0..nodes.len())
        .map(|i| {
            let (k0, k1, len) = interval(nodes, length, i);
            k0.abs().max(k1.abs()) * len
        })
        .sum()
}

fn interval(nodes: &[ProfileNode], length: f64, i: usize) -> (f64, f64, f64) {
    let n = nodes.len();
    let a = &nodes[i];
    let (b, s_end) = if i + 1 < n {
        (&nodes[i + 1], nodes[i + 1].s)
    } else {
        (&nodes[0], length)
    };
    (a.kappa, b.kappa, s_end - a.s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn node(s: f64, kappa: f64) -> ProfileNode {
        ProfileNode {
            s,
            kappa,
            w_left: 5.0,
            w_right: 4.0,
        }
    }

    #[test]
    fn single_node_circle_closes() {
        let r = 50.0;
        let g = ProfileGeometry::new(vec![node(0.0, -1.0 / r)], 2.0 * PI * r, Pose::ORIGIN);
        assert!(g.closure_gap() < 1e-10);
        assert!((g.total_heading_change() + 2.0 * PI).abs() < 1e-12);
        let p = g.at(PI * r / 2.0);
        // Clockwise quarter turn from the origin heading +x: (r, -r).
        assert!((p.x - r).abs() < 1e-10 && (p.y + r).abs() < 1e-10);
        assert!((p.heading + PI / 2.0).abs() < 1e-12);
    }

    #[test]
    fn interpolates_linearly_between_nodes() {
        let nodes = vec![node(0.0, 0.0), node(10.0, 0.02), node(30.0, -0.01)];
        let g = ProfileGeometry::new(nodes, 40.0, Pose::ORIGIN);
        assert_eq!(g.at(5.0).kappa, 0.01);
        assert!((g.at(20.0).kappa - 0.005).abs() < 1e-15);
        // Last interval wraps to the first node.
        assert!((g.at(35.0).kappa + 0.005).abs() < 1e-15);
        // Heading is the integral of kappa.
        let h = g.at(30.0).heading;
        assert!((h - (0.1 + 0.1)).abs() < 1e-14, "{h}");
    }
}
