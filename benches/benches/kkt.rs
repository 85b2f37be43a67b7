//! Sparse `L D L^T` of KKT matrices: numeric factorisation (with inertia)
//! and one solve, for faer's backend and apex's multifrontal one.
//!
//! Matrices: a synthetic ring-of-blocks KKT (always; the structure of the
//! trapezoidal lap-time problem, see `apex_nlp::linsolve::synthetic`) and
//! every Matrix Market file in `$APEX_KKT_DUMPS` (default
//! `../scratch/kkt/bench` beside the checkout), e.g. the Mugello KKT
//! matrices written by
//! `APEX_NLP_DUMP_KKT=/work/scratch/kkt/trap apex solve ...`. Missing dumps
//! are skipped with a message. Before timing, the fill, flops and predicted
//! cost of the AMD, the input and the bisection order are printed (`APEX_KKT_TABLE=1`: a
//! table of orderings x amalgamation rules with quick timings instead).
//!
//! Benchmarks per matrix: `factor/faer`, `solve/faer` (faer's choice of
//! simplicial/supernodal), `factor/mf`, `solve/mf` (the multifrontal
//! backend as the solver runs it: [`OrderingKind::Cheapest`]) and
//! `factor/mf-amd` (multifrontal with AMD forced), `factor/mf-par`,
//! `solve/mf-par` (two subtrees in parallel, as with `linsolve_threads =
//! 0`).
//!
//! `cargo bench -p apex-benches --bench kkt`

use std::path::PathBuf;
use std::time::Duration;

use apex_nlp::linsolve::mm::{SymmetricTriplets, read_matrix_market};
use apex_nlp::linsolve::synthetic::RingKkt;
use apex_nlp::linsolve::{
    FactorMode, FaerLdl, LdlSolver, Multifrontal, OrderingKind, Relaxation, analyse_ordering,
};
use criterion::{BenchmarkId, Criterion, criterion_group};

fn matrices() -> Vec<(String, SymmetricTriplets)> {
    let mut out = vec![(
        "ring1049".to_string(),
        RingKkt {
            nodes: 1049,
            ..Default::default()
        }
        .build(),
    )];
    let dir = std::env::var("APEX_KKT_DUMPS")
        .map(PathBuf::from)
        .unwrap_or_else(|_| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../scratch/kkt/bench"
            ))
        });
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(rd) => rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "mtx"))
            .collect(),
        Err(_) => Vec::new(),
    };
    files.sort();
    if files.is_empty() {
        eprintln!(
            "kkt bench: no dumped matrices in {} (set APEX_KKT_DUMPS); synthetic only",
            dir.display()
        );
    }
    for f in files {
        match read_matrix_market(&f) {
            Ok(m) => {
                let name = f
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                out.push((name, m));
            }
            Err(e) => eprintln!("kkt bench: skipping {e}"),
        }
    }
    out
}

fn load<S: LdlSolver>(s: &mut S, slot: &[usize], m: &SymmetricTriplets) {
    let v = s.values_mut();
    v.fill(0.0);
    for (&k, &x) in slot.iter().zip(&m.values) {
        v[k] += x;
    }
}

/// Minimum time of 10 factorisations and solves (an orientation for the
/// ordering table; the criterion benchmarks below are the measurement).
fn quick_times<S: LdlSolver>(s: &mut S, dim: usize) -> (f64, f64) {
    let mut rhs = vec![1.0; dim];
    let (mut tf, mut ts) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..10 {
        let t = std::time::Instant::now();
        let ok = s.factor().is_ok();
        tf = tf.min(t.elapsed().as_secs_f64());
        if ok {
            let t = std::time::Instant::now();
            s.solve_in_place(&mut rhs);
            ts = ts.min(t.elapsed().as_secs_f64());
        }
    }
    (tf, ts)
}

