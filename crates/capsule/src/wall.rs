//! Viscoelastic intestine wall under the capsule: contact width and pressure.
//!
//! The wall is a layer of thickness h of a standard linear solid (the paper's
//! three-parameter model, Eq. 10): relaxation modulus E(t) = E_inf + E_i exp(-t/tau),
//! tau = eta_i / E_i, instantaneous modulus E_0 = E_i + E_inf. Its creep compliance is
//! J(t) = 1/E_inf - (1/E_inf - 1/E_0) exp(-t/tau_c), retardation time
//! tau_c = tau E_0 / E_inf.
//!
//! Contact model: the capsule's cylindrical part presses on the wall along a line
//! (plane strain). With the conformal curvature of the tube, 1/R_eff = 1/R - 1/R_t.
//! Hertz's line contact (Johnson, *Contact Mechanics*, 4.2) gives the half-width
//! b^2 = 4 w R_eff (1 - nu^2) / (pi E) and peak pressure p0 = 2 w / (pi b) for a line
//! load w \[N/m\]. For the viscoelastic layer we use the Lee-Radok solution for a
//! non-decreasing contact: E is replaced by the hereditary integral,
//! b^2(t) = (4 R_eff (1 - nu^2) / pi) integral J(t - s) dw(s), kept with one internal
//! variable q(t) = integral exp(-(t-s)/tau_c) dw(s).
//!
//! Validity: Hertz assumes b << h (half-space). At the paper's loads b ~ 0.16 mm and
//! h = 1 mm; [`WallContact::half_space_ratio`] reports b/h so that a user sees when
//! the assumption weakens. The wall is soft only in the normal direction here: the
//! capsule's sliding (mm/s) is slow against the contact width but the relaxation time
//! (27 s) is long against a 1 s run, so the rolling-type hysteresis loss is neglected.

/// Material and geometry of the wall contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallModel {
    /// Prony modulus E_i \[Pa\].
    pub e_i: f64,
    /// Long-time modulus E_inf \[Pa\].
    pub e_inf: f64,
    /// Dashpot viscosity eta_i \[Pa s\].
    pub eta_i: f64,
    /// Poisson ratio of the layer.
    pub poisson: f64,
    /// Layer thickness \[m\].
    pub thickness: f64,
    /// Effective radius of curvature of the contact \[m\].
    pub r_eff: f64,
    /// Length of line contact \[m\] (the capsule's cylindrical part).
    pub contact_length: f64,
}

impl WallModel {
    /// Instantaneous modulus E_0 = E_i + E_inf \[Pa\].
    pub fn e0(&self) -> f64 {
        self.e_i + self.e_inf
    }
    /// Relaxation time tau = eta_i / E_i \[s\].
    pub fn relaxation_time(&self) -> f64 {
        self.eta_i / self.e_i
    }
    /// Retardation (creep) time tau_c = tau E_0 / E_inf \[s\].
    pub fn retardation_time(&self) -> f64 {
        self.relaxation_time() * self.e0() / self.e_inf
    }
    /// Creep compliance J(t) \[1/Pa\].
    pub fn creep_compliance(&self, t: f64) -> f64 {
        1.0 / self.e_inf
            - (1.0 / self.e_inf - 1.0 / self.e0()) * (-t / self.retardation_time()).exp()
    }
    /// Effective radius for a capsule of radius r in a lumen of radius rt (conformal).
    pub fn conformal_radius(r: f64, rt: f64) -> f64 {
        1.0 / (1.0 / r - 1.0 / rt)
    }
}

/// Time-dependent contact state (one internal variable).
#[derive(Debug, Clone, Copy)]
pub struct WallContact {
    model: WallModel,
    load: f64,
    q: f64,
}

/// Contact quantities at one instant.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContactState {
    /// Normal load on the wall \[N\].
    pub load: f64,
    /// Half-width of the contact strip b \[m\].
    pub half_width: f64,
    /// Peak contact pressure p0 \[Pa\].
    pub peak_pressure: f64,
    /// Mean contact pressure over the strip, w / (2b) \[Pa\].
    pub mean_pressure: f64,
}

