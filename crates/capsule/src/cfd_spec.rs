//! `\[fluid.cfd\]`: the settings of the coupled CFD fluid model (`fluid.model = "cfd"`),
//! which the `coupling` crate builds on the flow solver. Checked here with the rest of
//! the case so that a bad value is refused before anything runs.

use crate::case::{check, Case, CaseError};
use serde::{Deserialize, Serialize};

/// Largest grid a CFD case may ask for (cells of the half domain): ~3 KB per cell
/// puts 4e6 cells at ~12 GB.
pub const MAX_CELLS: f64 = 4e6;

/// Most work a CFD case may ask for, cells x steps: at the ~4e4 cell-steps/s measured
/// on a 2-core laptop, 1e10 is about three days.
pub const MAX_CELL_STEPS: f64 = 1e10;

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
    /// Cells of the half domain (z >= 0) that the settings give for `case`: the lumen
    /// with one cell of solid around it.
    pub fn cells(&self, case: &Case) -> f64 {
        let lumen = 0.5 * case.tube.inner_diameter - case.wall.thickness;
        let nx = (self.length / self.cell).round().max(1.0);
        let ny = (2.0 * lumen / self.cell).ceil() + 2.0;
        let nz = (lumen / self.cell).ceil() + 1.0;
        nx * ny * nz
    }

    /// Range checks; `case` gives the geometry and the drive they depend on.
    pub(crate) fn validate(&self, case: &Case) -> Result<(), CaseError> {
        let c = &case.capsule;
        check("fluid.cfd.cell", self.cell, 1e-4, 4e-3, false, "m")?;
        let lumen_d = case.tube.inner_diameter - 2.0 * case.wall.thickness;
        check(
            "fluid.cfd.length",
            self.length,
            c.length + 8.0 * self.cell,
            case.tube.length,
            false,
            "m (the capsule plus 8 cells, at most tube.length)",
        )?;
        check(
            "fluid.cfd.clearance",
            self.clearance,
            0.999 * self.cell,
            (lumen_d - 2.0 * c.radius) - self.cell,
            false,
            "m (at least one cell, fluid.cfd.cell: a thinner gap leaves the capsule's underside without pressure; at most the lumen's free height less a cell)",
        )?;
        let period = 1.0 / case.drive.frequency;
        check(
            "fluid.cfd.coupling_interval",
            self.coupling_interval,
            0.0,
            0.1 * period,
            true,
            "s (at most a tenth of the drive period)",
        )?;
        check(
            "fluid.cfd.added_mass_every",
            self.added_mass_every as f64,
            1.0,
            1e6,
            false,
            "",
        )?;
        check(
            "fluid.cfd.film",
            self.film,
            1e-7,
            self.clearance,
            false,
            "m (the sub-grid film, at most fluid.cfd.clearance)",
        )?;
        check(
            "fluid.cfd.checkpoint_interval",
            self.checkpoint_interval,
            0.0,
            1e3,
            false,
            "s (0: no checkpoints)",
        )?;
        for (i, &t) in self.pictures.iter().enumerate() {
            check(
                &format!("fluid.cfd.pictures[{i}]"),
                t,
                0.0,
                case.time.actuation,
                false,
                "s after the start of actuation (within time.actuation)",
            )?;
        }
        let n = self.cells(case);
        let steps = (case.time.settle + case.time.actuation) / self.coupling_interval;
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

#[cfg(test)]
mod tests {
    use crate::case::{Case, FluidKind};

    fn cfd(extra: &str) -> Result<Case, crate::case::CaseError> {
        Case::from_toml(&format!("[fluid]\nmodel = \"cfd\"\n[fluid.cfd]\n{extra}\n"))
    }

    #[test]
    fn the_default_cfd_settings_are_valid_and_bad_ones_name_their_key() {
        let c = cfd("").unwrap();
        assert_eq!(c.fluid.model, FluidKind::Cfd);
        for (text, key) in [
            ("cell = 0.0", "fluid.cfd.cell"),
            ("cell = nan", "fluid.cfd.cell"),
            ("length = 0.01", "fluid.cfd.length"),
            ("clearance = 0.0005", "fluid.cfd.clearance"),
            ("coupling_interval = 0.01", "fluid.cfd.coupling_interval"),
            ("added_mass_every = 0", "fluid.cfd.added_mass_every"),
            ("film = 0.01", "fluid.cfd.film"),
            ("pictures = [0.5, 2.0]", "fluid.cfd.pictures[1]"),
        ] {
            let e = cfd(text).unwrap_err().to_string();
            assert!(e.contains(key), "{text}: {e}");
        }
        let e = cfd("cell = 0.0002\nlength = 0.3\nclearance = 0.001")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("cells; at most") || e.contains("cell-steps"),
            "{e}"
        );
        let e = cfd("")
            .unwrap()
            .with_values(&[
                ("time.actuation".into(), toml::Value::Float(100.0)),
                ("output.interval".into(), toml::Value::Float(1e-3)),
                ("fluid.cfd.cell".into(), toml::Value::Float(1e-3)),
            ])
            .unwrap_err()
            .to_string();
        assert!(e.contains("cell-steps"), "{e}");
        assert!(cfd("celll = 1").is_err());
    }

    #[test]
    fn a_cfd_case_needs_the_external_model() {
        let c = cfd("").unwrap();
        let e = c.assemble().err().unwrap().to_string();
        assert!(e.contains("coupling crate"), "{e}");
        // and the reduced model's case does not call the external model
        let r = Case::default();
        assert!(r
            .assemble_with(&|_c: &Case| panic!("not asked for"))
            .is_ok());
    }
}
