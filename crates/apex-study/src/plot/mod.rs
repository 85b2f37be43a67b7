//! Figures of a run, in the manner of the paper's figures 4-7, as PNG and
//! SVG.
//!
//! - `plots/speed*`: speed, the running time difference to the first case
//!   (`Delta t(s)`, [`crate::delta`]) and longitudinal acceleration against
//!   s, the compared cases overlaid (paper figure 5);
//! - `plots/soc*`: state of charge against s, overlaid;
//! - `cases/<case>/map`: the path on the track map coloured by speed
//!   (figure 4); `cases/<case>/power`: engine, battery and motor power
//!   (figure 6); `cases/<case>/adherence`: lateral over normal force against
//!   longitudinal over normal force per axle (figure 7);
//! - `cases/<case>/width-price`, `width-price-map`: with sensitivities, the
//!   lap time per metre of track width against s and on the map;
//! - `plots/<ensemble>-<parameter>`: lap time against each swept or sampled
//!   parameter; `plots/<ensemble>-mesh`: lap time and solve time against
//!   the mesh step; `plots/<ensemble>-histogram`: lap times of a Monte
//!   Carlo ensemble; `plots/<ensemble>-speed-prediction`: with
//!   sensitivities, a grid's re-solved speed changes beside their
//!   first-order predictions from the reference's speed derivatives;
//! - `plots/lap-times`: lap time per lap of the stints;
//!   `plots/<ensemble>-pareto-<budget>`: lap time against the energy per
//!   lap under a swept budget, the budget's price as the front's slope.
//!
//! The compared cases are the baseline, the `[[case]]` tables and the
//! members of fidelity ablations (the cases one reads side by side); speed
//! and charge are overlaid per track. A figure whose columns are missing
//! is skipped with a note in the summary, never an error; so is a figure
//! that fails to draw.

mod map;
mod panels;
mod prediction;
mod prices;
mod strategy;
mod style;

use std::collections::BTreeMap;
use std::path::Path;

use apex_ocp::Trajectory;

use crate::delta::delta_time;
use crate::ensemble::{EnsembleKind, label};
use crate::execute::RunReport;
use crate::manifest::number;
use crate::study::{Role, Study};

use map::TrackMap;
use panels::{Mark, Panel, Panels, Series};
use style::Figure;

/// Most cases overlaid in one figure (the palette's size).
pub const MAX_OVERLAY: usize = 8;

/// Draws every figure of a run under `dir` (the result directory, with
/// `plots/` and `cases/<case>/` created). Returns the files written,
/// relative to `dir`, and notes on what was skipped.
pub fn render_all(study: &Study, report: &RunReport, dir: &Path) -> (Vec<String>, Vec<String>) {
    let mut out = Output {
        dir,
        files: Vec::new(),
        notes: Vec::new(),
    };
    let compared = compared_cases(study, report);

    // Overlays, one set per track.
    let mut by_track: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for &i in &compared {
        let track = &study.cases[i].case.track;
        let first = compared
            .iter()
            .copied()
            .find(|&j| &study.cases[j].case.track == track)
            .unwrap_or(i);
        by_track.entry(first).or_default().push(i);
    }
    let baseline_track = &study.baseline().case.track;
    for (first, group) in &by_track {
        let track = &study.cases[*first].case.track;
        let suffix = if track == baseline_track {
            String::new()
        } else {
            format!(
                "-{}",
                label(&toml::Value::from(track.display().to_string()))
            )
        };
        let mut group = group.clone();
        if group.len() > MAX_OVERLAY {
            out.notes.push(format!(
                "plots/speed{suffix}, plots/soc{suffix}: only the first {MAX_OVERLAY} of {} compared cases are overlaid",
                group.len()
            ));
            group.truncate(MAX_OVERLAY);
        }
        let trajs: Vec<(String, &Trajectory)> = group
            .iter()
            .filter_map(|&i| {
                let t = report.outcomes[i].trajectory.as_deref()?;
                Some((case_label(study, report, i), t))
            })
            .collect();
        overlays(&mut out, study, &trajs, &suffix);
    }

    for &i in &compared {
        if let Some(t) = report.outcomes[i].trajectory.as_deref() {
            per_case(
                &mut out,
                &study.cases[i].case.name,
                &case_label(study, report, i),
                t,
            );
            if let Some(r) = report.outcomes[i].sensitivities.as_deref() {
                prices::width_prices(
                    &mut out,
                    &study.cases[i].case.name,
                    &case_label(study, report, i),
                    t,
                    r,
                );
            }
        }
    }
    for e in 0..study.ensembles.len() {
        ensemble_figures(&mut out, study, report, e);
        prediction::speed_prediction(&mut out, study, report, e);
        strategy::pareto(&mut out, study, report, e);
    }
    strategy::lap_times(&mut out, study, report);
    out.files.sort();
    (out.files, out.notes)
}

