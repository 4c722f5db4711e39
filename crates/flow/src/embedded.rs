//! Embedded solid bodies in the Cartesian grid: geometry of the cut cells, no-slip
//! walls for the viscous operator, and the pressure and viscous forces on each body.
//!
//! **Fractions in the operators.** The bodies' union sets the face open fractions
//! ([`crate::shapes::fractions`]); every flux of the projection and of the volume of
//! fluid already carries them, so mass is conserved through cut faces exactly and a
//! closed face carries nothing. A face whose centre lies inside a body is not an
//! unknown: it takes the body's velocity.
//!
//! **No slip.** Where the stencil of a face velocity crosses the surface, the
//! neighbour is replaced by the wall value at the crossing, at distance theta h found
//! by bisection on the level function, and the second difference takes the unequal
//! spacing (Shortley & Weller 1938):
//!
//!   d2u/dx2 ~ 2 / (d_+ + d_-) [ (u_+ - u_0) / d_+ - (u_0 - u_-) / d_- ],
//!
//! second order for smooth flows. theta is bounded below by `THETA_MIN` (a face within
//! 1e-3 h of the surface uses the wall distance 1e-3 h).
//!
//! **Surface pieces.** In each cut cell the fluid region's closed boundary gives the
//! wetted area vector S = -sum_faces (open fraction x area x outward normal), pointing
//! from the fluid into the solid, exact up to the face fractions; summed over a closed
//! body it vanishes, so a uniform pressure exerts no force. The piece's centroid is
//! that of the plane that cuts the cell with the cell's fluid fraction (PLIC with the
//! level gradient as normal). The pressure force on a body is sum p_b S with p_b the
//! cell pressure extrapolated linearly to the centroid (exact for hydrostatics).

use crate::bc::Bc;
use crate::grid::{FaceFields, Grid};
use crate::shapes::{fractions, Shape, SolidFractions};

/// Smallest wall distance used by the no-slip stencil, in cells.
pub const THETA_MIN: f64 = 1e-3;

/// A rigid body: its shape and the velocity of its surface.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Shape (negative inside).
    pub shape: Shape,
    /// Velocity of the body's surface (rigid translation) [m/s].
    pub velocity: [f64; 3],
}

/// A piece of a body's surface inside one cut cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// Cell index.
    pub cell: usize,
    /// Which body.
    pub body: usize,
    /// Wetted area vector, pointing from the fluid into the body [m^2 in 3-D, m in 2-D].
    pub area: [f64; 3],
    /// Centroid of the cutting plane in the cell.
    pub centroid: [f64; 3],
    /// Vertices of the cutting plane's polygon (2 in 2-D), ordered around it.
    pub polygon: Vec<[f64; 3]>,
}

/// The bodies on a grid with their fractions and surface pieces.
#[derive(Debug, Clone)]
pub struct Embedded {
    /// The bodies.
    pub bodies: Vec<Body>,
    /// Fractions of their union.
    pub fractions: SolidFractions,
    /// Surface pieces of the cut cells.
    pub pieces: Vec<Piece>,
    /// 1 where a face centre lies inside a body, else 0.
    pub inside: FaceFields,
    /// Which body each inside face belongs to (index; 0 elsewhere).
    pub(crate) owner: FaceFields,
    /// Per component and face: index into `crossings`, or u32::MAX where the face's
    /// stencil does not cross a surface (or the face is inside a body).
    pub(crate) crossing_index: [Vec<u32>; 3],
    /// For each crossing face, per (direction b, side +/-): (theta, body), theta NaN
    /// where that neighbour is in the fluid.
    pub(crate) crossings: Vec<[(f64, usize); 6]>,
    /// Contact angle of each body [rad], measured through the liquid (pi/2 by
    /// default); used by two-phase runs ([`crate::wetting`]). Set through
    /// [`crate::ns::Solver::set_body_contact_angle`].
    pub contact_angle: Vec<f64>,
    /// The cells whose solid parts carry the contact angle.
    pub(crate) wetting: crate::wetting::WettingBand,
    /// Cells within two cells (in every direction) of a cell that is not all fluid:
    /// where contact lines live. The surface-tension face curvatures are not
    /// c (1 - c)-weighted there ([`crate::tension::face_force`]).
    pub(crate) near_solid: Vec<bool>,
    grid: Grid,
}

