//! The dam break (Martin & Moyce 1952): a water column collapsing under gravity in
//! air, the front position against the experiment and against interFoam on the same
//! grids.

use super::{interp, Profile};
use crate::grid::bc::Bc;
use crate::grid::Grid;
use crate::ns::{FlowError, Fluid, Solver, TimeScheme};

/// Martin & Moyce (1952): (T, Z) of the surge front, T = t sqrt(2 g / a), Z = x / a.
pub fn martin_moyce() -> Profile {
    two_columns(include_str!("../../data/martin_moyce.csv"))
}

/// The surge front of the same dam break computed by OpenFOAM's interFoam (v1912) on
/// the same grid and measured the same way, for a peer comparison: (T, Z) for
/// `cells_per_a` in 16, 32, 64 (None otherwise). Regenerate with
/// `python3 tools/openfoam/dambreak.py N`.
pub fn interfoam_dam_break(cells_per_a: usize) -> Option<Profile> {
    let text = match cells_per_a {
        16 => include_str!("../../data/interfoam_dambreak_16.csv"),
        32 => include_str!("../../data/interfoam_dambreak_32.csv"),
        64 => include_str!("../../data/interfoam_dambreak_64.csv"),
        _ => return None,
    };
    Some(two_columns(text))
}

/// Rows "x,y" of a CSV text, skipping comments (#) and the header.
fn two_columns(text: &str) -> Profile {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('T'))
        .filter_map(|l| {
            let f: Vec<f64> = l.split(',').filter_map(|s| s.trim().parse().ok()).collect();
            (f.len() == 2).then(|| (f[0], f[1]))
        })
        .collect()
}

/// Largest |a(T) / b(T) - 1| over T in [t0, t1] sampled every 0.01, with (T, Z)
/// profiles interpolated linearly; returns (difference, T where it occurs).
pub fn largest_relative_difference(
    a: &[(f64, f64)],
    b: &[(f64, f64)],
    t0: f64,
    t1: f64,
) -> (f64, f64) {
    let steps = ((t1 - t0) / 0.01).round().max(1.0) as usize;
    (0..=steps)
        .map(|i| t0 + (t1 - t0) * i as f64 / steps as f64)
        .map(|t| ((interp(a, t) / interp(b, t) - 1.0).abs(), t))
        .fold((0.0, t0), |m, x| if x.0 > m.0 { x } else { m })
}

/// Result of the dam break.
#[derive(Debug, Clone)]
pub struct DamBreak {
    /// Cells per column width a.
    pub cells_per_a: usize,
    /// (T, Z) of the simulated front.
    pub front: Profile,
    /// Largest |Z - Z_MM| / Z_MM over the reference points with T <= 2.5, after adding
    /// `t_shift` to the simulated T.
    pub max_rel_error: f64,
    /// Shift added to the simulated T (the gate release in the experiment).
    pub t_shift: f64,
    /// Relative change of the liquid volume over the run.
    pub volume_drift: f64,
    /// Pressure-solve iterations of the last projection of every step.
    pub poisson_iterations: Vec<usize>,
}

/// Dam break: a water column of width a = 0.05715 m and height 2a against the left
/// wall of a 4a x 4a box of air (free-slip walls; square so that the multigrid
/// coarsens fully), gravity 9.81; water 1000 kg/m^3,
/// 1e-3 Pa s; air 1.2 kg/m^3, 1.8e-5 Pa s; no surface tension. The front Z is the
/// leading edge of the liquid in the bottom row of cells, over a.
pub fn dam_break(cells_per_a: usize, t_shift: f64) -> Result<DamBreak, FlowError> {
    dam_break_with(cells_per_a, t_shift, true, false, TimeScheme::Heun)
}

