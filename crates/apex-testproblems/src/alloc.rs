//! Test support: a counting global allocator and an observer that reads
//! it at every solver iteration, to check that iterations allocate nothing
//! of the problem's size.
//!
//! A test binary installs it with
//! `#[global_allocator] static A: Counting = Counting;`. The counters are
//! process-wide (the solver's parallel passes run on pool threads), so such
//! a binary should hold one test only.

use apex_nlp::{Control, IterRecord, Nlp, Observer, Settings, solve_with_observer};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

static COUNT: AtomicUsize = AtomicUsize::new(0);
static BYTES: AtomicUsize = AtomicUsize::new(0);

/// The system allocator, counting allocations and their bytes.
#[derive(Debug)]
pub struct Counting;

fn bump(bytes: usize) {
    COUNT.fetch_add(1, Ordering::Relaxed);
    BYTES.fetch_add(bytes, Ordering::Relaxed);
}

// SAFETY: forwards to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        bump(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump(new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Allocations and bytes allocated so far (through [`Counting`]).
pub fn counters() -> (usize, usize) {
    (COUNT.load(Ordering::Relaxed), BYTES.load(Ordering::Relaxed))
}

/// Records [`counters`] at every iteration.
#[derive(Debug, Default)]
pub struct AllocationProbe {
    /// The counters at each iterate, in order.
    pub at_iterate: Vec<(usize, usize)>,
}

impl AllocationProbe {
    /// A probe with room for `iterations` records (so that recording does
    /// not allocate).
    pub fn with_capacity(iterations: usize) -> Self {
        Self {
            at_iterate: Vec::with_capacity(iterations),
        }
    }

    /// Allocations and bytes from iterate `from` to the last.
    pub fn since(&self, from: usize) -> (usize, usize) {
        match (self.at_iterate.get(from), self.at_iterate.last()) {
            (Some(a), Some(b)) => (b.0 - a.0, b.1 - a.1),
            _ => (0, 0),
        }
    }
}

impl Observer for AllocationProbe {
    fn on_iter(&mut self, _record: &IterRecord, _x: &[f64]) -> Control {
        self.at_iterate.push(counters());
        Control::Continue
    }
}

/// Solves `nlp` with the default settings (panics unless it converges) and
/// returns the allocations and bytes [`Counting`] saw from the third
/// iterate on (the first ones may still grow a buffer, e.g. the filter's),
/// and the number of iterates.
pub fn allocations_after_warm_up(nlp: &dyn Nlp) -> (usize, usize, usize) {
    let mut probe = AllocationProbe::with_capacity(1000);
    let sol = solve_with_observer(nlp, &Settings::default(), &mut probe).expect("setup");
    assert!(sol.status.is_converged(), "{:?}", sol.status);
    let (count, bytes) = probe.since(2);
    (count, bytes, probe.at_iterate.len())
}
