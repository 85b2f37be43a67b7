//! Result files: layout, figures, and all-or-nothing writes.

mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;

use apex_ocp::Trajectory;
use apex_study::{
    Case, CaseOutcome, CaseRunner, FakeRunner, NoProgress, RunOptions, Study, StudyError, Summary,
    run_study, write_results,
};
use common::{BASE, Sandbox};

fn manifest() -> String {
    format!(
        r#"{BASE}
[[case]]
name = "battery-off"
model.battery = "off"

[[ensemble]]
kind = "grid"
name = "mass"
"car.chassis.mass_kg" = [1000, 1100]

[[ensemble]]
kind = "grid"
name = "mesh"
"mesh.ds_m" = [20, 10]

[[ensemble]]
kind = "monte-carlo"
name = "mc"
samples = 4
seed = 3
"car.engine.max_power_w" = {{ dist = "uniform", low = 110e3, high = 140e3 }}

[[ensemble]]
kind = "fidelity"
models = ["pm", "st-dq"]
battery = ["off"]
"#
    )
}

fn run_with(study: &Study, runner: &dyn CaseRunner) -> apex_study::RunReport {
    study.validate(runner).unwrap();
    run_study(study, runner, &RunOptions { threads: Some(2) }, &NoProgress).unwrap()
}

fn is_png(path: &std::path::Path) -> bool {
    let bytes = std::fs::read(path).unwrap();
    bytes.len() > 1000 && bytes.starts_with(b"\x89PNG\r\n\x1a\n")
}

fn is_svg(path: &std::path::Path) -> bool {
    let text = std::fs::read_to_string(path).unwrap();
    text.len() > 1000 && text.contains("<svg") && text.trim_end().ends_with("</svg>")
}

#[test]
fn results_have_summaries_trajectories_and_figures() {
    let sb = Sandbox::new("layout");
    let study = sb.load(&manifest()).unwrap();
    let report = run_with(&study, &FakeRunner::new());
    let out = sb.dir.join("results/t");
    let summary = write_results(&study, &report, &out).unwrap();

    let top = Sandbox::entries(&out);
    assert_eq!(
        top,
        [
            "cases",
            "manifest.toml",
            "plots",
            "summary.json",
            "summary.md"
        ]
    );
    assert_eq!(
        std::fs::read_to_string(out.join("manifest.toml")).unwrap(),
        manifest()
    );
    let json: Summary =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json.cases.len(), study.cases.len());
    assert_eq!(json.plots, summary.plots);
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.starts_with("# t\n"), "{md}");

    // Delta-time channels: every compared case but the baseline says where
    // it gains and loses most against it, over stretches of the same
    // length, and the channel ends at the lap-time difference.
    let compared = ["battery-off", "fidelity-pm", "fidelity-st-dq"];
    for c in &json.cases {
        match (&c.delta_time, compared.contains(&c.name.as_str())) {
            (Some(d), true) => {
                assert_eq!(d.reference, "baseline");
                let dt = c.delta_s.unwrap();
                assert!((d.at_line_s - dt).abs() < 1e-9, "{}: {d:?} vs {dt}", c.name);
                let (g, l) = (d.largest_gain, d.largest_loss);
                assert!(g.delta_s <= l.delta_s, "{d:?}");
                assert!(
                    ((g.to_m - g.from_m) - (l.to_m - l.from_m)).abs() < 1e-9,
                    "{d:?}"
                );
            }
            (None, false) => {}
            (d, _) => panic!("{}: {d:?}", c.name),
        }
    }
    assert!(md.contains("## Where the cases gain and lose time"), "{md}");
    assert!(md.contains("| battery-off | baseline | +"), "{md}");

    // One trajectory per case, readable as spec/outputs.md says.
    for c in &study.cases {
        let csv =
            std::fs::read_to_string(out.join(format!("cases/{}/trajectory.csv", c.case.name)))
                .unwrap();
        let mut lines = csv.lines();
        assert!(lines.next().unwrap().starts_with("# length_m = "));
        assert!(csv.contains(&format!("# case = {}\n", c.case.name)));
        let header = csv.lines().find(|l| !l.starts_with('#')).unwrap();
        assert!(
            header.starts_with("s_m,kappa_radpm,w_left_m,w_right_m,t_s,x_m,y_m"),
            "{header}"
        );
    }

    // Figures: every listed file exists, is a real PNG or SVG.
    for expected in [
        "plots/speed.png",
        "plots/soc.svg",
        "plots/mass-chassis-mass_kg.png",
        "plots/mesh-mesh.png",
        "plots/mesh-mesh.svg",
        "plots/mc-engine-max_power_w.png",
        "plots/mc-histogram.png",
        "cases/baseline/map.png",
        "cases/baseline/power.svg",
        "cases/baseline/adherence.png",
        "cases/battery-off/map.png",
        "cases/fidelity-pm/map.png",
    ] {
        assert!(
            summary.plots.iter().any(|p| p == expected),
            "{expected} not in {:?}",
            summary.plots
        );
    }
    for p in &summary.plots {
        let path = out.join(p);
        if p.ends_with(".png") {
            assert!(is_png(&path), "{p}");
        } else {
            assert!(is_svg(&path), "{p}");
        }
    }
    // Members of sweeps get no per-case figures (too many), only data.
    assert_eq!(
        Sandbox::entries(&out.join("cases/mass-1000")),
        ["trajectory.csv"]
    );
    // The point mass has no battery or axle loads: skipped with notes.
    assert!(
        summary
            .notes
            .iter()
            .any(|n| n.starts_with("cases/fidelity-pm/adherence: skipped")),
        "{:?}",
        summary.notes
    );
    // No temporary file anywhere.
    assert_eq!(Sandbox::entries(&sb.dir.join("results")), ["t"]);
    for dir in ["plots", "cases/baseline"] {
        assert!(
            Sandbox::entries(&out.join(dir))
                .iter()
                .all(|n| !n.starts_with('.'))
        );
    }
}

