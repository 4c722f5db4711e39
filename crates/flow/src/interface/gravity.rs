//! A uniform body acceleration (gravity, and in a moving frame -A(t)) acting on the
//! one-fluid density, with its potential taken at the interface (well balanced).
//!
//! The two-phase step applies rho_f G on each face, rho_f = rho_g + \[rho\] c_f with c_f
//! the mean of the two cells' fractions. Discretely that equals, exactly,
//!
//!   rho_f G_a = D_a(rho G.x) - \[rho\] (G.x)_f (c_R - c_L) / h,
//!
//! with x the cell centres, (G.x)_f the mean of the two centres' (the face's), and D_a
//! the pressure's own face difference: the first part is a gradient, which the
//! projection absorbs into the pressure, and the second an interfacial force in the
//! balanced-force form of surface tension. Its potential G.x is thus read at the centre
//! of the cell that holds the interface, up to half a cell from the interface itself. In
//! a nearly empty cell above a wave that misplaces the liquid's hydrostatic pressure by
//! up to \[rho\] |G| h / 2, and the light face there, carrying a few per cent of the
//! liquid's density, is accelerated by the error some fifty times more than the liquid:
//! a jet of air along the surface (0.24 m/s over a 0.005 m/s wave in the pulsed tank at
//! 2 mm cells), which drives the air above it.
//!
//! The correction reads the potential at the interface instead, as the "reduced
//! gravity" formulation does (Popinet, Annu. Rev. Fluid Mech. 50, 2018, sect. 3.4; the
//! potential phi = \[rho\] G.(x - Z) on the interface, Basilisk's reduced.h): a face
//! between cells holding the interface takes the mean of their interface potentials
//! (the one cell's where only one holds it), and adds
//!
//!   -\[rho\] (phi_f / \[rho\] - (G.x)_f) (c_R - c_L) / h
//!
//! to the body force, so that the total is the gradient plus the interface-potential
//! force. The interface point of a cell is where its PLIC plane crosses the line through
//! its centre along the normal's largest component (`interface_points`). The pressure
//! keeps its meaning (the full pressure,
//! hydrostatic part included): only a force local to the interface is added. A flat
//! interface at rest under G normal to it has the same potential in every cell, so the
//! correction vanishes and the hydrostatic balance stays exact.
//!
//! **Solids.** Next to embedded solids the fraction c of a cut cell is its whole
//! volume's: the open part's liquid plus the solid part's, which continues the surface
//! into the solid at the contact angle. The face densities come from the open part
//! alone (its liquid fraction m, `Solver::material_fraction`), and so must the
//! potential: a cut cell's interface point is the height of m's liquid in the open
//! part, filled slab by slab from the face the liquid lies against along the normal's
//! largest component, through the open part's volume profile
//! (`Embedded::open_height`: where in the cell the open volume lies), and the faces
//! weight the cells by m (1 - m) (the same as c (1 - c) away from solids). Along a flat
//! surface filled from the same profiles (`Solver::fill_below`) that height is the
//! surface's in every cell of the row, cut or not, so the potential is too and the
//! balance holds. The plane of c instead tilts where the continuation is not flat, and
//! a cell whose solid part alone holds liquid (m = 0 < c) gets a plane: with those a
//! floating disc at 16 cells per unit reached 2e-3 m/s in 20 ms, and a towed capsule
//! kept a 40 mm/s jet of air over nearly empty cells ahead of it. A height m h over
//! the whole cell balances a flat surface only where m is the same along the row,
//! which a sliver of open volume wholly above or below the surface breaks.

use crate::grid::Grid;

/// Marks a cell without an interface point in [`interface_points`].
pub(crate) const NO_POINT: [f64; 3] = [f64::NAN; 3];

