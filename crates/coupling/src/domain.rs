//! The capsule's frame on the grid: a straight tube is translation invariant, so in the
//! frame of the shell both solids stay fixed on the grid. The tube wall slides at -U(t)
//! and the whole fluid feels the body force -rho A(t) besides gravity (NUMERICS brief).
//!
//! Axes: x along the tube, y up, z across. Only z >= 0 is simulated: the vertical
//! mid-plane through the axis is a symmetry plane, so every force and volume of the
//! grid is half the capsule's. The ends x = 0, L are the undisturbed pool far ahead and
//! far behind ([`flow::Bc::Pool`]): liquid below the initial level and gas above cross
//! them at -U(t), at rest in the lab, so the liquid the capsule pushes piles up inside
//! the domain instead of streaming round it (periodic ends let a short pool travel with
//! the capsule). The domain length is the parameter to converge: the bow wave and the
//! trough must stay inside.
//!
//! The lumen is the tube's inner radius less the intestine layer (the layer is solid
//! here; its compliance lives in the capsule model's wall contact). The capsule lies on
//! its axis `clearance` above the lumen's bottom: a resolved film. The free surface lies
//! `depth` above the capsule's lowest point.

use flow::{Bc, Body, FlowError, Fluid, Grid, Shape, Solver, SolverBuilder, StepControl};

/// Geometry and materials of the capsule's tube, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TubeProblem {
    /// Capsule radius R \[m\].
    pub capsule_radius: f64,
    /// Length of the capsule's cylindrical part \[m\].
    pub cylinder_length: f64,
    /// Axial semi-axis of each end cap L_a \[m\].
    pub end_semi_axis: f64,
    /// Lumen radius: tube inner radius minus the wall layer \[m\].
    pub lumen_radius: f64,
    /// Liquid depth above the capsule's lowest point \[m\] (coverage x capsule
    /// height: the capsule's wetted part is what the paper's coverage sets, so the
    /// pool is `clearance` deeper than with the capsule on the wall). A surface at or
    /// above the lumen's top: full tube.
    pub depth: f64,
    /// Liquid.
    pub liquid: Fluid,
    /// Gas above it.
    pub gas: Fluid,
    /// Surface tension \[N/m\].
    pub sigma: f64,
    /// Gravity \[m/s^2\], acting along -y.
    pub gravity: f64,
}

impl TubeProblem {
    /// The paper's capsule (26 x 11 mm, L_a = 5.5 mm) in its tube (26 mm, 1 mm wall
    /// layer), a liquid of density 1060 kg/m^3 and viscosity `mu` \[Pa s\] `depth` \[m\]
    /// deep under air, water's surface tension, g = 9.81 m/s^2 (tests and examples).
    pub fn baseline(depth: f64, mu: f64) -> Self {
        Self {
            capsule_radius: 5.5e-3,
            cylinder_length: 15e-3,
            end_semi_axis: 5.5e-3,
            lumen_radius: 12e-3,
            depth,
            liquid: Fluid { rho: 1060.0, mu },
            gas: Fluid {
                rho: 1.25,
                mu: 1.8e-5,
            },
            sigma: 0.07275,
            gravity: 9.81,
        }
    }

    /// The capsule's shape, for its volume and the film integrals.
    pub fn shape(&self) -> capsule::geometry::CapsuleShape {
        capsule::geometry::CapsuleShape {
            radius: self.capsule_radius,
            end_semi_axis: self.end_semi_axis,
            cylinder_length: self.cylinder_length,
        }
    }
}

/// Grid and coupling settings, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CfdSettings {
    /// Cell size h \[m\].
    pub cell: f64,
    /// Domain length along the tube \[m\].
    pub length: f64,
    /// Gap between the capsule and the lumen's bottom \[m\].
    pub clearance: f64,
    /// Longest time between two exchanges with the capsule model \[s\].
    pub coupling_interval: f64,
    /// Couplings between two refreshes of the added mass (>= 1).
    pub added_mass_every: usize,
    /// Thickness of the real film under the capsule \[m\], below the resolved
    /// `clearance`: the sub-grid lubrication model adds the shear that the thinner
    /// film carries beyond the resolved gap's ([`crate::cfd_fluid`]). Equal to the
    /// clearance: no sub-grid film.
    pub film: f64,
}

/// Where the solids and the liquid lie on the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    /// The grid (half domain, z >= 0).
    pub grid: Grid,
    /// Height of the tube's axis \[m\].
    pub axis_y: f64,
    /// Height of the lumen's bottom \[m\].
    pub bottom_y: f64,
    /// Capsule centre \[m\].
    pub capsule_centre: [f64; 3],
    /// Height of the undisturbed free surface \[m\] (None: full tube).
    pub surface_y: Option<f64>,
}

/// The body ids: the tube is body 0, the capsule body 1.
pub const TUBE: flow::BodyId = flow::BodyId(0);
/// See [`TUBE`].
pub const CAPSULE: flow::BodyId = flow::BodyId(1);

