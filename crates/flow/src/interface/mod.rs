//! The gas-liquid interface: the volume fraction and its geometric advection
//! ([`vof`]), the fractions read beyond the grid (`fractions`), curvature and the
//! surface-tension face force ([`tension`]), and the
//! contact angle on embedded surfaces ([`wetting`]). Reads the grid and the bodies'
//! geometry; knows nothing of the flow solver's state.

pub(crate) mod fractions;
pub mod gravity;
pub mod tension;
pub mod vof;
pub mod wetting;
