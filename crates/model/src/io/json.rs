//! Reading JSON documents with errors that say in plain words what is wrong and where: a
//! missing field, an unknown field (with "did you mean …" for a typo), a string or `NaN` where a
//! number belongs (with the field's unit and valid range from the [`FieldSpec`] table), an
//! unknown option value, a truncated or malformed document, or a document of another kind
//! ([`DocumentKind`]) given in the wrong place.

use crate::document_kind::{mismatch, DocumentKind};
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
        message: format!("cannot read: {}", crate::error::io_reason(&e)),
    })?;
    parse_json(&text, &path.display().to_string(), specs)
}

fn describe(
    err: &serde_path_to_error::Error<serde_json::Error>,
    text: &str,
    specs: &[FieldSpec],
) -> String {
    let inner = err.inner();
    // serde_path_to_error writes "?" for the segments it could not name (inside a document
    // that ends early, for instance): keep only the named part.
    let path: String = err
        .path()
        .to_string()
        .split('.')
        .take_while(|seg| *seg != "?" && !seg.is_empty())
        .collect::<Vec<_>>()
        .join(".");
    // serde_json appends " at line L column C"; keep the core and re-attach the position.
    let full = inner.to_string();
    let core = full
        .rsplit_once(" at line ")
        .map(|(c, _)| c.to_string())
        .unwrap_or(full.clone());
    if text.trim().is_empty() {
        return "the file is empty: expected a JSON object {…}".into();
    }
    if let Ok(v) = serde_json::from_str::<serde_json::Value>(text) {
        if !v.is_object() {
            let what = match v {
                serde_json::Value::Array(_) => "a list […]",
                serde_json::Value::String(_) => "a string",
                serde_json::Value::Number(_) => "a number",
                _ => "not an object",
            };
            return format!("the document is {what}: expected a JSON object {{…}}");
        }
    }
    let d = Describer {
        path,
        core,
        text,
        specs,
        line: inner.line(),
        column: inner.column(),
    };
    let message = match d.message(inner.classify()) {
        Message::Whole(m) => return m,
        Message::AtPosition(m) => m,
    };
    let position = if inner.line() > 0 {
        format!(" (line {}, column {})", inner.line(), inner.column())
    } else {
        String::new()
    };
    format!("{message}{position}")
}

/// A refusal's text, with or without the position of the error appended.
enum Message {
    /// Complete as it is (a document of another kind).
    Whole(String),
    /// Followed by " (line L, column C)".
    AtPosition(String),
}

/// What [`describe`] knows about one error: the field path, serde's message without its
/// position, the document and the field table.
struct Describer<'a> {
    path: String,
    core: String,
    text: &'a str,
    specs: &'a [FieldSpec],
    line: usize,
    column: usize,
}

