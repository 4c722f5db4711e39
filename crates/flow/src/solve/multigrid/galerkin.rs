//! Variational (Galerkin) coarse operators for the multigrid of [`crate::solve::multigrid`].
//!
//! A coarse level's operator is A_c = P^T A_f P / V, with P the prolongation of the
//! V-cycle (operator-dependent, tensor product of two-point weights per direction) and
//! V = 2^d the number of children. With the restriction P^T / V of the symmetric
//! V-cycle this makes the coarse correction the A-orthogonal projection of the error
//! onto the range of P: the coarse level then sees a density jump exactly where the
//! fine level has it, which a rediscretised coarse coefficient only approximates.
//! Measured in session 5: a two-grid cycle with an exact Galerkin coarse solve cuts
//! the residual of the density-ratio-1000 sphere by 15.5 / 14.1 per cycle at 32 / 64^3,
//! against 10.8 / 7.8 with an exact rediscretised coarse solve.
//!
//! Each fine cell interpolates from two coarse cells per direction (its own and the
//! nearer neighbour), so a coarse basis function covers four fine cells per direction
//! and P^T A P couples coarse cells up to two apart: a (2w + 1)^d stencil with w = 2
//! along every coarsened axis (125 entries in 3-D, 25 in 2-D). The closure holds: the
//! Galerkin product of such a stencil with the same kind of P again reaches two cells.
//!
//! Smoothing on these levels is Gauss-Seidel in 3^d colours (cells of one colour are
//! three apart along some axis, so no two of them are coupled); each colour is updated
//! from a copy, which keeps the result deterministic even where a periodic axis whose
//! length is not a multiple of three brings two cells of one colour together.

use super::level::{cidx, Level};
use crate::grid::bc::Side;
use crate::solve::par::{min_rows, ColourView, Values};
use rayon::prelude::*;

/// The full (2w+1)^d layout of stencil offsets, w = 2 on coarsened axes.
#[derive(Debug, Clone, Copy)]
struct Layout {
    w: [usize; 3],
    span: [usize; 3],
}

impl Layout {
    fn new(n: [usize; 3]) -> Self {
        Self::with_half_width(n, 2)
    }
    fn with_half_width(n: [usize; 3], half: usize) -> Self {
        let w = [0, 1, 2].map(|a| if n[a] > 1 { half } else { 0 });
        Self {
            w,
            span: w.map(|x| 2 * x + 1),
        }
    }
    fn size(&self) -> usize {
        self.span[0] * self.span[1] * self.span[2]
    }
    /// Entry of offset `o`, None when a component lies beyond the half-width.
    #[inline]
    fn entry(&self, o: [isize; 3]) -> Option<usize> {
        let mut e = [0usize; 3];
        for a in 0..3 {
            let v = o[a] + self.w[a] as isize;
            if v < 0 || v >= self.span[a] as isize {
                return None;
            }
            e[a] = v as usize;
        }
        Some(e[0] + self.span[0] * (e[1] + self.span[1] * e[2]))
    }
    #[inline]
    fn offset(&self, e: usize) -> [isize; 3] {
        [
            (e % self.span[0]) as isize - self.w[0] as isize,
            ((e / self.span[0]) % self.span[1]) as isize - self.w[1] as isize,
            (e / (self.span[0] * self.span[1])) as isize - self.w[2] as isize,
        ]
    }
}

/// A cell-centred operator stored as a list of stencil offsets (at most two cells
/// along each axis) with one coefficient per offset and cell.
#[derive(Debug, Clone)]
pub struct Stencil {
    /// Cells per direction.
    pub n: [usize; 3],
    /// Periodic axes.
    per: [bool; 3],
    /// Offsets of the entries (those that are nonzero in some cell).
    offsets: Vec<[isize; 3]>,
    /// Linear index offset of every entry (valid away from the boundary).
    lin: Vec<isize>,
    /// Largest |offset| per axis, for the interior test.
    reach: [usize; 3],
    /// Coefficients, `offsets.len()` per cell.
    a: Vec<f64>,
    /// Inverse of the diagonal, 0 where the diagonal is not positive (empty rows).
    inv_d: Vec<f64>,
    /// Whether the 3^d colouring separates every coupled pair (false only on a
    /// periodic axis whose length is not a multiple of three).
    proper: bool,
}

