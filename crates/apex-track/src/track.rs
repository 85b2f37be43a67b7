//! The closed reference line queried by arc length.
//!
//! A [`Track`] has one of two internal geometries, each exact for its
//! source:
//! - a **curvature profile** (profile CSV, fastest-lap XML, synthetic TOML,
//!   circle): `kappa` and widths linear between nodes, pose integrated;
//! - a **smoothed centreline** (centreline CSV): a C2 periodic spline curve
//!   re-parametrised by arc length ([`crate::smoothing`]).
//!
//! Both answer [`Track::at`] for any `s` (wrapped into `[0, L)`).

use crate::error::TrackError;
use crate::point::TrackPoint;
use crate::profile::{Pose, ProfileGeometry, ProfileNode};
use crate::smoothing::{SmoothingReport, SplineGeometry};
use std::f64::consts::PI;

/// The file format (or builder) a track came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum SourceFormat {
    /// TUMFTM racetrack-database centreline CSV (spec section 1, format 1).
    CenterlineCsv,
    /// Curvature profile CSV (spec section 1, format 2).
    CurvatureProfileCsv,
    /// fastest-lap "discrete closed circuit" XML.
    FastestLapXml,
    /// apex synthetic track TOML ([`crate::synthetic`]).
    SyntheticToml,
    /// Built in code ([`Track::circle`], [`Track::from_profile`], ...).
    Builtin,
}

impl std::fmt::Display for SourceFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::CenterlineCsv => "centreline CSV (racetrack-database)",
            Self::CurvatureProfileCsv => "curvature profile CSV",
            Self::FastestLapXml => "fastest-lap circuit XML",
            Self::SyntheticToml => "apex synthetic track TOML",
            Self::Builtin => "built in code",
        })
    }
}

/// Turning direction of a closed loop, from its turning number (total
/// heading change / 2 pi).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Turning {
    /// Total heading change +2 pi.
    CounterClockwise,
    /// Total heading change -2 pi.
    Clockwise,
    /// Total heading change 0: the loop crosses itself (Suzuka).
    FigureOfEight,
}

impl std::fmt::Display for Turning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::CounterClockwise => "counter-clockwise",
            Self::Clockwise => "clockwise",
            Self::FigureOfEight => "figure-of-eight (turning number 0)",
        })
    }
}

/// Largest accepted distance of the total heading change from a whole turn
/// \[rad\] for curvature profiles. Rounding kappa to 9 decimals over a few
/// thousand rows moves it by ~1e-6; a wrong sign or a missing corner by
/// radians.
pub const HEADING_TOLERANCE: f64 = 0.05;

/// Largest accepted closure gap of a curvature profile, as a fraction of
/// the lap length. Beyond it the profile is not a closed loop (typically a
/// corner's curvature is off); below it the gap is reported, not fixed.
pub const CLOSURE_GAP_FRACTION: f64 = 0.02;

#[derive(Clone, Debug)]
enum Geometry {
    Profile(ProfileGeometry),
    Spline(SplineGeometry),
}

/// A closed reference line with widths, queried by arc length `s` \[m\].
#[derive(Clone, Debug)]
pub struct Track {
    name: String,
    format: SourceFormat,
    source: Option<String>,
    source_points: usize,
    geometry: Geometry,
    smoothing: Option<SmoothingReport>,
    notes: Vec<String>,
}