impl Describer<'_> {
    fn spec(&self, field: &str) -> Option<&FieldSpec> {
        self.specs.iter().find(|s| s.path == generic_path(field))
    }

    fn range(&self, field: &str) -> String {
        self.spec(field)
            .map(|s| format!("; valid range {}", s.bound))
            .unwrap_or_default()
    }

    fn unit(&self, field: &str) -> String {
        self.spec(field)
            .map(|s| format!(" [{}]", s.unit))
            .unwrap_or_default()
    }

    fn inside(&self) -> String {
        if self.path.is_empty() {
            "at the top level".to_string()
        } else {
            format!("inside `{}`", self.path)
        }
    }

    /// A document of another kind (a bridge configuration given as a study, ...) is named for
    /// what it is instead of a complaint about its first field.
    fn wrong_kind(&self, expected: Option<DocumentKind>) -> Option<String> {
        let expected = expected?;
        let value = serde_json::from_str::<serde_json::Value>(self.text).ok()?;
        let found = DocumentKind::of_value(&value)?;
        (found != expected).then(|| mismatch(found, expected))
    }

    fn message(&self, category: serde_json::error::Category) -> Message {
        use serde_json::error::Category;
        let core = self.core.as_str();
        if let Some(name) = between(core, "missing field `", "`") {
            self.missing(name)
        } else if let Some(name) = between(core, "unknown field `", "`") {
            self.unknown(name)
        } else if let Some(rest) = core.strip_prefix("unknown variant `") {
            Message::AtPosition(self.unknown_variant(rest))
        } else if let Some(rest) = core
            .strip_prefix("invalid type: ")
            .or_else(|| core.strip_prefix("invalid value: "))
        {
            Message::AtPosition(self.invalid(rest))
        } else if core == "recursion limit exceeded" {
            Message::AtPosition(self.too_deep())
        } else if category == Category::Eof {
            Message::AtPosition(format!(
                "the JSON document ends too early {} (is the file truncated?): {core}",
                self.inside()
            ))
        } else if category == Category::Syntax {
            Message::AtPosition(self.syntax())
        } else if self.path.is_empty() {
            Message::AtPosition(core.to_string())
        } else {
            Message::AtPosition(format!("{} is invalid: {core}", self.path))
        }
    }

    fn missing(&self, name: &str) -> Message {
        let field = join(&self.path, name);
        if self.path.is_empty() {
            if let Some(m) = self.wrong_kind(DocumentKind::of_field_names(&[name])) {
                return Message::Whole(m);
            }
        }
        Message::AtPosition(format!(
            "{field}{} is missing: the field is required{}",
            self.unit(&field),
            self.range(&field)
        ))
    }

    fn unknown(&self, name: &str) -> Message {
        let path = &self.path;
        let field = if path.ends_with(name) {
            path.clone()
        } else {
            join(path, name)
        };
        let known = backticked(
            self.core
                .split_once(", expected ")
                .map(|x| x.1)
                .unwrap_or(""),
        );
        let parent = field.rsplit_once('.').map(|x| x.0).unwrap_or("");
        if parent.is_empty() {
            if let Some(m) = self.wrong_kind(DocumentKind::of_field_names(&known)) {
                return Message::Whole(m);
            }
        }
        let hint = match closest(name, &known) {
            Some(k) => format!(": did you mean `{k}`?"),
            None => String::new(),
        };
        let list = match known.len() {
            0 => "this object takes no fields".to_string(),
            _ => format!(
                "known fields{}: {}",
                if parent.is_empty() {
                    String::new()
                } else {
                    format!(" of `{parent}`")
                },
                known
                    .iter()
                    .map(|k| format!("`{k}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        };
        Message::AtPosition(format!("{field} is an unknown field{hint} ({list})"))
    }

    fn unknown_variant(&self, rest: &str) -> String {
        let (got, expected) = rest.split_once("`, expected ").unwrap_or((rest, ""));
        let options = backticked(expected);
        let hint = match closest(got, &options) {
            Some(k) => format!("did you mean `{k}`? "),
            None => String::new(),
        };
        format!(
            "{} = \"{got}\" is not a known value: {hint}expected {expected}",
            self.path
        )
    }

    fn invalid(&self, rest: &str) -> String {
        let (got, expected) = rest.split_once(", expected ").unwrap_or((rest, "?"));
        let field = if self.path.is_empty() {
            "(document)"
        } else {
            &self.path
        };
        let number = got.starts_with("floating point") || got.starts_with("integer");
        match self.spec(field) {
            // A number of the wrong kind (negative or fractional for a count): its range says it.
            Some(s) if number => format!(
                "{field} = {} [{}] is invalid: valid range {}",
                plain_value(got),
                s.unit,
                s.bound
            ),
            // A number for a count without a table entry: its type is its range.
            None if number && plain_type(expected).starts_with("a whole number") => format!(
                "{field} = {}{} is invalid: valid range {}",
                plain_value(got),
                self.unit(field),
                plain_type(expected)
            ),
            _ => format!(
                "{field} = {}{} is invalid: expected {}{}",
                plain_value(got),
                self.unit(field),
                plain_type(expected),
                self.range(field)
            ),
        }
    }

    /// The lists nested inside a field: name the field, not the 128 indices.
    fn too_deep(&self) -> String {
        let mut field = self.path.as_str();
        while let Some(stripped) = field.strip_suffix(']').and_then(|f| f.rsplit_once('[')) {
            field = stripped.0;
        }
        let field = if field.is_empty() {
            "(document)"
        } else {
            field
        };
        let expected = match self.spec(field) {
            Some(s) => format!("expected a number; valid range {}", s.bound),
            None => "expected a value of the field's type".into(),
        };
        format!(
            "{field}{} is invalid: it is nested more than 128 levels deep: {expected}",
            self.unit(field)
        )
    }

    fn syntax(&self) -> String {
        let path = &self.path;
        let token = token_at(self.text, self.line, self.column);
        let bare = token.trim_start_matches(['-', '+']);
        if !path.is_empty() && (bare.starts_with("NaN") || bare.starts_with("Infinity")) {
            let what = match self.spec(path) {
                Some(s) => format!("write a finite number; valid range {}", s.bound),
                None => "expected a value of the field's type".into(),
            };
            format!(
                "{path} = {token}{} is invalid: JSON has no NaN or Infinity: {what}",
                self.unit(path)
            )
        } else if let Some(value) = value_at_path(self.text, path) {
            // A well-formed value of the wrong shape given to an option field (an enum:
            // `"given"`, or `{"polynomial": {…}}`), which serde_json reports as a syntax error.
            format!(
                "{path} = {value} is invalid: expected one of the field's options, a name in \
                 quotes or an object {{\"name\": {{…}}}} (see the configuration reference)"
            )
        } else if !path.is_empty() && nested_too_deep(self.text, self.line, self.column) {
            format!(
                "{path} is invalid: it is nested more than 128 levels deep: expected one of the \
                 field's options"
            )
        } else {
            format!(
                "malformed JSON {} near `{}`: {}",
                self.inside(),
                line_excerpt(self.text, self.line, self.column),
                self.core
            )
        }
    }
}

/// serde's description of a value ("string \"wide\"", "floating point `1.5`") as written in
/// JSON.
fn plain_value(got: &str) -> String {
    if let Some(s) = got.strip_prefix("string ") {
        return s.to_string();
    }
    if let Some(v) = between(got, "floating point `", "`")
        .or_else(|| between(got, "integer `", "`"))
        .or_else(|| between(got, "boolean `", "`"))
    {
        return v.to_string();
    }
    match got {
        "map" => "an object {…}".into(),
        "sequence" => "a list […]".into(),
        "unit value" | "null" => "null".into(),
        other => other.to_string(),
    }
}

/// serde's expected type in words.
fn plain_type(expected: &str) -> String {
    match expected {
        "f64" | "f32" => "a number".into(),
        "usize" | "u64" | "u32" | "u16" | "u8" => "a whole number ≥ 0".into(),
        "i64" | "i32" => "a whole number".into(),
        "a sequence" => "a list […]".into(),
        "a boolean" => "true or false".into(),
        e if e.starts_with("struct ") || e == "a map" => "an object {…}".into(),
        e if e.starts_with("internally tagged enum") => "an object with a `type` field".into(),
        e => e.to_string(),
    }
}

/// The names between backticks in serde's "expected one of `a`, `b`" lists.
fn backticked(s: &str) -> Vec<&str> {
    s.split('`').skip(1).step_by(2).collect()
}

/// The known name closest to `name` by edit distance, if it is close enough to be a typo.
fn closest<'a>(name: &str, known: &[&'a str]) -> Option<&'a str> {
    let lower = name.to_lowercase();
    known
        .iter()
        .map(|k| (edit_distance(&lower, k), *k))
        .filter(|(d, k)| *d <= (k.chars().count() / 3).max(2))
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k)
}

