//! `\[fluid.cfd\]`: the settings of the coupled CFD fluid model (`fluid.model = "cfd"`),
//! which the `coupling` crate builds on the flow solver. Checked here with the rest of
//! the case so that a bad value is refused before anything runs.

use crate::range_check::{check, CaseError};
use serde::{Deserialize, Serialize};

/// Largest grid a CFD case may ask for (cells of the half domain): ~3 KB per cell
/// puts 4e6 cells at ~12 GB.
pub const MAX_CELLS: f64 = 4e6;

/// Most work a CFD case may ask for, cells x steps: at the ~4e4 cell-steps/s measured
/// on a 2-core laptop, 1e10 is about three days.
pub const MAX_CELL_STEPS: f64 = 1e10;

/// What the `[fluid.cfd]` checks depend on in the rest of the case (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CfdContext {
    /// capsule.length \[m\].
    pub capsule_length: f64,
    /// capsule.radius \[m\].
    pub capsule_radius: f64,
    /// Tube inner radius less the wall layer \[m\].
    pub lumen_radius: f64,
    /// tube.length \[m\].
    pub tube_length: f64,
    /// drive.frequency \[Hz\].
    pub drive_frequency: f64,
    /// time.settle + time.actuation \[s\].
    pub duration: f64,
    /// time.actuation \[s\].
    pub actuation: f64,
}

/// `\[fluid.cfd\]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CfdSpec {
    /// Cell size \[m\].
    pub cell: f64,
    /// Length of the domain along the tube \[m\].
    pub length: f64,
    /// Resolved gap between the capsule and the lumen's bottom \[m\].
    pub clearance: f64,
    /// Longest time between two exchanges of force and motion \[s\].
    pub coupling_interval: f64,
    /// Couplings between two refreshes of the added mass.
    pub added_mass_every: u32,
    /// Thickness of the real film under the capsule for the sub-grid lubrication
    /// model \[m\], at most the clearance (equal: no sub-grid film).
    pub film: f64,
    /// Instants of the mid-plane pictures, after the start of actuation \[s\].
    pub pictures: Vec<f64>,
    /// Also write the 3-D fields (.vti, .pvd) and the capsule surface (.vtp) then.
    pub fields: bool,
    /// Simulated time between checkpoints of a run \[s\] (0: none).
    pub checkpoint_interval: f64,
}

impl CfdSpec {
    /// Cells of the half domain (z >= 0) around a lumen of radius `lumen` \[m\]: the
    /// lumen with one cell of solid around it, the length a multiple of 4 cells (as
    /// `coupling::Layout` builds it; the pressure multigrid pads the other axes itself).
    pub fn cells(&self, lumen: f64) -> f64 {
        let nx = 4.0 * (self.length / self.cell / 4.0).round().max(1.0);
        let ny = (2.0 * lumen / self.cell).ceil() + 2.0;
        let nz = (lumen / self.cell).ceil() + 1.0;
        nx * ny * nz
    }

    /// The ranges of `[fluid.cfd]` that do not depend on the rest of the case, checked
    /// also when the section is unused (`fluid.model` not `"cfd"`): a NaN or a
    /// negative cell there is a mistake even if this run ignores it, and it would
    /// surface only when the model is switched. The relations to the capsule, the tube
    /// and the drive ([`CfdSpec::validate`]) are checked with the CFD model only.
    pub(crate) fn validate_alone(&self) -> Result<(), CaseError> {
        check("fluid.cfd.cell", self.cell, 1e-4, 4e-3, false, "m")?;
        check("fluid.cfd.length", self.length, 0.0, 100.0, true, "m")?;
        check("fluid.cfd.clearance", self.clearance, 0.0, 1.0, true, "m")?;
        check(
            "fluid.cfd.coupling_interval",
            self.coupling_interval,
            0.0,
            1.0,
            true,
            "s",
        )?;
        check(
            "fluid.cfd.added_mass_every",
            self.added_mass_every as f64,
            1.0,
            1e6,
            false,
            "",
        )?;
        check("fluid.cfd.film", self.film, 1e-7, 1.0, false, "m")?;
        check(
            "fluid.cfd.checkpoint_interval",
            self.checkpoint_interval,
            0.0,
            1e3,
            false,
            "s (0: no checkpoints)",
        )?;
        for (i, &t) in self.pictures.iter().enumerate() {
            check(&format!("fluid.cfd.pictures[{i}]"), t, 0.0, 1e3, false, "s")?;
        }
        Ok(())
    }

    /// Range checks; `case` gives the geometry and the drive they depend on.
    pub(crate) fn validate(&self, case: &CfdContext) -> Result<(), CaseError> {
        // the context-free ranges first (the cell, the added-mass refresh and the
        // checkpoint interval are checked there only)
        self.validate_alone()?;
        let lumen_d = 2.0 * case.lumen_radius;
        check(
            "fluid.cfd.length",
            self.length,
            case.capsule_length + 8.0 * self.cell,
            case.tube_length,
            false,
            "m (the capsule plus 8 cells, at most tube.length)",
        )?;
        check(
            "fluid.cfd.clearance",
            self.clearance,
            0.999 * self.cell,
            (lumen_d - 2.0 * case.capsule_radius) - self.cell,
            false,
            "m (at least one cell, fluid.cfd.cell: a thinner gap leaves the capsule's underside without pressure; at most the lumen's free height less a cell)",
        )?;
        let period = 1.0 / case.drive_frequency;
        check(
            "fluid.cfd.coupling_interval",
            self.coupling_interval,
            0.0,
            0.1 * period,
            true,
            "s (at most a tenth of the drive period)",
        )?;
        check(
            "fluid.cfd.film",
            self.film,
            1e-7,
            self.clearance,
            false,
            "m (the sub-grid film, at most fluid.cfd.clearance)",
        )?;
        for (i, &t) in self.pictures.iter().enumerate() {
            check(
                &format!("fluid.cfd.pictures[{i}]"),
                t,
                0.0,
                case.actuation,
                false,
                "s after the start of actuation (within time.actuation)",
            )?;
        }
        let n = self.cells(case.lumen_radius);
        let steps = case.duration / self.coupling_interval;
        if n * steps > MAX_CELL_STEPS {
            return Err(CaseError::Inconsistent(format!(
                "fluid.cfd: {n:.3e} cells x at least {steps:.3e} steps (time.settle + time.actuation over fluid.cfd.coupling_interval) = {:.2e} cell-steps, about {:.0} h here; at most {MAX_CELL_STEPS:.0e} (coarser cells, a shorter run or a longer coupling interval)",
                n * steps,
                n * steps / 4e4 / 3600.0
            )));
        }
        if n > MAX_CELLS {
            return Err(CaseError::Inconsistent(format!(
                "fluid.cfd.cell = {} with fluid.cfd.length = {} gives {n:.3e} cells; at most {MAX_CELLS:.0e} (about 3 KB each)",
                self.cell, self.length
            )));
        }
        Ok(())
    }
}
