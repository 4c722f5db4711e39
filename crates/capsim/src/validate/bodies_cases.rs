//! Validation sections of the embedded bodies: fractions, rod and sphere in a tube,
//! buoyancy, added mass, the confined cylinder.

use super::report::{Report, Target};
use anyhow::Result;
use std::fmt::Write as _;

/// Embedded solid bodies (issue 4): fractions, rod in a tube, still-tank buoyancy,
/// added mass, confined cylinder.
pub(super) fn bodies_section(s: &mut Report, quick: bool) -> Result<()> {
    use flow::bodies::shapes::{fractions, Shape};
    use flow::cases::bodies;
    let _ = writeln!(
        s,
        "## Embedded bodies (crate `flow`, `embedded` and `shapes`)\n"
    );
    let _ = writeln!(
        s,
        "### `solid-fractions`: sphere of radius 8 cells on 24^3\n\n| subdivision depth | relative volume error | time |\n|---|---|---|"
    );
    let g = flow::grid::Grid::new_3d(24, 24, 24, 1.0 / 24.0);
    let sphere = Shape::Sphere {
        centre: [0.51, 0.49, 0.5],
        radius: 8.0 / 24.0,
    };
    let exact = sphere.exact_volume(false).unwrap_or(f64::NAN);
    for depth in if quick { vec![4] } else { vec![2, 4, 5] } {
        let t = std::time::Instant::now();
        let f = fractions(&g, &sphere, depth);
        let v: f64 = f.cell.iter().map(|c| (1.0 - c) * g.h.powi(3)).sum();
        let _ = writeln!(
            s,
            "| {depth} | {:.1e} | {:.2} s |",
            (v - exact) / exact,
            t.elapsed().as_secs_f64()
        );
    }
    let _ = writeln!(
        s,
        "\n### `rod-in-tube`: rod moving axially in a closed tube, Stokes flow, 3-D (closed form in \
         `stokes_bodies.md`)\n\nTube radius b = 0.45 in a unit square section, 4 periodic cells along the axis; \
         the zero-net-flux condition and the end force come from two linear runs (see `flow::cases::bodies`). \
         Target: within 2 %.\n\n| k = a/b | cells across the tube | F/L computed | closed form | error | dp/dz / closed form |\n|---|---|---|---|---|---|"
    );
    let runs: &[(f64, usize)] = if quick {
        &[(0.5, 16)]
    } else {
        &[(0.3, 16), (0.3, 32), (0.5, 16), (0.5, 32)]
    };
    for &(k, n) in runs {
        let r = bodies::rod_in_tube(k, n)?;
        let _ = writeln!(
            s,
            "| {k} | {:.1} | {:.4} | {:.4} | {:+.2} % | {:.4} |",
            r.cells_across,
            r.force,
            r.exact,
            100.0 * r.rel_error(),
            r.gradient_ratio
        );
        s.check(
            "rod-in-tube",
            format!(
                "abs(F/L / closed form - 1), k = {k}, {:.1} cells across",
                r.cells_across
            ),
            r.rel_error().abs(),
            Target::AtMost(0.02),
            true,
        );
    }
    let _ = writeln!(
        s,
        "\n### `sphere-in-tube`: sphere on the axis of a tube, Stokes flow, 3-D (Haberman & Sayre 1958)\n\n\
         Sphere moving at U along the axis of a tube of radius R = 0.45, closed 3.3 R away on both sides \
         (the fluid there at rest), one quarter with two symmetry planes, stepped to steady state. K = drag / \
         (6 pi mu a U), lambda = a / R, from the surface integral of pressure and traction and from the momentum \
         balance of a box around the sphere (its sides 1.5 cells or more from both walls). Target: within 3 %.\n\n\
         | lambda | cells per radius | K (box) | error | K (surface) | error | Haberman & Sayre | drag change still to come |\n|---|---|---|---|---|---|---|---|"
    );
    let runs: &[(f64, usize)] = if quick {
        &[(0.3, 8)]
    } else {
        &[(0.3, 8), (0.3, 16), (0.5, 16)]
    };
    for &(l, n) in runs {
        let r = bodies::sphere_in_tube(l, n)?;
        let _ = writeln!(
            s,
            "| {l} | {:.1} | {:.4} | {:+.2} % | {:.4} | {:+.2} % | {:.4} | {:.0e} |",
            r.cells_per_radius,
            r.k_box,
            100.0 * (r.k_box / r.k_exact - 1.0),
            r.k,
            100.0 * r.rel_error(),
            r.k_exact,
            r.remaining
        );
        s.check(
            "sphere-in-tube",
            format!(
                "abs(K (box) / Haberman & Sayre - 1), lambda = {l}, {:.1} cells per radius",
                r.cells_per_radius
            ),
            (r.k_box / r.k_exact - 1.0).abs(),
            Target::AtMost(0.03),
            true,
        );
    }
    let _ = writeln!(
        s,
        "\n### `buoyancy-tank`: body at rest in a still water/air tank (rho 1000/1.2, g = 9.81)\n\n\
         Pressure force against the weight of the displaced water and air; largest velocity after 20 steps of \
         1 ms from rest. Body of radius 0.15 in the unit box, the surface at 0.6, the body's centre at 0.35 \
         (submerged), 0.5 (its cap pierces the surface by 0.05: open slivers of cut cells wholly above the \
         surface), 0.6 (half) or 0.7 (its bottom 0.05 below the surface). Targets: within 0.5 % (from 64 cells \
         per unit; the bottom-piercing body's at 128: its exact force is mostly a small cap's, 11 % of the \
         disc in water, so the same pressure error weighs ~9 times more), velocities below 1e-8.\n\n\
         | dims | cells per unit | body | force / exact - 1 | max abs(u) | liquid volume drift |\n|---|---|---|---|---|---|"
    );
    let runs: &[(usize, usize)] = if quick {
        &[(2, 32), (2, 64)]
    } else {
        &[(2, 32), (2, 64), (2, 128), (3, 32), (3, 64)]
    };
    let mut prev: Option<f64> = None;
    let mut orders = Vec::new();
    for &(dims, n) in runs {
        for (y, label) in [
            (0.35, "submerged"),
            (0.5, "cap 0.05 above the surface"),
            (0.6, "floating (half)"),
            (0.7, "bottom 0.05 below the surface"),
        ] {
            let r = bodies::buoyancy_tank(dims, n, y)?;
            let e = r.force / r.exact - 1.0;
            let _ = writeln!(
                s,
                "| {dims} | {n} | {label} | {:+.3} % | {:.1e} | {:.1e} |",
                100.0 * e,
                r.u_max,
                r.volume_drift
            );
            s.check(
                "buoyancy-tank",
                format!("abs(force / exact - 1), {dims}-D, {n} cells per unit, {label}"),
                e.abs(),
                Target::AtMost(0.005),
                // the bottom-piercing body's exact force is small (the water holds 11 %
                // of the disc), so the same pressure error weighs ~9 x more: judged on
                // the finest 2-D grid only
                n >= if y == 0.7 { 128 } else { 64 },
            );
            s.check(
                "buoyancy-tank",
                format!("max abs(u) after 20 steps, {dims}-D, {n} cells per unit, {label}"),
                r.u_max,
                Target::AtMost(1e-8),
                true,
            );
            if dims == 2 && y == 0.35 {
                if let Some(p) = prev {
                    orders.push(format!("{:.2}", (p / e).abs().log2()));
                }
                prev = Some(e);
            }
        }
    }
    let _ = writeln!(
        s,
        "\nObserved order of the surface force (2-D, submerged, successive grids): {}.\n",
        orders.join(", ")
    );
    let _ = writeln!(
        s,
        "### `added-mass`: sphere started impulsively in ideal fluid in a closed box\n\n\
         One projection gives the pressure of the acceleration; the added mass is its force over the \
         acceleration. Reference 0.5 of the displaced mass (unbounded); the box walls raise it by \
         C (R/L)^3, C taken from two box sizes at the same resolution. Target: within 3 %.\n\n\
         | cells per radius | box side / R | m_a / (rho V) | error vs 0.5 |\n|---|---|---|---|"
    );
    let runs: &[(usize, f64)] = if quick {
        &[(32, 8.0), (64, 8.0)]
    } else {
        &[(32, 8.0), (64, 8.0), (64, 16.0), (128, 8.0), (128, 16.0)]
    };
    let mut results = Vec::new();
    for &(n, l) in runs {
        let r = bodies::added_mass(n, l)?;
        let _ = writeln!(
            s,
            "| {:.0} | {l} | {:.4} | {:+.2} % |",
            r.cells_per_radius,
            r.coefficient,
            100.0 * (r.coefficient / 0.5 - 1.0)
        );
        results.push(r);
    }
    let _ = writeln!(s);
    // wall correction from the two box sizes at 8 cells per radius
    let find = |cpr: f64, l: f64| {
        results
            .iter()
            .find(|r| (r.cells_per_radius - cpr).abs() < 1e-9 && r.box_over_radius == l)
            .map(|r| r.coefficient)
    };
    if let (Some(a8), Some(a16), Some(b8)) = (find(8.0, 8.0), find(8.0, 16.0), find(16.0, 8.0)) {
        let c = (a8 - a16) / (1.0 / 512.0 - 1.0 / 4096.0);
        let unbounded = b8 - c / 512.0;
        s.check(
            "added-mass",
            "abs(unbounded estimate at 16 cells per radius / 0.5 - 1)",
            (unbounded / 0.5 - 1.0).abs(),
            Target::AtMost(0.03),
            true,
        );
        let _ = writeln!(
            s,
            "\nWall coefficient C = {c:.2}; at 16 cells per radius the unbounded estimate is {unbounded:.4} \
             ({:+.2} % from 0.5).\n",
            100.0 * (unbounded / 0.5 - 1.0)
        );
    }
    confined_cylinder_section(s, quick)
}

