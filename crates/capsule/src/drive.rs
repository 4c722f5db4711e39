//! The magnetic drive: a PWM envelope times a force law.
//!
//! Force laws (case key `drive.mode`):
//! * `prescribed`: a fixed amplitude \[N\] while on (the paper's simulations, 10.38 mN).
//! * `coil_following`: the coil is kept at a fixed offset under the capsule (the
//!   experiment's hand-held alignment); the amplitude is the Biot-Savart force at that
//!   pose, computed once.
//! * `coil_fixed`: the coil stays where it starts; the force follows the magnet's
//!   axial offset from the coil, F(x_off + x_m(t)), tabulated once and interpolated.
//!
//! In the coil modes the magnetisation may be calibrated: M is scaled so that the
//! computed force at the initial pose equals a measured force (`drive.calibrate_to`).

use crate::magnet::Magnet;
use crate::pwm::Pwm;
use crate::solenoid::ThickSolenoid;

/// Axial force against axial offset, on a uniform grid, cubic (Catmull-Rom)
/// interpolation; outside the grid the force is computed directly.
#[derive(Debug, Clone)]
pub struct ForceTable {
    x0: f64,
    dx: f64,
    values: Vec<f64>,
    magnet: Magnet,
    coil: ThickSolenoid,
    height: f64,
}

impl ForceTable {
    /// Tabulates the force for offsets in \[x0, x1\] with `n >= 4` points at height
    /// `height` above the coil axis.
    pub fn new(
        magnet: Magnet,
        coil: ThickSolenoid,
        height: f64,
        x0: f64,
        x1: f64,
        n: usize,
    ) -> Self {
        let n = n.max(4);
        let dx = (x1 - x0) / (n - 1) as f64;
        let values = (0..n)
            .map(|i| magnet.axial_force(&coil, x0 + dx * i as f64, height))
            .collect();
        Self {
            x0,
            dx,
            values,
            magnet,
            coil,
            height,
        }
    }

    /// Force \[N\] at axial offset x \[m\] of the magnet centroid from the coil centre.
    pub fn force(&self, x: f64) -> f64 {
        let u = (x - self.x0) / self.dx;
        let n = self.values.len();
        if u < 1.0 || u > (n - 2) as f64 {
            return self.magnet.axial_force(&self.coil, x, self.height);
        }
        let i = (u.floor() as usize).min(n - 3);
        let t = u - i as f64;
        let (p0, p1, p2, p3) = (
            self.values[i - 1],
            self.values[i],
            self.values[i + 1],
            self.values[i + 2],
        );
        // Catmull-Rom: C1, exact for quadratics.
        0.5 * (2.0 * p1
            + (-p0 + p2) * t
            + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t * t
            + (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * t * t * t)
    }
}

/// How the force amplitude is obtained.
#[derive(Debug, Clone)]
pub enum ForceLaw {
    /// Constant amplitude \[N\] while on.
    Constant(f64),
    /// The coil is fixed in space: the force depends on the magnet's axial offset
    /// from the coil, `initial_offset + x_m`.
    FixedCoil {
        /// Tabulated force.
        table: Box<ForceTable>,
        /// Offset of the magnet centroid from the coil centre at x_m = 0 \[m\].
        initial_offset: f64,
    },
}

/// The drive: PWM envelope and force law.
#[derive(Debug, Clone)]
pub struct Drive {
    /// Switching envelope.
    pub pwm: Pwm,
    /// Force while on.
    pub law: ForceLaw,
}

impl Drive {
    /// Magnetic force on the magnet \[N\] at time t with the magnet displaced by `x_m` \[m\],
    /// given that the PWM state is `on` (the integrator holds the state between edges).
    pub fn force(&self, on: bool, x_m: f64) -> f64 {
        if !on {
            return 0.0;
        }
        match &self.law {
            ForceLaw::Constant(a) => *a,
            ForceLaw::FixedCoil {
                table,
                initial_offset,
            } => table.force(initial_offset + x_m),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_interpolates_to_direct_evaluation() {
        let m = Magnet::paper();
        let c = ThickSolenoid::paper();
        let t = ForceTable::new(m, c.clone(), 10e-3, -60e-3, 60e-3, 241);
        for &x in &[-41.3e-3, -20.07e-3, -5.5e-3, 13.3e-3] {
            let direct = m.axial_force(&c, x, 10e-3);
            let peak = m.axial_force(&c, -12e-3, 10e-3).abs();
            assert!(
                (t.force(x) - direct).abs() < 1e-3 * peak,
                "x={x}: {} vs {direct}",
                t.force(x)
            );
        }
    }
}
