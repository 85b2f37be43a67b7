//! Result directories that grow case by case: interrupted runs keep what
//! they finished, resume where they stopped, and shards of one ensemble
//! (`--shard I/N`, processes or cluster nodes) write into one directory
//! that [`assemble`] turns into the summary.
//!
//! Layout (beside the files of [`crate::output`]):
//!
//! ```text
//! <out>/apex-run.json                 the resolved manifest: its hash, every case's
//!                                     resolved parameters and hash (RunMarker)
//! <out>/manifest.toml                 a copy of the manifest
//! <out>/cases/<case>/result.json      the case's outcome (CaseRecord), written when it ends
//! <out>/cases/<case>/trajectory.csv   its trajectory (before result.json)
//! <out>/cases/<case>/sensitivities.json, sensitivities.md
//!                                     with `[output] sensitivities` (before result.json)
//! <out>/runs/<run|shard-I-of-N>.json  wall time, threads and runner of each invocation
//! <out>/summary.json, summary.md, plots/, cases/<case>/*.png|svg
//!                                     built from the files above by assemble()
//! ```
//!
//! Every file is written to a hidden temporary file in its directory
//! (`.<name>.tmp-<pid>-<n>`), flushed to the device (`fsync`) and renamed
//! into place, so a file under its own name is always complete. A case's
//! `result.json` is renamed after its trajectory: a case counts as done
//! when its `result.json` is there, names this manifest and the
//! trajectory it lists exists. A process killed outright may leave a
//! hidden temporary file; the next run, resume or merge on the directory
//! removes those of processes that are gone. Duplicates (cases posing an
//! earlier case's problem) have no `result.json`: [`assemble`] gives them
//! their original's outcome.
//!
//! Records hold every number with its exact value (JSON numbers written
//! as the shortest decimal that reads back to the same bits, non-finite
//! values as strings), and trajectories are read back bit for bit, so a
//! summary assembled from the files equals the one of an uninterrupted
//! run to the last bit.

use std::collections::{BTreeMap, HashMap};
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use serde::{Deserialize, Serialize};

use crate::case::{CaseOutcome, StageOutcome, Status};
use crate::error::StudyError;
use crate::execute::{CaseSink, RunReport};
use crate::output::{
    SENSITIVITIES_JSON, SENSITIVITIES_MD, results_dir, sync_dir, trajectory_bytes, write_atomic,
    write_sensitivities,
};
use crate::shape::LapShape;
use crate::shard::Shard;
use crate::study::{Role, Study};
use crate::summary::{Summary, trajectory_path};
use apex_lap::sensitivity::SensitivityReport;

/// The file that makes a directory an apex result directory.
pub const MARKER: &str = "apex-run.json";
/// A case's outcome, under `cases/<case>/`.
pub const RECORD: &str = "result.json";
const FORMAT: &str = "apex-run 1";
const RECORD_FORMAT: &str = "apex-case 1";
/// Most differences listed when two manifests are compared.
const MAX_DIFFS: usize = 12;

/// `s` in backticks, with control characters, quotes and non-printing
/// characters escaped and long text elided: safe to print to a terminal
/// whatever a file held.
pub fn quote(s: &str) -> String {
    format!("`{}`", escape(s, 80))
}

/// `s` with control and other non-printing characters escaped (`\0`,
/// `\u{1b}`), at most `max` characters of it (then `...`).
pub fn escape(s: &str, max: usize) -> String {
    let mut out = String::new();
    for (n, c) in s.chars().enumerate() {
        if n == max {
            out.push_str("...");
            break;
        }
        if c.is_control()
            || matches!(c, '\u{200b}'..='\u{200f}' | '\u{2028}'..='\u{202e}' | '\u{feff}')
        {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

// ---------------------------------------------------------------------------
// Exact numbers

/// An `f64` that survives JSON: finite values as numbers (the shortest
/// decimal that reads back to the same bits), others as `"NaN"`, `"inf"`,
/// `"-inf"`.
#[derive(Clone, Copy, Debug)]
pub struct F64(pub f64);

impl Serialize for F64 {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let x = self.0;
        if x.is_finite() {
            s.serialize_f64(x)
        } else if x.is_nan() {
            s.serialize_str("NaN")
        } else if x > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }
}

impl<'de> Deserialize<'de> for F64 {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = F64;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a number, \"NaN\", \"inf\" or \"-inf\"")
            }
            fn visit_f64<E>(self, v: f64) -> Result<F64, E> {
                Ok(F64(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<F64, E> {
                Ok(F64(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> Result<F64, E> {
                Ok(F64(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<F64, E> {
                match v {
                    "NaN" => Ok(F64(f64::NAN)),
                    "inf" => Ok(F64(f64::INFINITY)),
                    "-inf" => Ok(F64(f64::NEG_INFINITY)),
                    other => Err(E::custom(format!("not a number: {}", quote(other)))),
                }
            }
        }
        d.deserialize_any(V)
    }
}

fn f(x: f64) -> F64 {
    F64(x)
}

fn fo(x: Option<f64>) -> Option<F64> {
    x.map(F64)
}

fn uo(x: Option<F64>) -> Option<f64> {
    x.map(|v| v.0)
}

// ---------------------------------------------------------------------------
// Records

/// `apex-run.json`: what the directory's results were computed from.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunMarker {
    /// `apex-run 1`.
    pub format: String,
    /// Version of apex-study that created the directory.
    pub apex_version: String,
    /// Experiment name.
    pub experiment: String,
    /// The manifest file as given on the command line.
    pub manifest: String,
    /// The current directory of that command (relative paths of the
    /// manifest are relative to it).
    pub cwd: PathBuf,
    /// Hash of [`RunMarker::resolved`] (`fnv1a64:<hex>`).
    pub manifest_hash: String,
    /// The resolved manifest.
    pub resolved: Resolved,
}

/// A study as resolved from its manifest: what decides its results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Resolved {
    /// Experiment-level settings, `key = value`.
    pub experiment: Vec<String>,
    /// Every case in order.
    pub cases: Vec<ResolvedCase>,
}

/// One resolved case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResolvedCase {
    /// Case name.
    pub name: String,
    /// Hash of `fields`.
    pub hash: String,
    /// `path = value`, every parameter that decides the case's outcome and
    /// its place in the summary (the track file by its canonical path and
    /// the hash of its contents).
    pub fields: Vec<String>,
}

/// `cases/<case>/result.json`: one case's outcome.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CaseRecord {
    /// `apex-case 1`.
    pub format: String,
    /// Case name.
    pub case: String,
    /// The manifest hash of the run that wrote it.
    pub manifest_hash: String,
    /// The case's own hash ([`ResolvedCase::hash`]).
    pub case_hash: String,
    /// Who wrote it (`run`, `shard-1-of-4`).
    pub written_by: String,
    /// `converged`, `acceptable` or `failed`.
    pub status: String,
    /// Why it failed.
    pub reason: Option<String>,
    /// Whether it got its reference's outcome as a warm start.
    pub warm_started: bool,
    /// Lap time \[s\].
    pub lap_time_s: Option<F64>,
    /// Objective \[s\].
    pub objective: Option<F64>,
    /// Solver iterations.
    pub iterations: u32,
    /// Solve wall time \[s\].
    pub solve_time_s: F64,
    /// Mesh nodes.
    pub n_nodes: usize,
    /// NLP variables.
    pub n_variables: usize,
    /// NLP constraints.
    pub n_constraints: usize,
    /// Largest constraint violation.
    pub max_violation: Option<F64>,
    /// Homotopy stages.
    pub stages: Vec<StageRecord>,
    /// Control zig-zag measures.
    pub zigzag: Vec<(String, F64)>,
    /// Lap shape.
    pub shape: Option<ShapeRecord>,
    /// Lap times, states of charge, energies and budgets (models with an
    /// engine).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy: Option<apex_lap::EnergyReport>,
    /// Runner's remarks.
    pub notes: Vec<String>,
    /// The trajectory file, if the case has one.
    pub trajectory: Option<TrajectoryRecord>,
}

/// A [`StageOutcome`] with exact numbers.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct StageRecord {
    pub name: String,
    pub status: String,
    pub reason: Option<String>,
    pub iterations: u32,
    pub time_s: F64,
    pub lap_time_s: Option<F64>,
    pub function_time_s: Option<F64>,
    pub linear_algebra_time_s: Option<F64>,
}

/// A [`LapShape`] with exact numbers.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct ShapeRecord {
    pub battery_discharge_limit: Option<F64>,
    pub battery_charge_limit: Option<F64>,
    pub battery_in_between: Option<F64>,
    pub soc_start: F64,
    pub soc_end: F64,
    pub soc_range: (F64, F64),
    pub braking_adherence_limited: F64,
    pub accelerating_power_limited: F64,
    pub accelerating_adherence_limited: F64,
}

/// What is needed to read a trajectory back exactly.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TrajectoryRecord {
    /// The file, relative to the result directory.
    pub file: String,
    /// Rows (nodes).
    pub rows: usize,
    /// Columns.
    pub columns: usize,
    /// Names of the model's controls.
    pub controls: Vec<String>,
    /// The trajectory's objective \[s\].
    pub objective: F64,
}