/// Levenshtein distance (insertions, deletions, substitutions), on characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (diagonal + usize::from(ca != *cb))
                .min(row[j] + 1)
                .min(above + 1);
            diagonal = above;
        }
    }
    row[b.len()]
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

/// The value at a dotted path (`clusters[0].law`) of a well-formed document, compact.
fn value_at_path(text: &str, path: &str) -> Option<String> {
    if path.is_empty() {
        return None;
    }
    let doc: serde_json::Value = serde_json::from_str(text).ok()?;
    let pointer: String = path
        .replace('[', ".")
        .replace(']', "")
        .split('.')
        .map(|seg| format!("/{}", seg.replace('~', "~0").replace('/', "~1")))
        .collect();
    Some(shorten(doc.pointer(&pointer)?.to_string()))
}

/// A value's text, cut to 40 characters.
fn shorten(shown: String) -> String {
    if shown.chars().count() > 40 {
        shown.chars().take(39).collect::<String>() + "…"
    } else {
        shown
    }
}

/// Whether the JSON value at (line, column), both 1-based, is nested deeper than serde_json's
/// recursion limit (lists of lists … given where an option belongs).
fn nested_too_deep(text: &str, line: usize, column: usize) -> bool {
    let Some(line_start) = line.checked_sub(1).map(|n| {
        text.split_inclusive('\n')
            .take(n)
            .map(str::len)
            .sum::<usize>()
    }) else {
        return false;
    };
    let Some(l) = text[line_start..].lines().next() else {
        return false;
    };
    let mut col = column.saturating_sub(1).min(l.len());
    while !l.is_char_boundary(col) {
        col -= 1;
    }
    let mut values = serde_json::Deserializer::from_str(&text[line_start + col..])
        .into_iter::<serde_json::Value>();
    matches!(values.next(), Some(Err(e)) if e.to_string().starts_with("recursion limit exceeded"))
}

/// Up to 40 characters of line `line` (1-based) ending at `column`, trimmed.
fn line_excerpt(text: &str, line: usize, column: usize) -> String {
    let Some(l) = text.lines().nth(line.saturating_sub(1)) else {
        return String::new();
    };
    let chars: Vec<char> = l.chars().collect();
    let end = column.min(chars.len());
    let start = end.saturating_sub(40);
    chars[start..end]
        .iter()
        .collect::<String>()
        .trim()
        .to_string()
}

fn join(parent: &str, name: &str) -> String {
    if parent.is_empty() {
        name.to_string()
    } else {
        format!("{parent}.{name}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_counts_single_character_edits() {
        assert_eq!(edit_distance("span_m", "span_m"), 0);
        assert_eq!(edit_distance("spann_m", "span_m"), 1);
        assert_eq!(edit_distance("sapn_m", "span_m"), 2);
        assert_eq!(edit_distance("", "abc"), 3);
    }

    #[test]
    fn a_typo_gets_the_closest_known_name_and_a_stranger_none() {
        let known = ["span_m", "width_m", "area_m2"];
        assert_eq!(closest("spann_m", &known), Some("span_m"));
        assert_eq!(closest("Width_m", &known), Some("width_m"));
        assert_eq!(closest("colour", &known), None);
    }
}
