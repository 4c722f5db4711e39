//! [`CfdFluid`]: the capsule's fluid force from the two-phase flow solver, two-way
//! coupled through [`capsule::fluid::FluidModel`].
//!
//! **Coupling without the added-mass trap** (NUMERICS brief). The axial fluid force is
//! split as F_x = F_0 - m_a a. The added mass m_a comes from one projection of a unit
//! impulsive acceleration on the current density field ([`flow::Solver::added_mass`]),
//! refreshed every `added_mass_every` couplings as the interface moves; the rigid-body
//! integrator carries it on its left-hand side, so a shell lighter than the liquid it
//! displaces stays stable. Over a coupling interval [t0, t1] the capsule model hands
//! over the shell's motion (velocity u1 at t1, mean acceleration a); the flow is
//! advanced in the shell's frame with the tube wall at -u(t) = -(u0 + a (t - t0)) and
//! the body force -a along x. The force it then feels, F_flow, contains the reaction
//! to that acceleration, -m_a a, so
//!
//!   F_0 = F_flow + m_a a,
//!
//! which the integrator uses over the next interval, linearised about the velocity u1
//! the flow was advanced with,
//!
//!   F_0(u) = F_0 - D (u - u1),
//!
//! D the drag per unit velocity that the flow itself shows: the least-squares slope
//! through the origin of its F_0 against u over the recent couplings (weights 0.9^k,
//! floored at 0). Without D the drag acts one interval late, which is unstable once
//! the interval exceeds about 2 (m + m_a) / c (a 0.3 g shell in a full closed tube at
//! 0.5 Pa s: c ~ 10 N s/m, the limit ~0.3 ms); with it only the part of the drag that D
//! misses is late. D changes the transients only: where the motion is steady the two
//! forms agree.
//!
//! The integrator carries the added mass implicitly.
//!
//! **Sub-grid film.** The capsule rests on the tissue with a film far thinner than a
//! cell (tens of micrometres); the grid resolves a gap `clearance` of at least a cell.
//! The shear the real film carries beyond the resolved gap's is added from lubrication
//! theory, the Couette shear mu u / h over the conformal gap h(z) = h0 + z^2 / (2
//! R_eff) integrated under the wetted length ([`capsule::reduced_fluid::film_coefficient`],
//! the reduced model's film term):
//!
//!   F_film = -mu u (c(film) - c(clearance)),
//!
//! a function of the shell's velocity that the integrator treats implicitly. It is the
//! hydrodynamic shear only; the solid contact through the film's asperities is the
//! capsule model's Coulomb friction, not counted here. The film thickness is not known
//! from the paper: it is the model's parameter (`fluid.cfd.film`).
//!
//! **Surface pressure.** The flow's pressure on the capsule at the last coupling, plus
//! the inviscid response to the acceleration's change since, (a - a_flow) p_1, with p_1
//! the surface pressure of the unit-acceleration solve: an impact lasts ~0.3 ms, less
//! than a coupling interval, and its pressure peak is this response (the pressure is
//! gauge to the gas at the domain's end).
//!
//! Forces, volumes and masses on the half domain are doubled (mid-plane symmetry).

use crate::domain::{CfdSettings, Layout, TubeProblem, CAPSULE, TUBE};
use crate::snapshots::{mid_plane, Sink, SnapshotPlan};
use capsule::fluid::{FluidError, FluidModel, ForceBreakdown, ShellMotion, SurfacePressure};
use flow::{Axis, FlowError, Solver};

/// Largest flow speed \[m/s\] a capsule run may reach before it is called diverged
/// (the capsule moves at mm/s to cm/s; a flow at 100 m/s is a numerical failure).
pub const SPEED_LIMIT: f64 = 100.0;

/// Counters of the flow's work, for reports and estimates.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CfdStats {
    /// Flow steps taken.
    pub steps: usize,
    /// Couplings done.
    pub couplings: usize,
    /// Largest face speed seen \[m/s\].
    pub max_speed: f64,
}

