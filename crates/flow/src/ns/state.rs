//! Saving and restoring a run: everything a step reads that earlier steps wrote, so
//! that a solver rebuilt from the same set-up and given a saved [`FlowState`] goes on
//! with the same bits as the one that saved it (checkpoints of long runs).
//!
//! Saved: time, velocity, pressure (the next solve's starting guess), liquid fraction
//! with its ghost liquid (and the ghost's share of each cut cell, and the band's
//! continuation beyond the sides) and the VOF's sweep
//! order, the domain sides (their velocities
//! may change during a run), the body force, the bodies' velocities and the Galerkin
//! lag, the implicit viscous solve's warm starts. Rebuilt on restore: the face
//! densities and viscosities and the material fractions (functions of the liquid
//! fraction), the pressure multigrid. Not saved: the set-up itself (grid, fluids,
//! bodies' shapes, step control): restore into a solver built the same way.

use super::{FlowError, Solver};
use crate::grid::bc::Bc;
use crate::grid::FaceFields;

/// The evolving state of a [`Solver`] (SI units).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FlowState {
    /// Time \[s\].
    pub t: f64,
    /// Face velocities \[m/s\].
    pub vel: FaceFields,
    /// Cell pressures \[Pa\].
    pub p: Vec<f64>,
    /// Liquid fraction per cell (two-phase runs).
    pub c: Option<Vec<f64>>,
    /// The ghost liquid's share of each cell next to a body (two-phase runs).
    pub solid_part: Vec<f64>,
    /// The ghost liquid of the wetting band continued beyond the domain's sides (its
    /// storage over the grid grown by a few cells: NaN far solid, infinite where no band
    /// continues). A field added in session 22 (`capsim`'s checkpoint version 4).
    #[serde(default)]
    pub solid_beyond: Vec<f64>,
    /// VOF steps taken (sets the order of the directional sweeps).
    pub vof_steps: usize,
    /// Liquid volume in through the sides so far (see `Vof::boundary_inflow`).
    pub vof_inflow: f64,
    /// Domain sides.
    pub bc: [Bc; 6],
    /// Body force per unit mass \[m/s^2\].
    pub body: [f64; 3],
    /// Velocity of each embedded body \[m/s\].
    pub body_velocities: Vec<[f64; 3]>,
    /// Galerkin lag: solves since the last rebuild, iterations after it.
    pub mg_lag: (usize, Option<usize>),
    /// Iterations of the last pressure solve (the Galerkin rebuild test reads it).
    pub last_iterations: usize,
    /// The implicit viscous solve's warm starts: per stage, the last correction and
    /// its step \[s\] (empty: both stages start cold). A field added in session 17: a
    /// state saved in a binary format before it does not read back (`capsim` refuses such
    /// checkpoints by their version).
    #[serde(default)]
    pub stress_warm: Vec<(f64, Vec<f64>)>,
}

impl Solver {
    /// The run's state now.
    pub fn state(&self) -> FlowState {
        FlowState {
            t: self.t,
            vel: self.vel.clone(),
            p: self.p.clone(),
            c: self.two_phase.as_ref().map(|tp| tp.vof.c.clone()),
            solid_part: self
                .two_phase
                .as_ref()
                .map_or(Vec::new(), |tp| tp.vof.solid_part.clone()),
            solid_beyond: self
                .two_phase
                .as_ref()
                .map_or(Vec::new(), |tp| tp.vof.outside.clone()),
            vof_steps: self.two_phase.as_ref().map_or(0, |tp| tp.vof.steps),
            vof_inflow: self
                .two_phase
                .as_ref()
                .map_or(0.0, |tp| tp.vof.boundary_inflow),
            bc: self.bc,
            body: self.body,
            body_velocities: self.embedded.as_ref().map_or(Vec::new(), |e| {
                e.bodies.iter().map(|b| b.velocity).collect()
            }),
            mg_lag: self.mg_lag,
            last_iterations: self.last_solve.iterations,
            stress_warm: self.stress_scratch.warm.to_vec(),
        }
    }

