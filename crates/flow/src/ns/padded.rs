//! Fields copied with ghost layers, so that the two-phase stencils (momentum fluxes,
//! stress operator) index them without branching on the boundary.

/// One piece of a padded layout ([`Padded::walk`]).
enum Part {
    /// A value from elsewhere: the padded index it lands at, as a field index.
    Fetch([isize; 3]),
    /// Stored values `start..start + len` of the field, as they are.
    Copy(usize, usize),
}

/// [`Padded::plan`]'s mark for a value read as it is (no ghost rule).
pub(super) const NO_SIDE: u8 = u8::MAX;

/// A face or cell field copied with two ghost layers in each direction of the grid
/// (none across a 2-D grid), so that the stencils index it without branching.
#[derive(Debug, Default)]
pub(crate) struct Padded {
    pub(super) data: Vec<f64>,
    pub(super) size: [usize; 3],
    ghost: [isize; 3],
}

impl Padded {
    const G: isize = 2;

    /// The padded size and the ghost layers of a field of `extent` values per axis.
    fn layout(extent: [usize; 3], two_d: bool) -> ([usize; 3], [isize; 3]) {
        let ghost = [Self::G, Self::G, if two_d { 0 } else { Self::G }];
        let size = [
            extent[0] + 2 * ghost[0] as usize,
            extent[1] + 2 * ghost[1] as usize,
            extent[2] + 2 * ghost[2] as usize,
        ];
        (size, ghost)
    }

    /// Pads a field of `extent` values per axis, taking every value (inside or
    /// ghost) from `fetch` (the reference for [`Padded::from_field`]).
    #[cfg(test)]
    pub(super) fn new(extent: [usize; 3], two_d: bool, fetch: impl Fn([isize; 3]) -> f64) -> Self {
        let (size, ghost) = Self::layout(extent, two_d);
        let mut data = Vec::with_capacity(size[0] * size[1] * size[2]);
        for k in 0..size[2] {
            for j in 0..size[1] {
                for i in 0..size[0] {
                    data.push(fetch([
                        i as isize - ghost[0],
                        j as isize - ghost[1],
                        k as isize - ghost[2],
                    ]));
                }
            }
        }
        Self { data, size, ghost }
    }

    /// As [`Padded::new`], in this padding's storage, for a stored field `values` laid
    /// out over `extent` (i fastest) whose entries with every index inside
    /// `0..direct[b]` are what `fetch` returns there: those are copied row by row,
    /// `fetch` gives the rest (ghosts, and the wrapped last face along a periodic
    /// normal). The same values, far cheaper, and no allocation once the padding has
    /// held a field of this size: the implicit viscous solve pads three components per
    /// operator application.
    pub(super) fn refill(
        &mut self,
        extent: [usize; 3],
        two_d: bool,
        values: &[f64],
        direct: [usize; 3],
        fetch: impl Fn([isize; 3]) -> f64 + Sync,
    ) {
        use rayon::prelude::*;
        let (size, ghost) = Self::layout(extent, two_d);
        let g0 = ghost[0] as usize;
        let mut data = std::mem::take(&mut self.data);
        data.resize(size[0] * size[1] * size[2], 0.0);
        // each padded row on its own, in parallel: the layout of `walk` (whole rows
        // fetched outside `direct`, else ghosts, the stored run, ghosts)
        crate::solve::par::rows_mut(&mut data, size[0]).for_each(|(row, out)| {
            let jj = (row % size[1]) as isize - ghost[1];
            let kk = (row / size[1]) as isize - ghost[2];
            let at = |i: usize| fetch([i as isize - ghost[0], jj, kk]);
            let inside =
                (0..direct[1] as isize).contains(&jj) && (0..direct[2] as isize).contains(&kk);
            if !inside {
                out.iter_mut().enumerate().for_each(|(i, o)| *o = at(i));
                return;
            }
            let start = extent[0] * (jj as usize + extent[1] * kk as usize);
            let (lo, rest) = out.split_at_mut(g0);
            let (mid, hi) = rest.split_at_mut(direct[0]);
            lo.iter_mut().enumerate().for_each(|(i, o)| *o = at(i));
            mid.copy_from_slice(&values[start..start + direct[0]]);
            let first = g0 + direct[0];
            hi.iter_mut()
                .enumerate()
                .for_each(|(i, o)| *o = at(first + i));
        });
        self.data = data;
        self.size = size;
        self.ghost = ghost;
    }

