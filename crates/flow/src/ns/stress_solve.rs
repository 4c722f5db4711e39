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
//! The Krylov solver applies the operator a dozen or more times per solve, so it is
//! assembled once per step (both stages of the step share mu) from the stencil of
//! [`Solver::stress_stencil`] (the same description the explicit step and the residual
//! apply matrix-free): a fixed number of (column, coefficient) pairs per face, the
//! boundary ghosts' rules folded into the coefficients (`stress_matrix`). Each stage's solve starts from
//! that stage's last correction (a warm start, saved with the run's state). The
//! vectors, paddings and the matrix live in a [`StressScratch`] kept by the solver, so
//! that a step allocates nothing here once the first one has sized them.

use super::padded::Padded;
use super::stress_matrix::StressMatrix;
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
    res: FaceFields,
    /// Per component, per face: the viscosities of the stress operator
    /// ([`Solver::face_viscosities`]), fixed over a solve.
    mus: [Vec<[f64; 6]>; 3],
    /// Per component: where each ghost of its padding comes from ([`Padded::plan`]).
    plans: [Vec<(u32, u8)>; 3],
    /// The residual's padded components.
    pv: [Padded; 3],
    /// The homogeneous stress divergence div tau, assembled.
    matrix: StressMatrix,
    /// rho_f per flat face (x faces, then y, then z).
    rho_flat: Vec<f64>,
    /// The operator applied to the starting guess.
    ax: Vec<f64>,
    /// The last solved correction of each stage (first, second) and its step: the next
    /// solve of that stage starts from it (see [`StressScratch::warm`]).
    pub(crate) warm: [(f64, Vec<f64>); 2],
}

impl StressScratch {
    /// Makes the next solve assemble every row of its operator (new bodies).
    pub(crate) fn invalidate_matrix(&mut self) {
        self.matrix.invalidate();
    }
}

impl Solver {
    /// A(u) = rho_f u - dt div(tau(u)) on the unknown faces (0 elsewhere) into `out`,
    /// ghosts from `bcs`; without `with_rho` only -dt div(tau) with the real wall
    /// values (the residual's part).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn apply_stress(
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
    /// `same_viscosity`: mu, the bodies and the boundary conditions are those of the
    /// previous call (the second stage of a step), so its assembled operator is
    /// reused. Returns the Krylov iterations.
    pub(super) fn implicit_stress(
        &mut self,
        w: &mut FaceFields,
        rho: &FaceFields,
        mu: &Padded,
        dt: f64,
        same_viscosity: bool,
    ) -> Result<usize, FlowError> {
        let mut sc = std::mem::take(&mut self.stress_scratch);
        let out = self.implicit_stress_with(&mut sc, w, rho, mu, dt, same_viscosity);
        self.stress_scratch = sc;
        if let Ok(it) = out {
            self.solve_counts.viscous_solves += 1;
            self.solve_counts.viscous_iterations += it;
        }
        out
    }

