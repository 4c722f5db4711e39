//! Setting up a solver: two phases, surface tension, contact angles, embedded bodies,
//! and what follows from them (face densities and viscosities, the pressure
//! multigrid).

use super::{FlowError, Fluid, Solver, TwoPhase};
use crate::grid::bc::Bc;
use crate::grid::{FaceFields, Grid};
use crate::solve::multigrid::{Level, Multigrid};

impl Solver {
    /// Makes this a two-phase run with liquid fraction `c` (cells), without surface
    /// tension (see [`Solver::set_surface_tension`]). Steps then use the consistent
    /// mass-momentum transport of [`crate::ns::two_phase`] and the symmetric V-cycle.
    pub fn set_two_phase(&mut self, c: Vec<f64>, liquid: Fluid, gas: Fluid) {
        let vof = crate::interface::vof::Vof::new(self.grid, self.bc, c);
        self.two_phase = Some(TwoPhase {
            vof,
            liquid,
            gas,
            sigma: 0.0,
        });
        // The average-restriction V-cycle lets flexible CG diverge on dam-break
        // pressures at 32 cells per column; the symmetric one converges (slower on
        // smooth problems, so it is not the single-phase default).
        self.control.symmetric_multigrid = true;
        self.refresh_wetting();
        self.update_properties();
    }

    /// Contact angle on one wall side [x-, x+, y-, y+, z-, z+] of a two-phase run, in
    /// degrees, measured through the liquid (90: the default, neutral wetting).
    /// Errors for an angle outside (0, 180), a side that is not a wall, or a
    /// single-phase run.
    pub fn set_contact_angle(&mut self, side: usize, degrees: f64) -> Result<(), FlowError> {
        if !(degrees > 0.0 && degrees < 180.0) {
            return Err(FlowError::Invalid {
                what: "contact angle [degrees]",
                value: degrees,
                allowed: "between 0 and 180, exclusive",
            });
        }
        if side >= 6 || !matches!(self.bc[side], Bc::Wall { .. }) {
            return Err(FlowError::Invalid {
                what: "contact-angle side",
                value: side as f64,
                allowed: "a wall side, 0..=5 as [x-, x+, y-, y+, z-, z+]",
            });
        }
        let Some(tp) = &mut self.two_phase else {
            return Err(FlowError::Invalid {
                what: "contact angle without two phases [degrees]",
                value: degrees,
                allowed: "call set_two_phase first",
            });
        };
        tp.vof.contact_angle[side] = degrees.to_radians();
        Ok(())
    }

    /// Contact angle of embedded body `body` (index into the bodies given to
    /// [`Solver::set_embedded`]) in a two-phase run, in degrees, measured through the
    /// liquid (90: the default). Errors for an angle outside (0, 180) or a body that
    /// does not exist.
    pub fn set_body_contact_angle(&mut self, body: usize, degrees: f64) -> Result<(), FlowError> {
        if !(degrees > 0.0 && degrees < 180.0) {
            return Err(FlowError::Invalid {
                what: "body contact angle [degrees]",
                value: degrees,
                allowed: "between 0 and 180, exclusive",
            });
        }
        let Some(e) = &mut self.embedded else {
            return Err(FlowError::Invalid {
                what: "body index for a contact angle",
                value: body as f64,
                allowed: "call set_embedded first",
            });
        };
        if body >= e.contact_angle.len() {
            return Err(FlowError::Invalid {
                what: "body index for a contact angle",
                value: body as f64,
                allowed: "below the number of bodies",
            });
        }
        e.contact_angle[body] = degrees.to_radians();
        Ok(())
    }

    /// Sets the ghost liquid in the solid parts of cells next to embedded bodies from
    /// their contact angles ([`crate::interface::wetting`]).
    pub(super) fn refresh_wetting(&mut self) {
        if let (Some(e), Some(tp)) = (&self.embedded, &mut self.two_phase) {
            let sc = &mut self.wetting_scratch;
            crate::interface::wetting::refresh_with(&self.grid, e, &mut tp.vof, sc);
        }
    }

