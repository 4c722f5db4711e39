//! Rod moving axially in a closed tube: `cargo run --release -p flow --example rod K N [two-phase]`
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let k: f64 = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(0.5);
    let n: usize = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(32);
    let two_phase = a.get(3).is_some_and(|s| s == "two-phase");
    let t = std::time::Instant::now();
    let r = flow::cases::bodies::rod_in_tube_with(k, n, two_phase).unwrap();
    println!(
        "k={k} two-phase={two_phase} cells across={:.1} F/L={:.5} exact={:.5} err={:+.3}% dp/dz ratio={:.4} wall={:.1}s",
        r.cells_across,
        r.force,
        r.exact,
        100.0 * r.rel_error(),
        r.gradient_ratio,
        t.elapsed().as_secs_f64()
    );
}
