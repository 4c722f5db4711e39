//! `capsim validate`: runs every named validation case, the coil comparison with the
//! paper and the paper's three scenarios, and writes `validation.md` with its plots
//! under `validation/` in the output folder (`docs/` with `--in-place`). Every target a
//! case states is a typed check with a verdict ([`report`]); the report ends with the
//! table of them, and the command exits non-zero when a judged target is missed.

mod bodies_cases;
mod coupled_cases;
mod flow_cases;
mod interfacial_cases;
pub mod report;

use crate::output::write_atomic;
use crate::sweep::{parse, run_sweep, Point, SCENARIOS};
use anyhow::{bail, Result};
use bodies_cases::*;
use capsule::case::Case;
use capsule::validation::{all, markdown};
use coupled_cases::*;
use flow_cases::*;
use interfacial_cases::*;
use report::{Report, Target};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The flow cases that `capsim validate --only NAME` runs on their own.
pub const FLOW_CASES: [&str; 18] = [
    "multigrid",
    "throughput",
    "static-drop",
    "contact-angle",
    "rising-bubble",
    "rising-bubble-2",
    "sloshing",
    "dam-break",
    "embedded-bodies",
    "confined-cylinder",
    "embedded-contact-angle",
    "tube-meniscus",
    "coupled",
    "settling-sphere",
    "capsule-added-mass",
    "eccentric-rod",
    "box-balance",
    "towed-capsule",
];

/// Runs one flow case and writes `dir/NAME.md` (plots under `dir/validation/`).
pub fn run_one(dir: &Path, name: &str, quick: bool) -> Result<()> {
    if !FLOW_CASES.contains(&name) {
        bail!(
            "validate --only: unknown case '{name}'; allowed: {}",
            FLOW_CASES.join(", ")
        );
    }
    let figs = dir.join("validation");
    std::fs::create_dir_all(&figs)?;
    let mut s = Report::new(quick);
    match name {
        "multigrid" => multigrid_section(&mut s, quick)?,
        "throughput" => throughput_section(&mut s, quick)?,
        "static-drop" => static_drop_section(&mut s, quick)?,
        "contact-angle" => contact_angle_section(&mut s, quick)?,
        "rising-bubble" => bubble_section(&mut s, &figs, quick)?,
        "rising-bubble-2" => bubble2_section(&mut s, &figs, quick)?,
        "sloshing" => sloshing_section(&mut s, &figs, quick)?,
        "dam-break" => dam_break_section(&mut s, quick)?,
        "embedded-bodies" => bodies_section(&mut s, quick)?,
        "embedded-contact-angle" => embedded_contact_angle_section(&mut s, quick)?,
        "tube-meniscus" => tube_meniscus_section(&mut s, quick)?,
        "confined-cylinder" => confined_cylinder_section(&mut s, quick)?,
        "coupled" => coupled_section(&mut s, quick)?,
        "settling-sphere" => settling_section(&mut s, quick)?,
        "capsule-added-mass" => capsule_added_mass_section(&mut s, quick)?,
        "eccentric-rod" => eccentric_rod_section(&mut s, quick)?,
        "box-balance" => box_balance_section(&mut s, quick)?,
        "towed-capsule" => towed_capsule_section(&mut s, quick)?,
        other => bail!(
            "validate --only: unknown case '{other}'; allowed: {}",
            FLOW_CASES.join(", ")
        ),
    }
    s.write_verdicts();
    let path = dir.join(format!("{name}.md"));
    write_atomic(&path, s.text.as_bytes())?;
    crate::put(&s.text);
    eprintln!("wrote {}", path.display());
    finish(&s)
}

/// Ok if no judged check missed its target, else an error that lists them.
fn finish(s: &Report) -> Result<()> {
    let missed = s.missed();
    let judged = s
        .checks
        .iter()
        .filter(|c| c.verdict != report::Verdict::NotJudged)
        .count();
    if s.quick {
        eprintln!(
            "QUICK run: small grids; {} of {} targets judged",
            judged,
            s.checks.len()
        );
    }
    if missed.is_empty() {
        eprintln!("{judged} judged targets met");
        return Ok(());
    }
    let list: Vec<String> = missed
        .iter()
        .map(|c| {
            format!(
                "{}: {} = {} (target {})",
                c.case, c.quantity, c.value, c.target
            )
        })
        .collect();
    bail!(
        "{} of {judged} judged validation targets missed:\n  {}",
        missed.len(),
        list.join("\n  ")
    )
}

