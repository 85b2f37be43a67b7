//! Writing a run's results, all or nothing.
//!
//! Layout of the result directory:
//!
//! ```text
//! <out>/summary.json, summary.md, manifest.toml (a copy of the manifest)
//! <out>/plots/*.png, *.svg              figures over cases and ensembles
//! <out>/cases/<case>/trajectory.csv     Trajectory::write_csv (spec/outputs.md)
//! <out>/cases/<case>/sensitivities.json, sensitivities.md   with `[output] sensitivities`
//! <out>/cases/<case>/*.png, *.svg       per-case figures
//! ```
//!
//! Everything is written into a hidden sibling directory
//! (`.<out>.partial-<pid>-<n>`), each file itself through a temporary file
//! and a rename; only when all is written does that directory replace
//! `<out>` (the previous result is renamed aside, the new one renamed into
//! place, the previous one removed). An error or a panic while writing
//! removes the partial directory and leaves the previous result as it was.
//! A process killed outright may leave a partial directory behind: the next
//! write to the same place removes it (and restores the previous result if
//! the kill came between the two renames).

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::StudyError;
use crate::execute::RunReport;
use crate::study::Study;
use crate::summary::{Summary, trajectory_path};

/// Writes `bytes` to `path` through a temporary file in the same directory,
/// flushed to the device (`fsync`) and renamed, so that `path` holds
/// either its old or its new contents, complete.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), StudyError> {
    let tmp = sibling(path, "tmp");
    // errors name `path`, not the temporary file the user never asked for
    let result = write_synced(&tmp, bytes)
        .map_err(|e| StudyError::io("writing", path, e))
        .and_then(|()| {
            fs::rename(&tmp, path).map_err(|e| StudyError::io("renaming into", path, e))
        });
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Writes and flushes a file to the device (`fsync`), so that a rename
/// after it never exposes a file whose contents are not on disk yet.
fn write_synced(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write as _;
    let mut f = fs::File::create(path)?;
    f.write_all(bytes)?;
    f.sync_all()
}

/// Flushes a directory's entries (a rename into it) to the device; errors
/// are ignored (some filesystems cannot sync a directory).
pub(crate) fn sync_dir(dir: &Path) {
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// `.<name>.<tag>-<pid>-<n>` beside `path`, keeping the extension last so
/// that extension-sniffing writers (plotters' PNG encoder) still work.
pub(crate) fn sibling(path: &Path, tag: &str) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let (stem, ext) = match name.rsplit_once('.') {
        Some((s, e)) if !s.is_empty() => (s.to_string(), format!(".{e}")),
        _ => (name.clone(), String::new()),
    };
    path.with_file_name(format!(".{stem}.{tag}-{}-{n}{ext}", std::process::id()))
}

/// `.<name>.<tag>-<pid>-<n>` beside the directory `path`.
pub(crate) fn sibling_dir(path: &Path, tag: &str) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".{name}.{tag}-{}-{n}", std::process::id()))
}

/// A directory removed on drop unless kept.
struct TempDir {
    path: PathBuf,
    keep: bool,
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if !self.keep {
            let _ = fs::remove_dir_all(&self.path);
        }
    }
}

/// Checks that results can go to the directory `out` (it exists or can
/// be created): called before `apex run` or `apex solve --out` solves
/// anything, so that a bad `--out` fails at once instead of after the
/// solves.
pub fn check_results_dir(out: &Path) -> Result<(), StudyError> {
    results_dir(out).map(|_| ())
}

/// `out` made absolute, and its last component; an error unless `out` is a
/// directory or can be created as one (its nearest existing ancestor is a
/// directory).
pub(crate) fn results_dir(out: &Path) -> Result<(PathBuf, String), StudyError> {
    let out = if out.is_absolute() {
        out.to_path_buf()
    } else {
        std::env::current_dir()
            .map_err(|e| StudyError::io("finding the current directory for", out, e))?
            .join(out)
    };
    let Some(dir_name) = out.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return Err(StudyError::io(
            "writing results to",
            &out,
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a directory name"),
        ));
    };
    if let Some(file) = out.ancestors().find(|a| a.exists()).filter(|a| !a.is_dir()) {
        let what = if file == out {
            "exists and is not a directory".to_string()
        } else {
            format!("{} is not a directory", file.display())
        };
        return Err(StudyError::io(
            "writing results to",
            &out,
            std::io::Error::new(std::io::ErrorKind::AlreadyExists, what),
        ));
    }
    Ok((out, dir_name))
}

