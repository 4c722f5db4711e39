//! Validation cases with published or closed-form references. Each returns numbers;
//! `capsim validate` formats them and the test suite runs small versions.

pub mod bodies;
pub mod dam_break;
pub mod eccentric_rod;
pub mod interfacial;
pub mod rising_bubble;
pub mod sloshing;
pub mod tube_meniscus;

pub use dam_break::{
    dam_break, dam_break_with, interfoam_dam_break, largest_relative_difference, martin_moyce,
    DamBreak,
};
pub use interfacial::{static_drop, StaticDrop};
pub use rising_bubble::{rising_bubble, rising_bubble_solver, RisingBubble};

use crate::grid::bc::Bc;
use crate::grid::Grid;
use crate::ns::{FlowError, Fluid, Solver};
use std::f64::consts::PI;

/// A profile: (coordinate, value) pairs.
pub type Profile = Vec<(f64, f64)>;

/// Ghia, Ghia & Shin (1982), Re = 100: (y, u) on x = 0.5 and (x, v) on y = 0.5.
pub fn ghia_re100() -> (Profile, Profile) {
    let text = include_str!("../../data/ghia_re100.csv");
    let mut u = Vec::new();
    let mut v = Vec::new();
    for line in text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('y'))
    {
        let f: Vec<f64> = line
            .split(',')
            .filter_map(|s| s.trim().parse().ok())
            .collect();
        if f.len() == 4 {
            u.push((f[0], f[1]));
            v.push((f[2], f[3]));
        }
    }
    (u, v)
}

/// Result of the lid-driven cavity.
#[derive(Debug, Clone)]
pub struct Cavity {
    /// Cells per side.
    pub n: usize,
    /// Largest |u - u_Ghia| on the vertical centreline (lid speed 1).
    pub max_dev_u: f64,
    /// Largest |v - v_Ghia| on the horizontal centreline.
    pub max_dev_v: f64,
    /// (y, u_capsim, u_ghia).
    pub u_profile: Vec<(f64, f64, f64)>,
    /// (x, v_capsim, v_ghia).
    pub v_profile: Vec<(f64, f64, f64)>,
    /// Time reached [lid-speed units].
    pub t: f64,
    /// Steps taken.
    pub steps: usize,
    /// max |du/dt| at the end (steadiness).
    pub residual: f64,
}

/// Linear interpolation in a sorted table of (x, y).
pub fn interp(table: &[(f64, f64)], x: f64) -> f64 {
    let i = table.partition_point(|p| p.0 < x).clamp(1, table.len() - 1);
    let (a, b) = (table[i - 1], table[i]);
    a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
}

/// Lid-driven cavity at Re = 100 on an n x n grid (n even), run to steady state
/// (max |du/dt| < `steady` or t = t_max).
pub fn cavity(n: usize, t_max: f64, steady: f64) -> Result<Cavity, FlowError> {
    cavity_with(n, t_max, steady, false)
}

/// As [`cavity`], optionally with implicit viscosity (time step then limited by the
/// advective CFL only).
pub fn cavity_with(n: usize, t_max: f64, steady: f64, implicit: bool) -> Result<Cavity, FlowError> {
    let g = Grid::new_2d(n, n, 1.0 / n as f64);
    let wall = Bc::Wall { velocity: [0.0; 3] };
    let lid = Bc::Wall {
        velocity: [1.0, 0.0, 0.0],
    };
    let mut s = Solver::new(
        g,
        [wall, wall, wall, lid, Bc::Periodic, Bc::Periodic],
        Fluid { rho: 1.0, mu: 0.01 },
    );
    s.control.implicit_viscosity = implicit;
    let mut steps = 0;
    let mut residual = f64::INFINITY;
    while s.t < t_max {
        let dt = s.stable_dt().min(0.5 / n as f64);
        let before = s.vel.clone();
        s.step(dt)?;
        steps += 1;
        if steps % 20 == 0 {
            residual = s
                .vel
                .x
                .iter()
                .zip(&before.x)
                .chain(s.vel.y.iter().zip(&before.y))
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                / dt;
            if residual < steady {
                break;
            }
        }
    }
    // u on x = 0.5: x-faces i = n/2, cell rows j: y = (j + 1/2) h.
    let h = g.h;
    let ucol: Vec<(f64, f64)> = std::iter::once((0.0, 0.0))
        .chain((0..n).map(|j| ((j as f64 + 0.5) * h, s.vel.x[n / 2 + (n + 1) * j])))
        .chain(std::iter::once((1.0, 1.0)))
        .collect();
    let vrow: Vec<(f64, f64)> = std::iter::once((0.0, 0.0))
        .chain((0..n).map(|i| ((i as f64 + 0.5) * h, s.vel.y[i + n * (n / 2)])))
        .chain(std::iter::once((1.0, 0.0)))
        .collect();
    let (gu, gv) = ghia_re100();
    let u_profile: Vec<(f64, f64, f64)> =
        gu.iter().map(|&(y, u)| (y, interp(&ucol, y), u)).collect();
    let v_profile: Vec<(f64, f64, f64)> =
        gv.iter().map(|&(x, v)| (x, interp(&vrow, x), v)).collect();
    let max_dev_u = u_profile
        .iter()
        .fold(0.0f64, |m, p| m.max((p.1 - p.2).abs()));
    let max_dev_v = v_profile
        .iter()
        .fold(0.0f64, |m, p| m.max((p.1 - p.2).abs()));
    Ok(Cavity {
        n,
        max_dev_u,
        max_dev_v,
        u_profile,
        v_profile,
        t: s.t,
        steps,
        residual,
    })
}

