//! Tests of the multigrid: Galerkin levels against the matrix-free triple product,
//! determinism across thread counts, race freedom of the colour sweeps.

use super::*;
use crate::solve::par::dot;

/// Deterministic pseudo-random values in [-0.5, 0.5).
fn noise(len: usize, seed: usize) -> Vec<f64> {
    (0..len)
        .map(|i| ((i * 7919 + seed * 104729) % 1009) as f64 / 1009.0 - 0.5)
        .collect()
}

/// Every Galerkin level must equal the matrix-free triple product P^T A P / V of
/// the level above (P and P^T / V as the V-cycle applies them) and be symmetric.
fn check_galerkin(fine: Level) {
    let mut mg = Multigrid::new(fine);
    mg.use_galerkin();
    assert!(mg.is_galerkin());
    assert!(mg.levels.len() >= 3, "{} levels", mg.levels.len());
    for l in 0..mg.levels.len() - 1 {
        let (nf, nc) = (mg.levels[l].cells(), mg.levels[l + 1].cells());
        let x = noise(nc, l);
        let mut px = vec![0.0; nf];
        mg.prolong_add(l, &x, &mut px);
        let mut apx = vec![0.0; nf];
        if l == 0 {
            mg.levels[0].apply(&px, &mut apx);
        } else {
            mg.galerkin[l - 1].apply(&px, &mut apx);
        }
        let mut want = vec![0.0; nc];
        mg.restrict(l, &apx, &mut want);
        let mut got = vec![0.0; nc];
        mg.galerkin[l].apply(&x, &mut got);
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let err = want
            .iter()
            .zip(&got)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            err <= 1e-12 * scale,
            "level {}: {err:e} of {scale:e}",
            l + 1
        );
        // symmetry: y . A x == x . A y
        let y = noise(nc, l + 17);
        let mut ay = vec![0.0; nc];
        mg.galerkin[l].apply(&y, &mut ay);
        let (yax, xay) = (dot(&y, &got), dot(&x, &ay));
        assert!(
            (yax - xay).abs() <= 1e-12 * yax.abs().max(xay.abs()),
            "{yax} {xay}"
        );
    }
}

/// Three sweeps of each smoother from the same start on `threads` threads.
fn sweeps(lev: &Level, threads: usize) -> (Vec<f64>, Vec<f64>) {
    crate::solve::par::on_threads(threads, || {
        let b = noise(lev.cells(), 1);
        let mut x = noise(lev.cells(), 2);
        for order in [0, 1, 0] {
            lev.smooth(&mut x, &b, order);
        }
        let mut mg = Multigrid::new(lev.clone());
        mg.use_galerkin();
        let mut xc = Vec::new();
        if let Some(st) = mg.galerkin.first() {
            let bc = noise(st.cells(), 3);
            xc = noise(st.cells(), 4);
            let mut scratch = Vec::new();
            for reverse in [false, true, false] {
                st.smooth(&mut xc, &bc, reverse, &mut scratch);
            }
        }
        (x, xc)
    })
}

#[test]
fn colour_sweeps_give_the_same_bits_on_one_and_two_threads() {
    // The red-black and 27-colour Gauss-Seidel passes write one vector from
    // several tasks. Periodic axes of even and of odd length (5: first and last
    // cell share a colour, so that level must be swept by one thread). Under Miri
    // (`cargo +nightly miri test -p flow --lib colour_sweeps`) every row is its
    // own task, so it also checks the accesses for data races and aliasing.
    let beta = |x: [f64; 3]| if x[0] < 0.3 { 1e-3 } else { 1.0 };
    let per = [Side::Periodic; 6];
    let mut mixed = [Side::Neumann; 6];
    mixed[2] = Side::Periodic;
    mixed[3] = Side::Periodic;
    // Galerkin level 1: 4^3 closed (in place), 5^3 periodic (from a copy), 4 x 5 x 2
    // (the odd periodic axis kept by the semi-coarsening)
    let cases = if cfg!(miri) {
        // small enough for the interpreter: parallel in-place passes on both smoothers
        vec![([8, 8, 4], [Side::Neumann; 6])]
    } else {
        vec![
            ([8, 8, 8], [Side::Neumann; 6]),
            ([10, 10, 10], per),
            ([8, 5, 4], mixed),
        ]
    };
    for (n, sides) in cases {
        let lev = Level::from_coefficient(n, 0.1, &beta, sides);
        let (a, b) = (sweeps(&lev, 1), sweeps(&lev, 2));
        assert!(!a.1.is_empty(), "no Galerkin level for n = {n:?}");
        let same = |p: &[f64], q: &[f64]| p.iter().zip(q).all(|(x, y)| x.to_bits() == y.to_bits());
        assert!(same(&a.0, &b.0), "red-black sweep differs, n = {n:?}");
        assert!(same(&a.1, &b.1), "Galerkin sweep differs, n = {n:?}");
    }
}

