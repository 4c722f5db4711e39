//! Reduced-order fluid model: closed-form estimates of the liquid's forces on a
//! capsule lying on the bottom of a partly filled tube.
//!
//! Every term is a named physical estimate whose coefficient can be overridden from
//! the case file, so that CFD runs (or experiments) can calibrate it later. Forces
//! are along x (the tube axis), u is the shell velocity, mu and rho the liquid's.
//!
//! * **Buoyancy** (vertical): rho_l g V_sub + rho_g g (V - V_sub), with V_sub the exact
//!   submerged volume ([`crate::geometry`]).
//! * **Shear** F_s = -mu u c_s, c_s \[m\] integrated along the capsule (station s,
//!   local radius r(s)):
//!   - the lubrication film between the shell and the wall. A cylinder of radius r
//!     sliding along its axis over a conformal wall with clearance
//!     h(z) = h_f + z^2 / (2 R_eff) carries a Couette shear mu u / h(z); integrating
//!     across z gives pi sqrt(2 R_eff / h_f) per unit length. The minimum clearance
//!     h_f (roughness of the tissue, film thickness) is not known from the paper; it is
//!     the case key `fluid.reduced.film_thickness` and the model's largest uncertainty.
//!   - the wetted outer shell, by the concentric annular Couette solution
//!     (`../shared/reference/stokes_bodies.md`, open tube): 2 pi / ln(R_t / r) per unit
//!     length, times the wetted fraction of the perimeter.
//! * **Blockage** F_b = -mu u c_b: the liquid the capsule displaces, Q = u A_sub, must
//!   flow back through the open part of the pool beside it (A_open, hydraulic
//!   diameter D_h = 4 A_open / P_solid) over the length L_eq = V_sub / A_sub.
//!   Poiseuille's law with the hydraulic diameter, dp/dx = 32 mu u_back / D_h^2, gives
//!   a pressure difference Delta p acting on A_sub:
//!   c_b = f_back 32 L_eq A_sub^2 / (A_open D_h^2). f_back = 1 is the quasi-steady
//!   long-pool limit (all displaced liquid returns past the capsule, an upper
//!   bound); f_back = 0 is the opposite limit where it piles up ahead (bow wave).
//! * **Form drag** F_f = -1/2 rho C_f A_sub u |u|, the inertial correction; negligible
//!   at the Reynolds numbers of the paper's cases (Re = rho u 2R / mu of order 0.1-1).
//! * **Added mass** m_a = C_a rho V_sub + f_back rho L_eq A_sub^2 / A_open: Lamb's
//!   potential-flow coefficient of a prolate spheroid of the capsule's aspect ratio
//!   along its axis (Lamb, *Hydrodynamics*, 373), plus the kinetic energy of the
//!   back-flow, whose speed is u A_sub / A_open.
//!
//! Neglected: gas drag (viscosity ratio ~ 1e-4), end effects of the long-body
//! estimates, the free surface's deformation, unsteady (history) forces.

use crate::fluid::{FluidModel, ForceBreakdown, SurfacePressure};
use crate::geometry::{segment_area, CapsuleShape};
use crate::quadrature::GaussLegendre;
use std::f64::consts::PI;

/// Inputs of the reduced model \[SI\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReducedFluidParams {
    /// Capsule shape.
    pub shape: CapsuleShape,
    /// Radius of the lumen (tube inner radius minus wall layer) \[m\].
    pub lumen_radius: f64,
    /// Liquid depth above the capsule's lowest line \[m\].
    pub depth: f64,
    /// Liquid density \[kg/m^3\].
    pub density: f64,
    /// Liquid dynamic viscosity \[Pa s\].
    pub viscosity: f64,
    /// Gas density \[kg/m^3\].
    pub gas_density: f64,
    /// Gravitational acceleration \[m/s^2\].
    pub gravity: f64,
    /// Minimum lubrication clearance h_f under the capsule \[m\].
    pub film_thickness: f64,
    /// Fraction f_back of the displaced liquid that flows back past the capsule.
    pub back_flow: f64,
    /// Form drag coefficient C_f.
    pub form_drag: f64,
    /// Override of the added-mass coefficient C_a (None: Lamb's spheroid value).
    pub added_mass_coefficient: Option<f64>,
    /// Override of the shear coefficient c_s \[m\].
    pub shear_coefficient: Option<f64>,
    /// Override of the blockage coefficient c_b \[m\].
    pub blockage_coefficient: Option<f64>,
}

