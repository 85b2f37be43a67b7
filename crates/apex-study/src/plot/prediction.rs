//! `plots/<ensemble>-speed-prediction`: with sensitivities, a grid
//! ensemble's re-solved speed profiles beside their first-order
//! predictions from the reference's speed derivatives
//! ([`crate::prediction`]): the change of speed against the reference,
//! re-solved (lines) and predicted (points), and the prediction's error.

use super::Output;
use super::panels::{Mark, Panel, Panels, Series};
use crate::execute::RunReport;
use crate::prediction;
use crate::study::Study;

/// Members drawn (those with the largest relative parameter change).
const MOST_MEMBERS: usize = 4;

/// Every how many nodes a predicted point is drawn (so the line under it
/// stays visible).
const POINT_STRIDE: usize = 8;

/// A member drawn: its index, its predicted speed `(s, u)`, and how far
/// its parameters are from the reference's (relative, summed).
type Drawn = (usize, Vec<(f64, f64)>, f64);

/// Draws the figure of ensemble `e`, if its reference has speed
/// derivatives for the parameters it varies.
pub(super) fn speed_prediction(out: &mut Output<'_>, study: &Study, report: &RunReport, e: usize) {
    let ens = &study.ensembles[e];
    let Some(reference) = report.outcomes[ens.reference].trajectory.as_deref() else {
        return;
    };
    let mut members: Vec<Drawn> = ens
        .members
        .iter()
        .filter(|&&i| report.outcomes[i].lap_time_s.is_some())
        .filter_map(|&i| {
            let planned = &study.cases[i];
            let predicted = prediction::speed(study, report, planned)?;
            let (sens, values) = prediction::grid_member(study, report, planned)?;
            let distance: f64 = values
                .iter()
                .filter_map(|(path, v)| {
                    let p = sens.parameters.iter().find(|q| &q.path == path)?;
                    Some(((v - p.value) / p.value.abs().max(f64::MIN_POSITIVE)).abs())
                })
                .sum();
            (distance > 0.0).then_some((i, predicted, distance))
        })
        .collect();
    if members.is_empty() {
        return;
    }
    members.sort_by(|a, b| b.2.total_cmp(&a.2));
    members.truncate(MOST_MEMBERS);
    members.sort_by_key(|m| m.0);

    let stem = format!("plots/{}-speed-prediction", ens.name);
    let (mut change, mut error) = (Vec::new(), Vec::new());
    for (c, (i, predicted, _)) in members.iter().enumerate() {
        let Some(resolved) = report.outcomes[*i].trajectory.as_deref() else {
            continue;
        };
        let name = &study.cases[*i].case.name;
        let rows: Option<Vec<(f64, f64, f64)>> = predicted
            .iter()
            .map(|&(s, u)| {
                let u0 = prediction::speed_at(reference, s)?;
                Some((s, u - u0, prediction::speed_at(resolved, s)? - u0))
            })
            .collect();
        let Some(rows) = rows else {
            out.skip(&stem, format!("{name} has no speed profile"));
            return;
        };
        let color = c + 1;
        change.push(Series::new(
            format!("{name}: re-solved"),
            rows.iter().map(|&(s, _, r)| (s, r)).collect(),
            Mark::Line,
            color,
        ));
        change.push(Series::new(
            format!("{name}: predicted"),
            rows.iter()
                .step_by(POINT_STRIDE)
                .map(|&(s, p, _)| (s, p))
                .collect(),
            Mark::Points,
            color,
        ));
        error.push(Series::new(
            name.clone(),
            rows.iter().map(|&(s, p, r)| (s, p - r)).collect(),
            Mark::Line,
            color,
        ));
    }
    let reference_name = &study.cases[ens.reference].case.name;
    let panels = vec![
        Panel {
            x_label: "s [m]".into(),
            y_label: format!("u - u({reference_name}) [m/s]"),
            series: change,
            ..Panel::default()
        },
        Panel {
            x_label: "s [m]".into(),
            y_label: "predicted - re-solved [m/s]".into(),
            series: error,
            ..Panel::default()
        },
    ];
    let fig = Panels::new(
        format!(
            "{}: speed change against {reference_name}, re-solved and first-order predicted",
            ens.name
        ),
        panels,
    );
    out.save(&fig, &stem);
}
