//! The layer of cells next to embedded surfaces whose solid parts carry the ghost
//! liquid of the contact angle: found once per grid and bodies (geometry only; the
//! refresh that fills it each step is [`crate::interface::wetting`]).

use super::Body;
use crate::grid::Grid;

/// Depth of the refreshed layer of solid parts \[cells\] (the height-function stencil
/// reaches three cells beyond an interfacial cell).
pub const BAND: f64 = 4.5;

/// An interfacial cell gives the contact line if its centre lies within this many
/// cells of the surface.
pub const NEAR_WALL: f64 = 2.0;

/// Geometry of the refreshed layer, found once per grid and bodies.
#[derive(Debug, Clone, Default)]
pub struct WettingBand {
    /// Cells with a solid part within [`BAND`] cells of the surface: (cell, fluid
    /// fraction of the cell, body index, level at the centre).
    pub(crate) cells: Vec<(usize, f64, usize, f64)>,
    /// Per cell: fluid fraction >= 1/2 and centre within [`NEAR_WALL`] h of a surface.
    pub(crate) near_wall: Vec<bool>,
    /// Per cell: whether its fraction means something, i.e. the cell has a fluid part
    /// or lies in the band (whose solid parts the refresh keeps at the contact angle).
    /// Wholly solid cells deeper in a body hold whatever fraction they started with;
    /// the height functions must not read them
    /// ([`crate::interface::fractions::Fractions`]).
    pub(crate) defined: Vec<bool>,
    /// Cells beyond the domain's sides (up to [`GHOST_DEPTH`] deep along each axis,
    /// edges and corners included) whose centre lies inside a body within [`BAND`]
    /// cells of its surface: (index, body, level at the centre). The refresh gives them
    /// the band's ghost liquid too (`Vof::outside`), so that a height column leaving the
    /// grid through a body reads what a grid holding more of the body would hold there.
    pub(crate) outside: Vec<([isize; 3], usize, f64)>,
    /// The cells beyond the sides deeper in a body than [`BAND`]: far solid, whose
    /// fraction means nothing (as [`WettingBand::defined`] marks it in the grid).
    pub(crate) outside_far: Vec<[isize; 3]>,
    /// The cells of `outside` within two cells of the grid along every axis: those the
    /// curvature fall-back's means reach.
    pub(crate) outside_near: Vec<[isize; 3]>,
    /// Small cut cells (fluid fraction below [`SMALL`]) and the face neighbour, most
    /// nearly along the surface normal and at least half fluid, they merge with.
    pub(crate) merge: Vec<(usize, usize)>,
}

/// Depth of [`WettingBand::outside`] beyond each side \[cells\]: the longest height
/// column's reach (`tension`'s half-length 7) plus one.
pub(crate) const GHOST_DEPTH: isize = 8;

/// Where cell `q` (possibly beyond the domain's sides) lies in the storage of
/// `Vof::outside`: the grid grown by [`GHOST_DEPTH`] cells on every side (along z only
/// in 3-D); None beyond that.
pub(crate) fn beyond_index(grid: &Grid, q: [isize; 3]) -> Option<usize> {
    let d = GHOST_DEPTH;
    let ex = beyond_dims(grid);
    let s = [
        q[0] + d,
        q[1] + d,
        if grid.is_2d() { q[2] } else { q[2] + d },
    ];
    (0..3)
        .all(|a| s[a] >= 0 && s[a] < ex[a] as isize)
        .then(|| s[0] as usize + ex[0] * (s[1] as usize + ex[1] * s[2] as usize))
}

/// Cells of that storage.
pub(crate) fn beyond_len(grid: &Grid) -> usize {
    beyond_dims(grid).iter().product()
}

fn beyond_dims(grid: &Grid) -> [usize; 3] {
    let d = GHOST_DEPTH as usize;
    let nz = if grid.is_2d() { 1 } else { grid.nz + 2 * d };
    [grid.nx + 2 * d, grid.ny + 2 * d, nz]
}

/// Cut cells with less fluid than this share their liquid with a neighbour.
pub const SMALL: f64 = 0.5;

