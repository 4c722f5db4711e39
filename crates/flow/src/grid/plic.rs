//! Piecewise-linear interface geometry in a unit cell (PLIC): the volume under a plane
//! and its inverse.
//!
//! A cell is the unit square/cube \[0,1\]^d. The liquid occupies n . x <= alpha. For
//! n >= 0 componentwise (reflect the cell otherwise) the volume is (Scardovelli &
//! Zaleski, J. Comput. Phys. 164, 2000, eq. 2.12 and its 2-D form)
//!
//!   V = [ alpha^d - sum_i (alpha - n_i)_+^d + sum_{i<j} (alpha - n_i - n_j)_+^d - ... ]
//!       / (d! prod n_i),
//!
//! with (x)_+ = max(x, 0); components that vanish reduce the dimension. The inverse,
//! alpha(V), is found by bisection refined with the secant method, to round-off.

/// Volume fraction of \[0,1\]^d under n . x <= alpha (d = 2 when n.len() == 2).
pub fn volume(n: &[f64], alpha: f64) -> f64 {
    // Reflect to n >= 0: x_i -> 1 - x_i changes alpha by -n_i.
    let mut m = [0.0f64; 3];
    let mut a = alpha;
    let d = n.len();
    for i in 0..d {
        if n[i] < 0.0 {
            a -= n[i];
            m[i] = -n[i];
        } else {
            m[i] = n[i];
        }
    }
    let sum: f64 = m[..d].iter().sum();
    if a <= 0.0 {
        return 0.0;
    }
    if a >= sum {
        return 1.0;
    }
    // Drop (nearly) vanishing components: the plane is then independent of them.
    let eps = 1e-12 * sum.max(1e-300);
    // (a fixed array, not a Vec: this runs inside alpha's secant loop, per cell)
    let mut comps = [0.0f64; 3];
    let mut kept = 0;
    for &x in m[..d].iter().filter(|&&x| x > eps) {
        comps[kept] = x;
        kept += 1;
    }
    // A component far below the others enters the formulas below through differences
    // of O(1) powers divided by it (by the product of two in 3-D): at 1e-8 of the sum the
    // volume came out O(1) wrong. There the volume is the mean of the cross-sections'
    // volumes over that axis instead, integrated exactly (`averaged`).
    // (its rounding error is ~1e-16 sum / p in 2-D, ~1e-16 sum^2 / (p q) in 3-D for the
    // two smallest p <= q: switch where that would pass 1e-13)
    let ill = match kept {
        2 => comps[0].min(comps[1]) < 1e-3 * sum,
        3 => {
            let mut c = [comps[0], comps[1], comps[2]];
            c.sort_by(f64::total_cmp);
            c[0] * c[1] < 1e-4 * sum * sum
        }
        _ => false,
    };
    if ill {
        return averaged(&comps[..kept], a);
    }
    let v = match kept {
        0 => 1.0,
        1 => a / comps[0],
        2 => {
            let (p, q) = (comps[0], comps[1]);
            let mut v = a * a;
            for x in [a - p, a - q] {
                if x > 0.0 {
                    v -= x * x;
                }
            }
            v / (2.0 * p * q)
        }
        _ => {
            let (p, q, r) = (comps[0], comps[1], comps[2]);
            let c3 = |x: f64| if x > 0.0 { x * x * x } else { 0.0 };
            let v = a * a * a - c3(a - p) - c3(a - q) - c3(a - r)
                + c3(a - p - q)
                + c3(a - p - r)
                + c3(a - q - r)
                - c3(a - p - q - r);
            v / (6.0 * p * q * r)
        }
    };
    v.clamp(0.0, 1.0)
}

/// Volume fraction of the unit cube under c . x <= a for c > 0 componentwise, as the mean
/// over the smallest component's axis of the cross-sections' volumes,
/// (1/p) int_{a-p}^{a} V_{d-1}(b) db. V_{d-1} is one polynomial of degree d - 1 between
/// its kinks (the sums of subsets of the other components), so splitting there and
/// using 2-point Gauss-Legendre on each piece is exact; every step is an average of
/// values in [0, 1], which keeps it well conditioned however small p is.
fn averaged(c: &[f64], a: f64) -> f64 {
    let d = c.len();
    if d == 1 {
        return (a / c[0]).clamp(0.0, 1.0);
    }
    let (small, &p) = c
        .iter()
        .enumerate()
        .min_by(|x, y| x.1.total_cmp(y.1))
        .expect("d >= 1");
    let mut rest = [0.0f64; 2];
    let mut k = 0;
    for (i, &x) in c.iter().enumerate() {
        if i != small {
            rest[k] = x;
            k += 1;
        }
    }
    let rest = &rest[..k];
    // the kinks of V_{d-1} (0, each component, their sum) as offsets s = a - b in
    // (0, p); pieces measured in s, so that their lengths add up to p exactly
    let mut cuts = [0.0f64; 6];
    let mut n = 1;
    let r1 = if k == 1 { 0.0 } else { rest[1] };
    let sums = [0.0, rest[0], r1, rest[0] + r1];
    for &x in &sums[..2 * k] {
        let off = a - x;
        if off > 0.0 && off < p {
            cuts[n] = off;
            n += 1;
        }
    }
    cuts[n] = p;
    let cuts = &mut cuts[..=n];
    cuts.sort_by(f64::total_cmp);
    let g = 0.5 / 3f64.sqrt();
    let mut sum = 0.0;
    for w in cuts.windows(2) {
        let (lo, hi) = (w[0], w[1]);
        let (mid, len) = (0.5 * (lo + hi), hi - lo);
        // (the cross-sections through `volume`: its closed form unless ill-conditioned too)
        sum += 0.5 * len * (volume(rest, a - (mid - g * len)) + volume(rest, a - (mid + g * len)));
    }
    (sum / p).clamp(0.0, 1.0)
}

