//! Running one case: assembly, integration, summary and output files.

use crate::output::{samples_csv, write_atomic};
use crate::plot::{draw, Panel, Series};
use anyhow::{Context, Result};
use capsule::case::Case;
use capsule::simulation::RunOutput;
use capsule::summary::Summary;
use std::path::Path;

/// Result of one run.
pub struct Finished {
    /// Summary.
    pub summary: Summary,
    /// Raw output.
    pub output: RunOutput,
}

/// Runs a case; `progress` receives the fraction done.
pub fn run_case(case: &Case, progress: &mut dyn FnMut(f64)) -> Result<Finished> {
    let (output, derived, fluid) = case.simulate_with(progress, &coupling::external)?;
    let summary = Summary::new(case, &derived, &fluid, &output);
    Ok(Finished { summary, output })
}

/// Writes `<dir>/<name>.csv`, `.json` and `.png`.
pub fn write_run(dir: &Path, name: &str, case: &Case, f: &Finished) -> Result<()> {
    write_atomic(
        &dir.join(format!("{name}.csv")),
        samples_csv(&f.output.samples).as_bytes(),
    )?;
    let json = serde_json::json!({
        "summary": f.summary,
        "case": case,
        "units": "SI (m, kg, s, N, Pa, J)",
        "capsim_version": env!("CARGO_PKG_VERSION"),
    });
    write_atomic(
        &dir.join(format!("{name}.json")),
        serde_json::to_string_pretty(&json)?.as_bytes(),
    )?;
    if !case.output.png {
        return Ok(());
    }
    let t0 = case.time.settle;
    let disp: Vec<(f64, f64)> = f
        .output
        .samples
        .iter()
        .map(|s| (s.t - t0, 1e3 * s.x_shell))
        .collect();
    let mag: Vec<(f64, f64)> = f
        .output
        .samples
        .iter()
        .map(|s| (s.t - t0, 1e3 * s.x_magnet))
        .collect();
    draw(
        &dir.join(format!("{name}.png")),
        &[Panel {
            title: format!(
                "{:.0} Hz, duty {:.2}, coverage {:.0} %, {:.2} Pa s",
                case.drive.frequency,
                case.drive.duty,
                100.0 * case.fluid.coverage,
                case.fluid.viscosity
            ),
            xlabel: "time since actuation start [s]".into(),
            ylabel: "displacement [mm]".into(),
            series: vec![
                Series {
                    label: "shell".into(),
                    points: disp,
                },
                Series {
                    label: "magnet".into(),
                    points: mag,
                },
            ],
            markers: false,
        }],
    )
    .context("drawing the displacement plot")?;
    Ok(())
}

/// Human-readable lines for the terminal.
pub fn describe(s: &Summary) -> String {
    let d = &s.derived;
    let mut out = String::new();
    use std::fmt::Write as _;
    let _ = writeln!(
        out,
        "drive force   : {:.3} mN ({})",
        1e3 * d.drive_amplitude,
        d.drive_source
    );
    let _ = writeln!(
        out,
        "displacement  : {:.3} mm in the actuation time, mean speed {:.3} mm/s, max {:.3} mm/s",
        1e3 * s.displacement,
        1e3 * s.mean_speed,
        1e3 * s.max_speed
    );
    let _ = writeln!(
        out,
        "Reynolds      : {:.3} (mean speed), {:.3} (max)",
        s.reynolds_mean, s.reynolds_max
    );
    let _ = writeln!(
        out,
        "impacts       : {} front (peak {:.2} mN), {} back (peak {:.2} mN)",
        s.impacts_front,
        1e3 * s.peak_impact_front,
        s.impacts_back,
        1e3 * s.peak_impact_back
    );
    let _ = writeln!(out, "regime        : {}", s.regime);
    let _ = writeln!(
        out,
        "impulse [mN s]: drive {:.3}, friction {:.3}, fluid {:.3}, front stop {:.3}, back stop {:.3}",
        1e3 * s.impulse.magnetic,
        1e3 * s.impulse.friction,
        1e3 * s.impulse.fluid,
        1e3 * s.impulse.front_stop,
        1e3 * s.impulse.back_stop
    );
    let e = &s.energy;
    let _ = writeln!(
        out,
        "energy [uJ]   : input {:.3}; dissipated damper {:.3}, contacts {:.3}, friction {:.3}, fluid {:.3}; residual {:.1e}",
        1e6 * e.input,
        1e6 * e.damper,
        1e6 * (e.contact + e.release),
        1e6 * e.friction,
        1e6 * e.fluid,
        1e6 * e.residual
    );
    if let Some(p) = s.surface_pressure_max {
        let _ = writeln!(
            out,
            "surface press.: max {:.1} Pa (reduced-model estimate, gauge)",
            p
        );
    }
    let _ = writeln!(
        out,
        "wall contact  : peak {:.2} kPa, half-width {:.3} mm (b/h = {:.2})",
        1e-3 * s.wall_peak_pressure,
        1e3 * s.wall_contact_half_width,
        s.wall_half_space_ratio
    );
    out
}
