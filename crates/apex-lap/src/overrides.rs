//! Parameters addressed by dotted paths (`car.battery.capacity_ah`).
//!
//! Manifests change a parameter by naming its path; the car, the solver
//! options and every ensemble axis are nested TOML tables, so one set of
//! path functions serves them all. [`apply_overrides`] is the strict merge a
//! runner uses to lay a case's car overrides over the default car: a path
//! that does not exist in the default is an error naming it, and so is a
//! value of the wrong type.

use toml::{Table, Value};

use crate::LapError;

/// Splits `a.b.c` into its segments; every segment must be non-empty.
pub fn split_path(path: &str) -> Result<Vec<&str>, String> {
    let parts: Vec<&str> = path.split('.').map(str::trim).collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!(
            "`{path}` is not a parameter path: expected names separated by dots, such as `car.battery.capacity_ah`"
        ));
    }
    Ok(parts)
}

/// Sets `value` at `path` in `table`, creating the intermediate tables.
/// Fails if an intermediate exists and is not a table.
pub fn set_path(table: &mut Table, path: &[&str], value: Value) -> Result<(), String> {
    let Some((last, init)) = path.split_last() else {
        return Err("empty parameter path".to_string());
    };
    let mut t = table;
    for (i, seg) in init.iter().enumerate() {
        let entry = t
            .entry(seg.to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        t = match entry {
            Value::Table(inner) => inner,
            other => {
                return Err(format!(
                    "`{}` is a {}, not a table of parameters",
                    path[..=i].join("."),
                    other.type_str()
                ));
            }
        };
    }
    t.insert(last.to_string(), value);
    Ok(())
}

/// The value at `path`, if any.
pub fn get_path<'a>(table: &'a Table, path: &[&str]) -> Option<&'a Value> {
    let (last, init) = path.split_last()?;
    let mut t = table;
    for seg in init {
        t = t.get(*seg)?.as_table()?;
    }
    t.get(*last)
}

/// Every leaf of a nested table as (path, value); arrays are leaves. The
/// order is the table's (sorted by key).
pub fn flatten(table: &Table) -> Vec<(Vec<String>, Value)> {
    let mut out = Vec::new();
    flatten_into(table, &mut Vec::new(), &mut out);
    out
}

fn flatten_into(table: &Table, prefix: &mut Vec<String>, out: &mut Vec<(Vec<String>, Value)>) {
    for (k, v) in table {
        prefix.push(k.clone());
        match v {
            Value::Table(t) if !t.is_empty() => flatten_into(t, prefix, out),
            other => out.push((prefix.clone(), other.clone())),
        }
        prefix.pop();
    }
}

/// Deep-merges `overrides` into `base`, strictly: every key of `overrides`
/// must exist in `base` with a value of the same type (an integer is
/// accepted for a float and stored as a float, an integral float for an
/// integer). `prefix` (e.g. `car`) is prepended to the paths in errors.
///
/// A table whose `type` key (a `typetag` variant such as `motor.type =
/// "ConstantEfficiency"`) differs from the base's replaces the base table
/// whole, since the fields of one variant mean nothing to another: the
/// fields the override does not give take the new variant's defaults.
pub fn apply_overrides(base: &mut Table, overrides: &Table, prefix: &str) -> Result<(), LapError> {
    for (key, value) in overrides {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        let Some(slot) = base.get_mut(key) else {
            let known: Vec<&str> = base.keys().map(String::as_str).collect();
            return Err(LapError::invalid(
                path,
                format!("no such parameter; expected one of: {}", known.join(", ")),
            ));
        };
        match (slot, value) {
            (Value::Table(b), Value::Table(o)) => {
                let changes_variant = o
                    .get("type")
                    .is_some_and(|t| b.get("type").is_some_and(|bt| bt != t));
                if changes_variant {
                    *b = o.clone();
                } else {
                    apply_overrides(b, o, &path)?;
                }
            }
            (Value::Table(b), other) => {
                let known: Vec<&str> = b.keys().map(String::as_str).collect();
                return Err(LapError::invalid(
                    path,
                    format!(
                        "expected a table of parameters ({}), got a {}",
                        known.join(", "),
                        other.type_str()
                    ),
                ));
            }
            (slot, value) => *slot = coerce(slot, value, &path)?,
        }
    }
    Ok(())
}

