//! `coupling`: the capsule's fluid from the flow solver.
//!
//! The flow crate knows nothing about capsules and the capsule crate nothing about
//! grids; this crate joins them behind the one interface the capsule model has for its
//! fluid, [`capsule::fluid::FluidModel`]. [`domain`] lays the capsule's frame out on
//! the grid; [`cfd_fluid`] advances the flow with the shell's motion and reads back the
//! force, the added mass and the surface pressure.

pub mod cfd_fluid;
pub mod domain;

pub use cfd_fluid::{CfdFluid, CfdStats};
pub use domain::{CfdSettings, Layout, TubeProblem};

use capsule::case::{Case, CaseError, FluidKind};
use capsule::fluid::FluidModel;

/// The tube problem and the settings a case describes (`fluid.model = "cfd"`).
pub fn from_case(case: &Case) -> Result<(TubeProblem, CfdSettings), CaseError> {
    let shape = case.shape()?;
    let f = &case.fluid;
    let k = &f.cfd;
    Ok((
        TubeProblem {
            capsule_radius: shape.radius,
            cylinder_length: shape.cylinder_length,
            end_semi_axis: shape.end_semi_axis,
            lumen_radius: 0.5 * case.tube.inner_diameter - case.wall.thickness,
            depth: f.coverage * 2.0 * shape.radius,
            liquid: flow::Fluid {
                rho: f.density,
                mu: f.viscosity,
            },
            gas: flow::Fluid {
                rho: f.gas_density,
                mu: f.gas_viscosity,
            },
            sigma: f.surface_tension,
            gravity: f.gravity,
        },
        CfdSettings {
            cell: k.cell,
            length: k.length,
            clearance: k.clearance,
            coupling_interval: k.coupling_interval,
            added_mass_every: k.added_mass_every as usize,
        },
    ))
}

/// The CFD fluid model of a case: what [`Case::assemble_with`] takes for
/// `fluid.model = "cfd"`.
pub fn external(case: &Case) -> Result<Box<dyn FluidModel>, CaseError> {
    if case.fluid.model != FluidKind::Cfd {
        return Err(CaseError::Inconsistent(format!(
            "the coupling crate builds fluid.model = \"cfd\", not {:?}",
            case.fluid.model
        )));
    }
    let (p, s) = from_case(case)?;
    CfdFluid::new(p, s)
        .map(|m| Box::new(m) as Box<dyn FluidModel>)
        .map_err(|e| {
            CaseError::Inconsistent(format!("[fluid.cfd]: the flow could not be set up: {e}"))
        })
}
