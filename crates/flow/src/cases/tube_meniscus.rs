//! The meniscus in the capsule's tube, in cross-section: a 2-D circular lumen partly
//! filled with liquid under gas, surface tension and a contact angle of 90 degrees on
//! the embedded wall, gravity along -y. Below the axis the wall leans outwards, so a
//! flat surface meets it at less than 90 degrees through the liquid; the surface bends
//! down towards the wall until it meets it at 90 degrees, and the liquid it moves
//! raises the level in the middle. That rise sets how deep a capsule in the tube sits in
//! the liquid, and so its buoyancy and its normal load.
//!
//! Reference: the equilibrium surface of the Young-Laplace equation with hydrostatics,
//! sigma kappa = (rho_l - rho_g) g (y - y0), written along the arc length s from the
//! middle (z = 0, where the surface is level by symmetry):
//!
//!   dz/ds = cos(phi),  dy/ds = sin(phi),  dphi/ds = (y - y0) / l_c^2,
//!
//! l_c = sqrt(sigma / ((rho_l - rho_g) g)) the capillary length, shot from the middle
//! to the wall, with two conditions: the surface meets the wall at 90 degrees (its
//! tangent along the wall's radius there) and it holds the liquid area of the flat
//! start. It is shot from the wall inwards (well conditioned), each condition met by
//! bisection (the middle's level on the contact height, the area on y0).

use crate::bodies::shapes::Shape;
use crate::bodies::Body;
use crate::grid::bc::Bc;
use crate::grid::Grid;
use crate::ns::{FlowError, Fluid, Solver};

/// The equilibrium of [`tube_meniscus`]'s problem: the level in the middle and the
/// height at which the surface meets the wall, both from the lumen's axis \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeniscusEquilibrium {
    /// The surface's height in the middle (z = 0).
    pub centre: f64,
    /// The surface's height where it meets the wall.
    pub contact: f64,
}

/// One shot from the wall inwards: the surface leaves the wall of radius `r` at height
/// `yc` at the contact angle `theta` \[rad\] (through the liquid; at 90 degrees along
/// the wall's radius) and is followed towards the middle, where
/// it must arrive level. Going inwards reverses the tangent, so the curvature equation
/// changes sign: dphi/ds = -(y - y0) / l_c^2. Returns (the tangent's angle from the
/// -z direction where it reaches z = 0, or where it turns back; the liquid area
/// below the surface, both halves; the height there). Shot this way the problem is well conditioned on
/// any lumen: from the middle the wall's meniscus is a mode growing like
/// cosh(z / l_c).
fn shoot(r: f64, lc: f64, theta: f64, y0: f64, yc: f64, ds: f64) -> (f64, f64, f64) {
    let zc = (r * r - yc * yc).max(0.0).sqrt();
    let (mut z, mut y) = (zc, yc);
    // the wall's inward radius, turned by theta - 90 degrees towards the wall above
    let mut phi = (-yc).atan2(-z) - (theta - 0.5 * std::f64::consts::PI);
    // the area under the surface, integrated with the shot (d under / ds = -y dz / ds;
    // the last step, past z = 0, interpolated back to it)
    let mut under = 0.0;
    let f = |y: f64, phi: f64| (phi.cos(), phi.sin(), -(y - y0) / (lc * lc), -y * phi.cos());
    loop {
        let (zp, yp, up, pp) = (z, y, under, phi);
        let k1 = f(y, phi);
        let k2 = f(y + 0.5 * ds * k1.1, phi + 0.5 * ds * k1.2);
        let k3 = f(y + 0.5 * ds * k2.1, phi + 0.5 * ds * k2.2);
        let k4 = f(y + ds * k3.1, phi + ds * k3.2);
        z += ds / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        y += ds / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        phi += ds / 6.0 * (k1.2 + 2.0 * k2.2 + 2.0 * k3.2 + k4.2);
        under += ds / 6.0 * (k1.3 + 2.0 * k2.3 + 2.0 * k3.3 + k4.3);
        if z <= 0.0 {
            let w = zp / (zp - z);
            y = yp + (y - yp) * w;
            under = up + (under - up) * w;
            phi = pp + (phi - pp) * w;
            z = 0.0;
        }
        if z <= 0.0 || phi.cos() >= 0.0 {
            break;
        }
    }
    // the lumen's floor under the surface's span, in closed form
    let floor = -0.5 * (zc * (r * r - zc * zc).max(0.0).sqrt() + r * r * (zc / r).asin());
    let area = under - floor;
    (phi - std::f64::consts::PI, 2.0 * area, y)
}

