//! Contact angle on embedded surfaces: the liquid fraction of the cells' solid parts.
//!
//! Next to an embedded body the volume fraction `c` of a cell is that of the whole
//! cell: the fluid part carries the liquid that the fluxes brought in, the solid part a
//! *ghost* fraction that only the stencils read (Youngs normals, height functions,
//! densities). The ghost fraction is what sets the contact angle, as the ghost rows do
//! on domain walls (Afkhami & Bussmann, Int. J. Numer. Meth. Fluids 57, 2008).
//!
//! Each step, for every cell with a solid part within [`BAND`](crate::bodies::wetting_band::BAND) cells of the surface,
//! the ghost fraction is the (multilinearly interpolated) fraction at the mirror
//! point of the solid part's centroid x (level phi < 0) across the surface, shifted
//! along the wall:
//!
//!   c_ghost(x) = c(x - 2 phi n_s - 2 |phi| cot(theta) t),
//!
//! with n_s the unit surface normal (into the fluid), theta the body's contact angle
//! (through the liquid) and t the unit tangent along the wall of the interface normal
//! (out of the liquid) of the nearest interfacial cell that touches the wall (centre
//! within [`NEAR_WALL`](crate::bodies::wetting_band::NEAR_WALL) h of the surface, mostly fluid); without one the shift is
//! dropped (a bath, dry gas). Why a shifted mirror: if the interface leaves the wall
//! as x_t(y) = x0 + s y + k y^2 / 2 (y the distance from the wall, s = -cot(theta) its
//! tangential slope there), the ghost interface is x_t(y) - 2 y s at depth y, which
//! is the interface continued into the solid to second order, so the heights through
//! the ghosts keep the curvature of the wall row. (A plane at the angle through the
//! contact point, tried first, continues it only to first order: on a wall row cut at
//! a tenth of a cell the curvature there came out 40 % low and a 90 degree drop spread
//! to 88 degrees.) At 90 degrees on a grid-aligned wall this is the mirror of the
//! domain walls ([`crate::interface::tension`]).
//!
//! Small cut cells (fluid fraction below [`SMALL`](crate::bodies::wetting_band::SMALL)) need one more step: the faces
//! along the wall mostly have their centres inside the body and carry no flux, so the
//! liquid in the cell's fluid part would stay where it started and pin the contact
//! line there (a 60 degree drop started at 90 stayed near 85 degrees with a wall row
//! cut to 0.23). Their fluid part takes the liquid that the interface near the
//! neighbour along the normal, continued down to the small cell's height at the angle,
//! leaves in it, and that neighbour gives or takes the liquid this moves (clamped to
//! what it holds). The interface is found as a position along its normal's largest
//! axis in the resolved cells near the sample point, a cut cell's from its open part's
//! volume profile, and turned into the small cell's fraction through the small cell's
//! own profile (`interface_height`, `Embedded::open_fraction_below`): a sliver of
//! open volume wholly above a flat surface then takes no liquid, and one below it is
//! full. (Taking the neighbour row's fraction itself, as first built, put the row's
//! liquid into such slivers, and a still tank with a body piercing its surface by a
//! cell stirred.) Where no resolved interface is near, the fraction of the open parts
//! there is taken. Both read the open parts' fractions, not the whole cells': those
//! carry the ghost liquid, which continues a flat surface into a curved solid only
//! approximately, and moved liquid between the cut cells of a floating ball at rest.
//!
//! The solid parts are kept in [`crate::interface::vof::Vof::solid_part`] (as fractions of the
//! whole cell) and left out of [`crate::interface::vof::Vof::volume`]; the small-cell exchange
//! moves liquid between neighbours only, so the liquid volume stays conserved to
//! round-off.

use crate::bodies::cut_cells::Embedded;
use crate::bodies::wetting_band::{beyond_index, beyond_len, centre, dot, unit};
use crate::grid::Grid;
use crate::interface::vof::Vof;
use rayon::prelude::*;

/// Search radius for that cell [cells, Chebyshev].
const RADIUS: isize = 3;