impl WettingBand {
    /// The layer of `e` on `grid`.
    pub fn new(grid: &Grid, bodies: &[Body], cell_fraction: &[f64]) -> Self {
        let h = grid.h;
        let mut cells = Vec::new();
        let mut near_wall = vec![false; grid.cells()];
        let mut defined = vec![true; grid.cells()];
        for k in 0..grid.nz {
            for j in 0..grid.ny {
                for i in 0..grid.nx {
                    let id = grid.c(i, j, k);
                    let x = centre(grid, [i, j, k]);
                    let (lev, b) = super::nearest(bodies, x, grid.is_2d());
                    let cs = cell_fraction[id];
                    if cs < 1.0 && lev > -BAND * h {
                        cells.push((id, cs, b, lev));
                    }
                    defined[id] = cs > 0.0 || lev > -BAND * h;
                    near_wall[id] = cs >= 0.5 && lev < NEAR_WALL * h;
                }
            }
        }
        // the band's continuation beyond the domain's sides (corners and edges too)
        let (mut outside, mut outside_far) = (Vec::new(), Vec::new());
        let nn = [grid.nx as isize, grid.ny as isize, grid.nz as isize];
        let reach = |a: usize| {
            if a < 2 || !grid.is_2d() {
                -GHOST_DEPTH..nn[a] + GHOST_DEPTH
            } else {
                0..1
            }
        };
        for q2 in reach(2) {
            for q1 in reach(1) {
                for q0 in reach(0) {
                    let q = [q0, q1, q2];
                    if (0..3).all(|a| q[a] >= 0 && q[a] < nn[a]) {
                        continue;
                    }
                    let mut x = [0.0; 3];
                    for a in 0..if grid.is_2d() { 2 } else { 3 } {
                        x[a] = grid.origin[a] + (q[a] as f64 + 0.5) * h;
                    }
                    let (lev, b) = super::nearest(bodies, x, grid.is_2d());
                    if lev <= -BAND * h {
                        outside_far.push(q);
                    } else if lev < 0.0 {
                        outside.push((q, b, lev));
                    }
                }
            }
        }
        // small cut cells: merge with the face neighbour most nearly along the normal
        let dims = if grid.is_2d() { 2 } else { 3 };
        let n = [grid.nx, grid.ny, grid.nz];
        let mut merge = Vec::new();
        for &(id, cs, b, _) in &cells {
            if cs <= 0.0 || cs >= SMALL {
                continue;
            }
            let idx = [id % n[0], (id / n[0]) % n[1], id / (n[0] * n[1])];
            let Some(ns) = unit(bodies[b].shape.gradient(centre(grid, idx), grid.is_2d(), h))
            else {
                continue;
            };
            let mut best: Option<(f64, usize)> = None;
            for a in 0..dims {
                for s in [-1isize, 1] {
                    let q = idx[a] as isize + s;
                    if q < 0 || q >= n[a] as isize {
                        continue;
                    }
                    let mut j = idx;
                    j[a] = q as usize;
                    let nb = grid.c(j[0], j[1], j[2]);
                    let w = s as f64 * ns[a];
                    if cell_fraction[nb] >= SMALL && w > 0.0 && best.is_none_or(|(v, _)| w > v) {
                        best = Some((w, nb));
                    }
                }
            }
            if let Some((_, nb)) = best {
                merge.push((id, nb));
            }
        }
        Self {
            cells,
            near_wall,
            defined,
            outside_near: outside
                .iter()
                .filter(|(q, _, _)| (0..3).all(|a| q[a] >= -2 && q[a] < nn[a] + 2))
                .map(|e| e.0)
                .collect(),
            outside,
            outside_far,
            merge,
        }
    }
}

pub(crate) fn centre(grid: &Grid, idx: [usize; 3]) -> [f64; 3] {
    let mut x = grid.centre(idx[0], idx[1], idx[2]);
    if grid.is_2d() {
        x[2] = 0.0;
    }
    x
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
    let m = dot(a, a).sqrt();
    (m > 1e-300).then(|| [a[0] / m, a[1] / m, a[2] / m])
}
