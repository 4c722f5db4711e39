//! The capsule towed at a constant speed through the half-filled tube
//! (`towed-capsule`, issue 13's check of the cut cells and the free surface under a
//! moving wall at density ratio ~850).
//!
//! In the capsule's frame the capsule stays put, the tube wall slides at -U and the
//! pool enters and leaves the domain's ends at -U (see [`crate::domain`]). Everything
//! the lab frame holds at rest therefore moves at speed U here; the tow itself adds
//! a creeping flow round the capsule (Re = rho U L / mu ~ 0.3 for the baseline). Two
//! things can be checked without a closed form for the whole flow:
//! - the liquid volume: it changes only by what crosses the ends, which the VOF
//!   counts ([`flow::Vof::boundary_inflow`]), so V - V_0 - inflow is conservation's
//!   error;
//! - the speeds: a creeping tow cannot drive the air, 850 times lighter, much faster
//!   than the wall and the capsule drive it, so a speed many times U anywhere is a
//!   numerical current (the spurious currents of surface tension, or the cut cells'
//!   transport), not physics.
//!
//! A run first rests `settle` seconds (the menisci on the tube and the capsule form
//! from the flat start, as in a coupled run's settling) and then tows for `duration`;
//! the speed ramps to U over the first coupling interval.

use crate::{CfdFluid, CfdSettings, TubeProblem};
use capsule::fluid::{FluidError, FluidModel, ShellMotion};
use flow::Solver;

/// A fraction below this is air, above 1 minus it liquid, between them the interface.
const PHASE_TOL: f64 = 1e-3;

/// The fastest cell of one phase: its cell-centred speed and where it is.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Fastest {
    /// Speed, the norm of the face velocities averaged to the centre \[m/s\].
    pub speed: f64,
    /// Cell indices (i, j, k).
    pub cell: [usize; 3],
    /// The cell's volume fraction of liquid.
    pub c: f64,
    /// The cell's open fraction (1 off the solids).
    pub open: f64,
    /// The time it was seen \[s\].
    pub t: f64,
}

/// The fastest cell in the air, in the interface cells and in the liquid.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhaseSpeeds {
    /// Cells with c < 1e-3.
    pub air: Fastest,
    /// Cells with 1e-3 <= c <= 1 - 1e-3.
    pub interface: Fastest,
    /// Cells with c > 1 - 1e-3.
    pub liquid: Fastest,
}

impl PhaseSpeeds {
    /// The fastest of `self` and `other`, phase by phase.
    pub fn max(self, other: PhaseSpeeds) -> PhaseSpeeds {
        let pick = |a: Fastest, b: Fastest| if b.speed > a.speed { b } else { a };
        PhaseSpeeds {
            air: pick(self.air, other.air),
            interface: pick(self.interface, other.interface),
            liquid: pick(self.liquid, other.liquid),
        }
    }

    /// The largest speed of the three \[m/s\].
    pub fn overall(&self) -> f64 {
        self.air
            .speed
            .max(self.interface.speed)
            .max(self.liquid.speed)
    }
}

/// The fastest open cell of each phase in the two-phase flow `s` at time `t`
/// (all zero for a single-phase flow).
pub fn fastest_by_phase(s: &Solver, t: f64) -> PhaseSpeeds {
    let mut out = PhaseSpeeds::default();
    let Some(tp) = s.two_phase.as_ref() else {
        return out;
    };
    let g = s.grid;
    let open = s.embedded.as_ref().map(|e| &e.fractions.cell);
    let vel = flow::vtk::cell_velocity(s);
    for k in 0..g.nz {
        for j in 0..g.ny {
            for i in 0..g.nx {
                let id = g.c(i, j, k);
                let o = open.map_or(1.0, |o| o[id]);
                if o <= 0.0 {
                    continue;
                }
                let speed = vel[id].iter().map(|u| u * u).sum::<f64>().sqrt();
                let c = tp.vof.c[id];
                let slot = if c < PHASE_TOL {
                    &mut out.air
                } else if c > 1.0 - PHASE_TOL {
                    &mut out.liquid
                } else {
                    &mut out.interface
                };
                if speed > slot.speed {
                    *slot = Fastest {
                        speed,
                        cell: [i, j, k],
                        c,
                        open: o,
                        t,
                    };
                }
            }
        }
    }
    out
}

/// What [`towed_capsule`] measured.
#[derive(Debug, Clone, Copy)]
pub struct Tow {
    /// Cells in the grid.
    pub cells: usize,
    /// The fastest cells over the rest (sampled after every coupling interval).
    pub at_rest: PhaseSpeeds,
    /// The fastest cells over the tow (likewise).
    pub towing: PhaseSpeeds,
    /// The largest face speed over the tow \[m/s\].
    pub towing_face: f64,
    /// The largest |V - V_0 - inflow| / V_0 over the run, V the liquid volume in the
    /// domain, inflow what entered through the ends \[-\].
    pub volume_error: f64,
    /// |inflow| / V_0 at the end: how much the ends exchanged \[-\].
    pub exchanged: f64,
    /// Flow steps taken.
    pub steps: usize,
}

/// Rests the capsule of `p` on the grid of `s` for `settle` seconds, then tows it at
/// `speed` \[m/s\] for `duration` seconds; `each(t, fluid)` sees the flow after every
/// coupling interval (progress, prints).
pub fn towed_capsule(
    p: TubeProblem,
    s: CfdSettings,
    speed: f64,
    settle: f64,
    duration: f64,
    mut each: impl FnMut(f64, &CfdFluid),
) -> Result<Tow, FluidError> {
    let mut f = CfdFluid::new(p, s).map_err(|e| FluidError {
        t: 0.0,
        reason: format!("the flow could not be set up: {e}"),
    })?;
    let volume = |f: &CfdFluid| {
        f.solver()
            .two_phase
            .as_ref()
            .map_or((0.0, 0.0), |tp| (tp.vof.volume(), tp.vof.boundary_inflow))
    };
    let (v0, in0) = volume(&f);
    let t_end = settle + duration;
    let (mut t0, mut at_rest, mut towing) = (0.0, PhaseSpeeds::default(), PhaseSpeeds::default());
    let (mut towing_face, mut volume_error, mut inflow) = (0.0f64, 0.0f64, in0);
    while t0 < t_end - 1e-12 {
        let t1 = (t0 + s.coupling_interval).min(t_end);
        let resting = t1 <= settle + 1e-12;
        // at rest while settling; the speed ramps up over the first interval of the tow
        let (u, a, x) = if resting {
            (0.0, 0.0, 0.0)
        } else if t0 <= settle + 1e-12 {
            (speed, speed / (t1 - t0), speed * (t1 - settle))
        } else {
            (speed, 0.0, speed * (t1 - settle))
        };
        f.advance(&ShellMotion { t0, t1, x, u, a })?;
        let seen = fastest_by_phase(f.solver(), t1);
        if resting {
            at_rest = at_rest.max(seen);
        } else {
            towing = towing.max(seen);
            towing_face = towing_face.max(f.solver().max_face_speed());
        }
        let v;
        (v, inflow) = volume(&f);
        if v0 > 0.0 {
            volume_error = volume_error.max(((v - v0) - (inflow - in0)).abs() / v0);
        }
        each(t1, &f);
        t0 = t1;
    }
    Ok(Tow {
        cells: f.cells(),
        at_rest,
        towing,
        towing_face,
        volume_error,
        exchanged: if v0 > 0.0 {
            (inflow - in0).abs() / v0
        } else {
            0.0
        },
        steps: f.stats().steps,
    })
}
