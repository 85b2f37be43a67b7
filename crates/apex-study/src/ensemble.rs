//! Ensembles: grid sweeps, Monte Carlo samples and fidelity ablations,
//! expanded into members before anything runs.
//!
//! An ensemble varies its reference case (the baseline unless it names
//! another): each member is the reference with a few parameters changed by
//! path. Expansion is sequential and depends only on the manifest, so the
//! members and their values are the same whatever the thread count.
//!
//! ```toml
//! [[ensemble]]
//! kind = "grid"                       # cartesian product, first axis slowest
//! name = "currents"
//! "car.battery.max_discharge_current_a" = [50, 100, 150]
//! "car.tyres.front.friction_coefficient" = { values = [1.0, 1.1], also = ["car.tyres.rear.friction_coefficient"] }
//!
//! [[ensemble]]
//! kind = "monte-carlo"
//! name = "friction"
//! samples = 8
//! seed = 42
//! "car.tyres.front.friction_coefficient" = { dist = "normal", mean = 1.05, sd = 0.02 }
//! "car.engine.max_power_w" = { dist = "uniform", low = 115e3, high = 135e3 }
//!
//! [[ensemble]]
//! kind = "fidelity"
//! models = ["pm", "st-ce", "st-dq"]
//! battery = ["on", "off"]             # the point mass runs once, without battery
//! tracks = ["../tracks/a.csv"]        # optional; default: the reference's track
//! ```

use toml::{Table, Value};

use crate::case::ModelChoice;
use crate::manifest::number;
use crate::rng::SplitMix64;
use crate::source::{Seg, key};
use apex_lap::overrides::split_path;

/// Upper bound on the members of one ensemble (a typo in a grid should not
/// plan a million solves).
pub const MAX_MEMBERS: usize = 10_000;

/// The kind of an ensemble.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EnsembleKind {
    /// Cartesian product of value lists.
    Grid,
    /// Random samples of parameter distributions.
    MonteCarlo,
    /// Model variants with the battery on and off.
    Fidelity,
}

impl EnsembleKind {
    /// The manifest name.
    pub fn name(self) -> &'static str {
        match self {
            EnsembleKind::Grid => "grid",
            EnsembleKind::MonteCarlo => "monte-carlo",
            EnsembleKind::Fidelity => "fidelity",
        }
    }
}

/// One axis of a grid: its values go to every path of the axis at once.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Axis {
    pub paths: Vec<String>,
    pub values: Vec<Value>,
    pub loc: Vec<Seg>,
}

/// A sampling law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Law {
    Uniform { low: f64, high: f64 },
    Normal { mean: f64, sd: f64 },
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Sampled {
    pub paths: Vec<String>,
    pub law: Law,
    pub loc: Vec<Seg>,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Design {
    Grid(Vec<Axis>),
    MonteCarlo {
        samples: usize,
        seed: u64,
        params: Vec<Sampled>,
    },
    Fidelity {
        models: Vec<ModelChoice>,
        batteries: Vec<bool>,
        tracks: Vec<(String, Vec<Seg>)>,
    },
}

/// A parsed `[[ensemble]]` table.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct EnsembleSpec {
    pub name: String,
    pub kind: EnsembleKind,
    pub description: String,
    pub reference: Option<(String, Vec<Seg>)>,
    pub warm_start: bool,
    pub design: Design,
    pub loc: Vec<Seg>,
}

/// A member before it is applied to its reference's config.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Member {
    pub name: String,
    /// (path, value, where in the manifest it comes from).
    pub overrides: Vec<(String, Value, Vec<Seg>)>,
}

/// An error at a manifest location.
pub(crate) type LocError = (Vec<Seg>, String);

const COMMON: [&str; 5] = ["kind", "name", "description", "reference", "warm_start"];

fn at(loc: &[Seg], k: &str) -> Vec<Seg> {
    let mut l = loc.to_vec();
    l.push(key(k));
    l
}

