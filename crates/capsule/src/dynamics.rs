//! Vibro-impact dynamics of the magnet and shell (paper Eq. 11):
//!
//!   m_m x_m'' = F - F_i,
//!   (m_s + m_a) x_s'' = F_i + F_f + F_0(x_s'),
//!
//! with F the magnetic force ([`crate::drive`]), F_i the magnet-on-shell force,
//! F_f Coulomb friction ([`crate::friction`]), F_0 the fluid force and m_a the added
//! mass ([`crate::fluid`]). With y = x_m - x_s the magnet's travel in the shell,
//!
//!   F_i = k (y - y_0) + c y' + F_front - F_back,
//!   F_front = k_1 (y - g_1) + c_1 y'   while in contact with the primary (front) stop,
//!   F_back  = k_2 (-g_2 - y) - c_2 y'  while in contact with the secondary (back) stop,
//!
//! each contact force non-negative: a contact starts when the gap closes and ends
//! when its force falls to zero (Kelvin-Voigt stop, no tension). Between these events
//! and the stick-slip transitions the vector field is smooth; [`System::rhs`] is
//! that smooth field for a given [`Mode`] and [`System::event_functions`] gives the
//! functions whose zeros end the mode.
//!
//! The state vector also carries running integrals of power and impulse, so that
//! energy and momentum bookkeeping is integrated to the same order as the motion.

use crate::drive::Drive;
use crate::friction::{Coulomb, Slide};

/// Index of each component of the state vector.
pub mod ix {
    /// Shell displacement x_s \[m\].
    pub const XS: usize = 0;
    /// Shell velocity \[m/s\].
    pub const VS: usize = 1;
    /// Magnet displacement x_m \[m\] (lab frame, from its rest position).
    pub const XM: usize = 2;
    /// Magnet velocity \[m/s\].
    pub const VM: usize = 3;
    /// Work done by the magnetic force, integral of F v_m \[J\].
    pub const W_MAG: usize = 4;
    /// Energy dissipated by the spring's damper \[J\].
    pub const D_DAMPER: usize = 5;
    /// Energy dissipated by contact damping while in contact \[J\].
    pub const D_CONTACT: usize = 6;
    /// Energy dissipated by friction \[J\].
    pub const D_FRICTION: usize = 7;
    /// Energy dissipated by the fluid force F_0 \[J\].
    pub const D_FLUID: usize = 8;
    /// Impulse of the magnetic force \[N s\].
    pub const J_MAG: usize = 9;
    /// Impulse of friction on the shell \[N s\].
    pub const J_FRICTION: usize = 10;
    /// Impulse of the fluid force F_0 on the shell \[N s\].
    pub const J_FLUID: usize = 11;
    /// Impulse of the front stop on the shell \[N s\].
    pub const J_FRONT: usize = 12;
    /// Impulse of the back stop on the shell (negative: backwards) \[N s\].
    pub const J_BACK: usize = 13;
    /// Time spent stuck \[s\].
    pub const T_STICK: usize = 14;
    /// Length of the state vector.
    pub const N: usize = 15;
}

/// State vector.
pub type State = [f64; ix::N];

/// A rigid stop inside the shell, modelled as a spring-dashpot contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// Gap from the magnet's rest position to the stop \[m\].
    pub gap: f64,
    /// Contact stiffness \[N/m\].
    pub stiffness: f64,
    /// Contact damping \[N s/m\].
    pub damping: f64,
}

/// Parameters of the rigid-body model.
#[derive(Debug, Clone)]
pub struct System {
    /// Magnet mass m_m \[kg\].
    pub m_magnet: f64,
    /// Shell mass m_s \[kg\] (total capsule mass minus magnet).
    pub m_shell: f64,
    /// Added mass m_a \[kg\].
    pub m_added: f64,
    /// Spring stiffness k \[N/m\].
    pub k: f64,
    /// Spring damping c \[N s/m\].
    pub c: f64,
    /// Travel y_0 at which the spring is relaxed \[m\].
    pub y0: f64,
    /// Primary (front) stop, at y = +gap.
    pub front: Stop,
    /// Secondary (back) stop, at y = -gap.
    pub back: Stop,
    /// Friction law.
    pub friction: Coulomb,
    /// Normal load on the wall \[N\].
    pub normal_load: f64,
    /// Magnetic drive.
    pub drive: Drive,
}

