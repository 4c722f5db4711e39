//! Magnetic field of a thick (multi-layer) solenoid by the Biot-Savart law.
//!
//! The coil is a winding of rectangular cross-section: radii R1..R2, axial width L,
//! N turns carrying current I, so the turn density is n = N / ((R2 - R1) L) \[1/m^2\].
//! Its field is the superposition of circular loops. The field of one loop of radius
//! a, at axial distance z from its plane and radial distance rho from its axis, is
//! (Smythe, *Static and Dynamic Electricity*, 7.10; Jackson 5.37 in closed form),
//! with alpha^2 = (a - rho)^2 + z^2, beta^2 = (a + rho)^2 + z^2, m = 1 - alpha^2/beta^2:
//!
//!   B_z   = mu0 I / (2 pi beta)       \[ (a^2 - rho^2 - z^2)/alpha^2 E(m) + K(m) \]
//!   B_rho = mu0 I z / (2 pi beta rho) \[ (a^2 + rho^2 + z^2)/alpha^2 E(m) - K(m) \]
//!
//! K and E are the complete elliptic integrals (parameter m = k^2), computed by the
//! arithmetic-geometric mean. The winding is then integrated by composite
//! Gauss-Legendre quadrature over (a, h).
//!
//! Frames: the coil axis is the x axis of the coil frame, its centre the origin.
//! All lengths in m, current in A, fields in T.

use crate::quadrature::GaussLegendre;
use std::f64::consts::PI;

/// Vacuum permeability \[H/m\] (CODATA 2018 value; 4 pi 1e-7 to 1e-9 relative).
pub const MU0: f64 = 1.256_637_062_12e-6;

/// Complete elliptic integrals K(m) and E(m), parameter m = k^2 in [0, 1).
///
/// AGM iteration (Abramowitz & Stegun 17.6): K = pi / (2 M(1, sqrt(1-m))),
/// E = K (1 - sum 2^(n-1) c_n^2).
pub fn elliptic_ke(m: f64) -> (f64, f64) {
    let mut a = 1.0;
    let mut b = (1.0 - m).max(0.0).sqrt();
    let mut sum = 0.5 * m; // 2^(-1) c_0^2 with c_0 = sqrt(m)
    let mut pow2 = 0.5;
    for _ in 0..40 {
        let c = 0.5 * (a - b);
        let an = 0.5 * (a + b);
        let bn = (a * b).sqrt();
        pow2 *= 2.0;
        sum += pow2 * c * c;
        a = an;
        b = bn;
        if c.abs() < 1e-16 * a {
            break;
        }
    }
    let k = PI / (2.0 * a);
    (k, k * (1.0 - sum))
}

/// Axial and radial field \[T\] of one circular loop of radius `a` \[m\] carrying
/// `current` \[A\], at axial distance `z` and radial distance `rho` (>= 0).
pub fn loop_field(a: f64, current: f64, z: f64, rho: f64) -> (f64, f64) {
    let c = MU0 * current / (2.0 * PI);
    if rho < 1e-12 * a {
        // On the axis: B_z = mu0 I a^2 / (2 (a^2 + z^2)^{3/2}), B_rho = 0.
        let r2 = a * a + z * z;
        return (MU0 * current * a * a / (2.0 * r2 * r2.sqrt()), 0.0);
    }
    let alpha2 = (a - rho).powi(2) + z * z;
    let beta2 = (a + rho).powi(2) + z * z;
    let beta = beta2.sqrt();
    let m = 1.0 - alpha2 / beta2;
    let (k, e) = elliptic_ke(m);
    let bz = c / beta * ((a * a - rho * rho - z * z) / alpha2 * e + k);
    let brho = c * z / (beta * rho) * ((a * a + rho * rho + z * z) / alpha2 * e - k);
    (bz, brho)
}