/// Each cell's interface point relative to its centre, x_i - x_c \[m\] ([`NO_POINT`]
/// for cells without one), from the PLIC planes [n, alpha] of the fraction (unit-cell
/// coordinates, the liquid under n . x <= alpha, alpha NaN where there is no plane:
/// [`crate::interface::vof::Vof::planes_into`]).
///
/// The point is where the plane crosses the line through the centre along the normal's
/// largest component d (the height-function direction). Where the plane crosses both
/// faces normal to each other axis its height on that line is the fraction itself,
/// whatever the plane's tilt, so a flat surface whose Youngs normals are slightly off
/// still gets one potential; on any straight interface the point lies on it. In the cut
/// cells of `solids` the point is at the height of the open part's liquid instead, and
/// fully solid cells or cut cells with m at 0 or 1 have none (module docs, "Solids").
pub(crate) fn interface_points(
    grid: &Grid,
    planes: &[[f64; 4]],
    solids: Option<CutCells>,
    out: &mut Vec<[f64; 3]>,
) {
    let h = grid.h;
    out.clear();
    out.extend(planes.iter().enumerate().map(|(i, p)| {
        let [nx, ny, nz, alpha] = *p;
        if alpha.is_nan() {
            return NO_POINT;
        }
        let n = [nx, ny, nz];
        let d = (0..3).fold(0, |b, i| if n[i].abs() > n[b].abs() { i } else { b });
        if n[d] == 0.0 {
            return NO_POINT;
        }
        let mut x = [0.0; 3];
        match solids {
            Some(cut) if cut.open[i] < 1.0 => {
                // a cut cell: the height of its fluid part's liquid, m h from the
                // face the liquid lies against (the plane of c continues the surface
                // into the solid's part, which is not in balance with m's densities)
                let m = cut.fraction[i];
                if cut.open[i] <= 1e-12 || !(m > 0.0 && m < 1.0) {
                    return NO_POINT;
                }
                let Some(y) = cut.embedded.open_height(i, d, n[d] > 0.0, m) else {
                    return NO_POINT;
                };
                x[d] = h * y;
            }
            _ => {
                // n_d x_d + sum_{t != d} n_t / 2 = alpha on the centre line
                let rest: f64 = (0..3).filter(|&t| t != d).map(|t| 0.5 * n[t]).sum();
                x[d] = h * ((alpha - rest) / n[d] - 0.5);
            }
        }
        x
    }));
}

/// What [`interface_points`] needs of the embedded solids: each cell's open (fluid)
/// volume fraction and the liquid fraction of that open part (the material fraction
/// the face densities come from).
#[derive(Debug, Clone, Copy)]
pub(crate) struct CutCells<'a> {
    /// Open volume fraction of each cell (1: no solid).
    pub open: &'a [f64],
    /// Liquid fraction of each cell's open part.
    pub fraction: &'a [f64],
    /// The solids (their cut cells' open-volume profiles).
    pub embedded: &'a crate::bodies::cut_cells::Embedded,
}

