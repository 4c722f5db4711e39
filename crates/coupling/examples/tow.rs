//! The capsule towed at a constant speed through the half-filled tube (issue 13's
//! towed capsule, [`coupling::towed`]):
//! `cargo run --release -p coupling --example tow [CELL] [T_END] [DEPTH] [U] [LENGTH] [CLEARANCE]`.
//! Prints the force, the added mass, the largest speed and the liquid volume's
//! conservation error every other coupling, then the fastest air, interface and liquid
//! cells over the rest and over the tow. With env SETTLE=S the capsule first rests S
//! seconds (the menisci form) and the tow of T_END seconds follows.
use capsule::fluid::FluidModel;
use coupling::towed::{towed_capsule, PhaseSpeeds};
use coupling::{CfdSettings, TubeProblem};

fn main() {
    let arg = |i: usize, d: f64| {
        std::env::args()
            .nth(i)
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let (cell, t_end, depth, u) = (arg(1, 2e-3), arg(2, 0.02), arg(3, 5.5e-3), arg(4, 3.5e-3));
    let p = TubeProblem::baseline(depth, 0.3);
    let s = CfdSettings {
        cell,
        length: arg(5, 0.08),
        clearance: arg(6, 1e-3),
        coupling_interval: 5e-4,
        added_mass_every: 10,
        film: arg(6, 1e-3),
    };
    let settle: f64 = std::env::var("SETTLE")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.0);
    let clock = std::time::Instant::now();
    let mut n = 0usize;
    let r = towed_capsule(p, s, u, settle, t_end, |t, f| {
        n += 1;
        if n.is_multiple_of(2) {
            let uu = if t > settle { u } else { 0.0 };
            let pr = f.surface_pressure(uu, 0.0).unwrap_or_default();
            println!(
                "t {t:.4} F0 {:.4e} N (visc {:.3e}) m_a {:.4e} F_y {:.4e} p_max {:.1} p_mean {:.1} Pa max|u| {:.3e} steps {} {:.2} s",
                f.axial_force(uu),
                f.breakdown(uu).shear,
                f.added_mass(),
                f.vertical_force(),
                pr.max,
                pr.mean,
                f.solver().max_face_speed(),
                f.stats().steps,
                clock.elapsed().as_secs_f64()
            );
        }
    })
    .expect("the tow runs");
    println!(
        "{} cells, {} steps, {:.1} s; volume error {:.2e} of V0 (the ends exchanged {:.2e})",
        r.cells,
        r.steps,
        clock.elapsed().as_secs_f64(),
        r.volume_error,
        r.exchanged
    );
    println!(
        "largest face speed over the tow: {:.3e} m/s ({:.2} x the tow speed)",
        r.towing_face,
        r.towing_face / u
    );
    show("rest", &r.at_rest, u);
    show("tow", &r.towing, u);
}

fn show(when: &str, p: &PhaseSpeeds, u: f64) {
    for (name, f) in [
        ("air", p.air),
        ("interface", p.interface),
        ("liquid", p.liquid),
    ] {
        println!(
            "{when}: fastest {name}: {:.3e} m/s ({:.2} x U) at t {:.4}, cell {:?}, c {:.3}, open {:.3}",
            f.speed,
            f.speed / u,
            f.t,
            f.cell,
            f.c,
            f.open
        );
    }
}
