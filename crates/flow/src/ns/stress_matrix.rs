//! The implicit viscous solve's operator, assembled: the homogeneous stress divergence
//! div tau of [`Solver::stress_stencil`] as a fixed number of (column, coefficient)
//! pairs per face, the boundary ghosts' rules folded into the coefficients, and its
//! product rho_f q - dt div tau(q). Rows of the regular interior form keep only their
//! distinct coefficients (see [`StressMatrix`]); the product's bits are those of the
//! pairs either way. The solve itself is `stress_solve`.

use super::Solver;
use crate::grid::bc::Bc;
use rayon::prelude::*;

/// The homogeneous stress divergence div tau on the flat face vector (x faces, then
/// y, then z), `width` (column, coefficient) pairs per row (unused pairs: coefficient
/// 0); rows that are not unknowns are empty.
///
/// Most rows are *regular*: every value the stencil reads lies inside the grid, no
/// embedded wall and no boundary ghost enters. Their columns are the row's position
/// plus offsets fixed along a grid line (`rel`), and their fifteen coefficients take
/// seven distinct values ([`REGULAR_TERMS`]), so the product reads those seven
/// (`compact`) instead of the row's pairs: ~60 instead of ~180 bytes per row, the
/// solve's largest data stream. The assembly checks each row
/// against that form (columns and coefficients bit for bit), so the product gives the
/// same bits either way; rows that do not fit use their pairs.
#[derive(Debug, Default)]
pub(super) struct StressMatrix {
    width: usize,
    cols: Vec<u32>,
    coefs: Vec<f64>,
    /// Per row: whether the face is an unknown of the solve.
    pub(super) active: Vec<bool>,
    /// Per row: the coefficient of the row's own value (0 on the rows that are not
    /// unknowns).
    pub(super) diagonal: Vec<f64>,
    /// Per row: whether it is regular (its product reads `compact`).
    regular: Vec<bool>,
    /// Per regular row: its distinct coefficients, in the order of [`REGULAR_TERMS`].
    compact: Vec<[f64; 7]>,
    /// Per grid line of faces (component a, then (j, k) as in the face layout): each
    /// term's column minus the face's index i along the line.
    rel: Vec<[isize; super::stress::STENCIL_TERMS]>,
    /// Per component: the first row of its faces, its faces per grid line, its first
    /// line in `rel` and its number of faces.
    lines: [(usize, usize, usize, usize); 3],
    /// Spatial dimensions of the grid.
    dims: usize,
    /// Per component, per face: the viscosities its row was last assembled from. A row
    /// depends on nothing else that can change between steps (its own six viscosities;
    /// the grid, the bodies' geometry and the homogeneous sides are fixed while
    /// `built_for` holds), so a row whose viscosities are the same bits is kept.
    built: [Vec<[f64; 6]>; 3],
    /// The homogeneous sides the rows were assembled for; None: assemble every row.
    built_for: Option<[Bc; 6]>,
}

impl StressMatrix {
    /// Makes the next assembly build every row (the bodies' geometry changed).
    pub(super) fn invalidate(&mut self) {
        self.built_for = None;
    }
}

/// The coefficients of a regular row of [`Solver::stress_stencil`] in its terms' order,
/// as (index into the row's distinct values, negated): u_a's neighbours along a (2
/// mu_hi / h^2, 2 mu_lo / h^2), then per other axis b the neighbours along b (mu_e+ / h^2,
/// mu_e- / h^2) and the four cross terms (+e+, -e+, -e-, +e-), and last the row's own
/// value (the last distinct value).
const REGULAR_TERMS: [(usize, bool); super::stress::STENCIL_TERMS] = [
    (0, false),
    (1, false),
    (2, false),
    (3, false),
    (2, false),
    (2, true),
    (3, true),
    (3, false),
    (4, false),
    (5, false),
    (4, false),
    (4, true),
    (5, true),
    (5, false),
    (6, false),
];

/// [`REGULAR_TERMS`] on a 2-D grid: the terms of the one other axis, then the own
/// value (the fifth distinct value).
const REGULAR_TERMS_2D: [(usize, bool); super::stress::STENCIL_TERMS_2D] = {
    let mut t = [(4, false); super::stress::STENCIL_TERMS_2D];
    let mut i = 0;
    while i + 1 < t.len() {
        t[i] = REGULAR_TERMS[i];
        i += 1;
    }
    t
};

