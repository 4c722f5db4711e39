//! Sweeps: a base case, axes over case keys (their Cartesian product), run in
//! parallel, one table and the paper's plot types. A failing case is reported in the
//! table and the others still finish.
//!
//! Sweep file format (see `crates/capsim/scenarios/*.toml`, which are the built-in
//! scenarios):
//!
//! ```toml
//! name = "my-sweep"
//! base_file = "case.toml"      # optional, relative to the sweep file
//! [base]                       # optional case keys over base_file / the default
//! fluid = { coverage = 0.5 }
//! [[axis]]
//! key = "drive.frequency"      # one key ...
//! values = [10.0, 20.0]
//! [[axis]]
//! keys = ["fluid.viscosity", "fluid.density"]   # ... or linked keys
//! values = [[0.1, 1010.0], [0.2, 1040.0]]
//! [[plot]]
//! kind = "final"               # or "curves" (quantity against time)
//! quantity = "displacement"    # final: displacement, mean_speed, surface_pressure_max,
//!                              #   stick_fraction, peak_impact; curves: displacement,
//!                              #   surface_pressure
//! x = "drive.frequency"        # final: the axis on the x axis
//! lines = "fluid.viscosity"    # one curve per value of this axis
//! panels = "fluid.coverage"    # optional: one panel per value of this axis
//! ```

use crate::output::write_atomic;
use crate::plot::{Panel, Series};
use crate::runner::run_case;
use anyhow::{bail, Context, Result};
use capsule::case::{merge, Case};
use capsule::summary::Summary;
use rayon::prelude::*;
use serde::Deserialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

mod plots;
#[cfg(test)]
mod tests;

use plots::{check_plots, make_plot};

/// Built-in scenarios (name, definition).
pub const SCENARIOS: [(&str, &str); 3] = [
    ("scenario1", include_str!("../../scenarios/scenario1.toml")),
    ("scenario2", include_str!("../../scenarios/scenario2.toml")),
    ("scenario3", include_str!("../../scenarios/scenario3.toml")),
];

/// A sweep definition.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Name (output subdirectory).
    pub name: String,
    /// Title for plots.
    #[serde(default)]
    pub title: Option<String>,
    /// Case file the base starts from.
    #[serde(default)]
    pub base_file: Option<PathBuf>,
    /// Case keys over the base file.
    #[serde(default)]
    pub base: Option<toml::Table>,
    /// Axes.
    pub axis: Vec<AxisSpec>,
    /// Plots.
    #[serde(default)]
    pub plot: Vec<PlotSpec>,
}

/// One axis.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// Single key.
    #[serde(default)]
    pub key: Option<String>,
    /// Linked keys.
    #[serde(default)]
    pub keys: Option<Vec<String>>,
    /// Values (arrays of values for linked keys).
    pub values: Vec<toml::Value>,
}

/// Plot kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlotKind {
    /// A quantity against time.
    Curves,
    /// A quantity after the actuation against an axis.
    Final,
}

/// One plot.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlotSpec {
    /// Kind.
    pub kind: PlotKind,
    /// Quantity.
    pub quantity: String,
    /// Axis on x (final plots).
    #[serde(default)]
    pub x: Option<String>,
    /// Axis giving one curve per value.
    #[serde(default)]
    pub lines: Option<String>,
    /// Axis giving one panel per value.
    #[serde(default)]
    pub panels: Option<String>,
}

/// A resolved axis.
struct Axis {
    keys: Vec<String>,
    values: Vec<Vec<toml::Value>>,
}

/// One case of the sweep and its result.
pub struct Point {
    /// Index into each axis.
    pub coords: Vec<usize>,
    /// The summary, or the error.
    pub result: std::result::Result<Summary, String>,
    /// Downsampled (t since actuation, displacement, surface pressure).
    series: Vec<(f64, f64, f64)>,
}