/// What the coupling remembers between intervals (saved in checkpoints with the flow).
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
struct Memory {
    /// Added mass (whole capsule) \[kg\].
    m_a: f64,
    /// F_0 (whole capsule) \[N\], without the sub-grid film.
    f0: f64,
    /// Velocity the flow was last advanced with \[m/s\].
    u_ref: f64,
    /// Drag slope D \[N s/m\] and its weighted sums (sum F_0 u, sum u^2).
    drag: f64,
    drag_sums: (f64, f64),
    /// Last flow force split into pressure and viscous parts \[N\].
    last_pressure: f64,
    last_viscous: f64,
    /// Vertical force (whole capsule) \[N\].
    fy: f64,
    /// Surface pressure, gauge to the gas (or to the tube's top when full) \[Pa\].
    p_surface: SurfacePressure,
    /// Per capsule surface piece: the flow's gauge pressure at the last coupling and
    /// the area \[Pa, m^2\].
    flow_pressure: Vec<(f64, f64)>,
    /// Per capsule surface piece: the pressure of a unit acceleration \[Pa per m/s^2\].
    unit_pressure: Vec<(f64, f64)>,
    /// The acceleration the flow felt over the last interval \[m/s^2\].
    a_flow: f64,
    stats: CfdStats,
    next_snapshot: usize,
}

/// The CFD fluid model. See the module docs.
pub struct CfdFluid {
    solver: Solver,
    layout: Layout,
    problem: TubeProblem,
    settings: CfdSettings,
    /// Sub-grid film coefficient mu (c(film) - c(clearance)) \[N s/m\].
    film_drag: f64,
    mem: Memory,
    plan: SnapshotPlan,
    sink: Option<Sink>,
}

/// mu (c(film) - c(clearance)) [N s/m]: the sub-grid film's drag per unit velocity.
pub fn film_drag(p: &TubeProblem, s: &CfdSettings) -> f64 {
    let shape = p.shape();
    let c = |h: f64| capsule::reduced_fluid::film_coefficient(&shape, p.lumen_radius, p.depth, h);
    p.liquid.mu * (c(s.film) - c(s.clearance)).max(0.0)
}

/// What a checkpoint of a [`CfdFluid`] holds: the flow's state, the coupling's memory
/// and the pictures taken so far.
#[derive(serde::Serialize, serde::Deserialize)]
struct Saved {
    flow: flow::ns::state::FlowState,
    mem: Memory,
    collected: Option<crate::snapshots::Collected>,
}

fn flow_error(t: f64, e: FlowError) -> FluidError {
    FluidError {
        t,
        reason: format!("CFD: {e}"),
    }
}

impl CfdFluid {
    /// Builds the flow in the capsule's frame, at rest under gravity: the pressure of a
    /// first, very short step gives the hydrostatic vertical force; the added mass is
    /// solved on the initial density field.
    pub fn new(problem: TubeProblem, settings: CfdSettings) -> Result<Self, FlowError> {
        let layout = Layout::new(&problem, &settings);
        let mut solver = layout.solver(&problem)?;
        let mut me = Self {
            solver: {
                let dt = solver.stable_dt().min(1e-6);
                solver.step(dt)?;
                solver
            },
            layout,
            problem,
            settings,
            film_drag: film_drag(&problem, &settings),
            mem: Memory::default(),
            plan: SnapshotPlan::default(),
            sink: None,
        };
        me.mem.m_a = me.solve_added_mass()?;
        me.read_loads(0.0);
        Ok(me)
    }

    /// Takes pictures (and writes fields) at the plan's instants into `sink`.
    pub fn with_snapshots(mut self, plan: SnapshotPlan, sink: Sink) -> Self {
        self.plan = plan;
        self.sink = Some(sink);
        self.mem.next_snapshot = 0;
        self
    }

    /// Takes the pictures due by time t.
    fn snapshots_due(&mut self, t: f64, u: f64) -> Result<(), FluidError> {
        let Some(sink) = &self.sink else {
            return Ok(());
        };
        while self.mem.next_snapshot < self.plan.times.len()
            && self.plan.times[self.mem.next_snapshot] <= t + 1e-9
        {
            let n = self.mem.next_snapshot;
            self.mem.next_snapshot += 1;
            let p_ref = self.reference_pressure();
            let plane = mid_plane(&self.solver, t, p_ref, u);
            let mut files = None;
            if let Some(dir) = &self.plan.field_dir {
                let io = |e: std::io::Error| FluidError {
                    t,
                    reason: format!("writing the CFD fields to {}: {e}", dir.display()),
                };
                std::fs::create_dir_all(dir).map_err(io)?;
                let (vti, vtp) = (format!("cfd_{n:03}.vti"), format!("capsule_{n:03}.vtp"));
                let liquid: Vec<f64> = self
                    .solver
                    .two_phase
                    .as_ref()
                    .map_or_else(|| vec![1.0; self.cells()], |tp| tp.vof.c.clone());
                flow::vtk::write_vti(
                    &dir.join(&vti),
                    &self.solver,
                    &[("liquid_fraction", &liquid)],
                )
                .map_err(io)?;
                flow::vtk::write_vtp(&dir.join(&vtp), &self.solver).map_err(io)?;
                files = Some((vti, vtp));
            }
            let mut c = sink.lock().unwrap_or_else(|e| e.into_inner());
            c.planes.push(plane);
            if let Some((vti, vtp)) = files {
                c.fields.push((t, vti));
                c.surfaces.push((t, vtp));
            }
        }
        Ok(())
    }

