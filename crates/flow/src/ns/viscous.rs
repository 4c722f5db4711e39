//! The viscous term of the single-phase step: the MAC Laplacian (Shortley-Weller next
//! to embedded walls) and the backward-Euler implicit solve (1 - dt nu lap) u = w.

use super::{FlowError, Solver};
use crate::grid::bc::Bc;
use crate::grid::FaceFields;
use crate::solve::krylov::{self, Jacobi};

impl Solver {
    /// Discrete Laplacian of component a at face idx, ghosts from `bcs`.
    /// `homogeneous`: the operator of an implicit solve's correction (wall values 0).
    pub(super) fn laplacian_at(
        &self,
        bcs: &[Bc; 6],
        v: &FaceFields,
        a: usize,
        idx: [usize; 3],
        homogeneous: bool,
    ) -> f64 {
        if let Some(e) = &self.embedded {
            if let Some(l) = self.embedded_laplacian(e, bcs, v, a, idx, homogeneous) {
                return l;
            }
        }
        let h = self.grid.h;
        let ii = [idx[0] as isize, idx[1] as isize, idx[2] as isize];
        let at =
            |d: [isize; 3]| self.vel_at_bc(bcs, v, a, [ii[0] + d[0], ii[1] + d[1], ii[2] + d[2]]);
        let q0 = at([0, 0, 0]);
        let mut lap = 0.0;
        for b in 0..self.dims() {
            let mut e = [0isize; 3];
            e[b] = 1;
            lap += (at(e) - 2.0 * q0 + at([-e[0], -e[1], -e[2]])) / (h * h);
        }
        lap
    }

    /// Shortley-Weller Laplacian at a fluid face whose stencil crosses a body surface
    /// (None where it does not: the regular stencil applies). The wall value is the
    /// body's velocity, or 0 for the homogeneous operator of the implicit solve.
    pub(super) fn embedded_laplacian(
        &self,
        e: &crate::bodies::cut_cells::Embedded,
        bcs: &[Bc; 6],
        v: &FaceFields,
        a: usize,
        idx: [usize; 3],
        homogeneous: bool,
    ) -> Option<f64> {
        let n = self.n();
        let f = Self::fi(&n, a, idx);
        if e.is_inside(a, f) {
            return None;
        }
        let slot = e.crossing_index[a][f];
        if slot == u32::MAX {
            return None;
        }
        let cross = &e.crossings[slot as usize];
        let h = self.grid.h;
        let ii = [idx[0] as isize, idx[1] as isize, idx[2] as isize];
        let q0 = Self::comp(v, a)[f];
        let crossed = true;
        let mut lap = 0.0;
        for b in 0..self.dims() {
            let mut side = [(0.0, h); 2];
            for (si, s) in [1isize, -1].into_iter().enumerate() {
                let (theta, body) = cross[2 * b + si];
                if theta.is_finite() {
                    let wall = if homogeneous {
                        0.0
                    } else {
                        e.bodies[body].velocity[a]
                    };
                    side[si] = (wall, theta * h);
                } else {
                    let mut q = ii;
                    q[b] += s;
                    side[si] = (self.vel_at_bc(bcs, v, a, q), h);
                }
            }
            let ((up, dp), (um, dm)) = (side[0], side[1]);
            lap += 2.0 / (dp + dm) * ((up - q0) / dp - (q0 - um) / dm);
        }
        crossed.then_some(lap)
    }

    /// out = q - dt nu_f lap(q) on the unknown faces (0 elsewhere), with `bcs` for ghosts
    /// (`homogeneous`: zero wall values on embedded surfaces too).
    pub(super) fn helmholtz(
        &self,
        bcs: &[Bc; 6],
        q: &FaceFields,
        dt: f64,
        homogeneous: bool,
    ) -> FaceFields {
        let n = self.n();
        let mut out = FaceFields::filled(&self.grid, 0.0);
        self.for_each_face(&mut out, |a, idx, o| {
            if self.is_unknown(a, idx[a]) {
                let f = Self::fi(&n, a, idx);
                let nu = Self::comp(&self.face_mu, a)[f] / Self::comp(&self.face_rho, a)[f];
                *o = Self::comp(q, a)[f] - dt * nu * self.laplacian_at(bcs, q, a, idx, homogeneous);
            }
        });
        out
    }

