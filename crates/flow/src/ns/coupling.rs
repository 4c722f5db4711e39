//! The seams a rigid-body coupling needs (the flow solver knows nothing about what
//! moves its bodies): typed body ids, setting a body's velocity, the added mass from
//! the pressure of a unit acceleration, the flux through a cross-section, and the
//! zero-net-flux superposition of two linear runs.
//!
//! **Added mass.** Started impulsively from rest, a body that reaches velocity U in dt
//! sets the fluid in motion through the projection alone: the pressure of the step
//! solves div(beta grad p) = div(u*) / dt with u* = 0 in the fluid and U on the body,
//! so p is linear in U / dt and its force is F = -M_a U / dt, with M_a the added-mass
//! tensor on the current density field (inviscid: viscous stresses need time to act).
//! [`Solver::added_mass`] does this one projection on a copy of what it changes and
//! restores the state, so a coupled integrator can refresh M_a as the interface moves.
//!
//! **Zero net flux.** In a tube made periodic along its axis, a body moving at U drives a
//! flux Q_U; closed tube ends (or an undisturbed pool far away) allow none besides the
//! displaced volume. Stokes flow is linear, so the run with the body moving and no
//! driving gradient (flux Q_U, force F_U) and a run with the body at rest under a unit
//! body force along the axis (Q_1, F_1) superpose: the gradient G with
//! Q_U + G Q_1 = Q_target gives the force F_U + G F_1 plus the pressure gradient's push
//! on the body's volume, G V ([`zero_net_flux`]).

use super::{FlowError, Solver};
use crate::grid::{Axis, FaceFields};

/// Index of an embedded body, in the order the bodies were given to
/// [`Solver::set_embedded`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BodyId(pub usize);

/// One linear run of a periodic tube: the flux through a cross-section and the axial
/// force on a body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearRun {
    /// Volume flux along the axis [m^3/s in 3-D, m^2/s in 2-D].
    pub flux: f64,
    /// Axial force on the body [N in 3-D, N/m in 2-D].
    pub force: f64,
}

/// The zero-net-flux superposition: from a run with the body moving (`moving`) and a run
/// with the body at rest under a unit axial body force per unit mass density (`unit`),
/// the multiple G of the unit forcing that brings the flux to `target` and the body's
/// axial force then, F = F_U + G F_1 + G rho V (the forcing acts on the displaced
/// volume `displaced` [m^3, or m^2 in 2-D] with density `rho` as on the fluid).
/// Returns (G, F). Errors if the unit run carries no flux.
pub fn zero_net_flux(
    moving: LinearRun,
    unit: LinearRun,
    target: f64,
    rho: f64,
    displaced: f64,
) -> Result<(f64, f64), FlowError> {
    if unit.flux == 0.0 || !unit.flux.is_finite() {
        return Err(FlowError::Invalid {
            what: "flux of the unit-forcing run",
            value: unit.flux,
            allowed: "nonzero and finite (the forcing must drive a flux)",
        });
    }
    let g = (target - moving.flux) / unit.flux;
    Ok((g, moving.force + g * unit.force + g * rho * displaced))
}

impl Solver {
    fn body_index(&self, id: BodyId) -> Result<usize, FlowError> {
        let n = self.embedded.as_ref().map_or(0, |e| e.bodies.len());
        if id.0 < n {
            Ok(id.0)
        } else {
            Err(FlowError::Invalid {
                what: "body id",
                value: id.0 as f64,
                allowed: "below the number of embedded bodies (set_embedded first)",
            })
        }
    }

    /// The rigid velocity of body `id` \[m/s\].
    pub fn body_velocity(&self, id: BodyId) -> Result<[f64; 3], FlowError> {
        let b = self.body_index(id)?;
        Ok(self
            .embedded
            .as_ref()
            .map_or([0.0; 3], |e| e.bodies[b].velocity))
    }