/// The root of `f` in [lo, hi] by bisection on the sign of f (f(lo) and f(hi) of
/// opposite signs).
fn bisect(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    bisect_n(f, lo, hi, 48)
}

/// [`bisect`] with `n` halvings.
fn bisect_n(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, n: usize) -> f64 {
    let below = f(lo) < 0.0;
    for _ in 0..n {
        let m = 0.5 * (lo + hi);
        if (f(m) < 0.0) == below {
            lo = m;
        } else {
            hi = m;
        }
    }
    0.5 * (lo + hi)
}

/// The equilibrium surface in a circular lumen of radius `r` \[m\] filled to the flat
/// level `level` \[m\] from the axis (below it: -r < level < 0), capillary length `lc`
/// \[m\], contact angle `theta` \[degrees\] through the liquid (module documentation;
/// good from 70 to 110 degrees on the tube's lumen at its level: there the contact
/// height's bracket, 1.5 l_c about y0, and y0's, l_c / 2 about the level, hold one root;
/// at 120 degrees they do not). Good for surfaces up to ~30 l_c wide: beyond, round-off in
/// the contact height grows like exp(z / l_c) along the shot.
pub fn meniscus_equilibrium(r: f64, level: f64, lc: f64, theta: f64) -> MeniscusEquilibrium {
    let th = theta.to_radians();
    let a = (-level / r).acos();
    let flat_area = r * r * (a - a.sin() * a.cos());
    let ds = r.min(lc) * 1e-2;
    // the contact height that arrives level in the middle: the wall's meniscus is at
    // most 2 l_c sin(45 degrees) deep (or high)
    let contact = |y0: f64| {
        let (lo, hi) = (
            (y0 - 1.5 * lc).max(-0.999 * r),
            (y0 + 1.5 * lc).min(0.999 * r),
        );
        bisect(|yc| shoot(r, lc, th, y0, yc, ds).0, lo, hi)
    };
    let span = 0.5 * lc.min(0.5 * r);
    let y0 = bisect(
        |y0| shoot(r, lc, th, y0, contact(y0), ds).1 - flat_area,
        level - span,
        (level + span).min(0.0),
    );
    let yc = contact(y0);
    let centre = shoot(r, lc, th, y0, yc, ds).2;
    MeniscusEquilibrium {
        centre,
        contact: yc,
    }
}

/// The result of [`tube_meniscus`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TubeMeniscus {
    /// Cell size \[m\].
    pub cell: f64,
    /// The angle of the first part of the run \[degrees\] (None: from the flat start).
    pub start_angle: Option<f64>,
    /// The middle column's level rise from the flat start \[m\].
    pub rise: f64,
    /// The equilibrium's rise ([`meniscus_equilibrium`]) \[m\].
    pub exact_rise: f64,
    /// The contact angle \[degrees\] whose equilibrium rises as the run did: the
    /// angle the wall acts with (NaN outside 70-110 degrees).
    pub apparent_angle: f64,
    /// The largest face speed at the end \[m/s\] (the equilibrium is at rest).
    pub u_max: f64,
    /// The level's change over the last tenth of the run \[m\] (settled: near zero).
    pub last_change: f64,
    /// Relative change of the liquid volume.
    pub volume_drift: f64,
    /// Time steps taken (in the measured part).
    pub steps: usize,
}

