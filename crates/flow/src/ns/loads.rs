//! Loads on embedded bodies, read from the flow: pressure and viscous forces per body,
//! surface pressures (probed along the normal), point values of velocity and pressure,
//! and the control-volume force (momentum balance over a box). The geometry they use
//! is [`crate::bodies::cut_cells`].

use super::{Advection, Solver};
use crate::bodies::cut_cells::{face_centre, interpolate, solve_dense, Embedded, Piece, WallFit};
use crate::grid::bc::Bc;

/// Forces on one body and its surface-pressure statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BodyForce {
    /// Pressure force [N, or N/m in 2-D].
    pub pressure: [f64; 3],
    /// Viscous force.
    pub viscous: [f64; 3],
    /// Moment of pressure and viscous forces about the reference point.
    pub moment: [f64; 3],
    /// Largest surface pressure.
    pub p_max: f64,
    /// Area-weighted mean surface pressure.
    pub p_mean: f64,
    /// Wetted area.
    pub area: f64,
}

impl BodyForce {
    /// Pressure plus viscous force.
    pub fn total(&self) -> [f64; 3] {
        [
            self.pressure[0] + self.viscous[0],
            self.pressure[1] + self.viscous[1],
            self.pressure[2] + self.viscous[2],
        ]
    }
}

impl Solver {
    /// Velocity at a point: each component interpolated (bi/tri)linearly from its
    /// faces (clamped to the domain).
    pub fn velocity_at(&self, x: [f64; 3]) -> [f64; 3] {
        let g = self.grid;
        let dims = if g.is_2d() { 2 } else { 3 };
        let mut out = [0.0; 3];
        for (a, oa) in out.iter_mut().enumerate().take(dims) {
            let comp = match a {
                0 => &self.vel.x,
                1 => &self.vel.y,
                _ => &self.vel.z,
            };
            let mut nf = [g.nx, g.ny, g.nz];
            nf[a] += 1;
            let mut off = [0.5; 3];
            off[a] = 0.0;
            *oa = interpolate(&g, comp, nf, off, x);
        }
        out
    }

    /// Pressure gradient at cell `id` from the neighbours across open faces (central
    /// where both are open, one-sided where one is, 0 where none).
    fn pressure_gradient(&self, id: usize) -> [f64; 3] {
        let g = self.grid;
        let dims = if g.is_2d() { 2 } else { 3 };
        let n = [g.nx, g.ny, g.nz];
        let idx = [id % n[0], (id / n[0]) % n[1], id / (n[0] * n[1])];
        let mut grad = [0.0; 3];
        for (a, ga) in grad.iter_mut().enumerate().take(dims) {
            let mut nf = n;
            nf[a] += 1;
            let open = |fi: usize| {
                let mut q = idx;
                q[a] = fi;
                let f = q[0] + nf[0] * (q[1] + nf[1] * q[2]);
                match a {
                    0 => self.open.x[f],
                    1 => self.open.y[f],
                    _ => self.open.z[f],
                }
            };
            let cell = |ci: usize| {
                let mut q = idx;
                q[a] = ci;
                self.p[g.c(q[0], q[1], q[2])]
            };
            let lo = idx[a] > 0 && open(idx[a]) > 0.0;
            let hi = idx[a] + 1 < n[a] && open(idx[a] + 1) > 0.0;
            *ga = match (lo, hi) {
                (true, true) => (cell(idx[a] + 1) - cell(idx[a] - 1)) / (2.0 * g.h),
                (false, true) => (cell(idx[a] + 1) - cell(idx[a])) / g.h,
                (true, false) => (cell(idx[a]) - cell(idx[a] - 1)) / g.h,
                (false, false) => 0.0,
            };
        }
        grad
    }

    /// Surface pressure at each piece of [`Embedded::pieces`] (same order).
    pub fn surface_pressures(&self) -> Vec<f64> {
        let Some(e) = &self.embedded else {
            return Vec::new();
        };
        let active = self.active_cells();
        use rayon::prelude::*;
        e.pieces
            .par_iter()
            .map(|p| self.piece_pressure(p, active))
            .collect()
    }

