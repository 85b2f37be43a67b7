//! Ensembles that survive and scale out: `apex run` writes each case as it
//! ends, stops cleanly on SIGINT / SIGTERM, resumes (`--resume`), runs
//! shards (`--shard I/N`) that `apex merge` assembles, and `apex slurm`
//! writes job arrays. The lap times of interrupted, resumed and sharded
//! runs equal an uninterrupted run's bit for bit: with the analytic
//! stand-in (`--fake`) and with the real solver (a point mass on the oval).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn apex(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_apex"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the apex binary runs")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("apex-cli-ens-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("track.csv"),
            "s_m,kappa_radpm,w_left_m,w_right_m\n",
        )
        .unwrap();
        Scratch(dir)
    }

    fn write(&self, name: &str, text: &str) -> &Path {
        std::fs::write(self.0.join(name), text).unwrap();
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// 1 baseline + 1 case + 12 members for the stand-in.
const FAKE: &str = r#"[experiment]
name = "ens"

[track]
path = "track.csv"

[mesh]
ds_m = 20.0

[model]
name = "st-dq"

[[case]]
name = "battery-off"
model.battery = "off"

[[ensemble]]
kind = "grid"
name = "mass"
"car.chassis.mass_kg" = [1000, 1050, 1100, 1150, 1200, 1250]

[[ensemble]]
kind = "monte-carlo"
name = "power"
samples = 6
seed = 29
"car.engine.max_power_w" = { dist = "uniform", low = 110e3, high = 140e3 }
"#;

/// The real solver: a point mass on the oval, coarse trapezoidal mesh.
const REAL: &str = r#"[experiment]
name = "oval-pm"

[track]
path = "TRACK"

[mesh]
ds_m = 10.0
scheme = "trapezoidal"

[model]
name = "pm"

[[ensemble]]
kind = "grid"
name = "mass"
"car.chassis.mass_kg" = [1000, 1100, 1200, 1300]

[[ensemble]]
kind = "monte-carlo"
name = "power"
samples = 4
seed = 29
"car.engine.max_power_w" = { dist = "uniform", low = 110e3, high = 140e3 }
"#;

fn real_manifest(s: &Scratch) -> &Path {
    let track = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tracks/oval.toml");
    s.write(
        "real.toml",
        &REAL.replace("TRACK", &track.display().to_string()),
    )
}

/// Case name -> (status, lap time bits, warm started) from summary.json.
fn laps(dir: &Path) -> BTreeMap<String, (String, Option<u64>, bool)> {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["name"].as_str().unwrap().to_string(),
                (
                    c["status"].as_str().unwrap().to_string(),
                    c["lap_time_s"].as_f64().map(f64::to_bits),
                    c["warm_started"].as_bool().unwrap(),
                ),
            )
        })
        .collect()
}

/// Every file of a directory tree with its contents.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.insert(p.clone(), std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

/// Checks that every case file in `dir` is complete: each result.json
/// parses and its trajectory has the rows it lists; no other files but
/// the marker, the manifest copy and hidden temporary files.
fn only_complete_case_files(dir: &Path) -> usize {
    let mut complete = 0;
    for e in std::fs::read_dir(dir.join("cases")).unwrap().flatten() {
        let case = e.path();
        let record = case.join("result.json");
        for f in std::fs::read_dir(&case).unwrap().flatten() {
            let name = f.file_name().to_string_lossy().into_owned();
            assert!(
                name == "result.json" || name == "trajectory.csv" || name.contains(".tmp-"),
                "unexpected file {name} in {}",
                case.display()
            );
        }
        if !record.exists() {
            continue;
        }
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&record).unwrap())
            .expect("a complete result.json");
        if let Some(rows) = v["trajectory"]["rows"].as_u64() {
            let csv = std::fs::read_to_string(case.join("trajectory.csv")).unwrap();
            let data = csv.lines().filter(|l| !l.starts_with('#')).count() - 1;
            assert_eq!(data as u64, rows, "{}", case.display());
        }
        complete += 1;
    }
    complete
}

fn spawn(args: &[&str], dir: &Path) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_apex"))
        .args(args)
        .current_dir(dir)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until `n` cases have a result.json in `dir` (bounded).
