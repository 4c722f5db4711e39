//! Geometric volume-of-fluid advection: PLIC reconstruction (Youngs normals,
//! [`crate::grid::plic`]) and the mass-conserving direction split of Weymouth & Yue
//! (J. Comput. Phys. 229, 2010).
//!
//! One sweep along axis a over a time step dt updates
//!
//!   c <- c - (F_{+} - F_{-}) + c_c (u_{+} - u_{-}) dt / h,
//!
//! with F the volume (as a fraction of the cell) that crosses each face, taken
//! geometrically from the donor cell's PLIC plane, and c_c = 1 if c > 1/2 at the start
//! of the step (0 otherwise). Summed over the sweeps the correction terms give
//! c_c dt div(u) = 0 discretely, so the liquid volume is conserved to round-off, and c
//! stays in \[0, 1\] for a directional CFL below 1/2. The sweep order alternates
//! between steps. Face velocities are multiplied by the faces' open fractions.

use crate::grid::bc::Bc;
use crate::grid::plic;
use crate::grid::{FaceFields, Grid};
use rayon::prelude::*;

/// A volume-fraction field on a grid.
#[derive(Debug, Clone)]
pub struct Vof {
    /// Grid.
    pub grid: Grid,
    /// Boundary conditions (for ghost values and inflow fractions).
    pub bc: [Bc; 6],
    /// Volume fraction per cell.
    pub c: Vec<f64>,
    /// Contact angle \[rad\] per side, measured through the liquid; used on wall
    /// sides (pi/2, the default, mirrors the fraction). Set through
    /// [`crate::ns::Solver::set_contact_angle`].
    pub contact_angle: [f64; 6],
    /// Next to embedded bodies: the part of each cell's fraction that lies in its
    /// solid part (a ghost that sets the contact angle, [`crate::interface::wetting`]), as a
    /// fraction of the whole cell; left out of [`Vof::volume`]. Empty without bodies.
    pub solid_part: Vec<f64>,
    /// The band's ghost liquid in the cells beyond the domain's sides that lie in a
    /// body (`WettingBand::outside`), refreshed with the band; read by the height
    /// functions on wall sides. Empty without bodies.
    /// Stored over the grid grown by `wetting_band::GHOST_DEPTH` cells
    /// (`wetting_band::beyond_index`): NaN far solid, infinite where no body's band
    /// continues (the sides' own ghosts apply); empty until the first refresh.
    pub(crate) outside: Vec<f64>,
    pub(crate) steps: usize,
    /// Liquid volume that has entered through the domain's sides since the start
    /// \[m^3 in 3-D, m^2 in 2-D\] (negative: left): with it the liquid volume balances,
    /// V(t) - V(0) = inflow, also with open (inflow, outflow, pool) sides.
    pub boundary_inflow: f64,
    /// The advection's sweep buffers, kept between steps; contents unspecified.
    scratch: SweepScratch,
}

/// The buffers of [`Vof::advect`]: the rounded field, the fraction before the sweep,
/// the new one, and each face's (transported volume, flux velocity).
#[derive(Debug, Clone, Default)]
struct SweepScratch {
    cc: Vec<f64>,
    c0: Vec<f64>,
    new: Vec<f64>,
    fluxes: Vec<(f64, f64)>,
}

impl Vof {
    /// A field from a function of the cell centre returning the fraction.
    pub fn new(grid: Grid, bc: [Bc; 6], c: Vec<f64>) -> Self {
        Self {
            grid,
            bc,
            c,
            contact_angle: [std::f64::consts::FRAC_PI_2; 6],
            solid_part: Vec::new(),
            outside: Vec::new(),
            steps: 0,
            boundary_inflow: 0.0,
            scratch: Default::default(),
        }
    }

    /// Fills cells with the fraction of `inside(x)` by sampling m^d points per cell.
    pub fn fill(grid: &Grid, m: usize, inside: &dyn Fn([f64; 3]) -> bool) -> Vec<f64> {
        let mut c = vec![0.0; grid.cells()];
        let total = (m * m * if grid.is_2d() { 1 } else { m }) as f64;
        for k in 0..grid.nz {
            for j in 0..grid.ny {
                for i in 0..grid.nx {
                    let n = grid.samples(i, j, k, m).filter(|&x| inside(x)).count();
                    c[grid.c(i, j, k)] = n as f64 / total;
                }
            }
        }
        c
    }

