//! One level of the multigrid: the five- or seven-point operator with face
//! coefficients beta and a diagonal, its residual, red-black Gauss-Seidel smoothing and
//! coarsening by rediscretisation.

use crate::grid::bc::Side;
use crate::solve::par::{min_rows, ColourView, Values};
use rayon::prelude::*;

/// Row (j, k) of a level, for [`Level::offdiag_in`].
struct Row {
    c0: usize,
    fx0: usize,
    fy0: usize,
    interior: bool,
    three: bool,
    h2: f64,
}

/// One multigrid level.
#[derive(Debug, Clone)]
pub struct Level {
    /// Cells per direction.
    pub n: [usize; 3],
    /// Cell size.
    pub h: f64,
    /// Face coefficients normal to x, y, z ((n_a + 1) faces along a).
    pub beta: [Vec<f64>; 3],
    /// Diagonal term per cell.
    pub diag: Vec<f64>,
    /// Boundary sides [x-, x+, y-, y+, z-, z+].
    pub sides: [Side; 6],
    pub(crate) d: Vec<f64>,
    pub(crate) inv_d: Vec<f64>,
}

#[inline]
pub(crate) fn cidx(n: &[usize; 3], i: usize, j: usize, k: usize) -> usize {
    i + n[0] * (j + n[1] * k)
}

#[inline]
pub(crate) fn fidx(n: &[usize; 3], a: usize, i: usize, j: usize, k: usize) -> usize {
    match a {
        0 => i + (n[0] + 1) * (j + n[1] * k),
        1 => i + n[0] * (j + (n[1] + 1) * k),
        _ => i + n[0] * (j + n[1] * k),
    }
}

impl Level {
    /// A level from face coefficients and a diagonal. `beta[a]` has
    /// (n_a + 1) x (others) entries in the layout of [`crate::grid::Grid`].
    pub fn new(
        n: [usize; 3],
        h: f64,
        beta: [Vec<f64>; 3],
        diag: Vec<f64>,
        sides: [Side; 6],
    ) -> Self {
        let mut l = Self {
            n,
            h,
            beta,
            diag,
            sides,
            d: Vec::new(),
            inv_d: Vec::new(),
        };
        l.refresh_diagonal();
        l
    }

    /// An empty level, to be filled by [`Level::coarsen_into`] or
    /// [`Level::refresh_diagonal`] after its coefficients are set.
    pub(crate) fn empty() -> Self {
        Self::new(
            [0; 3],
            0.0,
            Default::default(),
            Vec::new(),
            [Side::Neumann; 6],
        )
    }

    /// Recomputes the operator's full diagonal and its inverse from `beta` and `diag`
    /// (after the coefficients changed in place), in the level's own storage.
    pub(crate) fn refresh_diagonal(&mut self) {
        let mut d = std::mem::take(&mut self.d);
        self.diagonal_into(&mut d);
        self.d = d;
        self.inv_d.clear();
        self.inv_d
            .extend(self.d.iter().map(|d| if *d > 0.0 { 1.0 / d } else { 0.0 }));
    }

