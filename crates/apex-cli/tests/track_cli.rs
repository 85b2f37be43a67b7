//! `apex track info|export` run as a binary on good and bad files.

use std::path::PathBuf;
use std::process::Command;

fn apex() -> Command {
    Command::new(env!("CARGO_BIN_EXE_apex"))
}

fn shared(name: &str) -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/tracks"
    ))
    .join(name)
}

fn shipped(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tracks")).join(name)
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("apex-track-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

#[test]
fn info_reports_a_centreline() {
    let out = apex()
        .args(["track", "info"])
        .arg(shared("Monza.csv"))
        .output()
        .expect("run apex");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    for want in [
        "name:           Monza",
        "format:         centreline CSV",
        "length:         5789.",
        "points:         1159 in the source",
        "min radius:",
        "width total:",
        "turning:        clockwise",
        "heading change: -6.283185307 rad",
        "closure gap:",
        "smoothing:      periodic cubic smoothing spline",
    ] {
        assert!(text.contains(want), "missing `{want}` in\n{text}");
    }
}

#[test]
fn info_reports_a_synthetic_track() {
    let out = apex()
        .args(["track", "info"])
        .arg(shipped("oval.toml"))
        .output()
        .expect("run apex");
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("turning:        counter-clockwise"), "{text}");
    assert!(
        text.contains("closure: segment 5 (`back`) length"),
        "{text}"
    );
}

#[test]
fn export_writes_a_profile_that_reads_back() {
    let out_path = scratch("mugello.kappa.csv");
    let out = apex()
        .args(["track", "export"])
        .arg(shared("mugello.xml"))
        .args(["--ds", "2", "--out"])
        .arg(&out_path)
        .output()
        .expect("run apex");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&out_path).expect("exported file");
    assert!(
        text.starts_with("# length_m = 5247.200906608462\n"),
        "{}",
        &text[..200]
    );
    assert!(text.contains("# source: "));
    assert!(text.contains("\ns_m,kappa_radpm,w_left_m,w_right_m\n"));
    // No temporary file is left beside the output.
    let leftovers: Vec<_> = std::fs::read_dir(out_path.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty());
    // The export is itself a valid track file.
    let info = apex()
        .args(["track", "info"])
        .arg(&out_path)
        .output()
        .expect("run apex");
    assert!(info.status.success());
    assert!(String::from_utf8_lossy(&info.stdout).contains("length:         5247.201 m"));
}

#[test]
fn bad_input_exits_with_2_and_names_file_and_line() {
    let bad = scratch("bad.kappa.csv");
    std::fs::write(&bad, "# length_m = 100\ns_m,kappa_radpm,w_left_m,w_right_m\n0,0.0628,5,5\n85.0,0.0628,5,5\n80.2,0.0628,5,5\n").unwrap();
    for args in [
        vec!["track", "info"],
        vec!["track", "export", "--out", "/dev/null"],
    ] {
        let out = apex().args(&args).arg(&bad).output().expect("run apex");
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("bad.kappa.csv:5: s_m = 80.2 is not greater than the previous row's 85"),
            "{err}"
        );
    }
    // A bad option is bad input too, and nothing is written.
    let target = scratch("never.csv");
    let out = apex()
        .args(["track", "export"])
        .arg(shipped("oval.toml"))
        .args(["--ds", "-1", "--out"])
        .arg(&target)
        .output()
        .expect("run apex");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--ds -1"));
    assert!(!target.exists());
    let out = apex()
        .args(["track", "info", "/nonexistent/x.csv"])
        .output()
        .expect("run apex");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
}

#[test]
fn an_export_into_a_missing_directory_names_the_file_asked_for() {
    let target = scratch("no-such-dir").join("out.kappa.csv");
    let out = apex()
        .args(["track", "export"])
        .arg(shipped("handling.toml"))
        .args(["--ds", "5", "--out"])
        .arg(&target)
        .output()
        .expect("run apex");
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.starts_with(&format!("error: writing {}: ", target.display())),
        "{e}"
    );
    assert!(
        !e.contains(".tmp-"),
        "the temporary file is not the user's: {e}"
    );
    assert_eq!(e.matches("os error").count(), 1, "the OS error once: {e}");
}

/// A binary file's error quotes it without raw control characters (NUL,
/// escape sequences), in the track readers and in manifests.
#[test]
fn binary_input_is_quoted_safely() {
    let bin = scratch("binary.dat");
    std::fs::write(
        &bin,
        b"\x00\x01\x1b[31mPK\x03\x04\x00\x00\x07bell\x7f\n1,2\n",
    )
    .unwrap();
    let manifest = scratch("binary.toml");
    std::fs::write(&manifest, b"[experiment]\nname = \"\x1b[2J\x00\"\n").unwrap();
    for args in [
        vec![
            "track".to_string(),
            "info".to_string(),
            bin.display().to_string(),
        ],
        vec!["run".to_string(), manifest.display().to_string()],
    ] {
        let out = apex().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error: "), "{err}");
        assert!(
            !err.chars().any(|c| c.is_control() && c != '\n'),
            "{args:?}: raw control characters in {err:?}"
        );
    }
    let out = apex()
        .args(["track", "info", &bin.display().to_string()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("\\u{0}") || err.contains("\\u{1b}"), "{err}");
}