impl Stencil {
    /// Keeps the entries of the full layout that are nonzero in some cell.
    fn compact(n: [usize; 3], per: [bool; 3], lay: Layout, full: &[f64]) -> Self {
        let m = lay.size();
        let cells = n[0] * n[1] * n[2];
        let centre = lay.entry([0, 0, 0]).unwrap_or(0);
        let keep: Vec<usize> = (0..m)
            .filter(|&e| e == centre || (0..cells).any(|c| full[c * m + e] != 0.0))
            .collect();
        let offsets: Vec<[isize; 3]> = keep.iter().map(|&e| lay.offset(e)).collect();
        let lin = offsets
            .iter()
            .map(|o| o[0] + n[0] as isize * (o[1] + n[1] as isize * o[2]))
            .collect();
        let mut reach = [0usize; 3];
        for o in &offsets {
            for a in 0..3 {
                reach[a] = reach[a].max(o[a].unsigned_abs());
            }
        }
        let len = keep.len();
        let mut a = vec![0.0; cells * len];
        a.par_chunks_mut(len)
            .zip(full.par_chunks(m))
            .for_each(|(dst, src)| {
                for (d, &e) in dst.iter_mut().zip(&keep) {
                    *d = src[e];
                }
            });
        let ci = keep.iter().position(|&e| e == centre).unwrap_or(0);
        let inv_d = a
            .chunks(len)
            .map(|row| if row[ci] > 0.0 { 1.0 / row[ci] } else { 0.0 })
            .collect();
        let proper = (0..3).all(|a| !per[a] || n[a] == 1 || n[a].is_multiple_of(3));
        Self {
            n,
            per,
            offsets,
            lin,
            reach,
            a,
            inv_d,
            proper,
        }
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Stored entries per cell.
    pub fn entries(&self) -> usize {
        self.offsets.len()
    }

    /// Indices of the neighbour of cell `idx` at offset `o`, wrapped on periodic axes,
    /// None outside.
    #[inline]
    fn neighbour_at(&self, idx: [usize; 3], o: [isize; 3]) -> Option<[usize; 3]> {
        let mut q = [0usize; 3];
        for a in 0..3 {
            let m = self.n[a] as isize;
            let mut v = idx[a] as isize + o[a];
            if v < 0 || v >= m {
                if !self.per[a] {
                    return None;
                }
                v = v.rem_euclid(m);
            }
            q[a] = v as usize;
        }
        Some(q)
    }

    /// Linear index of [`Stencil::neighbour_at`].
    #[inline]
    fn neighbour(&self, idx: [usize; 3], o: [isize; 3]) -> Option<usize> {
        self.neighbour_at(idx, o)
            .map(|q| cidx(&self.n, q[0], q[1], q[2]))
    }

    /// (A x)_c at cell c = idx.
    #[inline]
    fn row_dot<V: Values + ?Sized>(&self, x: &V, idx: [usize; 3], c: usize) -> f64 {
        let len = self.offsets.len();
        let row = &self.a[c * len..(c + 1) * len];
        if (0..3).all(|a| idx[a] >= self.reach[a] && idx[a] + self.reach[a] < self.n[a]) {
            row.iter()
                .zip(&self.lin)
                .map(|(v, &o)| v * x.at((c as isize + o) as usize))
                .sum()
        } else if !self.per.contains(&true) {
            // near a wall: entries reaching outside are zero (no fine coupling there)
            let mut s = 0.0;
            for ((v, &o), &l) in row.iter().zip(&self.offsets).zip(&self.lin) {
                let inside = (0..3).all(|a| {
                    let q = idx[a] as isize + o[a];
                    q >= 0 && q < self.n[a] as isize
                });
                if inside {
                    s += v * x.at((c as isize + l) as usize);
                }
            }
            s
        } else {
            let mut s = 0.0;
            for (v, &o) in row.iter().zip(&self.offsets) {
                if let Some(q) = self.neighbour(idx, o) {
                    s += v * x.at(q);
                }
            }
            s
        }
    }

    /// out_c = f(c, (A x)_c) for every cell, in parallel over rows.
    fn map_rows(&self, x: &[f64], out: &mut [f64], f: impl Fn(usize, f64) -> f64 + Sync) {
        let n = self.n;
        let row_body = |row: usize, o: &mut [f64]| {
            let (j, k) = (row % n[1], row / n[1]);
            for (i, v) in o.iter_mut().enumerate() {
                let c = cidx(&n, i, j, k);
                *v = f(c, self.row_dot(x, [i, j, k], c));
            }
        };
        if self.one_task() {
            out.chunks_mut(n[0])
                .enumerate()
                .for_each(|(row, o)| row_body(row, o));
            return;
        }
        out.par_chunks_mut(n[0])
            .with_min_len(self.min_rows())
            .enumerate()
            .for_each(|(row, o)| row_body(row, o));
    }

    /// Whether the level is one parallel task anyway: its loops then run without
    /// rayon's set-up (the coarsest level is swept a hundred times per cycle, 27
    /// colours each; each colour's few cells cost less than starting a parallel loop).
    /// Only the speed differs: within a colour no cell reads another of its colour.
    fn one_task(&self) -> bool {
        self.n[1] * self.n[2] <= self.min_rows()
    }

    /// y = A x.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.map_rows(x, y, |_, ax| ax);
    }

