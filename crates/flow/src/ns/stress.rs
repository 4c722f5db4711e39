//! The variable-viscosity stress of the two-phase step, div(mu (grad u + grad u^T)) on
//! the MAC grid: mu at cell centres for the normal stresses, the harmonic mean of the
//! four cells around each edge for the shear stresses ([`super::edge_viscosity`]),
//! Shortley-Weller differences across embedded walls; and the explicit step's limit
//! from the operator's true diagonal. Used explicitly by the two-phase right-hand side
//! and implicitly by `stress_solve`.

use super::padded::Padded;
use super::{edge_viscosity, Solver};

/// Most terms of a [`Stencil`]: u_a at the face and its 2 d neighbours, and four
/// values of each other component.
pub(super) const STENCIL_TERMS: usize = 15;

/// Most terms of a [`Stencil`] on a 2-D grid: u_a and its four neighbours, four values of
/// the other component.
pub(super) const STENCIL_TERMS_2D: usize = 9;

/// The stress divergence at one face as a linear combination of velocity values
/// ([`Solver::stress_stencil`]).
#[derive(Debug, Clone, Copy)]
pub(super) struct Stencil {
    /// (component, offset from the face, coefficient) for the first `len` entries.
    pub(super) terms: [(u8, [isize; 3], f64); STENCIL_TERMS],
    /// Number of terms in use.
    pub(super) len: usize,
    /// The embedded walls' velocities' contribution.
    pub(super) constant: f64,
}

impl Default for Stencil {
    fn default() -> Self {
        Self {
            terms: [(0, [0; 3], 0.0); STENCIL_TERMS],
            len: 0,
            constant: 0.0,
        }
    }
}

impl Stencil {
    fn push(&mut self, component: usize, offset: [isize; 3], coefficient: f64) {
        self.terms[self.len] = (component as u8, offset, coefficient);
        self.len += 1;
    }
}

impl Solver {
    /// Divergence of the viscous stress mu (grad u + grad u^T), component a, face idx.
    /// Where the face's stencil crosses an embedded surface, the derivatives of u_a
    /// across it take the wall value at the wall's distance theta h (Shortley-Weller,
    /// as in the single-phase operator): the wall value is the body's velocity, or 0
    /// for the `homogeneous` operator of the implicit solve; the cross terms
    /// d u_b / d x_a keep their regular differences.
    pub(super) fn stress_divergence(
        &self,
        v: &[Padded],
        mu: &Padded,
        a: usize,
        idx: [isize; 3],
        homogeneous: bool,
    ) -> f64 {
        let mus = self.face_viscosities(mu, a, idx);
        self.stress_divergence_with(v, &mus, a, idx, homogeneous)
    }

    /// The viscosities [`Solver::stress_divergence`] uses at face idx of component a:
    /// the cells above and below along a, then for each other axis b in turn the edge
    /// viscosities at +1/2 e_b and -1/2 e_b ([`edge_viscosity`] of four cells).
    /// The implicit solve computes them once per solve instead of once per operator
    /// application.
    pub(super) fn face_viscosities(&self, mu: &Padded, a: usize, idx: [isize; 3]) -> [f64; 6] {
        let cell = |d: [isize; 3]| mu.at([idx[0] + d[0], idx[1] + d[1], idx[2] + d[2]]);
        let mut e_a = [0isize; 3];
        e_a[a] = 1;
        let add = |x: [isize; 3], y: [isize; 3]| [x[0] + y[0], x[1] + y[1], x[2] + y[2]];
        let neg = |x: [isize; 3]| [-x[0], -x[1], -x[2]];
        let mut out = [0.0; 6];
        out[0] = cell([0; 3]);
        out[1] = cell(neg(e_a));
        let mut k = 2;
        for b in (0..self.dims()).filter(|&b| b != a) {
            let mut e_b = [0isize; 3];
            e_b[b] = 1;
            // edge at +1/2 e_b: cells idx, idx - e_a, idx + e_b, idx + e_b - e_a
            out[k] = edge_viscosity([
                cell([0; 3]),
                cell(neg(e_a)),
                cell(e_b),
                cell(add(e_b, neg(e_a))),
            ]);
            out[k + 1] = edge_viscosity([
                cell([0; 3]),
                cell(neg(e_a)),
                cell(neg(e_b)),
                cell(add(neg(e_b), neg(e_a))),
            ]);
            k += 2;
        }
        out
    }

