//! Validation sections of the interface: contact angles, static drop, the two Hysing
//! rising bubbles, pulsed sloshing.

use super::report::{Report, Target};
use anyhow::Result;
use std::fmt::Write as _;
use std::path::Path;

/// Drop on a wall with a contact angle: the equilibrium circular cap.
pub(super) fn contact_angle_section(s: &mut Report, quick: bool) -> Result<()> {
    let _ = writeln!(
        s,
        "### `contact-angle`: 2-D drop relaxing on a wall with a contact angle\n\n\
         Half disc R0 = 0.3 on a no-slip wall (a 90 degree start), sigma = 1, rho = 1, mu = 0.05 in both fluids, \
         half domain with a symmetry plane, contact angle imposed through the wall ghost fractions (heights \
         continued at the angle, Afkhami & Bussmann 2008). Reference: the circular cap of the same area meeting \
         the wall at theta; compared are the liquid height on the axis column and the wetted half-width on the \
         wall row, each against the cap's exact mean over the same column or row.\n\n\
         | theta [deg] | cells per R0 | t | steps | height error | wetted width error | max abs(u) | volume drift |\n|---|---|---|---|---|---|---|---|"
    );
    let runs: &[(f64, usize, f64)] = if quick {
        &[(60.0, 32, 1.0)]
    } else {
        &[
            (30.0, 32, 3.0),
            (60.0, 32, 3.0),
            (120.0, 32, 3.0),
            (150.0, 32, 3.0),
            (60.0, 64, 3.0),
            (120.0, 64, 3.0),
            (150.0, 64, 3.0),
        ]
    };
    for &(theta, n, t) in runs {
        let r = flow::cases::interfacial::sessile_drop(theta, n, t)?;
        let _ = writeln!(
            s,
            "| {theta} | {:.1} | {t} | {} | {:+.2} % | {:+.2} % | {:.1e} | {:.1e} |",
            r.cells_per_radius,
            r.steps,
            100.0 * r.height_error,
            100.0 * r.width_error,
            r.u_max,
            r.volume_drift
        );
        s.check(
            "contact-angle",
            format!(
                "abs(liquid volume drift), {theta} degrees, {:.1} cells per R0",
                r.cells_per_radius
            ),
            r.volume_drift.abs(),
            Target::AtMost(1e-10),
            true,
        );
    }
    let _ = writeln!(
        s,
        "\nThe angle here acts on the domain's wall sides; embedded bodies take theirs through the ghost \
         liquid of their solid parts (`embedded-contact-angle` below). At 150 degrees the wetted half-width is \
         only a few cells at 9.6 cells per R0, so its relative error is the coarse grid's; 19.2 cells per R0 \
         shows the convergence.\n"
    );
    Ok(())
}

