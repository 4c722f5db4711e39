//! Validation cases with embedded bodies: a rod moving axially in a closed tube
//! (closed form), the buoyancy of a body at rest in a still two-phase tank, and the
//! added mass of a sphere from the pressure response to an acceleration.

use crate::bodies::shapes::Shape;
use crate::bodies::Body;
use crate::grid::bc::Bc;
use crate::grid::Grid;
use crate::ns::coupling::LinearRun;
use crate::ns::{FlowError, Fluid, Solver};
use std::f64::consts::PI;

/// Result of the rod-in-tube case.
#[derive(Debug, Clone, Copy)]
pub struct RodInTube {
    /// Radius ratio k = a / b.
    pub k: f64,
    /// Cells across the tube diameter.
    pub cells_across: f64,
    /// Computed force per length on the rod (moving at U = 1, mu = 1), including the
    /// end force of the back-flow pressure gradient.
    pub force: f64,
    /// Closed form 2 pi (1 + k^2) mu U / D, D = (1 + k^2) ln k + 1 - k^2.
    pub exact: f64,
    /// Computed axial pressure gradient over the closed form -4 mu U / (b^2 D).
    pub gradient_ratio: f64,
}

impl RodInTube {
    /// Relative error of the force.
    pub fn rel_error(&self) -> f64 {
        self.force / self.exact - 1.0
    }
}

/// A rod of radius a = k b moving at U = 1 along the axis of a tube of radius b = 0.45
/// (mu = 1), in 3-D: n x n cells across \[0, 1\]^2, 4 periodic cells along the axis (the
/// flow does not vary along it). The tube is closed far away, so the back-flow carries
/// the rod's volume flux: fluid flux = -pi a^2 U. By linearity of Stokes flow two
/// steady runs give it: (A) the rod moving, no pressure gradient, and (B) the rod at
/// rest under a unit axial body force (a mean pressure gradient of -1); the gradient
/// that makes the flux right combines them, and the force per length is the rod's
/// shear plus the end force of that gradient on the rod's section (as in the closed
/// form, end effects otherwise neglected).
pub fn rod_in_tube(k: f64, n: usize) -> Result<RodInTube, FlowError> {
    rod_in_tube_with(k, n, false)
}

/// As [`rod_in_tube`]; with `two_phase`, through the two-phase step (the tube full
/// of liquid, the gas of the same properties never present): checks the no-slip
/// walls of the two-phase stress operator.
pub fn rod_in_tube_with(k: f64, n: usize, two_phase: bool) -> Result<RodInTube, FlowError> {
    let b = 0.45;
    let a = k * b;
    let h = 1.0 / n as f64;
    let grid = Grid::new_3d(n, n, 4, h);
    let centre = [0.5, 0.5, 0.0];
    let (moving, unit) = rod_runs(grid, centre, centre, a, b, two_phase)?;
    // zero net flux: the rod (U = 1) displaces pi a^2 per unit time, which the
    // superposed unit axial forcing must carry back
    let (f, force) =
        crate::ns::coupling::zero_net_flux(moving, unit, -PI * a * a, 1.0, PI * a * a)?;
    let d = (1.0 + k * k) * k.ln() + 1.0 - k * k;
    let exact = 2.0 * PI * (1.0 + k * k) / d;
    let g_exact = -4.0 / (b * b * d);
    Ok(RodInTube {
        k,
        cells_across: 2.0 * b / h,
        force,
        exact,
        gradient_ratio: -f / g_exact,
    })
}