impl Layout {
    /// The grid that holds the lumen with at least one cell of solid around it.
    pub fn new(p: &TubeProblem, s: &CfdSettings) -> Self {
        let h = s.cell;
        // The length is a multiple of 4 cells so that the pressure multigrid can halve
        // it at least twice (its ends are not Neumann sides, so the multigrid cannot
        // pad it; this lengthens the domain by less than two cells).
        let nx = (((s.length / h) / 4.0).round().max(1.0) as usize) * 4;
        // One cell of solid below, above and beside the lumen, and no more: across
        // (Neumann sides: walls, the symmetry plane) the pressure multigrid pads its
        // own operator to multiples of 4 (`Multigrid::padded`), so the other passes of
        // a step do not carry extra solid cells.
        let ny = (2.0 * p.lumen_radius / h).ceil() as usize + 2;
        let nz = (p.lumen_radius / h).ceil() as usize + 1;
        let grid = Grid::new_3d(nx, ny, nz, h);
        Self::on(p, s, grid, 0.5 * ny as f64 * h)
    }

    /// The layout with `margins` = (below, above, beside) cells of solid beyond the
    /// lumen's ceil(2 R / h) by ceil(R / h) cells (at least one each), and the lumen
    /// where [`Layout::new`] puts it relative to the cells: how much of the tube's
    /// solid the grid holds must not change the flow (a test checks it).
    #[cfg(test)]
    pub(crate) fn with_margins(p: &TubeProblem, s: &CfdSettings, margins: [usize; 3]) -> Self {
        let h = s.cell;
        let nx = (((s.length / h) / 4.0).round().max(1.0) as usize) * 4;
        let inner = (2.0 * p.lumen_radius / h).ceil() as usize;
        let [below, above, beside] = margins.map(|m| m.max(1));
        let ny = inner + below + above;
        let nz = (p.lumen_radius / h).ceil() as usize + beside;
        // Layout::new's axis lies half a cell off a grid line when ny - inner is odd
        let half = 0.5 * ((((inner + 2).next_multiple_of(4) - inner) % 2) as f64);
        let grid = Grid::new_3d(nx, ny, nz, h);
        Self::on(p, s, grid, (below as f64 + 0.5 * inner as f64 + half) * h)
    }

    /// The rest of the layout on `grid` with the tube's axis at `axis_y`.
    fn on(p: &TubeProblem, s: &CfdSettings, grid: Grid, axis_y: f64) -> Self {
        let (nx, h) = (grid.nx, grid.h);
        let bottom_y = axis_y - p.lumen_radius;
        let capsule_centre = [
            0.5 * nx as f64 * h,
            bottom_y + s.clearance + p.capsule_radius,
            0.0,
        ];
        let ys = bottom_y + s.clearance + p.depth;
        let surface_y = (ys < axis_y + p.lumen_radius).then_some(ys);
        Self {
            grid,
            axis_y,
            bottom_y,
            capsule_centre,
            surface_y,
        }
    }

    /// The two solids, at rest.
    pub fn bodies(&self, p: &TubeProblem) -> Vec<Body> {
        vec![
            Body {
                shape: Shape::Tube {
                    centre: [0.0, self.axis_y, 0.0],
                    axis: 0,
                    radius: p.lumen_radius,
                },
                velocity: [0.0; 3],
            },
            Body {
                shape: Shape::Capsule {
                    centre: self.capsule_centre,
                    axis: 0,
                    radius: p.capsule_radius,
                    length: p.cylinder_length,
                    cap: p.end_semi_axis,
                },
                velocity: [0.0; 3],
            },
        ]
    }

    /// Liquid fraction per cell for a flat surface at `surface_y` (all liquid when
    /// full).
    pub fn liquid_fraction(&self) -> Vec<f64> {
        let g = self.grid;
        let ys = self.surface_y.unwrap_or(g.h * (g.ny + 1) as f64);
        (0..g.cells())
            .map(|id| {
                let j = (id / g.nx) % g.ny;
                ((ys - j as f64 * g.h) / g.h).clamp(0.0, 1.0)
            })
            .collect()
    }

    /// The ends' condition with the fluid crossing them at `u` along x.
    pub fn ends(&self, u: f64) -> Bc {
        Bc::Pool {
            velocity: [u, 0.0, 0.0],
            // a full tube: liquid everywhere
            surface: self
                .surface_y
                .unwrap_or(self.grid.h * (self.grid.ny + 1) as f64),
        }
    }