    /// Embeds solid bodies: their union closes faces (open fractions), faces whose
    /// centre is inside a body take its velocity, and the viscous stencils see no slip
    /// on the surfaces ([`crate::bodies::cut_cells`]). `depth`: subdivision levels of the
    /// fractions (5: volumes to ~1e-9).
    pub fn set_embedded(&mut self, bodies: Vec<crate::bodies::Body>, depth: usize) {
        let e = crate::bodies::cut_cells::Embedded::new(&self.grid, bodies, depth);
        let mul = |a: &mut Vec<f64>, b: &Vec<f64>| a.iter_mut().zip(b).for_each(|(x, y)| *x *= y);
        mul(&mut self.open.x, &e.fractions.face.x);
        mul(&mut self.open.y, &e.fractions.face.y);
        mul(&mut self.open.z, &e.fractions.face.z);
        self.embedded = Some(e);
        // the viscous operator's rows depend on the bodies' walls
        self.stress_scratch.invalidate_matrix();
        self.refresh_geometry();
        self.rebuild_mg();
        let mut v = std::mem::take(&mut self.vel);
        self.reset_inside_faces(&mut v);
        self.vel = v;
        self.apply_normal_bc();
        // a two-phase run: split the cut cells' fractions, ghost liquid in the solids
        self.refresh_wetting();
        self.update_properties();
    }

    /// Fills a two-phase run with liquid below the height `level` \[m\] along y
    /// (gravity's axis in the set-ups) and gas above: open cells with the flat
    /// surface's fraction, the cut cells' open parts from their open-volume profiles,
    /// the model the body force's interface points and the contact-line exchange read
    /// ([`crate::bodies::cut_cells::Embedded::open_height`]). A whole cell's flat
    /// fraction would put liquid in an open sliver above the surface (or gas below it),
    /// which the contact-line exchange then moves and the tank stirs. Fully solid cells
    /// keep their (ghost) fractions. Call after [`Solver::set_embedded`] and
    /// [`Solver::set_two_phase`]; without bodies the open cells alone are filled.
    pub fn fill_below(&mut self, level: f64) {
        let g = self.grid;
        let Some(tp) = self.two_phase.as_mut() else {
            return;
        };
        let e = self.embedded.as_ref();
        let has_parts = tp.vof.solid_part.len() == tp.vof.c.len();
        for id in 0..tp.vof.c.len() {
            let cs = e.map_or(1.0, |e| e.fractions.cell[id]);
            let j = (id / g.nx) % g.ny;
            let flat = ((level - g.origin[1] - j as f64 * g.h) / g.h).clamp(0.0, 1.0);
            if cs >= 1.0 {
                tp.vof.c[id] = flat;
            } else if let Some(m) = e
                .filter(|_| has_parts)
                .and_then(|e| e.open_fraction_below(id, 1, level))
            {
                tp.vof.c[id] = cs * m + tp.vof.solid_part[id];
            }
        }
        self.refresh_wetting();
        self.update_properties();
    }