fn describe(name: &str, m: &SymmetricTriplets) {
    if std::env::var("APEX_KKT_TABLE").is_err() {
        // The candidates the solver's symbolic analysis compares: AMD, the
        // input order, and both orders of the bisection's parts.
        let mut candidates = vec![
            (
                "Amd".to_string(),
                apex_nlp::linsolve::ordering_of(m.dim, &m.entries, OrderingKind::Amd),
            ),
            (
                "Natural".to_string(),
                apex_nlp::linsolve::ordering_of(m.dim, &m.entries, OrderingKind::Natural),
            ),
        ];
        for (i, perm) in apex_nlp::linsolve::bisection_orders(m.dim, &m.entries)
            .into_iter()
            .enumerate()
        {
            let which = if i == 0 {
                "parts alone"
            } else {
                "separator clique"
            };
            candidates.push((format!("Bisection ({which})"), perm));
        }
        for (kind, perm) in candidates {
            // (the input order of a dumped lap matrix, its rows after all
            // variables, fills beyond the analysis's limit)
            let st = match analyse_ordering(m.dim, &m.entries, &perm, Relaxation::default()) {
                Ok(st) => st,
                Err(e) => {
                    eprintln!("{name}: dim {}, {kind}: {e:?}", m.dim);
                    continue;
                }
            };
            eprintln!(
                "{name}: dim {}, {kind}: nnz(L) {}, stored {}, supernodes {}, \
                 flops {:.3e}, update volume {:.3e}, predicted cost {:.3e}",
                m.dim,
                st.nnz_l,
                st.stored,
                st.supernodes,
                st.flops_supernodal,
                st.update_volume as f64,
                st.cost()
            );
        }
        return;
    }
    let (faer, _) = FaerLdl::new(m.dim, &m.entries, FactorMode::Auto, 1).expect("faer symbolic");
    eprintln!(
        "{name}: dim {}, nnz(upper) {}, faer auto ({}) nnz(L) {}",
        m.dim,
        faer.nnz(),
        if faer.is_supernodal() {
            "supernodal"
        } else {
            "simplicial"
        },
        faer.nnz_factor()
    );
    let n = m.inertia.map_or(m.dim / 2, |i| i.positive);
    let after = |use_max: bool| {
        let mut key: Vec<f64> = (0..m.dim).map(|i| i as f64).collect();
        let mut lo = vec![usize::MAX; m.dim];
        let mut hi = vec![0usize; m.dim];
        for &(i, j) in &m.entries {
            if i < n && j >= n {
                lo[j] = lo[j].min(i);
                hi[j] = hi[j].max(i);
            }
        }
        for r in n..m.dim {
            if hi[r] > 0 || lo[r] != usize::MAX {
                // the ring's closing rows touch the first and the last node
                let v = if use_max || hi[r] - lo[r] > m.dim / 4 {
                    hi[r]
                } else {
                    lo[r]
                };
                key[r] = v as f64 + 0.5 + (r - n) as f64 * 1e-9;
            }
        }
        let mut p: Vec<usize> = (0..m.dim).collect();
        p.sort_by(|a, b| key[*a].total_cmp(&key[*b]));
        p
    };
    for (oname, perm) in [
        (
            "amd",
            apex_nlp::linsolve::ordering_of(m.dim, &m.entries, OrderingKind::Amd),
        ),
        (
            "natural",
            apex_nlp::linsolve::ordering_of(m.dim, &m.entries, OrderingKind::Natural),
        ),
        ("after-max", after(true)),
        ("after-min", after(false)),
    ] {
        let cost = |f: f64, u: f64| Relaxation::Cost {
            per_front: f,
            per_update: u,
            max_cols: 128,
        };
        for (rname, relax) in [
            ("none", Relaxation::None),
            ("cholmod", Relaxation::cholmod()),
            ("c100/2", cost(100.0, 2.0)),
            ("c200/4", cost(200.0, 4.0)),
            ("c400/4", cost(400.0, 4.0)),
            ("c400/8", cost(400.0, 8.0)),
            ("c1000/8", cost(1000.0, 8.0)),
        ] {
            let st = match analyse_ordering(m.dim, &m.entries, &perm, relax) {
                Ok(st) => st,
                Err(e) => {
                    eprintln!("  {oname:8} relax {rname:8}: {e:?}");
                    continue;
                }
            };
            let (mut mf, slot) =
                Multifrontal::with_order(m.dim, &m.entries, &perm, relax).expect("symbolic");
            load(&mut mf, &slot, m);
            let (tf, ts) = quick_times(&mut mf, m.dim);
            eprintln!(
                "  {oname:8} relax {rname:8}: factor {:.2} ms, solve {:.3} ms (min of 10)",
                1e3 * tf,
                1e3 * ts
            );
            eprintln!(
                "  {oname:8} relax {rname:8}: nnz(L) {:9}, stored {:9}, supernodes {:6}, \
                 max cols {:4}, max front {:4}, flops simplicial {:.3e}, supernodal {:.3e}, update volume {:.3e}, mean run {:.1}",
                st.nnz_l,
                st.stored,
                st.supernodes,
                st.max_cols,
                st.max_front,
                st.flops_simplicial,
                st.flops_supernodal,
                st.update_volume as f64,
                st.update_volume as f64 / st.update_runs.max(1) as f64
            );
        }
    }
}

