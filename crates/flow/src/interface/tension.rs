//! Surface tension: interface curvature from height functions and the balanced-force
//! surface-tension term (Popinet, J. Comput. Phys. 228, 2009; Cummins, Francois &
//! Kothe, Comput. Struct. 83, 2005).
//!
//! **Heights.** Around a cell, take the axis d along which the interface normal
//! (-grad c, Youngs) is largest and sum c over columns along d,
//!
//!   H(t) = h sum_s c(i + s e_d + t),   t a transverse offset in {-1, 0, 1}^{d-1},
//!
//! where each column runs from the centre row towards the liquid until the first full
//! cell (c > 1 - 1e-6) and towards the gas until the first empty one (c < 1e-6), at
//! most 7 cells each way, so that it crosses the interface once; H is referred to the
//! centre row (the liquid depth from the full cell minus the steps to it). The walk,
//! rather than a fixed 7-cell column, lets a height be taken next to a wall or another
//! interface, and along the long corner columns of diagonal normals in 3-D. With H_x, H_xx, ... central differences
//! over the offsets, the curvature (positive for a liquid drop) is
//!
//!   2-D: kappa = -H_xx / (1 + H_x^2)^{3/2},
//!   3-D: kappa = -(H_xx (1 + H_y^2) + H_yy (1 + H_x^2) - 2 H_xy H_x H_y)
//!                / (1 + H_x^2 + H_y^2)^{3/2},
//!
//! the same expression whichever end is liquid (H changes sign with the orientation
//! and only its second derivatives enter linearly). The heights converge at second
//! order in h.
//!
//! **Fall-backs**, in order: the other axes (by decreasing normal component); for a
//! full or empty cell, none (its faces take the interfacial neighbour's curvature);
//! the mean of the height-function curvatures of the neighbours in the 3^d block, or
//! in 3-D in the 5^d block when the 3^d one has none;
//! the divergence of the normal of a (1-2-1)-smoothed fraction (first order, rare).
//! Which one each cell used is counted in [`CurvatureStats`].
//!
//! **Balanced force.** On a face between cells L and R the force per volume is
//!
//!   f = sigma kappa_f (c_R - c_L) / h,
//!
//! the same discrete gradient as the pressure's, so a uniform curvature is balanced
//! exactly by a pressure jump sigma kappa and the fluid stays at rest. kappa_f is the
//! mean of the two cells' curvatures weighted by c (1 - c) where both have one (the
//! plain mean if both are full or empty), else the one that has. The weight lets the
//! cell that holds more of the interface speak for the face: a cell the interface
//! barely clips (c ~ 1e-4), or a full or empty cell, has a height stencil that sits off
//! the interface and a curvature 0.1-1 % off; averaged in with equal weight it drove a
//! slow drift of liquid that kept the 3-D static drop's currents at 1e-5 after
//! t = D^2 / mu (5e-7 with the weights, D/h = 25.6). Basilisk keeps curvatures in
//! interfacial cells only, the limit of this weight. The caller turns the weights off
//! (`weighted`) within two cells of an embedded solid: at a contact line the curvature
//! that drives the line toward its angle sits in nearly empty or full cells, and
//! weighting it away pinned a 60 degree drop on an embedded plane at 32.5 degrees (from
//! 30; weights off in the band only, as off everywhere: 60.2). On domain walls the
//! ghost rows lie outside the grid and the weights do no such harm (contact-angle
//! case).
//!
//! Boundary ghosts mirror the fraction (a 90 degree contact angle on walls and
//! symmetry planes), wrap on periodic sides, or, on a wall with another contact
//! angle, continue the wall row's interface at that angle (see
//! `Fractions::contact_ghost`).

use crate::grid::bc::Bc;
use crate::grid::Grid;
use rayon::prelude::*;

/// Fractions within this of 0 or 1 count as empty or full.
const PURE: f64 = 1e-6;

/// Longest half-length of a height column (cells each side of the centre).
const MAX_HALF: usize = 7;

