//! Hysing et al. (2009) rising bubble, test case 1: circularity, centroid and rise
//! velocity against the published reference.

use crate::grid::bc::Bc;
use crate::grid::Grid;
use crate::interface::vof::Vof;
use crate::ns::builder::SolverBuilder;
use crate::ns::{FlowError, Fluid, Solver, StepControl};

/// Interface length of a 2-D fraction field: the length of the c = 1/2 contour of the
/// fraction averaged to the cell corners (marching squares, linear along the cell
/// edges). For a circle the error is second order (0.25 %, 0.05 %, 0.008 % at 10, 20,
/// 40 cells per radius); the same contour on the raw cell values keeps a ~0.3 % bias
/// (the staircase of a sharp field), and summed PLIC segments, which do not join,
/// underestimate the length by ~3 %.
pub fn interface_length(grid: &Grid, c: &[f64]) -> f64 {
    let (nx, ny) = (grid.nx, grid.ny);
    // corner values: the mean of the (up to four) cells around each corner
    let corner = |i: usize, j: usize| -> f64 {
        let (mut s, mut w) = (0.0, 0.0);
        for (di, dj) in [(0usize, 0usize), (1, 0), (0, 1), (1, 1)] {
            if i + di >= 1 && i + di <= nx && j + dj >= 1 && j + dj <= ny {
                s += c[grid.c(i + di - 1, j + dj - 1, 0)];
                w += 1.0;
            }
        }
        s / w
    };
    let mut len = 0.0;
    for j in 0..ny {
        for i in 0..nx {
            let v = [
                corner(i, j),
                corner(i + 1, j),
                corner(i + 1, j + 1),
                corner(i, j + 1),
            ];
            let p = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
            let mut pts: Vec<[f64; 2]> = Vec::new();
            for e in 0..4 {
                let (a, b) = (v[e] - 0.5, v[(e + 1) % 4] - 0.5);
                if (a < 0.0) != (b < 0.0) {
                    let t = a / (a - b);
                    let (pa, pb) = (p[e], p[(e + 1) % 4]);
                    pts.push([pa[0] + t * (pb[0] - pa[0]), pa[1] + t * (pb[1] - pa[1])]);
                }
            }
            let d =
                |x: [f64; 2], y: [f64; 2]| ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2)).sqrt();
            len += match pts.len() {
                2 => d(pts[0], pts[1]),
                // saddle: pair the crossings by the centre value
                4 => {
                    let centre = 0.25 * v.iter().sum::<f64>() - 0.5;
                    if (centre < 0.0) == (v[0] - 0.5 < 0.0) {
                        d(pts[0], pts[1]) + d(pts[2], pts[3])
                    } else {
                        d(pts[0], pts[3]) + d(pts[1], pts[2])
                    }
                }
                _ => 0.0,
            } * grid.h;
        }
    }
    len
}

/// Benchmark quantities of the rising bubble over time.
#[derive(Debug, Clone)]
pub struct RisingBubble {
    /// Cells per unit length (1/h).
    pub n: usize,
    /// (t, circularity, centre of mass y_c, rise velocity v_c) at every step.
    pub series: Vec<[f64; 4]>,
    /// Smallest circularity and its time.
    pub c_min: (f64, f64),
    /// Largest rise velocity and its time.
    pub v_max: (f64, f64),
    /// Largest rise velocity before [`SECOND_MAXIMUM_AFTER`] and its time.
    pub v_max1: (f64, f64),
    /// Largest rise velocity after [`SECOND_MAXIMUM_AFTER`] and its time.
    pub v_max2: (f64, f64),
    /// Largest face speed anywhere over the run.
    pub u_max_run: f64,
    /// Smallest time step taken (the last, shortened step excluded).
    pub dt_min: f64,
    /// Centre of mass at t = 3.
    pub y_c_end: f64,
    /// Relative change of the liquid volume.
    pub volume_drift: f64,
    /// Steps taken.
    pub steps: usize,
}

/// The solver of [`rising_bubble`] at t = 0 (also the two-phase benchmark).
pub fn rising_bubble_solver(n: usize) -> Solver {
    hysing_solver(HysingCase::One, n)
}

