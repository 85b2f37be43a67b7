//! `apex solve`: a converged solve writes its JSON summary and trajectory;
//! one that does not converge exits with 1 and claims no lap time; bad
//! options exit with 2 before any solving (nothing printed on stdout).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The point mass on the shipped handling circuit at 10 m: a solve of
/// about 0.1 s.
const QUICK: [&str; 7] = [
    "solve",
    "--track",
    "tracks/handling.toml",
    "--model",
    "pm",
    "--ds",
    "10",
];

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn apex(extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_apex"))
        .args(QUICK)
        .args(extra)
        .current_dir(workspace())
        .output()
        .expect("the apex binary runs")
}

/// The full model on the handling circuit, trapezoidal at 20 m (a strategy
/// solve of about a second), with `extra` options.
fn apex_strategy(extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_apex"))
        .args([
            "solve",
            "--track",
            "tracks/handling.toml",
            "--ds",
            "20",
            "--scheme",
            "trapezoidal",
        ])
        .args(extra)
        .current_dir(workspace())
        .output()
        .expect("the apex binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("apex-cli-solve-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_converged_solve_writes_its_summary_and_trajectory() {
    let dir = scratch("ok");
    let json = dir.join("solve.json");
    let out = dir.join("out");
    let o = apex(&[
        "--json",
        json.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    assert!(stdout.contains("lap time "), "{stdout}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["status"], "converged");
    let lap = v["lap_time_s"].as_f64().unwrap();
    assert!((80.0..110.0).contains(&lap), "{lap}");
    for key in [
        "objective",
        "iterations",
        "solve_time_s",
        "n_nodes",
        "n_variables",
        "n_constraints",
        "max_violation",
    ] {
        assert!(v[key].is_number(), "{key}: {}", v[key]);
    }
    let stages = v["stages"].as_array().unwrap();
    assert_eq!(stages.len(), 2, "qss, pm");
    for s in stages {
        for key in ["name", "status", "iterations", "time_s", "lap_time_s"] {
            assert!(!s[key].is_null(), "{key}");
        }
    }
    // the NLP stage's time split: model callbacks and linear algebra
    let pm = &stages[1];
    let (f, la) = (
        pm["function_time_s"].as_f64().unwrap(),
        pm["linear_algebra_time_s"].as_f64().unwrap(),
    );
    assert!(
        f > 0.0 && la > 0.0 && f + la <= pm["time_s"].as_f64().unwrap(),
        "{pm}"
    );
    assert!(
        stages[0]["function_time_s"].is_null(),
        "qss is not an NLP solve"
    );
    // The default scheme (Hermite-Simpson with penalised midpoint
    // controls) writes its midpoints too.
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let rows = csv.lines().filter(|l| !l.starts_with('#')).count();
    assert_eq!(
        rows as u64,
        1 + 2 * v["n_nodes"].as_u64().unwrap(),
        "header + nodes and midpoints"
    );
    let header = csv.lines().find(|l| !l.starts_with('#')).unwrap();
    assert!(header.ends_with(",point_kind"), "{header}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_solve_that_stops_early_claims_no_lap_time() {
    let dir = scratch("early");
    let solver = dir.join("solver.toml");
    std::fs::write(&solver, "max_iter = 3\n").unwrap();
    let o = apex(&["--solver", solver.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert!(
        !text(&o.stdout).contains("lap time "),
        "{}",
        text(&o.stdout)
    );
    assert!(
        text(&o.stderr).contains("no lap time: the solve did not converge"),
        "{}",
        text(&o.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unwritable_outputs_are_rejected_before_solving() {
    let dir = scratch("outputs");
    let file = dir.join("a-file");
    std::fs::write(&file, "").unwrap();
    let missing = dir.join("no-such-dir").join("solve.json");
    let cases: [(&str, &Path, &str); 4] = [
        ("--out", &file, "exists and is not a directory"),
        ("--out", &file.join("sub"), "is not a directory"),
        ("--json", &missing, "does not exist"),
        ("--json", &dir, "is a directory"),
    ];
    for (flag, path, says) in cases {
        let o = apex(&[flag, path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{flag} {}", path.display());
        let e = text(&o.stderr);
        assert!(e.contains(flag) && e.contains(says), "{e}");
        assert!(o.stdout.is_empty(), "nothing solved: {}", text(&o.stdout));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_negative_mesh_step_is_named() {
    let o = Command::new(env!("CARGO_BIN_EXE_apex"))
        .args(["solve", "--track", "tracks/handling.toml", "--ds", "-1"])
        .current_dir(workspace())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = text(&o.stderr);
    assert!(e.contains("mesh.ds_m") && e.contains("got -1"), "{e}");
}

#[test]
fn a_bad_vehicle_file_is_named_with_its_line_and_table() {
    let dir = scratch("vehicle");
    let car = dir.join("car.toml");
    for (text, line, expected) in [
        (
            "[chassis]\nmass_kg = 1100.0\n\n[tyres.front]\ntype = \"MagicFormula\"\nstiffnes_factor = 14.0\n",
            "line 6",
            "`tyres.front.stiffnes_factor` (MagicFormula): unknown field `stiffnes_factor`, expected one of `stiffness_factor`",
        ),
        (
            "[tyres.rear]\ntype = \"MagicFormula\"\nshape_factor = 1.3\nstiffness_factor = \"stiff\"\n",
            "line 4",
            "`tyres.rear.stiffness_factor` (MagicFormula): invalid type: string \"stiff\", expected f64",
        ),
        ("[chassis]\nmass_kg = \"heavy\"\n", "line 2", "expected f64"),
    ] {
        std::fs::write(&car, text).unwrap();
        let o = apex(&["--vehicle", car.to_str().unwrap()]);
        let err = self::text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        for want in [car.to_str().unwrap(), line, expected] {
            assert!(err.contains(want), "{want} not in {err}");
        }
        assert!(o.stdout.is_empty());
    }
}

#[test]
fn impossible_strategies_exit_2_naming_the_flag() {
    for (flags, named) in [
        (vec!["--soc-start", "0.95"], "--soc-start"),
        (vec!["--soc-start", "1.5"], "--soc-start"),
        (vec!["--soc-end", "0.1"], "--soc-end"),
        (vec!["--soc-end", "empty"], "--soc-end"),
        (
            vec!["--engine-energy-per-lap-mj", "0"],
            "--engine-energy-per-lap-mj",
        ),
        (vec!["--deploy-per-lap-mj", "-2"], "--deploy-per-lap-mj"),
        (vec!["--laps", "0"], "--laps"),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_apex"))
            .args(["solve", "--track", "tracks/handling.toml", "--ds", "20"])
            .args(&flags)
            .current_dir(workspace())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{flags:?}");
        let e = text(&o.stderr);
        assert!(
            e.contains(named) || e.contains(&named[2..].replace('-', "_")),
            "{flags:?}: {e}"
        );
        assert!(text(&o.stdout).is_empty(), "{flags:?} solved nothing");
    }
}

#[test]
fn a_stint_with_a_budget_reports_its_laps_charge_and_price() {
    let dir = scratch("stint");
    let json = dir.join("solve.json");
    let out = dir.join("out");
    let o = apex_strategy(&[
        "--laps",
        "2",
        "--soc-end",
        "free",
        "--engine-energy-per-lap-mj",
        "8",
        "--json",
        json.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let laps = v["lap_times_s"].as_array().unwrap();
    assert_eq!(laps.len(), 2);
    let total: f64 = laps.iter().map(|t| t.as_f64().unwrap()).sum();
    assert!((total - v["lap_time_s"].as_f64().unwrap()).abs() < 1e-9);
    let (s0, s1) = (
        v["soc_start"].as_f64().unwrap(),
        v["soc_end"].as_f64().unwrap(),
    );
    assert!((s0 - 0.5).abs() < 1e-12 && s1 < s0, "{s0} -> {s1}");
    for key in [
        "engine_energy_mj",
        "deploy_energy_mj",
        "recovered_energy_mj",
    ] {
        assert!(v[key].is_number(), "{key}");
    }
    let b = &v["budgets"][0];
    assert_eq!(b["name"], "engine-energy-per-lap");
    assert_eq!(b["limit_mj"], 8.0);
    assert!((b["use_mj"].as_f64().unwrap() - 8.0).abs() < 1e-6, "{b}");
    assert!(b["price_s_per_mj"].as_f64().unwrap() > 0.0, "{b}");
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header = csv.lines().find(|l| !l.starts_with('#')).unwrap();
    assert!(header.split(',').any(|c| c == "lap"), "{header}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_budget_no_lap_can_meet_claims_no_lap_time() {
    // 10 kJ of engine energy for a lap of the handling circuit: the solver
    // stops without a solution, and apex says so (exit 1, no lap time, no
    // price).
    let dir = scratch("starved");
    let json = dir.join("solve.json");
    let o = apex_strategy(&[
        "--engine-energy-per-lap-mj",
        "0.01",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert!(
        !text(&o.stdout).contains("\nlap time "),
        "{}",
        text(&o.stdout)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_ne!(v["status"], "converged");
    assert!(v["lap_time_s"].is_null(), "{v}");
    // The budget's use is the last iterate's; its multiplier is no price.
    assert!(v["budgets"][0]["price_s_per_mj"].is_null(), "{v}");
    assert!(
        text(&o.stdout).contains("not a solution: the energies below are the last iterate's"),
        "{}",
        text(&o.stdout)
    );
}

/// `--sensitivities` with `--speed-derivative`: the JSON holds the ranked
/// parameters and the speed profile's derivative in each field asked for
/// (its lap-time integral near dT/dm); a field the car lacks is
/// named with its flag before any solve, and nothing is written.
#[test]
fn sensitivities_report_the_speed_derivatives_asked_for() {
    let dir = scratch("speed-derivative");
    let file = dir.join("s.json");
    let f = file.to_str().unwrap();
    let o = apex(&[
        "--sensitivities",
        f,
        "--speed-derivative",
        "chassis.mass_kg",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    assert!(v["parameters"].as_array().is_some_and(|p| p.len() > 10));
    let d = &v["speed_derivatives"][0];
    assert_eq!(d["path"], "chassis.mass_kg");
    let du: Vec<f64> = d["du_dp"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let column = |key: &str| -> Vec<f64> {
        d[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (s, u) = (column("s_m"), column("u_mps"));
    assert_eq!((du.len(), u.len()), (s.len(), s.len()));
    // T = integral of ds / u along the reference line, up to the path's own
    // change (n and the heading, which this ignores): -integral du/u^2 ds
    // is near dT/dm (8 % off measured; 3 % with the trapezoid).
    let n = s.len();
    let ds = |k: usize| {
        if k + 1 < n {
            s[k + 1] - s[k]
        } else {
            s[1] - s[0]
        }
    };
    let from_profile: f64 = (0..n)
        .map(|k| {
            let j = (k + 1) % n;
            -0.5 * ds(k) * (du[k] / (u[k] * u[k]) + du[j] / (u[j] * u[j]))
        })
        .sum();
    let dt_dm = v["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["path"] == "chassis.mass_kg")
        .unwrap()["dT_dp"]
        .as_f64()
        .unwrap();
    assert!(
        (from_profile / dt_dm - 1.0).abs() < 0.15,
        "{from_profile} vs {dt_dm}"
    );
    assert!(text(&o.stdout).contains("speed derivative in chassis.mass_kg"));

    std::fs::remove_file(&file).unwrap();
    let o = apex(&["--sensitivities", f, "--speed-derivative", "chassis.mas"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("--speed-derivative chassis.mas"),
        "{}",
        text(&o.stderr)
    );
    assert!(!file.exists());
    let _ = std::fs::remove_dir_all(&dir);
}
