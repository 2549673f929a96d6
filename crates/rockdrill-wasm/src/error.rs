//! The CLI's one-line message for a bad parameter, option or file (Python's `ParameterError`):
//! `NAME = VALUE (in SOURCE): RULE`, the value as Python's `repr` shows what was given.

use crate::pyfmt::{float_repr, str_repr};
use std::fmt;

/// A value as given: typed text, or a value a drill file holds.
#[derive(Debug, Clone, PartialEq)]
pub enum Raw {
    Text(String),
    Int(i64),
    Float(f64),
    Bool(bool),
    /// Nothing given (a missing parameter or key).
    Nothing,
    /// Anything else a file may hold (a table, an array, a date), as Python would show it.
    Other(String),
}

impl Raw {
    /// As Python's `repr` (the message's value).
    pub fn repr(&self) -> String {
        match self {
            Raw::Text(s) => str_repr(s),
            Raw::Int(i) => i.to_string(),
            Raw::Float(x) => float_repr(*x),
            Raw::Bool(b) => if *b { "True" } else { "False" }.into(),
            Raw::Nothing => "None".into(),
            Raw::Other(s) => s.clone(),
        }
    }

    /// As Python's `str` (how a set records what was given).
    pub fn text(&self) -> String {
        match self {
            Raw::Text(s) => s.clone(),
            other => other.repr(),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct TextError {
    pub name: String,
    pub value: Raw,
    pub rule: String,
    pub source: Option<String>,
}

impl TextError {
    pub fn new(name: &str, value: Raw, rule: impl Into<String>, source: Option<&str>) -> Self {
        TextError { name: name.to_string(), value, rule: rule.into(), source: source.filter(|s| !s.is_empty()).map(str::to_string) }
    }
}

/// Python's `_short`: a long value (a whole table, say) is cut.
fn short(text: String, limit: usize) -> String {
    let n = text.chars().count();
    if n <= limit {
        return text;
    }
    let head: String = text.chars().take(limit - 40).collect();
    format!("{head}... ({n} characters)")
}

impl fmt::Display for TextError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let place = self.source.as_ref().map(|s| format!(" (in {s})")).unwrap_or_default();
        let text = format!("{} = {}{place}: {}", self.name, short(self.value.repr(), 240), self.rule);
        // one line, whatever the user typed
        f.write_str(&text.replace('\r', "\\r").replace('\n', "\\n"))
    }
}