/// Schafer & Turek 2D-1 on a grid sequence (128 cells across H with
/// `CAPSIM_VALIDATE_FINE`).
pub(super) fn confined_cylinder_section(s: &mut Report, quick: bool) -> Result<()> {
    use flow::cases::bodies;
    let _ = writeln!(
        s,
        "### `confined-cylinder`: Schafer & Turek (1996) 2D-1, Re = 20\n\n\
         Targets: C_D within 1 % of 5.5795 and Delta p within 1 % of 0.11752. C_D twice: from the \
         momentum balance of the box [0.1, 0.3] x [0.1, 0.31] around the cylinder (`control_volume_force`, \
         fields away from the wall) and from the surface integral of pressure and wall traction.\n\n\
         | cells across H | cells per D | steps | C_D (box) | error | C_D (surface) | error | its pressure part | C_L | Delta p | error | L_a |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let _ = writeln!(
        s,
        "| reference | | | 5.5795 | | 5.5795 | | | 0.010619 | 0.11752 | | 0.0847 |"
    );
    // 128 cells across H (31 per D) takes about an hour on two cores: opt in.
    let fine = std::env::var_os("CAPSIM_VALIDATE_FINE").is_some();
    let sizes: &[usize] = match (quick, fine) {
        (true, _) => &[16],
        (false, false) => &[16, 32, 64],
        (false, true) => &[16, 32, 64, 128],
    };
    let mut last = None;
    let mut errors = Vec::new();
    for &ny in sizes {
        let r = bodies::confined_cylinder(ny, 30.0)?;
        let _ = writeln!(
            s,
            "| {ny} | {:.1} | {} | {:.4} | {:+.2} % | {:.4} | {:+.2} % | {:.4} | {:.4} | {:.5} | {:+.2} % | {:.4} |",
            r.cells_per_diameter,
            r.steps,
            r.c_d_box,
            100.0 * (r.c_d_box / 5.5795 - 1.0),
            r.c_d,
            100.0 * (r.c_d / 5.5795 - 1.0),
            r.c_d_pressure,
            r.c_l,
            r.delta_p,
            100.0 * (r.delta_p / 0.11752 - 1.0),
            r.l_a
        );
        errors.push((r.c_d_box / 5.5795 - 1.0, r.delta_p / 0.11752 - 1.0));
        last = Some(r);
    }
    let orders = |pick: fn(&(f64, f64)) -> f64| -> String {
        errors
            .windows(2)
            .map(|w| format!("{:.2}", (pick(&w[0]) / pick(&w[1])).abs().log2()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if errors.len() > 1 {
        let _ = writeln!(
            s,
            "\nObserved orders on successive grids: C_D (box) {}; Delta p {}.",
            orders(|e| e.0),
            orders(|e| e.1)
        );
    }
    if let Some(r) = &last {
        for (what, e) in [
            ("abs(C_D (box) / 5.5795 - 1)", r.c_d_box / 5.5795 - 1.0),
            ("abs(Delta p / 0.11752 - 1)", r.delta_p / 0.11752 - 1.0),
        ] {
            s.check(
                "confined-cylinder",
                format!(
                    "{what}, finest grid ({:.1} cells per D)",
                    r.cells_per_diameter
                ),
                e.abs(),
                Target::AtMost(0.01),
                !quick,
            );
        }
    }
    if let Some(r) = last {
        let verdict = |e: f64| {
            if e.abs() <= 0.01 {
                "meets"
            } else {
                "does NOT meet"
            }
        };
        let _ = writeln!(
            s,
            "\nOn the finest grid here ({:.1} cells per D), C_D from the momentum balance {} the 1 % target \
             and Delta p {} it. The surface pressure is probed along the wall normal (samples at 1, 2, 3 h, \
             quadratic extrapolation to the wall); the surface integral's viscous part (a wall-distance fit \
             over three cells) converges more slowly than the box balance. 128 cells across H (about \
             an hour): `CAPSIM_VALIDATE_FINE=1 capsim validate`, or `cargo run --release -p flow --example \
             cylinder 128`.\n",
            r.cells_per_diameter,
            verdict(r.c_d_box / 5.5795 - 1.0),
            verdict(r.delta_p / 0.11752 - 1.0)
        );
    }
    Ok(())
}

/// The tube's meniscus in cross-section (`flow::cases::tube_meniscus`): the contact
/// angle on a curved, leaning embedded wall at the capsule's density ratio, against the
/// Young-Laplace equilibrium, approached from the flat start (receding) and from a
/// deeper meniscus (advancing).
pub(super) fn tube_meniscus_section(s: &mut Report, quick: bool) -> Result<()> {
    use flow::cases::tube_meniscus::tube_meniscus;
    let _ = writeln!(
        s,
        "### `tube-meniscus`: the tube's meniscus in cross-section against the Young-Laplace equilibrium\n\n\
         The coupled CFD's tube without the capsule, in 2-D cross-section: a lumen of 12 mm radius filled to \
         5.5 mm below its axis (the baseline's level) with its liquid (1060 kg/m^3, 0.3 Pa s) under air \
         (1.25 kg/m^3, 1.8e-5 Pa s), sigma = 0.07275 N/m, g = 9.81 m/s^2, 90 degree contact angle, implicit \
         viscosity, the half section. The leaning wall meets the flat start at 62.7 degrees through the \
         liquid; the surface bends down to meet it at 90 degrees and the liquid it moves raises the \
         middle. Two starts, as `embedded-contact-angle` brackets a contact line that a no-slip wall pins: \
         the flat surface at rest (the coupled CFD's start: the contact line recedes) and the equilibrium \
         at 110 degrees reached first (the same time at 110 degrees, then 90: it advances). Reference: the \
         equilibrium surface of sigma kappa = (rho_l - rho_g) g (y - y0) meeting the wall at 90 degrees \
         with the start's liquid area, shot from the wall (`meniscus_equilibrium`; its limits checked in \
         the tests: a wide lumen's first-order meniscus, a vertical wall at 120 degrees). The rise sets \
         how deep a capsule in the tube sits, so its buoyancy and its normal load. Measured: the middle \
         column's level rise from the flat start; the apparent angle is the contact angle whose \
         equilibrium rises as much. Target: from the flat start (the CFD's path) the rise within 5 % at \
         0.25 mm (10.6 cells per capillary length, 2.645 mm).\n\n\
         | cell [mm] | cells per l_c | start | t [s] | steps | rise [mm] | equilibrium [mm] | error | apparent angle [deg] | change over the last tenth [mm] | max abs(u) at the end [m/s] | volume drift | time |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let runs: &[(f64, f64, Option<f64>)] = if quick {
        &[(1e-3, 0.3, None)]
    } else {
        &[
            (1e-3, 0.5, None),
            (1e-3, 0.5, Some(110.0)),
            (5e-4, 0.5, None),
            (5e-4, 0.5, Some(110.0)),
            (2.5e-4, 0.5, None),
            (2.5e-4, 0.5, Some(110.0)),
        ]
    };
    let mut worst_drift: f64 = 0.0;
    let mut judged = None;
    for &(cell, t, start) in runs {
        let clock = std::time::Instant::now();
        let m = tube_meniscus(cell, t, start)?;
        let from = match start {
            None => "flat".to_string(),
            Some(a) => format!("{a} deg"),
        };
        let _ = writeln!(
            s,
            "| {} | {:.1} | {from} | {} | {} | {:.4} | {:.4} | {:+.1} % | {:.1} | {:+.1e} | {:.1e} | {:.1e} | {:.0} s |",
            cell * 1e3,
            2.645e-3 / cell,
            if start.is_some() { format!("{t} + {t}") } else { format!("{t}") },
            m.steps,
            m.rise * 1e3,
            m.exact_rise * 1e3,
            100.0 * (m.rise / m.exact_rise - 1.0),
            m.apparent_angle,
            m.last_change * 1e3,
            m.u_max,
            m.volume_drift,
            clock.elapsed().as_secs_f64()
        );
        worst_drift = worst_drift.max(m.volume_drift.abs());
        if start.is_none() {
            judged = Some((cell, m));
        }
    }
    let _ = writeln!(s);
    if let Some((cell, m)) = judged {
        s.check(
            "tube-meniscus",
            format!(
                "abs(rise / equilibrium - 1) from the flat start, {} mm cells",
                cell * 1e3
            ),
            (m.rise / m.exact_rise - 1.0).abs(),
            Target::AtMost(0.05),
            !quick,
        );
    }
    s.check(
        "tube-meniscus",
        "largest abs(liquid volume drift)",
        worst_drift,
        Target::AtMost(1e-10),
        true,
    );
    Ok(())
}
