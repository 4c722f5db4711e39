//! Embedded solid bodies in the Cartesian grid: the geometry of the cut cells (face and
//! cell fractions, wall crossings for the no-slip stencil, surface pieces). The loads on
//! the bodies, which read the flow, are in [`crate::ns::loads`].
//!
//! **Fractions in the operators.** The bodies' union sets the face open fractions
//! ([`crate::bodies::shapes::fractions`]); every flux of the projection and of the volume of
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

use super::open_profile::OpenProfiles;
use super::Body;
use crate::bodies::shapes::{fractions, Shape, SolidFractions};
use crate::grid::Grid;

/// Smallest wall distance used by the no-slip stencil, in cells.
pub const THETA_MIN: f64 = 1e-3;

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
    /// Per axis and face: the body whose inside holds the face's centre (None for a
    /// face in the fluid). Such faces are prescribed, not unknowns.
    pub inside: [Vec<Option<u32>>; 3],
    /// Per component and face: index into `crossings`, or u32::MAX where the face's
    /// stencil does not cross a surface (or the face is inside a body).
    pub(crate) crossing_index: [Vec<u32>; 3],
    /// For each crossing face, per (direction b, side +/-): (theta, body), theta NaN
    /// where that neighbour is in the fluid.
    pub(crate) crossings: Vec<[(f64, usize); 6]>,
    /// Contact angle of each body \[rad\], measured through the liquid (pi/2 by
    /// default); used by two-phase runs ([`crate::interface::wetting`]). Set through
    /// [`crate::ns::Solver::set_body_contact_angle`].
    pub contact_angle: Vec<f64>,
    /// The cells whose solid parts carry the contact angle.
    pub(crate) wetting: crate::bodies::wetting_band::WettingBand,
    /// Cells within two cells (in every direction) of a cell that is not all fluid:
    /// where contact lines live. The surface-tension face curvatures are not
    /// c (1 - c)-weighted there ([`crate::interface::tension::face_force`]).
    pub(crate) near_solid: Vec<bool>,
    /// Where in each cut cell its open volume lies.
    pub(crate) open_profiles: OpenProfiles,
    /// Per surface piece and velocity component: the fluid faces that the wall
    /// gradient's fit reads and their distances from the piece's body in cells
    /// (`Solver::body_forces`); found on first use, fixed with the geometry.
    pub(crate) wall_fit: std::sync::OnceLock<Vec<WallFit>>,
    grid: Grid,
}

