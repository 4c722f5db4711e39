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
    /// What a CFD run collected for pictures (None for other fluid models).
    pub cfd: Option<coupling::Collected>,
}

/// Runs a case without CFD pictures (sweeps); `progress` receives the fraction done.
pub fn run_case(case: &Case, progress: &mut dyn FnMut(f64)) -> Result<Finished> {
    let (output, derived, fluid) = case.simulate_with(progress, &coupling::external)?;
    let summary = Summary::new(case, &derived, &fluid, &output);
    Ok(Finished {
        summary,
        output,
        cfd: None,
    })
}

/// A checkpoint on disk: the run's name and case with the loop's state.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct CheckpointFile {
    /// Format version.
    pub version: u32,
    /// The run's name.
    pub name: String,
    /// The whole case, as TOML.
    pub case: String,
    /// The state.
    pub checkpoint: capsule::simulation::Checkpoint,
}

/// The version [`CheckpointFile`]s are written with. Bumped whenever a saved state's
/// layout changes (bincode is not self-describing: an older layout would not read back);
/// 3: the flow state carries the implicit viscous solve's warm starts; 4: and the
/// wetting band's ghost liquid beyond the domain's sides.
pub const CHECKPOINT_VERSION: u32 = 4;

impl CheckpointFile {
    /// Reads a checkpoint file.
    pub fn read(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path)
            .with_context(|| format!("reading checkpoint {}", path.display()))?;
        // the version first (the file's first 4 bytes, little-endian): an older layout
        // would not deserialise, and its error would not say why
        if let Some(v) = bytes
            .get(..4)
            .map(|b| u32::from_le_bytes(b.try_into().unwrap()))
        {
            if v != CHECKPOINT_VERSION && v < 1000 {
                anyhow::bail!(
                    "{}: checkpoint version {v} (this capsim reads {CHECKPOINT_VERSION})",
                    path.display()
                );
            }
        }
        let f: Self = bincode::deserialize(&bytes)
            .with_context(|| format!("{} is not a capsim checkpoint", path.display()))?;
        if f.version != CHECKPOINT_VERSION {
            anyhow::bail!(
                "{}: checkpoint version {} (this capsim reads {CHECKPOINT_VERSION})",
                path.display(),
                f.version
            );
        }
        Ok(f)
    }
}

/// Checkpoints of one run: where, how often, and where to resume from.
pub struct Checkpointing {
    /// The checkpoint file (overwritten atomically at each checkpoint).
    pub file: std::path::PathBuf,
    /// The run's name, stored in the file.
    pub name: String,
    /// Simulated time between checkpoints (None: none).
    pub every: Option<f64>,
    /// Continue from this.
    pub resume: Option<capsule::simulation::Checkpoint>,
    /// Stop after the first checkpoint at or after this time (as a killed run).
    pub stop_after: Option<f64>,
}

/// Runs a case; a CFD case takes its pictures and writes its 3-D fields into
/// `field_dir` (as `fluid.cfd` asks), and checkpoints as `ckpt` says.
pub fn run_case_with_pictures(
    case: &Case,
    progress: &mut dyn FnMut(f64),
    field_dir: &Path,
    ckpt: Checkpointing,
) -> Result<Finished> {
    let sink = coupling::Sink::default();
    let external =
        |c: &Case| coupling::external_with(c, Some((sink.clone(), Some(field_dir.to_path_buf()))));
    let text = case.to_toml();
    let mut write = |c: &capsule::simulation::Checkpoint| -> std::result::Result<(), String> {
        let f = CheckpointFile {
            version: CHECKPOINT_VERSION,
            name: ckpt.name.clone(),
            case: text.clone(),
            checkpoint: c.clone(),
        };
        let bytes = bincode::serialize(&f).map_err(|e| e.to_string())?;
        write_atomic(&ckpt.file, &bytes).map_err(|e| format!("{e:#}"))
    };
    let mut ctl = capsule::simulation::RunControl {
        checkpoint_every: ckpt.every,
        on_checkpoint: &mut write,
        resume: ckpt.resume,
        stop_after: ckpt.stop_after,
    };
    let (output, derived, fluid) = case.simulate_controlled(progress, &external, &mut ctl)?;
    // the run is complete: its outputs replace the checkpoint
    std::fs::remove_file(&ckpt.file).ok();
    let summary = Summary::new(case, &derived, &fluid, &output);
    let cfd = (case.fluid.model == capsule::case::FluidKind::Cfd)
        .then(|| std::mem::take(&mut *sink.lock().unwrap_or_else(|e| e.into_inner())));
    Ok(Finished {
        summary,
        output,
        cfd,
    })
}