fn coerce(base: &Value, value: &Value, path: &str) -> Result<Value, LapError> {
    match (base, value) {
        (Value::Float(_), Value::Integer(i)) => Ok(Value::Float(*i as f64)),
        (Value::Integer(_), Value::Float(f)) => {
            if f.fract() == 0.0 && f.abs() < 9.0e15 {
                Ok(Value::Integer(*f as i64))
            } else {
                Err(LapError::invalid(
                    path,
                    format!("expected an integer, got {f}"),
                ))
            }
        }
        (b, v) if std::mem::discriminant(b) == std::mem::discriminant(v) => Ok(v.clone()),
        (b, v) => Err(LapError::invalid(
            path,
            format!("expected a {}, got a {} ({v})", b.type_str(), v.type_str()),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn car() -> Table {
        toml::from_str(
            r#"
            [chassis]
            mass_kg = 1050.0
            [battery]
            type = "Shepherd"
            capacity_ah = 10.0
            [motor]
            type = "DqPms"
            pole_pairs = 6
            "#,
        )
        .unwrap()
    }

    #[test]
    fn paths_set_and_get() {
        let mut t = Table::new();
        set_path(&mut t, &["battery", "capacity_ah"], Value::Float(20.0)).unwrap();
        assert_eq!(
            get_path(&t, &["battery", "capacity_ah"]),
            Some(&Value::Float(20.0))
        );
        assert!(set_path(&mut t, &["battery", "capacity_ah", "x"], Value::Float(1.0)).is_err());
        assert!(split_path("car..x").is_err());
        assert_eq!(split_path("car.x").unwrap(), ["car", "x"]);
    }

    #[test]
    fn flatten_gives_leaf_paths() {
        let leaves = flatten(&car());
        let paths: Vec<String> = leaves.iter().map(|(p, _)| p.join(".")).collect();
        assert_eq!(
            paths,
            [
                "battery.capacity_ah",
                "battery.type",
                "chassis.mass_kg",
                "motor.pole_pairs",
                "motor.type"
            ]
        );
    }

    #[test]
    fn strict_merge_changes_existing_values_only() {
        let mut base = car();
        let o: Table = toml::from_str("battery.capacity_ah = 20\nmotor.pole_pairs = 4.0").unwrap();
        apply_overrides(&mut base, &o, "car").unwrap();
        assert_eq!(
            get_path(&base, &["battery", "capacity_ah"]),
            Some(&Value::Float(20.0))
        );
        assert_eq!(
            get_path(&base, &["motor", "pole_pairs"]),
            Some(&Value::Integer(4))
        );

        let o: Table = toml::from_str("battery.capacity_ahh = 20").unwrap();
        let e = apply_overrides(&mut car(), &o, "car")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("car.battery.capacity_ahh: no such parameter"),
            "{e}"
        );
        assert!(e.contains("capacity_ah"), "{e}");

        let o: Table = toml::from_str("chassis.mass_kg = \"heavy\"").unwrap();
        let e = apply_overrides(&mut car(), &o, "car")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("car.chassis.mass_kg: expected a float, got a string"),
            "{e}"
        );

        let o: Table = toml::from_str("motor.pole_pairs = 4.5").unwrap();
        let e = apply_overrides(&mut car(), &o, "car")
            .unwrap_err()
            .to_string();
        assert!(e.contains("expected an integer"), "{e}");

        let o: Table = toml::from_str("chassis = 3").unwrap();
        let e = apply_overrides(&mut car(), &o, "car")
            .unwrap_err()
            .to_string();
        assert!(e.contains("car.chassis: expected a table"), "{e}");
    }

    #[test]
    fn a_new_variant_replaces_the_table() {
        let mut base = car();
        let o: Table =
            toml::from_str("motor = { type = \"ConstantEfficiency\", efficiency = 0.95 }").unwrap();
        apply_overrides(&mut base, &o, "car").unwrap();
        let motor = base["motor"].as_table().unwrap();
        assert_eq!(motor.len(), 2);
        assert_eq!(motor["efficiency"], Value::Float(0.95));
        // Same variant: merged field by field.
        let mut base = car();
        let o: Table = toml::from_str("motor = { type = \"DqPms\", pole_pairs = 8 }").unwrap();
        apply_overrides(&mut base, &o, "car").unwrap();
        assert_eq!(base["motor"]["pole_pairs"], Value::Integer(8));
    }
}
