//! `summary.json` and `summary.md`: one row per case, in manifest order.
//!
//! The JSON is the machine-readable record (read back with serde); the
//! Markdown is the same table for people. Differences are taken to each
//! case's reference (the baseline unless the manifest says otherwise), in
//! seconds and percent of the reference's lap time.

use std::collections::HashMap;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use crate::case::StageOutcome;
use crate::delta::{DeltaSummary, Stretch, delta_time};
use crate::execute::RunReport;
use crate::study::{Role, Study};

/// Everything `summary.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Experiment name.
    pub experiment: String,
    /// Experiment description.
    pub description: String,
    /// Markdown notes from the manifest.
    #[serde(default)]
    pub experiment_notes: String,
    /// Source of the published lap times, if the manifest gives any.
    #[serde(default)]
    pub published_source: Option<String>,
    /// The manifest file, as given.
    pub manifest: String,
    /// Version of apex-study that wrote the file.
    pub apex_version: String,
    /// The runner's description.
    pub runner: String,
    /// Name of the baseline case.
    pub baseline: String,
    /// Worker threads.
    pub threads: usize,
    /// Wall time of the solves \[s\].
    pub wall_time_s: f64,
    /// Sum of the solve times of the cases actually solved \[s\].
    pub case_time_sum_s: f64,
    /// Parallel speed-up: `case_time_sum_s / wall_time_s`.
    pub speedup: f64,
    /// Cases converged / acceptable / failed.
    pub counts: Counts,
    /// Every case, in manifest order.
    pub cases: Vec<CaseSummary>,
    /// Statistics per ensemble.
    pub ensembles: Vec<EnsembleSummary>,
    /// Plot files written, relative to the result directory.
    pub plots: Vec<String>,
    /// Plots skipped and other remarks.
    pub notes: Vec<String>,
}

/// Number of cases per status.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counts {
    /// Converged.
    pub converged: usize,
    /// Acceptable only.
    pub acceptable: usize,
    /// Failed.
    pub failed: usize,
}

/// One parameter of a case: path and value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Parameter {
    /// Parameter path (`car.battery.capacity_ah`).
    pub path: String,
    /// Its value.
    pub value: serde_json::Value,
}

/// One control's zig-zag measure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ZigZag {
    /// Control name.
    pub control: String,
    /// As [`apex_ocp::Trajectory::control_zigzag`] defines it (about 0 for a
    /// smooth control, 1 for one alternating sample by sample).
    pub value: f64,
}

/// One row of the summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseSummary {
    /// Case name.
    pub name: String,
    /// `baseline`, `case` or `member`.
    pub role: String,
    /// The ensemble it belongs to.
    pub ensemble: Option<String>,
    /// The case it is compared with.
    pub reference: Option<String>,
    /// Whether it was warm-started from its reference.
    pub warm_started: bool,
    /// The earlier case with the same problem, whose outcome it shares.
    pub duplicate_of: Option<String>,
    /// Track file.
    pub track: String,
    /// Model (`pm`, `st-ce`, `st-dq`).
    pub model: String,
    /// Battery enabled.
    pub battery: bool,
    /// Mesh step \[m\].
    pub ds_m: f64,
    /// Collocation scheme.
    pub scheme: String,
    /// Homotopy stages.
    pub homotopy: Vec<String>,
    /// What distinguishes the case.
    pub parameters: Vec<Parameter>,
    /// `converged`, `acceptable` or `failed`.
    pub status: String,
    /// Why it failed.
    pub reason: Option<String>,
    /// Lap time \[s\] (converged cases only).
    pub lap_time_s: Option<f64>,
    /// Lap time minus the reference's \[s\].
    pub delta_s: Option<f64>,
    /// Published lap time of this case \[s\], if the manifest gives one.
    #[serde(default)]
    pub published_lap_time_s: Option<f64>,
    /// `delta_s` in percent of the reference's lap time.
    pub delta_pct: Option<f64>,
    /// Objective \[s\].
    pub objective: Option<f64>,
    /// Solver iterations.
    pub iterations: u32,
    /// Solve wall time \[s\].
    pub solve_time_s: f64,
    /// Mesh nodes.
    pub n_nodes: usize,
    /// NLP variables.
    pub n_variables: usize,
    /// NLP constraints.
    pub n_constraints: usize,
    /// Largest constraint violation.
    pub max_violation: Option<f64>,
    /// Homotopy stages as run.
    pub stages: Vec<StageOutcome>,
    /// Control zig-zag measures.
    pub zigzag: Vec<ZigZag>,
    /// How the lap uses the car (see [`crate::shape`]).
    #[serde(default)]
    pub shape: Option<crate::shape::LapShape>,
    /// The case's strategy, unless it is the default lap.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strategy: Option<apex_lap::Strategy>,
    /// Lap times, states of charge, energies and budgets.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy: Option<apex_lap::EnergyReport>,
    /// The trajectory file, relative to the result directory.
    pub trajectory: Option<String>,
    /// Where it gains and loses time against the baseline (compared cases
    /// on the baseline's track, see [`crate::delta`]).
    #[serde(default)]
    pub delta_time: Option<DeltaSummary>,
    /// Grid members whose reference has sensitivities: the first-order
    /// prediction `T0 + sum dT/dp (p - p0)` of the lap time \[s\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predicted_lap_time_s: Option<f64>,
    /// The lap time minus that prediction \[s\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prediction_error_s: Option<f64>,
    /// The largest difference over the lap between the speed profile and
    /// its first-order prediction from the reference's speed derivatives
    /// \[m/s\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_prediction_error_mps: Option<f64>,
    /// Remarks of the runner.
    pub notes: Vec<String>,
}

