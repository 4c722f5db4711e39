//! Validation cases of surface tension and buoyancy-driven interfaces: the static
//! drop (Laplace law, parasitic currents; Popinet 2009) and the rising bubble of
//! Hysing et al. (2009), test case 1.

use crate::grid::bc::Bc;
use crate::grid::Grid;
use crate::interface::vof::Vof;
use crate::ns::{FlowError, Fluid, Solver};

/// Result of a static-drop run.
#[derive(Debug, Clone)]
pub struct StaticDrop {
    /// 2 or 3.
    pub dims: usize,
    /// Drop diameter in cells.
    pub diameter_cells: f64,
    /// Laplace number sigma rho D / mu^2.
    pub laplace: f64,
    /// Simulated time in units of D^2 / mu (viscous times).
    pub t_viscous: f64,
    /// Measured pressure jump over the exact sigma (d - 1) / R, minus 1.
    pub jump_rel_error: f64,
    /// Largest |u| at the end, times sqrt(D / sigma) (rho = 1).
    pub u_max_scaled: f64,
    /// (t / (D^2/mu), max|u| sqrt(D/sigma)) over the run.
    pub history: Vec<(f64, f64)>,
    /// Relative change of the liquid volume.
    pub volume_drift: f64,
    /// Steps taken.
    pub steps: usize,
    /// Cells whose curvature did not come from heights at the end.
    pub curvature_fallbacks: usize,
}

/// A drop of diameter D = 0.8 with sigma = 1 and rho = 1 in both phases, mu from the
/// Laplace number, at rest at t = 0 (Popinet 2009, section 5.1). 2-D: the unit box
/// with the drop at its centre; 3-D: one octant (symmetry planes through the centre),
/// the box [0, 0.5]^3. `n` cells per unit length, run to `t_viscous` D^2 / mu.
pub fn static_drop(
    dims: usize,
    n: usize,
    laplace: f64,
    t_viscous: f64,
) -> Result<StaticDrop, FlowError> {
    static_drop_with(dims, n, laplace, t_viscous, (1.0, 1.0), false)
}

