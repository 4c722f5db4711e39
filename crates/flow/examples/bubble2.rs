//! Hysing test case 2 (density ratio 1000): `cargo run --release -p flow --example bubble2 N [T_END] [implicit]` (env CFL, DT_MAX: the largest step; SCHEME=euler: the one-stage time step)
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(40);
    let t_end: f64 = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(3.0);
    let implicit = a.get(3).is_some_and(|s| s == "implicit");
    let t = std::time::Instant::now();
    let cfl: f64 = std::env::var("CFL")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.5);
    let dt_max: f64 = std::env::var("DT_MAX")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(f64::INFINITY);
    let control = flow::StepControl {
        implicit_viscosity: implicit,
        dt_max,
        poisson_tol: 1e-9,
        cfl,
        scheme: std::env::var("SCHEME")
            .map_or(Ok(flow::TimeScheme::Heun), |s| s.parse())
            .unwrap(),
        ..Default::default()
    };
    let r = flow::cases::rising_bubble::rising_bubble_controlled(
        flow::cases::rising_bubble::HysingCase::Two,
        n,
        t_end,
        control,
    )
    .unwrap();
    println!(
        "n={n} implicit={implicit} steps={} dt_min={:.2e} c_min={:.4} at {:.3} v_max1={:.4} at {:.3} v_max2={:.4} at {:.3} y_c(end)={:.4} max|u|={:.3} drift={:.1e} wall={:.1}s",
        r.steps, r.dt_min, r.c_min.0, r.c_min.1, r.v_max1.0, r.v_max1.1, r.v_max2.0, r.v_max2.1, r.y_c_end,
        r.u_max_run, r.volume_drift, t.elapsed().as_secs_f64()
    );
}
