//! Pulsed sloshing: the capsule's frame in miniature. A closed 2-D tank, 100 mm long,
//! 50 mm of water under 30 mm of air, surface tension on, shaken by horizontal
//! acceleration pulses (+-20 m/s^2 for 1 ms, alternating in sign, 30 per second: zero
//! mean, like a shell's accelerations at impacts). In the tank's frame the fluid feels
//! the body force -a(t) along x besides gravity.
//!
//! **Linear theory** (potential flow, small waves, free contact lines at the walls:
//! the 90 degree wall condition). With x from the left wall, depth d and length L,
//! the surface is eta = sum_n eta_n(t) cos(k_n x), k_n = n pi / L, and each mode is a
//! forced gravity-capillary oscillator
//!
//!   eta_n'' + omega_n^2 eta_n = -k_n tanh(k_n d) c_n a(t),
//!   omega_n^2 = (g k_n + sigma k_n^3 / rho_l) tanh(k_n d),
//!
//! where c_n = (2/L) int_0^L x cos(k_n x) dx = -4 L / (n pi)^2 for odd n (0 for even n)
//! projects the body-force potential a x onto the mode (dynamic condition
//! phi_t + g eta + a x - sigma eta_xx / rho = 0, kinematic eta_t = phi_z). The air's
//! inertia (rho_g / rho_l = 1.2e-3) and viscosity are left out of the theory. The
//! oscillators are driven with exactly the impulses the solver applies (the two
//! Runge-Kutta stages sample a(t) at the step's ends), kicked at each step's middle
//! and rotated exactly in between, so that theory and simulation see the same forcing.
//! Compared is the liquid height of the column next to each wall, against the theory's
//! mean over that column (mode factor sin(k_n h) / (k_n h)). Each mode decays at
//! Lamb's interior rate 2 nu k_n^2 (the walls' Stokes layers, which damp more, are
//! not modelled). The pulse pairs drive at 15 Hz, next to mode 13 (15.06 Hz, 15 mm
//! wavelength), which the theory lets grow resonantly; grids that do not resolve it
//! cannot follow that part.

use crate::grid::bc::Bc;
use crate::grid::Grid;
use crate::ns::{FlowError, Fluid, Solver};
use std::f64::consts::PI;

/// The set-up of a pulsed sloshing run (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SloshingSetup {
    /// Cells along the tank's length.
    pub cells: usize,
    /// End time \[s\].
    pub t_end: f64,
    /// Pulse acceleration [m/s^2].
    pub amplitude: f64,
    /// Pulse duration \[s\].
    pub pulse: f64,
    /// Pulses per second (alternating in sign).
    pub rate: f64,
    /// Surface tension \[N/m\].
    pub sigma: f64,
    /// Cells between the liquid and the air whose speed is compared with theory.
    pub air_gap: usize,
    /// Air density \[kg/m^3\] (1.2; larger values probe the density ratio's role).
    pub air_density: f64,
    /// An embedded disc (a capsule's cross-section) at the tank's middle: (radius, gap
    /// between it and the floor) \[m\]. With it the viscous stress is implicit.
    pub body: Option<(f64, f64)>,
    /// Free-slip walls (the theory's) instead of no-slip ones (the tank's).
    pub free_slip: bool,
}

impl Default for SloshingSetup {
    fn default() -> Self {
        Self {
            cells: 50,
            t_end: 1.0,
            amplitude: 20.0,
            pulse: 1e-3,
            rate: 30.0,
            sigma: 0.0728,
            air_gap: 2,
            air_density: 1.2,
            body: None,
            free_slip: false,
        }
    }
}

/// Tank length, water depth and tank height \[m\].
pub const TANK: (f64, f64, f64) = (0.1, 0.05, 0.08);

