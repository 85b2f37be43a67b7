//! A loaded experiment: the manifest turned into an ordered list of cases,
//! each with its reference (compared against, warm-started from).
//!
//! Order (and so the order of `summary.json`): the baseline, the `[[case]]`
//! tables in manifest order, then every ensemble's members in manifest
//! order. A case that poses the same problem as an earlier one is not
//! solved again: it is recorded as a duplicate and gets the earlier
//! outcome (a mesh study's grid often contains the baseline's mesh step).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use toml::Value;

use crate::case::{Case, CaseRunner};
use crate::ensemble::{EnsembleKind, EnsembleSpec, MAX_MEMBERS, parse_all};
use crate::error::StudyError;
use crate::manifest::{Config, RawManifest, check_name};
use crate::source::{Seg, Source, key};
use apex_lap::overrides::flatten;

/// (parameter path, manifest location) of the values that made a case.
type Origins = Vec<(String, Vec<Seg>)>;

/// Where a case comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// The nominal case of the top-level sections.
    Baseline,
    /// A `[[case]]` table.
    Explicit,
    /// A member of the ensemble with this index in [`Study::ensembles`].
    Member(usize),
}

/// One case of a study, with its place in the experiment.
#[derive(Clone, Debug)]
pub struct PlannedCase {
    /// The solve.
    pub case: Case,
    /// Where it comes from.
    pub role: Role,
    /// Free text from the manifest.
    pub description: String,
    /// Index of the case it is compared with and warm-started from.
    pub reference: Option<usize>,
    /// Whether it is warm-started from its reference.
    pub warm_start: bool,
    /// What distinguishes it: the overrides of a `[[case]]`, the values of
    /// an ensemble member, in order (path, value).
    pub parameters: Vec<(String, Value)>,
    /// Index of an earlier case posing the same problem, if any: this one is
    /// not solved again.
    pub duplicate_of: Option<usize>,
    /// (parameter path, manifest location) of every value that went into
    /// the case, latest last.
    origins: Vec<(String, Vec<Seg>)>,
}

/// An ensemble of a study.
#[derive(Clone, Debug)]
pub struct Ensemble {
    /// Its name (prefix of its members' names).
    pub name: String,
    /// Grid, Monte Carlo or fidelity.
    pub kind: EnsembleKind,
    /// Free text from the manifest.
    pub description: String,
    /// Indices of its members in [`Study::cases`].
    pub members: Vec<usize>,
    /// Index of the case it varies.
    pub reference: usize,
    /// The parameter paths it varies.
    pub parameters: Vec<String>,
}

/// Lap times published elsewhere, to be shown beside the computed ones.
#[derive(Clone, Debug, PartialEq)]
pub struct Published {
    /// Where the values come from (citation).
    pub source: String,
    /// Published lap time \[s\] by case name.
    pub lap_time_s: std::collections::BTreeMap<String, f64>,
}

/// An experiment, ready to validate and run.
#[derive(Clone, Debug)]
pub struct Study {
    /// Experiment name (`results/<name>/`).
    pub name: String,
    /// Free text.
    pub description: String,
    /// Markdown appended to the summary.
    pub notes: String,
    /// Published lap times to compare with.
    pub published: Option<Published>,
    /// The manifest file.
    pub manifest: PathBuf,
    /// Every case, baseline first.
    pub cases: Vec<PlannedCase>,
    /// The ensembles.
    pub ensembles: Vec<Ensemble>,
    /// `[output] sensitivities`: the runner computes every case's lap-time
    /// sensitivities and the writers put them beside its trajectory.
    pub sensitivities: bool,
    source: Source,
}

impl Study {
    /// The car fields each grid ensemble varies, by the name of the case it
    /// varies: the speed-profile derivatives that case's sensitivities
    /// should report, so that the members' profiles can be put beside
    /// their first-order predictions (`plots/<ensemble>-speed-prediction`).
    pub fn speed_derivative_requests(&self) -> BTreeMap<String, Vec<String>> {
        let mut out: BTreeMap<String, Vec<String>> = BTreeMap::new();
        for e in self
            .ensembles
            .iter()
            .filter(|e| e.kind == EnsembleKind::Grid)
        {
            let paths = out
                .entry(self.cases[e.reference].case.name.clone())
                .or_default();
            for p in e.parameters.iter().filter_map(|p| p.strip_prefix("car.")) {
                if !paths.iter().any(|q| q == p) {
                    paths.push(p.to_string());
                }
            }
        }
        out.retain(|_, p| !p.is_empty());
        out
    }

