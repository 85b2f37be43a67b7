//! A kept symbolic analysis ([`AnalysisCache`]) saves only time: a solve
//! that reuses it has the iterates of a solve that analyses its own matrix,
//! bit for bit, and an analysis is reused only for the same pattern and
//! settings.

use apex_nlp::{AnalysisCache, NoObserver, Settings, Solution, solve, solve_with_cache};
use apex_testproblems::scalable::{Brachistochrone, BrysonDenham};

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn assert_same(a: &Solution, b: &Solution, what: &str) {
    assert_eq!(a.status, b.status, "{what}");
    assert_eq!(a.iterations, b.iterations, "{what}");
    assert_eq!(bits(&a.x), bits(&b.x), "{what}");
    assert_eq!(bits(&a.lambda), bits(&b.lambda), "{what}");
}

/// Without `2 x 2` pivot pairs the analysis depends on the pattern only.
fn unpaired() -> Settings {
    let mut s = Settings::default();
    s.linsolve_pivot_pairs = false;
    s
}

#[test]
fn a_second_solve_of_the_same_structure_reuses_the_analysis_with_the_same_iterates() {
    let s = unpaired();
    let p = Brachistochrone::new(500);
    let fresh = solve(&p, &s).expect("setup");
    let mut cache = AnalysisCache::new();
    let first = solve_with_cache(&p, &s, &mut NoObserver, &mut cache).expect("setup");
    assert_eq!(cache.hits(), 0);
    assert!(!cache.is_empty(), "the analysis is kept");
    let second = solve_with_cache(&p, &s, &mut NoObserver, &mut cache).expect("setup");
    assert_eq!(cache.hits(), 1, "the second solve reuses the analysis");
    assert!(first.status.is_converged());
    assert_same(&first, &fresh, "first solve");
    assert_same(&second, &fresh, "reused analysis");
    assert!(!first.stats.analysis_reused);
    assert!(second.stats.analysis_reused);
    assert_eq!(second.stats.symbolic.count, 1);
    assert!(
        second.stats.symbolic.time < first.stats.symbolic.time,
        "reuse {:?} against analysis {:?}",
        second.stats.symbolic.time,
        first.stats.symbolic.time
    );
}

#[test]
fn another_structure_or_other_settings_get_their_own_analysis() {
    let s = unpaired();
    let mut cache = AnalysisCache::new();
    let small = Brachistochrone::new(300);
    let large = Brachistochrone::new(400);
    solve_with_cache(&small, &s, &mut NoObserver, &mut cache).expect("setup");
    // another pattern
    let other = solve_with_cache(&large, &s, &mut NoObserver, &mut cache).expect("setup");
    assert_eq!(cache.hits(), 0);
    assert_same(
        &other,
        &solve(&large, &s).expect("setup"),
        "another pattern",
    );
    // the same pattern, a sequential factorisation
    let mut sequential = s.clone();
    sequential.linsolve_threads = 1;
    let seq = solve_with_cache(&large, &sequential, &mut NoObserver, &mut cache).expect("setup");
    assert_eq!(cache.hits(), 0);
    assert_same(
        &seq,
        &solve(&large, &sequential).expect("setup"),
        "other settings",
    );
    // now kept for the sequential settings
    solve_with_cache(&large, &sequential, &mut NoObserver, &mut cache).expect("setup");
    assert_eq!(cache.hits(), 1);
}

/// Bryson-Denham's factor is sparse enough for `2 x 2` pivot pairs, which
/// are chosen from the starting point's Jacobian: such an analysis is not
/// kept, and with the pairs turned off it is.
#[test]
fn an_analysis_with_pairs_chosen_from_values_is_not_kept() {
    let p = BrysonDenham::new(200);
    let mut cache = AnalysisCache::new();
    let paired =
        solve_with_cache(&p, &Settings::default(), &mut NoObserver, &mut cache).expect("setup");
    assert!(paired.status.is_converged());
    assert!(cache.is_empty());
    let s = unpaired();
    solve_with_cache(&p, &s, &mut NoObserver, &mut cache).expect("setup");
    assert!(!cache.is_empty());
    let again = solve_with_cache(&p, &s, &mut NoObserver, &mut cache).expect("setup");
    assert_eq!(cache.hits(), 1);
    assert_same(&again, &solve(&p, &s).expect("setup"), "unpaired, reused");
}

/// A clone carries its own copy of the analysis: two solves on other
/// threads each reuse it, with the iterates of a fresh solve.
#[test]
fn clones_of_a_cache_serve_solves_on_other_threads() {
    let s = unpaired();
    let p = Brachistochrone::new(400);
    let fresh = solve(&p, &s).expect("setup");
    let mut reference = AnalysisCache::new();
    solve_with_cache(&p, &s, &mut NoObserver, &mut reference).expect("setup");
    let (a, b) = std::thread::scope(|scope| {
        let run = || {
            let mut mine = reference.clone();
            let sol = solve_with_cache(&p, &s, &mut NoObserver, &mut mine).expect("setup");
            (sol, mine.hits())
        };
        let a = scope.spawn(run);
        let b = scope.spawn(run);
        (a.join().unwrap(), b.join().unwrap())
    });
    for (sol, hits) in [a, b] {
        assert_eq!(hits, 1);
        assert!(sol.stats.analysis_reused);
        assert_same(&sol, &fresh, "a clone's analysis");
    }
}