/// Decaying Taylor-Green vortex on the periodic unit square, nu = 0.01, to t = 0.25:
/// u = sin(2 pi x) cos(2 pi y) F(t), v = -cos(2 pi x) sin(2 pi y) F(t),
/// F = exp(-8 pi^2 nu t). Returns the max-norm velocity error.
pub fn taylor_green(n: usize) -> Result<f64, FlowError> {
    taylor_green_on(Grid::new_2d(n, n, 1.0 / n as f64), [Bc::Periodic; 6])
}

/// The Taylor-Green vortex of [`taylor_green`] on any grid and boundary conditions
/// that it satisfies: periodic boxes of period 1, symmetry or free-slip planes at
/// x = 0, 1/2 (where u = 0 and dv/dx = 0), any number of cells in z (the flow does not
/// depend on z). The time step follows the grid spacing; returns the max-norm error.
pub fn taylor_green_on(g: Grid, bc: [Bc; 6]) -> Result<f64, FlowError> {
    taylor_green_with(g, bc, false)
}

/// The Taylor-Green vortex, optionally through the two-phase step (both phases the
/// same fluid, the whole box liquid): checks its transport and stress operators.
pub fn taylor_green_with(g: Grid, bc: [Bc; 6], two_phase: bool) -> Result<f64, FlowError> {
    let nu = 0.01;
    let fluid = Fluid { rho: 1.0, mu: nu };
    let mut s = Solver::new(g, bc, fluid);
    if two_phase {
        s.set_two_phase(vec![1.0; g.cells()], fluid, fluid);
    }
    let h = g.h;
    let uex = |x: f64, y: f64, f: f64| (2.0 * PI * x).sin() * (2.0 * PI * y).cos() * f;
    let vex = |x: f64, y: f64, f: f64| -(2.0 * PI * x).cos() * (2.0 * PI * y).sin() * f;
    let (nx, ny, nz) = (g.nx, g.ny, g.nz);
    let set = |s: &mut Solver, f: f64| {
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..=nx {
                    s.vel.x[g.fx(i, j, k)] = uex(i as f64 * h, (j as f64 + 0.5) * h, f);
                }
            }
            for j in 0..=ny {
                for i in 0..nx {
                    s.vel.y[g.fy(i, j, k)] = vex((i as f64 + 0.5) * h, j as f64 * h, f);
                }
            }
        }
    };
    set(&mut s, 1.0);
    let t_end = 0.25;
    // dt ~ h so that the second-order time error shrinks with the space error.
    let steps = (t_end / (0.25 * h)).ceil() as usize;
    let dt = t_end / steps as f64;
    for _ in 0..steps {
        s.step(dt)?;
    }
    let f = (-8.0 * PI * PI * nu * t_end).exp();
    let mut exact = Solver::new(g, bc, Fluid { rho: 1.0, mu: nu });
    set(&mut exact, f);
    let err = s
        .vel
        .x
        .iter()
        .zip(&exact.vel.x)
        .chain(s.vel.y.iter().zip(&exact.vel.y))
        .chain(s.vel.z.iter().map(|w| (w, &0.0)))
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    Ok(err)
}

