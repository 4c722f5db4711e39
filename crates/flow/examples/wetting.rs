//! Drop on an embedded wall with a contact angle:
//! `cargo run --release -p flow --example wetting THETA flat|circle N T_END [THETA0]`
use flow::cases::interfacial::{sessile_drop_embedded, EmbeddedWall};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let theta: f64 = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(60.0);
    let wall = match a.get(2).map(String::as_str) {
        None | Some("flat") => EmbeddedWall::Flat,
        Some("circle") => EmbeddedWall::Circle,
        Some(other) => {
            eprintln!("error: wall '{other}': allowed flat, circle");
            std::process::exit(2);
        }
    };
    let n: usize = a.get(3).and_then(|s| s.parse().ok()).unwrap_or(32);
    let t_end: f64 = a.get(4).and_then(|s| s.parse().ok()).unwrap_or(3.0);
    let theta0: f64 = a.get(5).and_then(|s| s.parse().ok()).unwrap_or(90.0);
    let t = std::time::Instant::now();
    match sessile_drop_embedded(theta, theta0, wall, n, t_end) {
        Ok(r) => println!(
            "theta={theta} from {theta0} wall={wall:?} cells/R0={:.1} height {:+.2}% apparent angle {:.2} u_max={:.1e} drift={:.1e} open-part excess={:.1e} steps={} wall-clock={:.1}s",
            r.cells_per_radius,
            100.0 * r.height_error,
            r.apparent_angle,
            r.u_max,
            r.volume_drift,
            r.open_part_excess,
            r.steps,
            t.elapsed().as_secs_f64()
        ),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
