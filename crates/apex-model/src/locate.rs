//! Locating a car file's error at its field.
//!
//! A component table (`[tyres.front]`) selects its variant by `type`, and
//! such a table is read through a buffer that keeps no positions: toml then
//! reports the table's header, not the field at fault, and a wrong value's
//! message does not name its key. When that happens, each key of the file
//! is read again on its own (with the `type` of every table around it and
//! the defaults for everything else), and the first that fails alone is the
//! field reported, with its line, column and its own message.

use std::ops::Range;

use toml::de::{DeTable, DeValue};

use crate::params::Car;

/// The field a car file's parse error is about.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FieldError {
    /// Dotted path of the field (`tyres.front.stiffness_factor`).
    pub field: String,
    /// The `type` of the component table holding it, if it gives one.
    pub variant: Option<String>,
    /// 1-based line of the field's key.
    pub line: usize,
    /// 1-based column (in characters) of the field's key.
    pub column: usize,
    /// What is wrong, as the field read on its own reports it.
    pub message: String,
}

/// The field behind `error` when toml located it elsewhere (a table's
/// header, an inline table, a dotted key's first part); `None` when toml's
/// own location is already the field's (or the file has no key that fails
/// on its own).
pub(crate) fn field_error(text: &str, error: &toml::de::Error) -> Option<FieldError> {
    let at = error.span()?.start;
    let table: toml::Table = toml::from_str(text).ok()?;
    let (path, message) = first_failing(&table, &mut Vec::new(), &toml::Table::new())?;
    let (key, value) = field_spans(text, &path)?;
    if (key.start..value.end.max(key.end)).contains(&at) {
        return None;
    }
    let (line, column) = line_col(text, key.start);
    let variant = lookup(&table, &path[..path.len() - 1])
        .and_then(|t| t.get("type"))
        .and_then(|v| v.as_str())
        .map(str::to_string);
    Some(FieldError {
        field: path.join("."),
        variant,
        line,
        column,
        message,
    })
}

/// The first field of a car document (a [`Car`] as a TOML table) that does
/// not read on its own, as a dotted path, and its message; `None` when each
/// reads alone. For documents built from tables rather than text (a
/// manifest's `[car]` overrides on the default car).
pub fn failing_field(doc: &toml::Table) -> Option<(String, String)> {
    first_failing(doc, &mut Vec::new(), &toml::Table::new())
        .map(|(path, message)| (path.join("."), message))
}

/// Depth first over the keys of `table` (at `path` in the file): the first
/// leaf whose minimal document does not read, with its message. `around`
/// holds the `type` of every table on the way.
fn first_failing(
    table: &toml::Table,
    path: &mut Vec<String>,
    around: &toml::Table,
) -> Option<(Vec<String>, String)> {
    for (key, value) in table {
        if key == "type" {
            continue;
        }
        path.push(key.clone());
        let found = match value {
            toml::Value::Table(sub) => {
                let mut inner = toml::Table::new();
                if let Some(tag) = sub.get("type") {
                    inner.insert("type".into(), tag.clone());
                }
                // A table whose own `type` fails is the field at fault.
                match reads(path, around, &inner) {
                    Err(message) if sub.contains_key("type") && about_the_key(&message) => {
                        path.push("type".into());
                        Some((path.clone(), message))
                    }
                    _ => first_failing(sub, path, &nest(around, path, inner)),
                }
            }
            leaf => {
                let mut inner = toml::Table::new();
                inner.insert(key.clone(), leaf.clone());
                reads(&path[..path.len() - 1], around, &inner)
                    .err()
                    .filter(|m| about_the_key(m))
                    .map(|message| (path.clone(), message))
            }
        };
        if found.is_some() {
            return found;
        }
        path.pop();
    }
    None
}

/// Whether a key's failure alone is about that key: a variant with fields
/// that have no default (another crate's) fails every lone key with
/// "missing field", which says nothing of the key tried.
fn about_the_key(message: &str) -> bool {
    !message.starts_with("missing field")
}

/// `around` with the table at `path` set to `inner` (the `type`s so far).
fn nest(around: &toml::Table, path: &[String], inner: toml::Table) -> toml::Table {
    let mut doc = around.clone();
    let (last, parents) = path.split_last().expect("a key's path");
    if let Some(table) = table_at(&mut doc, parents) {
        table.insert(last.clone(), toml::Value::Table(inner));
    }
    doc
}

/// Whether the document `around` with `inner`'s keys added to the table at
/// `path` reads as a car; the error message if not.
fn reads(path: &[String], around: &toml::Table, inner: &toml::Table) -> Result<(), String> {
    let mut doc = around.clone();
    let Some(table) = table_at(&mut doc, path) else {
        return Ok(());
    };
    table.extend(inner.iter().map(|(k, v)| (k.clone(), v.clone())));
    Car::fill_variant_tags(&mut doc);
    toml::Value::Table(doc)
        .try_into::<Car>()
        .map(drop)
        .map_err(|e| e.message().trim().to_string())
}

