//! Pictures and fields of a coupled run: the vertical mid-plane (z = h/2, the cells
//! next to the symmetry plane) at chosen instants, kept in memory for plotting, and
//! optionally the whole field as `.vti` (cells) and the bodies' surface with its
//! pressure as `.vtp`, for ParaView.
//!
//! Velocities in a [`MidPlane`] are in the lab frame (the shell's velocity added back
//! to the frame's flow, so that the far liquid is at rest); pressures are gauge to the
//! gas at the domain's end. The `.vti` files hold the solver's own state, in the
//! capsule's frame.

use flow::Solver;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// The mid-plane of the flow at one instant (row-major, i fastest, nx x ny cells).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MidPlane {
    /// Time \[s\].
    pub t: f64,
    /// Shell velocity then \[m/s\].
    pub shell_velocity: f64,
    /// Cells along x and y.
    pub nx: usize,
    /// See `nx`.
    pub ny: usize,
    /// Cell size \[m\].
    pub h: f64,
    /// Gauge pressure \[Pa\].
    pub pressure: Vec<f64>,
    /// Lab-frame velocity along x \[m/s\].
    pub ux: Vec<f64>,
    /// Velocity along y \[m/s\].
    pub uy: Vec<f64>,
    /// Liquid volume fraction (1 in a single-phase run).
    pub liquid: Vec<f64>,
    /// Fluid (not solid) volume fraction.
    pub fluid: Vec<f64>,
}

/// When to take pictures and where to write the 3-D fields.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SnapshotPlan {
    /// Instants \[s\], ascending. A picture is taken at the end of the first coupling
    /// interval that reaches each.
    pub times: Vec<f64>,
    /// Folder for `cfd_NNN.vti` and `capsule_NNN.vtp` (None: pictures only).
    pub field_dir: Option<PathBuf>,
}

/// What a run collected: the mid-planes and the field files written (time, file name).
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct Collected {
    /// The mid-planes, in time order.
    pub planes: Vec<MidPlane>,
    /// (time, `.vti` file name) for the `.pvd` collection.
    pub fields: Vec<(f64, String)>,
    /// (time, `.vtp` file name).
    pub surfaces: Vec<(f64, String)>,
}

/// Shared between the fluid model (which fills it) and whoever reads it after the run.
pub type Sink = Arc<Mutex<Collected>>;

/// The mid-plane of `s` now; `p_ref` the gauge, `u_shell` the frame's velocity.
pub fn mid_plane(s: &Solver, t: f64, p_ref: f64, u_shell: f64) -> MidPlane {
    let g = s.grid;
    let (nx, ny) = (g.nx, g.ny);
    let n = nx * ny;
    let mut out = MidPlane {
        t,
        shell_velocity: u_shell,
        nx,
        ny,
        h: g.h,
        pressure: Vec::with_capacity(n),
        ux: Vec::with_capacity(n),
        uy: Vec::with_capacity(n),
        liquid: Vec::with_capacity(n),
        fluid: Vec::with_capacity(n),
    };
    let c = s.two_phase.as_ref().map(|tp| &tp.vof.c);
    let solid = s.embedded.as_ref().map(|e| &e.fractions.cell);
    for j in 0..ny {
        for i in 0..nx {
            let id = g.c(i, j, 0);
            out.pressure.push(s.p[id] - p_ref);
            let ux = 0.5 * (s.vel.x[g.fx(i, j, 0)] + s.vel.x[g.fx(i + 1, j, 0)]);
            let uy = 0.5 * (s.vel.y[g.fy(i, j, 0)] + s.vel.y[g.fy(i, j + 1, 0)]);
            out.ux.push(ux + u_shell);
            out.uy.push(uy);
            out.liquid.push(c.map_or(1.0, |c| c[id].clamp(0.0, 1.0)));
            out.fluid.push(solid.map_or(1.0, |f| f[id]));
        }
    }
    out
}
