//! Case files: the TOML description of one run, its validation, and the assembly
//! of the physical models from it.
//!
//! The embedded default (`cases/default.toml`) is the paper's baseline and documents
//! every key with its unit. A case file may give any subset of keys; the rest take
//! the default. Unknown keys are rejected. [`Case::validate`] checks every value and
//! names the key, the value and the allowed range in its error.

use crate::drive::{Drive, ForceLaw, ForceTable};
use crate::dynamics::{Stop, System};
use crate::fluid::{FluidModel, NoFluid};
use crate::friction::Coulomb;
use crate::geometry::{CapsuleShape, LengthRule};
use crate::magnet::Magnet;
use crate::pwm::Pwm;
use crate::reduced_fluid::{ReducedFluid, ReducedFluidParams};
use crate::simulation::RunConfig;
use crate::solenoid::ThickSolenoid;
use crate::wall::{WallContact, WallModel};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// The embedded default case, as text (the paper's baseline).
pub const DEFAULT_CASE: &str = include_str!("../cases/default.toml");

fn default_value() -> &'static toml::Table {
    static D: OnceLock<toml::Table> = OnceLock::new();
    D.get_or_init(|| {
        DEFAULT_CASE
            .parse::<toml::Table>()
            .expect("embedded default case parses")
    })
}

fn defaults() -> &'static Case {
    static D: OnceLock<Case> = OnceLock::new();
    D.get_or_init(|| {
        toml::Value::Table(default_value().clone())
            .try_into()
            .expect("embedded default case is complete")
    })
}

/// Deep merge: keys of `over` replace those of `base`; tables merge recursively.
/// Keys unknown to the default survive, so that deserialisation rejects them.
pub fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// What a TOML value is, in words for error messages.
fn kind(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "true or false",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

/// Checks every key of `user` against the default case: known (naming its section when
/// not), and of the default's type (a number where the default is one; an integer is a
/// number), so that an error names the key and what it should be instead of a
/// deserialiser's type name. Optional keys absent from the default pass through (serde
/// checks them).
fn check_keys(user: &toml::Table, default: &toml::Table, path: &str) -> Result<(), CaseError> {
    for (k, v) in user {
        let key = if path.is_empty() {
            k.clone()
        } else {
            format!("{path}.{k}")
        };
        let Some(d) = default.get(k) else {
            let known: Vec<&str> = default.keys().map(String::as_str).collect();
            let section = if path.is_empty() {
                "at the top level".to_string()
            } else {
                format!("in [{path}]")
            };
            // optional keys of known sections are not in the default file
            if path.is_empty() || !OPTIONAL_KEYS.contains(&key.as_str()) {
                return Err(CaseError::Parse(format!(
                    "unknown key `{k}` {section}; known: {}",
                    known.join(", ")
                )));
            }
            continue;
        };
        let fits = match (d, v) {
            (toml::Value::Table(dt), toml::Value::Table(ut)) => {
                check_keys(ut, dt, &key)?;
                true
            }
            (toml::Value::Float(_), toml::Value::Float(_) | toml::Value::Integer(_)) => true,
            (toml::Value::Integer(_), toml::Value::Integer(_)) => true,
            (toml::Value::String(_), toml::Value::String(_)) => true,
            (toml::Value::Boolean(_), toml::Value::Boolean(_)) => true,
            (toml::Value::Array(_), toml::Value::Array(_)) => true,
            _ => false,
        };
        if !fits {
            let example = match d {
                toml::Value::Table(_) => format!("a section [{key}]"),
                other => format!("{key} = {other}"),
            };
            return Err(CaseError::Parse(format!(
                "{key} = {v}: must be {} (as in the default case: {example})",
                kind(d)
            )));
        }
    }
    Ok(())
}

/// Keys a case may give that the default file leaves out (they are optional).
const OPTIONAL_KEYS: [&str; 5] = [
    "capsule.magnet_mass",
    "drive.calibrate_to",
    "fluid.reduced.added_mass_coefficient",
    "fluid.reduced.shear_coefficient",
    "fluid.reduced.blockage_coefficient",
];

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

/// `\[capsule\]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CapsuleSpec {
    /// Total length with hemispherical ends \[m\].
    pub length: f64,
    /// Radius R \[m\].
    pub radius: f64,
    /// End semi-axis L_a \[m\].
    pub end_semi_axis: f64,
    /// What stays fixed when L_a changes.
    pub length_rule: LengthRule,
    /// Shell + magnet mass \[kg\].
    pub total_mass: f64,
    /// Magnet mass \[kg\]; None: density x volume.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub magnet_mass: Option<f64>,
    /// Magnet density \[kg/m^3\].
    pub magnet_density: f64,
}