fn wait_for_results(dir: &Path, n: usize) {
    let start = Instant::now();
    loop {
        let done = std::fs::read_dir(dir.join("cases"))
            .map(|r| {
                r.flatten()
                    .filter(|e| e.path().join("result.json").exists())
                    .count()
            })
            .unwrap_or(0);
        if done >= n {
            return;
        }
        assert!(start.elapsed() < Duration::from_secs(60), "no progress");
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn signal(child: &std::process::Child, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok);
}

#[test]
fn sigint_and_sigterm_keep_the_finished_cases_and_resume_gives_the_same_laps() {
    let s = Scratch::new("signals");
    let dir = s.write("m.toml", FAKE);
    let o = apex(&["run", "m.toml", "--fake", "--out", "whole", "-q"], dir);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let whole = laps(&dir.join("whole"));
    assert_eq!(whole.len(), 14);

    for (sig, code) in [("-INT", 130), ("-TERM", 143)] {
        let out = format!("cut{code}");
        let _ = std::fs::remove_dir_all(dir.join(&out));
        let child = spawn(
            &[
                "run",
                "m.toml",
                "--fake",
                "--fake-delay-ms",
                "150",
                "--threads",
                "2",
                "--out",
                &out,
            ],
            dir,
        );
        wait_for_results(&dir.join(&out), 3);
        signal(&child, sig);
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(code), "{}", text(&o));
        let msg = text(&o);
        assert!(msg.contains("cases kept in"), "{msg}");
        assert!(msg.contains("--resume"), "{msg}");
        let kept = only_complete_case_files(&dir.join(&out));
        assert!((3..14).contains(&kept), "{kept} kept: {msg}");
        assert!(msg.contains(&format!("{kept} of 14 cases kept")), "{msg}");
        assert!(!dir.join(&out).join("summary.json").exists());

        let o = apex(&["run", "m.toml", "--fake", "--out", &out, "--resume"], dir);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        assert!(
            text(&o).contains(&format!("{kept} kept from before")),
            "{}",
            text(&o)
        );
        assert_eq!(laps(&dir.join(&out)), whole, "{sig}");
    }
}

#[test]
fn a_killed_run_leaves_only_complete_case_files() {
    let s = Scratch::new("kill9");
    let dir = s.write("m.toml", FAKE);
    let child = spawn(
        &[
            "run",
            "m.toml",
            "--fake",
            "--fake-delay-ms",
            "100",
            "--out",
            "killed",
        ],
        dir,
    );
    wait_for_results(&dir.join("killed"), 4);
    signal(&child, "-KILL");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), None);
    let kept = only_complete_case_files(&dir.join("killed"));
    assert!(kept >= 4, "{kept}");
    let o = apex(
        &[
            "run", "m.toml", "--fake", "--out", "killed", "--resume", "-q",
        ],
        dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let o = apex(&["run", "m.toml", "--fake", "--out", "whole", "-q"], dir);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(laps(&dir.join("killed")), laps(&dir.join("whole")));
    // The hidden temporary files of the killed process are gone.
    let tmp = snapshot(&dir.join("killed"))
        .into_keys()
        .filter(|p| p.to_string_lossy().contains(".tmp-"))
        .count();
    assert_eq!(tmp, 0);
}

#[test]
fn shards_cover_every_case_once_and_merge_to_the_single_run() {
    let s = Scratch::new("shards");
    let dir = s.write("m.toml", FAKE);
    let o = apex(&["run", "m.toml", "--fake", "--out", "whole", "-q"], dir);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    for n in [1usize, 3, 5, 20] {
        let out = format!("sharded{n}");
        let mut writers: BTreeMap<String, String> = BTreeMap::new();
        for i in 0..n {
            let shard = format!("{i}/{n}");
            let o = apex(
                &["run", "m.toml", "--fake", "--out", &out, "--shard", &shard],
                dir,
            );
            assert_eq!(o.status.code(), Some(0), "{shard}: {}", text(&o));
            assert!(text(&o).contains("apex merge"), "{}", text(&o));
        }
        for e in std::fs::read_dir(dir.join(&out).join("cases"))
            .unwrap()
            .flatten()
        {
            let r = e.path().join("result.json");
            let v: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&r).unwrap()).unwrap();
            let by = v["written_by"].as_str().unwrap().to_string();
            let name = e.file_name().to_string_lossy().into_owned();
            assert!(writers.insert(name, by).is_none());
        }
        // Every case written once.
        assert_eq!(writers.len(), 14, "{writers:?}");
        let o = apex(&["merge", &out], dir);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        assert_eq!(laps(&dir.join(&out)), laps(&dir.join("whole")), "N = {n}");
    }
}

