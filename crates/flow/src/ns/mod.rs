//! Incompressible Navier-Stokes on the MAC grid: projection method, second-order
//! strong-stability-preserving Runge-Kutta in time (each stage projected), central
//! conservative advection, explicit viscosity with variable viscosity, variable
//! density in the projection (beta = open / rho on faces).
//!
//!   du/dt + div(u u) = -grad(p)/rho + div(mu (grad u + grad u^T))/rho + f,  div u = 0.
//!
//! For constant viscosity the viscous term reduces to mu lap(u)/rho, which is what is
//! discretised here (the transpose term vanishes for div u = 0 when mu is constant);
//! the variable-viscosity stress form and implicit viscosity come with the two-phase
//! solver.
//!
//! Incremental projection: the predictor u* carries -dt beta grad(p^n); then
//! A phi = -div(u*)/dt is solved with the multigrid of [`crate::solve::multigrid`],
//! u = u* - dt beta grad(phi) and p^{n+1} = p^n + phi.

mod boundary;
pub mod builder;
pub mod coupling;
pub mod loads;
mod momentum_flux;
mod padded;
mod setup;
mod single_phase;
pub mod state;
mod stress;
mod stress_matrix;
mod stress_solve;
pub mod two_phase;
mod viscous;

use crate::grid::bc::Bc;
use crate::grid::{FaceFields, Grid};
use crate::solve::krylov::{NotConverged, SharedWorkspace};
use crate::solve::multigrid::{Multigrid, SolveStats};
use rayon::prelude::*;

/// Material constants of a single-phase run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fluid {
    /// Density.
    pub rho: f64,
    /// Dynamic viscosity.
    pub mu: f64,
}

/// Settings of the time stepping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepControl {
    /// Advective CFL number.
    pub cfl: f64,
    /// Fraction of the explicit viscous limit h^2 rho / (2 d mu).
    pub viscous_safety: f64,
    /// Largest time step.
    pub dt_max: f64,
    /// Relative tolerance of the pressure solve.
    pub poisson_tol: f64,
    /// Symmetric V-cycle (restriction = transpose of the prolongation) in two-phase runs.
    pub symmetric_multigrid: bool,
    /// Galerkin coarse operators P^T A P in the pressure multigrid (implies the
    /// symmetric V-cycle): fewer V-cycles at large density ratios (density ratio
    /// 1000 sphere: 9 instead of 14-15 at 64-128^3), at about twice the cost per
    /// V-cycle and a setup of about 1.5 solves, repeated as `galerkin_rebuild_every`
    /// says. Measured wall times are not better than the default's yet: 2-D dam break
    /// (64^2, 128^2) 7 instead of 10-11 iterations per solve in about the same time;
    /// 3-D column collapse (example `collapse3d`) 8.4 / 9.0 instead of 12.1 / 13.6
    /// iterations at 64 / 128^3, 10-25 % longer runs.
    pub galerkin_multigrid: bool,
    /// With `galerkin_multigrid`: most pressure solves between rebuilds of the
    /// Galerkin coarse levels. In between, a new operator replaces only the fine level
    /// (the coarse levels lag, which keeps the V-cycle a valid symmetric
    /// preconditioner, only a less exact one); a solve that needs more than two
    /// iterations beyond the one after the last rebuild triggers a rebuild. 1 rebuilds
    /// at every change.
    pub galerkin_rebuild_every: usize,
    /// Treat viscosity implicitly (backward Euler in each stage): removes the viscous
    /// step limit; first order in time for the viscous term.
    pub implicit_viscosity: bool,
    /// Time integration of the two-phase step (single-phase runs always use Heun's).
    pub scheme: TimeScheme,
}