    /// Pressure at a piece's centroid: the normal probe, the least-squares plane, or
    /// (too few active neighbours) the cell's pressure extrapolated with its
    /// one-sided gradient.
    fn piece_pressure(&self, p: &Piece, active: &[bool]) -> f64 {
        self.surface_pressure(p, active).unwrap_or_else(|| {
            let g = self.grid;
            let n = [g.nx, g.ny, g.nz];
            let id = p.cell;
            let idx = [id % n[0], (id / n[0]) % n[1], id / (n[0] * n[1])];
            let xc = [
                g.origin[0] + (idx[0] as f64 + 0.5) * g.h,
                g.origin[1] + (idx[1] as f64 + 0.5) * g.h,
                if g.is_2d() {
                    0.0
                } else {
                    g.origin[2] + (idx[2] as f64 + 0.5) * g.h
                },
            ];
            let gp = self.pressure_gradient(id);
            self.p[id] + (0..3).map(|a| gp[a] * (p.centroid[a] - xc[a])).sum::<f64>()
        })
    }

    /// Cells that take part in the pressure equation (a face with a Poisson
    /// coefficient): their pressure is determined; the others (inside, or cut cells
    /// reached only through prescribed faces) are not.
    pub(crate) fn active_cells(&self) -> &[bool] {
        &self.active
    }

    /// Cells with at least one open Poisson face that couples (not a domain wall).
    pub(crate) fn compute_active_cells(&self) -> Vec<bool> {
        let g = self.grid;
        let po = self.poisson_open();
        let n = [g.nx, g.ny, g.nz];
        let dims = if g.is_2d() { 2 } else { 3 };
        let mut act = vec![false; g.cells()];
        for (id, ac) in act.iter_mut().enumerate() {
            let idx = [id % n[0], (id / n[0]) % n[1], id / (n[0] * n[1])];
            for a in 0..dims {
                let mut nf = n;
                nf[a] += 1;
                let comp = match a {
                    0 => &po.x,
                    1 => &po.y,
                    _ => &po.z,
                };
                for side in 0..2 {
                    let mut q = idx;
                    q[a] += side;
                    // a domain-boundary face only counts if it couples (periodic)
                    if (q[a] == 0 || q[a] == n[a])
                        && self.bc[2 * a + side] != crate::grid::bc::Bc::Periodic
                    {
                        continue;
                    }
                    if comp[q[0] + nf[0] * (q[1] + nf[1] * q[2])] > 0.0 {
                        *ac = true;
                    }
                }
            }
        }
        act
    }

    /// Pressure at a piece's centroid from samples along its normal
    /// (`probe_pressure`), or where those do not fit in the fluid from a
    /// least-squares plane p0 + G . (x - x_b) through the active cells within two
    /// cells of the piece (both exact for a linear pressure such as hydrostatics);
    /// None if fewer than d + 2 cells qualify. (The plane alone averages the pressure
    /// along the surface: at 3.9 / 7.8 cells per diameter the cylinder's Delta p was
    /// -31 % / -9 % with it, -12 % / -4 % with the probe.)
    fn surface_pressure(&self, p: &Piece, active: &[bool]) -> Option<f64> {
        let m = p.area.iter().map(|v| v * v).sum::<f64>().sqrt();
        if m > 0.0 {
            let n = [-p.area[0] / m, -p.area[1] / m, -p.area[2] / m];
            if let Some(v) = self.probe_pressure(p.centroid, n, active) {
                return Some(v);
            }
        }
        self.pressure_fit(p.cell, p.centroid, active)
    }

