//! The capsule towed at a constant speed through the half-filled tube (issue 13's
//! towed capsule): `cargo run --release -p coupling --example tow [CELL] [T_END] [DEPTH] [U]`.
//! Prints the force, the added mass, the largest air and liquid speed and the liquid
//! volume drift. With env SETTLE=S the capsule first rests S seconds (the meniscus
//! forms) and the tow of T_END seconds follows; the largest speed over the tow is
//! printed at the end.
use capsule::fluid::{FluidModel, ShellMotion};
use coupling::{CfdFluid, CfdSettings, TubeProblem};

fn main() {
    let arg = |i: usize, d: f64| {
        std::env::args()
            .nth(i)
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let (cell, t_end, depth, u) = (arg(1, 2e-3), arg(2, 0.02), arg(3, 5.5e-3), arg(4, 3.5e-3));
    let p = TubeProblem::baseline(depth, 0.3);
    let s = CfdSettings {
        cell,
        length: arg(5, 0.08),
        clearance: arg(6, 1e-3),
        coupling_interval: 5e-4,
        added_mass_every: 10,
        film: arg(6, 1e-3),
    };
    let t = std::time::Instant::now();
    let mut f = CfdFluid::new(p, s).expect("builds");
    let g = f.layout().grid;
    println!(
        "grid {}x{}x{} = {} cells, built in {:.2} s; m_a {:.4e} kg, F_y {:.4e} N, dt {:.3e}",
        g.nx,
        g.ny,
        g.nz,
        g.cells(),
        t.elapsed().as_secs_f64(),
        f.added_mass(),
        f.vertical_force(),
        f.stable_dt()
    );
    let vol0 = f.solver().two_phase.as_ref().map(|tp| tp.vof.volume());
    let level0 = [0, g.nz / 2, g.nz - 1].map(|k| f.solver().column_liquid(1, k));
    let settle: f64 = std::env::var("SETTLE")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.0);
    let t_end = settle + t_end;
    let mut t0 = 0.0;
    let mut tow_max = 0.0f64;
    let t = std::time::Instant::now();
    while t0 < t_end - 1e-12 {
        let t1 = (t0 + s.coupling_interval).min(t_end);
        // rest while settling; tow: the speed ramps up over the first coupling, then stays
        let (uu, a, x) = if t1 <= settle + 1e-12 {
            (0.0, 0.0, 0.0)
        } else if t0 <= settle + 1e-12 {
            (u, u / (t1 - t0), u * (t1 - settle))
        } else {
            (u, 0.0, u * (t1 - settle))
        };
        f.advance(&ShellMotion {
            t0,
            t1,
            x,
            u: uu,
            a,
        })
        .expect("advances");
        if t0 >= settle - 1e-12 {
            tow_max = tow_max.max(f.solver().max_face_speed());
        }
        t0 = t1;
        if f.stats().couplings.is_multiple_of(2) || t0 >= t_end - 1e-12 {
            let p = f.surface_pressure(u, 0.0).unwrap();
            let st = f.stats();
            let drift =
                vol0.map(|v0| f.solver().two_phase.as_ref().unwrap().vof.volume() / v0 - 1.0);
            println!(
                "iters {} t {t0:.4} F0 {:.4e} N (visc {:.3e}) m_a {:.4e} F_y {:.4e} p_max {:.1} p_mean {:.1} Pa max|u| {:.3e} steps {} drift {:?} {:.2} s",
                f.solver().last_solve.iterations, f.axial_force(u), f.breakdown(u).shear, f.added_mass(), f.vertical_force(), p.max, p.mean,
                f.solver().max_face_speed(), st.steps, drift, t.elapsed().as_secs_f64()
            );
        }
    }
    println!(
        "largest face speed over the tow: {tow_max:.3e} m/s ({:.2} x the tow speed)",
        tow_max / u
    );
    where_fastest(f.solver());
    // the far end's liquid columns (x one cell in): the level's change as the menisci form
    for (k, l0) in [0, g.nz / 2, g.nz - 1].into_iter().zip(level0) {
        println!(
            "liquid column at the far end, z cell {k}: {:+.4e} m since the start",
            f.solver().column_liquid(1, k) - l0
        );
    }
}

/// The largest cell speed in the air (c < 1e-3), in the liquid (c > 1 - 1e-3) and in
/// between, with where it is (cell indices, height above the grid's floor) and the
/// cell's open fraction.
fn where_fastest(s: &flow::Solver) {
    let g = s.grid;
    let tp = s.two_phase.as_ref().expect("two-phase");
    let open = s.embedded.as_ref().map(|e| &e.fractions.cell);
    let mut best = [(0.0f64, [0usize; 3], [0.0f64; 3]); 3];
    for k in 0..g.nz {
        for j in 0..g.ny {
            for i in 0..g.nx {
                let id = g.c(i, j, k);
                if open.is_some_and(|o| o[id] <= 0.0) {
                    continue;
                }
                let u = 0.5 * (s.vel.x[g.fx(i, j, k)] + s.vel.x[g.fx(i + 1, j, k)]);
                let v = 0.5 * (s.vel.y[g.fy(i, j, k)] + s.vel.y[g.fy(i, j + 1, k)]);
                let w = 0.5 * (s.vel.z[g.fz(i, j, k)] + s.vel.z[g.fz(i, j, k + 1)]);
                let sp = (u * u + v * v + w * w).sqrt();
                let c = tp.vof.c[id];
                let b = if c < 1e-3 {
                    0
                } else if c > 1.0 - 1e-3 {
                    2
                } else {
                    1
                };
                if sp > best[b].0 {
                    best[b] = (sp, [i, j, k], [u, v, w]);
                }
            }
        }
    }
    for (name, (sp, [i, j, k], uvw)) in ["air", "interface", "liquid"].iter().zip(best) {
        let id = g.c(i, j, k);
        println!(
            "fastest {name}: {sp:.3e} m/s ({:.2e}, {:.2e}, {:.2e}) at cell ({i}, {j}, {k}) of {}x{}x{}, c {:.3}, open {:.3}",
            uvw[0],
            uvw[1],
            uvw[2],
            g.nx,
            g.ny,
            g.nz,
            tp.vof.c[id],
            open.map_or(1.0, |o| o[id])
        );
    }
}
