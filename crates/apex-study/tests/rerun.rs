//! The rerun sink writes a valid `.rrd` recording (feature `rerun`).
#![cfg(feature = "rerun")]

mod common;

use std::sync::Arc;

use apex_study::rrd::RerunRecorder;
use apex_study::{FakeRunner, NoProgress, RunOptions, SinkFactory, run_study};
use common::{BASE, Sandbox};

#[test]
fn iterations_are_recorded_to_an_rrd_file() {
    let sb = Sandbox::new("rerun");
    let study = sb
        .load(&format!(
            "{BASE}[[case]]\nname = \"battery-off\"\nmodel.battery = \"off\"\n"
        ))
        .unwrap();
    let path = sb.dir.join("iterations.rrd");
    let recorder = RerunRecorder::create(&path).unwrap();

    // A sink used by hand, as the real runner's observer will.
    let mut sink = recorder.sink(&study.baseline().case);
    sink.log_track(&[[0.0, 1.0], [1.0, 1.0]], &[[0.0, -1.0], [1.0, -1.0]]);
    for it in 0..5u32 {
        let scalars = [
            ("objective", 100.0 - f64::from(it)),
            ("inf_pr", 0.1f64.powi(it as i32)),
        ];
        sink.log_iteration(
            it,
            &scalars,
            &[[0.0, 0.0], [1.0, 0.5]],
            &[(0.0, 30.0), (1.0, 31.0)],
        );
    }
    sink.finish();

    // And through the fake runner for every case of a study.
    let runner = FakeRunner::new().with_sinks(Arc::new(recorder.clone()));
    let report = run_study(
        &study,
        &runner,
        &RunOptions { threads: Some(2) },
        &NoProgress,
    )
    .unwrap();
    assert!(report.all_converged());
    recorder.finish().unwrap();

    let bytes = std::fs::read(&path).unwrap();
    assert!(bytes.len() > 1000, "{} bytes", bytes.len());
    assert!(bytes.starts_with(b"RRF2"), "magic {:?}", &bytes[..4]);
    // Read it back: every message decodes, and it holds at least the rows
    // logged by hand above (2 edges + 5 iterations x 4 entities).
    let rows = apex_study::rrd::count_rows(&path).unwrap();
    assert!(rows >= 22, "{rows} rows");
}

#[test]
fn the_real_solver_logs_its_iterations() {
    use apex_study::ApexRunner;
    use apex_study::case::{CaseRunner, ModelChoice};
    let sb = Sandbox::new("rerun-real");
    let study = sb.load(BASE).unwrap();
    let mut case = study.baseline().case.clone();
    case.track = std::path::PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tracks/oval.toml"
    ));
    case.model = ModelChoice::parse("pm").unwrap();
    case.battery = false;
    case.homotopy = ModelChoice::parse("pm").unwrap().default_homotopy();
    let path = sb.dir.join("solver.rrd");
    let recorder = RerunRecorder::create(&path).unwrap();
    let runner = ApexRunner::new().with_sinks(Arc::new(recorder.clone()));
    let outcome = runner.run(&case, None);
    assert!(outcome.status.is_converged(), "{}", outcome.status);
    recorder.finish().unwrap();
    let rows = apex_study::rrd::count_rows(&path).unwrap();
    // Per iteration: 7 scalar series, the path and the speed profile.
    assert!(
        rows as u32 >= 9 * outcome.iterations,
        "{rows} rows for {} iterations",
        outcome.iterations
    );
}
