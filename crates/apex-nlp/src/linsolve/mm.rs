//! Matrix Market coordinate files of symmetric matrices (one triangle), to
//! dump the KKT matrices the solver factorises and to read them back in
//! tests and benchmarks.
//!
//! Format: NIST Matrix Market exchange format, `coordinate real symmetric`
//! (Boisvert, Pozo, Remington 1996, "The Matrix Market Exchange Formats:
//! Initial Design"), 1-based indices. Comment lines `% key value` carry
//! metadata such as the inertia the factorisation reported.
//!
//! A dump is requested with the environment variable
//! `APEX_NLP_DUMP_KKT=/path/prefix`; `APEX_NLP_DUMP_KKT_AT=1,20,60` selects
//! which factorisations (counted per solver instance, from 1) are written
//! (default: the first). Files are named `{prefix}-n{dim}-f{count}.mtx`.

use std::fmt::Write as _;
use std::io::{BufRead, BufReader, Write};
use std::path::Path;

use super::Inertia;

/// A symmetric matrix as one triangle of `(row, col, value)` triplets.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SymmetricTriplets {
    /// Dimension.
    pub dim: usize,
    /// `(row, col)` of every stored entry (0-based, upper triangle after
    /// [`read_matrix_market`]).
    pub entries: Vec<(usize, usize)>,
    /// Value of every entry.
    pub values: Vec<f64>,
    /// Inertia recorded in the file (`% inertia p n z`), if any.
    pub inertia: Option<Inertia>,
}

/// Error while reading a Matrix Market file; names the file and line.
#[derive(Debug, thiserror::Error)]
pub enum MatrixMarketError {
    /// The file could not be opened or read.
    /// (The OS error is part of the message, not a `source()`, so that
    /// `anyhow`'s `{:#}` does not print it twice.)
    #[error("{path}: {error}")]
    Io {
        /// File name.
        path: String,
        /// Cause.
        error: std::io::Error,
    },
    /// A line does not follow the format.
    #[error("{path}:{line}: {msg}")]
    Parse {
        /// File name.
        path: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        msg: String,
    },
}

/// Writes the upper triangle (`row <= col` after swapping) of a symmetric
/// matrix; `inertia` goes into a comment line.
pub fn write_matrix_market(
    path: &Path,
    dim: usize,
    entries: impl Iterator<Item = (usize, usize, f64)>,
    inertia: Option<Inertia>,
) -> std::io::Result<()> {
    // Matrix Market "symmetric" stores the lower triangle; write (col, row)
    // of the upper triangle, which is the same set.
    let mut body = String::new();
    let mut nnz = 0usize;
    for (r, c, v) in entries {
        let (i, j) = (r.min(c), r.max(c));
        // `{:e}` of f64 round-trips exactly (shortest representation).
        let _ = writeln!(body, "{} {} {:e}", j + 1, i + 1, v);
        nnz += 1;
    }
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(f, "%%MatrixMarket matrix coordinate real symmetric")?;
    writeln!(f, "% written by apex-nlp (KKT dump)")?;
    if let Some(i) = inertia {
        writeln!(f, "% inertia {} {} {}", i.positive, i.negative, i.zero)?;
    }
    writeln!(f, "{dim} {dim} {nnz}")?;
    f.write_all(body.as_bytes())?;
    f.flush()
}

