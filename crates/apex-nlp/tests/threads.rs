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

/// A problem whose objective panics (a bug in the user's callback).
struct PanickingObjective;

impl Nlp for PanickingObjective {
    fn dims(&self) -> apex_nlp::Dims {
        apex_nlp::Dims {
            n: 1,
            m: 0,
            nnz_jacobian: 0,
            nnz_hessian: 1,
        }
    }
    fn bounds(&self, xl: &mut [f64], xu: &mut [f64], _gl: &mut [f64], _gu: &mut [f64]) {
        xl.fill(f64::NEG_INFINITY);
        xu.fill(f64::INFINITY);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.fill(0.0);
    }
    fn jacobian_structure(&self, _rows: &mut [usize], _cols: &mut [usize]) {}
    fn hessian_structure(&self, rows: &mut [usize], cols: &mut [usize]) {
        rows[0] = 0;
        cols[0] = 0;
    }
    fn objective(&self, _x: &[f64]) -> Result<f64, apex_nlp::EvalError> {
        panic!("a bug in the objective")
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), apex_nlp::EvalError> {
        g[0] = x[0];
        Ok(())
    }
    fn constraints(&self, _x: &[f64], _g: &mut [f64]) -> Result<(), apex_nlp::EvalError> {
        Ok(())
    }
    fn jacobian_values(&self, _x: &[f64], _v: &mut [f64]) -> Result<(), apex_nlp::EvalError> {
        Ok(())
    }
    fn hessian_values(
        &self,
        _x: &[f64],
        obj_factor: f64,
        _lambda: &[f64],
        v: &mut [f64],
    ) -> Result<(), apex_nlp::EvalError> {
        v[0] = obj_factor;
        Ok(())
    }
}

/// A panic in a callback reaches the caller (with the polling helper on,
/// the helper must stop when the solve unwinds, not keep the scope open).
#[test]
fn a_panicking_callback_propagates_instead_of_hanging() {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let r = std::panic::catch_unwind(|| solve(&PanickingObjective, &Settings::default()));
        tx.send(r.is_err()).expect("send");
    });
    let panicked = rx
        .recv_timeout(std::time::Duration::from_secs(60))
        .expect("the solve neither returned nor panicked within 60 s");
    assert!(panicked, "the callback's panic was swallowed");
}
