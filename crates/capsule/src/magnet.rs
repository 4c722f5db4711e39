//! The T-shaped permanent magnet and the axial force on it in a coil's field.
//!
//! The magnet is uniformly magnetised along the capsule axis (+x) with magnetisation
//! M \[A/m\]. It is a head cylinder (diameter d_h, length l_h) and a coaxial tail
//! cylinder (d_t, l_t); by default the head faces forward (+x). The axial force in an
//! external field B is (paper Eq. 8 generalised from the point dipole)
//!
//!   F_x = integral over V of (M . grad) B_x dV = M integral over V of dB_x/dx dV,
//!
//! and since the integrand is an x-derivative the x-integration is exact:
//! F_x = M \[ sum over end faces of (n_x integral B_x dA) \], the "magnetic charge"
//! form. [`Magnet::axial_force`] uses that form; [`Magnet::axial_force_volume`]
//! integrates the volume form with a central-difference gradient, as a check.
//! Far from the coil both tend to the dipole limit m dB_x/dx with m = M V.
//!
//! Lengths in m, M in A/m, B in T, force in N.

use crate::quadrature::GaussLegendre;
use crate::solenoid::ThickSolenoid;
use std::f64::consts::PI;

/// Geometry and magnetisation of the T-shaped magnet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Magnet {
    /// Head diameter \[m\].
    pub head_diameter: f64,
    /// Head length \[m\].
    pub head_length: f64,
    /// Tail diameter \[m\].
    pub tail_diameter: f64,
    /// Tail length \[m\].
    pub tail_length: f64,
    /// Magnetisation along +x \[A/m\].
    pub magnetisation: f64,
    /// Whether the head is the forward (+x) end.
    pub head_forward: bool,
}

/// A coaxial cylinder of the magnet, in magnet coordinates (x from the centroid).
struct Segment {
    radius: f64,
    x0: f64,
    x1: f64,
}

impl Magnet {
    /// The paper's T-shaped NdFeB magnet: head 7 x 3 mm (forward), tail 4 x 10.2 mm,
    /// M = 8.42e5 A/m.
    pub fn paper() -> Self {
        Magnet {
            head_diameter: 7e-3,
            head_length: 3e-3,
            tail_diameter: 4e-3,
            tail_length: 10.2e-3,
            magnetisation: 8.42e5,
            head_forward: true,
        }
    }

    /// Magnet volume \[m^3\].
    pub fn volume(&self) -> f64 {
        PI * (0.25 * self.head_diameter.powi(2) * self.head_length
            + 0.25 * self.tail_diameter.powi(2) * self.tail_length)
    }

    /// Dipole moment m = M V \[A m^2\].
    pub fn moment(&self) -> f64 {
        self.magnetisation * self.volume()
    }

    /// The two cylinders with axial extents measured from the volume centroid.
    fn segments(&self) -> [Segment; 2] {
        let (rh, rt) = (0.5 * self.head_diameter, 0.5 * self.tail_diameter);
        let vh = PI * rh * rh * self.head_length;
        let vt = PI * rt * rt * self.tail_length;
        // Head occupies [0, lh], tail [-lt, 0] before centring (head forward).
        let xc = (vh * 0.5 * self.head_length - vt * 0.5 * self.tail_length) / (vh + vt);
        let s = if self.head_forward { 1.0 } else { -1.0 };
        let head = (s * (0.0 - xc), s * (self.head_length - xc));
        let tail = (s * (-self.tail_length - xc), s * (0.0 - xc));
        [
            Segment {
                radius: rh,
                x0: head.0.min(head.1),
                x1: head.0.max(head.1),
            },
            Segment {
                radius: rt,
                x0: tail.0.min(tail.1),
                x1: tail.0.max(tail.1),
            },
        ]
    }

