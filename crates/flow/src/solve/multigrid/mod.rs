//! Variable-coefficient Poisson/Helmholtz solver: geometric multigrid V-cycles used as
//! the preconditioner of (flexible) conjugate gradients.
//!
//! Solves, for cell values p,
//!
//!   (A p)_c = d_c p_c + sum over faces f of c  beta_f (p_c - p_nb) / h^2 = b_c,
//!
//! with beta_f >= 0 the face coefficient (1/rho times the open-area fraction for the
//! projection, mu dt / rho for an implicit viscous step) and d_c >= 0 a diagonal
//! (Helmholtz) term. Boundary sides are Neumann (beta = 0 across them), Dirichlet
//! (value 0 on the boundary face: ghost = -p_c, so the face adds 2 beta_f p_c / h^2),
//! or periodic.
//!
//! - [`level`]: one grid level (operator, residual, red-black Gauss-Seidel, coarsening
//!   by rediscretisation: a coarse face coefficient is the mean over the fine faces
//!   covering it of each one's series combination with its neighbours along the normal).
//! - [`transfer`]: prolongation (operator-dependent: per direction linear in the
//!   resistance sum h / beta between the two coarse centres; geometric linear and
//!   constant as options) and restriction (children's average, or P^T / V for the
//!   symmetric cycle).
//! - [`galerkin`]: optional variational coarse levels P^T A P / V
//!   ([`Multigrid::use_galerkin`]). Rediscretised levels misplace a density jump by up
//!   to a coarse cell, so the cut per V-cycle falls as the grid is refined; the
//!   Galerkin levels keep it (figures: `docs/validation.md`, multigrid section). With
//!   them the restriction must be P^T / V: Galerkin products with the children's
//!   average as R gave coarse operators with large positive off-diagonals.
//! - this file: the hierarchy, the V-cycle and the outer Krylov method. A V-cycle is a
//!   good but not symmetric preconditioner, so the outer method is flexible CG
//!   (Polak-Ribiere beta), which tolerates it.

pub mod galerkin;
pub mod level;
mod padding;
pub mod transfer;

pub use crate::grid::bc::Side;
pub use crate::solve::krylov::NotConverged;
use crate::solve::krylov::{self, LinearOperator, Preconditioner, SharedWorkspace};
use crate::solve::par::sum;
use galerkin::Stencil;
pub use level::Level;
use padding::Padding;
use rayon::prelude::*;
use transfer::{near_weights, near_weights_into};

/// Statistics of one solve.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SolveStats {
    /// Krylov iterations (one V-cycle each).
    pub iterations: usize,
    /// Relative residual ||b - A x|| / ||b|| after each iteration (first entry: start).
    pub history: Vec<f64>,
}

/// Interpolation of the coarse-grid correction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Prolongation {
    /// Cell-centred (bi/tri)linear.
    Linear,
    /// Piecewise constant (injection into the children).
    Constant,
    /// Operator-dependent: per direction, linear in the discrete resistance
    /// sum h / beta between the coarse centres instead of in distance.
    Operator,
}

/// Multigrid hierarchy and preconditioned CG.
#[derive(Debug, Clone)]
pub struct Multigrid {
    /// Levels, finest first.
    pub levels: Vec<Level>,
    /// Pre- and post-smoothing sweeps.
    pub sweeps: usize,
    /// Interpolation of the coarse correction.
    pub prolongation: Prolongation,
    /// Use the transpose of the prolongation as restriction (symmetric V-cycle).
    pub symmetric: bool,
    /// Operator-dependent weight of the own coarse cell along x, y, z for every cell
    /// of every level but the coarsest (see [`operator_weights`]).
    near: Vec<Vec<[f64; 3]>>,
    /// Whether the problem is singular (all Neumann/periodic, no diagonal): the
    /// solution is fixed to zero mean and b is projected onto the range.
    pub singular: bool,
    /// Cells with an empty row (every face closed, e.g. inside an embedded solid):
    /// kept at zero and left out of the mean. Empty when there are none.
    inactive: Vec<usize>,
    /// Galerkin operators P^T A P / V of levels 1, 2, ... (see [`crate::solve::multigrid::galerkin`]);
    /// empty for rediscretised coarse levels.
    galerkin: Vec<Stencil>,
    /// The Krylov vectors, kept between solves.
    workspace: SharedWorkspace,
    /// Each level's V-cycle vectors, kept between cycles.
    scratch: CycleScratch,
    /// Whether Neumann-bounded axes are padded with closed cells (see
    /// [`Multigrid::padded`]).
    pad_axes: bool,
    /// Where the real fine level sits in `levels[0]` when it was padded.
    padding: Option<Padding>,
    /// The real fine level while `pad_axes` (the storage [`Multigrid::rebuild`]'s
    /// `set_fine` writes into), and the padded solve's two vectors.
    real: Level,
    pad_vectors: PadVectors,
}

