//! Buoyancy in a still tank: `cargo run --release -p flow --example tank DIMS N Y_BODY`
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let get = |i: usize, d: f64| a.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let t = std::time::Instant::now();
    let r = flow::cases::bodies::buoyancy_tank(
        get(1, 2.0) as usize,
        get(2, 64.0) as usize,
        get(3, 0.35),
    )
    .unwrap();
    println!(
        "{r:?} rel err {:+.4}% wall {:.1}s",
        100.0 * (r.force / r.exact - 1.0),
        t.elapsed().as_secs_f64()
    );
}