/// The reduced model with its coefficients evaluated once per geometry.
#[derive(Debug, Clone)]
pub struct ReducedFluid {
    p: ReducedFluidParams,
    /// Shear coefficient c_s \[m\].
    pub c_shear: f64,
    /// Blockage coefficient c_b \[m\].
    pub c_block: f64,
    /// Added mass \[kg\].
    pub m_added: f64,
    /// Added-mass coefficient C_a used.
    pub ca: f64,
    /// Submerged volume \[m^3\].
    pub v_sub: f64,
    /// Submerged cross-section of the cylinder \[m^2\].
    pub a_sub: f64,
    /// Open liquid cross-section beside the capsule \[m^2\].
    pub a_open: f64,
    /// Buoyancy (vertical) \[N\].
    pub buoyancy: f64,
}

/// Lamb's axial added-mass coefficient of a prolate spheroid of aspect ratio
/// lambda = a / b >= 1: alpha0 = 2 (1 - e^2) / e^3 (atanh e - e), k1 = alpha0 / (2 - alpha0).
pub fn prolate_added_mass_coefficient(aspect: f64) -> f64 {
    if aspect <= 1.0 + 1e-9 {
        return 0.5;
    }
    let e = (1.0 - 1.0 / (aspect * aspect)).sqrt();
    let alpha0 = 2.0 * (1.0 - e * e) / e.powi(3) * (e.atanh() - e);
    alpha0 / (2.0 - alpha0)
}

/// Calls `f(local radius, local depth, weight)` at the quadrature stations along the
/// capsule whose lowest point lies below the liquid level `depth` (composite Gauss).
fn for_wet_stations(sh: &CapsuleShape, depth: f64, mut f: impl FnMut(f64, f64, f64)) {
    let g = GaussLegendre::new(4);
    let half = 0.5 * sh.total_length();
    for (s, w) in g.composite(-half, half, 64) {
        let rl = sh.radius_at(s);
        if rl <= 0.0 {
            continue;
        }
        // the local circle's lowest point above the wall
        let dl = depth - (sh.radius - rl);
        if dl <= 0.0 {
            continue;
        }
        f(rl, dl, w);
    }
}

/// Shear coefficient \[m\] of the lubrication film between the capsule and a conformal
/// wall of radius `lumen_radius` with minimum clearance `film` \[m\]: the Couette shear
/// mu u / h(z), h(z) = film + lift + z^2 / (2 R_eff), integrated across z and along
/// the wetted length, pi sqrt(2 R_eff / (film + lift)) per unit length (F = -mu u c).
/// Shared by the reduced model and the CFD's sub-grid film.
pub fn film_coefficient(sh: &CapsuleShape, lumen_radius: f64, depth: f64, film: f64) -> f64 {
    let mut c = 0.0;
    for_wet_stations(sh, depth, |rl, _dl, w| {
        let lift = sh.radius - rl;
        c += w * film_per_length(rl, lumen_radius, film + lift);
    });
    c
}

/// Shear coefficient per unit length \[-\] of the film between a circle of radius `r`
/// and the conformal wall of radius `lumen_radius` at the gap `gap` \[m\]:
/// pi sqrt(2 R_eff / gap), R_eff = 1 / (1 / r - 1 / lumen_radius), the integral of
/// 1 / h(z) across the gap h(z) = gap + z^2 / (2 R_eff) (the Couette shear mu u / h).
pub fn film_per_length(r: f64, lumen_radius: f64, gap: f64) -> f64 {
    let r_eff = 1.0 / (1.0 / r - 1.0 / lumen_radius);
    PI * (2.0 * r_eff / gap).sqrt()
}

