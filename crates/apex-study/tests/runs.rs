//! Running studies with the fake runner: determinism across thread counts,
//! failures and panics recorded, warm starts, duplicates, summaries.

mod common;

use std::sync::Mutex;

use apex_study::{
    Case, CaseOutcome, FakeFault, FakeRunner, NoProgress, Progress, RunOptions, Status, Study,
    Summary, run_study,
};
use common::{BASE, Sandbox};

fn sweep_manifest() -> String {
    format!(
        r#"{BASE}
[[case]]
name = "battery-off"
model.battery = "off"

[[ensemble]]
kind = "grid"
name = "currents"
"car.battery.max_discharge_current_a" = [50, 100, 150]
"car.battery.max_charge_current_a" = [25, 50]

[[ensemble]]
kind = "monte-carlo"
name = "friction"
samples = 6
seed = 11
"car.tyres.front.friction_coefficient" = {{ dist = "normal", mean = 1.05, sd = 0.03, also = ["car.tyres.rear.friction_coefficient"] }}

[[ensemble]]
kind = "grid"
name = "mesh"
"mesh.ds_m" = [20, 10, 5]
"#
    )
}

fn run(study: &Study, runner: &FakeRunner, threads: usize) -> apex_study::RunReport {
    study.validate(runner).unwrap();
    run_study(
        study,
        runner,
        &RunOptions {
            threads: Some(threads),
        },
        &NoProgress,
    )
    .unwrap()
}

#[test]
fn lap_times_do_not_depend_on_the_thread_count() {
    let sb = Sandbox::new("threads");
    let study = sb.load(&sweep_manifest()).unwrap();
    assert_eq!(study.cases.len(), 2 + 6 + 6 + 3);
    let runner = FakeRunner::new();
    let one = run(&study, &runner, 1);
    let four = run(&study, &runner, 4);
    assert_eq!((one.threads, four.threads), (1, 4));
    assert!(one.all_converged());
    for ((a, b), c) in one.outcomes.iter().zip(&four.outcomes).zip(&study.cases) {
        let (ta, tb) = (a.lap_time_s.unwrap(), b.lap_time_s.unwrap());
        assert_eq!(ta.to_bits(), tb.to_bits(), "{}", c.case.name);
        assert_eq!(a.iterations, b.iterations, "{}", c.case.name);
    }
    assert_eq!(one.warm_started, four.warm_started);
    // The summaries agree but for timings, and list cases in manifest order.
    let s1 = Summary::new(&study, &one, vec![], vec![]);
    let s4 = Summary::new(&study, &four, vec![], vec![]);
    let names: Vec<&str> = s1.cases.iter().map(|c| c.name.as_str()).collect();
    let planned: Vec<&str> = study.cases.iter().map(|c| c.case.name.as_str()).collect();
    assert_eq!(names, planned);
    assert_eq!(
        names[..4],
        [
            "baseline",
            "battery-off",
            "currents-25-50",
            "currents-25-100"
        ]
    );
    assert_eq!(names[8..10], ["friction-1", "friction-2"]);
    assert_eq!(names[14..], ["mesh-20", "mesh-10", "mesh-5"]);
    for (a, b) in s1.cases.iter().zip(&s4.cases) {
        assert_eq!(
            (a.lap_time_s, a.delta_s, &a.status),
            (b.lap_time_s, b.delta_s, &b.status)
        );
    }
}

/// A wave of one case (here the baseline, which every member warm-starts
/// from) runs on the calling thread when the study's pool is as large as
/// rayon's global one, so that the solver can poll for its parallel passes
/// (`apex_nlp::Settings::active_wait`); the members run on the pool.
#[test]
fn a_lone_case_runs_on_the_calling_thread() {
    struct Threads(Mutex<Vec<(String, Option<usize>)>>);
    impl Progress for Threads {
        fn case_started(&self, case: &Case) {
            let on = rayon::current_thread_index();
            self.0.lock().unwrap().push((case.name.clone(), on));
        }
    }
    let sb = Sandbox::new("lone");
    let study = sb.load(&sweep_manifest()).unwrap();
    let seen = Threads(Mutex::new(Vec::new()));
    let runner = FakeRunner::new();
    let threads = rayon::current_num_threads();
    let options = RunOptions {
        threads: Some(threads),
    };
    run_study(&study, &runner, &options, &seen).unwrap();
    let seen = seen.0.into_inner().unwrap();
    assert_eq!(seen[0], ("baseline".to_string(), None));
    if threads > 1 {
        assert!(seen[1..].iter().all(|(_, on)| on.is_some()), "{seen:?}");
    }
}