    /// [`Solver::stress_divergence`] with its viscosities given
    /// ([`Solver::face_viscosities`]): the [`Stencil`] of
    /// [`Solver::stress_stencil`] applied to `v`.
    pub(super) fn stress_divergence_with(
        &self,
        v: &[Padded],
        mus: &[f64; 6],
        a: usize,
        idx: [isize; 3],
        homogeneous: bool,
    ) -> f64 {
        let st = self.stress_stencil(mus, a, idx, homogeneous);
        st.terms[..st.len]
            .iter()
            .fold(st.constant, |s, &(b, d, k)| {
                s + k * v[b as usize].at([idx[0] + d[0], idx[1] + d[1], idx[2] + d[2]])
            })
    }

    /// The stress divergence of component a at face idx as a linear stencil: the
    /// coefficients of the velocity values it reads (component, offset from the face)
    /// and the part that the embedded walls' velocities contribute (0 for the
    /// `homogeneous` operator). With the spacings d+ and d- towards the neighbours
    /// along each axis b (h, or theta h to a Shortley-Weller wall) and s_b = (d+ + d-)
    /// / 2,
    ///
    ///   div tau_a = [2 mu_hi (u+ - u0) / d+ - 2 mu_lo (u0 - u-) / d-] / s_a
    ///     + sum_{b != a} [mu_e+ ((u+ - u0) / d+ + (u_b(e_b) - u_b(e_b - e_a)) / h)
    ///                   - mu_e- ((u0 - u-) / d- + (u_b(0) - u_b(-e_a)) / h)] / s_b,
    ///
    /// u+- the neighbours of u_a along b, or the wall's velocity where the stencil
    /// crosses an embedded surface (the cross terms d u_b / d x_a keep their regular
    /// differences). The one description of the operator that both its matrix-free
    /// application and the implicit solve's assembled matrix use.
    pub(super) fn stress_stencil(
        &self,
        mus: &[f64; 6],
        a: usize,
        idx: [isize; 3],
        homogeneous: bool,
    ) -> Stencil {
        let h = self.grid.h;
        let mut e_a = [0isize; 3];
        e_a[a] = 1;
        let cross = self.embedded.as_ref().and_then(|e| {
            let n = self.n();
            let f = Self::fi(&n, a, [idx[0] as usize, idx[1] as usize, idx[2] as usize]);
            let slot = e.crossing_index[a][f];
            (slot != u32::MAX).then(|| (e, &e.crossings[slot as usize]))
        });
        let mut st = Stencil::default();
        // u_a's neighbours along b, weighted k+ / d+ and k- / d- over s_b; returns the
        // centre's share and s_b
        let sides = |st: &mut Stencil, b: usize, k: [f64; 2]| -> (f64, f64) {
            let mut e_b = [0isize; 3];
            e_b[b] = 1;
            let mut side = [
                (Some(e_b), 0.0, h),
                (Some([-e_b[0], -e_b[1], -e_b[2]]), 0.0, h),
            ];
            if let Some((e, c)) = cross {
                for (si, sd) in side.iter_mut().enumerate() {
                    let (theta, body) = c[2 * b + si];
                    if theta.is_finite() {
                        let wall = if homogeneous {
                            0.0
                        } else {
                            e.bodies[body].velocity[a]
                        };
                        *sd = (None, wall, theta * h);
                    }
                }
            }
            let span = 0.5 * (side[0].2 + side[1].2);
            let mut own = 0.0;
            for ((d, wall, dist), k) in side.into_iter().zip(k) {
                let w = k / (dist * span);
                match d {
                    Some(d) => st.push(a, d, w),
                    None => st.constant += w * wall,
                }
                own -= w;
            }
            (own, span)
        };
        // normal stress: cells idx (high) and idx - e_a (low)
        let (mut own, _) = sides(&mut st, a, [2.0 * mus[0], 2.0 * mus[1]]);
        let mut k = 2;
        for b in (0..self.dims()).filter(|&b| b != a) {
            let mut e_b = [0isize; 3];
            e_b[b] = 1;
            let (mu_hi, mu_lo) = (mus[k], mus[k + 1]);
            k += 2;
            let (o, span) = sides(&mut st, b, [mu_hi, mu_lo]);
            own += o;
            // the cross terms mu_e (d u_b / d x_a) at the two edges, over s_b
            let (wh, wl) = (mu_hi / (h * span), mu_lo / (h * span));
            st.push(b, e_b, wh);
            st.push(b, [e_b[0] - e_a[0], e_b[1] - e_a[1], e_b[2] - e_a[2]], -wh);
            st.push(b, [0; 3], -wl);
            st.push(b, [-e_a[0], -e_a[1], -e_a[2]], wl);
        }
        st.push(a, [0; 3], own);
        st
    }