/// The two steady Stokes runs of a rod (radius a, axis through `rod_centre`) inside a
/// tube (radius b, axis through `tube_centre`), both along z, on `grid` (periodic
/// along z, walls elsewhere; mu = rho = 1): (A) the rod moving at U = 1 with no
/// pressure gradient and (B) the rod at rest under a unit axial body force (a mean
/// pressure gradient of -1). Each gives the axial flux and the rod's force per length.
pub(crate) fn rod_runs(
    grid: Grid,
    rod_centre: [f64; 3],
    tube_centre: [f64; 3],
    a: f64,
    b: f64,
    two_phase: bool,
) -> Result<(LinearRun, LinearRun), FlowError> {
    let wall = Bc::Wall { velocity: [0.0; 3] };
    let bc = [wall, wall, wall, wall, Bc::Periodic, Bc::Periodic];
    let run = |u_rod: f64, force: f64| -> Result<LinearRun, FlowError> {
        let fluid = Fluid { rho: 1.0, mu: 1.0 };
        let mut s = Solver::new(grid, bc, fluid);
        s.control.implicit_viscosity = true;
        s.advection = crate::ns::Advection::None;
        if two_phase {
            s.set_two_phase(vec![1.0; grid.cells()], fluid, fluid);
        }
        s.set_embedded(
            vec![
                Body {
                    shape: Shape::Cylinder {
                        centre: rod_centre,
                        axis: 2,
                        radius: a,
                    },
                    velocity: [0.0, 0.0, u_rod],
                },
                Body {
                    shape: Shape::Tube {
                        centre: tube_centre,
                        axis: 2,
                        radius: b,
                    },
                    velocity: [0.0; 3],
                },
            ],
            5,
        );
        s.body = [0.0, 0.0, force];
        // Stokes flow to steady state: backward Euler with dt = 2 / lambda_1 of the
        // gap (lambda_1 ~ (pi / gap)^2 nu) damps the slowest mode by ~0.6 per step and
        // keeps the implicit solves well conditioned; stop when the flux settles.
        let dt = 2.0 * (b - a).powi(2) / (PI * PI);
        let flux = |s: &Solver| s.flux_through(crate::grid::Axis::Z, 0);
        let mut q = 0.0;
        for _ in 0..400 {
            s.step(dt)?;
            let q1 = flux(&s)?;
            let done = (q1 - q).abs() <= 1e-11 * q1.abs().max(1e-300);
            q = q1;
            if done {
                break;
            }
        }
        let fz = s.body_forces(rod_centre)[0].total()[2] / (grid.nz as f64 * grid.h);
        Ok(LinearRun { flux: q, force: fz })
    };
    Ok((run(1.0, 0.0)?, run(0.0, 1.0)?))
}

/// Result of the sphere-in-a-tube case.
#[derive(Debug, Clone, Copy)]
pub struct SphereInTube {
    /// Diameter ratio lambda = 2a / (tube diameter).
    pub lambda: f64,
    /// Cells per sphere radius.
    pub cells_per_radius: f64,
    /// Computed drag over 6 pi mu a U (surface integral of pressure and traction).
    pub k: f64,
    /// The same from the momentum balance of a box around the sphere
    /// ([`Solver::control_volume_force`]; NaN where the box does not fit in the tube).
    pub k_box: f64,
    /// Haberman & Sayre (1958): (1 - 0.75857 l^5) / (1 - 2.1050 l + 2.0865 l^3
    /// - 1.7068 l^5 + 0.72603 l^6).
    pub k_exact: f64,
    /// Estimated relative change of the drag still to come (steadiness).
    pub remaining: f64,
}

impl SphereInTube {
    /// Relative error of the wall-correction factor.
    pub fn rel_error(&self) -> f64 {
        self.k / self.k_exact - 1.0
    }
}

/// Haberman & Sayre's wall-correction factor K(lambda) for a sphere moving along the
/// axis of a tube of fluid at rest far away, lambda = sphere over tube diameter.
pub fn haberman_sayre(l: f64) -> f64 {
    (1.0 - 0.75857 * l.powi(5))
        / (1.0 - 2.1050 * l + 2.0865 * l.powi(3) - 1.7068 * l.powi(5) + 0.72603 * l.powi(6))
}

