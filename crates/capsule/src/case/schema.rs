//! The case file's sections: one struct per `[section]`, each key documented with its
//! unit (SI). The embedded default (`cases/default.toml`) gives every value.

use crate::geometry::LengthRule;
use serde::{Deserialize, Serialize};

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
    /// `coupling` crate and handed in through [`Case::assemble_with`](super::Case::assemble_with).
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
