//! `capsim bench`: wall-clock medians of the default run and the scenario-2 sweep,
//! plus the single-thread throughput of the integrator. Machines are shared and
//! noisy: report medians and ratios, and say which machine.

use crate::runner::run_case;
use crate::sweep::{parse, run_sweep, SCENARIOS};
use anyhow::Result;
use capsule::case::Case;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The capsule benchmark (issue 15): `case`'s CFD (`fluid.model` set to `cfd`; for the
/// default case 3-D water/air with the tube and the capsule, half domain, the
/// `[fluid.cfd]` defaults), the capsule towed at
/// the baseline's speed scale (20 mm/s) for `couplings` coupling intervals after one to
/// settle the start, timed on `threads` threads. Returns the line
/// `bench capsule-3d threads=N cells=C steps=S cell-steps/s=R` and a second one with
/// the timed steps' linear solves (pressure and implicit viscous) and their mean
/// Krylov iterations per solve (`pressure-iterations`, `viscous-iterations`), the
/// figures a speed change of the solvers moves.
pub fn capsule_bench(case: &Case, threads: usize, couplings: usize) -> Result<String> {
    use capsule::fluid::{FluidModel, ShellMotion};
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| -> Result<String> {
        let case = case.with_value("fluid.model", toml::Value::String("cfd".into()))?;
        let (p, st) = coupling::from_case(&case)?;
        let mut f =
            coupling::CfdFluid::new(p, st).map_err(|e| anyhow::anyhow!("capsule bench: {e}"))?;
        let dt = st.coupling_interval;
        let u = 0.02;
        let motion = |k: usize| ShellMotion {
            t0: k as f64 * dt,
            t1: (k + 1) as f64 * dt,
            x: u * (k + 1) as f64 * dt,
            u,
            a: if k == 0 { u / dt } else { 0.0 },
        };
        f.advance(&motion(0))?;
        let s0 = f.stats().steps;
        let c0 = f.solve_counts();
        let t = Instant::now();
        for k in 1..=couplings {
            f.advance(&motion(k))?;
        }
        let el = t.elapsed().as_secs_f64();
        let steps = f.stats().steps - s0;
        let c1 = f.solve_counts();
        let per = |its: usize, n: usize| its as f64 / n.max(1) as f64;
        let (np, nv) = (
            c1.pressure_solves - c0.pressure_solves,
            c1.viscous_solves - c0.viscous_solves,
        );
        let cells = f.cells();
        Ok(format!(
            "bench capsule-3d threads={threads} cells={cells} steps={steps} cell-steps/s={:.3e}\n\
             bench capsule-3d threads={threads} pressure-solves={np} pressure-iterations={:.1} \
             viscous-solves={nv} viscous-iterations={:.1}",
            (cells * steps) as f64 / el,
            per(c1.pressure_iterations - c0.pressure_iterations, np),
            per(c1.viscous_iterations - c0.viscous_iterations, nv),
        ))
    })
}

/// Memory bandwidth of a STREAM-like triad a = b + s c over 3 x 64 MB on `threads`
/// threads (best of 5; 24 bytes per element counted), to set the capsule benchmark's
/// rate against. Returns `bench triad threads=N GB/s=X`.
pub fn triad_bench(threads: usize) -> Result<String> {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let n = 1 << 23;
    let (b, c) = (vec![1.0f64; n], vec![2.0f64; n]);
    let mut a = vec![0.0f64; n];
    let mut best = f64::INFINITY;
    pool.install(|| {
        for _ in 0..5 {
            let t = Instant::now();
            a.par_chunks_mut(1 << 16)
                .zip(b.par_chunks(1 << 16))
                .zip(c.par_chunks(1 << 16))
                .for_each(|((a, b), c)| {
                    for ((a, b), c) in a.iter_mut().zip(b).zip(c) {
                        *a = b + 3.0 * c;
                    }
                });
            best = best.min(t.elapsed().as_secs_f64());
        }
    });
    std::hint::black_box(&a);
    Ok(format!(
        "bench triad threads={threads} GB/s={:.1}",
        24.0 * n as f64 / best / 1e9
    ))
}