    /// Reads and checks a manifest. Relative paths in it are relative to
    /// its directory.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, StudyError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|e| StudyError::io("reading manifest", path, e))?;
        Self::from_toml(path, text)
    }

    /// Checks a manifest given as text; `path` names it in errors and its
    /// directory anchors relative paths.
    pub fn from_toml(path: impl AsRef<Path>, text: String) -> Result<Self, StudyError> {
        let path = path.as_ref();
        let source = Source::new(path, text);
        let raw: RawManifest = toml::from_str(&source.text).map_err(|e| source.toml_error(&e))?;
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        Builder {
            source,
            dir,
            cases: Vec::new(),
            configs: Vec::new(),
            ensembles: Vec::new(),
        }
        .build(raw, path)
    }

    /// Asks the runner to check every case, before anything is solved. An
    /// error points at the manifest line the offending value came from.
    pub fn validate(&self, runner: &dyn CaseRunner) -> Result<(), StudyError> {
        for planned in &self.cases {
            if planned.duplicate_of.is_some() {
                continue;
            }
            if let Err(e) = runner.validate(&planned.case) {
                return Err(self.locate_runner_error(planned, e));
            }
        }
        Ok(())
    }

    fn locate_runner_error(&self, planned: &PlannedCase, e: StudyError) -> StudyError {
        let StudyError::Invalid { field, message } = e else {
            return e;
        };
        let message = format!("case `{}`: {message}", planned.case.name);
        match find_runner_origin(&planned.origins, &field, &message) {
            Some(loc) => {
                let mut err = self.source.error(loc, message);
                if let StudyError::Manifest { field: f, .. } = &mut err
                    && !f.replace('"', "").ends_with(&field)
                {
                    *f = format!("{f} ({field})");
                }
                err
            }
            None => StudyError::Manifest {
                file: self.source.file.clone(),
                line: None,
                column: None,
                field,
                message,
            },
        }
    }

    /// The manifest's text, as read.
    pub fn manifest_text(&self) -> &str {
        &self.source.text
    }

    /// The baseline case.
    pub fn baseline(&self) -> &PlannedCase {
        &self.cases[0]
    }

    /// The case called `name`.
    pub fn case(&self, name: &str) -> Option<&PlannedCase> {
        self.cases.iter().find(|c| c.case.name == name)
    }
}

/// The origin of `field`: the latest value whose path is the field, lies
/// under it or above it.
fn find_origin<'a>(origins: &'a [(String, Vec<Seg>)], field: &str) -> Option<&'a [Seg]> {
    let related = |p: &str| {
        p == field
            || field.strip_prefix(p).is_some_and(|r| r.starts_with('.'))
            || p.strip_prefix(field).is_some_and(|r| r.starts_with('.'))
    };
    origins
        .iter()
        .rev()
        .find(|(p, _)| related(p))
        .map(|(_, loc)| loc.as_slice())
}

/// The origin of a field a runner rejected. A field above several values
/// (`car`, when the car as a whole fails its checks) is matched to the value
/// the message names, if any: pointing at an arbitrary line would mislead.
fn find_runner_origin<'a>(
    origins: &'a [(String, Vec<Seg>)],
    field: &str,
    message: &str,
) -> Option<&'a [Seg]> {
    let exact_or_above =
        |p: &str| p == field || field.strip_prefix(p).is_some_and(|r| r.starts_with('.'));
    if let Some((_, loc)) = origins.iter().rev().find(|(p, _)| exact_or_above(p)) {
        return Some(loc);
    }
    let below: Vec<&(String, Vec<Seg>)> = origins
        .iter()
        .rev()
        .filter(|(p, _)| p.strip_prefix(field).is_some_and(|r| r.starts_with('.')))
        .collect();
    let first = below.first()?;
    if below.iter().all(|(p, _)| *p == first.0) {
        return Some(&first.1);
    }
    below
        .iter()
        .find(|(p, _)| message.contains(&p[field.len() + 1..]))
        .map(|(_, loc)| loc.as_slice())
}

