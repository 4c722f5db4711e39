//! Embedded solid bodies as geometry: implicit shapes and their cell and face
//! fractions ([`shapes`]), the cut cells, wall crossings and surface pieces
//! ([`cut_cells`]), where in a cut cell its open volume lies ([`open_profile`]), and
//! the layer next to the surfaces where contact angles act ([`wetting_band`]). Reads the grid only; the loads on bodies (which read the flow)
//! are in [`crate::ns::loads`].

pub mod cut_cells;
pub mod open_profile;
pub mod shapes;
pub mod wetting_band;

use shapes::Shape;

/// A rigid body: its shape and the velocity of its surface.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Shape (negative inside).
    pub shape: Shape,
    /// Velocity of the body's surface (rigid translation) \[m/s\].
    pub velocity: [f64; 3],
}

/// The level of the union of `bodies` at x (the smallest) and the body that gives it.
pub(crate) fn nearest(bodies: &[Body], x: [f64; 3], two_d: bool) -> (f64, usize) {
    let mut best = (f64::INFINITY, 0);
    for (i, b) in bodies.iter().enumerate() {
        let l = b.shape.level(x, two_d);
        if l < best.0 {
            best = (l, i);
        }
    }
    best
}