/// The plane constant alpha with volume(n, alpha) = v, for 0 < v < 1.
pub fn alpha(n: &[f64], v: f64) -> f64 {
    let d = n.len();
    let lo0: f64 = (0..d).map(|i| n[i].min(0.0)).sum();
    let hi0: f64 = (0..d).map(|i| n[i].max(0.0)).sum();
    let (mut lo, mut hi) = (lo0, hi0);
    let (mut flo, mut fhi) = (-v, 1.0 - v);
    for _ in 0..100 {
        // secant step, falling back to bisection if it leaves the bracket
        let mut m = lo - flo * (hi - lo) / (fhi - flo);
        if !(m > lo && m < hi && m.is_finite()) {
            m = 0.5 * (lo + hi);
        }
        let fm = volume(n, m) - v;
        if fm.abs() < 1e-15 || hi - lo < 1e-15 * (hi0 - lo0) {
            return m;
        }
        if fm < 0.0 {
            lo = m;
            flo = fm;
            // Illinois modification keeps the secant from stalling on one side
            fhi *= 0.5;
        } else {
            hi = m;
            fhi = fm;
            flo *= 0.5;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearly_axis_aligned_planes_are_accurate() {
        // A plane tilted by t along x and z crosses all four side faces: its volume is
        // its height at the centre, (alpha - (n_x + n_z) / 2) / n_y, for any t. With
        // the 3-D formula down to a 1e-12 cut-off (before) the volume came out O(1)
        // wrong at t = 1e-8 (differences of O(1) cubes divided by n_x n_z), and alpha
        // 6e-6 off at t = 1e-5.
        for t in [1e-3, 1e-5, 1e-6, 1e-8, 1e-10, 1e-13] {
            let s = 1.0 + 2.0 * t;
            let n = [t / s, 1.0 / s, t / s];
            for v in [0.2, 0.5, 0.93] {
                let exact_alpha = v * n[1] + 0.5 * (n[0] + n[2]);
                let got = volume(&n, exact_alpha);
                assert!((got - v).abs() < 1e-9, "t {t}, v {v}: {got}");
                let a = alpha(&n, v);
                assert!((a - exact_alpha).abs() < 1e-9, "t {t}, v {v}: alpha {a}");
            }
        }
        // the exact averaging agrees with the closed form where both are well conditioned
        for n in [[0.02, 0.3, 0.68], [0.2, 0.3, 0.5]] {
            for i in 1..100 {
                let a = i as f64 / 100.0;
                let (x, y) = (averaged(&n, a), volume(&n, a));
                assert!((x - y).abs() < 1e-13, "{n:?} {a}: {x} vs {y}");
            }
        }
        // and near a corner (the plane does not cross both x faces) still bounded and
        // continuous in alpha
        let n = [1e-6, 0.5, 0.5 - 1e-6];
        let mut last = 0.0;
        for i in 0..=2000 {
            let a = i as f64 / 2000.0;
            let v = volume(&n, a);
            assert!(
                (0.0..=1.0).contains(&v) && v >= last - 1e-15,
                "{a}: {v} after {last}"
            );
            last = v;
        }
    }

    #[test]
    fn known_volumes() {
        // Diagonal line x + y <= 1 cuts the square in half.
        assert!((volume(&[1.0, 1.0], 1.0) - 0.5).abs() < 1e-15);
        // x <= 0.3
        assert!((volume(&[1.0, 0.0], 0.3) - 0.3).abs() < 1e-15);
        // corner tetrahedron x + y + z <= 1: 1/6
        assert!((volume(&[1.0, 1.0, 1.0], 1.0) - 1.0 / 6.0).abs() < 1e-15);
        // symmetry: V(n, alpha) + V(-n, -alpha) = 1
        let n = [0.3, -0.5, 0.2];
        for a in [-0.4, -0.1, 0.0, 0.1] {
            assert!((volume(&n, a) + volume(&[-0.3, 0.5, -0.2], -a) - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn alpha_inverts_volume() {
        for n in [
            [0.6, 0.4, 0.0],
            [0.2, -0.5, 0.3],
            [1.0, 0.0, 0.0],
            [0.3, 0.3, 0.4],
        ] {
            for v in [1e-6, 0.1, 0.37, 0.5, 0.9, 1.0 - 1e-6] {
                let a = alpha(&n, v);
                assert!((volume(&n, a) - v).abs() < 1e-12, "n={n:?} v={v}");
                let a2 = alpha(&n[..2], v);
                assert!((volume(&n[..2], a2) - v).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn volume_matches_sampling() {
        // Monte-Carlo-free check: midpoint sampling on a 200^3 lattice.
        let n = [0.35, -0.45, 0.2];
        let a = 0.05;
        let m = 200;
        let mut inside = 0usize;
        for k in 0..m {
            for j in 0..m {
                for i in 0..m {
                    let x = [
                        (i as f64 + 0.5) / m as f64,
                        (j as f64 + 0.5) / m as f64,
                        (k as f64 + 0.5) / m as f64,
                    ];
                    if n[0] * x[0] + n[1] * x[1] + n[2] * x[2] <= a {
                        inside += 1;
                    }
                }
            }
        }
        let sampled = inside as f64 / (m * m * m) as f64;
        assert!(
            (volume(&n, a) - sampled).abs() < 2e-3,
            "{} {}",
            volume(&n, a),
            sampled
        );
    }
}