/// The stress divergence of a regular row: the assembled row's fold, term by term in
/// the same order with the same coefficients (`pattern` picks each from `w`).
#[inline(always)]
fn regular_sum<const W: usize>(
    pattern: &[(usize, bool); W],
    w: &[f64; 7],
    rel: &[isize; super::stress::STENCIL_TERMS],
    i: usize,
    q: &[f64],
) -> f64 {
    let mut s = 0.0;
    for t in 0..W {
        let (k, neg) = pattern[t];
        let c = if neg { -w[k] } else { w[k] };
        s += c * q[(i as isize + rel[t]) as usize];
    }
    s
}

impl StressMatrix {
    /// out = rho_f q - dt div tau(q) on the unknown faces, 0 elsewhere.
    pub(super) fn product(&self, rho: &[f64], dt: f64, q: &[f64], out: &mut [f64]) {
        self.product_with(|row| rho[row] * q[row], dt, q, out);
    }

    /// out = 0 - dt div tau(q) on the unknown faces, 0 elsewhere: with sides and
    /// bodies at rest the bits of [`Solver::apply_stress`] without `rho` (the same
    /// terms folded in the same order, the ghosts' signs folded into the
    /// coefficients exactly), read from the assembled rows instead of the stencils.
    pub(super) fn stress_part(&self, dt: f64, q: &[f64], out: &mut [f64]) {
        self.product_with(|_| 0.0, dt, q, out);
    }

    /// out = own(row) - dt div tau(q) on the unknown faces, 0 elsewhere (`own` a
    /// closure, so that each caller's loop is compiled without a test per row).
    fn product_with(&self, own: impl Fn(usize) -> f64 + Sync, dt: f64, q: &[f64], out: &mut [f64]) {
        let (width, cols, coefs) = (self.width, &self.cols, &self.coefs);
        let three = self.dims == 3;
        let mut rest: &mut [f64] = out;
        let mut done = 0;
        for &(first, len, line0, rows) in &self.lines[..self.dims] {
            let (before, tail) = std::mem::take(&mut rest).split_at_mut(first - done);
            before.fill(0.0);
            let (mine, after) = tail.split_at_mut(rows);
            rest = after;
            done = first + rows;
            crate::solve::par::rows_mut(mine, len).for_each(|(line, o)| {
                let rel = &self.rel[line0 + line];
                let start = first + line * len;
                for (i, y) in o.iter_mut().enumerate() {
                    let row = start + i;
                    if !self.active[row] {
                        *y = 0.0;
                        continue;
                    }
                    let s = if self.regular[row] {
                        if three {
                            regular_sum(&REGULAR_TERMS, &self.compact[row], rel, i, q)
                        } else {
                            regular_sum(&REGULAR_TERMS_2D, &self.compact[row], rel, i, q)
                        }
                    } else {
                        let base = row * width;
                        cols[base..base + width]
                            .iter()
                            .zip(&coefs[base..base + width])
                            .fold(0.0, |s, (&c, &k)| s + k * q[c as usize])
                    };
                    *y = own(row) - dt * s;
                }
            });
        }
        rest.fill(0.0);
    }
}