#[test]
fn solves_give_the_same_bits_on_one_and_two_threads() {
    // 256^2 cells: the reductions span several chunks, so an adaptive parallel
    // sum would round differently with another thread count
    let n = 256;
    let h = 1.0 / n as f64;
    let beta = |x: [f64; 3]| if x[0] < 0.3 && x[1] < 0.5 { 1e-3 } else { 1.0 };
    let b = noise(n * n, 5);
    let run = |threads: usize| {
        crate::solve::par::on_threads(threads, || {
            let lev = Level::from_coefficient([n, n, 1], h, &beta, [Side::Neumann; 6]);
            let mut mg = Multigrid::new(lev);
            mg.symmetric = true;
            let mut p = vec![0.0; n * n];
            let st = mg.solve(&mut p, &b, 1e-10, 100).unwrap();
            (p, st.history)
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(a
        .0
        .iter()
        .zip(&b.0)
        .all(|(x, y)| x.to_bits() == y.to_bits()));
    assert_eq!(a.1, b.1);
}

#[test]
fn galerkin_levels_equal_the_triple_product_3d_density_jump() {
    let n = 16;
    let h = 1.0 / n as f64;
    let beta = |x: [f64; 3]| {
        let r2 = (x[0] - 0.4).powi(2) + (x[1] - 0.55).powi(2) + (x[2] - 0.5).powi(2);
        if r2 < 0.09 {
            1e-3
        } else {
            1.0
        }
    };
    check_galerkin(Level::from_coefficient(
        [n, n, n],
        h,
        &beta,
        [Side::Neumann; 6],
    ));
}

#[test]
fn galerkin_levels_equal_the_triple_product_2d_periodic_dirichlet_helmholtz() {
    // periodic x (40 cells: coarse levels of 20, 10, 5), Dirichlet y, a diagonal
    // term, a closed block (empty rows) and a layer of low coefficient
    let (nx, ny) = (40, 16);
    let h = 1.0 / ny as f64;
    let sides = [
        Side::Periodic,
        Side::Periodic,
        Side::Dirichlet,
        Side::Dirichlet,
        Side::Neumann,
        Side::Neumann,
    ];
    let beta = |x: [f64; 3]| {
        let solid = (1.0..1.6).contains(&x[0]) && (0.3..0.6).contains(&x[1]);
        if solid {
            0.0
        } else if x[1] > 0.7 {
            2e-3
        } else {
            1.0
        }
    };
    let lev = Level::from_coefficient([nx, ny, 1], h, &beta, sides);
    let diag = noise(nx * ny, 3).iter().map(|v| v + 0.5).collect();
    check_galerkin(Level::new(lev.n, lev.h, lev.beta.clone(), diag, sides));
}

/// An axis with an odd number of cells does not stop the hierarchy (80 x 14 x 7, the
/// half tube at 2 mm before its padding, had no coarse level at all): it keeps its
/// cells and the others are halved. The coarse operator must still be the Laplacian:
/// applied to p = x^2 + y^2 + z^2 at the coarse centres it gives -6 away from the
/// boundaries (without the factor 4 on the kept axis's coefficients: -4.5).
#[test]
fn an_odd_axis_is_kept_while_the_others_are_coarsened() {
    let (n, h) = ([16, 12, 7], 0.1);
    let lev = Level::from_coefficient(n, h, &|_| 1.0, [Side::Dirichlet; 6]);
    let mg = Multigrid::new(lev);
    let dims: Vec<[usize; 3]> = mg.levels.iter().map(|l| l.n).collect();
    assert_eq!(dims, vec![[16, 12, 7], [8, 6, 7], [4, 3, 7], [2, 3, 7]]);
    let c = &mg.levels[1];
    let hc = [2.0 * h, 2.0 * h, h];
    let centre = |i: usize, a: usize| (i as f64 + 0.5) * hc[a];
    let mut p = vec![0.0; c.cells()];
    for k in 0..c.n[2] {
        for j in 0..c.n[1] {
            for i in 0..c.n[0] {
                let (x, y, z) = (centre(i, 0), centre(j, 1), centre(k, 2));
                p[i + c.n[0] * (j + c.n[1] * k)] = x * x + y * y + z * z;
            }
        }
    }
    let mut ap = vec![0.0; c.cells()];
    c.apply(&p, &mut ap);
    for k in 1..c.n[2] - 1 {
        for j in 1..c.n[1] - 1 {
            for i in 1..c.n[0] - 1 {
                let v = ap[i + c.n[0] * (j + c.n[1] * k)];
                assert!((v + 6.0).abs() < 1e-9, "({i}, {j}, {k}): {v}");
            }
        }
    }
    // and the hierarchy is a good preconditioner: a handful of iterations
    let b = noise(mg.levels[0].cells(), 3);
    let mut x = vec![0.0; b.len()];
    let stats = mg.solve(&mut x, &b, 1e-10, 100).unwrap();
    assert!(stats.iterations <= 20, "{} iterations", stats.iterations);
}

/// The plain serial loops that [`Multigrid::prolong_add`] and the symmetric
/// [`Multigrid::restrict`] must reproduce bit for bit: per fine cell the three axes'
/// weights from [`transfer::axis_weights`], the eight products in the order z, y, x.
fn reference_transfers(mg: &Multigrid, l: usize, rf: &[f64], ec: &[f64]) -> (Vec<f64>, Vec<f64>) {
    use level::cidx;
    let (f, c) = (&mg.levels[l], &mg.levels[l + 1]);
    let (n, nc) = (f.n, c.n);
    let r = [n[0] / nc[0], n[1] / nc[1], n[2] / nc[2]];
    let vol = (r[0] * r[1] * r[2]) as f64;
    let per = [0, 2, 4].map(|s| f.sides[s] == Side::Periodic);
    let near = (mg.prolongation == Prolongation::Operator).then_some(&mg.near[l][..]);
    let w = |a: usize, idx: [usize; 3]| transfer::axis_weights(near, &n, a, idx, &r, &nc, &per);
    let mut rc = vec![0.0; c.cells()];
    let mut xf = vec![0.0; f.cells()];
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let (wi, wj, wk) = (w(0, [i, j, k]), w(1, [i, j, k]), w(2, [i, j, k]));
                let v = rf[cidx(&n, i, j, k)] / vol;
                let mut s = 0.0;
                for &(ck, ak) in &wk {
                    if ak == 0.0 {
                        continue;
                    }
                    for &(cj, aj) in &wj {
                        for &(ci, ai) in &wi {
                            rc[cidx(&nc, ci, cj, ck)] += ai * aj * ak * v;
                            s += ai * aj * ak * ec[cidx(&nc, ci, cj, ck)];
                        }
                    }
                }
                xf[cidx(&n, i, j, k)] += s;
            }
        }
    }
    (rc, xf)
}