/// Cells within `w` cells (Chebyshev distance, z only in 3-D) of a cell whose fluid
/// fraction is below one.
fn near_solid(g: &Grid, fluid: &[f64], w: usize) -> Vec<bool> {
    let n = [g.nx, g.ny, g.nz];
    let wz = if g.is_2d() { 0 } else { w };
    let mut out = vec![false; g.cells()];
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                if fluid[g.c(i, j, k)] >= 1.0 {
                    continue;
                }
                for kk in k.saturating_sub(wz)..(k + wz + 1).min(n[2]) {
                    for jj in j.saturating_sub(w)..(j + w + 1).min(n[1]) {
                        for ii in i.saturating_sub(w)..(i + w + 1).min(n[0]) {
                            out[g.c(ii, jj, kk)] = true;
                        }
                    }
                }
            }
        }
    }
    out
}

impl Embedded {
    /// Geometry of `bodies` on `grid`, fractions with `depth` subdivision levels.
    pub fn new(grid: &Grid, bodies: Vec<Body>, depth: usize) -> Self {
        let union = Shape::Union(bodies.iter().map(|b| b.shape.clone()).collect());
        let fractions = fractions(grid, &union, depth);
        let two_d = grid.is_2d();
        let dims = if two_d { 2 } else { 3 };
        let h = grid.h;
        let mut inside = FaceFields::filled(grid, 0.0);
        let mut owner = FaceFields::filled(grid, 0.0);
        let n = [grid.nx, grid.ny, grid.nz];
        for a in 0..dims {
            let mut nf = n;
            nf[a] += 1;
            for k in 0..nf[2] {
                for j in 0..nf[1] {
                    for i in 0..nf[0] {
                        let x = face_centre(grid, a, [i, j, k]);
                        let (lev, b) = nearest(&bodies, x, two_d);
                        let f = i + nf[0] * (j + nf[1] * k);
                        let (ins, own) = match a {
                            0 => (&mut inside.x, &mut owner.x),
                            1 => (&mut inside.y, &mut owner.y),
                            _ => (&mut inside.z, &mut owner.z),
                        };
                        if lev < 0.0 {
                            ins[f] = 1.0;
                        }
                        own[f] = b as f64;
                    }
                }
            }
        }
        // surface pieces
        let mut pieces = Vec::new();
        for k in 0..grid.nz {
            for j in 0..grid.ny {
                for i in 0..grid.nx {
                    let id = grid.c(i, j, k);
                    let mut s = [0.0; 3];
                    let area = if two_d { h } else { h * h };
                    for a in 0..dims {
                        let mut hi = [i, j, k];
                        hi[a] += 1;
                        let fo = |idx: [usize; 3]| {
                            let mut nf = n;
                            nf[a] += 1;
                            let f = idx[0] + nf[0] * (idx[1] + nf[1] * idx[2]);
                            match a {
                                0 => fractions.face.x[f],
                                1 => fractions.face.y[f],
                                _ => fractions.face.z[f],
                            }
                        };
                        s[a] = -(fo(hi) - fo([i, j, k])) * area;
                    }
                    let cs = fractions.cell[id];
                    let mag = s.iter().map(|v| v * v).sum::<f64>().sqrt();
                    if cs <= 0.0 || mag < 1e-12 * area {
                        continue;
                    }
                    let lo = [
                        grid.origin[0] + i as f64 * h,
                        grid.origin[1] + j as f64 * h,
                        grid.origin[2] + k as f64 * h,
                    ];
                    let c = [
                        lo[0] + 0.5 * h,
                        lo[1] + 0.5 * h,
                        if two_d { 0.0 } else { lo[2] + 0.5 * h },
                    ];
                    let (_, b) = nearest(&bodies, c, two_d);
                    let polygon = cut_polygon(&s, cs, lo, h, two_d);
                    let centroid = polygon_centroid(&polygon, c);
                    pieces.push(Piece {
                        cell: id,
                        body: b,
                        area: s,
                        centroid,
                        polygon,
                    });
                }
            }
        }
        let mut e = Self {
            bodies,
            fractions,
            pieces,
            inside,
            owner,
            crossing_index: [Vec::new(), Vec::new(), Vec::new()],
            crossings: Vec::new(),
            contact_angle: Vec::new(),
            wetting: crate::wetting::WettingBand::default(),
            near_solid: Vec::new(),
            grid: *grid,
        };
        e.near_solid = near_solid(grid, &e.fractions.cell, 2);
        e.contact_angle = vec![std::f64::consts::FRAC_PI_2; e.bodies.len()];
        e.wetting = crate::wetting::WettingBand::new(grid, &e);
        // Shortley-Weller crossings of every fluid face's stencil, found once.
        for a in 0..dims {
            let mut nf = n;
            nf[a] += 1;
            let mut index = vec![u32::MAX; nf[0] * nf[1] * nf[2]];
            for k in 0..nf[2] {
                for j in 0..nf[1] {
                    for i in 0..nf[0] {
                        let f = i + nf[0] * (j + nf[1] * k);
                        let ins = match a {
                            0 => e.inside.x[f],
                            1 => e.inside.y[f],
                            _ => e.inside.z[f],
                        };
                        if ins > 0.0 {
                            continue;
                        }
                        let x0 = face_centre(grid, a, [i, j, k]);
                        let mut entry = [(f64::NAN, 0usize); 6];
                        let mut any = false;
                        for b in 0..dims {
                            for (si, sgn) in [1.0f64, -1.0].into_iter().enumerate() {
                                let mut x1 = x0;
                                x1[b] += sgn * h;
                                if e.level(x1) < 0.0 {
                                    entry[2 * b + si] = e.crossing(x0, b, sgn);
                                    any = true;
                                }
                            }
                        }
                        if any {
                            index[f] = e.crossings.len() as u32;
                            e.crossings.push(entry);
                        }
                    }
                }
            }
            e.crossing_index[a] = index;
        }
        e
    }

