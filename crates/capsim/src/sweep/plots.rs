//! The sweep's plots: what each `[[plot]]` may draw (checked before any case runs)
//! and the panels and series built from the finished cases.

use super::*;

/// What a plot draws, checked before any case runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    Displacement,
    MeanSpeed,
    SurfacePressureMax,
    StickFraction,
    PeakImpact,
}

impl Quantity {
    /// The plot's quantity, refused where its kind has no such series: curves exist for
    /// the displacement and the surface pressure only (the time series kept per case).
    fn of(plot: &PlotSpec) -> Result<Self> {
        let q = match plot.quantity.as_str() {
            "displacement" => Self::Displacement,
            "mean_speed" => Self::MeanSpeed,
            "surface_pressure_max" | "surface_pressure" => Self::SurfacePressureMax,
            "stick_fraction" => Self::StickFraction,
            "peak_impact" => Self::PeakImpact,
            q => bail!("plot quantity `{q}` is not one of displacement, mean_speed, surface_pressure_max, surface_pressure, stick_fraction, peak_impact"),
        };
        if plot.kind == PlotKind::Curves
            && !matches!(q, Self::Displacement | Self::SurfacePressureMax)
        {
            bail!(
                "a `curves` plot draws a quantity against time: displacement or surface_pressure_max, not `{}` (use kind = \"final\")",
                plot.quantity
            );
        }
        Ok(q)
    }

    /// Axis label and scale from SI.
    fn label(self) -> (&'static str, f64) {
        match self {
            Self::Displacement => ("displacement [mm]", 1e3),
            Self::MeanSpeed => ("mean speed [mm/s]", 1e3),
            Self::SurfacePressureMax => ("max surface pressure [Pa]", 1.0),
            Self::StickFraction => ("fraction of time stuck", 1.0),
            Self::PeakImpact => ("peak impact force [mN]", 1e3),
        }
    }
}

/// Checks every plot against the axes before the sweep runs.
pub(super) fn check_plots(sf: &SweepFile, axes: &[Axis]) -> Result<()> {
    for (n, plot) in sf.plot.iter().enumerate() {
        let ctx = || format!("[[plot]] {} ({})", n + 1, plot.quantity);
        Quantity::of(plot).with_context(ctx)?;
        axis_index(axes, &plot.panels, "panels").with_context(ctx)?;
        axis_index(axes, &plot.lines, "lines").with_context(ctx)?;
        let x = axis_index(axes, &plot.x, "x").with_context(ctx)?;
        if plot.kind == PlotKind::Final && x.is_none() {
            bail!("{}: a `final` plot needs `x`", ctx());
        }
    }
    Ok(())
}

fn axis_index(axes: &[Axis], key: &Option<String>, what: &str) -> Result<Option<usize>> {
    match key {
        None => Ok(None),
        Some(k) => axes
            .iter()
            .position(|a| a.keys.iter().any(|x| x == k))
            .map(Some)
            .ok_or_else(|| anyhow::anyhow!("plot `{what} = \"{k}\"` names no sweep axis")),
    }
}

pub(super) fn make_plot(
    sf: &SweepFile,
    axes: &[Axis],
    points: &[Point],
    plot: &PlotSpec,
) -> Result<Vec<Panel>> {
    let pi = axis_index(axes, &plot.panels, "panels")?;
    let li = axis_index(axes, &plot.lines, "lines")?;
    let xi = axis_index(axes, &plot.x, "x")?;
    let npanels = pi.map(|i| axes[i].values.len()).unwrap_or(1);
    let title = sf.title.clone().unwrap_or_else(|| sf.name.clone());
    let quantity = Quantity::of(plot)?;
    let (ylabel, scale) = quantity.label();
    let mut panels = Vec::new();
    for p in 0..npanels {
        let in_panel: Vec<&Point> = points
            .iter()
            .filter(|pt| pi.is_none_or(|i| pt.coords[i] == p))
            .collect();
        let ptitle = match pi {
            Some(i) => format!(
                "{} ({})",
                title.split(':').next().unwrap_or(&title),
                label(&axes[i].keys[0], &axes[i].values[p][0])
            ),
            None => title.clone(),
        };
        let mut series = Vec::new();
        match plot.kind {
            PlotKind::Curves => {
                for pt in &in_panel {
                    let lab = match li {
                        Some(i) => label(&axes[i].keys[0], &axes[i].values[pt.coords[i]][0]),
                        None => String::new(),
                    };
                    let pts = pt
                        .series
                        .iter()
                        .filter(|s| s.0 >= 0.0)
                        .map(|&(t, x, pr)| {
                            (
                                t,
                                match quantity {
                                    Quantity::Displacement => scale * x,
                                    _ => scale * pr,
                                },
                            )
                        })
                        .collect();
                    series.push(Series {
                        label: lab,
                        points: pts,
                    });
                }
                panels.push(Panel {
                    title: ptitle,
                    xlabel: "time since actuation start [s]".into(),
                    ylabel: ylabel.into(),
                    series,
                    markers: false,
                });
            }
            PlotKind::Final => {
                let xi = xi.ok_or_else(|| anyhow::anyhow!("a `final` plot needs `x`"))?;
                let nl = li.map(|i| axes[i].values.len()).unwrap_or(1);
                for l in 0..nl {
                    let mut pts: Vec<(f64, f64)> = in_panel
                        .iter()
                        .filter(|pt| li.is_none_or(|i| pt.coords[i] == l))
                        .filter_map(|pt| {
                            let s = pt.result.as_ref().ok()?;
                            let y = match quantity {
                                Quantity::Displacement => s.displacement,
                                Quantity::MeanSpeed => s.mean_speed,
                                Quantity::SurfacePressureMax => {
                                    s.surface_pressure_max.unwrap_or(f64::NAN)
                                }
                                Quantity::StickFraction => s.stick_fraction,
                                Quantity::PeakImpact => s.peak_impact_front.max(s.peak_impact_back),
                            };
                            Some((
                                axis_number(&axes[xi].keys[0], &axes[xi].values[pt.coords[xi]][0]),
                                scale * y,
                            ))
                        })
                        .collect();
                    pts.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
                    let lab = li
                        .map(|i| label(&axes[i].keys[0], &axes[i].values[l][0]))
                        .unwrap_or_default();
                    series.push(Series {
                        label: lab,
                        points: pts,
                    });
                }
                let xl = axis_unit(&axes[xi].keys[0]);
                let xl = if xl.is_empty() {
                    axes[xi].keys[0].clone()
                } else {
                    xl.to_string()
                };
                panels.push(Panel {
                    title: ptitle,
                    xlabel: xl,
                    ylabel: ylabel.into(),
                    series,
                    markers: true,
                });
            }
        }
    }
    Ok(panels)
}