/// How a two-phase step integrates mass and momentum in time
/// (`ns/two_phase.rs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimeScheme {
    /// Heun's (SSP-RK2): two right-hand sides, two projections, two multigrid
    /// rebuilds per step; second order for advection and tension.
    #[default]
    Heun,
    /// One stage: a forward-Euler update of mass and momentum, one projection and one
    /// multigrid rebuild per step, about half the cost. Advection and the body force
    /// are first order in time; the interface is then moved with the new velocity,
    /// as in Heun's, so surface tension is integrated semi-implicitly (symplectic
    /// Euler: stable up to the capillary limit).
    Euler,
}

impl std::str::FromStr for TimeScheme {
    type Err = String;

    /// "heun" or "euler".
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "heun" => Ok(Self::Heun),
            "euler" => Ok(Self::Euler),
            _ => Err(format!("time scheme {s:?}: expected \"heun\" or \"euler\"")),
        }
    }
}

impl Default for StepControl {
    fn default() -> Self {
        Self {
            cfl: 0.5,
            viscous_safety: 0.8,
            dt_max: f64::INFINITY,
            poisson_tol: 1e-10,
            implicit_viscosity: false,
            symmetric_multigrid: false,
            galerkin_multigrid: false,
            galerkin_rebuild_every: 10,
            scheme: TimeScheme::Heun,
        }
    }
}

/// Why a step failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlowError {
    /// The pressure solve (projection or added-mass) failed.
    #[error("pressure solve: {0}")]
    Poisson(#[from] NotConverged),
    /// The implicit viscous solve failed.
    #[error("implicit viscous solve: {0}")]
    Viscous(NotConverged),
    /// The velocity stopped being finite.
    #[error("flow diverged at t = {t:.6e}: non-finite velocity")]
    Diverged {
        /// Time.
        t: f64,
    },
    /// A setting outside its allowed range.
    #[error("invalid {what} = {value}: {allowed}")]
    Invalid {
        /// The setting.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
}

/// The single-phase solver.
pub struct Solver {
    /// Grid.
    pub grid: Grid,
    /// Boundary conditions [x-, x+, y-, y+, z-, z+].
    pub bc: [Bc; 6],
    /// Fluid.
    pub fluid: Fluid,
    /// Face velocities (x: u, y: v, z: w).
    pub vel: FaceFields,
    /// Pressure at cell centres.
    pub p: Vec<f64>,
    /// Open-area fraction of each face (1: open). Multiplies every flux.
    pub(crate) open: FaceFields,
    /// Body acceleration (e.g. gravity) [m/s^2]; replaced at every stage by
    /// `body_fn(t)` when that is set.
    pub body: [f64; 3],
    /// Time-dependent body acceleration (e.g. -A(t) in an accelerating frame),
    /// evaluated at each Runge-Kutta stage's time.
    pub body_fn: Option<std::sync::Arc<dyn Fn(f64) -> [f64; 3] + Send + Sync>>,
    /// Time.
    pub t: f64,
    /// Step control.
    pub control: StepControl,
    pub(crate) mg: Multigrid,
    /// Lagged Galerkin hierarchy: solves since its last rebuild, and the iterations of
    /// the first solve after it (None until that solve).
    mg_lag: (usize, Option<usize>),
    /// Statistics of the last pressure solve.
    pub last_solve: SolveStats,
    /// Linear solves and their iterations since the solver was built (a diagnostic for
    /// performance work; not part of the saved state).
    pub solve_counts: SolveCounts,
    /// Two-phase state (None: single phase with `fluid`).
    pub two_phase: Option<TwoPhase>,
    /// Advection scheme.
    pub advection: Advection,
    /// Embedded solid bodies (cut cells), if any.
    pub embedded: Option<crate::bodies::cut_cells::Embedded>,
    /// How the curvatures of the last two-phase step were obtained.
    pub curvature_stats: crate::interface::tension::CurvatureStats,
    /// Face densities and viscosities used by the current step.
    pub(crate) face_rho: FaceFields,
    pub(crate) face_mu: FaceFields,
    /// Open fractions of the Poisson coefficients (closed on faces inside bodies) and
    /// the cells that couple to a neighbour: geometry only, refreshed with it.
    pub(crate) poisson_open: FaceFields,
    pub(crate) active: Vec<bool>,
    /// The liquid fraction of each cell's fluid part ([`Solver::material_fraction`]).
    pub(crate) material: Vec<f64>,
    /// Vectors of the implicit viscous solves, kept between steps.
    pub(crate) krylov: SharedWorkspace,
    /// The implicit two-phase viscous solve's vectors, kept between steps.
    pub(crate) stress_scratch: stress_solve::StressScratch,
    /// The two-phase step's fields, kept between steps.
    pub(crate) two_phase_scratch: two_phase::TwoPhaseScratch,
    /// The wetting refresh's vectors, kept between steps.
    pub(crate) wetting_scratch: crate::interface::wetting::WettingScratch,
    /// The projection's vectors (divergence, right-hand side, correction), kept
    /// between steps.
    pub(crate) project_scratch: [Vec<f64>; 3],
}

/// Linear solves a solver has done and their Krylov iterations, summed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SolveCounts {
    /// Pressure solves (projections, added-mass solves).
    pub pressure_solves: usize,
    /// Their flexible-CG iterations (one V-cycle each).
    pub pressure_iterations: usize,
    /// Implicit two-phase viscous solves (two per step).
    pub viscous_solves: usize,
    /// Their CG / BiCGSTAB iterations.
    pub viscous_iterations: usize,
}

