//! A uniform body acceleration (gravity, and in a moving frame -A(t)) acting on the
//! one-fluid density, with its potential taken at the interface (well balanced).
//!
//! The two-phase step applies rho_f G on each face, rho_f = rho_g + [rho] c_f with c_f
//! the mean of the two cells' fractions. Discretely that equals, exactly,
//!
//!   rho_f G_a = D_a(rho G.x) - [rho] (G.x)_f (c_R - c_L) / h,
//!
//! with x the cell centres, (G.x)_f the mean of the two centres' (the face's), and D_a
//! the pressure's own face difference: the first part is a gradient, which the
//! projection absorbs into the pressure, and the second an interfacial force in the
//! balanced-force form of surface tension. Its potential G.x is thus read at the centre
//! of the cell that holds the interface, up to half a cell from the interface itself. In
//! a nearly empty cell above a wave that misplaces the liquid's hydrostatic pressure by
//! up to [rho] |G| h / 2, and the light face there, carrying a few per cent of the
//! liquid's density, is accelerated by the error some fifty times more than the liquid:
//! a jet of air along the surface (0.24 m/s over a 0.005 m/s wave in the pulsed tank at
//! 2 mm cells), which drives the air above it.
//!
//! The correction reads the potential at the interface instead, as the "reduced
//! gravity" formulation does (Popinet, Annu. Rev. Fluid Mech. 50, 2018, sect. 3.4; the
//! potential phi = [rho] G.(x - Z) on the interface, Basilisk's reduced.h): a face
//! between cells holding the interface takes the mean of their interface potentials
//! (the one cell's where only one holds it), and adds
//!
//!   -[rho] (phi_f / [rho] - (G.x)_f) (c_R - c_L) / h
//!
//! to the body force, so that the total is the gradient plus the interface-potential
//! force. The interface point of a cell is the foot of the perpendicular from its
//! centre to its PLIC plane. The pressure keeps its meaning (the full pressure,
//! hydrostatic part included): only a force local to the interface is added. A flat
//! interface at rest under G normal to it has the same potential in every cell, so the
//! correction vanishes and the hydrostatic balance stays exact.

/// Offset of a cell's interface point from its centre along G, G . (x_i - x_c) \[m^2/s^2\],
/// from its PLIC plane [n, alpha] (unit-cell coordinates, the liquid under n . x <=
/// alpha, as [`crate::interface::vof::Vof::planes_into`] gives; None where alpha is
/// NaN: a cell without an interface).
#[inline]
pub fn interface_offset(plane: &[f64; 4], g: [f64; 3], h: f64) -> Option<f64> {
    let [nx, ny, nz, alpha] = *plane;
    if alpha.is_nan() {
        return None;
    }
    let nn = nx * nx + ny * ny + nz * nz;
    if nn == 0.0 {
        return None;
    }
    // the centre (1/2, 1/2, 1/2) moved along n onto n . x = alpha
    let t = (alpha - 0.5 * (nx + ny + nz)) / nn;
    Some(h * t * (g[0] * nx + g[1] * ny + g[2] * nz))
}

/// The correction on face a between cells `lo` and `hi` (per unit volume, \[N/m^3\]):
/// the body force rho_f G with the potential read at the interface (module docs).
/// `m` is the material fraction the face densities come from and `planes` its PLIC
/// planes; `drho` = rho_l - rho_g.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn face_correction(
    g: [f64; 3],
    drho: f64,
    h: f64,
    a: usize,
    planes: &[[f64; 4]],
    m: &[f64],
    lo: usize,
    hi: usize,
) -> f64 {
    let dc = m[hi] - m[lo];
    if dc == 0.0 {
        return 0.0;
    }
    // phi_f / [rho] - G . x_face, with x_lo = x_face - h/2 e_a and x_hi = x_face + h/2 e_a
    let off = match (
        interface_offset(&planes[lo], g, h),
        interface_offset(&planes[hi], g, h),
    ) {
        (Some(x), Some(y)) => 0.5 * (x + y),
        (Some(x), None) => x - 0.5 * h * g[a],
        (None, Some(y)) => y + 0.5 * h * g[a],
        // the interface on the face itself: its potential is the face's
        (None, None) => 0.0,
    };
    -drho * off * dc / h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::plic;

    /// The plane of a flat layer: liquid up to height z0 in a cell [0, 1]^2 (unit
    /// coordinates), normal pointing up.
    fn layer(z0: f64) -> [f64; 4] {
        let n = [0.0, 1.0];
        [0.0, 1.0, 0.0, plic::alpha(&n, z0)]
    }

    #[test]
    fn interface_point_of_a_flat_layer_is_its_surface() {
        // liquid up to 0.8 of the cell: the surface is 0.3 h above the centre; under
        // G = (0, -g) its potential offset is -g 0.3 h
        let (g, h) = (9.81, 2e-3);
        let off = interface_offset(&layer(0.8), [0.0, -g, 0.0], h).unwrap();
        assert!((off - (-g * 0.3 * h)).abs() < 1e-12 * g * h, "{off}");
        assert_eq!(
            interface_offset(&[0.0, 0.0, 0.0, f64::NAN], [0.0, -g, 0.0], h),
            None
        );
    }

    /// The face forces (body force plus correction) of a 2-D n x n grid cut by the
    /// straight interface n_hat . x = d, the liquid below, under gravity G; and their
    /// largest circulation around the loops through four cell centres (zero for a
    /// discrete gradient, which the projection absorbs: the fluid stays at rest).
    fn largest_circulation(n_hat: [f64; 2], d: f64, g: [f64; 3], corrected: bool) -> f64 {
        let (cells, h, rl, rg) = (12usize, 1e-3, 1000.0, 1.2);
        let id = |i: usize, j: usize| i + cells * j;
        let l1 = n_hat[0].abs() + n_hat[1].abs();
        let n = [n_hat[0] / l1, n_hat[1] / l1];
        let mut m = vec![0.0; cells * cells];
        let mut planes = vec![[0.0, 0.0, 0.0, f64::NAN]; cells * cells];
        for j in 0..cells {
            for i in 0..cells {
                // the line in unit coordinates of cell (i, j): n . x <= (d / h - n . corner) / l1
                let alpha = (d / h - n_hat[0] * i as f64 - n_hat[1] * j as f64) / l1;
                let v = plic::volume(&n, alpha);
                m[id(i, j)] = v;
                if v > 0.0 && v < 1.0 {
                    planes[id(i, j)] = [n[0], n[1], 0.0, alpha];
                }
            }
        }
        let rho = |c: f64| rg + (rl - rg) * c;
        let force = |a: usize, lo: usize, hi: usize| {
            let f = 0.5 * (rho(m[lo]) + rho(m[hi])) * g[a];
            let c = face_correction(g, rl - rg, h, a, &planes, &m, lo, hi);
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
}