/// Lap-time statistics of one ensemble's converged members.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnsembleSummary {
    /// Ensemble name.
    pub name: String,
    /// `grid`, `monte-carlo` or `fidelity`.
    pub kind: String,
    /// The case it varies.
    pub reference: String,
    /// Parameter paths it varies.
    pub parameters: Vec<String>,
    /// Members.
    pub members: usize,
    /// Converged members.
    pub converged: usize,
    /// Mean lap time \[s\].
    pub mean_lap_time_s: Option<f64>,
    /// Sample standard deviation of the lap time \[s\].
    pub sd_lap_time_s: Option<f64>,
    /// Fastest lap \[s\].
    pub min_lap_time_s: Option<f64>,
    /// Slowest lap \[s\].
    pub max_lap_time_s: Option<f64>,
}

/// The trajectory file of a case, relative to the result directory.
pub fn trajectory_path(case: &str) -> String {
    format!("cases/{case}/trajectory.csv")
}

/// Each compared case's gains and losses against the baseline, by name.
fn delta_summaries(study: &Study, report: &RunReport) -> HashMap<String, DeltaSummary> {
    let Some(base) = report.outcomes[0].trajectory.as_deref() else {
        return HashMap::new();
    };
    let base_name = &study.baseline().case.name;
    crate::plot::compared_cases(study, report)
        .into_iter()
        .filter(|&i| i != 0)
        .filter_map(|i| {
            let t = report.outcomes[i].trajectory.as_deref()?;
            let channel = delta_time(t, base)?;
            Some((
                study.cases[i].case.name.clone(),
                DeltaSummary::of(base_name, &channel)?,
            ))
        })
        .collect()
}

