//! Manifest text kept for error messages: turns a field path into a line
//! and column, and a TOML error's byte span into the field it is about.
//!
//! The span-carrying parse (`toml::de::DeTable`) is only done when an error
//! is reported, so a good manifest is parsed once.

use std::ops::Range;
use std::path::{Path, PathBuf};

use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::error::StudyError;

/// One step of a path into a TOML document.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Seg {
    /// A table key.
    Key(String),
    /// An array index (0-based).
    Index(usize),
}

impl Seg {
    pub(crate) fn keys(path: &str) -> Vec<Seg> {
        path.split('.').map(|k| Seg::Key(k.to_string())).collect()
    }
}

/// `Seg::Key` from anything string-like.
pub(crate) fn key(k: impl Into<String>) -> Seg {
    Seg::Key(k.into())
}

/// A manifest's file name and text.
#[derive(Clone, Debug)]
pub(crate) struct Source {
    pub file: PathBuf,
    pub text: String,
}

impl Source {
    pub(crate) fn new(file: impl AsRef<Path>, text: String) -> Self {
        Self {
            file: file.as_ref().to_path_buf(),
            text,
        }
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub(crate) fn line_col(&self, offset: usize) -> (usize, usize) {
        apex_model::locate::line_col(&self.text, offset)
    }

    /// Byte span of the key (or, for an index, the value) a path ends at.
    pub(crate) fn span_of(&self, path: &[Seg]) -> Option<Range<usize>> {
        let doc = DeTable::parse(&self.text).ok()?;
        let mut table: &DeTable<'_> = doc.get_ref();
        let mut current: Option<&Spanned<DeValue<'_>>> = None;
        let mut span = None;
        for seg in path {
            match seg {
                Seg::Key(k) => {
                    let t = match current {
                        None => table,
                        Some(v) => v.get_ref().as_table()?,
                    };
                    let (key, value) = t.iter().find(|(key, _)| key.get_ref() == k)?;
                    span = Some(key.span());
                    current = Some(value);
                    table = t;
                }
                Seg::Index(i) => {
                    let arr = current?.get_ref().as_array()?;
                    let value = arr.get(*i)?;
                    span = Some(value.span());
                    current = Some(value);
                }
            }
        }
        let _ = table;
        span
    }

    /// The deepest field whose key or value contains the byte offset.
    pub(crate) fn field_at(&self, offset: usize) -> Vec<Seg> {
        let Ok(doc) = DeTable::parse(&self.text) else {
            return Vec::new();
        };
        let mut path = Vec::new();
        descend_table(doc.get_ref(), offset, &mut path);
        path
    }

    /// `case[battery-off].model.name`: array elements of tables with a
    /// string `name` are shown by name, others by 1-based position.
    pub(crate) fn display_path(&self, path: &[Seg]) -> String {
        let doc = DeTable::parse(&self.text).ok();
        let mut out = String::new();
        let mut current: Option<&DeValue<'_>> = None;
        let root = doc.as_ref().map(|d| d.get_ref());
        for seg in path {
            match seg {
                Seg::Key(k) => {
                    if !out.is_empty() {
                        out.push('.');
                    }
                    if k.contains('.') || k.contains(' ') {
                        out.push_str(&format!("\"{k}\""));
                    } else {
                        out.push_str(k);
                    }
                    let table = match current {
                        None => root,
                        Some(v) => v.as_table(),
                    };
                    current = table.and_then(|t| {
                        t.iter()
                            .find(|(key, _)| key.get_ref() == k)
                            .map(|(_, v)| v.get_ref())
                    });
                }
                Seg::Index(i) => {
                    let elem = current
                        .and_then(|v| v.as_array())
                        .and_then(|a| a.get(*i))
                        .map(|v| v.get_ref());
                    let name = elem
                        .and_then(|e| e.as_table())
                        .and_then(|t| t.iter().find(|(k, _)| k.get_ref() == "name"))
                        .and_then(|(_, v)| v.get_ref().as_str());
                    match name {
                        Some(n) => out.push_str(&format!("[{n}]")),
                        None => out.push_str(&format!("[{}]", i + 1)),
                    }
                    current = elem;
                }
            }
        }
        out
    }

    /// An error about the field at `path`, located when the path is found.
    pub(crate) fn error(&self, path: &[Seg], message: impl Into<String>) -> StudyError {
        let (line, column) = match self.span_of(path) {
            Some(span) => {
                let (l, c) = self.line_col(span.start);
                (Some(l), Some(c))
            }
            None => (None, None),
        };
        StudyError::Manifest {
            file: self.file.clone(),
            line,
            column,
            field: self.display_path(path),
            message: message.into(),
        }
    }

    /// An error about the manifest as a whole.
    pub(crate) fn general(&self, message: impl Into<String>) -> StudyError {
        StudyError::Manifest {
            file: self.file.clone(),
            line: None,
            column: None,
            field: String::new(),
            message: message.into(),
        }
    }

    /// A TOML syntax or type error, with its line, column and field.
    pub(crate) fn toml_error(&self, e: &toml::de::Error) -> StudyError {
        let (line, column, field) = match e.span() {
            Some(span) => {
                let (l, c) = self.line_col(span.start);
                let field = self.display_path(&self.field_at(span.start));
                (Some(l), Some(c), field)
            }
            None => (None, None, String::new()),
        };
        StudyError::Manifest {
            file: self.file.clone(),
            line,
            column,
            field,
            message: e.message().trim().to_string(),
        }
    }
}

fn contains(span: &Range<usize>, offset: usize) -> bool {
    span.start <= offset && offset < span.end.max(span.start + 1)
}

fn descend_table(table: &DeTable<'_>, offset: usize, path: &mut Vec<Seg>) -> bool {
    for (k, v) in table.iter() {
        let in_key = contains(&k.span(), offset);
        path.push(Seg::Key(k.get_ref().to_string()));
        if descend_value(v, offset, path) || in_key {
            return true;
        }
        path.pop();
    }
    false
}

fn descend_value(v: &Spanned<DeValue<'_>>, offset: usize, path: &mut Vec<Seg>) -> bool {
    match v.get_ref() {
        DeValue::Table(t) => descend_table(t, offset, path) || contains(&v.span(), offset),
        DeValue::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                path.push(Seg::Index(i));
                if descend_value(e, offset, path) {
                    return true;
                }
                path.pop();
            }
            contains(&v.span(), offset)
        }
        _ => contains(&v.span(), offset),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"[experiment]
name = "x"

[mesh]
ds_m = 5.0

[[case]]
name = "off"
model.battery = "off"

[[case]]
mesh.ds_m = 2.0
"#;