/// As [`dam_break`], choosing the symmetric V-cycle and Galerkin coarse levels for
/// the pressure, and the time scheme.
pub fn dam_break_with(
    cells_per_a: usize,
    t_shift: f64,
    symmetric: bool,
    galerkin: bool,
    scheme: TimeScheme,
) -> Result<DamBreak, FlowError> {
    let a = 0.05715;
    let g0 = 9.81;
    let n = cells_per_a;
    let h = a / n as f64;
    let grid = Grid::new_2d(4 * n, 4 * n, h);
    let fs = Bc::FreeSlip;
    let wall = Bc::Wall { velocity: [0.0; 3] };
    let mut s = Solver::new(
        grid,
        [fs, fs, wall, fs, Bc::Periodic, Bc::Periodic],
        Fluid {
            rho: 1000.0,
            mu: 1e-3,
        },
    );
    let c = crate::interface::vof::Vof::fill(&grid, 4, &|p| p[0] < a && p[1] < 2.0 * a);
    s.set_two_phase(
        c,
        Fluid {
            rho: 1000.0,
            mu: 1e-3,
        },
        Fluid {
            rho: 1.2,
            mu: 1.8e-5,
        },
    );
    s.body = [0.0, -g0, 0.0];
    s.control.cfl = 0.2;
    s.control.symmetric_multigrid = symmetric;
    s.control.galerkin_multigrid = galerkin;
    s.control.poisson_tol = 1e-9;
    s.control.scheme = scheme;
    let tscale = (2.0 * g0 / a).sqrt();
    let t_end = 2.6 / tscale;
    let vol0 = s.two_phase.as_ref().unwrap().vof.volume();
    let mut front = vec![(0.0, 1.0)];
    let mut iterations = Vec::new();
    while s.t < t_end {
        let dt = s.stable_dt().min(0.25 * h / (g0 * 2.0 * a).sqrt());
        s.step(dt)?;
        iterations.push(s.last_solve.iterations);
        let c = &s.two_phase.as_ref().unwrap().vof.c;
        // Leading edge in the bottom row: the last cell holding liquid, filled from its
        // left face by its fraction.
        let last = (0..grid.nx)
            .rev()
            .find(|&i| c[grid.c(i, 0, 0)] > 1e-3)
            .unwrap_or(0);
        let z = (last as f64 + c[grid.c(last, 0, 0)].clamp(0.0, 1.0)) * h / a;
        front.push((s.t * tscale, z));
    }
    let vol1 = s.two_phase.as_ref().unwrap().vof.volume();
    let mm = martin_moyce();
    let mut max_rel_error = 0.0f64;
    for &(t, z) in mm.iter().filter(|p| p.0 <= 2.5 && p.0 > 0.0) {
        // simulated front at T_sim = T - shift
        let ts = t - t_shift;
        if ts < 0.0 {
            continue;
        }
        let zs = interp(&front, ts);
        max_rel_error = max_rel_error.max((zs - z).abs() / z);
    }
    Ok(DamBreak {
        cells_per_a,
        front,
        max_rel_error,
        t_shift,
        volume_drift: (vol1 - vol0) / vol0,
        poisson_iterations: iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_two_phase_run_gives_the_same_bits_on_one_and_two_threads() {
        // Determinism end to end: no thread-count dependence in the two-phase step (a
        // small grid, one reduction chunk: this catches races and order-dependent
        // updates; the rounding of chunked reductions is the multigrid test's).
        let run =
            |threads: usize| crate::solve::par::on_threads(threads, || dam_break(8, 0.0).unwrap());
        let (a, b) = (run(1), run(2));
        assert_eq!(a.front, b.front);
        assert_eq!(a.volume_drift.to_bits(), b.volume_drift.to_bits());
        assert_eq!(a.poisson_iterations, b.poisson_iterations);
    }

    #[test]
    fn lagged_galerkin_pressure_multigrid_gives_the_same_dam_break() {
        // Galerkin coarse levels rebuilt every 10 solves (the fine level is always
        // current): the pressure is solved to the same tolerance, so the front may
        // differ only at the solver tolerance, and the solves need fewer iterations.
        let a = dam_break_with(8, 0.0, true, false, TimeScheme::Heun).unwrap();
        let b = dam_break_with(8, 0.0, true, true, TimeScheme::Heun).unwrap();
        assert_eq!(a.front.len(), b.front.len());
        let worst = a
            .front
            .iter()
            .zip(&b.front)
            .map(|(p, q)| (p.1 - q.1).abs() + (p.0 - q.0).abs())
            .fold(0.0f64, f64::max);
        assert!(worst < 1e-6, "fronts differ by {worst:e}");
        let mean = |v: &[usize]| v.iter().sum::<usize>() as f64 / v.len() as f64;
        let (ia, ib) = (mean(&a.poisson_iterations), mean(&b.poisson_iterations));
        assert!(
            ib < ia,
            "Galerkin {ib:.2} vs rediscretised {ia:.2} iterations"
        );
        assert!(b.volume_drift.abs() < 1e-10, "{}", b.volume_drift);
    }

    #[test]
    fn dam_break_conserves_liquid_volume() {
        // The two-phase path at density ratio 833: stable, volume conserved to 1e-10.
        // Its front accuracy is reported by `capsim validate`, not asserted (it does not
        // yet meet the 5 %).
        let d = dam_break(8, 0.0).unwrap();
        assert!(d.volume_drift.abs() < 1e-10, "{}", d.volume_drift);
        assert!(
            d.front.last().unwrap().1 > 2.0,
            "the front did not advance: {:?}",
            d.front.last()
        );
    }

    #[test]
    fn dam_break_front_follows_interfoam_on_the_same_grid() {
        // Peer check: interFoam on the same 16-cells-per-a grid, front measured the
        // same way. The two codes differ by up to 4.5 % (the toe's early acceleration,
        // T ~ 0.7) and by 3.0 % after T = 1.5; a wrong density ratio, gravity or
        // floor condition moves the front by far more (no shift: 18 % from the
        // experiment). (The late bound was 3 % with the cell-centre body-force
        // potential, 2.1 % then: read at the interface, capsim's late front moved
        // towards the experiment, +0.8 % at T = 2.5 against interFoam's +2.2 %, and
        // so 1 point away from interFoam.)
        let of = interfoam_dam_break(16).unwrap();
        let d = dam_break(16, 0.0).unwrap();
        let (diff, at) = largest_relative_difference(&d.front, &of, 0.0, 2.5);
        assert!(
            diff < 0.06,
            "front differs from interFoam by {diff} at T = {at}"
        );
        let (late, at) = largest_relative_difference(&d.front, &of, 1.5, 2.5);
        assert!(
            late < 0.035,
            "front differs from interFoam by {late} at T = {at}"
        );
        // The one-stage step (`TimeScheme::Euler`, half the work) meets the validation
        // target (6 % from interFoam up to T = 2.5) and keeps the volume; its late front,
        // first order in time, trails Heun's and misses the late bound above
        // (docs/performance.md, session 27), which stays Heun's alone.
        let e = dam_break_with(16, 0.0, true, false, TimeScheme::Euler).unwrap();
        let (diff, at) = largest_relative_difference(&e.front, &of, 0.0, 2.5);
        assert!(
            diff < 0.06,
            "one stage: front differs from interFoam by {diff} at T = {at}"
        );
        assert!(e.volume_drift.abs() < 1e-10, "{}", e.volume_drift);
    }
}