    /// The padded layout of a field of `extent` values per axis, in storage order:
    /// `Part::Copy` for each run of stored values taken as they are (the rows inside
    /// `0..direct`), `Part::Fetch` for each value from elsewhere (ghosts, and the
    /// wrapped last face along a periodic normal). Returns the padded size and ghosts.
    fn walk(
        extent: [usize; 3],
        two_d: bool,
        direct: [usize; 3],
        mut visit: impl FnMut(Part),
    ) -> ([usize; 3], [isize; 3]) {
        let (size, ghost) = Self::layout(extent, two_d);
        let g0 = ghost[0] as usize;
        let at = |i: usize, jj: isize, kk: isize| Part::Fetch([i as isize - ghost[0], jj, kk]);
        for k in 0..size[2] {
            let kk = k as isize - ghost[2];
            for j in 0..size[1] {
                let jj = j as isize - ghost[1];
                let inside =
                    (0..direct[1] as isize).contains(&jj) && (0..direct[2] as isize).contains(&kk);
                if !inside {
                    (0..size[0]).for_each(|i| visit(at(i, jj, kk)));
                    continue;
                }
                (0..g0).for_each(|i| visit(at(i, jj, kk)));
                visit(Part::Copy(
                    extent[0] * (jj as usize + extent[1] * kk as usize),
                    direct[0],
                ));
                (g0 + direct[0]..size[0]).for_each(|i| visit(at(i, jj, kk)));
            }
        }
        (size, ghost)
    }

    /// The sources of the values [`Padded::refill`] fetches (those it does not copy
    /// row by row), in its order: the face index to read and the side whose ghost rule
    /// applies (`NO_SIDE`: none), as `source` gives them. With the plan, a refill of a
    /// field of the same layout needs no index arithmetic per ghost
    /// ([`Padded::refill_planned`]).
    pub(super) fn plan(
        extent: [usize; 3],
        two_d: bool,
        direct: [usize; 3],
        source: impl Fn([isize; 3]) -> (usize, Option<usize>),
        plan: &mut Vec<(u32, u8)>,
    ) {
        plan.clear();
        Self::walk(extent, two_d, direct, |part| {
            if let Part::Fetch(q) = part {
                let (f, side) = source(q);
                plan.push((f as u32, side.map_or(NO_SIDE, |s| s as u8)));
            }
        });
    }

    /// [`Padded::refill`] with the fetched values from a [`Padded::plan`]: each is
    /// `values[f]`, or `ghost(side, values[f])` where the plan names a side.
    pub(super) fn refill_planned(
        &mut self,
        extent: [usize; 3],
        two_d: bool,
        values: &[f64],
        direct: [usize; 3],
        plan: &[(u32, u8)],
        ghost_rule: impl Fn(usize, f64) -> f64,
    ) {
        let mut next = plan.iter();
        let mut data = std::mem::take(&mut self.data);
        data.clear();
        (self.size, self.ghost) = Self::walk(extent, two_d, direct, |part| match part {
            Part::Fetch(_) => {
                let &(f, side) = next.next().expect("a plan for this layout");
                let v = values[f as usize];
                data.push(if side == NO_SIDE {
                    v
                } else {
                    ghost_rule(side as usize, v)
                });
            }
            Part::Copy(start, len) => data.extend_from_slice(&values[start..start + len]),
        });
        assert!(next.next().is_none(), "a plan for another layout");
        self.data = data;
    }

    #[inline]
    pub(super) fn at(&self, idx: [isize; 3]) -> f64 {
        self.data[self.flat(idx)]
    }

    /// The storage index of field index `idx` (ghosts included): [`Padded::at`] reads
    /// `data[flat(idx)]`, and `flat(idx) + d stride(b)` is the value d along axis b.
    #[inline]
    pub(super) fn flat(&self, idx: [isize; 3]) -> usize {
        let i = (idx[0] + self.ghost[0]) as usize;
        let j = (idx[1] + self.ghost[1]) as usize;
        let k = (idx[2] + self.ghost[2]) as usize;
        i + self.size[0] * (j + self.size[1] * k)
    }

    /// The storage distance between neighbours along axis b (see [`Padded::flat`]).
    #[inline]
    pub(super) fn stride(&self, b: usize) -> usize {
        match b {
            0 => 1,
            1 => self.size[0],
            _ => self.size[0] * self.size[1],
        }
    }
}