#[test]
fn the_real_solver_gives_the_same_laps_resumed_and_sharded() {
    let s = Scratch::new("real");
    let dir = real_manifest(&s);
    let o = apex(
        &["run", "real.toml", "--out", "whole", "--threads", "2", "-q"],
        dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let whole = laps(&dir.join("whole"));
    assert_eq!(whole.len(), 9);
    assert!(
        whole
            .values()
            .all(|(s, t, _)| s == "converged" && t.is_some())
    );

    for i in 0..3 {
        let shard = format!("{i}/3");
        let o = apex(
            &[
                "run",
                "real.toml",
                "--out",
                "sharded",
                "--shard",
                &shard,
                "--threads",
                "1",
            ],
            dir,
        );
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    }
    let o = apex(&["merge", "sharded"], dir);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(laps(&dir.join("sharded")), whole);

    // Resume after removing some results (as a kill would have left it).
    std::fs::remove_file(dir.join("sharded/cases/baseline/result.json")).unwrap();
    std::fs::remove_file(dir.join("sharded/cases/mass-1200/result.json")).unwrap();
    std::fs::remove_file(dir.join("sharded/cases/power-3/result.json")).unwrap();
    let o = apex(&["run", "real.toml", "--out", "sharded", "--resume"], dir);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        text(&o).contains("6 kept from before, 3 to solve"),
        "{}",
        text(&o)
    );
    assert_eq!(laps(&dir.join("sharded")), whole);
    // A resume with nothing left to solve re-solves a reference only when
    // some case needs it: here none.
    let o = apex(&["run", "real.toml", "--out", "sharded", "--resume"], dir);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        text(&o).contains("9 kept from before, 0 to solve"),
        "{}",
        text(&o)
    );
    assert!(!text(&o).contains("solved again"), "{}", text(&o));
}

#[test]
fn bad_shards_are_rejected_with_exit_2() {
    let s = Scratch::new("badshard");
    let dir = s.write("m.toml", FAKE);
    for (shard, expected) in [
        ("3/3", "out of range"),
        ("0/0", "at least 1"),
        ("1", "expected I/N"),
        ("x/2", "not a whole number"),
    ] {
        let o = apex(
            &["run", "m.toml", "--fake", "--out", "r", "--shard", shard],
            dir,
        );
        assert_eq!(o.status.code(), Some(2), "{shard}: {}", text(&o));
        assert!(text(&o).contains(expected), "{shard}: {}", text(&o));
        assert!(!dir.join("r").exists());
    }
}