/// The cases one reads side by side, with a trajectory: the baseline, the
/// `[[case]]` tables and the members of fidelity ablations (not duplicates).
pub(crate) fn compared_cases(study: &Study, report: &RunReport) -> Vec<usize> {
    study
        .cases
        .iter()
        .enumerate()
        .filter(|(i, c)| {
            let shown = match c.role {
                Role::Baseline | Role::Explicit => true,
                Role::Member(e) => study.ensembles[e].kind == EnsembleKind::Fidelity,
            };
            shown && c.duplicate_of.is_none() && report.outcomes[*i].trajectory.is_some()
        })
        .map(|(i, _)| i)
        .collect()
}

struct Output<'a> {
    dir: &'a Path,
    files: Vec<String>,
    notes: Vec<String>,
}

impl Output<'_> {
    fn save(&mut self, fig: &impl Figure, rel_stem: &str) {
        let (sub, stem) = rel_stem.rsplit_once('/').unwrap_or(("", rel_stem));
        match style::save(fig, &self.dir.join(sub), stem) {
            Ok(_) => {
                self.files.push(format!("{rel_stem}.png"));
                self.files.push(format!("{rel_stem}.svg"));
            }
            Err(e) => self.notes.push(format!("{rel_stem}: not drawn: {e}")),
        }
    }

    fn skip(&mut self, rel_stem: &str, why: String) {
        self.notes.push(format!("{rel_stem}: skipped: {why}"));
    }
}

/// Legend label of a case: its name, with its status when not converged.
fn case_label(study: &Study, report: &RunReport, i: usize) -> String {
    let name = &study.cases[i].case.name;
    match report.outcomes[i].status.name() {
        "converged" => name.clone(),
        other => format!("{name} ({other})"),
    }
}

fn series_of(t: &Trajectory, column: &str, scale: f64) -> Option<Vec<(f64, f64)>> {
    let s = t.column("s_m")?;
    let y = t.column(column)?;
    Some(s.iter().zip(y).map(|(&s, &y)| (s, y * scale)).collect())
}