    /// Wall pressure at surface point `xs` from samples along the fluid-side normal
    /// `n`: the cell pressures interpolated (bi/trilinearly, every cell of the
    /// stencil active) at distances h, 2h, 3h, extrapolated to the wall by the
    /// quadratic through them, p_w = 3 p(h) - 3 p(2h) + p(3h) (or the line through the
    /// first two where the third is not available). The samples stay off the cut
    /// cells' stencils where possible, so the wall value does not average the
    /// pressure along the surface, as a fit over the neighbourhood does at a
    /// stagnation point. None where no two samples qualify.
    pub(crate) fn probe_pressure(&self, xs: [f64; 3], n: [f64; 3], active: &[bool]) -> Option<f64> {
        let g = self.grid;
        let dims = if g.is_2d() { 2 } else { 3 };
        let cells = [g.nx, g.ny, g.nz];
        let sample = |d: f64| -> Option<f64> {
            let mut base = [0usize; 3];
            let mut w = [0.0; 3];
            for b in 0..dims {
                let s = (xs[b] + d * n[b] - g.origin[b]) / g.h - 0.5;
                if s < 0.0 || s > (cells[b] - 1) as f64 {
                    return None;
                }
                let i0 = (s.floor() as usize).min(cells[b] - 2);
                base[b] = i0;
                w[b] = s - i0 as f64;
            }
            let mut v = 0.0;
            for m in 0..(1usize << dims) {
                let mut idx = base;
                let mut wt = 1.0;
                for b in 0..dims {
                    let up = (m >> b) & 1 == 1;
                    if up {
                        idx[b] += 1;
                    }
                    wt *= if up { w[b] } else { 1.0 - w[b] };
                }
                let c = g.c(idx[0], idx[1], idx[2]);
                if !active[c] {
                    return None;
                }
                v += wt * self.p[c];
            }
            Some(v)
        };
        let h = g.h;
        match (sample(h), sample(2.0 * h), sample(3.0 * h)) {
            (Some(p1), Some(p2), Some(p3)) => Some(3.0 * p1 - 3.0 * p2 + p3),
            (Some(p1), Some(p2), None) => Some(2.0 * p1 - p2),
            _ => None,
        }
    }

    /// Pressure at a point. On a body's surface (within h / 100 of it): the wall
    /// value probed along the surface normal (`probe_pressure`); elsewhere,
    /// or where the probe does not fit, the
    /// least-squares plane through the active cells within two cells of the point's
    /// cell.
    pub fn pressure_at(&self, x: [f64; 3]) -> Option<f64> {
        let g = self.grid;
        let n = [g.nx, g.ny, g.nz];
        let mut q = [0usize; 3];
        for a in 0..3 {
            q[a] = (((x[a] - g.origin[a]) / g.h).floor().max(0.0) as usize).min(n[a] - 1);
        }
        let active = self.active_cells();
        if let Some(e) = &self.embedded {
            {
                let l0 = e.level(x);
                let eps = 1e-3 * g.h;
                let mut nrm = [0.0; 3];
                for a in 0..if g.is_2d() { 2 } else { 3 } {
                    let (mut xp, mut xm) = (x, x);
                    xp[a] += eps;
                    xm[a] -= eps;
                    nrm[a] = (e.level(xp) - e.level(xm)) / (2.0 * eps);
                }
                let m = nrm.iter().map(|v| v * v).sum::<f64>().sqrt();
                if m > 0.0 && l0.abs() <= 1e-2 * g.h {
                    let nrm = [nrm[0] / m, nrm[1] / m, nrm[2] / m];
                    let xs = [x[0] - l0 * nrm[0], x[1] - l0 * nrm[1], x[2] - l0 * nrm[2]];
                    if let Some(v) = self.probe_pressure(xs, nrm, active) {
                        return Some(v);
                    }
                }
            }
        }
        self.pressure_fit(g.c(q[0], q[1], q[2]), x, active)
    }

