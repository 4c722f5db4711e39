//! The implicit viscous step of the two-phase solver: backward Euler on the
//! variable-viscosity stress,
//!
//!   rho_f u - dt div(mu (grad u + grad u^T)) = rho_f w,
//!
//! solved on the unknown faces for the correction u - w (homogeneous boundary
//! conditions) by Jacobi-preconditioned CG, or BiCGSTAB when Shortley-Weller wall rows
//! make the operator non-symmetric. Without them the operator is symmetric positive
//! definite (rho_f > 0, the stress term is -D^T mu D).
//!
//! The operator is applied matrix-free, several dozen times per step; its vectors and
//! paddings live in a [`StressScratch`] kept by the solver, so that a step allocates
//! nothing here once the first one has sized them.

use super::padded::Padded;
use super::{FlowError, Solver};
use crate::grid::bc::Bc;
use crate::grid::FaceFields;
use crate::solve::krylov::{self, Jacobi};
use rayon::prelude::*;

/// The implicit viscous solve's vectors, kept between steps (contents unspecified).
#[derive(Debug, Default)]
pub(crate) struct StressScratch {
    r: Vec<f64>,
    x: Vec<f64>,
    inv_d: Vec<f64>,
    diag: FaceFields,
    res: FaceFields,
    /// Per component, per face: the viscosities of the stress operator
    /// ([`Solver::face_viscosities`]), fixed over a solve.
    mus: [Vec<[f64; 6]>; 3],
    /// Per component: where each ghost of its padding comes from ([`Padded::plan`]).
    plans: [Vec<(u32, u8)>; 3],
    /// The operator's own buffers: it runs through `Fn` (the Krylov trait), hence
    /// the lock (uncontended: one application at a time).
    op: std::sync::Mutex<OpBuffers>,
}

/// One operator application's input (unflattened), output and padded components.
#[derive(Debug, Default)]
struct OpBuffers {
    u: FaceFields,
    out: FaceFields,
    pv: [Padded; 3],
}

impl Solver {
    /// A(u) = rho_f u - dt div(tau(u)) on the unknown faces (0 elsewhere) into `out`,
    /// ghosts from `bcs`; without `with_rho` only -dt div(tau) with the real wall
    /// values (the residual's part).
    #[allow(clippy::too_many_arguments)]
    fn apply_stress(
        &self,
        u: &FaceFields,
        bcs: &[Bc; 6],
        with_rho: bool,
        rho: &FaceFields,
        mus: &[Vec<[f64; 6]>; 3],
        plans: &[Vec<(u32, u8)>; 3],
        dt: f64,
        pv: &mut [Padded; 3],
        out: &mut FaceFields,
    ) {
        let n = self.n();
        let dims = self.dims();
        // the components' paddings are independent: in parallel
        pv.par_iter_mut().enumerate().take(dims).for_each(|(a, p)| {
            let (extent, direct) = self.padding_layout(bcs, a);
            p.refill_planned(
                extent,
                self.grid.is_2d(),
                Self::comp(u, a),
                direct,
                &plans[a],
                |side, v| bcs[side].tangential_ghost(a, v),
            );
        });
        let pv = &pv[..dims];
        // (every face of the grid's components is written below, so the shape is all
        // `out` needs, and the z faces of a 2-D grid are zeroed)
        out.shape_like(u);
        if dims < 3 {
            out.z.fill(0.0);
        }
        self.for_each_face(out, |a, idx, o| {
            let f = Self::fi(&n, a, idx);
            if !self.is_unknown(a, idx[a]) || self.is_inside(a, f) {
                *o = 0.0;
                return;
            }
            let ii = [idx[0] as isize, idx[1] as isize, idx[2] as isize];
            let r = if with_rho {
                Self::comp(rho, a)[f] * Self::comp(u, a)[f]
            } else {
                0.0
            };
            *o = r - dt * self.stress_divergence_with(pv, &mus[a][f], a, ii, with_rho);
        });
    }

    /// Backward-Euler viscous step (see the module documentation): w becomes u.
    /// Returns the Krylov iterations.
    pub(super) fn implicit_stress(
        &mut self,
        w: &mut FaceFields,
        rho: &FaceFields,
        mu: &Padded,
        dt: f64,
    ) -> Result<usize, FlowError> {
        let mut sc = std::mem::take(&mut self.stress_scratch);
        let out = self.implicit_stress_with(&mut sc, w, rho, mu, dt);
        self.stress_scratch = sc;
        out
    }