/// Parses the `ensemble` value: one table or an array of tables.
pub(crate) fn parse_all(value: &Value) -> Result<Vec<EnsembleSpec>, LocError> {
    match value {
        Value::Table(t) => Ok(vec![parse_one(t, vec![key("ensemble")])?]),
        Value::Array(items) => items
            .iter()
            .enumerate()
            .map(|(i, item)| {
                let loc = vec![key("ensemble"), Seg::Index(i)];
                match item {
                    Value::Table(t) => parse_one(t, loc),
                    other => Err((loc, format!("expected a table, got a {}", other.type_str()))),
                }
            })
            .collect(),
        other => Err((
            vec![key("ensemble")],
            format!(
                "expected a table ([ensemble]) or tables ([[ensemble]]), got a {}",
                other.type_str()
            ),
        )),
    }
}

fn get_str(t: &Table, k: &str, loc: &[Seg]) -> Result<Option<String>, LocError> {
    match t.get(k) {
        None => Ok(None),
        Some(Value::String(s)) => Ok(Some(s.clone())),
        Some(other) => Err((
            at(loc, k),
            format!("expected a string, got a {}", other.type_str()),
        )),
    }
}

fn parse_one(t: &Table, loc: Vec<Seg>) -> Result<EnsembleSpec, LocError> {
    let kind = match get_str(t, "kind", &loc)?.as_deref() {
        Some("grid") => EnsembleKind::Grid,
        Some("monte-carlo") => EnsembleKind::MonteCarlo,
        Some("fidelity") => EnsembleKind::Fidelity,
        Some(other) => {
            return Err((
                at(&loc, "kind"),
                format!(
                    "unknown ensemble kind `{other}`, expected one of: grid, monte-carlo, fidelity"
                ),
            ));
        }
        None => {
            return Err((
                loc,
                "missing field `kind`, expected one of: grid, monte-carlo, fidelity".into(),
            ));
        }
    };
    let name = get_str(t, "name", &loc)?.unwrap_or_else(|| kind.name().to_string());
    crate::manifest::check_name(&name).map_err(|m| (at(&loc, "name"), m))?;
    let description = get_str(t, "description", &loc)?.unwrap_or_default();
    let reference = get_str(t, "reference", &loc)?.map(|r| (r, at(&loc, "reference")));
    let warm_start = match t.get("warm_start") {
        None => true,
        Some(Value::Boolean(b)) => *b,
        Some(other) => {
            return Err((
                at(&loc, "warm_start"),
                format!("expected true or false, got a {}", other.type_str()),
            ));
        }
    };
    let own: &[&str] = match kind {
        EnsembleKind::Grid => &[],
        EnsembleKind::MonteCarlo => &["samples", "seed"],
        EnsembleKind::Fidelity => &["models", "battery", "tracks"],
    };
    let takes_paths = kind != EnsembleKind::Fidelity;
    // Unknown fields first, so a typo is reported as such.
    for k in t.keys() {
        if COMMON.contains(&k.as_str()) || own.contains(&k.as_str()) {
            continue;
        }
        if takes_paths && k.contains('.') {
            split_path(k).map_err(|m| (at(&loc, k), m))?;
            continue;
        }
        let mut fields: Vec<&str> = COMMON.iter().chain(own).copied().collect();
        fields.sort_unstable();
        let extra = if takes_paths {
            " or a quoted parameter path such as \"car.battery.capacity_ah\""
        } else {
            ""
        };
        return Err((
            at(&loc, k),
            format!(
                "unknown field `{k}` in a {} ensemble, expected one of: {}{extra}",
                kind.name(),
                fields.join(", ")
            ),
        ));
    }
    let params: Vec<(&String, &Value)> = t.iter().filter(|(k, _)| k.contains('.')).collect();
    let design = match kind {
        EnsembleKind::Grid => {
            if params.is_empty() {
                return Err((
                    loc,
                    "a grid needs at least one parameter, e.g. \"car.chassis.mass_kg\" = [1000, 1100]"
                        .into(),
                ));
            }
            let mut axes = Vec::new();
            for (k, v) in params {
                axes.push(parse_axis(k, v, at(&loc, k))?);
            }
            Design::Grid(axes)
        }
        EnsembleKind::MonteCarlo => {
            let samples = match t.get("samples") {
                Some(Value::Integer(n)) if *n >= 1 && (*n as usize) <= MAX_MEMBERS => *n as usize,
                Some(other) => {
                    return Err((
                        at(&loc, "samples"),
                        format!(
                            "expected a number of samples from 1 to {MAX_MEMBERS}, got {other}"
                        ),
                    ));
                }
                None => return Err((loc, "missing field `samples` (number of members)".into())),
            };
            let seed = match t.get("seed") {
                Some(Value::Integer(s)) if *s >= 0 => *s as u64,
                Some(other) => {
                    return Err((
                        at(&loc, "seed"),
                        format!("expected a seed (integer >= 0), got {other}"),
                    ));
                }
                None => {
                    return Err((
                        loc,
                        "missing field `seed`: Monte Carlo ensembles need an explicit seed to be reproducible"
                            .into(),
                    ));
                }
            };
            if params.is_empty() {
                return Err((
                    loc,
                    "a Monte Carlo ensemble needs at least one parameter, e.g. \"car.chassis.mass_kg\" = { dist = \"normal\", mean = 1050, sd = 20 }"
                        .into(),
                ));
            }
            let mut sampled = Vec::new();
            for (k, v) in params {
                sampled.push(parse_law(k, v, at(&loc, k))?);
            }
            Design::MonteCarlo {
                samples,
                seed,
                params: sampled,
            }
        }
        EnsembleKind::Fidelity => {
            let models = match t.get("models") {
                None => ["pm", "st-ce", "st-dq"]
                    .iter()
                    .map(|n| ModelChoice::parse(n).expect("apex's own models are registered"))
                    .collect(),
                Some(v) => {
                    let l = at(&loc, "models");
                    let items = non_empty_list(v, &l)?;
                    let mut out = Vec::new();
                    for item in items {
                        let m = item
                            .as_str()
                            .ok_or_else(|| {
                                (l.clone(), format!("expected a model name, got {item}"))
                            })
                            .and_then(|s| {
                                ModelChoice::parse(s).map_err(|e| (l.clone(), e.to_string()))
                            })?;
                        if !out.contains(&m) {
                            out.push(m);
                        }
                    }
                    out
                }
            };
            let batteries = match t.get("battery") {
                None => vec![true, false],
                Some(v) => {
                    let l = at(&loc, "battery");
                    let items = non_empty_list(v, &l)?;
                    let mut out = Vec::new();
                    for item in items {
                        let b = match item {
                            Value::String(s) if s == "on" => true,
                            Value::String(s) if s == "off" => false,
                            Value::Boolean(b) => *b,
                            other => {
                                return Err((
                                    l,
                                    format!("expected \"on\" or \"off\", got {other}"),
                                ));
                            }
                        };
                        if !out.contains(&b) {
                            out.push(b);
                        }
                    }
                    out
                }
            };
            let tracks = match t.get("tracks") {
                None => Vec::new(),
                Some(v) => {
                    let l = at(&loc, "tracks");
                    let items = non_empty_list(v, &l)?;
                    let mut out = Vec::new();
                    for (i, item) in items.iter().enumerate() {
                        let mut li = l.clone();
                        li.push(Seg::Index(i));
                        let s = item.as_str().ok_or_else(|| {
                            (
                                li.clone(),
                                format!("expected a track file path, got {item}"),
                            )
                        })?;
                        out.push((s.to_string(), li));
                    }
                    out
                }
            };
            Design::Fidelity {
                models,
                batteries,
                tracks,
            }
        }
    };
    Ok(EnsembleSpec {
        name,
        kind,
        description,
        reference,
        warm_start,
        design,
        loc,
    })
}