    /// Builds the solver: the pool's ends at rest, the mid-plane a symmetry plane, walls
    /// elsewhere (inside the tube's solid), implicit viscosity (the film's viscous
    /// limit would otherwise set the step), liquid and gas with surface tension. A full
    /// tube runs the two-phase step too, all liquid: its single-stage-combination
    /// (Heun) form sees the ends' velocity, which changes with U(t), at the step's end;
    /// the single-phase step averages two stages and would see it half a step late
    /// (a spurious push rho V A on the capsule in a closed tube).
    pub fn solver(&self, p: &TubeProblem) -> Result<Solver, FlowError> {
        let wall = Bc::Wall { velocity: [0.0; 3] };
        let bc = [
            self.ends(0.0),
            self.ends(0.0),
            wall,
            wall,
            Bc::Symmetry,
            wall,
        ];
        let b = SolverBuilder::new(self.grid, bc, p.liquid)
            .control(StepControl {
                implicit_viscosity: true,
                // relative residual 1e-8, not the default 1e-10: the coupled figures keep
                // their printed digits and the solve saves iterations (performance.md,
                // sessions 20 and 23)
                poisson_tol: 1e-8,
                ..Default::default()
            })
            .gravity([0.0, -p.gravity, 0.0])
            .bodies(self.bodies(p), 4)
            .two_phase(self.liquid_fraction(), p.liquid, p.gas)
            .surface_tension(if self.surface_y.is_some() {
                p.sigma
            } else {
                0.0
            });
        let mut s = b.build()?;
        // the cut cells' open parts filled from their geometry: a whole cell's flat
        // fraction puts liquid in the open slivers above the surface where the
        // capsule's top or bottom is within a cell of it (flow's `fill_below`)
        if let Some(ys) = self.surface_y {
            s.fill_below(ys);
        }
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem(depth: f64) -> TubeProblem {
        TubeProblem::baseline(depth, 0.3)
    }

    /// 2 mm cells, a 1 mm clearance, `length` \[m\] of tube.
    fn settings(length: f64) -> CfdSettings {
        CfdSettings {
            cell: 2e-3,
            length,
            clearance: 1e-3,
            coupling_interval: 5e-4,
            added_mass_every: 10,
            film: 1e-3,
        }
    }

    #[test]
    fn layout_puts_the_capsule_on_the_bottom_and_the_surface_at_the_depth() {
        let p = problem(5.5e-3);
        let s = settings(0.06);
        let l = Layout::new(&p, &s);
        assert_eq!((l.grid.nx, l.grid.ny, l.grid.nz), (32, 14, 7));
        // 24 mm of lumen in 14 cells of 2 mm: one cell of solid below it
        assert!((l.bottom_y - 2e-3).abs() < 1e-15);
        assert!((l.capsule_centre[1] - (2e-3 + 1e-3 + 5.5e-3)).abs() < 1e-15);
        // the liquid column equals the depth
        let c = l.liquid_fraction();
        let col: f64 = (0..l.grid.ny).map(|j| c[l.grid.c(0, j, 0)]).sum::<f64>() * s.cell;
        assert!((col - (2e-3 + 1e-3 + 5.5e-3)).abs() < 1e-12, "{col}");
        assert!(Layout::new(&problem(0.03), &s).surface_y.is_none());
    }

    /// Session 21's finding: the coupled answer moved with how much of the tube's
    /// solid the grid held (1.5 mm: 17.28 to 18.03 mm at 1 s over margins of 1 to 4
    /// cells), because height columns from the contact lines, their curvatures' means
    /// and the band's mirror points read the far solid or the domain side's mirror
    /// ghosts. The same start on grids with 1 and with 3 / 2 / 3
    /// cells of solid below / above / beside the lumen must give the same flow.
    #[test]
    fn the_flow_does_not_depend_on_how_much_solid_the_grid_holds() {
        let p = problem(5.5e-3);
        let s = settings(0.032);
        let run = |m: [usize; 3]| {
            let l = Layout::with_margins(&p, &s, m);
            let mut sv = l.solver(&p).unwrap();
            for _ in 0..4 {
                let dt = sv.stable_dt();
                sv.step(dt).unwrap();
            }
            (l.grid, sv)
        };
        let (ga, a) = run([1, 1, 1]);
        let (gb, b) = run([3, 2, 3]);
        let ca = &a.two_phase.as_ref().unwrap().vof.c;
        let cb = &b.two_phase.as_ref().unwrap().vof.c;
        let vmax = a.vel.y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(vmax > 1e-6, "the start moves: {vmax:e} m/s");
        let (mut dc, mut dv) = (0.0f64, 0.0f64);
        for k in 0..ga.nz {
            for j in 0..ga.ny {
                for i in 0..ga.nx {
                    dc = dc.max((ca[ga.c(i, j, k)] - cb[gb.c(i, j + 2, k)]).abs());
                    dv = dv.max((a.vel.y[ga.fy(i, j, k)] - b.vel.y[gb.fy(i, j + 2, k)]).abs());
                }
            }
        }
        // (the solves' tolerances leave differences near 1e-8 in the fractions; the
        // far solid's readings left 4e-4)
        assert!(
            dc < 1e-7 && dv < 1e-6 * vmax,
            "fractions differ by {dc:e}, vertical velocities by {dv:e} m/s (max {vmax:e})"
        );
    }
}
