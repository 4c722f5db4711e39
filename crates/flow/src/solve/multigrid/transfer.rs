//! Transfers between multigrid levels: the prolongation weights (operator-dependent,
//! linear or constant) and the restriction (children's average or P^T / V).

use super::level::{cidx, fidx, Level};
use super::{Multigrid, Prolongation};
use crate::grid::bc::Side;
use crate::solve::par::min_rows;
use rayon::prelude::*;

/// Cell-centred linear interpolation weights along axis a for fine index i: two
/// (coarse index, weight) pairs, 3/4 and 1/4; a non-periodic boundary extends the
/// coarse value constantly; an axis that is not coarsened maps one to one.
#[inline]
fn linear_weights(
    a: usize,
    i: usize,
    r: &[usize; 3],
    nc: &[usize; 3],
    per: &[bool; 3],
) -> [(usize, f64); 2] {
    if r[a] == 1 {
        return [(i, 1.0), (i, 0.0)];
    }
    let m = nc[a] as isize;
    let pick = |ic: isize| -> usize {
        if ic < 0 {
            if per[a] {
                (ic + m) as usize
            } else {
                0
            }
        } else if ic >= m {
            if per[a] {
                (ic - m) as usize
            } else {
                (m - 1) as usize
            }
        } else {
            ic as usize
        }
    };
    let ic = (i / 2) as isize;
    let other = if i.is_multiple_of(2) { ic - 1 } else { ic + 1 };
    [(pick(ic), 0.75), (pick(other), 0.25)]
}

/// Operator-dependent prolongation weights of fine cell `idx` of level `f` along axis
/// a: the two coarse cells of [`linear_weights`], weighted linearly in the discrete
/// resistance sum h / beta over the fine faces between their centres instead of in
/// distance (3/4, 1/4 for uniform beta). A coarse centre lies on the fine face between
/// its two children: from the fine centre to its own coarse centre is half a link, to
/// the other one and a half. Across a density jump the interpolated correction then
/// keeps the flux continuous, as the fine solution does, instead of the value's slope
/// (the idea of Alcouffe, Brandt, Dendy & Painter, SIAM J. Sci. Stat. Comput. 2, 1981,
/// applied per direction to cell centres).
fn operator_weights(
    f: &Level,
    a: usize,
    idx: [usize; 3],
    r: &[usize; 3],
    nc: &[usize; 3],
    per: &[bool; 3],
) -> [(usize, f64); 2] {
    let geo = linear_weights(a, idx[a], r, nc, per);
    if r[a] == 1 || geo[0].0 == geo[1].0 {
        return geo;
    }
    let n = f.n[a] as isize;
    // resistance len / beta of face m on the line through idx (wrapped when periodic;
    // the faces used lie inside the domain otherwise)
    let res = |m: isize, len: f64| -> f64 {
        let m = if per[a] { m.rem_euclid(n) } else { m };
        let mut q = idx;
        q[a] = m as usize;
        let b = f.beta[a][fidx(&f.n, a, q[0], q[1], q[2])];
        if b > 0.0 {
            len / b
        } else {
            f64::INFINITY
        }
    };
    let i = idx[a] as isize;
    let ic = i / 2;
    let near = res(2 * ic + 1, 0.5);
    let far = if i % 2 == 0 {
        res(2 * ic, 1.0) + res(2 * ic - 1, 0.5)
    } else {
        res(2 * ic + 2, 1.0) + res(2 * ic + 3, 0.5)
    };
    let w_near = match (near.is_finite(), far.is_finite()) {
        (true, true) => far / (near + far),
        // a closed face cuts the cell off from one side: all weight to the other
        (true, false) => 1.0,
        (false, true) => 0.0,
        (false, false) => return geo,
    };
    [(geo[0].0, w_near), (geo[1].0, 1.0 - w_near)]
}

/// Interpolation weights of fine cell `idx` along axis a: [`linear_weights`]' coarse
/// cells with the tabulated operator-dependent weights when `near` is given.
#[inline]
pub(super) fn axis_weights(
    near: Option<&[[f64; 3]]>,
    n: &[usize; 3],
    a: usize,
    idx: [usize; 3],
    r: &[usize; 3],
    nc: &[usize; 3],
    per: &[bool; 3],
) -> [(usize, f64); 2] {
    let geo = linear_weights(a, idx[a], r, nc, per);
    match near {
        Some(t) => tabulated(geo, r[a], t[cidx(n, idx[0], idx[1], idx[2])][a]),
        None => geo,
    }
}

/// The pair `g` of [`linear_weights`] with the tabulated weight w of its own coarse cell,
/// where the axis is coarsened (`r` = 2) and the pair has two cells.
#[inline(always)]
fn tabulated(g: [(usize, f64); 2], r: usize, w: f64) -> [(usize, f64); 2] {
    if r == 2 && g[0].0 != g[1].0 {
        [(g[0].0, w), (g[1].0, 1.0 - w)]
    } else {
        g
    }
}

