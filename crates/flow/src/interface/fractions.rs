//! Fraction access with the domain's ghost cells: what c is, and whether it means
//! anything, at a cell that may lie beyond the grid. Periodic sides wrap, walls and
//! symmetry planes mirror, inflow and pool sides give their own fraction, a wall with a
//! contact angle continues its row's interface at that angle (Afkhami & Bussmann
//! 2008), and where a side cuts an embedded body the wetting band's ghost liquid
//! continues beyond it (`Vof::outside`). Read by the height functions
//! ([`crate::interface::tension`]) and the VOF's normals ([`crate::interface::vof`]).

use crate::grid::bc::Bc;
use crate::grid::Grid;

/// Fraction access with boundary ghosts (mirror, wrap, inflow fraction, contact
/// angle).
pub(crate) struct Fractions<'a> {
    g: Grid,
    bc: &'a [Bc; 6],
    c: &'a [f64],
    /// cot(theta) of the contact angle per side (0: 90 degrees, the mirror).
    cot: [f64; 6],
    /// What the embedded bodies make of the fractions (None: no bodies, every cell
    /// means what it holds).
    bodies: Option<InBodies<'a>>,
}

/// Which fractions mean something when embedded bodies cut the grid: the fluid cells
/// and the wetting band's solid parts (whose ghost liquid the refresh keeps at the
/// contact angle), not the wholly solid cells deeper in a body, which hold whatever
/// they started with; and the band continued beyond the domain's sides.
#[derive(Clone, Copy)]
pub(crate) struct InBodies<'a> {
    /// Per cell: its fraction means something (`WettingBand::defined`).
    pub(crate) defined: &'a [bool],
    /// The band's ghost liquid beyond the domain's sides (`Vof::outside`: NaN far
    /// solid, infinite where no band continues).
    pub(crate) outside: &'a [f64],
    /// The cells' open fractions (`SolidFractions::cell`).
    pub(crate) open: &'a [f64],
    /// The continued band's cells within two cells of the grid: those the curvature
    /// fall-back's means reach (`WettingBand::outside_near`).
    pub(crate) near: &'a [[isize; 3]],
}

impl<'a> Fractions<'a> {
    /// With contact angles `theta` \[rad\] on the wall sides (ignored elsewhere).
    pub(crate) fn with_contact(g: Grid, bc: &'a [Bc; 6], theta: &[f64; 6], c: &'a [f64]) -> Self {
        let mut cot = [0.0; 6];
        for (side, t) in theta.iter().enumerate() {
            if matches!(bc[side], Bc::Wall { .. })
                && (t - std::f64::consts::FRAC_PI_2).abs() > 1e-12
            {
                cot[side] = 1.0 / t.tan();
            }
        }
        Self {
            g,
            bc,
            c,
            cot,
            bodies: None,
        }
    }

    /// With the embedded bodies' reading of the fractions ([`InBodies`]).
    pub(crate) fn in_bodies(mut self, bodies: Option<InBodies<'a>>) -> Self {
        self.bodies = bodies;
        self
    }

    /// The in-grid cell that a possibly out-of-range cell reads, axis by axis as the
    /// sides say (periodic sides wrap, the others mirror, clamped for very small
    /// grids), or what `ghost` makes of the first side that gives a ghost of its own
    /// (called with the side, the axis and the out-of-range index; None: mirror).
    #[inline]
    fn walk<R>(
        &self,
        idx: [isize; 3],
        mut ghost: impl FnMut(usize, usize, isize) -> Option<R>,
    ) -> Result<usize, R> {
        let n = [self.g.nx as isize, self.g.ny as isize, self.g.nz as isize];
        let mut q = [0usize; 3];
        for a in 0..3 {
            let x = idx[a];
            if x >= 0 && x < n[a] {
                q[a] = x as usize;
                continue;
            }
            if n[a] == 1 {
                q[a] = 0;
                continue;
            }
            let side = 2 * a + usize::from(x >= n[a]);
            if matches!(self.bc[side], Bc::Periodic) {
                q[a] = x.rem_euclid(n[a]) as usize;
                continue;
            }
            if let Some(r) = ghost(side, a, x) {
                return Err(r);
            }
            q[a] = mirrored(x, n[a]) as usize;
        }
        Ok(self.g.c(q[0], q[1], q[2]))
    }

    /// Whether the fraction at a possibly out-of-range cell means something: a cell
    /// beyond a side takes the answer of the cell `at` mirrors or wraps it to; the
    /// other ghosts (inflow, pool, contact angle) are defined by their side.
    pub(crate) fn is_defined(&self, idx: [isize; 3]) -> bool {
        let Some(InBodies { defined, open, .. }) = self.bodies else {
            return true;
        };
        let n = [self.g.nx as isize, self.g.ny as isize, self.g.nz as isize];
        let own = self.walk(idx, |side, a, x| match self.bc[side] {
            Bc::Inflow { .. } | Bc::Pool { .. } | Bc::ParabolicInflow { .. } => Some(true),
            _ if self.cot[side] != 0.0 => Some(true),
            // beyond a wall in a body: the band's continuation, or (NaN) the far
            // solid beyond it; elsewhere the mirror, unless it is wholly solid
            Bc::Wall { .. } => {
                if let Some(v) = self.beyond(idx) {
                    return Some(!v.is_nan());
                }
                let mut r = idx;
                r[a] = mirrored(x, n[a]);
                let solid = (0..3).all(|b| r[b] >= 0 && r[b] < n[b])
                    && open[self.g.c(r[0] as usize, r[1] as usize, r[2] as usize)] <= 0.0;
                solid.then_some(false)
            }
            _ => None,
        });
        match own {
            Ok(id) => defined[id],
            Err(d) => d,
        }
    }