/// The two test cases of Hysing et al. (2009): the same box, bubble and gravity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HysingCase {
    /// rho 1000 / 100, mu 10 / 1, sigma 24.5 (Re 35, Eo 10).
    One,
    /// rho 1000 / 1, mu 10 / 0.1, sigma 1.96 (Re 35, Eo 125): density ratio 1000,
    /// viscosity ratio 100, the bubble develops thin trailing filaments.
    Two,
}

impl HysingCase {
    /// (liquid, gas, sigma).
    pub fn materials(self) -> (Fluid, Fluid, f64) {
        let liquid = Fluid {
            rho: 1000.0,
            mu: 10.0,
        };
        match self {
            HysingCase::One => (
                liquid,
                Fluid {
                    rho: 100.0,
                    mu: 1.0,
                },
                24.5,
            ),
            HysingCase::Two => (liquid, Fluid { rho: 1.0, mu: 0.1 }, 1.96),
        }
    }
}

/// The solver of a Hysing test case at `n` cells per unit length, at t = 0.
pub fn hysing_solver(case: HysingCase, n: usize) -> Solver {
    let h = 1.0 / n as f64;
    let grid = Grid::new_2d(n, 2 * n, h);
    let wall = Bc::Wall { velocity: [0.0; 3] };
    let fs = Bc::FreeSlip;
    let bc = [fs, fs, wall, wall, Bc::Periodic, Bc::Periodic];
    let (liquid, gas, sigma) = case.materials();
    let ball = Vof::fill_ball(&grid, [0.5, 0.5, 0.0], 0.25);
    SolverBuilder::new(grid, bc, liquid)
        .two_phase(ball.iter().map(|b| 1.0 - b).collect(), liquid, gas)
        .surface_tension(sigma)
        .gravity([0.0, -0.98, 0.0])
        .control(StepControl {
            poisson_tol: 1e-9,
            ..StepControl::default()
        })
        .build()
        .expect("the benchmark's set-up is valid")
}

/// Hysing et al. (2009) test case 1: a bubble (rho 100, mu 1) of radius 0.25 at
/// (0.5, 0.5) in \[0, 1\] x [0, 2] filled with liquid (rho 1000, mu 10), sigma = 24.5,
/// g = 0.98, no slip at the top and bottom, free slip on the sides, to t = `t_end`
/// (3 in the benchmark). `n` cells per unit length.
pub fn rising_bubble(n: usize, t_end: f64) -> Result<RisingBubble, FlowError> {
    rising_bubble_with(n, t_end, false)
}

/// As [`rising_bubble`], optionally with implicit (backward-Euler) viscosity, which
/// lifts the viscous step limit (the capillary limit remains).
pub fn rising_bubble_with(n: usize, t_end: f64, implicit: bool) -> Result<RisingBubble, FlowError> {
    rising_bubble_case(HysingCase::One, n, t_end, implicit)
}

/// A Hysing test case at `n` cells per unit length to `t_end`, with explicit or
/// implicit viscosity.
pub fn rising_bubble_case(
    case: HysingCase,
    n: usize,
    t_end: f64,
    implicit: bool,
) -> Result<RisingBubble, FlowError> {
    let control = StepControl {
        implicit_viscosity: implicit,
        poisson_tol: 1e-9,
        ..StepControl::default()
    };
    rising_bubble_controlled(case, n, t_end, control)
}