/// As [`static_drop`] with a gas lighter and less viscous by `ratios` = (density
/// ratio, viscosity ratio) liquid/gas, optionally with implicit viscosity.
pub fn static_drop_with(
    dims: usize,
    n: usize,
    laplace: f64,
    t_viscous: f64,
    ratios: (f64, f64),
    implicit: bool,
) -> Result<StaticDrop, FlowError> {
    let d = 0.8;
    let r = 0.5 * d;
    let sigma = 1.0;
    let rho = 1.0;
    let mu = (sigma * rho * d / laplace).sqrt();
    let h = 1.0 / n as f64;
    let sym = Bc::Symmetry;
    let (grid, bc, centre) = if dims == 2 {
        (
            Grid::new_2d(n, n, h),
            [sym, sym, sym, sym, Bc::Periodic, Bc::Periodic],
            [0.5, 0.5, 0.0],
        )
    } else {
        (
            Grid::new_3d(n / 2, n / 2, n / 2, h),
            [sym; 6],
            [0.0, 0.0, 0.0],
        )
    };
    let fluid = Fluid { rho, mu };
    let gas = Fluid {
        rho: rho / ratios.0,
        mu: mu / ratios.1,
    };
    let mut s = Solver::new(grid, bc, fluid);
    s.set_two_phase(Vof::fill_ball(&grid, centre, r), fluid, gas);
    s.control.implicit_viscosity = implicit;
    s.set_surface_tension(sigma);
    s.control.poisson_tol = 1e-12;
    let scale = (d / sigma).sqrt();
    let t_end = t_viscous * d * d / mu;
    let vol0 = s.two_phase.as_ref().map_or(0.0, |t| t.vof.volume());
    let mut history = Vec::new();
    let mut steps = 0;
    let umax = |s: &Solver| {
        s.vel
            .x
            .iter()
            .chain(&s.vel.y)
            .chain(&s.vel.z)
            .fold(0.0f64, |m, v| m.max(v.abs()))
    };
    while s.t < t_end * (1.0 - 1e-12) {
        let dt = s.stable_dt().min(t_end - s.t);
        s.step(dt)?;
        steps += 1;
        if steps % 20 == 0 {
            history.push((s.t * mu / (d * d), umax(&s) * scale));
        }
    }
    history.push((s.t * mu / (d * d), umax(&s) * scale));
    let tp = s.two_phase.as_ref().expect("two-phase");
    let c = &tp.vof.c;
    // Mean pressure of the cells well inside (distance < R - 3h) and well outside
    // (> R + 3h) the drop.
    let (mut pin, mut nin, mut pout, mut nout) = (0.0, 0usize, 0.0, 0usize);
    for k in 0..grid.nz {
        for j in 0..grid.ny {
            for i in 0..grid.nx {
                let x = [
                    (i as f64 + 0.5) * h,
                    (j as f64 + 0.5) * h,
                    (k as f64 + 0.5) * h,
                ];
                let dist = (0..dims)
                    .map(|a| (x[a] - centre[a]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                let p = s.p[grid.c(i, j, k)];
                if dist < r - 3.0 * h {
                    pin += p;
                    nin += 1;
                } else if dist > r + 3.0 * h {
                    pout += p;
                    nout += 1;
                }
            }
        }
    }
    let exact = sigma * (dims as f64 - 1.0) / r;
    let jump = pin / nin as f64 - pout / nout.max(1) as f64;
    let _ = c;
    let st = s.curvature_stats;
    Ok(StaticDrop {
        dims,
        diameter_cells: d / h,
        laplace,
        t_viscous,
        jump_rel_error: jump / exact - 1.0,
        u_max_scaled: umax(&s) * scale,
        history,
        volume_drift: (tp.vof.volume() - vol0) / vol0,
        steps,
        curvature_fallbacks: st.averaged + st.smoothed,
    })
}

/// Result of a sessile-drop run.
#[derive(Debug, Clone, Copy)]
pub struct SessileDrop {
    /// Contact angle set on the wall \[degrees\].
    pub theta: f64,
    /// Cells per radius of the initial half disc.
    pub cells_per_radius: f64,
    /// Drop height h sum_j c on the column next to the symmetry axis, over the same
    /// column mean of the circular cap of equal area and angle theta, minus 1.
    pub height_error: f64,
    /// Wetted half-width h sum_i c on the wall row, over the same row mean of the
    /// cap, minus 1.
    pub width_error: f64,
    /// Largest |u| at the end.
    pub u_max: f64,
    /// Relative change of the liquid volume.
    pub volume_drift: f64,
    /// Steps taken.
    pub steps: usize,
}

/// A 2-D drop spreading or retracting on a wall with contact angle `theta` \[degrees\]
/// until it is the circular cap of its area meeting the wall at theta: the half disc
/// of radius R0 = 0.3 centred on the wall (a 90 degree start), one half of it with a
/// symmetry plane through the axis, in the closed unit box, `n` cells per unit,
/// sigma = 1, rho = 1 and mu = 0.05 in both fluids, no slip on the wall, run to
/// `t_end` (the capillary-viscous relaxation time mu R0 / sigma is 0.015, the
/// viscous R0^2 rho / mu 1.8). The cap of area A = pi R0^2 / 2: radius
/// R = sqrt(A / (theta - sin theta cos theta)), centre at y = -R cos theta. The
/// measured drop height and wetted width are compared with the exact cell averages of
/// the cap over the same column / row, so the comparison has no staircase bias.
pub fn sessile_drop(theta: f64, n: usize, t_end: f64) -> Result<SessileDrop, FlowError> {
    if !(theta > 0.0 && theta < 180.0) {
        return Err(FlowError::Invalid {
            what: "contact angle [degrees]",
            value: theta,
            allowed: "between 0 and 180, exclusive",
        });
    }
    let h = 1.0 / n as f64;
    let grid = Grid::new_2d(n, n, h);
    let wall = Bc::Wall { velocity: [0.0; 3] };
    let bc = [Bc::Symmetry, wall, wall, wall, Bc::Periodic, Bc::Periodic];
    let fluid = Fluid { rho: 1.0, mu: 0.05 };
    let r0 = 0.3;
    let mut s = Solver::new(grid, bc, fluid);
    s.set_two_phase(Vof::fill_ball(&grid, [0.0; 3], r0), fluid, fluid);
    s.set_surface_tension(1.0);
    s.set_contact_angle(2, theta)?;
    s.control.poisson_tol = 1e-11;
    let vol0 = s.two_phase.as_ref().map_or(0.0, |t| t.vof.volume());
    let mut steps = 0;
    while s.t < t_end * (1.0 - 1e-12) {
        let dt = s.stable_dt().min(t_end - s.t);
        s.step(dt)?;
        steps += 1;
    }
    let tp = s.two_phase.as_ref().expect("two-phase");
    let c = &tp.vof.c;
    let th = theta.to_radians();
    let area = 0.5 * std::f64::consts::PI * r0 * r0;
    let r = (area / (th - th.sin() * th.cos())).sqrt();
    let yc = -r * th.cos();
    // exact cell means by the midpoint rule on 2000 sub-intervals
    let mean = |f: &dyn Fn(f64) -> f64| cell_mean(h, f);
    let height_exact = mean(&|x| (yc + (r * r - x * x).max(0.0).sqrt()).max(0.0));
    let width_exact = mean(&|y| (r * r - (y - yc).powi(2)).max(0.0).sqrt());
    let height = h * (0..n).map(|j| c[grid.c(0, j, 0)]).sum::<f64>();
    let width = h * (0..n).map(|i| c[grid.c(i, 0, 0)]).sum::<f64>();
    let u_max = s.max_face_speed();
    Ok(SessileDrop {
        theta,
        cells_per_radius: r0 / h,
        height_error: height / height_exact - 1.0,
        width_error: width / width_exact - 1.0,
        u_max,
        volume_drift: (tp.vof.volume() - vol0) / vol0,
        steps,
    })
}

/// Mean of f over [0, h] by the midpoint rule on 2000 sub-intervals (the exact cell
/// means the sessile drops are compared with).
fn cell_mean(h: f64, f: &dyn Fn(f64) -> f64) -> f64 {
    let m = 2000;
    (0..m)
        .map(|k| f((k as f64 + 0.5) * h / m as f64))
        .sum::<f64>()
        / m as f64
}

/// The embedded wall of [`sessile_drop_embedded`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EmbeddedWall {
    /// The plane y = 0.137, off the grid lines (the solid below it).
    Flat,
    /// A solid disc of radius 0.4 centred on the symmetry axis at y = 0.013 (its top
    /// at y = 0.413).
    Circle,
}

/// Result of a sessile drop on an embedded wall.
#[derive(Debug, Clone, Copy)]
pub struct EmbeddedSessileDrop {
    /// Contact angle set on the body \[degrees\].
    pub theta: f64,
    /// Contact angle of the starting drop \[degrees\].
    pub theta0: f64,
    /// The wall.
    pub wall: EmbeddedWall,
    /// Cells per radius of the initial disc.
    pub cells_per_radius: f64,
    /// Liquid thickness over the column next to the axis (the liquid area of the
    /// fluid parts over h) over the exact column mean for the equilibrium cap of the
    /// same area, minus 1.
    pub height_error: f64,
    /// The angle whose equilibrium cap has the measured thickness \[degrees\].
    pub apparent_angle: f64,
    /// Largest |u| at the end.
    pub u_max: f64,
    /// Relative change of the liquid volume.
    pub volume_drift: f64,
    /// The largest [`Solver::open_part_excess`] over the run: how far a cut cell's open
    /// part held more liquid than it has room for, or less than none, as a fraction of
    /// a cell.
    pub open_part_excess: f64,
    /// Steps taken.
    pub steps: usize,
}

/// Area of the intersection of two discs of radii `a`, `b` with centres `d` apart.
fn lens_area(a: f64, b: f64, d: f64) -> f64 {
    if d >= a + b {
        return 0.0;
    }
    if d <= (a - b).abs() {
        return std::f64::consts::PI * a.min(b).powi(2);
    }
    let ca = ((d * d + a * a - b * b) / (2.0 * d * a)).clamp(-1.0, 1.0);
    let cb = ((d * d + b * b - a * a) / (2.0 * d * b)).clamp(-1.0, 1.0);
    let k = ((-d + a + b) * (d + a - b) * (d - a + b) * (d + a + b)).max(0.0);
    a * a * ca.acos() + b * b * cb.acos() - 0.5 * k.sqrt()
}

/// Bisection for the root of an increasing function on [lo, hi].
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Mean over x in [0, h] of the liquid thickness of the equilibrium drop of area
/// `area` [both halves] meeting `wall` at `theta` \[rad\]: a circular arc of radius r,
/// for the flat wall r = sqrt(A / (theta - sin theta cos theta)); on the disc of
/// radius R the two circles meet at theta when their centres are
/// d = sqrt(R^2 + r^2 - 2 R r cos theta) apart, and r solves
/// pi r^2 - lens(R, r, d) = A.
fn cap_column_mean(wall: EmbeddedWall, area: f64, theta: f64, h: f64) -> f64 {
    use std::f64::consts::PI;
    let mean = |f: &dyn Fn(f64) -> f64| cell_mean(h, f);
    match wall {
        EmbeddedWall::Flat => {
            let r = (area / (theta - theta.sin() * theta.cos())).sqrt();
            let yc = -r * theta.cos();
            mean(&|x| (yc + (r * r - x * x).max(0.0).sqrt()).max(0.0))
        }
        EmbeddedWall::Circle => {
            let big = 0.4;
            let d = |r: f64| (big * big + r * r - 2.0 * big * r * theta.cos()).sqrt();
            let r = bisect(|r| PI * r * r - lens_area(big, r, d(r)) - area, 1e-4, 10.0);
            let dc = d(r);
            mean(&|x| {
                let top = dc + (r * r - x * x).max(0.0).sqrt();
                let wall = (big * big - x * x).max(0.0).sqrt();
                (top - wall).max(0.0)
            })
        }
    }
}

/// A 2-D drop relaxing on an embedded wall with contact angle `theta` \[degrees\] until
/// it is the equilibrium cap of its area (the set-up of [`sessile_drop`], the wall now
/// an embedded body: a plane off the grid lines or a disc). Initial drop: the disc
/// centred on the axis that meets the wall at `theta0` \[degrees\], minus the solid,
/// with the liquid area of a half disc of radius 0.3 (flat) or of the disc of radius
/// 0.25 centred on the wall's top (circle); starting below and above theta brackets
/// the numerical pinning of the contact line; half of it with a symmetry plane through
/// the axis; sigma = 1, rho = 1 and
/// mu = 0.05 in both fluids, implicit viscosity, no slip on the body; `n` cells per
/// unit, run to `t_end`. The liquid thickness over the column next to the axis is
/// compared with the exact column mean of the cap whose area is the liquid area the
/// run carries, and turned into the apparent contact angle.
pub fn sessile_drop_embedded(
    theta: f64,
    theta0: f64,
    wall: EmbeddedWall,
    n: usize,
    t_end: f64,
) -> Result<EmbeddedSessileDrop, FlowError> {
    use crate::bodies::shapes::Shape;
    use crate::bodies::Body;
    for (what, v) in [
        ("contact angle [degrees]", theta),
        ("starting contact angle [degrees]", theta0),
    ] {
        if !(v > 0.0 && v < 180.0) {
            return Err(FlowError::Invalid {
                what,
                value: v,
                allowed: "between 0 and 180, exclusive",
            });
        }
    }
    let h = 1.0 / n as f64;
    let grid = Grid::new_2d(n, n, h);
    let no_slip = Bc::Wall { velocity: [0.0; 3] };
    let bc = [
        Bc::Symmetry,
        no_slip,
        no_slip,
        no_slip,
        Bc::Periodic,
        Bc::Periodic,
    ];
    let fluid = Fluid { rho: 1.0, mu: 0.05 };
    let (shape, top, r0) = match wall {
        EmbeddedWall::Flat => (
            Shape::Box {
                lo: [-1.0, -1.0, -1.0],
                hi: [2.0, 0.137, 1.0],
            },
            0.137,
            0.3,
        ),
        EmbeddedWall::Circle => (
            Shape::Sphere {
                centre: [0.0, 0.013, 0.0],
                radius: 0.4,
            },
            0.413,
            0.25,
        ),
    };
    let mut s = Solver::new(grid, bc, fluid);
    s.control.implicit_viscosity = true;
    s.control.poisson_tol = 1e-11;
    // the start: the disc meeting the wall at theta0 whose part outside the solid has
    // the area of the half disc of radius r0 (flat) or of the disc of radius r0
    // centred on the wall's top (circle)
    let th0 = theta0.to_radians();
    let big = 0.4;
    let d0 = |r: f64| (big * big + r * r - 2.0 * big * r * th0.cos()).sqrt();
    let (centre, radius) = match wall {
        EmbeddedWall::Flat => {
            let a0 = 0.5 * std::f64::consts::PI * r0 * r0;
            let r = (a0 / (th0 - th0.sin() * th0.cos())).sqrt();
            (top - r * th0.cos(), r)
        }
        EmbeddedWall::Circle => {
            let pi = std::f64::consts::PI;
            let a0 = pi * r0 * r0 - lens_area(big, r0, big);
            let r = bisect(|r| pi * r * r - lens_area(big, r, d0(r)) - a0, 1e-4, 10.0);
            (top - big + d0(r), r)
        }
    };
    s.set_two_phase(
        Vof::fill_ball(&grid, [0.0, centre, 0.0], radius),
        fluid,
        fluid,
    );
    s.set_surface_tension(1.0);
    s.set_embedded(
        vec![Body {
            shape,
            velocity: [0.0; 3],
        }],
        5,
    );
    s.set_body_contact_angle(0, theta)?;
    let mut steps = 0;
    // (set_embedded has split the cut cells' fractions into fluid and solid parts)
    let vol0 = s.two_phase.as_ref().map_or(0.0, |t| t.vof.volume());
    let mut excess: f64 = 0.0;
    while s.t < t_end * (1.0 - 1e-12) {
        let dt = s.stable_dt().min(t_end - s.t);
        s.step(dt)?;
        steps += 1;
        excess = excess.max(s.open_part_excess().0);
    }
    let tp = s.two_phase.as_ref().expect("two-phase");
    let vol = tp.vof.volume();
    let area = 2.0 * vol;
    let liquid = |id: usize| tp.vof.c[id] - tp.vof.solid_part.get(id).copied().unwrap_or(0.0);
    let height = h * (0..n).map(|j| liquid(grid.c(0, j, 0))).sum::<f64>();
    let th = theta.to_radians();
    let exact = cap_column_mean(wall, area, th, h);
    let apparent = bisect(
        |t| cap_column_mean(wall, area, t, h) - height,
        1e-3,
        std::f64::consts::PI - 1e-3,
    );
    let u_max = s.max_face_speed();
    Ok(EmbeddedSessileDrop {
        theta,
        theta0,
        wall,
        cells_per_radius: r0 / h,
        height_error: height / exact - 1.0,
        apparent_angle: apparent.to_degrees(),
        u_max,
        volume_drift: (vol - vol0) / vol0,
        open_part_excess: excess,
        steps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sessile_drop_takes_the_contact_angle() {
        // 9.6 cells per radius at t = 1: height -0.30 % / -0.26 %, wetted width
        // +0.27 % / +0.56 % at 60 / 120 degrees (the cap's height differs from the
        // starting half disc's by -20 % / +18 %)
        for theta in [60.0, 120.0] {
            let r = sessile_drop(theta, 32, 1.0).unwrap();
            assert!(r.height_error.abs() < 0.01, "{r:?}");
            assert!(r.width_error.abs() < 0.01, "{r:?}");
            assert!(r.volume_drift.abs() < 1e-12, "{r:?}");
        }
        assert!(sessile_drop(0.0, 32, 1.0).is_err());
        assert!(sessile_drop(180.0, 32, 1.0).is_err());
    }

    #[test]
    fn static_drop_2d_small_stays_at_rest() {
        // D/h = 12.8, La = 120, 0.2 viscous times: currents already well below 1e-6
        let r = static_drop(2, 16, 120.0, 0.2).unwrap();
        assert!(r.u_max_scaled < 1e-6, "{r:?}");
        assert!(r.jump_rel_error.abs() < 0.03, "{r:?}");
        assert!(r.volume_drift.abs() < 1e-12);
    }

    #[test]
    fn static_drop_at_density_ratio_1000_viscosity_ratio_30000_implicit() {
        // rho 1 / 0.001, mu ratio 3e4, backward-Euler stress: stays balanced and
        // the currents decay below 1e-6 within half a viscous time.
        let r = static_drop_with(2, 16, 120.0, 0.5, (1000.0, 3e4), true).unwrap();
        assert!(r.u_max_scaled < 1e-6, "{r:?}");
        assert!(r.jump_rel_error.abs() < 0.03, "{r:?}");
        assert!(r.volume_drift.abs() < 1e-12);
    }

    #[test]
    fn static_drop_3d_octant_small_stays_at_rest() {
        // The targets at the coarse end (D/h = 12.8) after one viscous time:
        // currents at or below 1e-6 (7e-8 measured), Laplace jump within 1 % (0.9 %).
        let r = static_drop(3, 16, 120.0, 1.0).unwrap();
        assert!(r.u_max_scaled <= 1e-6, "{r:?}");
        assert!(r.jump_rel_error.abs() < 0.01, "{r:?}");
        assert!(r.volume_drift.abs() < 1e-12);
    }
}