    /// Least-squares plane through the pressures of the active cells around cell
    /// `id`, evaluated at `at`: over the 3^d block, or the 5^d block where too few
    /// cells are active. (A plane over 5^d smooths the curved pressure near a
    /// stagnation point; a quadratic over 5^d overshoots when extrapolated to the
    /// wall: the added mass moved from -3 % to +6 % at 8 cells per radius.)
    fn pressure_fit(&self, id: usize, at: [f64; 3], active: &[bool]) -> Option<f64> {
        self.poly_fit(id, at, active, 1, false)
            .or_else(|| self.poly_fit(id, at, active, 2, false))
    }

    fn poly_fit(
        &self,
        id: usize,
        at: [f64; 3],
        active: &[bool],
        reach: isize,
        quadratic: bool,
    ) -> Option<f64> {
        let g = self.grid;
        let two_d = g.is_2d();
        let dims = if two_d { 2 } else { 3 };
        let n = [g.nx, g.ny, g.nz];
        let idx = [id % n[0], (id / n[0]) % n[1], id / (n[0] * n[1])];
        // basis 1, x, (x_i x_j): at most 10 functions, in fixed arrays (this runs per
        // surface piece and coupling)
        const MAX: usize = 10;
        let basis = |x: [f64; 3]| -> ([f64; MAX], usize) {
            let mut b = [0.0; MAX];
            b[0] = 1.0;
            let mut len = 1;
            for &xa in &x[..dims] {
                b[len] = xa;
                len += 1;
            }
            if quadratic {
                for i in 0..dims {
                    for j in i..dims {
                        b[len] = x[i] * x[j];
                        len += 1;
                    }
                }
            }
            (b, len)
        };
        let m_len = basis([0.0; 3]).1;
        let mut m = [[0.0f64; MAX]; MAX];
        let mut r = [0.0f64; MAX];
        let mut count = 0;
        let zr: std::ops::RangeInclusive<isize> = if two_d { 0..=0 } else { -reach..=reach };
        for dk in zr {
            for dj in -reach..=reach {
                for di in -reach..=reach {
                    let q = [
                        idx[0] as isize + di,
                        idx[1] as isize + dj,
                        idx[2] as isize + dk,
                    ];
                    if (0..3).any(|b| q[b] < 0 || q[b] >= n[b] as isize) {
                        continue;
                    }
                    let c = g.c(q[0] as usize, q[1] as usize, q[2] as usize);
                    if !active[c] {
                        continue;
                    }
                    let mut x = [0.0; 3];
                    for a in 0..dims {
                        x[a] = (g.origin[a] + (q[a] as f64 + 0.5) * g.h - at[a]) / g.h;
                    }
                    let (phi, _) = basis(x);
                    for i in 0..m_len {
                        for j in 0..m_len {
                            m[i][j] += phi[i] * phi[j];
                        }
                        r[i] += phi[i] * self.p[c];
                    }
                    count += 1;
                }
            }
        }
        if count < m_len + 1 {
            return None;
        }
        solve_dense(m, r, m_len).map(|c| c[0])
    }

    /// Wall-normal derivative of each velocity component at a surface piece: the
    /// fluid faces of that component within two cells of the piece, at distance d
    /// (the body's level function) in (0, 3h], fitted by least squares to
    /// u - u_wall = c1 d + c2 d^2 + c3 d^3; du/dn = c1. (A polynomial in the wall
    /// distance, third order for the normal profile; the tangential variation
    /// averages out over the neighbourhood to first order.)
    fn wall_gradient(&self, e: &Embedded, p: &Piece, fit: &WallFit) -> [f64; 3] {
        let dims = if self.grid.is_2d() { 2 } else { 3 };
        let wall = e.bodies[p.body].velocity;
        let mut out = [0.0; 3];
        for (a, oa) in out.iter_mut().enumerate().take(dims) {
            let comp = Self::comp(&self.vel, a);
            // normal equations of u - u_wall = sum_m c_m d^m, m = 1..=3
            let mut mat = [[0.0f64; 3]; 3];
            let mut rhs = [0.0f64; 3];
            for &(f, d) in &fit[a] {
                let du = comp[f as usize] - wall[a];
                let phi = [d, d * d, d * d * d];
                for r in 0..3 {
                    for c in 0..3 {
                        mat[r][c] += phi[r] * phi[c];
                    }
                    rhs[r] += phi[r] * du;
                }
            }
            *oa = if fit[a].len() >= 3 {
                solve_dense(mat, rhs, 3).map_or(0.0, |c| c[0] / self.grid.h)
            } else if mat[0][0] > 0.0 {
                rhs[0] / mat[0][0] / self.grid.h
            } else {
                0.0
            };
        }
        out
    }

