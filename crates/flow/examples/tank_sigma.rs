//! The still tank of `buoyancy_tank` with surface tension SIGMA (N/m, default 0.07)
//! and 90 degree contact angles: `[SIGMA=S] cargo run --release -p flow --example
//! tank_sigma DIMS N Y_BODY` (a flat surface through the centre of a half-floating body,
//! Y_BODY = 0.6, is in equilibrium). Prints the force against Archimedes and the largest
//! speed after 20 ms.
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let get = |i: usize, d: f64| a.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let sigma = std::env::var("SIGMA")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.07);
    let r = flow::cases::bodies::buoyancy_tank_with_tension(
        get(1, 2.0) as usize,
        get(2, 32.0) as usize,
        get(3, 0.6),
        sigma,
    )
    .unwrap();
    println!(
        "sigma {sigma} {r:?} rel err {:+.4}%",
        100.0 * (r.force / r.exact - 1.0)
    );
}