impl Summary {
    /// Builds the summary of a run; `plots` and `notes` come from the
    /// plotting step.
    pub fn new(study: &Study, report: &RunReport, plots: Vec<String>, notes: Vec<String>) -> Self {
        let mut counts = Counts::default();
        let delta_of = delta_summaries(study, report);
        let cases: Vec<CaseSummary> = study
            .cases
            .iter()
            .zip(&report.outcomes)
            .zip(&report.warm_started)
            .map(|((planned, outcome), &warm)| {
                match outcome.status.name() {
                    "converged" => counts.converged += 1,
                    "acceptable" => counts.acceptable += 1,
                    _ => counts.failed += 1,
                }
                let c = &planned.case;
                let reference_lap = planned
                    .reference
                    .and_then(|r| report.outcomes[r].lap_time_s);
                let delta_s = outcome.lap_time_s.zip(reference_lap).map(|(t, r)| t - r);
                let delta_pct = delta_s.zip(reference_lap).map(|(d, r)| 100.0 * d / r);
                let predicted = crate::prediction::lap_time(study, report, planned);
                let speed_error = crate::prediction::speed(study, report, planned)
                    .zip(outcome.trajectory.as_deref())
                    .and_then(|(p, t)| crate::prediction::speed_error(&p, t));
                CaseSummary {
                    name: c.name.clone(),
                    role: match planned.role {
                        Role::Baseline => "baseline",
                        Role::Explicit => "case",
                        Role::Member(_) => "member",
                    }
                    .to_string(),
                    ensemble: match planned.role {
                        Role::Member(e) => Some(study.ensembles[e].name.clone()),
                        _ => None,
                    },
                    reference: planned.reference.map(|r| study.cases[r].case.name.clone()),
                    warm_started: warm,
                    duplicate_of: planned
                        .duplicate_of
                        .map(|d| study.cases[d].case.name.clone()),
                    track: c.track.display().to_string(),
                    model: c.model.name().to_string(),
                    battery: c.battery,
                    ds_m: c.ds_m,
                    scheme: c.scheme.clone(),
                    homotopy: c.homotopy.iter().map(|s| s.name().to_string()).collect(),
                    parameters: planned
                        .parameters
                        .iter()
                        .map(|(p, v)| Parameter {
                            path: p.clone(),
                            value: serde_json::to_value(v).unwrap_or(serde_json::Value::Null),
                        })
                        .collect(),
                    status: outcome.status.name().to_string(),
                    reason: outcome.status.reason().map(str::to_string),
                    lap_time_s: outcome.lap_time_s,
                    delta_s,
                    published_lap_time_s: study
                        .published
                        .as_ref()
                        .and_then(|p| p.lap_time_s.get(&c.name).copied()),
                    delta_pct,
                    objective: outcome.objective,
                    iterations: outcome.iterations,
                    solve_time_s: outcome.solve_time_s,
                    n_nodes: outcome.n_nodes,
                    n_variables: outcome.n_variables,
                    n_constraints: outcome.n_constraints,
                    max_violation: outcome.max_violation,
                    stages: outcome.stages.clone(),
                    zigzag: outcome
                        .zigzag
                        .iter()
                        .map(|(c, v)| ZigZag {
                            control: c.clone(),
                            value: *v,
                        })
                        .collect(),
                    shape: outcome.shape.clone(),
                    strategy: (!c.strategy.is_default()).then(|| c.strategy.clone()),
                    energy: outcome.energy.clone(),
                    trajectory: outcome
                        .trajectory
                        .as_ref()
                        .map(|_| trajectory_path(&c.name)),
                    delta_time: delta_of.get(&c.name).cloned(),
                    predicted_lap_time_s: predicted,
                    prediction_error_s: outcome.lap_time_s.zip(predicted).map(|(t, p)| t - p),
                    speed_prediction_error_mps: speed_error,
                    notes: outcome.notes.clone(),
                }
            })
            .collect();
        let ensembles = study
            .ensembles
            .iter()
            .map(|e| {
                let laps: Vec<f64> = e
                    .members
                    .iter()
                    .filter_map(|&m| report.outcomes[m].lap_time_s)
                    .collect();
                let n = laps.len();
                let mean = (n > 0).then(|| laps.iter().sum::<f64>() / n as f64);
                let sd = mean.filter(|_| n > 1).map(|m| {
                    (laps.iter().map(|t| (t - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
                });
                EnsembleSummary {
                    name: e.name.clone(),
                    kind: e.kind.name().to_string(),
                    reference: study.cases[e.reference].case.name.clone(),
                    parameters: e.parameters.clone(),
                    members: e.members.len(),
                    converged: n,
                    mean_lap_time_s: mean,
                    sd_lap_time_s: sd,
                    min_lap_time_s: laps.iter().copied().reduce(f64::min),
                    max_lap_time_s: laps.iter().copied().reduce(f64::max),
                }
            })
            .collect();
        let case_time_sum_s = report.case_time_sum_s(study);
        Summary {
            experiment: study.name.clone(),
            description: study.description.clone(),
            experiment_notes: study.notes.clone(),
            published_source: study.published.as_ref().map(|p| p.source.clone()),
            manifest: study.manifest.display().to_string(),
            apex_version: env!("CARGO_PKG_VERSION").to_string(),
            runner: report.runner.clone(),
            baseline: study.baseline().case.name.clone(),
            threads: report.threads,
            wall_time_s: report.wall_time_s,
            case_time_sum_s,
            speedup: if report.wall_time_s > 0.0 {
                case_time_sum_s / report.wall_time_s
            } else {
                0.0
            },
            counts,
            cases,
            ensembles,
            plots,
            notes,
        }
    }

    /// The summary as pretty-printed JSON.
    pub fn to_json(&self) -> String {
        // Serialising plain data to a string cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default() + "\n"
    }

    /// The summary as a Markdown report.
    pub fn to_markdown(&self) -> String {
        let mut md = String::new();
        let _ = writeln!(md, "# {}\n", self.experiment);
        if !self.description.is_empty() {
            let _ = writeln!(md, "{}\n", self.description.trim());
        }
        let _ = writeln!(md, "- manifest: `{}`", self.manifest);
        let _ = writeln!(md, "- runner: {}", self.runner);
        let _ = writeln!(
            md,
            "- cases: {} converged, {} acceptable, {} failed",
            self.counts.converged, self.counts.acceptable, self.counts.failed
        );
        let _ = writeln!(
            md,
            "- wall time {:.2} s on {} threads, sum of solve times {:.2} s: speed-up {:.2}\n",
            self.wall_time_s, self.threads, self.case_time_sum_s, self.speedup
        );
        let _ = writeln!(
            md,
            "| case | model | battery | ds [m] | parameters | status | lap time [s] | Δ [s] | Δ [%] | iterations | solve time [s] |"
        );
        let _ = writeln!(md, "|---|---|---|---:|---|---|---:|---:|---:|---:|---:|");
        for c in &self.cases {
            let params: Vec<String> = c
                .parameters
                .iter()
                .map(|p| format!("{}={}", short_path(&p.path), short_value(&p.value)))
                .collect();
            let mut status = c.status.clone();
            if let Some(d) = &c.duplicate_of {
                status.push_str(&format!(" (= {d})"));
            }
            let name = if c.role == "baseline" {
                format!("**{}**", c.name)
            } else {
                c.name.clone()
            };
            let _ = writeln!(
                md,
                "| {name} | {} | {} | {} | {} | {status} | {} | {} | {} | {} | {:.2} |",
                c.model,
                if c.battery { "on" } else { "off" },
                c.ds_m,
                escape(&params.join(", ")),
                opt(c.lap_time_s, 3),
                signed(c.delta_s, 3),
                signed(c.delta_pct, 2),
                c.iterations,
                c.solve_time_s
            );
        }
        if let Some(source) = &self.published_source {
            let _ = writeln!(md, "\n## Published values\n");
            let _ = writeln!(md, "Source: {source}\n");
            let _ = writeln!(
                md,
                "| case | lap time [s] | published [s] | difference [s] | difference [%] |"
            );
            let _ = writeln!(md, "|---|---:|---:|---:|---:|");
            for c in self
                .cases
                .iter()
                .filter(|c| c.published_lap_time_s.is_some())
            {
                let p = c.published_lap_time_s;
                let d = c.lap_time_s.zip(p).map(|(t, p)| t - p);
                let pct = d.zip(p).map(|(d, p)| 100.0 * d / p);
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {} | {} |",
                    c.name,
                    opt(c.lap_time_s, 3),
                    opt(p, 2),
                    signed(d, 3),
                    signed(pct, 2)
                );
            }
        }
        if !self.experiment_notes.trim().is_empty() {
            let _ = writeln!(md, "\n## About these results\n");
            let _ = writeln!(md, "{}", self.experiment_notes.trim());
        }
        self.shape_table(&mut md);
        self.delta_table(&mut md);
        self.energy_table(&mut md);
        let failures: Vec<&CaseSummary> =
            self.cases.iter().filter(|c| c.reason.is_some()).collect();
        if !failures.is_empty() {
            let _ = writeln!(md, "\n## Failures\n");
            for c in failures {
                let _ = writeln!(md, "- `{}`: {}", c.name, c.reason.as_deref().unwrap_or(""));
            }
        }
        if !self.ensembles.is_empty() {
            let _ = writeln!(md, "\n## Ensembles\n");
            let _ = writeln!(
                md,
                "| ensemble | kind | reference | members | converged | mean [s] | sd [s] | min [s] | max [s] |"
            );
            let _ = writeln!(md, "|---|---|---|---:|---:|---:|---:|---:|---:|");
            for e in &self.ensembles {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    e.name,
                    e.kind,
                    e.reference,
                    e.members,
                    e.converged,
                    opt(e.mean_lap_time_s, 3),
                    opt(e.sd_lap_time_s, 3),
                    opt(e.min_lap_time_s, 3),
                    opt(e.max_lap_time_s, 3)
                );
            }
            self.prediction_tables(&mut md);
        }
        if !self.plots.is_empty() {
            let _ = writeln!(md, "\n## Plots\n");
            for p in self.plots.iter().filter(|p| p.ends_with(".png")) {
                let _ = writeln!(md, "- [{p}]({p})");
            }
        }
        if !self.notes.is_empty() {
            let _ = writeln!(md, "\n## Notes\n");
            for n in &self.notes {
                let _ = writeln!(md, "- {n}");
            }
        }
        md
    }
}

impl Summary {
    /// Per grid ensemble whose reference has sensitivities: each member's
    /// lap time beside its first-order prediction and the difference.
    fn prediction_tables(&self, md: &mut String) {
        for e in &self.ensembles {
            let rows: Vec<&CaseSummary> = self
                .cases
                .iter()
                .filter(|c| {
                    c.ensemble.as_deref() == Some(&e.name) && c.predicted_lap_time_s.is_some()
                })
                .collect();
            if rows.is_empty() {
                continue;
            }
            let _ = writeln!(
                md,
                "\n### {}: first-order predictions from `{}`'s sensitivities\n\n\
                 `T0 + sum dT/dp (p - p0)`; error = lap time - prediction; speed error = the \
                 largest difference over the lap between the speed and its prediction \
                 `u0 + sum du/dp (p - p0)`.\n",
                e.name, e.reference
            );
            let _ = writeln!(
                md,
                "| member | parameters | lap time [s] | predicted [s] | error [s] | speed error [m/s] |"
            );
            let _ = writeln!(md, "|---|---|---:|---:|---:|---:|");
            for c in rows {
                let params: Vec<String> = c
                    .parameters
                    .iter()
                    .map(|p| format!("{} = {}", p.path, p.value))
                    .collect();
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {} | {} | {} |",
                    c.name,
                    params.join(", "),
                    opt(c.lap_time_s, 3),
                    opt(c.predicted_lap_time_s, 3),
                    opt(c.prediction_error_s, 3),
                    opt(c.speed_prediction_error_mps, 3)
                );
            }
        }
    }