/// `runs/<label>.json`: one invocation's (or, resumed, several
/// invocations') wall time.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunRecord {
    /// `run` or `shard-I-of-N`.
    pub label: String,
    /// The manifest hash.
    pub manifest_hash: String,
    /// Worker threads.
    pub threads: usize,
    /// Wall time of the solves, summed over resumed invocations \[s\].
    pub wall_time_s: F64,
    /// Cases written.
    pub written: usize,
    /// The runner's description.
    pub runner: String,
}

fn status_of(name: &str, reason: Option<&String>) -> Status {
    match name {
        "converged" => Status::Converged,
        "acceptable" => Status::Acceptable,
        _ => Status::Failed(reason.cloned().unwrap_or_default()),
    }
}

impl CaseRecord {
    fn new(
        name: &str,
        hashes: (&str, &str),
        written_by: &str,
        outcome: &CaseOutcome,
        warm_started: bool,
    ) -> Self {
        CaseRecord {
            format: RECORD_FORMAT.into(),
            case: name.into(),
            manifest_hash: hashes.0.into(),
            case_hash: hashes.1.into(),
            written_by: written_by.into(),
            status: outcome.status.name().into(),
            reason: outcome.status.reason().map(str::to_string),
            warm_started,
            lap_time_s: fo(outcome.lap_time_s),
            objective: fo(outcome.objective),
            iterations: outcome.iterations,
            solve_time_s: f(outcome.solve_time_s),
            n_nodes: outcome.n_nodes,
            n_variables: outcome.n_variables,
            n_constraints: outcome.n_constraints,
            max_violation: fo(outcome.max_violation),
            stages: outcome
                .stages
                .iter()
                .map(|s| StageRecord {
                    name: s.name.clone(),
                    status: s.status.name().into(),
                    reason: s.status.reason().map(str::to_string),
                    iterations: s.iterations,
                    time_s: f(s.time_s),
                    lap_time_s: fo(s.lap_time_s),
                    function_time_s: fo(s.function_time_s),
                    linear_algebra_time_s: fo(s.linear_algebra_time_s),
                })
                .collect(),
            zigzag: outcome
                .zigzag
                .iter()
                .map(|(c, v)| (c.clone(), f(*v)))
                .collect(),
            shape: outcome.shape.as_ref().map(|s| ShapeRecord {
                battery_discharge_limit: fo(s.battery_discharge_limit),
                battery_charge_limit: fo(s.battery_charge_limit),
                battery_in_between: fo(s.battery_in_between),
                soc_start: f(s.soc_start),
                soc_end: f(s.soc_end),
                soc_range: (f(s.soc_range.0), f(s.soc_range.1)),
                braking_adherence_limited: f(s.braking_adherence_limited),
                accelerating_power_limited: f(s.accelerating_power_limited),
                accelerating_adherence_limited: f(s.accelerating_adherence_limited),
            }),
            energy: outcome.energy.clone(),
            notes: outcome.notes.clone(),
            trajectory: outcome.trajectory.as_ref().map(|t| TrajectoryRecord {
                file: trajectory_path(name),
                rows: t.len(),
                columns: t.names.len(),
                controls: t.controls.clone(),
                objective: f(t.objective),
            }),
        }
    }

