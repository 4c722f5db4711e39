//! Two-phase time step: mass and momentum transported consistently on the MAC grid,
//! variable-viscosity stress, balanced-force surface tension.
//!
//! **Consistent transport** (after Nangia, Griffith, Patankar & Bhalla, J. Comput.
//! Phys. 390, 2019). Each face (component a) carries a density rho_f, set from the
//! volume fraction at the start of the step (rho = c rho_l + (1 - c) rho_g, averaged
//! to the face), and a momentum m = rho_f u. Over the face's control volume both obey
//!
//!   d rho_f / dt = -div(F),   d m / dt = -div(F u~) + div(tau) + rho_f g + f_sigma - grad p,
//!
//! with the *same* mass flux F through each control-volume face: the liquid the
//! geometric (PLIC) advection moves through it, bounded by the donor volume's density,
//! and u~ the Koren-limited upwind-biased velocity (third order where smooth, TVD at
//! jumps; `ns/momentum_flux.rs`). Density and momentum are advanced by the same Heun
//! (SSP-RK2) combination,
//!
//!   rho_1 = rho_0 + dt R(rho_0, u_0),         u_1 = P[(m_0 + dt M(u_0)) / rho_1],
//!   rho*  = rho_0 + dt/2 (R_0 + R_1),          u*  = (m_0 + dt/2 (M_0 + M_1)) / rho*,
//!
//! and u^{n+1} = P\[u*\] with the projection P using the face densities rho_1 and rho*
//! (incremental: the predictor carries -dt grad p^n / rho). With
//! [`crate::TimeScheme::Euler`] the step ends after the first stage, u^{n+1} = u_1
//! (one right-hand side, one projection, one multigrid rebuild). A face's velocity is then
//! its momentum over the density that was transported with it, so a dense parcel does
//! not pick up the gas's momentum at a density jump of 1000: this is what keeps a
//! dam break stable and sharp without upwind damping.
//!
//! **Viscous stress** tau = mu (grad u + grad u^T) (`ns/stress.rs`), explicit here or
//! implicit (`stress_solve`), mu from the fraction at cell centres (normal stresses) and
//! the harmonic mean of the four cells around each edge (shear stresses); the explicit
//! step is bounded by the operator's own diagonal (`Solver::stress_rate`).
//!
//! **Surface tension**: [`crate::interface::tension`], curvature from the fraction at the start
//! of the step, force sigma kappa_f (c_R - c_L) / h in the same discrete form as the
//! pressure gradient (balanced force).
//!
//! **Body force**: rho_f G, its potential read at the interface (`interface/gravity.rs`;
//! in cut cells from the open part's liquid fraction).
//!
//! The control-volume fluxes of the momentum do not yet carry open fractions:
//! embedded solids (cut cells) come with their own issue.

use crate::grid::FaceFields;
use crate::interface::gravity;
use crate::interface::tension::{self, Curvature, CurvatureScratch};
use crate::ns::momentum_flux::{CvFluxes, MassShares};
use crate::ns::padded::Padded;
use crate::ns::{FlowError, Solver};
use rayon::prelude::*;

/// Per-step material fields shared by the two stages.
#[derive(Debug, Default)]
struct Materials {
    /// Viscosity at cell centres.
    mu: Vec<f64>,
    /// Viscosity at cell centres, padded.
    pmu: Padded,
    /// Curvature (valid when `tension`).
    kappa: Curvature,
    /// Whether surface tension acts (sigma > 0): `kappa` is then this step's.
    tension: bool,
    /// Fraction at the start of the step.
    c: Vec<f64>,
    /// The PLIC planes of the fraction at the start of the step
    /// ([`crate::interface::vof::Vof::planes_into`]; next to solids the fraction's
    /// solid part continues the interface at its contact angle): where the mass fluxes
    /// and the body force's potential find the interface.
    planes: Vec<[f64; 4]>,
    /// Each cell's interface point ([`gravity::interface_points`]).
    points: Vec<[f64; 3]>,
}