    /// The flow solver (for pictures and field output).
    pub fn solver(&self) -> &Solver {
        &self.solver
    }

    /// Where the solids and the liquid lie.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Work counters.
    pub fn stats(&self) -> CfdStats {
        self.mem.stats
    }

    /// The flow solver's linear solves and iterations so far (a performance diagnostic;
    /// counted from this process's start of the run, not restored by `--resume`).
    pub fn solve_counts(&self) -> flow::SolveCounts {
        self.solver.solve_counts
    }

    /// Cells of the (half) grid.
    pub fn cells(&self) -> usize {
        self.layout.grid.cells()
    }

    fn solve_added_mass(&mut self) -> Result<f64, FlowError> {
        let (m, p) = self.solver.added_mass_pressures(CAPSULE, Axis::X)?;
        self.mem.unit_pressure = self.capsule_pieces(&p);
        Ok(2.0 * m[0])
    }

    /// The capsule's entries of a per-piece surface field, with their areas.
    fn capsule_pieces(&self, p: &[f64]) -> Vec<(f64, f64)> {
        let Some(e) = &self.solver.embedded else {
            return Vec::new();
        };
        e.pieces
            .iter()
            .zip(p)
            .filter(|(q, _)| q.body == CAPSULE.0)
            .map(|(q, &v)| (v, q.area.iter().map(|a| a * a).sum::<f64>().sqrt()))
            .collect()
    }

    /// Pressure of the gas (or of the tube's top when full) at the domain's end,
    /// the gauge of the surface pressures.
    fn reference_pressure(&self) -> f64 {
        let h = self.layout.grid.h;
        let top = self.layout.axis_y + self.problem.lumen_radius - 1.5 * h;
        self.solver.pressure_interpolated([0.5 * h, top, 0.5 * h])
    }

    /// Reads the loads of the current flow; `a` is the acceleration the flow felt.
    fn read_loads(&mut self, a: f64) {
        let (forces, pressures) = self.solver.body_loads([0.0; 3]);
        let b = forces[CAPSULE.0];
        self.mem.last_pressure = 2.0 * b.pressure[0];
        self.mem.last_viscous = 2.0 * b.viscous[0];
        let f_flow = self.mem.last_pressure + self.mem.last_viscous;
        self.mem.f0 = f_flow + self.mem.m_a * a;
        self.mem.fy = 2.0 * (b.pressure[1] + b.viscous[1]);
        let p_ref = self.reference_pressure();
        self.mem.p_surface = SurfacePressure {
            max: b.p_max - p_ref,
            mean: b.p_mean - p_ref,
        };
        let p: Vec<f64> = pressures.iter().map(|x| x - p_ref).collect();
        self.mem.flow_pressure = self.capsule_pieces(&p);
        self.mem.a_flow = a;
    }

    /// The largest stable flow step now \[s\].
    pub fn stable_dt(&self) -> f64 {
        self.solver.stable_dt()
    }

    /// Advances the flow from t0 to t1 with the shell at velocity u0 + a (t - t0)
    /// (sub-steps no longer than the flow's stable step).
    fn advance_flow(&mut self, m: &ShellMotion) -> Result<(), FluidError> {
        let (t0, t1) = (m.t0, m.t1);
        let u0 = m.u - m.a * (t1 - t0);
        self.solver.body = [-m.a, -self.problem.gravity, 0.0];
        let mut t = t0;
        while t < t1 - 1e-12 * t1.max(1.0) {
            // equal sub-steps: a short remainder after a stable step would disturb
            // the pressure (`Solver::step_within`)
            let dt = self.solver.step_within(t1 - t);
            if !(dt > 0.0 && dt.is_finite()) {
                return Err(FluidError {
                    t,
                    reason: format!("CFD: the flow's stable step collapsed to {dt:e} s"),
                });
            }
            let u_end = u0 + m.a * (t + dt - t0);
            self.solver
                .set_body_velocity(TUBE, [-u_end, 0.0, 0.0])
                .map_err(|e| flow_error(t, e))?;
            // the pool far ahead and behind, at rest in the lab
            let ends = self.layout.ends(-u_end);
            self.solver.bc[0] = ends;
            self.solver.bc[1] = ends;
            self.solver.step(dt).map_err(|e| flow_error(t, e))?;
            t += dt;
            self.mem.stats.steps += 1;
            let v = self.solver.max_face_speed();
            self.mem.stats.max_speed = self.mem.stats.max_speed.max(v);
            if v.is_nan() || v > SPEED_LIMIT {
                return Err(FluidError {
                    t,
                    reason: format!(
                        "CFD: the flow speed reached {v:.3e} m/s (limit {SPEED_LIMIT} m/s): diverging"
                    ),
                });
            }
        }
        Ok(())
    }
}