/// Reads a `coordinate real symmetric` Matrix Market file into upper
/// triangle triplets (`row <= col`).
pub fn read_matrix_market(path: &Path) -> Result<SymmetricTriplets, MatrixMarketError> {
    let name = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|error| MatrixMarketError::Io {
        path: name.clone(),
        error,
    })?;
    let err = |line: usize, msg: String| MatrixMarketError::Parse {
        path: name.clone(),
        line,
        msg,
    };
    let mut out = SymmetricTriplets::default();
    let mut size: Option<(usize, usize)> = None;
    for (k, line) in BufReader::new(file).lines().enumerate() {
        let lno = k + 1;
        let line = line.map_err(|error| MatrixMarketError::Io {
            path: name.clone(),
            error,
        })?;
        let t = line.trim();
        if k == 0 {
            let lower = t.to_ascii_lowercase();
            if !lower.starts_with("%%matrixmarket matrix coordinate real symmetric") {
                return Err(err(
                    lno,
                    format!("expected a 'coordinate real symmetric' header, found '{t}'"),
                ));
            }
            continue;
        }
        if let Some(c) = t.strip_prefix('%') {
            let mut w = c.split_whitespace();
            if w.next() == Some("inertia") {
                let v: Vec<usize> = w.filter_map(|s| s.parse().ok()).collect();
                if let [p, n, z] = v[..] {
                    out.inertia = Some(Inertia {
                        positive: p,
                        negative: n,
                        zero: z,
                    });
                }
            }
            continue;
        }
        if t.is_empty() {
            continue;
        }
        let mut w = t.split_whitespace();
        let mut next_usize = |what: &str| -> Result<usize, MatrixMarketError> {
            let s = w
                .next()
                .ok_or_else(|| err(lno, format!("missing {what}")))?;
            s.parse()
                .map_err(|_| err(lno, format!("{what} '{s}' is not an integer")))
        };
        match size {
            None => {
                let r = next_usize("row count")?;
                let c = next_usize("column count")?;
                let nnz = next_usize("entry count")?;
                if r != c {
                    return Err(err(lno, format!("matrix is {r} x {c}, not square")));
                }
                out.dim = r;
                out.entries.reserve(nnz);
                out.values.reserve(nnz);
                size = Some((r, nnz));
            }
            Some((dim, _)) => {
                let i = next_usize("row index")?;
                let j = next_usize("column index")?;
                if i == 0 || j == 0 || i > dim || j > dim {
                    return Err(err(lno, format!("index ({i}, {j}) outside 1..={dim}")));
                }
                let s = w.next().ok_or_else(|| err(lno, "missing value".into()))?;
                let v: f64 = s
                    .parse()
                    .map_err(|_| err(lno, format!("value '{s}' is not a number")))?;
                let (i, j) = (i - 1, j - 1);
                out.entries.push((i.min(j), i.max(j)));
                out.values.push(v);
            }
        }
    }
    match size {
        Some((_, nnz)) if nnz == out.entries.len() => Ok(out),
        Some((_, nnz)) => Err(err(
            0,
            format!(
                "header announces {nnz} entries, file has {}",
                out.entries.len()
            ),
        )),
        None => Err(err(0, "no size line".into())),
    }
}

/// Dump requests read from the environment once per solver instance.
#[derive(Clone, Debug, Default)]
pub(crate) struct DumpRequest {
    prefix: Option<String>,
    at: Vec<u64>,
    count: u64,
}

impl DumpRequest {
    pub fn from_env() -> Self {
        let prefix = std::env::var("APEX_NLP_DUMP_KKT")
            .ok()
            .filter(|s| !s.is_empty());
        let at = std::env::var("APEX_NLP_DUMP_KKT_AT")
            .ok()
            .map(|s| {
                s.split(',')
                    .filter_map(|t| t.trim().parse().ok())
                    .collect::<Vec<u64>>()
            })
            .filter(|v| !v.is_empty())
            .unwrap_or_else(|| vec![1]);
        Self {
            prefix,
            at,
            count: 0,
        }
    }

    /// Whether any dump is requested (so that the backend keeps the
    /// original positions of its value slots).
    pub fn enabled(&self) -> bool {
        self.prefix.is_some()
    }

    /// Counts one factorisation; the file to write, if this one is requested.
    pub fn next(&mut self, dim: usize) -> Option<std::path::PathBuf> {
        let prefix = self.prefix.as_ref()?;
        self.count += 1;
        self.at
            .contains(&self.count)
            .then(|| format!("{prefix}-n{dim}-f{}.mtx", self.count).into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let dir = std::env::temp_dir().join(format!("apex-mm-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("a.mtx");
        let e = [(0, 0, 1.5), (0, 2, -2.0e-12), (2, 1, 3.0), (2, 2, -0.1)];
        let inertia = Inertia {
            positive: 2,
            negative: 1,
            zero: 0,
        };
        write_matrix_market(&path, 3, e.iter().copied(), Some(inertia)).expect("write");
        let m = read_matrix_market(&path).expect("read");
        assert_eq!(m.dim, 3);
        assert_eq!(m.entries, vec![(0, 0), (0, 2), (1, 2), (2, 2)]);
        assert_eq!(m.values, vec![1.5, -2.0e-12, 3.0, -0.1]);
        assert_eq!(m.inertia, Some(inertia));
        std::fs::write(
            &path,
            "%%MatrixMarket matrix coordinate real symmetric\n2 2 1\n3 1 1.0\n",
        )
        .expect("write");
        let e = read_matrix_market(&path).expect_err("out of range");
        assert!(e.to_string().contains(":3:"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
