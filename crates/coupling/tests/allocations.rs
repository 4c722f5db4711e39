//! The flow solver's time step allocates nothing once it has run (issue 12): a
//! counting global allocator around the capsule's own CFD set-up (3-D water/air with
//! surface tension, the tube and the capsule as embedded bodies, implicit viscosity,
//! the tube wall sliding and the pool's ends moving as in a coupled run).
//!
//! Its own test binary: the allocator counts every thread of the process, so no
//! other test may run beside it.
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static COUNT: AtomicUsize = AtomicUsize::new(0);
static BYTES: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        COUNT.fetch_add(1, Ordering::Relaxed);
        BYTES.fetch_add(l.size(), Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        COUNT.fetch_add(1, Ordering::Relaxed);
        BYTES.fetch_add(n, Ordering::Relaxed);
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

fn counts() -> (usize, usize) {
    (COUNT.load(Ordering::Relaxed), BYTES.load(Ordering::Relaxed))
}

#[test]
fn the_capsules_two_phase_step_allocates_nothing_after_the_first() {
    use capsule::case::Case;
    let case = Case::default()
        .with_value("fluid.model", toml::Value::String("cfd".into()))
        .unwrap();
    let (p, st) = coupling::from_case(&case).unwrap();
    let layout = coupling::Layout::new(&p, &st);
    let mut s = layout.solver(&p).unwrap();
    // one thread: the pool's threads are then started before the counted steps (on
    // more threads the work-stealing deques may grow at any time)
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let mut t = 0.0;
        let mut step = |s: &mut flow::Solver, k: usize| {
            // the capsule frame of a capsule accelerating at 2 m/s^2
            let u = 2.0 * t;
            s.body = [-2.0, -p.gravity, 0.0];
            s.set_body_velocity(coupling::domain::TUBE, [-u, 0.0, 0.0])
                .unwrap();
            s.bc[0] = layout.ends(-u);
            s.bc[1] = layout.ends(-u);
            let dt = s.stable_dt();
            s.step(dt).unwrap_or_else(|e| panic!("step {k}: {e}"));
            t += dt;
        };
        for k in 0..2 {
            step(&mut s, k);
        }
        for k in 2..5 {
            let (c0, b0) = counts();
            step(&mut s, k);
            let (c1, b1) = counts();
            assert_eq!(
                (c1 - c0, b1 - b0),
                (0, 0),
                "step {k} of {} cells: (allocations, bytes)",
                s.grid.cells()
            );
        }
    });
}