/// Two immiscible fluids: the liquid where the volume fraction is 1.
#[derive(Debug, Clone)]
pub struct TwoPhase {
    /// Liquid volume fraction, advected geometrically.
    pub vof: crate::interface::vof::Vof,
    /// Liquid properties.
    pub liquid: Fluid,
    /// Gas properties.
    pub gas: Fluid,
    /// Surface tension coefficient \[N/m\] (0: none).
    pub sigma: f64,
}

impl TwoPhase {
    /// Density of a cell or face with liquid fraction c (clamped to \[0, 1\]): the
    /// volume-weighted mean c rho_l + (1 - c) rho_g (paper Eq. 4; mass is additive).
    pub fn density(&self, c: f64) -> f64 {
        let c = c.clamp(0.0, 1.0);
        c * self.liquid.rho + (1.0 - c) * self.gas.rho
    }

    /// Viscosity of a cell or face with liquid fraction c (clamped to \[0, 1\]): the
    /// volume-weighted mean c mu_l + (1 - c) mu_g. (Where shear stress crosses the
    /// interface, at the edges of the stress operator, the cells' viscosities are
    /// combined harmonically instead: [`edge_viscosity`].) Within [`PURE`] of 0 or 1
    /// the phase's own: the transport leaves round-off in the fractions of cells far
    /// from the interface, and a viscosity that changes in its last bits there made
    /// the implicit solve re-assemble those rows at every step.
    pub fn viscosity(&self, c: f64) -> f64 {
        let c = c.clamp(0.0, 1.0);
        if c >= 1.0 - PURE {
            return self.liquid.mu;
        }
        if c <= PURE {
            return self.gas.mu;
        }
        c * self.liquid.mu + (1.0 - c) * self.gas.mu
    }
}

/// How close to 0 or 1 a liquid fraction is taken as a pure phase's for its
/// viscosity ([`TwoPhase::viscosity`]): far above the transport's round-off (1e-15),
/// far below any fraction that means liquid.
pub const PURE: f64 = 1e-12;

/// Viscosity on an edge of the stress operator from the four cells around it: their
/// harmonic mean 4 / sum(1 / mu_i), exact for a layered shear flow across an
/// interface (the shear stress is continuous, the shear rates of the layers add). The
/// arithmetic mean carried liquid-like viscosity into thin gas layers next to the
/// interface: Hysing's test case 2 rose too slowly (y_c(3) 1.107 instead of 1.121 at
/// 40 cells per unit), and the parasitic currents of a drop at viscosity ratio 3e4
/// decayed more slowly (experiments in docs/status-history.md). Equal viscosities give
/// themselves exactly; a zero one gives zero.
#[inline]
pub fn edge_viscosity(m: [f64; 4]) -> f64 {
    if m[1] == m[0] && m[2] == m[0] && m[3] == m[0] {
        return m[0];
    }
    if m.iter().any(|&x| x <= 0.0) {
        return 0.0;
    }
    4.0 / (1.0 / m[0] + 1.0 / m[1] + 1.0 / m[2] + 1.0 / m[3])
}

