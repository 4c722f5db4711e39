//! Validation of the two-way coupling on a closed form: a sphere settling along the
//! axis of a liquid-filled tube reaches Haberman & Sayre's terminal velocity,
//!
//!   U_t = F / (6 pi mu a K(lambda)),  lambda = a / R,
//!
//! with F its weight less buoyancy. It is simulated the way the capsule is: in the
//! sphere's frame, the sphere fixed on the grid, the tube wall sliding at -U(t), the
//! liquid entering the far end at -U(t) (the tube's liquid at rest far ahead) and
//! leaving at the other, the whole fluid feeling -A(t); the rigid body carries the
//! added mass of the unit-acceleration solve on its left-hand side,
//! (m + m_a) dU/dt = F + F_0, F_0 = F_flow + m_a A ([`crate::cfd_fluid`]).
//! Stokes flow (the advective term off), mu = rho = 1, the tube radius R = 0.45, the
//! quarter x, y >= 0 with two symmetry planes, z in [-1.5, 1.5] (3.3 R each side, as
//! the steady case `flow::cases::bodies::sphere_in_tube`).

use flow::{Axis, Bc, Body, BodyId, FlowError, Fluid, Grid, Shape, Solver, StepControl};
use std::f64::consts::PI;

/// Result of a settling run.
#[derive(Debug, Clone, PartialEq)]
pub struct Settling {
    /// Sphere over tube radius.
    pub lambda: f64,
    /// Cells per sphere radius.
    pub cells_per_radius: f64,
    /// Velocity at the end of the run.
    pub u_end: f64,
    /// Haberman & Sayre's terminal velocity.
    pub u_exact: f64,
    /// Added mass at the start over the displaced fluid's mass.
    pub added_mass_coefficient: f64,
    /// Relative change of U over the last tenth of the run.
    pub last_change: f64,
    /// (t, U) at every step.
    pub history: Vec<(f64, f64)>,
}

impl Settling {
    /// U_end / U_t - 1.
    pub fn rel_error(&self) -> f64 {
        self.u_end / self.u_exact - 1.0
    }
}

/// Settles a sphere of density 2 (lambda = a / R) from rest for `t_end`, `n` cells
/// across the quarter's width 0.5, steps of `dt`.
pub fn settling_sphere(lambda: f64, n: usize, t_end: f64, dt: f64) -> Result<Settling, FlowError> {
    let r_tube = 0.45;
    let a = lambda * r_tube;
    let h = 0.5 / n as f64;
    let mut grid = Grid::new_3d(n, n, 6 * n, h);
    grid.origin = [0.0, 0.0, -1.5];
    let wall = Bc::Wall { velocity: [0.0; 3] };
    let inflow = |u: f64| Bc::Inflow {
        velocity: [0.0, 0.0, -u],
        fraction: 1.0,
    };
    let bc = [
        Bc::Symmetry,
        wall,
        Bc::Symmetry,
        wall,
        Bc::Outflow,
        inflow(0.0),
    ];
    let fluid = Fluid { rho: 1.0, mu: 1.0 };
    let (sphere, tube) = (BodyId(0), BodyId(1));
    let mut s = flow::SolverBuilder::new(grid, bc, fluid)
        .control(StepControl {
            implicit_viscosity: true,
            ..Default::default()
        })
        .advection(flow::Advection::None)
        .bodies(
            vec![
                Body {
                    shape: Shape::Sphere {
                        centre: [0.0; 3],
                        radius: a,
                    },
                    velocity: [0.0; 3],
                },
                Body {
                    shape: Shape::Tube {
                        centre: [0.0; 3],
                        axis: 2,
                        radius: r_tube,
                    },
                    velocity: [0.0; 3],
                },
            ],
            5,
        )
        .build()?;
    let volume = 4.0 / 3.0 * PI * a.powi(3);
    let k = flow::cases::bodies::haberman_sayre(lambda);
    // the net weight that settles it at U_t = 1
    let force = 6.0 * PI * fluid.mu * a * k;
    let mass = 2.0 * fluid.rho * volume;
    // quarter domain: forces and masses times 4
    let added =
        |s: &mut Solver| -> Result<f64, FlowError> { Ok(4.0 * s.added_mass(sphere, Axis::Z)?[2]) };
    let m_a = added(&mut s)?;
    let (mut u, mut f0) = (0.0, 0.0);
    let mut history = vec![(0.0, 0.0)];
    let steps = (t_end / dt).round() as usize;
    for step in 1..=steps {
        // the rigid body over the step, the added mass on the left
        let u_new = u + dt * (force + f0) / (mass + m_a);
        let acc = (u_new - u) / dt;
        u = u_new;
        // the flow in the sphere's frame over the same step
        s.bc[5] = inflow(u);
        s.set_body_velocity(tube, [0.0, 0.0, -u])?;
        s.body = [0.0, 0.0, -acc];
        s.step(dt)?;
        let f_flow = 4.0 * s.body_forces([0.0; 3])[sphere.0].total()[2];
        f0 = f_flow + m_a * acc;
        history.push((step as f64 * dt, u));
    }
    let tail = history[history.len() * 9 / 10].1;
    Ok(Settling {
        lambda,
        cells_per_radius: a / h,
        u_end: u,
        u_exact: 1.0,
        added_mass_coefficient: m_a / (fluid.rho * volume),
        last_change: (u - tail).abs() / u.abs().max(1e-300),
        history,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_settling_sphere_reaches_the_terminal_velocity_of_the_steady_drag() {
        // At 2.2 cells per radius the surface drag is ~6 % off Haberman & Sayre (the
        // steady case says so at the same grid); the coupled run must settle at the
        // velocity that this grid's steady drag gives, F / drag(U = 1), to 0.5 %: that
        // isolates the coupling. (The validation case compares with Haberman & Sayre
        // at 4.3 cells per radius.)
        let r = settling_sphere(0.3, 8, 0.4, 0.004).unwrap();
        let steady = flow::cases::bodies::sphere_in_tube(0.3, 8).unwrap();
        let expected = steady.k_exact / steady.k;
        eprintln!(
            "U_end {} (steady drag: {expected}; Haberman & Sayre 1), m_a / rho V {}, last change {}",
            r.u_end, r.added_mass_coefficient, r.last_change
        );
        assert!(r.last_change < 1e-4, "{:?}", r.last_change);
        assert!(
            (r.u_end / expected - 1.0).abs() < 0.005,
            "{} vs {expected}",
            r.u_end
        );
        // the added mass of a sphere is half its displaced mass unbounded; the tube
        // adds a little
        assert!(
            r.added_mass_coefficient > 0.5 && r.added_mass_coefficient < 0.6,
            "{}",
            r.added_mass_coefficient
        );
    }
}
