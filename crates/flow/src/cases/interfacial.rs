//! Validation cases of surface tension and buoyancy-driven interfaces: the static
//! drop (Laplace law, parasitic currents; Popinet 2009) and the rising bubble of
//! Hysing et al. (2009), test case 1.

use crate::bc::Bc;
use crate::grid::Grid;
use crate::ns::{FlowError, Fluid, Solver};
use crate::vof::Vof;

/// Result of a static-drop run.
#[derive(Debug, Clone)]
pub struct StaticDrop {
    /// 2 or 3.
    pub dims: usize,
    /// Drop diameter in cells.
    pub diameter_cells: f64,
    /// Laplace number sigma rho D / mu^2.
    pub laplace: f64,
    /// Simulated time in units of D^2 / mu (viscous times).
    pub t_viscous: f64,
    /// Measured pressure jump over the exact sigma (d - 1) / R, minus 1.
    pub jump_rel_error: f64,
    /// Largest |u| at the end, times sqrt(D / sigma) (rho = 1).
    pub u_max_scaled: f64,
    /// (t / (D^2/mu), max|u| sqrt(D/sigma)) over the run.
    pub history: Vec<(f64, f64)>,
    /// Relative change of the liquid volume.
    pub volume_drift: f64,
    /// Steps taken.
    pub steps: usize,
    /// Cells whose curvature did not come from heights at the end.
    pub curvature_fallbacks: usize,
}

/// A drop of diameter D = 0.8 with sigma = 1 and rho = 1 in both phases, mu from the
/// Laplace number, at rest at t = 0 (Popinet 2009, section 5.1). 2-D: the unit box
/// with the drop at its centre; 3-D: one octant (symmetry planes through the centre),
/// the box [0, 0.5]^3. `n` cells per unit length, run to `t_viscous` D^2 / mu.
pub fn static_drop(dims: usize, n: usize, laplace: f64, t_viscous: f64) -> Result<StaticDrop, FlowError> {
    let d = 0.8;
    let r = 0.5 * d;
    let sigma = 1.0;
    let rho = 1.0;
    let mu = (sigma * rho * d / laplace).sqrt();
    let h = 1.0 / n as f64;
    let sym = Bc::Symmetry;
    let (grid, bc, centre) = if dims == 2 {
        (
            Grid::new_2d(n, n, h),
            [sym, sym, sym, sym, Bc::Periodic, Bc::Periodic],
            [0.5, 0.5, 0.0],
        )
    } else {
        (Grid::new_3d(n / 2, n / 2, n / 2, h), [sym; 6], [0.0, 0.0, 0.0])
    };
    let fluid = Fluid { rho, mu };
    let mut s = Solver::new(grid, bc, fluid);
    s.set_two_phase(Vof::fill_ball(&grid, centre, r), fluid, fluid);
    s.set_surface_tension(sigma);
    s.control.poisson_tol = 1e-12;
    let scale = (d / sigma).sqrt();
    let t_end = t_viscous * d * d / mu;
    let vol0 = s.two_phase.as_ref().map_or(0.0, |t| t.vof.volume());
    let mut history = Vec::new();
    let mut steps = 0;
    let umax = |s: &Solver| {
        s.vel
            .x
            .iter()
            .chain(&s.vel.y)
            .chain(&s.vel.z)
            .fold(0.0f64, |m, v| m.max(v.abs()))
    };
    while s.t < t_end * (1.0 - 1e-12) {
        let dt = s.stable_dt().min(t_end - s.t);
        s.step(dt)?;
        steps += 1;
        if steps % 20 == 0 {
            history.push((s.t * mu / (d * d), umax(&s) * scale));
        }
    }
    history.push((s.t * mu / (d * d), umax(&s) * scale));
    let tp = s.two_phase.as_ref().expect("two-phase");
    let c = &tp.vof.c;
    // Mean pressure of the cells well inside (distance < R - 3h) and well outside
    // (> R + 3h) the drop.
    let (mut pin, mut nin, mut pout, mut nout) = (0.0, 0usize, 0.0, 0usize);
    for k in 0..grid.nz {
        for j in 0..grid.ny {
            for i in 0..grid.nx {
                let x = [(i as f64 + 0.5) * h, (j as f64 + 0.5) * h, (k as f64 + 0.5) * h];
                let dist = (0..dims).map(|a| (x[a] - centre[a]).powi(2)).sum::<f64>().sqrt();
                let p = s.p[grid.c(i, j, k)];
                if dist < r - 3.0 * h {
                    pin += p;
                    nin += 1;
                } else if dist > r + 3.0 * h {
                    pout += p;
                    nout += 1;
                }
            }
        }
    }
    let exact = sigma * (dims as f64 - 1.0) / r;
    let jump = pin / nin as f64 - pout / nout.max(1) as f64;
    let _ = c;
    let st = s.curvature_stats;
    Ok(StaticDrop {
        dims,
        diameter_cells: d / h,
        laplace,
        t_viscous,
        jump_rel_error: jump / exact - 1.0,
        u_max_scaled: umax(&s) * scale,
        history,
        volume_drift: (tp.vof.volume() - vol0) / vol0,
        steps,
        curvature_fallbacks: st.averaged + st.smoothed,
    })
}