    /// A level whose face coefficient is `beta_of(face centre)` (cells of size h from
    /// the origin; z faces only when n\[2\] > 1), no diagonal term.
    pub fn from_coefficient(
        n: [usize; 3],
        h: f64,
        beta_of: &dyn Fn([f64; 3]) -> f64,
        sides: [Side; 6],
    ) -> Self {
        let mut beta: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        let dims = if n[2] == 1 { 2 } else { 3 };
        for (a, bv) in beta.iter_mut().enumerate().take(dims) {
            let mut nf = n;
            nf[a] += 1;
            let mut v = Vec::with_capacity(nf[0] * nf[1] * nf[2]);
            for k in 0..nf[2] {
                for j in 0..nf[1] {
                    for i in 0..nf[0] {
                        let mut x = [
                            (i as f64 + 0.5) * h,
                            (j as f64 + 0.5) * h,
                            (k as f64 + 0.5) * h,
                        ];
                        x[a] -= 0.5 * h;
                        v.push(beta_of(x));
                    }
                }
            }
            *bv = v;
        }
        Self::new(n, h, beta, vec![0.0; n[0] * n[1] * n[2]], sides)
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Coefficient of the face on side `s` (0 = low, 1 = high) of cell (i, j, k) along
    /// axis a, and the neighbour index (None: boundary, Dirichlet adds to diagonal).
    #[inline]
    pub(crate) fn neighbour(
        &self,
        a: usize,
        s: usize,
        i: usize,
        j: usize,
        k: usize,
    ) -> (f64, Option<usize>, bool) {
        let n = &self.n;
        let idx = [i, j, k];
        let m = n[a];
        if m == 1 && self.sides[2 * a] == Side::Periodic {
            return (0.0, None, false);
        }
        let (face_i, nb) = if s == 0 {
            (idx[a], if idx[a] > 0 { Some(idx[a] - 1) } else { None })
        } else {
            (
                idx[a] + 1,
                if idx[a] + 1 < m {
                    Some(idx[a] + 1)
                } else {
                    None
                },
            )
        };
        let mut fi = idx;
        fi[a] = face_i;
        let c = self.beta[a][fidx(n, a, fi[0], fi[1], fi[2])];
        match nb {
            Some(q) => {
                let mut ni = idx;
                ni[a] = q;
                (c, Some(cidx(n, ni[0], ni[1], ni[2])), false)
            }
            None => match self.sides[2 * a + s] {
                Side::Neumann => (0.0, None, false),
                Side::Dirichlet => (c, None, true),
                Side::Periodic => {
                    let mut ni = idx;
                    ni[a] = if s == 0 { m - 1 } else { 0 };
                    (c, Some(cidx(n, ni[0], ni[1], ni[2])), false)
                }
            },
        }
    }

    pub(crate) fn dims(&self) -> usize {
        if self.n[2] == 1 && self.beta[2].is_empty() {
            2
        } else {
            3
        }
    }

    fn diagonal_into(&self, d: &mut Vec<f64>) {
        let n = self.n;
        let h2 = self.h * self.h;
        let dims = self.dims();
        d.clear();
        d.extend_from_slice(&self.diag);
        // one row of cells per item (each cell's sum on its own)
        crate::solve::par::rows_mut(d, n[0]).for_each(|(row, out)| {
            let (j, k) = (row % n[1], row / n[1]);
            for (i, dc) in out.iter_mut().enumerate() {
                for a in 0..dims {
                    for s in 0..2 {
                        let (b, nb, dir) = self.neighbour(a, s, i, j, k);
                        if nb.is_some() {
                            *dc += b / h2;
                        } else if dir {
                            *dc += 2.0 * b / h2;
                        }
                    }
                }
            }
        });
    }

    /// Whether the level's rows make one parallel task anyway: its loops then run
    /// without rayon's set-up (the coarsest level is swept a hundred times per cycle).
    /// Only the speed differs (a colour's cells do not read each other).
    fn one_task(&self) -> bool {
        self.n[1] * self.n[2] <= min_rows(self.n[0])
    }

    /// Panics unless `x` and the face coefficients have this level's sizes, which the
    /// unchecked reads of [`Level::offdiag_in`] rely on.
    fn check_lengths(&self, x: &[f64]) {
        let n = self.n;
        assert_eq!(
            x.len(),
            self.cells(),
            "vector length against the level's cells"
        );
        for a in 0..self.dims() {
            let mut e = n;
            e[a] += 1;
            assert_eq!(
                self.beta[a].len(),
                e[0] * e[1] * e[2],
                "face coefficients along {a}"
            );
        }
    }

    /// What [`Level::offdiag_in`] needs of row (j, k): its first cell and faces, and
    /// whether its interior cells have every face neighbour inside the grid.
    #[inline]
    fn row(&self, j: usize, k: usize) -> Row {
        let n = &self.n;
        let three = self.dims() == 3;
        Row {
            c0: cidx(n, 0, j, k),
            fx0: fidx(n, 0, 0, j, k),
            fy0: fidx(n, 1, 0, j, k),
            interior: j > 0 && j + 1 < n[1] && (!three || (k > 0 && k + 1 < n[2])),
            three,
            h2: self.h * self.h,
        }
    }

    /// [`Level::offdiag`] at cell (i, j, k) of row `rw`. Interior cells take a path
    /// without bounds checks or index arithmetic, with the same products and sums in
    /// the same order as `offdiag`'s (the same bits); the smoothing and the residual
    /// spend most of a V-cycle here.
    #[inline(always)]
    fn offdiag_in<V: Values + ?Sized>(&self, p: &V, i: usize, j: usize, k: usize, rw: &Row) -> f64 {
        if !(rw.interior && i > 0 && i + 1 < self.n[0]) {
            return self.offdiag(p, i, j, k);
        }
        let n = &self.n;
        let (c, fx, fy) = (rw.c0 + i, rw.fx0 + i, rw.fy0 + i);
        debug_assert!(p.len() == self.cells());
        // SAFETY: (i, j, k) is interior, so c -+ 1, c -+ n0 (and c -+ n0 n1 in 3-D) are
        // cells and fx, fx + 1, fy, fy + n0, c, c + n0 n1 are faces of the grid;
        // `check_lengths` asserted that p and beta have those sizes.
        unsafe {
            let (bx, by) = (&self.beta[0], &self.beta[1]);
            let mut s = bx.get_unchecked(fx) * p.at_unchecked(c - 1)
                + bx.get_unchecked(fx + 1) * p.at_unchecked(c + 1);
            s += by.get_unchecked(fy) * p.at_unchecked(c - n[0])
                + by.get_unchecked(fy + n[0]) * p.at_unchecked(c + n[0]);
            if rw.three {
                let bz = &self.beta[2];
                let nxy = n[0] * n[1];
                s += bz.get_unchecked(c) * p.at_unchecked(c - nxy)
                    + bz.get_unchecked(c + nxy) * p.at_unchecked(c + nxy);
            }
            s / rw.h2
        }
    }

    /// Off-diagonal part at cell (i, j, k): sum of beta_f p_nb / h^2.
    #[inline]
    pub(super) fn offdiag<V: Values + ?Sized>(&self, p: &V, i: usize, j: usize, k: usize) -> f64 {
        let h2 = self.h * self.h;
        let n = &self.n;
        let three = self.dims() == 3;
        // Interior cells: every neighbour exists, index the faces directly.
        if i > 0 && i + 1 < n[0] && j > 0 && j + 1 < n[1] && (!three || (k > 0 && k + 1 < n[2])) {
            let c = cidx(n, i, j, k);
            let fx = fidx(n, 0, i, j, k);
            let fy = fidx(n, 1, i, j, k);
            let (bx, by) = (&self.beta[0], &self.beta[1]);
            let mut s = bx[fx] * p.at(c - 1) + bx[fx + 1] * p.at(c + 1);
            s += by[fy] * p.at(c - n[0]) + by[fy + n[0]] * p.at(c + n[0]);
            if three {
                let bz = &self.beta[2];
                let nxy = n[0] * n[1];
                s += bz[c] * p.at(c - nxy) + bz[c + nxy] * p.at(c + nxy);
            }
            return s / h2;
        }
        // Cells on the boundary: the neighbours that [`Level::neighbour`] finds, added
        // in its order (axis by axis, low side first), with the indices stepped by
        // strides instead of recomputed per face.
        let c = cidx(n, i, j, k);
        let idx = [i, j, k];
        let cstride = [1, n[0], n[0] * n[1]];
        let faces = [
            (fidx(n, 0, i, j, k), 1),
            (fidx(n, 1, i, j, k), n[0]),
            (c, n[0] * n[1]),
        ];
        let mut s = 0.0;
        for a in 0..self.dims() {
            let (m, x, st) = (n[a], idx[a], cstride[a]);
            let (lo_per, hi_per) = (
                self.sides[2 * a] == Side::Periodic,
                self.sides[2 * a + 1] == Side::Periodic,
            );
            if m == 1 && lo_per {
                continue;
            }
            let (f, fs) = faces[a];
            let lo = if x > 0 {
                Some(c - st)
            } else {
                lo_per.then(|| c + (m - 1) * st)
            };
            if let Some(q) = lo {
                s += self.beta[a][f] * p.at(q);
            }
            let hi = if x + 1 < m {
                Some(c + st)
            } else {
                hi_per.then(|| c - (m - 1) * st)
            };
            if let Some(q) = hi {
                s += self.beta[a][f + fs] * p.at(q);
            }
        }
        s / h2
    }

    /// y = A x.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.map_rows(x, y, |_, ax| ax);
    }

