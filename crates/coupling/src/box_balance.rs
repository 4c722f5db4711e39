//! The capsule's axial fluid force checked against the momentum balance of a box of
//! fluid around it in an unsteady run (`box-balance`).
//!
//! The coupled force F_flow is the surface integral of pressure and viscous traction
//! over the capsule's cut-cell pieces ([`flow::Solver::body_forces`]), the least
//! accurate part of a cut-cell solver (the confined cylinder's lift is still far off
//! on coarse grids). The box balance gets the same force from the fluid away from the
//! capsule, where the fields are smooth: over a step t0 -> t1,
//!
//!   F_box = (S(t0) + S(t1)) / 2 + m b - (M(t1) - M(t0)) / (t1 - t0),
//!
//! S the box surface's stress and momentum flux
//! ([`flow::Solver::control_volume_force`]), M and m the momentum and mass of the fluid
//! in the box ([`flow::Solver::box_contents`]), b the body force per unit mass (the
//! frame's -A). Set-up: the capsule on the axis of a full, closed tube of 20 mm radius
//! (room for a box clear of both walls), oscillating at 30 Hz with 20 mm/s amplitude
//! in the capsule's frame as the coupled runs use it (tube wall at -U(t), the fluid
//! feeling -A(t)); the capsule's motion prescribed.

use crate::domain::{CfdSettings, TubeProblem, CAPSULE};
use crate::CfdFluid;
use capsule::fluid::{FluidModel, ShellMotion};
use std::f64::consts::PI;

/// Result of [`oscillating_capsule`] and [`rigid_acceleration`].
#[derive(Debug, Clone)]
pub struct BoxBalance {
    /// Cell size \[m\].
    pub cell: f64,
    /// Per step: (t_mid \[s\], surface-integral force, box-balance force) \[N\], the half
    /// domain's (z >= 0), the surface force the mean over the step's ends.
    pub series: Vec<(f64, f64, f64)>,
    /// Per step, the surface-integral force's pressure part \[N\] (same means).
    pub surface_pressure: Vec<f64>,
    /// Largest |F_box - F_surface| over the second half of the run, over the largest
    /// |F_surface| there.
    pub max_rel_diff: f64,
}

impl BoxBalance {
    /// The two forces' components at `freq` \[Hz\] over the second half of the run
    /// (fitted with a mean): ((surface in phase with sin, with cos), (box in
    /// phase with sin, with cos)) \[N\]. For the capsule oscillating as
    /// U = U0 sin(omega t) the sin part is the dissipative drag (in phase with the
    /// velocity), the cos part the inertial one (in phase with the acceleration), which
    /// the coupled model carries through its added mass instead of the flow's force.
    pub fn components(&self, freq: f64) -> ((f64, f64), (f64, f64)) {
        let second = &self.series[self.series.len() / 2..];
        (
            sin_cos(second.iter().map(|x| (x.0, x.1)), freq),
            sin_cos(second.iter().map(|x| (x.0, x.2)), freq),
        )
    }

    /// [`BoxBalance::components`] of the surface force's pressure part alone (its
    /// viscous part is the surface force's less this) \[N\].
    pub fn pressure_components(&self, freq: f64) -> (f64, f64) {
        let h = self.series.len() / 2;
        let t = self.series[h..].iter().map(|x| x.0);
        sin_cos(t.zip(self.surface_pressure[h..].iter().copied()), freq)
    }
}

/// Least squares of a + b sin(omega t) + c cos(omega t) over the samples (t, f); returns
/// (b, c). The window need not hold a whole number of periods (2 / (freq dt) steps
/// seldom split evenly), hence the fit rather than Fourier sums.
fn sin_cos(samples: impl Iterator<Item = (f64, f64)>, freq: f64) -> (f64, f64) {
    let w = 2.0 * PI * freq;
    let mut m = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for (t, f) in samples {
        let phi = [1.0, (w * t).sin(), (w * t).cos()];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += phi[i] * phi[j];
            }
            r[i] += phi[i] * f;
        }
    }
    let c = solve3(m, r);
    (c[1], c[2])
}