/// `\[magnet\]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MagnetSpec {
    /// Head diameter \[m\].
    pub head_diameter: f64,
    /// Head length \[m\].
    pub head_length: f64,
    /// Tail diameter \[m\].
    pub tail_diameter: f64,
    /// Tail length \[m\].
    pub tail_length: f64,
    /// Magnetisation \[A/m\].
    pub magnetisation: f64,
    /// Head towards the front stop.
    pub head_forward: bool,
}

/// `\[spring\]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringSpec {
    /// Stiffness \[N/m\].
    pub stiffness: f64,
    /// Damping \[N s/m\].
    pub damping: f64,
    /// Relaxed travel \[m\].
    pub rest_offset: f64,
}

/// One stop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopSpec {
    /// Gap \[m\].
    pub gap: f64,
    /// Contact stiffness \[N/m\].
    pub stiffness: f64,
    /// Restitution coefficient of one impact.
    pub restitution: f64,
}

/// `\[constraints\]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstraintsSpec {
    /// Primary (front) stop.
    pub front: StopSpec,
    /// Secondary (back) stop.
    pub back: StopSpec,
}

/// `\[friction\]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// Kinetic coefficient.
    pub kinetic: f64,
    /// Static coefficient.
    #[serde(rename = "static")]
    pub static_: f64,
}

/// Force law of the drive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DriveMode {
    /// Amplitude given directly.
    Prescribed,
    /// Coil kept at a fixed offset under the capsule.
    CoilFollowing,
    /// Coil fixed in space.
    CoilFixed,
}

/// `\[drive\]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveSpec {
    /// Force law.
    pub mode: DriveMode,
    /// Frequency \[Hz\].
    pub frequency: f64,
    /// Duty cycle.
    pub duty: f64,
    /// Phase \[fraction of a period\].
    pub phase: f64,
    /// Force amplitude in prescribed mode \[N\].
    pub amplitude: f64,
    /// Measured force to calibrate the magnetisation to \[N\] (coil modes).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub calibrate_to: Option<f64>,
}

/// `\[coil\]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoilSpec {
    /// Inner winding diameter \[m\].
    pub inner_diameter: f64,
    /// Outer winding diameter \[m\].
    pub outer_diameter: f64,
    /// Axial width \[m\].
    pub width: f64,
    /// Turns.
    pub turns: f64,
    /// Current \[A\].
    pub current: f64,
    /// Magnet centroid minus coil centre, along the axis \[m\].
    pub axial_offset: f64,
    /// Magnet axis above the coil axis \[m\].
    pub vertical_offset: f64,
}

/// Fluid model choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FluidKind {
    /// Closed-form reduced-order model.
    Reduced,
    /// Dry tube.
    None,
    /// Two-way coupled CFD of the two-phase flow (`\[fluid.cfd\]`), built by the
    /// `coupling` crate and handed in through [`Case::assemble_with`].
    Cfd,
}

/// `\[fluid.reduced\]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReducedSpec {
    /// Minimum film under the capsule \[m\].
    pub film_thickness: f64,
    /// Back-flow fraction.
    pub back_flow: f64,
    /// Form drag coefficient.
    pub form_drag: f64,
    /// Added-mass coefficient override.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub added_mass_coefficient: Option<f64>,
    /// Shear coefficient override \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shear_coefficient: Option<f64>,
    /// Blockage coefficient override \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub blockage_coefficient: Option<f64>,
}

/// `\[fluid\]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidSpec {
    /// Model.
    pub model: FluidKind,
    /// Liquid depth / capsule height.
    pub coverage: f64,
    /// Liquid viscosity \[Pa s\].
    pub viscosity: f64,
    /// Liquid density \[kg/m^3\].
    pub density: f64,
    /// Surface tension \[N/m\].
    pub surface_tension: f64,
    /// Gas density \[kg/m^3\].
    pub gas_density: f64,
    /// Gas viscosity \[Pa s\].
    pub gas_viscosity: f64,
    /// Gravity \[m/s^2\].
    pub gravity: f64,
    /// Reduced model coefficients.
    pub reduced: ReducedSpec,
    /// CFD settings (used with `model = "cfd"`).
    pub cfd: crate::cfd_spec::CfdSpec,
}

/// `\[tube\]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TubeSpec {
    /// Inner diameter \[m\].
    pub inner_diameter: f64,
    /// Length \[m\].
    pub length: f64,
}