    /// The faces of [`Solver::wall_gradient`]'s fit at piece p: per component, the
    /// faces of that component within the 6^d block i - 2 ..= i + 3 about the piece's
    /// cell whose centres lie in the fluid at wall distance d in (0, 3h], with d / h.
    fn wall_fit(&self, e: &Embedded, p: &Piece) -> WallFit {
        let g = self.grid;
        let dims = if g.is_2d() { 2 } else { 3 };
        let n = [g.nx, g.ny, g.nz];
        let id = p.cell;
        let idx = [id % n[0], (id / n[0]) % n[1], id / (n[0] * n[1])];
        let two_d = g.is_2d();
        let mut out: WallFit = Default::default();
        for (a, fit) in out.iter_mut().enumerate().take(dims) {
            let mut nf = n;
            nf[a] += 1;
            let range = |b: usize| -> std::ops::RangeInclusive<isize> {
                if b < dims {
                    -2..=3
                } else {
                    0..=0
                }
            };
            for dk in range(2) {
                for dj in range(1) {
                    for di in range(0) {
                        let q = [
                            idx[0] as isize + di,
                            idx[1] as isize + dj,
                            idx[2] as isize + dk,
                        ];
                        if (0..3).any(|b| q[b] < 0 || q[b] >= nf[b] as isize) {
                            continue;
                        }
                        let q = [q[0] as usize, q[1] as usize, q[2] as usize];
                        let f = q[0] + nf[0] * (q[1] + nf[1] * q[2]);
                        if e.is_inside(a, f) {
                            continue;
                        }
                        let x = face_centre(&g, a, q);
                        let d = e.bodies[p.body].shape.level(x, two_d) / g.h;
                        if d <= 0.0 || d > 3.0 {
                            continue;
                        }
                        fit.push((f as u32, d));
                    }
                }
            }
        }
        out
    }

    /// Forces on every embedded body (empty without bodies); moments about
    /// `reference`. Pressure: sum p_b S over the surface pieces, p_b extrapolated to
    /// the piece centroid; viscous: mu (du/dn) |S| with du/dn from
    /// `wall_gradient` (the traction of a rigid no-slip wall).
    pub fn body_forces(&self, reference: [f64; 3]) -> Vec<BodyForce> {
        self.body_loads(reference).0
    }