/// The table at `path` in `doc`, created empty where missing (`None` where
/// a key on the way holds a value that is not a table).
fn table_at<'a>(doc: &'a mut toml::Table, path: &[String]) -> Option<&'a mut toml::Table> {
    path.iter().try_fold(doc, |table, key| {
        match table
            .entry(key.clone())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
        {
            toml::Value::Table(t) => Some(t),
            _ => None,
        }
    })
}

fn lookup<'a>(table: &'a toml::Table, path: &[String]) -> Option<&'a toml::Table> {
    path.iter()
        .try_fold(table, |t, key| t.get(key).and_then(|v| v.as_table()))
}

/// Byte spans of the key at `path` in the text and of its value.
fn field_spans(text: &str, path: &[String]) -> Option<(Range<usize>, Range<usize>)> {
    let doc = DeTable::parse(text).ok()?;
    let mut table = doc.get_ref();
    let mut spans = None;
    for key in path {
        let (k, v) = table.iter().find(|(k, _)| k.get_ref() == key)?;
        spans = Some((k.span(), v.span()));
        if let DeValue::Table(t) = v.get_ref() {
            table = t;
        }
    }
    spans
}

/// 1-based line and column (in characters) of a byte offset into `text`
/// (an offset inside a character counts as that character's).
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rsplit_once('\n')
        .map_or(before, |(_, tail)| tail)
        .chars()
        .count()
        + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn located(text: &str) -> Option<FieldError> {
        let error = toml::from_str::<Car>(text).expect_err("a bad car");
        field_error(text, &error)
    }

    #[test]
    fn an_ill_typed_field_of_a_component_is_found() {
        let text = "[tyres.front]\ntype = \"MagicFormula\"\n\nstiffness_factor = \"x\"\n";
        let e = located(text).expect("located");
        assert_eq!(e.field, "tyres.front.stiffness_factor");
        assert_eq!(e.variant.as_deref(), Some("MagicFormula"));
        assert_eq!((e.line, e.column), (4, 1));
        assert!(e.message.contains("expected f64"), "{}", e.message);
    }

    #[test]
    fn an_unknown_field_of_a_component_is_found() {
        let text = "[motor]\nrotor_flux_wb = 0.1\n[tyres.rear]\ntype = \"Linear\"\n  cornering_stiffnes = 3.0\n";
        let e = located(text).expect("located");
        assert_eq!(e.field, "tyres.rear.cornering_stiffnes");
        assert_eq!((e.line, e.column), (5, 3));
        assert!(e.message.contains("unknown field"), "{}", e.message);
    }

    #[test]
    fn a_nested_component_is_searched() {
        let text = "[tyres.front]\ntype = \"Blend\"\nweight = 0.5\n[tyres.front.full]\ntype = \"MagicFormula\"\nshape_factor = true\n";
        let e = located(text).expect("located");
        assert_eq!(e.field, "tyres.front.full.shape_factor");
        assert_eq!(e.variant.as_deref(), Some("MagicFormula"));
        assert_eq!(e.line, 6);
    }

    #[test]
    fn a_table_document_names_its_failing_field() {
        let mut doc = toml::Table::try_from(Car::default()).unwrap();
        let front = doc["tyres"]["front"].as_table().unwrap().clone();
        let mut front = front;
        front.insert("type".into(), "MagicFormula".into());
        front.remove("cornering_stiffness_per_rad");
        front.insert("shape_factor".into(), "x".into());
        doc["tyres"]
            .as_table_mut()
            .unwrap()
            .insert("front".into(), front.into());
        let (field, message) = failing_field(&doc).expect("found");
        assert_eq!(field, "tyres.front.shape_factor");
        assert!(message.contains("expected f64"), "{message}");
        assert_eq!(
            failing_field(&toml::Table::try_from(Car::default()).unwrap()),
            None
        );
    }

    #[test]
    fn inline_tables_and_dotted_keys_are_searched() {
        let text = "tyres.front = { type = \"MagicFormula\", stiffness_factor = \"x\" }\n";
        let e = located(text).expect("located");
        assert_eq!(e.field, "tyres.front.stiffness_factor");
        assert_eq!((e.line, e.column), (1, 40));
        let text = "[tyres]\nfront.type = \"MagicFormula\"\nfront.stiffness_factor = \"x\"\n";
        let e = located(text).expect("located");
        assert_eq!(e.field, "tyres.front.stiffness_factor");
        assert_eq!((e.line, e.column), (3, 7));
    }

    #[test]
    fn errors_toml_locates_itself_are_left_alone() {
        // a plain table's field: toml names its line already
        assert_eq!(located("[chassis]\nmass_kg = \"heavy\"\n"), None);
        // a syntax error
        assert!(toml::from_str::<Car>("[tyres.front\n").is_err());
        assert_eq!(located("[tyres.front\n"), None);
    }
}
