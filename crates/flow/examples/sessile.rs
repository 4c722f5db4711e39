//! Drop on a wall with a contact angle: `cargo run --release -p flow --example sessile THETA N T_END`
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let theta: f64 = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(60.0);
    let n: usize = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(32);
    let t_end: f64 = a.get(3).and_then(|s| s.parse().ok()).unwrap_or(2.0);
    let t = std::time::Instant::now();
    match flow::cases::interfacial::sessile_drop(theta, n, t_end) {
        Ok(r) => println!(
            "theta={theta} cells/R0={:.1} height {:+.2}% width {:+.2}% u_max={:.1e} drift={:.1e} steps={} wall={:.1}s",
            r.cells_per_radius,
            100.0 * r.height_error,
            100.0 * r.width_error,
            r.u_max,
            r.volume_drift,
            r.steps,
            t.elapsed().as_secs_f64()
        ),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
