//! Schafer-Turek 2D-1: `cargo run --release -p flow --example cylinder NY [T_MAX]`
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let ny: usize = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(32);
    let t_max: f64 = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(30.0);
    let t = std::time::Instant::now();
    let r = flow::cases::bodies::confined_cylinder(ny, t_max).unwrap();
    println!(
        "{r:?}\nC_D err {:+.2}% dp err {:+.2}% wall {:.1}s",
        100.0 * (r.c_d / 5.5795 - 1.0),
        100.0 * (r.delta_p / 0.11752 - 1.0),
        t.elapsed().as_secs_f64()
    );
}
