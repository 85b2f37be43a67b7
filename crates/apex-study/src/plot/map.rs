//! The optimal path on the track map, coloured by speed (paper figure 4)
//! or by another quantity along it (the width prices).

use plotters::coord::Shift;
use plotters::prelude::*;

use apex_ocp::Trajectory;

use super::style::{Ctx, FAMILY, Figure, LABEL, TICK, TITLE, draw_polyline, tick, viridis};

/// A polyline on the map \[m\].
type Line = Vec<(f64, f64)>;

/// The car's path, the quantity it is coloured by (speed unless replaced),
/// and the track edges when they can be rebuilt.
pub(crate) struct TrackMap {
    pub title: String,
    pub path: Vec<(f64, f64)>,
    pub colour: Vec<f64>,
    pub colour_label: String,
    pub edges: Option<(Line, Line)>,
}

impl TrackMap {
    /// From a trajectory with `x_m`, `y_m`, `u_mps` (the edges also need
    /// `n_m`, `alpha_rad`, `w_left_m`, `w_right_m`).
    pub fn from_trajectory(title: String, traj: &Trajectory) -> Option<Self> {
        let x = traj.column("x_m")?;
        let y = traj.column("y_m")?;
        let u = traj.column("u_mps")?;
        if x.len() < 3 {
            return None;
        }
        Some(Self {
            title,
            path: x.iter().copied().zip(y.iter().copied()).collect(),
            colour: u.to_vec(),
            colour_label: "speed u [m/s]".into(),
            edges: edges(traj),
        })
    }
}

/// The track edges, rebuilt from the car's path: the velocity direction
/// (central differences of the path) minus the heading relative to the
/// track `alpha` and the sideslip `atan(v/u)` is the track's heading; the
/// centreline lies `n` to the right of the car, the edges `w_left` and
/// `w_right` either side of it (spec section 6).
fn edges(traj: &Trajectory) -> Option<(Line, Line)> {
    let x = traj.column("x_m")?;
    let y = traj.column("y_m")?;
    let n = traj.column("n_m")?;
    let alpha = traj.column("alpha_rad")?;
    let wl = traj.column("w_left_m")?;
    let wr = traj.column("w_right_m")?;
    let u = traj.column("u_mps");
    let v = traj.column("v_mps");
    let len = x.len();
    let mut left = Vec::with_capacity(len);
    let mut right = Vec::with_capacity(len);
    for k in 0..len {
        let (p, q) = ((k + len - 1) % len, (k + 1) % len);
        let dir = (y[q] - y[p]).atan2(x[q] - x[p]);
        let beta = match (u, v) {
            (Some(u), Some(v)) => v[k].atan2(u[k]),
            _ => 0.0,
        };
        let theta = dir - alpha[k] - beta;
        let (nx, ny) = (-theta.sin(), theta.cos());
        let (cx, cy) = (x[k] - n[k] * nx, y[k] - n[k] * ny);
        left.push((cx + wl[k] * nx, cy + wl[k] * ny));
        right.push((cx - wr[k] * nx, cy - wr[k] * ny));
    }
    let closed = |mut v: Vec<(f64, f64)>| {
        v.push(v[0]);
        v
    };
    Some((closed(left), closed(right)))
}

const BAR_WIDTH: u32 = 190;

impl Figure for TrackMap {
    fn size(&self) -> (u32, u32) {
        (1200, 900)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let root = root.titled(&self.title, (FAMILY, TITLE)).ctx()?;
        let (w, _) = root.dim_in_pixel();
        let (main, bar) = root.split_horizontally(w.saturating_sub(BAR_WIDTH));

        let mut pts: Vec<(f64, f64)> = self.path.clone();
        if let Some((l, r)) = &self.edges {
            pts.extend(l);
            pts.extend(r);
        }
        let (mut x0, mut x1, mut y0, mut y1) = pts.iter().fold(
            (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ),
            |(a, b, c, d), &(x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)),
        );
        if !(x0.is_finite() && y0.is_finite()) {
            return Err("the path has no finite point".into());
        }
        // Equal scales: widen the shorter side to the plotting area's aspect.
        let (mw, mh) = main.dim_in_pixel();
        let (pw, ph) = (
            mw.saturating_sub(18 * 2 + 95) as f64,
            mh.saturating_sub(18 * 2 + 55) as f64,
        );
        let pad = 0.04 * (x1 - x0).max(y1 - y0).max(1.0);
        (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
        let (dx, dy) = (x1 - x0, y1 - y0);
        if pw > 0.0 && ph > 0.0 {
            let aspect = pw / ph;
            if dx / dy < aspect {
                let extra = dy * aspect - dx;
                (x0, x1) = (x0 - extra / 2.0, x1 + extra / 2.0);
            } else {
                let extra = dx / aspect - dy;
                (y0, y1) = (y0 - extra / 2.0, y1 + extra / 2.0);
            }
        }
        let mut chart = ChartBuilder::on(&main)
            .margin(18)
            .x_label_area_size(55)
            .y_label_area_size(95)
            .build_cartesian_2d(x0..x1, y0..y1)
            .ctx()?;
        chart
            .configure_mesh()
            .x_desc("x [m]")
            .y_desc("y [m]")
            .label_style((FAMILY, TICK))
            .axis_desc_style((FAMILY, LABEL))
            .light_line_style(RGBColor(240, 240, 240))
            .bold_line_style(RGBColor(220, 220, 220))
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .draw()
            .ctx()?;
        if let Some((l, r)) = &self.edges {
            for edge in [l, r] {
                draw_polyline(&mut chart, edge, RGBColor(90, 90, 90), 2)?;
            }
        }
        let (umin, umax) = self
            .colour
            .iter()
            .filter(|u| u.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &u| {
                (a.min(u), b.max(u))
            });
        let (umin, umax) = if umax > umin {
            (umin, umax)
        } else {
            (umin - 1.0, umin + 1.0)
        };
        let n = self.path.len();
        chart
            .draw_series((0..n).map(|k| {
                let (a, b) = (self.path[k], self.path[(k + 1) % n]);
                let u = 0.5 * (self.colour[k] + self.colour[(k + 1) % n]);
                let c = viridis((u - umin) / (umax - umin));
                PathElement::new(vec![a, b], c.stroke_width(5))
            }))
            .ctx()?;
        chart
            .draw_series(std::iter::once(Circle::new(
                self.path[0],
                8,
                BLACK.filled(),
            )))
            .ctx()?;
        chart
            .draw_series(std::iter::once(Text::new(
                "  s = 0",
                self.path[0],
                (FAMILY, TICK).into_font(),
            )))
            .ctx()?;

        // Colour bar.
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(18)
            .margin_bottom(18 + 55)
            .margin_right(10)
            .y_label_area_size(110)
            .build_cartesian_2d(0.0..1.0, umin..umax)
            .ctx()?;
        cb.configure_mesh()
            .disable_x_mesh()
            .disable_y_mesh()
            .x_labels(0)
            .y_desc(self.colour_label.as_str())
            .y_label_formatter(&tick)
            .label_style((FAMILY, TICK))
            .axis_desc_style((FAMILY, LABEL))
            .draw()
            .ctx()?;
        let steps = 100;
        cb.draw_series((0..steps).map(|i| {
            let a = umin + (umax - umin) * i as f64 / steps as f64;
            let b = umin + (umax - umin) * (i + 1) as f64 / steps as f64;
            let c = viridis((0.5 * (a + b) - umin) / (umax - umin));
            Rectangle::new([(0.0, a), (1.0, b)], c.filled())
        }))
        .ctx()?;
        Ok(())
    }
}