impl FluidModel for CfdFluid {
    fn name(&self) -> &str {
        "cfd"
    }

    fn added_mass(&self) -> f64 {
        self.mem.m_a
    }

    fn axial_force(&self, u: f64) -> f64 {
        self.mem.f0 - self.mem.drag * (u - self.mem.u_ref) - self.film_drag * u
    }

    fn breakdown(&self, u: f64) -> ForceBreakdown {
        // shear = the viscous traction plus the sub-grid film; the pressure part
        // (blockage and form drag together, less the added-mass reaction) in `blockage`
        ForceBreakdown {
            shear: self.mem.last_viscous - self.film_drag * u,
            blockage: self.mem.f0 - self.mem.last_viscous,
            form: 0.0,
        }
    }

    fn vertical_force(&self) -> f64 {
        self.mem.fy
    }

    fn surface_pressure(&self, _u: f64, a: f64) -> Option<SurfacePressure> {
        // the flow's pressure plus the inviscid response to the acceleration's change
        // since (impacts are shorter than a coupling interval)
        let da = a - self.mem.a_flow;
        if self.mem.flow_pressure.len() != self.mem.unit_pressure.len()
            || self.mem.flow_pressure.is_empty()
        {
            return Some(self.mem.p_surface);
        }
        let (mut max, mut sum, mut area) = (f64::NEG_INFINITY, 0.0, 0.0);
        for ((p, s), (q, _)) in self.mem.flow_pressure.iter().zip(&self.mem.unit_pressure) {
            let v = p + da * q;
            max = max.max(v);
            sum += v * s;
            area += s;
        }
        Some(SurfacePressure {
            max,
            mean: if area > 0.0 {
                sum / area
            } else {
                self.mem.p_surface.mean
            },
        })
    }

    fn coupling_interval(&self) -> Option<f64> {
        Some(self.settings.coupling_interval)
    }

    fn save_state(&self) -> Option<Vec<u8>> {
        let saved = Saved {
            flow: self.solver.state(),
            mem: self.mem.clone(),
            collected: self
                .sink
                .as_ref()
                .map(|s| s.lock().unwrap_or_else(|e| e.into_inner()).clone()),
        };
        bincode::serialize(&saved).ok()
    }

    fn restore_state(&mut self, bytes: &[u8]) -> Result<(), FluidError> {
        let t = self.solver.t;
        let bad = |reason: String| FluidError { t, reason };
        let saved: Saved = bincode::deserialize(bytes)
            .map_err(|e| bad(format!("CFD checkpoint unreadable: {e}")))?;
        self.solver
            .restore(&saved.flow)
            .map_err(|e| bad(format!("CFD checkpoint does not fit this case's grid: {e}")))?;
        self.mem = saved.mem;
        if let (Some(sink), Some(c)) = (&self.sink, saved.collected) {
            *sink.lock().unwrap_or_else(|e| e.into_inner()) = c;
        }
        Ok(())
    }

    fn advance(&mut self, motion: &ShellMotion) -> Result<(), FluidError> {
        if !(motion.u.is_finite() && motion.a.is_finite()) {
            return Err(FluidError {
                t: motion.t1,
                reason: format!(
                    "CFD: non-finite shell motion (u = {}, a = {})",
                    motion.u, motion.a
                ),
            });
        }
        self.advance_flow(motion)?;
        self.mem.stats.couplings += 1;
        if self
            .mem
            .stats
            .couplings
            .is_multiple_of(self.settings.added_mass_every.max(1))
        {
            self.mem.m_a = self
                .solve_added_mass()
                .map_err(|e| flow_error(motion.t1, e))?;
        }
        self.read_loads(motion.a);
        self.mem.u_ref = motion.u;
        let (fu, uu) = self.mem.drag_sums;
        self.mem.drag_sums = (
            0.9 * fu + self.mem.f0 * motion.u,
            0.9 * uu + motion.u * motion.u,
        );
        self.mem.drag = if self.mem.drag_sums.1 > 0.0 {
            (-self.mem.drag_sums.0 / self.mem.drag_sums.1).max(0.0)
        } else {
            0.0
        };
        self.snapshots_due(motion.t1, motion.u)
    }
}
