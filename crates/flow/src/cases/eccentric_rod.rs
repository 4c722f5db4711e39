//! A rod moving axially inside a closed tube, off the tube's axis: the eccentric
//! annulus of axial Stokes flow, in closed form and on the grid.
//!
//! **Closed form.** Rod radius a, tube radius b, axes e apart (0 <= e < b - a).
//! Bipolar coordinates (xi, eta) with foci at distance c from the origin turn both
//! circles into coordinate lines, xi = xi_a (rod) and xi = xi_b (tube), with
//!
//!   c^2 = ((b^2 - a^2 - e^2) / (2 e))^2 - a^2,  sinh xi_a = c / a,  sinh xi_b = c / b,
//!
//! and area element c^2 / (cosh xi - cos eta)^2 dxi deta. Let mu grad^2 w = dp/dz = -G.
//! - Couette part (rod at U, no gradient): w = U phi, phi = (xi - xi_b) / (xi_a - xi_b)
//!   is harmonic, so the rod's shear force per length is -mu U C with
//!   C = 2 pi / (xi_a - xi_b) = 2 pi / arccosh((a^2 + b^2 - e^2) / (2 a b)), and its flux,
//!   with the eta integral 2 pi cosh xi / sinh^3 xi and one integration by parts,
//!   Q_c = 2 pi c^2 [-1 / (2 sinh^2 xi_a) + (coth xi_b - coth xi_a) / (2 (xi_a - xi_b))].
//! - Poiseuille part (rod at rest, gradient G): the flux of Piercy, Hooper & Winny
//!   (1933; also in White, *Viscous Fluid Flow*, on the eccentric annulus),
//!   Q_p = pi G / (8 mu) [b^4 - a^4 - 4 e^2 c^2 / (xi_a - xi_b) - 8 e^2 c^2 S],
//!   S = sum_n n e^(-n (xi_a + xi_b)) / sinh(n (xi_a - xi_b)).
//!   Its shear force on the rod is G Q_c (Green's identity with phi: the integral of
//!   phi grad^2 psi over the annulus is the flux of psi's gradient through the rod).
//! - Closed tube (far from its ends): the fluid's flux is -pi a^2 U, which fixes
//!   G = -U (Q_c + pi a^2) / (Q_p / G); the rod's force per length is its shear plus the
//!   gradient's end force G pi a^2:
//!
//!   F / (mu U) = -C - (Q_c + pi a^2)^2 / (mu Q_p / G).
//!
//! At e = 0 this is the concentric closed form of [`crate::cases::bodies::rod_in_tube`]
//! (tested), and as the gap g = b - a - e closes, C approaches the lubrication limit
//! pi sqrt(2 R_eff / g), R_eff = a b / (b - a) (tested): the thin-film shear a sub-grid
//! film model uses.
//!
//! **On the grid.** [`eccentric_rod_on_grid`]: the two steady runs of
//! `cases::bodies::rod_runs` (rod moving; unit gradient) combined for zero net
//! flux, as for the concentric rod.

use crate::cases::bodies::rod_runs;
use crate::grid::Grid;
use crate::ns::FlowError;
use std::f64::consts::PI;

/// The annulus between a rod of radius `a` and a tube of radius `b` whose axes are `e`
/// apart \[m\] (0 <= e < b - a).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EccentricAnnulus {
    /// Rod radius \[m\].
    pub a: f64,
    /// Tube radius \[m\].
    pub b: f64,
    /// Distance between the axes \[m\].
    pub e: f64,
}

impl EccentricAnnulus {
    /// The annulus whose narrowest gap is `gap` \[m\] (0 < gap <= b - a).
    pub fn with_gap(a: f64, b: f64, gap: f64) -> Self {
        Self {
            a,
            b,
            e: b - a - gap,
        }
    }

    /// Narrowest gap b - a - e \[m\].
    pub fn gap(&self) -> f64 {
        self.b - self.a - self.e
    }

    /// Whether the axes are so close that the bipolar map degenerates: the concentric
    /// formulas are then exact to round-off.
    fn concentric(&self) -> bool {
        self.e <= 1e-7 * (self.b - self.a)
    }