impl Solver {
    /// Assembles the homogeneous stress divergence into `m` for face vectors of the
    /// component lengths `lens`: per unknown face the terms of its
    /// [`Solver::stress_stencil`], each value's column where the padding would fetch it
    /// ([`Solver::vel_source`]) and the ghost rule's sign of the homogeneous sides
    /// (`hom`) folded into its coefficient.
    pub(super) fn assemble_stress(
        &self,
        mus: &[Vec<[f64; 6]>; 3],
        hom: &[Bc; 6],
        lens: [usize; 3],
        m: &mut StressMatrix,
    ) {
        let n = self.n();
        let dims = self.dims();
        let width = if dims == 3 {
            super::stress::STENCIL_TERMS
        } else {
            super::stress::STENCIL_TERMS_2D
        };
        let pattern: &[(usize, bool)] = if dims == 3 {
            &REGULAR_TERMS
        } else {
            &REGULAR_TERMS_2D
        };
        let offs = [0, lens[0], lens[0] + lens[1]];
        let total = offs[2] + lens[2];
        // Rows whose viscosities are unchanged are kept (only those near the interface
        // change from one step to the next); any other change builds every row.
        let fresh = m.built_for != Some(*hom)
            || m.dims != dims
            || m.active.len() != total
            || (0..3).any(|a| m.built[a].len() != mus[a].len());
        m.built_for = Some(*hom);
        m.width = width;
        m.dims = dims;
        for (b, mu) in m.built.iter_mut().zip(mus) {
            b.resize(mu.len(), [0.0; 6]);
        }
        // (sized only: every row is reset where it is filled, in parallel)
        m.cols.resize(total * width, 0);
        m.coefs.resize(total * width, 0.0);
        m.active.resize(total, false);
        m.diagonal.resize(total, 0.0);
        m.regular.resize(total, false);
        m.compact.resize(total, [0.0; 7]);
        // the face layout of each component: n with one more face along its axis
        let nfs = [0, 1, 2].map(|b| {
            let mut nf = n;
            nf[b] += 1;
            nf
        });
        // the terms' (component, offset) of a regular row of component a, in the
        // stencil's order (see `REGULAR_TERMS`)
        let shape = |a: usize| {
            let mut t = [(0usize, [0isize; 3]); super::stress::STENCIL_TERMS];
            let e = |b: usize, s: isize| {
                let mut d = [0isize; 3];
                d[b] = s;
                d
            };
            t[0] = (a, e(a, 1));
            t[1] = (a, e(a, -1));
            for (m, b) in (0..dims).filter(|&b| b != a).enumerate() {
                let mut up = e(b, 1);
                up[a] = -1;
                t[2 + 6 * m..8 + 6 * m].copy_from_slice(&[
                    (a, e(b, 1)),
                    (a, e(b, -1)),
                    (b, e(b, 1)),
                    (b, up),
                    (b, [0; 3]),
                    (b, e(a, -1)),
                ]);
            }
            t[width - 1] = (a, [0; 3]);
            t
        };
        // each grid line's columns of a regular row, less the face's i
        m.rel.clear();
        let mut first = 0;
        for a in 0..3 {
            let nf = nfs[a];
            let lines = if a < dims { nf[1] * nf[2] } else { 0 };
            m.lines[a] = (offs[a], nf[0], first, lens[a]);
            first += lines;
            let sh = shape(a);
            for line in 0..lines {
                let (j, k) = ((line % nf[1]) as isize, (line / nf[1]) as isize);
                let mut rel = [0isize; super::stress::STENCIL_TERMS];
                for (r, &(b, d)) in rel.iter_mut().zip(&sh).take(width) {
                    let nb = nfs[b];
                    *r = offs[b] as isize
                        + d[0]
                        + nb[0] as isize * ((j + d[1]) + nb[1] as isize * (k + d[2]));
                }
                m.rel.push(rel);
            }
        }
        let same = |x: &[f64; 6], y: &[f64; 6]| (0..6).all(|t| x[t].to_bits() == y[t].to_bits());
        let mut cols: &mut [u32] = &mut m.cols;
        let mut coefs: &mut [f64] = &mut m.coefs;
        let mut active: &mut [bool] = &mut m.active;
        let mut diagonal: &mut [f64] = &mut m.diagonal;
        let mut regular: &mut [bool] = &mut m.regular;
        let mut compact: &mut [[f64; 7]] = &mut m.compact;
        for (a, &len) in lens.iter().enumerate() {
            let (c, rest_c) = std::mem::take(&mut cols).split_at_mut(len * width);
            let (k, rest_k) = std::mem::take(&mut coefs).split_at_mut(len * width);
            let (act, rest_a) = std::mem::take(&mut active).split_at_mut(len);
            let (dg, rest_d) = std::mem::take(&mut diagonal).split_at_mut(len);
            let (rg, rest_r) = std::mem::take(&mut regular).split_at_mut(len);
            let (cp, rest_p) = std::mem::take(&mut compact).split_at_mut(len);
            (cols, coefs, active, diagonal, regular, compact) =
                (rest_c, rest_k, rest_a, rest_d, rest_r, rest_p);
            if a >= dims {
                c.fill(0);
                k.fill(0.0);
                act.fill(false);
                dg.fill(0.0);
                rg.fill(false);
                cp.fill([0.0; 7]);
                continue;
            }
            let nf = nfs[a];
            let sh = shape(a);
            let rels = &m.rel[m.lines[a].2..];
            let built = &mut m.built[a];
            let in_grid =
                |b: usize, q: [isize; 3]| (0..3).all(|x| q[x] >= 0 && q[x] < nfs[b][x] as isize);
            c.par_chunks_mut(nf[0] * width)
                .zip(k.par_chunks_mut(nf[0] * width))
                .zip(act.par_chunks_mut(nf[0]))
                .zip(dg.par_chunks_mut(nf[0]))
                .zip(rg.par_chunks_mut(nf[0]).zip(cp.par_chunks_mut(nf[0])))
                .zip(built.par_chunks_mut(nf[0]))
                .with_min_len(crate::solve::par::min_rows(nf[0]))
                .enumerate()
                .for_each(|(row, (((((cr, kr), ar), dr), (rr, pr)), br))| {
                    let (j, kk) = (row % nf[1], row / nf[1]);
                    let rel = &rels[row];
                    for i in 0..nf[0] {
                        let idx = [i, j, kk];
                        let f = Self::fi(&n, a, idx);
                        if !fresh && same(&br[i], &mus[a][f]) {
                            continue;
                        }
                        br[i] = mus[a][f];
                        cr[i * width..(i + 1) * width].fill(0);
                        kr[i * width..(i + 1) * width].fill(0.0);
                        (ar[i], dr[i], rr[i], pr[i]) = (false, 0.0, false, [0.0; 7]);
                        if !self.is_unknown(a, idx[a]) || self.is_inside(a, f) {
                            continue;
                        }
                        ar[i] = true;
                        let ii = [i as isize, j as isize, kk as isize];
                        let st = self.stress_stencil(&mus[a][f], a, ii, true);
                        let (cc, kc) = (
                            &mut cr[i * width..(i + 1) * width],
                            &mut kr[i * width..(i + 1) * width],
                        );
                        let mut ghost = false;
                        for (t, &(b, d, coef)) in st.terms[..st.len].iter().enumerate() {
                            let b = b as usize;
                            let q = [ii[0] + d[0], ii[1] + d[1], ii[2] + d[2]];
                            let (src, side) = self.vel_source(hom, b, q);
                            ghost |= side.is_some() || !in_grid(b, q);
                            let sign = side.map_or(1.0, |s| hom[s].tangential_ghost(b, 1.0));
                            cc[t] = (offs[b] + src) as u32;
                            kc[t] = sign * coef;
                            if cc[t] as usize == offs[a] + f {
                                dr[i] += kc[t];
                            }
                        }
                        if ghost || st.len != width {
                            continue;
                        }
                        // the row's distinct values, then the check that the row is
                        // exactly the regular form
                        let mut w = [0.0; 7];
                        for (t, &(x, neg)) in pattern.iter().enumerate() {
                            if !neg {
                                w[x] = kc[t];
                            }
                        }
                        rr[i] = (0..width).all(|t| {
                            let (x, neg) = pattern[t];
                            let want = if neg { -w[x] } else { w[x] };
                            let (b, d, _) = st.terms[t];
                            (b as usize, d) == sh[t]
                                && cc[t] as isize == i as isize + rel[t]
                                && kc[t].to_bits() == want.to_bits()
                        });
                        if rr[i] {
                            pr[i] = w;
                        }
                    }
                });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bodies::{shapes::Shape, Body};
    use crate::grid::FaceFields;
    use crate::ns::padded::Padded;
    use crate::{Fluid, Grid};

    /// The test problem: a variable viscosity (liquid below, a mixture above), an
    /// embedded ball, mixed sides; pseudo-random face densities and velocities.
    struct Problem {
        s: Solver,
        mus: [Vec<[f64; 6]>; 3],
        plans: [Vec<(u32, u8)>; 3],
        hom: [Bc; 6],
        rho: FaceFields,
        q: FaceFields,
    }

    fn problem(g: Grid, periodic_x: bool) -> Problem {
        let bc = crate::ns::mixed_sides(periodic_x, Bc::Symmetry, 0.4);
        let liquid = Fluid {
            rho: 1000.0,
            mu: 0.3,
        };
        let gas = Fluid {
            rho: 1.2,
            mu: 1.8e-5,
        };
        let mut s = Solver::new(g, bc, liquid);
        let c = (0..g.nx * g.ny * g.nz)
            .map(|i| {
                if (i / g.nx) % g.ny < g.ny / 2 {
                    1.0
                } else {
                    0.3
                }
            })
            .collect();
        s.set_two_phase(c, liquid, gas);
        let centre = [0.52, 0.41, 0.3];
        s.set_embedded(
            vec![Body {
                shape: Shape::Sphere {
                    centre,
                    radius: 0.23,
                },
                velocity: [0.2, -0.1, 0.05],
            }],
            3,
        );
        let tp = s.two_phase.as_ref().unwrap();
        let mu_cells: Vec<f64> = s
            .material_fraction()
            .iter()
            .map(|&x| tp.viscosity(x))
            .collect();
        let mu = Padded::new(s.n(), g.is_2d(), |q| s.cell_at(&mu_cells, q));
        let dims = s.dims();
        let n = s.n();
        let mut mus: [Vec<[f64; 6]>; 3] = Default::default();
        let mut plans: [Vec<(u32, u8)>; 3] = Default::default();
        for a in 0..dims {
            let mut nf = n;
            nf[a] += 1;
            for f in 0..nf[0] * nf[1] * nf[2] {
                let (i, j, k) = (f % nf[0], (f / nf[0]) % nf[1], f / (nf[0] * nf[1]));
                mus[a].push(s.face_viscosities(&mu, a, [i as isize, j as isize, k as isize]));
            }
            let (extent, direct) = s.padding_layout(&s.bc, a);
            Padded::plan(
                extent,
                g.is_2d(),
                direct,
                |q| s.vel_source(&s.bc, a, q),
                &mut plans[a],
            );
        }
        let hom = s.homogeneous_bc();
        let mut rho = FaceFields::filled(&g, 0.0);
        let mut q = FaceFields::filled(&g, 0.0);
        let mut i = 0;
        for (r, x) in [&mut rho.x, &mut rho.y, &mut rho.z]
            .into_iter()
            .zip([&mut q.x, &mut q.y, &mut q.z])
        {
            for (r, x) in r.iter_mut().zip(x.iter_mut()) {
                *r = 1.0 + ((i * 104729) % 997) as f64;
                *x = ((i * 7919) % 1009) as f64 / 1009.0 - 0.5;
                i += 1;
            }
        }
        Problem {
            s,
            mus,
            plans,
            hom,
            rho,
            q,
        }
    }

    /// The assembled operator is the matrix-free one: on pseudo-random vectors both give
    /// rho q - dt div tau(q) to round-off, with a variable viscosity, an embedded ball
    /// (Shortley-Weller rows), periodic, moving-wall, symmetry and pool sides, on both
    /// grid kinds; and the product, which reads the regular rows' compact form, gives
    /// the assembled rows' bits.
    #[test]
    fn assembled_stress_operator_equals_the_matrix_free_one() {
        for g in [Grid::new_3d(10, 8, 6, 0.1), Grid::new_2d(12, 8, 0.1)] {
            for periodic_x in [false, true] {
                let Problem {
                    s,
                    mus,
                    plans,
                    hom,
                    rho,
                    q,
                } = problem(g, periodic_x);
                let dt = 1e-3;
                let (mut pv, mut want) = (Default::default(), FaceFields::default());
                s.apply_stress(&q, &hom, true, &rho, &mus, &plans, dt, &mut pv, &mut want);
                let lens = [q.x.len(), q.y.len(), q.z.len()];
                let mut m = StressMatrix::default();
                s.assemble_stress(&mus, &hom, lens, &mut m);
                let flat: Vec<f64> = q.values().collect();
                let rho_flat: Vec<f64> = rho.values().collect();
                let scale = want.values().map(f64::abs).fold(0.0, f64::max);
                let mut rows = 0;
                for (row, w) in want.values().enumerate() {
                    let base = row * m.width;
                    let mut got = if m.active[row] {
                        rho_flat[row] * flat[row]
                    } else {
                        0.0
                    };
                    let st: f64 = (0..m.width)
                        .map(|t| m.coefs[base + t] * flat[m.cols[base + t] as usize])
                        .sum();
                    got -= dt * st;
                    rows += usize::from(m.active[row]);
                    assert!(
                        (got - w).abs() <= 1e-12 * scale,
                        "row {row}: assembled {got}, matrix-free {w} (2-D {}, periodic x {periodic_x})",
                        g.is_2d()
                    );
                }
                assert!(rows > lens[0], "the solve has unknowns in every component");
                // the product (regular rows from their compact form) gives the bits of
                // the assembled rows' fold
                let mut out = vec![f64::NAN; flat.len()];
                m.product(&rho_flat, dt, &flat, &mut out);
                for (row, &o) in out.iter().enumerate() {
                    let base = row * m.width;
                    let want = if m.active[row] {
                        let st = (0..m.width).fold(0.0, |acc, t| {
                            acc + m.coefs[base + t] * flat[m.cols[base + t] as usize]
                        });
                        rho_flat[row] * flat[row] - dt * st
                    } else {
                        0.0
                    };
                    assert_eq!(
                        o.to_bits(),
                        want.to_bits(),
                        "row {row}: product {o}, rows {want}"
                    );
                }
                let regular = m.regular.iter().filter(|&&r| r).count();
                assert!(
                    regular > rows / 10 && regular < rows,
                    "{regular} regular rows of {rows}"
                );
            }
        }
    }

    /// With sides and bodies at rest the residual's stress part read from the
    /// assembled rows ([`StressMatrix::stress_part`]) has the bits of the matrix-free
    /// one ([`Solver::apply_stress`] with the real sides), on both grid kinds, with
    /// and without a periodic axis, an embedded ball and a variable viscosity.
    #[test]
    fn the_stress_part_at_rest_has_the_matrix_free_bits() {
        for g in [Grid::new_3d(10, 8, 6, 0.1), Grid::new_2d(12, 8, 0.1)] {
            for periodic_x in [false, true] {
                let Problem {
                    mut s,
                    mus,
                    hom,
                    rho,
                    q,
                    ..
                } = problem(g, periodic_x);
                s.bc = hom;
                for b in &mut s.embedded.as_mut().unwrap().bodies {
                    b.velocity = [0.0; 3];
                }
                let mut plans: [Vec<(u32, u8)>; 3] = Default::default();
                for (a, plan) in plans.iter_mut().enumerate().take(s.dims()) {
                    let (extent, direct) = s.padding_layout(&s.bc, a);
                    Padded::plan(
                        extent,
                        g.is_2d(),
                        direct,
                        |x| s.vel_source(&s.bc, a, x),
                        plan,
                    );
                }
                let dt = 1e-3;
                let (mut pv, mut want) = (Default::default(), FaceFields::default());
                let sides = s.bc;
                s.apply_stress(
                    &q, &sides, false, &rho, &mus, &plans, dt, &mut pv, &mut want,
                );
                let lens = [q.x.len(), q.y.len(), q.z.len()];
                let mut m = StressMatrix::default();
                s.assemble_stress(&mus, &hom, lens, &mut m);
                let flat: Vec<f64> = q.values().collect();
                let mut got = vec![f64::NAN; flat.len()];
                m.stress_part(dt, &flat, &mut got);
                let mut nonzero = 0;
                for (row, (g, w)) in got.iter().zip(want.values()).enumerate() {
                    assert_eq!(
                        g.to_bits(),
                        w.to_bits(),
                        "row {row}: rows {g}, stencils {w}"
                    );
                    nonzero += usize::from(w != 0.0);
                }
                assert!(nonzero > lens[0], "{nonzero} rows carry a stress");
            }
        }
    }

    /// Timing probe, not a test of correctness: the product against the plain fold
    /// over every row's pairs, 160 x 28 x 16 cells.
    /// `cargo test --release -p flow --lib stress_product_timing -- --ignored --nocapture`
    #[test]
    fn rows_kept_from_the_last_assembly_equal_a_fresh_assembly() {
        // The incremental assembly keeps the rows whose six viscosities are the same
        // bits: after a change of some viscosities (a moving interface) it must give
        // exactly the matrix a fresh assembly gives, and a change of the homogeneous
        // sides must rebuild every row.
        for g in [Grid::new_3d(10, 8, 6, 0.1), Grid::new_2d(12, 8, 0.1)] {
            let Problem {
                s, mut mus, hom, q, ..
            } = problem(g, false);
            let lens = [q.x.len(), q.y.len(), q.z.len()];
            let mut kept = StressMatrix::default();
            s.assemble_stress(&mus, &hom, lens, &mut kept);
            // every third face of each component a new set of viscosities
            for m in mus.iter_mut() {
                for (f, v) in m.iter_mut().enumerate() {
                    if f % 3 == 0 {
                        v.iter_mut().for_each(|x| *x = *x * 1.7 + 0.01);
                    }
                }
            }
            s.assemble_stress(&mus, &hom, lens, &mut kept);
            let mut fresh = StressMatrix::default();
            s.assemble_stress(&mus, &hom, lens, &mut fresh);
            let same = |a: &StressMatrix, b: &StressMatrix| {
                a.cols == b.cols
                    && a.coefs
                        .iter()
                        .map(|x| x.to_bits())
                        .eq(b.coefs.iter().map(|x| x.to_bits()))
                    && a.active == b.active
                    && a.diagonal
                        .iter()
                        .map(|x| x.to_bits())
                        .eq(b.diagonal.iter().map(|x| x.to_bits()))
                    && a.regular == b.regular
                    && a.compact == b.compact
            };
            assert!(
                same(&kept, &fresh),
                "kept rows differ from a fresh assembly"
            );
            // other homogeneous sides: every row is rebuilt (a face next to a
            // symmetry side now takes the wall's ghost rule)
            let mut other = hom;
            other[2] = Bc::Wall { velocity: [0.0; 3] };
            s.assemble_stress(&mus, &other, lens, &mut kept);
            let mut fresh = StressMatrix::default();
            s.assemble_stress(&mus, &other, lens, &mut fresh);
            assert!(same(&kept, &fresh), "a change of sides was not rebuilt");
        }
    }

    #[test]
    #[ignore]
    fn stress_product_timing() {
        let Problem {
            s,
            mus,
            hom,
            rho,
            q,
            ..
        } = problem(Grid::new_3d(160, 28, 16, 0.1), false);
        let lens = [q.x.len(), q.y.len(), q.z.len()];
        let mut m = StressMatrix::default();
        s.assemble_stress(&mus, &hom, lens, &mut m);
        let flat: Vec<f64> = q.values().collect();
        let rho_flat: Vec<f64> = rho.values().collect();
        let mut out = vec![0.0; flat.len()];
        // the two alternated in rounds, medians (this machine's speed drifts)
        let reps = 10;
        let (mut compact, mut pairs) = (Vec::new(), Vec::new());
        for _ in 0..15 {
            let t = std::time::Instant::now();
            for _ in 0..reps {
                m.product(&rho_flat, 1e-3, &flat, &mut out);
            }
            compact.push(t.elapsed().as_secs_f64() / reps as f64);
            let t = std::time::Instant::now();
            for _ in 0..reps {
                for (row, y) in out.iter_mut().enumerate() {
                    if !m.active[row] {
                        *y = 0.0;
                        continue;
                    }
                    let base = row * m.width;
                    let st = m.cols[base..base + m.width]
                        .iter()
                        .zip(&m.coefs[base..base + m.width])
                        .fold(0.0, |s, (&c, &k)| s + k * flat[c as usize]);
                    *y = rho_flat[row] * flat[row] - 1e-3 * st;
                }
            }
            pairs.push(t.elapsed().as_secs_f64() / reps as f64);
        }
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let (compact, pairs) = (median(&mut compact), median(&mut pairs));
        let regular = m.regular.iter().filter(|&&r| r).count();
        println!(
            "{} rows ({regular} regular): product {:.0} us, pairs {:.0} us",
            flat.len(),
            compact * 1e6,
            pairs * 1e6
        );
    }
}