/// One surface piece's wall-gradient fit: per velocity component, (face, wall
/// distance / h) of the faces it uses, in the order of the fit's sums.
pub(crate) type WallFit = [Vec<(u32, f64)>; 3];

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
    /// Whether face f normal to axis a has its centre inside a body.
    #[inline]
    pub fn is_inside(&self, a: usize, f: usize) -> bool {
        self.inside[a].get(f).is_some_and(|o| o.is_some())
    }

    /// Geometry of `bodies` on `grid`, fractions with `depth` subdivision levels.
    pub fn new(grid: &Grid, bodies: Vec<Body>, depth: usize) -> Self {
        let union = Shape::Union(bodies.iter().map(|b| b.shape.clone()).collect());
        let fractions = fractions(grid, &union, depth);
        let two_d = grid.is_2d();
        let dims = if two_d { 2 } else { 3 };
        let h = grid.h;
        let n = [grid.nx, grid.ny, grid.nz];
        let mut inside: [Vec<Option<u32>>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        for (a, ins) in inside.iter_mut().enumerate().take(dims) {
            let mut nf = n;
            nf[a] += 1;
            ins.resize(nf[0] * nf[1] * nf[2], None);
            for k in 0..nf[2] {
                for j in 0..nf[1] {
                    for i in 0..nf[0] {
                        let x = face_centre(grid, a, [i, j, k]);
                        let (lev, b) = super::nearest(&bodies, x, two_d);
                        if lev < 0.0 {
                            ins[i + nf[0] * (j + nf[1] * k)] = Some(b as u32);
                        }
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
                    let (_, b) = super::nearest(&bodies, c, two_d);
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
        let open_profiles = OpenProfiles::new(grid, &fractions.cell, |x| {
            super::nearest(&bodies, x, two_d).0
        });
        let mut e = Self {
            bodies,
            fractions,
            pieces,
            inside,
            crossing_index: [Vec::new(), Vec::new(), Vec::new()],
            crossings: Vec::new(),
            contact_angle: Vec::new(),
            wetting: crate::bodies::wetting_band::WettingBand::default(),
            near_solid: Vec::new(),
            open_profiles,
            wall_fit: std::sync::OnceLock::new(),
            grid: *grid,
        };
        e.near_solid = near_solid(grid, &e.fractions.cell, 2);
        e.contact_angle = vec![std::f64::consts::FRAC_PI_2; e.bodies.len()];
        e.wetting =
            crate::bodies::wetting_band::WettingBand::new(grid, &e.bodies, &e.fractions.cell);
        // Shortley-Weller crossings of every fluid face's stencil, found once.
        for a in 0..dims {
            let mut nf = n;
            nf[a] += 1;
            let mut index = vec![u32::MAX; nf[0] * nf[1] * nf[2]];
            for k in 0..nf[2] {
                for j in 0..nf[1] {
                    for i in 0..nf[0] {
                        let f = i + nf[0] * (j + nf[1] * k);
                        if e.inside[a][f].is_some() {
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

    /// [`OpenProfiles::height`] of cut cell `id`.
    pub fn open_height(&self, id: usize, axis: usize, from_low: bool, m: f64) -> Option<f64> {
        self.open_profiles.height(id, axis, from_low, m)
    }

    /// [`OpenProfiles::fraction_below`] of cut cell `id`.
    pub fn open_fraction_below(&self, id: usize, axis: usize, level: f64) -> Option<f64> {
        self.open_profiles.fraction_below(id, axis, level)
    }

    /// The union's level function at x.
    pub fn level(&self, x: [f64; 3]) -> f64 {
        super::nearest(&self.bodies, x, self.grid.is_2d()).0
    }

    /// Body index and level of the body nearest to (or containing) x.
    pub fn nearest(&self, x: [f64; 3]) -> (f64, usize) {
        super::nearest(&self.bodies, x, self.grid.is_2d())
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

/// Gaussian elimination with partial pivoting on the leading n x n block of a small
/// dense system held in fixed arrays (no allocation: the body loads solve one per
/// surface piece). None if singular to 1e-12 of its largest entry.
pub(crate) fn solve_dense<const N: usize>(
    mut m: [[f64; N]; N],
    mut r: [f64; N],
    n: usize,
) -> Option<[f64; N]> {
    assert!(n <= N, "system of {n} unknowns in a {N} x {N} block");
    let scale = m[..n]
        .iter()
        .flat_map(|row| &row[..n])
        .fold(0.0f64, |a, v| a.max(v.abs()));
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))?;
        if m[p][c].abs() <= 1e-12 * scale {
            return None;
        }
        m.swap(c, p);
        r.swap(c, p);
        let pivot = m[c];
        for i in c + 1..n {
            let f = m[i][c] / pivot[c];
            for (mij, pj) in m[i][..n].iter_mut().zip(&pivot[..n]).skip(c) {
                *mij -= f * pj;
            }
            r[i] -= f * r[c];
        }
    }
    let mut x = [0.0; N];
    for c in (0..n).rev() {
        let s: f64 = (c + 1..n).map(|j| m[c][j] * x[j]).sum();
        x[c] = (r[c] - s) / m[c][c];
    }
    Some(x)
}

/// (Bi/tri)linear interpolation at x of a field with `nf` values per axis whose
/// value i sits at origin + (i + off) h, clamped to the field's extent.
pub(crate) fn interpolate(
    g: &Grid,
    values: &[f64],
    nf: [usize; 3],
    off: [f64; 3],
    x: [f64; 3],
) -> f64 {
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
    let alpha = crate::grid::plic::alpha(&n, solid);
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