fn axes(sf: &SweepFile) -> Result<Vec<Axis>> {
    let mut out = Vec::new();
    for (i, a) in sf.axis.iter().enumerate() {
        let keys = match (&a.key, &a.keys) {
            (Some(k), None) => vec![k.clone()],
            (None, Some(ks)) if !ks.is_empty() => ks.clone(),
            _ => bail!("sweep axis {}: give exactly one of `key` or `keys`", i + 1),
        };
        if a.values.is_empty() {
            bail!("sweep axis {} ({}): `values` is empty", i + 1, keys[0]);
        }
        let mut values = Vec::new();
        for v in &a.values {
            if keys.len() == 1 {
                values.push(vec![v.clone()]);
            } else {
                match v.as_array() {
                    Some(arr) if arr.len() == keys.len() => values.push(arr.clone()),
                    _ => bail!(
                        "sweep axis {} ({}): each value must be an array of {} values, got {v}",
                        i + 1,
                        keys.join(", "),
                        keys.len()
                    ),
                }
            }
        }
        for k in &keys {
            if out.iter().any(|a: &Axis| a.keys.contains(k))
                || keys.iter().filter(|x| *x == k).count() > 1
            {
                bail!(
                    "sweep axis {} sets `{k}`, which another axis (or this one) sets too: one would silently override the other",
                    i + 1
                );
            }
        }
        out.push(Axis { keys, values });
    }
    Ok(out)
}

/// Refuses, before any case runs, an axis value that no case could take: a wrong type
/// or an unknown key (a value out of range, or inconsistent with the rest of a case,
/// fails only the cases that hold it: it may be fine with other axes' values).
fn check_axis_types(axes: &[Axis], base: &Case) -> Result<()> {
    for (i, a) in axes.iter().enumerate() {
        for vals in &a.values {
            for (k, v) in a.keys.iter().zip(vals) {
                if let Err(e @ capsule::case::CaseError::Parse(_)) = base.with_value(k, v.clone()) {
                    bail!("sweep axis {} ({k} = {v}): {e}", i + 1);
                }
            }
        }
    }
    Ok(())
}

/// The base case of a sweep.
fn base_case(sf: &SweepFile, dir: &Path) -> Result<Case> {
    let mut table = toml::Table::new();
    if let Some(f) = &sf.base_file {
        let p = dir.join(f);
        let text = std::fs::read_to_string(&p)
            .with_context(|| format!("reading base_file {}", p.display()))?;
        table = text
            .parse()
            .with_context(|| format!("parsing {}", p.display()))?;
    }
    if let Some(b) = &sf.base {
        merge(&mut table, b.clone());
    }
    Case::from_table(table).context("in the sweep's base case")
}

/// Human label of an axis value.
fn label(key: &str, v: &toml::Value) -> String {
    let x = v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    match (key, x) {
        ("fluid.coverage", Some(x)) => format!("coverage {:.0} %", 100.0 * x),
        ("fluid.viscosity", Some(x)) => format!("{x} Pa s"),
        ("drive.frequency", Some(x)) => format!("{x} Hz"),
        ("drive.duty", Some(x)) => format!("duty {x}"),
        ("capsule.end_semi_axis", Some(x)) => format!("L_a = {:.1} mm", 1e3 * x),
        (_, _) => format!("{key} = {v}"),
    }
}

/// Numeric value for plotting on x, in display units.
fn axis_number(key: &str, v: &toml::Value) -> f64 {
    let x = v
        .as_float()
        .or_else(|| v.as_integer().map(|i| i as f64))
        .unwrap_or(f64::NAN);
    match key {
        "fluid.coverage" => 100.0 * x,
        k if k.starts_with("capsule.") || k.ends_with("gap") => 1e3 * x,
        _ => x,
    }
}

fn axis_unit(key: &str) -> &'static str {
    match key {
        "fluid.coverage" => "coverage [%]",
        "fluid.viscosity" => "viscosity [Pa s]",
        "drive.frequency" => "frequency [Hz]",
        "drive.duty" => "duty cycle",
        "capsule.end_semi_axis" => "L_a [mm]",
        _ => "",
    }
}

/// Most cases a sweep may have on the reduced model (~0.1 s each).
pub const MAX_CASES: usize = 10_000;
/// Most cases a sweep may have on the CFD (minutes each).
pub const MAX_CFD_CASES: usize = 200;

