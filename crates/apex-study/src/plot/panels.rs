//! One or more x-y panels sharing a title: signals against s, sweeps,
//! adherence diagrams, histograms.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::style::{
    Ctx, FAMILY, Figure, LABEL, TICK, TITLE, color, draw_polyline, padded_range, tick,
};

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Mark {
    Line,
    Points,
    LinePoints,
    /// Bars of this width (x units) from 0 to y.
    Bars(f64),
}

/// One labelled data series.
#[derive(Clone, Debug)]
pub(crate) struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub mark: Mark,
    /// Palette index.
    pub color: usize,
}

impl Series {
    pub fn new(
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        mark: Mark,
        color: usize,
    ) -> Self {
        Self {
            label: label.into(),
            points,
            mark,
            color,
        }
    }
}

/// One chart.
#[derive(Clone, Debug, Default)]
pub(crate) struct Panel {
    pub caption: Option<String>,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Draw a reference circle of this radius about the origin, and use
    /// equal scales on both axes.
    pub circle: Option<f64>,
}

/// Panels stacked vertically (or side by side) under one title.
#[derive(Clone, Debug)]
pub(crate) struct Panels {
    pub title: String,
    pub panels: Vec<Panel>,
    pub horizontal: bool,
    pub size: (u32, u32),
}

impl Panels {
    pub fn new(title: impl Into<String>, panels: Vec<Panel>) -> Self {
        let n = panels.len().max(1) as u32;
        Self {
            title: title.into(),
            panels,
            horizontal: false,
            size: (1200, 300 + 300 * n.min(3)),
        }
    }

    pub fn side_by_side(mut self) -> Self {
        self.horizontal = true;
        let n = self.panels.len().max(1) as u32;
        self.size = (620 * n + 40, 700);
        self
    }
}

