//! A drill description as the CLI holds one (params.py `ParameterSet`): every parameter's SI
//! value with where it comes from, changed by name or symbol with the CLI's checks and messages,
//! and written back as the TOML file `rockdrill` loads.

use crate::convert::{convert, display_value, shown};
use crate::error::{Raw, TextError};
use crate::names::{resolve, spec};
use crate::pyfmt::general;
use rockdrill_core::{Model, Params, SPECS};
use serde::Serialize;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Entry {
    pub value: f64,
    pub provenance: String,
    pub note: String,
    /// The value as it was given ("28.5 mm").
    pub given: String,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Drill {
    pub name: String,
    pub title: String,
    pub description: String,
    /// Where it was read from ("built-in 'reference'", a file name).
    pub source: String,
    /// In the order of the core's parameter declarations.
    pub entries: Vec<Entry>,
}

/// How changes were given, which their messages name.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GivenAs<'a> {
    /// The CLI's `--set NAME=VALUE` ("(in --set S_R=100 on built-in 'reference')").
    Set,
    /// A caller named so ("replace" gives "(in replace(S_R=100) on ...)").
    Named(&'a str),
    /// The page's controls: a value's own message names no source (it is shown at its control).
    Controls,
}

impl Drill {
    pub fn values(&self) -> Vec<f64> {
        self.entries.iter().map(|e| e.value).collect()
    }

    pub fn params(&self) -> Result<Params, TextError> {
        Params::from_slice(&self.values()).map_err(|e| self.core_error(e, None))
    }

    /// Ranges and geometry, from the core (params.py `check`): the error names `place`, or the
    /// set's source.
    pub fn check(&self, place: Option<&str>) -> Result<(), TextError> {
        let p = Params::from_slice(&self.values()).map_err(|e| self.core_error(e, place))?;
        Model::new(&p).map(|_| ()).map_err(|e| self.core_error(e, place))
    }

    fn core_error(&self, e: rockdrill_core::ParamError, place: Option<&str>) -> TextError {
        let value = match spec(&e.name) {
            Some(s) => Raw::Text(shown(e.value, s)),
            None => Raw::Float(e.value),
        };
        let source = place.map(str::to_string).unwrap_or_else(|| if self.source.is_empty() { self.name.clone() } else { self.source.clone() });
        TextError::new(&e.name, value, e.rule, Some(&source))
    }

    /// A new drill with some values changed (params.py `with_changes`).
    pub fn with_changes(&self, changes: &[(String, String)], given_as: GivenAs) -> Result<Drill, TextError> {
        let per_value = match given_as {
            GivenAs::Set => Some("--set"),
            GivenAs::Named(n) => Some(n),
            GivenAs::Controls => None,
        };
        let mut out = self.clone();
        let mut given: Vec<(&str, &str)> = Vec::new();
        for (key, text) in changes {
            let raw = Raw::Text(text.clone());
            let name = resolve(key, per_value, Some(&raw))?;
            if let Some((_, first)) = given.iter().find(|(n, _)| *n == name) {
                return Err(TextError::new(key, raw, format!("given twice (also as {first})"), per_value));
            }
            given.push((name, key));
            let value = convert(key, &raw, per_value)?;
            let i = SPECS.iter().position(|s| s.name == name).expect("a declared name");
            let before = &self.entries[i].given;
            out.entries[i] = Entry { value, provenance: "user".into(), note: format!("changed from {before}"), given: text.clone() };
        }
        if changes.is_empty() {
            out.check(None)?;
            return Ok(out);
        }
        let label = changes.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(", ");
        out.name = format!("{}+{label}", self.name);
        let typed = match given_as {
            GivenAs::Set => changes.iter().map(|(k, v)| format!("--set {k}={v}")).collect::<Vec<_>>().join(" "),
            GivenAs::Named(n) => format!("{n}({label})"),
            GivenAs::Controls => label,
        };
        let origin = if self.source.is_empty() { &self.name } else { &self.source };
        out.check(Some(&format!("{typed} on {origin}")))?;
        Ok(out)
    }

    /// The drill as a complete TOML file the CLI loads (params.py `to_toml`, line for line).
    pub fn to_toml(&self) -> String {
        let mut lines: Vec<String> = vec![
            format!("# {}", if self.title.is_empty() { &self.name } else { &self.title }),
            "# Every parameter of the drill, in its display unit (any unit of the same".into(),
            "# kind may be written, e.g. \"3.05 cm\"). A file may instead name `base = \"reference\"` and".into(),
            "# give only the parameters that differ.".into(),
            String::new(),
            format!("name = {}", toml_string(&self.name)),
            format!("title = {}", toml_string(&self.title)),
            format!("description = {}", toml_string(&self.description)),
        ];
        let mut group = "";
        for (s, e) in SPECS.iter().zip(&self.entries) {
            if s.group != group {
                group = s.group;
                lines.push(String::new());
                lines.push(format!("# {} {group}", "-".repeat(64)));
            }
            let symbol = if s.symbol.is_empty() { String::new() } else { format!("{}: ", s.symbol) };
            let value = match s.option(e.value) {
                Some(o) => toml_string(o),
                None if s.display_unit.is_empty() => crate::pyfmt::float_repr(display_value(e.value, s)),
                None => toml_string(&format!("{} {}", general(display_value(e.value, s), 15), s.display_unit)),
            };
            lines.push(format!("# {symbol}{}; {}", s.description, s.rule()));
            lines.push(format!("[parameters.{}]", s.name));
            lines.push(format!("value = {value}"));
            lines.push(format!("provenance = {}", toml_string(&e.provenance)));
            lines.push(format!("note = {}", toml_string(&e.note)));
            lines.push(String::new());
        }
        lines.join("\n")
    }
}

/// A TOML basic string as Python's `json.dumps(text, ensure_ascii=False)` writes it.
fn toml_string(text: &str) -> String {
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            '\u{8}' => out.push_str("\\b"),
            '\u{c}' => out.push_str("\\f"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}