fn overlays(out: &mut Output<'_>, _study: &Study, trajs: &[(String, &Trajectory)], suffix: &str) {
    let stem = format!("plots/speed{suffix}");
    let speed: Vec<Series> = trajs
        .iter()
        .enumerate()
        .filter_map(|(k, (name, t))| {
            Some(Series::new(
                name.clone(),
                series_of(t, "u_mps", 1.0)?,
                Mark::Line,
                k,
            ))
        })
        .collect();
    if speed.is_empty() {
        out.skip(&stem, "no trajectory has the columns s_m and u_mps".into());
    } else {
        let mut panels = vec![Panel {
            x_label: "s [m]".into(),
            y_label: "speed u [m/s]".into(),
            series: speed,
            ..Panel::default()
        }];
        let accel: Vec<Series> = trajs
            .iter()
            .enumerate()
            .filter_map(|(k, (name, t))| {
                Some(Series::new(
                    name.clone(),
                    series_of(t, "ax_mps2", 1.0)?,
                    Mark::Line,
                    k,
                ))
            })
            .collect();
        // The running time difference against the first case of the group
        // (the baseline, on its track); each case keeps its colour.
        let delta: Vec<Series> = trajs
            .iter()
            .enumerate()
            .skip(1)
            .filter_map(|(k, (name, t))| {
                Some(Series::new(
                    name.clone(),
                    delta_time(t, trajs[0].1)?,
                    Mark::Line,
                    k,
                ))
            })
            .collect();
        let title = if delta.is_empty() {
            "Speed and longitudinal acceleration"
        } else {
            "Speed, time difference and longitudinal acceleration"
        };
        if !delta.is_empty() {
            panels.push(Panel {
                x_label: "s [m]".into(),
                y_label: format!("Δt to {} [s]", trajs[0].0),
                series: delta,
                ..Panel::default()
            });
        }
        if accel.is_empty() {
            out.notes.push(format!(
                "{stem}: acceleration panel skipped: no trajectory has the column ax_mps2"
            ));
        } else {
            panels.push(Panel {
                x_label: "s [m]".into(),
                y_label: "longitudinal acc. [m/s²]".into(),
                series: accel,
                ..Panel::default()
            });
        }
        out.save(&Panels::new(title, panels), &stem);
    }

    let stem = format!("plots/soc{suffix}");
    let soc: Vec<Series> = trajs
        .iter()
        .enumerate()
        .filter_map(|(k, (name, t))| {
            Some(Series::new(
                name.clone(),
                series_of(t, "soc", 100.0)?,
                Mark::Line,
                k,
            ))
        })
        .collect();
    if soc.is_empty() {
        out.skip(&stem, "no trajectory has the column soc".into());
    } else {
        let panel = Panel {
            x_label: "s [m]".into(),
            y_label: "state of charge [%]".into(),
            series: soc,
            ..Panel::default()
        };
        let mut fig = Panels::new("Battery state of charge", vec![panel]);
        fig.size = (1200, 600);
        out.save(&fig, &stem);
    }
}

fn per_case(out: &mut Output<'_>, name: &str, title: &str, t: &Trajectory) {
    let stem = format!("cases/{name}/map");
    match TrackMap::from_trajectory(format!("{title}: path coloured by speed"), t) {
        Some(map) => {
            if map.edges.is_none() {
                out.notes.push(format!(
                    "{stem}: track edges not drawn: they need n_m, alpha_rad, w_left_m and w_right_m"
                ));
            }
            out.save(&map, &stem);
        }
        None => out.skip(&stem, "the trajectory lacks x_m, y_m or u_mps".into()),
    }

    let stem = format!("cases/{name}/power");
    let wanted = [
        ("P_e_W", "engine"),
        ("P_b_W", "battery"),
        ("P_m_W", "motor"),
    ];
    let series: Vec<Series> = wanted
        .iter()
        .enumerate()
        .filter_map(|(k, (col, label))| {
            Some(Series::new(*label, series_of(t, col, 1e-3)?, Mark::Line, k))
        })
        .collect();
    let missing: Vec<&str> = wanted
        .iter()
        .filter(|(c, _)| t.column(c).is_none())
        .map(|(c, _)| *c)
        .collect();
    if series.is_empty() {
        out.skip(
            &stem,
            format!("the trajectory has none of {}", missing.join(", ")),
        );
    } else {
        if !missing.is_empty() {
            out.notes.push(format!(
                "{stem}: without {} (not in the trajectory)",
                missing.join(", ")
            ));
        }
        let panel = Panel {
            x_label: "s [m]".into(),
            y_label: "power [kW]".into(),
            series,
            ..Panel::default()
        };
        let mut fig = Panels::new(
            format!("{title}: engine, battery and motor power"),
            vec![panel],
        );
        fig.size = (1200, 600);
        out.save(&fig, &stem);
    }

    let stem = format!("cases/{name}/adherence");
    let panel = |points: Vec<(f64, f64)>, caption: &str, mu: f64| Panel {
        caption: Some(format!("{caption} (friction limit mu = {mu:.2})")),
        x_label: "longitudinal force / normal load [-]".into(),
        y_label: "lateral force / normal load [-]".into(),
        series: vec![Series::new("nodes", points, Mark::Points, 0)],
        circle: Some(mu),
    };
    match (adherence_points(t, 'f'), adherence_points(t, 'r')) {
        (Some(f), Some(r)) => {
            let (mu_f, mu_r) = (friction_limit(t, 'f', &f), friction_limit(t, 'r', &r));
            let fig = Panels::new(
                format!("{title}: adherence"),
                vec![panel(f, "front axle", mu_f), panel(r, "rear axle", mu_r)],
            )
            .side_by_side();
            out.save(&fig, &stem);
        }
        _ => out.skip(
            &stem,
            "the trajectory has neither Fx_<axle>_over_N and Fy_<axle>_over_N nor S_<axle>_N, F_<axle>_N and N_<axle>_N for both axles"
                .into(),
        ),
    }
}