/// A closed box of liquid in a frame accelerating with a(t) = (sin 5t, 0.5 cos 3t):
/// the body force -a(t) (given through `Solver::body_fn`) is balanced by the pressure
/// and the liquid stays at rest. Runs to t = 1 with dt = 1e-3 through the one- or the
/// two-phase step. Returns (max |u|, relative error of the mean pressure gradient
/// against -rho a of the last step).
pub fn accelerated_tank(two_phase: bool) -> Result<(f64, f64), FlowError> {
    let n = 16;
    let g = Grid::new_2d(n, n, 1.0 / n as f64);
    let wall = Bc::Wall { velocity: [0.0; 3] };
    let fluid = Fluid {
        rho: 1000.0,
        mu: 1e-3,
    };
    let mut s = Solver::new(
        g,
        [wall, wall, wall, wall, Bc::Periodic, Bc::Periodic],
        fluid,
    );
    if two_phase {
        s.set_two_phase(vec![1.0; g.cells()], fluid, Fluid { rho: 1.0, mu: 1e-5 });
    }
    let a = |t: f64| [(5.0 * t).sin(), 0.5 * (3.0 * t).cos(), 0.0];
    s.body_fn = Some(std::sync::Arc::new(move |t| {
        let v = a(t);
        [-v[0], -v[1], 0.0]
    }));
    let dt = 1e-3;
    for _ in 0..1000 {
        s.step(dt)?;
    }
    let umax = s
        .vel
        .x
        .iter()
        .chain(&s.vel.y)
        .fold(0.0f64, |m, v| m.max(v.abs()));
    // The single-phase step projects each stage with its own pressure, so p belongs
    // to the last stage (t); the two-phase step projects the Heun combination, whose
    // body force is the mean of the two stages' (t - dt/2 to O(dt^2)).
    let am = if two_phase {
        let (a0, a1) = (a(s.t - dt), a(s.t));
        [0.5 * (a0[0] + a1[0]), 0.5 * (a0[1] + a1[1]), 0.0]
    } else {
        a(s.t)
    };
    let h = g.h;
    // mean gradient across the box from the first to the last column / row
    let (mut gx, mut gy) = (0.0, 0.0);
    for j in 0..n {
        gx += (s.p[g.c(n - 1, j, 0)] - s.p[g.c(0, j, 0)]) / ((n - 1) as f64 * h);
    }
    for i in 0..n {
        gy += (s.p[g.c(i, n - 1, 0)] - s.p[g.c(i, 0, 0)]) / ((n - 1) as f64 * h);
    }
    let (gx, gy) = (gx / n as f64, gy / n as f64);
    let want = [-1000.0 * am[0], -1000.0 * am[1]];
    let err = ((gx - want[0]).powi(2) + (gy - want[1]).powi(2)).sqrt()
        / (want[0].powi(2) + want[1].powi(2)).sqrt();
    Ok((umax, err))
}

/// Implicit viscosity on a viscous-dominated Taylor-Green mode of small amplitude
/// (advection negligible) with a step `ratio` times the explicit viscous limit.
/// Returns (measured amplitude ratio over `steps` steps, the discrete prediction).
/// Each SSP-RK2 stage applies b = 1 / (1 + dt lambda_h), lambda_h = 8 nu sin^2(pi h)/h^2
/// the MAC Laplacian's eigenvalue of the mode, and the stages average, so one step
/// multiplies the mode by (1 + b^2) / 2.
pub fn implicit_viscous_decay(n: usize, ratio: f64, steps: usize) -> Result<(f64, f64), FlowError> {
    implicit_viscous_decay_with(n, ratio, steps, false)
}

/// As [`implicit_viscous_decay`], optionally through the two-phase step (both phases
/// the same fluid, the whole box liquid, stress-form viscosity). That step applies
/// backward Euler once to the Heun combination, so the prediction is b^steps.
pub fn implicit_viscous_decay_with(
    n: usize,
    ratio: f64,
    steps: usize,
    two_phase: bool,
) -> Result<(f64, f64), FlowError> {
    let g = Grid::new_2d(n, n, 1.0 / n as f64);
    let nu = 1.0;
    let fluid = Fluid { rho: 1.0, mu: nu };
    let mut s = Solver::new(g, [Bc::Periodic; 6], fluid);
    if two_phase {
        s.set_two_phase(vec![1.0; g.cells()], fluid, fluid);
    }
    s.control.implicit_viscosity = true;
    let h = g.h;
    let amp = 1e-6;
    for j in 0..n {
        for i in 0..=n {
            s.vel.x[g.fx(i, j, 0)] =
                amp * (2.0 * PI * i as f64 * h).sin() * (2.0 * PI * (j as f64 + 0.5) * h).cos();
        }
    }
    for j in 0..=n {
        for i in 0..n {
            s.vel.y[g.fy(i, j, 0)] =
                -amp * (2.0 * PI * (i as f64 + 0.5) * h).cos() * (2.0 * PI * j as f64 * h).sin();
        }
    }
    let u0 = s.vel.x[g.fx(n / 4, 0, 0)];
    let dt = ratio * h * h / (4.0 * nu);
    for _ in 0..steps {
        s.step(dt)?;
    }
    let lambda = 8.0 * nu * (PI * h).sin().powi(2) / (h * h);
    let b = 1.0 / (1.0 + dt * lambda);
    let per_step = if two_phase { b } else { 0.5 * (1.0 + b * b) };
    Ok((s.vel.x[g.fx(n / 4, 0, 0)] / u0, per_step.powi(steps as i32)))
}