    /// Sets the rigid velocity of body `id` \[m/s\]: the faces inside it take it at once;
    /// the no-slip walls of the viscous stencils and the moving-surface flux of the
    /// divergence read it from the next step on. The geometry does not move (in the
    /// body's frame the walls slide along themselves).
    pub fn set_body_velocity(&mut self, id: BodyId, velocity: [f64; 3]) -> Result<(), FlowError> {
        let b = self.body_index(id)?;
        if velocity.iter().any(|v| !v.is_finite()) {
            return Err(FlowError::Invalid {
                what: "body velocity [m/s]",
                value: velocity
                    .iter()
                    .copied()
                    .find(|v| !v.is_finite())
                    .unwrap_or(f64::NAN),
                allowed: "finite",
            });
        }
        if let Some(e) = &mut self.embedded {
            e.bodies[b].velocity = velocity;
        }
        let mut v = std::mem::take(&mut self.vel);
        self.reset_inside_faces(&mut v);
        self.vel = v;
        Ok(())
    }

    /// Column `axis` of the added-mass tensor of body `id` [kg in 3-D, kg/m in 2-D]:
    /// minus the pressure force on the body per unit acceleration along `axis`, from one
    /// projection of an impulsive start on the current density field, every other body
    /// and every domain wall at rest. The solver's state (velocity, pressure, body
    /// velocities, solve statistics) is restored.
    pub fn added_mass(&mut self, id: BodyId, axis: Axis) -> Result<[f64; 3], FlowError> {
        self.added_mass_pressures(id, axis).map(|(m, _)| m)
    }

    /// [`Solver::added_mass`] and the surface pressure of the unit acceleration at each
    /// piece of the bodies' surface (the order of [`crate::bodies::cut_cells::Embedded::pieces`])
    /// [Pa per m/s^2]: an acceleration change da adds da times it to the surface
    /// pressure at once (the inviscid short-time response), which a coupling uses for
    /// the pressure peaks of impacts shorter than its interval.
    pub fn added_mass_pressures(
        &mut self,
        id: BodyId,
        axis: Axis,
    ) -> Result<([f64; 3], Vec<f64>), FlowError> {
        let b = self.body_index(id)?;
        let Some(e) = &self.embedded else {
            unreachable!("body_index checked the bodies")
        };
        let saved_bodies: Vec<[f64; 3]> = e.bodies.iter().map(|x| x.velocity).collect();
        let saved_bc = self.bc;
        let saved_p = std::mem::take(&mut self.p);
        let saved_vel = std::mem::take(&mut self.vel);
        let saved_stats = self.last_solve.clone();
        let saved_lag = self.mg_lag;
        // unit velocity change over a unit step: F = -M_a (1 / 1)
        if let Some(e) = &mut self.embedded {
            for (i, body) in e.bodies.iter_mut().enumerate() {
                body.velocity = [0.0; 3];
                if i == b {
                    body.velocity[axis as usize] = 1.0;
                }
            }
        }
        self.bc = self.homogeneous_bc();
        self.p = vec![0.0; self.grid.cells()];
        let mut v = FaceFields::filled(&self.grid, 0.0);
        self.apply_normal_bc_to(&mut v);
        let result = self.project(&mut v, 1.0).map(|()| {
            self.vel = v;
            let (forces, pressures) = self.body_loads([0.0; 3]);
            let f = forces[b].pressure;
            ([-f[0], -f[1], -f[2]], pressures)
        });
        if let Some(e) = &mut self.embedded {
            for (body, v) in e.bodies.iter_mut().zip(&saved_bodies) {
                body.velocity = *v;
            }
        }
        self.bc = saved_bc;
        self.p = saved_p;
        self.vel = saved_vel;
        self.last_solve = saved_stats;
        self.mg_lag = saved_lag;
        result
    }