/// A sphere of radius a = lambda R moving at U = 1 along the axis of a tube of radius
/// R = 0.45 (mu = 1, Stokes flow), in the lab frame: the quarter x, y >= 0 with two
/// symmetry planes, `n` cells across [0, 0.5], the tube closed by walls at z = +-1.5
/// (3.3 R from the sphere: the disturbance decays as exp(-4.47 z / R) in a tube, so
/// the fluid there is at rest and carries no net flux, as far away in an infinite
/// tube). Stepped to steady state by backward Euler; the drag from the surface
/// integral of pressure and viscous traction, and from the momentum balance of a box
/// around the sphere (second order: the fields are smooth away from the walls).
pub fn sphere_in_tube(lambda: f64, n: usize) -> Result<SphereInTube, FlowError> {
    let r_tube = 0.45;
    let a = lambda * r_tube;
    let h = 0.5 / n as f64;
    let nz = 6 * n;
    let mut grid = Grid::new_3d(n, n, nz, h);
    grid.origin = [0.0, 0.0, -1.5];
    let wall = Bc::Wall { velocity: [0.0; 3] };
    let bc = [Bc::Symmetry, wall, Bc::Symmetry, wall, wall, wall];
    let mut s = Solver::new(grid, bc, Fluid { rho: 1.0, mu: 1.0 });
    s.control.implicit_viscosity = true;
    s.advection = crate::ns::Advection::None;
    let centre = [0.0; 3];
    s.set_embedded(
        vec![
            Body {
                shape: Shape::Sphere { centre, radius: a },
                velocity: [0.0, 0.0, 1.0],
            },
            Body {
                shape: Shape::Tube {
                    centre,
                    axis: 2,
                    radius: r_tube,
                },
                velocity: [0.0; 3],
            },
        ],
        5,
    );
    // The box [0, b]^2 x [-z, z] around the quarter sphere, its sides at least 1.5
    // cells from the sphere and from the tube wall where the tube leaves room.
    let bx = ((a + 1.5 * h) / h).ceil() * h;
    let box_fits = bx * std::f64::consts::SQRT_2 <= r_tube - 1.5 * h;
    // drag from the surface integral and from the box, each of the quarter times 4
    let drags = |s: &Solver| -> [f64; 2] {
        let surface = -4.0 * s.body_forces(centre)[0].total()[2];
        let boxed = if box_fits {
            -4.0 * s.control_volume_force([0.0, 0.0, -bx], [bx, bx, bx])[2]
        } else {
            surface
        };
        [surface, boxed]
    };
    // Backward Euler with a step of the gap's diffusion time. The projection scheme
    // then converges to the steady Stokes flow as a fixed-point iteration, geometric
    // at a few per cent per step whatever the step: the run stops when the change
    // still to come of both drags, |change| r / (1 - r) with r the mean ratio of
    // successive changes over the last 10 steps, is below 1e-5 of the drag (the
    // solves' tolerances leave noise near 1e-8 that a tighter stop cannot beat).
    let dt = 2.0 * (r_tube - a).powi(2) / (PI * PI);
    let mut f = [0.0; 2];
    let mut changes: Vec<[f64; 2]> = Vec::new();
    let mut remaining = f64::INFINITY;
    for _ in 0..3000 {
        s.step(dt)?;
        let f1 = drags(&s);
        changes.push([(f1[0] - f[0]).abs(), (f1[1] - f[1]).abs()]);
        f = f1;
        let m = changes.len();
        if m > 20 {
            let left = |q: usize| {
                let r = (changes[m - 1][q] / changes[m - 11][q]).powf(0.1);
                if r < 1.0 {
                    changes[m - 1][q] * r / (1.0 - r) / f[q].abs()
                } else {
                    f64::INFINITY
                }
            };
            remaining = left(0).max(left(1));
            if remaining < 1e-5 {
                break;
            }
        }
    }
    let k_box = if box_fits {
        f[1] / (6.0 * PI * a)
    } else {
        f64::NAN
    };
    Ok(SphereInTube {
        lambda,
        cells_per_radius: a / h,
        k: f[0] / (6.0 * PI * a),
        k_box,
        k_exact: haberman_sayre(lambda),
        remaining,
    })
}

/// Result of the still-tank buoyancy case.
#[derive(Debug, Clone, Copy)]
pub struct Buoyancy {
    /// 2 or 3.
    pub dims: usize,
    /// Cells per unit length.
    pub n: usize,
    /// Computed vertical pressure force on the body.
    pub force: f64,
    /// Weight of the displaced liquid and gas, rho_l g V_l + rho_g g V_g.
    pub exact: f64,
    /// Largest |u| after the run.
    pub u_max: f64,
    /// Relative change of the liquid volume.
    pub volume_drift: f64,
}

/// The still tanks' water \[kg/m^3, Pa s\].
pub(crate) const TANK_WATER: Fluid = Fluid {
    rho: 1000.0,
    mu: 1e-3,
};
/// The still tanks' air.
pub(crate) const TANK_AIR: Fluid = Fluid {
    rho: 1.2,
    mu: 1.8e-5,
};
/// The still tanks' gravity \[m/s^2\].
pub(crate) const TANK_GRAVITY: f64 = 9.81;