/// Levels with a density jump, periodic and odd (kept) axes, 2-D and 3-D, for the
/// transfer tests.
fn transfer_levels() -> Vec<Level> {
    let beta = |x: [f64; 3]| if x[0] < 0.45 && x[1] > 0.2 { 1e-3 } else { 1.0 };
    let mut mixed = [Side::Neumann; 6];
    mixed[0] = Side::Periodic;
    mixed[1] = Side::Periodic;
    mixed[4] = Side::Dirichlet;
    mixed[5] = Side::Dirichlet;
    vec![
        Level::from_coefficient([16, 12, 8], 0.1, &beta, [Side::Neumann; 6]),
        Level::from_coefficient([16, 12, 8], 0.1, &beta, mixed),
        Level::from_coefficient([8, 5, 4], 0.1, &beta, mixed),
        Level::from_coefficient([16, 8, 1], 0.1, &beta, mixed),
        Level::from_coefficient([12, 20, 1], 0.1, &beta, [Side::Neumann; 6]),
    ]
}

#[test]
fn transfers_equal_the_plain_serial_loops_on_one_and_two_threads() {
    for fine in transfer_levels() {
        for mode in [Prolongation::Operator, Prolongation::Linear] {
            let mut mg = Multigrid::new(fine.clone());
            mg.prolongation = mode;
            mg.symmetric = true;
            for l in 0..mg.levels.len() - 1 {
                let (nf, nc) = (mg.levels[l].cells(), mg.levels[l + 1].cells());
                let (rf, ec) = (noise(nf, l + 3), noise(nc, l + 9));
                let (want_rc, want_xf) = reference_transfers(&mg, l, &rf, &ec);
                for threads in [1, 2] {
                    let (rc, xf) = crate::solve::par::on_threads(threads, || {
                        let mut rc = vec![0.0; nc];
                        mg.restrict(l, &rf, &mut rc);
                        let mut xf = vec![0.0; nf];
                        mg.prolong_add(l, &ec, &mut xf);
                        (rc, xf)
                    });
                    let same = |p: &[f64], q: &[f64]| {
                        p.iter().zip(q).all(|(x, y)| x.to_bits() == y.to_bits())
                    };
                    let what = format!("n = {:?}, level {l}, {mode:?}, {threads} threads", fine.n);
                    assert!(same(&rc, &want_rc), "restriction differs: {what}");
                    assert!(same(&xf, &want_xf), "prolongation differs: {what}");
                }
            }
        }
    }
}