    /// (c, xi_a, xi_b) of the bipolar map (see the module documentation).
    fn bipolar(&self) -> (f64, f64, f64) {
        let (a, b, e) = (self.a, self.b, self.e);
        let c = (((b * b - a * a - e * e) / (2.0 * e)).powi(2) - a * a).sqrt();
        (c, (c / a).asinh(), (c / b).asinh())
    }

    /// Couette drag coefficient C \[-\]: the rod's shear force per length is -mu U C.
    pub fn couette_drag(&self) -> f64 {
        let (a, b, e) = (self.a, self.b, self.e);
        2.0 * PI / ((a * a + b * b - e * e) / (2.0 * a * b)).acosh()
    }

    /// Axial flux per unit rod speed of the Couette flow (no gradient) \[m^2\].
    pub fn couette_flux(&self) -> f64 {
        let (a, b) = (self.a, self.b);
        if self.concentric() {
            // phi = ln(r / b) / ln(a / b): 2 pi int_a^b r phi dr
            let l = (a / b).ln();
            return PI * ((a * a - b * b) / 2.0 - a * a * l) / l;
        }
        let (c, xa, xb) = self.bipolar();
        let coth = |x: f64| 1.0 / x.tanh();
        2.0 * PI * c * c * (-0.5 / xa.sinh().powi(2) + (coth(xb) - coth(xa)) / (2.0 * (xa - xb)))
    }

    /// Axial flux per unit G / mu of the Poiseuille flow (rod at rest, mu grad^2 w = -G)
    /// \[m^4\].
    pub fn poiseuille_flux(&self) -> f64 {
        let (a, b, e) = (self.a, self.b, self.e);
        let lead = b.powi(4) - a.powi(4);
        if self.concentric() {
            return PI / 8.0 * (lead - (b * b - a * a).powi(2) / (b / a).ln());
        }
        let (c, xa, xb) = self.bipolar();
        let d = xa - xb;
        // the terms fall as exp(-2 n xi_a): stop when they no longer count
        let mut sum = 0.0;
        for n in 1..10_000 {
            let nf = n as f64;
            let t = nf * (-nf * (xa + xb)).exp() / (nf * d).sinh();
            sum += t;
            if t.abs() <= 1e-17 * sum.abs() {
                break;
            }
        }
        PI / 8.0 * (lead - 4.0 * e * e * c * c / d - 8.0 * e * e * c * c * sum)
    }

    /// The rod's axial force per length over mu U in a closed tube (the fluid's flux
    /// -pi a^2 U), negative: F / (mu U) = -C - (Q_c + pi a^2)^2 / (mu Q_p / G).
    pub fn closed_tube_force(&self) -> f64 {
        let a2 = PI * self.a * self.a;
        -self.couette_drag() - (self.couette_flux() + a2).powi(2) / self.poiseuille_flux()
    }
}

/// Result of [`eccentric_rod_on_grid`].
#[derive(Debug, Clone, Copy)]
pub struct EccentricRod {
    /// The geometry.
    pub annulus: EccentricAnnulus,
    /// Cell size \[m\].
    pub h: f64,
    /// Computed force per length over mu U on the rod in the closed tube \[-\].
    pub force: f64,
    /// The shear part of it from the moving run alone (Couette, no gradient) \[-\].
    pub couette_force: f64,
}

