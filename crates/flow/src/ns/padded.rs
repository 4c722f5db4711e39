//! Fields copied with ghost layers, so that the two-phase stencils (momentum fluxes,
//! stress operator) index them without branching on the boundary.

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

    /// Pads a field of `extent` values per axis, taking every value (inside or
    /// ghost) from `fetch` (the reference for [`Padded::from_field`]).
    #[cfg(test)]
    pub(super) fn new(extent: [usize; 3], two_d: bool, fetch: impl Fn([isize; 3]) -> f64) -> Self {
        let ghost = [Self::G, Self::G, if two_d { 0 } else { Self::G }];
        let size = [
            extent[0] + 2 * ghost[0] as usize,
            extent[1] + 2 * ghost[1] as usize,
            extent[2] + 2 * ghost[2] as usize,
        ];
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
        fetch: impl Fn([isize; 3]) -> f64,
    ) {
        let ghost = [Self::G, Self::G, if two_d { 0 } else { Self::G }];
        let size = [
            extent[0] + 2 * ghost[0] as usize,
            extent[1] + 2 * ghost[1] as usize,
            extent[2] + 2 * ghost[2] as usize,
        ];
        let g0 = ghost[0] as usize;
        let data = &mut self.data;
        data.clear();
        data.reserve(size[0] * size[1] * size[2]);
        for k in 0..size[2] {
            let kk = k as isize - ghost[2];
            for j in 0..size[1] {
                let jj = j as isize - ghost[1];
                let inside =
                    (0..direct[1] as isize).contains(&jj) && (0..direct[2] as isize).contains(&kk);
                if !inside {
                    data.extend((0..size[0]).map(|i| fetch([i as isize - ghost[0], jj, kk])));
                    continue;
                }
                let row = extent[0] * (jj as usize + extent[1] * kk as usize);
                data.extend((0..g0).map(|i| fetch([i as isize - ghost[0], jj, kk])));
                data.extend_from_slice(&values[row..row + direct[0]]);
                data.extend(
                    (g0 + direct[0]..size[0]).map(|i| fetch([i as isize - ghost[0], jj, kk])),
                );
            }
        }
        self.size = size;
        self.ghost = ghost;
    }

    #[inline]
    pub(super) fn at(&self, idx: [isize; 3]) -> f64 {
        let i = (idx[0] + self.ghost[0]) as usize;
        let j = (idx[1] + self.ghost[1]) as usize;
        let k = (idx[2] + self.ghost[2]) as usize;
        self.data[i + self.size[0] * (j + self.size[1] * k)]
    }
}