/// Multigrid and flow-solver throughput on `threads` threads, one line per figure.
pub fn flow_bench(threads: usize, sizes: &[usize]) -> Result<Vec<String>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| -> Result<Vec<String>> {
        let mut lines = Vec::new();
        for &n in sizes {
            // rediscretised coarse levels, then Galerkin ones (setup timed apart)
            for galerkin in [false, true] {
                let (mut mg, b) = flow::cases::density_ratio_poisson(n);
                let t = Instant::now();
                if galerkin {
                    mg.use_galerkin();
                }
                let setup = t.elapsed().as_secs_f64();
                let mut p = vec![0.0; b.len()];
                let t = Instant::now();
                let s = mg.solve(&mut p, &b, 1e-10, 100)?;
                let dt = t.elapsed().as_secs_f64();
                let factor = (s.history[0] / s.history.last().unwrap()).powf(1.0 / s.iterations as f64);
                let pts = (n * n * n * s.iterations) as f64 / dt / threads as f64;
                lines.push(format!(
                    "multigrid-PCG{} {n}^3, rho ratio 1000, {threads} thread(s): {} iterations to 1e-10, mean cut {factor:.1}/iteration, {dt:.2} s{}, {pts:.2e} points/s/core/V-cycle",
                    if galerkin { " with Galerkin coarse levels" } else { "" },
                    s.iterations,
                    if galerkin { format!(" + {setup:.2} s setup") } else { String::new() }
                ));
            }
        }
        // Whole solver: Taylor-Green 256^2, 10 steps (2 projections each).
        let n = 256;
        let g = flow::grid::Grid::new_2d(n, n, 1.0 / n as f64);
        let mut s = flow::ns::Solver::new(g, [flow::grid::bc::Bc::Periodic; 6], flow::ns::Fluid { rho: 1.0, mu: 0.01 });
        for j in 0..n {
            for i in 0..=n {
                let (x, y) = (i as f64 / n as f64, (j as f64 + 0.5) / n as f64);
                s.vel.x[i + (n + 1) * j] = (2.0 * std::f64::consts::PI * x).sin() * (2.0 * std::f64::consts::PI * y).cos();
            }
        }
        let t = Instant::now();
        for _ in 0..10 {
            s.step(2e-4)?;
        }
        let dt = t.elapsed().as_secs_f64();
        lines.push(format!("flow solver, Taylor-Green 256^2, {threads} thread(s): {:.2e} cell-steps/s", (n * n * 10) as f64 / dt));
        // Two-phase step: Hysing bubble at h = 1/128 (128 x 256), 10 steps.
        let mut s = flow::cases::rising_bubble_solver(128);
        let cells = s.grid.cells();
        let t = Instant::now();
        for _ in 0..10 {
            let dt = s.stable_dt();
            s.step(dt)?;
        }
        let dt = t.elapsed().as_secs_f64();
        lines.push(format!(
            "two-phase solver (VOF, surface tension, consistent transport), rising bubble 128 x 256, {threads} thread(s): {:.2e} cell-steps/s",
            (cells * 10) as f64 / dt
        ));
        // Cost of embedded solids: a 64 x 32 x 32 channel (periodic along x, driven
        // by a body force, implicit viscosity) with and without a tube and a capsule.
        for solids in [false, true] {
            use flow::bodies::Body;
            use flow::bodies::shapes::Shape;
            let g = flow::grid::Grid::new_3d(64, 32, 32, 1.0 / 32.0);
            let wall = flow::grid::bc::Bc::Wall { velocity: [0.0; 3] };
            let p = flow::grid::bc::Bc::Periodic;
            let mut s = flow::ns::Solver::new(g, [p, p, wall, wall, wall, wall], flow::ns::Fluid { rho: 1.0, mu: 0.01 });
            s.control.implicit_viscosity = true;
            s.body = [1.0, 0.0, 0.0];
            if solids {
                s.set_embedded(
                    vec![
                        Body { shape: Shape::Tube { centre: [0.0, 0.5, 0.5], axis: 0, radius: 0.45 }, velocity: [0.0; 3] },
                        Body {
                            shape: Shape::Capsule { centre: [1.0, 0.5, 0.35], axis: 0, radius: 0.1, length: 0.3, cap: 0.1 },
                            velocity: [0.0; 3],
                        },
                    ],
                    4,
                );
            }
            let t = Instant::now();
            for _ in 0..5 {
                s.step(0.01)?;
            }
            let dt = t.elapsed().as_secs_f64();
            lines.push(format!(
                "channel 64 x 32 x 32, implicit viscosity, {}, {threads} thread(s): {:.2e} cell-steps/s",
                if solids { "with tube and capsule" } else { "no solids" },
                (g.cells() * 5) as f64 / dt
            ));
        }
        Ok(lines)
    })
}

