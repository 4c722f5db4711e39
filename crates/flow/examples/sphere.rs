//! Sphere on the axis of a tube (Haberman & Sayre):
//! `cargo run --release -p flow --example sphere LAMBDA N`
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let l: f64 = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(0.5);
    let n: usize = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(16);
    let t = std::time::Instant::now();
    let r = flow::cases::bodies::sphere_in_tube(l, n).unwrap();
    println!(
        "lambda={l} cells/a={:.1} K={:.5} HS={:.5} err={:+.3}% K_box={:.5} err={:+.3}% remaining={:.1e} wall={:.1}s",
        r.cells_per_radius,
        r.k,
        r.k_exact,
        100.0 * r.rel_error(),
        r.k_box,
        100.0 * (r.k_box / r.k_exact - 1.0),
        r.remaining,
        t.elapsed().as_secs_f64()
    );
}
