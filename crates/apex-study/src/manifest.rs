//! The manifest file as written (serde, `deny_unknown_fields`) and the
//! settable part of a case ([`Config`]).
//!
//! Every value that reaches a case goes through [`Config::set`], whether it
//! comes from the top-level sections, a `[[case]]` or an ensemble axis, so
//! a value is checked the same way wherever it is written. The schema is
//! documented in the crate docs and in `experiments/README.md`.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use serde::Deserialize;
use toml::{Table, Value};

use crate::case::{Case, ModelChoice, Stage};
use apex_lap::overrides::{flatten, set_path, split_path};

/// The paths of the fixed sections, for messages.
pub(crate) const KNOWN_PATHS: &str = "track.path, mesh.ds_m, mesh.scheme, model.name, \
     model.battery, model.homotopy, strategy.<field>, solver.<option> or car.<component>.<parameter>";

/// The fields of `[strategy]` (apex_lap::Strategy).
const STRATEGY_FIELDS: &str = "laps, soc_start, soc_end, engine_energy_per_lap_mj, \
     deploy_per_lap_mj, engine_efficiency";

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawManifest {
    pub experiment: RawExperiment,
    pub track: RawTrack,
    pub mesh: RawMesh,
    pub model: RawModel,
    #[serde(default)]
    pub solver: Table,
    #[serde(default)]
    pub car: Table,
    #[serde(default)]
    pub strategy: Table,
    #[serde(default)]
    pub case: Vec<RawCase>,
    #[serde(default)]
    pub ensemble: Option<Value>,
    #[serde(default)]
    pub output: RawOutput,
}

/// `[output]`: optional result files beyond the trajectory and the record.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawOutput {
    /// Compute each case's lap-time sensitivities and write
    /// `cases/<case>/sensitivities.json` and `sensitivities.md`.
    #[serde(default)]
    pub sensitivities: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawExperiment {
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub baseline: Option<String>,
    /// Markdown appended to `summary.md` (e.g. why results differ from a
    /// publication).
    #[serde(default)]
    pub notes: String,
    #[serde(default)]
    pub published: Option<RawPublished>,
}

