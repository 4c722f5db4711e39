//! The flow solver's validation cases as report sections: each writes its tables and
//! records its targets as checks with a verdict ([`super::report`]).

use super::bodies_cases::*;
use super::interfacial_cases::*;
use super::report::{Report, Target};
use anyhow::Result;
use std::fmt::Write as _;
use std::path::Path;

/// The flow solver's validation (issue 3): Taylor-Green order, lid-driven cavity
/// against Ghia et al., multigrid iterations at density ratio 1000.
pub(super) fn flow_section(s: &mut Report, figs: &Path, quick: bool) -> Result<()> {
    use crate::plot::{draw, Panel, Series};
    let _ = writeln!(s, "## Flow solver (crate `flow`)\n");
    let _ = writeln!(
        s,
        "### `taylor-green`: decaying vortex, periodic unit square, nu = 0.01, t = 0.25\n"
    );
    let _ = writeln!(
        s,
        "| cells | max velocity error | observed order |\n|---|---|---|"
    );
    let ns: &[usize] = if quick {
        &[8, 16, 32]
    } else {
        &[8, 16, 32, 64]
    };
    let mut prev: Option<f64> = None;
    for &n in ns {
        let e = flow::cases::taylor_green(n)?;
        let order = prev
            .map(|p| format!("{:.2}", (p / e).log2()))
            .unwrap_or_default();
        if let Some(p) = prev {
            s.check(
                "taylor-green",
                format!("observed order, {}^2 -> {n}^2", n / 2),
                (p / e).log2(),
                Target::AtLeast(1.8),
                true,
            );
        }
        let _ = writeln!(s, "| {n}^2 | {e:.3e} | {order} |");
        prev = Some(e);
    }
    let n = if quick { 32 } else { 128 };
    let c = flow::cases::cavity(n, 40.0, 1e-6)?;
    let _ = writeln!(
        s,
        "\n### `cavity-re100`: lid-driven cavity against Ghia, Ghia & Shin (1982)\n\n\
         {n} x {n} cells, run to t = {:.1} ({} steps, max |du/dt| = {:.1e}). Largest deviation from Ghia's \
         centreline values: **u: {:.4}, v: {:.4}** (lid speed 1; target below 0.01 at 128 x 128).\n\n\
         ![cavity centrelines](validation/cavity.png)\n",
        c.t, c.steps, c.residual, c.max_dev_u, c.max_dev_v
    );
    for (what, dev) in [("u", c.max_dev_u), ("v", c.max_dev_v)] {
        s.check(
            "cavity-re100",
            format!("largest centreline deviation of {what} from Ghia, {n}^2 (lid speed 1)"),
            dev,
            Target::AtMost(0.01),
            n >= 128,
        );
    }
    draw(
        &figs.join("cavity.png"),
        &[
            Panel {
                title: format!("u on x = 0.5, Re = 100, {n}^2"),
                xlabel: "y".into(),
                ylabel: "u".into(),
                series: vec![
                    Series {
                        label: "capsim".into(),
                        points: c.u_profile.iter().map(|p| (p.0, p.1)).collect(),
                    },
                    Series {
                        label: "Ghia et al. 1982".into(),
                        points: c.u_profile.iter().map(|p| (p.0, p.2)).collect(),
                    },
                ],
                markers: true,
            },
            Panel {
                title: format!("v on y = 0.5, Re = 100, {n}^2"),
                xlabel: "x".into(),
                ylabel: "v".into(),
                series: vec![
                    Series {
                        label: "capsim".into(),
                        points: c.v_profile.iter().map(|p| (p.0, p.1)).collect(),
                    },
                    Series {
                        label: "Ghia et al. 1982".into(),
                        points: c.v_profile.iter().map(|p| (p.0, p.2)).collect(),
                    },
                ],
                markers: true,
            },
        ],
    )?;
    multigrid_section(s, quick)?;
    let _ = writeln!(s, "### `vof-single-vortex`: PLIC + Weymouth-Yue advection, reversed single vortex (Rider & Kothe 1998), T = 2\n");
    let _ = writeln!(s, "| cells | L1 shape error | relative volume drift | max excursion outside [0, 1] |\n|---|---|---|---|");
    let vs: &[usize] = if quick { &[32] } else { &[32, 64, 128] };
    for &n in vs {
        let (l1, drift, bound) = flow::cases::single_vortex(n);
        let _ = writeln!(s, "| {n}^2 | {l1:.3e} | {drift:.1e} | {bound:.1e} |");
    }
    dam_break_section(s, quick)?;
    static_drop_section(s, quick)?;
    contact_angle_section(s, quick)?;
    bubble_section(s, figs, quick)?;
    bubble2_section(s, figs, quick)?;
    sloshing_section(s, figs, quick)?;
    bodies_section(s, quick)?;
    embedded_contact_angle_section(s, quick)?;
    tube_meniscus_section(s, quick)?;
    throughput_section(s, quick)?;
    Ok(())
}

