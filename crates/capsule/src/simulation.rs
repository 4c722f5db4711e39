//! The time loop: settling, actuation, event-accurate integration, sampling and the
//! run summary.
//!
//! Within a mode the state is advanced by adaptive Dormand-Prince 5(4) steps
//! ([`crate::integrator`]). After every trial step the mode's event functions
//! ([`System::event_functions`]) are checked; a sign change is located by
//! re-integration to within `event_tolerance` seconds and the step is cut there, so
//! no impact or stick-slip transition is stepped over. PWM edges, output instants and
//! fluid coupling instants are hit exactly by shortening the step.

use crate::dynamics::{ix, Event, Forces, Mode, State, System};
use crate::fluid::{FluidError, FluidModel, ShellMotion};
use crate::friction::Slide;
use crate::integrator::{dp45_step, error_norm, locate_event};
use crate::wall::{ContactState, WallContact};

/// Most integrator steps a run may take (the baseline takes ~3e4 per simulated second).
pub const MAX_STEPS: f64 = 2e8;
/// Steps after which the projected total is checked against [`MAX_STEPS`].
const PROJECTION_START: usize = 100_000;

/// Integration and output settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunConfig {
    /// End of settling = start of actuation \[s\].
    pub settle_time: f64,
    /// Duration of actuation \[s\].
    pub actuation_time: f64,
    /// Interval between output samples \[s\].
    pub output_interval: f64,
    /// Relative tolerance of the step-size control.
    pub rtol: f64,
    /// Time tolerance of event location \[s\].
    pub event_tolerance: f64,
    /// Largest step \[s\].
    pub max_step: f64,
}

/// One output sample.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sample {
    /// Time \[s\].
    pub t: f64,
    /// Shell displacement \[m\].
    pub x_shell: f64,
    /// Shell velocity \[m/s\].
    pub v_shell: f64,
    /// Magnet displacement \[m\].
    pub x_magnet: f64,
    /// Magnet velocity \[m/s\].
    pub v_magnet: f64,
    /// Magnetic force \[N\].
    pub f_magnetic: f64,
    /// Impact (front minus back stop) force on the shell \[N\].
    pub f_impact: f64,
    /// Spring and damper force on the shell \[N\].
    pub f_spring: f64,
    /// Friction force on the shell \[N\].
    pub f_friction: f64,
    /// Fluid force on the shell, including the added-mass reaction \[N\].
    pub f_fluid: f64,
    /// Whether the shell is stuck.
    pub stuck: bool,
    /// Largest gauge pressure on the capsule surface \[Pa\] (NaN if unknown).
    pub p_surface_max: f64,
    /// Peak wall contact pressure \[Pa\].
    pub p_contact: f64,
    /// Area-weighted mean gauge pressure on the capsule surface \[Pa\] (NaN if unknown).
    pub p_surface_mean: f64,
}

/// A located impact: the start of a contact with a stop.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Impact {
    /// Time of first touch \[s\].
    pub t: f64,
    /// true for the front (primary) stop.
    pub front: bool,
    /// Relative approach speed \[m/s\].
    pub speed: f64,
    /// Magnet travel in the shell at the located instant \[m\] (equals the gap up to
    /// speed x event tolerance).
    pub travel: f64,
}

/// Energy bookkeeping over the whole run \[J\].
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnergyBudget {
    /// Work done by the magnetic force.
    pub input: f64,
    /// Dissipated by the spring damper.
    pub damper: f64,
    /// Dissipated by contact damping.
    pub contact: f64,
    /// Elastic energy left in a stop when its force fell to zero (lost at release).
    pub release: f64,
    /// Dissipated by friction.
    pub friction: f64,
    /// Dissipated by the fluid.
    pub fluid: f64,
    /// Stored energy at the end minus at the start.
    pub stored_change: f64,
    /// input - (all dissipation + stored change); zero up to integration error.
    pub residual: f64,
}

/// Impulse bookkeeping over the actuation \[N s\].
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImpulseBudget {
    /// Magnetic force (external, on the magnet).
    pub magnetic: f64,
    /// Friction on the shell.
    pub friction: f64,
    /// Fluid on the shell (without added mass).
    pub fluid: f64,
    /// Front stop on the shell.
    pub front_stop: f64,
    /// Back stop on the shell.
    pub back_stop: f64,
    /// Final momentum minus initial, magnet + shell + added mass.
    pub momentum_change: f64,
}

