//! Deterministic parallel helpers shared by the solvers: task sizes, reductions that
//! give the same bits on any number of threads, and the shared view that multicolour
//! Gauss-Seidel passes write through.

use rayon::prelude::*;

/// Cells per parallel task. Small enough that the capsule's 2 mm grid (7 840 cells)
/// splits into several tasks per loop, large enough that rayon's scheduling stays a
/// small part of a task (measured in docs/performance.md, session 16). Only the speed
/// depends on it: every loop that uses it writes each element from one task, and the
/// reductions use their own fixed chunks.
const TASK_CELLS: usize = 2048;

/// Rows per parallel task, so that each task has at least `TASK_CELLS` (2 048) cells.
#[inline]
pub fn min_rows(row_len: usize) -> usize {
    if cfg!(miri) {
        // one row per task, so that Miri sees the concurrency of tiny test grids
        return 1;
    }
    (TASK_CELLS / row_len.max(1)).max(1)
}

/// `v` as numbered rows of `row_len` values for a parallel loop, each task at least
/// [`min_rows`] rows (the grain every grid loop uses).
pub fn rows_mut<T: Send>(
    v: &mut [T],
    row_len: usize,
) -> impl rayon::iter::IndexedParallelIterator<Item = (usize, &mut [T])> {
    use rayon::prelude::*;
    v.par_chunks_mut(row_len.max(1))
        .with_min_len(min_rows(row_len))
        .enumerate()
}

/// Sets `(a[f], b[f]) = value([i, j, k])` for every face of two arrays laid out over
/// `nf` (i fastest), rows of faces in parallel (each value on its own).
pub fn fill_pair_by_rows(
    a: &mut [f64],
    b: &mut [f64],
    nf: [usize; 3],
    value: impl Fn([usize; 3]) -> (f64, f64) + Sync,
) {
    use rayon::prelude::*;
    a.par_chunks_mut(nf[0].max(1))
        .zip(b.par_chunks_mut(nf[0].max(1)))
        .with_min_len(min_rows(nf[0]))
        .enumerate()
        .for_each(|(row, (ra, rb))| {
            let (j, k) = (row % nf[1], row / nf[1]);
            for (i, (x, y)) in ra.iter_mut().zip(rb.iter_mut()).enumerate() {
                (*x, *y) = value([i, j, k]);
            }
        });
}

/// Runs `f` in a fresh pool of `threads` threads (tests comparing thread counts).
#[cfg(test)]
pub(crate) fn on_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
        .install(f)
}

/// Runs `f` on a worker thread of rayon's global pool (directly when already on one)
/// and returns its result.
///
/// Why: a parallel loop started from a thread outside the pool is injected into the
/// pool's queue and its caller sleeps on a lock until the workers finish, a futex
/// wake-up and wait per loop; a time step runs hundreds of short loops. Started from a
/// worker, the same loops split with a plain `join` (measured: docs/performance.md,
/// session 16). The work and its bits do not change.
pub fn on_workers<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    if rayon::current_thread_index().is_some() {
        return f();
    }
    let mut out = None;
    rayon::scope(|_| out = Some(f()));
    out.expect("rayon::scope runs its closure before it returns")
}

/// Read access by linear index, shared by the stencil loops so that the same code
/// reads a plain slice or a [`ColourView`] (monomorphised: no cost for slices).
pub(crate) trait Values {
    /// The value at index i (panics out of range, as slice indexing does).
    fn at(&self, i: usize) -> f64;

    /// The value at index i, unchecked: for the stencil loops' interior cells, whose
    /// neighbours' indices are in range by construction (checked once per loop).
    ///
    /// # Safety
    /// i must be less than the length.
    unsafe fn at_unchecked(&self, i: usize) -> f64;

    /// The number of values.
    fn len(&self) -> usize;
}

impl Values for [f64] {
    #[inline]
    fn at(&self, i: usize) -> f64 {
        self[i]
    }

    #[inline]
    unsafe fn at_unchecked(&self, i: usize) -> f64 {
        // SAFETY: i < len (the caller's contract).
        unsafe { *self.get_unchecked(i) }
    }

    #[inline]
    fn len(&self) -> usize {
        <[f64]>::len(self)
    }
}

/// A vector that the tasks of one multicolour Gauss-Seidel pass read and write
/// concurrently, element by element through a raw pointer: no `&mut [f64]` over the
/// whole vector exists while the tasks run (that would be aliased mutable access, which
/// is undefined behaviour even with disjoint writes). Every access is bounds-checked.
pub(crate) struct ColourView<'a> {
    ptr: *mut f64,
    len: usize,
    _borrow: std::marker::PhantomData<&'a mut [f64]>,
}

