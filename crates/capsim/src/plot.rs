//! PNG plots with plotters' bitmap backend and an embedded font (DejaVu Sans), so
//! that no system fonts are needed.

use anyhow::{anyhow, Result};
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// One curve: label and points.
pub struct Series {
    /// Legend label.
    pub label: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
}

/// A panel of curves.
pub struct Panel {
    /// Title.
    pub title: String,
    /// X-axis label.
    pub xlabel: String,
    /// Y-axis label.
    pub ylabel: String,
    /// Curves.
    pub series: Vec<Series>,
    /// Draw markers instead of lines (one-point series always get a marker).
    pub markers: bool,
}

fn bounds(panels: &[Panel]) -> Vec<((f64, f64), (f64, f64))> {
    panels
        .iter()
        .map(|p| {
            let (mut x0, mut x1, mut y0, mut y1) = (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            );
            for s in &p.series {
                for &(x, y) in &s.points {
                    if x.is_finite() && y.is_finite() {
                        x0 = x0.min(x);
                        x1 = x1.max(x);
                        y0 = y0.min(y);
                        y1 = y1.max(y);
                    }
                }
            }
            if !x0.is_finite() {
                return ((0.0, 1.0), (0.0, 1.0));
            }
            if x1 - x0 < 1e-300 {
                x0 -= 0.5;
                x1 += 0.5;
            }
            let pad = 0.05 * (y1 - y0).max(1e-12 * y1.abs().max(1e-30));
            ((x0, x1), (y0 - pad, y1 + pad))
        })
        .collect()
}

/// The corner for a panel's legend that hides the fewest data points: each corner's
/// box (45 % of the width, as many 7 % rows of the height as there are labels, plus a
/// margin) is counted, ties go to upper left, upper right, lower right, lower left.
fn legend_corner(panel: &Panel, (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> SeriesLabelPosition {
    let labels = panel.series.iter().filter(|s| !s.label.is_empty()).count() as f64;
    let (bw, bh) = (0.45, (0.07 * labels + 0.05).min(0.9));
    let corners = [
        (SeriesLabelPosition::UpperLeft, 0.0, 1.0 - bh),
        (SeriesLabelPosition::UpperRight, 1.0 - bw, 1.0 - bh),
        (SeriesLabelPosition::LowerRight, 1.0 - bw, 0.0),
        (SeriesLabelPosition::LowerLeft, 0.0, 0.0),
    ];
    let (wx, wy) = ((x1 - x0).max(1e-300), (y1 - y0).max(1e-300));
    let mut best = (usize::MAX, SeriesLabelPosition::UpperLeft);
    for (pos, cx, cy) in corners {
        let hidden = panel
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(x, y)| {
                let (u, v) = ((x - x0) / wx, (y - y0) / wy);
                u >= cx && u <= cx + bw && v >= cy && v <= cy + bh
            })
            .count();
        if hidden < best.0 {
            best = (hidden, pos);
        }
    }
    best.1
}

/// Draws panels side by side (up to 3 per row) into a PNG.
pub fn draw(path: &Path, panels: &[Panel]) -> Result<()> {
    register_font();
    let n = panels.len().max(1);
    let cols = n.min(3);
    let rows = n.div_ceil(cols);
    let (w, h) = (560 * cols as u32, 420 * rows as u32);
    let tmp = crate::output::TempFile::new(path, true);
    {
        let root = BitMapBackend::new(tmp.path(), (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("plot: {e}"))?;
        let areas = root.split_evenly((rows, cols));
        let colors = [
            RGBColor(0, 0, 0),
            RGBColor(200, 30, 30),
            RGBColor(30, 60, 200),
            RGBColor(20, 140, 60),
            RGBColor(160, 60, 180),
            RGBColor(220, 130, 0),
            RGBColor(0, 150, 160),
        ];
        for ((panel, area), ((x0, x1), (y0, y1))) in
            panels.iter().zip(areas.iter()).zip(bounds(panels))
        {
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 18))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| anyhow!("plot: {e}"))?;
            chart
                .configure_mesh()
                .x_desc(&panel.xlabel)
                .y_desc(&panel.ylabel)
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(|e| anyhow!("plot: {e}"))?;
            for (i, s) in panel.series.iter().enumerate() {
                let c = colors[i % colors.len()];
                // plotters joins wide polylines with mitres: on a dense, spiky series
                // (surface pressure at impacts) a sharp reversal's mitre shoots far past
                // the data, through the axis; one-pixel lines have no joins
                let width = if s.points.len() > 300 { 1 } else { 2 };
                let style = ShapeStyle::from(&c).stroke_width(width);
                // a one-point series (a reference value) is always a marker
                let anno = if panel.markers || s.points.len() == 1 {
                    chart
                        .draw_series(PointSeries::of_element(
                            s.points.iter().copied(),
                            4,
                            style.filled(),
                            &|p, sz, st| EmptyElement::at(p) + Circle::new((0, 0), sz, st),
                        ))
                        .map_err(|e| anyhow!("plot: {e}"))?;
                    chart
                        .draw_series(LineSeries::new(s.points.iter().copied(), c.mix(0.5)))
                        .map_err(|e| anyhow!("plot: {e}"))?
                } else {
                    chart
                        .draw_series(LineSeries::new(s.points.iter().copied(), style))
                        .map_err(|e| anyhow!("plot: {e}"))?
                };
                anno.label(s.label.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
            }
            if panel.series.iter().any(|s| !s.label.is_empty()) {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 13))
                    .position(legend_corner(panel, (x0, x1), (y0, y1)))
                    .draw()
                    .map_err(|e| anyhow!("plot: {e}"))?;
            }
        }
        root.present().map_err(|e| anyhow!("plot: {e}"))?;
    }
    tmp.commit(path)?;
    Ok(())
}