    fn implicit_stress_with(
        &self,
        sc: &mut StressScratch,
        w: &mut FaceFields,
        rho: &FaceFields,
        mu: &Padded,
        dt: f64,
    ) -> Result<usize, FlowError> {
        let n = self.n();
        let dims = self.dims();
        let h2 = self.grid.h * self.grid.h;
        let hom = self.homogeneous_bc();
        let StressScratch {
            r,
            x,
            inv_d,
            diag,
            res,
            mus,
            plans,
            op: bufs,
        } = sc;
        // the operator's viscosities, once for the whole solve
        for (a, m) in mus.iter_mut().enumerate() {
            m.clear();
            if a < dims {
                let mut nf = n;
                nf[a] += 1;
                m.resize(nf[0] * nf[1] * nf[2], [0.0; 6]);
                m.par_chunks_mut(nf[0])
                    .with_min_len(crate::solve::par::min_rows(nf[0]))
                    .enumerate()
                    .for_each(|(row, out)| {
                        let (j, k) = (row % nf[1], row / nf[1]);
                        for (i, o) in out.iter_mut().enumerate() {
                            *o = self.face_viscosities(mu, a, [i as isize, j as isize, k as isize]);
                        }
                    });
            }
        }
        let mus = &*mus;
        // the paddings' ghost sources (the same for the real and the homogeneous
        // conditions: they differ in values, not in which sides are periodic)
        for (a, plan) in plans.iter_mut().enumerate().take(dims) {
            let (extent, direct) = self.padding_layout(&self.bc, a);
            Padded::plan(
                extent,
                self.grid.is_2d(),
                direct,
                |q| self.vel_source(&self.bc, a, q),
                plan,
            );
        }
        let plans = &*plans;
        // r = rho w - A(w) = dt S(w) with the real boundary conditions
        {
            let b = bufs.get_mut().unwrap_or_else(|e| e.into_inner());
            self.apply_stress(w, &self.bc, false, rho, mus, plans, dt, &mut b.pv, res);
        }
        r.clear();
        r.extend(res.values().map(|v| -v));
        // Jacobi: rho + dt mu_max-ish diagonal (2 mu per normal neighbour + mu per tangential)
        let mu_face = |a: usize, idx: [usize; 3]| -> f64 {
            let ii = [idx[0] as isize, idx[1] as isize, idx[2] as isize];
            let mut lo = ii;
            lo[a] -= 1;
            0.5 * (mu.at(ii) + mu.at(lo))
        };
        diag.fill_like(w, 1.0);
        self.for_each_face(diag, |a, idx, o| {
            let f = Self::fi(&n, a, idx);
            *o = Self::comp(rho, a)[f]
                + dt * mu_face(a, idx) * (4.0 + 2.0 * (dims as f64 - 1.0)) / h2;
        });
        if let Some(e) = &self.embedded {
            // the Shortley-Weller rows' own diagonal, the normal direction twice
            self.for_each_face(diag, |a, idx, o| {
                let f = Self::fi(&n, a, idx);
                if let Some(sum) = e.wall_diagonal(a, f, 2.0) {
                    *o = Self::comp(rho, a)[f] + dt * mu_face(a, idx) * sum;
                }
            });
        }
        inv_d.clear();
        inv_d.extend(diag.values().map(|d| 1.0 / d));
        let bnorm = w
            .values()
            .zip(rho.values())
            .zip(diag.values())
            .map(|((u, r), d)| if d > 0.0 { (u * r).powi(2) } else { 0.0 })
            .sum::<f64>()
            .sqrt()
            .max(r.iter().map(|a| a * a).sum::<f64>().sqrt())
            .max(1e-300);
        let bufs = &*bufs; // shared: the operator is `Fn`
        let op = |q: &[f64], out: &mut [f64]| {
            let mut guard = bufs.lock().unwrap_or_else(|e| e.into_inner());
            let OpBuffers { u, out: o, pv } = &mut *guard;
            u.assign_flat(q, w);
            self.apply_stress(u, &hom, true, rho, mus, plans, dt, pv, o);
            o.copy_to_flat(out);
        };
        let params = krylov::Params {
            tol: 1e-11,
            max_iter: 2000,
        };
        x.clear();
        x.resize(r.len(), 0.0);
        let mut ws = self.krylov.get();
        let it = if self.embedded.is_some() {
            // Shortley-Weller rows make the operator non-symmetric: BiCGSTAB.
            krylov::bicgstab(&op, &Jacobi(inv_d), r, x, bnorm, params, &mut ws)?
        } else {
            krylov::cg(&op, &Jacobi(inv_d), r, x, bnorm, params, &mut ws)?
        };
        let mut k = 0;
        for c in [&mut w.x, &mut w.y, &mut w.z] {
            for v in c.iter_mut() {
                *v += x[k];
                k += 1;
            }
        }
        Ok(it)
    }
}
