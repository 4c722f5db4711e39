//! Hysing test case 1: `cargo run --release -p flow --example bubble N [T_END]`
//! (env IMPLICIT=1: implicit viscosity; SCHEME=euler: the one-stage time step;
//! POISSON_TOL: the pressure solve's relative tolerance, 1e-9 as in the validation)
use flow::cases::rising_bubble::{rising_bubble_controlled, HysingCase};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(40);
    let t_end: f64 = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(3.0);
    let t = std::time::Instant::now();
    let control = flow::StepControl {
        implicit_viscosity: std::env::var("IMPLICIT").is_ok(),
        poisson_tol: std::env::var("POISSON_TOL")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(1e-9),
        scheme: std::env::var("SCHEME")
            .map_or(Ok(flow::TimeScheme::Heun), |s| s.parse())
            .unwrap(),
        ..Default::default()
    };
    let r = rising_bubble_controlled(HysingCase::One, n, t_end, control).unwrap();
    for row in r.series.iter().step_by((r.series.len() / 12).max(1)) {
        println!(
            "t={:.3} circ={:.4} yc={:.4} vc={:.4}",
            row[0], row[1], row[2], row[3]
        );
    }
    println!(
        "n={n} steps={} c_min={:.4} at {:.3} v_max={:.4} at {:.3} y_c(end)={:.4} drift={:.1e} wall={:.1}s",
        r.steps, r.c_min.0, r.c_min.1, r.v_max.0, r.v_max.1, r.y_c_end, r.volume_drift, t.elapsed().as_secs_f64()
    );
}