/// The projection's Poisson problem for a dense sphere (rho = 1000, radius 1/4) in a
/// light fluid (rho = 1) in the unit cube with Neumann walls: beta = 1/rho on faces, a
/// smooth right-hand side with zero mean removed by the solver. Returns the multigrid
/// and the right-hand side.
pub fn density_ratio_poisson(n: usize) -> (crate::solve::multigrid::Multigrid, Vec<f64>) {
    density_ratio_poisson_with(n, 1000.0)
}

/// As [`density_ratio_poisson`] with density `ratio` inside the sphere (1000: a heavy
/// drop in a light gas; 1e-3: a light bubble in a heavy liquid).
pub fn density_ratio_poisson_with(
    n: usize,
    ratio: f64,
) -> (crate::solve::multigrid::Multigrid, Vec<f64>) {
    use crate::solve::multigrid::{Level, Multigrid, Side};
    let h = 1.0 / n as f64;
    let rho = |x: [f64; 3]| {
        let r2 = (x[0] - 0.5).powi(2) + (x[1] - 0.5).powi(2) + (x[2] - 0.5).powi(2);
        if r2 < 0.0625 {
            ratio
        } else {
            1.0
        }
    };
    let mut b = vec![0.0; n * n * n];
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let (x, y, z) = (
                    (i as f64 + 0.5) * h,
                    (j as f64 + 0.5) * h,
                    (k as f64 + 0.5) * h,
                );
                b[i + n * (j + n * k)] = (2.0 * PI * x).cos() * (PI * y).cos() + z;
            }
        }
    }
    let lev = Level::from_coefficient([n, n, n], h, &|x| 1.0 / rho(x), [Side::Neumann; 6]);
    (Multigrid::new(lev), b)
}

/// Discretely divergence-free single-vortex field from the stream function
/// psi = sin^2(pi x) sin^2(pi y) / pi at cell corners, scaled by `f`.
fn vortex(g: &Grid, f: f64) -> crate::grid::FaceFields {
    let psi = |x: f64, y: f64| (PI * x).sin().powi(2) * (PI * y).sin().powi(2) / PI;
    let (n, h) = (g.nx, g.h);
    let mut v = crate::grid::FaceFields::filled(g, 0.0);
    for j in 0..n {
        for i in 0..=n {
            v.x[g.fx(i, j, 0)] =
                f * (psi(i as f64 * h, (j + 1) as f64 * h) - psi(i as f64 * h, j as f64 * h)) / h;
        }
    }
    for j in 0..=n {
        for i in 0..n {
            v.y[g.fy(i, j, 0)] =
                -f * (psi((i + 1) as f64 * h, j as f64 * h) - psi(i as f64 * h, j as f64 * h)) / h;
        }
    }
    v
}