/// Timing probe, not a test of correctness:
/// `cargo test --release -p flow --lib transfer_timing -- --ignored --nocapture`.
#[test]
#[ignore]
fn transfer_timing() {
    let beta = |x: [f64; 3]| if x[1] < 1.4 { 1e-3 } else { 1.0 };
    let mut mg = Multigrid::new(Level::from_coefficient(
        [160, 28, 16],
        0.1,
        &beta,
        [Side::Neumann; 6],
    ));
    mg.symmetric = true;
    let (nf, nc) = (mg.levels[0].cells(), mg.levels[1].cells());
    let (rf, ec) = (noise(nf, 1), noise(nc, 2));
    let (mut rc, mut xf) = (vec![0.0; nc], vec![0.0; nf]);
    for threads in [1, 2] {
        crate::solve::par::on_threads(threads, || {
            let reps = 300;
            let t = std::time::Instant::now();
            for _ in 0..reps {
                mg.restrict(0, &rf, &mut rc);
            }
            let tr = t.elapsed().as_secs_f64() / reps as f64;
            let t = std::time::Instant::now();
            for _ in 0..reps {
                mg.prolong_add(0, &ec, &mut xf);
            }
            let tp = t.elapsed().as_secs_f64() / reps as f64;
            let mut res = vec![0.0; nf];
            let t = std::time::Instant::now();
            for _ in 0..reps {
                mg.levels[0].residual(&xf, &rf, &mut res);
            }
            let tres = t.elapsed().as_secs_f64() / reps as f64;
            println!(
                    "{threads} threads, {nf} cells: restrict {:.1} us, prolong {:.1} us, residual {:.1} us",
                    tr * 1e6,
                    tp * 1e6,
                    tres * 1e6
                );
        });
    }
}