/// The friction coefficient of an axle, recovered from the model's
/// `adherence_<axle>` column (`|F| / (mu N)`) and the force ratios
/// `|F| / N`: the median of their quotient where the tyre is well loaded.
/// 1 when the column is missing.
fn friction_limit(t: &Trajectory, axle: char, points: &[(f64, f64)]) -> f64 {
    let Some(use_) = t.column(&format!(
        "adherence_{}",
        if axle == 'f' { "front" } else { "rear" }
    )) else {
        return 1.0;
    };
    if use_.len() != points.len() {
        return 1.0; // some nodes were dropped: the columns no longer align
    }
    let mut mu: Vec<f64> = points
        .iter()
        .zip(use_)
        .filter(|(_, a)| **a > 0.3)
        .map(|((x, y), a)| x.hypot(*y) / a)
        .filter(|m| m.is_finite())
        .collect();
    if mu.is_empty() {
        return 1.0;
    }
    mu.sort_by(f64::total_cmp);
    mu[mu.len() / 2]
}

/// (longitudinal, lateral) tyre force over normal load at each node of one
/// axle (`'f'` or `'r'`): the ratio columns if the trajectory has them, else
/// the single-track model's forces, `S` longitudinal and `F` lateral (spec
/// section 5), over the load `N`.
fn adherence_points(t: &Trajectory, axle: char) -> Option<Vec<(f64, f64)>> {
    let col = |name: String| t.column(&name);
    if let (Some(x), Some(y)) = (
        col(format!("Fx_{axle}_over_N")),
        col(format!("Fy_{axle}_over_N")),
    ) {
        return Some(x.iter().copied().zip(y.iter().copied()).collect());
    }
    let s = col(format!("S_{axle}_N"))?;
    let f = col(format!("F_{axle}_N"))?;
    let n = col(format!("N_{axle}_N"))?;
    Some(
        s.iter()
            .zip(f)
            .zip(n)
            .filter(|(_, n)| **n > 0.0)
            .map(|((s, f), n)| (s / n, f / n))
            .collect(),
    )
}

