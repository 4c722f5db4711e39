//! Boundary conditions applied to face velocities: ghost values beyond the domain,
//! prescribed normal velocities, periodic copies, outflow, and the faces inside
//! embedded bodies.

use super::Solver;
use crate::grid::bc::Bc;
use crate::grid::FaceFields;

impl Solver {
    /// Component a at a possibly out-of-range face index, using the boundary
    /// conditions for ghosts.
    pub(crate) fn vel_at(&self, v: &FaceFields, a: usize, idx: [isize; 3]) -> f64 {
        self.vel_at_bc(&self.bc, v, a, idx)
    }

    /// As [`Solver::vel_at`] with the given boundary conditions (the implicit viscous
    /// solve applies its operator with homogeneous ones).
    pub(crate) fn vel_at_bc(
        &self,
        bcs: &[Bc; 6],
        v: &FaceFields,
        a: usize,
        idx: [isize; 3],
    ) -> f64 {
        let (f, side) = self.vel_source(bcs, a, idx);
        let val = Self::comp(v, a)[f];
        match side {
            Some(side) => bcs[side].tangential_ghost(a, val),
            None => val,
        }
    }

    /// Where [`Solver::vel_at_bc`] takes its value: the face of component a it reads,
    /// and the side whose tangential ghost rule applies to it (None: the value itself).
    /// Depends on `bcs` only through which sides are periodic.
    pub(crate) fn vel_source(
        &self,
        bcs: &[Bc; 6],
        a: usize,
        idx: [isize; 3],
    ) -> (usize, Option<usize>) {
        let n = self.n();
        let mut q = [0usize; 3];
        let mut ghost: Option<usize> = None; // the side whose ghost rule applies
        for b in 0..3 {
            // Along a periodic normal the last face is a copy of the first: wrap to
            // it, so that operators applied to vectors whose copies are not synced
            // (the implicit solves) see the periodic value.
            let m = if b == a && bcs[2 * b + 1] != Bc::Periodic {
                n[b] as isize + 1
            } else {
                n[b] as isize
            };
            let x = idx[b];
            if x >= 0 && x < m {
                q[b] = x as usize;
                continue;
            }
            let side = 2 * b + usize::from(x >= m);
            if bcs[side] == Bc::Periodic {
                let period = n[b] as isize;
                q[b] = x.rem_euclid(period) as usize;
            } else if b == a {
                // Beyond a boundary face along the normal: mirror about it (only used
                // next to outflow faces, where the gradient is zero).
                q[b] = if x < 0 {
                    (-x) as usize
                } else {
                    (2 * (m - 1) - x) as usize
                };
            } else {
                q[b] = if x < 0 { 0 } else { (m - 1) as usize };
                ghost = Some(side);
            }
        }
        (Self::fi(&n, a, q), ghost)
    }

    /// The boundary conditions with every prescribed velocity set to zero.
    pub(crate) fn homogeneous_bc(&self) -> [Bc; 6] {
        self.bc.map(|b| match b {
            Bc::Wall { .. } => Bc::Wall { velocity: [0.0; 3] },
            Bc::ParabolicInflow { .. } => Bc::Wall { velocity: [0.0; 3] },
            Bc::Inflow { fraction, .. } => Bc::Inflow {
                velocity: [0.0; 3],
                fraction,
            },
            Bc::Pool { surface, .. } => Bc::Pool {
                velocity: [0.0; 3],
                surface,
            },
            other => other,
        })
    }

    /// Sets prescribed normal velocities on boundary faces, copies periodic faces and
    /// extrapolates outflow faces (zero normal gradient).
    pub(crate) fn apply_normal_bc_to(&self, v: &mut FaceFields) {
        self.apply_domain_bc_to(v);
        self.reset_inside_faces(v);
    }

