//! Case files: the TOML description of one run, its validation, and the assembly
//! of the physical models from it.
//!
//! The embedded default (`cases/default.toml`) is the paper's baseline and documents
//! every key with its unit. A case file may give any subset of keys; the rest take
//! the default. Unknown keys are rejected. [`Case::validate`] checks every value and
//! names the key, the value and the allowed range in its error.
//!
//! Files: `schema` the sections and their keys (with their docs and units),
//! `parse` the merge over the default and the unknown-key check, `validate` the
//! ranges and consistency checks, `assemble` the models built from a valid case.

mod assemble;
mod parse;
pub mod schema;
#[cfg(test)]
mod tests;
mod validate;

use crate::drive::{Drive, ForceLaw, ForceTable};
use crate::dynamics::{Stop, System};
use crate::fluid::{FluidModel, NoFluid};
use crate::friction::Coulomb;
use crate::geometry::CapsuleShape;
use crate::magnet::Magnet;
use crate::pwm::Pwm;
use crate::reduced_fluid::{ReducedFluid, ReducedFluidParams};
use crate::simulation::RunConfig;
use crate::solenoid::ThickSolenoid;
use crate::wall::{WallContact, WallModel};
use serde::{Deserialize, Serialize};

pub use assemble::restitution_damping;
pub use parse::merge;
use parse::{check_keys, default_value, defaults};
pub use schema::*;

/// The embedded default case, as text (the paper's baseline).
pub const DEFAULT_CASE: &str = include_str!("../../cases/default.toml");

/// Most samples a run may record: ~120 bytes each in memory and ~160 in the CSV, so
/// 2e6 is ~240 MB and ~320 MB (the baseline records 11 000).
pub const MAX_SAMPLES: f64 = 2e6;

/// A whole case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Capsule geometry and mass.
    pub capsule: CapsuleSpec,
    /// Magnet geometry and magnetisation.
    pub magnet: MagnetSpec,
    /// Magnet spring.
    pub spring: SpringSpec,
    /// Primary and secondary stops.
    pub constraints: ConstraintsSpec,
    /// Capsule-wall friction.
    pub friction: FrictionSpec,
    /// PWM drive and force law.
    pub drive: DriveSpec,
    /// External coil.
    pub coil: CoilSpec,
    /// Liquid and gas.
    pub fluid: FluidSpec,
    /// Tube.
    pub tube: TubeSpec,
    /// Intestine wall layer.
    pub wall: WallSpec,
    /// Timing and integration.
    pub time: TimeSpec,
    /// What to write.
    pub output: OutputSpec,
}

impl Default for Case {
    fn default() -> Self {
        defaults().clone()
    }
}

pub use crate::range_check::CaseError;
use crate::range_check::{check, number as fmt_number};