impl Figure for Panels {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let root = root.titled(&self.title, (FAMILY, TITLE)).ctx()?;
        let n = self.panels.len().max(1);
        let areas = if self.horizontal {
            root.split_evenly((1, n))
        } else {
            root.split_evenly((n, 1))
        };
        let labels =
            |p: &Panel| -> Vec<String> { p.series.iter().map(|s| s.label.clone()).collect() };
        for (k, (panel, area)) in self.panels.iter().zip(areas.iter()).enumerate() {
            // A stacked panel with the same series as the first needs no legend of its own.
            let legend = k == 0 || labels(panel) != labels(&self.panels[0]);
            draw_panel(panel, area, legend)?;
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
    legend: bool,
) -> Result<(), String> {
    let all = panel.series.iter().flat_map(|s| s.points.iter());
    let xs = all.clone().map(|p| p.0);
    let ys = all.map(|p| p.1);
    let bars = panel.series.iter().any(|s| matches!(s.mark, Mark::Bars(_)));
    let (mut x0, mut x1) = padded_range(xs).unwrap_or((0.0, 1.0));
    let (mut y0, mut y1) = padded_range(ys.chain(bars.then_some(0.0))).unwrap_or((0.0, 1.0));
    if bars {
        let w = panel
            .series
            .iter()
            .filter_map(|s| match s.mark {
                Mark::Bars(w) => Some(w),
                _ => None,
            })
            .fold(0.0, f64::max);
        x0 -= w / 2.0;
        x1 += w / 2.0;
        y0 = y0.max(0.0);
    }
    let entries = panel.series.iter().filter(|s| !s.label.is_empty()).count()
        + usize::from(panel.circle.is_some());
    let legend = legend && entries > 0;
    if legend && panel.circle.is_none() {
        // Head room for the legend box, so that it does not hide the data.
        y1 += (y1 - y0) * (0.07 * (entries as f64 + 1.0)).min(0.6);
    }
    if let Some(r) = panel.circle {
        let m = [x0.abs(), x1.abs(), y0.abs(), y1.abs(), 1.1 * r]
            .into_iter()
            .fold(0.0, f64::max);
        (x0, x1, y0, y1) = (-m, m, -m, m);
    }
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(18)
        .x_label_area_size(55)
        .y_label_area_size(85);
    if let Some(c) = &panel.caption {
        builder.caption(c, (FAMILY, LABEL + 2));
    }
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).ctx()?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style((FAMILY, TICK))
        .axis_desc_style((FAMILY, LABEL))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .x_labels(8)
        .y_labels(if bars {
            (y1.floor() as usize + 1).clamp(2, 6)
        } else {
            6
        })
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()
        .ctx()?;
    if let Some(r) = panel.circle {
        let circle: Vec<(f64, f64)> = (0..=200)
            .map(|k| {
                let a = k as f64 / 200.0 * std::f64::consts::TAU;
                (r * a.cos(), r * a.sin())
            })
            .collect();
        chart
            .draw_series(LineSeries::new(
                circle,
                RGBColor(120, 120, 120).stroke_width(2),
            ))
            .ctx()?
            .label(format!("|F|/N = {r}"))
            .legend(|(x, y)| {
                PathElement::new(
                    vec![(x, y), (x + 24, y)],
                    RGBColor(120, 120, 120).stroke_width(2),
                )
            });
    }
    let mut labelled = 0;
    for s in &panel.series {
        let c = color(s.color);
        let drawn = match s.mark {
            Mark::Line => draw_polyline(&mut chart, &s.points, c, 3)?,
            Mark::Points => chart
                .draw_series(
                    s.points
                        .iter()
                        .map(|&p| Circle::new(p, 3, c.mix(0.7).filled())),
                )
                .ctx()?,
            Mark::LinePoints => {
                draw_polyline(&mut chart, &s.points, c, 3)?;
                chart
                    .draw_series(s.points.iter().map(|&p| Circle::new(p, 6, c.filled())))
                    .ctx()?
            }
            Mark::Bars(w) => chart
                .draw_series(s.points.iter().map(|&(x, y)| {
                    Rectangle::new([(x - w / 2.0, 0.0), (x + w / 2.0, y)], c.mix(0.75).filled())
                }))
                .ctx()?,
        };
        if !s.label.is_empty() {
            labelled += 1;
            let legend_style = c.stroke_width(4);
            drawn
                .label(s.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], legend_style));
        }
    }
    if legend && labelled > 0 {
        chart
            .configure_series_labels()
            .label_font((FAMILY, TICK))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .ctx()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// The topmost rows painted in palette colours 0 and 1 by `fig` (drawn
    /// 1200 x 600 in memory).
    fn top_rows(fig: &Panels) -> (usize, usize) {
        let (w, h) = (1200usize, 600usize);
        let mut buf = vec![255u8; w * h * 3];
        {
            let root =
                BitMapBackend::with_buffer(&mut buf, (w as u32, h as u32)).into_drawing_area();
            super::super::style::register_font().unwrap();
            fig.draw(&root).unwrap();
            root.present().unwrap();
        }
        let top = |c: RGBColor| {
            buf.chunks(3)
                .position(|px| px == [c.0, c.1, c.2])
                .map_or(h, |k| k / w)
        };
        (top(color(0)), top(color(1)))
    }

    #[test]
    fn lines_never_rise_above_their_data() {
        // Powers as the solver gives them: slow drifts, steep steps into and
        // out of a limit, a node per pixel (plotters' own thick polyline
        // drew such corners as spikes past the limit, e.g. results/paper's
        // engine power at 140 kW where the data stop at 125 kW).
        for seed in 0..40 {
            let mut rng = SplitMix64::new(seed);
            let mut y: f64 = 80.0;
            let data: Vec<(f64, f64)> = (0..1000)
                .map(|k| {
                    let r = rng.next_f64();
                    y += if r < 0.05 {
                        200.0 * (rng.next_f64() - 0.5)
                    } else {
                        r - 0.6
                    };
                    y = y.clamp(-15.0, 125.0);
                    (5.0 * k as f64, y)
                })
                .collect();
            let top = data.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
            let panel = Panel {
                series: vec![
                    Series::new("", data, Mark::Line, 0),
                    Series::new("", vec![(0.0, top), (5000.0, top)], Mark::Line, 1),
                ],
                ..Panel::default()
            };
            let mut fig = Panels::new("", vec![panel]);
            fig.size = (1200, 600);
            let (line, limit) = top_rows(&fig);
            assert!(
                line + 1 >= limit,
                "seed {seed}: the line reaches row {line}, its maximum is at row {limit}"
            );
        }
    }
}