/// Runs a sweep definition, its base case changed by `sets` (`--set`: a key may not
/// also be an axis of the sweep); returns the points.
///
/// Refused before anything runs when the product has more than [`MAX_CASES`] cases
/// ([`MAX_CFD_CASES`] on the CFD).
pub fn run_sweep(
    sf: &SweepFile,
    dir: &Path,
    out: &Path,
    sets: &[(String, toml::Value)],
) -> Result<Vec<Point>> {
    crate::output::check_name(&sf.name, "the sweep's name")?;
    let mut base = base_case(sf, dir)?;
    let axes = axes(sf)?;
    check_plots(sf, &axes)?;
    for (k, _) in sets {
        if axes.iter().any(|a| a.keys.contains(k)) {
            bail!(
                "--set {k}: the sweep `{}` varies this key on an axis; drop one of the two",
                sf.name
            );
        }
    }
    if !sets.is_empty() {
        base = base.with_values(sets).context("in the --set values")?;
    }
    check_axis_types(&axes, &base)?;
    // the size first: a product of long axes would exhaust the memory before running
    let sizes: Vec<String> = axes.iter().map(|a| a.values.len().to_string()).collect();
    let total = axes
        .iter()
        .try_fold(1usize, |n, a| n.checked_mul(a.values.len()));
    let cfd = base.fluid.model == capsule::case::FluidKind::Cfd;
    let limit = if cfd { MAX_CFD_CASES } else { MAX_CASES };
    if total.is_none_or(|n| n > limit) {
        bail!(
            "sweep `{}`: {} = {} cases; at most {limit}{} (split the sweep or use fewer values)",
            sf.name,
            sizes.join(" x "),
            total.map_or("more than 1.8e19".to_string(), |n| format!("{n}")),
            if cfd {
                " with fluid.model = \"cfd\" (minutes per case)"
            } else {
                ""
            }
        );
    }
    // Cartesian product, last axis fastest.
    let mut coords = vec![vec![]];
    for a in &axes {
        coords = coords
            .into_iter()
            .flat_map(|c| (0..a.values.len()).map(move |i| [c.clone(), vec![i]].concat()))
            .collect();
    }
    let pb = crate::progress_bar(coords.len() as u64, &sf.name);
    let points: Vec<Point> = coords
        .into_par_iter()
        .map(|c| {
            let built = (|| -> std::result::Result<Case, String> {
                let mut case = base.clone();
                for (a, &i) in axes.iter().zip(&c) {
                    for (k, v) in a.keys.iter().zip(&a.values[i]) {
                        case = case.with_value(k, v.clone()).map_err(|e| e.to_string())?;
                    }
                }
                Ok(case)
            })();
            let p = match built {
                Err(e) => Point {
                    coords: c,
                    result: Err(e),
                    series: vec![],
                },
                Ok(case) => {
                    let started = std::time::Instant::now();
                    let r = std::panic::catch_unwind(|| run_case(&case, &mut |_| {}));
                    // the case's own elapsed time (with --jobs N, N cases share the cores)
                    let wall = started.elapsed().as_secs_f64();
                    match r {
                        Ok(Ok(f)) => {
                            // each finished case at once: a killed (CFD) sweep keeps them
                            let label: Vec<String> = c.iter().map(|i| i.to_string()).collect();
                            let json = serde_json::json!({
                                "summary": f.summary,
                                "case": case,
                                "units": "SI (m, kg, s, N, Pa, J)",
                                "wall_seconds": wall,
                            });
                            let file = out
                                .join(&sf.name)
                                .join("cases")
                                .join(format!("case_{}.json", label.join("_")));
                            if let Ok(text) = serde_json::to_string_pretty(&json) {
                                if let Err(e) = crate::output::write_atomic(&file, text.as_bytes())
                                {
                                    eprintln!("warning: {e:#}");
                                }
                            }
                            let t0 = case.time.settle;
                            let step = (f.output.samples.len() / 1500).max(1);
                            let series = f
                                .output
                                .samples
                                .iter()
                                .step_by(step)
                                .map(|s| (s.t - t0, s.x_shell, s.p_surface_max))
                                .collect();
                            Point {
                                coords: c,
                                result: Ok(f.summary),
                                series,
                            }
                        }
                        Ok(Err(e)) => Point {
                            coords: c,
                            result: Err(format!("{e:#}")),
                            series: vec![],
                        },
                        Err(_) => Point {
                            coords: c,
                            result: Err("internal error (panic) in this case".into()),
                            series: vec![],
                        },
                    }
                }
            };
            pb.inc(1);
            p
        })
        .collect();
    pb.finish_and_clear();
    write_outputs(sf, &axes, &points, &out.join(&sf.name))?;
    Ok(points)
}