/// Why a case could not be run to the end.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// The case is invalid.
    #[error(transparent)]
    Case(#[from] CaseError),
    /// The simulation stopped (diverged, or the fluid model failed).
    #[error(transparent)]
    Sim(#[from] crate::simulation::SimError),
}

/// Everything derived from a case that a report needs beyond the raw outputs.
#[derive(Debug, Clone, Serialize)]
pub struct Derived {
    /// Shell mass \[kg\].
    pub shell_mass: f64,
    /// Magnet mass \[kg\].
    pub magnet_mass: f64,
    /// Capsule volume \[m^3\].
    pub capsule_volume: f64,
    /// Submerged volume \[m^3\].
    pub submerged_volume: f64,
    /// Liquid depth \[m\].
    pub liquid_depth: f64,
    /// Vertical fluid force (buoyancy) \[N\].
    pub buoyancy: f64,
    /// Normal load on the wall \[N\].
    pub normal_load: f64,
    /// Coulomb limit mu_s N \[N\].
    pub friction_limit: f64,
    /// Force amplitude in force \[N\] (at the initial pose in coil_fixed mode).
    pub drive_amplitude: f64,
    /// How the amplitude was obtained, in words.
    pub drive_source: String,
    /// Magnetisation used \[A/m\].
    pub magnetisation: f64,
    /// Mean drive force duty x amplitude \[N\].
    pub mean_pull: f64,
    /// Added mass \[kg\].
    pub added_mass: f64,
    /// Linear drag coefficient \[N s/m\].
    pub linear_drag: f64,
    /// Shear coefficient c_s \[m\].
    pub shear_coefficient: f64,
    /// Blockage coefficient c_b \[m\].
    pub blockage_coefficient: f64,
    /// Added-mass coefficient used.
    pub added_mass_coefficient: f64,
    /// Natural frequency of the magnet on its spring, shell held \[Hz\].
    pub magnet_natural_frequency: f64,
}

/// Builds a fluid model this crate does not know (the coupled CFD) for a valid case.
pub type ExternalFluid<'a> = dyn Fn(&Case) -> Result<Box<dyn FluidModel>, CaseError> + 'a;

/// The assembled models of a case, ready to run.
pub struct Assembled {
    /// Rigid-body model.
    pub system: System,
    /// Fluid model.
    pub fluid: Box<dyn FluidModel>,
    /// Wall contact.
    pub wall: WallContact,
    /// Run settings.
    pub config: RunConfig,
    /// Derived quantities.
    pub derived: Derived,
}

impl Case {
    /// Parses and validates a case from TOML text.
    pub fn from_toml(text: &str) -> Result<Self, CaseError> {
        let user: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| CaseError::Parse(e.to_string()))?;
        Self::from_table(user)
    }

    /// Builds and validates a case from a parsed TOML table (keys over the default).
    pub fn from_table(user: toml::Table) -> Result<Self, CaseError> {
        check_keys(&user, default_value(), "")?;
        let mut full = default_value().clone();
        merge(&mut full, user);
        let c: Case = toml::Value::Table(full)
            .try_into()
            .map_err(|e: toml::de::Error| CaseError::Parse(e.message().to_string()))?;
        c.validate()?;
        Ok(c)
    }

    /// The case as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a case always serialises")
    }

    /// Every numeric key of the case, dotted (`drive.frequency`), with its value, in the
    /// order of the TOML text (the keys a sweep axis or `--set` may vary as numbers).
    pub fn numeric_keys(&self) -> Vec<(String, f64)> {
        fn walk(prefix: &str, v: &toml::Value, out: &mut Vec<(String, f64)>) {
            let key = |k: &str| {
                if prefix.is_empty() {
                    k.to_string()
                } else {
                    format!("{prefix}.{k}")
                }
            };
            match v {
                toml::Value::Table(t) => t.iter().for_each(|(k, v)| walk(&key(k), v, out)),
                toml::Value::Float(x) => out.push((prefix.to_string(), *x)),
                toml::Value::Integer(i) => out.push((prefix.to_string(), *i as f64)),
                _ => {}
            }
        }
        let v: toml::Value = toml::from_str(&self.to_toml()).expect("a case's own TOML parses");
        let mut out = Vec::new();
        walk("", &v, &mut out);
        out
    }

    /// Returns a copy with the dotted `key` (for example `drive.frequency`) set to
    /// `value`, validated. Unknown keys are rejected.
    pub fn with_value(&self, key: &str, value: toml::Value) -> Result<Self, CaseError> {
        self.with_values(&[(key.to_string(), value)])
    }

    /// Returns a copy with every dotted key of `values` set, validated once at the end
    /// (so that keys that depend on each other can change together). Unknown keys are
    /// rejected.
    pub fn with_values(&self, values: &[(String, toml::Value)]) -> Result<Self, CaseError> {
        let mut root = toml::Value::try_from(self).map_err(|e| CaseError::Parse(e.to_string()))?;
        for (key, value) in values {
            let parts: Vec<&str> = key.split('.').collect();
            let mut node = &mut root;
            for (i, p) in parts.iter().enumerate() {
                let table = node
                    .as_table_mut()
                    .ok_or_else(|| CaseError::Parse(format!("unknown key `{key}`")))?;
                if i + 1 == parts.len() {
                    table.insert((*p).to_string(), value.clone());
                    break;
                }
                node = table
                    .get_mut(*p)
                    .ok_or_else(|| CaseError::Parse(format!("unknown key `{key}`")))?;
            }
        }
        let keys: Vec<&str> = values.iter().map(|(k, _)| k.as_str()).collect();
        if let toml::Value::Table(t) = &root {
            check_keys(t, default_value(), "")?;
        }
        let c: Case = root.try_into().map_err(|e: toml::de::Error| {
            CaseError::Parse(format!("setting `{}`: {}", keys.join("`, `"), e.message()))
        })?;
        c.validate()?;
        Ok(c)
    }

    /// Resolved capsule shape.
    pub fn shape(&self) -> Result<CapsuleShape, CaseError> {
        let c = &self.capsule;
        CapsuleShape::new(c.length, c.radius, c.end_semi_axis, c.length_rule).ok_or_else(|| {
            CaseError::Inconsistent(format!(
                "capsule.end_semi_axis = {}: with length_rule = \"keep_total\" it must be at most capsule.length / 2 = {}",
                c.end_semi_axis,
                0.5 * c.length
            ))
        })
    }

    fn magnet(&self) -> Magnet {
        let m = &self.magnet;
        Magnet {
            head_diameter: m.head_diameter,
            head_length: m.head_length,
            tail_diameter: m.tail_diameter,
            tail_length: m.tail_length,
            magnetisation: m.magnetisation,
            head_forward: m.head_forward,
        }
    }

    /// The coil as a solenoid model.
    pub fn solenoid(&self) -> ThickSolenoid {
        let c = &self.coil;
        ThickSolenoid::new(
            0.5 * c.inner_diameter,
            0.5 * c.outer_diameter,
            c.width,
            c.turns,
            c.current,
        )
    }

    /// The magnet model with the magnetisation calibrated if the case asks for it.
    pub fn calibrated_magnet(&self) -> Magnet {
        let mut m = self.magnet();
        if let Some(target) = self.drive.calibrate_to {
            let f = m.axial_force(
                &self.solenoid(),
                self.coil.axial_offset,
                self.coil.vertical_offset,
            );
            if f != 0.0 {
                m.magnetisation *= target / f;
            }
        }
        m
    }

    /// Magnet mass \[kg\].
    pub fn magnet_mass(&self) -> f64 {
        self.capsule
            .magnet_mass
            .unwrap_or(self.capsule.magnet_density * self.magnet().volume())
    }
}
