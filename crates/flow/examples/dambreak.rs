//! Dam break against Martin & Moyce: `cargo run --release -p flow --example dambreak N SHIFT [sym|galerkin]`
//! (env FRONT_CSV=1: print the whole front history as T,Z instead; SCHEME=euler: the
//! one-stage time step).
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let shift: f64 = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.0);
    let t = std::time::Instant::now();
    let sym = std::env::args().nth(3).is_some_and(|s| s == "sym");
    let galerkin = std::env::args().nth(3).is_some_and(|s| s == "galerkin");
    let scheme: flow::TimeScheme = std::env::var("SCHEME")
        .map_or(Ok(flow::TimeScheme::Heun), |s| s.parse())
        .unwrap();
    let d = flow::cases::dam_break_with(n, shift, sym || galerkin, galerkin, scheme).unwrap();
    println!(
        "n={n} shift={shift} max rel err={:.3} volume drift={:.1e} wall={:.1}s",
        d.max_rel_error,
        d.volume_drift,
        t.elapsed().as_secs_f64()
    );
    let it = &d.poisson_iterations;
    println!(
        "pressure solves: {}, mean iterations {:.2}, max {}",
        it.len(),
        it.iter().sum::<usize>() as f64 / it.len().max(1) as f64,
        it.iter().max().unwrap_or(&0)
    );
    if std::env::var("FRONT_CSV").is_ok() {
        println!("T,Z");
        for (t, z) in &d.front {
            println!("{t:.5},{z:.5}");
        }
        return;
    }
    let mm = flow::cases::martin_moyce();
    for &(tt, z) in mm.iter().filter(|p| p.0 <= 2.6) {
        let i = d
            .front
            .partition_point(|p| p.0 < tt - shift)
            .min(d.front.len() - 1);
        println!("T={tt:.2} Z_MM={z:.2} Z_sim={:.3}", d.front[i].1);
    }
}