/// The three axes' interpolation weights of fine cell `c` (x index i) in a row whose
/// y and z pairs are `gj` and `gk` ([`linear_weights`]): [`axis_weights`] with the
/// row's pairs computed once.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn row_weights(
    near: Option<&[[f64; 3]]>,
    c: usize,
    i: usize,
    gj: [(usize, f64); 2],
    gk: [(usize, f64); 2],
    r: &[usize; 3],
    nc: &[usize; 3],
    per: &[bool; 3],
) -> [[(usize, f64); 2]; 3] {
    let gi = linear_weights(0, i, r, nc, per);
    match near {
        Some(t) => {
            let w = t[c];
            [
                tabulated(gi, r[0], w[0]),
                tabulated(gj, r[1], w[1]),
                tabulated(gk, r[2], w[2]),
            ]
        }
        None => [gi, gj, gk],
    }
}

/// The own coarse cell's operator-dependent weight per axis for every cell of `f`.
pub(crate) fn near_weights(f: &Level, c: &Level) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    near_weights_into(f, c, &mut out);
    out
}

/// [`near_weights`] into `out`'s storage.
pub(crate) fn near_weights_into(f: &Level, c: &Level, out: &mut Vec<[f64; 3]>) {
    let (n, nc) = (f.n, c.n);
    let r = [n[0] / nc[0], n[1] / nc[1], n[2] / nc[2]];
    let per = [
        f.sides[0] == Side::Periodic,
        f.sides[2] == Side::Periodic,
        f.sides[4] == Side::Periodic,
    ];
    out.clear();
    out.resize(f.cells(), [1.0; 3]);
    crate::solve::par::rows_mut(out, n[0]).for_each(|(row, o)| {
        let (j, k) = (row % n[1], row / n[1]);
        for (i, w) in o.iter_mut().enumerate() {
            for (a, wa) in w.iter_mut().enumerate() {
                *wa = operator_weights(f, a, [i, j, k], &r, &nc, &per)[0].1;
            }
        }
    });
}

/// The prolongation from level l + 1 to level l as seen by [`crate::solve::multigrid::galerkin`].
pub(crate) struct Transfer<'a> {
    near: Option<&'a [[f64; 3]]>,
    n: [usize; 3],
    r: [usize; 3],
    nc: [usize; 3],
    per: [bool; 3],
}

impl super::galerkin::Interpolation for Transfer<'_> {
    #[inline]
    fn weights(&self, a: usize, idx: [usize; 3]) -> [(usize, f64); 2] {
        axis_weights(self.near, &self.n, a, idx, &self.r, &self.nc, &self.per)
    }
}