    /// Fractions of a region given by its chord along the last axis (y in 2-D, z in
    /// 3-D): `chord(x)` (x the transverse coordinates) returns the interval (lo, hi)
    /// inside the region on the line through x, or None. The chord length inside each
    /// cell is integrated with an m-point (m^2 in 3-D) midpoint rule over the cell's
    /// transverse extent, which is exact for regions convex along the axis up to the
    /// quadrature error (~1e-7 at m = 1000 in 2-D). Use it where fractions must be
    /// accurate, e.g. the initial circles and spheres whose curvature is measured.
    pub fn fill_chords(
        grid: &Grid,
        m: usize,
        chord: &dyn Fn([f64; 2]) -> Option<(f64, f64)>,
    ) -> Vec<f64> {
        let h = grid.h;
        let two_d = grid.is_2d();
        let (ax, nax) = if two_d { (1, grid.ny) } else { (2, grid.nz) };
        let mz = if two_d { 1 } else { m };
        let mut c = vec![0.0; grid.cells()];
        let nt = [grid.nx, if two_d { 1 } else { grid.ny }];
        for t1 in 0..nt[1] {
            for t0 in 0..nt[0] {
                let mut acc = vec![0.0; nax];
                for q1 in 0..mz {
                    for q0 in 0..m {
                        let x = [
                            grid.origin[0] + (t0 as f64 + (q0 as f64 + 0.5) / m as f64) * h,
                            if two_d {
                                0.0
                            } else {
                                grid.origin[1] + (t1 as f64 + (q1 as f64 + 0.5) / m as f64) * h
                            },
                        ];
                        let Some((lo, hi)) = chord(x) else { continue };
                        for (s, a) in acc.iter_mut().enumerate() {
                            let y0 = grid.origin[ax] + s as f64 * h;
                            let len = (hi.min(y0 + h) - lo.max(y0)).max(0.0);
                            *a += len / h;
                        }
                    }
                }
                for (s, a) in acc.iter().enumerate() {
                    let (i, j, k) = if two_d { (t0, s, 0) } else { (t0, t1, s) };
                    c[grid.c(i, j, k)] = (a / (m * mz) as f64).clamp(0.0, 1.0);
                }
            }
        }
        c
    }

    /// Accurate fractions of a disc (2-D) or ball (3-D) of radius r centred at x0.
    pub fn fill_ball(grid: &Grid, x0: [f64; 3], r: f64) -> Vec<f64> {
        let two_d = grid.is_2d();
        let m = if two_d { 1000 } else { 64 };
        Self::fill_chords(grid, m, &|x| {
            let d2 = if two_d {
                (x[0] - x0[0]).powi(2)
            } else {
                (x[0] - x0[0]).powi(2) + (x[1] - x0[1]).powi(2)
            };
            let s2 = r * r - d2;
            let mid = if two_d { x0[1] } else { x0[2] };
            (s2 > 0.0).then(|| (mid - s2.sqrt(), mid + s2.sqrt()))
        })
    }

    /// Liquid fraction of cell i's fluid part, given the cell's fluid fraction cs:
    /// (c - solid part) / cs in \[0, 1\]; c itself where there is no solid part or no
    /// fluid (cs ~ 0).
    pub fn fluid_part_fraction(&self, i: usize, cs: f64) -> f64 {
        match self.solid_part.get(i) {
            Some(sp) if cs > 1e-12 => ((self.c[i] - sp) / cs).clamp(0.0, 1.0),
            _ => self.c[i],
        }
    }

    /// Liquid volume sum(c - solid part) h^d (the solid parts' ghost liquid left out).
    pub fn volume(&self) -> f64 {
        let h = self.grid.h;
        let hd = if self.grid.is_2d() { h * h } else { h * h * h };
        // compensated (Kahan) sum: the conservation test looks at 1e-12
        let (mut s, mut comp) = (0.0f64, 0.0f64);
        for (i, &x) in self.c.iter().enumerate() {
            let x = x - self.solid_part.get(i).copied().unwrap_or(0.0);
            let y = x - comp;
            let t = s + y;
            comp = (t - s) - y;
            s = t;
        }
        s * hd
    }

    /// Fraction at a possibly out-of-range cell (boundary ghosts: wrap, inflow
    /// fraction, mirror; one layer deep the mirror is the boundary cell itself).
    pub(crate) fn at(&self, c: &[f64], idx: [isize; 3]) -> f64 {
        crate::interface::tension::Fractions::with_contact(
            self.grid,
            &self.bc,
            &self.contact_angle,
            c,
        )
        .at(idx)
    }