    /// [`Solver::body_forces`] and [`Solver::surface_pressures`] together, each
    /// piece's pressure probed once (the coupling reads both every interval).
    pub fn body_loads(&self, reference: [f64; 3]) -> (Vec<BodyForce>, Vec<f64>) {
        use rayon::prelude::*;
        let Some(e) = &self.embedded else {
            return (Vec::new(), Vec::new());
        };
        let active = self.active_cells();
        let mut out = vec![
            BodyForce {
                p_max: f64::NEG_INFINITY,
                ..Default::default()
            };
            e.bodies.len()
        ];
        let material = self.material_fraction();
        let mu_at = |id: usize| match &self.two_phase {
            Some(tp) => tp.viscosity(material[id]),
            None => self.fluid.mu,
        };
        let fits = e
            .wall_fit
            .get_or_init(|| e.pieces.par_iter().map(|p| self.wall_fit(e, p)).collect());
        // each piece's probe and wall gradient in parallel; the sums below stay in
        // the pieces' order (the forces' bits do not depend on the thread count)
        let (pressures, gradients): (Vec<f64>, Vec<[f64; 3]>) = e
            .pieces
            .par_iter()
            .zip(fits.par_iter())
            .map(|(p, fit)| {
                (
                    self.piece_pressure(p, active),
                    self.wall_gradient(e, p, fit),
                )
            })
            .unzip();
        for ((p, &pb), dudn) in e.pieces.iter().zip(&pressures).zip(&gradients) {
            let mag = p.area.iter().map(|v| v * v).sum::<f64>().sqrt();
            let mu = mu_at(p.cell);
            let b = &mut out[p.body];
            let mut f = [0.0; 3];
            for a in 0..3 {
                b.pressure[a] += pb * p.area[a];
                b.viscous[a] += mu * dudn[a] * mag;
                f[a] = pb * p.area[a] + mu * dudn[a] * mag;
            }
            let r = [
                p.centroid[0] - reference[0],
                p.centroid[1] - reference[1],
                p.centroid[2] - reference[2],
            ];
            b.moment[0] += r[1] * f[2] - r[2] * f[1];
            b.moment[1] += r[2] * f[0] - r[0] * f[2];
            b.moment[2] += r[0] * f[1] - r[1] * f[0];
            b.p_max = b.p_max.max(pb);
            b.p_mean += pb * mag;
            b.area += mag;
        }
        for b in &mut out {
            if b.area > 0.0 {
                b.p_mean /= b.area;
            }
        }
        (out, pressures)
    }
}

impl Solver {
    /// Pressure at a point by (bi/tri)linear interpolation of the cell values.
    pub fn pressure_interpolated(&self, x: [f64; 3]) -> f64 {
        let g = self.grid;
        interpolate(&g, &self.p, [g.nx, g.ny, g.nz], [0.5; 3], x)
    }

    /// The grid line along axis a nearest to the coordinate x (a box side snapped to
    /// the grid).
    fn grid_line(&self, x: f64, a: usize) -> isize {
        ((x - self.grid.origin[a]) / self.grid.h).round() as isize
    }

    /// Mass \[kg\] and momentum \[kg m/s\] of the fluid in the box [lo, hi] (snapped to
    /// grid lines as in [`Solver::control_volume_force`]): the sums over its cells of
    /// rho V_f and rho V_f u, V_f the cell's fluid volume (its open fraction next to
    /// bodies), rho the cell's density (from its material fraction in a two-phase
    /// run), u the mean of the cell's two faces per component. With the surface term
    /// S(t) of `control_volume_force` and the body force b per unit mass, the force of
    /// an unsteady flow on what the box holds is S + m b - dM/dt.
    pub fn box_contents(&self, lo: [f64; 3], hi: [f64; 3]) -> (f64, [f64; 3]) {
        let g = self.grid;
        let dims = if g.is_2d() { 2 } else { 3 };
        let h = g.h;
        let n = [g.nx, g.ny, g.nz];
        let span = |a: usize| -> std::ops::Range<usize> {
            if a >= dims {
                return 0..1;
            }
            let snap = |x: f64| self.grid_line(x, a).clamp(0, n[a] as isize) as usize;
            snap(lo[a])..snap(hi[a])
        };
        let vol = if dims == 2 { h * h } else { h * h * h };
        let material = self.material_fraction();
        let (mut mass, mut mom) = (0.0, [0.0; 3]);
        for k in span(2) {
            for j in span(1) {
                for i in span(0) {
                    let id = g.c(i, j, k);
                    let open = self.embedded.as_ref().map_or(1.0, |e| e.fractions.cell[id]);
                    if open <= 0.0 {
                        continue;
                    }
                    let rho = match &self.two_phase {
                        Some(tp) if !material.is_empty() => tp.density(material[id]),
                        _ => self.fluid.rho,
                    };
                    let m = rho * open * vol;
                    mass += m;
                    for (a, ma) in mom.iter_mut().enumerate().take(dims) {
                        let mut hi_idx = [i, j, k];
                        hi_idx[a] += 1;
                        let comp = Self::comp(&self.vel, a);
                        let u = 0.5
                            * (comp[Self::fi(&n, a, [i, j, k])] + comp[Self::fi(&n, a, hi_idx)]);
                        *ma += m * u;
                    }
                }
            }
        }
        (mass, mom)
    }