/// Raw results of one run.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct RunOutput {
    /// Samples at the output interval.
    pub samples: Vec<Sample>,
    /// Every impact located.
    pub impacts: Vec<Impact>,
    /// Energy budget over the run.
    pub energy: EnergyBudget,
    /// Impulse budget over the actuation.
    pub impulse: ImpulseBudget,
    /// Shell displacement at the start of actuation \[m\].
    pub x_start: f64,
    /// Shell displacement at the end of actuation \[m\].
    pub x_end: f64,
    /// Fraction of the actuation time the shell was stuck.
    pub stick_fraction: f64,
    /// Largest front and back stop forces \[N\].
    pub peak_front: f64,
    /// Largest back stop force \[N\].
    pub peak_back: f64,
    /// Largest shell speed during actuation \[m/s\].
    pub max_speed: f64,
    /// Largest surface pressure seen \[Pa\] (NaN if the model gives none).
    pub p_surface_max: f64,
    /// Wall contact at the end.
    pub contact: ContactState,
    /// Number of accepted integration steps.
    pub steps: usize,
    /// Number of events located.
    pub events: usize,
}

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The state stopped being finite or the step size collapsed.
    #[error(
        "simulation diverged at t = {t:.6} s: {reason} (shell x = {x:.3e} m, v = {v:.3e} m/s)"
    )]
    Diverged {
        /// Time \[s\].
        t: f64,
        /// What happened.
        reason: String,
        /// Shell displacement \[m\].
        x: f64,
        /// Shell velocity \[m/s\].
        v: f64,
    },
    /// The fluid model failed.
    #[error(transparent)]
    Fluid(#[from] FluidError),
    /// A checkpoint could not be taken or written.
    #[error("checkpoint at t = {t:.6} s failed: {reason}")]
    Checkpoint {
        /// Time \[s\].
        t: f64,
        /// Why.
        reason: String,
    },
    /// Stopped after a checkpoint, as [`RunControl::stop_after`] asked.
    #[error("stopped after the checkpoint at t = {t:.6} s (as asked)")]
    Stopped {
        /// Time \[s\].
        t: f64,
    },
}

/// Everything the time loop carries from one accepted step to the next, with the
/// wall's memory and the fluid model's own state: a run continued from it
/// ([`RunControl::resume`]) ends with the same bits as one that never stopped.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Checkpoint {
    s: State,
    mode: Mode,
    t: f64,
    h: f64,
    out: RunOutput,
    e_start: f64,
    s_act: Option<State>,
    m_added_act: f64,
    next_out: f64,
    n_out: usize,
    next_couple: Option<f64>,
    couple_t0: f64,
    couple_v0: f64,
    last_progress: f64,
    weight: f64,
    next_checkpoint: f64,
    m_added: f64,
    normal_load: f64,
    wall: (f64, f64),
    /// The fluid model's state ([`FluidModel::save_state`]; None: it has none).
    pub fluid: Option<Vec<u8>>,
}

impl Checkpoint {
    /// Simulation time of the checkpoint \[s\].
    pub fn time(&self) -> f64 {
        self.t
    }
}

/// Checkpoints and resumption of a run.
pub struct RunControl<'a> {
    /// Simulated time between checkpoints \[s\] (None: none). They are taken at the end
    /// of the first step (for a fluid with state: the first coupling) at or after each
    /// multiple.
    pub checkpoint_every: Option<f64>,
    /// Receives each checkpoint (to write it); an error stops the run.
    pub on_checkpoint: &'a mut dyn FnMut(&Checkpoint) -> Result<(), String>,
    /// Continue from this checkpoint instead of starting from rest (the same case).
    pub resume: Option<Checkpoint>,
    /// Stop with [`SimError::Stopped`] right after the first checkpoint at or after
    /// this time, as a killed run would (tests of resumption).
    pub stop_after: Option<f64>,
}