    /// Youngs normal (pointing out of the liquid, -grad c), l1-normalised: central
    /// differences across the cell, weighted (1, 2, 1) in each tangential direction.
    pub(crate) fn normal(&self, c: &[f64], i: [isize; 3]) -> [f64; 3] {
        let two_d = self.grid.is_2d();
        let dims = if two_d { 2 } else { 3 };
        let mut n = [0.0; 3];
        for (a, na) in n.iter_mut().enumerate().take(dims) {
            // tangential axes within the grid's dimensions
            let (tang, nt) = crate::grid::other_axes(a, |t| t < dims);
            let span2 = if nt == 2 { -1..=1 } else { 0..=0 };
            let mut s = 0.0;
            for d1 in -1isize..=1 {
                for d2 in span2.clone() {
                    let o = [d1, d2];
                    let mut w = 1.0;
                    let (mut hi, mut lo) = (i, i);
                    hi[a] += 1;
                    lo[a] -= 1;
                    for (t, d) in tang[..nt].iter().zip(o) {
                        hi[*t] += d;
                        lo[*t] += d;
                        if d == 0 {
                            w *= 2.0;
                        }
                    }
                    s += w * (self.at(c, hi) - self.at(c, lo));
                }
            }
            *na = -s;
        }
        let norm: f64 = n.iter().map(|x| x.abs()).sum();
        if norm > 0.0 {
            for x in n.iter_mut() {
                *x /= norm;
            }
        }
        n
    }

    /// The in-range cell a donor index stands for: itself, or the cell it wraps to across
    /// a periodic side (so that both ends of a periodic face see the same flux); None
    /// across other sides (a ghost, whose fraction is taken as uniform).
    fn resolve_donor(&self, donor: [isize; 3]) -> Option<[isize; 3]> {
        let nn = [
            self.grid.nx as isize,
            self.grid.ny as isize,
            self.grid.nz as isize,
        ];
        let mut donor = donor;
        for a in 0..3 {
            if donor[a] < 0 || donor[a] >= nn[a] {
                if self.bc[2 * a + usize::from(donor[a] >= nn[a])] == Bc::Periodic {
                    donor[a] = donor[a].rem_euclid(nn[a]);
                } else {
                    return None;
                }
            }
        }
        Some(donor)
    }

    /// Liquid volume of the slab x_a in [s, s + w] of a unit cell cut by the plane
    /// n . x = alpha, as a fraction of the cell.
    fn slab_volume(&self, n: [f64; 3], alpha: f64, a: usize, s: f64, w: f64) -> f64 {
        let d = if self.grid.is_2d() { 2 } else { 3 };
        let mut m = n;
        m[a] *= w;
        w * plic::volume(&m[..d], alpha - n[a] * s)
    }

    /// Fraction of the donor cell's liquid in the slab x_a in [s, s + w] (unit cell
    /// coordinates), times w: the transported volume as a fraction of a cell.
    fn slab(&self, c: &[f64], donor: [isize; 3], a: usize, s: f64, w: f64) -> f64 {
        let cd = self.at(c, donor);
        if cd <= 1e-14 || cd >= 1.0 - 1e-14 {
            return w * cd;
        }
        let Some(donor) = self.resolve_donor(donor) else {
            return w * cd;
        };
        let n = self.normal(c, donor);
        let d = if self.grid.is_2d() { 2 } else { 3 };
        if n[..d].iter().all(|x| *x == 0.0) {
            return w * cd;
        }
        let alpha = plic::alpha(&n[..d], cd);
        self.slab_volume(n, alpha, a, s, w)
    }

    /// The PLIC plane (n, alpha) of every cell of `c` that [`Vof::advect`] would cut
    /// (0 < c < 1 and a nonzero normal), in `out[cell]` as [n_x, n_y, n_z, alpha];
    /// alpha is NaN for the others (their slabs are uniform).
    pub(crate) fn planes_into(&self, c: &[f64], out: &mut Vec<[f64; 4]>) {
        let g = self.grid;
        let d = if g.is_2d() { 2 } else { 3 };
        out.clear();
        out.resize(c.len(), [0.0, 0.0, 0.0, f64::NAN]);
        crate::solve::par::rows_mut(out, g.nx).for_each(|(row, o)| {
            let (j, k) = (row % g.ny, row / g.ny);
            for (i, p) in o.iter_mut().enumerate() {
                let cd = c[g.c(i, j, k)];
                if cd <= 1e-14 || cd >= 1.0 - 1e-14 {
                    continue;
                }
                let n = self.normal(c, [i as isize, j as isize, k as isize]);
                if n[..d].iter().all(|x| *x == 0.0) {
                    continue;
                }
                *p = [n[0], n[1], n[2], plic::alpha(&n[..d], cd)];
            }
        });
    }

