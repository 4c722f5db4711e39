//! Session 24's experiment (docs/STATUS.md): the coupled CFD's flow at rest (the 80 %
//! pool of the baseline's liquid round the capsule, the coupling's own grid), stepped by
//! hand in pairs of a stable step and FRAC of it, as the coupling did before
//! `flow::Solver::step_within` (FRAC 0: stable steps only). Per step it prints the step,
//! the largest change of the pressure over it and where, the largest change of a face
//! velocity and where, and the largest speed. A short step's pressure change does not
//! shrink with the step (it holds the stiff implicit viscous relaxation of the faces just
//! off the caps), and the pairs grow. SI units.
//! `cargo run --release -p coupling --example step_jump [CELL] [FRAC] [PAIRS]`
//! (defaults 1.5e-3, 0.01, 6); env SIGMA=N/m sets the surface tension (0: none).
use coupling::{CfdSettings, Layout, TubeProblem};
use flow::FaceFields;

/// The largest |a - b| over two sequences and its index.
fn largest_change(a: impl Iterator<Item = f64>, b: impl Iterator<Item = f64>) -> (f64, usize) {
    a.zip(b).enumerate().fold((0.0, 0), |m, (i, (x, y))| {
        if (x - y).abs() > m.0 {
            ((x - y).abs(), i)
        } else {
            m
        }
    })
}

fn main() {
    let arg = |i: usize, d: f64| {
        std::env::args()
            .nth(i)
            .map(|s| s.parse::<f64>())
            .unwrap_or(Ok(d))
    };
    let (Ok(cell), Ok(frac), Ok(pairs)) = (arg(1, 1.5e-3), arg(2, 0.01), arg(3, 6.0)) else {
        eprintln!("usage: step_jump [CELL] [FRAC] [PAIRS] (m, fraction of the stable step, count)");
        std::process::exit(2);
    };
    if !(cell > 0.0 && cell <= 4e-3 && (0.0..1.0).contains(&frac) && (1.0..1e4).contains(&pairs)) {
        eprintln!("step_jump: CELL in (0, 4e-3] m, FRAC in [0, 1), PAIRS in [1, 1e4)");
        std::process::exit(2);
    }
    let mut p = TubeProblem::baseline(0.8 * 11e-3, 0.3);
    if let Some(sigma) = std::env::var("SIGMA").ok().and_then(|v| v.parse().ok()) {
        p.sigma = sigma;
    }
    let settings = CfdSettings {
        cell,
        length: 0.16,
        clearance: 2e-3,
        coupling_interval: 2e-3,
        added_mass_every: 10,
        film: 2e-3,
    };
    let layout = Layout::new(&p, &settings);
    let mut s = match layout.solver(&p) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("step_jump: {e}");
            std::process::exit(1);
        }
    };
    s.body = [0.0, -p.gravity, 0.0];
    let g = s.grid;
    let cell_at = |i: usize| (i % g.nx, (i / g.nx) % g.ny, i / (g.nx * g.ny));
    println!(
        "grid {} x {} x {}, h {cell:e} m, stable step at rest {:.4e} s",
        g.nx,
        g.ny,
        g.nz,
        s.stable_dt()
    );
    for _ in 0..pairs as usize {
        let stable = s.stable_dt();
        for dt in [stable, frac * stable].into_iter().filter(|&d| d > 0.0) {
            let (p0, u0): (Vec<f64>, FaceFields) = (s.p.clone(), s.vel.clone());
            if let Err(e) = s.step(dt) {
                println!("failed at t = {:.6} s: {e}", s.t);
                return;
            }
            let (dp, at) = largest_change(s.p.iter().copied(), p0.iter().copied());
            let (du, face) = largest_change(s.vel.values(), u0.values());
            let (i, j, k) = cell_at(at);
            println!(
                "t {:.6} s, step {dt:.3e} s: largest pressure change {dp:.3e} Pa at cell ({i}, {j}, {k}); \
                 largest face-velocity change {du:.3e} m/s (flat face {face}); max speed {:.3e} m/s",
                s.t,
                s.max_face_speed()
            );
        }
    }
}
