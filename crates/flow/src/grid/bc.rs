//! Boundary conditions on the six sides of the domain, and what they mean for the
//! velocity ghost values and for the pressure problem.

/// Boundary behaviour of one domain side for the scalar problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Zero normal gradient.
    Neumann,
    /// Zero value on the boundary face.
    Dirichlet,
    /// Periodic with the opposite side.
    Periodic,
}

/// Condition on one side of the domain. Sides are ordered [x-, x+, y-, y+, z-, z+].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Bc {
    /// No-slip wall moving with the given velocity (its normal component is ignored:
    /// walls do not move through themselves).
    Wall {
        /// Wall velocity.
        velocity: [f64; 3],
    },
    /// Zero normal velocity, zero tangential stress.
    FreeSlip,
    /// Prescribed inflow velocity (and, for two-phase runs, volume fraction).
    Inflow {
        /// Velocity of the entering fluid.
        velocity: [f64; 3],
        /// Volume fraction of the entering fluid.
        fraction: f64,
    },
    /// A stratified stream crossing the side at a prescribed velocity, as an
    /// undisturbed pool seen from a moving frame: liquid below the height `surface`
    /// (along y), gas above. Entering fluid carries that layering; leaving fluid
    /// carries what is inside. Like [`Bc::Inflow`] otherwise.
    Pool {
        /// Velocity of the fluid on the side (into or out of the domain).
        velocity: [f64; 3],
        /// Height of the pool's free surface (y).
        surface: f64,
    },
    /// Plane-Poiseuille inflow of liquid: normal velocity 4 u_max s (1 - s), s in
    /// \[0, 1\] the position across the side along the next axis (y for the x sides, z
    /// for the y sides, x for the z sides); zero tangential velocity.
    ParabolicInflow {
        /// Centreline velocity (into the domain on the low side; give it negative on a
        /// high side).
        u_max: f64,
    },
    /// Zero pressure, zero normal gradient of velocity.
    Outflow,
    /// Mirror plane: like free slip.
    Symmetry,
    /// Periodic with the opposite side.
    Periodic,
}

impl Bc {
    /// What the pressure problem sees on this side.
    pub fn pressure_side(&self) -> Side {
        match self {
            Bc::Outflow => Side::Dirichlet,
            Bc::Periodic => Side::Periodic,
            _ => Side::Neumann,
        }
    }

    /// Ghost value of a velocity component tangential to this side, given the
    /// interior value next to it: the boundary value is the mean of the two.
    pub fn tangential_ghost(&self, component: usize, interior: f64) -> f64 {
        match self {
            Bc::Wall { velocity } | Bc::Inflow { velocity, .. } | Bc::Pool { velocity, .. } => {
                2.0 * velocity[component] - interior
            }
            Bc::ParabolicInflow { .. } => -interior,
            Bc::FreeSlip | Bc::Symmetry | Bc::Outflow => interior,
            Bc::Periodic => unreachable!("periodic sides wrap instead of using ghosts"),
        }
    }

    /// Prescribed normal velocity at position `s` in \[0, 1\] across the side.
    pub fn normal_velocity_at(&self, normal: usize, s: f64) -> Option<f64> {
        match self {
            Bc::ParabolicInflow { u_max } => Some(4.0 * u_max * s * (1.0 - s)),
            other => other.normal_velocity(normal),
        }
    }

    /// Prescribed normal velocity on this side (component `normal`), or None where it
    /// is computed (outflow, periodic).
    pub fn normal_velocity(&self, normal: usize) -> Option<f64> {
        match self {
            Bc::Wall { .. } | Bc::FreeSlip | Bc::Symmetry => Some(0.0),
            Bc::Inflow { velocity, .. } | Bc::Pool { velocity, .. } => Some(velocity[normal]),
            // the profile's mean; see `normal_velocity_at` for the local value
            Bc::ParabolicInflow { u_max } => Some(2.0 / 3.0 * u_max),
            Bc::Outflow | Bc::Periodic => None,
        }
    }
}