    fn src() -> Source {
        Source::new("m.toml", TEXT.to_string())
    }

    #[test]
    fn paths_are_located() {
        let s = src();
        let span = s.span_of(&Seg::keys("mesh.ds_m")).unwrap();
        assert_eq!(s.line_col(span.start), (5, 1));
        let path = [key("case"), Seg::Index(0), key("model"), key("battery")];
        let span = s.span_of(&path).unwrap();
        assert_eq!(s.line_col(span.start), (9, 7));
        assert_eq!(s.display_path(&path), "case[off].model.battery");
        let path = [key("case"), Seg::Index(1), key("mesh"), key("ds_m")];
        assert_eq!(s.display_path(&path), "case[2].mesh.ds_m");
        assert!(s.span_of(&Seg::keys("mesh.scheme")).is_none());
    }

    #[test]
    fn offsets_map_back_to_fields() {
        let s = src();
        let offset = TEXT.find("5.0").unwrap();
        assert_eq!(s.field_at(offset), Seg::keys("mesh.ds_m"));
        let offset = TEXT.rfind("\"off\"\n").unwrap();
        assert_eq!(
            s.display_path(&s.field_at(offset)),
            "case[off].model.battery"
        );
    }

    #[test]
    fn errors_carry_the_location() {
        let e = src()
            .error(&Seg::keys("mesh.ds_m"), "must be > 0")
            .to_string();
        assert_eq!(e, "m.toml:5:1: mesh.ds_m: must be > 0");
    }
}
