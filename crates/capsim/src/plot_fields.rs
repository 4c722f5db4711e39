//! Pictures of the flow in the vertical mid-plane of a CFD run (as the paper's Figs.
//! 8-9 and 12-13): pressure, velocity magnitude with streamlines, and the gas-liquid
//! distribution, one PNG per instant, three panels stacked, each with its colour bar.
//! Solid cells (tube wall, capsule) are grey; the black line is the free surface
//! (c = 1/2, by marching squares on the cell centres).

use anyhow::{anyhow, Result};
use coupling::MidPlane;
use plotters::prelude::*;
use std::path::Path;

/// Linear colour map through five stops (dark blue, blue, teal, yellow-green, yellow:
/// close to viridis, readable in grey scale).
fn colour(v: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let v = if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = v * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: u8, q: u8| (p as f64 + f * (q as f64 - p as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn liquid_colour(c: f64) -> RGBColor {
    let c = c.clamp(0.0, 1.0);
    let mix = |p: f64, q: f64| (p + c * (q - p)).round() as u8;
    RGBColor(mix(250.0, 40.0), mix(250.0, 100.0), mix(250.0, 210.0))
}

const SOLID: RGBColor = RGBColor(170, 170, 170);

/// Segments of the contour c = 1/2 through the cell centres \[mm\].
fn interface(p: &MidPlane) -> Vec<[(f64, f64); 2]> {
    let (nx, ny, h) = (p.nx, p.ny, 1e3 * p.h);
    let c = |i: usize, j: usize| {
        let id = i + nx * j;
        // the solid's ghost liquid is not drawn
        if p.fluid[id] < 0.5 {
            f64::NAN
        } else {
            p.liquid[id] - 0.5
        }
    };
    let centre = |i: usize, j: usize| ((i as f64 + 0.5) * h, (j as f64 + 0.5) * h);
    let mut out = Vec::new();
    for j in 0..ny.saturating_sub(1) {
        for i in 0..nx.saturating_sub(1) {
            let q = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let v: Vec<f64> = q.iter().map(|&(a, b)| c(a, b)).collect();
            if v.iter().any(|x| x.is_nan()) {
                continue;
            }
            let mut pts = Vec::new();
            for e in 0..4 {
                let (a, b) = (e, (e + 1) % 4);
                if (v[a] < 0.0) != (v[b] < 0.0) {
                    let s = v[a] / (v[a] - v[b]);
                    let (pa, pb) = (centre(q[a].0, q[a].1), centre(q[b].0, q[b].1));
                    pts.push((pa.0 + s * (pb.0 - pa.0), pa.1 + s * (pb.1 - pa.1)));
                }
            }
            if pts.len() >= 2 {
                out.push([pts[0], pts[1]]);
            }
            if pts.len() == 4 {
                out.push([pts[2], pts[3]]);
            }
        }
    }
    out
}

/// Bilinear sample of a cell-centred field at (x, y) \[m\]; None in a solid or outside.
fn sample(p: &MidPlane, f: &[f64], x: f64, y: f64) -> Option<f64> {
    let (gx, gy) = (x / p.h - 0.5, y / p.h - 0.5);
    if gx < 0.0 || gy < 0.0 || gx > (p.nx - 1) as f64 || gy > (p.ny - 1) as f64 {
        return None;
    }
    let (i, j) = ((gx as usize).min(p.nx - 2), (gy as usize).min(p.ny - 2));
    let (s, t) = (gx - i as f64, gy - j as f64);
    let id = |a: usize, b: usize| a + p.nx * b;
    let near = id(
        (gx.round() as usize).min(p.nx - 1),
        (gy.round() as usize).min(p.ny - 1),
    );
    if p.fluid[near] < 0.5 {
        return None;
    }
    Some(
        (1.0 - s) * (1.0 - t) * f[id(i, j)]
            + s * (1.0 - t) * f[id(i + 1, j)]
            + (1.0 - s) * t * f[id(i, j + 1)]
            + s * t * f[id(i + 1, j + 1)],
    )
}

/// Streamlines of the lab-frame velocity \[mm\], seeded every four cells, traced both
/// ways in steps of half a cell.
fn streamlines(p: &MidPlane) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let step = 0.5 * p.h;
    for j in (2..p.ny).step_by(4) {
        for i in (2..p.nx).step_by(4) {
            let (x0, y0) = ((i as f64 + 0.5) * p.h, (j as f64 + 0.5) * p.h);
            if sample(p, &p.ux, x0, y0).is_none() {
                continue;
            }
            let mut line: Vec<(f64, f64)> = Vec::new();
            for dir in [-1.0, 1.0] {
                let (mut x, mut y) = (x0, y0);
                let mut half = vec![(x, y)];
                for _ in 0..80 {
                    let (Some(u), Some(v)) = (sample(p, &p.ux, x, y), sample(p, &p.uy, x, y))
                    else {
                        break;
                    };
                    let m = (u * u + v * v).sqrt();
                    if m < 1e-12 {
                        break;
                    }
                    x += dir * step * u / m;
                    y += dir * step * v / m;
                    half.push((x, y));
                }
                if dir < 0.0 {
                    half.reverse();
                    line = half;
                } else {
                    line.extend(half.into_iter().skip(1));
                }
            }
            if line.len() > 4 {
                out.push(line.into_iter().map(|(x, y)| (1e3 * x, 1e3 * y)).collect());
            }
        }
    }
    out
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// One heat-map panel with its colour bar; `cell` gives the colour of cell id, or None
/// for a solid cell.
#[allow(clippy::too_many_arguments)]
fn panel(
    area: &Area,
    p: &MidPlane,
    title: &str,
    (lo, hi): (f64, f64),
    unit: &str,
    cell: &dyn Fn(usize) -> Option<RGBColor>,
    lines: &[Vec<(f64, f64)>],
    bar: &dyn Fn(f64) -> RGBColor,
) -> Result<()> {
    let e = |e: &dyn std::fmt::Display| anyhow!("plot: {e}");
    let (main, side) = area.split_horizontally(area.dim_in_pixel().0 - 150);
    let (lx, ly) = (1e3 * p.h * p.nx as f64, 1e3 * p.h * p.ny as f64);
    let mut chart = ChartBuilder::on(&main)
        .caption(title, ("sans-serif", 20))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..lx, 0.0..ly)
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x along the tube [mm]")
        .y_desc("y [mm]")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|x| e(&x))?;
    let h = 1e3 * p.h;
    chart
        .draw_series((0..p.nx * p.ny).map(|id| {
            let (i, j) = (id % p.nx, id / p.nx);
            let c = cell(id).unwrap_or(SOLID);
            Rectangle::new(
                [
                    (i as f64 * h, j as f64 * h),
                    ((i + 1) as f64 * h, (j + 1) as f64 * h),
                ],
                c.filled(),
            )
        }))
        .map_err(|x| e(&x))?;
    for l in lines {
        chart
            .draw_series(LineSeries::new(
                l.iter().copied(),
                RGBColor(255, 255, 255).stroke_width(1),
            ))
            .map_err(|x| e(&x))?;
    }
    for s in interface(p) {
        chart
            .draw_series(LineSeries::new(s, BLACK.stroke_width(2)))
            .map_err(|x| e(&x))?;
    }
    // colour bar
    let mut cb = ChartBuilder::on(&side)
        .margin_top(36)
        .margin_bottom(44)
        .margin_right(70)
        .y_label_area_size(0)
        .right_y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, lo..hi.max(lo + 1e-30))
        .map_err(|x| e(&x))?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(unit)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|x| e(&x))?;
    let n = 64;
    cb.draw_series((0..n).map(|k| {
        let (a, b) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
        Rectangle::new(
            [(0.0, lo + a * (hi - lo)), (1.0, lo + b * (hi - lo))],
            bar(a).filled(),
        )
    }))
    .map_err(|x| e(&x))?;
    Ok(())
}