/// The lumen's radius \[m\], the start's depth below its axis \[m\], sigma \[N/m\] and
/// g \[m/s^2\] of [`tube_meniscus`].
const TUBE: (f64, f64, f64, f64) = (12e-3, 5.5e-3, 0.07275, 9.81);

/// The liquid and the gas of [`tube_meniscus`] (the coupled CFD's).
const FLUIDS: (Fluid, Fluid) = (
    Fluid {
        rho: 1060.0,
        mu: 0.3,
    },
    Fluid {
        rho: 1.25,
        mu: 1.8e-5,
    },
);

/// How many cells [`TubeSection`]'s grid holds round the lumen.
enum Rows {
    /// Two or more of solid below and above, both counts rounded up to multiples of 4.
    Padded,
    /// This many rows of solid below, two above.
    Below(usize),
    /// One cell of solid round the lumen, no rounding (`coupling::Layout`'s section).
    Coupled,
}

/// [`tube_meniscus`]'s solver at its flat start, with what measures its level.
pub struct TubeSection {
    /// The solver: the half section, the tube an embedded body (body 0).
    pub solver: Solver,
    /// The lumen's axis height on the grid \[m\].
    pub axis_y: f64,
    /// The lumen's floor averaged over the middle column \[m\].
    floor: f64,
    /// The middle column's level at the flat start \[m\].
    pub level_at_start: f64,
}

impl TubeSection {
    /// The set-up on cells of `cell` \[m\] (module documentation): the lumen with two
    /// or more cells of solid below and above it, the rows a multiple of 4.
    pub fn new(cell: f64) -> Result<Self, FlowError> {
        Self::build(cell, Rows::Padded, TUBE.1)
    }

    /// [`TubeSection::new`] with `below` rows of solid under the lumen and two above
    /// it: how much of the tube's solid the grid holds must not change the flow.
    pub fn with_solid_below(cell: f64, below: usize) -> Result<Self, FlowError> {
        Self::build(cell, Rows::Below(below), TUBE.1)
    }

    /// The coupled CFD's cross-section: the grid `coupling::Layout` builds across the
    /// tube (one cell of solid round the lumen, no rounding of the counts), the pool's
    /// surface `depth` \[m\] below the axis.
    pub fn coupled(cell: f64, depth: f64) -> Result<Self, FlowError> {
        if depth.is_nan() || depth.abs() >= TUBE.0 {
            return Err(FlowError::Invalid {
                what: "tube section's surface depth below the axis [m]",
                value: depth,
                allowed: "inside the lumen, |depth| < 0.012",
            });
        }
        Self::build(cell, Rows::Coupled, depth)
    }

    fn build(cell: f64, rows: Rows, depth: f64) -> Result<Self, FlowError> {
        if !(cell > 0.0 && cell <= 2e-3) {
            return Err(FlowError::Invalid {
                what: "tube meniscus cell size [m]",
                value: cell,
                allowed: "in (0, 2e-3]",
            });
        }
        let (r, _, sigma, g0) = TUBE;
        let (liquid, air) = FLUIDS;
        let h = cell;
        let across = (r / h).ceil() as usize + 1;
        let inner = (2.0 * r / h).ceil() as usize;
        let (nx, ny, cy) = match rows {
            Rows::Padded => {
                let ny = (inner + 2).next_multiple_of(4);
                (across.next_multiple_of(4), ny, 0.5 * ny as f64 * h)
            }
            Rows::Below(b) => (
                across.next_multiple_of(4),
                inner + b + 2,
                (b as f64 + 0.5 * inner as f64) * h,
            ),
            Rows::Coupled => (across, inner + 2, 0.5 * (inner + 2) as f64 * h),
        };
        let grid = Grid::new_2d(nx, ny, h);
        let level = cy - depth;
        let wall = Bc::Wall { velocity: [0.0; 3] };
        let bc = [Bc::Symmetry, wall, wall, wall, Bc::Periodic, Bc::Periodic];
        let mut s = Solver::new(grid, bc, liquid);
        s.set_two_phase(vec![0.0; grid.cells()], liquid, air);
        s.fill_below(level);
        s.set_surface_tension(sigma);
        s.body = [0.0, -g0, 0.0];
        s.control.implicit_viscosity = true;
        s.set_embedded(
            vec![Body {
                shape: Shape::Tube {
                    centre: [0.0, cy, 0.0],
                    axis: 2,
                    radius: r,
                },
                velocity: [0.0; 3],
            }],
            5,
        );
        s.fill_below(level);
        let floor = (0..64)
            .map(|q| {
                let x = (q as f64 + 0.5) / 64.0 * h;
                cy - (r * r - x * x).sqrt()
            })
            .sum::<f64>()
            / 64.0;
        let mut sec = Self {
            solver: s,
            axis_y: cy,
            floor,
            level_at_start: 0.0,
        };
        sec.level_at_start = sec.centre_level();
        Ok(sec)
    }