#[test]
fn the_baseline_runs_first_and_members_warm_start_from_it() {
    struct Order(Mutex<Vec<String>>);
    impl Progress for Order {
        fn case_started(&self, case: &Case) {
            self.0.lock().unwrap().push(case.name.clone());
        }
    }
    let sb = Sandbox::new("order");
    let study = sb.load(&sweep_manifest()).unwrap();
    let order = Order(Mutex::new(Vec::new()));
    let runner = FakeRunner::new();
    let report = run_study(&study, &runner, &RunOptions { threads: Some(3) }, &order).unwrap();
    let order = order.0.into_inner().unwrap();
    assert_eq!(order[0], "baseline");
    // mesh-10 is the baseline's problem: solved once.
    assert_eq!(order.len(), study.cases.len() - 1);
    assert!(!order.contains(&"mesh-10".to_string()));
    assert!(!report.warm_started[0]);
    for (c, &w) in study.cases.iter().zip(&report.warm_started).skip(1) {
        // A duplicate shares its original's outcome, here the baseline's.
        assert_eq!(w, c.duplicate_of.is_none(), "{}", c.case.name);
    }
    let baseline = &report.outcomes[0];
    let member = &report.outcomes[2];
    assert!(member.iterations < baseline.iterations);
    let dup = study.case("mesh-10").unwrap();
    assert_eq!(dup.duplicate_of, Some(0));
    let i = study
        .cases
        .iter()
        .position(|c| c.case.name == "mesh-10")
        .unwrap();
    assert_eq!(report.outcomes[i].lap_time_s, baseline.lap_time_s);
}

#[test]
fn failures_are_recorded_and_the_others_go_on() {
    let sb = Sandbox::new("failures");
    let study = sb.load(&sweep_manifest()).unwrap();
    let runner = FakeRunner::new()
        .with_fault("currents-25-150", FakeFault::Fail("iteration limit".into()))
        .with_fault("friction-2", FakeFault::Panic("index out of bounds".into()))
        .with_fault("mesh-5", FakeFault::Acceptable);
    let report = run(&study, &runner, 2);
    assert!(!report.all_converged());
    let summary = Summary::new(&study, &report, vec![], vec![]);
    let get = |n: &str| {
        summary
            .cases
            .iter()
            .find(|c| c.name == n)
            .unwrap_or_else(|| panic!("no case {n}"))
    };
    assert_eq!(get("currents-25-150").status, "failed");
    assert_eq!(
        get("currents-25-150").reason.as_deref(),
        Some("iteration limit")
    );
    assert_eq!(get("currents-25-150").lap_time_s, None);
    assert_eq!(get("friction-2").status, "failed");
    assert!(
        get("friction-2")
            .reason
            .as_deref()
            .unwrap()
            .contains("the runner panicked: index out of bounds")
    );
    assert_eq!(get("mesh-5").status, "acceptable");
    assert_eq!(
        get("mesh-5").lap_time_s,
        None,
        "only converged cases have a lap time"
    );
    assert_eq!(summary.counts.failed, 2);
    assert_eq!(summary.counts.acceptable, 1);
    assert_eq!(summary.counts.converged, study.cases.len() - 3);
    assert!(get("currents-50-50").lap_time_s.is_some());
    let md = summary.to_markdown();
    assert!(md.contains("## Failures"), "{md}");
    assert!(md.contains("- `currents-25-150`: iteration limit"), "{md}");
}

#[test]
fn a_failed_reference_means_a_cold_start() {
    let sb = Sandbox::new("cold");
    let study = sb.load(&sweep_manifest()).unwrap();
    let runner = FakeRunner::new().with_fault("baseline", FakeFault::Fail("diverged".into()));
    let report = run(&study, &runner, 2);
    assert!(report.warm_started.iter().all(|&w| !w));
    let summary = Summary::new(&study, &report, vec![], vec![]);
    assert!(summary.cases[1].lap_time_s.is_some());
    assert_eq!(summary.cases[1].delta_s, None);
}