    /// r = b - A x.
    pub fn residual(&self, x: &[f64], b: &[f64], r: &mut [f64]) {
        self.map_rows(x, r, |c, ax| b[c] - ax);
    }

    fn min_rows(&self) -> usize {
        // a row of n0 cells costs about as much as n0 * entries / 7 fine-level cells
        min_rows(self.n[0] * self.offsets.len() / 7)
    }

    /// One multicolour Gauss-Seidel sweep over the 3^d colours, in reverse colour order
    /// when `reverse` (the adjoint sweep, for the symmetric V-cycle). Cells with an
    /// empty row are left alone. `scratch` holds a colour's new values before they are
    /// written back.
    pub fn smooth(&self, x: &mut [f64], b: &[f64], reverse: bool, scratch: &mut Vec<f64>) {
        let n = self.n;
        let span = [0, 1, 2].map(|a| if n[a] > 1 { 3 } else { 1 });
        let colours = span[0] * span[1] * span[2];
        scratch.resize(self.cells(), 0.0);
        let in_colour = |row: usize, cj: usize, ck: usize| {
            (row % n[1]) % span[1] == cj && (row / n[1]) % span[2] == ck
        };
        for step in 0..colours {
            let colour = if reverse { colours - 1 - step } else { step };
            let (ci, cj, ck) = (
                colour % span[0],
                (colour / span[0]) % span[1],
                colour / (span[0] * span[1]),
            );
            if self.proper {
                // no two cells of one colour are coupled: update in place
                // SAFETY: this pass writes only cells of one colour, each from the task
                // that owns its row, and reads only cells of other colours (`proper`).
                let xs = unsafe { ColourView::new(x) };
                let sweep_row = |row: usize| {
                    let (j, k) = (row % n[1], row / n[1]);
                    let mut i = ci;
                    while i < n[0] {
                        let c = cidx(&n, i, j, k);
                        let v = xs.at(c) + (b[c] - self.row_dot(&xs, [i, j, k], c)) * self.inv_d[c];
                        xs.set(c, v);
                        i += span[0];
                    }
                };
                if self.one_task() {
                    (0..n[1] * n[2])
                        .filter(|row| in_colour(*row, cj, ck))
                        .for_each(sweep_row);
                } else {
                    (0..n[1] * n[2])
                        .into_par_iter()
                        .with_min_len(self.min_rows())
                        .filter(|row| in_colour(*row, cj, ck))
                        .for_each(sweep_row);
                }
                continue;
            }
            let xr: &[f64] = x;
            scratch
                .par_chunks_mut(n[0])
                .with_min_len(self.min_rows())
                .enumerate()
                .filter(|(row, _)| in_colour(*row, cj, ck))
                .for_each(|(row, out)| {
                    let (j, k) = (row % n[1], row / n[1]);
                    let mut i = ci;
                    while i < n[0] {
                        let c = cidx(&n, i, j, k);
                        out[i] = xr[c] + (b[c] - self.row_dot(xr, [i, j, k], c)) * self.inv_d[c];
                        i += span[0];
                    }
                });
            x.par_chunks_mut(n[0])
                .zip(scratch.par_chunks(n[0]))
                .enumerate()
                .filter(|(row, _)| in_colour(*row, cj, ck))
                .for_each(|(_, (xo, s))| {
                    let mut i = ci;
                    while i < n[0] {
                        xo[i] = s[i];
                        i += span[0];
                    }
                });
        }
    }
}

