//! A lap solve's iterations allocate nothing of the problem's size: the
//! model is evaluated in per-thread scratch (`problem::with_scratch`), the
//! NLP values in buffers made once. Counted by a global allocator, so this
//! binary holds one test only.

use apex_model::{Car, VehicleModel};
use apex_ocp::{LapProblem, Mesh, Scheme};
use apex_testproblems::alloc::{Counting, allocations_after_warm_up};
use std::sync::Arc;

#[global_allocator]
static ALLOCATOR: Counting = Counting;

#[test]
fn lap_iterations_allocate_nothing_of_the_problems_size() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tracks/handling.kappa.csv"
    );
    let track = apex_track::load(std::path::Path::new(path)).unwrap();
    let mesh = Mesh::from_track(&track, 10.0).unwrap();
    let model = apex_model::registry::build("pm", &Car::default()).unwrap();
    let model: Arc<dyn VehicleModel> = Arc::from(model);
    let p = LapProblem::new(model, mesh, Scheme::HermiteSimpson, &|_s, _road, z| {
        z[1] = 30.0;
    })
    .unwrap();
    let (count, bytes, iterates) = allocations_after_warm_up(&p);
    assert!(iterates > 20, "{iterates} iterations");
    // Measured: 2 allocations over 45 iterations (a thread's first
    // scratch, the filter growing), where a scratch vector per parallel
    // task made 60-230 per iteration.
    assert!(
        count <= 8 && bytes < 16 * 1024,
        "{count} allocations, {bytes} bytes over {iterates} iterations"
    );
}