/// The output folder: `docs/` in place (refused for quick runs, whose small grids
/// must not replace the report), the given `--out`, or a fresh
/// `out/validation-YYYYMMDD-HHMMSS`.
pub fn output_dir(out: Option<PathBuf>, in_place: bool, quick: bool) -> Result<PathBuf> {
    match (out, in_place) {
        (Some(_), true) => bail!("validate: give either --out DIR or --in-place, not both"),
        (_, true) if quick => {
            bail!("validate: --in-place regenerates docs/validation.md and is refused with --quick")
        }
        (_, true) => {
            let docs = PathBuf::from("docs");
            if !docs.is_dir() {
                bail!("validate --in-place: no docs/ folder here; run it from the repository root");
            }
            Ok(docs)
        }
        (Some(d), false) => Ok(d),
        (None, false) => Ok(PathBuf::from("out").join(format!("validation-{}", utc_stamp()))),
    }
}

/// The current UTC time as YYYYMMDD-HHMMSS (civil date from days since 1970,
/// Howard Hinnant's algorithm).
fn utc_stamp() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86400), secs.rem_euclid(86400));
    let z = days + 719468;
    let era = z.div_euclid(146097);
    let doe = z - era * 146097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}{m:02}{d:02}-{:02}{:02}{:02}",
        rem / 3600,
        (rem / 60) % 60,
        rem % 60
    )
}

fn disp(points: &[Point], coords: &[usize]) -> f64 {
    points
        .iter()
        .find(|p| p.coords == coords)
        .and_then(|p| p.result.as_ref().ok())
        .map(|s| s.displacement)
        .unwrap_or(f64::NAN)
}