    /// Fills the liquid where `inside(x)` holds (x \[m\]), as [`Solver::fill_below`] fills
    /// below a level: each cell's open part takes the share of its fluid volume inside
    /// the region (sampled on `m` points per axis, those in the body's solid left out),
    /// fully solid cells keep their ghost fractions. For starts that are not flat (an
    /// equilibrium meniscus). Call after [`Solver::set_embedded`] and
    /// [`Solver::set_two_phase`].
    pub fn fill_region(&mut self, m: usize, inside: impl Fn([f64; 3]) -> bool) {
        let g = self.grid;
        let Some(tp) = self.two_phase.as_mut() else {
            return;
        };
        let e = self.embedded.as_ref();
        let has_parts = tp.vof.solid_part.len() == tp.vof.c.len();
        let m = m.max(1);
        for id in 0..tp.vof.c.len() {
            let cs = e.map_or(1.0, |e| e.fractions.cell[id]);
            if cs <= 0.0 || (cs < 1.0 && !has_parts) {
                continue;
            }
            let (i, j, k) = (id % g.nx, (id / g.nx) % g.ny, id / (g.nx * g.ny));
            let (mut fluid, mut wet) = (0usize, 0usize);
            for x in g.samples(i, j, k, m) {
                if cs < 1.0 && e.is_some_and(|e| e.level(x) <= 0.0) {
                    continue;
                }
                fluid += 1;
                wet += usize::from(inside(x));
            }
            if fluid == 0 {
                continue;
            }
            let frac = wet as f64 / fluid as f64;
            tp.vof.c[id] = if cs >= 1.0 {
                frac
            } else {
                cs * frac + tp.vof.solid_part[id]
            };
        }
        self.refresh_wetting();
        self.update_properties();
    }

    /// Surface tension coefficient of a two-phase run.
    pub fn set_surface_tension(&mut self, sigma: f64) {
        if let Some(tp) = &mut self.two_phase {
            tp.sigma = sigma;
        }
    }

    /// The liquid fraction of each cell's fluid part, which sets its density and
    /// viscosity: c itself without bodies; next to them (c - solid part) / cs, so
    /// that the ghost liquid of the solid parts ([`crate::interface::wetting`]) never weighs
    /// anything (fully solid cells keep c). Empty for a single-phase run.
    /// (As of the last property update: every step ends with one.)
    pub fn material_fraction(&self) -> &[f64] {
        &self.material
    }

    /// The liquid height of the grid's column (i, k) along y \[m\]: the fluid parts'
    /// liquid ([`Solver::material_fraction`] times the open fraction) summed over the
    /// column's cells, times the cell size. Zero for a single-phase run.
    pub fn column_liquid(&self, i: usize, k: usize) -> f64 {
        if self.material.is_empty() {
            return 0.0;
        }
        let g = self.grid;
        let open = self.embedded.as_ref().map(|e| &e.fractions.cell);
        (0..g.ny)
            .map(|j| {
                let id = g.c(i, j, k);
                open.map_or(1.0, |o| o[id]) * self.material[id]
            })
            .sum::<f64>()
            * g.h
    }

    /// Recomputes [`Solver::material_fraction`] in place.
    pub(crate) fn refresh_material(&mut self) {
        let mut out = std::mem::take(&mut self.material);
        out.clear();
        if let Some(tp) = &self.two_phase {
            match &self.embedded {
                Some(e) if tp.vof.solid_part.len() == tp.vof.c.len() => out.extend(
                    e.fractions
                        .cell
                        .iter()
                        .enumerate()
                        .map(|(i, &cs)| tp.vof.fluid_part_fraction(i, cs)),
                ),
                _ => out.extend_from_slice(&tp.vof.c),
            }
        }
        self.material = out;
    }

    /// Face density and viscosity from the volume fraction: the arithmetic mean of
    /// the two cells' rho = c rho_l + (1 - c) rho_g (paper Eq. 4), the inner cell on
    /// boundary faces. (The two-phase step rebuilds the pressure solver from them.)
    pub(super) fn update_properties(&mut self) {
        if self.two_phase.is_none() {
            return;
        }
        let g = self.grid;
        let n = self.n();
        self.refresh_material();
        let c = &self.material;
        let Some(tp) = &self.two_phase else { return };
        for a in 0..self.dims() {
            let mut nf = n;
            nf[a] += 1;
            let (rb, mb) = match a {
                0 => (&mut self.face_rho.x, &mut self.face_mu.x),
                1 => (&mut self.face_rho.y, &mut self.face_mu.y),
                _ => (&mut self.face_rho.z, &mut self.face_mu.z),
            };
            // (each face on its own)
            crate::solve::par::fill_pair_by_rows(rb, mb, nf, |idx| {
                let mut lo = idx;
                let hi = idx;
                let cl = if idx[a] > 0 {
                    lo[a] -= 1;
                    Some(c[g.c(lo[0], lo[1], lo[2])])
                } else {
                    None
                };
                let ch = if idx[a] < n[a] {
                    Some(c[g.c(hi[0], hi[1], hi[2])])
                } else {
                    None
                };
                let cf = match (cl, ch) {
                    (Some(x), Some(y)) => 0.5 * (x + y),
                    (Some(x), None) | (None, Some(x)) => x,
                    (None, None) => 0.0,
                };
                (tp.density(cf), tp.viscosity(cf))
            });
        }
    }

