//! Validation sections of the coupled capsule-flow solver (crate `coupling`): a sphere
//! settling in a closed tube against Haberman & Sayre, the capsule's buoyancy and
//! added mass in a full tube from the unit-acceleration solve, under grid refinement,
//! the sub-grid film against the eccentric annulus's closed form, the capsule's
//! force against an unsteady box momentum balance, and the towed capsule's volume
//! and air speeds.

use super::report::{Report, Target};
use anyhow::Result;
use capsule::fluid::FluidModel;
use coupling::{CfdFluid, CfdSettings, TubeProblem};
use std::fmt::Write as _;

/// The two-way coupled sphere settling along a closed tube.
pub(super) fn settling_section(s: &mut Report, quick: bool) -> Result<()> {
    let _ = writeln!(
        s,
        "### `settling-sphere`: a sphere settling in a closed liquid-filled tube, two-way coupled (Haberman & Sayre 1958)\n\n\
         Density 2, lambda = a / R = 0.3, Stokes flow, mu = rho = 1, its weight less buoyancy set so that \
         Haberman & Sayre's terminal velocity is 1. Simulated as the capsule is: in the sphere's frame, the \
         tube wall sliding at -U(t), the liquid entering the far end at -U(t), the fluid feeling -A(t), the \
         added mass of the unit-acceleration solve on the rigid body's side, F_0 from the flow \
         (`coupling::settling`). The terminal velocity is read at the end (t = 0.4, ~10 viscous times of the \
         gap). Target: within 2 % of Haberman & Sayre at 4.3 cells per radius; on the quick grid (2.2 cells \
         per radius, where the steady drag itself is 6 % low) the coupled run must settle at the velocity of \
         that grid's steady drag (`sphere-in-tube`) to 0.5 % (the steady column is computed on the quick \
         grid only).\n\n\
         | cells per radius | U_end | Haberman & Sayre | error | steady drag's U on this grid | coupled / steady - 1 | m_a / rho V | change over the last tenth | time |\n|---|---|---|---|---|---|---|---|---|"
    );
    let n = if quick { 8 } else { 16 };
    let t = std::time::Instant::now();
    let r = coupling::settling::settling_sphere(0.3, n, 0.4, 0.004)?;
    let el = t.elapsed().as_secs_f64();
    // the grid's own steady drag (the `sphere-in-tube` case) on the quick grid only: at
    // 4.3 cells per radius that case runs in the embedded-bodies section already
    let u_steady = if quick {
        let steady = flow::cases::bodies::sphere_in_tube(0.3, n)?;
        Some(steady.k_exact / steady.k)
    } else {
        None
    };
    // the steady columns: a value on the quick grid, a pointer to where it is otherwise
    let (steady_u, steady_ratio) = match u_steady {
        Some(u) => (format!("{u:.4}"), format!("{:+.2e}", r.u_end / u - 1.0)),
        None => (
            "quick grid only".to_string(),
            "(see `sphere-in-tube`)".to_string(),
        ),
    };
    let _ = writeln!(
        s,
        "| {:.1} | {:.4} | 1 | {:+.2} % | {steady_u} | {steady_ratio} | {:.3} | {:.0e} | {el:.0} s |\n",
        r.cells_per_radius,
        r.u_end,
        100.0 * r.rel_error(),
        r.added_mass_coefficient,
        r.last_change
    );
    s.check(
        "settling-sphere",
        format!(
            "abs(U_end / Haberman & Sayre - 1), {:.1} cells per radius",
            r.cells_per_radius
        ),
        r.rel_error().abs(),
        Target::AtMost(0.02),
        !quick,
    );
    if let Some(u_steady) = u_steady {
        s.check(
            "settling-sphere",
            format!(
                "abs(U_end / steady-drag U - 1), {:.1} cells per radius",
                r.cells_per_radius
            ),
            (r.u_end / u_steady - 1.0).abs(),
            Target::AtMost(0.005),
            true,
        );
    }
    Ok(())
}

fn full_tube(cell: f64) -> (TubeProblem, CfdSettings) {
    let p = TubeProblem::baseline(0.03, 0.3);
    let st = CfdSettings {
        cell,
        length: 0.06,
        clearance: 3e-3,
        coupling_interval: 5e-4,
        added_mass_every: 1,
        film: 3e-3,
    };
    (p, st)
}