/// What a sloshing run measured.
#[derive(Debug, Clone)]
pub struct Sloshing {
    /// The set-up.
    pub setup: SloshingSetup,
    /// (t, left-wall elevation, right-wall elevation) from the simulation [s, m, m].
    pub simulated: Vec<[f64; 3]>,
    /// The same from linear theory.
    pub theory: Vec<[f64; 3]>,
    /// Largest |elevation| at either wall over the run: simulation, theory \[m\].
    pub peak: (f64, f64),
    /// Largest wave steepness of the theory, max over modes and time of |eta_n| k_n.
    pub steepness: f64,
    /// Largest |u| anywhere in the liquid (faces with liquid on both sides) \[m/s\].
    pub liquid_speed: f64,
    /// Largest |u| in the air more than `air_gap` cells from any cell holding liquid
    /// \[m/s\].
    pub air_speed: f64,
    /// (t, largest far-air speed, the theory's largest at those cells) per step.
    pub air_series: Vec<[f64; 3]>,
    /// Largest excess of that air speed over the two-layer linear theory's at the same
    /// cells and time \[m/s\] (the air's own flow, displaced by the waves, is physical).
    pub air_excess: f64,
    /// Where and when that largest excess was: (t, x from the left wall, height above
    /// the still level) \[s, m, m\].
    pub air_excess_at: [f64; 3],
    /// Largest |u| in cut cells (partly solid) of the embedded body, if any \[m/s\].
    pub cut_cell_speed: f64,
    /// Most cells per column with 1e-3 < c < 1 - 1e-3 at any time (1-2: sharp).
    pub interface_cells: usize,
    /// Largest kinetic energy over the run [J per m of depth].
    pub kinetic_max: f64,
    /// Work of the horizontal body force over the run \[J/m\].
    pub work: f64,
    /// Change of kinetic + gravitational + surface energy over the run \[J/m\]; work minus
    /// it is what viscosity dissipated.
    pub energy_change: f64,
    /// Relative change of the liquid volume.
    pub volume_drift: f64,
    /// Steps taken.
    pub steps: usize,
}

/// Forced modal oscillators of the linear theory (odd modes up to `modes`).
struct Modes {
    k: Vec<f64>,
    /// Amplitude decay rate of each mode, 2 nu k^2 (Lamb 1932, art. 348: the
    /// dissipation of the irrotational motion; the walls' Stokes layers are left out).
    decay: Vec<f64>,
    omega: Vec<f64>,
    gain: Vec<f64>,
    column: Vec<f64>,
    state: Vec<(f64, f64)>,
}

impl Modes {
    fn new(modes: usize, h: f64, sigma: f64, rho: f64, g: f64, nu: f64) -> Self {
        let (l, d, _) = TANK;
        let mut m = Modes {
            k: Vec::new(),
            decay: Vec::new(),
            omega: Vec::new(),
            gain: Vec::new(),
            column: Vec::new(),
            state: Vec::new(),
        };
        for n in (1..=modes).step_by(2) {
            let k = n as f64 * PI / l;
            let th = (k * d).tanh();
            let c = -4.0 * l / (n as f64 * PI).powi(2);
            m.k.push(k);
            m.decay.push(2.0 * nu * k * k);
            m.omega
                .push(((g * k + sigma * k.powi(3) / rho) * th).sqrt());
            m.gain.push(-k * th * c);
            m.column.push((k * h).sin() / (k * h));
            m.state.push((0.0, 0.0));
        }
        m
    }

    /// Free oscillation over dt (lightly damped: the decay rate is far below omega, so
    /// the rotation at omega times exp(-decay dt) is exact to O(decay / omega)^2).
    fn rotate(&mut self, dt: f64) {
        for ((s, &w), &b) in self.state.iter_mut().zip(&self.omega).zip(&self.decay) {
            let (c, sn) = ((w * dt).cos(), (w * dt).sin());
            let f = (-b * dt).exp();
            *s = (f * (s.0 * c + s.1 / w * sn), f * (-s.0 * w * sn + s.1 * c));
        }
    }

    /// A velocity kick from the impulse j = int a dt \[m/s\].
    fn kick(&mut self, j: f64) {
        for (s, &gain) in self.state.iter_mut().zip(&self.gain) {
            s.1 += gain * j;
        }
    }

    /// Column-mean elevation at the left and right walls.
    fn walls(&self) -> (f64, f64) {
        let (mut l, mut r) = (0.0, 0.0);
        for (s, &col) in self.state.iter().zip(&self.column) {
            l += s.0 * col;
            // odd modes: cos(n pi) = -1 at the right wall
            r -= s.0 * col;
        }
        (l, r)
    }

    /// Largest single-mode slope |eta_n| k_n.
    fn steepness(&self) -> f64 {
        self.state
            .iter()
            .zip(&self.k)
            .fold(0.0, |m, (s, k)| m.max(s.0.abs() * k))
    }

    /// Speed of the air's potential flow at (x, z), z above the still level (air layer
    /// of thickness `ha`, rigid lid): each mode's potential A cosh(k (ha - z)) cos(k x)
    /// with A = -eta_n' / (k sinh(k ha)), so that d phi / dz = eta_n' at the surface.
    fn air_speed(&self, x: f64, z: f64, ha: f64) -> f64 {
        let (mut u, mut w) = (0.0, 0.0);
        for (s, &k) in self.state.iter().zip(&self.k) {
            let a = -s.1 / (k * (k * ha).sinh());
            u += -a * k * (k * (ha - z)).cosh() * (k * x).sin();
            w += -a * k * (k * (ha - z)).sinh() * (k * x).cos();
        }
        u.hypot(w)
    }
}

