//! # flow: incompressible flow on uniform Cartesian grids
//!
//! A general solver: it knows nothing about capsules. Staggered (MAC) layout
//! ([`grid`]), face coefficients that carry open-area fractions, and a geometric
//! multigrid-preconditioned CG for the variable-coefficient Poisson and Helmholtz
//! problems of the projection and implicit viscosity ([`multigrid`]).
//!
//! SI units are not assumed: the solver is dimensionally consistent in any units.

pub mod bc;
pub mod cases;
pub mod embedded;
pub mod galerkin;
pub mod grid;
pub mod multigrid;
pub mod ns;
pub mod plic;
pub mod shapes;
pub mod tension;
pub mod two_phase;
pub mod vof;
pub mod vtk;
pub mod wetting;