/// The two-phase step's fields, kept by the solver between steps so that a step
/// allocates nothing once the first has sized them (contents unspecified between
/// steps).
#[derive(Debug, Default)]
pub(crate) struct TwoPhaseScratch {
    mat: Materials,
    curvature: CurvatureScratch,
    /// Padded velocity and density components of the right-hand side.
    pv: [Padded; 3],
    pr: [Padded; 3],
    /// Liquid share of the volume each cell face's velocity carries over the step, per
    /// axis (b-faces), and of the volume crossing each cell's mid-plane normal to each
    /// axis; raw and padded.
    share: MassShares,
    /// The control-volume fluxes of one component along each axis (mass, momentum).
    flux: CvFluxes,
    rho0: FaceFields,
    v0: FaceFields,
    m0: FaceFields,
    r0: FaceFields,
    q0: FaceFields,
    r1: FaceFields,
    q1: FaceFields,
    rho1: FaceFields,
    v1: FaceFields,
    tmp: FaceFields,
    p_saved: Vec<f64>,
}

impl Solver {
    /// Density at face idx of component a, clamped (or wrapped on periodic sides) to
    /// the range of that component's faces.
    pub(super) fn rho_at(&self, rho: &FaceFields, a: usize, idx: [isize; 3]) -> f64 {
        let n = self.n();
        let mut q = [0usize; 3];
        for b in 0..3 {
            let m = if b == a { n[b] + 1 } else { n[b] } as isize;
            let x = idx[b];
            q[b] = if x >= 0 && x < m {
                x as usize
            } else if self.bc[2 * b + usize::from(x >= m)] == crate::grid::bc::Bc::Periodic {
                x.rem_euclid(n[b] as isize) as usize
            } else {
                x.clamp(0, m - 1) as usize
            };
        }
        Self::comp(rho, a)[Self::fi(&n, a, q)]
    }

    /// Face component a of `v`, padded with the ghosts of `bcs` ([`Solver::vel_at_bc`]).
    #[cfg(test)]
    pub(super) fn padded_velocity(
        &self,
        bcs: &[crate::grid::bc::Bc; 6],
        v: &FaceFields,
        a: usize,
    ) -> Padded {
        let mut p = Padded::default();
        self.padded_velocity_into(bcs, v, a, &mut p);
        p
    }

    /// The padding of component a: its extent and the part copied row by row (along a
    /// periodic normal the last face is read as the first, so it is fetched).
    pub(super) fn padding_layout(
        &self,
        bcs: &[crate::grid::bc::Bc; 6],
        a: usize,
    ) -> ([usize; 3], [usize; 3]) {
        let n = self.n();
        let mut extent = n;
        extent[a] += 1;
        let mut direct = n;
        if bcs[2 * a + 1] != crate::grid::bc::Bc::Periodic {
            direct[a] += 1;
        }
        (extent, direct)
    }

    /// [`Solver::padded_velocity`] into `p`'s storage.
    pub(super) fn padded_velocity_into(
        &self,
        bcs: &[crate::grid::bc::Bc; 6],
        v: &FaceFields,
        a: usize,
        p: &mut Padded,
    ) {
        let (extent, direct) = self.padding_layout(bcs, a);
        p.refill(extent, self.grid.is_2d(), Self::comp(v, a), direct, |q| {
            self.vel_at_bc(bcs, v, a, q)
        });
    }

    /// Cell value with clamped (or wrapped) indices.
    pub(super) fn cell_at(&self, f: &[f64], idx: [isize; 3]) -> f64 {
        let n = self.n();
        let mut q = [0usize; 3];
        for b in 0..3 {
            let m = n[b] as isize;
            let x = idx[b];
            q[b] = if x >= 0 && x < m {
                x as usize
            } else if self.bc[2 * b + usize::from(x >= m)] == crate::grid::bc::Bc::Periodic {
                x.rem_euclid(m) as usize
            } else {
                x.clamp(0, m - 1) as usize
            };
        }
        f[self.grid.c(q[0], q[1], q[2])]
    }

    /// The cells below and above face idx of component a (wrapped on periodic face 0).
    #[inline]
    fn cells_beside(n: &[usize; 3], a: usize, idx: [usize; 3]) -> ([usize; 3], [usize; 3]) {
        let mut lo = idx;
        lo[a] = (idx[a] + n[a] - 1) % n[a]; // wraps only for periodic face 0
        let mut hi = idx;
        hi[a] %= n[a];
        (lo, hi)
    }