/// A thick solenoid of rectangular winding cross-section.
#[derive(Debug, Clone)]
pub struct ThickSolenoid {
    /// Inner winding radius R1 \[m\].
    pub inner_radius: f64,
    /// Outer winding radius R2 \[m\].
    pub outer_radius: f64,
    /// Axial winding width L \[m\].
    pub width: f64,
    /// Number of turns N.
    pub turns: f64,
    /// Current I \[A\]; positive gives B_x > 0 at the centre.
    pub current: f64,
    /// Quadrature over the winding: (radial, axial) node lists with weights.
    rule_r: Vec<(f64, f64)>,
    rule_h: Vec<(f64, f64)>,
}

impl ThickSolenoid {
    /// The paper's coil: 25/33 mm winding diameters, 10 mm wide, 910 turns, 0.716 A.
    pub fn paper() -> Self {
        Self::new(12.5e-3, 16.5e-3, 10e-3, 910.0, 0.716)
    }

    /// A solenoid with a default quadrature of 4 panels x 6 Gauss points per direction,
    /// enough for 1e-8 relative accuracy at points a few mm outside the winding.
    pub fn new(inner_radius: f64, outer_radius: f64, width: f64, turns: f64, current: f64) -> Self {
        Self::with_quadrature(inner_radius, outer_radius, width, turns, current, 4, 6)
    }

    /// As [`ThickSolenoid::new`] with `panels` x `points` Gauss-Legendre in each of a and h.
    pub fn with_quadrature(
        inner_radius: f64,
        outer_radius: f64,
        width: f64,
        turns: f64,
        current: f64,
        panels: usize,
        points: usize,
    ) -> Self {
        let g = GaussLegendre::new(points);
        let rule_r = g.composite(inner_radius, outer_radius, panels);
        let rule_h = g.composite(-0.5 * width, 0.5 * width, panels);
        Self {
            inner_radius,
            outer_radius,
            width,
            turns,
            current,
            rule_r,
            rule_h,
        }
    }

    /// Turn density n = N / ((R2 - R1) L) \[1/m^2\].
    pub fn turn_density(&self) -> f64 {
        self.turns / ((self.outer_radius - self.inner_radius) * self.width)
    }

    /// Field (B_axial, B_radial) \[T\] at axial coordinate `x` and radial distance `rho`
    /// in the coil frame.
    pub fn field(&self, x: f64, rho: f64) -> (f64, f64) {
        let n = self.turn_density();
        let (mut bx, mut br) = (0.0, 0.0);
        for &(a, wa) in &self.rule_r {
            for &(h, wh) in &self.rule_h {
                let (bz, brho) = loop_field(a, self.current, x - h, rho);
                bx += wa * wh * bz;
                br += wa * wh * brho;
            }
        }
        (n * bx, n * br)
    }

    /// Axial field B_x \[T\] at the Cartesian point (x, y, z) of the coil frame.
    pub fn bx_at(&self, x: f64, y: f64, z: f64) -> f64 {
        self.field(x, (y * y + z * z).sqrt()).0
    }

    /// Closed-form on-axis field of the thick solenoid \[T\] at axial coordinate `x`:
    /// B = mu0 J / 2 \[ w ln((R2 + sqrt(R2^2 + w^2)) / (R1 + sqrt(R1^2 + w^2))) \]
    /// evaluated between w = x - L/2 and w = x + L/2, with J = n I.
    pub fn on_axis_closed_form(&self, x: f64) -> f64 {
        let (r1, r2) = (self.inner_radius, self.outer_radius);
        let f =
            |w: f64| w * ((r2 + (r2 * r2 + w * w).sqrt()) / (r1 + (r1 * r1 + w * w).sqrt())).ln();
        0.5 * MU0
            * self.turn_density()
            * self.current
            * (f(x + 0.5 * self.width) - f(x - 0.5 * self.width))
    }
}