struct Builder {
    source: Source,
    dir: PathBuf,
    cases: Vec<PlannedCase>,
    configs: Vec<Config>,
    ensembles: Vec<Ensemble>,
}

impl Builder {
    fn err(&self, loc: &[Seg], message: impl Into<String>) -> StudyError {
        self.source.error(loc, message)
    }

    fn build(mut self, raw: RawManifest, path: &Path) -> Result<Study, StudyError> {
        let exp = &raw.experiment;
        check_name(&exp.name).map_err(|m| self.err(&Seg::keys("experiment.name"), m))?;
        let baseline_name = exp.baseline.clone().unwrap_or_else(|| "baseline".into());
        check_name(&baseline_name).map_err(|m| self.err(&Seg::keys("experiment.baseline"), m))?;

        // The top-level sections, model.name first.
        let mut top: Vec<(String, Value)> = vec![
            ("model.name".into(), raw.model.name.clone()),
            ("track.path".into(), raw.track.path.clone()),
            ("mesh.ds_m".into(), raw.mesh.ds_m.clone()),
        ];
        for (p, v) in [
            ("mesh.scheme", &raw.mesh.scheme),
            ("model.battery", &raw.model.battery),
            ("model.homotopy", &raw.model.homotopy),
        ] {
            if let Some(v) = v {
                top.push((p.into(), v.clone()));
            }
        }
        for (section, table) in [
            ("solver", &raw.solver),
            ("car", &raw.car),
            ("strategy", &raw.strategy),
        ] {
            for (p, v) in flatten(table) {
                top.push((format!("{section}.{}", p.join(".")), v));
            }
        }
        let overrides: Vec<(String, Value, Vec<Seg>)> = top
            .into_iter()
            .map(|(p, v)| {
                let loc = Seg::keys(&p);
                (p, v, loc)
            })
            .collect();
        let (config, origins) = self.apply(&Config::empty(), &[], &overrides)?;
        let case = self.finish(&config, &baseline_name, &origins)?;
        self.push(
            case,
            config,
            Role::Baseline,
            exp.description.clone(),
            None,
            true,
            Vec::new(),
            origins,
        );

        for (i, rc) in raw.case.iter().enumerate() {
            let loc = vec![key("case"), Seg::Index(i)];
            let at = |k: &str| {
                let mut l = loc.clone();
                l.push(key(k));
                l
            };
            check_name(&rc.name).map_err(|m| self.err(&at("name"), m))?;
            self.unique(&rc.name, &at("name"))?;
            let reference = match &rc.reference {
                None => 0,
                Some(r) => self.index_of(r).ok_or_else(|| {
                    self.err(
                        &at("reference"),
                        format!(
                            "no case `{r}` before this one: a reference must be the baseline or an earlier [[case]]"
                        ),
                    )
                })?,
            };
            let overrides: Vec<(String, Value, Vec<Seg>)> = rc
                .overrides()
                .into_iter()
                .map(|(p, v)| {
                    let mut l = loc.clone();
                    l.extend(Seg::keys(&p));
                    (p, v, l)
                })
                .collect();
            let (config, origins) = self.apply(
                &self.configs[0].clone(),
                &self.cases[0].origins.clone(),
                &overrides,
            )?;
            let case = self.finish(&config, &rc.name, &origins)?;
            let parameters = overrides
                .iter()
                .map(|(p, v, _)| (p.clone(), v.clone()))
                .collect();
            let warm = rc.warm_start.unwrap_or(true);
            self.push(
                case,
                config,
                Role::Explicit,
                rc.description.clone(),
                Some(reference),
                warm,
                parameters,
                origins,
            );
        }

        if let Some(value) = &raw.ensemble {
            let specs = parse_all(value).map_err(|(loc, m)| self.err(&loc, m))?;
            for spec in specs {
                self.add_ensemble(spec)?;
            }
        }
        if self.cases.len() > MAX_MEMBERS {
            return Err(self.source.general(format!(
                "the experiment has {} cases, more than the limit of {MAX_MEMBERS}",
                self.cases.len()
            )));
        }
        self.mark_duplicates();
        self.finish_references();
        let published = match &exp.published {
            None => None,
            Some(p) => {
                for (name, t) in &p.lap_time_s {
                    let loc = [
                        key("experiment"),
                        key("published"),
                        key("lap_time_s"),
                        key(name),
                    ];
                    if self.index_of(name).is_none() {
                        return Err(self.err(
                            &loc,
                            format!("no case `{name}` in the experiment: published values are keyed by case name"),
                        ));
                    }
                    if !(t.is_finite() && *t > 0.0) {
                        return Err(self.err(&loc, format!("a lap time must be positive, got {t}")));
                    }
                }
                Some(Published {
                    source: p.source.clone(),
                    lap_time_s: p.lap_time_s.clone(),
                })
            }
        };
        Ok(Study {
            name: exp.name.clone(),
            description: exp.description.clone(),
            notes: exp.notes.clone(),
            published,
            manifest: path.to_path_buf(),
            cases: self.cases,
            ensembles: self.ensembles,
            sensitivities: raw.output.sensitivities,
            source: self.source,
        })
    }