// SAFETY: the view is a unique borrow of the vector for 'a; concurrent use is
// governed by the contract of `ColourView::new`.
unsafe impl Send for ColourView<'_> {}

unsafe impl Sync for ColourView<'_> {}

impl<'a> ColourView<'a> {
    /// A view of `x` for one colour pass.
    ///
    /// # Safety
    /// While the view is shared between threads, no element may be written by one
    /// thread and read or written by another (a colour pass writes only cells of its
    /// colour, each from the one task that owns the cell's row, and reads only cells of
    /// other colours).
    pub(crate) unsafe fn new(x: &'a mut [f64]) -> Self {
        Self {
            ptr: x.as_mut_ptr(),
            len: x.len(),
            _borrow: std::marker::PhantomData,
        }
    }

    /// Writes v at index i.
    #[inline]
    pub(crate) fn set(&self, i: usize, v: f64) {
        assert!(i < self.len, "index {i} out of range {}", self.len);
        // SAFETY: in bounds; no other thread touches element i (contract of `new`).
        unsafe { self.ptr.add(i).write(v) }
    }
}

impl Values for ColourView<'_> {
    #[inline]
    fn at(&self, i: usize) -> f64 {
        assert!(i < self.len, "index {i} out of range {}", self.len);
        // SAFETY: in bounds; no other thread writes element i (contract of `new`).
        unsafe { self.ptr.add(i).read() }
    }

    #[inline]
    unsafe fn at_unchecked(&self, i: usize) -> f64 {
        debug_assert!(i < self.len);
        // SAFETY: i < len (the caller's contract); no other thread writes element i
        // (contract of `new`).
        unsafe { self.ptr.add(i).read() }
    }

    #[inline]
    fn len(&self) -> usize {
        self.len
    }
}

/// Chunk length of the deterministic reductions.
const SUM_CHUNK: usize = 16384;

/// Most partial sums held on the stack (4M elements); longer vectors use a Vec.
const STACK_CHUNKS: usize = 256;

/// The sum of `partial(chunk)` over the fixed chunks of a vector of `len` values,
/// the partials added in chunk order (the same bits on any number of threads). The
/// partials live on the stack up to [`STACK_CHUNKS`]: the Krylov methods reduce
/// several times per iteration, and a time step should not allocate.
fn chunked_sum(len: usize, partial: impl Fn(usize) -> f64 + Sync) -> f64 {
    let chunks = len.div_ceil(SUM_CHUNK);
    let fill = |out: &mut [f64]| {
        out.par_iter_mut()
            .enumerate()
            .for_each(|(k, o)| *o = partial(k));
        out.iter().sum()
    };
    if chunks <= STACK_CHUNKS {
        let mut buf = [0.0f64; STACK_CHUNKS];
        fill(&mut buf[..chunks])
    } else {
        fill(&mut vec![0.0; chunks])
    }
}

/// a . b, summed in fixed chunks whose partial sums are added in order: the same
/// bits on any number of threads (rayon's own `sum` splits the work adaptively, and
/// its rounding then changes from run to run; a pinned contact line can turn that
/// into visible differences).
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "dot of vectors of different lengths");
    chunked_sum(a.len(), |k| {
        let r = k * SUM_CHUNK..((k + 1) * SUM_CHUNK).min(a.len());
        a[r.clone()]
            .iter()
            .zip(&b[r])
            .map(|(p, q)| p * q)
            .sum::<f64>()
    })
}

/// Sum of v, deterministic like [`dot`].
pub fn sum(v: &[f64]) -> f64 {
    chunked_sum(v.len(), |k| {
        v[k * SUM_CHUNK..((k + 1) * SUM_CHUNK).min(v.len())]
            .iter()
            .sum::<f64>()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn on_workers_runs_on_a_pool_thread_and_returns_the_result() {
        // a test thread is outside the pool: the closure must move onto a worker
        assert!(rayon::current_thread_index().is_none());
        let (inside, v) = on_workers(|| (rayon::current_thread_index(), 42));
        assert!(inside.is_some());
        assert_eq!(v, 42);
        // already on a worker: runs in place
        let nested = on_workers(|| {
            let me = rayon::current_thread_index();
            on_workers(rayon::current_thread_index) == me
        });
        assert!(nested);
    }
}