/// The capsule at rest in a full closed tube: Archimedes and the added mass.
pub(super) fn capsule_added_mass_section(s: &mut Report, quick: bool) -> Result<()> {
    let (p0, _) = full_tube(1e-3);
    let volume = p0.shape().volume();
    let archimedes = p0.liquid.rho * p0.gravity * volume;
    let rho_v = p0.liquid.rho * volume;
    let _ = writeln!(
        s,
        "### `capsule-added-mass`: the capsule at rest in a full, closed tube (the CFD's set-up)\n\n\
         The baseline capsule (26 x 11 mm, L_a = 5.5 mm) 3 mm above the bottom of the 24 mm lumen, full of \
         liquid (1060 kg/m^3), the ends closed (the pool's ends at rest), 60 mm of tube, half domain. Vertical \
         force from the first step's (hydrostatic) pressure against Archimedes rho g V = {archimedes:.5e} N; \
         added mass from one projection of a unit acceleration (`flow::Solver::added_mass`) as the grid is \
         refined (no closed form: a closed tube forces the displaced liquid back through the annulus, so m_a \
         exceeds the unbounded prolate spheroid's 0.2 rho V). Targets: buoyancy within 1 % on the finest \
         grid; the added mass's change between the two finest grids below 2 %.\n\n\
         | cell [mm] | cells | vertical force [N] | / Archimedes - 1 | added mass [kg] | m_a / rho V | change from the coarser grid |\n|---|---|---|---|---|---|---|"
    );
    let cells: &[f64] = if quick {
        &[2e-3, 1.5e-3]
    } else {
        &[2e-3, 1.5e-3, 1e-3, 0.75e-3]
    };
    let mut prev: Option<f64> = None;
    let mut last = (0.0, 0.0);
    for &h in cells {
        let (p, st) = full_tube(h);
        let f = CfdFluid::new(p, st)?;
        let (fy, ma) = (f.vertical_force(), f.added_mass());
        let change = prev.map(|m| ma / m - 1.0);
        let _ = writeln!(
            s,
            "| {} | {} | {fy:.5e} | {:+.2} % | {ma:.4e} | {:.3} | {} |",
            1e3 * h,
            f.cells(),
            100.0 * (fy / archimedes - 1.0),
            ma / rho_v,
            change.map_or(String::new(), |c| format!("{:+.2} %", 100.0 * c))
        );
        last = (fy / archimedes - 1.0, change.unwrap_or(f64::NAN));
        prev = Some(ma);
    }
    let finest = 1e3 * cells[cells.len() - 1];
    s.check(
        "capsule-added-mass",
        format!("abs(buoyancy / Archimedes - 1), {finest} mm cells"),
        last.0.abs(),
        Target::AtMost(0.01),
        !quick,
    );
    s.check(
        "capsule-added-mass",
        format!("abs(added-mass change), the two finest grids (to {finest} mm)"),
        last.1.abs(),
        Target::AtMost(0.02),
        !quick,
    );
    let _ = writeln!(s);
    Ok(())
}

/// The sub-grid film against the eccentric annulus's closed form.
pub(super) fn eccentric_rod_section(s: &mut Report, quick: bool) -> Result<()> {
    let p = TubeProblem::baseline(0.03, 0.3);
    let (a, b) = (p.capsule_radius, p.lumen_radius);
    let mean = b - a;
    let _ = writeln!(
        s,
        "### `eccentric-rod`: the sub-grid film against the eccentric annulus (closed form)\n\n\
         A rod of the capsule's radius ({:.1} mm) moving along the CFD's lumen ({:.0} mm), off its axis, \
         narrowest gaps 0.5, 0.2 and 0.1 of the mean clearance ({:.1} mm); infinitely long, the tube \
         closed far away (zero net flux), Stokes flow (`coupling::eccentric_rod`). Closed form: \
         bipolar Couette drag and flux and Piercy, Hooper & Winny's Poiseuille flux \
         (`flow::cases::eccentric_rod`). On the grid the rod sits at the resolved gap max(g, \
         clearance), clearance = one cell as in the CFD's default, and the sub-grid film adds \
         -(c(g) - c(s)) per unit length, the capsule's film model. Forces per length over mu U. Target: \
         within 2 % at the capsule's resolution (2 mm cells).\n\n\
         | cell [mm] | gap g [mm] | resolved s [mm] | grid at s | film | total | closed form at g | error | closed form's change s -> g | time |\n|---|---|---|---|---|---|---|---|---|---|",
        1e3 * a,
        1e3 * b,
        1e3 * mean
    );
    let cells: &[f64] = if quick {
        &[2e-3]
    } else {
        &[2e-3, 1e-3, 0.5e-3]
    };
    let mut worst_capsule: f64 = 0.0;
    for &h in cells {
        for frac in [0.5, 0.2, 0.1] {
            let t = std::time::Instant::now();
            let r = coupling::eccentric_rod::film_rod(&p, h, h, frac * mean)?;
            let _ = writeln!(
                s,
                "| {} | {:.3} ({frac}) | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:+.2} % | {:+.3} | {:.0} s |",
                1e3 * h,
                1e3 * r.gap,
                1e3 * r.resolved,
                r.grid_force,
                r.film,
                r.force,
                r.exact,
                100.0 * r.rel_error(),
                r.exact_change,
                t.elapsed().as_secs_f64()
            );
            if h == 2e-3 {
                worst_capsule = worst_capsule.max(r.rel_error().abs());
            }
        }
    }
    let _ = writeln!(s);
    s.check(
        "eccentric-rod",
        "largest abs(force / closed form - 1) over the three gaps, 2 mm cells".to_string(),
        worst_capsule,
        Target::AtMost(0.02),
        true,
    );
    Ok(())
}

