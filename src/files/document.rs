//! Reading one TOML or JSON document into a type, and errors that point into the text.
//!
//! Owns: the format chosen by extension, deserialisation that keeps the path of the failing
//! field (`serde_path_to_error`), the line of a field in a TOML document (from `toml`'s spans),
//! and [`FileError`], the single message every bad input file produces.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

use crate::core::model::{FieldSeg, InvalidField};

/// A problem with an input file: which file, which field, which line, and what is wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub struct FileError {
    pub path: PathBuf,
    /// Path of the field inside the document, as `subjects[1].gaze`.
    pub field: Option<String>,
    /// 1-based line, where the format gives one.
    pub line: Option<usize>,
    pub problem: String,
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: ", self.path.display())?;
        match (&self.field, self.line) {
            (Some(field), Some(line)) => write!(f, "field {field} (line {line}): ")?,
            (Some(field), None) => write!(f, "field {field}: ")?,
            (None, Some(line)) => write!(f, "line {line}: ")?,
            (None, None) => {}
        }
        f.write_str(&self.problem)
    }
}

impl FileError {
    pub fn whole_file(path: &Path, problem: impl Into<String>) -> Self {
        Self {
            path: path.to_owned(),
            field: None,
            line: None,
            problem: problem.into(),
        }
    }
}

/// The document formats an input file may use, chosen by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Toml,
    Json,
}

impl Format {
    pub fn of(path: &Path) -> Result<Format, FileError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("toml") => Ok(Format::Toml),
            Some("json") => Ok(Format::Json),
            _ => Err(FileError::whole_file(
                path,
                "unknown file type: the name must end in .toml or .json",
            )),
        }
    }
}

/// Read the whole file as UTF-8 text.
pub fn read_text(path: &Path) -> Result<String, FileError> {
    std::fs::read_to_string(path)
        .map_err(|e| FileError::whole_file(path, format!("cannot read the file: {e}")))
}

fn line_of_offset(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// `serde_path_to_error` writes the root as `.`; a missing field is reported on its parent, so
/// name the field itself.
fn field_name(path: &serde_path_to_error::Path, message: &str) -> Option<String> {
    let parent = path.to_string();
    let parent = (parent != ".").then_some(parent);
    let missing = message
        .strip_prefix("missing field `")
        .and_then(|rest| rest.split('`').next());
    match (parent, missing) {
        (Some(p), Some(m)) => Some(format!("{p}.{m}")),
        (None, Some(m)) => Some(m.to_owned()),
        (p, None) => p,
    }
}

/// Deserialise `text` (the content of `path`) as `T`.
pub fn deserialize<T: DeserializeOwned>(
    path: &Path,
    text: &str,
    format: Format,
) -> Result<T, FileError> {
    match format {
        Format::Toml => {
            let de =
                toml::Deserializer::parse(text).map_err(|e| toml_error(path, text, None, &e))?;
            serde_path_to_error::deserialize(de).map_err(|e| {
                let field = field_name(e.path(), e.inner().message());
                toml_error(path, text, field, e.inner())
            })
        }
        Format::Json => {
            let mut de = serde_json::Deserializer::from_str(text);
            let value: T = serde_path_to_error::deserialize(&mut de).map_err(|e| {
                let message = e.inner().to_string();
                let field = field_name(e.path(), &message);
                json_error(path, field, e.inner())
            })?;
            de.end().map_err(|e| json_error(path, None, &e))?;
            Ok(value)
        }
    }
}

fn toml_error(path: &Path, text: &str, field: Option<String>, e: &toml::de::Error) -> FileError {
    FileError {
        path: path.to_owned(),
        field,
        line: e.span().map(|s| line_of_offset(text, s.start)),
        problem: e.message().trim().to_owned(),
    }
}

fn json_error(path: &Path, field: Option<String>, e: &serde_json::Error) -> FileError {
    // serde_json appends " at line L column C" to its messages: keep the message, take the line.
    let message = e.to_string();
    let problem = message
        .rsplit_once(" at line ")
        .map_or(message.as_str(), |(m, _)| m);
    FileError {
        path: path.to_owned(),
        field,
        line: (e.line() > 0).then_some(e.line()),
        problem: problem.to_owned(),
    }
}

/// Turn a validation failure into a [`FileError`], with the field's line in TOML documents.
pub fn locate(path: &Path, text: &str, format: Format, invalid: InvalidField) -> FileError {
    let line = match format {
        Format::Toml => toml_line_of(text, &invalid.field.0),
        Format::Json => None,
    };
    FileError {
        path: path.to_owned(),
        field: Some(invalid.field.to_string()),
        line,
        problem: invalid.problem,
    }
}

/// Line of the deepest existing value along `path` in a TOML document.
fn toml_line_of(text: &str, path: &[FieldSeg]) -> Option<usize> {
    let root = toml::de::DeTable::parse(text).ok()?;
    let (first, rest) = path.split_first()?;
    let FieldSeg::Key(key) = first else {
        return None;
    };
    let mut node = root.get_ref().get(key.as_str())?;
    let mut span = Some(node.span());
    for seg in rest {
        let next = match seg {
            FieldSeg::Key(k) => node.get_ref().get(k.as_str()),
            FieldSeg::Index(i) => node.get_ref().get(*i),
        };
        match next {
            Some(n) => {
                span = Some(n.span());
                node = n;
            }
            None => break,
        }
    }
    span.map(|s| line_of_offset(text, s.start))
}