fn non_empty_list<'a>(v: &'a Value, loc: &[Seg]) -> Result<&'a Vec<Value>, LocError> {
    match v {
        Value::Array(items) if !items.is_empty() => Ok(items),
        Value::Array(_) => Err((
            loc.to_vec(),
            "an empty list: give at least one value".into(),
        )),
        other => Err((
            loc.to_vec(),
            format!("expected a list, got a {}", other.type_str()),
        )),
    }
}

fn also_paths(t: &Table, loc: &[Seg]) -> Result<Vec<String>, LocError> {
    match t.get("also") {
        None => Ok(Vec::new()),
        Some(Value::Array(items)) => items
            .iter()
            .map(|i| match i.as_str() {
                Some(p) => {
                    split_path(p).map_err(|m| (at(loc, "also"), m))?;
                    Ok(p.to_string())
                }
                None => Err((
                    at(loc, "also"),
                    format!("expected a parameter path, got {i}"),
                )),
            })
            .collect(),
        Some(other) => Err((
            at(loc, "also"),
            format!(
                "expected a list of parameter paths, got a {}",
                other.type_str()
            ),
        )),
    }
}

fn parse_axis(k: &str, v: &Value, loc: Vec<Seg>) -> Result<Axis, LocError> {
    let (values, also) = match v {
        Value::Array(_) => (non_empty_list(v, &loc)?.clone(), Vec::new()),
        Value::Table(t) => {
            if let Some(bad) = t.keys().find(|k| !matches!(k.as_str(), "values" | "also")) {
                return Err((
                    at(&loc, bad),
                    format!("unknown field `{bad}` of a grid axis, expected `values` or `also`"),
                ));
            }
            let values = t.get("values").ok_or_else(|| {
                (
                    loc.clone(),
                    "missing field `values` (the list of values)".to_string(),
                )
            })?;
            (
                non_empty_list(values, &at(&loc, "values"))?.clone(),
                also_paths(t, &loc)?,
            )
        }
        other => {
            return Err((
                loc,
                format!(
                    "expected a list of values (or {{ values = [...], also = [...] }}), got a {}",
                    other.type_str()
                ),
            ));
        }
    };
    let mut paths = vec![k.to_string()];
    paths.extend(also);
    Ok(Axis { paths, values, loc })
}