/// faer's backend and the multifrontal one as the solver runs it
/// ([`OrderingKind::Cheapest`]), both holding the values of `m`.
fn backends(m: &SymmetricTriplets) -> (FaerLdl, Multifrontal) {
    let (mut faer, slot) =
        FaerLdl::new(m.dim, &m.entries, FactorMode::Auto, 1).expect("faer symbolic");
    load(&mut faer, &slot, m);
    let (mut mf, slot) = Multifrontal::new(
        m.dim,
        &m.entries,
        OrderingKind::Cheapest,
        Relaxation::default(),
    )
    .expect("mf symbolic");
    load(&mut mf, &slot, m);
    (faer, mf)
}

/// `factor/{backend}` and `solve/{backend}` of one matrix (the solver
/// already holds its values and a valid factorisation).
fn factor_and_solve<S: LdlSolver>(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    backend: &str,
    name: &str,
    solver: &mut S,
    x: &[f64],
) {
    group.bench_with_input(
        BenchmarkId::new(format!("factor/{backend}"), name),
        &(),
        |b, _| b.iter(|| solver.factor().expect("factor")),
    );
    let mut rhs = x.to_vec();
    group.bench_with_input(
        BenchmarkId::new(format!("solve/{backend}"), name),
        &(),
        |b, _| {
            b.iter(|| {
                rhs.copy_from_slice(x);
                solver.solve_in_place(&mut rhs)
            })
        },
    );
}

fn bench(c: &mut Criterion) {
    let mats = matrices();
    let mut group = c.benchmark_group("kkt");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    for (name, m) in &mats {
        describe(name, m);
        let x: Vec<f64> = (0..m.dim).map(|i| (0.37 * i as f64).sin()).collect();
        let (mut faer, mut mf) = backends(m);
        let ref_inertia = faer.factor().expect("faer factor");
        factor_and_solve(&mut group, "faer", name, &mut faer, &x);
        let inertia = mf.factor().expect("mf factor");
        if inertia != ref_inertia {
            eprintln!("{name}: inertia {inertia:?} differs from faer's {ref_inertia:?}");
        }
        factor_and_solve(&mut group, "mf", name, &mut mf, &x);
        let (mut amd, slot) =
            Multifrontal::new(m.dim, &m.entries, OrderingKind::Amd, Relaxation::default())
                .expect("mf symbolic");
        load(&mut amd, &slot, m);
        group.bench_with_input(BenchmarkId::new("factor/mf-amd", name), &(), |b, _| {
            b.iter(|| amd.factor().expect("factor"))
        });
        // The solver with `linsolve_threads != 1`: two subtrees side by side.
        let (mut par, slot) = Multifrontal::new_with(
            m.dim,
            &m.entries,
            OrderingKind::Cheapest,
            Relaxation::default(),
            true,
        )
        .expect("mf symbolic");
        load(&mut par, &slot, m);
        if par.factor().is_ok() {
            eprintln!("{name}: parallel shares {:?}", par.parallel_shares());
            factor_and_solve(&mut group, "mf-par", name, &mut par, &x);
        } else {
            eprintln!("{name}: the parallel ordering meets a zero pivot; skipped");
        }
    }
    group.finish();
}

/// `APEX_KKT_PROFILE=name` (a substring of a matrix name): instead of the
/// criterion run, 10 factorisations and 10 solves of each backend on that
/// matrix, for instruction counts, e.g.
/// `valgrind --tool=callgrind --toggle-collect='*Multifrontal*factor*' target/release/deps/kkt-*`.
fn profile(pattern: &str) {
    for (name, m) in matrices().iter().filter(|(n, _)| n.contains(pattern)) {
        let (mut faer, mut mf) = backends(m);
        let mut rhs = vec![1.0; m.dim];
        for _ in 0..10 {
            let _ = faer.factor();
            faer.solve_in_place(&mut rhs);
            let _ = mf.factor();
            mf.solve_in_place(&mut rhs);
        }
        eprintln!("{name}: 10 factorisations and solves per backend done");
    }
}

criterion_group! {
    name = benches;
    // No plots: the plotters backend needs a system font this machine lacks.
    config = Criterion::default().without_plots();
    targets = bench
}

fn main() {
    if let Ok(p) = std::env::var("APEX_KKT_PROFILE") {
        profile(&p);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