/// The prolongation of one level pair as the coarse cells and weights of every fine
/// cell: two (coarse index, weight) pairs per axis, their tensor product being P. The
/// first pair is the fine cell's own coarse cell (index i / 2 on a coarsened axis).
pub trait Interpolation: Sync {
    /// The two (coarse index along axis a, weight) pairs of fine cell `idx`.
    fn weights(&self, a: usize, idx: [usize; 3]) -> [(usize, f64); 2];
}

/// A fine-level operator whose rows the Galerkin product reads.
pub trait Rows: Sync {
    /// Cells per direction.
    fn dims(&self) -> [usize; 3];
    /// Row entries (neighbour's cell indices, coefficient) of cell `idx`, the diagonal
    /// included.
    fn row(&self, idx: [usize; 3], out: &mut Vec<([usize; 3], f64)>);
    /// How many cells a row reaches along an axis (1 for a 7-point operator).
    fn reach(&self) -> usize;
}

impl Rows for Stencil {
    fn dims(&self) -> [usize; 3] {
        self.n
    }
    fn reach(&self) -> usize {
        self.reach.into_iter().max().unwrap_or(0)
    }
    fn row(&self, idx: [usize; 3], out: &mut Vec<([usize; 3], f64)>) {
        out.clear();
        let len = self.offsets.len();
        let c = cidx(&self.n, idx[0], idx[1], idx[2]);
        for (v, &o) in self.a[c * len..(c + 1) * len].iter().zip(&self.offsets) {
            if *v != 0.0 {
                if let Some(q) = self.neighbour_at(idx, o) {
                    out.push((q, *v));
                }
            }
        }
    }
}

/// The two pairs of [`Interpolation::weights`] with a repeated coarse cell (at a
/// boundary) summed into the first and the second's weight zeroed.
#[inline]
fn merged(w: [(usize, f64); 2]) -> [(usize, f64); 2] {
    if w[0].0 == w[1].0 {
        [(w[0].0, w[0].1 + w[1].1), (w[1].0, 0.0)]
    } else {
        w
    }
}

/// Smallest periodic image of a coarse offset along an axis of length m.
#[inline]
fn min_image(d: isize, m: usize, per: bool) -> isize {
    if !per {
        return d;
    }
    let m = m as isize;
    let mut d = d.rem_euclid(m);
    if d > m / 2 {
        d -= m;
    }
    d
}

/// Whether a coarse grid of `nc` cells can carry a Galerkin stencil: along a periodic
/// axis the offsets -2..=2 must name five distinct cells.
pub fn supports(nc: [usize; 3], sides: &[Side; 6]) -> bool {
    (0..3).all(|a| nc[a] == 1 || sides[2 * a] != Side::Periodic || nc[a] >= 5)
}