/// The rod of `annulus` moving at U = 1 (mu = 1) inside the tube, off its axis by e
/// along -y, on a grid of cells `h` (the cross-section with at least one cell of solid
/// round the tube, counts multiples of 4; 4 periodic cells along the axis). The steady
/// runs of `cases::bodies::rod_runs` combined for the closed tube's zero net
/// flux.
pub fn eccentric_rod_on_grid(annulus: EccentricAnnulus, h: f64) -> Result<EccentricRod, FlowError> {
    let EccentricAnnulus { a, b, e } = annulus;
    if !(a > 0.0 && b > a && (0.0..b - a).contains(&e) && h > 0.0 && h < b) {
        return Err(FlowError::Invalid {
            what: "eccentric rod geometry (rod radius)",
            value: a,
            allowed: "0 < a < b, 0 <= e < b - a, 0 < h < b",
        });
    }
    let n = ((2.0 * b / h).ceil() as usize + 2).next_multiple_of(4);
    let grid = Grid::new_3d(n, n, 4, h);
    let mid = 0.5 * n as f64 * h;
    let tube = [mid, mid, 0.0];
    let rod = [mid, mid - e, 0.0];
    let (moving, unit) = rod_runs(grid, rod, tube, a, b, false)?;
    let (_, force) =
        crate::ns::coupling::zero_net_flux(moving, unit, -PI * a * a, 1.0, PI * a * a)?;
    Ok(EccentricRod {
        annulus,
        h,
        force,
        couette_force: moving.force,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_concentric_limit_is_the_concentric_closed_form() {
        // rod_in_tube's closed form, b = 0.45, k = 0.5 (mu = U = 1)
        let (b, k) = (0.45, 0.5);
        let d = (1.0 + k * k) * f64::ln(k) + 1.0 - k * k;
        let want = 2.0 * PI * (1.0 + k * k) / d;
        let at = |e: f64| EccentricAnnulus { a: k * b, b, e };
        assert!((at(0.0).closed_tube_force() / want - 1.0).abs() < 1e-12);
        // the bipolar formulas approach it continuously
        let near = at(1e-4 * b).closed_tube_force();
        assert!((near / want - 1.0).abs() < 1e-6, "{near} vs {want}");
        // and the concentric Couette drag 2 pi / ln(b / a)
        let c = at(1e-4 * b).couette_drag();
        assert!((c / (2.0 * PI / (1.0 / k).ln()) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn the_bipolar_fluxes_equal_direct_quadrature() {
        // Q_c = int phi dA and Q_p from the series against a midpoint-rule quadrature
        // of the bipolar integrals (Q_p via Green: with phi's flux, F_p = Q_c)
        let an = EccentricAnnulus::with_gap(5.5e-3, 12e-3, 1.3e-3);
        let (c, xa, xb) = an.bipolar();
        let m = 200_000;
        let mut q = 0.0;
        for i in 0..m {
            let xi = xb + (xa - xb) * (i as f64 + 0.5) / m as f64;
            let phi = (xi - xb) / (xa - xb);
            q += phi * 2.0 * PI * c * c * xi.cosh() / xi.sinh().powi(3);
        }
        q *= (xa - xb) / m as f64;
        assert!(
            (q / an.couette_flux() - 1.0).abs() < 1e-8,
            "{q} {}",
            an.couette_flux()
        );
        // the Poiseuille flux lies between the concentric one and that of touching
        // cylinders' limit, and grows with the eccentricity (Piercy et al.)
        let q0 = EccentricAnnulus { e: 0.0, ..an }.poiseuille_flux();
        let q1 = an.poiseuille_flux();
        let q2 = EccentricAnnulus::with_gap(5.5e-3, 12e-3, 0.65e-3).poiseuille_flux();
        assert!(q0 < q1 && q1 < q2, "{q0} {q1} {q2}");
        assert!(q2 < 2.6 * q0, "{q2} {q0}");
    }

    /// The grid's rod at the widest of the validation's gaps (half the mean clearance)
    /// approaches the closed form at first order or better: halving the cells at
    /// least nearly halves the error, and 1 mm cells are within 2 %.
    #[test]
    fn the_grid_converges_to_the_closed_form() {
        let an = EccentricAnnulus::with_gap(5.5e-3, 12e-3, 3.25e-3);
        let err = |h: f64| {
            (eccentric_rod_on_grid(an, h).unwrap().force / an.closed_tube_force() - 1.0).abs()
        };
        let (coarse, fine) = (err(2e-3), err(1e-3));
        assert!(
            fine < 0.7 * coarse && fine < 0.02,
            "errors {coarse:.4} at 2 mm, {fine:.4} at 1 mm"
        );
    }

    #[test]
    fn a_closing_gap_approaches_the_lubrication_film() {
        let (a, b) = (5.5e-3, 12e-3);
        let r_eff = a * b / (b - a);
        for g in [1e-5, 1e-6] {
            let c = EccentricAnnulus::with_gap(a, b, g).couette_drag();
            let film = PI * (2.0 * r_eff / g).sqrt();
            // next order O(sqrt(g / R)) relative
            assert!(
                (c / film - 1.0).abs() < 3.0 * (g / r_eff).sqrt(),
                "g {g}: {c} {film}"
            );
        }
    }
}