/// `\[wall\]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// Layer thickness \[m\].
    pub thickness: f64,
    /// Prony modulus \[Pa\].
    pub e_i: f64,
    /// Long-term modulus \[Pa\].
    pub e_inf: f64,
    /// Dashpot viscosity \[Pa s\].
    pub eta_i: f64,
    /// Poisson ratio.
    pub poisson: f64,
    /// Density \[kg/m^3\].
    pub density: f64,
}

/// `\[time\]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// Settling \[s\].
    pub settle: f64,
    /// Actuation \[s\].
    pub actuation: f64,
    /// Relative tolerance.
    pub rtol: f64,
    /// Event time tolerance \[s\].
    pub event_tolerance: f64,
}

/// `\[output\]`
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Sample spacing of the time series \[s\].
    pub interval: f64,
    /// Write the CSV time series.
    pub csv: bool,
    /// Write the PNG plot.
    pub png: bool,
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

    /// Checks every value; the error names the key, the value and the allowed range.
    pub fn validate(&self) -> Result<(), CaseError> {
        let c = &self.capsule;
        check("capsule.length", c.length, 1e-3, 1.0, false, "m")?;
        check(
            "capsule.radius",
            c.radius,
            0.0,
            0.5 * c.length,
            true,
            "m (at most length/2)",
        )?;
        check(
            "capsule.end_semi_axis",
            c.end_semi_axis,
            0.0,
            1.0,
            true,
            "m",
        )?;
        check("capsule.total_mass", c.total_mass, 0.0, 10.0, true, "kg")?;
        check(
            "capsule.magnet_density",
            c.magnet_density,
            1000.0,
            30000.0,
            false,
            "kg/m^3 (magnet materials: ferrites ~5000, NdFeB ~7500)",
        )?;
        let shape = self.shape()?;
        if shape.cylinder_length < 1e-3 {
            return Err(CaseError::Inconsistent(format!(
                "capsule.end_semi_axis = {}: leaves a cylindrical part of {:.2e} m; the wall line-contact model needs at least 1 mm",
                c.end_semi_axis, shape.cylinder_length
            )));
        }
        let m = &self.magnet;
        for (k, v) in [
            ("magnet.head_diameter", m.head_diameter),
            ("magnet.head_length", m.head_length),
            ("magnet.tail_diameter", m.tail_diameter),
            ("magnet.tail_length", m.tail_length),
        ] {
            check(
                k,
                v,
                0.0,
                2.0 * c.radius,
                true,
                "m (at most the capsule's diameter, 2 capsule.radius, and inside the capsule)",
            )?;
        }
        check(
            "magnet.magnetisation",
            m.magnetisation,
            0.0,
            2e6,
            true,
            "A/m",
        )?;
        let mm = self.magnet_mass();
        if let Some(v) = c.magnet_mass {
            check(
                "capsule.magnet_mass",
                v,
                0.0,
                c.total_mass,
                true,
                "kg (below capsule.total_mass)",
            )?;
        } else if mm >= c.total_mass {
            return Err(CaseError::Inconsistent(format!(
                "magnet mass from capsule.magnet_density x volume = {mm:.3e} kg is not below capsule.total_mass = {}",
                c.total_mass
            )));
        }
        check(
            "spring.stiffness",
            self.spring.stiffness,
            0.0,
            1e6,
            true,
            "N/m",
        )?;
        check(
            "spring.damping",
            self.spring.damping,
            0.0,
            1e3,
            false,
            "N s/m",
        )?;
        check(
            "spring.rest_offset",
            self.spring.rest_offset,
            -0.01,
            0.01,
            false,
            "m",
        )?;
        for (name, s) in [
            ("front", &self.constraints.front),
            ("back", &self.constraints.back),
        ] {
            check(
                &format!("constraints.{name}.gap"),
                s.gap,
                0.0,
                0.02,
                false,
                "m",
            )?;
            check(
                &format!("constraints.{name}.stiffness"),
                s.stiffness,
                0.0,
                1e9,
                true,
                "N/m",
            )?;
            check(
                &format!("constraints.{name}.restitution"),
                s.restitution,
                0.0,
                1.0,
                true,
                "",
            )?;
        }
        let ro = self.spring.rest_offset;
        if ro > self.constraints.front.gap || ro < -self.constraints.back.gap {
            return Err(CaseError::Inconsistent(format!(
                "spring.rest_offset = {ro} lies outside the stops [-{}, {}]",
                self.constraints.back.gap, self.constraints.front.gap
            )));
        }
        check(
            "friction.kinetic",
            self.friction.kinetic,
            0.0,
            2.0,
            false,
            "",
        )?;
        check(
            "friction.static",
            self.friction.static_,
            self.friction.kinetic,
            2.0,
            false,
            "(at least friction.kinetic)",
        )?;
        let d = &self.drive;
        check("drive.frequency", d.frequency, 0.0, 1e4, true, "Hz")?;
        check("drive.duty", d.duty, 0.0, 1.0, true, "")?;
        check(
            "drive.phase",
            d.phase,
            0.0,
            0.999_999,
            false,
            "periods, [0, 1)",
        )?;
        check("drive.amplitude", d.amplitude, -10.0, 10.0, false, "N")?;
        if let Some(v) = d.calibrate_to {
            check("drive.calibrate_to", v, -10.0, 10.0, false, "N")?;
            if d.mode == DriveMode::Prescribed {
                return Err(CaseError::Inconsistent(
                    "drive.calibrate_to is set but drive.mode = \"prescribed\": calibration needs a coil mode".into(),
                ));
            }
        }
        let k = &self.coil;
        check(
            "coil.inner_diameter",
            k.inner_diameter,
            0.0,
            10.0,
            true,
            "m",
        )?;
        check(
            "coil.outer_diameter",
            k.outer_diameter,
            k.inner_diameter,
            10.0,
            true,
            "m (above coil.inner_diameter)",
        )?;
        check("coil.width", k.width, 0.0, 10.0, true, "m")?;
        check("coil.turns", k.turns, 0.0, 1e7, true, "")?;
        check("coil.current", k.current, -1e3, 1e3, false, "A")?;
        check("coil.axial_offset", k.axial_offset, -1.0, 1.0, false, "m")?;
        check(
            "coil.vertical_offset",
            k.vertical_offset,
            0.0,
            1.0,
            false,
            "m",
        )?;
        if let Some(v) = self.drive.calibrate_to {
            // calibration scales the magnetisation by v / F(initial pose): a coil that
            // pulls with no force there (no current, say) cannot be scaled to v
            let f0 = self
                .magnet()
                .axial_force(&self.solenoid(), k.axial_offset, k.vertical_offset);
            if v != 0.0 && f0.abs() <= 1e-300 {
                return Err(CaseError::Inconsistent(format!(
                    "drive.calibrate_to = {} N, but the coil pulls the magnet with {} N at the initial pose (coil.current = {} A): no magnetisation gives the target",
                    fmt_number(v),
                    fmt_number(f0),
                    fmt_number(k.current)
                )));
            }
        }
        let f = &self.fluid;
        let t = &self.tube;
        // the wall's own range first: the tube's bound depends on it
        check("wall.thickness", self.wall.thickness, 0.0, 0.5, true, "m")?;
        check(
            "tube.inner_diameter",
            t.inner_diameter,
            2.0 * (c.radius + self.wall.thickness),
            1.0,
            true,
            "m (above the capsule diameter plus twice the wall)",
        )?;
        check("tube.length", t.length, 0.0, 100.0, true, "m")?;
        let lumen_d = t.inner_diameter - 2.0 * self.wall.thickness;
        check(
            "fluid.coverage",
            f.coverage,
            0.0,
            0.999 * lumen_d / (2.0 * c.radius),
            false,
            "(liquid depth / capsule height, below the lumen)",
        )?;
        check("fluid.viscosity", f.viscosity, 0.0, 1e4, true, "Pa s")?;
        check("fluid.density", f.density, 0.0, 3e4, true, "kg/m^3")?;
        check(
            "fluid.surface_tension",
            f.surface_tension,
            0.0,
            10.0,
            false,
            "N/m",
        )?;
        check(
            "fluid.gas_density",
            f.gas_density,
            0.0,
            f.density,
            false,
            "kg/m^3 (below fluid.density)",
        )?;
        check(
            "fluid.gas_viscosity",
            f.gas_viscosity,
            0.0,
            1e4,
            false,
            "Pa s",
        )?;
        check("fluid.gravity", f.gravity, 0.0, 100.0, false, "m/s^2")?;
        let r = &f.reduced;
        check(
            "fluid.reduced.film_thickness",
            r.film_thickness,
            1e-7,
            c.radius,
            false,
            "m (from 0.1 um, below the tissue's roughness, to the capsule radius)",
        )?;
        check("fluid.reduced.back_flow", r.back_flow, 0.0, 1.0, false, "")?;
        check("fluid.reduced.form_drag", r.form_drag, 0.0, 10.0, false, "")?;
        if let Some(v) = r.added_mass_coefficient {
            check(
                "fluid.reduced.added_mass_coefficient",
                v,
                0.0,
                100.0,
                false,
                "",
            )?;
        }
        if let Some(v) = r.shear_coefficient {
            check("fluid.reduced.shear_coefficient", v, 0.0, 1e4, false, "m")?;
        }
        if let Some(v) = r.blockage_coefficient {
            check(
                "fluid.reduced.blockage_coefficient",
                v,
                0.0,
                1e4,
                false,
                "m",
            )?;
        }
        let w = &self.wall;
        check(
            "wall.thickness",
            w.thickness,
            0.0,
            0.5 * t.inner_diameter - c.radius,
            true,
            "m",
        )?;
        check("wall.e_i", w.e_i, 0.0, 1e12, false, "Pa")?;
        check("wall.e_inf", w.e_inf, 0.0, 1e12, true, "Pa")?;
        check("wall.eta_i", w.eta_i, 0.0, 1e15, true, "Pa s")?;
        check("wall.poisson", w.poisson, -1.0, 0.4999, true, "")?;
        check("wall.density", w.density, 0.0, 3e4, true, "kg/m^3")?;
        let tm = &self.time;
        check("time.settle", tm.settle, 0.0, 100.0, false, "s")?;
        check("time.actuation", tm.actuation, 0.0, 1000.0, false, "s")?;
        check(
            "output.interval",
            self.output.interval,
            1e-7,
            1.0,
            false,
            "s",
        )?;
        check("time.rtol", tm.rtol, 1e-13, 1e-3, false, "")?;
        check(
            "time.event_tolerance",
            tm.event_tolerance,
            1e-14,
            1e-5,
            false,
            "s",
        )?;
        let samples = (tm.settle + tm.actuation) / self.output.interval;
        if samples > MAX_SAMPLES {
            return Err(CaseError::Inconsistent(format!(
                "output.interval = {} over time.settle + time.actuation = {} s gives {samples:.2e} samples (~{:.0} MB of memory, ~{:.0} MB of CSV); at most {MAX_SAMPLES:.0e}: raise output.interval",
                self.output.interval,
                tm.settle + tm.actuation,
                samples * 120.0 / 1e6,
                samples * 160.0 / 1e6
            )));
        }
        // The capsule must sink.
        let v = shape.volume();
        let vs = shape.submerged_volume(f.coverage * 2.0 * c.radius);
        if f.model == FluidKind::Cfd {
            f.cfd.validate(&crate::cfd_spec::CfdContext {
                capsule_length: c.length,
                capsule_radius: c.radius,
                lumen_radius: 0.5 * self.tube.inner_diameter - self.wall.thickness,
                tube_length: self.tube.length,
                drive_frequency: self.drive.frequency,
                duration: self.time.settle + self.time.actuation,
                actuation: self.time.actuation,
            })?;
        } else {
            f.cfd.validate_alone()?;
        }
        let lift = if f.model != FluidKind::None {
            f.gravity * (f.density * vs + f.gas_density * (v - vs))
        } else {
            0.0
        };
        if lift >= c.total_mass * f.gravity && f.gravity > 0.0 {
            return Err(CaseError::Inconsistent(format!(
                "the capsule floats: buoyancy {lift:.3e} N is not below its weight {:.3e} N (capsule.total_mass, fluid.density, fluid.coverage)",
                c.total_mass * f.gravity
            )));
        }
        Ok(())
    }

    /// Builds the models. The case must be valid. A case with `fluid.model = "cfd"`
    /// needs the CFD model from outside this crate: use [`Case::assemble_with`].
    pub fn assemble(&self) -> Result<Assembled, CaseError> {
        self.assemble_with(&|_case: &Case| {
            Err(CaseError::Inconsistent(
                "fluid.model = \"cfd\" is built by the coupling crate (run it with capsim, or give Case::assemble_with the CFD model)".into(),
            ))
        })
    }

    /// Builds the models, taking the fluid model from `external` when the case asks
    /// for one this crate does not build (`fluid.model = "cfd"`).
    pub fn assemble_with(&self, external: &ExternalFluid<'_>) -> Result<Assembled, CaseError> {
        self.validate()?;
        let shape = self.shape()?;
        let c = &self.capsule;
        let f = &self.fluid;
        let m_magnet = self.magnet_mass();
        let m_shell = c.total_mass - m_magnet;
        let lumen_radius = 0.5 * self.tube.inner_diameter - self.wall.thickness;
        let depth = f.coverage * 2.0 * c.radius;
        // The fluid model, and its coefficients for the report.
        let (fluid, (c_shear, c_block, ca, lin)): (Box<dyn FluidModel>, _) = match f.model {
            FluidKind::None => (Box::new(NoFluid), (0.0, 0.0, 0.0, 0.0)),
            FluidKind::Reduced => {
                let r = &f.reduced;
                let rf = ReducedFluid::new(ReducedFluidParams {
                    shape,
                    lumen_radius,
                    depth,
                    density: f.density,
                    viscosity: f.viscosity,
                    gas_density: f.gas_density,
                    gravity: f.gravity,
                    film_thickness: r.film_thickness,
                    back_flow: r.back_flow,
                    form_drag: r.form_drag,
                    added_mass_coefficient: r.added_mass_coefficient,
                    shear_coefficient: r.shear_coefficient,
                    blockage_coefficient: r.blockage_coefficient,
                })
                .map_err(|e| {
                    CaseError::Inconsistent(format!("fluid.coverage = {}: {e}", f.coverage))
                })?;
                let coeffs = (rf.c_shear, rf.c_block, rf.ca, rf.linear_drag());
                (Box::new(rf), coeffs)
            }
            // the CFD has no closed-form coefficients: reported as null
            FluidKind::Cfd => (external(self)?, (f64::NAN, f64::NAN, f64::NAN, f64::NAN)),
        };
        let buoyancy = fluid.vertical_force();
        let normal_load = c.total_mass * f.gravity - buoyancy;

        // Drive.
        let t_act = self.time.settle;
        let pwm = Pwm {
            frequency: self.drive.frequency,
            duty: self.drive.duty,
            phase: self.drive.phase,
            start: t_act,
            stop: t_act + self.time.actuation,
        };
        let magnet = self.calibrated_magnet();
        let coil = self.solenoid();
        let (law, amplitude, source) = match self.drive.mode {
            DriveMode::Prescribed => (
                ForceLaw::Constant(self.drive.amplitude),
                self.drive.amplitude,
                "prescribed amplitude (drive.amplitude)".to_string(),
            ),
            DriveMode::CoilFollowing => {
                let a =
                    magnet.axial_force(&coil, self.coil.axial_offset, self.coil.vertical_offset);
                (
                    ForceLaw::Constant(a),
                    a,
                    self.coil_source("coil kept at a fixed offset"),
                )
            }
            DriveMode::CoilFixed => {
                let x0 = self.coil.axial_offset;
                let reach = 0.2_f64.max(self.tube.length);
                let lo = ThickSolenoid::with_quadrature(
                    coil.inner_radius,
                    coil.outer_radius,
                    coil.width,
                    coil.turns,
                    coil.current,
                    2,
                    5,
                );
                let table = ForceTable::new(
                    magnet,
                    lo,
                    self.coil.vertical_offset,
                    x0 - 0.05,
                    x0 + reach,
                    1201,
                );
                let a = magnet.axial_force(&coil, x0, self.coil.vertical_offset);
                (
                    ForceLaw::FixedCoil {
                        table: Box::new(table),
                        initial_offset: x0,
                    },
                    a,
                    self.coil_source("coil fixed in space; amplitude at the initial pose"),
                )
            }
        };
        let drive = Drive { pwm, law };

        let mr = m_magnet * m_shell / (m_magnet + m_shell);
        let stop = |s: &StopSpec| Stop {
            gap: s.gap,
            stiffness: s.stiffness,
            damping: restitution_damping(s.restitution, s.stiffness, mr),
        };
        let front = stop(&self.constraints.front);
        let back = stop(&self.constraints.back);
        let system = System {
            m_magnet,
            m_shell,
            m_added: fluid.added_mass(),
            k: self.spring.stiffness,
            c: self.spring.damping,
            y0: self.spring.rest_offset,
            front,
            back,
            friction: Coulomb {
                kinetic: self.friction.kinetic,
                static_: self.friction.static_,
            },
            normal_load,
            drive,
        };
        let w = &self.wall;
        let wall = WallContact::new(WallModel {
            e_i: w.e_i,
            e_inf: w.e_inf,
            eta_i: w.eta_i,
            poisson: w.poisson,
            thickness: w.thickness,
            r_eff: WallModel::conformal_radius(c.radius, lumen_radius),
            contact_length: shape.cylinder_length,
        });
        // Step cap: a twentieth of the shortest contact period (stops or spring).
        let period = |k: f64, m: f64| 2.0 * std::f64::consts::PI * (m / k).sqrt();
        let max_step = (period(front.stiffness, mr).min(period(back.stiffness, mr)) / 20.0)
            .min(period(self.spring.stiffness, m_magnet) / 50.0)
            .min(0.05 / self.drive.frequency)
            .min(self.output.interval);
        let config = RunConfig {
            settle_time: self.time.settle,
            actuation_time: self.time.actuation,
            output_interval: self.output.interval,
            rtol: self.time.rtol,
            event_tolerance: self.time.event_tolerance,
            max_step,
        };
        let derived = Derived {
            shell_mass: m_shell,
            magnet_mass: m_magnet,
            capsule_volume: shape.volume(),
            submerged_volume: shape.submerged_volume(depth),
            liquid_depth: depth,
            buoyancy,
            normal_load,
            friction_limit: self.friction.static_ * normal_load,
            drive_amplitude: amplitude,
            drive_source: source,
            magnetisation: magnet.magnetisation,
            mean_pull: amplitude * self.drive.duty,
            added_mass: fluid.added_mass(),
            linear_drag: lin,
            shear_coefficient: c_shear,
            blockage_coefficient: c_block,
            added_mass_coefficient: ca,
            magnet_natural_frequency: (self.spring.stiffness / m_magnet).sqrt()
                / (2.0 * std::f64::consts::PI),
        };
        Ok(Assembled {
            system,
            fluid,
            wall,
            config,
            derived,
        })
    }

    /// Assembles the models and runs the case: the raw output, the derived inputs and
    /// the fluid model's name. `progress` receives the fraction done.
    pub fn simulate(
        &self,
        progress: &mut dyn FnMut(f64),
    ) -> Result<(crate::simulation::RunOutput, Derived, String), RunError> {
        self.simulate_with(progress, &|c: &Case| c.assemble().map(|a| a.fluid))
    }

    /// [`Case::simulate`] with an external fluid model (see [`Case::assemble_with`]).
    pub fn simulate_with(
        &self,
        progress: &mut dyn FnMut(f64),
        external: &ExternalFluid<'_>,
    ) -> Result<(crate::simulation::RunOutput, Derived, String), RunError> {
        let mut skip = |_: &crate::simulation::Checkpoint| Ok(());
        let mut ctl = crate::simulation::RunControl {
            checkpoint_every: None,
            on_checkpoint: &mut skip,
            resume: None,
            stop_after: None,
        };
        self.simulate_controlled(progress, external, &mut ctl)
    }

    /// [`Case::simulate_with`] with checkpoints, or continued from one (`ctl`).
    pub fn simulate_controlled(
        &self,
        progress: &mut dyn FnMut(f64),
        external: &ExternalFluid<'_>,
        ctl: &mut crate::simulation::RunControl,
    ) -> Result<(crate::simulation::RunOutput, Derived, String), RunError> {
        let mut a = self.assemble_with(external)?;
        let out = crate::simulation::run_with(
            &mut a.system,
            a.fluid.as_mut(),
            &mut a.wall,
            &a.config,
            progress,
            ctl,
        )?;
        Ok((out, a.derived, a.fluid.name().to_string()))
    }

    fn coil_source(&self, what: &str) -> String {
        match self.drive.calibrate_to {
            Some(f) => format!(
                "Biot-Savart force, {what}, magnetisation calibrated to {f} N at the initial pose"
            ),
            None => format!("Biot-Savart force, {what}"),
        }
    }
}

