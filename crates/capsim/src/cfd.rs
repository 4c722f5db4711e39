//! What `capsim check` says about a CFD case before it runs: the grid, the cells, the
//! memory and the run time, the last two measured on the machine (the flow is built
//! and a few steps are timed), not guessed.

use anyhow::Result;
use capsule::case::Case;
use capsule::fluid::{FluidModel, ShellMotion};
use coupling::CfdFluid;
use std::fmt::Write as _;

/// Resident memory of this process \[bytes\] (Linux; None elsewhere).
fn resident_bytes() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: f64 = s.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096.0)
}

/// Flow steps a run needs at least: each coupling interval split into equal steps no
/// longer than the flow's stable step at rest (`flow::Solver::step_within`; the step
/// shrinks when the flow moves).
pub fn step_estimate(case: &Case, stable_dt: f64) -> f64 {
    let ci = case.fluid.cfd.coupling_interval;
    let couplings = ((case.time.settle + case.time.actuation) / ci).ceil();
    couplings * (ci / stable_dt).ceil().max(1.0)
}

/// The report of `capsim check` for a CFD case.
pub fn describe(case: &Case) -> Result<String> {
    let (problem, settings) = coupling::from_case(case)?;
    let before = resident_bytes();
    let t = std::time::Instant::now();
    let mut f = CfdFluid::new(problem, settings)
        .map_err(|e| anyhow::anyhow!("[fluid.cfd]: the flow could not be set up: {e}"))?;
    let build = t.elapsed().as_secs_f64();
    let memory = resident_bytes().zip(before).map(|(a, b)| a - b);
    let g = f.layout().grid;
    let dt = f.stable_dt();
    let steps = step_estimate(case, dt);
    // three couplings at rest, timed
    let ci = settings.coupling_interval.min(dt);
    let t = std::time::Instant::now();
    let mut t0 = 0.0;
    for _ in 0..3 {
        let t1 = t0 + ci;
        f.advance(&ShellMotion {
            t0,
            t1,
            x: 0.0,
            u: 0.0,
            a: 0.0,
        })?;
        t0 = t1;
    }
    let per_step = t.elapsed().as_secs_f64() / f.stats().steps.max(1) as f64;
    let mut s = String::new();
    writeln!(
        s,
        "CFD grid: {} x {} x {} cells of {} mm (half the tube, z >= 0; {} mm long, the pool's ends at rest in the lab) = {} cells",
        g.nx,
        g.ny,
        g.nz,
        1e3 * g.h,
        1e3 * g.nx as f64 * g.h,
        g.cells()
    )?;
    match memory {
        Some(m) => writeln!(s, "CFD memory: {:.1} MB measured after set-up", m / 1e6)?,
        None => writeln!(s, "CFD memory: not measurable on this system")?,
    }
    writeln!(
        s,
        "CFD set-up {build:.2} s; added mass {:.4e} kg, vertical fluid force {:.4e} N at rest",
        f.added_mass(),
        f.vertical_force()
    )?;
    writeln!(
        s,
        "CFD sub-grid film: {:.4e} N s/m of drag (film {} mm under a resolved clearance of {} mm)",
        coupling::film_drag(&problem, &settings),
        1e3 * settings.film,
        1e3 * settings.clearance
    )?;
    let threads = rayon::current_num_threads();
    writeln!(
        s,
        "CFD run estimate: at least {steps:.0} flow steps (stable step at rest {dt:.3e} s, coupling interval {:.3e} s) x {:.3} s per step measured now = {:.0} s ({:.1} min) on {threads} thread{}",
        settings.coupling_interval,
        per_step,
        steps * per_step,
        steps * per_step / 60.0,
        if threads == 1 { "" } else { "s" }
    )?;
    Ok(s)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_step_estimate_counts_the_sub_steps_of_every_interval() {
        let case = capsule::case::Case::default();
        let ci = case.fluid.cfd.coupling_interval;
        let couplings = ((case.time.settle + case.time.actuation) / ci).ceil();
        // a stable step just under the interval: two sub-steps per interval
        assert_eq!(super::step_estimate(&case, 0.99 * ci), 2.0 * couplings);
        assert_eq!(super::step_estimate(&case, 3.0 * ci), couplings);
    }
}