/// Writes the results of a run to `out` (all or nothing, module docs) and
/// returns the summary written.
pub fn write_results(study: &Study, report: &RunReport, out: &Path) -> Result<Summary, StudyError> {
    let (out, dir_name) = results_dir(out)?;
    let parent = out.parent().unwrap_or(Path::new("/")).to_path_buf();
    fs::create_dir_all(&parent).map_err(|e| StudyError::io("creating", &parent, e))?;
    recover_stale(&parent, &dir_name, &out);

    let mut tmp = TempDir {
        path: sibling_dir(&out, "partial"),
        keep: false,
    };
    fs::create_dir(&tmp.path).map_err(|e| StudyError::io("creating", &tmp.path, e))?;

    let summary = write_tree(study, report, &tmp.path)?;

    // Swap in the new result.
    let previous = sibling_dir(&out, "previous");
    let had_previous = out.exists();
    if had_previous {
        fs::rename(&out, &previous).map_err(|e| StudyError::io("moving aside", &out, e))?;
    }
    if let Err(e) = fs::rename(&tmp.path, &out) {
        if had_previous {
            let _ = fs::rename(&previous, &out);
        }
        return Err(StudyError::io("renaming results into", &out, e));
    }
    tmp.keep = true;
    if had_previous {
        let _ = fs::remove_dir_all(&previous);
    }
    Ok(summary)
}

fn write_tree(study: &Study, report: &RunReport, dir: &Path) -> Result<Summary, StudyError> {
    let cases_dir = dir.join("cases");
    fs::create_dir(&cases_dir).map_err(|e| StudyError::io("creating", &cases_dir, e))?;
    for (planned, outcome) in study.cases.iter().zip(&report.outcomes) {
        let case_dir = cases_dir.join(&planned.case.name);
        fs::create_dir(&case_dir).map_err(|e| StudyError::io("creating", &case_dir, e))?;
        if let Some(bytes) = trajectory_bytes(&planned.case, outcome, dir)? {
            write_atomic(&dir.join(trajectory_path(&planned.case.name)), &bytes)?;
        }
        write_sensitivities(&case_dir, outcome)?;
    }
    write_figures_and_summary(study, report, dir)
}

/// `cases/<case>/trajectory.csv` of an outcome with a trajectory, as
/// bytes (`dir` names the file in errors).
pub(crate) fn trajectory_bytes(
    c: &crate::case::Case,
    outcome: &crate::case::CaseOutcome,
    dir: &Path,
) -> Result<Option<Vec<u8>>, StudyError> {
    let Some(traj) = &outcome.trajectory else {
        return Ok(None);
    };
    let comments = vec![
        format!("case = {}", c.name),
        format!("model = {}", c.model),
        format!("battery = {}", c.battery_name()),
        format!("ds_m = {}", c.ds_m),
        format!("scheme = {}", c.scheme),
        format!("status = {}", outcome.status.name()),
        format!("written_by = apex-study {}", env!("CARGO_PKG_VERSION")),
    ];
    let mut bytes = Vec::new();
    traj.write_csv(&mut bytes, &comments)
        .map_err(|e| StudyError::io("formatting", dir.join(trajectory_path(&c.name)), e))?;
    Ok(Some(bytes))
}

