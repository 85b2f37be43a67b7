//! Figures of energy strategies: lap time per lap of the stints, and the
//! Pareto front of lap time against a budget's energy per lap with each
//! member's price drawn as the slope of the front.

use super::Output;
use super::panels::{Mark, Panel, Panels, Series};
use crate::execute::RunReport;
use crate::study::Study;

/// `plots/lap-times`: every stint's lap times against the lap number, the
/// baseline's lap as a reference line.
pub(super) fn lap_times(out: &mut Output<'_>, study: &Study, report: &RunReport) {
    let mut series = Vec::new();
    let mut most = 0;
    for (i, o) in report.outcomes.iter().enumerate() {
        let Some(e) = o.energy.as_ref().filter(|e| e.lap_times_s.len() > 1) else {
            continue;
        };
        if study.cases[i].duplicate_of.is_some() || o.lap_time_s.is_none() {
            continue;
        }
        most = most.max(e.lap_times_s.len());
        let points = e
            .lap_times_s
            .iter()
            .enumerate()
            .map(|(k, &t)| ((k + 1) as f64, t))
            .collect();
        series.push(Series::new(
            study.cases[i].case.name.clone(),
            points,
            Mark::LinePoints,
            series.len() + 1,
        ));
    }
    if series.is_empty() {
        return;
    }
    let baseline = study
        .cases
        .iter()
        .position(|c| c.case.name == study.baseline().case.name);
    if let Some(t) = baseline.and_then(|b| report.outcomes[b].lap_time_s) {
        series.push(Series::new(
            format!("{} (one lap)", study.baseline().case.name),
            vec![(1.0, t), (most as f64, t)],
            Mark::Line,
            0,
        ));
    }
    let panel = Panel {
        x_label: "lap".into(),
        y_label: "lap time [s]".into(),
        series,
        ..Panel::default()
    };
    let mut fig = Panels::new("Lap time per lap of the stints", vec![panel]);
    fig.size = (1000, 600);
    out.save(&fig, "plots/lap-times");
}

/// `plots/<ensemble>-pareto-<budget>`: lap time against the energy per lap
/// the members use under a swept budget, with a short segment of slope
/// `-price` through each member (the front's slope where the budget bites).
pub(super) fn pareto(out: &mut Output<'_>, study: &Study, report: &RunReport, e: usize) {
    let ens = &study.ensembles[e];
    for (path, budget) in [
        (
            "strategy.engine_energy_per_lap_mj",
            apex_lap::strategy::ENGINE_BUDGET,
        ),
        (
            "strategy.deploy_per_lap_mj",
            apex_lap::strategy::DEPLOY_BUDGET,
        ),
    ] {
        if !ens.parameters.iter().any(|p| p == path) {
            continue;
        }
        let mut pts: Vec<(f64, f64, f64)> = ens
            .members
            .iter()
            .filter_map(|&i| {
                let o = &report.outcomes[i];
                let b = o
                    .energy
                    .as_ref()?
                    .budgets
                    .iter()
                    .find(|b| b.name == budget)?;
                let laps = o.energy.as_ref()?.lap_times_s.len().max(1) as f64;
                Some((b.use_mj, o.lap_time_s? / laps, b.price_s_per_mj))
            })
            .collect();
        if pts.len() < 2 {
            continue;
        }
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let span = pts.last().map_or(1.0, |p| p.0) - pts[0].0;
        let half = 0.04 * span.max(1e-3);
        let mut series = vec![Series::new(
            "members (lap time against energy used)",
            pts.iter().map(|&(x, y, _)| (x, y)).collect(),
            Mark::LinePoints,
            0,
        )];
        for (k, &(x, y, price)) in pts.iter().enumerate() {
            series.push(Series::new(
                if k == 0 { "price: slope -dT/dE" } else { "" },
                vec![(x - half, y + price * half), (x + half, y - price * half)],
                Mark::Line,
                1,
            ));
        }
        let panel = Panel {
            x_label: format!("{budget} used [MJ]"),
            y_label: "lap time [s]".into(),
            series,
            ..Panel::default()
        };
        let mut fig = Panels::new(
            format!("{}: lap time against {budget}", ens.name),
            vec![panel],
        );
        fig.size = (1000, 600);
        out.save(&fig, &format!("plots/{}-pareto-{budget}", ens.name));
    }
}