    /// Time derivatives (R, M) of face density and momentum for velocity v and
    /// density rho.
    #[allow(clippy::too_many_arguments)]
    fn two_phase_rhs(
        &self,
        v: &FaceFields,
        rho: &FaceFields,
        mat: &Materials,
        dt: f64,
        pv: &mut [Padded; 3],
        pr: &mut [Padded; 3],
        share: &mut MassShares,
        flux: &mut CvFluxes,
        drho: &mut FaceFields,
        dm: &mut FaceFields,
    ) {
        let n = self.n();
        let h = self.grid.h;
        let dims = self.dims();
        let sigma = self.two_phase.as_ref().map_or(0.0, |t| t.sigma);
        let implicit = self.control.implicit_viscosity;
        let ext = |a: usize| {
            let mut e = n;
            e[a] += 1;
            e
        };
        for a in 0..dims {
            self.padded_velocity_into(&self.bc, v, a, &mut pv[a]);
            pr[a].refill(ext(a), self.grid.is_2d(), Self::comp(rho, a), ext(a), |q| {
                self.rho_at(rho, a, q)
            });
        }
        self.mass_shares(v, &mat.c, &mat.planes, dt, share);
        let tp = self.two_phase.as_ref().expect("two-phase state");
        let dens = (tp.liquid.rho, tp.gas.rho);
        let (pv, pr) = (&pv[..dims], &pr[..dims]);
        let share = &*share;
        let gravity_fraction = (self.body != [0.0; 3]).then(|| self.material_fraction());
        let pmu = &mat.pmu;
        // (shaped like v; every face is written below)
        drho.fill_like(v, 0.0);
        dm.fill_like(v, 0.0);
        // (R, M) of one face: both from the same control-volume fluxes.
        let face = |a: usize, flux: &CvFluxes, idx: [usize; 3]| -> (f64, f64) {
            if !self.is_unknown(a, idx[a]) {
                return (0.0, 0.0);
            }
            if self.is_inside(a, Self::fi(&n, a, idx)) {
                return (0.0, 0.0); // prescribed (see `reset_inside_faces`)
            }
            let ii = [idx[0] as isize, idx[1] as isize, idx[2] as isize];
            let (mut dmass, mut dmom) = (0.0, 0.0);
            for b in 0..dims {
                let mut lo = ii;
                lo[b] -= 1;
                let (fh, gh) = flux.at(b, ii);
                let (fl, gl) = flux.at(b, lo);
                dmass += fh - fl;
                dmom += gh - gl;
            }
            let f = Self::fi(&n, a, idx);
            let r = Self::comp(rho, a)[f];
            let visc = if implicit {
                0.0
            } else {
                self.stress_divergence(pv, pmu, a, ii, false)
            };
            let mut acc = -dmom / h + visc + r * self.body[a];
            if let Some(m) = gravity_fraction {
                // the body force's potential read at the interface (interface/gravity.rs)
                let (lo, hi) = Self::cells_beside(&n, a, idx);
                acc += gravity::face_correction(
                    self.body,
                    dens.0 - dens.1,
                    h,
                    a,
                    &mat.points,
                    m,
                    self.grid.c(lo[0], lo[1], lo[2]),
                    self.grid.c(hi[0], hi[1], hi[2]),
                );
            }
            if mat.tension {
                let k = &mat.kappa;
                let (lo, hi) = Self::cells_beside(&n, a, idx);
                let (cl, chh) = (
                    self.grid.c(lo[0], lo[1], lo[2]),
                    self.grid.c(hi[0], hi[1], hi[2]),
                );
                // no c (1 - c) weights within two cells of a solid: at a contact line
                // the curvature that drives the line toward its angle sits in nearly
                // empty or full cells, and weighting it away pinned a 60 degree drop at
                // 32.5 degrees on an embedded plane (19.2 cells per R0, from 30; with
                // the band unweighted: 60.23, as with no weights at all)
                let weighted = self
                    .embedded
                    .as_ref()
                    .is_none_or(|e| !e.near_solid[cl] && !e.near_solid[chh]);
                acc += tension::face_force(sigma, h, k, &mat.c, cl, chh, weighted);
            }
            (-dmass / h, acc)
        };
        for a in 0..dims {
            let nf = ext(a);
            // the control-volume fluxes of component a along every axis, each once
            for b in 0..dims {
                let mut e = nf;
                e[b] += 1;
                let values = &mut flux.values[b];
                // (sized only: the loop below writes every entry)
                values.resize(e[0] * e[1] * e[2], (0.0, 0.0));
                crate::solve::par::rows_mut(values, e[0]).for_each(|(row, out)| {
                    let (j, k) = (row % e[1], row / e[1]);
                    for (i, o) in out.iter_mut().enumerate() {
                        let mut idx = [i as isize, j as isize, k as isize];
                        idx[b] -= 1;
                        *o = Self::cv_flux(pv, pr, share, dens, a, b, idx);
                    }
                });
                flux.extent[b] = e;
            }
            let flux = &*flux;
            let face = |idx: [usize; 3]| face(a, flux, idx);
            let (rb, mb) = match a {
                0 => (&mut drho.x, &mut dm.x),
                1 => (&mut drho.y, &mut dm.y),
                _ => (&mut drho.z, &mut dm.z),
            };
            crate::solve::par::fill_pair_by_rows(rb, mb, nf, face);
        }
    }

