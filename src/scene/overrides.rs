//! `--set KEY=VALUE`: single scene keys overridden from the command line, and the defaults of
//! partly given nested tables.
//!
//! A scene is read as a TOML document, the overrides are written into it (dotted keys make the
//! tables they need), partly given `[deformation…]` tables are completed from the protocol's
//! defaults key by key, and only then is the document read as a [`Scene`] — so an override gets
//! exactly the checks a key in the file gets, and its errors name the `--set` argument.

use super::SceneError;
use crate::coupling::CouplingParams;
use crate::output::text::{clip, quote};
use std::path::Path;
use std::str::FromStr;
use toml::{Table, Value};

/// One `--set KEY=VALUE`.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The dotted key, e.g. `deformation.dem.damping`.
    pub key: String,
    /// The value: TOML when it parses as a TOML value (`0.2`, `false`, `[0, 50]`, `"a b"`),
    /// else the text as a string (`converged`).
    pub value: Value,
    /// The argument as given.
    pub arg: String,
}

impl FromStr for Override {
    type Err = String;

    fn from_str(arg: &str) -> Result<Self, String> {
        let (key, text) = arg
            .split_once('=')
            .ok_or_else(|| format!("{}: expected KEY=VALUE", quote(arg)))?;
        let key = key.trim();
        if key.is_empty()
            || key
                .split('.')
                .any(|p| p.is_empty() || !p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'))
        {
            return Err(format!(
                "{}: `{}` is not a dotted key (letters, digits, `_`, separated by `.`)",
                quote(arg),
                clip(key)
            ));
        }
        let text = text.trim();
        let value = match toml::from_str::<Table>(&format!("v = {text}")) {
            Ok(mut t) if t.len() == 1 => t.remove("v").expect("one key"),
            _ => Value::String(text.to_string()),
        };
        Ok(Override {
            key: key.to_string(),
            value,
            arg: arg.to_string(),
        })
    }
}

impl std::fmt::Display for Override {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.arg)
    }
}

/// The forms of `[schedule]`: setting a key of one form removes the keys of the others.
const SCHEDULE_FORMS: [&[&str]; 3] = [&["pc"], &["start", "step", "end", "length"], &["events"]];

/// Writes `o` into `doc`, making the tables on its path.
fn apply(doc: &mut Table, o: &Override) -> Result<(), SceneError> {
    let parts: Vec<&str> = o.key.split('.').collect();
    let (last, path) = parts.split_last().expect("a key has a part");
    let mut table = doc;
    for (i, p) in path.iter().enumerate() {
        let entry = table
            .entry(p.to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        table = match entry {
            Value::Table(t) => t,
            other => {
                return Err(SceneError::Override {
                    arg: o.arg.clone(),
                    message: format!(
                        "`{}` is a {}, not a table",
                        parts[..=i].join("."),
                        other.type_str()
                    ),
                })
            }
        };
    }
    if path == ["schedule"] {
        if let Some(form) = SCHEDULE_FORMS.iter().find(|f| f.contains(last)) {
            for other in SCHEDULE_FORMS.iter().filter(|f| *f != form) {
                for k in other.iter() {
                    table.remove(*k);
                }
            }
        }
    }
    table.insert(last.to_string(), o.value.clone());
    Ok(())
}

/// Completes `given` from `defaults` key by key (tables recursively; any other value given
/// replaces the default).
fn fill(given: &mut Table, defaults: Table) {
    for (k, d) in defaults {
        match (given.get_mut(&k), d) {
            (None, d) => {
                given.insert(k, d);
            }
            (Some(Value::Table(g)), Value::Table(d)) => fill(g, d),
            (Some(_), _) => {}
        }
    }
}

/// The scene document of `text` with `overrides` applied and nested defaults filled in.
pub(super) fn document(
    text: &str,
    file: &Path,
    overrides: &[Override],
) -> Result<Table, SceneError> {
    let mut doc: Table = toml::from_str(text).map_err(|e| SceneError::Toml {
        file: file.to_path_buf(),
        message: e.to_string().trim_end().to_string(),
    })?;
    for o in overrides {
        apply(&mut doc, o)?;
    }
    if let Some(Value::Table(d)) = doc.get_mut("deformation") {
        let defaults = Table::try_from(CouplingParams::default())
            .expect("the coupling defaults serialise to TOML");
        fill(d, defaults);
    }
    Ok(doc)
}

/// The override an error at `path` (a dotted key; the message may name a field under it)
/// comes from, if any.
pub(super) fn culprit<'a>(
    overrides: &'a [Override],
    path: &str,
    message: &str,
) -> Option<&'a Override> {
    let under =
        |o: &&Override| path.is_empty() || o.key == path || o.key.starts_with(&format!("{path}."));
    let last = |o: &&Override| {
        let name = o.key.rsplit('.').next().unwrap_or(&o.key);
        message.contains(&format!("`{name}`"))
    };
    overrides
        .iter()
        .rev()
        .find(|o| under(o) && last(o))
        .or_else(|| {
            overrides
                .iter()
                .rev()
                .find(|o| !path.is_empty() && under(o))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn o(s: &str) -> Override {
        s.parse().unwrap()
    }

    #[test]
    fn values_are_toml_or_strings() {
        assert_eq!(o("a.b=0.2").value, Value::Float(0.2));
        assert_eq!(o("trapping=false").value, Value::Boolean(false));
        assert_eq!(o("x=converged").value, Value::String("converged".into()));
        assert_eq!(o("x=\"a b\"").value, Value::String("a b".into()));
        assert_eq!(
            o("x=[0, 50]").value,
            Value::Array(vec![Value::Integer(0), Value::Integer(50)])
        );
        assert!("novalue".parse::<Override>().is_err());
        assert!("a..b=1".parse::<Override>().is_err());
        assert!("=1".parse::<Override>().is_err());
    }

    #[test]
    fn keys_make_their_tables_and_schedule_forms_replace_each_other() {
        let mut doc: Table =
            toml::from_str("packing = 'p'\n[schedule]\nstart = 1\nstep = 0.1\nend = 2\n").unwrap();
        apply(&mut doc, &o("deformation.dem.damping=0.2")).unwrap();
        assert_eq!(doc["deformation"]["dem"]["damping"], Value::Float(0.2));
        apply(&mut doc, &o("schedule.events=true")).unwrap();
        let s = doc["schedule"].as_table().unwrap();
        assert_eq!(s.len(), 1, "{s:?}");
        let e = apply(&mut doc, &o("packing.x=1")).unwrap_err();
        assert!(e.to_string().contains("`packing` is a string"), "{e}");
    }

    #[test]
    fn partly_given_tables_keep_the_other_defaults() {
        let doc = document(
            "[deformation.stabilisation]\ncheck_interval = 50\n",
            Path::new("s"),
            &[],
        )
        .unwrap();
        let d = CouplingParams::default();
        let st = &doc["deformation"]["stabilisation"];
        assert_eq!(st["check_interval"], Value::Integer(50));
        assert_eq!(
            st["unbalanced_tolerance"],
            Value::Float(d.stabilisation.unbalanced_tolerance)
        );
    }
}
