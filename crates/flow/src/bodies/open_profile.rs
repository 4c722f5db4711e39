//! Where in a cut cell its open (fluid) volume lies: per cut cell and axis the open
//! volume of [`PROFILE_SLABS`] equal slabs across the cell, sampled once per grid and
//! bodies on a [`PROFILE_SLABS`]^d lattice of the level function. It is the cut cells'
//! one model of their liquid's placement when the liquid fills the open part slab by
//! slab along an axis: the body force's interface points read its heights
//! ([`OpenProfiles::height`]), the set-ups' flat fill and the contact-line exchange its
//! fractions below a level ([`OpenProfiles::fraction_below`]). Along a flat surface the
//! three agree in every cell of a row, cut or not, which is what keeps a still tank with
//! a body piercing its surface at rest; for a tilted surface the 1-D slabs are an
//! approximation.

use crate::grid::Grid;

/// Slabs per axis of a cut cell's open-volume profile ([`OpenProfiles::height`]).
pub const PROFILE_SLABS: usize = 8;

/// The open-volume profiles of a grid's cut cells (see the module documentation).
#[derive(Debug, Clone)]
pub struct OpenProfiles {
    /// Per cut cell (index through `index`) and axis: the open volume of each slab, as
    /// fractions of the cell.
    slabs: Vec<[[f64; PROFILE_SLABS]; 3]>,
    /// Per cell: index into `slabs`, u32::MAX where the cell is not cut.
    index: Vec<u32>,
    grid: Grid,
}

impl OpenProfiles {
    /// The profiles of the cells of `grid` whose open fraction `cell_fraction` lies
    /// strictly between 0 and 1, from the sign of the level function `level` (positive in
    /// the fluid).
    pub fn new(grid: &Grid, cell_fraction: &[f64], level: impl Fn([f64; 3]) -> f64) -> Self {
        let mut p = Self {
            slabs: Vec::new(),
            index: vec![u32::MAX; grid.cells()],
            grid: *grid,
        };
        for (id, &cs) in cell_fraction.iter().enumerate() {
            if cs > 0.0 && cs < 1.0 {
                p.index[id] = p.slabs.len() as u32;
                p.slabs.push(sample(grid, id, &level));
            }
        }
        p
    }

    /// The profile of cell `id` along `axis`, None where the cell is not cut or its
    /// sampled open part is empty; with its total.
    fn profile(&self, id: usize, axis: usize) -> Option<(&[f64; PROFILE_SLABS], f64)> {
        let k = *self.index.get(id)?;
        if k == u32::MAX {
            return None;
        }
        let p = &self.slabs[k as usize][axis];
        let total: f64 = p.iter().sum();
        (total > 0.0).then_some((p, total))
    }

    /// Height of the liquid in cut cell `id` along `axis`, as the offset of its surface
    /// from the cell's centre in cells (-0.5..0.5), when the liquid fills the fraction
    /// `m` of the open part from the low face (`from_low`) or the high one, each slab of
    /// the profile filled in turn and uniformly within. None for a cell that is not cut
    /// or whose sampled open part is empty.
    pub fn height(&self, id: usize, axis: usize, from_low: bool, m: f64) -> Option<f64> {
        let (p, total) = self.profile(id, axis)?;
        let target = m.clamp(0.0, 1.0) * total;
        let s = PROFILE_SLABS;
        let mut acc = 0.0;
        let mut x = 1.0;
        for t in 0..s {
            let v = p[if from_low { t } else { s - 1 - t }];
            if v > 0.0 && acc + v >= target {
                x = (t as f64 + (target - acc) / v) / s as f64;
                break;
            }
            acc += v;
        }
        Some(if from_low { x - 0.5 } else { 0.5 - x })
    }

    /// The fraction of cut cell `id`'s open part on the low side of the height `level`
    /// \[m\] along `axis` (the same slab model as [`OpenProfiles::height`], so that the
    /// two invert each other). None for a cell that is not cut or whose sampled open part
    /// is empty.
    pub fn fraction_below(&self, id: usize, axis: usize, level: f64) -> Option<f64> {
        let (p, total) = self.profile(id, axis)?;
        let g = &self.grid;
        let (nx, ny) = (g.nx, g.ny);
        let idx = [id % nx, (id / nx) % ny, id / (nx * ny)];
        let lo = g.origin[axis] + idx[axis] as f64 * g.h;
        let s = PROFILE_SLABS as f64;
        let y = ((level - lo) / g.h * s).clamp(0.0, s);
        let full = y.floor() as usize;
        let mut below: f64 = p[..full.min(PROFILE_SLABS)].iter().sum();
        if full < PROFILE_SLABS {
            below += (y - full as f64) * p[full];
        }
        Some(below / total)
    }
}