    /// Diagonal weight of the Shortley-Weller Laplacian at face f of component a,
    /// sum over directions b of w_b 2 / (d+ + d-) (1/d+ + 1/d-), with d the distance
    /// to the neighbour or to the wall (w_b = `normal_weight` along a, 1 across; the
    /// stress form counts the normal direction twice); None where the face's stencil
    /// crosses no surface. Grows as 1 / (theta h^2) next to a wall, which a Jacobi
    /// preconditioner with the regular diagonal would miss.
    pub(crate) fn wall_diagonal(&self, a: usize, f: usize, normal_weight: f64) -> Option<f64> {
        let slot = self.crossing_index[a][f];
        if slot == u32::MAX {
            return None;
        }
        let cross = &self.crossings[slot as usize];
        let h = self.grid.h;
        let dims = if self.grid.is_2d() { 2 } else { 3 };
        let mut sum = 0.0;
        for b in 0..dims {
            let d = |si: usize| {
                let theta = cross[2 * b + si].0;
                if theta.is_finite() {
                    theta * h
                } else {
                    h
                }
            };
            let (dp, dm) = (d(0), d(1));
            let w = if b == a { normal_weight } else { 1.0 };
            sum += w * 2.0 / (dp + dm) * (1.0 / dp + 1.0 / dm);
        }
        Some(sum)
    }

    /// The union's level function at x.
    pub fn level(&self, x: [f64; 3]) -> f64 {
        nearest(&self.bodies, x, self.grid.is_2d()).0
    }

    /// Body index and level of the body nearest to (or containing) x.
    pub fn nearest(&self, x: [f64; 3]) -> (f64, usize) {
        nearest(&self.bodies, x, self.grid.is_2d())
    }