/// Discretisation of the advective term.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Advection {
    /// Second-order central, conservative form (single phase, cell Reynolds < 2).
    Central,
    /// First-order upwind, advective form: robust across density jumps.
    Upwind,
    /// No advective term: Stokes flow (the Re -> 0 limit of the validation cases).
    None,
}

impl Solver {
    /// A solver at rest.
    pub fn new(grid: Grid, bc: [Bc; 6], fluid: Fluid) -> Self {
        let open = FaceFields::filled(&grid, 1.0);
        let face_rho = FaceFields::filled(&grid, fluid.rho);
        let face_mu = FaceFields::filled(&grid, fluid.mu);
        let mg = Self::build_mg(&grid, &bc, &open, &face_rho);
        let mut s = Self {
            grid,
            bc,
            fluid,
            vel: FaceFields::filled(&grid, 0.0),
            p: vec![0.0; grid.cells()],
            open,
            body: [0.0; 3],
            t: 0.0,
            control: StepControl::default(),
            mg,
            mg_lag: (0, None),
            last_solve: SolveStats::default(),
            solve_counts: SolveCounts::default(),
            two_phase: None,
            advection: Advection::Central,
            face_rho,
            face_mu,
            curvature_stats: Default::default(),
            body_fn: None,
            embedded: None,
            krylov: SharedWorkspace::default(),
            stress_scratch: Default::default(),
            two_phase_scratch: Default::default(),
            wetting_scratch: Default::default(),
            project_scratch: Default::default(),
            poisson_open: FaceFields::default(),
            active: Vec::new(),
            material: Vec::new(),
        };
        s.refresh_geometry();
        s.apply_normal_bc();
        s
    }

    pub(crate) fn dims(&self) -> usize {
        if self.grid.is_2d() {
            2
        } else {
            3
        }
    }

    pub(crate) fn n(&self) -> [usize; 3] {
        [self.grid.nx, self.grid.ny, self.grid.nz]
    }

    /// Face-array index of component a at face index idx (idx[a] in 0..=n[a]).
    #[inline]
    pub(crate) fn fi(n: &[usize; 3], a: usize, idx: [usize; 3]) -> usize {
        match a {
            0 => idx[0] + (n[0] + 1) * (idx[1] + n[1] * idx[2]),
            1 => idx[0] + n[0] * (idx[1] + (n[1] + 1) * idx[2]),
            _ => idx[0] + n[0] * (idx[1] + n[1] * idx[2]),
        }
    }

    pub(crate) fn comp(v: &FaceFields, a: usize) -> &[f64] {
        match a {
            0 => &v.x,
            1 => &v.y,
            _ => &v.z,
        }
    }

    /// Runs `f(a, idx, value)` on every face of every component of `out`, in parallel
    /// over rows (tasks of at least `solve::par::min_rows` rows). The one loop over
    /// faces that the momentum right-hand side, the viscous operator and the projection
    /// share.
    pub(crate) fn for_each_face(
        &self,
        out: &mut FaceFields,
        f: impl Fn(usize, [usize; 3], &mut f64) + Sync,
    ) {
        let n = self.n();
        for a in 0..self.dims() {
            let mut nf = n;
            nf[a] += 1;
            let buf: &mut Vec<f64> = match a {
                0 => &mut out.x,
                1 => &mut out.y,
                _ => &mut out.z,
            };
            crate::solve::par::rows_mut(buf, nf[0]).for_each(|(row, chunk)| {
                let (j, k) = (row % nf[1], row / nf[1]);
                for (i, o) in chunk.iter_mut().enumerate() {
                    f(a, [i, j, k], o);
                }
            });
        }
    }

