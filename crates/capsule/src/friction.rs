//! Coulomb friction between the capsule shell and the wall, with true stick-slip.
//!
//! Sliding at velocity v != 0: F_f = -mu_k N sign(v). Sticking (v = 0 exactly): the
//! friction force is whatever reaction keeps the shell still, as long as
//! |F_applied| <= mu_s N; when the applied force reaches the static limit the shell
//! slips in its direction. No regularisation: a stuck shell does not creep. The
//! transitions are located as events by [`crate::dynamics`].

/// Sliding state of the shell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Slide {
    /// At rest, friction holding.
    Stick,
    /// Sliding forward (v > 0).
    Forward,
    /// Sliding backward (v < 0).
    Backward,
}

impl Slide {
    /// +1, 0 or -1.
    pub fn sign(self) -> f64 {
        match self {
            Slide::Stick => 0.0,
            Slide::Forward => 1.0,
            Slide::Backward => -1.0,
        }
    }
}

/// Coulomb friction coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coulomb {
    /// Kinetic coefficient mu_k.
    pub kinetic: f64,
    /// Static coefficient mu_s >= mu_k.
    pub static_: f64,
}

impl Coulomb {
    /// Friction force \[N\] while sliding in direction `slide` under normal load `n` \[N\].
    pub fn sliding_force(&self, slide: Slide, n: f64) -> f64 {
        -self.kinetic * n * slide.sign()
    }

    /// The state a shell at rest takes under the applied (non-friction) force `f`:
    /// stick when |f| <= mu_s N, otherwise slip in the direction of f.
    pub fn at_rest(&self, f: f64, n: f64) -> Slide {
        if f.abs() <= self.static_ * n {
            Slide::Stick
        } else if f > 0.0 {
            Slide::Forward
        } else {
            Slide::Backward
        }
    }
}
