//! Where the solve runs does not change it: from the main thread
//! ([`solve`] moves onto a worker of the global rayon pool), on a pool of
//! one thread and on a pool of two, with and without the polling helper of
//! `Settings::active_wait`, the iterates are bit for bit the same.
//! (The two-way split of the factorisation, whose halves run side by side
//! or in turn, is tested against the sequential pass in
//! `linsolve::multifrontal`.)

use apex_nlp::{Nlp, Settings, Solution, solve};
use apex_testproblems::scalable::{Brachistochrone, BrysonDenham};

fn on_pool(threads: usize, p: &dyn Nlp, s: &Settings) -> Solution {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool")
        .install(|| solve(p, s).expect("setup"))
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn check(p: &dyn Nlp) {
    let s = Settings::default();
    let main = solve(p, &s).expect("setup");
    for threads in [1, 2] {
        let other = on_pool(threads, p, &s);
        assert_eq!(other.status, main.status, "{threads} threads");
        assert_eq!(other.iterations, main.iterations, "{threads} threads");
        assert_eq!(bits(&other.x), bits(&main.x), "{threads} threads");
    }
    // From the main thread without the polling helper.
    let mut no_polling = s.clone();
    no_polling.active_wait = false;
    let sleeping = solve(p, &no_polling).expect("setup");
    assert_eq!(sleeping.iterations, main.iterations, "active_wait = false");
    assert_eq!(bits(&sleeping.x), bits(&main.x), "active_wait = false");
}

#[test]
fn bryson_denham_is_the_same_on_any_thread() {
    check(&BrysonDenham::new(2_000));
}

#[test]
fn brachistochrone_is_the_same_on_any_thread() {
    check(&Brachistochrone::new(2_000));
}

/// Two solves started at once from threads outside the pool, each with its
/// polling helper: both finish, with the iterates of a solve alone.
#[test]
fn concurrent_solves_from_outside_the_pool_finish_alike() {
    let p = BrysonDenham::new(2_000);
    let s = Settings::default();
    let alone = solve(&p, &s).expect("setup");
    let (a, b) = std::thread::scope(|scope| {
        let a = scope.spawn(|| solve(&p, &s).expect("setup"));
        let b = scope.spawn(|| solve(&p, &s).expect("setup"));
        (a.join().expect("thread a"), b.join().expect("thread b"))
    });
    for other in [a, b] {
        assert_eq!(other.iterations, alone.iterations);
        assert_eq!(bits(&other.x), bits(&alone.x));
    }
}
