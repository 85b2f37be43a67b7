//! `apex run`: argument errors, bad manifests and bad tracks exit with code 2
//! and name the file; the development stand-in (`--fake`) runs a manifest end
//! to end.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn apex(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_apex"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the apex binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("apex-cli-run-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("track.csv"),
            "s_m,kappa_radpm,w_left_m,w_right_m\n",
        )
        .unwrap();
        Scratch(dir)
    }

    fn manifest(&self, text: &str) -> &Path {
        std::fs::write(self.0.join("m.toml"), text).unwrap();
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

const MANIFEST: &str = r#"[experiment]
name = "cli"

[track]
path = "track.csv"

[mesh]
ds_m = 20.0

[model]
name = "st-dq"

[[case]]
name = "battery-off"
model.battery = "off"
"#;

#[test]
fn argument_errors_exit_with_2() {
    let dir = std::env::temp_dir();
    let o = apex(&["run"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("MANIFEST"), "{}", stderr(&o));
    let o = apex(&["run", "m.toml", "--threads", "0"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--threads"), "{}", stderr(&o));
    let o = apex(&["run", "m.toml", "--bogus"], &dir);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_missing_manifest_is_named() {
    let s = Scratch::new("missing");
    let o = apex(&["run", "no-such-experiment.toml"], &s.0);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("no-such-experiment.toml"), "{e}");
    assert!(e.starts_with("error: reading manifest"), "{e}");
}

#[test]
fn a_bad_component_field_in_car_overrides_names_its_line() {
    // the real runner checks every case's car before it solves any
    let s = Scratch::new("car-field");
    let text = format!(
        "{MANIFEST}\n[car.tyres.front]\ntype = \"MagicFormula\"\nstiffness_factor = \"x\"\n"
    );
    let dir = s.manifest(&text);
    let o = apex(&["run", "m.toml"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("m.toml:19:1: car.tyres.front.stiffness_factor: case `baseline`: invalid type: string \"x\", expected f64"),
        "{e}"
    );
    assert!(!dir.join("results").exists());
}

#[test]
fn a_bad_manifest_names_file_line_and_field() {
    let s = Scratch::new("bad");
    let dir = s.manifest(&MANIFEST.replace("ds_m = 20.0", "ds_m = -20.0"));
    let o = apex(&["run", "m.toml", "--fake"], dir);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("m.toml:8:1: mesh.ds_m: the mesh step must be > 0 m"),
        "{e}"
    );
    assert!(!dir.join("results").exists());
}

#[test]
fn the_solver_checks_the_track_before_solving() {
    let s = Scratch::new("solver");
    // The scratch track file has a header and no rows.
    let dir = s.manifest(MANIFEST);
    let o = apex(&["run", "m.toml", "--quiet"], dir);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("m.toml:5:1: track.path: case `baseline`:"),
        "{e}"
    );
    assert!(!dir.join("results").exists());
}

#[cfg(not(feature = "rerun"))]
#[test]
fn rerun_needs_the_feature() {
    let s = Scratch::new("rerun");
    let dir = s.manifest(MANIFEST);
    let o = apex(&["run", "m.toml", "--fake", "--rerun", "x.rrd"], dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("without rerun support"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn the_stand_in_runs_a_manifest_end_to_end() {
    let s = Scratch::new("fake");
    let dir = s.manifest(MANIFEST);
    let o = apex(&["run", "m.toml", "--fake", "--threads", "2"], dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("battery-off"), "{stdout}");
    assert!(stdout.contains("results: results/cli"), "{stdout}");
    assert!(dir.join("results/cli/summary.json").is_file());
    assert!(
        dir.join("results/cli/cases/battery-off/trajectory.csv")
            .is_file()
    );

    // --quiet prints nothing; --out chooses the directory; an infeasible
    // case makes the exit code 1 and is still recorded.
    let text = format!("{MANIFEST}\n[[case]]\nname = \"weak\"\ncar.engine.max_power_w = 10e3\n");
    let dir = s.manifest(&text);
    let o = apex(
        &["run", "m.toml", "--fake", "--quiet", "--out", "elsewhere"],
        dir,
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    let summary = std::fs::read_to_string(dir.join("elsewhere/summary.json")).unwrap();
    assert!(summary.contains("\"status\": \"failed\""), "{summary}");
    assert!(summary.contains("infeasible"), "{summary}");
}

#[test]
fn an_out_that_cannot_be_a_directory_is_rejected_before_the_run() {
    let s = Scratch::new("out");
    let dir = s.manifest(MANIFEST);
    std::fs::write(dir.join("a-file"), "").unwrap();
    for (out, says) in [
        ("a-file", "a-file: exists and is not a directory"),
        ("a-file/sub", "a-file is not a directory"),
    ] {
        let o = apex(&["run", "m.toml", "--fake", "--out", out], dir);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(e.starts_with("error: writing results to"), "{e}");
        assert!(e.contains(says), "{e}");
        assert!(
            o.stdout.is_empty(),
            "no summary: {}",
            String::from_utf8_lossy(&o.stdout)
        );
    }
}

/// `[output] sensitivities = true`: every solved case gets the JSON of
/// `apex solve --sensitivities` and its ranked table, and a resumed run
/// keeps them.
#[test]
fn output_sensitivities_are_written_per_case_and_kept_on_resume() {
    let s = Scratch::new("sens");
    let track = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tracks/handling.toml");
    let text = format!(
        "[experiment]\nname = \"sens\"\n[track]\npath = {track:?}\n[mesh]\nds_m = 20.0\n\
         [model]\nname = \"pm\"\n[output]\nsensitivities = true\n\
         [[case]]\nname = \"heavy\"\ncar.chassis.mass_kg = 1400.0\n\
         [[ensemble]]\nkind = \"grid\"\nname = \"mass\"\n\"car.chassis.mass_kg\" = [1000, 1100]\n",
        track = track.to_string_lossy()
    );
    let dir = s.manifest(&text);
    let o = apex(&["run", "m.toml", "--quiet", "--threads", "2"], dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let mut written = Vec::new();
    for case in ["baseline", "heavy"] {
        let case_dir = dir.join("results/sens/cases").join(case);
        let json = std::fs::read_to_string(case_dir.join("sensitivities.json")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        let record: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(case_dir.join("result.json")).unwrap())
                .unwrap();
        let lap = v["lap_time_s"].as_f64().unwrap();
        let recorded = record["lap_time_s"].as_f64().unwrap();
        assert!((lap - recorded).abs() < 1e-9, "{case}: {lap} vs {recorded}");
        assert!(
            v["parameters"]
                .as_array()
                .unwrap()
                .iter()
                .any(|p| p["path"] == "chassis.mass_kg"
                    && p["dT_dp"].as_f64().is_some_and(|d| d > 0.0)),
            "{case}: a heavier car is slower: {json}"
        );
        let md = std::fs::read_to_string(case_dir.join("sensitivities.md")).unwrap();
        assert!(md.starts_with("# Lap-time sensitivities"), "{md}");
        for figure in ["width-price", "width-price-map"] {
            for ext in ["png", "svg"] {
                let path = case_dir.join(format!("{figure}.{ext}"));
                assert!(path.is_file(), "{} is missing", path.display());
            }
        }
        written.push(json);
    }

    // Grid members: the first-order prediction from the baseline's
    // sensitivities, recomputed here from sensitivities.json.
    let base: serde_json::Value = serde_json::from_str(&written[0]).unwrap();
    let mass = base["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["path"] == "chassis.mass_kg")
        .unwrap();
    let (t0, m0, dt_dm) = (
        base["lap_time_s"].as_f64().unwrap(),
        mass["value"].as_f64().unwrap(),
        mass["dT_dp"].as_f64().unwrap(),
    );
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("results/sens/summary.json")).unwrap(),
    )
    .unwrap();
    let members: Vec<&serde_json::Value> = summary["cases"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["role"] == "member")
        .collect();
    assert_eq!(members.len(), 2);
    for c in members {
        let m = c["parameters"][0]["value"].as_f64().unwrap();
        let predicted = c["predicted_lap_time_s"].as_f64().unwrap();
        assert!((predicted - (t0 + dt_dm * (m - m0))).abs() < 1e-9, "{c}");
        let error = c["prediction_error_s"].as_f64().unwrap();
        assert!(
            (error - (c["lap_time_s"].as_f64().unwrap() - predicted)).abs() < 1e-12,
            "{c}"
        );
        // 50 kg from the baseline: the prediction's error is a few per cent
        // of the change (2.1 % and 1.5 % measured at 1000 and 1100 kg).
        assert!(error.abs() < 0.05 * (predicted - t0).abs(), "{c}");
    }
    let md = std::fs::read_to_string(dir.join("results/sens/summary.md")).unwrap();
    assert!(md.contains("### mass: first-order predictions"), "{md}");
    assert!(
        md.contains("| predicted [s] | error [s] | speed error [m/s] |"),
        "{md}"
    );

    // The speed profile's first-order prediction: the baseline reports
    // du/dp of the swept mass (and the `heavy` case, which no grid varies,
    // none); each member's largest speed error, recomputed here from its
    // trajectory.csv at the baseline's nodes.
    let speed = &base["speed_derivatives"];
    assert_eq!(speed.as_array().map(Vec::len), Some(1), "{speed}");
    let heavy: serde_json::Value = serde_json::from_str(&written[1]).unwrap();
    assert!(heavy.get("speed_derivatives").is_none());
    let column = |key: &str| -> Vec<f64> {
        speed[0][key]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let (s_nodes, u0, du) = (column("s_m"), column("u_mps"), column("du_dp"));
    assert_eq!(speed[0]["path"], "chassis.mass_kg");
    for c in summary["cases"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["role"] == "member")
    {
        let m = c["parameters"][0]["value"].as_f64().unwrap();
        let csv = std::fs::read_to_string(
            dir.join("results/sens/cases")
                .join(c["name"].as_str().unwrap())
                .join("trajectory.csv"),
        )
        .unwrap();
        let mut lines = csv.lines().filter(|l| !l.starts_with('#'));
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let (si, ui) = (at("s_m"), at("u_mps"));
        let rows: Vec<(f64, f64)> = lines
            .map(|l| {
                let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
                (f[si], f[ui])
            })
            .collect();
        let mut worst = 0.0f64;
        let mut change = 0.0f64;
        for k in 0..s_nodes.len() {
            let &(_, u) = rows
                .iter()
                .find(|(s, _)| (s - s_nodes[k]).abs() < 1e-9)
                .expect("the member has the baseline's nodes");
            worst = worst.max((u0[k] + du[k] * (m - m0) - u).abs());
            change = change.max((u - u0[k]).abs());
        }
        let reported = c["speed_prediction_error_mps"].as_f64().unwrap();
        assert!((reported - worst).abs() < 1e-9, "{reported} vs {worst}");
        // The prediction carries most of the change.
        assert!(worst < 0.5 * change, "{c}: {worst} of {change}");
    }
    for ext in ["png", "svg"] {
        let path = dir.join(format!("results/sens/plots/mass-speed-prediction.{ext}"));
        assert!(path.is_file(), "{} is missing", path.display());
    }

    // Resuming a finished run solves nothing and keeps the files.
    let o = apex(&["run", "m.toml", "--quiet", "--resume"], dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for (case, json) in ["baseline", "heavy"].iter().zip(&written) {
        let path = dir
            .join("results/sens/cases")
            .join(case)
            .join("sensitivities.json");
        assert_eq!(&std::fs::read_to_string(path).unwrap(), json);
    }

    // Turning sensitivities off changes the experiment: no resume over it.
    let dir = s.manifest(&text.replace("sensitivities = true", "sensitivities = false"));
    let o = apex(&["run", "m.toml", "--quiet", "--resume"], dir);
    assert_ne!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("output.sensitivities"),
        "{}",
        stderr(&o)
    );

    // Unknown fields of [output] are errors naming the line.
    let dir = s.manifest(&text.replace("sensitivities = true", "sensitivity = true"));
    let o = apex(&["run", "m.toml", "--fake"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("m.toml:10:1"), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("unknown field `sensitivity`"),
        "{}",
        stderr(&o)
    );
}