/// Published lap times to compare with, by case name.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPublished {
    pub source: String,
    pub lap_time_s: std::collections::BTreeMap<String, f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTrack {
    pub path: Value,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawMesh {
    pub ds_m: Value,
    #[serde(default)]
    pub scheme: Option<Value>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawModel {
    pub name: Value,
    #[serde(default)]
    pub battery: Option<Value>,
    #[serde(default)]
    pub homotopy: Option<Value>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCase {
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub reference: Option<String>,
    #[serde(default)]
    pub warm_start: Option<bool>,
    #[serde(default)]
    pub track: Option<Table>,
    #[serde(default)]
    pub mesh: Option<Table>,
    #[serde(default)]
    pub model: Option<Table>,
    #[serde(default)]
    pub solver: Option<Table>,
    #[serde(default)]
    pub car: Option<Table>,
    #[serde(default)]
    pub strategy: Option<Table>,
}

impl RawCase {
    /// The case's overrides as (path, value), `model.name` first so that a
    /// new model's default homotopy can be overridden in the same case.
    pub fn overrides(&self) -> Vec<(String, Value)> {
        let mut out = Vec::new();
        for (section, table) in [
            ("track", &self.track),
            ("mesh", &self.mesh),
            ("model", &self.model),
            ("solver", &self.solver),
            ("car", &self.car),
            ("strategy", &self.strategy),
        ] {
            if let Some(t) = table {
                for (path, value) in flatten(t) {
                    out.push((format!("{section}.{}", path.join(".")), value));
                }
            }
        }
        model_name_first(&mut out);
        out
    }
}

/// Moves `model.name` overrides to the front (stable otherwise).
pub(crate) fn model_name_first<T>(overrides: &mut [(String, T)]) {
    overrides.sort_by_key(|(p, _)| p != "model.name");
}

/// The settable part of a case, before defaults are resolved.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Config {
    pub track: PathBuf,
    pub ds_m: f64,
    pub scheme: String,
    pub model: ModelChoice,
    pub battery: Option<bool>,
    pub homotopy: Option<Vec<Stage>>,
    pub solver: Table,
    pub car: Table,
    pub strategy: apex_lap::Strategy,
}

impl Config {
    /// A config to be filled by [`Config::set`] (every required field is
    /// required by the manifest's serde structs).
    pub fn empty() -> Self {
        Self {
            track: PathBuf::new(),
            ds_m: f64::NAN,
            scheme: apex_ocp::Scheme::default().name().to_string(),
            model: ModelChoice::parse("st-dq").unwrap(),
            battery: None,
            homotopy: None,
            solver: Table::new(),
            car: Table::new(),
            strategy: apex_lap::Strategy::default(),
        }
    }

    /// Sets the parameter at `path`; the error says what was expected.
    /// Relative track paths are resolved against `dir`.
    pub fn set(&mut self, path: &str, value: &Value, dir: &Path) -> Result<(), String> {
        let parts = split_path(path)?;
        match parts.as_slice() {
            ["track", "path"] => {
                let raw = value
                    .as_str()
                    .ok_or_else(|| expected("a file path (string)", value))?;
                let resolved = dir.join(raw);
                if !resolved.is_file() {
                    return Err(format!(
                        "no such track file `{raw}` (looked for {}; paths are relative to the manifest)",
                        resolved.display()
                    ));
                }
                self.track = resolved;
            }
            ["mesh", "ds_m"] => {
                let ds = number(value).ok_or_else(|| expected("a mesh step in metres", value))?;
                if !(ds.is_finite() && ds > 0.0) {
                    return Err(format!("the mesh step must be > 0 m, got {ds}"));
                }
                self.ds_m = ds;
            }
            ["mesh", "scheme"] => {
                let s = value
                    .as_str()
                    .ok_or_else(|| expected("a scheme name (string)", value))?;
                let scheme = apex_ocp::Scheme::from_str(s)?;
                self.scheme = scheme.name().to_string();
            }
            ["model", "name"] => {
                let s = value
                    .as_str()
                    .ok_or_else(|| expected("a model name", value))?;
                let model = ModelChoice::parse(s).map_err(|e| e.to_string())?;
                if model != self.model {
                    self.homotopy = None;
                }
                self.model = model;
            }
            ["model", "battery"] => {
                self.battery = Some(match value {
                    Value::String(s) if s == "on" => true,
                    Value::String(s) if s == "off" => false,
                    Value::Boolean(b) => *b,
                    other => return Err(expected("\"on\" or \"off\"", other)),
                });
            }
            ["model", "homotopy"] => {
                let items = value
                    .as_array()
                    .ok_or_else(|| expected("a list of stage names", value))?;
                if items.is_empty() {
                    return Err(
                        "an empty homotopy: give at least the model, e.g. [\"st-dq\"]".into(),
                    );
                }
                let mut stages = Vec::new();
                for item in items {
                    let stage = item
                        .as_str()
                        .ok_or_else(|| format!("expected a stage name, got {item}"))
                        .and_then(|s| Stage::parse(s).map_err(|e| e.to_string()))?;
                    if stages.contains(&stage) {
                        return Err(format!("the stage `{stage}` appears twice"));
                    }
                    stages.push(stage);
                }
                self.homotopy = Some(stages);
            }
            ["solver", rest @ ..] | ["car", rest @ ..] => {
                let table = if parts[0] == "solver" {
                    &mut self.solver
                } else {
                    &mut self.car
                };
                if rest.is_empty() {
                    let t = value
                        .as_table()
                        .ok_or_else(|| expected("a table of parameters", value))?;
                    for (p, v) in flatten(t) {
                        let p: Vec<&str> = p.iter().map(String::as_str).collect();
                        set_path(table, &p, v)?;
                    }
                } else {
                    set_path(table, rest, value.clone())?;
                }
            }
            ["strategy", field] => self.set_strategy(field, value)?,
            _ => {
                return Err(format!(
                    "unknown parameter path `{path}`, expected {KNOWN_PATHS}"
                ));
            }
        }
        Ok(())
    }

    /// Sets one field of `[strategy]`, checked as `apex solve` checks its flag.
    fn set_strategy(&mut self, field: &str, value: &Value) -> Result<(), String> {
        let mut s = self.strategy.clone();
        let energy = |v: &Value| number(v).ok_or_else(|| expected("an energy in MJ", v));
        match field {
            "laps" => {
                s.laps = value
                    .as_integer()
                    .and_then(|n| u32::try_from(n).ok())
                    .ok_or_else(|| expected("a number of laps >= 1", value))?;
            }
            "soc_start" => {
                s.soc_start =
                    Some(number(value).ok_or_else(|| expected("a fraction of Q_max", value))?);
            }
            "soc_end" => {
                s.soc_end = match value {
                    Value::String(v) if v == "free" => apex_lap::SocEnd::Free,
                    Value::String(v) if v == "sustain" => apex_lap::SocEnd::Sustain,
                    v => apex_lap::SocEnd::Given(number(v).ok_or_else(|| {
                        expected("a fraction of Q_max, \"free\" or \"sustain\"", v)
                    })?),
                };
            }
            "engine_energy_per_lap_mj" => s.engine_energy_per_lap_mj = Some(energy(value)?),
            "deploy_per_lap_mj" => s.deploy_per_lap_mj = Some(energy(value)?),
            "engine_efficiency" => {
                s.engine_efficiency =
                    Some(number(value).ok_or_else(|| expected("an efficiency", value))?);
            }
            other => {
                return Err(format!(
                    "unknown strategy field `{other}`, expected one of {STRATEGY_FIELDS}"
                ));
            }
        }
        s.check("strategy").map_err(|e| e.message)?;
        self.strategy = s;
        Ok(())
    }

    /// Resolves the defaults into a [`Case`]; the error is (field, message).
    pub fn finish(&self, name: &str) -> Result<Case, (String, String)> {
        let battery = match self.battery {
            None => self.model.has_battery(),
            Some(true) if !self.model.has_battery() => {
                return Err((
                    "model.battery".into(),
                    format!(
                        "the model `{}` has no battery (spec section 8): set model.battery = \"off\" or choose a model with one",
                        self.model
                    ),
                ));
            }
            Some(b) => b,
        };
        let homotopy = match &self.homotopy {
            None => self.model.default_homotopy(),
            Some(h) => {
                if h.last() != Some(&Stage::Model(self.model.clone())) {
                    let names: Vec<String> = h.iter().map(|s| s.name()).collect();
                    return Err((
                        "model.homotopy".into(),
                        format!(
                            "must end with the model being solved, `{}`; got [{}]",
                            self.model,
                            names.join(", ")
                        ),
                    ));
                }
                h.clone()
            }
        };
        Ok(Case {
            name: name.to_string(),
            track: self.track.clone(),
            car: self.car.clone(),
            model: self.model.clone(),
            battery,
            ds_m: self.ds_m,
            scheme: self.scheme.clone(),
            solver: self.solver.clone(),
            homotopy,
            strategy: self.strategy.clone(),
            warm_start_from: None,
        })
    }
}

/// A TOML number as `f64` (integers accepted).
pub(crate) fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Integer(i) => Some(*i as f64),
        Value::Float(f) => Some(*f),
        _ => None,
    }
}