/// A runner whose trajectories lack most columns.
struct Sparse;

impl CaseRunner for Sparse {
    fn validate(&self, _: &Case) -> Result<(), StudyError> {
        Ok(())
    }
    fn run(&self, case: &Case, warm: Option<&CaseOutcome>) -> CaseOutcome {
        let mut o = FakeRunner::new().run(case, warm);
        let t = o.trajectory.as_deref().unwrap();
        let keep = ["s_m", "t_s", "u_mps"];
        let mut names = Vec::new();
        let mut columns = Vec::new();
        for (n, c) in t.names.iter().zip(&t.columns) {
            if keep.contains(&n.as_str()) {
                names.push(n.clone());
                columns.push(c.clone());
            }
        }
        o.trajectory = Some(Arc::new(Trajectory {
            names,
            columns,
            controls: Vec::new(),
            control_samples: Vec::new(),
            midpoints: Vec::new(),
            ..t.clone()
        }));
        o
    }
}

#[test]
fn missing_columns_skip_figures_with_a_note() {
    let sb = Sandbox::new("sparse");
    let study = sb.load(BASE).unwrap();
    let report = run_with(&study, &Sparse);
    let summary = write_results(&study, &report, &sb.dir.join("out")).unwrap();
    assert_eq!(summary.plots, ["plots/speed.png", "plots/speed.svg"]);
    let notes = summary.notes.join("\n");
    for expected in [
        "plots/speed: acceleration panel skipped: no trajectory has the column ax_mps2",
        "plots/soc: skipped: no trajectory has the column soc",
        "cases/baseline/map: skipped: the trajectory lacks x_m, y_m or u_mps",
        "cases/baseline/power: skipped: the trajectory has none of P_e_W, P_b_W, P_m_W",
        "cases/baseline/adherence: skipped",
    ] {
        assert!(notes.contains(expected), "{expected} not in\n{notes}");
    }
    let md = std::fs::read_to_string(sb.dir.join("out/summary.md")).unwrap();
    assert!(md.contains("## Notes"), "{md}");
}