fn ensemble_figures(out: &mut Output<'_>, study: &Study, report: &RunReport, e: usize) {
    let ens = &study.ensembles[e];
    if ens.kind == EnsembleKind::Fidelity {
        return;
    }
    let value_of = |i: usize, path: &str| -> Option<f64> {
        study.cases[i]
            .parameters
            .iter()
            .rev()
            .find(|(p, _)| p == path)
            .and_then(|(_, v)| number(v))
    };
    let lap = |i: usize| report.outcomes[i].lap_time_s;
    let converged: Vec<usize> = ens
        .members
        .iter()
        .copied()
        .filter(|&i| lap(i).is_some())
        .collect();
    let failed = ens.members.len() - converged.len();
    let failed_note = if failed > 0 {
        format!(" ({failed} members without a lap time are not shown)")
    } else {
        String::new()
    };

    for path in &ens.parameters {
        let stem = if path == "mesh.ds_m" && ens.kind == EnsembleKind::Grid {
            format!("plots/{}-mesh", ens.name)
        } else {
            format!(
                "plots/{}-{}",
                ens.name,
                path.strip_prefix("car.").unwrap_or(path).replace('.', "-")
            )
        };
        let members: Vec<usize> = converged
            .iter()
            .copied()
            .filter(|&i| value_of(i, path).is_some())
            .collect();
        let pts: Vec<(f64, f64, f64)> = members
            .iter()
            .filter_map(|&i| Some((value_of(i, path)?, lap(i)?, report.outcomes[i].solve_time_s)))
            .collect();
        // A grid over several axes: one line per combination of the other
        // axes' values (e.g. one per collocation scheme in a mesh study),
        // when each such line has one member per value of `path`.
        let group_of = |i: usize| -> String {
            ens.parameters
                .iter()
                .filter(|p| *p != path)
                .filter_map(|p| {
                    let (q, v) = study.cases[i]
                        .parameters
                        .iter()
                        .rev()
                        .find(|(q, _)| q == p)?;
                    Some(format!(
                        "{}={}",
                        q.rsplit('.').next().unwrap_or(q),
                        label(v)
                    ))
                })
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut groups: BTreeMap<String, Vec<(f64, f64, f64)>> = BTreeMap::new();
        for (&i, &pt) in members.iter().zip(&pts) {
            groups.entry(group_of(i)).or_default().push(pt);
        }
        for g in groups.values_mut() {
            g.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        let grouped = ens.kind == EnsembleKind::Grid
            && groups.len() > 1
            && groups
                .values()
                .all(|g| g.windows(2).all(|w| w[0].0 != w[1].0));
        let group_series = |pick: fn(&(f64, f64, f64)) -> f64| -> Vec<Series> {
            groups
                .iter()
                .enumerate()
                .map(|(c, (name, g))| {
                    Series::new(
                        name.clone(),
                        g.iter().map(|p| (p.0, pick(p))).collect(),
                        Mark::LinePoints,
                        c,
                    )
                })
                .collect()
        };
        if pts.is_empty() {
            let why = if converged.is_empty() {
                "no member converged".to_string()
            } else {
                format!("`{path}` has no numeric values")
            };
            out.skip(&stem, why);
            continue;
        }
        let mut means: BTreeMap<u64, (f64, f64, usize)> = BTreeMap::new();
        for &(x, y, _) in &pts {
            let m = means.entry(x.to_bits()).or_insert((x, 0.0, 0));
            m.1 += y;
            m.2 += 1;
        }
        let mut mean_line: Vec<(f64, f64)> =
            means.values().map(|&(x, s, n)| (x, s / n as f64)).collect();
        mean_line.sort_by(|a, b| a.0.total_cmp(&b.0));
        let one_per_value = means.len() == pts.len();
        let lap_series = if grouped {
            group_series(|p| p.1)
        } else if ens.kind == EnsembleKind::Grid && one_per_value {
            vec![Series::new("", mean_line.clone(), Mark::LinePoints, 0)]
        } else if ens.kind == EnsembleKind::Grid {
            vec![
                Series::new(
                    "members",
                    pts.iter().map(|p| (p.0, p.1)).collect(),
                    Mark::Points,
                    0,
                ),
                Series::new(
                    "mean over the other parameters",
                    mean_line.clone(),
                    Mark::LinePoints,
                    1,
                ),
            ]
        } else {
            vec![Series::new(
                "",
                pts.iter().map(|p| (p.0, p.1)).collect(),
                Mark::Points,
                0,
            )]
        };
        let mut panels = vec![Panel {
            x_label: path.clone(),
            y_label: "lap time [s]".into(),
            series: lap_series,
            ..Panel::default()
        }];
        let title;
        if path == "mesh.ds_m" && ens.kind == EnsembleKind::Grid {
            let mut solve: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.2)).collect();
            solve.sort_by(|a, b| a.0.total_cmp(&b.0));
            panels[0].x_label = "mesh step ds [m]".into();
            panels.push(Panel {
                x_label: "mesh step ds [m]".into(),
                y_label: "solve time [s]".into(),
                series: if grouped {
                    group_series(|p| p.2)
                } else {
                    vec![Series::new(
                        "",
                        solve,
                        if one_per_value {
                            Mark::LinePoints
                        } else {
                            Mark::Points
                        },
                        2,
                    )]
                },
                ..Panel::default()
            });
            title = format!(
                "{}: lap time and solve time against the mesh step{failed_note}",
                ens.name
            );
        } else {
            title = format!("{}: lap time against {path}{failed_note}", ens.name);
        }
        out.save(&Panels::new(title, panels), &stem);
    }

    if ens.kind == EnsembleKind::MonteCarlo {
        let stem = format!("plots/{}-histogram", ens.name);
        let laps: Vec<f64> = converged.iter().filter_map(|&i| lap(i)).collect();
        if laps.len() < 2 {
            out.skip(&stem, "fewer than two members converged".into());
            return;
        }
        let (lo, hi) = laps
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
                (a.min(t), b.max(t))
            });
        let bins = ((laps.len() as f64).sqrt().ceil() as usize).clamp(5, 30);
        let width = if hi > lo {
            (hi - lo) / bins as f64
        } else {
            1e-3
        };
        let mut counts = vec![0usize; bins];
        for &t in &laps {
            let b = (((t - lo) / width) as usize).min(bins - 1);
            counts[b] += 1;
        }
        let bars: Vec<(f64, f64)> = counts
            .iter()
            .enumerate()
            .map(|(b, &c)| (lo + (b as f64 + 0.5) * width, c as f64))
            .collect();
        let panel = Panel {
            x_label: "lap time [s]".into(),
            y_label: "members".into(),
            series: vec![Series::new("", bars, Mark::Bars(width * 0.9), 0)],
            ..Panel::default()
        };
        let mut fig = Panels::new(
            format!(
                "{}: lap times of {} samples{failed_note}",
                ens.name,
                laps.len()
            ),
            vec![panel],
        );
        fig.size = (1200, 600);
        out.save(&fig, &stem);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn traj(names: &[&str], columns: Vec<Vec<f64>>) -> Trajectory {
        Trajectory {
            length: 10.0,
            lap_time: 1.0,
            objective: 1.0,
            names: names.iter().map(|s| s.to_string()).collect(),
            columns,
            controls: Vec::new(),
            control_samples: Vec::new(),
            midpoints: Vec::new(),
        }
    }

    #[test]
    fn adherence_comes_from_ratios_or_from_the_model_forces() {
        let t = traj(&["Fx_f_over_N", "Fy_f_over_N"], vec![vec![0.1], vec![0.2]]);
        assert_eq!(adherence_points(&t, 'f'), Some(vec![(0.1, 0.2)]));
        assert_eq!(adherence_points(&t, 'r'), None);
        // S longitudinal, F lateral, N load (spec section 5).
        let t = traj(
            &["S_r_N", "F_r_N", "N_r_N"],
            vec![vec![100.0, 1.0], vec![-300.0, 1.0], vec![1000.0, 0.0]],
        );
        assert_eq!(adherence_points(&t, 'r'), Some(vec![(0.1, -0.3)]));
    }
}