    /// Sets the faces whose centre lies inside a body to the body's velocity. They are
    /// prescribed: their flux (open part x body velocity) enters the divergence, but
    /// they carry no Poisson coefficient and take no pressure correction, so that a
    /// prescribed face never spoils the projected field (a still tank stays still to
    /// round-off).
    pub(crate) fn reset_inside_faces(&self, v: &mut FaceFields) {
        if let Some(e) = &self.embedded {
            for a in 0..self.dims() {
                let vv = match a {
                    0 => &mut v.x,
                    1 => &mut v.y,
                    _ => &mut v.z,
                };
                for (x, owner) in vv.iter_mut().zip(&e.inside[a]) {
                    if let Some(b) = owner {
                        *x = e.bodies[*b as usize].velocity[a];
                    }
                }
            }
        }
    }

    /// Open-area fraction of every face (1: open); embedded bodies close faces by
    /// their fractions.
    pub fn open(&self) -> &FaceFields {
        &self.open
    }

    /// Recomputes what follows from the geometry alone: the Poisson open fractions
    /// and the active cells (after a change of the bodies).
    pub(crate) fn refresh_geometry(&mut self) {
        self.poisson_open = self.compute_poisson_open();
        self.active = self.compute_active_cells();
    }

    /// Open fractions of the Poisson coefficients: closed on prescribed (inside) faces.
    pub(crate) fn poisson_open(&self) -> &FaceFields {
        &self.poisson_open
    }

    fn compute_poisson_open(&self) -> FaceFields {
        let mut o = self.open.clone();
        if let Some(e) = &self.embedded {
            let close = |a: &mut Vec<f64>, i: &Vec<Option<u32>>| {
                a.iter_mut()
                    .zip(i)
                    .for_each(|(x, y)| *x *= if y.is_some() { 0.0 } else { 1.0 })
            };
            close(&mut o.x, &e.inside[0]);
            close(&mut o.y, &e.inside[1]);
            close(&mut o.z, &e.inside[2]);
        }
        o
    }

    /// Whether face f of component a lies inside an embedded body.
    #[inline]
    pub(crate) fn is_inside(&self, a: usize, f: usize) -> bool {
        self.embedded.as_ref().is_some_and(|e| e.is_inside(a, f))
    }

    /// The domain-boundary part of [`Solver::apply_normal_bc_to`].
    pub(super) fn apply_domain_bc_to(&self, v: &mut FaceFields) {
        let n = self.n();
        for a in 0..self.dims() {
            let (t1, t2) = ((a + 1) % 3, (a + 2) % 3);
            for side in 0..2 {
                let bc = self.bc[2 * a + side];
                let fa = if side == 0 { 0 } else { n[a] };
                for s2 in 0..n[t2] {
                    for s1 in 0..n[t1] {
                        let mut idx = [0; 3];
                        idx[a] = fa;
                        idx[t1] = s1;
                        idx[t2] = s2;
                        let f = Self::fi(&n, a, idx);
                        let val = match bc {
                            Bc::Periodic => {
                                if side == 1 {
                                    let mut i0 = idx;
                                    i0[a] = 0;
                                    Some(Self::comp(v, a)[Self::fi(&n, a, i0)])
                                } else {
                                    None
                                }
                            }
                            Bc::Outflow => {
                                let mut ii = idx;
                                ii[a] = if side == 0 { 1 } else { n[a] - 1 };
                                Some(Self::comp(v, a)[Self::fi(&n, a, ii)])
                            }
                            other => {
                                // position across the side along the next axis
                                let t = (a + 1) % self.dims();
                                let s = (idx[t] as f64 + 0.5) / n[t] as f64;
                                other.normal_velocity_at(a, s)
                            }
                        };
                        if let Some(x) = val {
                            match a {
                                0 => v.x[f] = x,
                                1 => v.y[f] = x,
                                _ => v.z[f] = x,
                            }
                        }
                    }
                }
            }
        }
    }

    pub(super) fn apply_normal_bc(&mut self) {
        let mut v = std::mem::replace(
            &mut self.vel,
            FaceFields {
                x: vec![],
                y: vec![],
                z: vec![],
            },
        );
        self.apply_normal_bc_to(&mut v);
        self.vel = v;
    }

    /// Whether face idx of component a is an unknown of the momentum equation.
    pub(crate) fn is_unknown(&self, a: usize, ia: usize) -> bool {
        let n = self.n();
        if ia > 0 && ia < n[a] {
            return true;
        }
        ia == 0 && self.bc[2 * a] == Bc::Periodic
    }
}