/// Which smooth vector field applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Mode {
    /// PWM on.
    pub drive_on: bool,
    /// Magnet touching the front stop.
    pub front: bool,
    /// Magnet touching the back stop.
    pub back: bool,
    /// Shell sliding state.
    pub slide: Slide,
}

/// All forces at one state \[N\].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Forces {
    /// Magnetic force on the magnet.
    pub magnetic: f64,
    /// Spring and damper force on the shell.
    pub spring: f64,
    /// Front stop force on the shell (>= 0).
    pub front: f64,
    /// Back stop force magnitude (>= 0; acts backwards on the shell).
    pub back: f64,
    /// Friction on the shell (reaction while stuck).
    pub friction: f64,
    /// Fluid force F_0 on the shell (without the added-mass reaction).
    pub fluid: f64,
    /// Shell acceleration \[m/s^2\].
    pub a_shell: f64,
    /// Magnet acceleration \[m/s^2\].
    pub a_magnet: f64,
}

impl Forces {
    /// Total force of the magnet on the shell F_i.
    pub fn interaction(&self) -> f64 {
        self.spring + self.front - self.back
    }
}

/// Kinds of event that end a mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Event {
    /// The front gap closed.
    FrontOn,
    /// The front contact force fell to zero.
    FrontOff,
    /// The back gap closed.
    BackOn,
    /// The back contact force fell to zero.
    BackOff,
    /// The stuck shell reached the static friction limit.
    Slip,
    /// The sliding shell came to rest.
    Rest,
}

impl System {
    /// Contact force of the front stop if it were engaged (may be negative).
    pub fn front_force(&self, y: f64, vy: f64) -> f64 {
        self.front.stiffness * (y - self.front.gap) + self.front.damping * vy
    }
    /// Contact force of the back stop if it were engaged (may be negative).
    pub fn back_force(&self, y: f64, vy: f64) -> f64 {
        self.back.stiffness * (-self.back.gap - y) - self.back.damping * vy
    }

    /// Forces and accelerations for `mode` at `s`, with `fluid` the fluid model.
    pub fn forces(&self, mode: Mode, s: &State, fluid: &dyn crate::fluid::FluidModel) -> Forces {
        let y = s[ix::XM] - s[ix::XS];
        let vy = s[ix::VM] - s[ix::VS];
        let magnetic = self.drive.force(mode.drive_on, s[ix::XM]);
        let spring = self.k * (y - self.y0) + self.c * vy;
        let front = if mode.front {
            self.front_force(y, vy)
        } else {
            0.0
        };
        let back = if mode.back {
            self.back_force(y, vy)
        } else {
            0.0
        };
        let fi = spring + front - back;
        let a_magnet = (magnetic - fi) / self.m_magnet;
        let (friction, fluid_f, a_shell) = match mode.slide {
            Slide::Stick => {
                let f0 = fluid.axial_force(0.0);
                (-(fi + f0), f0, 0.0)
            }
            sl => {
                let ff = self.friction.sliding_force(sl, self.normal_load);
                let f0 = fluid.axial_force(s[ix::VS]);
                (ff, f0, (fi + ff + f0) / (self.m_shell + self.m_added))
            }
        };
        Forces {
            magnetic,
            spring,
            front,
            back,
            friction,
            fluid: fluid_f,
            a_shell,
            a_magnet,
        }
    }