/// The pulse train: +-amplitude for `pulse` seconds from t = (k + 1/2) / rate, k = 0,
/// 1, ..., alternating in sign (the run starts at rest between pulses), half the amplitude exactly on an edge (within 1e-9 s): with
/// step boundaries on the edges, the trapezoid of the two Runge-Kutta stages then
/// integrates each pulse's impulse exactly.
fn acceleration(s: &SloshingSetup, t: f64) -> f64 {
    let period = 1.0 / s.rate;
    let t = t - 0.5 * period;
    let k = ((t + 1e-9) / period).floor();
    let local = t - k * period;
    if k < 0.0 || local > s.pulse + 1e-9 {
        return 0.0;
    }
    let sign = if (k as i64) % 2 == 0 { 1.0 } else { -1.0 };
    let edge = local.abs() <= 1e-9 || (local - s.pulse).abs() <= 1e-9;
    sign * s.amplitude * if edge { 0.5 } else { 1.0 }
}

/// The pulsed tank's solver at rest, its pulses set, and the fixed step that puts the
/// pulse edges on step boundaries.
pub fn solver_for(setup: &SloshingSetup) -> Result<(Solver, f64), FlowError> {
    let setup = *setup;
    let (l, d, height) = TANK;
    let h = l / setup.cells as f64;
    let ny = (height / h).round() as usize;
    let grid = Grid::new_2d(setup.cells, ny, h);
    let wall = if setup.free_slip {
        Bc::FreeSlip
    } else {
        Bc::Wall { velocity: [0.0; 3] }
    };
    let water = Fluid {
        rho: 1000.0,
        mu: 1e-3,
    };
    let air = Fluid {
        rho: setup.air_density,
        mu: 1.8e-5,
    };
    let g = 9.81;
    let c0: Vec<f64> = (0..grid.cells())
        .map(|id| {
            let j = id / setup.cells;
            let (y0, y1) = (j as f64 * h, (j + 1) as f64 * h);
            ((d - y0) / (y1 - y0)).clamp(0.0, 1.0)
        })
        .collect();
    let mut builder = crate::ns::builder::SolverBuilder::new(
        grid,
        [wall, wall, wall, wall, Bc::Periodic, Bc::Periodic],
        water,
    )
    .two_phase(c0, water, air)
    .surface_tension(setup.sigma)
    .control(crate::ns::StepControl {
        implicit_viscosity: setup.body.is_some(),
        ..Default::default()
    });
    if let Some((r, gap)) = setup.body {
        builder = builder.bodies(
            vec![crate::bodies::Body {
                shape: crate::bodies::shapes::Shape::Sphere {
                    centre: [0.5 * l, gap + r, 0.0],
                    radius: r,
                },
                velocity: [0.0; 3],
            }],
            5,
        );
    }
    let mut s = builder.build()?;
    let su = setup;
    s.body_fn = Some(std::sync::Arc::new(move |t| {
        [-acceleration(&su, t), -g, 0.0]
    }));
    // a fixed step that puts the pulse edges on step boundaries: the Runge-Kutta
    // stages then integrate each pulse's impulse exactly
    let base = setup.pulse / (setup.pulse * 15000.0).round().max(1.0);
    let dcap = s.stable_dt();
    let dt = base / (base / dcap).ceil().max(1.0);
    Ok((s, dt))
}

