//! Closed cells added beyond a Neumann side so that the hierarchy can coarsen.
//!
//! [`Level::coarsen_into`] halves an axis only while its count is even and at least
//! 4; an axis of 13 or 26 cells stops after none or one halving, the coarse levels
//! turn anisotropic and the V-cycle loses its grip (session 9: ~30 outer iterations
//! instead of 11-13 on the capsule's half tube). Padding the *grid* with solid cells
//! fixes that but makes every other pass of a flow step carry them too. Padding only
//! the pressure operator costs nothing outside the solve and is exact: across a
//! Neumann side no face couples, so cells beyond it whose faces are all closed
//! (beta = 0, no diagonal) leave the real cells' equations as they were; they are
//! empty rows, which the hierarchy already keeps at zero (the inactive cells of
//! [`crate::solve::multigrid::Multigrid`]).

use super::level::{cidx, fidx};
use super::Level;
use crate::grid::bc::Side;

/// Every padded axis's count becomes a multiple of this: two halvings at least.
pub(crate) const MULTIPLE: usize = 4;

/// Where a real level sits inside its padded one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Padding {
    /// The real level's cells per direction.
    real: [usize; 3],
    /// The padded level's cells per direction.
    padded: [usize; 3],
    /// Closed cells before the real ones along each axis (0 when they go after).
    lo: [usize; 3],
}

impl Padding {
    /// The padding that makes every axis with a Neumann side a multiple of
    /// [`MULTIPLE`] (closed cells beyond the high side if it is Neumann, else beyond
    /// the low side); None when no axis needs any.
    pub(crate) fn plan(real: &Level) -> Option<Self> {
        let n = real.n;
        let mut padded = n;
        let mut lo = [0; 3];
        for a in 0..real.dims() {
            let extra = n[a].next_multiple_of(MULTIPLE) - n[a];
            if n[a] <= 1 || extra == 0 {
                continue;
            }
            if real.sides[2 * a + 1] == Side::Neumann {
                padded[a] += extra;
            } else if real.sides[2 * a] == Side::Neumann {
                padded[a] += extra;
                lo[a] = extra;
            }
        }
        (padded != n).then_some(Self {
            real: n,
            padded,
            lo,
        })
    }

    /// `fine` padded by `padding` (a new level, its diagonal refreshed), or `fine`
    /// itself when there is none.
    pub(crate) fn apply(padding: Option<&Self>, fine: Level) -> Level {
        let Some(p) = padding else { return fine };
        let mut out = Level::empty();
        p.pad_into(&fine, &mut out);
        out.refresh_diagonal();
        out
    }

    /// The padded level's cell count.
    pub(crate) fn cells(&self) -> usize {
        self.padded.iter().product()
    }

    /// `real`'s operator on the padded cells, into `out`'s storage (its diagonal left
    /// to the caller's [`Level::refresh_diagonal`]): the real faces' coefficients
    /// shifted, zero on every face of a closed cell and on the real boundary faces that
    /// now lie inside (they were Neumann: beta counted for nothing there).
    pub(crate) fn pad_into(&self, real: &Level, out: &mut Level) {
        let (n, m, lo) = (self.real, self.padded, self.lo);
        for a in 0..3 {
            out.beta[a].clear();
        }
        for a in 0..real.dims() {
            let (mut nf, mut mf) = (n, m);
            nf[a] += 1;
            mf[a] += 1;
            let v = &mut out.beta[a];
            v.resize(mf[0] * mf[1] * mf[2], 0.0);
            for k in 0..nf[2] {
                for j in 0..nf[1] {
                    for i in 0..nf[0] {
                        let f = [i, j, k];
                        // a real boundary face that the padding turned inward
                        let inward =
                            (f[a] == 0 && lo[a] > 0) || (f[a] == n[a] && m[a] > n[a] && lo[a] == 0);
                        if !inward {
                            v[fidx(&m, a, i + lo[0], j + lo[1], k + lo[2])] =
                                real.beta[a][fidx(&n, a, i, j, k)];
                        }
                    }
                }
            }
        }
        out.diag.clear();
        out.diag.resize(self.cells(), 0.0);
        for k in 0..n[2] {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    out.diag[cidx(&m, i + lo[0], j + lo[1], k + lo[2])] =
                        real.diag[cidx(&n, i, j, k)];
                }
            }
        }
        out.n = m;
        out.h = real.h;
        out.sides = real.sides;
    }

    /// Calls `f(real index, padded index)` for every real cell, row by row.
    fn for_each_cell(&self, mut f: impl FnMut(usize, usize)) {
        let (n, m, lo) = (self.real, self.padded, self.lo);
        for k in 0..n[2] {
            for j in 0..n[1] {
                let (r0, p0) = (cidx(&n, 0, j, k), cidx(&m, lo[0], j + lo[1], k + lo[2]));
                for i in 0..n[0] {
                    f(r0 + i, p0 + i);
                }
            }
        }
    }

    /// `padded` = the real cells' `real` values, zero on the closed cells.
    pub(crate) fn scatter(&self, real: &[f64], padded: &mut Vec<f64>) {
        padded.clear();
        padded.resize(self.cells(), 0.0);
        self.for_each_cell(|r, p| padded[p] = real[r]);
    }

    /// `real` = the real cells' values of `padded`.
    pub(crate) fn gather(&self, padded: &[f64], real: &mut [f64]) {
        self.for_each_cell(|r, p| real[r] = padded[p]);
    }
}
