//! Width prices of a case with sensitivities (`[output] sensitivities`):
//! the lap time per metre of extra track width against s, left and right
//! (`cases/<case>/width-price`), and on the track map, the path coloured
//! by the sum of both sides (`cases/<case>/width-price-map`).

use apex_lap::sensitivity::{SensitivityReport, WidthPrice};
use apex_ocp::Trajectory;

use super::Output;
use super::map::TrackMap;
use super::panels::{Mark, Panel, Panels, Series};

/// Draws both width-price figures of one case.
pub(super) fn width_prices(
    out: &mut Output<'_>,
    name: &str,
    title: &str,
    t: &Trajectory,
    report: &SensitivityReport,
) {
    let width = &report.prices.width;
    let stem = format!("cases/{name}/width-price");
    if width.is_empty() {
        out.skip(&stem, "the sensitivities have no width prices".into());
        return;
    }
    let side = |f: fn(&WidthPrice) -> f64| -> Vec<(f64, f64)> {
        width.iter().map(|w| (w.s_m, f(w))).collect()
    };
    let panel = Panel {
        x_label: "s [m]".into(),
        y_label: "dT/dw at the mesh point [s/m]".into(),
        series: vec![
            Series::new("left", side(|w| w.left_s_per_m), Mark::Line, 0),
            Series::new("right", side(|w| w.right_s_per_m), Mark::Line, 1),
        ],
        ..Panel::default()
    };
    let mut fig = Panels::new(
        format!("{title}: price of track width (negative: wider is faster)"),
        vec![panel],
    );
    fig.size = (1200, 600);
    out.save(&fig, &stem);

    let stem = format!("cases/{name}/width-price-map");
    let Some(s) = t.column("s_m") else {
        out.skip(&stem, "the trajectory lacks s_m".into());
        return;
    };
    let Some(mut map) = TrackMap::from_trajectory(
        format!("{title}: path coloured by the width price, left + right"),
        t,
    ) else {
        out.skip(&stem, "the trajectory lacks x_m, y_m or u_mps".into());
        return;
    };
    map.colour = lumped(s, width);
    map.colour_label = "dT/dw of the nearest mesh points, left + right [s/m]".into();
    out.save(&map, &stem);
}

/// The width prices (left plus right) summed onto the trajectory point
/// nearest each (Hermite-Simpson midpoints fall to a neighbour), so that
/// the map keeps the total and a midpoint's spike is not averaged away.
fn lumped(s: &[f64], width: &[WidthPrice]) -> Vec<f64> {
    let mut out = vec![0.0; s.len()];
    if s.is_empty() {
        return out;
    }
    for w in width {
        let k = s.partition_point(|&x| x < w.s_m);
        let nearest = match k {
            0 => 0,
            k if k == s.len() => k - 1,
            k if w.s_m - s[k - 1] <= s[k] - w.s_m => k - 1,
            k => k,
        };
        out[nearest] += w.left_s_per_m + w.right_s_per_m;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::lumped;
    use apex_lap::sensitivity::WidthPrice;

    #[test]
    fn prices_go_to_the_nearest_point_and_keep_their_total() {
        let w = |s_m, l, r| WidthPrice {
            s_m,
            left_s_per_m: l,
            right_s_per_m: r,
        };
        let s = [0.0, 10.0, 20.0];
        let prices = [
            w(0.0, -1.0, 0.0),
            w(5.0, 0.0, -2.0),
            w(14.0, -0.5, -0.5),
            w(20.0, -4.0, 0.0),
            w(25.0, 0.0, -8.0),
        ];
        assert_eq!(lumped(&s, &prices), vec![-3.0, -1.0, -12.0]);
        assert!(lumped(&[], &prices).is_empty());
    }
}