/// Damping \[N s/m\] of a Kelvin-Voigt contact of stiffness k between bodies of reduced
/// mass m that gives restitution e: zeta = -ln e / sqrt(pi^2 + ln^2 e),
/// c = 2 zeta sqrt(k m). (Exact for the linear contact; release at zero force makes
/// the realised restitution slightly higher.)
pub fn restitution_damping(e: f64, k: f64, m: f64) -> f64 {
    let l = e.ln();
    let zeta = -l / (std::f64::consts::PI.powi(2) + l * l).sqrt();
    2.0 * zeta * (k * m).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_case_is_valid_and_round_trips() {
        let c = Case::default();
        c.validate().unwrap();
        let again = Case::from_toml(&c.to_toml()).unwrap();
        assert_eq!(c, again);
        // An empty file is the default.
        assert_eq!(Case::from_toml("").unwrap(), c);
    }

    /// Issue 16: a calibration the coil cannot meet, and a film far below any real
    /// one (1e-300 m passed `check` and then failed the run with a non-finite state).
    #[test]
    fn impossible_calibration_and_vanishing_films_are_refused_up_front() {
        let e = Case::from_toml(
            "[drive]\nmode = \"coil_fixed\"\ncalibrate_to = 0.01039\n[coil]\ncurrent = 0.0\n",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("drive.calibrate_to") && e.contains("coil.current = 0"),
            "{e}"
        );
        let e = Case::from_toml("[fluid.reduced]\nfilm_thickness = 1e-300\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("fluid.reduced.film_thickness") && e.contains("1e-300"),
            "{e}"
        );
        // the smallest film allowed runs to a finite state
        let c =
            Case::from_toml("[fluid.reduced]\nfilm_thickness = 1e-7\n[time]\nactuation = 0.05\n")
                .unwrap();
        let (out, _, _) = c.simulate(&mut |_| {}).unwrap();
        assert!((out.x_end - out.x_start).is_finite());
    }

    #[test]
    fn unknown_keys_are_rejected() {
        let e = Case::from_toml("[drive]\nfrequncy = 20.0\n").unwrap_err();
        assert!(e.to_string().contains("frequncy"), "{e}");
        let e = Case::from_toml("[drivee]\n").unwrap_err();
        assert!(e.to_string().contains("drivee"), "{e}");
    }

    #[test]
    fn range_errors_name_key_value_and_range() {
        let e = Case::from_toml("[drive]\nduty = 1.5\n").unwrap_err();
        let s = e.to_string();
        assert!(
            s.contains("drive.duty") && s.contains("1.5") && s.contains("(0, 1]"),
            "{s}"
        );
        let e = Case::from_toml("[fluid]\nviscosity = -1.0\n").unwrap_err();
        assert!(e.to_string().contains("fluid.viscosity"));
    }

    #[test]
    fn with_value_sets_nested_keys() {
        let c = Case::default()
            .with_value("drive.frequency", toml::Value::Float(20.0))
            .unwrap();
        assert_eq!(c.drive.frequency, 20.0);
        assert!(Case::default()
            .with_value("drive.nope", toml::Value::Float(1.0))
            .is_err());
        assert!(Case::default()
            .with_value("drive.duty", toml::Value::Float(2.0))
            .is_err());
    }

    #[test]
    fn type_errors_name_the_key_and_unknown_keys_their_section() {
        let e = Case::from_toml("[drive]\nfrequency = \"30\"\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("drive.frequency") && e.contains("must be a number"),
            "{e}"
        );
        assert!(!e.contains("f64"), "{e}");
        let e = Case::from_toml("drive = 3\n").unwrap_err().to_string();
        assert!(
            e.contains("section [drive]") && !e.contains("DriveSpec"),
            "{e}"
        );
        let e = Case::from_toml("[fluid.cfd]\ncel = 1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("`cel`") && e.contains("[fluid.cfd]"), "{e}");
        // an unused [fluid.cfd] (reduced model) is still range-checked
        for bad in ["cell = nan", "film = -1.0", "coupling_interval = inf"] {
            let e = Case::from_toml(&format!("[fluid.cfd]\n{bad}\n"))
                .unwrap_err()
                .to_string();
            let key = bad.split(' ').next().unwrap();
            assert!(e.contains(&format!("fluid.cfd.{key}")), "{bad}: {e}");
        }
        let e = Case::default()
            .with_value("drive.frequency", toml::Value::String("30".into()))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("drive.frequency") && e.contains("must be a number"),
            "{e}"
        );
        // an integer is a number; optional keys pass
        Case::from_toml("[drive]\nfrequency = 30\n").unwrap();
        Case::from_toml("[capsule]\nmagnet_mass = 0.001\n").unwrap();
    }

    #[test]
    fn runs_too_large_to_hold_are_refused_before_they_start() {
        let e = Case::from_toml("[time]\nactuation = 1000.0\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("output.interval") && e.contains("MB"), "{e}");
        let e = Case::from_toml("[output]\ninterval = 1e-7\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("raise output.interval"), "{e}");
        Case::from_toml("[time]\nactuation = 100.0\n[output]\ninterval = 1e-3\n").unwrap();
    }

    #[test]
    fn errors_blame_the_key_that_is_wrong_and_print_numbers_readably() {
        let e = Case::from_toml("[wall]\nthickness = nan\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("wall.thickness") && !e.contains("NaN,"),
            "{e}"
        );
        let e = Case::from_toml("[capsule]\nlength = 1e-300\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("capsule.length") && e.contains("1e-300"),
            "{e}"
        );
        let e = Case::from_toml("[drive]\nfrequency = 1e300\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("1e300") && e.len() < 120, "{e}");
    }

    #[test]
    fn restitution_damping_gives_restitution() {
        // Free contact oscillation: separation after half a damped period; the speed
        // ratio is exp(-zeta pi / sqrt(1 - zeta^2)).
        let (k, m, e) = (1e5, 1e-3, 0.5);
        let c = restitution_damping(e, k, m);
        let zeta = c / (2.0 * (k * m).sqrt());
        let ratio = (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
        assert!((ratio - e).abs() < 1e-12);
    }
}
