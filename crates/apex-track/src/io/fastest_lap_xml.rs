//! fastest-lap "discrete closed circuit" XML reader
//! (`database/tracks/*/*.xml` of juanmanzanero/fastest-lap, MIT).
//!
//! Read as an exact curvature profile, the same problem as its conversion
//! `Mugello.kappa.csv` (see `shared/tracks/README.md`):
//! `s = data/arclength`, `kappa = -data/yaw_dot`, `w_left = data/nl`,
//! `w_right = data/nr`, `L = header/track_length`. The file's frame has
//! x east, **y south** (z down), so y and all angles change sign: the start
//! pose is `(centerline/x[0], -centerline/y[0])` heading `-yaw[0]`. Positions
//! are then integrated from kappa; their largest distance from the file's
//! own centreline is reported as a note.
//!
//! The XML is parsed by the small reader in `super::xml` (no dependency):
//! elements, attributes, text, comments; no entities or namespaces, which
//! these files do not use.

use super::xml::{Element, parse_xml};
use crate::error::TrackError;
use crate::profile::{Pose, ProfileNode};
use crate::track::{SourceFormat, Track};

/// Parses a fastest-lap circuit; `file` labels errors.
pub fn read_fastest_lap_str(text: &str, file: &str, name: &str) -> Result<Track, TrackError> {
    let root = parse_xml(text, file)?;
    let err = |line: usize, message: String| TrackError::Syntax {
        file: file.to_string(),
        line,
        message,
    };
    if root.name != "circuit" {
        return Err(err(
            root.line,
            format!("expected the root element <circuit>, found <{}>", root.name),
        ));
    }
    if let Some(kind) = root.attr("type")
        && kind != "closed"
    {
        return Err(err(
            root.line,
            format!("<circuit type=\"{kind}\">: only closed circuits are tracks"),
        ));
    }
    let length_el = root
        .path(&["header", "track_length"])
        .ok_or_else(|| err(root.line, "missing <header><track_length>".into()))?;
    let length =
        super::lines::parse_number(file, length_el.line, "<track_length>", &length_el.text)?;
    let data = root
        .child("data")
        .ok_or_else(|| err(root.line, "missing <data>".into()))?;
    let npts_text = data
        .attr("number_of_points")
        .ok_or_else(|| err(data.line, "<data> has no number_of_points attribute".into()))?;
    let npts: usize = npts_text.trim().parse().map_err(|_| TrackError::Number {
        file: file.to_string(),
        line: data.line,
        field: "number_of_points".into(),
        text: npts_text.to_string(),
    })?;
    let array = |path: &[&str]| -> Result<Vec<f64>, TrackError> {
        let el = data
            .path(path)
            .ok_or_else(|| err(data.line, format!("missing <data>/{}", path.join("/"))))?;
        parse_array(file, el, &path.join("/"), npts)
    };
    let s = array(&["arclength"])?;
    let cx = array(&["centerline", "x"])?;
    let cy = array(&["centerline", "y"])?;
    let yaw_dot = array(&["yaw_dot"])?;
    let nl = array(&["nl"])?;
    let nr = array(&["nr"])?;
    let heading = match data.child("yaw") {
        Some(el) => -parse_array(file, el, "yaw", npts)?[0],
        None => -(cy[1] - cy[0]).atan2(cx[1] - cx[0]),
    };
    let arc_line = data.child("arclength").map_or(data.line, |e| e.line);
    let rows: Vec<(usize, ProfileNode)> = (0..npts)
        .map(|i| {
            (
                arc_line,
                ProfileNode {
                    s: s[i],
                    kappa: -yaw_dot[i],
                    w_left: nl[i],
                    w_right: nr[i],
                },
            )
        })
        .collect();
    super::profile_csv::check_rows(file, &rows, length).map_err(locate)?;
    let start = Pose {
        x: cx[0],
        y: -cy[0],
        heading,
    };
    let nodes: Vec<ProfileNode> = rows.into_iter().map(|r| r.1).collect();
    let mut track = Track::from_profile_checked(
        name.to_string(),
        SourceFormat::FastestLapXml,
        file,
        nodes,
        length,
        start,
    )?;
    let deviation = (0..npts)
        .map(|i| {
            let p = track.at(s[i]);
            (p.x - cx[i]).hypot(p.y + cy[i])
        })
        .fold(0.0, f64::max);
    track.push_note(format!(
        "positions integrated from kappa lie within {deviation:.2} m of the file's centerline"
    ));
    track.set_source(file.to_string());
    Ok(track)
}

/// Adds the array index to a row error (all values of an array share a line).
fn locate(e: TrackError) -> TrackError {
    match e {
        TrackError::NotIncreasing {
            file,
            line,
            s,
            previous,
        } => TrackError::Syntax {
            file,
            line,
            message: format!("<arclength>: {s} is not greater than the previous value {previous}"),
        },
        TrackError::Width {
            file,
            line,
            field,
            value,
        } => TrackError::Width {
            file,
            line,
            field: match field.as_str() {
                "w_left_m" => "<nl>".into(),
                "w_right_m" => "<nr>".into(),
                _ => field,
            },
            value,
        },
        other => other,
    }
}

/// A comma-separated list of exactly `n` finite numbers.
fn parse_array(file: &str, el: &Element, what: &str, n: usize) -> Result<Vec<f64>, TrackError> {
    let text = el.text.trim();
    let values: Vec<&str> = if text.is_empty() {
        Vec::new()
    } else {
        text.split(',').collect()
    };
    if values.len() != n {
        return Err(TrackError::Syntax {
            file: file.to_string(),
            line: el.line,
            message: format!(
                "<{what}> has {} values, but number_of_points is {n}",
                values.len()
            ),
        });
    }
    values
        .iter()
        .enumerate()
        .map(|(i, v)| super::lines::parse_number(file, el.line, &format!("<{what}>[{i}]"), v))
        .collect()
}