    /// Axial force \[N\] on the magnet with its centroid at axial offset `dx` from the
    /// coil centre and height `dy` above the coil axis (coil axis parallel to the
    /// magnet axis), by the exact face form of the volume integral.
    pub fn axial_force(&self, coil: &ThickSolenoid, dx: f64, dy: f64) -> f64 {
        let g = GaussLegendre::new(8);
        let ga = GaussLegendre::new(16);
        // Integral of B_x over a disc (or annulus r0..r1) in the plane x.
        let disc = |x: f64, r0: f64, r1: f64| -> f64 {
            let mut s = 0.0;
            for (r, wr) in g.on(r0, r1) {
                for (phi, wp) in ga.on(0.0, PI) {
                    // symmetric in z -> integrate half the circle and double
                    let (y, z) = (dy + r * phi.cos(), r * phi.sin());
                    s += 2.0 * wr * wp * r * coil.bx_at(x, y, z);
                }
            }
            s
        };
        let [a, b] = self.segments();
        // Each cylinder contributes B_x(front face) - B_x(back face); the shared
        // junction cancels over the smaller radius, so integrate per cylinder.
        let mut f = 0.0;
        for seg in [a, b] {
            f += disc(dx + seg.x1, 0.0, seg.radius) - disc(dx + seg.x0, 0.0, seg.radius);
        }
        self.magnetisation * f
    }

    /// Axial force \[N\] from the volume form M integral dB_x/dx dV, the gradient by a
    /// central difference of step `h` \[m\]. Slower; used to check [`Magnet::axial_force`].
    pub fn axial_force_volume(&self, coil: &ThickSolenoid, dx: f64, dy: f64, h: f64) -> f64 {
        let g = GaussLegendre::new(6);
        let ga = GaussLegendre::new(12);
        let mut f = 0.0;
        for seg in self.segments() {
            for (x, wx) in g.composite(seg.x0, seg.x1, 2) {
                for (r, wr) in g.on(0.0, seg.radius) {
                    for (phi, wp) in ga.on(0.0, PI) {
                        let (y, z) = (dy + r * phi.cos(), r * phi.sin());
                        let grad = (coil.bx_at(dx + x + h, y, z) - coil.bx_at(dx + x - h, y, z))
                            / (2.0 * h);
                        f += 2.0 * wx * wr * wp * r * grad;
                    }
                }
            }
        }
        self.magnetisation * f
    }

    /// Point-dipole force \[N\]: m dB_x/dx at the centroid (central difference, step h).
    pub fn dipole_force(&self, coil: &ThickSolenoid, dx: f64, dy: f64, h: f64) -> f64 {
        let grad = (coil.bx_at(dx + h, dy, 0.0) - coil.bx_at(dx - h, dy, 0.0)) / (2.0 * h);
        self.moment() * grad
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_magnet() -> Magnet {
        Magnet::paper()
    }

    fn paper_coil() -> ThickSolenoid {
        ThickSolenoid::paper()
    }

    #[test]
    fn volume_matches_paper() {
        // Paper: 243.6 mm^3.
        let v = paper_magnet().volume() * 1e9;
        assert!((v - 243.6).abs() < 0.1, "{v}");
    }

    #[test]
    fn face_form_equals_volume_form() {
        let (m, c) = (paper_magnet(), paper_coil());
        for &(dx, dy) in &[(-20e-3, 10e-3), (-35e-3, 0.0), (25e-3, 5e-3)] {
            let a = m.axial_force(&c, dx, dy);
            let b = m.axial_force_volume(&c, dx, dy, 1e-5);
            assert!(((a - b) / a).abs() < 1e-5, "dx={dx}: {a} vs {b}");
        }
    }

    #[test]
    fn dipole_limit_far_away() {
        // The relative correction to the dipole force falls like (size/distance)^2.
        let (m, c) = (paper_magnet(), paper_coil());
        let mut prev = f64::INFINITY;
        for &d in &[0.1, 0.2, 0.4] {
            let f = m.axial_force(&c, -d, 0.0);
            let fd = m.dipole_force(&c, -d, 0.0, 1e-5);
            let rel = ((f - fd) / fd).abs();
            assert!(rel < prev / 3.0, "d={d}: rel={rel} prev={prev}");
            prev = rel;
        }
        assert!(prev < 2e-3, "{prev}");
    }

    #[test]
    fn force_points_towards_coil() {
        let (m, c) = (paper_magnet(), paper_coil());
        assert!(m.axial_force(&c, -20e-3, 10e-3) > 0.0);
        assert!(m.axial_force(&c, 20e-3, 10e-3) < 0.0);
        // Mirror symmetry: flipping the magnet and the offset flips the force.
        let flipped = Magnet {
            head_forward: false,
            ..m
        };
        let (a, b) = (
            m.axial_force(&c, -18e-3, 7e-3),
            flipped.axial_force(&c, 18e-3, 7e-3),
        );
        assert!(((a + b) / a).abs() < 1e-12, "{a} {b}");
    }
}