    /// Distance fraction theta in (0, 1] along the segment x0 -> x0 + s h e_b at which
    /// the surface is crossed (x0 in the fluid, the far end in a body), and that body.
    pub fn crossing(&self, x0: [f64; 3], b: usize, s: f64) -> (f64, usize) {
        let h = self.grid.h;
        let at = |t: f64| {
            let mut x = x0;
            x[b] += s * t * h;
            x
        };
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if self.level(at(mid)) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let theta = (0.5 * (lo + hi)).max(THETA_MIN);
        (theta, self.nearest(at(hi)).1)
    }

    /// Solid volume sum (1 - cs) h^d.
    pub fn solid_volume(&self) -> f64 {
        let hd = if self.grid.is_2d() {
            self.grid.h * self.grid.h
        } else {
            self.grid.h.powi(3)
        };
        self.fractions.cell.iter().map(|c| (1.0 - c) * hd).sum()
    }
}

/// Gaussian elimination with partial pivoting on a small dense system (None if
/// singular to 1e-12 of its largest entry).
fn solve_dense(mut m: Vec<Vec<f64>>, mut r: Vec<f64>) -> Option<Vec<f64>> {
    let n = r.len();
    let scale = m.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))?;
        if m[p][c].abs() <= 1e-12 * scale {
            return None;
        }
        m.swap(c, p);
        r.swap(c, p);
        let pivot = m[c].clone();
        for i in c + 1..n {
            let f = m[i][c] / pivot[c];
            for (mij, pj) in m[i].iter_mut().zip(&pivot).skip(c) {
                *mij -= f * pj;
            }
            r[i] -= f * r[c];
        }
    }
    let mut x = vec![0.0; n];
    for c in (0..n).rev() {
        let s: f64 = (c + 1..n).map(|j| m[c][j] * x[j]).sum();
        x[c] = (r[c] - s) / m[c][c];
    }
    Some(x)
}

/// (Bi/tri)linear interpolation at x of a field with `nf` values per axis whose
/// value i sits at origin + (i + off) h, clamped to the field's extent.
fn interpolate(g: &Grid, values: &[f64], nf: [usize; 3], off: [f64; 3], x: [f64; 3]) -> f64 {
    let dims = if g.is_2d() { 2 } else { 3 };
    let mut base = [0usize; 3];
    let mut w = [0.0; 3];
    for b in 0..dims {
        let s = ((x[b] - g.origin[b]) / g.h - off[b]).clamp(0.0, (nf[b] - 1) as f64);
        let i0 = (s.floor() as usize).min(nf[b].saturating_sub(2));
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
                idx[b] = (idx[b] + 1).min(nf[b] - 1);
            }
            wt *= if up { w[b] } else { 1.0 - w[b] };
        }
        v += wt * values[idx[0] + nf[0] * (idx[1] + nf[1] * idx[2])];
    }
    v
}

/// Centre of face idx of component a.
pub fn face_centre(g: &Grid, a: usize, idx: [usize; 3]) -> [f64; 3] {
    let mut x = [0.0; 3];
    for b in 0..3 {
        let off = if b == a { 0.0 } else { 0.5 };
        x[b] = g.origin[b] + (idx[b] as f64 + off) * g.h;
    }
    if g.is_2d() {
        x[2] = 0.0;
    }
    x
}

fn nearest(bodies: &[Body], x: [f64; 3], two_d: bool) -> (f64, usize) {
    let mut best = (f64::INFINITY, 0);
    for (i, b) in bodies.iter().enumerate() {
        let l = b.shape.level(x, two_d);
        if l < best.0 {
            best = (l, i);
        }
    }
    best
}