/// VOF single vortex with time reversal (Rider & Kothe 1998), period T = 2, on an
/// n x n grid: a circle of radius 0.15 at (0.5, 0.75) is stretched and brought back.
/// Returns (L1 shape error sum |c - c0| h^2, relative volume drift, largest excursion
/// of c outside \[0, 1\]).
pub fn single_vortex(n: usize) -> (f64, f64, f64) {
    use crate::interface::vof::Vof;
    let g = Grid::new_2d(n, n, 1.0 / n as f64);
    let c0 = Vof::fill(&g, 16, &|p| {
        (p[0] - 0.5).powi(2) + (p[1] - 0.75).powi(2) < 0.15 * 0.15
    });
    let wall = Bc::Wall { velocity: [0.0; 3] };
    let mut v = Vof::new(
        g,
        [wall, wall, wall, wall, Bc::Periodic, Bc::Periodic],
        c0.clone(),
    );
    let open = crate::grid::FaceFields::filled(&g, 1.0);
    let t_end = 2.0;
    let steps = 8 * n;
    let dt = t_end / steps as f64;
    let vol0 = v.volume();
    for s in 0..steps {
        let t = (s as f64 + 0.5) * dt;
        v.advect(&vortex(&g, (PI * t / t_end).cos()), &open, dt);
    }
    let l1: f64 = v.c.iter().zip(&c0).map(|(a, b)| (a - b).abs()).sum::<f64>() * g.h * g.h;
    let drift = (v.volume() - vol0) / vol0;
    let bound = v.c.iter().fold(0.0f64, |m, &x| m.max((-x).max(x - 1.0)));
    (l1, drift, bound)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taylor_green_is_second_order() {
        let (e1, e2) = (taylor_green(16).unwrap(), taylor_green(32).unwrap());
        let order = (e1 / e2).log2();
        assert!(order > 1.8, "observed order {order} ({e1:e} -> {e2:e})");
    }

    #[test]
    fn three_d_and_symmetry_planes_reproduce_the_2d_periodic_solution() {
        let n = 16;
        let h = 1.0 / n as f64;
        let e2 = taylor_green(n).unwrap();
        // 3-D grid, 4 cells in z: the same flow, every z-plane the 2-D solution.
        let e3 = taylor_green_on(Grid::new_3d(n, n, 4, h), [Bc::Periodic; 6]).unwrap();
        assert!(
            (e3 - e2).abs() < 1e-9 * e2.max(1e-30) + 1e-13,
            "3-D {e3} vs 2-D {e2}"
        );
        // Half the box with symmetry planes at x = 0 and x = 1/2.
        let mut bc = [Bc::Periodic; 6];
        bc[0] = Bc::Symmetry;
        bc[1] = Bc::Symmetry;
        let es = taylor_green_on(Grid::new_2d(n / 2, n, h), bc).unwrap();
        assert!(
            (es - e2).abs() < 1e-9 * e2 + 1e-13,
            "symmetry half box {es} vs periodic {e2}"
        );
    }

    #[test]
    fn implicit_viscosity_is_stable_far_beyond_the_explicit_limit() {
        // 50 x the explicit step: the mode decays exactly as the discrete scheme says.
        let (got, expect) = implicit_viscous_decay(32, 50.0, 20).unwrap();
        assert!(
            (got - expect).abs() < 1e-6 * expect,
            "amplitude ratio {got} vs {expect}"
        );
    }

    #[test]
    fn time_dependent_body_force_is_balanced_by_pressure() {
        for two_phase in [false, true] {
            let (umax, err) = accelerated_tank(two_phase).unwrap();
            assert!(umax < 1e-9, "two_phase {two_phase}: max |u| {umax}");
            assert!(err < 1e-10, "two_phase {two_phase}: gradient error {err}");
        }
    }

    #[test]
    fn two_phase_implicit_stress_matches_the_discrete_decay() {
        // The stress-form backward-Euler solve of the two-phase step, 50 x the
        // explicit step: for a divergence-free mode at constant viscosity the stress
        // operator is the MAC Laplacian, so one step multiplies the mode by b.
        let (got, expect) = implicit_viscous_decay_with(32, 50.0, 20, true).unwrap();
        assert!(
            (got - expect).abs() < 1e-6 * expect,
            "amplitude ratio {got} vs {expect}"
        );
    }

    #[test]
    fn steady_state_does_not_depend_on_the_viscous_treatment() {
        // With the incremental projection the steady cavity is the same whether the
        // viscous term is explicit or implicit (different time steps and splitting).
        let a = cavity_with(16, 30.0, 1e-8, false).unwrap();
        let b = cavity_with(16, 30.0, 1e-8, true).unwrap();
        let d = a
            .u_profile
            .iter()
            .zip(&b.u_profile)
            .map(|(p, q)| (p.1 - q.1).abs())
            .fold(0.0, f64::max);
        assert!(d < 1e-6, "steady centreline velocities differ by {d}");
    }

    #[test]
    fn cavity_coarse_is_close_to_ghia() {
        // 32 x 32 is a quick, coarse version of the 128 x 128 validation; its
        // discretisation error against Ghia is a few per cent of the lid speed.
        let c = cavity(32, 15.0, 1e-5).unwrap();
        assert!(
            c.max_dev_u < 0.05 && c.max_dev_v < 0.05,
            "u dev {} v dev {}",
            c.max_dev_u,
            c.max_dev_v
        );
    }
}
