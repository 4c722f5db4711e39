//! Added mass of a sphere: `cargo run --release -p flow --example addedmass N BOX_OVER_R`
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(64);
    let l: f64 = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(16.0);
    let t = std::time::Instant::now();
    let r = flow::cases::bodies::added_mass(n, l).unwrap();
    println!(
        "{r:?} err vs 0.5: {:+.3}% wall {:.1}s",
        100.0 * (r.coefficient / 0.5 - 1.0),
        t.elapsed().as_secs_f64()
    );
}