/// As [`rising_bubble_case`] with the given step control (CFL, implicit viscosity,
/// tolerances; the pressure cycle stays the two-phase default).
pub fn rising_bubble_controlled(
    case: HysingCase,
    n: usize,
    t_end: f64,
    control: StepControl,
) -> Result<RisingBubble, FlowError> {
    let mut s = hysing_solver(case, n);
    s.control = StepControl {
        symmetric_multigrid: s.control.symmetric_multigrid,
        galerkin_multigrid: s.control.galerkin_multigrid,
        ..control
    };
    let (grid, h) = (s.grid, s.grid.h);
    let vol0 = s.two_phase.as_ref().map_or(0.0, |t| t.vof.volume());
    let measure = |s: &Solver| -> [f64; 4] {
        let c = &s.two_phase.as_ref().expect("two-phase").vof.c;
        let (mut area, mut ym, mut vm) = (0.0, 0.0, 0.0);
        for j in 0..grid.ny {
            for i in 0..grid.nx {
                let b = 1.0 - c[grid.c(i, j, 0)].clamp(0.0, 1.0);
                let v = 0.5 * (s.vel.y[grid.fy(i, j, 0)] + s.vel.y[grid.fy(i, j + 1, 0)]);
                area += b;
                ym += b * (j as f64 + 0.5) * h;
                vm += b * v;
            }
        }
        let perimeter = interface_length(&grid, c);
        let area_m = area * h * h;
        let circ = 2.0 * (std::f64::consts::PI * area_m).sqrt() / perimeter;
        [s.t, circ, ym / area, vm / area]
    };
    let mut series = vec![measure(&s)];
    let mut steps = 0;
    let mut u_max_run = 0.0f64;
    let mut dt_min = f64::INFINITY;
    while s.t < t_end * (1.0 - 1e-12) {
        let dt = s.stable_dt().min(t_end - s.t);
        if s.t + dt < t_end * (1.0 - 1e-12) {
            dt_min = dt_min.min(dt);
        }
        s.step(dt)?;
        steps += 1;
        u_max_run = u_max_run.max(s.max_face_speed());
        series.push(measure(&s));
    }
    let max_in =
        |lo: f64, hi: f64| {
            series.iter().filter(|r| r[0] >= lo && r[0] <= hi).fold(
                (f64::NEG_INFINITY, 0.0),
                |m, r| if r[3] > m.0 { (r[3], r[0]) } else { m },
            )
        };
    let c_min = series.iter().fold((f64::INFINITY, 0.0), |m, r| {
        if r[1] < m.0 {
            (r[1], r[0])
        } else {
            m
        }
    });
    let v_max = max_in(f64::NEG_INFINITY, f64::INFINITY);
    let v_max1 = max_in(0.0, SECOND_MAXIMUM_AFTER);
    let v_max2 = max_in(SECOND_MAXIMUM_AFTER, f64::INFINITY);
    let y_c_end = series.last().map_or(0.0, |r| r[2]);
    let vol1 = s.two_phase.as_ref().map_or(0.0, |t| t.vof.volume());
    Ok(RisingBubble {
        n,
        series,
        c_min,
        v_max,
        v_max1,
        v_max2,
        u_max_run,
        dt_min,
        y_c_end,
        volume_drift: (vol1 - vol0) / vol0,
        steps,
    })
}

/// One group's reference values for test case 2 (`crates/flow/data/hysing_case2.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hysing2Reference {
    /// Code.
    pub group: &'static str,
    /// Smallest circularity and its time.
    pub c_min: (f64, f64),
    /// First maximum of the rise velocity and its time.
    pub v_max1: (f64, f64),
    /// Second maximum of the rise velocity and its time.
    pub v_max2: (f64, f64),
    /// Centroid height at t = 3.
    pub y_c: f64,
}

/// The three groups of Hysing et al. (2009), test case 2.
pub const HYSING2_REFERENCE: [Hysing2Reference; 3] = [
    Hysing2Reference {
        group: "TP2D",
        c_min: (0.5869, 2.4004),
        v_max1: (0.2524, 0.7332),
        v_max2: (0.2434, 2.0705),
        y_c: 1.1380,
    },
    Hysing2Reference {
        group: "FreeLIFE",
        c_min: (0.4647, 3.0),
        v_max1: (0.2514, 0.7281),
        v_max2: (0.2440, 1.9844),
        y_c: 1.1370,
    },
    Hysing2Reference {
        group: "MooNMD",
        c_min: (0.5144, 3.0),
        v_max1: (0.2502, 0.7317),
        v_max2: (0.2393, 2.0600),
        y_c: 1.1376,
    },
];