    /// The outcome, without trajectory and warm start.
    fn outcome(&self) -> CaseOutcome {
        let mut o = CaseOutcome::failed("");
        o.status = status_of(&self.status, self.reason.as_ref());
        o.lap_time_s = uo(self.lap_time_s);
        o.objective = uo(self.objective);
        o.iterations = self.iterations;
        o.solve_time_s = self.solve_time_s.0;
        o.n_nodes = self.n_nodes;
        o.n_variables = self.n_variables;
        o.n_constraints = self.n_constraints;
        o.max_violation = uo(self.max_violation);
        o.stages = self
            .stages
            .iter()
            .map(|s| StageOutcome {
                name: s.name.clone(),
                status: status_of(&s.status, s.reason.as_ref()),
                iterations: s.iterations,
                time_s: s.time_s.0,
                lap_time_s: uo(s.lap_time_s),
                function_time_s: uo(s.function_time_s),
                linear_algebra_time_s: uo(s.linear_algebra_time_s),
            })
            .collect();
        o.zigzag = self.zigzag.iter().map(|(c, v)| (c.clone(), v.0)).collect();
        o.shape = self.shape.as_ref().map(|s| LapShape {
            battery_discharge_limit: uo(s.battery_discharge_limit),
            battery_charge_limit: uo(s.battery_charge_limit),
            battery_in_between: uo(s.battery_in_between),
            soc_start: s.soc_start.0,
            soc_end: s.soc_end.0,
            soc_range: (s.soc_range.0.0, s.soc_range.1.0),
            braking_adherence_limited: s.braking_adherence_limited.0,
            accelerating_power_limited: s.accelerating_power_limited.0,
            accelerating_adherence_limited: s.accelerating_adherence_limited.0,
        });
        o.energy = self.energy.clone();
        o.notes = self.notes.clone();
        o
    }
}

fn to_json<T: Serialize>(v: &T) -> Vec<u8> {
    // Plain data with string keys: serialising cannot fail.
    let mut s = serde_json::to_string_pretty(v).unwrap_or_default();
    s.push('\n');
    s.into_bytes()
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<Option<T>, String> {
    let text = match fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("reading {}: {e}", path.display())),
    };
    serde_json::from_str(&text).map(Some).map_err(|e| {
        format!(
            "{}: not a valid apex record: {}",
            path.display(),
            escape(&e.to_string(), 200)
        )
    })
}

// ---------------------------------------------------------------------------
// Resolving a study

/// FNV-1a, 64 bits, as `fnv1a64:<hex>`: a content hash to compare results
/// and manifests by (the fields themselves are kept beside it and compared
/// too).
fn hash_lines<'a>(lines: impl IntoIterator<Item = &'a str>) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for line in lines {
        for b in line.bytes().chain([b'\n']) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("fnv1a64:{h:016x}")
}

fn flatten_table(prefix: &str, t: &toml::Table, out: &mut Vec<String>) {
    for (k, v) in t {
        let path = format!("{prefix}.{k}");
        match v {
            toml::Value::Table(inner) => flatten_table(&path, inner, out),
            other => out.push(format!("{path} = {other}")),
        }
    }
}