fn write_outputs(sf: &SweepFile, axes: &[Axis], points: &[Point], dir: &Path) -> Result<()> {
    let mut csv = String::new();
    for a in axes {
        for k in &a.keys {
            let _ = write!(csv, "{k},");
        }
    }
    csv.push_str("status,displacement[m],mean_speed[m/s],max_speed[m/s],stick_fraction,pull_to_friction,peak_impact_front[N],peak_impact_back[N],reynolds_mean,surface_pressure_max[Pa],wall_peak_pressure[Pa],added_mass[kg],linear_drag[N s/m],regime,error\n");
    let mut failed = 0;
    for p in points {
        for (a, &i) in axes.iter().zip(&p.coords) {
            for v in &a.values[i] {
                let _ = write!(csv, "{v},");
            }
        }
        match &p.result {
            Ok(s) => {
                let _ = writeln!(
                    csv,
                    "ok,{:.6e},{:.6e},{:.6e},{:.4},{},{:.4e},{:.4e},{:.4e},{},{:.4e},{:.4e},{:.4e},\"{}\",",
                    s.displacement,
                    s.mean_speed,
                    s.max_speed,
                    s.stick_fraction,
                    // empty where there is no Coulomb limit (zero gravity or friction)
                    if s.pull_to_friction_ratio.is_finite() {
                        format!("{:.3}", s.pull_to_friction_ratio)
                    } else {
                        String::new()
                    },
                    s.peak_impact_front,
                    s.peak_impact_back,
                    s.reynolds_mean,
                    crate::output::defined_cell(s.surface_pressure_max.unwrap_or(f64::NAN), 4),
                    s.wall_peak_pressure,
                    s.derived.added_mass,
                    s.derived.linear_drag,
                    s.regime.split(':').next().unwrap_or("")
                );
            }
            Err(e) => {
                failed += 1;
                let _ = writeln!(csv, "failed,,,,,,,,,,,,,,\"{}\"", e.replace('"', "'"));
            }
        }
    }
    write_atomic(&dir.join("table.csv"), csv.as_bytes())?;
    for (n, plot) in sf.plot.iter().enumerate() {
        let panels = make_plot(sf, axes, points, plot)?;
        // panels of one plot are small multiples: one y scale
        crate::plot::draw_figure(
            &dir.join(format!("plot{}_{}.png", n + 1, plot.quantity)),
            &panels,
            true,
        )?;
    }
    out!(
        "{}: {} cases, {} failed; wrote {}/table.csv and {} plot(s)",
        sf.name,
        points.len(),
        failed,
        dir.display(),
        sf.plot.len()
    );
    if !points.is_empty() && failed == points.len() {
        bail!(
            "every case of the sweep `{}` failed (the first: {})",
            sf.name,
            points[0].result.as_ref().err().map_or("", |e| e.as_str())
        );
    }
    for p in points.iter().filter(|p| p.result.is_err()) {
        let what: Vec<String> = axes
            .iter()
            .zip(&p.coords)
            .map(|(a, &i)| label(&a.keys[0], &a.values[i][0]))
            .collect();
        eprintln!(
            "  failed [{}]: {}",
            what.join(", "),
            p.result.as_ref().err().unwrap()
        );
    }
    Ok(())
}

/// Parses a sweep definition.
pub fn parse(text: &str, origin: &str) -> Result<SweepFile> {
    toml::from_str(text).with_context(|| format!("in sweep definition {origin}"))
}

/// `capsim sweep WHICH`.
pub fn command(which: &str, out: &Path, sets: &[(String, toml::Value)]) -> Result<()> {
    let names: Vec<&str> = SCENARIOS.iter().map(|s| s.0).collect();
    let list: Vec<(String, String, PathBuf)> = if which == "all" {
        SCENARIOS
            .iter()
            .map(|(n, t)| (n.to_string(), t.to_string(), PathBuf::from(".")))
            .collect()
    } else if let Some((n, t)) = SCENARIOS.iter().find(|s| s.0 == which) {
        vec![(n.to_string(), t.to_string(), PathBuf::from("."))]
    } else {
        let p = Path::new(which);
        if !p.exists() {
            bail!(
                "`{which}` is neither a built-in scenario ({}, all) nor a sweep file",
                names.join(", ")
            );
        }
        let text =
            std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
        let dir = p
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        vec![(which.to_string(), text, dir)]
    };
    for (origin, text, dir) in list {
        let sf = parse(&text, &origin)?;
        let t = std::time::Instant::now();
        run_sweep(&sf, &dir, out, sets)?;
        eprintln!("{}: {:.2} s", sf.name, t.elapsed().as_secs_f64());
    }
    Ok(())
}