/// Refreshes the solid parts of the cells in the bodies' wetting band for their
/// contact angles `e.contact_angle` (see the module documentation). The first call
/// (from `Solver::set_embedded` or `set_two_phase`, whichever comes second) splits
/// each cut cell's fraction c into a fluid part cs c and a solid part (1 - cs) c.
pub fn refresh(grid: &Grid, e: &Embedded, vof: &mut Vof) {
    refresh_with(grid, e, vof, &mut WettingScratch::default());
}

/// A near-wall cell's contact line: the unit tangent along the wall and the body.
/// None: no contact line in that cell.
type Tangent = Option<([f64; 3], usize)>;

/// The refresh's vectors, kept between calls by the solver (it refreshes twice per
/// step); contents unspecified.
#[derive(Debug, Default)]
pub(crate) struct WettingScratch {
    c0: Vec<f64>,
    /// Per cell: its contact line's tangent ([`Tangent`]).
    tangents: Vec<Tangent>,
    /// Per band cell: (cell, new solid part), None where it is left as it is.
    updates: Vec<Option<(usize, f64)>>,
    moves: Vec<(usize, usize, f64)>,
    /// The fraction of each cell's open part (the whole cell's where it has none).
    open_part: Vec<f64>,
    /// The neighbourhood within RADIUS, nearest first (see `nearest_contact`).
    offsets: Vec<[isize; 3]>,
    /// Per cell: whether a contact line's cell lies within RADIUS (Chebyshev), and the
    /// dilation's intermediate.
    near_contact: Vec<bool>,
    dilated: Vec<bool>,
    /// Per cell of the band's continuation beyond the sides: its new value, None where
    /// it keeps its last.
    outside: Vec<Option<(usize, f64)>>,
}

/// `out[q]`: whether `mark` holds at a cell within `r` cells of q along every axis (z only
/// in 3-D): a box dilation, done axis by axis (`tmp` holds the passes in between).
fn dilate(
    grid: &Grid,
    r: isize,
    mark: impl Fn(usize) -> bool + Sync,
    out: &mut Vec<bool>,
    tmp: &mut Vec<bool>,
) {
    let n = [grid.nx, grid.ny, grid.nz];
    let stride = [1, grid.nx, grid.nx * grid.ny];
    let chunk = crate::solve::par::min_rows(grid.nx) * grid.nx;
    fill_cells(out, grid.cells(), chunk, mark);
    let axes = if grid.is_2d() { 2 } else { 3 };
    for a in 0..axes {
        std::mem::swap(out, tmp);
        let tmp = &*tmp;
        fill_cells(out, grid.cells(), chunk, |id| {
            let x = (id / stride[a]) % n[a];
            let lo = x.saturating_sub(r as usize);
            let hi = (x + r as usize).min(n[a] - 1);
            (lo..=hi).any(|y| tmp[id - x * stride[a] + y * stride[a]])
        });
    }
}

/// `out` = f(id) for the ids 0..cells, in parallel blocks of `chunk` cells (each
/// value on its own).
fn fill_cells(out: &mut Vec<bool>, cells: usize, chunk: usize, f: impl Fn(usize) -> bool + Sync) {
    out.clear();
    out.resize(cells, false);
    out.par_chunks_mut(chunk).enumerate().for_each(|(k, part)| {
        for (o, v) in part.iter_mut().enumerate() {
            *v = f(k * chunk + o);
        }
    });
}