    /// Whether an out-of-range cell is one of the wetting band's cells continued
    /// beyond a wall side (`WettingBand::outside`, not the far solid).
    pub(crate) fn in_continued_band(&self, idx: [isize; 3]) -> bool {
        let n = [self.g.nx as isize, self.g.ny as isize, self.g.nz as isize];
        // every side it lies beyond is a plain wall (no contact angle of its own)
        let walls = (0..3).all(|a| {
            let side = 2 * a + usize::from(idx[a] >= n[a]);
            (idx[a] >= 0 && idx[a] < n[a])
                || (matches!(self.bc[side], Bc::Wall { .. }) && self.cot[side] == 0.0)
        });
        walls && self.beyond(idx).is_some_and(|v| !v.is_nan())
    }

    /// The band's continuation at an out-of-range cell in a body (NaN: far solid);
    /// None where no body's band continues there.
    pub(crate) fn beyond(&self, idx: [isize; 3]) -> Option<f64> {
        let b = self.bodies?;
        let i = crate::bodies::wetting_band::beyond_index(&self.g, idx)?;
        b.outside.get(i).copied().filter(|v| !v.is_infinite())
    }

    /// Ghost fraction k cells beyond a wall with contact angle theta (Afkhami &
    /// Bussmann, Int. J. Numer. Meth. Fluids 57, 2008, in fraction form): the
    /// interface of the wall row continued straight at the angle theta, measured
    /// through the liquid, i.e. the wall row's fractions shifted along the wall by
    /// k h cot(theta) away from the liquid (along -grad_t c). Heights taken across
    /// the ghosts then satisfy h_ghost = h_wall + k h cot(theta), the height-function
    /// contact condition; a pure wall row (no tangential gradient) is mirrored.
    fn contact_ghost(&self, idx: [isize; 3], a: usize, k: isize, row: isize, cot: f64) -> f64 {
        let mut base = idx;
        base[a] = row;
        let n = [self.g.nx, self.g.ny, self.g.nz];
        let (tang_at, nt) = crate::grid::other_axes(a, |t| n[t] > 1);
        let tang = &tang_at[..nt];
        let mut grad = [0.0; 3];
        for &t in tang {
            let (mut hi, mut lo) = (base, base);
            hi[t] += 1;
            lo[t] -= 1;
            grad[t] = 0.5 * (self.at(hi) - self.at(lo));
        }
        let norm = grad.iter().map(|g| g * g).sum::<f64>().sqrt();
        if norm < 1e-12 {
            let mut m = idx;
            m[a] = if idx[a] < 0 {
                -1 - idx[a]
            } else {
                2 * n[a] as isize - 1 - idx[a]
            };
            return self.at(m);
        }
        // sample the wall row at idx - shift, shift = k cot (-grad / |grad|)
        let mut pos = [0.0; 3];
        let mut i0 = base;
        let mut w = [0.0; 3];
        for &t in tang {
            pos[t] = base[t] as f64 + k as f64 * cot * grad[t] / norm;
            i0[t] = pos[t].floor() as isize;
            w[t] = pos[t] - i0[t] as f64;
        }
        let mut v = 0.0;
        for m in 0..(1usize << tang.len()) {
            let mut q = i0;
            let mut wt = 1.0;
            for (bit, &t) in tang.iter().enumerate() {
                if (m >> bit) & 1 == 1 {
                    q[t] += 1;
                    wt *= w[t];
                } else {
                    wt *= 1.0 - w[t];
                }
            }
            if wt != 0.0 {
                v += wt * self.at(q);
            }
        }
        v
    }

    /// c at a possibly out-of-range cell.
    #[inline]
    pub(crate) fn at(&self, idx: [isize; 3]) -> f64 {
        let n = [self.g.nx as isize, self.g.ny as isize, self.g.nz as isize];
        let own = self.walk(idx, |side, a, x| match self.bc[side] {
            Bc::Inflow { fraction, .. } => Some(fraction),
            Bc::Pool { surface, .. } => {
                // the ghost cell's liquid part under a flat surface
                let j = if a == 1 { x } else { idx[1].clamp(0, n[1] - 1) };
                let y0 = self.g.origin[1] + j as f64 * self.g.h;
                Some(((surface - y0) / self.g.h).clamp(0.0, 1.0))
            }
            Bc::ParabolicInflow { .. } => Some(1.0),
            _ if self.cot[side] != 0.0 => {
                let (k, row) = if x < 0 {
                    (-x, 0)
                } else {
                    (x - n[a] + 1, n[a] - 1)
                };
                Some(self.contact_ghost(idx, a, k, row, self.cot[side]))
            }
            // beyond a wall in a body: the band's ghost liquid continued
            Bc::Wall { .. } if self.in_continued_band(idx) => Some(self.beyond(idx).unwrap_or(0.0)),
            _ => None,
        });
        match own {
            Ok(id) => self.c[id],
            Err(v) => v,
        }
    }
}

/// Index x beyond a side of n cells mirrored about that side, clamped into [0, n).
fn mirrored(x: isize, n: isize) -> isize {
    let m = if x < 0 { -1 - x } else { 2 * n - 1 - x };
    m.clamp(0, n - 1)
}