/// Cramer's rule for a 3 x 3 system (the fit's normal equations: well conditioned).
fn solve3(m: [[f64; 3]; 3], r: [f64; 3]) -> [f64; 3] {
    let det = |a: [[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let d = det(m);
    let mut out = [0.0; 3];
    for (k, o) in out.iter_mut().enumerate() {
        let mut a = m;
        for i in 0..3 {
            a[i][k] = r[i];
        }
        *o = det(a) / d;
    }
    out
}

/// The capsule oscillating at `freq` \[Hz\] with `amplitude` \[m/s\] for two periods, on
/// cells `cell`, steps of `dt` \[s\].
pub fn oscillating_capsule(
    cell: f64,
    freq: f64,
    amplitude: f64,
    dt: f64,
) -> Result<BoxBalance, String> {
    let speed = |t: f64| amplitude * (2.0 * PI * freq * t).sin();
    let steps = (2.0 / (freq * dt)).round() as usize;
    run(cell, dt, steps, |t0, t1| {
        (speed(t1), (speed(t1) - speed(t0)) / dt)
    })
}

/// The capsule, the tube and the liquid accelerating together at `accel` \[m/s^2\]
/// (in the capsule's frame: the fluid at rest, feeling -A): both forces must be the
/// pressure gradient's push on the displaced liquid, rho V A (for the half capsule).
pub fn rigid_acceleration(cell: f64, accel: f64, steps: usize) -> Result<BoxBalance, String> {
    run(cell, 5e-4, steps, |_, _| (0.0, accel))
}

/// `motion(t0, t1)` gives the shell's velocity at t1 and its acceleration over the step.
fn run(
    cell: f64,
    dt: f64,
    steps: usize,
    motion: impl Fn(f64, f64) -> (f64, f64),
) -> Result<BoxBalance, String> {
    let mut p = TubeProblem::baseline(0.05, 0.3);
    p.lumen_radius = 0.02;
    p.depth = 2.0 * p.lumen_radius;
    let st = CfdSettings {
        cell,
        length: 0.08,
        // the capsule on the axis
        clearance: p.lumen_radius - p.capsule_radius,
        coupling_interval: dt,
        added_mass_every: 1,
        film: p.lumen_radius - p.capsule_radius,
    };
    let mut f = CfdFluid::new(p, st).map_err(|e| e.to_string())?;
    let c = f.layout().capsule_centre;
    let half_len = 0.5 * p.cylinder_length + p.end_semi_axis;
    // 5 mm beyond the capsule's ends, 2.5 mm beside it, 12 mm inside the lumen
    let lo = [c[0] - half_len - 5e-3, c[1] - 8e-3, 0.0];
    let hi = [c[0] + half_len + 5e-3, c[1] + 8e-3, 8e-3];
    // (surface force, box surface term S, box momentum M, box mass m, the surface
    // force's pressure part)
    let surface = |f: &CfdFluid| -> (f64, f64, f64, f64, f64) {
        let s = f.solver();
        let forces = s.body_forces([0.0; 3])[CAPSULE.0];
        let fb = s.control_volume_force(lo, hi)[0];
        let (mass, m) = s.box_contents(lo, hi);
        (forces.total()[0], fb, m[0], mass, forces.pressure[0])
    };
    let mut prev = surface(&f);
    let mut series = Vec::with_capacity(steps);
    let mut surface_pressure = Vec::with_capacity(steps);
    for k in 0..steps {
        let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
        let (u, a) = motion(t0, t1);
        f.advance(&ShellMotion {
            t0,
            t1,
            x: 0.0,
            u,
            a,
        })
        .map_err(|e| e.to_string())?;
        let now = surface(&f);
        let body = f.solver().body[0];
        let f_box = 0.5 * (prev.1 + now.1) + now.3 * body - (now.2 - prev.2) / dt;
        series.push((0.5 * (t0 + t1), 0.5 * (prev.0 + now.0), f_box));
        surface_pressure.push(0.5 * (prev.4 + now.4));
        prev = now;
    }
    let second = &series[steps / 2..];
    let scale = second.iter().fold(0.0f64, |m, s| m.max(s.1.abs()));
    let diff = second.iter().fold(0.0f64, |m, s| m.max((s.2 - s.1).abs()));
    Ok(BoxBalance {
        cell,
        series,
        surface_pressure,
        max_rel_diff: diff / scale,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The components of a known signal: a sin and a cos part, sampled at mid-steps.
    #[test]
    fn components_of_a_known_signal() {
        let (f, dt): (f64, f64) = (30.0, 5e-4);
        let steps = (2.0 / (f * dt)).round() as usize;
        let w = 2.0 * PI * f;
        let series: Vec<(f64, f64, f64)> = (0..steps)
            .map(|k| {
                let t = (k as f64 + 0.5) * dt;
                (
                    t,
                    3.0 * (w * t).sin() - 2.0 * (w * t).cos(),
                    0.5 * (w * t).cos(),
                )
            })
            .collect();
        let surface_pressure = series.iter().map(|x| x.2).collect();
        let b = BoxBalance {
            cell: 1.0,
            series,
            surface_pressure,
            max_rel_diff: 0.0,
        };
        let ((ss, sc), (bs, bc)) = b.components(f);
        let (ps, pc) = b.pressure_components(f);
        for (got, want) in [
            (ss, 3.0),
            (sc, -2.0),
            (bs, 0.0),
            (bc, 0.5),
            (ps, 0.0),
            (pc, 0.5),
        ] {
            assert!((got - want).abs() < 1e-9, "{got} {want}");
        }
    }
}