fn parse_law(k: &str, v: &Value, loc: Vec<Seg>) -> Result<Sampled, LocError> {
    let Value::Table(t) = v else {
        return Err((
            loc,
            format!(
                "expected a distribution such as {{ dist = \"normal\", mean = 1.0, sd = 0.1 }}, got a {}",
                v.type_str()
            ),
        ));
    };
    let field = |name: &str| -> Result<f64, LocError> {
        let v = t.get(name).ok_or_else(|| {
            (
                loc.clone(),
                format!("missing field `{name}` of the distribution"),
            )
        })?;
        match number(v) {
            Some(x) if x.is_finite() => Ok(x),
            _ => Err((at(&loc, name), format!("expected a finite number, got {v}"))),
        }
    };
    let dist = t.get("dist").and_then(Value::as_str);
    let (law, fields): (Law, &[&str]) = match dist {
        Some("uniform") => {
            let (low, high) = (field("low")?, field("high")?);
            if low >= high {
                return Err((
                    at(&loc, "high"),
                    format!("must be greater than low = {low}, got {high}"),
                ));
            }
            (Law::Uniform { low, high }, &["dist", "low", "high", "also"])
        }
        Some("normal") => {
            let (mean, sd) = (field("mean")?, field("sd")?);
            if sd < 0.0 {
                return Err((at(&loc, "sd"), format!("must be >= 0, got {sd}")));
            }
            (Law::Normal { mean, sd }, &["dist", "mean", "sd", "also"])
        }
        _ => {
            return Err((
                at(&loc, "dist"),
                format!(
                    "expected dist = \"uniform\" (low, high) or \"normal\" (mean, sd), got {}",
                    t.get("dist")
                        .map_or("nothing".to_string(), |d| d.to_string())
                ),
            ));
        }
    };
    if let Some(bad) = t.keys().find(|k| !fields.contains(&k.as_str())) {
        return Err((
            at(&loc, bad),
            format!(
                "unknown field `{bad}` of a {} distribution, expected one of: {}",
                dist.unwrap_or(""),
                fields.join(", ")
            ),
        ));
    }
    let mut paths = vec![k.to_string()];
    paths.extend(also_paths(t, &loc)?);
    Ok(Sampled { paths, law, loc })
}

