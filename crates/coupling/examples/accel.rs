//! Diagnostic: the capsule accelerated uniformly in the CFD; prints the flow's force
//! against the added-mass reaction: `cargo run --release -p coupling --example accel [DEPTH] [A]`.
use capsule::fluid::{FluidModel, ShellMotion};
use coupling::{CfdFluid, CfdSettings, TubeProblem};

fn main() {
    let arg = |i: usize, d: f64| {
        std::env::args()
            .nth(i)
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let (depth, acc) = (arg(1, 0.03), arg(2, 1.0));
    let p = TubeProblem::baseline(depth, 0.5);
    let s = CfdSettings {
        cell: 2e-3,
        length: 0.05,
        clearance: 2e-3,
        coupling_interval: 5e-4,
        added_mass_every: 1,
        film: 2e-3,
    };
    let mut f = CfdFluid::new(p, s).unwrap();
    let dt = s.coupling_interval;
    let mut t = 0.0;
    for _ in 0..8 {
        let u = acc * (t + dt);
        f.advance(&ShellMotion {
            t0: t,
            t1: t + dt,
            x: 0.0,
            u,
            a: acc,
        })
        .unwrap();
        t += dt;
        println!(
            "t {t:.4} u {u:.4e} F0 {:+.4e} m_a a {:+.4e} F_flow {:+.4e}",
            f.axial_force(u),
            f.added_mass() * acc,
            f.axial_force(u) - f.added_mass() * acc
        );
    }
}