    /// The middle column's level \[m\]: the lumen's floor averaged over the column, plus
    /// the column's liquid area over its width.
    pub fn centre_level(&self) -> f64 {
        self.floor + self.solver.column_liquid(0, 0)
    }
}

/// Steps `s` at its stable step up to the time `t_end` \[s\]; returns the steps taken.
fn run_to(s: &mut Solver, t_end: f64) -> Result<usize, FlowError> {
    let mut steps = 0;
    while s.t < t_end * (1.0 - 1e-12) {
        let dt = s.stable_dt().min(t_end - s.t);
        s.step(dt)?;
        steps += 1;
    }
    Ok(steps)
}

/// The capsule's tube in cross-section without the capsule (module documentation): a
/// lumen of 12 mm radius filled to 5.5 mm below its axis (the baseline's coverage with
/// the capsule on its 1 mm film) with the coupled CFD's liquid (1060 kg/m^3, 0.3 Pa s)
/// under air (1.25 kg/m^3, 1.8e-5 Pa s), sigma = 0.07275 N/m, g = 9.81 m/s^2, implicit
/// viscosity, the half section (a symmetry plane through the axis) on cells of `cell`
/// \[m\], from the flat surface at rest to `t_end` \[s\]. With `start_angle` \[degrees\]
/// the wall first acts at that angle for `t_end` (a deeper meniscus above 90 degrees),
/// then at 90 degrees for `t_end` more, the run measured over the second part: the
/// equilibrium approached by an advancing contact line instead of a receding one (a
/// contact line next to a no-slip wall is numerically pinned, so the two bracket it).
pub fn tube_meniscus(
    cell: f64,
    t_end: f64,
    start_angle: Option<f64>,
) -> Result<TubeMeniscus, FlowError> {
    let mut sec = TubeSection::new(cell)?;
    let volume = |s: &Solver| s.two_phase.as_ref().map_or(0.0, |t| t.vof.volume());
    let vol0 = volume(&sec.solver);
    let t_end = if let Some(a) = start_angle {
        sec.solver.set_body_contact_angle(0, a)?;
        run_to(&mut sec.solver, t_end)?;
        sec.solver.set_body_contact_angle(0, 90.0)?;
        2.0 * t_end
    } else {
        t_end
    };
    let (r, depth, sigma, g0) = TUBE;
    let (liquid, air) = FLUIDS;
    let l0 = sec.level_at_start;
    // the level a tenth of the measured part before its end (the first step there;
    // settled if unchanged)
    let t_last_tenth = sec.solver.t + 0.9 * (t_end - sec.solver.t);
    let mut steps = 0;
    let mut at_last_tenth = None;
    while sec.solver.t < t_end * (1.0 - 1e-12) {
        if at_last_tenth.is_none() && sec.solver.t >= t_last_tenth {
            at_last_tenth = Some(sec.centre_level());
        }
        let dt = sec.solver.stable_dt().min(t_end - sec.solver.t);
        sec.solver.step(dt)?;
        steps += 1;
    }
    let l1 = sec.centre_level();
    let s = &sec.solver;
    let lc = (sigma / ((liquid.rho - air.rho) * g0)).sqrt();
    let eq = meniscus_equilibrium(r, -depth, lc, 90.0);
    let rise = l1 - l0;
    let rise_at = |theta: f64| meniscus_equilibrium(r, -depth, lc, theta).centre + depth;
    let apparent_angle = if (rise_at(70.0) - rise) * (rise_at(110.0) - rise) < 0.0 {
        bisect_n(|t| rise_at(t) - rise, 70.0, 110.0, 16)
    } else {
        f64::NAN
    };
    Ok(TubeMeniscus {
        cell,
        start_angle,
        rise,
        exact_rise: eq.centre + depth,
        apparent_angle,
        u_max: s.max_face_speed(),
        last_change: l1 - at_last_tenth.unwrap_or(l0),
        volume_drift: volume(s) / vol0 - 1.0,
        steps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Session 21's finding: at 1.5 mm the meniscus rose 0.042 mm in 0.1 s with two
    /// rows of solid under the lumen and 0.327 mm (with 1.1 cm/s of air at the contact
    /// line) with three or more, because a height column from the contact line walked
    /// seven cells down the tube's solid, past the wetting band, and summed the
    /// fractions the far solid started with. How much solid the grid holds must not
    /// change the flow.
    #[test]
    fn the_meniscus_does_not_depend_on_the_solid_below_the_lumen() {
        let rise = |below: usize| {
            let mut sec = TubeSection::with_solid_below(1.5e-3, below).unwrap();
            let l0 = sec.centre_level();
            while sec.solver.t < 0.05 - 1e-12 {
                let dt = sec.solver.stable_dt().min(0.05 - sec.solver.t);
                sec.solver.step(dt).unwrap();
            }
            let umax = sec.solver.vel.values().fold(0.0f64, |m, v| m.max(v.abs()));
            (sec.centre_level() - l0, umax)
        };
        let (r2, u2) = rise(2);
        for below in [3, 5] {
            let (r, u) = rise(below);
            assert!(
                (r - r2).abs() <= 1e-6 * r2.abs() && (u - u2).abs() <= 1e-6 * u2,
                "{below} rows: rise {r:e} m, max |u| {u:e} m/s; 2 rows: {r2:e}, {u2:e}"
            );
        }
    }

    #[test]
    fn the_wetting_tube_gives_the_same_bits_on_one_and_two_threads() {
        // Cut cells, contact lines, small-cell merges and the loads: the parallel
        // blocks (wetting refresh, properties, multigrid set-up, implicit viscosity,
        // probes) must not depend on the thread count. At 0.25 mm the grid's blocks
        // split into several tasks.
        let run = |threads: usize| {
            crate::solve::par::on_threads(threads, || {
                let mut sec = TubeSection::new(0.25e-3).unwrap();
                let s = &mut sec.solver;
                let merges = s.embedded.as_ref().unwrap().wetting.merge.len();
                for _ in 0..4 {
                    let dt = s.stable_dt();
                    s.step(dt).unwrap();
                }
                let (forces, pressures) = s.body_loads([0.0; 3]);
                assert_eq!(pressures, s.surface_pressures());
                assert_eq!(forces, s.body_forces([0.0; 3]));
                fn bits(v: impl Iterator<Item = f64>) -> Vec<u64> {
                    v.map(f64::to_bits).collect()
                }
                let tp = s.two_phase.as_ref().unwrap();
                let out = (
                    merges,
                    bits(tp.vof.c.iter().copied()),
                    bits(s.vel.values()),
                    bits(s.p.iter().copied()),
                    bits(pressures.into_iter()),
                    bits(forces.iter().flat_map(|f| f.total())),
                );
                out
            })
        };
        let (a, b) = (run(1), run(2));
        assert!(
            a.0 > 0,
            "no small cut cells merge: the test misses that path"
        );
        assert!(a == b, "the runs on one and two threads differ");
    }

    #[test]
    fn filling_a_region_below_a_level_matches_the_flat_fill() {
        // Solver::fill_region samples each open part; below a level it must give the
        // open parts' exact profile fractions of fill_below to its sampling (1/32 of a
        // cell per axis), and the same liquid volume.
        let mut sec = TubeSection::new(1e-3).unwrap();
        let level = sec.axis_y - 5.5e-3;
        let flat = sec.solver.two_phase.as_ref().unwrap().vof.clone();
        sec.solver.fill_region(32, |x| x[1] < level);
        let got = &sec.solver.two_phase.as_ref().unwrap().vof;
        let worst = got
            .c
            .iter()
            .zip(&flat.c)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 0.04, "largest fraction difference {worst}");
        let dv = (got.volume() / flat.volume() - 1.0).abs();
        assert!(dv < 2e-3, "volume differs by {dv}");
    }

    #[test]
    fn the_equilibrium_meets_the_wall_at_90_degrees_and_keeps_the_area() {
        // A lumen filled to its axis: the wall is vertical there, the flat surface is
        // the equilibrium, no rise.
        let e = meniscus_equilibrium(12e-3, -1e-9, 2.6e-3, 90.0);
        assert!(
            (e.centre + 1e-9).abs() < 1e-7 && (e.contact + 1e-9).abs() < 1e-7,
            "{e:?}"
        );
        // A wide lumen (radius 20 l_c) below its axis. Far from the wall the surface
        // is flat; the wall leans by psi from the vertical at the contact line, so the
        // surface leaves it sloping by psi, and a 2-D meniscus's first integral gives its
        // depth, 2 l_c sin(psi / 2), and the area between it and the far level, l_c^2
        // sin(psi) (the vertical force balance). The liquid it moves is that area plus
        // the wedge between the leaning wall and the far level above the contact line,
        // dip^2 tan(psi) / 2, per side, spread over the surface's width (to first order
        // in the rise).
        let (r, lc, level) = (0.052, 2.6e-3, -0.02);
        let e = meniscus_equilibrium(r, level, lc, 90.0);
        let psi = (-e.contact / r).asin();
        let dip = 2.0 * lc * (0.5 * psi).sin();
        assert!(((e.centre - e.contact) / dip - 1.0).abs() < 0.01, "{e:?}");
        let moved = lc * lc * psi.sin() + 0.5 * dip * dip * psi.tan();
        let rise = 2.0 * moved / (2.0 * (r * r - level * level).sqrt());
        assert!(
            ((e.centre - level) / rise - 1.0).abs() < 0.02,
            "{e:?} against {rise}"
        );
        // A wide lumen filled to its axis at 120 degrees: the meniscus is 2 l_c
        // sin(psi / 2) deep with psi its slope at the wall, theta - 90 degrees plus the
        // wall's lean where the contact line has come to rest.
        let e = meniscus_equilibrium(0.052, -1e-9, lc, 120.0);
        let psi = 30f64.to_radians() + (-e.contact / 0.052).asin();
        let dip = 2.0 * lc * (0.5 * psi).sin();
        assert!(
            ((e.centre - e.contact) / dip - 1.0).abs() < 0.01,
            "{e:?} against {dip}"
        );
    }

    #[test]
    fn the_tubes_meniscus_forms_and_conserves_the_liquid() {
        // 1 mm cells, 0.3 s: the level rises towards the equilibrium's (0.3555 mm from
        // an independent shot from the middle, midpoint areas, Python, ds = 2 um)
        let m = tube_meniscus(1e-3, 0.3, None).unwrap();
        assert!(m.volume_drift.abs() < 1e-12, "{m:?}");
        assert!((m.exact_rise / 3.555e-4 - 1.0).abs() < 5e-3, "{m:?}");
        assert!(
            m.rise > 0.5 * m.exact_rise && m.rise < 1.05 * m.exact_rise,
            "{m:?}"
        );
    }
}