    /// Force of a steady flow on whatever lies inside the box [lo, hi] (snapped to
    /// grid lines), from the momentum balance of the fluid in it:
    ///
    ///   F = integral over the box surface of (sigma . n - rho u (u . n)) dA,
    ///   sigma = -p I + mu (grad u + grad u^T),
    ///
    /// sampled at the centres of the cell faces that make up the surface (velocity
    /// and pressure interpolated, derivatives by central differences over one cell).
    /// Away from the bodies the fields are smooth, so this is second order where the
    /// wall traction is not. Single phase; valid for steady flow (no d/dt term);
    /// without the momentum flux in Stokes flow ([`Advection::None`]).
    pub fn control_volume_force(&self, lo: [f64; 3], hi: [f64; 3]) -> [f64; 3] {
        let g = self.grid;
        let dims = if g.is_2d() { 2 } else { 3 };
        let h = g.h;
        let (rho, mu) = (self.fluid.rho, self.fluid.mu);
        let ilo: Vec<isize> = (0..dims).map(|a| self.grid_line(lo[a], a)).collect();
        let ihi: Vec<isize> = (0..dims).map(|a| self.grid_line(hi[a], a)).collect();
        let area = if dims == 2 { h } else { h * h };
        let n = [g.nx, g.ny, g.nz];
        // Stokes flow carries no momentum flux.
        let convective = if self.advection == Advection::None {
            0.0
        } else {
            rho
        };
        let mut f = [0.0; 3];
        for a in 0..dims {
            let tang: Vec<usize> = (0..dims).filter(|&b| b != a).collect();
            for (side, sign) in [(ilo[a], -1.0), (ihi[a], 1.0)] {
                // A side on a symmetry plane of the domain carries no tangential
                // stress and no flux; its normal stress is balanced by the mirror
                // image, so the force is that on the part inside the domain along
                // the plane's tangents.
                let on_plane = |bc: Bc| bc == Bc::Symmetry;
                if (side == 0 && on_plane(self.bc[2 * a]))
                    || (side == n[a] as isize && on_plane(self.bc[2 * a + 1]))
                {
                    continue;
                }
                // all face centres of this side
                let r1 = ilo[tang[0]]..ihi[tang[0]];
                let r2: Vec<isize> = if dims == 3 {
                    (ilo[tang[1]]..ihi[tang[1]]).collect()
                } else {
                    vec![0]
                };
                for i1 in r1 {
                    for &i2 in &r2 {
                        let mut x = [0.0; 3];
                        x[a] = g.origin[a] + side as f64 * h;
                        x[tang[0]] = g.origin[tang[0]] + (i1 as f64 + 0.5) * h;
                        if dims == 3 {
                            x[tang[1]] = g.origin[tang[1]] + (i2 as f64 + 0.5) * h;
                        }
                        let u = self.velocity_at(x);
                        let p = self.pressure_interpolated(x);
                        // grad u: d u_b / d x_c
                        let mut grad = [[0.0; 3]; 3];
                        for c in 0..dims {
                            let (mut xp, mut xm) = (x, x);
                            xp[c] += 0.5 * h;
                            xm[c] -= 0.5 * h;
                            let (up, um) = (self.velocity_at(xp), self.velocity_at(xm));
                            for b in 0..dims {
                                grad[b][c] = (up[b] - um[b]) / h;
                            }
                        }
                        // outward normal n = sign e_a
                        for b in 0..dims {
                            let sigma =
                                -if a == b { p } else { 0.0 } + mu * (grad[b][a] + grad[a][b]);
                            f[b] += sign * (sigma - convective * u[b] * u[a]) * area;
                        }
                    }
                }
            }
        }
        f
    }
}