    /// One two-phase step of size dt (see the module documentation).
    pub(crate) fn step_two_phase(&mut self, dt: f64) -> Result<(), FlowError> {
        let mut sc = std::mem::take(&mut self.two_phase_scratch);
        let out = self.step_two_phase_with(&mut sc, dt);
        self.two_phase_scratch = sc;
        out
    }

    fn step_two_phase_with(&mut self, sc: &mut TwoPhaseScratch, dt: f64) -> Result<(), FlowError> {
        // the wetting refresh before the step may have moved liquid in small cut cells
        self.refresh_material();
        let tp = self.two_phase.as_ref().expect("two-phase state");
        let TwoPhaseScratch {
            mat,
            curvature,
            pv,
            pr,
            share,
            flux,
            rho0,
            v0,
            m0,
            r0,
            q0,
            r1,
            q1,
            rho1,
            v1,
            tmp,
            p_saved,
        } = sc;
        mat.c.clear();
        mat.c.extend_from_slice(&tp.vof.c);
        mat.mu.clear();
        mat.mu
            .extend(self.material_fraction().iter().map(|&x| tp.viscosity(x)));
        mat.tension = tp.sigma > 0.0;
        tp.vof.planes_into(&mat.c, &mut mat.planes);
        // (read by the body force's correction only: a run without one skips them)
        if self.body != [0.0; 3] || self.body_fn.is_some() {
            let cut = self.embedded.as_ref().map(|e| gravity::CutCells {
                open: &e.fractions.cell,
                fraction: self.material_fraction(),
                embedded: e,
            });
            gravity::interface_points(&self.grid, &mat.planes, cut, &mut mat.points);
        }
        if mat.tension {
            tension::curvature_into(
                &self.grid,
                &self.bc,
                &tp.vof.contact_angle,
                &mat.c,
                self.embedded
                    .as_ref()
                    .filter(|e| !e.wetting.defined.is_empty())
                    .map(|e| tension::InBodies {
                        defined: &e.wetting.defined,
                        outside: &tp.vof.outside,
                        open: &e.fractions.cell,
                        near: &e.wetting.outside_near,
                    }),
                &mut mat.kappa,
                curvature,
            );
            self.curvature_stats = mat.kappa.stats;
        }
        let Materials { mu, pmu, .. } = mat;
        pmu.refill(self.n(), self.grid.is_2d(), mu, self.n(), |q| {
            self.cell_at(mu, q)
        });
        let mat = &*mat;
        rho0.assign(&self.face_rho);
        v0.assign(&self.vel);
        m0.assign_zip(rho0, v0, |p, q| p * q);
        // u = m / rho where rho > 0, the start velocity elsewhere
        let velocity = |out: &mut FaceFields, m: &FaceFields, rho: &FaceFields| {
            for (o, ((m, r), k)) in [&mut out.x, &mut out.y, &mut out.z].into_iter().zip(
                [(&m.x, &rho.x), (&m.y, &rho.y), (&m.z, &rho.z)]
                    .into_iter()
                    .zip([&v0.x, &v0.y, &v0.z]),
            ) {
                o.clear();
                o.extend(
                    m.iter()
                        .zip(r)
                        .zip(k)
                        .map(|((p, q), k)| if *q > 0.0 { p / q } else { *k }),
                );
            }
        };
        // stage 1
        self.body_at(self.t);
        self.two_phase_rhs(v0, rho0, mat, dt, pv, pr, share, flux, r0, q0);
        rho1.assign_zip(rho0, r0, |p, q| p + dt * q);
        tmp.assign_zip(m0, q0, |p, q| p + dt * q);
        velocity(v1, tmp, rho1);
        self.set_face_density(rho1);
        self.subtract_gradient(v1, &self.p, dt);
        self.apply_normal_bc_to(v1);
        if self.control.implicit_viscosity {
            self.implicit_stress(v1, rho1, &mat.pmu, dt, false)?;
            self.apply_normal_bc_to(v1);
        }
        if self.control.scheme == crate::ns::TimeScheme::Euler {
            // one stage: u^{n+1} = P[(m_0 + dt M_0) / rho_1], the interface then moved
            // with it (`Solver::step_on_workers`)
            self.project(v1, dt)?;
            return self.accept_in_place(v1, dt);
        }
        p_saved.clear();
        p_saved.extend_from_slice(&self.p);
        self.project(v1, dt)?;
        std::mem::swap(&mut self.p, p_saved);
        self.apply_normal_bc_to(v1);
        // stage 2 and the Heun combination (rho1 becomes rho*, m0 the momentum)
        self.body_at(self.t + dt);
        self.two_phase_rhs(v1, rho1, mat, dt, pv, pr, share, flux, r1, q1);
        tmp.assign_zip(r0, r1, |p, q| 0.5 * (p + q));
        rho1.assign_zip(rho0, tmp, |p, q| p + dt * q);
        tmp.assign_zip(q0, q1, |p, q| 0.5 * (p + q));
        r0.assign_zip(m0, tmp, |p, q| p + dt * q);
        let v = &mut *v1;
        velocity(v, r0, rho1);
        self.set_face_density(rho1);
        self.subtract_gradient(v, &self.p, dt);
        self.apply_normal_bc_to(v);
        if self.control.implicit_viscosity {
            self.implicit_stress(v, rho1, &mat.pmu, dt, true)?;
            self.apply_normal_bc_to(v);
        }
        self.project(v, dt)?;
        self.accept_in_place(v, dt)
    }