/// Resolves a study: every case's parameters (tracks by canonical path and
/// content hash), the experiment's settings, and their hashes.
pub fn resolve(study: &Study) -> Resolved {
    let mut experiment = vec![
        format!("experiment.name = {:?}", study.name),
        format!("experiment.description = {:?}", study.description),
        format!("experiment.notes = {:?}", study.notes),
        format!("experiment.baseline = {:?}", study.baseline().case.name),
    ];
    // Only when on, so that hashes of results written before `[output]`
    // existed still match; a resume that turns it on is refused.
    if study.sensitivities {
        experiment.push("output.sensitivities = true".to_string());
    }
    if let Some(p) = &study.published {
        experiment.push(format!("experiment.published.source = {:?}", p.source));
        for (case, t) in &p.lap_time_s {
            experiment.push(format!("experiment.published.lap_time_s.{case} = {t:?}"));
        }
    }
    for (i, e) in study.ensembles.iter().enumerate() {
        experiment.push(format!(
            "ensemble[{i}] = {} {} (reference {}, parameters {}, {} members)",
            e.kind.name(),
            e.name,
            study.cases[e.reference].case.name,
            e.parameters.join(" "),
            e.members.len()
        ));
    }
    let mut tracks: HashMap<PathBuf, (String, String)> = HashMap::new();
    let cases = study
        .cases
        .iter()
        .map(|p| {
            let c = &p.case;
            let (canonical, content) = tracks
                .entry(c.track.clone())
                .or_insert_with(|| {
                    let canonical = fs::canonicalize(&c.track).unwrap_or_else(|_| c.track.clone());
                    let content = fs::read(&c.track).map_or_else(
                        |e| format!("unreadable ({e})"),
                        |bytes| {
                            // one "line" of raw bytes, lossily as text
                            hash_lines([String::from_utf8_lossy(&bytes).as_ref()])
                        },
                    );
                    (canonical.display().to_string(), content)
                })
                .clone();
            let name =
                |i: Option<usize>| i.map_or("-".to_string(), |i| study.cases[i].case.name.clone());
            let mut fields = vec![
                format!(
                    "role = {}",
                    match p.role {
                        Role::Baseline => "baseline".to_string(),
                        Role::Explicit => "case".to_string(),
                        Role::Member(e) => format!("member of {}", study.ensembles[e].name),
                    }
                ),
                format!("reference = {}", name(p.reference)),
                format!("warm_start = {}", p.warm_start),
                format!("duplicate_of = {}", name(p.duplicate_of)),
                format!("track.path = {canonical}"),
                format!("track.content = {content}"),
                format!("model.name = {}", c.model),
                format!("model.battery = {}", c.battery_name()),
                format!(
                    "model.homotopy = {}",
                    c.homotopy
                        .iter()
                        .map(|s| s.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                format!("mesh.ds_m = {:?}", c.ds_m),
                format!("mesh.scheme = {}", c.scheme),
            ];
            flatten_table("solver", &c.solver, &mut fields);
            flatten_table("car", &c.car, &mut fields);
            if !c.strategy.is_default() {
                fields.push(format!("strategy = {:?}", c.strategy));
            }
            for (path, value) in &p.parameters {
                fields.push(format!("parameter {path} = {value}"));
            }
            ResolvedCase {
                name: c.name.clone(),
                hash: hash_lines(fields.iter().map(String::as_str)),
                fields,
            }
        })
        .collect();
    Resolved { experiment, cases }
}

impl Resolved {
    /// The manifest hash.
    pub fn hash(&self) -> String {
        let lines = self.experiment.iter().map(String::as_str).chain(
            self.cases
                .iter()
                .flat_map(|c| [c.name.as_str(), c.hash.as_str()]),
        );
        hash_lines(lines)
    }

    /// What differs from `other` (`self` is the directory's, `other` the
    /// manifest's), at most a dozen lines.
    pub fn differences(&self, other: &Resolved) -> Vec<String> {
        let mut out = Vec::new();
        let kv = |lines: &[String]| -> BTreeMap<String, String> {
            lines
                .iter()
                .map(|l| match l.split_once(" = ") {
                    Some((k, v)) => (k.to_string(), v.to_string()),
                    None => (l.clone(), String::new()),
                })
                .collect()
        };
        let diff_maps = |what: &str,
                         a: &BTreeMap<String, String>,
                         b: &BTreeMap<String, String>,
                         out: &mut Vec<String>| {
            for (k, va) in a {
                match b.get(k) {
                    Some(vb) if vb == va => {}
                    Some(vb) => out.push(format!(
                        "{what}{k}: {} in the directory, {} in the manifest",
                        escape(va, 60),
                        escape(vb, 60)
                    )),
                    None => out.push(format!(
                        "{what}{k}: {} in the directory, not set in the manifest",
                        escape(va, 60)
                    )),
                }
            }
            for (k, vb) in b {
                if !a.contains_key(k) {
                    out.push(format!(
                        "{what}{k}: not set in the directory, {} in the manifest",
                        escape(vb, 60)
                    ));
                }
            }
        };
        diff_maps("", &kv(&self.experiment), &kv(&other.experiment), &mut out);
        let names_a: Vec<&str> = self.cases.iter().map(|c| c.name.as_str()).collect();
        let names_b: Vec<&str> = other.cases.iter().map(|c| c.name.as_str()).collect();
        let only = |a: &[&str], b: &[&str]| -> Vec<String> {
            a.iter()
                .filter(|n| !b.contains(n))
                .map(|n| n.to_string())
                .collect()
        };
        let list = |v: &[String]| {
            let shown: Vec<&str> = v.iter().take(5).map(String::as_str).collect();
            let more = if v.len() > 5 {
                format!(" and {} more", v.len() - 5)
            } else {
                String::new()
            };
            format!("{}{more}", shown.join(", "))
        };
        let (gone, new) = (only(&names_a, &names_b), only(&names_b, &names_a));
        if !gone.is_empty() {
            out.push(format!(
                "{} case(s) only in the directory: {}",
                gone.len(),
                list(&gone)
            ));
        }
        if !new.is_empty() {
            out.push(format!(
                "{} case(s) only in the manifest: {}",
                new.len(),
                list(&new)
            ));
        }
        for a in &self.cases {
            if let Some(b) = other.cases.iter().find(|b| b.name == a.name)
                && a.fields != b.fields
            {
                diff_maps(
                    &format!("case {}: ", a.name),
                    &kv(&a.fields),
                    &kv(&b.fields),
                    &mut out,
                );
            }
        }
        if out.is_empty() && names_a != names_b {
            out.push("the same cases in another order".into());
        }
        if out.len() > MAX_DIFFS {
            let n = out.len() - MAX_DIFFS;
            out.truncate(MAX_DIFFS);
            out.push(format!("... and {n} more differences"));
        }
        out
    }
}

// ---------------------------------------------------------------------------
// Opening a result directory

/// How [`open`] treats what is already in the directory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Start over: a whole run replaces an earlier result in the
    /// directory; a shard re-solves its own cases and leaves the other
    /// shards' alone.
    Fresh,
    /// Keep the cases that have a result and solve the others; the
    /// directory must hold results of the same manifest.
    Resume,
}

/// A result directory open for a run: the sink that writes each case as
/// it ends (see the module docs).
pub struct Store {
    dir: PathBuf,
    hash: String,
    case_hashes: Vec<String>,
    names: Vec<String>,
    write: Vec<bool>,
    label: String,
    study_cases: Vec<crate::case::Case>,
    kept_before: usize,
    recorded_laps: Vec<Option<Option<u64>>>,
    state: Mutex<StoreState>,
}

#[derive(Default)]
struct StoreState {
    frozen: bool,
    written: usize,
    failed: usize,
    error: Option<StudyError>,
    mismatches: Vec<String>,
}

/// What [`open`] found and plans.
pub struct Opened {
    /// The sink to run with.
    pub store: Arc<Store>,
    /// The cases to solve: those to write and the ones they warm-start
    /// from.
    pub solve: Vec<bool>,
    /// Cases this invocation owns (all, or its shard's; duplicates
    /// excluded).
    pub owned: usize,
    /// Of those, the ones that already have a result and are kept.
    pub kept: usize,
    /// Of those, the ones to solve and write.
    pub to_write: usize,
    /// Cases solved only as warm starts of this shard's cases.
    pub references: usize,
}

/// The entries an apex run puts in its directory (removed when a whole
/// run starts over).
const OWN_ENTRIES: [&str; 8] = [
    MARKER,
    "slurm",
    "manifest.toml",
    "summary.json",
    "summary.md",
    "plots",
    "cases",
    "runs",
];

fn dir_error(dir: &Path, message: impl Into<String>) -> StudyError {
    StudyError::ResultDir {
        dir: dir.to_path_buf(),
        message: message.into(),
    }
}

/// Reads a directory's marker: `Ok(None)` if it has none.
pub fn read_marker(dir: &Path) -> Result<Option<RunMarker>, StudyError> {
    let marker: Option<RunMarker> = read_json(&dir.join(MARKER)).map_err(|m| dir_error(dir, m))?;
    match marker {
        Some(m) if m.format != FORMAT => Err(dir_error(
            dir,
            format!(
                "{MARKER} has format {}, this apex reads {FORMAT:?}",
                quote(&m.format)
            ),
        )),
        m => Ok(m),
    }
}

fn mismatch_error(dir: &Path, marker: &RunMarker, resolved: &Resolved, doing: &str) -> StudyError {
    let diffs = marker.resolved.differences(resolved);
    let mut message = format!(
        "{doing}: the directory holds results of another manifest ({}, hash {}; this one hashes to {}):",
        quote(&marker.manifest),
        marker.manifest_hash,
        resolved.hash()
    );
    for d in diffs {
        message.push_str("\n  ");
        message.push_str(&d);
    }
    message.push_str("\n(use another --out, or run without --resume to start over)");
    dir_error(dir, message)
}

/// Opens `out` for a run of `study` (from the manifest `manifest` as given
/// on the command line), as `mode` says, for `shard` (`None`: the whole
/// study). Nothing in the directory is changed when this fails.
pub fn open(
    study: &Study,
    manifest: &Path,
    out: &Path,
    mode: Mode,
    shard: Option<Shard>,
) -> Result<Opened, StudyError> {
    let (dir, _) = results_dir(out)?;
    let resolved = resolve(study);
    let hash = resolved.hash();
    let exists = dir.is_dir();
    let entries: Vec<String> = if exists {
        fs::read_dir(&dir)
            .map_err(|e| StudyError::io("reading", &dir, e))?
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect()
    } else {
        Vec::new()
    };
    let marker = if exists { read_marker(&dir)? } else { None };
    let old_style =
        entries.iter().any(|e| e == "summary.json") && entries.iter().any(|e| e == "manifest.toml");
    let visible = entries.iter().any(|e| !e.starts_with('.'));
    let mut start_over = false;
    match (&marker, mode) {
        (None, Mode::Resume) => {
            let why = if !exists {
                "the directory does not exist".to_string()
            } else if !visible {
                "the directory is empty".to_string()
            } else if old_style {
                format!("it was written by an apex without resumable results (no {MARKER})")
            } else {
                format!("it is not an apex result directory (no {MARKER})")
            };
            return Err(dir_error(
                &dir,
                format!("nothing to resume: {why}; run without --resume to start a new run there"),
            ));
        }
        (None, Mode::Fresh) => {
            if visible && !old_style {
                return Err(dir_error(
                    &dir,
                    format!(
                        "exists and is not an apex result directory (no {MARKER}): choose another --out or remove it"
                    ),
                ));
            }
            start_over = old_style && shard.is_none();
            if old_style && shard.is_some() {
                return Err(dir_error(
                    &dir,
                    format!(
                        "holds results of an apex without shards (no {MARKER}): choose another --out or remove it"
                    ),
                ));
            }
        }
        (Some(m), _) if m.manifest_hash != hash || m.resolved != resolved => {
            if mode == Mode::Resume || shard.is_some() {
                let doing = if mode == Mode::Resume {
                    "cannot resume"
                } else {
                    "cannot add a shard"
                };
                return Err(mismatch_error(&dir, m, &resolved, doing));
            }
            start_over = true;
        }
        (Some(_), Mode::Fresh) => start_over = shard.is_none(),
        (Some(_), Mode::Resume) => {}
    }

    if start_over {
        for e in OWN_ENTRIES {
            let p = dir.join(e);
            let r = if p.is_dir() {
                fs::remove_dir_all(&p)
            } else {
                fs::remove_file(&p)
            };
            match r {
                Err(err) if err.kind() != std::io::ErrorKind::NotFound => {
                    return Err(StudyError::io("removing the earlier result", &p, err));
                }
                _ => {}
            }
        }
    }
    fs::create_dir_all(dir.join("cases"))
        .map_err(|e| StudyError::io("creating", dir.join("cases"), e))?;
    sweep_temporaries(&dir);
    if start_over || marker.is_none() {
        let cwd = std::env::current_dir().unwrap_or_default();
        let m = RunMarker {
            format: FORMAT.into(),
            apex_version: env!("CARGO_PKG_VERSION").into(),
            experiment: study.name.clone(),
            manifest: manifest.display().to_string(),
            cwd,
            manifest_hash: hash.clone(),
            resolved: resolved.clone(),
        };
        write_atomic(&dir.join("manifest.toml"), study.manifest_text().as_bytes())?;
        write_atomic(&dir.join(MARKER), &to_json(&m))?;
        sync_dir(&dir);
    }

    let n = study.cases.len();
    let records = read_records(&dir, study);
    let valid = |i: usize| -> bool {
        records[i].as_ref().is_some_and(|r| {
            r.manifest_hash == hash
                && r.case_hash == resolved.cases[i].hash
                && r.trajectory
                    .as_ref()
                    .is_none_or(|t| dir.join(&t.file).is_file())
        })
    };
    let shard_of = shard.unwrap_or(Shard::ALL);
    let mut write = vec![false; n];
    let (mut owned, mut kept) = (0, 0);
    for (i, w) in write.iter_mut().enumerate() {
        if study.cases[i].duplicate_of.is_some() || !shard_of.owns(study, i) {
            continue;
        }
        owned += 1;
        if mode == Mode::Resume && valid(i) {
            kept += 1;
        } else {
            *w = true;
        }
    }
    let solve = crate::execute::with_references(study, &write);
    let references = solve
        .iter()
        .zip(&write)
        .filter(|(s, w)| **s && !**w)
        .count();
    let recorded_laps = (0..n)
        .map(|i| {
            valid(i).then(|| {
                records[i]
                    .as_ref()
                    .and_then(|r| r.lap_time_s)
                    .map(|t| t.0.to_bits())
            })
        })
        .collect();
    let store = Store {
        dir,
        hash,
        case_hashes: resolved.cases.iter().map(|c| c.hash.clone()).collect(),
        names: study.cases.iter().map(|c| c.case.name.clone()).collect(),
        write: write.clone(),
        label: shard.map_or_else(|| "run".to_string(), |s| s.label()),
        study_cases: study.cases.iter().map(|c| c.case.clone()).collect(),
        kept_before: kept,
        recorded_laps,
        state: Mutex::new(StoreState::default()),
    };
    Ok(Opened {
        store: Arc::new(store),
        solve,
        owned,
        kept,
        to_write: write.iter().filter(|w| **w).count(),
        references,
    })
}

fn read_records(dir: &Path, study: &Study) -> Vec<Option<CaseRecord>> {
    study
        .cases
        .iter()
        .map(|c| {
            let path = dir.join("cases").join(&c.case.name).join(RECORD);
            read_json::<CaseRecord>(&path).ok().flatten()
        })
        .collect()
}

/// Removes the hidden temporary files (`.<name>.tmp-<pid>-<n>...`) of
/// processes that are gone, in the directory and its `cases/*`, `plots`
/// and `runs`.
fn sweep_temporaries(dir: &Path) {
    let mut dirs = vec![dir.to_path_buf(), dir.join("plots"), dir.join("runs")];
    if let Ok(cases) = fs::read_dir(dir.join("cases")) {
        dirs.extend(cases.flatten().map(|e| e.path()).filter(|p| p.is_dir()));
    }
    for d in dirs {
        let Ok(entries) = fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let Some((_, rest)) = name.strip_prefix('.').and_then(|n| n.split_once(".tmp-")) else {
                continue;
            };
            let pid = rest
                .split(['-', '.'])
                .next()
                .and_then(|p| p.parse::<u32>().ok());
            if let Some(pid) = pid
                && pid != std::process::id()
                && !crate::output::process_alive(pid)
            {
                let _ = fs::remove_file(e.path());
            }
        }
    }
}