#[test]
fn boundary_cells_sum_the_neighbours_that_neighbour_finds() {
    // the boundary cells' fast path against the face-by-face definition, bit for bit:
    // Neumann, Dirichlet and periodic sides, a 2-D level, axes of one and two cells
    let beta = |x: [f64; 3]| 1.0 + x[0] + 10.0 * x[1] * x[1] + 3.0 * x[2];
    let mut levels = transfer_levels();
    let mut per = [Side::Periodic; 6];
    per[2] = Side::Dirichlet;
    levels.push(Level::from_coefficient([2, 3, 2], 0.1, &beta, per));
    levels.push(Level::from_coefficient(
        [5, 1, 4],
        0.1,
        &beta,
        [Side::Periodic; 6],
    ));
    levels.push(Level::from_coefficient([6, 4, 1], 0.1, &beta, per));
    for lev in levels {
        let n = lev.n;
        let p = noise(lev.cells(), 7);
        for k in 0..n[2] {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let mut want = 0.0;
                    for a in 0..lev.dims() {
                        for side in 0..2 {
                            let (b, nb, _) = lev.neighbour(a, side, i, j, k);
                            if let Some(q) = nb {
                                want += b * p[q];
                            }
                        }
                    }
                    let want = want / (lev.h * lev.h);
                    let interior = i > 0
                        && i + 1 < n[0]
                        && j > 0
                        && j + 1 < n[1]
                        && (lev.dims() == 2 || (k > 0 && k + 1 < n[2]));
                    if !interior {
                        let got = lev.offdiag(&p[..], i, j, k);
                        assert_eq!(got.to_bits(), want.to_bits(), "n = {n:?}, cell {i} {j} {k}");
                    }
                }
            }
        }
    }
}

/// Padding the Neumann-bounded axes with closed cells ([`Multigrid::padded`]) changes
/// the hierarchy, not the problem: on 22 x 13 x 11 cells (no axis a multiple of 4; x
/// padded beyond its Neumann high side, y beyond its Neumann low side, z beyond its
/// high side), with a density jump and a Helmholtz term, the padded solve gives the
/// unpadded one's solution to the solver's tolerance, with more levels and fewer
/// iterations, and leaves the caller's vectors at the real size.
#[test]
fn padded_axes_solve_the_same_problem_with_a_deeper_hierarchy() {
    let (n, h) = ([22, 13, 11], 0.1);
    let sides = [
        Side::Dirichlet,
        Side::Neumann,
        Side::Neumann,
        Side::Dirichlet,
        Side::Neumann,
        Side::Neumann,
    ];
    let beta = |x: [f64; 3]| if x[1] + 0.3 * x[0] < 0.8 { 1.0 } else { 1e-3 };
    let lev = Level::from_coefficient(n, h, &beta, sides);
    let diag = noise(lev.cells(), 5).iter().map(|v| v + 0.5).collect();
    let lev = Level::new(n, h, lev.beta.clone(), diag, sides);
    let plain = Multigrid::new(lev.clone());
    let padded = Multigrid::padded(lev);
    assert_eq!(padded.levels[0].n, [24, 16, 12]);
    // the closed cells are empty rows (no face of theirs couples, not even the real
    // boundary faces the padding turned inward), so the real cells' rows are the same
    let empty = padded.levels[0].d.iter().filter(|d| **d <= 0.0).count();
    assert_eq!(empty, 24 * 16 * 12 - 22 * 13 * 11);
    assert!(padded.levels.len() > plain.levels.len());
    let b = noise(n.iter().product(), 11);
    let solve = |mg: &Multigrid| {
        let mut x = vec![0.0; b.len()];
        let s = mg.solve(&mut x, &b, 1e-12, 200).unwrap();
        (x, s.iterations)
    };
    let ((x0, it0), (x1, it1)) = (solve(&plain), solve(&padded));
    assert!(it1 < it0, "padded {it1} iterations, plain {it0}");
    let scale = x0.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = x0
        .iter()
        .zip(&x1)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(err <= 1e-9 * scale, "{err:e} of {scale:e}");
}
