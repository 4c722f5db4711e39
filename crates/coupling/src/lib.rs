//! `coupling`: the capsule's fluid from the flow solver.
//!
//! The flow crate knows nothing about capsules and the capsule crate nothing about
//! grids; this crate joins them behind the one interface the capsule model has for its
//! fluid, [`capsule::fluid::FluidModel`]. [`domain`] lays the capsule's frame out on
//! the grid; [`cfd_fluid`] advances the flow with the shell's motion and reads back the
//! force, the added mass and the surface pressure.

pub mod box_balance;
pub mod cfd_fluid;
pub mod domain;
pub mod eccentric_rod;
pub mod settling;
pub mod snapshots;
pub mod towed;

pub use cfd_fluid::{film_drag, CfdFluid, CfdStats};
pub use domain::{CfdSettings, Layout, TubeProblem};
pub use snapshots::{Collected, MidPlane, Sink, SnapshotPlan};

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
            film: k.film,
        },
    ))
}

/// The CFD fluid model of a case: what [`Case::assemble_with`] takes for
/// `fluid.model = "cfd"`. No pictures (see [`external_with`]).
pub fn external(case: &Case) -> Result<Box<dyn FluidModel>, CaseError> {
    external_with(case, None)
}

/// [`external`], taking the case's pictures (`fluid.cfd.pictures`, after the start of
/// actuation) into `sink`, and writing the 3-D fields into `field_dir` when the case
/// asks for them (`fluid.cfd.fields`).
pub fn external_with(
    case: &Case,
    pictures: Option<(Sink, Option<std::path::PathBuf>)>,
) -> Result<Box<dyn FluidModel>, CaseError> {
    let mut m = build(case)?;
    if let Some((sink, dir)) = pictures {
        let plan = SnapshotPlan {
            times: case
                .fluid
                .cfd
                .pictures
                .iter()
                .map(|t| case.time.settle + t)
                .collect(),
            field_dir: if case.fluid.cfd.fields { dir } else { None },
        };
        m = m.with_snapshots(plan, sink);
    }
    Ok(Box::new(m))
}

fn build(case: &Case) -> Result<CfdFluid, CaseError> {
    if case.fluid.model != FluidKind::Cfd {
        return Err(CaseError::Inconsistent(format!(
            "the coupling crate builds fluid.model = \"cfd\", not {:?}",
            case.fluid.model
        )));
    }
    let (p, s) = from_case(case)?;
    CfdFluid::new(p, s).map_err(|e| {
        CaseError::Inconsistent(format!("[fluid.cfd]: the flow could not be set up: {e}"))
    })
}

#[cfg(test)]
mod tests {
    use capsule::case::Case;

    /// `capsim check` and the size limit use the capsule crate's own count of the
    /// grid's cells: it must be the grid this crate builds.
    #[test]
    fn the_case_files_cell_estimate_is_the_grid_built() {
        for (cell, length) in [(2e-3, 0.16), (1.5e-3, 0.16), (1e-3, 0.08), (3e-3, 0.1)] {
            let mut case = Case::default();
            case.fluid.cfd.cell = cell;
            case.fluid.cfd.length = length;
            case.fluid.cfd.clearance = cell;
            let (p, s) = super::from_case(&case).unwrap();
            let g = super::Layout::new(&p, &s).grid;
            let estimate = case.fluid.cfd.cells(p.lumen_radius);
            assert_eq!(estimate, g.cells() as f64, "cell {cell}, length {length}");
        }
    }
}