fn expected(what: &str, got: &Value) -> String {
    format!("expected {what}, got a {} ({got})", got.type_str())
}

/// Whether a name can be a directory name on every platform.
pub(crate) fn check_name(name: &str) -> Result<(), String> {
    let ok = !name.is_empty()
        && name.len() <= 120
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.' | '='));
    if ok {
        Ok(())
    } else {
        Err(format!(
            "`{name}` is not a valid name: use letters, digits, `-`, `_`, `.` and `=` (not first), at most 120 characters"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
    }

    fn cfg() -> Config {
        let mut c = Config::empty();
        c.set("track.path", &Value::from("Cargo.toml"), &dir())
            .unwrap();
        c.set("mesh.ds_m", &Value::Integer(5), &dir()).unwrap();
        c
    }

    #[test]
    fn values_are_checked_by_path() {
        let mut c = cfg();
        let d = dir();
        assert_eq!(c.ds_m, 5.0);
        let e = c.set("mesh.ds_m", &Value::Float(-1.0), &d).unwrap_err();
        assert!(e.contains("must be > 0"), "{e}");
        let e = c.set("mesh.ds_m", &Value::from("x"), &d).unwrap_err();
        assert!(
            e.contains("expected a mesh step in metres, got a string"),
            "{e}"
        );
        let e = c.set("mesh.scheme", &Value::from("rk4"), &d).unwrap_err();
        assert!(e.contains("hermite-simpson"), "{e}");
        c.set("mesh.scheme", &Value::from("hs"), &d).unwrap();
        assert_eq!(c.scheme, "hermite-simpson");
        let e = c.set("model.name", &Value::from("st-x"), &d).unwrap_err();
        assert!(
            e.contains("st-x") && e.contains("pm, st, st-ce, st-dq"),
            "{e}"
        );
        let e = c.set("mesh.dsm", &Value::Float(1.0), &d).unwrap_err();
        assert!(e.contains("unknown parameter path `mesh.dsm`"), "{e}");
        let e = c
            .set("track.path", &Value::from("nope.csv"), &d)
            .unwrap_err();
        assert!(e.contains("no such track file `nope.csv`"), "{e}");
        c.set("car.battery.capacity_ah", &Value::Float(20.0), &d)
            .unwrap();
        assert_eq!(c.car["battery"]["capacity_ah"], Value::Float(20.0));
        c.set("solver.tol", &Value::Float(1e-6), &d).unwrap();
        assert_eq!(c.solver["tol"], Value::Float(1e-6));
    }

    #[test]
    fn defaults_follow_the_model() {
        let mut c = cfg();
        let case = c.finish("a").unwrap();
        assert!(case.battery);
        assert_eq!(case.homotopy.len(), 4);
        c.set("model.name", &Value::from("pm"), &dir()).unwrap();
        let case = c.finish("a").unwrap();
        assert!(!case.battery);
        c.set("model.battery", &Value::from("on"), &dir()).unwrap();
        let (field, msg) = c.finish("a").unwrap_err();
        assert_eq!(field, "model.battery");
        assert!(msg.contains("no battery"), "{msg}");
        let mut c = cfg();
        let h = Value::Array(vec!["qss".into(), "pm".into()]);
        c.set("model.homotopy", &h, &dir()).unwrap();
        let (field, _) = c.finish("a").unwrap_err();
        assert_eq!(field, "model.homotopy");
        // A new model drops a homotopy written for the old one.
        c.set("model.name", &Value::from("pm"), &dir()).unwrap();
        assert!(c.finish("a").is_ok());
    }

    #[test]
    fn strategy_fields_are_checked_as_the_cli_checks_them() {
        let mut c = cfg();
        let d = dir();
        c.set("strategy.laps", &Value::Integer(3), &d).unwrap();
        c.set("strategy.soc_end", &Value::from("free"), &d).unwrap();
        c.set("strategy.soc_start", &Value::Float(0.9), &d).unwrap();
        c.set("strategy.engine_energy_per_lap_mj", &Value::Integer(10), &d)
            .unwrap();
        let case = c.finish("a").unwrap();
        assert_eq!(case.strategy.laps, 3);
        assert_eq!(case.strategy.soc_end, apex_lap::SocEnd::Free);
        assert_eq!(case.strategy.engine_energy_per_lap_mj, Some(10.0));
        for (path, value, says) in [
            ("strategy.laps", Value::Integer(0), "at least 1 lap"),
            ("strategy.soc_start", Value::Float(1.5), "fraction of Q_max"),
            ("strategy.soc_end", Value::from("empty"), "\"free\""),
            (
                "strategy.deploy_per_lap_mj",
                Value::Float(0.0),
                "positive energy",
            ),
            (
                "strategy.budget",
                Value::Float(1.0),
                "unknown strategy field",
            ),
        ] {
            let e = c.set(path, &value, &d).unwrap_err();
            assert!(e.contains(says), "{path}: {e}");
        }
        assert_eq!(c.strategy.laps, 3, "a rejected value changes nothing");
    }

    #[test]
    fn names_are_directory_safe() {
        assert!(check_name("battery-off").is_ok());
        assert!(check_name("ds=2.5").is_ok());
        assert!(check_name("").is_err());
        assert!(check_name("../x").is_err());
        assert!(check_name(".hidden").is_err());
    }
}