/// How many cases a stopped run kept.
#[derive(Clone, Copy, Debug)]
pub struct Kept {
    /// Cases with a result in the directory (kept from before and written
    /// by this run).
    pub kept: usize,
    /// Of them, the ones this run wrote.
    pub written: usize,
}

impl Store {
    /// The result directory (absolute).
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Stops all writing for good, once any write under way is complete,
    /// and says what was kept: call it when the process is about to exit
    /// on a signal. Cases that end afterwards are dropped.
    pub fn freeze(&self) -> Kept {
        let mut guard = match self.state.lock() {
            Ok(g) => g,
            Err(poisoned) => poisoned.into_inner(),
        };
        guard.frozen = true;
        let kept = Kept {
            kept: self.kept_before + guard.written,
            written: guard.written,
        };
        // Keep the lock: no write starts before the process exits.
        std::mem::forget(guard);
        kept
    }

    /// Cases written so far, the first write error if any, and re-solved
    /// references whose lap time differs from their recorded one.
    pub fn finish(&self) -> Result<(usize, Vec<String>), StudyError> {
        let mut state = match self.state.lock() {
            Ok(g) => g,
            Err(poisoned) => poisoned.into_inner(),
        };
        if let Some(e) = state.error.take() {
            return Err(e);
        }
        Ok((state.written, std::mem::take(&mut state.mismatches)))
    }

