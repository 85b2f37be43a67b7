//! Delta-time channels: the running time difference of a lap against a
//! reference lap on the same track, `Delta t(s) = t_case(s) - t_ref(s)`, the
//! channel engineers compare laps with, and the stretches of the lap where a
//! case gains and loses most.

use apex_ocp::Trajectory;
use serde::{Deserialize, Serialize};

/// Laps whose lengths differ by more than this fraction are not on the same
/// track, so no channel is drawn between them.
const SAME_LENGTH: f64 = 1e-3;

/// `Delta t` at the reference's nodes and at the line (`s = L`), as
/// `(s, Delta t)`: the case's time interpolated linearly at the same
/// fraction of its lap. `None` when either lacks `s_m` or `t_s` or the laps'
/// lengths differ.
pub fn delta_time(case: &Trajectory, reference: &Trajectory) -> Option<Vec<(f64, f64)>> {
    let (l_ref, l_case) = (reference.length, case.length);
    if !(l_ref > 0.0 && l_case > 0.0) || (l_case - l_ref).abs() > SAME_LENGTH * l_ref {
        return None;
    }
    let at_line = |t: &Trajectory| -> Option<(Vec<f64>, Vec<f64>)> {
        let mut s = t.column("s_m")?.to_vec();
        let mut time = t.column("t_s")?.to_vec();
        s.push(t.length);
        time.push(t.lap_time);
        Some((s, time))
    };
    let (s_ref, t_ref) = at_line(reference)?;
    let (s_case, t_case) = at_line(case)?;
    let scale = l_case / l_ref;
    let mut k = 0;
    let channel = s_ref
        .iter()
        .zip(&t_ref)
        .map(|(&s, &t)| {
            let x = s * scale;
            while k + 2 < s_case.len() && s_case[k + 1] < x {
                k += 1;
            }
            let (s0, s1) = (s_case[k], s_case[k + 1]);
            let w = if s1 > s0 {
                ((x - s0) / (s1 - s0)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (s, t_case[k] + w * (t_case[k + 1] - t_case[k]) - t)
        })
        .collect();
    Some(channel)
}

/// A stretch of the lap and the time a case gains (negative) or loses
/// (positive) over it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stretch {
    /// Where it starts \[m\].
    pub from_m: f64,
    /// Where it ends \[m\].
    pub to_m: f64,
    /// `Delta t(to) - Delta t(from)` \[s\].
    pub delta_s: f64,
}

/// The stretches of [`DeltaSummary`] are this fraction of the lap: long
/// enough to hold a corner and its exit, short enough to say which.
pub const STRETCH_FRACTION: f64 = 0.1;

/// Where a case gains and loses most against its reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DeltaSummary {
    /// The case compared with.
    pub reference: String,
    /// `Delta t` at the line: the lap-time difference \[s\].
    pub at_line_s: f64,
    /// The stretch of a tenth of the lap over which `Delta t` falls most
    /// (`delta_s <= 0` unless it rises everywhere).
    pub largest_gain: Stretch,
    /// The stretch of a tenth of the lap over which `Delta t` rises most.
    pub largest_loss: Stretch,
}