    fn add_ensemble(&mut self, spec: EnsembleSpec) -> Result<(), StudyError> {
        let name_loc = {
            let mut l = spec.loc.clone();
            l.push(key("name"));
            l
        };
        if self.ensembles.iter().any(|e| e.name == spec.name) {
            return Err(self.err(
                &name_loc,
                format!(
                    "two ensembles are called `{}`: give each a distinct `name`",
                    spec.name
                ),
            ));
        }
        let reference = match &spec.reference {
            None => 0,
            Some((r, loc)) => match self.index_of(r) {
                Some(i) if matches!(self.cases[i].role, Role::Baseline | Role::Explicit) => i,
                _ => {
                    return Err(self.err(
                        loc,
                        format!("no case `{r}`: the reference of an ensemble must be the baseline or a [[case]]"),
                    ));
                }
            },
        };
        let members = spec.expand().map_err(|(loc, m)| self.err(&loc, m))?;
        let index = self.ensembles.len();
        let base_config = self.configs[reference].clone();
        let base_origins = self.cases[reference].origins.clone();
        let mut indices = Vec::with_capacity(members.len());
        for mut member in members {
            self.unique(&member.name, &name_loc)?;
            member.overrides.sort_by_key(|(p, _, _)| p != "model.name");
            let (config, origins) = self.apply(&base_config, &base_origins, &member.overrides)?;
            let case = self.finish(&config, &member.name, &origins)?;
            let parameters = member
                .overrides
                .iter()
                .map(|(p, v, _)| (p.clone(), v.clone()))
                .collect();
            indices.push(self.cases.len());
            self.push(
                case,
                config,
                Role::Member(index),
                String::new(),
                Some(reference),
                spec.warm_start,
                parameters,
                origins,
            );
        }
        self.ensembles.push(Ensemble {
            name: spec.name.clone(),
            kind: spec.kind,
            description: spec.description.clone(),
            members: indices,
            reference,
            parameters: spec.parameters(),
        });
        Ok(())
    }

    /// Applies overrides to a config; an error points at the override.
    fn apply(
        &self,
        base: &Config,
        base_origins: &[(String, Vec<Seg>)],
        overrides: &[(String, Value, Vec<Seg>)],
    ) -> Result<(Config, Origins), StudyError> {
        let mut config = base.clone();
        let mut origins = base_origins.to_vec();
        for (path, value, loc) in overrides {
            config
                .set(path, value, &self.dir)
                .map_err(|m| self.err(loc, m))?;
            origins.push((path.clone(), loc.clone()));
        }
        Ok((config, origins))
    }

