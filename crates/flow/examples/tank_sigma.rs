//! A disc (2-D, radius 0.15) at rest in the still water/air tank of `buoyancy_tank`
//! with surface tension SIGMA (N/m, default 0.07) and 90 degree contact angles, the
//! surface flat at 0.6 (in equilibrium when the disc's centre is at 0.6):
//! `[SIGMA=S] cargo run --release -p flow --example tank_sigma N Y_BODY`; prints the
//! vertical fluid force against Archimedes and the largest speed every 10 steps of 0.5 ms.
use flow::{Bc, Body, Fluid, Grid, Shape, Solver};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let get = |i: usize, d: f64| a.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let (n, yb) = (get(1, 32.0) as usize, get(2, 0.6));
    let sigma: f64 = std::env::var("SIGMA")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.07);
    let h = 1.0 / n as f64;
    let g = Grid::new_2d(n, n, h);
    let wall = Bc::Wall { velocity: [0.0; 3] };
    let water = Fluid {
        rho: 1000.0,
        mu: 1e-3,
    };
    let air = Fluid {
        rho: 1.2,
        mu: 1.8e-5,
    };
    let mut s = Solver::new(
        g,
        [wall, wall, wall, wall, Bc::Periodic, Bc::Periodic],
        water,
    );
    s.set_two_phase(vec![0.0; g.cells()], water, air);
    if sigma > 0.0 {
        s.set_surface_tension(sigma);
    }
    // flat first, as the still tanks and the coupled CFD's builder do (filling only
    // after the bodies leaves ~2e-8 m/s at 64 cells: an order dependence not yet found)
    s.fill_below(0.6);
    s.body = [0.0, -9.81, 0.0];
    s.control.poisson_tol = 1e-13;
    let (level, r) = (0.6, 0.15);
    let centre = [0.5, yb, 0.0];
    s.set_embedded(
        vec![Body {
            shape: Shape::Sphere { centre, radius: r },
            velocity: [0.0; 3],
        }],
        5,
    );
    s.fill_below(level);
    let d: f64 = level - yb;
    let below = r * r * (std::f64::consts::PI - (d / r).acos()) + d * (r * r - d * d).sqrt();
    let exact = 9.81 * (water.rho * below + air.rho * (std::f64::consts::PI * r * r - below));
    for k in 0..40 {
        s.step(5e-4).unwrap();
        if k % 10 == 9 || k == 0 {
            let f = s.body_forces(centre)[0].pressure[1] + s.body_forces(centre)[0].viscous[1];
            let u = s
                .vel
                .x
                .iter()
                .chain(&s.vel.y)
                .fold(0.0f64, |m, v| m.max(v.abs()));
            println!(
                "n {n} step {} force/exact-1 {:+.4e} max|u| {u:.2e}",
                k + 1,
                f / exact - 1.0
            );
        }
    }
}