/// The capsule's surface-integral force against the box's unsteady momentum balance.
pub(super) fn box_balance_section(s: &mut Report, quick: bool) -> Result<()> {
    let _ = writeln!(
        s,
        "### `box-balance`: the capsule's fluid force against the momentum balance of a box around it, unsteady\n\n\
         The capsule on the axis of a full, closed tube of 20 mm radius (0.3 Pa s, 1060 kg/m^3), in its own \
         frame as the coupled runs are (tube wall at -U(t), the fluid feeling -A(t)), the motion prescribed: \
         U = 20 mm/s sin(2 pi 30 Hz t), steps of 0.5 ms, two periods. The axial force from the surface \
         integral over the cut-cell pieces against F_box = S + m b - dM/dt over a box 5 mm beyond the \
         capsule's ends and 2.5 mm beside it (`coupling::box_balance`; S the box surface's stress and \
         momentum flux, M and m the box fluid's momentum and mass). The largest difference over the second \
         period, over the largest force; and, as a closed-form check of both, capsule, tube and liquid \
         accelerating together (2 m/s^2): both must give rho V A. Target: the oscillating difference \
         within 1 % at the capsule's resolution (2 mm cells).\n\n\
         The two forces are also split into their parts in phase with the velocity (the drag, what \
         moves the capsule) and with the acceleration (inertial; the coupled model carries it through \
         its added mass from the unit-acceleration solve, not through this force).\n\n\
         | cell [mm] | largest surface force [N] (half domain) | largest difference / largest force | drag part: surface / box [mN] | inertial part: surface / box [mN] | the surface's inertial part: pressure / viscous [mN] | rigid: surface / rho V A - 1 | rigid: box / rho V A - 1 | time |\n|---|---|---|---|---|---|---|---|---|"
    );
    let p = TubeProblem::baseline(0.05, 0.3);
    let half_v = 0.5 * p.shape().volume();
    let cells: &[f64] = if quick { &[2e-3] } else { &[2e-3, 1e-3] };
    let mut at_capsule = f64::NAN;
    // per grid: (cell, max difference, drag parts, inertial parts, the surface's
    // inertial pressure part), (surface, box) each
    type Parts = (f64, f64, (f64, f64), (f64, f64), f64);
    let mut parts: Vec<Parts> = Vec::new();
    for &h in cells {
        let t = std::time::Instant::now();
        let osc = coupling::box_balance::oscillating_capsule(h, 30.0, 0.02, 5e-4)
            .map_err(|e| anyhow::anyhow!("box balance: {e}"))?;
        let rigid = coupling::box_balance::rigid_acceleration(h, 2.0, 12)
            .map_err(|e| anyhow::anyhow!("box balance: {e}"))?;
        let want = p.liquid.rho * half_v * 2.0;
        let (_, fs, fb) = *rigid.series.last().expect("steps");
        let peak = osc.series[osc.series.len() / 2..]
            .iter()
            .fold(0.0f64, |m, x| m.max(x.1.abs()));
        let ((s_drag, s_inertial), (b_drag, b_inertial)) = osc.components(30.0);
        let (_, p_inertial) = osc.pressure_components(30.0);
        let _ = writeln!(
            s,
            "| {} | {peak:.4e} | {:.2} % | {:.3} / {:.3} | {:.3} / {:.3} | {:.3} / {:.3} | {:+.2} % | {:+.2} % | {:.0} s |",
            1e3 * h,
            100.0 * osc.max_rel_diff,
            1e3 * s_drag,
            1e3 * b_drag,
            1e3 * s_inertial,
            1e3 * b_inertial,
            1e3 * p_inertial,
            1e3 * (s_inertial - p_inertial),
            100.0 * (fs / want - 1.0),
            100.0 * (fb / want - 1.0),
            t.elapsed().as_secs_f64()
        );
        if h == 2e-3 {
            at_capsule = osc.max_rel_diff;
        }
        parts.push((
            h,
            osc.max_rel_diff,
            (s_drag, b_drag),
            (s_inertial, b_inertial),
            p_inertial,
        ));
    }
    let _ = writeln!(s);
    if let [(h0, d0, drag0, in0, pr0), (h1, d1, drag1, in1, pr1)] = parts[..] {
        // second-order extrapolation of the inertial parts to zero cell size
        let extrapolate = |a: f64, b: f64| b + (b - a) / ((h0 / h1).powi(2) - 1.0);
        let (ls, lb) = (extrapolate(in0.0, in1.0), extrapolate(in0.1, in1.1));
        // the surface's inertial part split: pressure, and viscous (the rest)
        let lp = extrapolate(pr0, pr1);
        let lv = extrapolate(in0.0 - pr0, in1.0 - pr1);
        let _ = writeln!(
            s,
            "**Reading.** The rigid case checks both estimates against the closed form rho V A. In \
             the oscillating run the two differ by {:.1} % of the force at {} mm and {:.1} % at {} mm \
             (a factor {:.1} per halving: they converge to each other). The difference is the \
             inertial part: extrapolated at second order both tend to the same limit ({:.3} mN from \
             the surface, {:.3} mN from the box), which the surface integral misses by {:+.0} % at \
             {} mm and the box by {:+.0} % (the 30 Hz Stokes layer, sqrt(2 nu / omega) = 1.7 mm, is \
             thinner than a 2 mm cell). Split and extrapolated the same way, the surface \
             integral's inertial part is pressure {:.3} and viscous traction {:.3} mN, of which {} mm \
             gives {:+.0} % and {:+.0} %: the shortfall is mostly the {}. The drag parts agree far \
             better: surface / box - 1 = {:+.1} % \
             at {} mm, {:+.1} % at {} mm, each within {:.1} % of its value on the other grid. The \
             coupled model takes its force from the surface integral (plus the added mass's \
             implicit correction within a coupling interval), so at 2 mm its inertial part is \
             low by the figure above: it integrates to nothing over a cycle of periodic motion, \
             but it shapes the motion within one (the impacts), and the 1 % target needs finer \
             cells near the capsule. The drag, what moves the capsule on average, is good to a \
             few per cent.\n",
            100.0 * d0,
            1e3 * h0,
            100.0 * d1,
            1e3 * h1,
            d0 / d1,
            1e3 * ls,
            1e3 * lb,
            100.0 * (in0.0 / ls - 1.0),
            1e3 * h0,
            100.0 * (in0.1 / lb - 1.0),
            1e3 * lp,
            1e3 * lv,
            1e3 * h0,
            100.0 * (pr0 / lp - 1.0),
            100.0 * ((in0.0 - pr0) / lv - 1.0),
            // which part misses more, named from the figures rather than assumed
            if ((in0.0 - pr0) - lv).abs() > (pr0 - lp).abs() {
                "viscous traction's (the wall shear of a Stokes layer thinner than a cell)"
            } else {
                "pressure's"
            },
            100.0 * (drag0.0 / drag0.1 - 1.0),
            1e3 * h0,
            100.0 * (drag1.0 / drag1.1 - 1.0),
            1e3 * h1,
            100.0 * (drag0.0 / drag1.0 - 1.0).abs().max((drag0.1 / drag1.1 - 1.0).abs()),
        );
    }
    s.check(
        "box-balance",
        "largest abs(F_box - F_surface) / largest F_surface, 30 Hz, 2 mm cells".to_string(),
        at_capsule,
        Target::AtMost(0.01),
        true,
    );
    Ok(())
}

