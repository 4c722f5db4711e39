//! The CFD fluid model against closed forms: hydrostatic buoyancy, and the added-mass
//! trap (a shell lighter than the liquid it displaces, coupled with the added mass on
//! the integrator's side, stays stable; coupled explicitly it does not).

use capsule::fluid::{FluidModel, ShellMotion};
use coupling::{CfdFluid, CfdSettings, TubeProblem};

fn problem(depth: f64, mu: f64) -> TubeProblem {
    TubeProblem::baseline(depth, mu)
}

fn settings(cell: f64, clearance: f64, length: f64) -> CfdSettings {
    CfdSettings {
        cell,
        length,
        clearance,
        coupling_interval: 5e-4,
        added_mass_every: 1,
        film: clearance,
    }
}

/// Volume of the capsule: cylinder plus two semi-ellipsoidal caps.
fn capsule_volume(p: &TubeProblem) -> f64 {
    p.shape().volume()
}

#[test]
fn a_capsule_in_a_full_tube_at_rest_feels_archimedes_buoyancy() {
    // rho g V within 1 % with a gap of two cells under the capsule (the same set-up
    // with a gap of half a cell, 2 mm cells and 1 mm, gives 65 % too little: the
    // clearance rule of [fluid.cfd])
    let p = problem(0.03, 0.3);
    let f = CfdFluid::new(p, settings(1.5e-3, 3e-3, 0.045)).unwrap();
    let archimedes = p.liquid.rho * p.gravity * capsule_volume(&p);
    let fy = f.vertical_force();
    eprintln!("F_y {fy} vs {archimedes}, m_a {}", f.added_mass());
    assert!(
        (fy / archimedes - 1.0).abs() < 0.01,
        "{fy} vs {archimedes} ({:+.2} %)",
        100.0 * (fy / archimedes - 1.0)
    );
    // the added mass is positive and below the displaced liquid's mass plus the
    // wall's confinement (a prolate body in a tube: a few tenths of rho V)
    let ma = f.added_mass();
    let rho_v = p.liquid.rho * capsule_volume(&p);
    assert!(
        ma > 0.05 * rho_v && ma < 2.0 * rho_v,
        "m_a {ma} vs rho V {rho_v}"
    );
}

/// Shell of mass m pulled by `force` from rest through the CFD for `n` couplings.
/// `implicit`: (m + m_a) du/dt = F + F_0 (the capsule model's scheme); otherwise
/// m du/dt = F + F_flow, the flow's force as it is, the added-mass reaction lagging
/// one interval (the trap). Returns the velocities at the ends of the intervals.
fn pull(m: f64, force: f64, n: usize, implicit: bool) -> Vec<f64> {
    let p = problem(0.03, 0.5);
    let s = settings(2e-3, 2e-3, 0.05);
    let mut f = CfdFluid::new(p, s).unwrap();
    let dt = s.coupling_interval;
    let (mut u, mut a, mut t) = (0.0, 0.0, 0.0);
    let mut out = Vec::new();
    for _ in 0..n {
        let u_new = if implicit {
            // backward Euler on the model's force, linear in u over the interval:
            // F_0(u) = A + B u
            let (a0, b) = (f.axial_force(0.0), f.axial_force(1.0) - f.axial_force(0.0));
            let mm = m + f.added_mass();
            (mm * u + dt * (force + a0)) / (mm - dt * b)
        } else {
            // F_flow = F_0 - m_a a: the flow's force, reaction to the last acceleration
            let f_flow = f.axial_force(u) - f.added_mass() * a;
            u + dt * (force + f_flow) / m
        };
        a = (u_new - u) / dt;
        u = u_new;
        if !u.is_finite() || u.abs() > 10.0 {
            out.push(f64::INFINITY);
            break;
        }
        f.advance(&ShellMotion {
            t0: t,
            t1: t + dt,
            x: 0.0,
            u,
            a,
        })
        .unwrap();
        t += dt;
        out.push(u);
    }
    out
}

#[test]
fn a_shell_lighter_than_its_added_mass_is_stable_only_with_the_added_mass_implicit() {
    // m_a of this capsule in the full closed tube is ~1 g; the displaced liquid 2.2 g.
    let (m, force, n) = (0.3e-3, 5e-3, 24);
    let good = pull(m, force, n, true);
    assert_eq!(good.len(), n, "{good:?}");
    // bounded, moving forward, and settling: the last steps change little
    assert!(good.iter().all(|u| u.is_finite() && *u > 0.0), "{good:?}");
    let (a, b, c) = (good[n - 3], good[n - 2], good[n - 1]);
    assert!((c - b).abs() < (b - a).abs() + 1e-12, "{good:?}");
    // the terminal speed is of the order of F over the drag
    assert!(c < 1.0, "{c}");
    // explicit: the lagged reaction overshoots by m_a / m > 1 each interval and grows
    let trap = pull(m, force, n, false);
    eprintln!("implicit {good:?}\nexplicit {trap:?}");
    let grew = trap
        .iter()
        .any(|u| !u.is_finite() || u.abs() > 10.0 * c.abs());
    assert!(grew, "the explicit coupling did not blow up: {trap:?}");
}

