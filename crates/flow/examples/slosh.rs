//! Pulsed sloshing against linear theory: `cargo run --release -p flow --example slosh [CELLS] [T_END]`
//! (env AIR=1 prints the far-air speeds; GAP, SIGMA, RHO_AIR, SLIP=1 change the set-up)
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let cells: usize = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(50);
    let t_end: f64 = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(1.0);
    let t = std::time::Instant::now();
    let env = |k: &str, d: f64| {
        std::env::var(k)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let setup = flow::cases::sloshing::SloshingSetup {
        cells,
        t_end,
        sigma: env("SIGMA", 0.0728),
        air_gap: env("GAP", 2.0) as usize,
        air_density: env("RHO_AIR", 1.2),
        body: (env("BODY_R", 0.0) > 0.0).then(|| (env("BODY_R", 0.0), env("BODY_GAP", 2e-3))),
        free_slip: env("SLIP", 0.0) > 0.0,
        ..Default::default()
    };
    let r = flow::cases::sloshing::sloshing(setup).unwrap();
    let every = (r.simulated.len() / 20).max(1);
    for (s, th) in r.simulated.iter().zip(&r.theory).step_by(every) {
        println!(
            "t={:.4} left {:+.4} mm (theory {:+.4}) right {:+.4} mm (theory {:+.4})",
            s[0],
            1e3 * s[1],
            1e3 * th[1],
            1e3 * s[2],
            1e3 * th[2]
        );
    }
    if std::env::var_os("AIR").is_some() {
        for a in r
            .air_series
            .iter()
            .step_by((r.air_series.len() / 60).max(1))
        {
            println!("air t={:.4} sim {:.4} theory {:.4}", a[0], a[1], a[2]);
        }
    }
    println!(
        "cells={cells} steps={} peak sim {:.4} mm theory {:.4} mm ({:+.2} %) steepness {:.3} liquid max {:.4} m/s air far {:.4} m/s, excess over theory {:.4} ({:.1} % of the liquid max) at t {:.4} x {:.4} z {:.4} cut-cell max {:.4} m/s interface cells {} KE max {:.3e} work {:.3e} energy change {:.3e} drift {:.1e} wall {:.1}s",
        r.steps, 1e3 * r.peak.0, 1e3 * r.peak.1, 100.0 * (r.peak.0 / r.peak.1 - 1.0), r.steepness, r.liquid_speed, r.air_speed, r.air_excess,
        100.0 * r.air_excess / r.liquid_speed, r.air_excess_at[0], r.air_excess_at[1], r.air_excess_at[2], r.cut_cell_speed, r.interface_cells, r.kinetic_max, r.work, r.energy_change, r.volume_drift, t.elapsed().as_secs_f64()
    );
}