/// How the curvature of each cell was obtained.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CurvatureStats {
    /// Cells whose curvature came from heights along the main axis.
    pub heights: usize,
    /// Cells that used heights along another axis.
    pub other_axis: usize,
    /// Cells that took the mean of their neighbours' height curvatures.
    pub averaged: usize,
    /// Cells that fell back to the divergence of the smoothed normal.
    pub smoothed: usize,
}

/// Curvature per cell (0 where none is needed) and how it was obtained.
#[derive(Debug, Clone, Default)]
pub struct Curvature {
    /// Curvature [1/length], positive for a liquid drop; defined where `has` is true.
    pub kappa: Vec<f64>,
    /// Cells that carry a curvature: interfacial cells and cells next to a jump in c.
    pub has: Vec<bool>,
    /// Method counts.
    pub stats: CurvatureStats,
}

pub(crate) use super::fractions::{Fractions, InBodies};

fn dims(g: &Grid) -> usize {
    if g.is_2d() {
        2
    } else {
        3
    }
}

/// Youngs gradient of c at a cell: central differences across the 3^d block,
/// weighted (1, 2, 1) in the tangential directions (the normal is its negative).
pub(crate) fn gradient(f: &Fractions, i: [isize; 3], d: usize) -> [f64; 3] {
    let mut gr = [0.0; 3];
    let zr: &[isize] = if d == 3 { &[-1, 0, 1] } else { &[0] };
    for &dz in zr {
        for dy in -1isize..=1 {
            for dx in -1isize..=1 {
                let o = [dx, dy, dz];
                let c = f.at([i[0] + dx, i[1] + dy, i[2] + dz]);
                for a in 0..d {
                    if o[a] == 0 {
                        continue;
                    }
                    let w: f64 = (0..d)
                        .filter(|&b| b != a)
                        .map(|b| if o[b] == 0 { 2.0 } else { 1.0 })
                        .product();
                    gr[a] += o[a] as f64 * w * c;
                }
            }
        }
    }
    gr
}

/// Curvature from heights along axis `d` at cell i, or None if a column fails.
fn height_curvature(
    f: &Fractions,
    i: [isize; 3],
    axis: usize,
    grad: [f64; 3],
    dim: usize,
) -> Option<f64> {
    // liquid at the low end when c decreases along +axis
    let liquid_low = grad[axis] < 0.0;
    let (tang_at, nt) = crate::grid::other_axes(axis, |t| t < dim);
    let tang = &tang_at[..nt];
    let mut heights = [[0.0f64; 3]; 3];
    let range = [-1isize, 0, 1];
    let r2: &[isize] = if tang.len() == 2 { &range } else { &[0] };
    for &o1 in &range {
        for &o2 in r2 {
            let mut base = i;
            base[tang[0]] += o1;
            if tang.len() == 2 {
                base[tang[1]] += o2;
            }
            // Walk from the centre row towards the liquid until a full cell (L1
            // steps) and towards the gas until an empty one (L2), at most MAX_HALF
            // each way. The liquid depth measured from the full cell's far side is
            // sum(c) over the walk; referred to the centre row it is sum - L1 (the
            // cells beyond the walk are full on one side, empty on the other).
            let at = |t: isize| {
                let mut q = base;
                q[axis] += if liquid_low { -t } else { t };
                f.at(q)
            };
            let l1 = (0..=MAX_HALF as isize).find(|&t| at(t) >= 1.0 - PURE)?;
            let l2 = (0..=MAX_HALF as isize).find(|&t| at(-t) <= PURE)?;
            // a column through wholly solid cells beyond the wetting band would sum
            // fractions that continue nothing (a body's far interior): no heights
            let cell = |t: isize| {
                let mut q = base;
                q[axis] += if liquid_low { -t } else { t };
                q
            };
            if !(-l2..=l1).all(|t| f.is_defined(cell(t))) {
                return None;
            }
            let sum: f64 = (-l2..=l1).map(at).sum();
            heights[(o1 + 1) as usize][(o2 + 1) as usize] = sum - l1 as f64;
        }
    }
    // heights in units of h; derivatives are then dimensionless per h
    if tang.len() == 1 {
        let hm = heights[0][1];
        let h0 = heights[1][1];
        let hp = heights[2][1];
        let hx = 0.5 * (hp - hm);
        let hxx = hp - 2.0 * h0 + hm;
        Some(-hxx / (1.0 + hx * hx).powf(1.5))
    } else {
        let hh = |a: isize, b: isize| heights[(a + 1) as usize][(b + 1) as usize];
        let hx = 0.5 * (hh(1, 0) - hh(-1, 0));
        let hy = 0.5 * (hh(0, 1) - hh(0, -1));
        let hxx = hh(1, 0) - 2.0 * hh(0, 0) + hh(-1, 0);
        let hyy = hh(0, 1) - 2.0 * hh(0, 0) + hh(0, -1);
        let hxy = 0.25 * (hh(1, 1) - hh(1, -1) - hh(-1, 1) + hh(-1, -1));
        let num = hxx * (1.0 + hy * hy) + hyy * (1.0 + hx * hx) - 2.0 * hxy * hx * hy;
        Some(-num / (1.0 + hx * hx + hy * hy).powf(1.5))
    }
}