/// The baseline on the CFD, coarse (2 mm cells, 2 mm clearance, 50 mm of tube), no
/// pictures, with `settle` and `actuation` [s] and `extra` keys.
fn coarse_cfd_case(
    settle: f64,
    actuation: f64,
    extra: &[(&str, toml::Value)],
) -> capsule::case::Case {
    let mut v: Vec<(String, toml::Value)> = vec![
        ("fluid.model".into(), toml::Value::String("cfd".into())),
        ("fluid.cfd.cell".into(), toml::Value::Float(2e-3)),
        ("fluid.cfd.clearance".into(), toml::Value::Float(2e-3)),
        ("fluid.cfd.length".into(), toml::Value::Float(0.05)),
        ("fluid.cfd.pictures".into(), toml::Value::Array(vec![])),
        ("time.settle".into(), toml::Value::Float(settle)),
        ("time.actuation".into(), toml::Value::Float(actuation)),
    ];
    v.extend(extra.iter().map(|(k, x)| (k.to_string(), x.clone())));
    capsule::case::Case::default().with_values(&v).unwrap()
}

#[test]
fn the_impulse_and_energy_budgets_of_a_coupled_run_close() {
    // the baseline on a coarse grid for 10 ms of settling and 20 ms of actuation: the
    // added mass is refreshed every coupling, which the budgets must book
    let case = coarse_cfd_case(
        0.01,
        0.02,
        &[("fluid.cfd.added_mass_every", toml::Value::Integer(1))],
    );
    let (out, _, name) = case
        .simulate_with(&mut |_| {}, &coupling::external)
        .unwrap();
    assert_eq!(name, "cfd");
    let j = out.impulse;
    let sum = j.magnetic + j.friction + j.fluid;
    assert!(
        (j.momentum_change - sum).abs() < 1e-6 * j.magnetic.abs(),
        "impulse: momentum change {} vs {sum}",
        j.momentum_change
    );
    assert!(j.fluid < 0.0, "the fluid resists: {}", j.fluid);
    let e = out.energy;
    assert!(
        e.residual.abs() < 1e-6 * e.input,
        "energy residual {} of {}",
        e.residual,
        e.input
    );
    assert!(e.fluid > 0.0, "the fluid dissipates: {}", e.fluid);
    // the surface pressure comes from the flow at every sample of the actuation
    assert!(out
        .samples
        .iter()
        .filter(|s| s.t > case.time.settle)
        .all(|s| s.p_surface_max.is_finite() && s.p_surface_mean.is_finite()));
}

#[test]
fn a_stopped_coupled_run_resumes_to_the_same_bits() {
    use capsule::simulation::{Checkpoint, RunControl};
    let case = coarse_cfd_case(0.005, 0.02, &[]);
    let run = |every: Option<f64>, stop: Option<f64>, resume: Option<Checkpoint>| {
        let mut saved: Vec<Vec<u8>> = Vec::new();
        let mut keep = |c: &Checkpoint| {
            saved.push(bincode::serialize(c).map_err(|e| e.to_string())?);
            Ok(())
        };
        let mut ctl = RunControl {
            checkpoint_every: every,
            on_checkpoint: &mut keep,
            resume,
            stop_after: stop,
        };
        let r = case.simulate_controlled(&mut |_| {}, &coupling::external, &mut ctl);
        (r, saved)
    };
    let (whole, _) = run(None, None, None);
    let whole = whole.unwrap().0;
    // stopped (as if killed) right after the checkpoint at 15 ms
    let (stopped, saved) = run(Some(0.005), Some(0.015), None);
    let e = stopped.err().unwrap().to_string();
    assert!(e.contains("stopped after the checkpoint"), "{e}");
    assert_eq!(saved.len(), 3, "checkpoints at 5, 10, 15 ms");
    let last: Checkpoint = bincode::deserialize(saved.last().unwrap()).unwrap();
    assert!((last.time() - 0.015).abs() < 1e-9, "{}", last.time());
    let (resumed, _) = run(Some(0.005), None, Some(last));
    let resumed = resumed.unwrap().0;
    let bits = |o: &capsule::simulation::RunOutput| bincode::serialize(o).unwrap();
    assert_eq!(whole.samples.len(), resumed.samples.len());
    assert!(bits(&whole) == bits(&resumed), "the resumed run differs");
}