/// The padded solve's solution and right-hand side, kept between solves; a clone
/// starts empty.
#[derive(Debug, Default)]
struct PadVectors(std::sync::Mutex<[Vec<f64>; 2]>);

impl Clone for PadVectors {
    fn clone(&self) -> Self {
        Self::default()
    }
}

/// The vectors one level's V-cycle needs (its residual, the coarse right-hand side
/// and correction, the Galerkin smoother's buffer), one lock per level so that the
/// recursion into the next level takes its own. Kept between cycles: the
/// preconditioner runs once per Krylov iteration and should not allocate. A clone
/// starts empty.
#[derive(Debug, Default)]
struct CycleScratch(Vec<std::sync::Mutex<[Vec<f64>; 4]>>);

impl Clone for CycleScratch {
    fn clone(&self) -> Self {
        Self::for_levels(self.0.len())
    }
}

impl CycleScratch {
    fn for_levels(n: usize) -> Self {
        Self((0..n).map(|_| Default::default()).collect())
    }

    /// Level l's vectors (contents unspecified; resize before use).
    fn get(&self, l: usize) -> std::sync::MutexGuard<'_, [Vec<f64>; 4]> {
        self.0[l].lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// `v` resized to n (values unspecified), as a slice.
fn sized(v: &mut Vec<f64>, n: usize) -> &mut [f64] {
    v.resize(n, 0.0);
    &mut v[..n]
}

/// The finest level's operator, with the null space of [`Multigrid`] projected out.
struct FineOperator<'a>(&'a Multigrid);

impl LinearOperator for FineOperator<'_> {
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.0.levels[0].apply(x, y);
    }
    fn project(&self, v: &mut [f64]) {
        self.0.remove_mean(v);
    }
}

/// One V-cycle from zero as the preconditioner of the outer Krylov method.
impl Preconditioner for Multigrid {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        z.iter_mut().for_each(|v| *v = 0.0);
        self.vcycle(0, z, r);
    }
}

impl Multigrid {
    /// Builds the hierarchy from the finest level.
    pub fn new(fine: Level) -> Self {
        Self::build(fine, false)
    }

    /// [`Multigrid::new`] with every axis that has a Neumann side padded, beyond it,
    /// with closed cells to a multiple of 4 cells, so that the hierarchy can halve it
    /// twice (an axis of 13 or 26 cells otherwise stops the coarsening early). The
    /// real cells' equations are unchanged (nothing couples across a Neumann side);
    /// [`Multigrid::solve`] takes and returns the real cells' vectors, while `levels`
    /// (and [`Multigrid::vcycle`]) are the padded ones. [`Multigrid::rebuild`] and
    /// [`Multigrid::replace_fine`] pad their new fine level the same way.
    pub fn padded(fine: Level) -> Self {
        Self::build(fine, true)
    }

    fn build(fine: Level, pad_axes: bool) -> Self {
        let padding = pad_axes.then(|| Padding::plan(&fine)).flatten();
        let fine = Padding::apply(padding.as_ref(), fine);
        let (singular, inactive) = Self::null_space(&fine);
        let mut levels = vec![fine];
        while let Some(c) = levels.last().unwrap().coarsen() {
            levels.push(c);
        }
        let near = levels
            .windows(2)
            .map(|w| near_weights(&w[0], &w[1]))
            .collect();
        Self {
            scratch: CycleScratch::for_levels(levels.len()),
            levels,
            near,
            sweeps: 2,
            singular,
            prolongation: Prolongation::Operator,
            symmetric: false,
            inactive,
            galerkin: Vec::new(),
            workspace: SharedWorkspace::default(),
            pad_axes,
            padding,
            real: Level::empty(),
            pad_vectors: PadVectors::default(),
        }
    }