/// The offsets of the (2 RADIUS + 1)^d neighbourhood sorted by distance, those at the
/// same distance in the order of a loop over dk, dj, di (the stable sort keeps it):
/// the first offset that hits is the nearest, and among equally near ones the first
/// of that loop.
fn offsets_by_distance(two_d: bool, out: &mut Vec<[isize; 3]>) {
    out.clear();
    let rz = if two_d { 0 } else { RADIUS };
    for dk in -rz..=rz {
        for dj in -RADIUS..=RADIUS {
            for di in -RADIUS..=RADIUS {
                out.push([di, dj, dk]);
            }
        }
    }
    out.sort_by_key(|d| d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

/// [`refresh`] with the vectors of `sc` (no allocation once they are sized).
pub(crate) fn refresh_with(grid: &Grid, e: &Embedded, vof: &mut Vof, sc: &mut WettingScratch) {
    let band = &e.wetting;
    let theta = &e.contact_angle;
    let h = grid.h;
    let two_d = grid.is_2d();
    let d = if two_d { 2 } else { 3 };
    if vof.solid_part.len() != vof.c.len() {
        vof.solid_part = vof
            .c
            .iter()
            .zip(&e.fractions.cell)
            .map(|(c, cs)| (1.0 - cs) * c)
            .collect();
    }
    let WettingScratch {
        c0,
        tangents,
        updates,
        moves,
        offsets,
        open_part,
        near_contact,
        dilated,
        outside,
    } = sc;
    let (rz, side) = (if two_d { 0 } else { RADIUS }, 2 * RADIUS + 1);
    if offsets.len() != (side * side * (2 * rz + 1)) as usize {
        offsets_by_distance(two_d, offsets);
    }
    let offsets = &*offsets;
    c0.clear();
    c0.extend_from_slice(&vof.c);
    let c0 = &*c0;
    if vof.outside.is_empty() && !(band.outside.is_empty() && band.outside_far.is_empty()) {
        // the first refresh: the band's continuation beyond the sides starts as the
        // start's fractions mirrored there (a flat start's own values), as a grid
        // holding those cells would start them; the far solid means nothing
        let mut beyond = vec![f64::INFINITY; beyond_len(grid)];
        for &(q, _, _) in &band.outside {
            if let Some(i) = beyond_index(grid, q) {
                beyond[i] = vof.at(c0, q);
            }
        }
        for &q in &band.outside_far {
            if let Some(i) = beyond_index(grid, q) {
                beyond[i] = f64::NAN;
            }
        }
        vof.outside = beyond;
    }
    // (vof.c equals c0 until the updates at the end)
    let fluid_part = |id: usize| -> Option<f64> {
        let cs = e.fractions.cell[id];
        (cs >= 0.5).then(|| vof.fluid_part_fraction(id, cs))
    };
    let n = [grid.nx as isize, grid.ny as isize, grid.nz as isize];
    let index = |p: [isize; 3]| -> Option<usize> {
        (0..3)
            .all(|a| p[a] >= 0 && p[a] < n[a])
            .then(|| grid.c(p[0] as usize, p[1] as usize, p[2] as usize))
    };
    let unflat = |id: usize| -> [isize; 3] {
        let nx = grid.nx;
        let ny = grid.ny;
        [
            (id % nx) as isize,
            ((id / nx) % ny) as isize,
            (id / (nx * ny)) as isize,
        ]
    };
    // Per interfacial near-wall cell: the unit tangent t along the wall (the part of its
    // Youngs normal, out of the liquid, tangent to the wall) and the body of that wall;
    // None: no contact line in that cell. Every cell at once, in parallel (each reads
    // only the fractions of the start).
    let tangent_of = |id: usize| -> Tangent {
        if !band.near_wall[id] {
            return None;
        }
        let cf = fluid_part(id)?;
        if !(1e-6..=1.0 - 1e-6).contains(&cf) {
            return None;
        }
        let ii = unflat(id);
        let ni = unit(vof.normal(c0, ii))?;
        let xc = centre(grid, [ii[0] as usize, ii[1] as usize, ii[2] as usize]);
        let (_, b) = e.nearest(xc);
        let ns = unit(e.bodies[b].shape.gradient(xc, two_d, h))?;
        let nn = dot(ni, ns);
        let t = unit([ni[0] - nn * ns[0], ni[1] - nn * ns[1], ni[2] - nn * ns[2]])?;
        // an interface nearly parallel to the wall has no contact line here
        (dot(ni, t) >= 0.1).then_some((t, b))
    };
    tangents.clear();
    tangents.resize(grid.cells(), None);
    let chunk = crate::solve::par::min_rows(grid.nx) * grid.nx;
    tangents
        .par_chunks_mut(chunk)
        .enumerate()
        .for_each(|(k, part)| {
            for (o, t) in part.iter_mut().enumerate() {
                *t = tangent_of(k * chunk + o);
            }
        });
    let tangents = &*tangents;
    dilate(
        grid,
        RADIUS,
        |id| tangents[id].is_some(),
        near_contact,
        dilated,
    );
    let near_contact = &*near_contact;
    // the tangent and body of the nearest interfacial near-wall cell within RADIUS
    // (nearest first: the first hit is the one a full scan keeping the strictly nearer
    // would keep; most band cells have none near, which the dilated mask tells at once)
    let nearest_contact = |ii: [isize; 3]| -> Tangent {
        let id = index(ii)?;
        if !near_contact[id] {
            return None;
        }
        offsets.iter().find_map(|d| {
            let q = index([ii[0] + d[0], ii[1] + d[1], ii[2] + d[2]])?;
            tangents[q]
        })
    };
    // the band cells' new solid parts, in the band's order (None: left as it is)
    let solid_part_of = |&(id, cs, b, lev): &(usize, f64, usize, f64)| -> Option<f64> {
        let ii = unflat(id);
        let xx = centre(grid, [ii[0] as usize, ii[1] as usize, ii[2] as usize]);
        let contact = nearest_contact(ii);
        let ns = unit(e.bodies[b].shape.gradient(xx, two_d, h))?;
        // the solid part's centroid (the cell centre, or in a cut cell the flat-wall
        // estimate (1 - cs) h / 2 below the surface) and its level phi <= 0
        let phi = if cs > 0.0 { -0.5 * (1.0 - cs) * h } else { lev };
        // its mirror point across the surface, shifted along it by -2 |phi| cot(theta) t
        let mut xm = xx;
        for a in 0..d {
            xm[a] -= (lev + phi) * ns[a];
        }
        if let Some((t, bi)) = contact {
            let cot = theta[bi].cos() / theta[bi].sin();
            for a in 0..d {
                xm[a] -= 2.0 * phi.abs() * cot * t[a];
            }
        }
        Some((1.0 - cs) * interpolate_band(grid, vof, c0, &band.defined, xm)?)
    };
    updates.clear();
    updates.resize(band.cells.len(), None);
    // (band cells per task: each does a neighbourhood search and an interpolation, far
    // more than a grid loop's cell)
    let bchunk = 1024;
    updates
        .par_chunks_mut(bchunk)
        .zip(band.cells.par_chunks(bchunk))
        .for_each(|(out, cells)| {
            for (o, cell) in out.iter_mut().zip(cells) {
                *o = solid_part_of(cell).map(|part| (cell.0, part));
            }
        });
    // Small cut cells: their faces along the wall mostly lie inside the body and carry
    // no flux, so their liquid would stay where it started and pin the contact line.
    // Their fluid part takes the fraction of the neighbour row continued to the
    // cell's height at the angle (the row sampled shifted by dy cot(theta) along the
    // wall), and the neighbour takes up the liquid this adds or removes (clamped to
    // [0, 1]; what does not fit stays): conservative.
    moves.clear();
    // (the open parts' fractions: the whole cells' would carry their ghost liquid,
    // which continues the surface into the solid only approximately, into the target)
    open_part.clear();
    if !band.merge.is_empty() {
        open_part.resize(c0.len(), 0.0);
        open_part
            .par_chunks_mut(chunk)
            .enumerate()
            .for_each(|(k, part)| {
                for (o, f) in part.iter_mut().enumerate() {
                    let id = k * chunk + o;
                    *f = vof.fluid_part_fraction(id, e.fractions.cell[id]);
                }
            });
    }
    let open_part = &*open_part;
    // each pair reads only the start's fractions: all at once, kept in the pairs' order
    let move_of = |&(sm, nb): &(usize, usize)| -> (usize, usize, f64) {
        let (cs_s, cs_n) = (e.fractions.cell[sm], e.fractions.cell[nb]);
        let (is, inb) = (unflat(sm), unflat(nb));
        let xs = centre(grid, [is[0] as usize, is[1] as usize, is[2] as usize]);
        let xn = centre(grid, [inb[0] as usize, inb[1] as usize, inb[2] as usize]);
        // height of the fluid part's centroid and of the neighbour's centre above the wall
        let ys = 0.5 * cs_s * h;
        let yn = e.level(xn);
        // the point of the neighbour's row (its coordinate along the axis joining
        // the two cells) level with the small cell, so that the sample interpolates
        // along the row only and never across an interface parallel to that row
        let mut p = xs;
        for a in 0..d {
            if inb[a] != is[a] {
                p[a] = xn[a];
            }
        }
        if let Some((t, bi)) = nearest_contact(is) {
            let cot = theta[bi].cos() / theta[bi].sin();
            for a in 0..d {
                if inb[a] == is[a] {
                    p[a] -= (yn - ys) * cot * t[a];
                }
            }
        }
        // the interface's position along the normal's axis found near p and carried
        // to the small cell, turned into its open part's fraction through the open
        // part's volume profile; where no resolved interface is near, the row's fraction
        let ni = vof.normal(c0, is);
        let target = interface_height(grid, e, open_part, ni, p)
            .and_then(|(axis, from_low, at_p)| {
                // a crossing interface is carried along with the angle's shift; one
                // parallel to the merge axis's layer keeps its height
                let carried = if inb[axis] != is[axis] {
                    at_p
                } else {
                    at_p + xs[axis] - p[axis]
                };
                let below = e.open_fraction_below(sm, axis, carried)?;
                Some(if from_low { below } else { 1.0 - below })
            })
            .unwrap_or_else(|| interpolate(grid, vof, open_part, p));
        let old = c0[sm] - vof.solid_part[sm];
        // liquid (as a fraction of a cell) moved from the neighbour into the small cell
        let want = cs_s * target - old;
        let room = if want > 0.0 {
            (c0[nb] - vof.solid_part[nb]).max(0.0)
        } else {
            (cs_n - (c0[nb] - vof.solid_part[nb])).max(0.0)
        };
        let dv = want.clamp(-room, room);
        (sm, nb, dv)
    };
    band.merge.par_iter().map(move_of).collect_into_vec(moves);
    // the band continued beyond the domain's sides (wholly solid cells, read by the
    // height functions on wall sides): the same shifted mirror, from the start's
    // fractions; the contact's tangent from the nearest near-wall cell in the grid
    // (none within RADIUS unless the grid cell nearest to it has one: clamping brings
    // it closer to every cell of the grid)
    let outside_of = |&(q, b, lev): &([isize; 3], usize, f64)| -> Option<(usize, f64)> {
        let mut xx = [0.0; 3];
        for a in 0..d {
            xx[a] = grid.origin[a] + (q[a] as f64 + 0.5) * h;
        }
        let ns = unit(e.bodies[b].shape.gradient(xx, two_d, h))?;
        let mut xm = xx;
        for a in 0..d {
            xm[a] -= 2.0 * lev * ns[a];
        }
        let nearest_in = index([0, 1, 2].map(|a| q[a].clamp(0, n[a] - 1)))?;
        let contact = if near_contact[nearest_in] {
            offsets.iter().find_map(|o| {
                let c = index([q[0] + o[0], q[1] + o[1], q[2] + o[2]])?;
                tangents[c]
            })
        } else {
            None
        };
        if let Some((t, bi)) = contact {
            let cot = theta[bi].cos() / theta[bi].sin();
            for a in 0..d {
                xm[a] -= 2.0 * lev.abs() * cot * t[a];
            }
        }
        Some((
            beyond_index(grid, q)?,
            interpolate_band(grid, vof, c0, &band.defined, xm)?,
        ))
    };
    band.outside
        .par_iter()
        .map(outside_of)
        .collect_into_vec(outside);
    for &(i, v) in outside.iter().flatten() {
        vof.outside[i] = v;
    }
    for &(id, part) in updates.iter().flatten() {
        vof.c[id] += part - vof.solid_part[id];
        vof.solid_part[id] = part;
    }
    for &(sm, nb, dv) in moves.iter() {
        vof.c[sm] += dv;
        vof.c[nb] -= dv;
    }
}

/// Rings of columns [`interface_height`] searches beyond the columns around its point.
const HEIGHT_RINGS: isize = 2;

/// The interface's position along the largest axis d of the normal `n` (out of the
/// liquid) near the point x \[m\], with that axis and whether the liquid lies on its low
/// side. Sampled in the cells within one cell of x along d whose open parts are
/// interfacial and at least [`SMALL`](crate::bodies::wetting_band::SMALL) of the cell
/// (small cut cells are what the exchange sets), weighted by f (1 - f) (f the open
/// part's liquid fraction, as the body force's potentials are: a nearly full or empty
/// cell's position is continuous in its fraction, and round-off liquid in a gas cell
/// does not count): first in the columns around x with the multilinear weights of x's
/// position across d, and where none of those holds the interface (the surface crosses
/// the small cell itself), in the rings of columns up to [`HEIGHT_RINGS`] cells
/// around, nearest ring first. A cut cell's position comes from its open part's volume
/// profile, so along a flat surface every cell of a row gives the same one. None
/// where no such cell is near.
fn interface_height(
    grid: &Grid,
    e: &Embedded,
    open_part: &[f64],
    n: [f64; 3],
    x: [f64; 3],
) -> Option<(usize, bool, f64)> {
    let dims = if grid.is_2d() { 2 } else { 3 };
    let d = (0..dims).fold(0, |b, a| if n[a].abs() > n[b].abs() { a } else { b });
    if n[d] == 0.0 {
        return None;
    }
    let from_low = n[d] > 0.0;
    let h = grid.h;
    let cells = [grid.nx as isize, grid.ny as isize, grid.nz as isize];
    let pos = |a: usize| (x[a] - grid.origin[a]) / h;
    // the row of x along d, and the column's position across it
    let row = pos(d).floor() as isize;
    let (i0, w) = stencil(grid, x, dims);
    let near = [0, 1, 2].map(|a| if a < dims { pos(a).floor() as isize } else { 0 });
    // the f (1 - f)-weighted position of the interfacial cells of one column
    let column = |q: [isize; 3], wt: f64, sum: &mut f64, weight: &mut f64| {
        for r in row - 1..=row + 1 {
            let mut q = q;
            q[d] = r;
            if (0..dims).any(|a| q[a] < 0 || q[a] >= cells[a]) {
                continue;
            }
            let id = grid.c(q[0] as usize, q[1] as usize, q[2] as usize);
            let open = e.fractions.cell[id];
            let f = open_part[id];
            if open < crate::bodies::wetting_band::SMALL || !(f > 0.0 && f < 1.0) {
                continue;
            }
            let offset = if open < 1.0 {
                match e.open_height(id, d, from_low, f) {
                    Some(y) => y,
                    None => continue,
                }
            } else if from_low {
                f - 0.5
            } else {
                0.5 - f
            };
            let centre = grid.origin[d] + (r as f64 + 0.5) * h;
            let wf = wt * f * (1.0 - f);
            *sum += wf * (centre + offset * h);
            *weight += wf;
        }
    };
    let (mut sum, mut weight) = (0.0, 0.0);
    for m in (0..(1usize << dims)).filter(|m| (m >> d) & 1 == 0) {
        let (q, wt) = corner(i0, w, m, dims, Some(d));
        if wt != 0.0 {
            column(q, wt, &mut sum, &mut weight);
        }
    }
    // the axes across d (the second only in 3-D)
    let t0 = usize::from(d == 0);
    let t1 = (dims == 3).then(|| 3 - d - t0);
    for ring in 1..=HEIGHT_RINGS {
        if weight > 0.0 {
            break;
        }
        let span = if t1.is_some() { ring } else { 0 };
        for o0 in -ring..=ring {
            for o1 in -span..=span {
                if o0.abs().max(o1.abs()) != ring {
                    continue;
                }
                let mut q = near;
                q[t0] += o0;
                if let Some(t1) = t1 {
                    q[t1] += o1;
                }
                column(q, 1.0, &mut sum, &mut weight);
            }
        }
    }
    (weight > 0.0).then(|| (d, from_low, sum / weight))
}

/// Multilinear interpolation of the fractions `c` at x (ghosts beyond the domain).
fn interpolate(grid: &Grid, vof: &Vof, c: &[f64], x: [f64; 3]) -> f64 {
    let d = if grid.is_2d() { 2 } else { 3 };
    let (i0, w) = stencil(grid, x, d);
    let mut v = 0.0;
    for m in 0..(1usize << d) {
        let (q, wt) = corner(i0, w, m, d, None);
        if wt != 0.0 {
            v += wt * vof.at(c, q);
        }
    }
    v.clamp(0.0, 1.0)
}

/// [`interpolate`] for the band's ghost liquid: the corners whose fraction means
/// nothing (wholly solid cells beyond any body's band, in the grid or beyond its
/// sides, [`crate::bodies::wetting_band::WettingBand::defined`]) are left out and the
/// weights of the others renormalised; cells beyond a side in a body read the band's
/// continuation (`Vof::outside`), so that the value does not depend on how much solid
/// the grid holds. None: no corner means anything (the solid part is kept).
fn interpolate_band(
    grid: &Grid,
    vof: &Vof,
    c: &[f64],
    defined: &[bool],
    x: [f64; 3],
) -> Option<f64> {
    let d = if grid.is_2d() { 2 } else { 3 };
    let (i0, w) = stencil(grid, x, d);
    let n = [grid.nx as isize, grid.ny as isize, grid.nz as isize];
    let (mut v, mut wsum) = (0.0, 0.0);
    for m in 0..(1usize << d) {
        let (q, wt) = corner(i0, w, m, d, None);
        if wt == 0.0 {
            continue;
        }
        let value = if (0..3).all(|a| q[a] >= 0 && q[a] < n[a]) {
            let id = grid.c(q[0] as usize, q[1] as usize, q[2] as usize);
            defined[id].then(|| c[id])
        } else {
            match beyond_index(grid, q).and_then(|i| vof.outside.get(i)) {
                Some(o) if o.is_finite() => Some(*o),
                Some(o) if o.is_nan() => None,
                _ => Some(vof.at(c, q)),
            }
        };
        if let Some(value) = value {
            v += wt * value;
            wsum += wt;
        }
    }
    (wsum > 1e-9).then(|| (v / wsum).clamp(0.0, 1.0))
}

/// The multilinear stencil of x \[m\] over the axes below `dims`: its lower corner cell
/// and x's fractional position from that cell's centre along each axis.
fn stencil(grid: &Grid, x: [f64; 3], dims: usize) -> ([isize; 3], [f64; 3]) {
    let mut i0 = [0isize; 3];
    let mut w = [0.0; 3];
    for a in 0..dims {
        let q = (x[a] - grid.origin[a]) / grid.h - 0.5;
        i0[a] = q.floor() as isize;
        w[a] = q - i0[a] as f64;
    }
    (i0, w)
}

/// Corner `m` (bit a: the upper cell along axis a) of the multilinear stencil whose
/// lower corner is `i0` and whose fractional positions are `w`, over the axes below
/// `dims` except `skip`: the cell and its weight.
fn corner(
    i0: [isize; 3],
    w: [f64; 3],
    m: usize,
    dims: usize,
    skip: Option<usize>,
) -> ([isize; 3], f64) {
    let mut q = i0;
    let mut wt = 1.0;
    for a in (0..dims).filter(|&a| Some(a) != skip) {
        if (m >> a) & 1 == 1 {
            q[a] += 1;
            wt *= w[a];
        } else {
            wt *= 1.0 - w[a];
        }
    }
    (q, wt)
}

#[cfg(test)]
mod tests {
    use crate::bodies::shapes::Shape;
    use crate::bodies::Body;
    use crate::cases::interfacial::{sessile_drop_embedded, EmbeddedWall};

    #[test]
    fn ninety_degrees_on_a_cut_wall_keeps_the_half_disc() {
        // the wall row is cut 0.38 h up; a plane through the contact point (first
        // order) spread this drop to 88.4 degrees by t = 0.5
        let r = sessile_drop_embedded(90.0, 90.0, EmbeddedWall::Flat, 32, 0.5).unwrap();
        assert!((r.apparent_angle - 90.0).abs() < 1.0, "{r:?}");
        assert!(r.volume_drift.abs() < 1e-12, "{r:?}");
    }

    #[test]
    fn the_angle_sets_the_equilibrium_cap() {
        let r = sessile_drop_embedded(120.0, 90.0, EmbeddedWall::Flat, 32, 3.0).unwrap();
        assert!((r.apparent_angle - 120.0).abs() < 1.0, "{r:?}");
        assert!(r.volume_drift.abs() < 1e-12, "{r:?}");
    }

    /// A 2-D box of 8 x 8 cells of 0.125 with no-slip walls, one fluid (rho 1, mu 0.1).
    fn walled_box() -> (crate::grid::Grid, crate::ns::Fluid, crate::ns::Solver) {
        let g = crate::grid::Grid::new_2d(8, 8, 0.125);
        let wall = crate::grid::bc::Bc::Wall { velocity: [0.0; 3] };
        let fluid = crate::ns::Fluid { rho: 1.0, mu: 0.1 };
        (g, fluid, crate::ns::Solver::new(g, [wall; 6], fluid))
    }

    #[test]
    fn the_open_part_excess_reads_a_cut_cells_liquid_beyond_its_open_volume() {
        let (g, fluid, mut s) = walled_box();
        // a floor 0.3 cells into row 2, under liquid up to 0.6
        s.set_two_phase(
            crate::interface::vof::Vof::fill(&g, 4, &|x| x[1] < 0.6),
            fluid,
            fluid,
        );
        s.set_embedded(
            vec![Body {
                shape: Shape::Box {
                    lo: [-1.0, -1.0, -1.0],
                    hi: [2.0, 0.2875, 1.0],
                },
                velocity: [0.0; 3],
            }],
            3,
        );
        assert!(s.open_part_excess().0 < 1e-12, "{:?}", s.open_part_excess());
        let id = g.c(3, 2, 0);
        let open = s.embedded.as_ref().unwrap().fractions.cell[id];
        assert!((open - 0.7).abs() < 1e-9, "{open}");
        let tp = s.two_phase.as_mut().unwrap();
        let liquid = tp.vof.c[id] - tp.vof.solid_part[id];
        assert!(
            (liquid - open).abs() < 1e-12,
            "a full open part: {liquid} of {open}"
        );
        tp.vof.c[id] += 0.1;
        let (over, at) = s.open_part_excess();
        assert!((over - 0.1).abs() < 1e-12 && at == id, "{over} at {at}");
        let tp = s.two_phase.as_mut().unwrap();
        tp.vof.c[id] -= 0.1 + open + 0.05;
        let (over, at) = s.open_part_excess();
        assert!((over - 0.05).abs() < 1e-12 && at == id, "{over} at {at}");
    }

    #[test]
    fn bad_angles_and_bodies_are_refused() {
        let (_, _, mut s) = walled_box();
        assert!(s.set_body_contact_angle(0, 60.0).is_err(), "no bodies yet");
        s.set_embedded(
            vec![Body {
                shape: Shape::Sphere {
                    centre: [0.5, 0.5, 0.0],
                    radius: 0.2,
                },
                velocity: [0.0; 3],
            }],
            3,
        );
        assert!(s.set_body_contact_angle(1, 60.0).is_err());
        assert!(s.set_body_contact_angle(0, 0.0).is_err());
        assert!(s.set_body_contact_angle(0, 180.0).is_err());
        assert!(s.set_body_contact_angle(0, f64::NAN).is_err());
        assert!(s.set_body_contact_angle(0, 45.0).is_ok());
    }
}