    /// r = b - A x.
    pub fn residual(&self, x: &[f64], b: &[f64], r: &mut [f64]) {
        self.map_rows(x, r, |c, ax| b[c] - ax);
    }

    /// out_c = f(c, (A x)_c) for every cell, in parallel over rows (serially when the
    /// level is one task anyway).
    fn map_rows(&self, x: &[f64], out: &mut [f64], f: impl Fn(usize, f64) -> f64 + Sync) {
        let n = self.n;
        let d = &self.d;
        self.check_lengths(x);
        let body = |row: usize, o: &mut [f64]| {
            let (j, k) = (row % n[1], row / n[1]);
            let rw = self.row(j, k);
            for (i, v) in o.iter_mut().enumerate() {
                let c = rw.c0 + i;
                *v = f(c, d[c] * x[c] - self.offdiag_in(x, i, j, k, &rw));
            }
        };
        if self.one_task() {
            out.chunks_mut(n[0])
                .enumerate()
                .for_each(|(row, o)| body(row, o));
        } else {
            crate::solve::par::rows_mut(out, n[0]).for_each(|(row, o)| body(row, o));
        }
    }

    /// One red-black Gauss-Seidel sweep; `order` 0 = red first, 1 = black first.
    pub fn smooth(&self, x: &mut [f64], b: &[f64], order: usize) {
        let n = self.n;
        // Along a periodic axis of odd length the first and last cells have the same
        // colour and are coupled; across rows (y, z) that would be a race, so such a
        // level (only ever a small coarsest one) is swept by one thread.
        let proper = (1..3)
            .all(|a| !(self.sides[2 * a] == Side::Periodic && n[a] > 1 && !n[a].is_multiple_of(2)));
        self.check_lengths(x);
        for colour in [order, 1 - order] {
            // SAFETY: a parallel pass writes only cells with (i + j + k) % 2 == colour,
            // each from the task of its row, and reads only their face neighbours, which
            // have the other colour (`proper`); otherwise one thread does it all.
            let xs = unsafe { ColourView::new(x) };
            let sweep_row = |row: usize| {
                let (j, k) = (row % n[1], row / n[1]);
                let start = (colour + j + k) % 2;
                let rw = self.row(j, k);
                let mut i = start;
                while i < n[0] {
                    let c = rw.c0 + i;
                    if self.inv_d[c] > 0.0 {
                        xs.set(
                            c,
                            (b[c] + self.offdiag_in(&xs, i, j, k, &rw)) * self.inv_d[c],
                        );
                    }
                    i += 2;
                }
            };
            if proper && !self.one_task() {
                (0..n[1] * n[2])
                    .into_par_iter()
                    .with_min_len(min_rows(n[0]))
                    .for_each(sweep_row);
            } else {
                (0..n[1] * n[2]).for_each(sweep_row);
            }
        }
    }