/// A closed tank on `grid` (walls all round; periodic along z in 2-D), water under air
/// up to the height `level` \[m\], gravity down the y axis, the pressure solved to
/// 1e-13: [`buoyancy_tank`]'s tank before its body is added.
pub(crate) fn still_tank(grid: Grid, level: f64) -> Solver {
    let wall = Bc::Wall { velocity: [0.0; 3] };
    let bc = if grid.is_2d() {
        [wall, wall, wall, wall, Bc::Periodic, Bc::Periodic]
    } else {
        [wall; 6]
    };
    let mut s = Solver::new(grid, bc, TANK_WATER);
    s.set_two_phase(vec![0.0; grid.cells()], TANK_WATER, TANK_AIR);
    s.fill_below(level);
    s.body = [0.0, -TANK_GRAVITY, 0.0];
    s.control.poisson_tol = 1e-13;
    s
}

/// A disc (2-D) or ball (3-D) of radius 0.15 at rest in a closed unit box of water
/// (rho 1000, mu 1e-3) under air (1.2, 1.8e-5), g = 9.81, the free surface flat at
/// y = 0.6; the body's centre at height `y_body` (0.35: fully submerged; 0.6: half).
/// 20 two-phase steps of 1 ms from rest; the pressure force must equal the weight of
/// the displaced fluid and the fluid must stay at rest. The liquid fills the cells
/// below the surface, the cut cells' open parts from their geometry
/// ([`Solver::fill_below`]; their solid parts carry the contact line's ghost liquid).
pub fn buoyancy_tank(dims: usize, n: usize, y_body: f64) -> Result<Buoyancy, FlowError> {
    buoyancy_tank_with_tension(dims, n, y_body, 0.0)
}

/// [`buoyancy_tank`] with surface tension `sigma` \[N/m\] (0: none) and the bodies'
/// default 90 degree contact angle, with which a flat surface through a half-floating
/// body's centre is in equilibrium.
pub fn buoyancy_tank_with_tension(
    dims: usize,
    n: usize,
    y_body: f64,
    sigma: f64,
) -> Result<Buoyancy, FlowError> {
    let h = 1.0 / n as f64;
    let grid = if dims == 2 {
        Grid::new_2d(n, n, h)
    } else {
        Grid::new_3d(n, n, n, h)
    };
    let (water, air, g0) = (TANK_WATER, TANK_AIR, TANK_GRAVITY);
    let level = 0.6;
    let r = 0.15;
    let mut s = still_tank(grid, level);
    if sigma > 0.0 {
        s.set_surface_tension(sigma);
    }
    let centre = [0.5, y_body, if dims == 2 { 0.0 } else { 0.5 }];
    s.set_embedded(
        vec![Body {
            shape: Shape::Sphere { centre, radius: r },
            velocity: [0.0; 3],
        }],
        5,
    );
    s.fill_below(level);
    let vol0 = s.two_phase.as_ref().map_or(0.0, |t| t.vof.volume());
    for _ in 0..20 {
        s.step(1e-3)?;
    }
    let u_max = s
        .vel
        .x
        .iter()
        .chain(&s.vel.y)
        .chain(&s.vel.z)
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let force = s.body_forces(centre)[0].pressure[1];
    // submerged part of the body below the surface (cap of a disc / ball)
    let depth = (level - (y_body - r)).clamp(0.0, 2.0 * r); // height of the part below
    let (v_total, v_below) = if dims == 2 {
        let seg = |hh: f64| {
            // area of the circular segment of height hh
            r * r * ((r - hh) / r).acos() - (r - hh) * (2.0 * r * hh - hh * hh).sqrt()
        };
        (PI * r * r, seg(depth))
    } else {
        (
            4.0 / 3.0 * PI * r.powi(3),
            PI * depth * depth * (3.0 * r - depth) / 3.0,
        )
    };
    let exact = g0 * (water.rho * v_below + air.rho * (v_total - v_below));
    let vol1 = s.two_phase.as_ref().map_or(0.0, |t| t.vof.volume());
    Ok(Buoyancy {
        dims,
        n,
        force,
        exact,
        u_max,
        volume_drift: (vol1 - vol0) / vol0,
    })
}

/// Result of the added-mass case.
#[derive(Debug, Clone, Copy)]
pub struct AddedMass {
    /// Cells per sphere radius.
    pub cells_per_radius: f64,
    /// Box side over sphere radius.
    pub box_over_radius: f64,
    /// Computed added mass over the displaced mass.
    pub coefficient: f64,
}

