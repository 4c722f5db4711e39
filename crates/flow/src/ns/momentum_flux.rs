//! The consistent transport's control-volume fluxes (`ns/two_phase.rs`): each velocity
//! component's control volumes exchange mass F and momentum F u~ through their faces,
//! u~ Koren-limited, F carrying the liquid the geometric (PLIC) advection moves
//! ([`Solver::mass_shares`], [`Solver::cv_flux`]).

use crate::grid::FaceFields;
use crate::ns::padded::Padded;
use crate::ns::Solver;
use rayon::prelude::*;

/// Koren-limited face value from the upwind-upwind, upwind and downwind values:
/// q_u + (1/2) minmod(2 d1, (d1 + 2 d2)/3, 2 d2), d1 = q_u - q_uu, d2 = q_d - q_u.
#[inline]
pub(crate) fn koren(quu: f64, qu: f64, qd: f64) -> f64 {
    let d1 = qu - quu;
    let d2 = qd - qu;
    if d1 * d2 <= 0.0 {
        return qu;
    }
    let m = (2.0 * d1.abs())
        .min((d1 + 2.0 * d2).abs() / 3.0)
        .min(2.0 * d2.abs());
    qu + 0.5 * m * d1.signum()
}

/// The liquid shares of the mass fluxes ([`Solver::mass_shares`]).
#[derive(Debug, Default)]
pub(super) struct MassShares {
    face: FaceFields,
    mid: [Vec<f64>; 3],
    pface: [Padded; 3],
    pmid: [Padded; 3],
}

/// Mass and momentum fluxes through the control-volume faces of one velocity
/// component, per axis b: entry [b] holds (F, F u~) at +1/2 e_b of every face with its
/// b index shifted by one (the first layer is the control-volume face below face 0).
/// Computed once per control-volume face, not once from each side.
#[derive(Debug, Default)]
pub(crate) struct CvFluxes {
    pub(super) values: [Vec<(f64, f64)>; 3],
    pub(super) extent: [[usize; 3]; 3],
}

impl CvFluxes {
    /// The flux at +1/2 e_b of face `idx` (b index from -1).
    #[inline]
    pub(super) fn at(&self, b: usize, idx: [isize; 3]) -> (f64, f64) {
        let e = &self.extent[b];
        let mut q = [idx[0] as usize, idx[1] as usize, idx[2] as usize];
        q[b] = (idx[b] + 1) as usize;
        self.values[b][q[0] + e[0] * (q[1] + e[1] * q[2])]
    }
}

impl Solver {
    /// Mass and momentum fluxes through the control-volume face at +1/2 e_b of face
    /// idx (component a): (F, F u~), u~ Koren-limited from the padded components `v`.
    /// The mass flux carries the liquid the geometric advection moves (`share`, with
    /// `rho` = (rho_l, rho_g)): along a (the cell's mid-plane) from the cell's PLIC slab,
    /// across (a cell-face edge) the mean of the two cell faces' fluxes it lies between,
    /// as Bussmann, Kothe & Sicilian (ASME FEDSM2002-31125) and Rudman (Int. J. Numer.
    /// Meth. Fluids 24, 1997) build consistent momentum on a MAC grid. An interpolated
    /// face density instead lets a gas face next to the interface receive liquid mass
    /// that the advection never brings: its velocity is then pulled towards the liquid's
    /// and the light phase above a moving surface is dragged (issue 13's sloshing air).
    pub(super) fn cv_flux(
        v: &[Padded],
        pr: &[Padded],
        share: &MassShares,
        rho: (f64, f64),
        a: usize,
        b: usize,
        idx: [isize; 3],
    ) -> (f64, f64) {
        // every value is read at a storage index stepped by strides from the one
        // index computed per array (the same values as `at` on shifted indices)
        let (va, sa) = (&v[a].data, v[a].stride(b));
        let c = v[a].flat(idx);
        let dens = |phi: f64| rho.1 + (rho.0 - rho.1) * phi.clamp(0.0, 1.0);
        let (u_adv, f) = if b == a {
            let u = 0.5 * (va[c] + va[c + sa]);
            (u, u * dens(share.pmid[a].at(idx)))
        } else {
            let mut q = idx;
            q[b] += 1;
            let (vb, pf) = (&v[b], &share.pface[b]);
            let (cq, fq) = (vb.flat(q), pf.flat(q));
            let (vq, vm) = (vb.data[cq], vb.data[cq - vb.stride(a)]);
            (
                0.5 * (vq + vm),
                0.5 * (vq * dens(pf.data[fq]) + vm * dens(pf.data[fq - pf.stride(a)])),
            )
        };
        let dir = if u_adv != 0.0 { u_adv } else { f };
        if dir == 0.0 {
            return (0.0, 0.0);
        }
        // upwind-upwind, upwind and downwind values of component a along b, and the
        // upwind face's field index
        let mut up = idx;
        let (iuu, iu, id) = if dir > 0.0 {
            (c - sa, c, c + sa)
        } else {
            up[b] += 1;
            (c + 2 * sa, c + sa, c)
        };
        // The mean of two cell faces' fluxes can carry liquid from the half of a cell
        // that belongs to the neighbouring control volume: bounded by the donor
        // volume's own density it never drains more than that volume holds (positive
        // densities for a Courant number below 1/2 per axis; without it a dam break's
        // front drove face densities negative).
        let f = if u_adv != 0.0 {
            u_adv * (f / u_adv).clamp(rho.1, pr[a].at(up).max(rho.1))
        } else {
            f
        };
        let q = koren(va[iuu], va[iu], va[id]);
        (f, f * q)
    }