    /// Cases written by this run that did not converge.
    pub fn failed(&self) -> usize {
        match self.state.lock() {
            Ok(g) => g.failed,
            Err(p) => p.into_inner().failed,
        }
    }

    /// Records this invocation's wall time and threads in
    /// `runs/<label>.json` (added to the time of earlier invocations of the
    /// same label, when resumed).
    pub fn record_run(
        &self,
        threads: usize,
        wall_time_s: f64,
        runner: &str,
        resumed: bool,
    ) -> Result<(), StudyError> {
        let runs = self.dir.join("runs");
        fs::create_dir_all(&runs).map_err(|e| StudyError::io("creating", &runs, e))?;
        let path = runs.join(format!("{}.json", self.label));
        let earlier: Option<RunRecord> = if resumed {
            read_json(&path).ok().flatten()
        } else {
            None
        };
        let earlier = earlier.filter(|r| r.manifest_hash == self.hash);
        let (written, _) = self.finish()?;
        let rec = RunRecord {
            label: self.label.clone(),
            manifest_hash: self.hash.clone(),
            threads,
            wall_time_s: F64(wall_time_s + earlier.as_ref().map_or(0.0, |r| r.wall_time_s.0)),
            written: written + earlier.as_ref().map_or(0, |r| r.written),
            runner: runner.to_string(),
        };
        write_atomic(&path, &to_json(&rec))
    }

    fn write_case(&self, i: usize, outcome: &CaseOutcome, warm: bool) -> Result<(), StudyError> {
        let name = &self.names[i];
        let case_dir = self.dir.join("cases").join(name);
        fs::create_dir_all(&case_dir).map_err(|e| StudyError::io("creating", &case_dir, e))?;
        let record = CaseRecord::new(
            name,
            (&self.hash, &self.case_hashes[i]),
            &self.label,
            outcome,
            warm,
        );
        let trajectory = trajectory_bytes(&self.study_cases[i], outcome, &self.dir)?;
        let traj_path = self.dir.join(trajectory_path(name));
        match trajectory {
            Some(bytes) => write_atomic(&traj_path, &bytes)?,
            None => {
                let _ = fs::remove_file(&traj_path);
            }
        }
        write_sensitivities(&case_dir, outcome)?;
        write_atomic(&case_dir.join(RECORD), &to_json(&record))?;
        sync_dir(&case_dir);
        Ok(())
    }
}

impl CaseSink for Store {
    fn case_done(&self, index: usize, outcome: &CaseOutcome, warm_started: bool) {
        if !self.write.get(index).copied().unwrap_or(false) {
            // A reference solved again for this run's warm starts: it should
            // reproduce its recorded lap time bit for bit.
            if let Some(Some(Some(recorded))) = self.recorded_laps.get(index)
                && outcome.lap_time_s.map(f64::to_bits) != Some(*recorded)
            {
                let mut state = match self.state.lock() {
                    Ok(g) => g,
                    Err(p) => p.into_inner(),
                };
                state.mismatches.push(format!(
                    "{}: solved again as a warm start, lap time {:?} s differs from the recorded {:?} s",
                    self.names[index],
                    outcome.lap_time_s,
                    f64::from_bits(*recorded)
                ));
            }
            return;
        }
        let mut state = match self.state.lock() {
            Ok(g) => g,
            Err(p) => p.into_inner(),
        };
        if state.frozen || state.error.is_some() {
            return;
        }
        match self.write_case(index, outcome, warm_started) {
            Ok(()) => {
                state.written += 1;
                if !outcome.status.is_converged() {
                    state.failed += 1;
                }
            }
            Err(e) => state.error = Some(e),
        }
    }
}

// ---------------------------------------------------------------------------
// Assembling the summary