/// A value as a short, directory-safe label.
pub(crate) fn label(v: &Value) -> String {
    let raw = match v {
        Value::String(s) => std::path::Path::new(s)
            .file_name()
            .and_then(|f| f.to_str())
            .map(|f| f.split('.').next().unwrap_or(f).to_string())
            .unwrap_or_else(|| s.clone()),
        Value::Float(f) => format!("{f}"),
        other => other.to_string(),
    };
    let cleaned: String = raw
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '-'
            }
        })
        .collect();
    cleaned.to_lowercase()
}

impl EnsembleSpec {
    /// The swept parameter paths (the first path of each axis).
    pub fn parameters(&self) -> Vec<String> {
        match &self.design {
            Design::Grid(axes) => axes.iter().map(|a| a.paths[0].clone()).collect(),
            Design::MonteCarlo { params, .. } => {
                params.iter().map(|p| p.paths[0].clone()).collect()
            }
            Design::Fidelity { tracks, .. } => {
                let mut p = vec!["model.name".to_string(), "model.battery".to_string()];
                if !tracks.is_empty() {
                    p.push("track.path".to_string());
                }
                p
            }
        }
    }

    /// The members, in a fixed order.
    pub fn expand(&self) -> Result<Vec<Member>, LocError> {
        let members = match &self.design {
            Design::Grid(axes) => self.expand_grid(axes)?,
            Design::MonteCarlo {
                samples,
                seed,
                params,
            } => self.expand_monte_carlo(*samples, *seed, params),
            Design::Fidelity {
                models,
                batteries,
                tracks,
            } => self.expand_fidelity(models, batteries, tracks),
        };
        Ok(members)
    }

    fn expand_grid(&self, axes: &[Axis]) -> Result<Vec<Member>, LocError> {
        let total = axes
            .iter()
            .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
            .filter(|&n| n <= MAX_MEMBERS)
            .ok_or_else(|| {
                (
                    self.loc.clone(),
                    format!("the grid has more than {MAX_MEMBERS} members"),
                )
            })?;
        let width = total.to_string().len();
        let mut members = Vec::with_capacity(total);
        for index in 0..total {
            // Mixed-radix digits, the first axis slowest.
            let mut rest = index;
            let mut picks = vec![0; axes.len()];
            for (a, axis) in axes.iter().enumerate().rev() {
                picks[a] = rest % axis.values.len();
                rest /= axis.values.len();
            }
            let mut overrides = Vec::new();
            for (axis, &pick) in axes.iter().zip(&picks) {
                for path in &axis.paths {
                    overrides.push((path.clone(), axis.values[pick].clone(), axis.loc.clone()));
                }
            }
            // Named by the values it takes (`mesh-2.5-trapezoidal`), so that
            // a table of members reads without the manifest beside it.
            let labels: Vec<String> = axes
                .iter()
                .zip(&picks)
                .map(|(axis, &pick)| label(&axis.values[pick]))
                .collect();
            let name = format!("{}-{}", self.name, labels.join("-"));
            members.push(Member { name, overrides });
        }
        // Values with the same label (2.5 and "2.5") would collide: number them.
        let mut names: Vec<&str> = members.iter().map(|m| m.name.as_str()).collect();
        names.sort_unstable();
        if names.windows(2).any(|w| w[0] == w[1]) {
            for (i, m) in members.iter_mut().enumerate() {
                m.name = format!("{}-{:0width$}", self.name, i + 1);
            }
        }
        Ok(members)
    }

    fn expand_monte_carlo(&self, samples: usize, seed: u64, params: &[Sampled]) -> Vec<Member> {
        // One stream per parameter, keyed by its path (module docs of rng).
        let mut streams: Vec<SplitMix64> = params
            .iter()
            .map(|p| SplitMix64::stream(seed, &p.paths[0]))
            .collect();
        let width = samples.to_string().len();
        (0..samples)
            .map(|i| {
                let mut overrides = Vec::new();
                for (p, rng) in params.iter().zip(&mut streams) {
                    let x = match p.law {
                        Law::Uniform { low, high } => rng.uniform(low, high),
                        Law::Normal { mean, sd } => rng.normal(mean, sd),
                    };
                    for path in &p.paths {
                        overrides.push((path.clone(), Value::Float(x), p.loc.clone()));
                    }
                }
                Member {
                    name: format!("{}-{:0width$}", self.name, i + 1),
                    overrides,
                }
            })
            .collect()
    }