/// Potential-flow added mass of a sphere of radius R = `box_over_radius`^-1 in the
/// closed unit box of ideal fluid (rho = 1): the sphere starts impulsively with
/// velocity U = 1 over one step dt, the projection gives the pressure of that
/// acceleration, and the pressure force is -(m_a) U / dt. Reference: m_a = 0.5 rho V
/// in unbounded fluid; the walls raise it by O((R/L)^3).
pub fn added_mass(n: usize, box_over_radius: f64) -> Result<AddedMass, FlowError> {
    let h = 1.0 / n as f64;
    let grid = Grid::new_3d(n, n, n, h);
    let r = 1.0 / box_over_radius;
    let wall = Bc::Wall { velocity: [0.0; 3] };
    let mut s = Solver::new(grid, [wall; 6], Fluid { rho: 1.0, mu: 0.0 });
    s.control.poisson_tol = 1e-12;
    let centre = [0.5, 0.5, 0.5];
    s.set_embedded(
        vec![Body {
            shape: Shape::Sphere { centre, radius: r },
            velocity: [1.0, 0.0, 0.0],
        }],
        5,
    );
    let dt = 1e-3;
    let mut v = crate::grid::FaceFields::filled(&grid, 0.0);
    s.apply_normal_bc_to(&mut v);
    s.project(&mut v, dt)?;
    let f = s.body_forces(centre)[0].pressure[0];
    let displaced = 4.0 / 3.0 * PI * r.powi(3);
    Ok(AddedMass {
        cells_per_radius: r / h,
        box_over_radius,
        coefficient: -f * dt / displaced,
    })
}

/// Result of the confined-cylinder benchmark.
#[derive(Debug, Clone)]
pub struct ConfinedCylinder {
    /// Cells across the channel height.
    pub ny: usize,
    /// Cells per cylinder diameter.
    pub cells_per_diameter: f64,
    /// Drag coefficient 2 F_x / (rho U^2 D).
    pub c_d: f64,
    /// Its pressure part (the rest is viscous).
    pub c_d_pressure: f64,
    /// C_D from the momentum balance of the box [0.1, 0.3] x [0.1, 0.31] around the
    /// cylinder ([`Solver::control_volume_force`]).
    pub c_d_box: f64,
    /// Lift coefficient.
    pub c_l: f64,
    /// p(0.15, 0.2) - p(0.25, 0.2).
    pub delta_p: f64,
    /// Recirculation length behind the cylinder.
    pub l_a: f64,
    /// Simulated time and the relative change of C_D over its last unit of time.
    pub t: f64,
    /// Relative change of C_D over the last time unit.
    pub settled: f64,
    /// Steps taken.
    pub steps: usize,
}