    /// The next coarser level, or None if this one is too small to coarsen.
    pub fn coarsen(&self) -> Option<Level> {
        let mut c = Level::empty();
        self.coarsen_into(&mut c).then_some(c)
    }

    /// [`Level::coarsen`] into `out`'s storage (no allocation once it has held a level
    /// of this size: the two-phase step rebuilds the hierarchy twice per step).
    /// Returns false, leaving `out` alone, when no axis can be coarsened.
    pub(crate) fn coarsen_into(&self, out: &mut Level) -> bool {
        let n = self.n;
        let dims = self.dims();
        // halve every axis that can be halved (even, at least 4 cells); an axis that
        // cannot keeps its cells (semi-coarsening), its spacing staying that of the
        // finer level
        let r: [usize; 3] = [0, 1, 2].map(|a| {
            if a < dims && n[a].is_multiple_of(2) && n[a] >= 4 {
                2
            } else {
                1
            }
        });
        if r.iter().all(|&x| x == 1) {
            return false;
        }
        let nc = [n[0] / r[0], n[1] / r[1], n[2] / r[2]];
        for a in 0..3 {
            out.beta[a].clear();
        }
        for a in 0..dims {
            let mut ncf = nc;
            ncf[a] += 1;
            let v = &mut out.beta[a];
            v.resize(ncf[0] * ncf[1] * ncf[2], 0.0);
            // Tangential directions to average over.
            let (t1, t2) = ((a + 1) % 3, (a + 2) % 3);
            // one row of coarse faces per item (each face is computed on its own)
            crate::solve::par::rows_mut(v, ncf[0]).for_each(|(row, out)| {
                let (j, k) = (row % ncf[1], row / ncf[1]);
                for (i, o) in out.iter_mut().enumerate() {
                    let ci = [i, j, k];
                    let mut sum = 0.0;
                    let mut cnt = 0.0;
                    for p in 0..r[t1] {
                        for q in 0..r[t2] {
                            let mut f = [0; 3];
                            f[a] = ci[a] * r[a];
                            f[t1] = ci[t1] * r[t1] + p;
                            f[t2] = ci[t2] * r[t2] + q;
                            let b = |m: usize| {
                                let mut g = f;
                                g[a] = m;
                                self.beta[a][fidx(&n, a, g[0], g[1], g[2])]
                            };
                            let m = f[a];
                            let val = if r[a] == 2 && m > 0 && m < n[a] {
                                // Series resistance between the coarse centres:
                                // the two half-paths, each the mean of its faces.
                                let lo = 0.5 * (b(m - 1) + b(m));
                                let hi = 0.5 * (b(m) + b(m + 1));
                                if lo > 0.0 && hi > 0.0 {
                                    2.0 * lo * hi / (lo + hi)
                                } else {
                                    0.0
                                }
                            } else {
                                b(m)
                            };
                            sum += val;
                            cnt += 1.0;
                        }
                    }
                    // the coarse level's nominal spacing is 2h; along an axis kept
                    // at h the difference quotient is 4 times stronger
                    let keep = if r[a] == 1 { 4.0 } else { 1.0 };
                    *o = keep * sum / cnt;
                }
            });
        }
        let diag = &mut out.diag;
        diag.clear();
        diag.resize(nc[0] * nc[1] * nc[2], 0.0);
        let vol = (r[0] * r[1] * r[2]) as f64;
        // one row of coarse cells per item, its fine cells added in the fine grid's
        // (k, j, i) order, as a serial sweep over the fine grid would add them
        crate::solve::par::rows_mut(diag, nc[0]).for_each(|(row, out)| {
            let (jc, kc) = (row % nc[1], row / nc[1]);
            for k in kc * r[2]..(kc + 1) * r[2] {
                for j in jc * r[1]..(jc + 1) * r[1] {
                    for i in 0..n[0] {
                        out[i / r[0]] += self.diag[cidx(&n, i, j, k)] / vol;
                    }
                }
            }
        });
        out.n = nc;
        out.h = self.h * 2.0;
        out.sides = self.sides;
        out.refresh_diagonal();
        true
    }
}
