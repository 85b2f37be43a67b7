//! Shared look of the figures: the bundled font, colours, sizes, and the
//! PNG + SVG writer.
//!
//! plotters draws text with `ab_glyph` from a font registered at run time,
//! so the figures need no system font library; DejaVu Sans ships in
//! `assets/` with its licence.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::chart::SeriesAnno;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::output::{sibling, write_atomic};

/// DejaVu Sans (Bitstream Vera licence, `assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// The font family every figure uses.
pub(crate) const FAMILY: &str = "sans-serif";

/// Text sizes [px] for a 1200 x 800 figure.
pub(crate) const TITLE: u32 = 30;
pub(crate) const LABEL: u32 = 22;
pub(crate) const TICK: u32 = 18;

/// Qualitative palette (Tableau 10), distinguishable on screen and print.
pub(crate) const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

pub(crate) fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// The viridis colour map (van der Walt and Smith, matplotlib 2.0; public
/// domain) sampled at 8 points, interpolated linearly; `t` in [0, 1].
pub(crate) fn viridis(t: f64) -> RGBColor {
    const ANCHORS: [(f64, f64, f64); 8] = [
        (68.0, 1.0, 84.0),
        (70.0, 50.0, 127.0),
        (54.0, 92.0, 141.0),
        (39.0, 127.0, 143.0),
        (31.0, 162.0, 136.0),
        (74.0, 194.0, 110.0),
        (160.0, 219.0, 57.0),
        (254.0, 232.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (ANCHORS.len() - 1) as f64;
    let i = (x.floor() as usize).min(ANCHORS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// An axis tick label: no trailing zeros, scientific notation for very
/// large or small magnitudes.
pub(crate) fn tick(v: &f64) -> String {
    let a = v.abs();
    if a < 1e-12 {
        // The tick at zero of an axis whose steps do not add up exactly.
        return "0".to_string();
    }
    if !v.is_finite() || (a != 0.0 && !(1e-3..1e7).contains(&a)) {
        return format!("{v:.2e}");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// The chart type of every x-y panel.
pub(crate) type Chart2d<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws a polyline `width` pixels wide as separate segments with round
/// joins. plotters strokes a whole polyline with miter joins, whose points
/// at a sharp corner of the data reach far past it (an engine power of
/// 125 kW drawn as a 140 kW spike), and a figure must never show a value the
/// data do not have. Returns the segments' series, for a legend entry.
pub(crate) fn draw_polyline<'c, 'a, DB: DrawingBackend + 'a>(
    chart: &'c mut Chart2d<'a, DB>,
    points: &[(f64, f64)],
    color: RGBColor,
    width: u32,
) -> Result<&'c mut SeriesAnno<'a, DB>, String> {
    let joint = width / 2;
    if joint > 0 {
        chart
            .draw_series(
                points
                    .iter()
                    .map(|&p| Circle::new(p, joint, color.filled())),
            )
            .ctx()?;
    }
    chart
        .draw_series(
            points
                .windows(2)
                .map(|w| PathElement::new(vec![w[0], w[1]], color.stroke_width(width))),
        )
        .ctx()
}

/// Registers the bundled font once per process.
pub(crate) fn register_font() -> Result<(), String> {
    static ONCE: Once = Once::new();
    let mut result = Ok(());
    ONCE.call_once(|| {
        result = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
            .map_err(|_| "the bundled font could not be loaded".to_string());
    });
    result
}

/// Converts any plotters error into a message.
pub(crate) trait Ctx<T> {
    fn ctx(self) -> Result<T, String>;
}

impl<T, E: std::fmt::Debug> Ctx<T> for Result<T, E> {
    fn ctx(self) -> Result<T, String> {
        self.map_err(|e| format!("{e:?}"))
    }
}

/// Something drawable on any plotters backend.
pub(crate) trait Figure {
    /// Size in pixels.
    fn size(&self) -> (u32, u32) {
        (1200, 800)
    }
    /// Draws the figure on a white, empty area.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Writes `<dir>/<stem>.png` and `<dir>/<stem>.svg`; returns both paths.
pub(crate) fn save(fig: &impl Figure, dir: &Path, stem: &str) -> Result<[PathBuf; 2], String> {
    register_font()?;
    let size = fig.size();
    let png = dir.join(format!("{stem}.png"));
    let tmp = sibling(&png, "tmp");
    let drawn = (|| {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE).ctx()?;
        fig.draw(&root)?;
        root.present().ctx()
    })();
    let drawn = drawn.and_then(|()| std::fs::rename(&tmp, &png).map_err(|e| e.to_string()));
    if let Err(e) = drawn {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).ctx()?;
        fig.draw(&root)?;
        root.present().ctx()?;
    }
    let svg_path = dir.join(format!("{stem}.svg"));
    write_atomic(&svg_path, svg.as_bytes()).map_err(|e| e.to_string())?;
    Ok([png, svg_path])
}

/// The range of the finite values, padded by 5 % (a flat signal gets a
/// range around it).
pub(crate) fn padded_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    if lo > hi {
        return None;
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return Some((lo - d, hi + d));
    }
    Some((lo - 0.05 * span, hi + 0.05 * span))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(&500.0), "500");
        assert_eq!(tick(&2.5), "2.5");
        assert_eq!(tick(&-0.0), "0");
        assert_eq!(tick(&0.1234567), "0.1235");
        assert_eq!(tick(&125000.0), "125000");
        assert_eq!(tick(&1e-5), "1.00e-5");
        assert_eq!(tick(&-2.78e-17), "0");
    }

    #[test]
    fn viridis_spans_purple_to_yellow() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(254, 232, 37));
        assert_eq!(viridis(f64::NAN), RGBColor(68, 1, 84));
    }

    #[test]
    fn ranges_pad_and_survive_flat_signals() {
        assert_eq!(padded_range([0.0, 10.0]), Some((-0.5, 10.5)));
        assert_eq!(padded_range([2.0, 2.0]), Some((1.9, 2.1)));
        assert_eq!(padded_range([0.0]), Some((-1.0, 1.0)));
        assert_eq!(padded_range([f64::NAN]), None);
        assert_eq!(padded_range([f64::NAN, 1.0, 3.0]).map(|r| r.1), Some(3.1));
    }
}