/// Direct numerical Biot-Savart line integral of the solenoid, for checking: every
/// quadrature loop is cut into `segments` straight segments and
/// dB = mu0 I / (4 pi) dl x r / |r|^3 is summed. Returns (B_x, B_y, B_z) \[T\] at a
/// Cartesian point of the coil frame (x along the coil axis).
pub fn biot_savart_line_integral(coil: &ThickSolenoid, p: [f64; 3], segments: usize) -> [f64; 3] {
    let n = coil.turn_density();
    let mut b = [0.0; 3];
    for &(a, wa) in &coil.rule_r {
        for &(h, wh) in &coil.rule_h {
            let weight = n * wa * wh; // turns represented by this loop
            for s in 0..segments {
                // midpoint rule in angle: spectrally accurate for a periodic integrand
                let t0 = 2.0 * PI * s as f64 / segments as f64;
                let t1 = 2.0 * PI * (s + 1) as f64 / segments as f64;
                let tm = 0.5 * (t0 + t1);
                // loop in the y-z plane at x = h, current circulating +y -> +z (B_x > 0 inside)
                let q = [h, a * tm.cos(), a * tm.sin()];
                let dl = [0.0, a * (t1.cos() - t0.cos()), a * (t1.sin() - t0.sin())];
                let r = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
                let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
                let inv = MU0 * coil.current * weight / (4.0 * PI * r2 * r2.sqrt());
                b[0] += inv * (dl[1] * r[2] - dl[2] * r[1]);
                b[1] += inv * (dl[2] * r[0] - dl[0] * r[2]);
                b[2] += inv * (dl[0] * r[1] - dl[1] * r[0]);
            }
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_coil() -> ThickSolenoid {
        ThickSolenoid::paper()
    }

    #[test]
    fn elliptic_integrals_known_values() {
        let (k, e) = elliptic_ke(0.0);
        assert!((k - PI / 2.0).abs() < 1e-15 && (e - PI / 2.0).abs() < 1e-15);
        // m = 0.5: K = 1.854074677301372, E = 1.350643881047675 (A&S table 17.1)
        let (k, e) = elliptic_ke(0.5);
        assert!((k - 1.854_074_677_301_372).abs() < 1e-13);
        assert!((e - 1.350_643_881_047_675).abs() < 1e-13);
    }

    #[test]
    fn on_axis_matches_closed_form() {
        let c = paper_coil();
        for &x in &[0.0, 3e-3, 10e-3, 20e-3, 45e-3, -30e-3] {
            let num = c.field(x, 0.0).0;
            let cf = c.on_axis_closed_form(x);
            assert!(((num - cf) / cf).abs() < 1e-9, "x={x} num={num} cf={cf}");
        }
        // Order of magnitude: centre field mu0 n I (R2-R1) ~ tens of mT.
        assert!(c.on_axis_closed_form(0.0) > 0.02 && c.on_axis_closed_form(0.0) < 0.05);
    }

    #[test]
    fn elliptic_form_matches_line_integral_off_axis() {
        let c = ThickSolenoid::with_quadrature(12.5e-3, 16.5e-3, 10e-3, 910.0, 0.716, 2, 4);
        for &(x, y, z) in &[
            (-20e-3f64, 10e-3f64, 0.0f64),
            (5e-3, 3e-3, 4e-3),
            (30e-3, 20e-3, -5e-3),
        ] {
            let rho = f64::hypot(y, z);
            let (bx, br) = c.field(x, rho);
            let b = biot_savart_line_integral(&c, [x, y, z], 4000);
            let scale = bx.abs().max(br.abs());
            assert!((b[0] - bx).abs() < 1e-6 * scale, "Bx {} vs {}", b[0], bx);
            let br_line = (b[1] * y + b[2] * z) / rho;
            assert!(
                (br_line - br).abs() < 1e-6 * scale,
                "Br {} vs {}",
                br_line,
                br
            );
        }
    }

    #[test]
    fn divergence_free_off_axis() {
        // (1/rho) d(rho B_rho)/drho + dB_x/dx = 0, checked by central differences.
        let c = paper_coil();
        let (x, rho, h) = (-15e-3, 8e-3, 1e-5);
        let dbx = (c.field(x + h, rho).0 - c.field(x - h, rho).0) / (2.0 * h);
        let f = |r: f64| r * c.field(x, r).1;
        let dr = (f(rho + h) - f(rho - h)) / (2.0 * h) / rho;
        assert!((dbx + dr).abs() < 1e-6 * dbx.abs(), "{dbx} {dr}");
    }
}
