//! Eccentric rod in a closed tube against the closed form (with `RESOLVED=S` [m], a rod
//! whose gap is below S is placed at S and the lubrication film adds the rest):
//! `cargo run --release -p flow --example eccentric H [GAP...]` (metres; the capsule's
//! rod a = 5.5 mm in the 12 mm tube).
use flow::cases::eccentric_rod::{eccentric_rod_on_grid, EccentricAnnulus};
fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|s| s.parse().ok())
        .collect();
    let h = a.first().copied().unwrap_or(2e-3);
    let gaps = if a.len() > 1 {
        a[1..].to_vec()
    } else {
        vec![3.25e-3, 1.3e-3, 0.65e-3]
    };
    let s_res: f64 = std::env::var("RESOLVED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.0);
    let r_eff = 5.5e-3 * 12e-3 / 6.5e-3;
    let film = |g: f64| std::f64::consts::PI * (2.0 * r_eff / g).sqrt();
    for g in gaps {
        if s_res > g {
            let an = EccentricAnnulus::with_gap(5.5e-3, 12e-3, g);
            let at = EccentricAnnulus::with_gap(5.5e-3, 12e-3, s_res);
            let r = eccentric_rod_on_grid(at, h).unwrap();
            let f = r.force - (film(g) - film(s_res));
            println!("film: h={h:e} gap={g:e} resolved={s_res:e} F={f:.5} exact={:.5} err={:+.2}%; exact C(g)-C(s)={:.4} film={:.4}",
                an.closed_tube_force(), 100.0 * (f / an.closed_tube_force() - 1.0),
                an.couette_drag() - at.couette_drag(), film(g) - film(s_res));
            continue;
        }
        let an = EccentricAnnulus::with_gap(5.5e-3, 12e-3, g);
        let t = std::time::Instant::now();
        let r = eccentric_rod_on_grid(an, h).unwrap();
        println!(
            "h={h:e} gap={g:e} F={:.5} exact={:.5} err={:+.2}% couette={:.5} exact={:.5} err={:+.2}% ({:.1}s)",
            r.force,
            an.closed_tube_force(),
            100.0 * (r.force / an.closed_tube_force() - 1.0),
            r.couette_force,
            -an.couette_drag(),
            100.0 * (r.couette_force / -an.couette_drag() - 1.0),
            t.elapsed().as_secs_f64()
        );
    }
}