/// Drop on an embedded wall (flat off the grid lines, or a disc) with a contact angle,
/// from two starts (30 degrees below and above the angle).
pub(super) fn embedded_contact_angle_section(s: &mut Report, quick: bool) -> Result<()> {
    use flow::cases::interfacial::{sessile_drop_embedded, EmbeddedWall};
    let _ = writeln!(
        s,
        "### `embedded-contact-angle`: 2-D drop relaxing on an embedded wall with a contact angle\n\n\
         The `contact-angle` set-up with the wall an embedded body: the plane y = 0.137 (4.38 cells up at 32 \
         cells per unit, so the wall row is cut) or a disc of radius R = 0.4 centred on the axis (12.8 cells in \
         radius at 32); implicit viscosity. The angle acts through the ghost liquid of the cells' solid parts \
         (`flow::interface::wetting`: the fraction at the mirror point across the surface, shifted along it by \
         2 |phi| cot(theta)). Each angle is run from two starts, a circular drop meeting the wall 30 degrees \
         below and 30 degrees above theta (within 15-165), of the liquid area of a half disc of radius 0.3 \
         (flat) or of the disc of radius R0 = 0.25 centred on the disc's top: the contact line is numerically \
         pinned next to a no-slip wall, and the two ends bracket it. Reference: the equilibrium circular arc \
         of the run's liquid area meeting the wall at theta (on the disc: centres d apart with \
         d^2 = R^2 + r^2 - 2 R r cos(theta), area pi r^2 - lens); measured: the liquid thickness over the axis \
         column, turned into the angle whose arc has that thickness. Also shown: how far the liquid of a cut \
         cell's open part left [0, its open volume] over the runs (as a fraction of a cell; \
         `Solver::open_part_excess`), which a transport that respects the open parts keeps at round-off.\n\n\
         | wall | theta [deg] | cells per R0 | t | apparent angle, from below | from above | mean - theta | largest thickness error | max abs(u) | volume drift | open-part excess |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let runs: &[(EmbeddedWall, f64, usize, f64)] = if quick {
        &[(EmbeddedWall::Flat, 120.0, 32, 1.0)]
    } else {
        &[
            (EmbeddedWall::Flat, 30.0, 32, 6.0),
            (EmbeddedWall::Flat, 60.0, 32, 3.0),
            (EmbeddedWall::Flat, 90.0, 32, 3.0),
            (EmbeddedWall::Flat, 120.0, 32, 3.0),
            (EmbeddedWall::Flat, 150.0, 32, 3.0),
            (EmbeddedWall::Flat, 60.0, 64, 3.0),
            (EmbeddedWall::Flat, 120.0, 64, 3.0),
            (EmbeddedWall::Circle, 60.0, 32, 3.0),
            (EmbeddedWall::Circle, 90.0, 32, 3.0),
            (EmbeddedWall::Circle, 120.0, 32, 3.0),
            (EmbeddedWall::Circle, 90.0, 64, 3.0),
        ]
    };
    let mut worst: f64 = 0.0;
    for &(wall, theta, n, t) in runs {
        let lo = sessile_drop_embedded(theta, (theta - 30.0).max(15.0), wall, n, t)?;
        let hi = sessile_drop_embedded(theta, (theta + 30.0).min(165.0), wall, n, t)?;
        let name = match wall {
            EmbeddedWall::Flat => "flat",
            EmbeddedWall::Circle => "disc",
        };
        let drift = lo.volume_drift.abs().max(hi.volume_drift.abs());
        let thick = if lo.height_error.abs() > hi.height_error.abs() {
            lo.height_error
        } else {
            hi.height_error
        };
        let _ = writeln!(
            s,
            "| {name} | {theta} | {:.1} | {t} | {:.2} | {:.2} | {:+.2} | {:+.2} % | {:.1e} | {:.1e} | {:.1e} |",
            lo.cells_per_radius,
            lo.apparent_angle,
            hi.apparent_angle,
            0.5 * (lo.apparent_angle + hi.apparent_angle) - theta,
            100.0 * thick,
            lo.u_max.max(hi.u_max),
            drift,
            lo.open_part_excess.max(hi.open_part_excess)
        );
        worst = worst.max(drift);
    }
    let _ = writeln!(
        s,
        "\nLargest liquid-volume drift over these runs: {worst:.1e} (target 1e-10: {}).\n",
        if worst <= 1e-10 { "met" } else { "NOT MET" }
    );
    s.check(
        "embedded-contact-angle",
        "largest abs(liquid volume drift) over the runs",
        worst,
        Target::AtMost(1e-10),
        true,
    );
    Ok(())
}