/// The polygon where the plane with normal along -S (out of the solid, into the
/// fluid) that leaves the fluid fraction cs cuts the cell [lo, lo + h]^d.
fn cut_polygon(s: &[f64; 3], cs: f64, lo: [f64; 3], h: f64, two_d: bool) -> Vec<[f64; 3]> {
    let dims = if two_d { 2 } else { 3 };
    // PLIC convention: the region n . x <= alpha is the "liquid" (here: the solid),
    // n pointing out of it, i.e. along -S... S points into the solid, so the solid's
    // outward normal is -S and the solid is where (-S) . x <= alpha.
    let n: Vec<f64> = (0..dims).map(|a| -s[a]).collect();
    let norm: f64 = n.iter().map(|v| v.abs()).sum();
    let n: Vec<f64> = n.iter().map(|v| v / norm).collect();
    let solid = (1.0 - cs).clamp(1e-12, 1.0 - 1e-12);
    let alpha = crate::plic::alpha(&n, solid);
    let mut pts: Vec<[f64; 3]> = Vec::new();
    // edges of the unit cell: vary one axis, the others at 0 or 1
    for a in 0..dims {
        let others: Vec<usize> = (0..dims).filter(|&b| b != a).collect();
        for m in 0..(1usize << others.len()) {
            let mut p = [0.0; 3];
            for (bit, &b) in others.iter().enumerate() {
                p[b] = if m & (1 << bit) != 0 { 1.0 } else { 0.0 };
            }
            if n[a].abs() < 1e-14 {
                continue;
            }
            let rest: f64 = others.iter().map(|&b| n[b] * p[b]).sum();
            let t = (alpha - rest) / n[a];
            if (-1e-12..=1.0 + 1e-12).contains(&t) {
                p[a] = t.clamp(0.0, 1.0);
                let q = [
                    lo[0] + p[0] * h,
                    lo[1] + p[1] * h,
                    if two_d { 0.0 } else { lo[2] + p[2] * h },
                ];
                if !pts
                    .iter()
                    .any(|r| (0..3).all(|i| (r[i] - q[i]).abs() < 1e-12 * h))
                {
                    pts.push(q);
                }
            }
        }
    }
    if dims == 3 && pts.len() > 2 {
        // order around the centre in the plane
        let c = pts
            .iter()
            .fold([0.0; 3], |m, p| [m[0] + p[0], m[1] + p[1], m[2] + p[2]]);
        let c = c.map(|v| v / pts.len() as f64);
        let nn = [n[0], n[1], n[2]];
        let u = {
            let d = [pts[0][0] - c[0], pts[0][1] - c[1], pts[0][2] - c[2]];
            let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-300);
            d.map(|v| v / l)
        };
        let w = [
            nn[1] * u[2] - nn[2] * u[1],
            nn[2] * u[0] - nn[0] * u[2],
            nn[0] * u[1] - nn[1] * u[0],
        ];
        pts.sort_by(|p, q| {
            let ang = |r: &[f64; 3]| {
                let d = [r[0] - c[0], r[1] - c[1], r[2] - c[2]];
                (d[0] * w[0] + d[1] * w[1] + d[2] * w[2])
                    .atan2(d[0] * u[0] + d[1] * u[1] + d[2] * u[2])
            };
            ang(p).total_cmp(&ang(q))
        });
    }
    pts
}