/// Reads a trajectory written by [`apex_ocp::Trajectory::write_csv`] back,
/// exactly (the numbers are the shortest decimals of their bits).
pub fn read_trajectory(text: &str, rec: &TrajectoryRecord) -> Result<apex_ocp::Trajectory, String> {
    let mut length = None;
    let mut lap_time = None;
    let mut names: Option<Vec<String>> = None;
    let mut columns: Vec<Vec<f64>> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if let Some(c) = line.strip_prefix("# ") {
            if let Some(v) = c.strip_prefix("length_m = ") {
                length = v.parse::<f64>().ok();
            } else if let Some(v) = c.strip_prefix("lap_time_s = ") {
                lap_time = v.parse::<f64>().ok();
            }
            continue;
        }
        match &names {
            None => {
                let header: Vec<String> = line.split(',').map(str::to_string).collect();
                columns = vec![Vec::with_capacity(rec.rows); header.len()];
                names = Some(header);
            }
            Some(h) => {
                let mut count = 0;
                for (col, v) in columns.iter_mut().zip(line.split(',')) {
                    let x = v
                        .parse::<f64>()
                        .map_err(|_| format!("line {}: not a number: {}", n + 1, quote(v)))?;
                    col.push(x);
                    count += 1;
                }
                if count != h.len() || line.split(',').count() != h.len() {
                    return Err(format!(
                        "line {}: {} fields, expected {}",
                        n + 1,
                        line.split(',').count(),
                        h.len()
                    ));
                }
            }
        }
    }
    let mut names = names.ok_or("no header")?;
    // Hermite-Simpson files alternate node and midpoint rows (`point_kind`
    // 0 / 1, spec/outputs.md): the nodes are the columns, the rest midpoints.
    let mut midpoints = Vec::new();
    if names.last().map(String::as_str) == Some("point_kind") {
        names.pop();
        let kind = columns.pop().unwrap_or_default();
        let split = |col: &Vec<f64>, want: f64| -> Vec<f64> {
            col.iter()
                .zip(&kind)
                .filter(|&(_, &k)| k == want)
                .map(|(&x, _)| x)
                .collect()
        };
        midpoints = columns.iter().map(|c| split(c, 1.0)).collect();
        columns = columns.iter().map(|c| split(c, 0.0)).collect();
    }
    let rows = columns.first().map_or(0, Vec::len);
    if names.len() != rec.columns || rows != rec.rows {
        return Err(format!(
            "{rows} rows of {} columns, its result.json says {} of {}",
            names.len(),
            rec.rows,
            rec.columns
        ));
    }
    Ok(apex_ocp::Trajectory {
        length: length.ok_or("no `# length_m` line")?,
        lap_time: lap_time.ok_or("no `# lap_time_s` line")?,
        objective: rec.objective.0,
        names,
        columns,
        midpoints,
        controls: rec.controls.clone(),
        control_samples: Vec::new(),
    })
}

/// Checks that `dir` holds a result of every case of `study`, all from
/// this manifest, and builds `summary.json`, `summary.md` and the figures
/// from them (duplicates get their original's files). Errors name what is
/// missing or comes from elsewhere; the member files are never changed.
pub fn assemble(study: &Study, dir: &Path) -> Result<Summary, StudyError> {
    let (dir, _) = results_dir(dir)?;
    let resolved = resolve(study);
    let hash = resolved.hash();
    let marker = read_marker(&dir)?
        .ok_or_else(|| dir_error(&dir, format!("not an apex result directory (no {MARKER})")))?;
    if marker.manifest_hash != hash || marker.resolved != resolved {
        return Err(mismatch_error(&dir, &marker, &resolved, "cannot merge"));
    }
    sweep_temporaries(&dir);
    let n = study.cases.len();
    let mut missing = Vec::new();
    let mut foreign = Vec::new();
    let mut broken = Vec::new();
    let mut records: Vec<Option<CaseRecord>> = vec![None; n];
    for (i, planned) in study.cases.iter().enumerate() {
        if planned.duplicate_of.is_some() {
            continue;
        }
        let name = &planned.case.name;
        let path = dir.join("cases").join(name).join(RECORD);
        match read_json::<CaseRecord>(&path) {
            Ok(None) => missing.push(name.clone()),
            Err(e) => broken.push(e),
            Ok(Some(r))
                if r.manifest_hash != hash
                    || r.case_hash != resolved.cases[i].hash
                    || r.case != *name =>
            {
                foreign.push(format!(
                    "{name} (manifest hash {})",
                    escape(&r.manifest_hash, 40)
                ));
            }
            Ok(Some(r)) => records[i] = Some(r),
        }
    }
    let to_solve = study
        .cases
        .iter()
        .filter(|c| c.duplicate_of.is_none())
        .count();
    let list = |v: &[String]| {
        let shown: Vec<&str> = v.iter().take(8).map(String::as_str).collect();
        let more = if v.len() > 8 {
            format!(" and {} more", v.len() - 8)
        } else {
            String::new()
        };
        format!("{}{more}", shown.join(", "))
    };
    let mut problems = Vec::new();
    if !missing.is_empty() {
        problems.push(format!(
            "{} of {to_solve} cases have no result yet: {} (run the shards that own them, or `apex run {} --out {} --resume`)",
            missing.len(),
            list(&missing),
            marker.manifest,
            dir.display()
        ));
    }
    if !foreign.is_empty() {
        problems.push(format!(
            "{} case(s) come from another manifest: {}",
            foreign.len(),
            list(&foreign)
        ));
    }
    if !broken.is_empty() {
        problems.push(format!(
            "{} unreadable result(s): {}",
            broken.len(),
            list(&broken)
        ));
    }
    if !problems.is_empty() {
        return Err(dir_error(&dir, problems.join("; ")));
    }

    let mut outcomes: Vec<CaseOutcome> = Vec::with_capacity(n);
    let mut warm_started = Vec::with_capacity(n);
    for (i, planned) in study.cases.iter().enumerate() {
        let j = planned.duplicate_of.unwrap_or(i);
        let (mut outcome, warm) = match &records[j] {
            Some(r) => (r.outcome(), r.warm_started),
            None => (CaseOutcome::failed("no result (internal error)"), false),
        };
        if let Some(t) = records[j].as_ref().and_then(|r| r.trajectory.as_ref()) {
            if j != i {
                outcome.trajectory = outcomes[j].trajectory.clone();
            } else {
                let path = dir.join(&t.file);
                let text =
                    fs::read_to_string(&path).map_err(|e| StudyError::io("reading", &path, e))?;
                let traj = read_trajectory(&text, t)
                    .map_err(|m| dir_error(&dir, format!("{}: {m}", t.file)))?;
                outcome.trajectory = Some(Arc::new(traj));
            }
        }
        if j != i {
            outcome.sensitivities = outcomes[j].sensitivities.clone();
            let case_dir = dir.join("cases").join(&planned.case.name);
            fs::create_dir_all(&case_dir).map_err(|e| StudyError::io("creating", &case_dir, e))?;
            if let Some(bytes) = trajectory_bytes(&planned.case, &outcome, &dir)? {
                write_atomic(&dir.join(trajectory_path(&planned.case.name)), &bytes)?;
            }
            write_sensitivities(&case_dir, &outcome)?;
        } else if records[j].is_some() {
            let path = dir
                .join("cases")
                .join(&planned.case.name)
                .join(SENSITIVITIES_JSON);
            match read_json::<SensitivityReport>(&path) {
                Ok(report) => outcome.sensitivities = report.map(Arc::new),
                Err(m) => outcome
                    .notes
                    .push(format!("{SENSITIVITIES_JSON} ignored: {m}")),
            }
        }
        outcomes.push(outcome);
        warm_started.push(warm);
    }
    let runs = read_runs(&dir, &hash);
    let report = RunReport {
        outcomes,
        warm_started,
        wall_time_s: runs.iter().map(|r| r.wall_time_s.0).fold(0.0, f64::max),
        threads: runs.iter().map(|r| r.threads).sum::<usize>().max(1),
        runner: runs
            .first()
            .map_or_else(|| "unknown runner".to_string(), |r| r.runner.clone()),
    };
    crate::output::write_figures_and_summary(study, &report, &dir)
}