#[test]
fn resume_refuses_what_is_not_its_own_and_keeps_it() {
    let s = Scratch::new("resume");
    let dir = s.write("m.toml", FAKE);
    // Not there, empty, not apex's.
    let o = apex(
        &["run", "m.toml", "--fake", "--out", "nothere", "--resume"],
        dir,
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("does not exist"), "{}", text(&o));
    std::fs::create_dir_all(dir.join("mine")).unwrap();
    std::fs::write(dir.join("mine/notes.txt"), "my notes").unwrap();
    let o = apex(
        &["run", "m.toml", "--fake", "--out", "mine", "--resume"],
        dir,
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("not an apex result directory"),
        "{}",
        text(&o)
    );
    // Without --resume, a directory of other files is not replaced either.
    let o = apex(&["run", "m.toml", "--fake", "--out", "mine"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert_eq!(
        std::fs::read_to_string(dir.join("mine/notes.txt")).unwrap(),
        "my notes"
    );
    assert_eq!(std::fs::read_dir(dir.join("mine")).unwrap().count(), 1);

    // Another manifest: the error says what differs, nothing changes.
    let o = apex(&["run", "m.toml", "--fake", "--out", "r", "-q"], dir);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let before = snapshot(&dir.join("r"));
    s.write(
        "other.toml",
        &FAKE
            .replace("ds_m = 20.0", "ds_m = 10.0")
            .replace("samples = 6", "samples = 7"),
    );
    for extra in [&["--resume"][..], &["--shard", "0/2"][..]] {
        let mut args = vec!["run", "other.toml", "--fake", "--out", "r"];
        args.extend_from_slice(extra);
        let o = apex(&args, dir);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        let msg = text(&o);
        assert!(msg.contains("another manifest"), "{msg}");
        assert!(
            msg.contains("mesh.ds_m: 20.0 in the directory, 10.0 in the manifest"),
            "{msg}"
        );
        assert!(msg.contains("only in the manifest: power-7"), "{msg}");
        assert_eq!(snapshot(&dir.join("r")), before);
    }
}

#[test]
fn merge_checks_that_every_case_is_there_and_from_one_manifest() {
    let s = Scratch::new("merge");
    let dir = s.write("m.toml", FAKE);
    s.write("other.toml", &FAKE.replace("seed = 29", "seed = 30"));
    for i in 0..2 {
        let o = apex(
            &[
                "run",
                "m.toml",
                "--fake",
                "--out",
                "a",
                "--shard",
                &format!("{i}/3"),
            ],
            dir,
        );
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    }
    // Shard 2 missing.
    let before = snapshot(&dir.join("a"));
    let o = apex(&["merge", "a"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let msg = text(&o);
    assert!(msg.contains("4 of 14 cases have no result yet"), "{msg}");
    assert!(msg.contains("--resume"), "{msg}");
    assert_eq!(snapshot(&dir.join("a")), before);
    assert!(!dir.join("a/summary.json").exists());

    // Shard 2 written elsewhere, of another manifest: refused.
    let o = apex(
        &[
            "run",
            "other.toml",
            "--fake",
            "--out",
            "b",
            "--shard",
            "2/3",
        ],
        dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let o = apex(&["merge", "a", "--from", "b"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("different manifests"), "{}", text(&o));
    assert_eq!(snapshot(&dir.join("a")), before);

    // A result of another manifest copied in by hand: refused by name.
    std::fs::create_dir_all(dir.join("c")).unwrap();
    let o = apex(
        &["run", "m.toml", "--fake", "--out", "c", "--shard", "2/3"],
        dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let foreign = dir.join("c/cases/power-1/result.json");
    let t = std::fs::read_to_string(&foreign).unwrap();
    let v: serde_json::Value = serde_json::from_str(&t).unwrap();
    let hash = v["manifest_hash"].as_str().unwrap();
    std::fs::write(&foreign, t.replace(hash, "fnv1a64:0000000000000000")).unwrap();
    for e in std::fs::read_dir(dir.join("c/cases")).unwrap().flatten() {
        let to = dir.join("a/cases").join(e.file_name());
        std::fs::create_dir_all(&to).unwrap();
        for f in std::fs::read_dir(e.path()).unwrap().flatten() {
            std::fs::copy(f.path(), to.join(f.file_name())).unwrap();
        }
    }
    let o = apex(&["merge", "a"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("1 case(s) come from another manifest: power-1"),
        "{}",
        text(&o)
    );

    // Shard 2 of the same manifest in another directory: merged.
    let o = apex(
        &["run", "m.toml", "--fake", "--out", "d", "--shard", "2/3"],
        dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    std::fs::remove_file(dir.join("a/cases/power-1/result.json")).ok();
    let o = apex(&["merge", "a", "--from", "d"], dir);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let o = apex(&["run", "m.toml", "--fake", "--out", "whole", "-q"], dir);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(laps(&dir.join("a")), laps(&dir.join("whole")));

    // Not a result directory at all.
    let o = apex(&["merge", "nothere"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("not an apex result directory"),
        "{}",
        text(&o)
    );
}

#[test]
fn slurm_writes_a_job_array_and_a_dependent_merge() {
    let s = Scratch::new("slurm");
    let dir = real_manifest(&s);
    let o = apex(
        &[
            "slurm",
            "real.toml",
            "--tasks",
            "4",
            "--cpus-per-task",
            "2",
            "--time",
            "00:30:00",
            "--partition",
            "short",
            "--out",
            "r",
        ],
        dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let array = std::fs::read_to_string(dir.join("r/slurm/array.sbatch")).unwrap();
    for line in [
        "#SBATCH --array=0-3",
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --time=00:30:00",
        "#SBATCH --partition=short",
        "--shard \"$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT\"",
        "--threads \"${SLURM_CPUS_PER_TASK:-1}\"",
    ] {
        assert!(array.contains(line), "{line}:\n{array}");
    }
    let merge = std::fs::read_to_string(dir.join("r/slurm/merge.sbatch")).unwrap();
    assert!(merge.contains(" merge "), "{merge}");
    assert!(text(&o).contains("--dependency=afterok:"), "{}", text(&o));

    // Bad input: no tasks, bad time, sbatch missing; nothing submitted,
    // nothing of r lost.
    let before = snapshot(&dir.join("r"));
    for (args, expected) in [
        (&["--tasks", "0"][..], "--tasks"),
        (&["--tasks", "2", "--time", "soon"][..], "time limit"),
        (&["--tasks", "2", "--partition", "a b"][..], "partition"),
    ] {
        let mut all = vec!["slurm", "real.toml", "--out", "r"];
        all.extend_from_slice(args);
        let o = apex(&all, dir);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        assert!(text(&o).contains(expected), "{expected}: {}", text(&o));
    }
    let o = Command::new(env!("CARGO_BIN_EXE_apex"))
        .args([
            "slurm",
            "real.toml",
            "--tasks",
            "2",
            "--out",
            "r",
            "--submit",
        ])
        .current_dir(dir)
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("sbatch is not installed"), "{}", text(&o));
    assert_eq!(snapshot(&dir.join("r")), before);
}