/// Fine indices along axis a whose interpolation may use coarse index `ic`:
/// 2 ic - 1 ..= 2 ic + 2 (wrapped or clipped), or ic itself on an axis not coarsened.
fn support(a: usize, ic: usize, n: &[usize; 3], r: &[usize; 3], per: &[bool; 3]) -> Vec<usize> {
    if r[a] == 1 {
        return vec![ic];
    }
    let m = n[a] as isize;
    let mut out = Vec::with_capacity(4);
    for d in -1..=2isize {
        let v = 2 * ic as isize + d;
        let v = if per[a] {
            v.rem_euclid(m)
        } else if v < 0 || v >= m {
            continue;
        } else {
            v
        };
        if !out.contains(&(v as usize)) {
            out.push(v as usize);
        }
    }
    out
}

/// Per-axis entry components: (component of the layout index along a, weight) of
/// the two coarse cells of a fine cell, relative to coarse index `base`; None where the
/// offset lies beyond the half-width.
#[inline]
fn components(
    ws: [(usize, f64); 2],
    base: usize,
    a: usize,
    nc: &[usize; 3],
    per: &[bool; 3],
    lay: &Layout,
) -> [(Option<usize>, f64); 2] {
    ws.map(|(c, w)| {
        let o = min_image(c as isize - base as isize, nc[a], per[a]) + lay.w[a] as isize;
        let comp = (o >= 0 && o < lay.span[a] as isize).then_some(o as usize);
        (comp, w)
    })
}

