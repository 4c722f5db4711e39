//! The single-phase step's operators: the momentum right-hand side (advection,
//! viscosity, body force), the divergence, the projection, and the stable time step.

use super::{Advection, FlowError, Solver};
use crate::grid::bc::Bc;
use crate::grid::FaceFields;
use rayon::prelude::*;

impl Solver {
    /// Right-hand side L(v) = -div(v v) + nu lap v + f for every face.
    pub(super) fn rhs(&self, v: &FaceFields) -> FaceFields {
        self.rhs_with(v, !self.control.implicit_viscosity)
    }

    /// Right-hand side, with or without the viscous term.
    pub(super) fn rhs_with(&self, v: &FaceFields, viscous: bool) -> FaceFields {
        let n = self.n();
        let h = self.grid.h;
        let dims = self.dims();
        let upwind = self.advection == Advection::Upwind;
        let stokes = self.advection == Advection::None;
        let mut out = FaceFields::filled(&self.grid, 0.0);
        self.for_each_face(&mut out, |a, idx, o| {
            if !self.is_unknown(a, idx[a]) {
                return;
            }
            if self.is_inside(a, Self::fi(&n, a, idx)) {
                return; // prescribed
            }
            let ii = [idx[0] as isize, idx[1] as isize, idx[2] as isize];
            let at = |d: [isize; 3]| self.vel_at(v, a, [ii[0] + d[0], ii[1] + d[1], ii[2] + d[2]]);
            let q0 = at([0, 0, 0]);
            let mut adv = 0.0;
            for b in 0..if stokes { 0 } else { dims } {
                let mut e = [0isize; 3];
                e[b] = 1;
                let qp = at(e);
                let qm = at([-e[0], -e[1], -e[2]]);
                let vb = |db: isize, da: isize| {
                    let mut q = ii;
                    q[b] += db;
                    q[a] += da;
                    self.vel_at(v, b, q)
                };
                if upwind {
                    // advecting velocity component b at this a-face
                    let vh = if b == a {
                        q0
                    } else {
                        0.25 * (vb(0, -1) + vb(0, 0) + vb(1, -1) + vb(1, 0))
                    };
                    let d = if vh > 0.0 {
                        (q0 - qm) / h
                    } else {
                        (qp - q0) / h
                    };
                    adv += vh * d;
                } else if b == a {
                    let hi = 0.5 * (q0 + qp);
                    let lo = 0.5 * (qm + q0);
                    adv += (hi * hi - lo * lo) / h;
                } else {
                    // transport velocity (component b) at the edges +-1/2 e_b
                    let vhi = 0.5 * (vb(1, -1) + vb(1, 0));
                    let vlo = 0.5 * (vb(0, -1) + vb(0, 0));
                    adv += (vhi * 0.5 * (q0 + qp) - vlo * 0.5 * (qm + q0)) / h;
                }
            }
            let f = Self::fi(&n, a, idx);
            let visc = if viscous {
                Self::comp(&self.face_mu, a)[f] / Self::comp(&self.face_rho, a)[f]
                    * self.laplacian_at(&self.bc, v, a, idx, false)
            } else {
                0.0
            };
            *o = -adv + visc + self.body[a];
        });
        out
    }

    /// Divergence of a face field times the open fractions, per cell, with the flux
    /// of moving embedded surfaces.
    pub fn divergence(&self, v: &FaceFields) -> Vec<f64> {
        let mut d = Vec::new();
        self.divergence_into(v, &mut d);
        d
    }

    /// [`Solver::divergence`] into `d`'s storage.
    pub(crate) fn divergence_into(&self, v: &FaceFields, d: &mut Vec<f64>) {
        let n = self.n();
        let g = self.grid;
        let h = g.h;
        let dims = self.dims();
        d.clear();
        d.resize(g.cells(), 0.0);
        crate::solve::par::rows_mut(d, n[0]).for_each(|(row, chunk)| {
            let (j, k) = (row % n[1], row / n[1]);
            for (i, o) in chunk.iter_mut().enumerate() {
                let mut s = 0.0;
                for a in 0..dims {
                    let lo = [i, j, k];
                    let mut hi = lo;
                    hi[a] += 1;
                    let (fl, fh) = (Self::fi(&n, a, lo), Self::fi(&n, a, hi));
                    let (c, op) = (Self::comp(v, a), Self::comp(&self.open, a));
                    s += op[fh] * c[fh] - op[fl] * c[fl];
                }
                *o = s / h;
            }
        });
        if let Some(e) = &self.embedded {
            // A moving body's surface inside a cut cell sweeps fluid: its flux U . S
            // (S the wetted area vector, out of the fluid) closes the cell's balance,
            // so that the constraint is on the velocity relative to the body.
            let hd = if g.is_2d() { h * h } else { h * h * h };
            for p in &e.pieces {
                let u = e.bodies[p.body].velocity;
                d[p.cell] += (u[0] * p.area[0] + u[1] * p.area[1] + u[2] * p.area[2]) / hd;
            }
        }
    }