    /// The liquid shares of the mass fluxes for velocity `v` over dt: per cell face, the
    /// liquid fraction of the slab its velocity sweeps from the upwind cell; per cell and
    /// axis, that of the slab crossing the cell's mid-plane with the mean of its two
    /// faces' velocities ([`crate::interface::vof::Vof::slab_fraction`] on `c`, the
    /// fraction whose planes are `planes`).
    pub(super) fn mass_shares(
        &self,
        v: &FaceFields,
        c: &[f64],
        planes: &[[f64; 4]],
        dt: f64,
        out: &mut MassShares,
    ) {
        let tp = self.two_phase.as_ref().expect("two-phase state");
        let vof = &tp.vof;
        let n = self.n();
        let h = self.grid.h;
        let two_d = self.grid.is_2d();
        let g = self.grid;
        let MassShares {
            face,
            mid,
            pface,
            pmid,
        } = out;
        face.fill_like(v, 0.0);
        for b in 0..self.dims() {
            let mut nf = n;
            nf[b] += 1;
            let vb = Self::comp(v, b);
            let fb = match b {
                0 => &mut face.x,
                1 => &mut face.y,
                _ => &mut face.z,
            };
            crate::solve::par::rows_mut(fb, nf[0]).for_each(|(row, o)| {
                let (j, k) = (row % nf[1], row / nf[1]);
                for (i, x) in o.iter_mut().enumerate() {
                    let u = vb[Self::fi(&n, b, [i, j, k])];
                    let w = (u.abs() * dt / h).clamp(1e-12, 1.0);
                    let mut donor = [i as isize, j as isize, k as isize];
                    let s = if u > 0.0 {
                        donor[b] -= 1;
                        1.0 - w
                    } else {
                        0.0
                    };
                    // (an in-range donor without a plane: its own fraction)
                    let inside = donor[b] >= 0 && (donor[b] as usize) < n[b];
                    let id = if inside {
                        g.c(donor[0] as usize, donor[1] as usize, donor[2] as usize)
                    } else {
                        0
                    };
                    *x = if inside && planes[id][3].is_nan() {
                        c[id]
                    } else {
                        vof.slab_fraction(c, planes, donor, b, s, w)
                    };
                }
            });
            let m = &mut mid[b];
            m.clear();
            m.resize(g.cells(), 0.0);
            crate::solve::par::rows_mut(m, n[0]).for_each(|(row, o)| {
                let (j, k) = (row % n[1], row / n[1]);
                for (i, x) in o.iter_mut().enumerate() {
                    let lo = [i, j, k];
                    let mut hi = lo;
                    hi[b] += 1;
                    let u = 0.5 * (vb[Self::fi(&n, b, lo)] + vb[Self::fi(&n, b, hi)]);
                    let w = (u.abs() * dt / h).clamp(1e-12, 0.5);
                    let s = if u > 0.0 { 0.5 - w } else { 0.5 };
                    let id = g.c(i, j, k);
                    *x = if planes[id][3].is_nan() {
                        c[id]
                    } else {
                        let cell = [i as isize, j as isize, k as isize];
                        vof.slab_fraction(c, planes, cell, b, s, w)
                    };
                }
            });
        }
        let face = &*face;
        for b in 0..self.dims() {
            let mut e = n;
            e[b] += 1;
            pface[b].refill(e, two_d, Self::comp(face, b), e, |q| {
                self.rho_at(face, b, q)
            });
            let m = &mid[b];
            pmid[b].refill(n, two_d, m, n, |q| self.cell_at(m, q));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::koren;

    #[test]
    fn koren_is_bounded_and_third_order_where_smooth() {
        // monotone data: between upwind and downwind
        let v = koren(0.0, 1.0, 5.0);
        assert!((1.0..=5.0).contains(&v));
        // extremum: first-order upwind
        assert_eq!(koren(0.0, 1.0, 0.5), 1.0);
        // smooth linear data: exact midpoint (q_u + d/2)
        assert!((koren(1.0, 2.0, 3.0) - 2.5).abs() < 1e-15);
        // smooth quadratic q = x^2 at x = -1, 0, 1: kappa = 1/3 value (-1 + 0 + 2)/6... at x = 1/2
        let q = |x: f64| 1.0 + x + 0.1 * x * x;
        let v = koren(q(-1.0), q(0.0), q(1.0));
        assert!((v - (-q(-1.0) + 5.0 * q(0.0) + 2.0 * q(1.0)) / 6.0).abs() < 1e-14);
    }
}