/// Cells that need a curvature: 0 < c < 1, or a face neighbour with a different c.
fn needs_curvature(f: &Fractions, i: [isize; 3], dim: usize) -> bool {
    let c = f.at(i);
    if c > PURE && c < 1.0 - PURE {
        return true;
    }
    (0..dim).any(|a| {
        [-1isize, 1].iter().any(|&s| {
            let mut q = i;
            q[a] += s;
            (f.at(q) - c).abs() > PURE
        })
    })
}

/// Height-function curvature of every cell that needs one (90 degree contact angle
/// on walls).
pub fn curvature(g: &Grid, bc: &[Bc; 6], c: &[f64]) -> Curvature {
    curvature_with_contact(g, bc, &[std::f64::consts::FRAC_PI_2; 6], c)
}

/// Height-function curvature with contact angles `theta` \[rad\] on the wall sides.
pub fn curvature_with_contact(g: &Grid, bc: &[Bc; 6], theta: &[f64; 6], c: &[f64]) -> Curvature {
    let mut out = Curvature {
        kappa: Vec::new(),
        has: Vec::new(),
        stats: CurvatureStats::default(),
    };
    curvature_into(
        g,
        bc,
        theta,
        c,
        None,
        &mut out,
        &mut CurvatureScratch::default(),
    );
    out
}

/// The height-function pass's own vectors, kept between steps by the caller of
/// [`curvature_into`].
#[derive(Debug, Default)]
pub(crate) struct CurvatureScratch {
    /// Curvatures before the fall-backs.
    heights: Vec<f64>,
    /// Cells whose curvature came from heights.
    hf: Vec<bool>,
    /// Height curvature (per h; NaN: none) of the wetting band's continued cells
    /// beyond the sides that the fall-back's means reach ([`InBodies::near`]), stored as
    /// `Vof::outside`.
    beyond: Vec<f64>,
}