/// Statistics of a track (for `apex track info`).
#[derive(Clone, Debug, PartialEq)]
pub struct TrackSummary {
    /// Track name.
    pub name: String,
    /// Source format.
    pub format: SourceFormat,
    /// Lap length L \[m\].
    pub length: f64,
    /// Points or rows in the source (segments for a synthetic track).
    pub source_points: usize,
    /// Smallest signed curvature [1/m] and its `s` \[m\].
    pub kappa_min: (f64, f64),
    /// Largest signed curvature [1/m] and its `s` \[m\].
    pub kappa_max: (f64, f64),
    /// Smallest radius `1 / max |kappa|` \[m\] (infinite on a straight loop).
    pub radius_min: f64,
    /// Range of `w_left` \[m\].
    pub w_left: (f64, f64),
    /// Range of `w_right` \[m\].
    pub w_right: (f64, f64),
    /// Range of `w_left + w_right` \[m\].
    pub w_total: (f64, f64),
    /// Smallest `1 - n kappa` on the inner border (`n = w_left` in left
    /// turns, `-w_right` in right turns): the curvilinear coordinates of
    /// spec section 6 are singular where it reaches 0.
    pub inner_margin_min: f64,
    /// Turning direction.
    pub turning: Turning,
    /// `heading(L) - heading(0)` \[rad\].
    pub total_heading_change: f64,
    /// Distance between the start and the end of the integrated lap \[m\]
    /// (0 for a smoothed centreline, which is closed by construction).
    pub closure_gap: f64,
}

/// Most absolute heading change `int |kappa| ds` a track may have \[rad\]
/// (some 16 000 turns: real circuits have a few).
pub(crate) const MAX_ABSOLUTE_TURNING: f64 = 1e5;

impl Track {
    /// A track from a validated curvature profile. Fails (naming `file`) if
    /// the total heading change is not a whole turn or the closure gap is
    /// absurd.
    pub(crate) fn from_profile_checked(
        name: String,
        format: SourceFormat,
        file: &str,
        nodes: Vec<ProfileNode>,
        length: f64,
        start: Pose,
    ) -> Result<Self, TrackError> {
        let source_points = nodes.len();
        // A closed track turns through a few whole turns of absolute
        // heading at most; a typo'd kappa column (or length) can ask for
        // so many that integrating it would never end.
        let turning = crate::profile::absolute_turning(&nodes, length);
        if turning.is_nan() || turning > MAX_ABSOLUTE_TURNING {
            return Err(TrackError::Numerical {
                file: file.to_string(),
                message: format!(
                    "the curvature turns the heading through {turning:e} rad in all (|kappa| over the \
                     lap), more than {MAX_ABSOLUTE_TURNING:e}: check the curvature column and the lap length"
                ),
            });
        }
        let g = ProfileGeometry::new(nodes, length, start);
        let total = g.total_heading_change();
        let k = (total / (2.0 * PI)).round();
        if k.abs() > 1.0 || (total - 2.0 * PI * k).abs() > HEADING_TOLERANCE {
            return Err(TrackError::HeadingChange {
                file: file.to_string(),
                total,
                degrees: total.to_degrees(),
            });
        }
        let limit = CLOSURE_GAP_FRACTION * length;
        if g.closure_gap() > limit {
            return Err(TrackError::ClosureGap {
                file: file.to_string(),
                gap: g.closure_gap(),
                limit,
                percent: CLOSURE_GAP_FRACTION * 100.0,
            });
        }
        Ok(Self {
            name,
            format,
            source: None,
            source_points,
            geometry: Geometry::Profile(g),
            smoothing: None,
            notes: Vec::new(),
        })
    }

    /// A track from curvature-profile nodes given in code: `s` strictly
    /// increasing from 0 and below `length` \[m\], finite values, positive
    /// widths; the pose of `s = 0` is `start`.
    pub fn from_profile(
        name: &str,
        nodes: Vec<ProfileNode>,
        length: f64,
        start: Pose,
    ) -> Result<Self, TrackError> {
        crate::io::profile_csv::validate_nodes(name, &nodes, length)?;
        Self::from_profile_checked(
            name.to_string(),
            SourceFormat::Builtin,
            name,
            nodes,
            length,
            start,
        )
    }

