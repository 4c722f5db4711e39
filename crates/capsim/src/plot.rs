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
    legend_place(panel, (x0, x1), (y0, y1)).0
}

/// The legend's box height as a fraction of the plot (a row per label).
fn legend_height(panel: &Panel) -> f64 {
    let labels = panel.series.iter().filter(|s| !s.label.is_empty()).count() as f64;
    (0.07 * labels + 0.05).min(0.9)
}

/// The top of a panel's y range raised, where its legend would cover data in every
/// corner (spiky series), so that the legend's band above the data is empty.
fn headroom(panel: &Panel, x: (f64, f64), (y0, y1): (f64, f64)) -> f64 {
    let labelled = panel.series.iter().any(|s| !s.label.is_empty());
    if !labelled || legend_place(panel, x, (y0, y1)).1 == 0 {
        return y1;
    }
    y0 + (y1 - y0) / (1.0 - legend_height(panel) - 0.02)
}

/// The corner that hides the fewest points, and how many it hides.
fn legend_place(
    panel: &Panel,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> (SeriesLabelPosition, usize) {
    let (bw, bh) = (0.45, legend_height(panel));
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
    (best.1, best.0)
}

/// The panels' bounds, their y ranges made one (small multiples compared by eye) when
/// `shared_y` and the panels plot the same quantity (same y label).
fn figure_bounds(panels: &[Panel], shared_y: bool) -> Vec<((f64, f64), (f64, f64))> {
    let mut b = bounds(panels);
    let same = panels.windows(2).all(|w| w[0].ylabel == w[1].ylabel);
    if shared_y && same && panels.len() > 1 {
        let lo = b.iter().map(|x| x.1 .0).fold(f64::INFINITY, f64::min);
        let hi = b.iter().map(|x| x.1 .1).fold(f64::NEG_INFINITY, f64::max);
        for x in &mut b {
            x.1 = (lo, hi);
        }
    }
    b
}

/// Caption font size that fits `title` into a panel `width` pixels wide (DejaVu Sans
/// averages ~0.55 em per character).
fn caption_size(title: &str, width: u32) -> u32 {
    let chars = title.chars().count().max(1) as f64;
    ((width as f64 - 24.0) / (0.55 * chars)).clamp(10.0, 18.0) as u32
}

type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Series i's marker shape (circle, triangle, square, cross, in turn) at `pts`.
fn draw_shapes(chart: &mut Chart, pts: Vec<(f64, f64)>, i: usize, style: ShapeStyle) -> Result<()> {
    let st = style.filled();
    let pts = || pts.iter().copied();
    let drawn = match i % 4 {
        0 => chart
            .draw_series(PointSeries::of_element(pts(), 4, st, &|p, sz, st| {
                EmptyElement::at(p) + Circle::new((0, 0), sz, st)
            }))
            .map(|_| ()),
        1 => chart
            .draw_series(PointSeries::of_element(pts(), 6, st, &|p, sz, st| {
                EmptyElement::at(p) + TriangleMarker::new((0, 0), sz, st)
            }))
            .map(|_| ()),
        2 => chart
            .draw_series(PointSeries::of_element(pts(), 4, st, &|p, sz, st| {
                EmptyElement::at(p) + Rectangle::new([(-sz, -sz), (sz, sz)], st)
            }))
            .map(|_| ()),
        _ => chart
            .draw_series(PointSeries::of_element(
                pts(),
                5,
                style.stroke_width(2),
                &|p, sz, st| EmptyElement::at(p) + Cross::new((0, 0), sz, st),
            ))
            .map(|_| ()),
    };
    drawn.map_err(|e| anyhow!("plot: {e}"))
}

/// Markers per curve on line plots of several series.
const CURVE_MARKERS: usize = 8;

/// The points of a curve that carry its markers: [`CURVE_MARKERS`] of them, evenly
/// spaced along the series, series i of n shifted by i / n of a spacing so that the
/// markers of coinciding curves do not cover each other.
fn sparse_markers(points: &[(f64, f64)], i: usize, n: usize) -> Vec<(f64, f64)> {
    let last = points.len() - 1;
    (0..CURVE_MARKERS)
        .map(|k| {
            let f = (k as f64 + (i as f64 + 0.5) / n as f64) / CURVE_MARKERS as f64;
            points[((f * last as f64).round() as usize).min(last)]
        })
        .collect()
}

/// Draws panels side by side (up to 3 per row) into a PNG, each with its own y range.
pub fn draw(path: &Path, panels: &[Panel]) -> Result<()> {
    draw_figure(path, panels, false)
}

/// Draws panels side by side (up to 3 per row) into a PNG; `shared_y`: one y range for
/// all panels of the same quantity.
pub fn draw_figure(path: &Path, panels: &[Panel], shared_y: bool) -> Result<()> {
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
        let single = panels.len() == 1;
        for ((panel, area), ((x0, x1), (y0, y1))) in panels
            .iter()
            .zip(areas.iter())
            .zip(figure_bounds(panels, shared_y))
        {
            // (small multiples keep their shared scale)
            let y1 = if single {
                headroom(panel, (x0, x1), (y0, y1))
            } else {
                y1
            };
            let mut chart = ChartBuilder::on(area)
                .caption(
                    &panel.title,
                    ("sans-serif", caption_size(&panel.title, w / cols as u32)),
                )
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
                let marked = panel.markers || s.points.len() == 1;
                // Curves of several series carry a few markers too, staggered per
                // series: two curves that coincide (30 and 50 Hz in a viscous pool)
                // then both stay visible.
                let shaped = marked || (panel.series.len() > 1 && s.points.len() > 1);
                if shaped {
                    let pts: Vec<(f64, f64)> = if marked {
                        s.points.clone()
                    } else {
                        sparse_markers(&s.points, i, panel.series.len())
                    };
                    draw_shapes(&mut chart, pts, i, style)?;
                }
                let anno = if marked {
                    chart
                        .draw_series(LineSeries::new(s.points.iter().copied(), c.mix(0.5)))
                        .map_err(|e| anyhow!("plot: {e}"))?
                } else {
                    chart
                        .draw_series(LineSeries::new(s.points.iter().copied(), style))
                        .map_err(|e| anyhow!("plot: {e}"))?
                };
                let anno = anno.label(s.label.clone());
                // the legend shows a marked series' shape on its line
                let line = move |x: i32, y: i32| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                };
                let fill = c.filled();
                match (shaped, i % 4) {
                    (false, _) => anno.legend(move |(x, y)| line(x, y)),
                    (true, 0) => anno.legend(move |(x, y)| {
                        EmptyElement::at((x, y)) + line(0, 0) + Circle::new((9, 0), 4, fill)
                    }),
                    (true, 1) => anno.legend(move |(x, y)| {
                        EmptyElement::at((x, y)) + line(0, 0) + TriangleMarker::new((9, 0), 6, fill)
                    }),
                    (true, 2) => anno.legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + line(0, 0)
                            + Rectangle::new([(5, -4), (13, 4)], fill)
                    }),
                    (true, _) => anno.legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + line(0, 0)
                            + Cross::new((9, 0), 5, c.stroke_width(2))
                    }),
                };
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Two curves that coincide (the 30 and 50 Hz displacement in a viscous pool,
    /// issue 16) keep their markers apart: staggered along the series, never at the
    /// same point, and spread over the whole curve.
    #[test]
    fn coinciding_curves_get_markers_at_different_points() {
        let pts: Vec<(f64, f64)> = (0..1001)
            .map(|k| (k as f64 * 1e-3, 2.0 * k as f64))
            .collect();
        let n = 3;
        let sets: Vec<Vec<(f64, f64)>> = (0..n).map(|i| sparse_markers(&pts, i, n)).collect();
        for (i, a) in sets.iter().enumerate() {
            assert_eq!(a.len(), CURVE_MARKERS);
            assert!(
                a[0].0 < 0.15 && a[CURVE_MARKERS - 1].0 > 0.85,
                "series {i}: {a:?}"
            );
            for b in &sets[i + 1..] {
                assert!(a.iter().all(|p| !b.contains(p)), "{a:?} {b:?}");
            }
        }
    }

    fn panel(title: &str, ys: &[f64]) -> Panel {
        Panel {
            title: title.into(),
            xlabel: "x".into(),
            ylabel: "y".into(),
            series: vec![Series {
                label: String::new(),
                points: ys.iter().enumerate().map(|(i, &y)| (i as f64, y)).collect(),
            }],
            markers: false,
        }
    }

    /// Issue 16: scenario 3's spiky surface-pressure curves filled every corner, so the
    /// legend covered data; a single panel gets headroom above the data for it.
    #[test]
    fn a_legend_that_would_cover_data_everywhere_gets_headroom() {
        let spiky: Vec<f64> = (0..400)
            .map(|i| {
                if i % 20 == 0 {
                    9.0
                } else {
                    1.0 + (i % 7) as f64 * 0.1
                }
            })
            .collect();
        let mut p = panel("spikes", &spiky);
        p.series[0].label = "L_a = 5.5 mm".into();
        let b = bounds(std::slice::from_ref(&p))[0];
        assert!(
            legend_place(&p, b.0, b.1).1 > 0,
            "the test needs a crowded panel"
        );
        let y1 = headroom(&p, b.0, b.1);
        assert!(y1 > b.1 .1);
        assert_eq!(legend_place(&p, b.0, (b.1 .0, y1)).1, 0);
        // a panel with a free corner keeps its range
        let mut calm = panel("calm", &[0.0, 1.0, 2.0]);
        calm.series[0].label = "x".into();
        let c = bounds(std::slice::from_ref(&calm))[0];
        assert_eq!(headroom(&calm, c.0, c.1), c.1 .1);
    }

    #[test]
    fn small_multiples_share_their_y_range_and_long_titles_shrink() {
        let p = [panel("a", &[0.0, 1.0]), panel("b", &[5.0, 10.0])];
        let own = figure_bounds(&p, false);
        assert!(own[0].1 .1 < 2.0 && own[1].1 .0 > 4.0);
        let shared = figure_bounds(&p, true);
        assert_eq!(shared[0].1, shared[1].1);
        assert!(shared[0].1 .0 <= 0.0 && shared[0].1 .1 >= 10.0);
        let long = "Scenario 3: end semi-axis L_a (coverage 50 %, 0.2 Pa s, 30 Hz, duty 0.8)";
        let size = caption_size(long, 560);
        assert!(size < 18 && (size as f64) * 0.55 * long.len() as f64 <= 560.0);
        assert_eq!(caption_size("short", 560), 18);
    }
}