/// Static drop (Popinet 2009): Laplace jump and parasitic currents, 2-D and 3-D.
pub(super) fn static_drop_section(s: &mut Report, quick: bool) -> Result<()> {
    let _ = writeln!(
        s,
        "### `static-drop`: Laplace law and parasitic currents (Popinet 2009)\n\n\
         D = 0.8, sigma = 1, rho = 1 in both phases, mu from the Laplace number La = sigma rho D / mu^2; 2-D in \
         the unit box, 3-D in one octant with symmetry planes through the centre. Height-function curvature, \
         balanced-force surface tension. Targets: jump within 1 %, max|u| sqrt(D/sigma) <= 1e-6 after \
         t = D^2/mu.\n"
    );
    let _ = writeln!(
        s,
        "| dims | D/h | La | t mu / D^2 | steps | Laplace jump error | max abs(u) sqrt(D/sigma) | volume drift | cells without heights |\n|---|---|---|---|---|---|---|---|---|"
    );
    let runs: &[(usize, usize, f64, f64)] = if quick {
        &[(2, 16, 120.0, 0.2), (3, 16, 120.0, 0.2)]
    } else {
        &[
            (2, 16, 1200.0, 1.0),
            (2, 32, 1200.0, 1.0),
            (3, 16, 120.0, 1.0),
            (3, 32, 120.0, 1.0),
        ]
    };
    for &(dims, n, la, t) in runs {
        let r = flow::cases::static_drop(dims, n, la, t)?;
        let _ = writeln!(
            s,
            "| {dims} | {:.1} | {la} | {t} | {} | {:+.2} % | {:.1e} | {:.1e} | {} |",
            r.diameter_cells,
            r.steps,
            100.0 * r.jump_rel_error,
            r.u_max_scaled,
            r.volume_drift,
            r.curvature_fallbacks
        );
        let at = format!("{dims}-D, D/h = {:.1}, La = {la}", r.diameter_cells);
        let judged = !quick && t >= 1.0;
        s.check(
            "static-drop",
            format!("abs(Laplace jump error), {at}"),
            r.jump_rel_error.abs(),
            Target::AtMost(0.01),
            judged,
        );
        s.check(
            "static-drop",
            format!("max abs(u) sqrt(D/sigma) at t = D^2/mu, {at}"),
            r.u_max_scaled,
            Target::AtMost(1e-6),
            judged,
        );
        s.check(
            "static-drop",
            format!("abs(liquid volume drift), {at}"),
            r.volume_drift.abs(),
            Target::AtMost(1e-10),
            true,
        );
    }
    let _ = writeln!(
        s,
        "\nThe currents decay as the interface relaxes to the shape of uniform discrete curvature. A face's \
         curvature is the mean of its two cells' weighted by c (1 - c) (`flow::interface::tension`): with equal weights, \
         full, empty and barely clipped cells, whose height stencils sit off the interface with curvatures \
         0.1-1 % off, drove a slow drift of liquid near the diagonals that held the 3-D currents at D/h = 25.6 \
         at 1.0e-5 after t = D^2/mu (decaying as e^-2 per viscous time). In 3-D the equilibrium is not \
         reached to round-off: at D/h = 12.8 the currents level off near 1e-7 and creep up slowly (1.1e-7 \
         at t = 3 D^2/mu, `cargo run --release -p flow --example drop 3 16 120 3`).\n"
    );
    Ok(())
}

/// Hysing et al. (2009) test case 1 on a grid sequence.
pub(super) fn bubble_section(s: &mut Report, figs: &Path, quick: bool) -> Result<()> {
    use crate::plot::{draw, Panel, Series};
    let (c_ref, tc_ref, v_ref, tv_ref, y_ref) = (0.9013, 1.9, 0.2417, 0.9213, 1.0813);
    let _ = writeln!(
        s,
        "### `rising-bubble`: Hysing et al. (2009) test case 1\n\n\
         [0, 1] x [0, 2], bubble radius 0.25 at (0.5, 0.5), rho 1000/100, mu 10/1, sigma 24.5, g 0.98, no slip at \
         top and bottom, free slip at the sides, t = 3. Reference: TP2D (finest grid). Circularity from the \
         perimeter of the c = 1/2 contour (corner-averaged marching squares, 0.05 % at 80 cells). Target: each \
         quantity within 0.5 % on the finest grid, converging.\n"
    );
    let _ = writeln!(
        s,
        "| cells per unit | steps | c_min (t) | error | v_max (t) | error | y_c(3) | error | volume drift |\n|---|---|---|---|---|---|---|---|---|"
    );
    let _ = writeln!(
        s,
        "| TP2D reference | | {c_ref} ({tc_ref}) | | {v_ref} ({tv_ref}) | | {y_ref} | | |"
    );
    let ns: &[usize] = if quick { &[20] } else { &[20, 40, 80] };
    let mut circ = Vec::new();
    let mut vel = Vec::new();
    for &n in ns {
        let r = flow::cases::rising_bubble(n, 3.0)?;
        let e = |x: f64, r: f64| format!("{:+.2} %", 100.0 * (x / r - 1.0));
        let _ = writeln!(
            s,
            "| {n} | {} | {:.4} ({:.3}) | {} | {:.4} ({:.3}) | {} | {:.4} | {} | {:.1e} |",
            r.steps,
            r.c_min.0,
            r.c_min.1,
            e(r.c_min.0, c_ref),
            r.v_max.0,
            r.v_max.1,
            e(r.v_max.0, v_ref),
            r.y_c_end,
            e(r.y_c_end, y_ref),
            r.volume_drift
        );
        let finest = n == *ns.last().unwrap_or(&n) && !quick;
        for (what, x, x_ref) in [
            ("c_min", r.c_min.0, c_ref),
            ("v_max", r.v_max.0, v_ref),
            ("y_c(3)", r.y_c_end, y_ref),
        ] {
            s.check(
                "rising-bubble",
                format!("abs({what} / TP2D - 1), h = 1/{n}"),
                (x / x_ref - 1.0).abs(),
                Target::AtMost(0.005),
                finest,
            );
        }
        s.check(
            "rising-bubble",
            format!("abs(liquid volume drift), h = 1/{n}"),
            r.volume_drift.abs(),
            Target::AtMost(1e-10),
            true,
        );
        circ.push(Series {
            label: format!("h = 1/{n}"),
            points: r.series.iter().map(|q| (q[0], q[1])).collect(),
        });
        vel.push(Series {
            label: format!("h = 1/{n}"),
            points: r.series.iter().map(|q| (q[0], q[3])).collect(),
        });
    }
    circ.push(Series {
        label: "TP2D c_min".into(),
        points: vec![(tc_ref, c_ref)],
    });
    vel.push(Series {
        label: "TP2D v_max".into(),
        points: vec![(tv_ref, v_ref)],
    });
    draw(
        &figs.join("rising_bubble.png"),
        &[
            Panel {
                title: "circularity".into(),
                xlabel: "t".into(),
                ylabel: "c".into(),
                series: circ,
                markers: false,
            },
            Panel {
                title: "rise velocity".into(),
                xlabel: "t".into(),
                ylabel: "v_c".into(),
                series: vel,
                markers: false,
            },
        ],
    )?;
    let _ = writeln!(s, "\n![rising bubble](validation/rising_bubble.png)\n");
    Ok(())
}