    /// The "Where the cases gain and lose time" section: per compared case,
    /// the stretches of the lap over which its running time difference to
    /// the baseline falls and rises most.
    fn delta_table(&self, md: &mut String) {
        let rows: Vec<(&CaseSummary, &DeltaSummary)> = self
            .cases
            .iter()
            .filter_map(|c| Some((c, c.delta_time.as_ref()?)))
            .collect();
        if rows.is_empty() {
            return;
        }
        let _ = writeln!(md, "\n## Where the cases gain and lose time\n");
        let _ = writeln!(
            md,
            "The running time difference to the baseline, `Δt(s)` (the `Δt` panel of `plots/speed`), and the tenth of the lap over which it falls most and the tenth over which it rises most.\n"
        );
        let _ = writeln!(
            md,
            "| case | against | Δt at the line [s] | gains most | loses most |"
        );
        let _ = writeln!(md, "|---|---|---:|---|---|");
        // A case that loses on every stretch gains nowhere, and vice versa.
        let stretch = |s: &Stretch, sign: f64| {
            if sign * s.delta_s >= 0.0 {
                "nowhere".to_string()
            } else {
                format!(
                    "{:+.3} s over s = {:.0}-{:.0} m",
                    s.delta_s, s.from_m, s.to_m
                )
            }
        };
        for (c, d) in rows {
            let _ = writeln!(
                md,
                "| {} | {} | {:+.3} | {} | {} |",
                c.name,
                d.reference,
                d.at_line_s,
                stretch(&d.largest_gain, 1.0),
                stretch(&d.largest_loss, -1.0)
            );
        }
    }

