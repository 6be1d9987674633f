//! Reading JSON documents with errors that name the field: a missing field, an unknown field,
//! a string or `NaN` where a number belongs all report the dotted path of the field and, when
//! the field is numeric, its unit and valid range (from the [`FieldSpec`] table).

use crate::error::{ModelError, Result};
use crate::fields::{generic_path, FieldSpec};
use serde::de::DeserializeOwned;
use std::path::Path;

/// Parses `text` as a `T`; `source_name` (usually the file name) prefixes every message.
pub fn parse_json<T: DeserializeOwned>(
    text: &str,
    source_name: &str,
    specs: &[FieldSpec],
) -> Result<T> {
    let mut de = serde_json::Deserializer::from_str(text);
    let value: T = serde_path_to_error::deserialize(&mut de).map_err(|e| ModelError::Parse {
        source_name: source_name.to_string(),
        message: describe(&e, text, specs),
    })?;
    de.end().map_err(|e| ModelError::Parse {
        source_name: source_name.to_string(),
        message: format!("trailing characters after the document ({e})"),
    })?;
    Ok(value)
}

/// Reads and parses a JSON file.
pub fn load_json<T: DeserializeOwned>(path: &Path, specs: &[FieldSpec]) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
        path: path.display().to_string(),
        message: format!("cannot read: {e}"),
    })?;
    parse_json(&text, &path.display().to_string(), specs)
}

fn describe(
    err: &serde_path_to_error::Error<serde_json::Error>,
    text: &str,
    specs: &[FieldSpec],
) -> String {
    use serde_json::error::Category;
    let inner = err.inner();
    let mut path = err.path().to_string();
    if path == "." {
        path.clear();
    }
    // serde_json appends " at line L column C"; keep the core and re-attach the position.
    let full = inner.to_string();
    let core = full
        .rsplit_once(" at line ")
        .map(|(c, _)| c.to_string())
        .unwrap_or(full.clone());
    let mut field = path.clone();
    let (value, reason) = if let Some(name) = between(&core, "missing field `", "`") {
        field = join(&path, name);
        ("(missing)".to_string(), "the field is required".to_string())
    } else if let Some(name) = between(&core, "unknown field `", "`") {
        if !path.ends_with(name) {
            field = join(&path, name);
        }
        let expected = core.split_once(", expected ").map(|x| x.1).unwrap_or("");
        (
            name.to_string(),
            format!("unknown field (expected {expected})"),
        )
    } else if let Some(rest) = core
        .strip_prefix("invalid type: ")
        .or_else(|| core.strip_prefix("invalid value: "))
    {
        let (got, expected) = rest.split_once(", expected ").unwrap_or((rest, "?"));
        (got.to_string(), format!("expected {expected}"))
    } else if inner.classify() == Category::Syntax {
        let token = token_at(text, inner.line(), inner.column());
        let hint = if token
            .trim_start_matches(['-', '+'])
            .starts_with(['N', 'I', 'n', 'i'])
        {
            "JSON has no NaN or Infinity: write a finite number"
        } else {
            "expected a quoted option name or a JSON value of the field's type"
        };
        (token, format!("{core} ({hint})"))
    } else {
        ("?".to_string(), core.clone())
    };
    let field_shown = if field.is_empty() {
        "(document)"
    } else {
        &field
    };
    let mut message = format!("{field_shown} = {value} is invalid: {reason}");
    if let Some(spec) = specs.iter().find(|s| s.path == generic_path(&field)) {
        message = format!(
            "{field_shown} = {value} [{}] is invalid: {reason}; valid range {}",
            spec.unit, spec.bound
        );
    }
    if inner.line() > 0 {
        message.push_str(&format!(
            " (line {}, column {})",
            inner.line(),
            inner.column()
        ));
    }
    message
}

fn between<'a>(s: &'a str, start: &str, end: &str) -> Option<&'a str> {
    let rest = s.strip_prefix(start)?;
    rest.split(end).next()
}

/// The token of the JSON text at (line, column), both 1-based, up to the next delimiter.
fn token_at(text: &str, line: usize, column: usize) -> String {
    let Some(l) = text.lines().nth(line.saturating_sub(1)) else {
        return "?".into();
    };
    let start = column.saturating_sub(1).min(l.len());
    let start = (0..=start)
        .rev()
        .find(|&i| l.is_char_boundary(i))
        .unwrap_or(0);
    let tok: String = l[start..]
        .chars()
        .take_while(|c| !matches!(c, ',' | '}' | ']' | '\n'))
        .collect();
    let tok = tok.trim();
    if tok.is_empty() {
        "?".into()
    } else {
        tok.chars().take(40).collect()
    }
}

fn join(parent: &str, name: &str) -> String {
    if parent.is_empty() {
        name.to_string()
    } else {
        format!("{parent}.{name}")
    }
}