/// [`curvature_with_contact`] into `out`'s storage (no allocation once it has held
/// a grid of this size: the two-phase step computes it every step).
pub(crate) fn curvature_into(
    g: &Grid,
    bc: &[Bc; 6],
    theta: &[f64; 6],
    c: &[f64],
    bodies: Option<InBodies<'_>>,
    out_curv: &mut Curvature,
    sc: &mut CurvatureScratch,
) {
    let f = Fractions::with_contact(*g, bc, theta, c).in_bodies(bodies);
    let dim = dims(g);
    let n = g.cells();
    let reset = |v: &mut Vec<f64>| {
        v.clear();
        v.resize(n, 0.0);
    };
    let reset_flags = |v: &mut Vec<bool>| {
        v.clear();
        v.resize(n, false);
    };
    let kappa = &mut sc.heights;
    reset(kappa);
    let has = &mut out_curv.has;
    reset_flags(has);
    let hf = &mut sc.hf;
    reset_flags(hf);
    let idx_of = |id: usize| -> [isize; 3] {
        let i = id % g.nx;
        let j = (id / g.nx) % g.ny;
        let k = id / (g.nx * g.ny);
        [i as isize, j as isize, k as isize]
    };
    // cells are independent in both passes: row blocks in parallel, the counts summed
    // (integers: the same on any number of threads)
    let chunk = crate::solve::par::min_rows(g.nx) * g.nx;
    let (heights, other_axis) = kappa
        .par_chunks_mut(chunk)
        .zip(has.par_chunks_mut(chunk))
        .zip(hf.par_chunks_mut(chunk))
        .enumerate()
        .map(|(b, ((kappa, has), hf))| {
            let mut counts = (0usize, 0usize);
            for (o, ((kappa, has), hf)) in kappa.iter_mut().zip(has).zip(hf).enumerate() {
                let i = idx_of(b * chunk + o);
                if !needs_curvature(&f, i, dim) {
                    continue;
                }
                *has = true;
                if let Some((k, rank)) = heights_any_axis(&f, i, dim) {
                    *kappa = k / g.h;
                    *hf = true;
                    if rank == 0 {
                        counts.0 += 1;
                    } else {
                        counts.1 += 1;
                    }
                }
            }
            counts
        })
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    // Fall-backs for cells without heights.
    let out = &mut out_curv.kappa;
    out.clear();
    out.extend_from_slice(kappa);
    // the continued band's curvatures beyond the sides, once (the means below read them
    // as a grid holding those cells would)
    if let Some(b) = bodies {
        let len = crate::bodies::wetting_band::beyond_len(g);
        if sc.beyond.len() != len {
            sc.beyond.clear();
            sc.beyond.resize(len, f64::NAN);
        }
        for &q in b.near {
            let k = (f.in_continued_band(q) && needs_curvature(&f, q, dim))
                .then(|| heights_any_axis(&f, q, dim))
                .flatten()
                .map_or(f64::NAN, |(k, _)| k / g.h);
            if let Some(i) = crate::bodies::wetting_band::beyond_index(g, q) {
                sc.beyond[i] = k;
            }
        }
    }
    let beyond = &sc.beyond;
    let (kappa, hf) = (&*kappa, &*hf);
    let (averaged, smoothed) = out
        .par_chunks_mut(chunk)
        .zip(has.par_chunks_mut(chunk))
        .enumerate()
        .map(|(b, (out, has))| {
            let mut counts = (0usize, 0usize);
            for (o, (out, has)) in out.iter_mut().zip(has).enumerate() {
                let id = b * chunk + o;
                if !*has || hf[id] {
                    continue;
                }
                let i = idx_of(id);
                let ci = c[id];
                if ci <= PURE || ci >= 1.0 - PURE {
                    // A full or empty cell next to the interface without heights of its
                    // own leaves its faces to the interfacial neighbour's curvature.
                    *has = false;
                    continue;
                }
                // the mean over the 3^d block, or (3-D only) over the 5^d block if that
                // has none: in 2-D the wider block reached across embedded walls into
                // cells of ghost liquid and moved a 120 degree contact angle to 150
                let (mut sum, mut cnt) = (0.0, 0usize);
                let reach = if dim == 3 { 2 } else { 1 };
                for r in 1isize..=reach {
                    let zr = if dim == 3 { -r..=r } else { 0..=0 };
                    for dz in zr {
                        for dy in -r..=r {
                            for dx in -r..=r {
                                let q = [i[0] + dx, i[1] + dy, i[2] + dz];
                                if q.iter()
                                    .zip([g.nx, g.ny, g.nz])
                                    .any(|(&x, m)| x < 0 || x >= m as isize)
                                {
                                    // beyond a wall side in a body: the band's continued
                                    // cells count as a grid holding them would count
                                    // them (the mean must not depend on the margin)
                                    let k = crate::bodies::wetting_band::beyond_index(g, q)
                                        .and_then(|i| beyond.get(i))
                                        .filter(|k| !k.is_nan());
                                    if let Some(k) = k {
                                        sum += k;
                                        cnt += 1;
                                    }
                                    continue;
                                }
                                let qi = g.c(q[0] as usize, q[1] as usize, q[2] as usize);
                                if hf[qi] {
                                    sum += kappa[qi];
                                    cnt += 1;
                                }
                            }
                        }
                    }
                    if cnt > 0 {
                        break;
                    }
                }
                if cnt > 0 {
                    *out = sum / cnt as f64;
                    counts.0 += 1;
                } else {
                    *out = smoothed_curvature(&f, i, dim) / g.h;
                    counts.1 += 1;
                }
            }
            counts
        })
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    out_curv.stats = CurvatureStats {
        heights,
        other_axis,
        averaged,
        smoothed,
    };
}