impl ReducedFluid {
    /// Evaluates the coefficients. Fails when the capsule blocks the pool entirely.
    pub fn new(p: ReducedFluidParams) -> Result<Self, String> {
        let sh = p.shape;
        let (r, rt) = (sh.radius, p.lumen_radius);
        // d: level seen by the capsule (clamped to its height); dt: level in the tube.
        let dt = p.depth.clamp(0.0, 2.0 * rt);
        let d = dt.min(2.0 * r);
        let v_sub = sh.submerged_volume(d);
        let a_sub = sh.segment_area(d);
        let a_pool = segment_area(rt, dt);
        let a_open = a_pool - a_sub;
        let phi = sh.wetted_fraction(d);

        // Shear along the capsule: the film under it plus the wetted annulus.
        let mut c_shear = film_coefficient(&sh, rt, d, p.film_thickness);
        for_wet_stations(&sh, d, |rl, dl, w| {
            let wet = ((rl - dl) / rl).clamp(-1.0, 1.0).acos() / PI;
            c_shear += w * wet * 2.0 * PI / (rt / rl).ln();
        });
        let c_shear = p.shear_coefficient.unwrap_or(c_shear);

        let (c_block, m_back) = if a_sub > 0.0 {
            if a_open <= 1e-3 * a_sub {
                return Err(format!(
                    "the capsule blocks the liquid pool: open area {:.3e} m^2 beside a submerged section of {:.3e} m^2",
                    a_open, a_sub
                ));
            }
            let p_solid = phi * 2.0 * PI * r + 2.0 * rt * ((rt - dt) / rt).clamp(-1.0, 1.0).acos();
            let dh = 4.0 * a_open / p_solid;
            let l_eq = v_sub / a_sub;
            (
                p.back_flow * 32.0 * l_eq * a_sub * a_sub / (a_open * dh * dh),
                p.back_flow * p.density * l_eq * a_sub * a_sub / a_open,
            )
        } else {
            (0.0, 0.0)
        };
        let c_block = p.blockage_coefficient.unwrap_or(c_block);
        let ca = p
            .added_mass_coefficient
            .unwrap_or_else(|| prolate_added_mass_coefficient(sh.total_length() / (2.0 * r)));
        let m_added = ca * p.density * v_sub + m_back;
        let buoyancy = p.gravity * (p.density * v_sub + p.gas_density * (sh.volume() - v_sub));
        Ok(Self {
            p,
            c_shear,
            c_block,
            m_added,
            ca,
            v_sub,
            a_sub,
            a_open,
            buoyancy,
        })
    }

    /// Reynolds number rho |u| 2R / mu at velocity u.
    pub fn reynolds(&self, u: f64) -> f64 {
        self.p.density * u.abs() * 2.0 * self.p.shape.radius / self.p.viscosity
    }

    /// Linear drag coefficient (shear + blockage) \[N s/m\].
    pub fn linear_drag(&self) -> f64 {
        self.p.viscosity * (self.c_shear + self.c_block)
    }

    /// The parameters this model was built from.
    pub fn params(&self) -> &ReducedFluidParams {
        &self.p
    }
}