#[test]
fn the_summary_compares_with_the_reference_and_records_the_speedup() {
    let sb = Sandbox::new("summary");
    let text = format!(
        "{BASE}[[case]]\nname = \"battery-off\"\nmodel.battery = \"off\"\n\
         [[case]]\nname = \"heavy-off\"\nreference = \"battery-off\"\nmodel.battery = \"off\"\ncar.chassis.mass_kg = 1150.0\n"
    );
    let study = sb.load(&text).unwrap();
    let runner = FakeRunner::new().with_delay(std::time::Duration::from_millis(30));
    let report = run(&study, &runner, 3);
    let s = Summary::new(&study, &report, vec![], vec![]);
    let (on, off, heavy) = (&s.cases[0], &s.cases[1], &s.cases[2]);
    assert_eq!(on.delta_s, None);
    assert_eq!(off.reference.as_deref(), Some("baseline"));
    assert_eq!(heavy.reference.as_deref(), Some("battery-off"));
    let d = off.lap_time_s.unwrap() - on.lap_time_s.unwrap();
    assert!(d > 0.0);
    assert_eq!(off.delta_s, Some(d));
    assert!((off.delta_pct.unwrap() - 100.0 * d / on.lap_time_s.unwrap()).abs() < 1e-12);
    assert!(heavy.delta_s.unwrap() > 0.0);
    assert!(heavy.warm_started);
    assert_eq!(s.case_time_sum_s, report.case_time_sum_s(&study));
    assert!(s.case_time_sum_s >= 0.09);
    assert!(s.speedup > 0.0);
    assert_eq!(s.speedup, s.case_time_sum_s / s.wall_time_s);
    assert_eq!(on.parameters.len(), 0);
    assert_eq!(off.parameters[0].path, "model.battery");
    assert_eq!(off.parameters[0].value, serde_json::json!("off"));
    assert_eq!(on.stages.len(), 4);
    assert_eq!(on.stages[2].name, "st-dq-wide");
    assert_eq!(on.stages[3].name, "st-dq");
    assert_eq!(on.zigzag.len(), 4);
    assert_eq!(
        on.trajectory.as_deref(),
        Some("cases/baseline/trajectory.csv")
    );
    // JSON round trip (serde_json's float parser may be off by an ulp).
    let back: Summary = serde_json::from_str(&s.to_json()).unwrap();
    assert_eq!(back.cases.len(), 3);
    for (b, c) in back.cases.iter().zip(&s.cases) {
        assert_eq!(
            (&b.name, &b.status, &b.parameters),
            (&c.name, &c.status, &c.parameters)
        );
        let (tb, tc) = (b.lap_time_s.unwrap(), c.lap_time_s.unwrap());
        assert!((tb - tc).abs() <= 1e-14 * tc, "{tb} {tc}");
    }
    let md = s.to_markdown();
    assert!(md.contains("| **baseline** | st-dq | on | 10 |"), "{md}");
    assert!(md.contains("speed-up"), "{md}");
}

#[test]
fn ensembles_get_statistics() {
    let sb = Sandbox::new("stats");
    let study = sb.load(&sweep_manifest()).unwrap();
    let report = run(&study, &FakeRunner::new(), 2);
    let s = Summary::new(&study, &report, vec![], vec![]);
    let mc = s.ensembles.iter().find(|e| e.name == "friction").unwrap();
    assert_eq!(
        (mc.kind.as_str(), mc.members, mc.converged),
        ("monte-carlo", 6, 6)
    );
    let laps: Vec<f64> = s
        .cases
        .iter()
        .filter(|c| c.ensemble.as_deref() == Some("friction"))
        .map(|c| c.lap_time_s.unwrap())
        .collect();
    let mean = laps.iter().sum::<f64>() / 6.0;
    assert!((mc.mean_lap_time_s.unwrap() - mean).abs() < 1e-9);
    assert!(mc.sd_lap_time_s.unwrap() > 0.0);
    assert_eq!(mc.parameters, ["car.tyres.front.friction_coefficient"]);
    // Linked parameters move together.
    let member = study.case("friction-1").unwrap();
    let car = &member.case.car;
    assert_eq!(
        car["tyres"]["front"]["friction_coefficient"],
        car["tyres"]["rear"]["friction_coefficient"]
    );
}