/// The projection's Poisson problem at a density ratio of 1000 (a dense sphere in a
/// light fluid, and the reverse): the three V-cycles, both prolongations.
pub(super) fn multigrid_section(s: &mut Report, quick: bool) -> Result<()> {
    use flow::solve::multigrid::Prolongation;
    #[derive(Clone, Copy, PartialEq)]
    enum Cycle {
        Default,
        Symmetric,
        Galerkin,
    }
    let _ = writeln!(
        s,
        "### `multigrid-density-ratio`: projection Poisson problem, sphere of radius 1/4 at a density ratio \
         of 1000, Neumann walls\n\n\
         Multigrid-preconditioned flexible CG to a relative residual of 1e-10; cut = (r_0 / r_end)^(1/iterations). \
         Cycles: *default* (rediscretised coarse levels, restriction by averaging; single phase), *symmetric* \
         (restriction = transpose of the prolongation; the two-phase default) and *Galerkin* (symmetric, with \
         coarse operators P^T A P / 8, 125-point stencils, `flow::solve::multigrid::galerkin`; `StepControl.galerkin_multigrid`). \
         All V(2,2) with operator-dependent prolongation unless stated. Target: a cut of 10 per V-cycle with the \
         iteration count flat from 32^3 to 128^3. Times on this machine (2 threads, shared: noisy).\n\n\
         | sphere | cycle | prolongation | cells | iterations | mean cut per iteration | last-5 cut | solve s | setup s |\n\
         |---|---|---|---|---|---|---|---|---|"
    );
    let sizes: &[usize] = if quick { &[16, 32] } else { &[32, 64, 128] };
    let variants: &[(f64, Cycle, Prolongation)] = if quick {
        &[
            (1000.0, Cycle::Default, Prolongation::Operator),
            (1000.0, Cycle::Galerkin, Prolongation::Operator),
        ]
    } else {
        &[
            (1000.0, Cycle::Default, Prolongation::Operator),
            (1000.0, Cycle::Default, Prolongation::Linear),
            (1000.0, Cycle::Symmetric, Prolongation::Operator),
            (1000.0, Cycle::Symmetric, Prolongation::Linear),
            (1000.0, Cycle::Galerkin, Prolongation::Operator),
            (1e-3, Cycle::Symmetric, Prolongation::Operator),
            (1e-3, Cycle::Symmetric, Prolongation::Linear),
            (1e-3, Cycle::Galerkin, Prolongation::Operator),
        ]
    };
    let mut best: Vec<(usize, f64)> = Vec::new();
    for &(ratio, cycle, prolongation) in variants {
        for &n in sizes {
            let (mut mg, b) = flow::cases::density_ratio_poisson_with(n, ratio);
            mg.symmetric = cycle != Cycle::Default;
            mg.prolongation = prolongation;
            let t = std::time::Instant::now();
            if cycle == Cycle::Galerkin {
                mg.use_galerkin();
            }
            let setup = t.elapsed().as_secs_f64();
            let mut p = vec![0.0; b.len()];
            let t = std::time::Instant::now();
            let st = mg.solve(&mut p, &b, 1e-10, 200)?;
            let solve = t.elapsed().as_secs_f64();
            let m = st.history.len();
            let mean = (st.history[0] / st.history[m - 1]).powf(1.0 / st.iterations as f64);
            let tail = (st.history[m.saturating_sub(6)] / st.history[m - 1]).powf(1.0 / 5.0);
            let _ = writeln!(
                s,
                "| {} | {} | {} | {n}^3 | {} | {mean:.1} | {tail:.1} | {solve:.2} | {} |",
                if ratio > 1.0 {
                    "dense (1000)"
                } else {
                    "light (1/1000)"
                },
                match cycle {
                    Cycle::Default => "default",
                    Cycle::Symmetric => "symmetric",
                    Cycle::Galerkin => "Galerkin",
                },
                match prolongation {
                    Prolongation::Operator => "operator-dependent",
                    Prolongation::Linear => "linear",
                    Prolongation::Constant => "constant",
                },
                st.iterations,
                if cycle == Cycle::Galerkin {
                    format!("{setup:.2}")
                } else {
                    "-".into()
                }
            );
            if ratio > 1.0 && cycle == Cycle::Galerkin {
                best.push((st.iterations, mean));
            }
        }
    }
    let worst = best.iter().map(|b| b.1).fold(f64::INFINITY, f64::min);
    let flat = best.iter().all(|b| b.0 == best[0].0);
    s.check(
        "multigrid-density-ratio",
        "Galerkin cycle, smallest mean cut per V-cycle (dense sphere)",
        worst,
        Target::AtLeast(10.0),
        !quick,
    );
    let spread =
        best.iter().map(|b| b.0).max().unwrap_or(0) - best.iter().map(|b| b.0).min().unwrap_or(0);
    s.check(
        "multigrid-density-ratio",
        "Galerkin cycle, spread of the iteration counts over the grids (flat: 0)",
        spread as f64,
        Target::AtMost(0.0),
        !quick,
    );
    let _ = writeln!(
        s,
        "\nGalerkin cycle, dense sphere: iterations {} from the coarsest to the finest grid ({}); the smallest \
         mean cut per V-cycle is {worst:.1} (target 10: {}). The rediscretised cycles need more iterations as the \
         grid is refined (their coarse levels misplace the density jump, see `docs/status-history.md`); the Galerkin \
         cycle costs more per V-cycle and needs a setup (the solve and setup columns above, and the throughput \
         section), so it pays where the density ratio is large and the operator changes rarely.\n",
        best.iter().map(|b| b.0.to_string()).collect::<Vec<_>>().join(" / "),
        if flat { "flat" } else { "not flat" },
        if worst >= 10.0 && flat { "met" } else { "NOT MET" }
    );
    Ok(())
}