fn read_runs(dir: &Path, hash: &str) -> Vec<RunRecord> {
    let Ok(entries) = fs::read_dir(dir.join("runs")) else {
        return Vec::new();
    };
    let mut runs: Vec<RunRecord> = entries
        .flatten()
        .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
        .filter_map(|e| read_json::<RunRecord>(&e.path()).ok().flatten())
        .filter(|r| r.manifest_hash == hash)
        .collect();
    runs.sort_by(|a, b| a.label.cmp(&b.label));
    runs
}

/// Loads the study a result directory was made from: its copy of the
/// manifest, read as the original file (relative paths against the
/// original's directory, as recorded). Call it with the current directory
/// of the run ([`RunMarker::cwd`]) when the manifest was given relative.
pub fn load_study(dir: &Path) -> Result<(Study, RunMarker), StudyError> {
    let marker = read_marker(dir)?
        .ok_or_else(|| dir_error(dir, format!("not an apex result directory (no {MARKER})")))?;
    let copy = dir.join("manifest.toml");
    let text = fs::read_to_string(&copy).map_err(|e| StudyError::io("reading", &copy, e))?;
    let study = Study::from_toml(&marker.manifest, text)?;
    Ok((study, marker))
}

/// Checks that `into` and `from` are result directories of the same
/// manifest (an error lists what differs); returns `from`'s marker.
pub fn check_same_manifest(into: &Path, from: &Path) -> Result<RunMarker, StudyError> {
    let a = read_marker(into)?
        .ok_or_else(|| dir_error(into, format!("not an apex result directory (no {MARKER})")))?;
    let b = read_marker(from)?
        .ok_or_else(|| dir_error(from, format!("not an apex result directory (no {MARKER})")))?;
    if a.manifest_hash != b.manifest_hash || a.resolved != b.resolved {
        let mut message = format!(
            "cannot merge it into {}: the two hold results of different manifests ({} and {}):",
            into.display(),
            quote(&a.manifest),
            quote(&b.manifest)
        );
        for d in a.resolved.differences(&b.resolved) {
            message.push_str("\n  ");
            message.push_str(
                &d.replace("in the manifest", "in this directory")
                    .replace("in the directory", "in the target"),
            );
        }
        return Err(dir_error(from, message));
    }
    Ok(b)
}

/// Copies the case results of `from` (another result directory of the
/// same manifest, e.g. shards run without a shared filesystem) that `into`
/// lacks; returns how many. Nothing is copied unless both directories hold
/// the same manifest.
pub fn import(into: &Path, from: &Path) -> Result<usize, StudyError> {
    let b = check_same_manifest(into, from)?;
    let mut copied = 0;
    for c in &b.resolved.cases {
        let src = from.join("cases").join(&c.name);
        let dst = into.join("cases").join(&c.name);
        let Ok(Some(rec)) = read_json::<CaseRecord>(&src.join(RECORD)) else {
            continue;
        };
        if rec.manifest_hash != b.manifest_hash || dst.join(RECORD).is_file() {
            continue;
        }
        fs::create_dir_all(&dst).map_err(|e| StudyError::io("creating", &dst, e))?;
        if let Some(t) = &rec.trajectory {
            let bytes = fs::read(from.join(&t.file))
                .map_err(|e| StudyError::io("reading", from.join(&t.file), e))?;
            write_atomic(&into.join(&t.file), &bytes)?;
        }
        for name in [SENSITIVITIES_JSON, SENSITIVITIES_MD] {
            if let Ok(bytes) = fs::read(src.join(name)) {
                write_atomic(&dst.join(name), &bytes)?;
            }
        }
        let bytes = fs::read(src.join(RECORD))
            .map_err(|e| StudyError::io("reading", src.join(RECORD), e))?;
        write_atomic(&dst.join(RECORD), &bytes)?;
        copied += 1;
    }
    for r in read_runs(from, &b.manifest_hash) {
        let path = into.join("runs").join(format!("{}.json", r.label));
        if !path.exists() {
            fs::create_dir_all(into.join("runs"))
                .map_err(|e| StudyError::io("creating", into.join("runs"), e))?;
            write_atomic(&path, &to_json(&r))?;
        }
    }
    Ok(copied)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_survive_json_exactly() {
        let values = [
            0.1 + 0.2,
            93.909_123_456_789,
            f64::MIN_POSITIVE,
            -0.0,
            1e300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for v in values {
            let json = serde_json::to_string(&F64(v)).unwrap();
            let back: F64 = serde_json::from_str(&json).unwrap();
            assert!(
                back.0.to_bits() == v.to_bits() || (v.is_nan() && back.0.is_nan()),
                "{v} -> {json}"
            );
        }
        assert!(serde_json::from_str::<F64>("\"1.0\"").is_err());
    }

    #[test]
    fn quoting_escapes_control_characters_and_elides() {
        assert_eq!(quote("a\0b\u{1b}[31m"), "`a\\u{0}b\\u{1b}[31m`");
        assert_eq!(quote("ok"), "`ok`");
        let long = "x".repeat(100);
        assert_eq!(escape(&long, 10), format!("{}...", "x".repeat(10)));
    }

    #[test]
    fn hashes_depend_on_every_line() {
        let a = hash_lines(["a = 1", "b = 2"]);
        assert_eq!(a, hash_lines(["a = 1", "b = 2"]));
        assert_ne!(a, hash_lines(["a = 1", "b = 3"]));
        assert_ne!(a, hash_lines(["a = 1b = 2"]));
        assert!(a.starts_with("fnv1a64:") && a.len() == 8 + 16);
    }
}
