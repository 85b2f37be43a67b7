//! The s-grid of a closed lap.
//!
//! A mesh has `N` intervals between nodes `s_0 = 0 < s_1 < ... < s_{N-1} < L`;
//! the lap is periodic, so the interval after node `N-1` ends at `s = L`,
//! which is node 0 again. The track enters only through [`RoadPoint`]s at the
//! nodes and at the interval midpoints (schemes such as Hermite-Simpson
//! evaluate the model there).

use crate::error::OcpError;
use apex_model::RoadPoint;

/// Nodes, interval lengths and track data of a periodic s-grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    length: f64,
    s: Vec<f64>,
    road_nodes: Vec<RoadPoint>,
    road_mids: Vec<RoadPoint>,
    frames: Vec<Frame>,
    frames_mid: Vec<Frame>,
}

/// Position and heading of the reference line at a node (for output only).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Frame {
    /// East coordinate \[m\].
    pub x: f64,
    /// North coordinate \[m\].
    pub y: f64,
    /// Heading of the tangent, counter-clockwise from east \[rad\].
    pub heading: f64,
}

impl Mesh {
    /// A mesh on nodes `s` (strictly increasing from 0, last `< length`),
    /// with the track sampled by `road(s)` at nodes and midpoints.
    pub fn from_nodes(
        length: f64,
        s: Vec<f64>,
        road: impl Fn(f64) -> RoadPoint,
    ) -> Result<Self, OcpError> {
        if !(length.is_finite() && length > 0.0) {
            return Err(OcpError::Mesh(format!(
                "lap length {length} is not positive"
            )));
        }
        if s.len() < 4 {
            return Err(OcpError::Mesh(format!(
                "a lap needs at least 4 mesh intervals, got {}",
                s.len()
            )));
        }
        if s[0] != 0.0 {
            return Err(OcpError::Mesh(format!(
                "the first node is at s = {}, not 0",
                s[0]
            )));
        }
        for (k, w) in s.windows(2).enumerate() {
            if w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) {
                return Err(OcpError::Mesh(format!(
                    "node {} at s = {} does not follow node {k} at s = {}",
                    k + 1,
                    w[1],
                    w[0]
                )));
            }
        }
        let last = s[s.len() - 1];
        if last.partial_cmp(&length) != Some(std::cmp::Ordering::Less) {
            return Err(OcpError::Mesh(format!(
                "the last node s = {last} is not before the lap length {length}"
            )));
        }
        let road_nodes: Vec<RoadPoint> = s.iter().map(|&si| road(si)).collect();
        let road_mids = (0..s.len())
            .map(|k| road(s[k] + 0.5 * Self::step_of(&s, length, k)))
            .collect();
        for (k, r) in road_nodes.iter().enumerate() {
            if !(r.kappa.is_finite() && r.w_left.is_finite() && r.w_right.is_finite()) {
                return Err(OcpError::Mesh(format!(
                    "track data at node {k} (s = {}) is not finite",
                    s[k]
                )));
            }
        }
        let frames = vec![Frame::default(); s.len()];
        let frames_mid = frames.clone();
        Ok(Self {
            length,
            s,
            road_nodes,
            road_mids,
            frames,
            frames_mid,
        })
    }

    /// The uniform mesh of step about `ds` on a track: `round(L / ds)` equal
    /// intervals, track data and reference-line frames from the track.
    pub fn from_track(track: &apex_track::Track, ds: f64) -> Result<Self, OcpError> {
        let road = |s: f64| {
            let p = track.at(s);
            RoadPoint {
                kappa: p.kappa,
                w_left: p.w_left,
                w_right: p.w_right,
            }
        };
        let mesh = Self::uniform(track.length(), ds, road)?;
        Ok(mesh.with_frames(|s| {
            let p = track.at(s);
            Frame {
                x: p.x,
                y: p.y,
                heading: p.heading,
            }
        }))
    }

    /// Attaches the reference line's position and heading at every node
    /// and interval midpoint, so that outputs can place the car on the map.
    pub fn with_frames(mut self, frame: impl Fn(f64) -> Frame) -> Self {
        self.frames = self.s.iter().map(|&s| frame(s)).collect();
        self.frames_mid = (0..self.s.len())
            .map(|k| frame(self.s[k] + 0.5 * self.step(k)))
            .collect();
        self
    }

    /// Reference-line frame at node `k` (zero unless [`Mesh::with_frames`] was used).
    pub fn frame(&self, k: usize) -> &Frame {
        &self.frames[k]
    }

    /// Reference-line frame at the midpoint of interval `k` (zero unless
    /// [`Mesh::with_frames`] was used).
    pub fn frame_mid(&self, k: usize) -> &Frame {
        &self.frames_mid[k]
    }

    /// A uniform mesh of `round(length / ds)` equal intervals.
    pub fn uniform(
        length: f64,
        ds: f64,
        road: impl Fn(f64) -> RoadPoint,
    ) -> Result<Self, OcpError> {
        if !(ds.is_finite() && ds > 0.0) {
            return Err(OcpError::Mesh(format!(
                "mesh step ds = {ds} is not positive"
            )));
        }
        let n = (length / ds).round().max(1.0) as usize;
        let s = (0..n).map(|k| k as f64 * length / n as f64).collect();
        Self::from_nodes(length, s, road)
    }

    fn step_of(s: &[f64], length: f64, k: usize) -> f64 {
        if k + 1 < s.len() {
            s[k + 1] - s[k]
        } else {
            length - s[k]
        }
    }

    /// Lap length `L` \[m\].
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Number of intervals (= number of nodes) `N`.
    pub fn intervals(&self) -> usize {
        self.s.len()
    }

    /// Arc length of node `k` \[m\].
    pub fn s(&self, k: usize) -> f64 {
        self.s[k]
    }

    /// All node positions \[m\].
    pub fn nodes(&self) -> &[f64] {
        &self.s
    }

    /// Length of interval `k` (from node `k` to node `k+1`, wrapping) \[m\].
    pub fn step(&self, k: usize) -> f64 {
        Self::step_of(&self.s, self.length, k)
    }

    /// Track data at node `k`.
    pub fn road_node(&self, k: usize) -> &RoadPoint {
        &self.road_nodes[k]
    }

    /// Track data at the midpoint of interval `k`.
    pub fn road_mid(&self, k: usize) -> &RoadPoint {
        &self.road_mids[k]
    }

    /// The node after `k`, wrapping at the end of the lap.
    pub fn next(&self, k: usize) -> usize {
        (k + 1) % self.s.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(_s: f64) -> RoadPoint {
        RoadPoint {
            kappa: 0.0,
            w_left: 5.0,
            w_right: 5.0,
        }
    }

    #[test]
    fn uniform_mesh_wraps() {
        let m = Mesh::uniform(100.0, 3.0, flat).unwrap();
        assert_eq!(m.intervals(), 33);
        let total: f64 = (0..m.intervals()).map(|k| m.step(k)).sum();
        assert!((total - 100.0).abs() < 1e-12);
        assert_eq!(m.next(32), 0);
    }

    #[test]
    fn rejects_bad_nodes() {
        assert!(Mesh::from_nodes(10.0, vec![0.0, 2.0, 2.0, 5.0], flat).is_err());
        assert!(Mesh::from_nodes(10.0, vec![0.0, 2.0, 4.0, 10.0], flat).is_err());
        assert!(Mesh::from_nodes(10.0, vec![1.0, 2.0, 4.0, 5.0], flat).is_err());
        assert!(Mesh::uniform(10.0, -1.0, flat).is_err());
    }
}