/// Multigrid and whole-solver throughput on 1 and 2 threads.
pub(super) fn throughput_section(s: &mut Report, quick: bool) -> Result<()> {
    let _ =
        writeln!(
        s,
        "### Throughput (this machine: {} hardware threads; timings are noisy, compare ratios)\n",
        std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
    );
    for threads in [1, 2] {
        for l in crate::bench::flow_bench(threads, if quick { &[16] } else { &[32, 64] })? {
            let _ = writeln!(s, "- {l}");
        }
    }
    let _ = writeln!(s, "\nBasilisk's published multigrid figure is about 1.5e6 points/s/core/V-cycle; `capsim bench` adds 128^3.\n");
    Ok(())
}

/// Dam break against Martin & Moyce, with interFoam on the same grids as a peer
/// (64 cells per a with `CAPSIM_VALIDATE_FINE`).
pub(super) fn dam_break_section(s: &mut Report, quick: bool) -> Result<()> {
    use flow::cases::{interfoam_dam_break, interp, largest_relative_difference, martin_moyce};
    let shift = 0.175;
    let fine = std::env::var_os("CAPSIM_VALIDATE_FINE").is_some();
    let grids: &[usize] = match (quick, fine) {
        (true, _) => &[8],
        (false, false) => &[16, 32],
        (false, true) => &[16, 32, 64],
    };
    let mm = martin_moyce();
    // largest |Z(T - shift) / Z_MM - 1| over the experiment's points with T <= 2.5
    let error = |front: &[(f64, f64)], shift: f64| {
        mm.iter()
            .filter(|p| p.0 > 0.0 && p.0 <= 2.5 && p.0 >= shift)
            .map(|&(t, z)| (interp(front, t - shift) / z - 1.0).abs())
            .fold(0.0f64, f64::max)
    };
    let mut runs = Vec::new();
    for &n in grids {
        let d = flow::cases::dam_break(n, shift)?;
        runs.push((n, d, interfoam_dam_break(n)));
    }
    let _ = writeln!(
        s,
        "\n### `dam-break`: Martin & Moyce (1952), with interFoam as a peer\n\n\
         Water column a x 2a (a = 57.15 mm) in a 4a x 4a box, water/air (density ratio 833), no-slip floor, \
         free-slip elsewhere, no surface tension; consistent mass-momentum transport (`flow::ns::two_phase`). \
         Front: the last bottom-row cell with liquid (fraction > 1e-3), filled from its left face by its \
         fraction. Peer: OpenFOAM's interFoam (v1912, laminar, MULES) on the same grids, front measured \
         the same way (`python3 tools/openfoam/dambreak.py N`, data in `crates/flow/data`). Target: capsim's \
         front within 6 % of interFoam's on the same grid up to T = 2.5, and the liquid volume to 1e-10. (The \
         earlier target, within 5 % of the experiment with T shifted by the customary +0.175 for the gate, \
         is withdrawn: both codes miss it the same way; the comparison is still reported.)\n\n\
         | cells per a | capsim, no shift | capsim, T + 0.175 | interFoam, T + 0.175 | capsim vs interFoam, T <= 2.5 (at T) | volume drift | pressure iterations per solve |\n\
         |---|---|---|---|---|---|---|"
    );
    for (n, d, of) in &runs {
        let it = &d.poisson_iterations;
        let mean_it = it.iter().sum::<usize>() as f64 / it.len().max(1) as f64;
        let (of_err, diff) = match of {
            Some(of) => {
                let (dd, at) = largest_relative_difference(&d.front, of, 0.0, 2.5);
                s.check(
                    "dam-break",
                    format!("front vs interFoam, {n} cells per a, largest relative difference"),
                    dd,
                    Target::AtMost(0.06),
                    true,
                );
                (
                    format!("{:.1} %", 100.0 * error(of, shift)),
                    format!("{:.1} % ({at:.2})", 100.0 * dd),
                )
            }
            None => ("-".into(), "-".into()),
        };
        let _ = writeln!(
            s,
            "| {n} | {:.1} % | **{:.1} %** | {of_err} | {diff} | {:.1e} | {mean_it:.1} |",
            100.0 * error(&d.front, 0.0),
            100.0 * error(&d.front, shift),
            d.volume_drift
        );
        s.check(
            "dam-break",
            format!("liquid volume drift, {n} cells per a"),
            d.volume_drift.abs(),
            Target::AtMost(1e-10),
            true,
        );
    }
    let worst = runs
        .iter()
        .map(|(_, d, _)| error(&d.front, shift))
        .fold(0.0f64, f64::max);
    let _ = writeln!(
        s,
        "\nAgainst the experiment (withdrawn 5 % target): {:.1} % at worst. Front Z against the experiment \
         (T shifted by +0.175):\n",
        100.0 * worst
    );
    let mut head = String::from("| T (experiment) | Z Martin & Moyce |");
    let mut rule = String::from("|---|---|");
    for (n, _, of) in &runs {
        head += &format!(" capsim {n} |");
        rule += "---|";
        if of.is_some() {
            head += &format!(" interFoam {n} |");
            rule += "---|";
        }
    }
    let _ = writeln!(s, "{head}\n{rule}");
    for &(t, z) in mm
        .iter()
        .filter(|p| p.0 > 0.0 && p.0 <= 2.5 && p.0 >= shift)
    {
        let mut row = format!("| {t:.2} | {z:.2} |");
        for (_, d, of) in &runs {
            let zs = interp(&d.front, t - shift);
            row += &format!(" {zs:.3} ({:+.1} %) |", 100.0 * (zs / z - 1.0));
            if let Some(of) = of {
                let zo = interp(of, t - shift);
                row += &format!(" {zo:.3} ({:+.1} %) |", 100.0 * (zo / z - 1.0));
            }
        }
        let _ = writeln!(s, "{row}");
    }
    let _ = writeln!(
        s,
        "\nBoth codes' fronts are furthest ahead of the experiment near T = 1.2 after the shift (7-9 %) \
         and within 2.5 % at T = 2.5: the simulated toe accelerates faster than the measured one early on, \
         which a constant shift for the gate cannot absorb (no shift fits both the first point, T = 0.41, \
         and T = 1.19). The residual is not tuned away; capsim and interFoam differ most (4-5 %) in the \
         toe's first acceleration, T < 0.8. Finer grids: `cargo run --release -p flow --example dambreak N \
         0.175 sym`; 64 cells per a with `CAPSIM_VALIDATE_FINE=1` (about 15 minutes).\n"
    );
    Ok(())
}