    fn finish(
        &self,
        config: &Config,
        name: &str,
        origins: &[(String, Vec<Seg>)],
    ) -> Result<Case, StudyError> {
        config.finish(name).map_err(|(field, message)| {
            let loc = find_origin(origins, &field)
                .or_else(|| find_origin(origins, "model.name"))
                .unwrap_or(&[]);
            let message = if self.cases.is_empty() {
                message
            } else {
                format!("case `{name}`: {message}")
            };
            self.err(loc, message)
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        case: Case,
        config: Config,
        role: Role,
        description: String,
        reference: Option<usize>,
        warm_start: bool,
        parameters: Vec<(String, Value)>,
        origins: Vec<(String, Vec<Seg>)>,
    ) {
        self.cases.push(PlannedCase {
            case,
            role,
            description,
            reference,
            warm_start,
            parameters,
            duplicate_of: None,
            origins,
        });
        self.configs.push(config);
    }

    fn index_of(&self, name: &str) -> Option<usize> {
        self.cases.iter().position(|c| c.case.name == name)
    }

    fn unique(&self, name: &str, loc: &[Seg]) -> Result<(), StudyError> {
        if self.index_of(name).is_some() {
            return Err(self.err(
                loc,
                format!("two cases are called `{name}`: case names must be unique (they name the result directories)"),
            ));
        }
        Ok(())
    }

    fn mark_duplicates(&mut self) {
        for i in 1..self.cases.len() {
            let original = (0..i).find(|&j| {
                self.cases[j].duplicate_of.is_none()
                    && self.cases[j].case.same_problem(&self.cases[i].case)
            });
            self.cases[i].duplicate_of = original;
        }
    }

    /// A case on another track than its reference is compared with the first
    /// member of its ensemble on that track with the reference's model and
    /// battery, if there is one, else with nothing: lap times of different
    /// tracks do not compare and their solutions do not warm-start each
    /// other.
    fn finish_references(&mut self) {
        for i in 0..self.cases.len() {
            let Some(r) = self.cases[i].reference else {
                continue;
            };
            if self.cases[r].case.track == self.cases[i].case.track {
                continue;
            }
            let new_ref = match self.cases[i].role {
                Role::Member(e) => {
                    let (rc, tc) = (&self.cases[r].case, &self.cases[i].case);
                    self.ensembles[e].members.iter().copied().find(|&m| {
                        let mc = &self.cases[m].case;
                        mc.track == tc.track && mc.model == rc.model && mc.battery == rc.battery
                    })
                }
                _ => None,
            };
            self.cases[i].reference = new_ref.filter(|&m| m != i);
        }
        for i in 0..self.cases.len() {
            let from = self.cases[i]
                .reference
                .filter(|_| self.cases[i].warm_start)
                .map(|r| self.cases[r].case.name.clone());
            self.cases[i].case.warm_start_from = from;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::find_origin;
    use crate::source::Seg;

    #[test]
    fn runner_errors_on_a_whole_section_find_the_value_named() {
        use super::find_runner_origin;
        let origins = vec![
            (
                "car.chassis.mass_kg".to_string(),
                Seg::keys("car.chassis.mass_kg"),
            ),
            (
                "car.battery.max_power_w".to_string(),
                Seg::keys("car.battery.max_power_w"),
            ),
        ];
        let msg = "battery.max_power_w = 1e9: too large";
        assert_eq!(
            find_runner_origin(&origins, "car", msg),
            Some(&origins[1].1[..])
        );
        assert_eq!(
            find_runner_origin(&origins, "car", "missing field `x`"),
            None
        );
        assert_eq!(
            find_runner_origin(&origins[..1], "car", "anything"),
            Some(&origins[0].1[..])
        );
        assert_eq!(
            find_runner_origin(&origins, "car.chassis.mass_kg", ""),
            Some(&origins[0].1[..])
        );
    }

    #[test]
    fn origins_match_by_path_prefix() {
        let origins = vec![
            (
                "car.battery.capacity_ah".to_string(),
                Seg::keys("car.battery.capacity_ah"),
            ),
            (
                "car.motor.type".to_string(),
                vec![Seg::Key("case".into()), Seg::Index(0)],
            ),
        ];
        assert_eq!(
            find_origin(&origins, "car.battery.capacity_ah"),
            Some(&origins[0].1[..])
        );
        assert_eq!(find_origin(&origins, "car.motor"), Some(&origins[1].1[..]));
        assert_eq!(
            find_origin(&origins, "car.motor.type.x"),
            Some(&origins[1].1[..])
        );
        assert_eq!(find_origin(&origins, "car.battery.capacity"), None);
    }
}
