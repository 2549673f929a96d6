//! A drill file as the CLI reads one (params.py `load`): a TOML document with one table per
//! parameter (`value`, `provenance`, `note`), or a `base` set and the values that differ. In the
//! browser a file stands alone: its base must be a built-in set (the CLI also takes a file
//! beside it). The schema's messages are pydantic's, as the CLI words them.

use crate::convert::convert;
use crate::drill::{Drill, Entry};
use crate::error::{Raw, TextError};
use crate::names::resolve;
use crate::pyfmt::{float_repr, str_repr};
use rockdrill_core::SPECS;
use toml::{Table, Value};

pub const PROVENANCE: [&str; 6] = ["paper", "paper-text", "assumed", "calibrated", "derived", "user"];

/// The built-in sets: (name, TOML text), as the package ships them.
pub type Builtins<'a> = &'a [(String, String)];

/// Reads a built-in set by name.
pub fn builtin(name: &str, builtins: Builtins) -> Result<Drill, TextError> {
    read_named(name, builtins, &[])
}

/// Reads the file `file_name` holding `text`.
pub fn read(text: &str, file_name: &str, builtins: Builtins) -> Result<Drill, TextError> {
    let stem = file_name.rsplit(['/', '\\']).next().unwrap_or(file_name);
    let stem = stem.strip_suffix(".toml").unwrap_or(stem);
    parse(text, file_name, stem, builtins, &[])
}

fn read_named(name: &str, builtins: Builtins, chain: &[String]) -> Result<Drill, TextError> {
    let Some((_, text)) = builtins.iter().find(|(n, _)| n == name) else {
        let names = builtins.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(", ");
        return Err(TextError::new("parameter set", Raw::Text(name.into()), format!("is not a built-in set ({names}); the page opens a drill file with 'Open'"), None));
    };
    parse(text, &format!("built-in '{name}'"), name, builtins, chain)
}

pub fn value_repr(v: &Value) -> String {
    match v {
        Value::String(s) => str_repr(s),
        Value::Integer(i) => i.to_string(),
        Value::Float(x) => float_repr(*x),
        Value::Boolean(b) => if *b { "True" } else { "False" }.into(),
        Value::Datetime(d) => d.to_string(),
        Value::Array(a) => format!("[{}]", a.iter().map(value_repr).collect::<Vec<_>>().join(", ")),
        Value::Table(t) => format!("{{{}}}", t.iter().map(|(k, v)| format!("{}: {}", str_repr(k), value_repr(v))).collect::<Vec<_>>().join(", ")),
    }
}

fn raw_of(v: &Value) -> Raw {
    match v {
        Value::String(s) => Raw::Text(s.clone()),
        Value::Integer(i) => Raw::Int(*i),
        Value::Float(x) => Raw::Float(*x),
        Value::Boolean(b) => Raw::Bool(*b),
        other => Raw::Other(value_repr(other)),
    }
}

enum Kind {
    Str,
    Dict,
    Anything,
    Provenance,
}

/// The first key pydantic would complain of, as the CLI reports it: an unknown key first,
/// then the fields in their order (a missing one, a wrong type).
fn schema(doc: &Table, fields: &[(&str, Kind, bool)], prefix: &str, source: &str) -> Result<(), TextError> {
    let err = |key: &str, value: Raw, rule: &str| Err(TextError::new(&format!("{prefix}{key}"), value, rule, Some(source)));
    if let Some((k, v)) = doc.iter().find(|(k, _)| !fields.iter().any(|f| f.0 == k.as_str())) {
        return err(k, raw_of(v), "Extra inputs are not permitted");
    }
    for (key, kind, required) in fields {
        let Some(v) = doc.get(*key) else {
            if *required {
                return err(key, Raw::Nothing, "Field required");
            }
            continue;
        };
        match kind {
            Kind::Str if !v.is_str() => return err(key, raw_of(v), "Input should be a valid string"),
            Kind::Dict if !v.is_table() => return err(key, raw_of(v), "Input should be a valid dictionary"),
            Kind::Provenance if !v.as_str().is_some_and(|p| PROVENANCE.contains(&p)) => {
                let quoted: Vec<String> = PROVENANCE.iter().map(|p| format!("'{p}'")).collect();
                let rule = format!("Input should be {} or {}", quoted[..quoted.len() - 1].join(", "), quoted[quoted.len() - 1]);
                return err(key, raw_of(v), &rule);
            }
            _ => {}
        }
    }
    Ok(())
}

fn string_at<'t>(doc: &'t Table, key: &str) -> Option<&'t str> {
    doc.get(key).and_then(Value::as_str)
}

/// Where a TOML error is, as tomllib says it: " (at line 3, column 5)".
fn position(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    let Some(at) = span.map(|s| s.start.min(text.len())) else { return String::new() };
    let Some(before) = text.get(..at) else { return String::new() };
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().unwrap_or("").chars().count() + 1;
    format!(" (at line {line}, column {column})")
}