/// Height-function curvature (per h) at cell i along the axis of the largest
/// gradient, or the next ones if its columns fail, with the rank of the axis used.
fn heights_any_axis(f: &Fractions, i: [isize; 3], dim: usize) -> Option<(f64, usize)> {
    let grad = gradient(f, i, dim);
    let mut axes_at = [0usize, 1, 2];
    let axes = &mut axes_at[..dim];
    axes.sort_by(|&a, &b| grad[b].abs().total_cmp(&grad[a].abs()));
    axes.iter()
        .enumerate()
        .filter(|&(_, &ax)| grad[ax] != 0.0)
        .find_map(|(rank, &ax)| height_curvature(f, i, ax, grad, dim).map(|k| (k, rank)))
}

/// -div(grad c~ / |grad c~|) of the (1-2-1)-smoothed fraction c~, per h.
fn smoothed_curvature(f: &Fractions, i: [isize; 3], dim: usize) -> f64 {
    let smooth_at = |q: [isize; 3]| -> f64 {
        let mut s = 0.0;
        let mut w = 0.0;
        let zr: &[isize] = if dim == 3 { &[-1, 0, 1] } else { &[0] };
        for &dz in zr {
            for dy in -1isize..=1 {
                for dx in -1isize..=1 {
                    let wt = [dx, dy, dz]
                        .iter()
                        .take(dim)
                        .map(|&d| if d == 0 { 2.0 } else { 1.0 })
                        .product::<f64>();
                    s += wt * f.at([q[0] + dx, q[1] + dy, q[2] + dz]);
                    w += wt;
                }
            }
        }
        s / w
    };
    // the normals below read c~ at the 19 cells of the 3^d block that differ from i in
    // at most two indices, most of them several times: each is smoothed once
    let mut cache = [f64::NAN; 27];
    let mut smooth = |q: [isize; 3]| -> f64 {
        let slot = (q[0] - i[0] + 1) + 3 * (q[1] - i[1] + 1) + 9 * (q[2] - i[2] + 1);
        let v = &mut cache[slot as usize];
        if v.is_nan() {
            *v = smooth_at(q);
        }
        *v
    };
    // unit normal on the faces of cell i, then its divergence
    let mut div = 0.0;
    for a in 0..dim {
        for side in [-1isize, 1] {
            let mut q = i;
            q[a] += side;
            let mut nrm = [0.0; 3];
            let (lo, hi) = if side > 0 { (i, q) } else { (q, i) };
            nrm[a] = smooth(hi) - smooth(lo);
            for (b, nb) in nrm.iter_mut().enumerate().take(dim) {
                if b == a {
                    continue;
                }
                let mut acc = 0.0;
                for base in [lo, hi] {
                    let mut p = base;
                    let mut m = base;
                    p[b] += 1;
                    m[b] -= 1;
                    acc += 0.25 * (smooth(p) - smooth(m));
                }
                *nb = acc;
            }
            let mag = nrm.iter().map(|x| x * x).sum::<f64>().sqrt();
            if mag > 0.0 {
                div += side as f64 * nrm[a] / mag;
            }
        }
    }
    -div
}