/// Capsule, tube and liquid accelerating together: in the capsule's frame the liquid
/// rests under -A, and both the surface integral and the box's momentum balance must
/// give the pressure gradient's push on the displaced liquid, rho V A (half capsule).
#[test]
fn a_rigidly_accelerated_capsule_feels_rho_v_a_on_its_surface_and_in_the_box() {
    let p = problem(0.05, 0.3);
    let want = p.liquid.rho * 0.5 * capsule_volume(&p) * 2.0;
    // (the pressure settles over the first few steps)
    let r = coupling::box_balance::rigid_acceleration(2e-3, 2.0, 12).unwrap();
    for &(t, fs, fb) in &r.series[6..] {
        assert!(
            (fs / want - 1.0).abs() < 0.01,
            "t {t}: surface {fs:e} vs {want:e}"
        );
        assert!(
            (fb / want - 1.0).abs() < 0.01,
            "t {t}: box {fb:e} vs {want:e}"
        );
    }
}

/// Issue 13: the capsule towed through the half-filled tube with the pool's open ends
/// (liquid entering and leaving at -U): the liquid volume in the domain changes, by
/// exactly what crossed the ends (the VOF's boundary-inflow count), to round-off and the
/// projection's tolerance.
#[test]
fn the_towed_capsules_liquid_volume_balances_with_the_pool_ends() {
    let p = problem(5.5e-3, 0.3);
    let s = settings(2e-3, 2e-3, 0.06);
    let mut f = CfdFluid::new(p, s).unwrap();
    let vof = |f: &CfdFluid| f.solver().two_phase.as_ref().unwrap().vof.clone();
    let v0 = vof(&f).volume();
    let dt = s.coupling_interval;
    let u = 0.02;
    for k in 0..40 {
        f.advance(&ShellMotion {
            t0: k as f64 * dt,
            t1: (k + 1) as f64 * dt,
            x: u * (k + 1) as f64 * dt,
            u,
            a: if k == 0 { u / dt } else { 0.0 },
        })
        .unwrap();
    }
    let v = vof(&f);
    let change = v.volume() - v0;
    assert!(
        v.boundary_inflow.abs() > 1e-12 * v0,
        "nothing crossed the ends: {}",
        v.boundary_inflow
    );
    assert!(
        (change - v.boundary_inflow).abs() <= 1e-9 * v0,
        "volume change {change:e} against inflow {:e} (V0 {v0:e})",
        v.boundary_inflow
    );
}

/// `towed-capsule`'s quick form (issue 13): after a rest, the baseline capsule towed at
/// 3.5 mm/s through the half-filled water/air tube keeps its liquid volume to 1e-10 of
/// what the ends exchanged, and the ends did exchange liquid.
#[test]
fn the_towed_capsule_keeps_its_liquid_volume_to_1e_10() {
    let p = problem(5.5e-3, 0.3);
    let mut s = settings(2e-3, 1e-3, 0.08);
    s.coupling_interval = 5e-4;
    s.added_mass_every = 10;
    let r = coupling::towed::towed_capsule(p, s, 3.5e-3, 0.02, 0.01, |_, _| {}).unwrap();
    assert!(
        r.exchanged > 1e-6,
        "nothing crossed the ends: {:e}",
        r.exchanged
    );
    assert!(
        r.volume_error <= 1e-10,
        "volume error {:e} of V0",
        r.volume_error
    );
    assert!(r.towing.overall() > 0.0 && r.at_rest.overall() >= 0.0);
}

/// Session 24's finding: on 1.5 mm cells the flow's stable step (the capillary limit,
/// 1.979 ms) is just under the 2 ms coupling interval, and sub-steps of "the stable step,
/// then what is left" alternated 1.979 ms with 0.021 ms. A tiny step's pressure carries
/// the stiff implicit viscous relaxation of faces just off the capsule's caps (a rate of
/// ~1 / (20 us)), the next full step's predictor applied it over 100 times as long, and
/// the pressure by the caps grew threefold per interval (7.6 kPa after 10 ms). Sub-steps
/// of equal length keep a capsule at rest quiet: its largest surface pressure stays
/// the hydrostatic one (94 Pa; 80 % coverage, the baseline's liquid).
#[test]
fn a_capsule_at_rest_stays_quiet_when_the_coupling_interval_just_exceeds_the_flow_step() {
    let p = problem(0.8 * 11e-3, 0.3);
    let mut s = settings(1.5e-3, 2e-3, 0.16);
    s.coupling_interval = 2e-3;
    s.added_mass_every = 10;
    let mut f = CfdFluid::new(p, s).unwrap();
    assert!(f.stable_dt() < s.coupling_interval && f.stable_dt() > 0.9 * s.coupling_interval);
    let at_rest = f.surface_pressure(0.0, 0.0).unwrap().max;
    let mut most = at_rest;
    for n in 0..10 {
        let (t0, t1) = (n as f64 * 2e-3, (n + 1) as f64 * 2e-3);
        f.advance(&ShellMotion {
            t0,
            t1,
            x: 0.0,
            u: 0.0,
            a: 0.0,
        })
        .unwrap();
        most = most.max(f.surface_pressure(0.0, 0.0).unwrap().max);
    }
    eprintln!("largest surface pressure {most:.1} Pa, {at_rest:.1} Pa at rest");
    assert!(
        most < 1.2 * at_rest,
        "{most} Pa against {at_rest} Pa at rest"
    );
}
