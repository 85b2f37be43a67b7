//! Errors of the track readers and builders.
//!
//! Every message names the file (as the caller gave it) and, where one
//! exists, the 1-based line, so that `apex track info` can print it as is:
//! `Mugello.kappa.csv:17: s_m = 80.2 is not greater than the previous row's 85.0`.

use std::path::PathBuf;

/// Why a track could not be read or built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrackError {
    /// The file could not be read at all.
    /// (The OS error is part of the message, not a `source()`, so that
    /// `anyhow`'s `{:#}` does not print it twice.)
    #[error("{}: cannot read: {error}", path.display())]
    Io {
        /// The path as given.
        path: PathBuf,
        /// The operating-system error.
        error: std::io::Error,
    },

    /// The file holds no data lines.
    #[error("{file}: the file is empty")]
    Empty {
        /// File label.
        file: String,
    },

    /// The content matches none of the supported formats.
    #[error(
        "{file}:{line}: unknown track format: expected a centreline CSV (first line \
         `# x_m,y_m,w_tr_right_m,w_tr_left_m`), a curvature profile CSV (`# length_m = <L>` \
         and the header `s_m,kappa_radpm,w_left_m,w_right_m`), a fastest-lap XML or an apex \
         track TOML (extension .toml); found `{found}`"
    )]
    UnknownFormat {
        /// File label.
        file: String,
        /// Line that was inspected.
        line: usize,
        /// Its text (shortened).
        found: String,
    },

    /// The header line is missing or not the one the format requires.
    #[error("{file}:{line}: expected the header `{expected}`, found `{found}`")]
    Header {
        /// File label.
        file: String,
        /// Line where the header was expected.
        line: usize,
        /// The required header.
        expected: &'static str,
        /// What the file has there (shortened).
        found: String,
    },

    /// A data row has the wrong number of comma-separated fields.
    #[error("{file}:{line}: expected {expected} comma-separated fields, found {found}")]
    FieldCount {
        /// File label.
        file: String,
        /// Line of the row.
        line: usize,
        /// Fields the format requires.
        expected: usize,
        /// Fields found.
        found: usize,
    },

    /// A field is not a finite number (also NaN and infinities).
    #[error("{file}:{line}: {field} = `{text}` is not a finite number")]
    Number {
        /// File label.
        file: String,
        /// Line of the value.
        line: usize,
        /// Column, element or key name.
        field: String,
        /// The offending text (shortened).
        text: String,
    },

    /// A track width is zero or negative.
    #[error("{file}:{line}: {field} = {value} must be positive (a distance to the track border)")]
    Width {
        /// File label.
        file: String,
        /// Line of the value.
        line: usize,
        /// Column name.
        field: String,
        /// The value \[m\].
        value: f64,
    },

    /// Too few points to describe a loop.
    #[error("{file}: only {found} points; a closed track needs at least {min}")]
    TooFewPoints {
        /// File label.
        file: String,
        /// Points found.
        found: usize,
        /// Minimum accepted.
        min: usize,
    },

    /// Two consecutive centreline points coincide.
    #[error(
        "{file}:{line}: point ({x}, {y}) repeats the point of line {previous_line} \
         (consecutive points must be distinct{hint})"
    )]
    DuplicatePoint {
        /// File label.
        file: String,
        /// Line of the repeated point.
        line: usize,
        /// Line of the point it repeats.
        previous_line: usize,
        /// x \[m\].
        x: f64,
        /// y \[m\].
        y: f64,
        /// Extra advice, e.g. for a repeated closing point.
        hint: &'static str,
    },

    /// The centreline does not come back to its start.
    #[error(
        "{file}:{line}: the loop is open: the last point is {gap:.1} m from the first \
         (line {first_line}), while the typical point spacing is {spacing:.2} m; a centreline \
         must be a closed loop whose last point is not repeated"
    )]
    OpenLoop {
        /// File label.
        file: String,
        /// Line of the last point.
        line: usize,
        /// Line of the first point.
        first_line: usize,
        /// Distance between last and first point \[m\].
        gap: f64,
        /// Median point spacing \[m\].
        spacing: f64,
    },

    /// `s_m` is not strictly increasing.
    #[error("{file}:{line}: s_m = {s} is not greater than the previous row's {previous}")]
    NotIncreasing {
        /// File label.
        file: String,
        /// Line of the row.
        line: usize,
        /// Its s \[m\].
        s: f64,
        /// The previous row's s \[m\].
        previous: f64,
    },

    /// The first row of a curvature profile is not at s = 0.
    #[error("{file}:{line}: the first row must be at s_m = 0, found {s}")]
    StartNotZero {
        /// File label.
        file: String,
        /// Line of the first row.
        line: usize,
        /// Its s \[m\].
        s: f64,
    },

    /// A row lies at or beyond the lap length.
    #[error(
        "{file}:{line}: s_m = {s} is not less than the lap length {length} \
         (the profile is periodic: s = L is the row at s = 0)"
    )]
    BeyondLength {
        /// File label.
        file: String,
        /// Line of the row.
        line: usize,
        /// Its s \[m\].
        s: f64,
        /// Lap length L \[m\].
        length: f64,
    },

    /// The lap length is missing.
    #[error("{file}: no `# length_m = <L>` comment line before the header")]
    MissingLength {
        /// File label.
        file: String,
    },

    /// The lap length is not positive.
    #[error("{file}:{line}: the lap length {length} must be positive")]
    BadLength {
        /// File label.
        file: String,
        /// Line of the length.
        line: usize,
        /// Value \[m\].
        length: f64,
    },

    /// A line appears where the format does not allow it.
    #[error("{file}:{line}: {message}")]
    Syntax {
        /// File label.
        file: String,
        /// Line.
        line: usize,
        /// What is wrong.
        message: String,
    },

    /// The curvature does not turn the heading by a whole turn.
    #[error(
        "{file}: the total heading change {total:.6} rad ({degrees:.3} deg) is not a whole \
         turn (+-2 pi, or 0 for a figure-of-eight); the curvature profile does not describe a \
         closed loop"
    )]
    HeadingChange {
        /// File label.
        file: String,
        /// Integral of kappa over the lap \[rad\].
        total: f64,
        /// The same in degrees.
        degrees: f64,
    },

    /// Integrating the curvature ends absurdly far from the start.
    #[error(
        "{file}: integrating the curvature ends {gap:.2} m from the start, more than \
         {limit:.2} m ({percent}% of the lap length): the profile does not describe a closed loop"
    )]
    ClosureGap {
        /// File label.
        file: String,
        /// Distance between end and start \[m\].
        gap: f64,
        /// Accepted maximum \[m\].
        limit: f64,
        /// Accepted maximum as a percentage of L.
        percent: f64,
    },

    /// A TOML track description is malformed or inconsistent.
    #[error("{file}:{line}: {message}")]
    Spec {
        /// File label.
        file: String,
        /// Line (1 when no location is known).
        line: usize,
        /// What is wrong, naming the key or segment.
        message: String,
    },

    /// The synthetic track could not be closed.
    #[error("{file}: cannot close the loop: {message}")]
    Closure {
        /// File label.
        file: String,
        /// Why the Newton solve failed.
        message: String,
    },

    /// A numerical step failed on data that passed validation.
    #[error("{file}: numerical failure: {message}")]
    Numerical {
        /// File label.
        file: String,
        /// What failed.
        message: String,
    },

    /// An argument given by the caller is invalid.
    #[error("invalid argument: {0}")]
    Argument(String),
}

/// Shortens a text for an error message.
pub(crate) fn excerpt(text: &str) -> String {
    const MAX: usize = 80;
    let t = text.trim_end();
    // Control characters (a binary file's NULs, escape sequences) are
    // escaped, so that an error never writes them to the terminal.
    let mut s = String::new();
    for (n, c) in t.chars().enumerate() {
        if n == MAX {
            s.push_str("...");
            break;
        }
        if c.is_control() {
            s.extend(c.escape_default());
        } else {
            s.push(c);
        }
    }
    s
}
