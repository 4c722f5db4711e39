//! The capsule's tube in cross-section (2-D) without the capsule: a lumen of radius 12 mm
//! filled to 5.5 mm below its axis with the CFD's liquid (1060 kg/m^3, 0.3 Pa s) under
//! air, surface tension 0.07275 N/m, a 90 degree contact angle on the wall, gravity 9.81.
//! The flat start is not in equilibrium: the meniscus forms at the wall and the centre's
//! level rises. `[ANGLE0=A T0=T] cargo run --release -p flow --example tube_meniscus CELL
//! T_END`; prints the centre column's level and the largest speed against time (with
//! ANGLE0, the first T seconds at the angle A, then 90 degrees). G=0 switches gravity
//! off; with it, ARC=1 starts from the zero-gravity equilibrium (the arc orthogonal to
//! the wall: a closed form) instead of the flat surface. KAPPA=1 lists, at the end, every
//! cell that carries a curvature with its fraction, open fraction, curvature and speed.
use flow::cases::tube_meniscus::TubeSection;

fn main() {
    let arg = |i: usize, d: f64| {
        std::env::args()
            .nth(i)
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let (h, t_end) = (arg(1, 1e-3), arg(2, 0.2));
    let mut sec = TubeSection::new(h).expect("a cell size in (0, 2 mm]");
    if let Some(g) = std::env::var("G").ok().and_then(|v| v.parse::<f64>().ok()) {
        sec.solver.body = [0.0, -g, 0.0];
    }
    let cy = sec.axis_y;
    let l0 = sec.centre_level();
    // env ARC=1 (with G=0): start from the zero-gravity equilibrium at 90 degrees, the
    // arc orthogonal to the wall that holds the start's liquid area (the liquid is the
    // lens inside both circles), and report the rise it has from the flat level
    if std::env::var("ARC").is_ok() {
        let (r_t, y0) = (12e-3, -5.5e-3);
        let segment = |y: f64| {
            let t = (-y / r_t).acos();
            r_t * r_t * (t - t.sin() * t.cos())
        };
        let lens = |r: f64| {
            let d = (r_t * r_t + r * r).sqrt();
            let a1 = r_t * r_t * ((d * d + r_t * r_t - r * r) / (2.0 * d * r_t)).acos();
            let a2 = r * r * ((d * d + r * r - r_t * r_t) / (2.0 * d * r)).acos();
            a1 + a2 - 0.5 * ((-d + r_t + r) * (d + r_t - r) * (d - r_t + r) * (d + r_t + r)).sqrt()
        };
        let (mut lo, mut hi) = (1e-3f64, 10.0f64);
        for _ in 0..200 {
            let mid = (lo * hi).sqrt();
            if lens(mid) > segment(y0) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let r = (lo * hi).sqrt();
        let yc = cy - (r_t * r_t + r * r).sqrt();
        println!(
            "start: the zero-gravity arc, radius {:.4} mm (kappa {:.2} 1/m), rise {:.4} mm",
            1e3 * r,
            1.0 / r,
            1e3 * (yc + r - (cy + y0))
        );
        sec.solver
            .fill_region(32, |x| x[0] * x[0] + (x[1] - yc) * (x[1] - yc) < r * r);
    }
    let grid = sec.solver.grid;
    let (nx, ny) = (grid.nx, grid.ny);
    let vol0 = sec
        .solver
        .two_phase
        .as_ref()
        .map_or(0.0, |t| t.vof.volume());
    // env ANGLE0=A T0=T: first T seconds at the contact angle A (a deeper or shallower
    // meniscus), then 90 degrees: the equilibrium approached from the other side
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    let (angle0, t0) = (env("ANGLE0"), env("T0").unwrap_or(0.0));
    if let Some(a) = angle0 {
        sec.solver
            .set_body_contact_angle(0, a)
            .expect("an angle in (0, 180)");
    }
    println!(
        "grid {nx} x {ny}, h {h:e} m; the middle column's level {:+.4} mm from the axis",
        1e3 * (l0 - cy)
    );
    let mut next = 0.0;
    let mut steps = 0;
    let mut switched = angle0.is_none();
    while sec.solver.t < t_end * (1.0 - 1e-12) {
        if !switched && sec.solver.t >= t0 - 1e-12 {
            sec.solver
                .set_body_contact_angle(0, 90.0)
                .expect("90 degrees");
            switched = true;
            println!(
                "t {:.4} s: the angle set to 90 degrees, rise {:+.4} mm",
                sec.solver.t,
                1e3 * (sec.centre_level() - l0)
            );
        }
        let dt = sec.solver.stable_dt().min(t_end - sec.solver.t);
        sec.solver.step(dt).expect("steps");
        steps += 1;
        if sec.solver.t >= next - 1e-12 {
            next += t_end / 20.0;
            let vol = sec
                .solver
                .two_phase
                .as_ref()
                .map_or(0.0, |t| t.vof.volume());
            println!(
                "t {:.4} s  centre level rise {:+.4} mm  max|u| {:.3e} m/s  volume drift {:.1e}  steps {steps}",
                sec.solver.t,
                1e3 * (sec.centre_level() - l0),
                sec.solver.max_face_speed(),
                vol / vol0 - 1.0
            );
        }
    }
    // where the fastest face is, and the cells with liquid and gas near the wall
    let s = &sec.solver;
    let open = &s.embedded.as_ref().expect("tube").fractions.cell;
    let m = s.material_fraction();
    if std::env::var("KAPPA").is_ok() {
        let tp = s.two_phase.as_ref().expect("two phases");
        let k = flow::interface::tension::curvature_with_contact(
            &grid,
            &s.bc,
            &tp.vof.contact_angle,
            &tp.vof.c,
        );
        for j in 0..ny {
            for i in 0..nx {
                let id = grid.c(i, j, 0);
                if k.has[id] {
                    let u = 0.5 * (s.vel.x[grid.fx(i, j, 0)] + s.vel.x[grid.fx(i + 1, j, 0)]);
                    let v = 0.5 * (s.vel.y[grid.fy(i, j, 0)] + s.vel.y[grid.fy(i, j + 1, 0)]);
                    println!(
                        "kappa ({i},{j}) c {:.3} open {:.3} kappa {:+.1} 1/m  |u| {:.2e}",
                        tp.vof.c[id],
                        open[id],
                        k.kappa[id],
                        u.hypot(v)
                    );
                }
            }
        }
    }
    let mut best = (0.0f64, 0, 0);
    for j in 0..ny {
        for i in 0..nx {
            let u = 0.5 * (s.vel.x[grid.fx(i, j, 0)] + s.vel.x[grid.fx(i + 1, j, 0)]);
            let v = 0.5 * (s.vel.y[grid.fy(i, j, 0)] + s.vel.y[grid.fy(i, j + 1, 0)]);
            let sp = u.hypot(v);
            if open[grid.c(i, j, 0)] > 0.0 && sp > best.0 {
                best = (sp, i, j);
            }
        }
    }
    let (sp, i, j) = best;
    let id = grid.c(i, j, 0);
    println!(
        "fastest cell ({i}, {j}): {sp:.3e} m/s, m {:.3}, open {:.3}, at x {:.2} mm, y {:+.2} mm from the axis",
        m[id],
        open[id],
        1e3 * (i as f64 + 0.5) * h,
        1e3 * ((j as f64 + 0.5) * h - cy)
    );
    for j in 0..ny {
        let row: String = (0..nx)
            .map(|i| {
                let id = grid.c(i, j, 0);
                if open[id] <= 0.0 {
                    "  #  ".to_string()
                } else {
                    format!("{:5.2}", m[id])
                }
            })
            .collect();
        if row.contains("0.") && !row.trim().is_empty() {
            println!("row {j:3}: {row}");
        }
    }
}