/// Runs the validation and writes the report into `dir`.
pub fn run(dir: &Path, quick: bool) -> Result<()> {
    let t0 = std::time::Instant::now();
    let cases = all(quick);
    let figs = dir.join("validation");
    let coil = crate::coil::report(&Case::default(), &figs)?;
    let mut pts = Vec::new();
    for (name, text) in SCENARIOS {
        let sf = parse(text, name)?;
        pts.push(run_sweep(&sf, Path::new("."), &figs, &[])?);
    }

    let mut s = Report::new(quick);
    for v in &cases {
        for r in &v.rows {
            s.check(
                v.name,
                format!("{} (relative error)", r.quantity),
                r.error,
                Target::AtMost(r.tolerance),
                true,
            );
        }
    }
    if quick {
        let _ = writeln!(s, "# Validation (QUICK run: small grids, not the report)\n");
    }
    let _ = writeln!(
        s,
        "# Validation\n\nRegenerate with `cargo run --release -- validate --in-place` (writes this file and `docs/validation/`; without `--in-place` it writes to a fresh `out/validation-*` folder). The table of targets and verdicts is at the end. \
         The test suite runs the same cases in their quick form (`capsule::validation::tests`, \
         `flow::cases::tests`).\n"
    );
    let _ = writeln!(
        s,
        "## Closed forms and conservation laws\n\n{}",
        markdown(&cases)
    );

    let _ = writeln!(s, "## Coil force against the paper\n");
    let _ = writeln!(
        s,
        "The paper measured 10.39 mN at y_c = 10 mm (x_c = -20 mm) and used 10.38 mN in its simulations. \
         Biot-Savart with the stated coil (910 turns, 0.716 A, 25/33 mm, 10 mm wide) and magnet \
         (243.6 mm^3, 8.42e5 A/m) gives **{:.1} mN** at that pose, {:.1} times the measurement. \
         The force falls to 10.39 mN at y_c = {} and, on the coil axis, at {} from the coil centre. \
         We keep the paper's prescribed 10.38 mN as the default and offer `drive.calibrate_to` in the coil modes. \
         ![coil force](validation/coil_force.png)\n",
        1e3 * coil.force_at_pose,
        coil.force_at_pose / crate::coil::PAPER_FORCE,
        coil.yc_for_paper_force.map(|y| format!("{:.1} mm", 1e3 * y)).unwrap_or("(not reached)".into()),
        coil.axis_distance_for_paper_force.map(|y| format!("{:.1} mm", 1e3 * y)).unwrap_or("(not reached)".into()),
    );

    // Scenario trends: reduced model against the paper's findings.
    let (s1, s2, s3) = (&pts[0], &pts[1], &pts[2]);
    let cov = |c: usize, v: usize| disp(s1, &[c, v]);
    let _ = writeln!(s, "## The paper's scenarios with the reduced fluid model\n");
    let sums: Vec<_> = pts
        .iter()
        .flatten()
        .filter_map(|p| p.result.as_ref().ok())
        .collect();
    let towed = sums
        .iter()
        .filter(|x| x.regime.starts_with("towed"))
        .count();
    let rmin = sums
        .iter()
        .map(|x| x.pull_to_friction_ratio)
        .fold(f64::INFINITY, f64::min);
    let rmax = sums
        .iter()
        .map(|x| x.pull_to_friction_ratio)
        .fold(0.0, f64::max);
    let smax = sums.iter().map(|x| x.stick_fraction).fold(0.0, f64::max);
    let _ = writeln!(
        s,
        "The paper's figures carry no tables, so these are trends, not numbers. {towed} of the {} cases run in the \
         *towed* regime: the mean pull (duty x amplitude) is {rmin:.1} to {rmax:.1} times the Coulomb limit mu N, \
         the capsule is stuck at most {:.1} % of the time, and the fluid's drag sets its speed.\n",
        sums.len(),
        100.0 * smax
    );
    let _ = writeln!(
        s,
        "| trend | paper | capsim (reduced model) |\n|---|---|---|"
    );
    let _ = writeln!(
        s,
        "| coverage 20 -> 80 % at 0.3 Pa s | displacement falls strongly | displacement x{:.2} ({:.2} -> {:.2} mm) |",
        cov(2, 2) / cov(0, 2),
        1e3 * cov(0, 2),
        1e3 * cov(2, 2)
    );
    let _ = writeln!(
        s,
        "| viscosity 0.1 -> 0.5 Pa s at 50 % | displacement falls weakly | displacement x{:.2} ({:.2} -> {:.2} mm) |",
        cov(1, 4) / cov(1, 0),
        1e3 * cov(1, 0),
        1e3 * cov(1, 4)
    );
    let f = |fi: usize, di: usize| disp(s2, &[fi, di]);
    let _ = writeln!(
        s,
        "| frequency 10 -> 50 Hz at duty 0.8 | displacement rises | displacement x{:.3} ({:.2} -> {:.2} mm) |",
        f(4, 4) / f(0, 4),
        1e3 * f(0, 4),
        1e3 * f(4, 4)
    );
    let _ = writeln!(
        s,
        "| duty 0.2 -> 0.8 at 30 Hz | displacement rises | displacement x{:.2} ({:.2} -> {:.2} mm) |",
        f(2, 4) / f(2, 0),
        1e3 * f(2, 0),
        1e3 * f(2, 4)
    );
    let mut la: Vec<(f64, f64)> = [2.5, 4.0, 5.5, 7.0, 8.5]
        .iter()
        .enumerate()
        .map(|(i, &l)| (l, disp(s3, &[i])))
        .collect();
    la.sort_by(|a, b| b.1.partial_cmp(&a.1).unwrap());
    let order: Vec<String> = la.iter().map(|(l, _)| format!("{l}")).collect();
    let _ = writeln!(
        s,
        "| L_a order, largest displacement first | 5.5, 8.5, 7, 2.5, 4 mm | {} mm |\n",
        order.join(", ")
    );
    let _ = writeln!(
        s,
        "Where the reduced model disagrees with the paper, it is because of its stated physics, not a tuning: \
         in the towed regime displacement scales with mean pull over drag, so it is proportional to duty and \
         independent of frequency, and inversely proportional to viscosity because every drag term is viscous \
         at Re < 1. Coverage acts through the back-flow (blockage) term, which is largest when the capsule \
         nearly fills the narrow bottom of the tube (low coverage). The paper's coverage trend needs either \
         a different mechanism (liquid piled up ahead, which `fluid.reduced.back_flow` < 1 moves towards) \
         or the CFD. See `docs/model.md`.\n"
    );
    let _ = writeln!(
        s,
        "Plots: ![scenario 1, Fig. 6 type](validation/scenario1/plot1_displacement.png)\n\
         ![scenario 1, Fig. 7 type](validation/scenario1/plot2_surface_pressure_max.png)\n\
         ![scenario 2, Fig. 10 type](validation/scenario2/plot1_displacement.png)\n\
         ![scenario 3, Fig. 11a type](validation/scenario3/plot1_displacement.png)\n\
         ![scenario 3, Fig. 11b type](validation/scenario3/plot2_surface_pressure.png)\n"
    );
    flow_section(&mut s, &figs, quick)?;
    coupled_section(&mut s, quick)?;
    let _ = writeln!(
        s,
        "---\nGenerated by capsim {} in {:.0} s{}.",
        env!("CARGO_PKG_VERSION"),
        t0.elapsed().as_secs_f64(),
        if quick { " (quick versions)" } else { "" }
    );
    s.write_verdicts();
    write_atomic(&dir.join("validation.md"), s.text.as_bytes())?;
    out!("wrote {}", dir.join("validation.md").display());
    finish(&s)
}