    /// The liquid fraction of the slab x_a in [s, s + w] of cell `donor` (unit cell
    /// coordinates, 0 < w <= 1): [`Vof::slab`] / w, from the planes of
    /// [`Vof::planes_into`] for the same `c`. It is the liquid share of the volume a face
    /// velocity carries over a step, which the momentum's mass fluxes use (so that the
    /// mass a face gains is the liquid the geometric advection will bring).
    pub(crate) fn slab_fraction(
        &self,
        c: &[f64],
        planes: &[[f64; 4]],
        donor: [isize; 3],
        a: usize,
        s: f64,
        w: f64,
    ) -> f64 {
        let Some(cell) = self.resolve_donor(donor) else {
            return self.at(c, donor);
        };
        let id = self
            .grid
            .c(cell[0] as usize, cell[1] as usize, cell[2] as usize);
        let p = planes[id];
        if p[3].is_nan() {
            return c[id];
        }
        self.slab_volume([p[0], p[1], p[2]], p[3], a, s, w) / w
    }

    /// Advects c over dt with face velocities `vel` (times `open`).
    pub fn advect(&mut self, vel: &FaceFields, open: &FaceFields, dt: f64) {
        let g = self.grid;
        let dims = if g.is_2d() { 2 } else { 3 };
        let mut sc = std::mem::take(&mut self.scratch);
        let SweepScratch {
            cc,
            c0,
            new,
            fluxes,
        } = &mut sc;
        cc.clear();
        cc.extend(self.c.iter().map(|&x| if x > 0.5 { 1.0 } else { 0.0 }));
        let n = [g.nx, g.ny, g.nz];
        for a in (0..dims).map(|s| (s + self.steps) % dims) {
            c0.clear();
            c0.extend_from_slice(&self.c);
            let (u, op) = match a {
                0 => (&vel.x, &open.x),
                1 => (&vel.y, &open.y),
                _ => (&vel.z, &open.z),
            };
            let face = |idx: [usize; 3]| -> usize {
                match a {
                    0 => g.fx(idx[0], idx[1], idx[2]),
                    1 => g.fy(idx[0], idx[1], idx[2]),
                    _ => g.fz(idx[0], idx[1], idx[2]),
                }
            };
            let c0 = &*c0;
            // Flux through the face at index fa along a (low side of cell fa).
            let flux = |idx: [usize; 3]| -> (f64, f64) {
                let f = face(idx);
                let uf = u[f] * op[f];
                let w = uf.abs() * dt / g.h;
                let ii = [idx[0] as isize, idx[1] as isize, idx[2] as isize];
                if uf > 0.0 {
                    let mut d = ii;
                    d[a] -= 1;
                    (self.slab(c0, d, a, 1.0 - w, w), uf)
                } else if uf < 0.0 {
                    (-self.slab(c0, ii, a, 0.0, w), uf)
                } else {
                    (0.0, 0.0)
                }
            };
            // each face's flux once (the two cells beside it share it), in parallel
            // over the faces' rows (the face layout of `vel`)
            let mut nf = n;
            nf[a] += 1;
            fluxes.clear();
            fluxes.resize(nf[0] * nf[1] * nf[2], (0.0, 0.0));
            crate::solve::par::rows_mut(fluxes, nf[0]).for_each(|(row, out)| {
                let (j, k) = (row % nf[1], row / nf[1]);
                for (i, o) in out.iter_mut().enumerate() {
                    *o = flux([i, j, k]);
                }
            });
            let fluxes = &*fluxes;
            let at = |idx: [usize; 3]| fluxes[face(idx)];
            new.clear();
            new.resize(c0.len(), 0.0);
            crate::solve::par::rows_mut(new, n[0]).for_each(|(row, out)| {
                let (j, k) = (row % n[1], row / n[1]);
                for (i, o) in out.iter_mut().enumerate() {
                    let lo = [i, j, k];
                    let mut hi = lo;
                    hi[a] += 1;
                    let ((flo, ulo), (fhi, uhi)) = (at(lo), at(hi));
                    let cidx = g.c(i, j, k);
                    *o = c0[cidx] - (fhi - flo) + cc[cidx] * (uhi - ulo) * dt / g.h;
                }
            });
            // (through the two ends of the axis: along a periodic one the same face;
            // summed in cell order)
            let mut through_sides = 0.0;
            for k in 0..n[2] {
                for j in 0..n[1] {
                    for i in 0..n[0] {
                        let lo = [i, j, k];
                        let mut hi = lo;
                        hi[a] += 1;
                        if lo[a] == 0 {
                            through_sides += at(lo).0;
                        }
                        if hi[a] == n[a] {
                            through_sides -= at(hi).0;
                        }
                    }
                }
            }
            let cell = if dims == 2 {
                g.h * g.h
            } else {
                g.h * g.h * g.h
            };
            self.boundary_inflow += through_sides * cell;
            std::mem::swap(&mut self.c, new);
        }
        self.scratch = sc;
        self.steps += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(g: &Grid, x0: f64, y0: f64, r: f64) -> Vec<f64> {
        Vof::fill(g, 16, &|p| {
            (p[0] - x0).powi(2) + (p[1] - y0).powi(2) < r * r
        })
    }

    #[test]
    fn translation_conserves_volume_and_shape() {
        let n = 32;
        let g = Grid::new_2d(n, n, 1.0 / n as f64);
        let c0 = circle(&g, 0.5, 0.5, 0.2);
        let mut v = Vof::new(g, [Bc::Periodic; 6], c0.clone());
        let mut vel = FaceFields::filled(&g, 0.0);
        vel.x.iter_mut().for_each(|x| *x = 1.0);
        vel.y.iter_mut().for_each(|y| *y = 0.5);
        let open = FaceFields::filled(&g, 1.0);
        let vol0 = v.volume();
        // one period in x (two in y at 0.5): 128 steps of CFL 0.25
        let steps = 4 * n;
        for _ in 0..steps {
            v.advect(&vel, &open, 1.0 / steps as f64);
        }
        // y moved by 0.5: compare with the circle at (0.5, 1.0) = (0.5, 0.0) periodic
        let shifted = circle(&g, 0.5, 0.0, 0.2);
        let shifted2 = circle(&g, 0.5, 1.0, 0.2);
        let l1: f64 =
            v.c.iter()
                .zip(shifted.iter().zip(&shifted2))
                .map(|(a, (b, b2))| (a - (b + b2)).abs())
                .sum::<f64>()
                * g.h
                * g.h;
        assert!(
            ((v.volume() - vol0) / vol0).abs() < 1e-12,
            "volume drift {}",
            (v.volume() - vol0) / vol0
        );
        assert!(
            v.c.iter().all(|&x| x > -1e-12 && x < 1.0 + 1e-12),
            "unbounded"
        );
        assert!(l1 < 0.02 * vol0, "shape error {l1} of volume {vol0}");
    }

    #[test]
    fn single_vortex_returns_and_conserves() {
        let (l1, drift, bound) = crate::cases::single_vortex(64);
        assert!(drift.abs() < 1e-12, "volume drift {drift:e}");
        assert!(bound < 1e-12, "out of bounds by {bound:e}");
        // Rider & Kothe report L1 errors of a few 1e-3 for PLIC at comparable
        // resolution over T = 8; T = 2 stretches less.
        assert!(l1 < 3e-3, "L1 error {l1:e}");
    }

    #[test]
    fn sphere_translation_3d_conserves() {
        let n = 16;
        let g = Grid::new_3d(n, n, n, 1.0 / n as f64);
        let c0 = Vof::fill(&g, 8, &|p| {
            (p[0] - 0.5).powi(2) + (p[1] - 0.5).powi(2) + (p[2] - 0.5).powi(2) < 0.09
        });
        let mut v = Vof::new(g, [Bc::Periodic; 6], c0);
        let mut vel = FaceFields::filled(&g, 0.0);
        vel.x.iter_mut().for_each(|x| *x = 1.0);
        vel.y.iter_mut().for_each(|x| *x = -0.5);
        vel.z.iter_mut().for_each(|x| *x = 0.25);
        let open = FaceFields::filled(&g, 1.0);
        let vol0 = v.volume();
        for _ in 0..4 * n {
            v.advect(&vel, &open, 0.25 / n as f64);
        }
        assert!(((v.volume() - vol0) / vol0).abs() < 1e-12);
        // Bounded up to the round-off of the iterated plane constants (about 2e-12
        // after 64 steps here).
        let (lo, hi) =
            v.c.iter()
                .fold((0.0f64, 1.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        assert!(lo > -1e-10 && hi < 1.0 + 1e-10, "range [{lo:e}, {hi}]");
    }
}