/// Writes the pictures of a CFD run (`<name>_cfd_<ms>ms.png`) and the `.pvd`
/// collections of its fields; returns the files written.
pub fn write_cfd_pictures(
    dir: &Path,
    name: &str,
    case: &Case,
    c: &coupling::Collected,
    field_dir: &Path,
) -> Result<Vec<String>> {
    let mut written = Vec::new();
    let t0 = case.time.settle;
    for p in &c.planes {
        let ms = (1e3 * (p.t - t0)).round();
        let file = format!("{name}_cfd_{ms:03}ms.png");
        let title = format!(
            "t = {:.3} s after actuation start; shell {:.2} mm/s; {:.0} Hz, coverage {:.0} %, {} Pa s; mid-plane, {} mm cells",
            p.t - t0,
            1e3 * p.shell_velocity,
            case.drive.frequency,
            100.0 * case.fluid.coverage,
            case.fluid.viscosity,
            1e3 * p.h
        );
        crate::plot_fields::draw_mid_plane(&dir.join(&file), p, &title)
            .with_context(|| format!("drawing {file}"))?;
        written.push(file);
    }
    if !c.fields.is_empty() {
        flow::vtk::write_pvd(&field_dir.join("cfd.pvd"), &c.fields)?;
        flow::vtk::write_pvd(&field_dir.join("capsule.pvd"), &c.surfaces)?;
        written.push(format!("{}/cfd.pvd", field_dir.display()));
        written.push(format!("{}/capsule.pvd", field_dir.display()));
    }
    Ok(written)
}

/// Writes `<dir>/<name>.csv`, `.json` and `.png`.
/// Writes what the case's `[output]` asks for (the JSON summary always); returns the
/// files written.
pub fn write_run(dir: &Path, name: &str, case: &Case, f: &Finished) -> Result<Vec<String>> {
    let mut written = Vec::new();
    let mut file = |n: String| -> std::path::PathBuf {
        written.push(n.clone());
        dir.join(n)
    };
    if case.output.csv {
        write_atomic(
            &file(format!("{name}.csv")),
            samples_csv(&f.output.samples).as_bytes(),
        )?;
    }
    let json = serde_json::json!({
        "summary": f.summary,
        "case": case,
        "units": "SI (m, kg, s, N, Pa, J)",
        "capsim_version": env!("CARGO_PKG_VERSION"),
    });
    write_atomic(
        &file(format!("{name}.json")),
        serde_json::to_string_pretty(&json)?.as_bytes(),
    )?;
    if !case.output.png {
        return Ok(written);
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
        &file(format!("{name}.png")),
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
    // the capsule's surface pressure against time (paper Fig. 7), where the fluid
    // model gives one from a flow (the reduced model's is an estimate)
    if f.summary.fluid_model == "cfd" {
        let pick = |g: &dyn Fn(&capsule::simulation::Sample) -> f64| -> Vec<(f64, f64)> {
            f.output
                .samples
                .iter()
                .filter(|s| s.t >= t0 && g(s).is_finite())
                .map(|s| (s.t - t0, 1e-3 * g(s)))
                .collect()
        };
        draw(
            &file(format!("{name}_pressure.png")),
            &[Panel {
                title: "capsule surface pressure (gauge), from the flow".into(),
                xlabel: "time since actuation start [s]".into(),
                ylabel: "pressure [kPa]".into(),
                series: vec![
                    Series {
                        label: "max".into(),
                        points: pick(&|s| s.p_surface_max),
                    },
                    Series {
                        label: "area-weighted mean".into(),
                        points: pick(&|s| s.p_surface_mean),
                    },
                ],
                markers: false,
            }],
        )
        .context("drawing the surface-pressure plot")?;
    }
    Ok(written)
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
            "surface press.: max {:.1} Pa ({}, gauge)",
            p,
            if s.fluid_model == "cfd" {
                "from the flow"
            } else {
                "reduced-model estimate"
            }
        );
    }
    for w in &s.warnings {
        let _ = writeln!(out, "warning       : {w}");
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