    /// A track from centreline points given in code (validated like a
    /// centreline file; errors name `name` and the 1-based point index as
    /// the line), smoothed per `options`.
    pub fn from_centerline(
        name: &str,
        points: &[crate::smoothing::CenterlinePoint],
        options: &crate::smoothing::CenterlineOptions,
    ) -> Result<Self, TrackError> {
        for (i, p) in points.iter().enumerate() {
            for (field, v) in [
                ("x_m", p.x),
                ("y_m", p.y),
                ("w_tr_left_m", p.w_left),
                ("w_tr_right_m", p.w_right),
            ] {
                if !v.is_finite() {
                    return Err(TrackError::Number {
                        file: name.to_string(),
                        line: i + 1,
                        field: field.into(),
                        text: v.to_string(),
                    });
                }
            }
            crate::io::lines::check_width(name, i + 1, "w_tr_left_m", p.w_left)?;
            crate::io::lines::check_width(name, i + 1, "w_tr_right_m", p.w_right)?;
        }
        let rows: Vec<(usize, crate::smoothing::CenterlinePoint)> = points
            .iter()
            .enumerate()
            .map(|(i, p)| (i + 1, *p))
            .collect();
        let mut t = crate::io::centerline_csv::centerline_track(name, name, &rows, options)?;
        t.format = SourceFormat::Builtin;
        Ok(t)
    }

    /// A smoothed centreline track (the caller validated the points).
    pub(crate) fn from_spline(
        name: String,
        format: SourceFormat,
        source_points: usize,
        geometry: SplineGeometry,
        report: SmoothingReport,
    ) -> Self {
        Self {
            name,
            format,
            source: None,
            source_points,
            geometry: Geometry::Spline(geometry),
            smoothing: Some(report),
            notes: Vec::new(),
        }
    }

    /// A circle of `radius` \[m\] and constant total `width` \[m\] (centred),
    /// starting at the origin heading +x; `counter_clockwise` picks the
    /// direction of travel (left turn, kappa = +1/R). For tests and as the
    /// simplest closed track.
    pub fn circle(radius: f64, width: f64, counter_clockwise: bool) -> Result<Self, TrackError> {
        if !(radius.is_finite() && radius > 0.0 && width.is_finite() && width > 0.0) {
            return Err(TrackError::Argument(format!(
                "circle: radius {radius} and width {width} must be positive and finite"
            )));
        }
        let kappa = if counter_clockwise { 1.0 } else { -1.0 } / radius;
        let node = ProfileNode {
            s: 0.0,
            kappa,
            w_left: 0.5 * width,
            w_right: 0.5 * width,
        };
        let mut t = Self::from_profile(
            &format!("circle-r{radius}"),
            vec![node],
            2.0 * PI * radius,
            Pose::ORIGIN,
        )?;
        t.notes.push(format!("circle of radius {radius} m"));
        Ok(t)
    }

    pub(crate) fn set_source(&mut self, source: String) {
        self.source = Some(source);
    }

    pub(crate) fn set_source_points(&mut self, n: usize) {
        self.source_points = n;
    }

    pub(crate) fn push_note(&mut self, note: String) {
        self.notes.push(note);
    }

    /// Lap length L \[m\].
    pub fn length(&self) -> f64 {
        match &self.geometry {
            Geometry::Profile(g) => g.length(),
            Geometry::Spline(g) => g.length(),
        }
    }

    /// Track name (from the file or its stem).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The format the track was read from.
    pub fn format(&self) -> SourceFormat {
        self.format
    }

    /// The path it was read from, if any.
    pub fn source(&self) -> Option<&str> {
        self.source.as_deref()
    }

    /// The smoothing applied (centreline tracks only).
    pub fn smoothing(&self) -> Option<&SmoothingReport> {
        self.smoothing.as_ref()
    }

    /// Format-specific remarks (closure parameters of a synthetic track, ...).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// The reference line at `s` \[m\], wrapped periodically into `[0, L)`.
    pub fn at(&self, s: f64) -> TrackPoint {
        let s = self.wrap(s);
        match &self.geometry {
            Geometry::Profile(g) => g.at(s),
            Geometry::Spline(g) => g.at(s),
        }
    }