    /// Switches the coarse levels to Galerkin operators P^T A P / V built from the
    /// current prolongation (the symmetric V-cycle is implied: the restriction must be
    /// P^T / V for the coarse correction to be variational). The hierarchy stops at the
    /// last level whose periodic axes have at least five cells (when level 1 already
    /// has fewer, the rediscretised levels stay). Call it after choosing the
    /// prolongation: the coarse operators are built from it. The setup is O(N) and
    /// costs about one to two solves (see [`crate::solve::multigrid::galerkin::galerkin`]).
    pub fn use_galerkin(&mut self) {
        self.symmetric = true;
        self.galerkin.clear();
        let mut keep = self.levels.len();
        for l in 0..self.levels.len() - 1 {
            let (f, c) = (&self.levels[l], &self.levels[l + 1]);
            if !crate::solve::multigrid::galerkin::supports(c.n, &c.sides) {
                keep = l + 1;
                break;
            }
            let t = self.transfer(l);
            let st = if l == 0 {
                crate::solve::multigrid::galerkin::galerkin(f, &t, c.n, &c.sides)
            } else {
                crate::solve::multigrid::galerkin::galerkin(
                    &self.galerkin[l - 1],
                    &t,
                    c.n,
                    &c.sides,
                )
            };
            self.galerkin.push(st);
        }
        if keep == 1 {
            // not even level 1 can carry a stencil: keep the rediscretised hierarchy
            return;
        }
        self.levels.truncate(keep);
        self.near.truncate(keep - 1);
        self.galerkin.truncate(keep - 1);
    }

    /// Replaces the fine operator and keeps the coarse levels (a lagged hierarchy:
    /// still a symmetric positive definite preconditioner when the coarse levels are
    /// Galerkin operators of an earlier fine operator). Refused (false) when the grid
    /// or the boundary sides differ, or when the coarse levels are not Galerkin ones
    /// (rediscretised levels are cheap to rebuild).
    pub fn replace_fine(&mut self, fine: Level) -> bool {
        let padding = self.pad_axes.then(|| Padding::plan(&fine)).flatten();
        if padding != self.padding {
            return false;
        }
        let fine = Padding::apply(padding.as_ref(), fine);
        let old = &self.levels[0];
        if !self.is_galerkin() || fine.n != old.n || fine.sides != old.sides {
            return false;
        }
        (self.singular, self.inactive) = Self::null_space(&fine);
        self.levels[0] = fine;
        true
    }

    /// Whether the fine problem is singular (no Dirichlet side, no diagonal term), and
    /// its cells with an empty row.
    fn null_space(fine: &Level) -> (bool, Vec<usize>) {
        let mut inactive = Vec::new();
        (Self::null_space_into(fine, &mut inactive), inactive)
    }

    /// [`Multigrid::null_space`] with the inactive cells into `inactive`'s storage.
    fn null_space_into(fine: &Level, inactive: &mut Vec<usize>) -> bool {
        inactive.clear();
        inactive.extend(
            fine.d
                .iter()
                .enumerate()
                .filter(|(_, d)| **d <= 0.0)
                .map(|(i, _)| i),
        );
        !fine.sides.contains(&Side::Dirichlet) && fine.diag.iter().all(|d| *d == 0.0)
    }

    /// Rebuilds the hierarchy in place after `set_fine` changed the finest level's
    /// coefficients (`beta`, `diag`, even its size): the same hierarchy and settings as
    /// [`Multigrid::new`] gives (rediscretised levels, two sweeps, operator-dependent
    /// prolongation, non-symmetric cycle), in the storage of the old one, so that the
    /// two-phase step, which rebuilds it at every stage, allocates nothing here.
    ///
    /// With padded axes ([`Multigrid::padded`]) `set_fine` is given the real fine
    /// level's storage and must set all of it (`n`, `h`, `sides`, `beta`, `diag`).
    pub fn rebuild(&mut self, set_fine: impl FnOnce(&mut Level)) {
        if self.pad_axes {
            set_fine(&mut self.real);
            self.padding = Padding::plan(&self.real);
            match &self.padding {
                Some(p) => p.pad_into(&self.real, &mut self.levels[0]),
                None => std::mem::swap(&mut self.real, &mut self.levels[0]),
            }
        } else {
            set_fine(&mut self.levels[0]);
        }
        self.levels[0].refresh_diagonal();
        self.singular = Self::null_space_into(&self.levels[0], &mut self.inactive);
        let mut l = 0;
        loop {
            if self.levels.len() == l + 1 {
                self.levels.push(Level::empty());
            }
            let (fine, coarse) = self.levels.split_at_mut(l + 1);
            if !fine[l].coarsen_into(&mut coarse[0]) {
                self.levels.truncate(l + 1);
                break;
            }
            l += 1;
        }
        let levels = self.levels.len();
        self.near.resize_with(levels - 1, Vec::new);
        for (l, near) in self.near.iter_mut().enumerate() {
            near_weights_into(&self.levels[l], &self.levels[l + 1], near);
        }
        if self.scratch.0.len() < levels {
            self.scratch = CycleScratch::for_levels(levels);
        }
        self.sweeps = 2;
        self.prolongation = Prolongation::Operator;
        self.symmetric = false;
        self.galerkin.clear();
    }

    /// Whether the coarse levels are Galerkin operators.
    pub fn is_galerkin(&self) -> bool {
        !self.galerkin.is_empty()
    }

