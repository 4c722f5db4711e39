//! Capsule shape: a circular cylinder of radius R closed by two semi-ellipsoidal
//! ends of axial semi-axis L_a and radial semi-axis R (L_a = R gives hemispheres).
//!
//! The capsule lies with its axis horizontal and its lowest generator on the wall.
//! "Depth" d is the liquid level above that lowest line (0 <= d <= 2R).
//!
//! Submerged volume, exactly: a horizontal plane cuts the cylinder in a circular
//! segment of area A(d) = R^2 acos((R-d)/R) - (R-d) sqrt(2Rd - d^2); it cuts the two
//! ends, which together form an ellipsoid with semi-axes (L_a, R, R), in a cap whose
//! volume is (L_a/R) times the sphere cap pi d^2 (3R - d) / 3 (the ellipsoid is a
//! sphere stretched along x, and stretching along x scales every volume below a
//! horizontal plane by L_a / R). So V(d) = L_cyl A(d) + (L_a/R) pi d^2 (3R - d)/3.

use std::f64::consts::PI;

/// How the total length responds when the end semi-axis L_a changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LengthRule {
    /// Total length is fixed; the cylinder shortens as L_a grows (default; the paper's
    /// prototype is 26 mm long whatever the ends).
    KeepTotal,
    /// The cylinder length is fixed at its value for hemispherical ends (L - 2R);
    /// the total length grows with L_a.
    KeepCylinder,
}

/// Resolved capsule geometry \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CapsuleShape {
    /// Radius R \[m\].
    pub radius: f64,
    /// Axial semi-axis of each end, L_a \[m\].
    pub end_semi_axis: f64,
    /// Length of the cylindrical part \[m\], >= 0.
    pub cylinder_length: f64,
}

impl CapsuleShape {
    /// Builds the shape from the nominal total length `length` (with hemispherical
    /// ends), the radius and L_a, following `rule`. Returns None when the cylinder
    /// length would be negative.
    pub fn new(length: f64, radius: f64, end_semi_axis: f64, rule: LengthRule) -> Option<Self> {
        let cylinder_length = match rule {
            LengthRule::KeepTotal => length - 2.0 * end_semi_axis,
            LengthRule::KeepCylinder => length - 2.0 * radius,
        };
        (cylinder_length >= 0.0).then_some(Self {
            radius,
            end_semi_axis,
            cylinder_length,
        })
    }

    /// Total length \[m\].
    pub fn total_length(&self) -> f64 {
        self.cylinder_length + 2.0 * self.end_semi_axis
    }

    /// Diameter 2R \[m\].
    pub fn height(&self) -> f64 {
        2.0 * self.radius
    }

    /// Local radius r(s) \[m\] at axial station s measured from the centre.
    pub fn radius_at(&self, s: f64) -> f64 {
        let half = 0.5 * self.cylinder_length;
        let e = s.abs() - half;
        if e <= 0.0 {
            self.radius
        } else if e >= self.end_semi_axis {
            0.0
        } else {
            self.radius * (1.0 - (e / self.end_semi_axis).powi(2)).sqrt()
        }
    }

    /// Total volume \[m^3\]: pi R^2 L_cyl + (4/3) pi L_a R^2.
    pub fn volume(&self) -> f64 {
        PI * self.radius.powi(2) * (self.cylinder_length + 4.0 / 3.0 * self.end_semi_axis)
    }

    /// Area \[m^2\] of the cylinder's cross-section below depth d (circular segment).
    pub fn segment_area(&self, depth: f64) -> f64 {
        segment_area(self.radius, depth)
    }

    /// Exact submerged volume \[m^3\] at liquid depth `depth` \[m\] above the lowest line.
    pub fn submerged_volume(&self, depth: f64) -> f64 {
        let r = self.radius;
        let d = depth.clamp(0.0, 2.0 * r);
        let cap = PI * d * d * (3.0 * r - d) / 3.0;
        self.cylinder_length * segment_area(r, d) + self.end_semi_axis / r * cap
    }

    /// Fraction of the cylinder's circumference below the liquid level, in \[0, 1\].
    pub fn wetted_fraction(&self, depth: f64) -> f64 {
        let r = self.radius;
        let d = depth.clamp(0.0, 2.0 * r);
        ((r - d) / r).clamp(-1.0, 1.0).acos() / PI
    }
}

/// Area \[m^2\] of the part of a circle of radius r below a horizontal line at height
/// d above its lowest point: r^2 acos((r-d)/r) - (r-d) sqrt(2 r d - d^2).
pub fn segment_area(r: f64, depth: f64) -> f64 {
    let d = depth.clamp(0.0, 2.0 * r);
    let c = ((r - d) / r).clamp(-1.0, 1.0);
    r * r * c.acos() - (r - d) * (2.0 * r * d - d * d).max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn std_shape(la: f64) -> CapsuleShape {
        CapsuleShape::new(26e-3, 5.5e-3, la, LengthRule::KeepTotal).unwrap()
    }

    /// Independent check: slice the capsule along x and integrate the segment areas
    /// of the local circles (centred at height R) by a fine midpoint rule.
    fn sliced_volume(c: &CapsuleShape, depth: f64) -> f64 {
        let n = 200_000;
        let l = c.total_length();
        let h = l / n as f64;
        (0..n)
            .map(|i| {
                let s = -0.5 * l + (i as f64 + 0.5) * h;
                let r = c.radius_at(s);
                // local circle lowest point sits at R - r above the capsule's lowest line
                segment_area(r, depth - (c.radius - r)) * h
            })
            .sum()
    }

    #[test]
    fn full_half_and_empty() {
        let c = std_shape(5.5e-3);
        assert!((c.submerged_volume(11e-3) - c.volume()).abs() < 1e-18);
        assert!((c.submerged_volume(5.5e-3) - 0.5 * c.volume()).abs() < 1e-18);
        assert_eq!(c.submerged_volume(0.0), 0.0);
        // Paper's capsule: 26 mm x 11 mm with hemispherical ends: 2.1226 cm^3.
        assert!(
            (c.volume() * 1e6 - 2.1226).abs() < 1e-3,
            "{}",
            c.volume() * 1e6
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(40))]
        #[test]
        fn closed_form_matches_slicing(la in 1e-3f64..10e-3, frac in 0.0f64..1.0) {
            let c = std_shape(la);
            let d = frac * 11e-3;
            let exact = c.submerged_volume(d);
            let sliced = sliced_volume(&c, d);
            prop_assert!((exact - sliced).abs() < 1e-6 * c.volume(), "{exact} {sliced}");
        }
    }

    #[test]
    fn length_rules() {
        let a = CapsuleShape::new(26e-3, 5.5e-3, 8.5e-3, LengthRule::KeepTotal).unwrap();
        assert!((a.total_length() - 26e-3).abs() < 1e-15);
        let b = CapsuleShape::new(26e-3, 5.5e-3, 8.5e-3, LengthRule::KeepCylinder).unwrap();
        assert!((b.total_length() - 32e-3).abs() < 1e-15);
        assert!(CapsuleShape::new(26e-3, 5.5e-3, 14e-3, LengthRule::KeepTotal).is_none());
    }
}