    /// Uses `rho` as the face density of the projection (rebuilds the multigrid).
    fn set_face_density(&mut self, rho: &FaceFields) {
        self.face_rho.assign(rho);
        self.update_mg();
    }
}

#[cfg(test)]
mod tests {
    use crate::grid::bc::Bc;
    use crate::ns::padded::Padded;
    use crate::{FaceFields, Fluid, Grid, Solver};

    /// The row-copy padding gives the bits of the per-value one, ghosts included,
    /// with periodic, moving-wall and pool sides and both grid kinds.
    #[test]
    fn padding_by_rows_equals_padding_by_values() {
        let water = Fluid {
            rho: 1000.0,
            mu: 1e-3,
        };
        for g in [Grid::new_3d(5, 4, 3, 0.1), Grid::new_2d(6, 3, 0.1)] {
            for periodic_x in [false, true] {
                let bc = crate::ns::mixed_sides(periodic_x, Bc::Wall { velocity: [0.0; 3] }, 0.2);
                let s = Solver::new(g, bc, water);
                let mut v = FaceFields::filled(&g, 0.0);
                for (i, x) in
                    v.x.iter_mut()
                        .chain(v.y.iter_mut())
                        .chain(v.z.iter_mut())
                        .enumerate()
                {
                    *x = ((i * 7919) % 1009) as f64 / 1009.0 - 0.5;
                }
                for a in 0..s.dims() {
                    let mut e = s.n();
                    e[a] += 1;
                    let want = Padded::new(e, g.is_2d(), |q| s.vel_at_bc(&bc, &v, a, q));
                    let got = s.padded_velocity(&bc, &v, a);
                    assert_eq!(want.size, got.size);
                    // and from a ghost plan, as the implicit stress solve pads
                    let (extent, direct) = s.padding_layout(&bc, a);
                    let mut plan = Vec::new();
                    Padded::plan(
                        extent,
                        g.is_2d(),
                        direct,
                        |q| s.vel_source(&bc, a, q),
                        &mut plan,
                    );
                    let mut planned = Padded::default();
                    planned.refill_planned(
                        extent,
                        g.is_2d(),
                        Solver::comp(&v, a),
                        direct,
                        &plan,
                        |side, x| bc[side].tangential_ghost(a, x),
                    );
                    assert!(
                        want.data
                            .iter()
                            .zip(&planned.data)
                            .all(|(p, q)| p.to_bits() == q.to_bits())
                            && want.data.len() == planned.data.len(),
                        "planned: component {a}, periodic x {periodic_x}, 2-D {}",
                        g.is_2d()
                    );
                    let same = want
                        .data
                        .iter()
                        .zip(&got.data)
                        .all(|(p, q)| p.to_bits() == q.to_bits());
                    assert!(
                        same,
                        "component {a}, periodic x {periodic_x}, 2-D {}",
                        g.is_2d()
                    );
                }
            }
        }
    }
}