    fn implicit_stress_with(
        &self,
        sc: &mut StressScratch,
        w: &mut FaceFields,
        rho: &FaceFields,
        mu: &Padded,
        dt: f64,
        same_viscosity: bool,
    ) -> Result<usize, FlowError> {
        let n = self.n();
        let dims = self.dims();
        let hom = self.homogeneous_bc();
        let StressScratch {
            r,
            x,
            inv_d,
            res,
            mus,
            plans,
            pv,
            matrix,
            rho_flat,
            ax,
            warm,
        } = sc;
        // the operator's viscosities, the paddings' ghost sources and the assembled
        // operator, once per step (both stages share mu)
        if !same_viscosity || matrix.active.len() != w.x.len() + w.y.len() + w.z.len() {
            for (a, m) in mus.iter_mut().enumerate() {
                m.clear();
                if a < dims {
                    let mut nf = n;
                    nf[a] += 1;
                    m.resize(nf[0] * nf[1] * nf[2], [0.0; 6]);
                    crate::solve::par::rows_mut(m, nf[0]).for_each(|(row, out)| {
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
            self.assemble_stress(mus, &hom, [w.x.len(), w.y.len(), w.z.len()], matrix);
        }
        let mus = &*mus;
        let plans = &*plans;
        // (the passes below in parallel blocks; only the norm's sums stay serial,
        // their order fixing the tolerance's bits)
        let flat = |out: &mut Vec<f64>, f: &FaceFields| {
            out.resize(f.x.len() + f.y.len() + f.z.len(), 0.0);
            f.copy_to_flat(out);
        };
        // r = rho w - A(w) = dt S(w) with the real boundary conditions; where they are
        // the homogeneous ones (sides and bodies at rest) the assembled rows give its
        // bits without the stencils (x is only scratch until the solve)
        let at_rest = self.bc == hom
            && self
                .embedded
                .as_ref()
                .is_none_or(|e| e.bodies.iter().all(|b| b.velocity == [0.0; 3]));
        if at_rest {
            flat(x, w);
            r.resize(x.len(), 0.0);
            matrix.stress_part(dt, x, r);
        } else {
            self.apply_stress(w, &self.bc, false, rho, mus, plans, dt, pv, res);
            flat(r, res);
        }
        r.par_iter_mut().for_each(|v| *v = -*v);
        flat(rho_flat, rho);
        // Jacobi on the operator's own diagonal, rho_f - dt (div tau)_ff
        inv_d.clear();
        inv_d.resize(rho_flat.len(), 0.0);
        inv_d
            .par_iter_mut()
            .zip(rho_flat.par_iter())
            .zip(matrix.diagonal.par_iter().zip(matrix.active.par_iter()))
            .for_each(|((o, r), (d, &on))| *o = if on { 1.0 / (r - dt * d) } else { 1.0 });
        let bnorm = w
            .values()
            .zip(rho.values())
            .map(|(u, r)| (u * r).powi(2))
            .sum::<f64>()
            .sqrt()
            .max(r.iter().map(|a| a * a).sum::<f64>().sqrt())
            .max(1e-300);
        let active = &matrix.active;
        let rho_flat = &*rho_flat;
        let matrix = &*matrix;
        // A(q) = rho_f q - dt div tau(q) on the unknown faces, 0 elsewhere
        let op = |q: &[f64], out: &mut [f64]| matrix.product(rho_flat, dt, q, out);
        // 1e-9 of the right-hand side's scale (1e-11 before session 23): the
        // implicit-viscosity figures keep their printed digits and the solve saves
        // iterations (performance.md, sessions 20 and 23)
        let params = krylov::Params {
            tol: 1e-9,
            max_iter: 2000,
        };
        // Warm start: the correction is dt times the viscous acceleration, which
        // changes little from one step to the next, so the last correction of the same
        // stage, scaled by the step ratio, is a good first guess; the solve then finds
        // only its error (A x = r - A x0), to the same absolute tolerance.
        let (dt0, x0) = &mut warm[usize::from(same_viscosity)];
        let warm_start = x0.len() == r.len() && *dt0 > 0.0;
        if warm_start {
            let scale = dt / *dt0;
            x0.par_iter_mut()
                .zip(active.par_iter())
                .for_each(|(v, &on)| *v = if on { *v * scale } else { 0.0 });
            ax.clear();
            ax.resize(r.len(), 0.0);
            op(x0, ax);
            r.par_iter_mut()
                .zip(ax.par_iter())
                .for_each(|(r, a)| *r -= a);
        }
        x.clear();
        x.resize(r.len(), 0.0);
        let mut ws = self.krylov.get();
        let it = if self.embedded.is_some() {
            // Shortley-Weller rows make the operator non-symmetric: BiCGSTAB.
            krylov::bicgstab(&op, &Jacobi(inv_d), r, x, bnorm, params, &mut ws)
        } else {
            krylov::cg(&op, &Jacobi(inv_d), r, x, bnorm, params, &mut ws)
        }
        .map_err(FlowError::Viscous)?;
        if warm_start {
            x.par_iter_mut()
                .zip(x0.par_iter())
                .for_each(|(x, g)| *x += g);
        }
        x0.clear();
        x0.extend_from_slice(x);
        *dt0 = dt;
        let (xx, rest) = x.split_at(w.x.len());
        let (xy, xz) = rest.split_at(w.y.len());
        for (c, xc) in [(&mut w.x, xx), (&mut w.y, xy), (&mut w.z, xz)] {
            c.par_iter_mut()
                .zip(xc.par_iter())
                .for_each(|(v, d)| *v += d);
        }
        Ok(it)
    }
}