    /// Projects v onto divergence-free fields; returns the pressure.
    /// Incremental projection: solves A phi = -div(v)/dt, sets v -= dt beta grad(phi)
    /// and p += phi. The predictor already carries -dt beta grad(p^n), so phi is a
    /// correction that vanishes at steady state (the steady solution is then
    /// independent of dt, with explicit or implicit viscosity).
    pub(crate) fn project(&mut self, v: &mut FaceFields, dt: f64) -> Result<(), FlowError> {
        // (the vectors are kept between steps; a step allocates nothing here)
        let [mut div, mut b, mut phi] = std::mem::take(&mut self.project_scratch);
        self.divergence_into(v, &mut div);
        b.clear();
        b.extend(div.iter().map(|d| -d / dt));
        phi.clear();
        phi.resize(self.p.len(), 0.0);
        let solved = self.mg.solve_into(
            &mut phi,
            &b,
            self.control.poisson_tol,
            200,
            &mut self.last_solve,
        );
        if let Err(e) = solved {
            self.project_scratch = [div, b, phi];
            return Err(e.into());
        }
        self.solve_counts.pressure_solves += 1;
        self.solve_counts.pressure_iterations += self.last_solve.iterations;
        if self.mg.is_galerkin() {
            self.mg_lag.0 += 1;
            self.mg_lag.1.get_or_insert(self.last_solve.iterations);
        }
        self.subtract_gradient(v, &phi, dt);
        for (p, f) in self.p.iter_mut().zip(&phi) {
            *p += f;
        }
        self.project_scratch = [div, b, phi];
        Ok(())
    }

    /// v -= dt grad(phi) / rho on every open face (zero normal gradient at walls and
    /// inflow, phi = 0 on outflow faces, wrapping on periodic sides).
    pub(crate) fn subtract_gradient(&self, v: &mut FaceFields, phi: &[f64], dt: f64) {
        let n = self.n();
        let h = self.grid.h;
        self.for_each_face(v, |a, idx, o| {
            let f = Self::fi(&n, a, idx);
            // The velocity takes grad(phi) / rho on every open face; the open fraction
            // belongs to the fluxes (the divergence and the Poisson coefficients
            // open / rho), not to the velocity: with it here a partly open face would
            // not balance rho g against grad p, and a still tank would move.
            if Self::comp(&self.open, a)[f] == 0.0 || self.is_inside(a, f) {
                return;
            }
            let beta = 1.0 / Self::comp(&self.face_rho, a)[f];
            let cell = |ia: usize| {
                let mut c = idx;
                c[a] = ia;
                c[0] + n[0] * (c[1] + n[1] * c[2])
            };
            let ia = idx[a];
            let grad = if ia > 0 && ia < n[a] {
                (phi[cell(ia)] - phi[cell(ia - 1)]) / h
            } else {
                let (bc, inner) = if ia == 0 {
                    (self.bc[2 * a], cell(0))
                } else {
                    (self.bc[2 * a + 1], cell(n[a] - 1))
                };
                match bc {
                    Bc::Periodic => (phi[cell(0)] - phi[cell(n[a] - 1)]) / h,
                    Bc::Outflow => {
                        let s = if ia == 0 { -1.0 } else { 1.0 };
                        // p = 0 on the face: gradient over half a cell
                        s * (0.0 - phi[inner]) / (0.5 * h)
                    }
                    _ => 0.0,
                }
            };
            *o -= dt * beta * grad;
        });
    }

    /// The next step when `rest` \[s\] of an interval is left: `rest` split into
    /// equal steps no longer than [`Solver::stable_dt`], rather than stable steps and a
    /// short remainder. The projection is incremental (the predictor carries the last
    /// step's pressure), and a step far shorter than the one before makes a pressure
    /// that holds the stiff implicit viscous relaxation of faces just off a wall (a rate
    /// far above 1 / dt), which the next, long step then applies over its whole length:
    /// stable steps of 1.979 ms alternating with 0.021 ms remainders made the pressure
    /// by a capsule's caps grow threefold per pair (docs/STATUS.md, session 24). Zero
    /// when nothing is left; `rest` itself when the flow sets no limit.
    pub fn step_within(&self, rest: f64) -> f64 {
        if rest.is_nan() || rest <= 0.0 {
            return 0.0;
        }
        rest / (rest / self.stable_dt()).ceil().max(1.0)
    }