    /// Restores a state saved by [`Solver::state`] from a solver built the same way.
    /// Errors if the sizes or the kinds of the sides do not match.
    pub fn restore(&mut self, st: &FlowState) -> Result<(), FlowError> {
        let bad = |what: &'static str, v: usize| FlowError::Invalid {
            what,
            value: v as f64,
            allowed: "as in the solver that saved the state (same grid, phases, bodies, sides)",
        };
        if st.p.len() != self.p.len()
            || st.vel.x.len() != self.vel.x.len()
            || st.vel.y.len() != self.vel.y.len()
            || st.vel.z.len() != self.vel.z.len()
        {
            return Err(bad("saved field length", st.p.len()));
        }
        let nb = self.embedded.as_ref().map_or(0, |e| e.bodies.len());
        if st.body_velocities.len() != nb {
            return Err(bad("saved bodies", st.body_velocities.len()));
        }
        for (a, b) in st.bc.iter().zip(&self.bc) {
            if std::mem::discriminant(a) != std::mem::discriminant(b) {
                return Err(bad("saved side kind", 0));
            }
        }
        match (&mut self.two_phase, &st.c) {
            (Some(tp), Some(c))
                if c.len() == tp.vof.c.len() && st.solid_part.len() == tp.vof.solid_part.len() =>
            {
                tp.vof.c.clone_from(c);
                tp.vof.solid_part.clone_from(&st.solid_part);
                tp.vof.outside.clone_from(&st.solid_beyond);
                tp.vof.steps = st.vof_steps;
                tp.vof.boundary_inflow = st.vof_inflow;
                tp.vof.bc = st.bc;
            }
            (None, None) => {}
            _ => {
                return Err(bad(
                    "saved liquid fraction",
                    st.c.as_ref().map_or(0, Vec::len),
                ))
            }
        }
        self.t = st.t;
        self.vel.clone_from(&st.vel);
        self.p.clone_from(&st.p);
        self.bc = st.bc;
        self.body = st.body;
        if let Some(e) = &mut self.embedded {
            for (b, v) in e.bodies.iter_mut().zip(&st.body_velocities) {
                b.velocity = *v;
            }
        }
        self.mg_lag = st.mg_lag;
        self.last_solve.iterations = st.last_iterations;
        self.stress_scratch.warm = match st.stress_warm.as_slice() {
            [a, b] => [a.clone(), b.clone()],
            _ => Default::default(),
        };
        self.update_properties();
        self.rebuild_mg();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::bodies::{shapes::Shape, Body};
    use crate::cases::sloshing::SloshingSetup;
    use crate::{Bc, Fluid, Grid, Solver};

    /// A drop on an embedded disc with a 60 degree contact line (2-D, 24 cells, water
    /// and air properties scaled to unit size): the wetting refresh's small-cell
    /// exchange works at every step.
    fn drop_on_a_disc() -> Solver {
        let g = Grid::new_2d(24, 24, 1.0 / 24.0);
        let wall = Bc::Wall { velocity: [0.0; 3] };
        let mut s = Solver::new(
            g,
            [Bc::Symmetry, wall, wall, wall, Bc::Periodic, Bc::Periodic],
            Fluid { rho: 1.0, mu: 0.05 },
        );
        s.control.implicit_viscosity = true;
        let c = crate::interface::vof::Vof::fill(&g, 4, &|p| {
            (p[0] * p[0] + (p[1] - 0.45).powi(2)).sqrt() < 0.25
        });
        s.set_two_phase(
            c,
            Fluid { rho: 1.0, mu: 0.05 },
            Fluid { rho: 0.1, mu: 0.01 },
        );
        s.set_surface_tension(1.0);
        s.set_embedded(
            vec![Body {
                shape: Shape::Sphere {
                    centre: [0.0, 0.013, 0.0],
                    radius: 0.4,
                },
                velocity: [0.0; 3],
            }],
            4,
        );
        s.set_body_contact_angle(0, 60.0).unwrap();
        s
    }

    /// With a moving contact line on a body (the wetting refresh's ghosts, the small
    /// cut cells' exchange, the band continued beyond the sides) a resumed run takes
    /// the same bits.
    #[test]
    fn a_restored_drop_on_a_body_goes_on_with_the_same_bits() {
        let mut a = drop_on_a_disc();
        for _ in 0..4 {
            a.step(1e-3).unwrap();
        }
        let saved = a.state();
        for _ in 0..4 {
            a.step(1e-3).unwrap();
        }
        let resume = |st: &super::FlowState| {
            let mut b = drop_on_a_disc();
            b.restore(st).unwrap();
            for _ in 0..4 {
                b.step(1e-3).unwrap();
            }
            b.state()
        };
        // (compared as printed: the band's far solid beyond the sides is NaN, which
        // `==` never equals; f64's Debug form tells every other pair of bits apart)
        let bits = |st: &super::FlowState| format!("{st:?}");
        assert_eq!(bits(&a.state()), bits(&resume(&saved)));
    }

    #[test]
    fn a_restored_solver_goes_on_with_the_same_bits() {
        // the pulsed tank with its embedded disc: two-phase, surface tension, a body,
        // implicit stress, a time-dependent body force
        let setup = SloshingSetup {
            cells: 16,
            t_end: 0.01,
            body: Some((5.5e-3, 2e-3)),
            ..Default::default()
        };
        let (mut a, dt) = crate::cases::sloshing::solver_for(&setup).unwrap();
        for _ in 0..5 {
            a.step(dt).unwrap();
        }
        let saved = a.state();
        for _ in 0..5 {
            a.step(dt).unwrap();
        }
        let (mut b, _) = crate::cases::sloshing::solver_for(&setup).unwrap();
        b.restore(&saved).unwrap();
        for _ in 0..5 {
            b.step(dt).unwrap();
        }
        assert_eq!(a.state(), b.state());
        // a state from another set-up is refused
        let (mut c, _) =
            crate::cases::sloshing::solver_for(&SloshingSetup { cells: 8, ..setup }).unwrap();
        assert!(c.restore(&saved).is_err());
    }
}
