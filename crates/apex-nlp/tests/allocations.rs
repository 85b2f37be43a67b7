//! The solver's iterations allocate nothing of the problem's size: every
//! buffer is made at setup and reused (the factorisation and the solves
//! allocate nothing either, `linsolve::multifrontal`'s tests). Counted by
//! a global allocator, so this binary holds one test only.

use apex_testproblems::alloc::{Counting, allocations_after_warm_up};
use apex_testproblems::scalable::BrysonDenham;

#[global_allocator]
static ALLOCATOR: Counting = Counting;

#[test]
fn iterations_allocate_nothing_of_the_problems_size() {
    // Bryson-Denham at N = 2 000: vectors of 48 KB and more.
    let p = BrysonDenham::new(2000);
    let (count, bytes, iterates) = allocations_after_warm_up(&p);
    assert!(iterates > 20, "{iterates} iterations");
    // Measured: nothing at all.
    assert!(
        count <= 8 && bytes < 16 * 1024,
        "{count} allocations, {bytes} bytes over {iterates} iterations"
    );
}
