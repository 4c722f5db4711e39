//! The sub-grid film checked against a closed form: a rod of the capsule's radius
//! moving along the CFD's lumen, off its axis, with the narrowest gap g
//! (`eccentric-rod`).
//!
//! The CFD resolves the gap only down to `clearance` (at least a cell): a rod whose
//! real gap g is thinner is placed at the resolved gap s = max(g, clearance), and the
//! film adds the shear the real film carries beyond the resolved one's, per unit
//! length mu U (c(g) - c(s)) with the film coefficient of the capsule's sub-grid model
//! ([`capsule::reduced_fluid::film_per_length`], its integrand per unit length). The
//! rod is infinitely long, the tube closed far away (zero net flux), Stokes flow:
//! [`flow::cases::eccentric_rod`] has the closed form and the grid runs.

use crate::domain::TubeProblem;
use flow::cases::eccentric_rod::{eccentric_rod_on_grid, EccentricAnnulus};

/// One rod of [`film_rod`].
#[derive(Debug, Clone, Copy)]
pub struct FilmRod {
    /// Real narrowest gap g \[m\].
    pub gap: f64,
    /// Gap resolved on the grid, max(g, clearance) \[m\].
    pub resolved: f64,
    /// Cell size \[m\].
    pub cell: f64,
    /// Force per length over mu U of the grid's rod at the resolved gap \[-\].
    pub grid_force: f64,
    /// The sub-grid film's share, -(c(g) - c(s)) \[-\].
    pub film: f64,
    /// grid_force + film \[-\].
    pub force: f64,
    /// Closed form at the real gap \[-\].
    pub exact: f64,
    /// The closed form's own change from the resolved gap to the real one \[-\].
    pub exact_change: f64,
}

impl FilmRod {
    /// Relative error of the force.
    pub fn rel_error(&self) -> f64 {
        self.force / self.exact - 1.0
    }
}

/// The rod of the capsule's radius in the lumen of `p` at the real gap `gap`, on cells
/// `cell` with the resolved clearance `clearance` (both \[m\]).
pub fn film_rod(
    p: &TubeProblem,
    cell: f64,
    clearance: f64,
    gap: f64,
) -> Result<FilmRod, flow::FlowError> {
    let (a, b) = (p.capsule_radius, p.lumen_radius);
    let resolved = gap.max(clearance);
    let at = EccentricAnnulus::with_gap(a, b, resolved);
    let real = EccentricAnnulus::with_gap(a, b, gap);
    let r = eccentric_rod_on_grid(at, cell)?;
    let c = |g: f64| capsule::reduced_fluid::film_per_length(a, b, g);
    let film = -(c(gap) - c(resolved));
    let exact = real.closed_tube_force();
    Ok(FilmRod {
        gap,
        resolved,
        cell,
        grid_force: r.force,
        film,
        force: r.force + film,
        exact,
        exact_change: exact - at.closed_tube_force(),
    })
}
