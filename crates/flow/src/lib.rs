//! # flow: incompressible two-phase flow on uniform Cartesian grids
//!
//! A general solver: it knows nothing about capsules. The folders are the concerns,
//! each depending only on those listed before it:
//!
//! - [`grid`]: the MAC grid, index conventions, face fields, boundary conditions, PLIC
//!   cell geometry.
//! - [`solve`]: linear solvers (multigrid for the variable-coefficient Poisson and
//!   Helmholtz problems, Krylov methods) and deterministic parallel helpers.
//! - [`interface`]: volume of fluid, surface tension, contact angles on bodies.
//! - [`bodies`]: embedded solids as geometry (shapes, cut cells).
//! - [`ns`]: the Navier-Stokes solver: state and set-up, single- and two-phase steps,
//!   viscous solves, loads on bodies.
//! - [`vtk`]: fields and surfaces for ParaView.
//! - [`cases`]: the validation cases (used by the tests, `capsim validate` and the
//!   examples).
//!
//! SI units are not assumed: the solver is dimensionally consistent in any units.

pub mod bodies;
pub mod cases;
pub mod grid;
pub mod interface;
pub mod ns;
pub mod solve;
pub mod vtk;

pub use bodies::shapes::Shape;
pub use bodies::Body;
pub use grid::bc::Bc;
pub use grid::{Axis, FaceFields, Grid};
pub use ns::builder::{PressureCycle, SolverBuilder};
pub use ns::coupling::BodyId;
pub use ns::{Advection, FlowError, Fluid, SolveCounts, Solver, StepControl, TimeScheme};