fn parse(text: &str, source: &str, default_name: &str, builtins: Builtins, chain: &[String]) -> Result<Drill, TextError> {
    if chain.iter().any(|c| c == source) || chain.len() > 16 {
        let path = chain.iter().cloned().chain([source.to_string()]).collect::<Vec<_>>().join(" -> ");
        return Err(TextError::new("base", Raw::Text(default_name.into()), format!("names itself through {path}"), chain.last().map(String::as_str)));
    }
    let doc: Table = text.parse().map_err(|e: toml::de::Error| {
        TextError::new("file", Raw::Text(source.into()), format!("is not valid TOML: {}{}", e.message(), position(text, e.span())), None)
    })?;
    use Kind::*;
    schema(&doc, &[("name", Str, false), ("base", Str, false), ("title", Str, false), ("description", Str, false), ("parameters", Dict, false)], "", source)?;
    let base = match string_at(&doc, "base") {
        None => None,
        Some(b) if builtins.iter().any(|(n, _)| n == b) => {
            let chain: Vec<String> = chain.iter().cloned().chain([source.to_string()]).collect();
            Some(read_named(b, builtins, &chain)?)
        }
        Some(b) => {
            let names = builtins.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(", ");
            return Err(TextError::new("base", Raw::Text(b.into()), format!("must be a built-in set in the browser ({names}): the page reads one file"), Some(source)));
        }
    };
    let mut entries: Vec<Option<Entry>> = match &base {
        Some(b) => b.entries.iter().cloned().map(Some).collect(),
        None => vec![None; SPECS.len()],
    };
    let empty = Table::new();
    let parameters = doc.get("parameters").and_then(Value::as_table).unwrap_or(&empty);
    let mut given: Vec<(&str, &str)> = Vec::new();
    for (key, item) in parameters {
        let raw_value = match item {
            Value::Table(t) => t.get("value").map(raw_of).unwrap_or(Raw::Nothing),
            v => raw_of(v),
        };
        let name = resolve(key, Some(source), Some(&raw_value))?;
        if let Some((_, first)) = given.iter().find(|(n, _)| *n == name) {
            return Err(TextError::new(key, raw_value, format!("given twice (also as {first})"), Some(source)));
        }
        given.push((name, key));
        let i = SPECS.iter().position(|s| s.name == name).expect("a declared name");
        let (provenance, note) = match item {
            Value::Table(t) => {
                schema(t, &[("value", Anything, true), ("provenance", Provenance, true), ("note", Str, false)], &format!("parameters.{key}."), source)?;
                (string_at(t, "provenance").unwrap_or_default().to_string(), string_at(t, "note").unwrap_or_default().to_string())
            }
            _ => ("user".to_string(), base.as_ref().map(|b| format!("changed from {}", b.entries[i].given)).unwrap_or_default()),
        };
        let value = convert(key, &raw_value, Some(source))?;
        entries[i] = Some(Entry { value, provenance, note, given: raw_value.text() });
    }
    let missing: Vec<&str> = SPECS.iter().zip(&entries).filter(|(_, e)| e.is_none()).map(|(s, _)| s.name).collect();
    if let Some(first) = missing.first() {
        let more = if missing.len() > 1 { format!(" and {} more", missing.len() - 1) } else { String::new() };
        let listed = missing.iter().take(5).copied().collect::<Vec<_>>().join(", ");
        return Err(TextError::new(first, Raw::Nothing, format!("is missing: every parameter must be given{more} ({listed}), or name a `base` set and give only what differs"), Some(source)));
    }
    let changed = given.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ");
    let drill = Drill {
        name: string_at(&doc, "name").filter(|n| !n.is_empty()).unwrap_or(default_name).to_string(),
        title: match (string_at(&doc, "title"), &base) {
            (Some(t), _) => t.to_string(),
            (None, Some(b)) => format!("{} (changed: {changed})", b.title),
            (None, None) => String::new(),
        },
        description: string_at(&doc, "description").map(str::to_string).or_else(|| base.as_ref().map(|b| b.description.clone())).unwrap_or_default(),
        source: source.to_string(),
        entries: entries.into_iter().map(|e| e.expect("none missing")).collect(),
    };
    drill.check(None)?;
    Ok(drill)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped() -> Vec<(String, String)> {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../python/rockdrill/data");
        let mut sets: Vec<(String, String)> = std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .map(|p| (p.file_stem().unwrap().to_string_lossy().into_owned(), std::fs::read_to_string(&p).unwrap()))
            .collect();
        sets.sort();
        sets
    }

    #[test]
    fn every_shipped_set_reads_and_its_toml_reads_back_the_same() {
        let sets = shipped();
        assert!(sets.iter().any(|(n, _)| n == "reference"));
        for (name, _) in &sets {
            let d = builtin(name, &sets).unwrap();
            let back = read(&d.to_toml(), "exported.toml", &sets).unwrap();
            assert_eq!(back.values(), d.values(), "{name}");
            assert_eq!(back.name, d.name);
        }
    }

    #[test]
    fn a_file_on_a_base_takes_what_differs() {
        let sets = shipped();
        let d = read("base = \"reference\"\n[parameters]\nS_R = \"30.5 mm\"\n", "mine.toml", &sets).unwrap();
        assert_eq!(d.name, "mine");
        let i = SPECS.iter().position(|s| s.name == "return_signal_position_m").unwrap();
        assert_eq!(d.entries[i].value, 30.5e-3);
        assert_eq!(d.entries[i].note, "changed from 28.5 mm");
        let e = read("base = \"mine.toml\"\n", "other.toml", &sets).unwrap_err();
        assert_eq!(e.name, "base");
        let e = read("[parameters.S_R]\nvalue = 3\nprovenance = \"guess\"\n", "bad.toml", &sets).unwrap_err();
        assert_eq!(e.name, "parameters.S_R.provenance");
        let e = read("name = \"x\"\n[parameters\n", "broken.toml", &sets).unwrap_err();
        assert!(e.rule.starts_with("is not valid TOML") && e.rule.contains("line 2"), "{}", e.rule);
    }
}