/// Hysing et al. (2009) test case 2 (density ratio 1000) on a grid sequence, implicit
/// and explicit viscosity (160 cells per unit with `CAPSIM_VALIDATE_FINE`).
pub(super) fn bubble2_section(s: &mut Report, figs: &Path, quick: bool) -> Result<()> {
    use crate::plot::{draw, Panel, Series};
    use flow::cases::rising_bubble::{
        hysing2_spread, outside_spread, rising_bubble_case, HysingCase, HYSING2_REFERENCE,
    };
    let _ = writeln!(
        s,
        "### `rising-bubble-2`: Hysing et al. (2009) test case 2, density ratio 1000\n\n\
         As test case 1 with rho 1000/1, mu 10/0.1, sigma 1.96 (Re 35, Eo 125): the bubble grows thin \
         filaments. The rise velocity has two maxima; v_max1 is the largest before t = 1.3, v_max2 the \
         largest after. References: the three groups' finest grids (`crates/flow/data/hysing_case2.md`). \
         Targets: v_max1, v_max2 and y_c(3) within 1 % of the groups' spread at 80 cells per unit (inside \
         it at 160); the largest velocity anywhere over the run below 5 times the largest rise velocity on \
         every grid; liquid volume to 1e-10. The explicit stress is limited by its own diagonal (`stress_rate`): \
         explicit runs go to 40 cells per unit here, 80 with `CAPSIM_VALIDATE_FINE` (with 160 implicit).\n"
    );
    let mut head =
        String::from("| | c_min (t) | v_max1 (t) | v_max2 (t) | y_c(3) |\n|---|---|---|---|---|\n");
    for g in &HYSING2_REFERENCE {
        head += &format!(
            "| {} | {} ({}) | {} ({}) | {} ({}) | {} |\n",
            g.group, g.c_min.0, g.c_min.1, g.v_max1.0, g.v_max1.1, g.v_max2.0, g.v_max2.1, g.y_c
        );
    }
    let _ = writeln!(s, "{head}");
    let _ = writeln!(
        s,
        "| viscosity | cells per unit | steps | smallest dt | c_min (t) | v_max1 (t) | outside spread | v_max2 (t) | outside spread | y_c(3) | outside spread | max abs(u) / v_max1 | volume drift | wall s |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let fine = std::env::var_os("CAPSIM_VALIDATE_FINE").is_some();
    let runs: Vec<(bool, usize, f64)> = match (quick, fine) {
        (true, _) => vec![(true, 20, 3.0), (false, 20, 0.5)],
        (false, false) => vec![
            (true, 20, 3.0),
            (true, 40, 3.0),
            (true, 80, 3.0),
            (false, 20, 3.0),
            (false, 40, 3.0),
        ],
        (false, true) => vec![
            (true, 20, 3.0),
            (true, 40, 3.0),
            (true, 80, 3.0),
            (true, 160, 3.0),
            (false, 20, 3.0),
            (false, 40, 3.0),
            (false, 80, 3.0),
        ],
    };
    let (sv1, sv2, sy) = (
        hysing2_spread(|g| g.v_max1.0),
        hysing2_spread(|g| g.v_max2.0),
        hysing2_spread(|g| g.y_c),
    );
    let st2 = hysing2_spread(|g| g.v_max2.1);
    let mut vel = Vec::new();
    let mut maxima = Vec::new();
    for &(implicit, n, t_end) in &runs {
        let t0 = std::time::Instant::now();
        let r = rising_bubble_case(HysingCase::Two, n, t_end, implicit)?;
        let wall = t0.elapsed().as_secs_f64();
        let kind = if implicit { "implicit" } else { "explicit" };
        let full = t_end >= 3.0;
        let (o1, o2, oy) = (
            outside_spread(r.v_max1.0, sv1),
            outside_spread(r.v_max2.0, sv2),
            outside_spread(r.y_c_end, sy),
        );
        let pct = |o: f64| {
            if full {
                format!("{:.2} %", 100.0 * o)
            } else {
                "-".into()
            }
        };
        let _ = writeln!(
            s,
            "| {kind} | {n} | {} | {:.2e} | {:.4} ({:.3}) | {:.4} ({:.3}) | {} | {:.4} ({:.3}) | {} | {:.4} | {} | {:.2} | {:.1e} | {wall:.0} |",
            r.steps,
            r.dt_min,
            r.c_min.0,
            r.c_min.1,
            r.v_max1.0,
            r.v_max1.1,
            pct(o1),
            r.v_max2.0,
            r.v_max2.1,
            pct(o2),
            r.y_c_end,
            pct(oy),
            r.u_max_run / r.v_max1.0,
            r.volume_drift
        );
        let at = format!("{kind}, h = 1/{n}, t <= {t_end}");
        s.check(
            "rising-bubble-2",
            format!("max abs(u) over the run / v_max1, {at}"),
            r.u_max_run / r.v_max1.0,
            Target::AtMost(5.0),
            true,
        );
        s.check(
            "rising-bubble-2",
            format!("abs(liquid volume drift), {at}"),
            r.volume_drift.abs(),
            Target::AtMost(1e-10),
            true,
        );
        if implicit && full && n == 80 {
            for (what, o) in [("v_max1", o1), ("v_max2", o2), ("y_c(3)", oy)] {
                s.check(
                    "rising-bubble-2",
                    format!("{what} outside the groups' spread, relative, {at}"),
                    o,
                    Target::AtMost(0.01),
                    !quick,
                );
            }
        }
        if implicit && full && n >= 160 {
            let ot2 = outside_spread(r.v_max2.1, st2);
            for (what, o) in [
                ("v_max1", o1),
                ("v_max2", o2),
                ("t(v_max2)", ot2),
                ("y_c(3)", oy),
            ] {
                s.check(
                    "rising-bubble-2",
                    format!("{what} outside the groups' spread, relative, {at}"),
                    o,
                    Target::AtMost(0.0),
                    true,
                );
            }
        }
        if implicit && full {
            maxima.push((n as f64, r.v_max1.0, r.v_max2.0));
        }
        if implicit {
            vel.push(Series {
                label: format!("h = 1/{n}"),
                points: r.series.iter().map(|q| (q[0], q[3])).collect(),
            });
        }
    }
    let group = |pick: fn(&flow::cases::rising_bubble::Hysing2Reference) -> f64| Series {
        label: String::new(),
        points: HYSING2_REFERENCE.iter().map(|g| (160.0, pick(g))).collect(),
    };
    let mut g1 = group(|g| g.v_max1.0);
    g1.label = "groups' v_max1 (at 160)".into();
    let mut g2 = group(|g| g.v_max2.0);
    g2.label = "groups' v_max2 (at 160)".into();
    draw(
        &figs.join("rising_bubble_2.png"),
        &[
            Panel {
                title: "test case 2: rise velocity (implicit viscosity)".into(),
                xlabel: "t".into(),
                ylabel: "v_c".into(),
                series: vel,
                markers: false,
            },
            Panel {
                title: "velocity maxima against the grid".into(),
                xlabel: "cells per unit".into(),
                ylabel: "v_c".into(),
                series: vec![
                    Series {
                        label: "capsim v_max1 (implicit)".into(),
                        points: maxima.iter().map(|m| (m.0, m.1)).collect(),
                    },
                    Series {
                        label: "capsim v_max2 (implicit)".into(),
                        points: maxima.iter().map(|m| (m.0, m.2)).collect(),
                    },
                    g1,
                    g2,
                ],
                markers: true,
            },
        ],
    )?;
    let _ = writeln!(s, "\n![rising bubble 2](validation/rising_bubble_2.png)\n");
    Ok(())
}

/// Pulsed sloshing in a closed water/air tank against linear theory (the capsule's
/// frame in miniature).
pub(super) fn sloshing_section(s: &mut Report, figs: &Path, quick: bool) -> Result<()> {
    use crate::plot::{draw, Panel, Series};
    use flow::cases::sloshing::{sloshing, SloshingSetup};
    let _ = writeln!(
        s,
        "### `sloshing`: pulsed sloshing, water under air, against linear theory\n\n\
         Closed 2-D tank 100 mm long and 80 mm high, 50 mm of water (1000 kg/m^3, 1 mPa s) under air (1.2, \
         1.8e-5), sigma 0.0728 N/m, 90 degree walls, gravity; horizontal acceleration pulses of +-20 m/s^2 for \
         1 ms, alternating in sign, 30 per second (zero mean) from t = 1/60 s, applied as the body force -a(t) in \
         the tank's frame. Theory: the odd gravity-capillary modes forced by a(t) with exactly the solver's \
         impulses, Lamb's interior damping 2 nu k^2 (`flow::cases::sloshing`). Compared: the liquid height of \
         the column next to each wall. Targets: the peak wall elevation over the run within 5 % of the \
         theory's; liquid volume to 1e-10; no energy created (energy change <= work of the body force); the \
         interface at most 2 cells thick; the air more than two cells from any liquid no faster than the \
         two-layer potential theory at the same place and time by more than 5 % of the liquid's peak speed. \
         The step's mass fluxes carry the liquid of the geometric advection's slabs and the body force's \
         potential is read at the interface (`flow::interface::gravity`): without them a light face next to the \
         surface gained liquid mass the advection never brings and felt the liquid's weight half a cell off, \
         and the air above the waves was dragged (see docs/status-history.md, session 11).\n\n\
         | cells (h) | t_end | steps | peak wall elevation | theory | error | theory's steepness max_n k_n abs(eta_n) | liquid peak speed | far-air speed | its excess over theory | where: t, x from the left wall / height above the still level | interface cells | max KE | work | energy change | volume drift | wall s |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let runs: &[(usize, f64)] = if quick {
        &[(25, 0.2)]
    } else {
        &[(25, 1.0), (50, 1.0)]
    };
    let mut last = None;
    for &(cells, t_end) in runs {
        let t0 = std::time::Instant::now();
        let r = sloshing(SloshingSetup {
            cells,
            t_end,
            ..Default::default()
        })?;
        let wall = t0.elapsed().as_secs_f64();
        let err = r.peak.0 / r.peak.1 - 1.0;
        let _ = writeln!(
            s,
            "| {cells} ({:.0} mm) | {t_end} | {} | {:.4} mm | {:.4} mm | {:+.2} % | {:.3} | {:.4} m/s | {:.4} m/s | {:.4} m/s ({:.0} %) | {:.3} s, {:.0} / {:.0} mm | {} | {:.3e} J/m | {:.3e} J/m | {:.3e} J/m | {:.1e} | {wall:.0} |",
            100.0 / cells as f64,
            r.steps,
            1e3 * r.peak.0,
            1e3 * r.peak.1,
            100.0 * err,
            r.steepness,
            r.liquid_speed,
            r.air_speed,
            r.air_excess,
            100.0 * r.air_excess / r.liquid_speed,
            r.air_excess_at[0],
            1e3 * r.air_excess_at[1],
            1e3 * r.air_excess_at[2],
            r.interface_cells,
            r.kinetic_max,
            r.work,
            r.energy_change,
            r.volume_drift
        );
        let at = format!("{cells} cells, t <= {t_end}");
        s.check(
            "sloshing",
            format!("abs(peak wall elevation / theory - 1), {at}"),
            err.abs(),
            Target::AtMost(0.05),
            true,
        );
        s.check(
            "sloshing",
            format!("abs(liquid volume drift), {at}"),
            r.volume_drift.abs(),
            Target::AtMost(1e-10),
            true,
        );
        s.check(
            "sloshing",
            format!("energy change / work of the body force, {at}"),
            r.energy_change / r.work,
            Target::AtMost(1.001),
            true,
        );
        s.check(
            "sloshing",
            format!("interface cells per column, {at}"),
            r.interface_cells as f64,
            Target::AtMost(2.0),
            true,
        );
        s.check(
            "sloshing",
            format!("far-air speed above the two-layer theory / liquid peak speed, {at}"),
            r.air_excess / r.liquid_speed,
            Target::AtMost(0.05),
            true,
        );
        last = Some(r);
    }
    // the capsule-like solid: a disc near the floor, implicit stress
    let (cells, t_end) = if quick { (25, 0.1) } else { (50, 0.2) };
    let t0 = std::time::Instant::now();
    let rb = sloshing(SloshingSetup {
        cells,
        t_end,
        body: Some((5.5e-3, 2e-3)),
        ..Default::default()
    })?;
    let _ = writeln!(
        s,
        "\nWith an embedded disc of radius 5.5 mm, 2 mm above the floor at the middle (a capsule's \
         cross-section; implicit stress), {cells} cells, t <= {t_end}: {} steps, peak wall elevation {:.4} mm \
         (the tank without it: theory {:.4} mm), largest speed in the disc's cut cells {:.4} m/s against the \
         liquid's peak {:.4} m/s, volume drift {:.1e}, {:.0} s.\n",
        rb.steps,
        1e3 * rb.peak.0,
        1e3 * rb.peak.1,
        rb.cut_cell_speed,
        rb.liquid_speed,
        rb.volume_drift,
        t0.elapsed().as_secs_f64()
    );
    let at = format!("with a disc, {cells} cells, t <= {t_end}");
    s.check(
        "sloshing",
        format!("largest cut-cell speed / liquid peak speed, {at}"),
        rb.cut_cell_speed / rb.liquid_speed,
        Target::AtMost(1.0),
        true,
    );
    s.check(
        "sloshing",
        format!("abs(liquid volume drift), {at}"),
        rb.volume_drift.abs(),
        Target::AtMost(1e-10),
        true,
    );
    if let Some(r) = last {
        let every = (r.simulated.len() / 2000).max(1);
        let pick = |v: &[[f64; 3]], k: usize, scale: f64| -> Vec<(f64, f64)> {
            v.iter()
                .step_by(every)
                .map(|q| (q[0], scale * q[k]))
                .collect()
        };
        draw(
            &figs.join("sloshing.png"),
            &[
                Panel {
                    title: format!("left-wall elevation, {} cells", r.setup.cells),
                    xlabel: "t [s]".into(),
                    ylabel: "eta [mm]".into(),
                    series: vec![
                        Series {
                            label: "capsim".into(),
                            points: pick(&r.simulated, 1, 1e3),
                        },
                        Series {
                            label: "linear theory".into(),
                            points: pick(&r.theory, 1, 1e3),
                        },
                    ],
                    markers: false,
                },
                Panel {
                    title: "largest air speed two cells from the liquid".into(),
                    xlabel: "t [s]".into(),
                    ylabel: "speed [m/s]".into(),
                    series: vec![
                        Series {
                            label: "capsim".into(),
                            points: pick(&r.air_series, 1, 1.0),
                        },
                        Series {
                            label: "two-layer potential theory".into(),
                            points: pick(&r.air_series, 2, 1.0),
                        },
                    ],
                    markers: false,
                },
            ],
        )?;
        let _ = writeln!(s, "\n![sloshing](validation/sloshing.png)\n");
    }
    Ok(())
}