    /// Stable time step for the current velocity.
    pub fn stable_dt(&self) -> f64 {
        let umax = self.max_face_speed().max(1e-300);
        let h = self.grid.h;
        let safety = self.control.viscous_safety;
        let dvisc = if self.control.implicit_viscosity {
            f64::INFINITY
        } else if self.two_phase.is_some() {
            // the stress form's own diagonal (see `stress_rate`)
            let rate = self.stress_rate();
            if rate > 0.0 {
                safety / rate
            } else {
                f64::INFINITY
            }
        } else {
            // the Laplacian's: 2 d nu / h^2 with the largest face nu
            let nu = self
                .face_mu
                .x
                .iter()
                .zip(&self.face_rho.x)
                .chain(self.face_mu.y.iter().zip(&self.face_rho.y))
                .chain(self.face_mu.z.iter().zip(&self.face_rho.z))
                .fold(0.0f64, |m, (mu, rho)| m.max(mu / rho));
            if nu > 0.0 {
                safety * h * h / (2.0 * self.dims() as f64 * nu)
            } else {
                f64::INFINITY
            }
        };
        let dcap = self.two_phase.as_ref().map_or(f64::INFINITY, |tp| {
            crate::interface::tension::capillary_dt(tp.liquid.rho, tp.gas.rho, tp.sigma, h)
        });
        (self.control.cfl * h / umax)
            .min(dvisc)
            .min(dcap)
            .min(self.control.dt_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;
    use crate::ns::Fluid;

    #[test]
    fn a_failed_solve_says_which_one() {
        // a user reading "did not converge" must learn whether the pressure or the
        // implicit viscous solve failed, and with what residual
        let nc = crate::solve::krylov::NotConverged {
            residual: 2.5,
            iterations: 3,
            tolerance: 1e-8,
        };
        let p = FlowError::Poisson(nc.clone()).to_string();
        let v = FlowError::Viscous(nc).to_string();
        assert!(
            p.starts_with("pressure solve: ") && p.contains("2.500e0"),
            "{p}"
        );
        assert!(
            v.starts_with("implicit viscous solve: ") && v.contains("3 iterations"),
            "{v}"
        );
    }

    #[test]
    fn an_interval_is_split_into_equal_steps_no_longer_than_the_stable_one() {
        // at rest with surface tension the stable step is the capillary limit
        let g = Grid::new_2d(8, 8, 1.5e-3);
        let wall = Bc::Wall { velocity: [0.0; 3] };
        let (liquid, gas) = (
            Fluid {
                rho: 1060.0,
                mu: 0.3,
            },
            Fluid {
                rho: 1.25,
                mu: 1.8e-5,
            },
        );
        let mut s = Solver::new(g, [wall; 6], liquid);
        s.set_two_phase(vec![1.0; g.cells()], liquid, gas);
        s.set_surface_tension(0.07275);
        s.control.implicit_viscosity = true;
        let stable = s.stable_dt();
        assert!((stable - 1.979e-3).abs() < 1e-6, "{stable}");
        // 2 ms: two steps of 1 ms, not 1.979 ms and a 21 us remainder
        assert_eq!(s.step_within(2e-3), 1e-3);
        // an interval within the limit is one step; nothing left, no step
        assert_eq!(s.step_within(1.5e-3), 1.5e-3);
        assert_eq!(s.step_within(0.0), 0.0);
        assert_eq!(s.step_within(f64::NAN), 0.0);
        assert!((s.step_within(3.0 * stable) - stable).abs() < 1e-18);
    }

    #[test]
    fn explicit_viscous_limit_sees_the_z_faces() {
        // Liquid everywhere but two gas cells stacked along z: the stiffest face of the
        // stress operator is the z face between them (gas density, liquid in its edge
        // viscosities).
        let n = 6;
        let g = Grid::new_3d(n, n, n, 1.0 / n as f64);
        let wall = Bc::Wall { velocity: [0.0; 3] };
        let liquid = Fluid {
            rho: 1000.0,
            mu: 10.0,
        };
        let gas = Fluid { rho: 1.0, mu: 0.1 };
        let mut s = Solver::new(g, [wall; 6], liquid);
        let mut c = vec![1.0; g.cells()];
        c[g.c(2, 2, 2)] = 0.0;
        c[g.c(2, 2, 3)] = 0.0;
        s.set_two_phase(c, liquid, gas);
        // The z face between the two gas cells: normal part 2 (mu_g + mu_g); along x
        // and y, edges (harmonic means of two gas and two liquid cells) on both sides; over the
        // gas face density. The x and y faces around the pocket have a liquid-gas
        // mean density and give a 30 x smaller rate.
        let edge = 4.0 / (2.0 / gas.mu + 2.0 / liquid.mu);
        let rate = (2.0 * (gas.mu + gas.mu) + 4.0 * edge) / (gas.rho * g.h * g.h);
        let expect = s.control.viscous_safety / rate;
        let dt = s.stable_dt();
        assert!(
            (dt - expect).abs() < 1e-12 * expect,
            "stable_dt {dt:e}, explicit stress limit on the gas z face {expect:e}"
        );
    }
}