/// Surface-tension force per unit volume on face (a, idx) between cells lo and hi
/// (balanced-force form): sigma kappa_f (c_hi - c_lo) / h.
pub fn face_force(
    sigma: f64,
    h: f64,
    k: &Curvature,
    c: &[f64],
    lo: usize,
    hi: usize,
    weighted: bool,
) -> f64 {
    let dc = c[hi] - c[lo];
    if dc == 0.0 {
        return 0.0;
    }
    // weight of a cell's curvature on its faces: c (1 - c), zero for full and empty
    // cells, largest where the interface crosses the cell's middle
    let w = |i: usize| {
        let x = c[i].clamp(0.0, 1.0);
        x * (1.0 - x)
    };
    let kf = match (k.has[lo], k.has[hi]) {
        (true, true) => {
            let (wl, wh) = (w(lo), w(hi));
            if weighted && wl + wh > 0.0 {
                (wl * k.kappa[lo] + wh * k.kappa[hi]) / (wl + wh)
            } else {
                0.5 * (k.kappa[lo] + k.kappa[hi])
            }
        }
        (true, false) => k.kappa[lo],
        (false, true) => k.kappa[hi],
        (false, false) => 0.0,
    };
    sigma * kf * dc / h
}

/// Capillary time-step limit (Brackbill, Kothe & Zemach 1992):
/// dt <= sqrt((rho_1 + rho_2) h^3 / (4 pi sigma)).
pub fn capillary_dt(rho1: f64, rho2: f64, sigma: f64, h: f64) -> f64 {
    if sigma <= 0.0 {
        return f64::INFINITY;
    }
    ((rho1 + rho2) * h.powi(3) / (4.0 * std::f64::consts::PI * sigma)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::vof::Vof;

    fn mean_error(k: &Curvature, exact: f64, c: &[f64]) -> (f64, f64) {
        let (mut s, mut m, mut cnt) = (0.0, 0.0f64, 0);
        for (id, &has) in k.has.iter().enumerate() {
            if has && c[id] > 1e-6 && c[id] < 1.0 - 1e-6 {
                let e = (k.kappa[id] - exact).abs() / exact;
                s += e;
                m = m.max(e);
                cnt += 1;
            }
        }
        (s / cnt as f64, m)
    }

    #[test]
    fn circle_curvature_converges() {
        let bc = [Bc::FreeSlip; 6];
        let mut last = f64::INFINITY;
        for n in [32usize, 64, 128] {
            let h = 1.0 / n as f64;
            let g = Grid::new_2d(n, n, h);
            let r = 0.3;
            let c = Vof::fill_ball(&g, [0.5, 0.47, 0.0], r);
            let k = curvature(&g, &bc, &c);
            let (mean, max) = mean_error(&k, 1.0 / r, &c);
            assert!(max < 0.05, "n = {n}: max error {max}");
            assert!(mean < 0.6 * last, "n = {n}: mean error {mean} vs {last}");
            last = mean;
        }
        assert!(last < 2e-3, "finest mean error {last}");
    }

    #[test]
    fn sphere_curvature_is_two_over_r() {
        let n = 32;
        let g = Grid::new_3d(n, n, n, 1.0 / n as f64);
        let r = 0.3;
        let c = Vof::fill_ball(&g, [0.5, 0.47, 0.52], r);
        let k = curvature(&g, &[Bc::FreeSlip; 6], &c);
        let (mean, max) = mean_error(&k, 2.0 / r, &c);
        eprintln!("{:?} mean {mean} max {max}", k.stats);
        assert!(mean < 0.02 && max < 0.1, "mean {mean}, max {max}");
    }

    #[test]
    fn straight_interface_has_zero_curvature() {
        let g = Grid::new_2d(16, 16, 1.0 / 16.0);
        let c = Vof::fill_chords(&g, 1000, &|x| Some((-1.0, 0.4 + 0.1 * x[0])));
        let k = curvature(&g, &[Bc::FreeSlip; 6], &c);
        // away from the side walls, where the mirror ghosts (a 90 degree contact
        // angle) bend the sloped line
        for (id, &has) in k.has.iter().enumerate() {
            if has && (2..14).contains(&(id % 16)) {
                assert!(k.kappa[id].abs() < 1e-9, "cell {id}: {}", k.kappa[id]);
            }
        }
    }
}