    /// Backward-Euler viscous step: solves (1 - dt nu lap) u = w on the unknown faces,
    /// by Jacobi-preconditioned CG on the correction with homogeneous boundary
    /// conditions (the operator is symmetric positive definite).
    pub(crate) fn implicit_viscous(&self, w: &mut FaceFields, dt: f64) -> Result<(), FlowError> {
        let hom = self.homogeneous_bc();
        let rhs = w.clone();
        let dims = self.dims() as f64;
        let h2 = self.grid.h * self.grid.h;
        let flat = |f: &FaceFields| -> Vec<f64> { f.values().collect() };
        let unflat = |v: &[f64], like: &FaceFields| -> FaceFields {
            let mut f = FaceFields::default();
            f.assign_flat(v, like);
            f
        };
        // r = rhs - A(w) with the real (affine) boundary conditions.
        let aw = self.helmholtz(&self.bc, w, dt, false);
        let mask = {
            let mut m = FaceFields::filled(&self.grid, 0.0);
            let n = self.n();
            for a in 0..self.dims() {
                let mut nf = n;
                nf[a] += 1;
                let buf = match a {
                    0 => &mut m.x,
                    1 => &mut m.y,
                    _ => &mut m.z,
                };
                for k in 0..nf[2] {
                    for j in 0..nf[1] {
                        for i in 0..nf[0] {
                            let f = Self::fi(&n, a, [i, j, k]);
                            if self.is_unknown(a, [i, j, k][a]) && !self.is_inside(a, f) {
                                buf[f] = 1.0;
                            }
                        }
                    }
                }
            }
            flat(&m)
        };
        let mut r: Vec<f64> = flat(&rhs)
            .iter()
            .zip(flat(&aw))
            .zip(&mask)
            .map(|((b, a), m)| m * (b - a))
            .collect();
        let mut inv_d: Vec<f64> = flat(&self.face_mu)
            .iter()
            .zip(flat(&self.face_rho))
            .map(|(mu, rho)| 1.0 / (1.0 + dt * mu / rho * 2.0 * dims / h2))
            .collect();
        if let Some(e) = &self.embedded {
            // the Shortley-Weller rows' own diagonal (see `Embedded::wall_diagonal`)
            let mut offset = 0;
            for a in 0..self.dims() {
                let (mu, rho) = (Self::comp(&self.face_mu, a), Self::comp(&self.face_rho, a));
                for f in 0..mu.len() {
                    if let Some(diag) = e.wall_diagonal(a, f, 1.0) {
                        inv_d[offset + f] = 1.0 / (1.0 + dt * mu[f] / rho[f] * diag);
                    }
                }
                offset += mu.len();
            }
        }
        // Relative to the right-hand side, or to the initial residual where the
        // right-hand side vanishes (a flow started by a moving wall alone).
        let r0 = r.iter().map(|a| a * a).sum::<f64>().sqrt();
        let bnorm = flat(&rhs)
            .iter()
            .zip(&mask)
            .map(|(b, m)| m * b * b)
            .sum::<f64>()
            .sqrt()
            .max(r0)
            .max(1e-300);
        let op = |v: &[f64], out: &mut [f64]| {
            out.copy_from_slice(&flat(&self.helmholtz(&hom, &unflat(v, w), dt, true)));
        };
        let mut x = vec![0.0; r.len()];
        let mut ws = self.krylov.get();
        if self.embedded.is_some() {
            // Shortley-Weller walls make the operator non-symmetric: BiCGSTAB.
            let params = krylov::Params {
                tol: 1e-11,
                max_iter: 2000,
            };
            krylov::bicgstab(&op, &Jacobi(&inv_d), &mut r, &mut x, bnorm, params, &mut ws)
                .map_err(FlowError::Viscous)?;
        } else {
            let params = krylov::Params {
                tol: 1e-11,
                max_iter: 1000,
            };
            krylov::cg(&op, &Jacobi(&inv_d), &mut r, &mut x, bnorm, params, &mut ws)
                .map_err(FlowError::Viscous)?;
        }
        let mut u = flat(w);
        for i in 0..u.len() {
            u[i] += x[i];
        }
        *w = unflat(&u, w);
        Ok(())
    }
}