    /// Volume flux through the cross-section of faces normal to `axis` at face index
    /// `index` (0 ..= cells along it): sum of open fraction x velocity x face area
    /// [m^3/s in 3-D, m^2/s in 2-D: the 2-D face area is h].
    pub fn flux_through(&self, axis: Axis, index: usize) -> Result<f64, FlowError> {
        let n = self.n();
        let a = axis as usize;
        if a >= self.dims() || index > n[a] {
            return Err(FlowError::Invalid {
                what: "cross-section face index",
                value: index as f64,
                allowed: "0 ..= the cells along an axis of the grid",
            });
        }
        let h = self.grid.h;
        let area = if self.grid.is_2d() { h } else { h * h };
        let (t1, t2) = ((a + 1) % 3, (a + 2) % 3);
        let mut q = 0.0;
        for s2 in 0..n[t2] {
            for s1 in 0..n[t1] {
                let mut idx = [0; 3];
                idx[a] = index;
                idx[t1] = s1;
                idx[t2] = s2;
                let f = Self::fi(&n, a, idx);
                q += Self::comp(&self.open, a)[f] * Self::comp(&self.vel, a)[f] * area;
            }
        }
        Ok(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bodies::shapes::Shape;
    use crate::bodies::Body;
    use crate::grid::bc::Bc;
    use crate::grid::Grid;
    use crate::ns::Fluid;

    fn sphere_in_box(n: usize) -> Solver {
        let grid = Grid::new_3d(n, n, n, 1.0 / n as f64);
        let wall = Bc::Wall { velocity: [0.0; 3] };
        let mut s = Solver::new(grid, [wall; 6], Fluid { rho: 1.0, mu: 0.0 });
        s.control.poisson_tol = 1e-12;
        s.set_embedded(
            vec![Body {
                shape: Shape::Sphere {
                    centre: [0.5; 3],
                    radius: 0.125,
                },
                velocity: [0.0; 3],
            }],
            5,
        );
        s
    }

    #[test]
    fn added_mass_matches_the_impulsive_start_and_restores_the_state() {
        // The same sphere and box as `cases::bodies::added_mass(16, 8.0)`: the
        // coefficient m_a / (rho V) must agree, the off-axis forces vanish by symmetry,
        // and the state must come back bit for bit.
        let mut s = sphere_in_box(16);
        s.set_body_velocity(BodyId(0), [0.3, 0.0, 0.0]).unwrap();
        let (p0, v0) = (s.p.clone(), s.vel.clone());
        let m = s.added_mass(BodyId(0), Axis::X).unwrap();
        let volume = 4.0 / 3.0 * std::f64::consts::PI * 0.125f64.powi(3);
        let reference = crate::cases::bodies::added_mass(16, 8.0)
            .unwrap()
            .coefficient;
        assert!(
            (m[0] / volume - reference).abs() < 1e-9,
            "{} vs {reference}",
            m[0] / volume
        );
        assert!(
            m[1].abs() < 1e-9 * m[0] && m[2].abs() < 1e-9 * m[0],
            "{m:?}"
        );
        assert_eq!(s.p, p0);
        assert_eq!(s.vel, v0);
        assert_eq!(s.body_velocity(BodyId(0)).unwrap(), [0.3, 0.0, 0.0]);
        // an axis by symmetry gives the same value
        let mz = s.added_mass(BodyId(0), Axis::Z).unwrap();
        assert!((mz[2] - m[0]).abs() < 1e-6 * m[0], "{} vs {}", mz[2], m[0]);
    }

    #[test]
    fn body_ids_and_velocities_are_checked() {
        let mut s = sphere_in_box(8);
        assert!(s.set_body_velocity(BodyId(1), [1.0, 0.0, 0.0]).is_err());
        assert!(s.added_mass(BodyId(3), Axis::X).is_err());
        assert!(s
            .set_body_velocity(BodyId(0), [f64::NAN, 0.0, 0.0])
            .is_err());
        assert!(s.flux_through(Axis::X, 9).is_err());
        // faces inside the body take its velocity at once
        s.set_body_velocity(BodyId(0), [0.0, 0.0, 2.0]).unwrap();
        let g = s.grid;
        assert_eq!(s.vel.z[g.fz(4, 4, 4)], 2.0);
        assert!(zero_net_flux(
            LinearRun {
                flux: 1.0,
                force: 0.0
            },
            LinearRun {
                flux: 0.0,
                force: 1.0
            },
            0.0,
            1.0,
            1.0
        )
        .is_err());
    }
}