    /// `s` wrapped into `[0, L)` \[m\].
    pub fn wrap(&self, s: f64) -> f64 {
        let l = self.length();
        let w = s.rem_euclid(l);
        // rem_euclid of a tiny negative number rounds to L itself.
        if w >= l { 0.0 } else { w }
    }

    /// Number of mesh intervals for a requested step: `max(1, round(L / ds))`.
    ///
    /// # Panics
    /// If `ds` is not positive and finite (validate user input first).
    pub fn mesh_size(&self, ds: f64) -> usize {
        assert!(
            ds.is_finite() && ds > 0.0,
            "mesh step ds = {ds} must be positive"
        );
        ((self.length() / ds).round() as usize).max(1)
    }

    /// The uniform mesh: `N = round(L / ds)` equal steps, points at
    /// `s_k = k L / N`, `k = 0..N` (`N` points; `s = L` is point 0 again).
    ///
    /// # Panics
    /// If `ds` is not positive and finite.
    pub fn sample_uniform(&self, ds: f64) -> Vec<TrackPoint> {
        let n = self.mesh_size(ds);
        self.sample_n(n)
    }

    /// `n` points at `s_k = k L / n`.
    pub fn sample_n(&self, n: usize) -> Vec<TrackPoint> {
        let l = self.length();
        (0..n).map(|k| self.at(k as f64 * l / n as f64)).collect()
    }

    /// Nodes for an exact export as a curvature profile: the uniform mesh
    /// of step `ds`, merged with the nodes of a curvature-profile source
    /// (where kappa has kinks), so that linear interpolation between the
    /// exported rows reproduces a profile source exactly. For a smoothed
    /// centreline the uniform mesh alone (kappa is then sampled).
    ///
    /// # Panics
    /// If `ds` is not positive and finite.
    pub fn profile_nodes(&self, ds: f64) -> Vec<TrackPoint> {
        let n = self.mesh_size(ds);
        let l = self.length();
        let mut s: Vec<f64> = (0..n).map(|k| k as f64 * l / n as f64).collect();
        if let Geometry::Profile(g) = &self.geometry {
            s.extend(g.nodes().iter().map(|nd| nd.s));
            s.sort_by(f64::total_cmp);
            // Keep exact source nodes; drop mesh points within 1 um of one.
            let exact: Vec<f64> = g.nodes().iter().map(|nd| nd.s).collect();
            let mut out: Vec<f64> = Vec::with_capacity(s.len());
            for v in s {
                let is_exact = exact.binary_search_by(|e| e.total_cmp(&v)).is_ok();
                match out.last() {
                    Some(&last) if (v - last).abs() < 1e-6 => {
                        if let (true, Some(slot)) = (is_exact, out.last_mut()) {
                            *slot = v;
                        }
                    }
                    _ => out.push(v),
                }
            }
            s = out;
        }
        s.into_iter()
            .map(|si| match &self.geometry {
                Geometry::Profile(g) => g.at(si),
                Geometry::Spline(g) => g.at(si),
            })
            .collect()
    }

    /// `heading(L) - heading(0)` \[rad\]: +-2 pi, or 0 for a figure-of-eight.
    pub fn total_heading_change(&self) -> f64 {
        match &self.geometry {
            Geometry::Profile(g) => g.total_heading_change(),
            Geometry::Spline(g) => g.total_heading_change(),
        }
    }

    /// Turning direction.
    pub fn turning(&self) -> Turning {
        let k = (self.total_heading_change() / (2.0 * PI)).round();
        if k > 0.5 {
            Turning::CounterClockwise
        } else if k < -0.5 {
            Turning::Clockwise
        } else {
            Turning::FigureOfEight
        }
    }

    /// Distance between the integrated end point of the lap and its start
    /// \[m\]; 0 for a smoothed centreline (closed by construction).
    pub fn closure_gap(&self) -> f64 {
        match &self.geometry {
            Geometry::Profile(g) => g.closure_gap(),
            Geometry::Spline(_) => 0.0,
        }
    }

