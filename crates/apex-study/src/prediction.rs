//! First-order predictions of grid members from their reference's
//! sensitivities (`[output] sensitivities = true`): the lap time
//! `T0 + sum dT/dp (p - p0)` and the speed profile `u0 + sum du/dp (p - p0)`
//! over the member's `car.*` parameters, to be put beside the re-solves.

use apex_lap::sensitivity::SensitivityReport;
use apex_ocp::Trajectory;

use crate::ensemble::EnsembleKind;
use crate::execute::RunReport;
use crate::manifest::number;
use crate::study::{PlannedCase, Role, Study};

/// The reference's sensitivities and the member's `(car field, value)`
/// pairs, for a member of a grid ensemble whose varied values are all
/// numbers of `car.*` fields; `None` otherwise.
pub(crate) fn grid_member<'r>(
    study: &Study,
    report: &'r RunReport,
    planned: &PlannedCase,
) -> Option<(&'r SensitivityReport, Vec<(String, f64)>)> {
    let Role::Member(e) = planned.role else {
        return None;
    };
    if study.ensembles[e].kind != EnsembleKind::Grid {
        return None;
    }
    let sens = report.outcomes[planned.reference?]
        .sensitivities
        .as_deref()?;
    let values = planned
        .parameters
        .iter()
        .map(|(path, value)| Some((path.strip_prefix("car.")?.to_string(), number(value)?)))
        .collect::<Option<Vec<_>>>()?;
    Some((sens, values))
}

/// A grid member's lap time predicted from its reference's sensitivities;
/// `None` for other cases, or when a varied parameter has no sensitivity.
pub(crate) fn lap_time(study: &Study, report: &RunReport, planned: &PlannedCase) -> Option<f64> {
    let (sens, values) = grid_member(study, report, planned)?;
    let mut t = sens.lap_time_s;
    for (path, value) in &values {
        let p = sens.parameters.iter().find(|q| &q.path == path)?;
        t += p.dt_dp * (value - p.value);
    }
    Some(t)
}

/// A grid member's speed at its reference's nodes, `(s, u)`, predicted
/// from the reference's speed derivatives; `None` when one of the varied
/// parameters has none.
pub(crate) fn speed(
    study: &Study,
    report: &RunReport,
    planned: &PlannedCase,
) -> Option<Vec<(f64, f64)>> {
    let (sens, values) = grid_member(study, report, planned)?;
    let first = sens.speed_derivatives.first()?;
    let mut u = first.u_mps.clone();
    for (path, value) in &values {
        let d = sens.speed_derivatives.iter().find(|d| &d.path == path)?;
        if d.du_dp.len() != u.len() {
            return None;
        }
        for (u, du) in u.iter_mut().zip(&d.du_dp) {
            *u += du * (value - d.value);
        }
    }
    Some(first.s_m.iter().copied().zip(u).collect())
}

/// The trajectory's speed at arc length `s`, linear between its rows
/// (held at the ends).
pub(crate) fn speed_at(t: &Trajectory, s: f64) -> Option<f64> {
    let (ss, uu) = (t.column("s_m")?, t.column("u_mps")?);
    let k = ss.partition_point(|&x| x <= s);
    Some(match k {
        0 => *uu.first()?,
        k if k == ss.len() => uu[k - 1],
        k => {
            let w = (s - ss[k - 1]) / (ss[k] - ss[k - 1]);
            uu[k - 1] + w * (uu[k] - uu[k - 1])
        }
    })
}

/// The largest `|predicted - re-solved|` speed over the lap \[m/s\].
pub(crate) fn speed_error(predicted: &[(f64, f64)], resolved: &Trajectory) -> Option<f64> {
    predicted
        .iter()
        .map(|&(s, u)| Some((u - speed_at(resolved, s)?).abs()))
        .try_fold(0.0f64, |worst, e| Some(worst.max(e?)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn traj(s: Vec<f64>, u: Vec<f64>) -> Trajectory {
        Trajectory {
            length: 20.0,
            lap_time: 1.0,
            objective: 1.0,
            names: vec!["s_m".into(), "u_mps".into()],
            columns: vec![s, u],
            controls: Vec::new(),
            control_samples: Vec::new(),
            midpoints: Vec::new(),
        }
    }

    #[test]
    fn speeds_are_interpolated_between_rows_and_held_at_the_ends() {
        let t = traj(vec![0.0, 10.0, 20.0], vec![30.0, 40.0, 20.0]);
        assert_eq!(speed_at(&t, -1.0), Some(30.0));
        assert_eq!(speed_at(&t, 5.0), Some(35.0));
        assert_eq!(speed_at(&t, 10.0), Some(40.0));
        assert_eq!(speed_at(&t, 15.0), Some(30.0));
        assert_eq!(speed_at(&t, 25.0), Some(20.0));
        let predicted = [(0.0, 30.5), (10.0, 39.0), (15.0, 30.0)];
        assert_eq!(speed_error(&predicted, &t), Some(1.0));
        assert_eq!(speed_error(&predicted, &traj(vec![], vec![])), None);
    }
}
