//! Manifest loading: the shipped experiments, each class of error with the
//! exact field and position named, override paths and case planning.

mod common;

use apex_study::{FakeRunner, ModelChoice, Role, Stage, Study};
use common::{BASE, Sandbox, load_error};
use toml::Value;

fn experiment(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../experiments/{name}.toml"))
}

#[test]
fn shipped_experiments_load_and_validate() {
    let expected = [
        ("quickstart", 2, 0),
        ("paper", 2, 0),
        // Two tracks x (pm + st-ce on/off + st-dq on/off), plus the baseline.
        ("fidelity", 11, 1),
        // 3 x 3 currents, 5 powers, 5 masses, 8 friction samples. The
        // members with nominal values are not duplicates of the baseline:
        // the baseline does not spell them out (duplicates are detected on
        // the case as written).
        ("sensitivity", 1 + 9 + 5 + 5 + 8, 0),
        // Baseline + 4 steps x 3 schemes; the baseline is one of them.
        ("mesh", 13, 1),
    ];
    for (name, cases, duplicates) in expected {
        let study = Study::load(experiment(name)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(study.name, name);
        assert_eq!(study.cases.len(), cases, "{name}");
        let dups = study
            .cases
            .iter()
            .filter(|c| c.duplicate_of.is_some())
            .count();
        assert_eq!(dups, duplicates, "{name}");
        study
            .validate(&FakeRunner::new())
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(study.baseline().role, Role::Baseline);
        assert!(!study.description.is_empty());
    }
}

#[test]
fn the_paper_experiment_is_battery_on_and_off_on_mugello() {
    let study = Study::load(experiment("paper")).unwrap();
    let on = &study.cases[0].case;
    let off = &study.cases[1].case;
    assert_eq!(on.name, "battery-on");
    assert!(on.track.ends_with("shared/tracks/Mugello.kappa.csv"));
    assert_eq!(
        (on.model.clone(), on.battery, off.battery),
        (ModelChoice::parse("st-dq").unwrap(), true, false)
    );
    assert_eq!(study.cases[1].reference, Some(0));
    assert_eq!(off.warm_start_from.as_deref(), Some("battery-on"));
    assert_eq!(on.solver["tol"], Value::Float(1e-8));
}

#[test]
fn defaults_are_resolved() {
    let sb = Sandbox::new("defaults");
    let study = sb.load(BASE).unwrap();
    let c = &study.baseline().case;
    assert_eq!(c.name, "baseline");
    assert_eq!(c.scheme, apex_ocp::Scheme::default().name());
    assert!(c.battery);
    assert_eq!(
        c.homotopy,
        ModelChoice::parse("st-dq").unwrap().default_homotopy()
    );
    assert_eq!(c.track, sb.dir.join("track.csv"));
    let study = sb
        .load(&BASE.replace("name = \"st-dq\"", "name = \"pm\""))
        .unwrap();
    let c = &study.baseline().case;
    assert!(!c.battery);
    assert_eq!(
        c.homotopy,
        [Stage::Qss, Stage::Model(ModelChoice::parse("pm").unwrap())]
    );
}

#[test]
fn cases_override_by_path() {
    let sb = Sandbox::new("overrides");
    let text = format!(
        r#"{BASE}
[car.battery]
capacity_ah = 10.0

[[case]]
name = "bigger"
car.battery.capacity_ah = 20
car.chassis.mass_kg = 1100.0
mesh.ds_m = 2.5
solver.tol = 1e-6
model = {{ name = "st-ce", battery = "off" }}

[[case]]
name = "other-track"
track.path = "other.csv"
reference = "bigger"
warm_start = false
"#
    );
    let study = sb.load(&text).unwrap();
    study.validate(&FakeRunner::new()).unwrap();
    let c = &study.cases[1].case;
    assert_eq!(c.car["battery"]["capacity_ah"], Value::Integer(20));
    assert_eq!(c.car["chassis"]["mass_kg"], Value::Float(1100.0));
    assert_eq!(c.ds_m, 2.5);
    assert_eq!(c.solver["tol"], Value::Float(1e-6));
    assert_eq!(
        (c.model.clone(), c.battery),
        (ModelChoice::parse("st-ce").unwrap(), false)
    );
    // A new model brings its own default homotopy.
    assert_eq!(
        c.homotopy.last(),
        Some(&Stage::Model(ModelChoice::parse("st-ce").unwrap()))
    );
    let paths: Vec<&str> = study.cases[1]
        .parameters
        .iter()
        .map(|(p, _)| p.as_str())
        .collect();
    assert_eq!(
        paths,
        [
            "model.name",
            "mesh.ds_m",
            "model.battery",
            "solver.tol",
            "car.battery.capacity_ah",
            "car.chassis.mass_kg"
        ]
    );
    // Explicit cases start from the top level, not from their reference.
    let o = &study.cases[2];
    assert_eq!(o.case.track, sb.dir.join("other.csv"));
    assert_eq!(o.case.ds_m, 10.0);
    // Another track: not compared, not warm-started.
    assert_eq!(o.reference, None);
    assert_eq!(o.case.warm_start_from, None);
}

/// (replacement of BASE text or appended text, expected message part).
fn assert_error(sb: &Sandbox, text: &str, expected: &str) {
    let e = load_error(sb, text);
    assert!(e.contains(expected), "expected `{expected}` in\n{e}");
    assert!(e.contains("m.toml"), "the file is not named: {e}");
}

#[test]
fn each_class_of_error_names_the_field() {
    let sb = Sandbox::new("errors");
    let cases: Vec<(String, &str)> = vec![
        // Unknown fields, with line and column.
        (
            BASE.replace("ds_m = 10.0", "ds_m = 10.0\ndsm = 3"),
            "m.toml:9:1: mesh.dsm: unknown field `dsm`, expected `ds_m` or `scheme`",
        ),
        (
            format!("{BASE}[outputs]\nx = 1\n"),
            "m.toml:12:2: outputs: unknown field `outputs`",
        ),
        (
            format!("{BASE}[output]\nsensitivity = true\n"),
            "m.toml:13:1: output.sensitivity: unknown field `sensitivity`, expected `sensitivities`",
        ),
        (
            format!("{BASE}[output]\nsensitivities = 1\n"),
            "m.toml:13:17: output.sensitivities: invalid type",
        ),
        (
            format!("{BASE}[[case]]\nname = \"x\"\nmodle.battery = \"off\"\n"),
            "m.toml:14:1: case[x].modle: unknown field `modle`",
        ),
        // Unknown names.
        (
            BASE.replace("name = \"st-dq\"", "name = \"st-x\""),
            "m.toml:11:1: model.name: unknown model `st-x`, expected one of: pm, st, st-ce, st-dq",
        ),
        (
            BASE.replace("ds_m = 10.0", "ds_m = 10.0\nscheme = \"rk4\""),
            "m.toml:9:1: mesh.scheme: unknown collocation scheme 'rk4'",
        ),
        (
            format!("{BASE}homotopy = [\"qss\", \"st-xx\"]\n"),
            "m.toml:12:1: model.homotopy: unknown homotopy stage `st-xx`",
        ),
        // Wrong types.
        (
            BASE.replace("ds_m = 10.0", "ds_m = \"five\""),
            "m.toml:8:1: mesh.ds_m: expected a mesh step in metres, got a string",
        ),
        (
            format!("{BASE}battery = 1\n"),
            "m.toml:12:1: model.battery: expected \"on\" or \"off\", got a integer",
        ),
        (
            format!("{BASE}[[case]]\nname = 3\n"),
            "m.toml:13:8: case[1].name: invalid type: integer `3`, expected a string",
        ),
        // Missing track file and fields.
        (
            BASE.replace("track.csv", "nope.csv"),
            "m.toml:5:1: track.path: no such track file `nope.csv`",
        ),
        (
            BASE.replace("ds_m = 10.0", ""),
            "mesh: missing field `ds_m`",
        ),
        // Impossible values.
        (
            BASE.replace("ds_m = 10.0", "ds_m = 0"),
            "m.toml:8:1: mesh.ds_m: the mesh step must be > 0 m, got 0",
        ),
        (
            BASE.replace("ds_m = 10.0", "ds_m = -2.5"),
            "mesh.ds_m: the mesh step must be > 0 m, got -2.5",
        ),
        (
            format!("{BASE}homotopy = [\"qss\", \"pm\"]\n"),
            "m.toml:12:1: model.homotopy: must end with the model being solved, `st-dq`; got [qss, pm]",
        ),
        (
            BASE.replace("name = \"st-dq\"", "name = \"pm\"\nbattery = \"on\""),
            "m.toml:12:1: model.battery: the model `pm` has no battery",
        ),
        (
            BASE.replace("name = \"t\"", "name = \"../t\""),
            "m.toml:2:1: experiment.name: `../t` is not a valid name",
        ),
        // Cases.
        (
            format!("{BASE}[[case]]\nname = \"x\"\nmesh.dsm = 3\n"),
            "m.toml:14:6: case[x].mesh.dsm: unknown parameter path `mesh.dsm`",
        ),
        (
            format!("{BASE}[[case]]\nname = \"baseline\"\n"),
            "m.toml:13:1: case[baseline].name: two cases are called `baseline`",
        ),
        (
            format!("{BASE}[[case]]\nname = \"x\"\nreference = \"y\"\n"),
            "m.toml:14:1: case[x].reference: no case `y` before this one",
        ),
        (
            format!("{BASE}[[case]]\nname = \"x\"\nmodel.name = \"pm\"\nmodel.battery = \"on\"\n"),
            "m.toml:15:7: case[x].model.battery: case `x`: the model `pm` has no battery",
        ),
        // Ensembles.
        (
            format!(
                "{BASE}[[ensemble]]\nkind = \"grid\"\nname = \"g\"\n\"car.battery.capacity_ah\" = []\n"
            ),
            "m.toml:15:1: ensemble[g].\"car.battery.capacity_ah\": an empty list: give at least one value",
        ),
        (
            format!("{BASE}[[ensemble]]\nkind = \"grid\"\n\"mesh.dsm\" = [1]\n"),
            "m.toml:14:1: ensemble[1].\"mesh.dsm\": unknown parameter path `mesh.dsm`",
        ),
        (
            format!("{BASE}[[ensemble]]\nkind = \"grid\"\n\"mesh.ds_m\" = [1, -1]\n"),
            "m.toml:14:1: ensemble[1].\"mesh.ds_m\": the mesh step must be > 0 m, got -1",
        ),
        (
            format!("{BASE}[[ensemble]]\nkind = \"sweep\"\n"),
            "m.toml:13:1: ensemble[1].kind: unknown ensemble kind `sweep`, expected one of: grid, monte-carlo, fidelity",
        ),
        (
            format!(
                "{BASE}[ensemble]\nkind = \"monte-carlo\"\nsamples = 4\n\"car.a.b\" = {{ dist = \"normal\", mean = 1, sd = 0.1 }}\n"
            ),
            "m.toml:12:2: ensemble: missing field `seed`",
        ),
        (
            format!(
                "{BASE}[ensemble]\nkind = \"monte-carlo\"\nsamples = 4\nseed = 1\n\"car.a.b\" = {{ dist = \"normal\", mean = 1 }}\n"
            ),
            "m.toml:16:1: ensemble.\"car.a.b\": missing field `sd` of the distribution",
        ),
        (
            format!("{BASE}[[ensemble]]\nkind = \"fidelity\"\nmodels = []\n"),
            "m.toml:14:1: ensemble[1].models: an empty list",
        ),
        (
            format!(
                "{BASE}[[ensemble]]\nkind = \"grid\"\nname = \"mesh\"\n\"mesh.ds_m\" = [10]\n[[ensemble]]\nkind = \"grid\"\nname = \"mesh\"\n\"mesh.ds_m\" = [5]\n"
            ),
            "m.toml:18:1: ensemble[mesh].name: two ensembles are called `mesh`",
        ),
        (
            format!(
                "{BASE}[[ensemble]]\nkind = \"grid\"\nreference = \"nope\"\n\"mesh.ds_m\" = [5]\n"
            ),
            "m.toml:14:1: ensemble[1].reference: no case `nope`",
        ),
    ];
    for (text, expected) in &cases {
        assert_error(&sb, text, expected);
    }
}

#[test]
fn toml_syntax_errors_keep_line_and_column() {
    let sb = Sandbox::new("syntax");
    let e = load_error(&sb, &BASE.replace("ds_m = 10.0", "ds_m = = 10.0"));
    assert!(e.contains("m.toml:8:8"), "{e}");
    let e = load_error(&sb, "[experiment\nname = 1");
    assert!(e.contains("m.toml:1:"), "{e}");
}

#[test]
fn a_missing_manifest_names_the_file() {
    let e = Study::load("/no/such/dir/m.toml").unwrap_err().to_string();
    assert!(
        e.starts_with("reading manifest /no/such/dir/m.toml:"),
        "{e}"
    );
}

#[test]
fn runner_errors_point_at_the_manifest_line() {
    let sb = Sandbox::new("runner-errors");
    let runner = FakeRunner::new();
    let check = |text: &str, expected: &str| {
        let study = sb.load(text).unwrap_or_else(|e| panic!("{e}"));
        let e = study.validate(&runner).unwrap_err().to_string();
        assert!(e.contains(expected), "expected `{expected}` in\n{e}");
    };
    check(
        &format!("{BASE}[car.battery]\ncapacity_ahh = 3.0\n"),
        "m.toml:13:1: car.battery.capacity_ahh: case `baseline`: no such parameter; expected one of:",
    );
    check(
        &format!("{BASE}[car.chassis]\nmass_kg = \"heavy\"\n"),
        "m.toml:13:1: car.chassis.mass_kg: case `baseline`: expected a float, got a string",
    );
    check(
        &format!("{BASE}[solver]\ntoll = 1e-8\n"),
        "m.toml:13:1: solver.toll: case `baseline`: unknown solver option",
    );
    check(
        &format!("{BASE}[[case]]\nname = \"light\"\ncar.chassis.mass_kg = -5.0\n"),
        "m.toml:14:13: case[light].car.chassis.mass_kg: case `light`: must be > 0, got -5",
    );
    check(
        &format!(
            "{BASE}[[ensemble]]\nkind = \"grid\"\nname = \"m\"\n\"car.chassis.mass_kgg\" = [1000, 1100]\n"
        ),
        "m.toml:15:1: ensemble[m].\"car.chassis.mass_kgg\": case `m-1000`: no such parameter",
    );
}