impl WallContact {
    /// A wall with no load yet.
    pub fn new(model: WallModel) -> Self {
        Self {
            model,
            load: 0.0,
            q: 0.0,
        }
    }

    /// Advances the internal variable over `dt` \[s\] while the total normal load
    /// changes linearly to `load` \[N\].
    pub fn advance(&mut self, dt: f64, load: f64) {
        let tc = self.model.retardation_time();
        let dw = (load - self.load) / self.model.contact_length;
        let decay = (-dt / tc).exp();
        // Exact for a load ramp: integral of exp(-(t-s)/tc) (dw/dt) ds over the step.
        let ramp = if dt > 0.0 {
            tc / dt * (1.0 - decay)
        } else {
            1.0
        };
        self.q = self.q * decay + dw * ramp;
        self.load = load;
    }

    /// The evolving part (load, internal variable), for checkpoints.
    pub fn memory(&self) -> (f64, f64) {
        (self.load, self.q)
    }

    /// Restores what [`WallContact::memory`] returned.
    pub fn restore_memory(&mut self, (load, q): (f64, f64)) {
        self.load = load;
        self.q = q;
    }

    /// Current contact state.
    pub fn state(&self) -> ContactState {
        let m = &self.model;
        let w = self.load / m.contact_length;
        let comp = w / m.e_inf - (1.0 / m.e_inf - 1.0 / m.e0()) * self.q;
        let b2 = 4.0 * m.r_eff * (1.0 - m.poisson * m.poisson) / std::f64::consts::PI * comp;
        let b = b2.max(0.0).sqrt();
        let (p0, pm) = if b > 0.0 {
            (2.0 * w / (std::f64::consts::PI * b), w / (2.0 * b))
        } else {
            (0.0, 0.0)
        };
        ContactState {
            load: self.load,
            half_width: b,
            peak_pressure: p0,
            mean_pressure: pm,
        }
    }

    /// Ratio b / h of contact half-width to layer thickness (Hertz needs it small).
    pub fn half_space_ratio(&self) -> f64 {
        self.state().half_width / self.model.thickness
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_wall() -> WallModel {
        WallModel {
            e_i: 0.196e6,
            e_inf: 0.757e6,
            eta_i: 5.36e6,
            poisson: 0.49,
            thickness: 1e-3,
            r_eff: WallModel::conformal_radius(5.5e-3, 12e-3),
            contact_length: 15e-3,
        }
    }

    #[test]
    fn step_load_is_elastic_with_instantaneous_modulus_then_creeps_to_long_term() {
        let m = paper_wall();
        let mut c = WallContact::new(m);
        c.advance(0.0, 0.036);
        let w = 0.036 / m.contact_length;
        let estar0 = m.e0() / (1.0 - m.poisson.powi(2));
        let b0 = (4.0 * w * m.r_eff / (std::f64::consts::PI * estar0)).sqrt();
        assert!((c.state().half_width - b0).abs() < 1e-12 * b0);
        // Hertz: p0 = sqrt(w E* / (pi R)).
        let p0 = (w * estar0 / (std::f64::consts::PI * m.r_eff)).sqrt();
        assert!((c.state().peak_pressure - p0).abs() < 1e-9 * p0);
        // Long after: the long-term modulus governs.
        for _ in 0..1000 {
            c.advance(1.0, 0.036);
        }
        let estar_inf = m.e_inf / (1.0 - m.poisson.powi(2));
        let binf = (4.0 * w * m.r_eff / (std::f64::consts::PI * estar_inf)).sqrt();
        assert!((c.state().half_width - binf).abs() < 1e-6 * binf);
    }

    #[test]
    fn creep_follows_compliance_under_constant_load() {
        let m = paper_wall();
        let mut c = WallContact::new(m);
        c.advance(0.0, 0.02);
        for _ in 0..100 {
            c.advance(0.01, 0.02);
        }
        let w = 0.02 / m.contact_length;
        let b2 = 4.0 * m.r_eff * (1.0 - m.poisson.powi(2)) / std::f64::consts::PI
            * w
            * m.creep_compliance(1.0);
        assert!((c.state().half_width.powi(2) - b2).abs() < 1e-9 * b2);
    }
}