impl Multigrid {
    pub(crate) fn transfer(&self, l: usize) -> Transfer<'_> {
        let (f, c) = (&self.levels[l], &self.levels[l + 1]);
        let (n, nc) = (f.n, c.n);
        Transfer {
            near: (self.prolongation == Prolongation::Operator).then_some(&self.near[l][..]),
            n,
            r: [n[0] / nc[0], n[1] / nc[1], n[2] / nc[2]],
            nc,
            per: [
                f.sides[0] == Side::Periodic,
                f.sides[2] == Side::Periodic,
                f.sides[4] == Side::Periodic,
            ],
        }
    }

    /// Restriction of the residual: the average of the children, or, with
    /// `symmetric`, the scaled transpose of the linear prolongation, which with the
    /// reversed post-smoothing order makes the V-cycle a symmetric preconditioner.
    pub(crate) fn restrict(&self, l: usize, rf: &[f64], rc: &mut [f64]) {
        let (f, c) = (&self.levels[l], &self.levels[l + 1]);
        let (n, nc) = (f.n, c.n);
        let r = [n[0] / nc[0], n[1] / nc[1], n[2] / nc[2]];
        let vol = (r[0] * r[1] * r[2]) as f64;
        if !self.symmetric || self.prolongation == Prolongation::Constant {
            crate::solve::par::rows_mut(rc, nc[0]).for_each(|(row, out)| {
                let (jc, kc) = (row % nc[1], row / nc[1]);
                for (ic, o) in out.iter_mut().enumerate() {
                    let mut s = 0.0;
                    for dk in 0..r[2] {
                        for dj in 0..r[1] {
                            for di in 0..r[0] {
                                s += rf[cidx(&n, ic * r[0] + di, jc * r[1] + dj, kc * r[2] + dk)];
                            }
                        }
                    }
                    *o = s / vol;
                }
            });
            return;
        }
        let per = [
            f.sides[0] == Side::Periodic,
            f.sides[2] == Side::Periodic,
            f.sides[4] == Side::Periodic,
        ];
        let near = (self.prolongation == Prolongation::Operator).then_some(&self.near[l][..]);
        // A scatter, made parallel over blocks of coarse planes along the slowest axis
        // s (z, or y in 2-D): each task walks the fine cells in the serial order, skips
        // the fine planes whose interpolation reaches none of its coarse planes, and
        // adds only the terms that land in its block. Every coarse value so receives
        // the same terms in the same order as a single serial sweep would add them
        // (the same bits on any number of threads).
        let s_ax = if n[2] > 1 { 2 } else { 1 };
        let plane = if s_ax == 2 { nc[0] * nc[1] } else { nc[0] };
        // Tasks sized by the fine cells they walk (vol per coarse cell), as the other
        // loops are by their cells, but no more tasks than threads: a task also walks
        // the fine planes on either side of its block (the interpolation reaches one
        // coarse plane further), which at one coarse plane per task doubled the work.
        let planes = rc.len() / plane;
        let per_task =
            min_rows(plane * r[0] * r[1] * r[2]).max(planes.div_ceil(rayon::current_num_threads()));
        rc.par_chunks_mut(plane * per_task)
            .enumerate()
            .for_each(|(task, out)| {
                out.iter_mut().for_each(|x| *x = 0.0);
                let first = task * per_task;
                let last = first + out.len() / plane;
                let base = first * plane;
                let mine = |c: usize| (first..last).contains(&c);
                for k in 0..n[2] {
                    for j in 0..n[1] {
                        // the y and z pairs' coarse cells depend on the row only
                        let (gj, gk) = (
                            linear_weights(1, j, &r, &nc, &per),
                            linear_weights(2, k, &r, &nc, &per),
                        );
                        let reach = if s_ax == 2 { gk } else { gj };
                        if !mine(reach[0].0) && !mine(reach[1].0) {
                            continue;
                        }
                        // where each (z, y) pair's coarse row starts in `out`, None
                        // outside this task's block
                        let start = |ck: usize, cj: usize| {
                            let c = if s_ax == 2 { ck } else { cj };
                            mine(c).then(|| cidx(&nc, 0, cj, ck) - base)
                        };
                        let rows = [
                            [start(gk[0].0, gj[0].0), start(gk[0].0, gj[1].0)],
                            [start(gk[1].0, gj[0].0), start(gk[1].0, gj[1].0)],
                        ];
                        let c0 = cidx(&n, 0, j, k);
                        let rrow = &rf[c0..c0 + n[0]];
                        for (i, &rv) in rrow.iter().enumerate() {
                            let [wi, wj, wk] = row_weights(near, c0 + i, i, gj, gk, &r, &nc, &per);
                            let v = rv / vol;
                            for (&(_, ak), rk) in wk.iter().zip(&rows) {
                                if ak == 0.0 {
                                    continue;
                                }
                                for (&(_, aj), row) in wj.iter().zip(rk) {
                                    let Some(row) = *row else { continue };
                                    for &(ci, ai) in &wi {
                                        out[row + ci] += ai * aj * ak * v;
                                    }
                                }
                            }
                        }
                    }
                }
            });
    }

    /// x_f += P e_c, cell-centred linear interpolation (weights 3/4, 1/4 per
    /// direction); at non-periodic boundaries the coarse value is extended constantly.
    pub(crate) fn prolong_add(&self, l: usize, ec: &[f64], xf: &mut [f64]) {
        let (f, c) = (&self.levels[l], &self.levels[l + 1]);
        let mode = self.prolongation;
        let (n, nc) = (f.n, c.n);
        let r = [n[0] / nc[0], n[1] / nc[1], n[2] / nc[2]];
        let per = [
            f.sides[0] == Side::Periodic,
            f.sides[2] == Side::Periodic,
            f.sides[4] == Side::Periodic,
        ];
        if mode == Prolongation::Constant {
            crate::solve::par::rows_mut(xf, n[0]).for_each(|(row, out)| {
                let (j, k) = (row % n[1], row / n[1]);
                for (i, o) in out.iter_mut().enumerate() {
                    *o += ec[cidx(&nc, i / r[0], j / r[1], k / r[2])];
                }
            });
            return;
        }
        let near = (mode == Prolongation::Operator).then_some(&self.near[l][..]);
        crate::solve::par::rows_mut(xf, n[0]).for_each(|(row, out)| {
            let (j, k) = (row % n[1], row / n[1]);
            // the y and z pairs' coarse cells depend on the row only
            let (gj, gk) = (
                linear_weights(1, j, &r, &nc, &per),
                linear_weights(2, k, &r, &nc, &per),
            );
            let rows = [
                [
                    cidx(&nc, 0, gj[0].0, gk[0].0),
                    cidx(&nc, 0, gj[1].0, gk[0].0),
                ],
                [
                    cidx(&nc, 0, gj[0].0, gk[1].0),
                    cidx(&nc, 0, gj[1].0, gk[1].0),
                ],
            ];
            let c0 = cidx(&n, 0, j, k);
            for (i, o) in out.iter_mut().enumerate() {
                let [wi, wj, wk] = row_weights(near, c0 + i, i, gj, gk, &r, &nc, &per);
                let mut s = 0.0;
                for (&(_, ak), rk) in wk.iter().zip(&rows) {
                    if ak == 0.0 {
                        continue;
                    }
                    for (&(_, aj), &row) in wj.iter().zip(rk) {
                        for &(ci, ai) in &wi {
                            s += ai * aj * ak * ec[row + ci];
                        }
                    }
                }
                *o += s;
            }
        });
    }
}
