//! The coupled CFD's tube in 2-D cross-section on its own grid (one cell of solid round
//! the lumen, as `coupling::Layout` builds it; the half section, the baseline's liquid
//! under air, 90 degrees, implicit viscosity), a still pool filled to DEPTH below the
//! axis: reports how far the liquid fraction leaves [0, 1] over the run (it should not,
//! beyond round-off). `cargo run --release -p flow --example cut_cell_bounds CELL DEPTH
//! T_END` (SI units), e.g. `2e-3 1.2e-3 0.0031` (docs/STATUS.md, session 23).
use flow::bodies::shapes::Shape;
use flow::bodies::Body;
use flow::grid::bc::Bc;
use flow::grid::Grid;
use flow::ns::{Fluid, Solver};
fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (h, depth, t_end) = (a[0], a[1], a[2]);
    let r = 12e-3;
    let liquid = Fluid {
        rho: 1060.0,
        mu: 0.3,
    };
    let air = Fluid {
        rho: 1.25,
        mu: 1.8e-5,
    };
    let nx = (r / h).ceil() as usize + 1; // z of the coupled grid: symmetry at 0
    let ny = (2.0 * r / h).ceil() as usize + 2;
    let cy = 0.5 * ny as f64 * h;
    let grid = Grid::new_2d(nx, ny, h);
    let wall = Bc::Wall { velocity: [0.0; 3] };
    let bc = [Bc::Symmetry, wall, wall, wall, Bc::Periodic, Bc::Periodic];
    let mut s = Solver::new(grid, bc, liquid);
    s.set_two_phase(vec![0.0; grid.cells()], liquid, air);
    s.set_surface_tension(0.07275);
    s.body = [0.0, -9.81, 0.0];
    s.control.implicit_viscosity = true;
    s.set_embedded(
        vec![Body {
            shape: Shape::Tube {
                centre: [0.0, cy, 0.0],
                axis: 2,
                radius: r,
            },
            velocity: [0.0; 3],
        }],
        5,
    );
    s.fill_below(cy - depth);
    {
        let c = &s.two_phase.as_ref().unwrap().vof.c;
        let (lo, hi) = c
            .iter()
            .fold((0.0f64, 0.0f64), |(l, u), v| (l.min(*v), u.max(v - 1.0)));
        println!("at the start: min c {lo:.3e}, max c - 1 {hi:.3e}");
    }
    let mut steps = 0;
    let mut worst = (0.0f64, 0.0f64);
    while s.t < t_end * (1.0 - 1e-12) {
        let dt = s.stable_dt().min(t_end - s.t);
        if let Err(e) = s.step(dt) {
            println!("failed: {e}");
            break;
        }
        steps += 1;
        let c = &s.two_phase.as_ref().unwrap().vof.c;
        let (lo, hi) = c
            .iter()
            .fold((0.0f64, 0.0f64), |(l, u), v| (l.min(*v), u.max(v - 1.0)));
        worst = (worst.0.min(lo), worst.1.max(hi));
    }
    let c = &s.two_phase.as_ref().unwrap().vof.c;
    let mut bad: Vec<(usize, usize, f64)> = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let v = c[grid.c(i, j, 0)];
            if !(-1e-9..=1.0 + 1e-9).contains(&v) {
                bad.push((i, j, v));
            }
        }
    }
    println!("h {h:e} depth {depth:e} grid {nx} x {ny} steps {steps} t {:.4}: min c {:.3e}, max c - 1 {:.3e} over the run; max|u| {:.3e}; out of [0,1] now {:?}", s.t, worst.0, worst.1, s.max_face_speed(), &bad[..bad.len().min(6)]);
}