/// The coupled sections under one heading.
pub(super) fn coupled_section(s: &mut Report, quick: bool) -> Result<()> {
    let _ = writeln!(s, "## Coupled capsule and flow (crate `coupling`)\n");
    capsule_added_mass_section(s, quick)?;
    eccentric_rod_section(s, quick)?;
    box_balance_section(s, quick)?;
    settling_section(s, quick)?;
    towed_capsule_section(s, quick)
}

/// The capsule towed through the half-filled tube: the liquid volume and the air's
/// speed under the sliding wall (issue 13's check of the cut cells in the water/air
/// regime).
pub(super) fn towed_capsule_section(s: &mut Report, quick: bool) -> Result<()> {
    const U: f64 = 3.5e-3;
    let p = TubeProblem::baseline(5.5e-3, 0.3);
    let _ = writeln!(
        s,
        "### `towed-capsule`: the capsule towed through the half-filled tube, water/air\n\n\
         The baseline's capsule and tube (pool {:.1} mm deep, {}/{} kg/m^3, {} Pa s and {:.1e} Pa s, \
         sigma {:.2} mN/m, half domain 80 mm long, implicit viscosity) in the capsule's frame: the tube \
         wall slides at -U, the pool enters and leaves the ends at -U, U = {:.1} mm/s, reached over the \
         first coupling interval of 0.5 ms (`coupling::towed`). The capsule first rests while the menisci \
         on the tube and the capsule form from the flat start (a real capillary flow, so the air moves \
         fast then: the rest columns), then tows for 0.06 s. Two checks with no need of a closed form: \
         the liquid volume changes only by what crosses the ends, so |V - V_0 - inflow| / V_0 is \
         conservation's error; and a creeping tow (Re ~ 0.3) cannot drive the air, 850 times lighter, much \
         faster than the wall and the capsule do, so a speed of many U is a numerical current. Target \
         (issue 13): volume to 1e-10 and the air below 3 U over the tow, at 1 mm cells after 0.1 s of rest; \
         the quick form judges the volume at 2 mm. Speeds are cell-centred, in open cells; air c < 1e-3, \
         liquid c > 1 - 1e-3, the interface between.\n\n\
         | cell [mm] | rest [s] | cells | steps | volume error | exchanged at the ends | air over the tow / U | interface / U | liquid / U | fastest air at rest / U | time |\n|---|---|---|---|---|---|---|---|---|---|---|",
        1e3 * p.depth,
        p.liquid.rho,
        p.gas.rho,
        p.liquid.mu,
        p.gas.mu,
        1e3 * p.sigma,
        1e3 * U
    );
    let runs: &[(f64, f64, f64)] = if quick {
        &[(2e-3, 0.02, 0.01)]
    } else {
        &[
            (2e-3, 0.0, 0.06),
            (2e-3, 0.1, 0.06),
            (1e-3, 0.0, 0.06),
            (1e-3, 0.1, 0.06),
        ]
    };
    for &(cell, settle, duration) in runs {
        let settings = CfdSettings {
            cell,
            length: 0.08,
            clearance: 1e-3,
            coupling_interval: 5e-4,
            added_mass_every: 10,
            film: 1e-3,
        };
        let t = std::time::Instant::now();
        let r = coupling::towed::towed_capsule(p, settings, U, settle, duration, |_, _| {})?;
        let at = |f: coupling::towed::Fastest| {
            format!("{:.2} (t {:.3} s, cell {:?})", f.speed / U, f.t, f.cell)
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.1e} | {:.1e} | {} | {:.2} | {:.2} | {} | {:.0} s |",
            1e3 * cell,
            settle,
            r.cells,
            r.steps,
            r.volume_error,
            r.exchanged,
            at(r.towing.air),
            r.towing.interface.speed / U,
            r.towing.liquid.speed / U,
            if settle > 0.0 {
                at(r.at_rest.air)
            } else {
                "-".into()
            },
            t.elapsed().as_secs_f64()
        );
        // the other rows show what the rest and the grid change; they are not judged
        let judged_full = !quick && cell == 1e-3 && settle > 0.0;
        if quick || judged_full {
            s.check(
                "towed-capsule",
                format!(
                    "abs(V - V_0 - inflow) / V_0, {} mm cells, {settle} s rest",
                    1e3 * cell
                ),
                r.volume_error,
                Target::AtMost(1e-10),
                true,
            );
        }
        if judged_full {
            s.check(
                "towed-capsule",
                format!(
                    "largest air speed over the tow / U, {} mm cells, {settle} s rest",
                    1e3 * cell
                ),
                r.towing.air.speed / U,
                Target::AtMost(3.0),
                true,
            );
        }
    }
    let _ = writeln!(s);
    Ok(())
}