/// Runs the simulation from rest. `progress` is called with the fraction done.
pub fn run(
    sys: &mut System,
    fluid: &mut dyn FluidModel,
    wall: &mut WallContact,
    cfg: &RunConfig,
    progress: &mut dyn FnMut(f64),
) -> Result<RunOutput, SimError> {
    let mut skip = |_: &Checkpoint| Ok(());
    let mut ctl = RunControl {
        checkpoint_every: None,
        on_checkpoint: &mut skip,
        resume: None,
        stop_after: None,
    };
    run_with(sys, fluid, wall, cfg, progress, &mut ctl)
}

/// [`run`] with checkpoints, or continued from one.
pub fn run_with(
    sys: &mut System,
    fluid: &mut dyn FluidModel,
    wall: &mut WallContact,
    cfg: &RunConfig,
    progress: &mut dyn FnMut(f64),
    ctl: &mut RunControl,
) -> Result<RunOutput, SimError> {
    let t_act = cfg.settle_time;
    let t_end = cfg.settle_time + cfg.actuation_time;
    sys.m_added = fluid.added_mass();
    // the capsule's weight less what the wall carries: the fluid's vertical force
    let mut weight = sys.normal_load + fluid.vertical_force();
    let mut s: State = [0.0; ix::N];
    // Magnet starts at the spring's rest travel (inside the gaps if y0 is).
    s[ix::XM] = sys.y0;
    let mut mode = Mode {
        drive_on: false,
        front: false,
        back: false,
        slide: Slide::Stick,
    };
    mode.front = sys.y0 >= sys.front.gap;
    mode.back = sys.y0 <= -sys.back.gap;
    wall.advance(0.0, sys.normal_load);

    let atol = [1e-12, 1e-9, 1e-12, 1e-9];
    let mut t = 0.0;
    let mut h = cfg.max_step.min(1e-5);
    let mut out = RunOutput {
        samples: Vec::with_capacity((t_end / cfg.output_interval) as usize + 2),
        impacts: Vec::new(),
        energy: EnergyBudget::default(),
        impulse: ImpulseBudget::default(),
        x_start: 0.0,
        x_end: 0.0,
        stick_fraction: 0.0,
        peak_front: 0.0,
        peak_back: 0.0,
        max_speed: 0.0,
        p_surface_max: f64::NAN,
        contact: wall.state(),
        steps: 0,
        events: 0,
    };
    let mut e_start = sys.stored_energy(mode, &s);
    let mut s_act: Option<State> = None;
    let mut m_added_act = sys.m_added;
    let mut next_out: f64 = 0.0;
    let mut n_out = 0usize;
    let mut next_couple = fluid.coupling_interval().map(|dt| dt.min(t_end));
    let mut couple_t0 = 0.0;
    let mut couple_v0 = 0.0;
    let mut last_progress: f64 = 0.0;
    let mut next_checkpoint = ctl.checkpoint_every.unwrap_or(f64::INFINITY);
    if let Some(c) = ctl.resume.take() {
        if let Some(bytes) = &c.fluid {
            fluid.restore_state(bytes)?;
        }
        s = c.s;
        mode = c.mode;
        t = c.t;
        h = c.h;
        out = c.out;
        e_start = c.e_start;
        s_act = c.s_act;
        m_added_act = c.m_added_act;
        next_out = c.next_out;
        n_out = c.n_out;
        next_couple = c.next_couple;
        couple_t0 = c.couple_t0;
        couple_v0 = c.couple_v0;
        last_progress = c.last_progress;
        weight = c.weight;
        next_checkpoint = c.next_checkpoint;
        sys.m_added = c.m_added;
        sys.normal_load = c.normal_load;
        wall.restore_memory(c.wall);
    }
    // Round-off margin on times.
    let eps_t = 1e-12;

    let record = |out: &mut RunOutput,
                  t: f64,
                  s: &State,
                  mode: Mode,
                  f: &Forces,
                  fluid: &dyn FluidModel,
                  wall: &WallContact| {
        let (p, p_mean) = fluid
            .surface_pressure(s[ix::VS], f.a_shell)
            .map_or((f64::NAN, f64::NAN), |p| (p.max, p.mean));
        out.samples.push(Sample {
            t,
            x_shell: s[ix::XS],
            v_shell: s[ix::VS],
            x_magnet: s[ix::XM],
            v_magnet: s[ix::VM],
            f_magnetic: f.magnetic,
            f_impact: f.front - f.back,
            f_spring: f.spring,
            f_friction: f.friction,
            f_fluid: f.fluid - fluid.added_mass() * f.a_shell,
            stuck: mode.slide == Slide::Stick,
            p_surface_max: p,
            p_contact: wall.state().peak_pressure,
            p_surface_mean: p_mean,
        });
    };

    loop {
        // Hard stops: PWM edge, output sample, coupling, actuation start, end.
        let mut t_hard = t_end;
        if let Some(ts) = sys.drive.pwm.next_switch(t) {
            t_hard = t_hard.min(ts);
        }
        if t < t_act - eps_t {
            t_hard = t_hard.min(t_act);
        }
        t_hard = t_hard.min(next_out.max(t));
        if let Some(tc) = next_couple {
            t_hard = t_hard.min(tc);
        }
        // Record at output instants.
        if t >= next_out - eps_t {
            let f = sys.forces(mode, &s, fluid);
            record(&mut out, t, &s, mode, &f, fluid, wall);
            n_out += 1;
            next_out = n_out as f64 * cfg.output_interval;
            if t >= t_end - eps_t {
                break;
            }
            continue;
        }
        if t >= t_end - eps_t {
            let f = sys.forces(mode, &s, fluid);
            record(&mut out, t, &s, mode, &f, fluid, wall);
            break;
        }
        if s_act.is_none() && t >= t_act - eps_t {
            s_act = Some(s);
            m_added_act = sys.m_added;
            out.x_start = s[ix::XS];
        }

        // Consistency of the mode with the state (see dynamics docs): a contact that
        // presses while flagged open, or a stuck shell past the static limit.
        mode = consistent_mode(sys, mode, &s, fluid);
        mode.drive_on = sys.drive.pwm.is_on(t + 0.5 * eps_t.max(1e-15));

        let hstep = h.min(cfg.max_step).min(t_hard - t);
        let f = |tt: f64, y: &State| {
            let _ = tt;
            sys.rhs(mode, y, fluid)
        };
        let (y1, err) = dp45_step(&f, t, &s, hstep);
        let en = error_norm(&s, &y1, &err, &atol, cfg.rtol);
        if !en.is_finite() || y1.iter().any(|v| !v.is_finite()) {
            return Err(SimError::Diverged {
                t,
                reason: "non-finite state".into(),
                x: s[ix::XS],
                v: s[ix::VS],
            });
        }
        if en > 1.0 {
            h = hstep * (0.9 * en.powf(-0.2)).max(0.2);
            if h < 1e-15 {
                return Err(SimError::Diverged {
                    t,
                    reason: format!("step size collapsed to {h:.1e} s"),
                    x: s[ix::XS],
                    v: s[ix::VS],
                });
            }
            continue;
        }
        // Events: the earliest sign change from non-negative to negative.
        let (g0, n0) = sys.event_functions(mode, &s, fluid);
        let (g1, _) = sys.event_functions(mode, &y1, fluid);
        let mut best: Option<(f64, State, Event)> = None;
        for k in 0..n0 {
            let (ev, a) = g0[k];
            let b = g1[k].1;
            if a >= 0.0 && b < 0.0 {
                let gk = |_t: f64, y: &State| {
                    let (g, _) = sys.event_functions(mode, y, fluid);
                    g[k].1
                };
                let (he, ye) = locate_event(&f, &gk, t, &s, hstep, (a, b), cfg.event_tolerance);
                if best.as_ref().is_none_or(|(hb, _, _)| he < *hb) {
                    best = Some((he, ye, ev));
                }
            }
        }
        let accepted_h;
        match best {
            Some((he, ye, ev)) => {
                accepted_h = he;
                s = ye;
                t += he;
                out.events += 1;
                mode = apply_event(sys, mode, ev, &mut s, fluid, &mut out, t);
            }
            None => {
                accepted_h = hstep;
                s = y1;
                t += hstep;
                if (t - t_hard).abs() < eps_t {
                    t = t_hard;
                }
            }
        }
        out.steps += 1;
        // A case so stiff that its steps cannot finish (a magnet of almost no mass, say)
        // would run for ever: stop once the steps so far project past the limit.
        if out.steps >= PROJECTION_START && t > 0.0 {
            let projected = out.steps as f64 * t_end / t;
            if projected > MAX_STEPS {
                return Err(SimError::Diverged {
                    t,
                    reason: format!(
                        "too stiff to integrate: {} steps reached only this time, ~{projected:.1e} steps to the end (at most {MAX_STEPS:.0e}); check the masses, stiffnesses and time.rtol",
                        out.steps
                    ),
                    x: s[ix::XS],
                    v: s[ix::VS],
                });
            }
        }
        h = (accepted_h.max(hstep) * (0.9 * en.max(1e-10).powf(-0.2)).min(5.0)).min(cfg.max_step);

        // Peaks and bookkeeping at accepted points.
        let fnow = sys.forces(mode, &s, fluid);
        out.peak_front = out.peak_front.max(fnow.front);
        out.peak_back = out.peak_back.max(fnow.back);
        if t > t_act {
            out.max_speed = out.max_speed.max(s[ix::VS].abs());
            if let Some(p) = fluid.surface_pressure(s[ix::VS], fnow.a_shell) {
                out.p_surface_max = if out.p_surface_max.is_nan() {
                    p.max
                } else {
                    out.p_surface_max.max(p.max)
                };
            }
        }
        // Fluid coupling.
        if let Some(tc) = next_couple {
            if t >= tc - eps_t {
                let motion = ShellMotion {
                    t0: couple_t0,
                    t1: t,
                    x: s[ix::XS],
                    u: s[ix::VS],
                    a: (s[ix::VS] - couple_v0) / (t - couple_t0).max(1e-300),
                };
                fluid.advance(&motion)?;
                // A new added mass (the CFD's, as the interface moves) at a continuous
                // shell velocity changes the momentum (m + m_a) u and the kinetic
                // energy by dm u and dm u^2 / 2: the fluid's doing, booked to it so that
                // both budgets still close.
                let dm = fluid.added_mass() - sys.m_added;
                sys.m_added += dm;
                s[ix::J_FLUID] += dm * s[ix::VS];
                s[ix::D_FLUID] -= 0.5 * dm * s[ix::VS].powi(2);
                // a fluid model with state (the CFD) settles with the capsule at rest:
                // the normal load follows its vertical force until actuation starts
                if t <= t_act + eps_t {
                    sys.normal_load = (weight - fluid.vertical_force()).max(0.0);
                }
                couple_t0 = t;
                couple_v0 = s[ix::VS];
                next_couple = fluid.coupling_interval().map(|dt| (t + dt).min(t_end));
            }
        }
        if t - last_progress > 0.01 * t_end {
            wall.advance(t - last_progress, sys.normal_load);
            last_progress = t;
            progress(t / t_end);
        }
        // Checkpoint: at the end of a step, after the fluid caught up with it.
        let fluid_caught_up = next_couple.is_none_or(|_| couple_t0 == t);
        if t >= next_checkpoint - eps_t && fluid_caught_up && t < t_end - eps_t {
            let every = ctl.checkpoint_every.unwrap_or(f64::INFINITY);
            while next_checkpoint <= t + eps_t {
                next_checkpoint += every;
            }
            let c = Checkpoint {
                s,
                mode,
                t,
                h,
                out: out.clone(),
                e_start,
                s_act,
                m_added_act,
                next_out,
                n_out,
                next_couple,
                couple_t0,
                couple_v0,
                last_progress,
                weight,
                next_checkpoint,
                m_added: sys.m_added,
                normal_load: sys.normal_load,
                wall: wall.memory(),
                fluid: fluid.save_state(),
            };
            (ctl.on_checkpoint)(&c).map_err(|reason| SimError::Checkpoint { t, reason })?;
            if ctl.stop_after.is_some_and(|ts| t >= ts - eps_t) {
                return Err(SimError::Stopped { t });
            }
        }
    }
    progress(1.0);

    let sa = s_act.unwrap_or([0.0; ix::N]);
    out.x_end = s[ix::XS];
    out.stick_fraction = if cfg.actuation_time > 0.0 {
        (s[ix::T_STICK] - sa[ix::T_STICK]) / cfg.actuation_time
    } else {
        0.0
    };
    let e = &mut out.energy;
    e.input = s[ix::W_MAG];
    e.damper = s[ix::D_DAMPER];
    e.contact = s[ix::D_CONTACT];
    e.friction = s[ix::D_FRICTION];
    e.fluid = s[ix::D_FLUID];
    e.stored_change = sys.stored_energy(mode, &s) - e_start;
    e.residual =
        e.input - (e.damper + e.contact + e.release + e.friction + e.fluid + e.stored_change);
    let momentum = |s: &State, m_a: f64| (sys.m_shell + m_a) * s[ix::VS] + sys.m_magnet * s[ix::VM];
    out.impulse = ImpulseBudget {
        magnetic: s[ix::J_MAG] - sa[ix::J_MAG],
        friction: s[ix::J_FRICTION] - sa[ix::J_FRICTION],
        fluid: s[ix::J_FLUID] - sa[ix::J_FLUID],
        front_stop: s[ix::J_FRONT] - sa[ix::J_FRONT],
        back_stop: s[ix::J_BACK] - sa[ix::J_BACK],
        momentum_change: momentum(&s, sys.m_added) - momentum(&sa, m_added_act),
    };
    out.contact = wall.state();
    Ok(out)
}