fn range(v: &[f64], fluid: &[f64]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (x, f) in v.iter().zip(fluid) {
        if *f >= 0.5 && x.is_finite() {
            lo = lo.min(*x);
            hi = hi.max(*x);
        }
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * hi.abs().max(1e-30) {
        hi = lo + 1e-12 * lo.abs().max(1.0);
    }
    (lo, hi)
}

/// Draws the three panels of one instant into a PNG; `title` heads the picture.
pub fn draw_mid_plane(path: &Path, p: &MidPlane, title: &str) -> Result<()> {
    crate::plot::register_font();
    let tmp = crate::output::TempFile::new(path, true);
    let e = |e: &dyn std::fmt::Display| anyhow!("plot: {e}");
    {
        let root = BitMapBackend::new(tmp.path(), (1300, 1230)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let (head, body) = root.split_vertically(40);
        head.draw(&Text::new(
            title.to_string(),
            (20, 10),
            ("sans-serif", 22).into_font(),
        ))
        .map_err(|x| e(&x))?;
        let areas = body.split_evenly((3, 1));
        let kpa: Vec<f64> = p.pressure.iter().map(|x| 1e-3 * x).collect();
        let (plo, phi) = range(&kpa, &p.fluid);
        let speed: Vec<f64> =
            p.ux.iter()
                .zip(&p.uy)
                .map(|(u, v)| 1e3 * (u * u + v * v).sqrt())
                .collect();
        let (slo, shi) = range(&speed, &p.fluid);
        let solid = |id: usize| p.fluid[id] < 0.5;
        panel(
            &areas[0],
            p,
            "pressure (gauge)",
            (plo, phi),
            "kPa",
            &|id| (!solid(id)).then(|| colour((kpa[id] - plo) / (phi - plo))),
            &[],
            &colour,
        )?;
        panel(
            &areas[1],
            p,
            "velocity magnitude (lab frame) and streamlines",
            (slo, shi),
            "mm/s",
            &|id| (!solid(id)).then(|| colour((speed[id] - slo) / (shi - slo))),
            &streamlines(p),
            &colour,
        )?;
        panel(
            &areas[2],
            p,
            "liquid (blue) and gas (white)",
            (0.0, 1.0),
            "liquid fraction",
            &|id| (!solid(id)).then(|| liquid_colour(p.liquid[id])),
            &[],
            &liquid_colour,
        )?;
        root.present().map_err(|x| e(&x))?;
    }
    tmp.commit(path)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_contour_of_a_flat_surface_lies_at_its_height() {
        // liquid up to y = 2.5 cells: c = 1, 1, 0.5, 0, ... per row
        let (nx, ny) = (6, 6);
        let mut p = MidPlane {
            t: 0.0,
            shell_velocity: 0.0,
            nx,
            ny,
            h: 1e-3,
            pressure: vec![0.0; nx * ny],
            ux: vec![0.0; nx * ny],
            uy: vec![0.0; nx * ny],
            liquid: vec![0.0; nx * ny],
            fluid: vec![1.0; nx * ny],
        };
        for j in 0..ny {
            for i in 0..nx {
                p.liquid[i + nx * j] = (2.5 - j as f64).clamp(0.0, 1.0);
            }
        }
        let segs = interface(&p);
        assert_eq!(segs.len(), nx - 1);
        for s in segs {
            for (_, y) in s {
                assert!((y - 2.5).abs() < 1e-12, "{y}");
            }
        }
        // a uniform flow gives straight horizontal streamlines
        p.ux = vec![1.0; nx * ny];
        for l in streamlines(&p) {
            let y0 = l[0].1;
            assert!(l.iter().all(|q| (q.1 - y0).abs() < 1e-9));
        }
    }
}