impl DeltaSummary {
    /// The summary of a channel that runs from `s = 0` to the line (`None`
    /// when it has fewer than two points).
    pub fn of(reference: &str, channel: &[(f64, f64)]) -> Option<Self> {
        let (&(s0, _), &(l, at_line_s)) = (channel.first()?, channel.last()?);
        if channel.len() < 2 || l.partial_cmp(&s0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let stretches = windows(channel, STRETCH_FRACTION * (l - s0));
        let pick = |better: fn(f64, f64) -> bool| {
            stretches
                .iter()
                .copied()
                .reduce(|a, b| if better(b.delta_s, a.delta_s) { b } else { a })
        };
        Some(Self {
            reference: reference.to_string(),
            at_line_s,
            largest_gain: pick(|a, b| a < b)?,
            largest_loss: pick(|a, b| a > b)?,
        })
    }
}

/// The change of `Delta t` over `[s_a, s_a + width]` for every node `s_a`
/// whose window ends by the line, the end interpolated linearly.
fn windows(channel: &[(f64, f64)], width: f64) -> Vec<Stretch> {
    let end = channel[channel.len() - 1].0;
    let mut b = 0;
    channel
        .iter()
        .take_while(|(s, _)| s + width <= end * (1.0 + 1e-12))
        .map(|&(s, dt)| {
            let to = (s + width).min(end);
            while b + 2 < channel.len() && channel[b + 1].0 < to {
                b += 1;
            }
            let ((s0, d0), (s1, d1)) = (channel[b], channel[b + 1]);
            let w = if s1 > s0 {
                ((to - s0) / (s1 - s0)).clamp(0.0, 1.0)
            } else {
                1.0
            };
            Stretch {
                from_m: s,
                to_m: to,
                delta_s: d0 + w * (d1 - d0) - dt,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lap(s: &[f64], t: &[f64], length: f64, lap_time: f64) -> Trajectory {
        Trajectory {
            length,
            lap_time,
            objective: lap_time,
            names: vec!["s_m".into(), "t_s".into()],
            columns: vec![s.to_vec(), t.to_vec()],
            controls: Vec::new(),
            control_samples: Vec::new(),
            midpoints: Vec::new(),
        }
    }

    #[test]
    fn the_channel_ends_at_the_lap_time_difference_and_interpolates_other_meshes() {
        // The reference at 10 m/s; the case 20 m/s over the first half, 5 m/s
        // over the second, on a coarser mesh.
        let s_ref: Vec<f64> = (0..10).map(|k| 10.0 * k as f64).collect();
        let t_ref: Vec<f64> = s_ref.iter().map(|s| s / 10.0).collect();
        let reference = lap(&s_ref, &t_ref, 100.0, 10.0);
        let t_of = |s: f64| {
            if s <= 50.0 {
                s / 20.0
            } else {
                2.5 + (s - 50.0) / 5.0
            }
        };
        let s_case: Vec<f64> = (0..4).map(|k| 25.0 * k as f64).collect();
        let t_case: Vec<f64> = s_case.iter().map(|&s| t_of(s)).collect();
        let case = lap(&s_case, &t_case, 100.0, t_of(100.0));
        let ch = delta_time(&case, &reference).unwrap();
        assert_eq!(ch.len(), 11);
        for &(s, dt) in &ch {
            // t is piecewise linear with a knot at 50 m, a node of both meshes.
            assert!((dt - (t_of(s) - s / 10.0)).abs() < 1e-12, "at {s}: {dt}");
        }
        assert!((ch[10].1 - 2.5).abs() < 1e-12);
        // Over a tenth of the lap (10 m): 0.5 s gained per 10 m before 50 m,
        // 1.0 s lost per 10 m after.
        let summary = DeltaSummary::of("ref", &ch).unwrap();
        let (g, l) = (summary.largest_gain, summary.largest_loss);
        assert!((g.delta_s + 0.5).abs() < 1e-12 && g.to_m <= 50.0, "{g:?}");
        assert!((g.to_m - g.from_m - 10.0).abs() < 1e-12);
        assert!((l.delta_s - 1.0).abs() < 1e-12 && l.from_m >= 50.0, "{l:?}");
        assert!((summary.at_line_s - 2.5).abs() < 1e-12);
    }

    #[test]
    fn laps_of_other_tracks_or_without_time_have_no_channel() {
        let a = lap(&[0.0, 50.0], &[0.0, 5.0], 100.0, 10.0);
        let b = lap(&[0.0, 60.0], &[0.0, 5.0], 120.0, 10.0);
        assert!(delta_time(&a, &b).is_none());
        let mut c = a.clone();
        c.names[1] = "u_mps".into();
        assert!(delta_time(&c, &a).is_none());
        // Against itself: zero everywhere, no gain, no loss.
        let ch = delta_time(&a, &a).unwrap();
        assert!(ch.iter().all(|p| p.1 == 0.0));
        let s = DeltaSummary::of("a", &ch).unwrap();
        assert_eq!(s.largest_gain.delta_s, 0.0);
        assert_eq!(s.largest_loss.delta_s, 0.0);
    }
}