    /// How far the liquid in a cut cell's open part leaves [0, the open part's volume],
    /// as a fraction of a cell (the largest over the grid), and that cell's index: the
    /// liquid is the cell's fraction less its solid part's ghost liquid
    /// ([`crate::interface::vof::Vof::solid_part`]). A transport that respects the open
    /// parts keeps it at round-off. (0, 0) without two phases or embedded bodies.
    pub fn open_part_excess(&self) -> (f64, usize) {
        let (Some(tp), Some(e)) = (&self.two_phase, &self.embedded) else {
            return (0.0, 0);
        };
        let mut out = (0.0f64, 0);
        for (i, (c, open)) in tp.vof.c.iter().zip(&e.fractions.cell).enumerate() {
            let liquid = c - tp.vof.solid_part.get(i).copied().unwrap_or(0.0);
            let over = (-liquid).max(liquid - open);
            if over > out.0 {
                out = (over, i);
            }
        }
        out
    }

    /// Largest |u| over every face velocity component.
    pub fn max_face_speed(&self) -> f64 {
        self.vel
            .x
            .iter()
            .chain(&self.vel.y)
            .chain(&self.vel.z)
            .fold(0.0f64, |m, v| m.max(v.abs()))
    }

    pub(crate) fn axpy(a: &FaceFields, s: f64, b: &FaceFields) -> FaceFields {
        let f = |x: &Vec<f64>, y: &Vec<f64>| x.iter().zip(y).map(|(p, q)| p + s * q).collect();
        FaceFields {
            x: f(&a.x, &b.x),
            y: f(&a.y, &b.y),
            z: f(&a.z, &b.z),
        }
    }

    /// Advances one step of size dt (SSP-RK2, both stages projected; a two-phase run
    /// with [`TimeScheme::Euler`] takes the first stage only). Called from
    /// outside rayon's pool it runs on a pool thread ([`crate::solve::par::on_workers`]).
    /// Consecutive steps should be of similar length: to reach a given time, take
    /// [`Solver::step_within`]'s equal steps rather than stable steps and a short
    /// remainder (the projection is incremental; see there).
    pub fn step(&mut self, dt: f64) -> Result<(), FlowError> {
        crate::solve::par::on_workers(|| self.step_on_workers(dt))
    }

    /// [`Solver::step`], on a worker thread of the pool.
    fn step_on_workers(&mut self, dt: f64) -> Result<(), FlowError> {
        if self.two_phase.is_some() {
            self.refresh_wetting();
            self.step_two_phase(dt)?;
            if let Some(tp) = &mut self.two_phase {
                tp.vof.advect(&self.vel, &self.open, dt);
            }
            self.refresh_wetting();
            self.update_properties();
            return Ok(());
        }
        let v0 = self.vel.clone();
        self.body_at(self.t);
        let mut v1 = Self::axpy(&v0, dt, &self.rhs(&v0));
        self.subtract_gradient(&mut v1, &self.p, dt);
        self.apply_normal_bc_to(&mut v1);
        if self.control.implicit_viscosity {
            self.implicit_viscous(&mut v1, dt)?;
            // the solve leaves periodic copies and outflow faces stale
            self.apply_normal_bc_to(&mut v1);
        }
        self.project(&mut v1, dt)?;
        self.apply_normal_bc_to(&mut v1);
        self.body_at(self.t + dt);
        let mut v2 = Self::axpy(&v1, dt, &self.rhs(&v1));
        self.subtract_gradient(&mut v2, &self.p, dt);
        self.apply_normal_bc_to(&mut v2);
        if self.control.implicit_viscosity {
            self.implicit_viscous(&mut v2, dt)?;
            // the solve leaves periodic copies and outflow faces stale
            self.apply_normal_bc_to(&mut v2);
        }
        self.project(&mut v2, dt)?;
        let mut v = Self::axpy(&v0, 1.0, &v2);
        for x in v.x.iter_mut().chain(v.y.iter_mut()).chain(v.z.iter_mut()) {
            *x *= 0.5;
        }
        self.accept(v, dt)
    }