    /// Updates the pressure multigrid after the face densities changed: with lagged
    /// Galerkin levels (`galerkin_rebuild_every` > 1) only the fine level is replaced
    /// while the lag is short and the iterations have not grown; otherwise a rebuild.
    pub(crate) fn update_mg(&mut self) {
        if self.control.galerkin_multigrid && self.mg.is_galerkin() {
            let (since, fresh) = self.mg_lag;
            let grown = fresh.is_some_and(|f| self.last_solve.iterations > f + 2);
            if since < self.control.galerkin_rebuild_every && !grown {
                let open = self.poisson_open();
                let fine = Self::fine_level(&self.grid, &self.bc, open, &self.face_rho);
                if self.mg.replace_fine(fine) {
                    return;
                }
            }
        }
        self.rebuild_mg();
    }

    /// Rebuilds the pressure multigrid from the current face densities and open
    /// areas, with the V-cycle the step control asks for (after a change of the
    /// geometry, e.g. new bodies, nothing is lagged).
    pub(crate) fn rebuild_mg(&mut self) {
        let (g, bc, open, rho) = (&self.grid, &self.bc, &self.poisson_open, &self.face_rho);
        self.mg
            .rebuild(|fine| Self::set_fine_level(g, bc, open, rho, fine));
        self.mg.symmetric = self.control.symmetric_multigrid;
        if self.control.galerkin_multigrid {
            self.mg.use_galerkin();
            self.mg_lag = (0, None);
        }
    }

    pub(crate) fn build_mg(
        g: &Grid,
        bc: &[Bc; 6],
        open: &FaceFields,
        rho: &FaceFields,
    ) -> Multigrid {
        Multigrid::padded(Self::fine_level(g, bc, open, rho))
    }

    /// The projection's operator on the grid: face coefficients open / rho.
    pub(super) fn fine_level(g: &Grid, bc: &[Bc; 6], open: &FaceFields, rho: &FaceFields) -> Level {
        let mut l = Level::empty();
        Self::set_fine_level(g, bc, open, rho, &mut l);
        l.refresh_diagonal();
        l
    }

    /// [`Solver::fine_level`]'s coefficients into `l`'s storage (its diagonal left to
    /// the caller's [`Level::refresh_diagonal`]).
    fn set_fine_level(g: &Grid, bc: &[Bc; 6], open: &FaceFields, rho: &FaceFields, l: &mut Level) {
        let faces = [(&open.x, &rho.x), (&open.y, &rho.y), (&open.z, &rho.z)];
        for (a, (beta, (o, r))) in l.beta.iter_mut().zip(faces).enumerate() {
            beta.clear();
            if a < 2 || !g.is_2d() {
                beta.extend(o.iter().zip(r).map(|(o, r)| o / r));
            }
        }
        l.diag.clear();
        l.diag.resize(g.cells(), 0.0);
        l.sides = [
            bc[0].pressure_side(),
            bc[1].pressure_side(),
            bc[2].pressure_side(),
            bc[3].pressure_side(),
            bc[4].pressure_side(),
            bc[5].pressure_side(),
        ];
        l.n = [g.nx, g.ny, g.nz];
        l.h = g.h;
    }
}