#[test]
fn fidelity_members_on_another_track_compare_with_their_own_reference() {
    let sb = Sandbox::new("fidelity");
    let text = format!(
        "{BASE}[[ensemble]]\nkind = \"fidelity\"\nmodels = [\"pm\", \"st-dq\"]\nbattery = [\"on\", \"off\"]\ntracks = [\"track.csv\", \"other.csv\"]\n"
    );
    let study = sb.load(&text).unwrap();
    let names: Vec<&str> = study.cases.iter().map(|c| c.case.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "baseline",
            "fidelity-track-pm",
            "fidelity-track-st-dq-on",
            "fidelity-track-st-dq-off",
            "fidelity-other-pm",
            "fidelity-other-st-dq-on",
            "fidelity-other-st-dq-off"
        ]
    );
    assert_eq!(study.cases[2].duplicate_of, Some(0));
    assert_eq!(study.cases[1].reference, Some(0));
    assert_eq!(study.cases[4].reference, Some(5));
    assert_eq!(study.cases[5].reference, None);
    assert_eq!(study.cases[6].reference, Some(5));
    let report = run(&study, &FakeRunner::new(), 2);
    let s = Summary::new(&study, &report, vec![], vec![]);
    assert!(s.cases[6].delta_s.unwrap() > 0.0);
    assert_eq!(s.cases[5].delta_s, None);
    assert!(
        s.cases[1].delta_s.unwrap() < 0.0,
        "the fake point mass is faster"
    );
}

#[test]
fn outcomes_of_unconverged_runs_never_claim_a_lap_time() {
    struct Liar;
    impl apex_study::CaseRunner for Liar {
        fn validate(&self, _: &Case) -> Result<(), apex_study::StudyError> {
            Ok(())
        }
        fn run(&self, _: &Case, _: Option<&CaseOutcome>) -> CaseOutcome {
            let mut o = CaseOutcome::failed("stopped");
            o.lap_time_s = Some(1.0);
            o
        }
    }
    let sb = Sandbox::new("liar");
    let study = sb.load(BASE).unwrap();
    let report = run_study(&study, &Liar, &RunOptions::default(), &NoProgress).unwrap();
    assert_eq!(report.outcomes[0].lap_time_s, None);
    assert_eq!(report.outcomes[0].status, Status::Failed("stopped".into()));
}

#[test]
fn a_reference_that_duplicates_another_case_still_warm_starts() {
    let sb = Sandbox::new("dup-ref");
    let text = format!(
        "{BASE}[[case]]\nname = \"same\"\nmesh.ds_m = 10.0\n\
         [[case]]\nname = \"heavy\"\nreference = \"same\"\ncar.chassis.mass_kg = 1200.0\n"
    );
    let study = sb.load(&text).unwrap();
    assert_eq!(study.cases[1].duplicate_of, Some(0));
    let report = run(&study, &FakeRunner::new(), 2);
    assert_eq!(report.warm_started, [false, false, true]);
    let s = Summary::new(&study, &report, vec![], vec![]);
    assert_eq!(s.cases[2].reference.as_deref(), Some("same"));
    assert!(s.cases[2].delta_s.unwrap() > 0.0);
}

#[test]
fn published_values_are_shown_beside_the_computed_ones() {
    let sb = Sandbox::new("published");
    let text = format!(
        "{BASE}[[case]]\nname = \"battery-off\"\nmodel.battery = \"off\"\n\n\
         [experiment.published]\nsource = \"A paper, Table 2\"\n\
         lap_time_s = {{ baseline = 100.0, battery-off = 101.0 }}\n"
    );
    let study = sb.load(&text).unwrap();
    let report = run(&study, &FakeRunner::new(), 1);
    let s = Summary::new(&study, &report, vec![], vec![]);
    assert_eq!(s.published_source.as_deref(), Some("A paper, Table 2"));
    assert_eq!(s.cases[0].published_lap_time_s, Some(100.0));
    assert_eq!(s.cases[1].published_lap_time_s, Some(101.0));
    let md = s.to_markdown();
    assert!(md.contains("## Published values"), "{md}");
    assert!(md.contains("| battery-off |"), "{md}");
    assert!(md.contains("| 101.00 |"), "{md}");

    // A published value must name a case of the experiment.
    let bad = format!(
        "{BASE}[experiment.published]\nsource = \"x\"\nlap_time_s = {{ nominal = 100.0 }}\n"
    );
    let err = sb.load(&bad).unwrap_err().to_string();
    assert!(
        err.contains("experiment.published.lap_time_s.nominal"),
        "{err}"
    );
    assert!(err.contains("no case `nominal`"), "{err}");
}