/// Area centroid of a planar polygon (segment midpoint in 2-D), or `fallback`.
fn polygon_centroid(p: &[[f64; 3]], fallback: [f64; 3]) -> [f64; 3] {
    match p.len() {
        0 => fallback,
        1 => p[0],
        2 => [
            0.5 * (p[0][0] + p[1][0]),
            0.5 * (p[0][1] + p[1][1]),
            0.5 * (p[0][2] + p[1][2]),
        ],
        _ => {
            let o = p[0];
            let (mut acc, mut wsum) = ([0.0; 3], 0.0);
            for i in 1..p.len() - 1 {
                let (a, b) = (p[i], p[i + 1]);
                let e1 = [a[0] - o[0], a[1] - o[1], a[2] - o[2]];
                let e2 = [b[0] - o[0], b[1] - o[1], b[2] - o[2]];
                let cr = [
                    e1[1] * e2[2] - e1[2] * e2[1],
                    e1[2] * e2[0] - e1[0] * e2[2],
                    e1[0] * e2[1] - e1[1] * e2[0],
                ];
                let w = (cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]).sqrt();
                for q in 0..3 {
                    acc[q] += w * (o[q] + a[q] + b[q]) / 3.0;
                }
                wsum += w;
            }
            if wsum > 0.0 {
                acc.map(|v| v / wsum)
            } else {
                fallback
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contact_line_band_reaches_two_cells_from_a_solid() {
        // a floor filling rows 0..=2 and a third of row 3 on a 16 x 16 grid: rows 0-5
        // lie within two cells of a cell that is not all fluid, rows 6 and up do not
        let g = Grid::new_2d(16, 16, 1.0 / 16.0);
        let floor = Shape::Box {
            lo: [-1.0, -1.0, -1.0],
            hi: [2.0, 3.33 / 16.0, 1.0],
        };
        let e = Embedded::new(
            &g,
            vec![Body {
                shape: floor,
                velocity: [0.0; 3],
            }],
            4,
        );
        for j in 0..16 {
            for i in 0..16 {
                assert_eq!(e.near_solid[g.c(i, j, 0)], j <= 5, "cell ({i}, {j})");
            }
        }
    }

    #[test]
    fn pieces_of_a_sphere_close_and_sum_to_its_area() {
        let g = Grid::new_3d(24, 24, 24, 1.0 / 24.0);
        let r = 0.3;
        let e = Embedded::new(
            &g,
            vec![Body {
                shape: Shape::Sphere {
                    centre: [0.5, 0.5, 0.5],
                    radius: r,
                },
                velocity: [0.0; 3],
            }],
            5,
        );
        let mut net = [0.0f64; 3];
        let mut area = 0.0;
        for p in &e.pieces {
            for (n, a) in net.iter_mut().zip(p.area) {
                *n += a;
            }
            area += p.area.iter().map(|v| v * v).sum::<f64>().sqrt();
            // the centroids lie on the sphere to the plane-fit error
            let d = ((p.centroid[0] - 0.5).powi(2)
                + (p.centroid[1] - 0.5).powi(2)
                + (p.centroid[2] - 0.5).powi(2))
            .sqrt();
            assert!((d - r).abs() < 0.02 * g.h, "centroid at {d}");
            // area vectors point into the sphere (towards its centre)
            let dot: f64 = (0..3).map(|a| p.area[a] * (0.5 - p.centroid[a])).sum();
            assert!(dot > 0.0);
        }
        for v in net {
            assert!(v.abs() < 1e-12, "net area {net:?}");
        }
        let exact = 4.0 * std::f64::consts::PI * r * r;
        assert!((area - exact).abs() / exact < 5e-3, "{area} vs {exact}");
    }
}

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

impl crate::ns::Solver {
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
        e.pieces
            .iter()
            .map(|p| self.piece_pressure(p, &active))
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
    pub(crate) fn active_cells(&self) -> Vec<bool> {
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
                        && self.bc[2 * a + side] != crate::bc::Bc::Periodic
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
    /// ([`Self::probe_pressure`]), or where those do not fit in the fluid from a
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
    /// value probed along the surface normal ([`Self::probe_pressure`]); elsewhere,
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
                    if let Some(v) = self.probe_pressure(xs, nrm, &active) {
                        return Some(v);
                    }
                }
            }
        }
        self.pressure_fit(g.c(q[0], q[1], q[2]), x, &active)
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
        let basis = |x: [f64; 3]| -> Vec<f64> {
            let mut b = vec![1.0];
            b.extend_from_slice(&x[..dims]);
            if quadratic {
                for i in 0..dims {
                    for j in i..dims {
                        b.push(x[i] * x[j]);
                    }
                }
            }
            b
        };
        let m_len = basis([0.0; 3]).len();
        let mut m = vec![vec![0.0f64; m_len]; m_len];
        let mut r = vec![0.0f64; m_len];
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
                    let phi = basis(x);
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
        solve_dense(m, r).map(|c| c[0])
    }

    /// Wall-normal derivative of each velocity component at a surface piece: the
    /// fluid faces of that component within two cells of the piece, at distance d
    /// (the body's level function) in (0, 3h], fitted by least squares to
    /// u - u_wall = c1 d + c2 d^2 + c3 d^3; du/dn = c1. (A polynomial in the wall
    /// distance, third order for the normal profile; the tangential variation
    /// averages out over the neighbourhood to first order.)
    fn wall_gradient(&self, e: &Embedded, p: &Piece) -> [f64; 3] {
        let g = self.grid;
        let dims = if g.is_2d() { 2 } else { 3 };
        let n = [g.nx, g.ny, g.nz];
        let id = p.cell;
        let idx = [id % n[0], (id / n[0]) % n[1], id / (n[0] * n[1])];
        let wall = e.bodies[p.body].velocity;
        let two_d = g.is_2d();
        let mut out = [0.0; 3];
        for (a, oa) in out.iter_mut().enumerate().take(dims) {
            let mut nf = n;
            nf[a] += 1;
            let (comp, ins) = match a {
                0 => (&self.vel.x, &e.inside.x),
                1 => (&self.vel.y, &e.inside.y),
                _ => (&self.vel.z, &e.inside.z),
            };
            // normal equations of u - u_wall = sum_m c_m d^m, m = 1..=3
            let mut mat = [[0.0f64; 3]; 3];
            let mut rhs = [0.0f64; 3];
            let mut count = 0usize;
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
                        if ins[f] > 0.0 {
                            continue;
                        }
                        let x = face_centre(&g, a, q);
                        let d = e.bodies[p.body].shape.level(x, two_d) / g.h;
                        if d <= 0.0 || d > 3.0 {
                            continue;
                        }
                        let du = comp[f] - wall[a];
                        let phi = [d, d * d, d * d * d];
                        for r in 0..3 {
                            for c in 0..3 {
                                mat[r][c] += phi[r] * phi[c];
                            }
                            rhs[r] += phi[r] * du;
                        }
                        count += 1;
                    }
                }
            }
            *oa = if count >= 3 {
                solve_dense(mat.iter().map(|r| r.to_vec()).collect(), rhs.to_vec())
                    .map_or(0.0, |c| c[0] / g.h)
            } else if mat[0][0] > 0.0 {
                rhs[0] / mat[0][0] / g.h
            } else {
                0.0
            };
        }
        out
    }

    /// Forces on every embedded body (empty without bodies); moments about
    /// `reference`. Pressure: sum p_b S over the surface pieces, p_b extrapolated to
    /// the piece centroid; viscous: mu (du/dn) |S| with du/dn from
    /// [`Solver::wall_gradient`] (the traction of a rigid no-slip wall).
    pub fn body_forces(&self, reference: [f64; 3]) -> Vec<BodyForce> {
        let Some(e) = &self.embedded else {
            return Vec::new();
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
            Some(tp) => {
                let c = material[id].clamp(0.0, 1.0);
                c * tp.liquid.mu + (1.0 - c) * tp.gas.mu
            }
            None => self.fluid.mu,
        };
        for p in &e.pieces {
            let id = p.cell;
            let pb = self.piece_pressure(p, &active);
            let mag = p.area.iter().map(|v| v * v).sum::<f64>().sqrt();
            let dudn = self.wall_gradient(e, p);
            let mu = mu_at(id);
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
        out
    }
}

impl crate::ns::Solver {
    /// Pressure at a point by (bi/tri)linear interpolation of the cell values.
    pub fn pressure_interpolated(&self, x: [f64; 3]) -> f64 {
        let g = self.grid;
        interpolate(&g, &self.p, [g.nx, g.ny, g.nz], [0.5; 3], x)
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
    /// without the momentum flux in Stokes flow ([`crate::ns::Advection::None`]).
    pub fn control_volume_force(&self, lo: [f64; 3], hi: [f64; 3]) -> [f64; 3] {
        let g = self.grid;
        let dims = if g.is_2d() { 2 } else { 3 };
        let h = g.h;
        let (rho, mu) = (self.fluid.rho, self.fluid.mu);
        let snap = |x: f64, a: usize| ((x - g.origin[a]) / h).round() as isize;
        let ilo: Vec<isize> = (0..dims).map(|a| snap(lo[a], a)).collect();
        let ihi: Vec<isize> = (0..dims).map(|a| snap(hi[a], a)).collect();
        let area = if dims == 2 { h } else { h * h };
        let n = [g.nx, g.ny, g.nz];
        // Stokes flow carries no momentum flux.
        let convective = if self.advection == crate::ns::Advection::None {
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