    /// One V-cycle on level `l` for A x = b (x updated in place).
    pub fn vcycle(&self, l: usize, x: &mut [f64], b: &[f64]) {
        if l > 0 && l <= self.galerkin.len() {
            return self.vcycle_galerkin(l, x, b);
        }
        let lev = &self.levels[l];
        if l + 1 == self.levels.len() {
            // Coarsest: many sweeps (the coarsest grid is a few cells per direction).
            for s in 0..100 {
                lev.smooth(x, b, s % 2);
            }
            return;
        }
        let sweeps = self.sweeps;
        for s in 0..sweeps {
            lev.smooth(x, b, s % 2);
        }
        let mut scratch = self.scratch.get(l);
        let [r, rc, ec, _] = &mut *scratch;
        let r = sized(r, lev.cells());
        r.fill(0.0);
        lev.residual(x, b, r);
        self.coarse_correction(l, r, rc, ec, x);
        for s in 0..sweeps {
            lev.smooth(x, b, 1 - s % 2);
        }
    }

    /// x += P e, with e from one V-cycle on level l + 1 for the restricted residual r
    /// (`rc`, `ec`: level l's buffers for the coarse residual and correction).
    fn coarse_correction(
        &self,
        l: usize,
        r: &[f64],
        rc: &mut Vec<f64>,
        ec: &mut Vec<f64>,
        x: &mut [f64],
    ) {
        let c = &self.levels[l + 1];
        let rc = sized(rc, c.cells());
        rc.fill(0.0);
        self.restrict(l, r, rc);
        let ec = sized(ec, c.cells());
        ec.fill(0.0);
        self.vcycle(l + 1, ec, rc);
        self.prolong_add(l, ec, x);
    }

    /// The V-cycle below level 0 with Galerkin operators: forward multicolour
    /// Gauss-Seidel before the coarse correction, the reverse order after it.
    fn vcycle_galerkin(&self, l: usize, x: &mut [f64], b: &[f64]) {
        let op = &self.galerkin[l - 1];
        let mut bufs = self.scratch.get(l);
        let [r, rc, ec, scratch] = &mut *bufs;
        if l + 1 == self.levels.len() {
            for _ in 0..50 {
                op.smooth(x, b, false, scratch);
                op.smooth(x, b, true, scratch);
            }
            return;
        }
        for _ in 0..self.sweeps {
            op.smooth(x, b, false, scratch);
        }
        let r = sized(r, op.cells());
        r.fill(0.0);
        op.residual(x, b, r);
        self.coarse_correction(l, r, rc, ec, x);
        for _ in 0..self.sweeps {
            op.smooth(x, b, true, scratch);
        }
    }

    fn remove_mean(&self, v: &mut [f64]) {
        for &i in &self.inactive {
            v[i] = 0.0;
        }
        if self.singular {
            let active = (v.len() - self.inactive.len()).max(1);
            let m = sum(v) / active as f64;
            v.par_iter_mut().for_each(|x| *x -= m);
            for &i in &self.inactive {
                v[i] = 0.0;
            }
        }
    }

    /// Solves A x = b to relative residual `tol` (x holds the initial guess) by flexible
    /// CG with one V-cycle as the preconditioner.
    pub fn solve(
        &self,
        x: &mut [f64],
        b: &[f64],
        tol: f64,
        max_iter: usize,
    ) -> Result<SolveStats, NotConverged> {
        let mut stats = SolveStats::default();
        self.solve_into(x, b, tol, max_iter, &mut stats)?;
        Ok(stats)
    }

    /// [`Multigrid::solve`] with the statistics written into `stats` (its history's
    /// storage reused: the projection solves twice per step). On an error `stats`
    /// holds the history so far.
    pub fn solve_into(
        &self,
        x: &mut [f64],
        b: &[f64],
        tol: f64,
        max_iter: usize,
        stats: &mut SolveStats,
    ) -> Result<(), NotConverged> {
        let params = krylov::Params { tol, max_iter };
        let mut ws = self.workspace.get();
        let op = FineOperator(self);
        stats.history.clear();
        stats.iterations = 0;
        let Some(pad) = &self.padding else {
            stats.iterations = krylov::fcg(&op, self, x, b, params, &mut ws, &mut stats.history)?;
            return Ok(());
        };
        let mut vectors = self.pad_vectors.0.lock().unwrap_or_else(|e| e.into_inner());
        let [xp, bp] = &mut *vectors;
        pad.scatter(x, xp);
        pad.scatter(b, bp);
        let solved = krylov::fcg(&op, self, xp, bp, params, &mut ws, &mut stats.history);
        pad.gather(xp, x);
        stats.iterations = solved?;
        Ok(())
    }
}

#[cfg(test)]
mod tests;