    /// The "Energy strategy" section, when a case has a strategy: lap
    /// times, state of charge, energies per lap and budgets.
    fn energy_table(&self, md: &mut String) {
        if self.cases.iter().all(|c| c.strategy.is_none()) {
            return;
        }
        let _ = writeln!(md, "\n## Energy strategy\n");
        let _ = writeln!(
            md,
            "Energies per lap (averaged over a stint): engine output (fuel with an engine efficiency), battery deployed and recovered (DC-link side). A budget's price is the seconds per lap one more MJ per lap would save.\n"
        );
        let _ = writeln!(
            md,
            "| case | laps | lap times [s] | SoC start → end | engine [MJ] | deployed [MJ] | recovered [MJ] | budgets (use / limit MJ, price s/MJ) |"
        );
        let _ = writeln!(md, "|---|---:|---|---|---:|---:|---:|---|");
        for c in self.cases.iter().filter(|c| c.duplicate_of.is_none()) {
            let Some(e) = &c.energy else { continue };
            // A case without a lap time has no lap times and no prices: its
            // energies are the last iterate's.
            let solved = c.lap_time_s.is_some();
            let laps: Vec<String> = if solved {
                e.lap_times_s.iter().map(|t| format!("{t:.3}")).collect()
            } else {
                vec![format!("— ({})", c.status)]
            };
            let soc = match (e.soc_start, e.soc_end) {
                (Some(a), Some(b)) => format!("{a:.4} → {b:.4}"),
                _ => "—".into(),
            };
            let budgets: Vec<String> = e
                .budgets
                .iter()
                .map(|b| {
                    let price = if solved {
                        format!("{:.4}", b.price_s_per_mj)
                    } else {
                        "—".into()
                    };
                    format!("{}: {:.3} / {:.3}, {price}", b.name, b.use_mj, b.limit_mj)
                })
                .collect();
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {:.3} | {} | {} | {} |",
                c.name,
                e.lap_times_s.len(),
                laps.join(", "),
                soc,
                e.engine_energy_mj,
                opt(e.deploy_energy_mj, 3),
                opt(e.recovered_energy_mj, 3),
                if budgets.is_empty() {
                    "—".to_string()
                } else {
                    budgets.join("; ")
                },
            );
        }
    }

    /// The "Lap shape" section: battery use, state of charge and what
    /// limits braking and acceleration, per case (see [`crate::shape`]).
    fn shape_table(&self, md: &mut String) {
        let rows: Vec<(&CaseSummary, &crate::shape::LapShape)> = self
            .cases
            .iter()
            .filter(|c| c.duplicate_of.is_none())
            .filter_map(|c| c.shape.as_ref().map(|s| (c, s)))
            .collect();
        if rows.is_empty() {
            return;
        }
        let pct = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{:.0}", 100.0 * v));
        let _ = writeln!(md, "\n## Lap shape\n");
        let _ = writeln!(
            md,
            "Shares of lap time (see `apex_study::shape`): battery current at its discharge / charge limit / in between (not idle); state of charge at the first and last node and its range; braking time with an axle's adherence use >= 0.95; accelerating time with the engine at full power, and with an axle's adherence saturated.\n"
        );
        let _ = writeln!(
            md,
            "| case | battery at discharge limit [%] | at charge limit [%] | in between [%] | SoC start → end | SoC range | braking adherence-limited [%] | accelerating at full power [%] | accelerating adherence-limited [%] |"
        );
        let _ = writeln!(md, "|---|---:|---:|---:|---|---|---:|---:|---:|");
        for (c, s) in rows {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {:.4} → {:.4} | {:.4} .. {:.4} | {} | {} | {} |",
                c.name,
                pct(s.battery_discharge_limit),
                pct(s.battery_charge_limit),
                pct(s.battery_in_between),
                s.soc_start,
                s.soc_end,
                s.soc_range.0,
                s.soc_range.1,
                pct(Some(s.braking_adherence_limited)),
                pct(Some(s.accelerating_power_limited)),
                pct(Some(s.accelerating_adherence_limited)),
            );
        }
    }
}

fn short_path(p: &str) -> &str {
    p.strip_prefix("car.").unwrap_or(p)
}

fn short_value(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => crate::ensemble::label(&toml::Value::from(s.as_str())),
        serde_json::Value::Number(n) => match n.as_f64() {
            Some(f) if n.is_f64() => format!("{}", round_sig(f, 6)),
            _ => n.to_string(),
        },
        other => other.to_string(),
    }
}

fn round_sig(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

fn escape(s: &str) -> String {
    s.replace('|', "\\|")
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".to_string(), |x| format!("{x:.digits$}"))
}

fn signed(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".to_string(), |x| format!("{x:+.digits$}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_shortened_for_tables() {
        assert_eq!(short_value(&serde_json::json!(0.1 + 0.2)), "0.3");
        assert_eq!(short_value(&serde_json::json!(50)), "50");
        assert_eq!(
            short_value(&serde_json::json!("../t/Mugello.kappa.csv")),
            "mugello"
        );
        assert_eq!(short_path("car.battery.capacity_ah"), "battery.capacity_ah");
        assert_eq!(signed(Some(2.05), 2), "+2.05");
        assert_eq!(opt(None, 2), "—");
    }
}