/// The correction on face a between cells `lo` and `hi` (per unit volume, \[N/m^3\]):
/// the body force rho_f G with the potential read at the interface (module docs).
/// `m` is the material fraction the face densities come from, `points` the cells'
/// interface points ([`interface_points`]); `drho` = rho_l - rho_g.
///
/// The face's potential is the mean of the two cells' interface potentials weighted by
/// m (1 - m) (m = c without solids): a full cell under the surface whose fraction
/// drops below 1 by round-off gets a plane on its top face, and an unweighted mean
/// would halve the potential of the face above it at once, where the fraction
/// difference is not small; weighted, the potential is continuous in the fractions.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn face_correction(
    g: [f64; 3],
    drho: f64,
    h: f64,
    a: usize,
    points: &[[f64; 3]],
    m: &[f64],
    lo: usize,
    hi: usize,
) -> f64 {
    let dm = m[hi] - m[lo];
    if dm == 0.0 {
        return 0.0;
    }
    // G . (x_i - x_face) of a cell whose centre is `side` half cells from the face
    let phi = |i: usize, side: f64| -> (f64, f64) {
        let p = points[i];
        if p[0].is_nan() {
            return (0.0, 0.0);
        }
        let x = m[i].clamp(0.0, 1.0);
        let w = x * (1.0 - x);
        (
            w,
            w * (g[0] * p[0] + g[1] * p[1] + g[2] * p[2] + side * 0.5 * h * g[a]),
        )
    };
    let (wl, pl) = phi(lo, -1.0);
    let (wh, ph) = phi(hi, 1.0);
    // phi_f / \[rho\] - G . x_face; with neither cell holding the interface it lies on
    // the face itself, whose potential is the face's
    let off = if wl + wh > 0.0 {
        (pl + ph) / (wl + wh)
    } else {
        0.0
    };
    -drho * off * dm / h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::plic;

    #[test]
    fn interface_point_of_a_flat_layer_is_its_surface_whatever_the_tilt() {
        // liquid up to 0.8 of the cell: the surface is 0.3 h above the centre; a normal
        // tilted by 0.1 with the same fraction crosses the centre line at the same height
        let (g, h) = (Grid::new_2d(1, 1, 2e-3), 2e-3);
        for tilt in [0.0, 0.1] {
            let n = [tilt / (1.0 + tilt), 1.0 / (1.0 + tilt)];
            let plane = [n[0], n[1], 0.0, plic::alpha(&n, 0.8)];
            let mut pts = Vec::new();
            interface_points(&g, &[plane], None, &mut pts);
            assert!(
                (pts[0][1] - 0.3 * h).abs() < 1e-12 * h,
                "{tilt}: {:?}",
                pts[0]
            );
            assert_eq!(pts[0][0], 0.0);
        }
        let mut pts = Vec::new();
        interface_points(&g, &[[0.0, 0.0, 0.0, f64::NAN]], None, &mut pts);
        assert!(pts[0][0].is_nan());
    }

    /// The face forces (body force plus correction) of a 2-D grid cut by the straight
    /// interface n_hat . x = d, the liquid below, under gravity G; and their largest
    /// circulation around the loops through four cell centres (zero for a discrete
    /// gradient, which the projection absorbs: the fluid stays at rest).
    fn largest_circulation(n_hat: [f64; 2], d: f64, g: [f64; 3], corrected: bool) -> f64 {
        let (cells, h, rl, rg) = (12usize, 1e-3, 1000.0, 1.2);
        let grid = Grid::new_2d(cells, cells, h);
        let id = |i: usize, j: usize| grid.c(i, j, 0);
        let l1 = n_hat[0].abs() + n_hat[1].abs();
        let n = [n_hat[0] / l1, n_hat[1] / l1];
        let mut m = vec![0.0; cells * cells];
        let mut planes = vec![[0.0, 0.0, 0.0, f64::NAN]; cells * cells];
        for j in 0..cells {
            for i in 0..cells {
                // the line in unit coordinates of cell (i, j)
                let alpha = (d / h - n_hat[0] * i as f64 - n_hat[1] * j as f64) / l1;
                let v = plic::volume(&n, alpha);
                m[id(i, j)] = v;
                if v > 0.0 && v < 1.0 {
                    planes[id(i, j)] = [n[0], n[1], 0.0, alpha];
                }
            }
        }
        let mut points = Vec::new();
        interface_points(&grid, &planes, None, &mut points);
        let rho = |c: f64| rg + (rl - rg) * c;
        let force = |a: usize, lo: usize, hi: usize| {
            let f = 0.5 * (rho(m[lo]) + rho(m[hi])) * g[a];
            let c = face_correction(g, rl - rg, h, a, &points, &m, lo, hi);
            f + if corrected { c } else { 0.0 }
        };
        let mut worst = 0.0f64;
        for j in 0..cells - 1 {
            for i in 0..cells - 1 {
                let circ = force(0, id(i, j), id(i + 1, j))
                    + force(1, id(i + 1, j), id(i + 1, j + 1))
                    - force(0, id(i, j + 1), id(i + 1, j + 1))
                    - force(1, id(i, j), id(i, j + 1));
                worst = worst.max(circ.abs());
            }
        }
        worst / ((rl - rg) * 9.81)
    }

    #[test]
    fn a_tilted_surface_normal_to_gravity_is_in_balance() {
        // the interface at 30 degrees with G normal to it: hydrostatic equilibrium.
        // Read at the interface, G . x is the same at every interface point, so the
        // face forces are a discrete gradient; read at the cell centres they are not
        // (the centres lie at various distances from the line), which drives currents.
        let th = 30f64.to_radians();
        let n_hat = [th.sin(), th.cos()];
        let g = [-9.81 * n_hat[0], -9.81 * n_hat[1], 0.0];
        let with = largest_circulation(n_hat, 6.3e-3, g, true);
        let without = largest_circulation(n_hat, 6.3e-3, g, false);
        assert!(with < 1e-12, "corrected: {with}");
        assert!(without > 1e-2, "cell-centre potential: {without}");
    }

    #[test]
    fn a_still_3d_tank_stays_at_rest_with_the_potential_at_the_interface() {
        // water under air, the surface inside a cell row (0.3 of it), no solids: the
        // correction is active and the flow must stay at rest to round-off
        let n = 12;
        let grid = Grid::new_3d(n, n, n, 1.0 / n as f64);
        let mut s = crate::cases::bodies::still_tank(grid, 0.525);
        for _ in 0..10 {
            s.step(1e-3).unwrap();
        }
        let u = s.vel.values().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(u < 1e-12, "{u}");
    }
}