impl FluidModel for ReducedFluid {
    fn name(&self) -> &str {
        "reduced"
    }
    fn added_mass(&self) -> f64 {
        self.m_added
    }
    fn axial_force(&self, u: f64) -> f64 {
        self.breakdown(u).total()
    }
    fn breakdown(&self, u: f64) -> ForceBreakdown {
        let mu = self.p.viscosity;
        ForceBreakdown {
            shear: -mu * self.c_shear * u,
            blockage: -mu * self.c_block * u,
            form: -0.5 * self.p.density * self.p.form_drag * self.a_sub * u * u.abs(),
        }
    }
    fn vertical_force(&self) -> f64 {
        self.buoyancy
    }
    fn surface_pressure(&self, u: f64, a: f64) -> Option<SurfacePressure> {
        if self.a_sub <= 0.0 {
            return None;
        }
        let (rho, g, r) = (self.p.density, self.p.gravity, self.p.shape.radius);
        let d = self.p.depth.clamp(0.0, 2.0 * r);
        // Front-to-back difference that drives the back-flow and accelerates it.
        let dp = (self.p.viscosity * self.c_block * u.abs()
            + (self.m_added - self.ca * rho * self.v_sub) * a.abs())
            / self.a_sub;
        let max = rho * g * self.p.depth.max(0.0) + 0.5 * dp + 0.5 * rho * u * u;
        // Mean hydrostatic pressure over the wetted arc: rho g (d - R + R sin(th)/th).
        let th = ((r - d) / r).clamp(-1.0, 1.0).acos();
        let mean = if th > 0.0 {
            rho * g * (d - r + r * th.sin() / th)
        } else {
            0.0
        };
        Some(SurfacePressure { max, mean })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::LengthRule;

    fn params(coverage: f64) -> ReducedFluidParams {
        ReducedFluidParams {
            shape: CapsuleShape::new(26e-3, 5.5e-3, 5.5e-3, LengthRule::KeepTotal).unwrap(),
            lumen_radius: 12e-3,
            depth: coverage * 11e-3,
            density: 1060.0,
            viscosity: 0.3,
            gas_density: 1.25,
            gravity: 9.81,
            film_thickness: 50e-6,
            back_flow: 1.0,
            form_drag: 0.4,
            added_mass_coefficient: None,
            shear_coefficient: None,
            blockage_coefficient: None,
        }
    }

    #[test]
    fn lamb_coefficient_limits() {
        assert!((prolate_added_mass_coefficient(1.0) - 0.5).abs() < 1e-12);
        // Lamb's table: a/b = 2 -> 0.210, a/b = 2.99 -> 0.122 (Hydrodynamics, 373).
        assert!((prolate_added_mass_coefficient(2.0) - 0.210).abs() < 1e-3);
        assert!((prolate_added_mass_coefficient(2.99) - 0.122).abs() < 1.5e-3);
        // Near the sphere the series limit is continuous.
        assert!((prolate_added_mass_coefficient(1.001) - 0.5).abs() < 2e-3);
    }

    #[test]
    fn buoyancy_is_archimedes() {
        let f = ReducedFluid::new(params(0.5)).unwrap();
        let v = f.p.shape.volume();
        let expect = 9.81 * (1060.0 * 0.5 * v + 1.25 * 0.5 * v);
        assert!((f.vertical_force() - expect).abs() < 1e-12 * expect);
    }

    #[test]
    fn forces_oppose_motion_and_scale_with_viscosity() {
        let f = ReducedFluid::new(params(0.5)).unwrap();
        assert!(f.axial_force(0.01) < 0.0 && f.axial_force(-0.01) > 0.0);
        let mut p = params(0.5);
        p.viscosity = 0.6;
        let g = ReducedFluid::new(p).unwrap();
        let (a, b) = (f.breakdown(0.01), g.breakdown(0.01));
        assert!((b.shear / a.shear - 2.0).abs() < 1e-12);
        assert!((b.blockage / a.blockage - 2.0).abs() < 1e-12);
    }

    #[test]
    fn film_term_matches_lubrication_integral_for_a_cylinder() {
        // With no blockage and a deep pool the shear coefficient per unit length of the
        // cylindrical part equals pi sqrt(2 R_eff / h_f) + 2 pi phi / ln(R_t / R).
        let mut p = params(1.0);
        p.shape = CapsuleShape::new(40e-3, 5.5e-3, 1e-9, LengthRule::KeepTotal).unwrap();
        let f = ReducedFluid::new(p).unwrap();
        let r_eff: f64 = 1.0 / (1.0 / 5.5e-3 - 1.0 / 12e-3);
        let per_len = PI * (2.0 * r_eff / 50e-6).sqrt() + 2.0 * PI / (12.0f64 / 5.5).ln();
        let expect = per_len * 40e-3;
        assert!(
            (f.c_shear - expect).abs() < 1e-3 * expect,
            "{} {}",
            f.c_shear,
            expect
        );
    }
}