    fn expand_fidelity(
        &self,
        models: &[ModelChoice],
        batteries: &[bool],
        tracks: &[(String, Vec<Seg>)],
    ) -> Vec<Member> {
        let track_list: Vec<Option<&(String, Vec<Seg>)>> = if tracks.is_empty() {
            vec![None]
        } else {
            tracks.iter().map(Some).collect()
        };
        let loc = |k: &str| at(&self.loc, k);
        let mut members = Vec::new();
        for track in &track_list {
            for model in models {
                let options: &[bool] = if model.has_battery() {
                    batteries
                } else {
                    &[false]
                };
                for &battery in options {
                    let mut name = self.name.clone();
                    let mut overrides = Vec::new();
                    if let Some((path, tloc)) = track {
                        name.push('-');
                        name.push_str(&label(&Value::from(path.as_str())));
                        overrides.push((
                            "track.path".to_string(),
                            Value::from(path.as_str()),
                            tloc.clone(),
                        ));
                    }
                    name.push('-');
                    name.push_str(model.name());
                    if model.has_battery() {
                        name.push_str(if battery { "-on" } else { "-off" });
                    }
                    overrides.push((
                        "model.name".into(),
                        Value::from(model.name()),
                        loc("models"),
                    ));
                    overrides.push((
                        "model.battery".into(),
                        Value::from(if battery { "on" } else { "off" }),
                        loc("battery"),
                    ));
                    members.push(Member { name, overrides });
                }
            }
        }
        members
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> Result<EnsembleSpec, LocError> {
        let v: Table = toml::from_str(text).unwrap();
        parse_all(&v["ensemble"]).map(|mut s| s.remove(0))
    }

    #[test]
    fn grid_is_a_cartesian_product_first_axis_slowest() {
        let s = spec(
            r#"[[ensemble]]
            kind = "grid"
            name = "g"
            "car.a.x" = [1, 2, 3]
            "car.b.y" = { values = [10.0, 20.0], also = ["car.c.y"] }
            "#,
        )
        .unwrap();
        let m = s.expand().unwrap();
        assert_eq!(m.len(), 6);
        assert_eq!(m[0].name, "g-1-10");
        assert_eq!(m[5].name, "g-3-20");
        let vals: Vec<(i64, f64)> = m
            .iter()
            .map(|m| {
                (
                    m.overrides[0].1.as_integer().unwrap(),
                    m.overrides[1].1.as_float().unwrap(),
                )
            })
            .collect();
        assert_eq!(
            vals,
            [
                (1, 10.0),
                (1, 20.0),
                (2, 10.0),
                (2, 20.0),
                (3, 10.0),
                (3, 20.0)
            ]
        );
        // The linked path gets the same value.
        assert_eq!(m[1].overrides[2].0, "car.c.y");
        assert_eq!(m[1].overrides[2].1, Value::Float(20.0));
    }

    #[test]
    fn single_axis_members_are_named_by_value() {
        let s = spec("[ensemble]\nkind = \"grid\"\nname = \"mesh\"\n\"mesh.ds_m\" = [10, 5, 2.5]")
            .unwrap();
        let names: Vec<String> = s.expand().unwrap().into_iter().map(|m| m.name).collect();
        assert_eq!(names, ["mesh-10", "mesh-5", "mesh-2.5"]);
    }

    #[test]
    fn monte_carlo_is_reproducible_and_extends() {
        let text = |n: usize| {
            format!(
                "[ensemble]\nkind = \"monte-carlo\"\nsamples = {n}\nseed = 7\n\
                 \"car.a.mu\" = {{ dist = \"normal\", mean = 1.05, sd = 0.02 }}\n\
                 \"car.b.p\" = {{ dist = \"uniform\", low = 1.0, high = 2.0 }}"
            )
        };
        let a = spec(&text(5)).unwrap().expand().unwrap();
        let b = spec(&text(5)).unwrap().expand().unwrap();
        let c = spec(&text(8)).unwrap().expand().unwrap();
        assert_eq!(a, b);
        assert_eq!(c.len(), 8);
        assert_eq!(a[..], c[..5]);
        assert_eq!(a[0].name, "monte-carlo-1");
        for m in &c {
            let p = m.overrides[1].1.as_float().unwrap();
            assert!((1.0..2.0).contains(&p));
        }
        let other_seed = spec(&text(5).replace("seed = 7", "seed = 8"))
            .unwrap()
            .expand()
            .unwrap();
        assert_ne!(a, other_seed);
    }

    #[test]
    fn fidelity_runs_the_point_mass_once() {
        let s = spec("[ensemble]\nkind = \"fidelity\"\nmodels = [\"pm\", \"st-ce\", \"st-dq\"]")
            .unwrap();
        let names: Vec<String> = s.expand().unwrap().into_iter().map(|m| m.name).collect();
        assert_eq!(
            names,
            [
                "fidelity-pm",
                "fidelity-st-ce-on",
                "fidelity-st-ce-off",
                "fidelity-st-dq-on",
                "fidelity-st-dq-off"
            ]
        );
        let s = spec(
            "[ensemble]\nkind = \"fidelity\"\nmodels = [\"st-dq\"]\nbattery = [\"on\"]\ntracks = [\"a/Mugello.kappa.csv\", \"b/Spa.csv\"]",
        )
        .unwrap();
        let names: Vec<String> = s.expand().unwrap().into_iter().map(|m| m.name).collect();
        assert_eq!(
            names,
            ["fidelity-mugello-st-dq-on", "fidelity-spa-st-dq-on"]
        );
    }

    #[test]
    fn errors_name_the_field() {
        let cases = [
            (
                "kind = \"grid\"\n\"car.a\" = []",
                "\"car.a\"",
                "an empty list",
            ),
            ("kind = \"grid\"", "", "at least one parameter"),
            ("kind = \"grd\"", "kind", "unknown ensemble kind `grd`"),
            (
                "kind = \"grid\"\nsmaples = 3",
                "smaples",
                "unknown field `smaples`",
            ),
            (
                "kind = \"monte-carlo\"\nsamples = 3\n\"car.a\" = { dist = \"normal\", mean = 1, sd = 1 }",
                "",
                "missing field `seed`",
            ),
            (
                "kind = \"monte-carlo\"\nsamples = 0\nseed = 1",
                "samples",
                "number of samples",
            ),
            (
                "kind = \"monte-carlo\"\nsamples = 2\nseed = 1\n\"car.a\" = { dist = \"normal\", mean = 1, sd = -1 }",
                "sd",
                "must be >= 0",
            ),
            (
                "kind = \"monte-carlo\"\nsamples = 2\nseed = 1\n\"car.a\" = { dist = \"uniform\", low = 2, high = 1 }",
                "high",
                "greater than low",
            ),
            (
                "kind = \"monte-carlo\"\nsamples = 2\nseed = 1\n\"car.a\" = { dist = \"beta\" }",
                "dist",
                "expected dist",
            ),
            (
                "kind = \"monte-carlo\"\nsamples = 2\nseed = 1\n\"car.a\" = { dist = \"normal\", mean = 1, sd = 1, mu = 2 }",
                "mu",
                "unknown field `mu`",
            ),
            (
                "kind = \"fidelity\"\nmodels = []",
                "models",
                "an empty list",
            ),
            (
                "kind = \"fidelity\"\nmodels = [\"st-x\"]",
                "models",
                "unknown model",
            ),
            (
                "kind = \"fidelity\"\n\"car.a\" = [1]",
                "car.a",
                "unknown field `car.a`",
            ),
        ];
        for (body, field, message) in cases {
            let (loc, msg) = spec(&format!("[ensemble]\n{body}")).unwrap_err();
            let last = loc.last().and_then(|s| match s {
                Seg::Key(k) => Some(k.as_str()),
                Seg::Index(_) => None,
            });
            let last = if loc.len() == 1 {
                ""
            } else {
                last.unwrap_or("")
            };
            assert_eq!(last, field.trim_matches('"'), "{body}: {msg}");
            assert!(msg.contains(message), "{body}: {msg}");
        }
    }
}