/// Runs the benchmark and prints a table.
pub fn run(repeats: usize, flow: bool) -> Result<()> {
    let case = Case::default();
    let mut t_run = Vec::new();
    let mut steps = 0;
    for _ in 0..repeats {
        let t = Instant::now();
        let f = run_case(&case, &mut |_| {})?;
        t_run.push(t.elapsed().as_secs_f64());
        steps = f.output.steps;
    }
    let sf = parse(SCENARIOS[1].1, "scenario2")?;
    let out = std::env::temp_dir().join(format!("capsim-bench-{}", std::process::id()));
    let mut t_sweep = Vec::new();
    for _ in 0..repeats {
        let t = Instant::now();
        run_sweep(&sf, std::path::Path::new("."), &out, &[])?;
        t_sweep.push(t.elapsed().as_secs_f64());
    }
    std::fs::remove_dir_all(&out).ok();
    let (mr, ms) = (median(t_run), median(t_sweep));
    out!(
        "machine: {} threads available",
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    );
    out!("default run (1.1 s simulated): median {:.4} s over {repeats} (target < 1 s); {steps} steps, {:.2e} steps/s", mr, steps as f64 / mr);
    out!("scenario 2 sweep (25 cases):   median {:.4} s over {repeats} (target < 10 s); {:.1} cases/s", ms, 25.0 / ms);
    if flow {
        for threads in [1, 2] {
            out!("{}", capsule_bench(&Case::default(), threads, 20)?);
        }
        for threads in [1, 2] {
            out!("{}", triad_bench(threads)?);
        }
        out!("flow solver (single runs):");
        for threads in [1, 2] {
            for l in flow_bench(threads, &[32, 64, 128])? {
                out!("  {l}");
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod capsule_bench_tests {
    #[test]
    fn the_capsule_benchmark_prints_its_line() {
        let out = super::capsule_bench(&capsule::case::Case::default(), 1, 2).unwrap();
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.len(), 2, "{out}");
        let fields = |l: &str| -> Vec<(String, f64)> {
            let parts: Vec<&str> = l.split(' ').collect();
            assert_eq!(&parts[..2], &["bench", "capsule-3d"], "{l}");
            parts[2..]
                .iter()
                .map(|p| {
                    let (k, v) = p.split_once('=').unwrap();
                    (k.to_string(), v.parse().unwrap())
                })
                .collect()
        };
        let (a, b) = (fields(lines[0]), fields(lines[1]));
        let get = |f: &[(String, f64)], k: &str| f.iter().find(|(n, _)| n == k).unwrap().1;
        let keys: Vec<&str> = a.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(keys, ["threads", "cells", "steps", "cell-steps/s"], "{out}");
        assert_eq!(get(&a, "threads"), 1.0);
        let steps = get(&a, "steps");
        assert!(get(&a, "cells") > 1000.0 && steps >= 2.0);
        assert!(get(&a, "cell-steps/s") > 0.0, "{out}");
        // two stages per step, each with one implicit viscous solve and one projection
        // (plus any added-mass solve)
        assert_eq!(get(&b, "viscous-solves"), 2.0 * steps, "{out}");
        assert!(get(&b, "pressure-solves") >= 2.0 * steps, "{out}");
        // mean iterations per solve
        assert!(get(&b, "pressure-iterations") >= 1.0, "{out}");
        assert!(get(&b, "viscous-iterations") >= 1.0, "{out}");
    }
}
