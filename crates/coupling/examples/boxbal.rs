//! The box balance of an oscillating capsule: `cargo run --release -p coupling --example boxbal [CELL] [DT]`.
fn main() {
    let arg = |i: usize, d: f64| {
        std::env::args()
            .nth(i)
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let r =
        coupling::box_balance::oscillating_capsule(arg(1, 2e-3), arg(3, 30.0), 0.02, arg(2, 5e-4))
            .unwrap();
    for (t, fs, fb) in r.series.iter().step_by(4) {
        println!(
            "t {t:.5} F_surface {fs:+.5e} F_box {fb:+.5e} diff {:+.3e}",
            fb - fs
        );
    }
    println!("max rel diff over the second period {:.4}", r.max_rel_diff);
}
