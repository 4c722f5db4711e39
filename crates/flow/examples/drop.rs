//! Static drop: `cargo run --release -p flow --example drop DIMS N LAPLACE T_VISCOUS [RHO_RATIO MU_RATIO]`
//! (env IMPLICIT=1: implicit viscosity).
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let get = |i: usize, d: f64| a.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let t = std::time::Instant::now();
    let r = flow::cases::interfacial::static_drop_with(
        get(1, 2.0) as usize,
        get(2, 32.0) as usize,
        get(3, 12000.0),
        get(4, 0.1),
        (get(5, 1.0), get(6, 1.0)),
        std::env::var("IMPLICIT").is_ok(),
    )
    .unwrap();
    for (t, u) in r.history.iter().step_by((r.history.len() / 10).max(1)) {
        println!("t={t:.4} u={u:.3e}");
    }
    println!(
        "dims={} D/h={} La={} steps={} jump err={:.2e} u_max={:.3e} vol drift={:.1e} fallbacks={} wall={:.1}s",
        r.dims,
        r.diameter_cells,
        r.laplace,
        r.steps,
        r.jump_rel_error,
        r.u_max_scaled,
        r.volume_drift,
        r.curvature_fallbacks,
        t.elapsed().as_secs_f64()
    );
}
