//! `capsim coil`: the Biot-Savart force on the magnet against coil distance (the
//! paper's Fig. 3b), and how it compares with the paper's measured 10.39 mN.

use crate::output::write_atomic;
use crate::plot::{draw, Panel, Series};
use anyhow::Result;
use capsule::case::Case;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// The paper's measured force at y_c = 10 mm \[N\].
pub const PAPER_FORCE: f64 = 10.39e-3;

/// Headline numbers of the coil report [N, m].
pub struct CoilFigures {
    /// Force at the case's pose.
    pub force_at_pose: f64,
    /// Vertical distance where the force at x_c equals 10.39 mN.
    pub yc_for_paper_force: Option<f64>,
    /// Distance on the coil axis where the force equals 10.39 mN.
    pub axis_distance_for_paper_force: Option<f64>,
}

/// Distance at which f(x) crosses `target` between a and b (bisection; f monotone).
fn crossing(f: &dyn Fn(f64) -> f64, target: f64, mut a: f64, mut b: f64) -> Option<f64> {
    let (fa, fb) = (f(a) - target, f(b) - target);
    if fa * fb > 0.0 {
        return None;
    }
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if (f(m) - target) * fa > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    Some(0.5 * (a + b))
}

/// Prints and plots the force curves.
pub fn report(case: &Case, out: &Path) -> Result<CoilFigures> {
    let coil = case.solenoid();
    let magnet = case.calibrated_magnet();
    let xc = case.coil.axial_offset;
    let yc0 = case.coil.vertical_offset;
    let ys: Vec<f64> = (0..=45).map(|i| 1e-3 * (5 + i) as f64).collect();
    let fy: Vec<f64> = ys
        .par_iter()
        .map(|&y| magnet.axial_force(&coil, xc, y))
        .collect();
    let mut csv = String::from("y_c[m],force_at_x_c[N]\n");
    let mut vs_y = Vec::new();
    for (y, f) in ys.iter().zip(&fy) {
        vs_y.push((1e3 * y, 1e3 * f));
        let _ = writeln!(csv, "{y:.4},{f:.6e}");
    }
    let xs: Vec<f64> = (0..=60).map(|i| -0.06 + 2e-3 * i as f64).collect();
    let fx: Vec<f64> = xs
        .par_iter()
        .map(|&x| magnet.axial_force(&coil, x, yc0))
        .collect();
    let mut vs_x = Vec::new();
    let mut csv_x = String::from("axial_offset[m],force_at_y_c[N]\n");
    for (x, f) in xs.iter().zip(&fx) {
        vs_x.push((1e3 * x, 1e3 * f));
        let _ = writeln!(csv_x, "{x:.4},{f:.6e}");
    }
    let f_nominal = magnet.axial_force(&coil, xc, yc0);
    let on_axis = |x: f64| magnet.axial_force(&coil, -x, 0.0);
    // Strongest pull on the axis is a little outside the winding; search beyond it.
    let xmax = (1..40)
        .map(|i| 1e-3 * i as f64)
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|x| (x, on_axis(x)))
        .reduce(
            || (0.01, f64::NEG_INFINITY),
            |a, b| if b.1 > a.1 { b } else { a },
        )
        .0;
    let d_axis = crossing(&on_axis, PAPER_FORCE, xmax, 0.5);
    let at_xc = |y: f64| magnet.axial_force(&coil, xc, y);
    let d_y = crossing(&at_xc, PAPER_FORCE, yc0, 0.5);

    out!(
        "coil: {:.0} turns, {:.3} A, winding {:.1}-{:.1} mm diameter, {:.1} mm wide",
        coil.turns,
        coil.current,
        2e3 * coil.inner_radius,
        2e3 * coil.outer_radius,
        1e3 * coil.width
    );
    out!(
        "magnet: volume {:.1} mm^3, magnetisation {:.4e} A/m{}",
        1e9 * magnet.volume(),
        magnet.magnetisation,
        if case.drive.calibrate_to.is_some() {
            " (calibrated)"
        } else {
            ""
        }
    );
    out!(
        "force at x_c = {:.1} mm, y_c = {:.1} mm: {:.3} mN (paper measured {:.2} mN: ratio {:.2})",
        1e3 * xc,
        1e3 * yc0,
        1e3 * f_nominal,
        1e3 * PAPER_FORCE,
        f_nominal / PAPER_FORCE
    );
    match d_y {
        Some(y) => out!(
            "at x_c = {:.1} mm the force falls to 10.39 mN at y_c = {:.1} mm",
            1e3 * xc,
            1e3 * y
        ),
        None => out!(
            "at x_c = {:.1} mm the force does not cross 10.39 mN for y_c in [{:.0}, 500] mm",
            1e3 * xc,
            1e3 * yc0
        ),
    }
    if let Some(d) = d_axis {
        out!(
            "on the coil axis the force is 10.39 mN at {:.1} mm from the coil centre",
            1e3 * d
        );
    }
    out!("to match 10.39 mN at this pose the magnetisation would have to be scaled by {:.3} (set drive.calibrate_to = 0.01039 in a coil mode)", PAPER_FORCE / f_nominal);
    write_atomic(&out.join("coil_force_vs_yc.csv"), csv.as_bytes())?;
    write_atomic(&out.join("coil_force_vs_axial.csv"), csv_x.as_bytes())?;
    draw(
        &out.join("coil_force.png"),
        &[
            Panel {
                title: format!("force vs vertical distance (x_c = {:.0} mm)", 1e3 * xc),
                xlabel: "y_c [mm]".into(),
                ylabel: "axial force [mN]".into(),
                series: vec![
                    Series {
                        label: "Biot-Savart".into(),
                        points: vs_y,
                    },
                    Series {
                        label: "paper, measured".into(),
                        points: vec![(10.0, 1e3 * PAPER_FORCE)],
                    },
                ],
                markers: true,
            },
            Panel {
                title: format!("force vs axial offset (y_c = {:.0} mm)", 1e3 * yc0),
                xlabel: "magnet minus coil centre [mm]".into(),
                ylabel: "axial force [mN]".into(),
                series: vec![Series {
                    label: "Biot-Savart".into(),
                    points: vs_x,
                }],
                markers: false,
            },
        ],
    )?;
    out!(
        "wrote {0}/coil_force.png, {0}/coil_force_vs_yc.csv, {0}/coil_force_vs_axial.csv",
        out.display()
    );
    Ok(CoilFigures {
        force_at_pose: f_nominal,
        yc_for_paper_force: d_y,
        axis_distance_for_paper_force: d_axis,
    })
}