    /// Number of internal nodes (profile rows, or spline knots).
    pub fn node_count(&self) -> usize {
        match &self.geometry {
            Geometry::Profile(g) => g.nodes().len(),
            Geometry::Spline(g) => g.knots(),
        }
    }

    /// Statistics over the nodes and a 0.5 m mesh (exact extremes for a
    /// profile, whose kappa and widths are extreme at nodes).
    pub fn summary(&self) -> TrackSummary {
        let mut pts = self.profile_nodes(0.5);
        if let Geometry::Spline(_) = &self.geometry {
            pts.extend(self.sample_uniform(0.25));
        }
        let first = pts[0];
        let mut kmin = (first.kappa, first.s);
        let mut kmax = (first.kappa, first.s);
        let mut wl = (f64::INFINITY, f64::NEG_INFINITY);
        let mut wr = wl;
        let mut wt = wl;
        let mut margin = f64::INFINITY;
        for p in &pts {
            if p.kappa < kmin.0 {
                kmin = (p.kappa, p.s);
            }
            if p.kappa > kmax.0 {
                kmax = (p.kappa, p.s);
            }
            wl = (wl.0.min(p.w_left), wl.1.max(p.w_left));
            wr = (wr.0.min(p.w_right), wr.1.max(p.w_right));
            let t = p.w_left + p.w_right;
            wt = (wt.0.min(t), wt.1.max(t));
            let m = if p.kappa > 0.0 {
                1.0 - p.kappa * p.w_left
            } else {
                1.0 + p.kappa * p.w_right
            };
            margin = margin.min(m);
        }
        let kabs = kmin.0.abs().max(kmax.0.abs());
        TrackSummary {
            name: self.name.clone(),
            format: self.format,
            length: self.length(),
            source_points: self.source_points,
            kappa_min: kmin,
            kappa_max: kmax,
            radius_min: if kabs > 0.0 {
                1.0 / kabs
            } else {
                f64::INFINITY
            },
            w_left: wl,
            w_right: wr,
            w_total: wt,
            inner_margin_min: margin,
            turning: self.turning(),
            total_heading_change: self.total_heading_change(),
            closure_gap: self.closure_gap(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ensembles share one track across threads.
    #[test]
    fn track_is_send_and_sync() {
        fn check<T: Send + Sync + Clone>() {}
        check::<Track>();
        check::<TrackPoint>();
    }

    #[test]
    fn circle_in_both_directions() {
        for ccw in [true, false] {
            let t = Track::circle(30.0, 10.0, ccw).unwrap();
            assert!((t.length() - 60.0 * PI).abs() < 1e-12);
            assert_eq!(
                t.turning(),
                if ccw {
                    Turning::CounterClockwise
                } else {
                    Turning::Clockwise
                }
            );
            let p = t.at(-1e-30);
            assert_eq!(p.s, 0.0);
            let mesh = t.sample_uniform(1.0);
            assert_eq!(mesh.len(), 188);
            assert!(t.closure_gap() < 1e-10);
            let s = t.summary();
            assert!((s.radius_min - 30.0).abs() < 1e-12);
            assert!((s.inner_margin_min - (1.0 - 5.0 / 30.0)).abs() < 1e-12);
        }
        assert!(Track::circle(-1.0, 3.0, true).is_err());
    }

    #[test]
    fn profile_nodes_keep_the_kinks() {
        let nodes = vec![
            ProfileNode {
                s: 0.0,
                kappa: 0.0,
                w_left: 5.0,
                w_right: 5.0,
            },
            ProfileNode {
                s: 10.25,
                kappa: 0.0,
                w_left: 5.0,
                w_right: 5.0,
            },
        ];
        // A "straight" loop is rejected: it does not turn.
        assert!(Track::from_profile("x", nodes, 20.0, Pose::ORIGIN).is_err());
        let t = Track::circle(10.0, 2.0, true).unwrap();
        let n = t.profile_nodes(1.0);
        assert_eq!(n.len(), 63);
        assert_eq!(n[0].s, 0.0);
    }
}