/// Runs pulsed sloshing and the linear theory side by side.
pub fn sloshing(setup: SloshingSetup) -> Result<Sloshing, FlowError> {
    let (l, d, height) = TANK;
    let h = l / setup.cells as f64;
    let ny = (height / h).round() as usize;
    let grid = Grid::new_2d(setup.cells, ny, h);
    let water = Fluid {
        rho: 1000.0,
        mu: 1e-3,
    };
    let g = 9.81;
    let (mut s, dt) = solver_for(&setup)?;
    let steps_total = (setup.t_end / dt).round() as usize;
    let mut modes = Modes::new(
        2 * setup.cells,
        h,
        setup.sigma,
        water.rho,
        g,
        water.mu / water.rho,
    );
    let vol0 = s.two_phase.as_ref().map_or(0.0, |t| t.vof.volume());
    let wall_heights = |s: &Solver| {
        let c = &s.two_phase.as_ref().expect("two-phase").vof.c;
        let col = |i: usize| (0..ny).map(|j| c[grid.c(i, j, 0)]).sum::<f64>() * h - d;
        (col(0), col(setup.cells - 1))
    };
    let kinetic = |s: &Solver| -> f64 {
        s.vel
            .x
            .iter()
            .zip(&s.face_rho.x)
            .chain(s.vel.y.iter().zip(&s.face_rho.y))
            .map(|(u, r)| 0.5 * r * u * u * h * h)
            .sum()
    };
    // (kinetic, gravitational + surface) energy [J/m]
    let energies = |s: &Solver| {
        let tp = s.two_phase.as_ref().expect("two-phase");
        let kin = kinetic(s);
        // gravity: each column's liquid as a layer of height H = sum c h under air
        // (exact for a single-valued surface; cell-centre heights would count a
        // surface on a cell face at first order)
        let pot: f64 = (0..setup.cells)
            .map(|i| {
                let hl = (0..ny).map(|j| tp.vof.c[grid.c(i, j, 0)]).sum::<f64>() * h;
                0.5 * g * h * (tp.liquid.rho * hl * hl + tp.gas.rho * (height * height - hl * hl))
            })
            .sum();
        let surface = setup.sigma * super::rising_bubble::interface_length(&grid, &tp.vof.c);
        (kin, pot + surface)
    };
    let power = |s: &Solver, a: f64| -> f64 {
        s.vel
            .x
            .iter()
            .zip(&s.face_rho.x)
            .map(|(u, r)| -r * a * u * h * h)
            .sum()
    };
    let (k0, p0) = energies(&s);
    let mut out = Sloshing {
        setup,
        simulated: vec![[0.0, 0.0, 0.0]],
        theory: vec![[0.0, 0.0, 0.0]],
        peak: (0.0, 0.0),
        steepness: 0.0,
        liquid_speed: 0.0,
        air_speed: 0.0,
        air_excess: 0.0,
        air_excess_at: [0.0; 3],
        air_series: Vec::new(),
        cut_cell_speed: 0.0,
        interface_cells: 0,
        kinetic_max: k0,
        work: 0.0,
        energy_change: 0.0,
        volume_drift: 0.0,
        steps: 0,
    };
    for _ in 0..steps_total {
        let t = s.t;
        let (a0, a1) = (acceleration(&setup, t), acceleration(&setup, t + dt));
        let p_start = power(&s, a0);
        s.step(dt)?;
        out.steps += 1;
        out.work += 0.5 * dt * (p_start + power(&s, a1));
        modes.rotate(0.5 * dt);
        modes.kick(0.5 * dt * (a0 + a1));
        modes.rotate(0.5 * dt);
        let (el, er) = wall_heights(&s);
        let (tl, tr) = modes.walls();
        out.simulated.push([s.t, el, er]);
        out.theory.push([s.t, tl, tr]);
        out.peak.0 = out.peak.0.max(el.abs()).max(er.abs());
        out.peak.1 = out.peak.1.max(tl.abs()).max(tr.abs());
        out.steepness = out.steepness.max(modes.steepness());
        out.kinetic_max = out.kinetic_max.max(kinetic(&s));
        // speeds: liquid faces, and air faces far from any liquid
        let c = &s.two_phase.as_ref().expect("two-phase").vof.c;
        let wet: Vec<bool> = c.iter().map(|&x| x > 1e-3).collect();
        let gap = setup.air_gap as isize;
        let near = |i: isize, j: isize| {
            (-gap..=gap).any(|dj| {
                (-gap..=gap).any(|di| {
                    let (p, q) = (i + di, j + dj);
                    p >= 0
                        && q >= 0
                        && (p as usize) < setup.cells
                        && (q as usize) < ny
                        && wet[grid.c(p as usize, q as usize, 0)]
                })
            })
        };
        let (mut air_step, mut theory_step) = (0.0f64, 0.0f64);
        for j in 0..ny {
            for i in 0..setup.cells {
                let x = c[grid.c(i, j, 0)];
                let u = 0.5 * (s.vel.x[grid.fx(i, j, 0)] + s.vel.x[grid.fx(i + 1, j, 0)]);
                let v = 0.5 * (s.vel.y[grid.fy(i, j, 0)] + s.vel.y[grid.fy(i, j + 1, 0)]);
                let speed = u.hypot(v);
                if let Some(e) = &s.embedded {
                    let cs = e.fractions.cell[grid.c(i, j, 0)];
                    if cs > 0.0 && cs < 1.0 {
                        out.cut_cell_speed = out.cut_cell_speed.max(speed);
                    }
                    if cs < 1.0 {
                        continue;
                    }
                }
                if x > 1.0 - 1e-3 {
                    out.liquid_speed = out.liquid_speed.max(speed);
                } else if !near(i as isize, j as isize) {
                    out.air_speed = out.air_speed.max(speed);
                    let (xc, z) = ((i as f64 + 0.5) * h, (j as f64 + 0.5) * h - d);
                    let theory = modes.air_speed(xc, z, height - d);
                    if speed - theory > out.air_excess {
                        out.air_excess = speed - theory;
                        out.air_excess_at = [s.t, xc, z];
                    }
                    air_step = air_step.max(speed);
                    theory_step = theory_step.max(theory);
                }
            }
        }
        out.air_series.push([s.t, air_step, theory_step]);
        for i in 0..setup.cells {
            let n = (0..ny)
                .filter(|&j| {
                    let x = c[grid.c(i, j, 0)];
                    x > 1e-3 && x < 1.0 - 1e-3
                })
                .count();
            out.interface_cells = out.interface_cells.max(n);
        }
    }
    let (k1, p1) = energies(&s);
    if std::env::var_os("SLOSH_DEBUG").is_some() {
        let tp = s.two_phase.as_ref().expect("two-phase");
        let len = super::rising_bubble::interface_length(&grid, &tp.vof.c);
        eprintln!("k0 {k0:e} p0 {p0:e} k1 {k1:e} p1 {p1:e} interface length {len}");
    }
    out.energy_change = (k1 + p1) - (k0 + p0);
    let vol1 = s.two_phase.as_ref().map_or(0.0, |t| t.vof.volume());
    out.volume_drift = (vol1 - vol0) / vol0;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coarse_tank_follows_linear_theory_and_closes_its_energy_budget() {
        // 4 mm cells. After the first pulse (t = 0.03) the energy gained equals the
        // body force's work (inviscid to the step's accuracy); over three pulses the
        // wall elevation's peak is within 5 % of linear theory and the liquid volume is
        // conserved.
        let first = sloshing(SloshingSetup {
            cells: 25,
            t_end: 0.03,
            ..Default::default()
        })
        .unwrap();
        let gap = (first.energy_change - first.work).abs() / first.work;
        assert!(
            gap < 0.01,
            "energy {} vs work {}",
            first.energy_change,
            first.work
        );
        let r = sloshing(SloshingSetup {
            cells: 25,
            t_end: 0.1,
            ..Default::default()
        })
        .unwrap();
        let e = r.peak.0 / r.peak.1 - 1.0;
        assert!(e.abs() < 0.05, "peak {} vs theory {}", r.peak.0, r.peak.1);
        assert!(r.volume_drift.abs() < 1e-10, "{}", r.volume_drift);
        assert!(
            r.energy_change <= r.work * (1.0 + 1e-3),
            "energy created: {} > {}",
            r.energy_change,
            r.work
        );
        assert!(r.interface_cells <= 2, "{}", r.interface_cells);
        // The air far from the surface (issue 13): 51 % of the liquid's peak speed
        // above two-layer theory with interpolated mass fluxes and the cell-centre
        // potential (commit 3ae2c2f), 13 % with the geometric mass fluxes and the
        // potential at the interface (the 5 % is not met yet: docs/STATUS.md).
        let excess = r.air_excess / r.liquid_speed;
        assert!(excess < 0.25, "far air {excess} at {:?}", r.air_excess_at);
    }

    #[test]
    fn embedded_disc_cut_cells_stay_quiet_under_the_pulses() {
        // A capsule-like disc (radius 5.5 mm, 2 mm above the floor) in the same tank:
        // no velocity spikes in its cut cells, the liquid volume conserved.
        let r = sloshing(SloshingSetup {
            cells: 25,
            t_end: 0.1,
            body: Some((5.5e-3, 2e-3)),
            ..Default::default()
        })
        .unwrap();
        assert!(
            r.cut_cell_speed > 0.0 && r.cut_cell_speed < r.liquid_speed,
            "{} vs {}",
            r.cut_cell_speed,
            r.liquid_speed
        );
        assert!(r.volume_drift.abs() < 1e-10, "{}", r.volume_drift);
    }

    #[test]
    fn pulse_train_has_zero_mean_and_the_nominal_impulse() {
        let s = SloshingSetup::default();
        let dt = 1.0 / 30000.0;
        let (mut total, mut first) = (0.0, 0.0);
        for k in 0..30000 {
            let t = k as f64 * dt;
            let j = 0.5 * dt * (acceleration(&s, t) + acceleration(&s, t + dt));
            total += j;
            if t < 1.0 / 30.0 {
                first += j;
            }
        }
        assert!(total.abs() < 1e-12, "{total}");
        assert!((first - 0.02).abs() < 1e-12, "{first}");
    }
}
