//! The error type of the workbench.
//!
//! `Err` means "could not set up, read or write"; a case that does not
//! converge is not an error but a [`crate::Status`] in its
//! [`crate::CaseOutcome`].

use std::path::PathBuf;

/// Everything that can go wrong before or after the solves.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A file could not be read, written or renamed.
    /// (The OS error is part of the message, not a `source()`, so that
    /// `anyhow`'s `{:#}` does not print it twice.)
    #[error("{action} {}: {error}", path.display())]
    Io {
        /// What was being done (`reading`, `writing`, `renaming` ...).
        action: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// The operating system's error.
        error: std::io::Error,
    },
    /// A manifest is malformed or asks for something impossible. The
    /// message names the file, the position when known (1-based line and
    /// column), the field and what was expected.
    #[error("{}", manifest_message(file, *line, *column, field, message))]
    Manifest {
        /// The manifest file.
        file: PathBuf,
        /// Line of the offending key or value (1-based), when known.
        line: Option<usize>,
        /// Column of the offending key or value (1-based), when known.
        column: Option<usize>,
        /// The field, as a path (`mesh.ds_m`, `case[battery-off].model.name`),
        /// empty when the error is not about one field (TOML syntax).
        field: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A case asks for something the runner or the workbench rejects. This is
    /// what [`crate::CaseRunner::validate`] returns; the workbench turns it
    /// into a [`StudyError::Manifest`] pointing at the manifest line the
    /// field came from.
    #[error("{field}: {message}")]
    Invalid {
        /// The parameter path (`car.battery.capacity_ah`, `solver.tol` ...).
        field: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A result directory cannot be used as asked (not an apex result
    /// directory, results of another manifest, cases missing at a merge).
    #[error("{}: {message}", dir.display())]
    ResultDir {
        /// The result directory.
        dir: PathBuf,
        /// What is wrong, and what to do about it.
        message: String,
    },
    /// The thread pool could not be built.
    #[error("building a pool of {threads} threads: {message}")]
    ThreadPool {
        /// Requested number of threads.
        threads: usize,
        /// rayon's message.
        message: String,
    },
    /// The rerun recording could not be created, written or flushed.
    #[error("rerun recording {}: {message}", path.display())]
    Rerun {
        /// The `.rrd` file.
        path: PathBuf,
        /// rerun's message.
        message: String,
    },
}

impl From<apex_lap::LapError> for StudyError {
    fn from(e: apex_lap::LapError) -> Self {
        StudyError::invalid(e.field, e.message)
    }
}

impl StudyError {
    /// A rejected parameter: `field` is the parameter path, `message` says
    /// what was expected. This is the error a [`crate::CaseRunner`] returns
    /// from `validate`.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        StudyError::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }

    pub(crate) fn io(
        action: &'static str,
        path: impl Into<PathBuf>,
        source: std::io::Error,
    ) -> Self {
        StudyError::Io {
            action,
            path: path.into(),
            error: source,
        }
    }
}

fn manifest_message(
    file: &std::path::Path,
    line: Option<usize>,
    column: Option<usize>,
    field: &str,
    message: &str,
) -> String {
    let mut out = file.display().to_string();
    if let Some(line) = line {
        out.push_str(&format!(":{line}"));
        if let Some(column) = column {
            out.push_str(&format!(":{column}"));
        }
    }
    if !field.is_empty() {
        out.push_str(&format!(": {field}"));
    }
    out.push_str(&format!(": {message}"));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn manifest_errors_read_like_compiler_messages() {
        let e = StudyError::Manifest {
            file: "experiments/a.toml".into(),
            line: Some(12),
            column: Some(8),
            field: "mesh.ds_m".into(),
            message: "must be > 0, got -1".into(),
        };
        assert_eq!(
            e.to_string(),
            "experiments/a.toml:12:8: mesh.ds_m: must be > 0, got -1"
        );
        let e = StudyError::Manifest {
            file: "a.toml".into(),
            line: None,
            column: None,
            field: String::new(),
            message: "empty".into(),
        };
        assert_eq!(e.to_string(), "a.toml: empty");
    }
}