    /// Time derivative of the state for `mode`.
    pub fn rhs(&self, mode: Mode, s: &State, fluid: &dyn crate::fluid::FluidModel) -> State {
        let f = self.forces(mode, s, fluid);
        let vy = s[ix::VM] - s[ix::VS];
        let vs = if mode.slide == Slide::Stick {
            0.0
        } else {
            s[ix::VS]
        };
        let mut d = [0.0; ix::N];
        d[ix::XS] = vs;
        d[ix::VS] = f.a_shell;
        d[ix::XM] = s[ix::VM];
        d[ix::VM] = f.a_magnet;
        d[ix::W_MAG] = f.magnetic * s[ix::VM];
        d[ix::D_DAMPER] = self.c * vy * vy;
        d[ix::D_CONTACT] = if mode.front {
            self.front.damping * vy * vy
        } else {
            0.0
        } + if mode.back {
            self.back.damping * vy * vy
        } else {
            0.0
        };
        d[ix::D_FRICTION] = -f.friction * vs;
        d[ix::D_FLUID] = -f.fluid * vs;
        d[ix::J_MAG] = f.magnetic;
        d[ix::J_FRICTION] = f.friction;
        d[ix::J_FLUID] = f.fluid;
        d[ix::J_FRONT] = f.front;
        d[ix::J_BACK] = -f.back;
        d[ix::T_STICK] = if mode.slide == Slide::Stick { 1.0 } else { 0.0 };
        d
    }

    /// Event functions of `mode`: each is positive while the mode holds and its zero
    /// ends it. Returns up to four (event, value) pairs.
    pub fn event_functions(
        &self,
        mode: Mode,
        s: &State,
        fluid: &dyn crate::fluid::FluidModel,
    ) -> ([(Event, f64); 4], usize) {
        let y = s[ix::XM] - s[ix::XS];
        let vy = s[ix::VM] - s[ix::VS];
        let mut out = [(Event::Rest, 0.0); 4];
        let mut n = 0;
        let mut push = |e: Event, g: f64| {
            out[n] = (e, g);
            n += 1;
        };
        // Scale gaps to forces so all event functions have comparable magnitudes.
        if mode.front {
            push(Event::FrontOff, self.front_force(y, vy));
        } else {
            push(Event::FrontOn, self.front.stiffness * (self.front.gap - y));
        }
        if mode.back {
            push(Event::BackOff, self.back_force(y, vy));
        } else {
            push(Event::BackOn, self.back.stiffness * (y + self.back.gap));
        }
        let limit = self.friction.static_ * self.normal_load;
        match mode.slide {
            Slide::Stick => {
                let f = self.forces(mode, s, fluid);
                let fapp = f.interaction() + f.fluid;
                push(Event::Slip, limit - fapp.abs());
            }
            Slide::Forward => push(Event::Rest, s[ix::VS]),
            Slide::Backward => push(Event::Rest, -s[ix::VS]),
        }
        (out, n)
    }

    /// Applied (non-friction) force on a shell at rest \[N\]: F_i + F_0(0).
    pub fn applied_at_rest(
        &self,
        mode: Mode,
        s: &State,
        fluid: &dyn crate::fluid::FluidModel,
    ) -> f64 {
        let m = Mode {
            slide: Slide::Stick,
            ..mode
        };
        let f = self.forces(m, s, fluid);
        f.interaction() + f.fluid
    }

    /// Stored mechanical energy \[J\]: kinetic (shell, added mass, magnet) + spring +
    /// engaged contacts.
    pub fn stored_energy(&self, mode: Mode, s: &State) -> f64 {
        let y = s[ix::XM] - s[ix::XS];
        let mut e = 0.5 * (self.m_shell + self.m_added) * s[ix::VS].powi(2)
            + 0.5 * self.m_magnet * s[ix::VM].powi(2)
            + 0.5 * self.k * (y - self.y0).powi(2);
        if mode.front {
            e += 0.5 * self.front.stiffness * (y - self.front.gap).max(0.0).powi(2);
        }
        if mode.back {
            e += 0.5 * self.back.stiffness * (-self.back.gap - y).max(0.0).powi(2);
        }
        e
    }
}