/// `cases/<case>/sensitivities.json` (as `apex solve --sensitivities`
/// writes it) and `sensitivities.md` (the ranked table) of an outcome with
/// sensitivities; nothing otherwise.
pub(crate) fn write_sensitivities(
    case_dir: &Path,
    outcome: &crate::case::CaseOutcome,
) -> Result<(), StudyError> {
    let Some(report) = &outcome.sensitivities else {
        return Ok(());
    };
    let path = case_dir.join(SENSITIVITIES_JSON);
    let json = serde_json::to_string_pretty(report.as_ref())
        .map_err(|e| StudyError::io("formatting", &path, std::io::Error::other(e)))?;
    write_atomic(&path, json.as_bytes())?;
    let md = report.to_markdown(SENSITIVITIES_TOP);
    write_atomic(&case_dir.join(SENSITIVITIES_MD), md.as_bytes())
}

/// File names of a case's sensitivities, in `cases/<case>/`.
pub const SENSITIVITIES_JSON: &str = "sensitivities.json";
/// The ranked table of a case's sensitivities, in `cases/<case>/`.
pub const SENSITIVITIES_MD: &str = "sensitivities.md";
/// Rows of the ranked table in `sensitivities.md`.
const SENSITIVITIES_TOP: usize = 20;

/// The figures, `manifest.toml`, `summary.md` and `summary.json` of a run
/// under `dir` (whose `cases/<case>/` directories exist); `summary.json`
/// last, so that its presence means the rest was written.
pub(crate) fn write_figures_and_summary(
    study: &Study,
    report: &RunReport,
    dir: &Path,
) -> Result<Summary, StudyError> {
    let plots_dir = dir.join("plots");
    fs::create_dir_all(&plots_dir).map_err(|e| StudyError::io("creating", &plots_dir, e))?;
    let (plots, notes) = crate::plot::render_all(study, report, dir);
    let summary = Summary::new(study, report, plots, notes);
    write_atomic(&dir.join("manifest.toml"), study.manifest_text().as_bytes())?;
    write_atomic(&dir.join("summary.md"), summary.to_markdown().as_bytes())?;
    write_atomic(&dir.join("summary.json"), summary.to_json().as_bytes())?;
    Ok(summary)
}

/// Removes what an earlier, killed write left beside `out`; restores the
/// previous result if the kill came between the two renames.
fn recover_stale(parent: &Path, dir_name: &str, out: &Path) {
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        for tag in ["partial", "previous"] {
            let prefix = format!(".{dir_name}.{tag}-");
            let Some(rest) = name.strip_prefix(&prefix) else {
                continue;
            };
            let pid = rest.split('-').next().and_then(|p| p.parse::<u32>().ok());
            if pid.is_none_or(|p| p == std::process::id() || process_alive(p)) {
                continue;
            }
            let path = entry.path();
            if tag == "previous" && !out.exists() {
                let _ = fs::rename(&path, out);
            } else {
                let _ = fs::remove_dir_all(&path);
            }
        }
    }
}

#[cfg(target_os = "linux")]
pub(crate) fn process_alive(pid: u32) -> bool {
    Path::new("/proc").join(pid.to_string()).exists()
}

#[cfg(not(target_os = "linux"))]
pub(crate) fn process_alive(_pid: u32) -> bool {
    // Without a portable liveness check, never touch another process' files.
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn siblings_keep_the_extension_and_hide() {
        let s = sibling(Path::new("/a/b/map.png"), "tmp");
        let name = s.file_name().unwrap().to_str().unwrap();
        assert!(name.starts_with(".map.tmp-"), "{name}");
        assert!(name.ends_with(".png"), "{name}");
        let s = sibling_dir(Path::new("/a/results.v2"), "partial");
        let name = s.file_name().unwrap().to_str().unwrap();
        assert!(name.starts_with(".results.v2.partial-"), "{name}");
    }

    #[test]
    fn atomic_write_replaces_contents() {
        let dir = std::env::temp_dir().join(format!("apex-study-atomic-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let f = dir.join("a.txt");
        write_atomic(&f, b"one").unwrap();
        write_atomic(&f, b"two").unwrap();
        assert_eq!(fs::read_to_string(&f).unwrap(), "two");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        let e = write_atomic(&dir.join("no/such/dir.txt"), b"x").unwrap_err();
        assert!(e.to_string().contains("writing"), "{e}");
        fs::remove_dir_all(&dir).unwrap();
    }
}