/// The spread (smallest, largest) of a quantity over the three groups.
pub fn hysing2_spread(pick: impl Fn(&Hysing2Reference) -> f64) -> (f64, f64) {
    HYSING2_REFERENCE
        .iter()
        .map(pick)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

/// Relative distance of x outside the spread [lo, hi]: 0 inside, else the distance to
/// the nearest edge over that edge.
pub fn outside_spread(x: f64, (lo, hi): (f64, f64)) -> f64 {
    if x < lo {
        (lo - x) / lo
    } else if x > hi {
        (x - hi) / hi
    } else {
        0.0
    }
}

/// Test case 2's rise velocity has two maxima (about t = 0.73 and 2.0) with a minimum
/// near t = 1.3 between them: [`RisingBubble::v_max1`] is the largest value before
/// this time, [`RisingBubble::v_max2`] the largest after it.
pub const SECOND_MAXIMUM_AFTER: f64 = 1.3;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ns::TimeScheme;

    #[test]
    fn case_2_explicit_viscosity_has_no_velocity_spikes() {
        // Density ratio 1000, viscosity ratio 100, explicit stress, 20 cells per unit,
        // to t = 3. With four-cell arithmetic edge viscosities and the step limited by
        // the face mu / rho (both before the fix) the gas next to the interface reached
        // 2.6, ten times the rise velocity.
        let r = rising_bubble_case(HysingCase::Two, 20, 3.0, false).unwrap();
        assert!(
            r.u_max_run < 5.0 * r.v_max1.0,
            "max |u| {} vs rise velocity {}",
            r.u_max_run,
            r.v_max1.0
        );
        assert!(r.volume_drift.abs() < 1e-10, "{}", r.volume_drift);
    }

    #[test]
    fn case_2_implicit_is_bounded_and_converges_towards_the_reference() {
        // 20 and 40 cells per unit, implicit stress, to t = 3: no spikes, volume
        // conserved, and the centroid and both velocity maxima closer to the groups'
        // spread on the finer grid (the full sequence is in validation.md).
        let runs: Vec<RisingBubble> = [20, 40]
            .iter()
            .map(|&n| rising_bubble_case(HysingCase::Two, n, 3.0, true).unwrap())
            .collect();
        for r in &runs {
            assert!(
                r.u_max_run < 5.0 * r.v_max1.0,
                "max |u| {} vs {}",
                r.u_max_run,
                r.v_max1.0
            );
            assert!(r.volume_drift.abs() < 1e-10, "{}", r.volume_drift);
        }
        let off = |r: &RisingBubble| {
            [
                outside_spread(r.v_max1.0, hysing2_spread(|g| g.v_max1.0)),
                outside_spread(r.v_max2.0, hysing2_spread(|g| g.v_max2.0)),
                outside_spread(r.y_c_end, hysing2_spread(|g| g.y_c)),
            ]
        };
        let (a, b) = (off(&runs[0]), off(&runs[1]));
        for q in 0..3 {
            assert!(b[q] < a[q], "quantity {q}: {} at 20, {} at 40", a[q], b[q]);
        }
    }

    #[test]
    fn circle_perimeter_converges_at_second_order() {
        let mut errs = Vec::new();
        for n in [20usize, 40, 80] {
            let g = Grid::new_2d(n, 2 * n, 1.0 / n as f64);
            let c = Vof::fill_ball(&g, [0.5, 0.5, 0.0], 0.25);
            let l = interface_length(&g, &c);
            errs.push((l / (2.0 * std::f64::consts::PI * 0.25) - 1.0).abs());
        }
        assert!(errs[2] < 1e-3, "{errs:?}");
        assert!(
            errs[1] / errs[2] > 3.0 && errs[0] / errs[1] > 3.0,
            "{errs:?}"
        );
    }

    /// The coarsest grid of the Hysing sequence (h = 1/20, ~1 s): the rise velocity
    /// and the final height are already within 2 % and 1 % of TP2D, the liquid
    /// volume is conserved; with Heun's step and with the one-stage step.
    #[test]
    fn rising_bubble_coarse_grid_near_reference() {
        for scheme in [TimeScheme::Heun, TimeScheme::Euler] {
            let control = StepControl {
                poisson_tol: 1e-9,
                scheme,
                ..StepControl::default()
            };
            let r = rising_bubble_controlled(HysingCase::One, 20, 3.0, control).unwrap();
            let v = r.v_max;
            assert!((v.0 / 0.2417 - 1.0).abs() < 0.02, "{scheme:?}: {v:?}");
            assert!(
                (r.y_c_end / 1.0813 - 1.0).abs() < 0.01,
                "{scheme:?}: {}",
                r.y_c_end
            );
            assert!((v.1 - 0.9213).abs() < 0.05, "{scheme:?}: {v:?}");
            assert!(
                r.volume_drift.abs() < 1e-10,
                "{scheme:?}: {}",
                r.volume_drift
            );
        }
    }
}