    /// Largest diagonal coefficient of the explicit stress operator over the unknown
    /// faces: for component a at face f,
    ///
    ///   D_f = [2 (mu_hi + mu_lo) + sum_{b != a} (mu_e+ + mu_e-)] / (rho_f h^2),
    ///
    /// with the cell viscosities on both sides along a and the edge viscosities
    /// ([`edge_viscosity`] of four cells) along every other axis b, as [`Solver::stress_divergence`] uses
    /// them. Forward Euler on du/dt = -D u is stable for dt <= 1 / D (Gershgorin: the
    /// off-diagonal sum equals the diagonal), so the explicit step must respect
    /// 1 / max D_f. With constant viscosity this is (2 d + 2) nu / h^2; next to an
    /// interface at a large density ratio the edge viscosity of the liquid divided by a
    /// gas face density makes it far larger than any face's own mu / rho (the reason
    /// for the gas-side velocity spikes of Hysing's test case 2). Shortley-Weller walls
    /// (theta < 1) raise the true diagonal further; they are not included (use implicit
    /// viscosity with embedded bodies).
    pub(crate) fn stress_rate(&self) -> f64 {
        let Some(tp) = &self.two_phase else {
            return 0.0;
        };
        let n = self.n();
        let dims = self.dims();
        let h2 = self.grid.h * self.grid.h;
        let material = &self.material;
        let cell_mu = |q: [isize; 3]| {
            let mut c = [0usize; 3];
            for b in 0..3 {
                let m = n[b] as isize;
                c[b] = if self.bc[2 * b] == crate::grid::bc::Bc::Periodic {
                    q[b].rem_euclid(m) as usize
                } else {
                    q[b].clamp(0, m - 1) as usize
                };
            }
            tp.viscosity(material[self.grid.c(c[0], c[1], c[2])])
        };
        use rayon::prelude::*;
        let mut rate = 0.0f64;
        for a in 0..dims {
            let mut nf = n;
            nf[a] += 1;
            let rho = Self::comp(&self.face_rho, a);
            // rows of faces in parallel: a maximum does not depend on the order
            let row_rate = |row: usize| {
                let (j, k) = (row % nf[1], row / nf[1]);
                let mut rate = 0.0f64;
                for i in 0..nf[0] {
                    let idx = [i, j, k];
                    let f = Self::fi(&n, a, idx);
                    if !self.is_unknown(a, idx[a]) || self.is_inside(a, f) {
                        continue;
                    }
                    let q = [i as isize, j as isize, k as isize];
                    let at = |d: [isize; 3]| cell_mu([q[0] + d[0], q[1] + d[1], q[2] + d[2]]);
                    let mut ea = [0isize; 3];
                    ea[a] = -1;
                    let mut sum = 2.0 * (at([0; 3]) + at(ea));
                    for b in (0..dims).filter(|&b| b != a) {
                        for s in [1isize, -1] {
                            let mut eb = [0isize; 3];
                            eb[b] = s;
                            let mut ebea = eb;
                            ebea[a] = -1;
                            sum += edge_viscosity([at([0; 3]), at(ea), at(eb), at(ebea)]);
                        }
                    }
                    rate = rate.max(sum / (rho[f] * h2));
                }
                rate
            };
            let component = (0..nf[1] * nf[2])
                .into_par_iter()
                .with_min_len(crate::solve::par::min_rows(nf[0]))
                .map(row_rate)
                .reduce(|| 0.0, f64::max);
            rate = rate.max(component);
        }
        rate
    }
}