/// A runner whose trajectory for one case is malformed (a short column),
/// so that writing it panics half-way through the result directory.
struct Broken;

impl CaseRunner for Broken {
    fn validate(&self, _: &Case) -> Result<(), StudyError> {
        Ok(())
    }
    fn run(&self, case: &Case, warm: Option<&CaseOutcome>) -> CaseOutcome {
        let mut o = FakeRunner::new().run(case, warm);
        if case.name == "mass-1100" {
            let mut t = (**o.trajectory.as_ref().unwrap()).clone();
            t.columns.last_mut().unwrap().truncate(3);
            o.trajectory = Some(Arc::new(t));
        }
        o
    }
}

#[test]
fn a_failed_write_leaves_the_previous_result_and_no_temporary_files() {
    let sb = Sandbox::new("atomic");
    let study = sb.load(&manifest()).unwrap();
    let out = sb.dir.join("results/t");
    let good = run_with(&study, &FakeRunner::new());
    write_results(&study, &good, &out).unwrap();
    let before = std::fs::read(out.join("summary.json")).unwrap();
    let cases_before = Sandbox::entries(&out.join("cases"));

    // A panic while writing.
    let bad = run_with(&study, &Broken);
    let result = catch_unwind(AssertUnwindSafe(|| write_results(&study, &bad, &out)));
    assert!(
        result.is_err(),
        "the malformed trajectory should panic while written"
    );
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), before);
    assert_eq!(Sandbox::entries(&out.join("cases")), cases_before);
    assert_eq!(
        Sandbox::entries(&sb.dir.join("results")),
        ["t"],
        "temporary files left behind"
    );

    // An error: the target exists and is a file.
    let file = sb.dir.join("results/file");
    std::fs::write(&file, "keep me").unwrap();
    let e = write_results(&study, &good, &file).unwrap_err().to_string();
    assert!(e.contains("is not a directory"), "{e}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me");

    // A good run replaces the previous result whole.
    let again = run_with(&study, &FakeRunner::new());
    write_results(&study, &again, &out).unwrap();
    assert_eq!(Sandbox::entries(&sb.dir.join("results")), ["file", "t"]);
    let after: Summary =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(after.cases.len(), study.cases.len());
}

#[test]
fn a_runner_that_panics_midway_leaves_nothing_on_disk() {
    let sb = Sandbox::new("panic-run");
    let study = sb.load(&manifest()).unwrap();
    let out = sb.dir.join("results/t");
    write_results(&study, &run_with(&study, &FakeRunner::new()), &out).unwrap();
    let before = std::fs::read(out.join("summary.json")).unwrap();
    // A progress observer that panics: the run unwinds before any write.
    struct Boom;
    impl apex_study::Progress for Boom {
        fn case_finished(&self, case: &Case, _: &CaseOutcome) {
            if case.name == "mass-1000" {
                panic!("interrupted");
            }
        }
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        let runner = FakeRunner::new();
        let report = run_study(&study, &runner, &RunOptions { threads: Some(2) }, &Boom)?;
        write_results(&study, &report, &out)
    }));
    assert!(result.is_err());
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), before);
    assert_eq!(Sandbox::entries(&sb.dir.join("results")), ["t"]);
}

#[test]
fn leftovers_of_a_killed_write_are_cleaned_up() {
    let sb = Sandbox::new("stale");
    let study = sb.load(BASE).unwrap();
    let results = sb.dir.join("results");
    // What a process killed between the two renames leaves: no result, the
    // previous one aside, a partial one. PID 999999999 is not running.
    let previous = results.join(".t.previous-999999999-0");
    std::fs::create_dir_all(&previous).unwrap();
    std::fs::write(previous.join("summary.json"), "{}").unwrap();
    std::fs::create_dir_all(results.join(".t.partial-999999999-1")).unwrap();
    let out = results.join("t");
    write_results(&study, &run_with(&study, &FakeRunner::new()), &out).unwrap();
    assert_eq!(Sandbox::entries(&results), ["t"]);
    let s: Summary =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s.experiment, "t");
}
