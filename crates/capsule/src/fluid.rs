//! The one coupling interface between the capsule and any fluid model.
//!
//! The capsule translates along x and does not turn. Its fluid load is split as
//! (NUMERICS brief, "coupling without the added-mass trap")
//!
//!   F_x = F_0(u) - m_a a,
//!
//! where m_a is the added mass for axial acceleration and F_0 the rest of the axial
//! force as a function of the shell velocity u. The rigid-body integrator moves m_a to
//! the left-hand side, (m_shell + m_a) a = ..., so impacts that make the acceleration
//! jump stay stable. A CFD model supplies m_a from its unit-acceleration pressure
//! solve and F_0 from its current flow, linearised in u over one coupling interval;
//! the reduced-order model ([`crate::reduced_fluid`]) supplies both in closed form.
//!
//! Nothing here knows about grids; nothing in a flow solver needs to know about
//! capsules beyond implementing this trait in an adapter.

/// Motion of the shell over one coupling interval, handed to [`FluidModel::advance`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShellMotion {
    /// Start of the interval \[s\].
    pub t0: f64,
    /// End of the interval \[s\].
    pub t1: f64,
    /// Shell displacement at t1 \[m\].
    pub x: f64,
    /// Shell velocity at t1 \[m/s\].
    pub u: f64,
    /// Mean shell acceleration over the interval \[m/s^2\].
    pub a: f64,
}

/// Decomposition of the axial fluid force at one velocity, for reporting \[N\].
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct ForceBreakdown {
    /// Viscous shear on the wetted shell.
    pub shear: f64,
    /// Pressure drag from driving the displaced liquid back past the capsule.
    pub blockage: f64,
    /// Inertial (form) drag.
    pub form: f64,
}

impl ForceBreakdown {
    /// Sum of the parts \[N\].
    pub fn total(&self) -> f64 {
        self.shear + self.blockage + self.form
    }
}

/// Surface pressure summary \[Pa, gauge relative to the gas\].
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SurfacePressure {
    /// Largest pressure on the wetted capsule surface.
    pub max: f64,
    /// Area-weighted mean over the wetted surface.
    pub mean: f64,
}

/// Error a fluid model may raise (for example a CFD run diverging).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("fluid model failed at t = {t:.6} s: {reason}")]
pub struct FluidError {
    /// Simulation time of the failure \[s\].
    pub t: f64,
    /// What went wrong.
    pub reason: String,
}

/// What the capsule dynamics needs from a fluid model.
pub trait FluidModel: Send {
    /// Short name for reports.
    fn name(&self) -> &str;

    /// Added mass for axial acceleration m_a \[kg\], constant over a coupling interval.
    fn added_mass(&self) -> f64;

    /// Axial fluid force F_0 \[N\] on the shell at velocity `u` \[m/s\], excluding the
    /// added-mass reaction. Must be continuous in u; called inside the integrator.
    fn axial_force(&self, u: f64) -> f64;

    /// The same force split into its parts, for reporting.
    fn breakdown(&self, u: f64) -> ForceBreakdown;

    /// Vertical fluid force on the capsule \[N\], positive up (buoyancy plus lift).
    fn vertical_force(&self) -> f64;

    /// Surface pressure at velocity u and acceleration a, when the model knows it.
    fn surface_pressure(&self, u: f64, a: f64) -> Option<SurfacePressure>;

    /// Longest interval \[s\] between calls to [`FluidModel::advance`]; None when the
    /// model has no state of its own.
    fn coupling_interval(&self) -> Option<f64> {
        None
    }

    /// Advances the fluid over one coupling interval given the shell's motion.
    fn advance(&mut self, _motion: &ShellMotion) -> Result<(), FluidError> {
        Ok(())
    }

    /// The model's evolving state as bytes, for checkpoints (None: it has none).
    fn save_state(&self) -> Option<Vec<u8>> {
        None
    }

    /// Restores what [`FluidModel::save_state`] returned, into a model built from the
    /// same case.
    fn restore_state(&mut self, _bytes: &[u8]) -> Result<(), FluidError> {
        Ok(())
    }
}

/// No fluid at all (dry tube): zero force, zero added mass. Used by tests and by cases
/// with `fluid.model = "none"`.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoFluid;

impl FluidModel for NoFluid {
    fn name(&self) -> &str {
        "none"
    }
    fn added_mass(&self) -> f64 {
        0.0
    }
    fn axial_force(&self, _u: f64) -> f64 {
        0.0
    }
    fn breakdown(&self, _u: f64) -> ForceBreakdown {
        ForceBreakdown::default()
    }
    fn vertical_force(&self) -> f64 {
        0.0
    }
    fn surface_pressure(&self, _u: f64, _a: f64) -> Option<SurfacePressure> {
        None
    }
}