/// Schafer & Turek (1996) 2D-1: channel [0, 2.2] x [0, 0.41] (the length rounded to
/// whole cells), cylinder D = 0.1 at (0.2, 0.2), rho = 1, nu = 1e-3, parabolic inflow
/// with U_m = 0.3, outflow at the right, Re = 20; run from rest to steady state
/// (C_D changing by less than 1e-6 over a time unit, or t = `t_max`).
pub fn confined_cylinder(ny: usize, t_max: f64) -> Result<ConfinedCylinder, FlowError> {
    let hh = 0.41;
    let h = hh / ny as f64;
    let nx = ((2.2 / h / 8.0).round() as usize) * 8;
    let grid = Grid::new_2d(nx, ny, h);
    let wall = Bc::Wall { velocity: [0.0; 3] };
    let bc = [
        Bc::ParabolicInflow { u_max: 0.3 },
        Bc::Outflow,
        wall,
        wall,
        Bc::Periodic,
        Bc::Periodic,
    ];
    let mut s = Solver::new(grid, bc, Fluid { rho: 1.0, mu: 1e-3 });
    // The no-slip stencil's wall distance can be a small fraction of h: explicit
    // viscosity would need a step below theta h^2 / nu.
    s.control.implicit_viscosity = true;
    let centre = [0.2, 0.2, 0.0];
    s.set_embedded(
        vec![Body {
            shape: Shape::Sphere {
                centre,
                radius: 0.05,
            },
            velocity: [0.0; 3],
        }],
        5,
    );
    let (u_mean, d) = (0.2, 0.1);
    let coeff = |s: &Solver| {
        let f = s.body_forces(centre)[0].total();
        (
            2.0 * f[0] / (u_mean * u_mean * d),
            2.0 * f[1] / (u_mean * u_mean * d),
        )
    };
    let mut steps = 0;
    let mut last_check = (0.0, f64::NAN);
    let mut settled = f64::INFINITY;
    while s.t < t_max {
        let dt = s.stable_dt();
        s.step(dt)?;
        steps += 1;
        if s.t - last_check.0 >= 1.0 {
            let (cd, _) = coeff(&s);
            settled = ((cd - last_check.1) / cd).abs();
            last_check = (s.t, cd);
            if settled < 1e-6 {
                break;
            }
        }
    }
    let (c_d, c_l) = coeff(&s);
    let f = s.body_forces(centre)[0];
    let c_d_pressure = 2.0 * f.pressure[0] / (u_mean * u_mean * d);
    let fb = s.control_volume_force([0.1, 0.1, 0.0], [0.3, 0.31, 0.0]);
    let c_d_box = 2.0 * fb[0] / (u_mean * u_mean * d);
    let pa = s.pressure_at([0.15, 0.2, 0.0]).unwrap_or(f64::NAN);
    let pb = s.pressure_at([0.25, 0.2, 0.0]).unwrap_or(f64::NAN);
    // recirculation: first sign change of u on y = 0.2 behind the cylinder
    let mut l_a = f64::NAN;
    let mut prev = (0.25, s.velocity_at([0.25 + 1e-9, 0.2, 0.0])[0]);
    let mut x = 0.25;
    while x < 0.6 {
        x += 0.05 * h;
        let u = s.velocity_at([x, 0.2, 0.0])[0];
        if prev.1 < 0.0 && u >= 0.0 {
            let xr = prev.0 + (x - prev.0) * (-prev.1) / (u - prev.1);
            l_a = xr - 0.25;
            break;
        }
        prev = (x, u);
    }
    Ok(ConfinedCylinder {
        ny,
        cells_per_diameter: d / h,
        c_d,
        c_d_pressure,
        c_d_box,
        c_l,
        delta_p: pa - pb,
        l_a,
        t: s.t,
        settled,
        steps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rod_in_tube_force_within_two_percent_of_the_closed_form() {
        // 14 cells across the tube, 3.6 in the gap: +0.8 % (0.2 % at 29 cells)
        let r = rod_in_tube(0.5, 16).unwrap();
        assert!(r.rel_error().abs() < 0.02, "{r:?}");
        assert!((r.gradient_ratio - 1.0).abs() < 0.05, "{r:?}");
        // the same through the two-phase step's stress operator (-5.3 % and a
        // gradient ratio of 0.67 before it had Shortley-Weller walls)
        let t = rod_in_tube_with(0.5, 16, true).unwrap();
        assert!(t.rel_error().abs() < 0.02, "{t:?}");
        assert!((t.gradient_ratio - 1.0).abs() < 0.05, "{t:?}");
    }

    #[test]
    fn sphere_in_tube_against_haberman_and_sayre() {
        // lambda = 0.3, 2.2 cells per radius: box -1.3 % (-0.05 % at 4.3 cells);
        // the surface integral, first order here, is -10 %
        let r = sphere_in_tube(0.3, 8).unwrap();
        assert!((r.k_box / r.k_exact - 1.0).abs() < 0.03, "{r:?}");
        assert!(r.remaining < 1e-4, "{r:?}");
        assert!((haberman_sayre(1e-6) - 1.0).abs() < 1e-5);
    }

    #[test]
    fn still_tank_buoyancy_and_rest() {
        // fully submerged and floating discs at 64 cells: -0.10 %; the flow stays
        // at rest to round-off
        for y in [0.35, 0.6] {
            let r = buoyancy_tank(2, 64, y).unwrap();
            assert!((r.force / r.exact - 1.0).abs() < 5e-3, "{r:?}");
            assert!(r.u_max < 1e-12, "{r:?}");
            assert!(r.volume_drift.abs() < 1e-12, "{r:?}");
        }
    }

    #[test]
    fn cut_cells_keep_one_body_force_potential_along_a_flat_surface() {
        // The potential read at the interface (interface/gravity.rs) also in cut cells.
        // A floating disc of 2.4 cells' radius: with the cut cells' points from the
        // plane of the whole cell's fraction the flow reached 1.9e-3 m/s; from the open
        // part's liquid fraction it stays at rest to round-off.
        let r = buoyancy_tank(2, 16, 0.6).unwrap();
        assert!(r.u_max < 1e-12, "{r:?}");
    }

    #[test]
    fn bodies_piercing_the_surface_by_a_sliver_stay_at_rest() {
        // A cap (0.5) or a bottom (0.7) a cell or two beyond the surface leaves open
        // slivers in cut cells wholly above or below it. Filled with the whole cell's
        // flat fraction, and their liquid exchanged with a neighbour row's fraction,
        // liquid went where it could not stay and the tank moved (largest speed after
        // 20 ms: 2-D 32 cells at 0.5 2.3e-4 m/s, 2-D 16 at 0.7 3.8e-3, 3-D 16 at 0.5
        // 2.0e-3); filled from the open parts' volume profiles (`Solver::fill_below`),
        // with the interface points and the exchange's target from the same profiles,
        // they stay at rest to round-off.
        for (dims, n, y) in [(2, 32, 0.5), (2, 16, 0.7), (3, 16, 0.5)] {
            let r = buoyancy_tank(dims, n, y).unwrap();
            assert!(r.u_max < 1e-12, "{dims}-D {n} at {y}: {r:?}");
            assert!(r.volume_drift.abs() < 1e-12, "{dims}-D {n} at {y}: {r:?}");
        }
    }

    #[test]
    fn the_flat_fill_holds_the_liquid_below_its_level() {
        // a disc of radius 0.15 centred 0.05 below the level 0.6 on 64 cells: the
        // liquid is the box's area below the level less the disc's part below it,
        // r^2 (pi - acos(d / r)) + d sqrt(r^2 - d^2) with d = 0.05 (the segment above
        // the level removed); the whole cells' flat fractions would count the disc's
        // part as liquid wherever it is cut
        let (n, level, r, yc) = (64, 0.6, 0.15, 0.55);
        let grid = Grid::new_2d(n, n, 1.0 / n as f64);
        let mut s = still_tank(grid, level);
        s.set_embedded(
            vec![Body {
                shape: Shape::Sphere {
                    centre: [0.5, yc, 0.0],
                    radius: r,
                },
                velocity: [0.0; 3],
            }],
            5,
        );
        s.fill_below(level);
        let d: f64 = level - yc;
        let below = r * r * (PI - (d / r).acos()) + d * (r * r - d * d).sqrt();
        let exact = level - below;
        let vol = s.two_phase.as_ref().unwrap().vof.volume();
        // (the whole cells' fractions: 3.9e-5; the profiles' sampling: 9e-7)
        assert!((vol / exact - 1.0).abs() < 1e-5, "{vol} against {exact}");
    }

    #[test]
    fn a_floating_ball_in_3d_stays_at_rest() {
        // The small cut cells' exchange (interface/wetting.rs) sampled the whole cells'
        // fractions, whose ghost liquid continues a flat surface into the ball only
        // approximately: liquid moved between cut cells in the first step and the
        // still tank moved (2.2e-6 m/s at 16 cells, 3.4e-5 at 32). Sampling the open
        // parts' fractions, it stays at rest to round-off.
        let r = buoyancy_tank(3, 16, 0.6).unwrap();
        assert!(r.u_max < 1e-12, "{r:?}");
        assert!(r.volume_drift.abs() < 1e-12, "{r:?}");
    }

    #[test]
    fn added_mass_of_a_sphere() {
        // boxes of 8 and 16 radii at 8 cells per radius give the walls' C (R/L)^3
        // (C = 7.8); removed from the box of 8 radii at 16 cells per radius, the
        // unbounded estimate is within 3 % of 0.5 (+2.2 %; +3.4 % at 8 cells)
        let a = added_mass(64, 8.0).unwrap();
        let b = added_mass(128, 16.0).unwrap();
        let fine = added_mass(128, 8.0).unwrap();
        let c = (a.coefficient - b.coefficient) / (1.0 / 512.0 - 1.0 / 4096.0);
        let unbounded = fine.coefficient - c / 512.0;
        assert!(
            (unbounded / 0.5 - 1.0).abs() < 0.03,
            "{a:?} {b:?} {fine:?} -> {unbounded}"
        );
        assert!(c > 0.0, "walls must raise the added mass: C = {c}");
    }
}