    /// Ends a step: boundary values, a finiteness check, the new velocity and time.
    pub(crate) fn accept(&mut self, mut v: FaceFields, dt: f64) -> Result<(), FlowError> {
        self.accept_in_place(&mut v, dt)
    }

    /// [`Solver::accept`] swapping `v` with the velocity (v then holds the old one).
    pub(crate) fn accept_in_place(&mut self, v: &mut FaceFields, dt: f64) -> Result<(), FlowError> {
        self.apply_normal_bc_to(v);
        if v.values().any(|x| !x.is_finite()) {
            return Err(FlowError::Diverged { t: self.t });
        }
        std::mem::swap(&mut self.vel, v);
        self.t += dt;
        Ok(())
    }

    /// Sets `body` from `body_fn` at time t (no-op without one).
    pub(crate) fn body_at(&mut self, t: f64) {
        if let Some(f) = &self.body_fn {
            self.body = f(t);
        }
    }

    /// Largest |div u| over the cells.
    pub fn max_divergence(&self) -> f64 {
        self.divergence(&self.vel)
            .iter()
            .fold(0.0, |m, d| m.max(d.abs()))
    }
}

/// Test sides of every kind the stencils treat apart: moving walls (each velocity
/// component different), `third` on the low y side, and along x either periodic or a
/// wall facing a pool at height `pool`.
#[cfg(test)]
pub(crate) fn mixed_sides(periodic_x: bool, third: Bc, pool: f64) -> [Bc; 6] {
    let wall = |v: f64| Bc::Wall {
        velocity: [v, -0.5 * v, 0.25 * v],
    };
    let mut bc = [
        wall(0.3),
        wall(-0.2),
        third,
        wall(1.0),
        wall(0.5),
        wall(0.7),
    ];
    if periodic_x {
        bc[0] = Bc::Periodic;
        bc[1] = Bc::Periodic;
    } else {
        bc[1] = Bc::Pool {
            velocity: [0.1, 0.0, 0.0],
            surface: pool,
        };
    }
    bc
}

#[cfg(test)]
mod tests {
    use super::{Fluid, TwoPhase, PURE};
    use crate::interface::vof::Vof;

    /// A fraction within `PURE` of 0 or 1 has its phase's viscosity to the bit (the
    /// implicit solve keeps those rows), and beyond it the volume-weighted mean.
    #[test]
    fn a_fraction_at_round_off_from_pure_has_the_phases_viscosity() {
        let tp = TwoPhase {
            vof: Vof::new(
                crate::Grid::new_2d(2, 2, 1.0),
                [crate::Bc::Periodic; 6],
                vec![0.0; 4],
            ),
            liquid: Fluid {
                rho: 1000.0,
                mu: 10.0,
            },
            gas: Fluid {
                rho: 100.0,
                mu: 1.0,
            },
            sigma: 0.0,
        };
        for c in [1.0, 1.0 - 1e-16, 1.0 - 0.5 * PURE, 1.0 + 1e-15] {
            assert_eq!(tp.viscosity(c).to_bits(), 10.0f64.to_bits(), "{c}");
        }
        for c in [0.0, 1e-16, 0.5 * PURE, -1e-15] {
            assert_eq!(tp.viscosity(c).to_bits(), 1.0f64.to_bits(), "{c}");
        }
        for c in [1e-9, 0.5, 1.0 - 1e-9] {
            let mean = c * 10.0 + (1.0 - c) * 1.0;
            assert_eq!(tp.viscosity(c), mean, "{c}");
            assert!(tp.viscosity(c) != 1.0 && tp.viscosity(c) != 10.0);
        }
    }
}
