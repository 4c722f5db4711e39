//! The run summary: what a user reads first, and what sweeps tabulate.
//!
//! Besides displacement and speed it states the regime the capsule is in, because
//! the paper's premise (friction holds the capsule while the magnet winds up, impacts
//! move it) is not guaranteed: the coil's pull is an external force whose mean,
//! duty x amplitude, may exceed the Coulomb limit, in which case the capsule is towed
//! and the fluid sets its speed (SYSTEM brief, section 3).

use crate::case::{Case, Derived};
use crate::simulation::{EnergyBudget, ImpulseBudget, RunOutput};
use serde::Serialize;

/// Summary of one run (SI units).
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Shell displacement over the actuation time \[m\].
    pub displacement: f64,
    /// Mean speed over the actuation time \[m/s\].
    pub mean_speed: f64,
    /// Largest shell speed \[m/s\].
    pub max_speed: f64,
    /// Reynolds number rho U 2R / mu at the mean speed.
    pub reynolds_mean: f64,
    /// Reynolds number at the largest speed.
    pub reynolds_max: f64,
    /// Largest front (primary) stop force \[N\].
    pub peak_impact_front: f64,
    /// Largest back (secondary) stop force \[N\].
    pub peak_impact_back: f64,
    /// Number of front impacts during the run.
    pub impacts_front: usize,
    /// Number of back impacts during the run.
    pub impacts_back: usize,
    /// Fraction of the actuation spent stuck.
    pub stick_fraction: f64,
    /// Mean pull (duty x amplitude) over the Coulomb limit mu_s N.
    pub pull_to_friction_ratio: f64,
    /// Regime, in words.
    pub regime: String,
    /// Energy budget \[J\].
    pub energy: EnergyBudget,
    /// Impulse budget over the actuation \[N s\].
    pub impulse: ImpulseBudget,
    /// Largest estimated gauge pressure on the capsule surface \[Pa\] (None if unknown).
    pub surface_pressure_max: Option<f64>,
    /// Peak contact pressure on the wall at the end \[Pa\].
    pub wall_peak_pressure: f64,
    /// Contact half-width on the wall \[m\].
    pub wall_contact_half_width: f64,
    /// Contact half-width over layer thickness (Hertz assumes it small).
    pub wall_half_space_ratio: f64,
    /// Derived inputs (masses, loads, drive amplitude and its source, fluid coefficients).
    pub derived: Derived,
    /// Fluid model used.
    pub fluid_model: String,
    /// Accepted integration steps.
    pub steps: usize,
    /// Located events.
    pub events: usize,
    /// What a reader should know about this run's validity (empty when nothing).
    pub warnings: Vec<String>,
}

impl Summary {
    /// Builds the summary of a finished run.
    pub fn new(case: &Case, d: &Derived, fluid_model: &str, out: &RunOutput) -> Self {
        let t = case.time.actuation;
        let disp = out.x_end - out.x_start;
        let mean_speed = if t > 0.0 { disp / t } else { 0.0 };
        let re = |u: f64| {
            case.fluid.density * u.abs() * 2.0 * case.capsule.radius / case.fluid.viscosity
        };
        let (re_mean, re_max) = if fluid_model == "none" {
            (0.0, 0.0)
        } else {
            (re(mean_speed), re(out.max_speed))
        };
        let ratio = if d.friction_limit > 0.0 {
            d.mean_pull.abs() / d.friction_limit
        } else {
            f64::INFINITY
        };
        let regime = classify(out.stick_fraction, ratio);
        let contact = out.contact;
        Self {
            displacement: disp,
            mean_speed,
            max_speed: out.max_speed,
            reynolds_mean: re_mean,
            reynolds_max: re_max,
            peak_impact_front: out.peak_front,
            peak_impact_back: out.peak_back,
            impacts_front: out.impacts.iter().filter(|i| i.front).count(),
            impacts_back: out.impacts.iter().filter(|i| !i.front).count(),
            stick_fraction: out.stick_fraction,
            pull_to_friction_ratio: ratio,
            regime,
            energy: out.energy,
            impulse: out.impulse,
            surface_pressure_max: (!out.p_surface_max.is_nan()).then_some(out.p_surface_max),
            wall_peak_pressure: contact.peak_pressure,
            wall_contact_half_width: contact.half_width,
            wall_half_space_ratio: contact.half_width / case.wall.thickness,
            derived: d.clone(),
            fluid_model: fluid_model.to_string(),
            steps: out.steps,
            events: out.events,
            warnings: warnings(case, out),
        }
    }
}

/// Conditions under which the run's answer leaves what the model represents.
fn warnings(case: &Case, out: &RunOutput) -> Vec<String> {
    let mut w = Vec::new();
    let travel = (out.x_end - out.x_start).abs();
    if travel > case.tube.length {
        w.push(format!(
            "the capsule travelled {travel:.3} m, beyond the tube's length tube.length = {} m: the model's tube has no ends",
            case.tube.length
        ));
    }
    w
}

/// Regime from the stuck fraction and the mean-pull-to-friction ratio.
pub fn classify(stick_fraction: f64, pull_ratio: f64) -> String {
    if stick_fraction > 0.98 {
        "held: friction holds the capsule throughout".into()
    } else if stick_fraction > 0.2 {
        format!(
            "stick-slip: stuck {:.0} % of the time; impacts and pull break friction intermittently",
            100.0 * stick_fraction
        )
    } else if pull_ratio.is_infinite() {
        "towed: there is no Coulomb limit (zero normal load or friction coefficient), the capsule slides freely and the fluid sets its speed".into()
    } else if pull_ratio > 1.0 {
        format!(
            "towed: the mean pull is {pull_ratio:.1} x the Coulomb limit, the capsule slides almost always and the fluid sets its speed"
        )
    } else {
        "sliding: the capsule rarely sticks although the mean pull is below the Coulomb limit (impact-driven)".into()
    }
}