/// Repairs a mode that the state contradicts (for example a contact that presses
/// while flagged open after a release, or a stuck shell past the static limit).
fn consistent_mode(sys: &System, mut mode: Mode, s: &State, fluid: &dyn FluidModel) -> Mode {
    let y = s[ix::XM] - s[ix::XS];
    let vy = s[ix::VM] - s[ix::VS];
    let ftol = 1e-9;
    if !mode.front && y > sys.front.gap && sys.front_force(y, vy) > ftol {
        mode.front = true;
    }
    if !mode.back && y < -sys.back.gap && sys.back_force(y, vy) > ftol {
        mode.back = true;
    }
    if mode.slide == Slide::Stick {
        let fapp = sys.applied_at_rest(mode, s, fluid);
        let limit = sys.friction.static_ * sys.normal_load;
        // Round-off margin relative to the limit, so that mu = 0 holds nothing.
        if fapp.abs() > limit * (1.0 + 1e-9) + 1e-18 {
            mode.slide = if fapp > 0.0 {
                Slide::Forward
            } else {
                Slide::Backward
            };
        }
    }
    mode
}

/// Switches the mode at a located event and applies its jump conditions.
fn apply_event(
    sys: &System,
    mut mode: Mode,
    ev: Event,
    s: &mut State,
    fluid: &dyn FluidModel,
    out: &mut RunOutput,
    t: f64,
) -> Mode {
    let y = s[ix::XM] - s[ix::XS];
    let vy = s[ix::VM] - s[ix::VS];
    match ev {
        Event::FrontOn => {
            mode.front = true;
            out.impacts.push(Impact {
                t,
                front: true,
                speed: vy.abs(),
                travel: y,
            });
        }
        Event::BackOn => {
            mode.back = true;
            out.impacts.push(Impact {
                t,
                front: false,
                speed: vy.abs(),
                travel: y,
            });
        }
        Event::FrontOff => {
            mode.front = false;
            out.energy.release += 0.5 * sys.front.stiffness * (y - sys.front.gap).max(0.0).powi(2);
        }
        Event::BackOff => {
            mode.back = false;
            out.energy.release += 0.5 * sys.back.stiffness * (-sys.back.gap - y).max(0.0).powi(2);
        }
        Event::Slip => {
            let fapp = sys.applied_at_rest(mode, s, fluid);
            mode.slide = if fapp > 0.0 {
                Slide::Forward
            } else {
                Slide::Backward
            };
        }
        Event::Rest => {
            // Kinetic energy of the residual velocity (below the event tolerance) is
            // removed with the velocity: count it as friction loss.
            let ke = 0.5 * (sys.m_shell + sys.m_added) * s[ix::VS].powi(2);
            s[ix::D_FRICTION] += ke;
            s[ix::VS] = 0.0;
            let fapp = sys.applied_at_rest(mode, s, fluid);
            mode.slide = sys.friction.at_rest(fapp, sys.normal_load);
        }
    }
    mode
}
