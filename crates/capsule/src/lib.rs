//! # capsule: the vibro-impact capsule robot model
//!
//! Physics of a magnetically driven vibro-impact capsule resting on a viscoelastic
//! intestine wall in a partly liquid-filled tube. Every model lives in a file named
//! for what it models; the fluid touches the capsule only through the
//! [`fluid::FluidModel`] coupling interface, so a CFD solver can replace the
//! reduced-order model in [`reduced_fluid`] without changes here.
//!
//! SI units throughout (m, kg, s, N, Pa, T, A).

pub mod case;
pub mod cfd_spec;
pub mod drive;
pub mod dynamics;
pub mod fluid;
pub mod friction;
pub mod geometry;
pub mod integrator;
pub mod magnet;
pub mod pwm;
pub mod quadrature;
pub mod range_check;
pub mod reduced_fluid;
pub mod simulation;
pub mod solenoid;
pub mod summary;
pub mod validation;
pub mod wall;