/// A_c = P^T A P / V on the coarse grid of `nc` cells (V = number of children).
///
/// Two stages per slab of coarse cells (one coarse plane normal to z, or to y in 2-D;
/// slabs are built in parallel and each writes only its own rows): first the rows of
/// B = A P of the fine cells in the slab's support planes, each stored relative to the
/// fine cell's own coarse cell (a 7-point row reaches one coarse cell either way, a
/// 125-point row two); then every such fine cell i adds P_iI B_i to the at most four
/// coarse cells I of the slab whose basis covers it. Fine cells are visited in storage
/// order, so the interpolation weights stream through the cache. Measured on one core
/// at 64^3: 0.6 s for level 1 and 0.5 s for level 2 (about 2.4 and 15 microseconds
/// per fine cell); the whole hierarchy costs about one to two solves.
pub fn galerkin<R: Rows, P: Interpolation>(
    fine: &R,
    p: &P,
    nc: [usize; 3],
    sides: &[Side; 6],
) -> Stencil {
    let n = fine.dims();
    let per = [0, 1, 2].map(|a| sides[2 * a] == Side::Periodic);
    let r = [0, 1, 2].map(|a| n[a] / nc[a]);
    let vol = (r[0] * r[1] * r[2]) as f64;
    let lay = Layout::new(nc);
    let m = lay.size();
    let (s0, s01) = (lay.span[0], lay.span[0] * lay.span[1]);
    // B rows relative to the fine cell's own coarse cell: a 7-point row reaches one
    // coarse cell either way, a wider one two
    let bl = Layout::with_half_width(nc, if fine.reach() <= 1 { 1 } else { 2 });
    let bm = bl.size();
    let reach = fine.reach();
    let (b0, b01) = (bl.span[0], bl.span[0] * bl.span[1]);
    // slab axis and the two in-slab axes
    let sa = if n[2] > 1 { 2 } else { 1 };
    let (ua, va) = if sa == 2 { (0, 1) } else { (0, 2) };
    let slab_cells = nc[ua] * nc[va];
    let plane = n[ua] * n[va];
    let own = |a: usize, i: usize| if r[a] == 2 { i >> 1 } else { i };
    // where a B component along a lands in the coarse layout after shifting the
    // centre by d in -1..=1
    let shifted: [[Vec<Option<usize>>; 3]; 3] = [0, 1, 2].map(|a| {
        [-1isize, 0, 1].map(|d| {
            (0..bl.span[a])
                .map(|comp| {
                    let o = comp as isize - bl.w[a] as isize + d;
                    let o = min_image(o, nc[a], per[a]) + lay.w[a] as isize;
                    (o >= 0 && o < lay.span[a] as isize).then_some(o as usize)
                })
                .collect()
        })
    });
    let mut full = vec![0.0; nc[0] * nc[1] * nc[2] * m];
    full.par_chunks_mut(slab_cells * m)
        .enumerate()
        .for_each_init(
            || {
                (
                    Vec::new(),
                    Vec::new(),
                    Vec::new(),
                    Vec::new(),
                    vec![usize::MAX; n[sa]],
                )
            },
            |(bmat, row, bbox, wtab, slot), (ks, out)| {
                let planes = support(sa, ks, &n, &r, &per);
                // interpolation weights of every fine cell these planes' rows reach,
                // looked up once per slab instead of once per row entry
                let mut ext: Vec<usize> = Vec::with_capacity(planes.len() + 2 * reach);
                for &fk in &planes {
                    for d in -(reach as isize)..=reach as isize {
                        let m = n[sa] as isize;
                        let q = fk as isize + d;
                        let q = if per[sa] {
                            q.rem_euclid(m)
                        } else if q < 0 || q >= m {
                            continue;
                        } else {
                            q
                        } as usize;
                        if !ext.contains(&q) {
                            ext.push(q);
                        }
                    }
                }
                slot.iter_mut().for_each(|v| *v = usize::MAX);
                wtab.clear();
                for (q, &fk) in ext.iter().enumerate() {
                    slot[fk] = q;
                    for fv in 0..n[va] {
                        for fu in 0..n[ua] {
                            let mut idx = [0usize; 3];
                            idx[sa] = fk;
                            idx[ua] = fu;
                            idx[va] = fv;
                            wtab.push([p.weights(0, idx), p.weights(1, idx), p.weights(2, idx)]);
                        }
                    }
                }
                let weights_of = |f: [usize; 3]| &wtab[slot[f[sa]] * plane + f[ua] + n[ua] * f[va]];
                // B rows of the fine cells in these planes (the buffer is reused: fresh
                // pages for every slab cost more than the arithmetic)
                bmat.clear();
                bmat.resize(planes.len() * plane * bm, 0.0);
                // per fine cell, the range of layout components its B row touches per axis
                bbox.clear();
                bbox.resize(planes.len() * plane, [[usize::MAX, 0]; 3]);
                for (pl, &fk) in planes.iter().enumerate() {
                    for fv in 0..n[va] {
                        for fu in 0..n[ua] {
                            let mut idx = [0usize; 3];
                            idx[sa] = fk;
                            idx[ua] = fu;
                            idx[va] = fv;
                            let at = pl * plane + fu + n[ua] * fv;
                            let dst = &mut bmat[at * bm..][..bm];
                            let bb = &mut bbox[at];
                            fine.row(idx, row);
                            for &(fj, aij) in row.iter() {
                                let wj = weights_of(fj);
                                let c = [
                                    components(wj[0], own(0, idx[0]), 0, &nc, &per, &bl),
                                    components(wj[1], own(1, idx[1]), 1, &nc, &per, &bl),
                                    components(wj[2], own(2, idx[2]), 2, &nc, &per, &bl),
                                ];
                                for (a, ca) in c.iter().enumerate() {
                                    for &(comp, w) in ca {
                                        if let (Some(e), true) = (comp, w != 0.0) {
                                            bb[a][0] = bb[a][0].min(e);
                                            bb[a][1] = bb[a][1].max(e);
                                        }
                                    }
                                }
                                for &(ek, wk) in &c[2] {
                                    let Some(ek) = ek else { continue };
                                    for &(ej, wj) in &c[1] {
                                        let Some(ej) = ej else { continue };
                                        for &(ei, wi) in &c[0] {
                                            let Some(ei) = ei else { continue };
                                            dst[ei + b0 * ej + b01 * ek] += aij * wi * wj * wk;
                                        }
                                    }
                                }
                            }
                        }
                    }
                }
                // coarse rows of the slab: scattered from the fine cells in storage
                // order (the interpolation weights are read sequentially), each adding
                // P_iI B_i to the (at most four) coarse cells I of this slab it uses
                for (pl, &fk) in planes.iter().enumerate() {
                    for fv in 0..n[va] {
                        for fu in 0..n[ua] {
                            let at = pl * plane + fu + n[ua] * fv;
                            let bb = &bbox[at];
                            if bb[0][0] > bb[0][1] {
                                continue;
                            }
                            let mut idx = [0usize; 3];
                            idx[sa] = fk;
                            idx[ua] = fu;
                            idx[va] = fv;
                            let wi = weights_of(idx);
                            // both pairs may name the same coarse cell (a boundary)
                            let w_slab: f64 =
                                wi[sa].iter().filter(|q| q.0 == ks).map(|q| q.1).sum();
                            if w_slab == 0.0 {
                                continue;
                            }
                            let wu = merged(wi[ua]);
                            let wv = merged(wi[va]);
                            let src = &bmat[at * bm..][..bm];
                            for &(cv, av) in &wv {
                                if av == 0.0 {
                                    continue;
                                }
                                for &(cu, au) in &wu {
                                    if au == 0.0 {
                                        continue;
                                    }
                                    let mut big = [0usize; 3];
                                    big[sa] = ks;
                                    big[ua] = cu;
                                    big[va] = cv;
                                    let sh = [0, 1, 2].map(|a| {
                                        let d = min_image(
                                            own(a, idx[a]) as isize - big[a] as isize,
                                            nc[a],
                                            per[a],
                                        );
                                        &shifted[a][(d + 1) as usize]
                                    });
                                    let scale = w_slab * au * av / vol;
                                    let acc = &mut out[(cu + nc[ua] * cv) * m..][..m];
                                    for e2 in bb[2][0]..=bb[2][1] {
                                        let Some(t2) = sh[2][e2] else { continue };
                                        for e1 in bb[1][0]..=bb[1][1] {
                                            let Some(t1) = sh[1][e1] else { continue };
                                            let base = b0 * e1 + b01 * e2;
                                            let tb = s0 * t1 + s01 * t2;
                                            for e0 in bb[0][0]..=bb[0][1] {
                                                let bv = src[base + e0];
                                                // P^T A P reaches two coarse cells: inside
                                                if let (Some(t0), true) = (sh[0][e0], bv != 0.0) {
                                                    acc[tb + t0] += scale * bv;
                                                }
                                            }
                                        }
                                    }
                                }
                            }
                        }
                    }
                }
            },
        );
    Stencil::compact(nc, per, lay, &full)
}

impl Rows for Level {
    fn dims(&self) -> [usize; 3] {
        self.n
    }
    fn reach(&self) -> usize {
        1
    }
    fn row(&self, idx: [usize; 3], out: &mut Vec<([usize; 3], f64)>) {
        out.clear();
        let (i, j, k) = (idx[0], idx[1], idx[2]);
        let c = cidx(&self.n, i, j, k);
        out.push((idx, self.d[c]));
        let h2 = self.h * self.h;
        for a in 0..Level::dims(self) {
            for side in 0..2 {
                if let (b, Some(_), _) = self.neighbour(a, side, i, j, k) {
                    if b != 0.0 {
                        // the neighbour, wrapped on a periodic axis
                        let m = self.n[a];
                        let mut q = idx;
                        q[a] = if side == 0 {
                            (idx[a] + m - 1) % m
                        } else {
                            (idx[a] + 1) % m
                        };
                        out.push((q, -b / h2));
                    }
                }
            }
        }
    }
}