/// The open-volume profile of cell `id` along each axis: the lattice points where the
/// level function is positive, counted per slab.
fn sample(g: &Grid, id: usize, level: &impl Fn([f64; 3]) -> f64) -> [[f64; PROFILE_SLABS]; 3] {
    let (nx, ny) = (g.nx, g.ny);
    let idx = [id % nx, (id / nx) % ny, id / (nx * ny)];
    let lo = [0, 1, 2].map(|a| g.origin[a] + idx[a] as f64 * g.h);
    let s = PROFILE_SLABS;
    let sz = if g.is_2d() { 1 } else { s };
    let w = 1.0 / (s * s * sz) as f64;
    let mut out = [[0.0; PROFILE_SLABS]; 3];
    for k in 0..sz {
        for j in 0..s {
            for i in 0..s {
                let q = [i, j, k];
                let mut x = [0.0; 3];
                for a in 0..3 {
                    x[a] = if a == 2 && g.is_2d() {
                        0.0
                    } else {
                        lo[a] + (q[a] as f64 + 0.5) / s as f64 * g.h
                    };
                }
                if level(x) > 0.0 {
                    for a in 0..3 {
                        out[a][q[a]] += w;
                    }
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use crate::bodies::cut_cells::Embedded;
    use crate::bodies::shapes::Shape;
    use crate::bodies::Body;
    use crate::grid::Grid;

    #[test]
    fn open_profiles_place_a_floor_and_invert_each_other() {
        // a floor whose top lies a quarter of the way up row 3 (a slab boundary of the
        // 8-slab profile): the open part of that row is its upper three quarters, so a
        // level at the row's middle holds a third of it, and that third's liquid
        // height is the row's middle
        let h = 1.0 / 16.0;
        let g = Grid::new_2d(16, 16, h);
        let top = 3.25 * h;
        let floor = Shape::Box {
            lo: [-1.0, -1.0, -1.0],
            hi: [2.0, top, 1.0],
        };
        let e = Embedded::new(
            &g,
            vec![Body {
                shape: floor,
                velocity: [0.0; 3],
            }],
            4,
        );
        let id = g.c(5, 3, 0);
        let below = e.open_fraction_below(id, 1, 3.5 * h).unwrap();
        assert!((below - 1.0 / 3.0).abs() < 1e-12, "{below}");
        assert!(e.open_fraction_below(id, 1, top - 0.1 * h).unwrap() == 0.0);
        let y = e.open_height(id, 1, true, 1.0 / 3.0).unwrap();
        assert!(y.abs() < 1e-12, "{y}");
        // filled from above, the same third is the cell's top quarter: the surface a
        // quarter of a cell above the centre
        let y = e.open_height(id, 1, false, 1.0 / 3.0).unwrap();
        assert!((y - 0.25).abs() < 1e-12, "{y}");
        // cells that are not cut have no profile
        assert!(e.open_height(g.c(5, 8, 0), 1, true, 0.5).is_none());
        // on a ball's cut cells, every axis and side: height and fraction below invert
        let g = Grid::new_3d(12, 12, 12, 1.0 / 12.0);
        let ball = Shape::Sphere {
            centre: [0.5, 0.5, 0.5],
            radius: 0.3,
        };
        let e = Embedded::new(
            &g,
            vec![Body {
                shape: ball,
                velocity: [0.0; 3],
            }],
            4,
        );
        let mut checked = 0;
        for id in 0..g.cells() {
            let (i, j, k) = (id % 12, (id / 12) % 12, id / 144);
            let lo = [i, j, k].map(|q| q as f64 * g.h);
            for (a, low) in lo.iter().enumerate() {
                for m in [0.1, 0.5, 0.9] {
                    let Some(y) = e.open_height(id, a, true, m) else {
                        continue;
                    };
                    let level = low + (y + 0.5) * g.h;
                    let back = e.open_fraction_below(id, a, level).unwrap();
                    assert!(
                        (back - m).abs() < 1e-12,
                        "cell {id} axis {a}: {m} -> {back}"
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 300, "{checked}");
    }
}
