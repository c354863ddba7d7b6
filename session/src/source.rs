//! Reading rule files, and diagnostics as JSON lines.
//!
//! Reading is strict and explicit: a missing file, a directory or a file that is not UTF-8
//! is a [`SourceError`] with a message that says which, never a panic.

use std::path::{Path, PathBuf};

use serde::Serialize;
use tern_grammar::{Diagnostic, Severity};

/// A rule file read into memory.
#[derive(Debug, Clone)]
pub struct SourceText {
    /// The name diagnostics show: the path as given.
    pub name: String,
    pub text: String,
}

/// Why a rule file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    #[error("cannot read `{path}`: no such file")]
    Missing { path: PathBuf },
    #[error("cannot read `{path}`: it is a directory")]
    Directory { path: PathBuf },
    #[error("cannot read `{path}`: it is not UTF-8 text (invalid byte at offset {offset})")]
    NotUtf8 { path: PathBuf, offset: usize },
    #[error("cannot read `{path}`: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    /// A path that names no file of an embedded tree (see [`crate::EmbeddedLoader`]).
    #[error("cannot read `{path}`: {root} has no such file")]
    NotEmbedded { root: String, path: PathBuf },
}

/// Reads a rule file as UTF-8 text.
pub fn read_source(path: &Path) -> Result<SourceText, SourceError> {
    if path.is_dir() {
        return Err(SourceError::Directory { path: path.to_path_buf() });
    }
    let bytes = std::fs::read(path).map_err(|error| match error.kind() {
        std::io::ErrorKind::NotFound => SourceError::Missing { path: path.to_path_buf() },
        std::io::ErrorKind::IsADirectory => SourceError::Directory { path: path.to_path_buf() },
        _ => SourceError::Io { path: path.to_path_buf(), source: error },
    })?;
    let text = String::from_utf8(bytes).map_err(|error| SourceError::NotUtf8 {
        path: path.to_path_buf(),
        offset: error.utf8_error().valid_up_to(),
    })?;
    Ok(SourceText { name: path.display().to_string(), text })
}

/// A diagnostic as one line of JSON: the diagnostic itself plus the file and, for each
/// label, its line and column.
#[derive(Debug, Serialize)]
struct JsonDiagnostic<'a> {
    file: &'a str,
    code: &'a str,
    severity: Severity,
    message: &'a str,
    labels: Vec<JsonLabel<'a>>,
    notes: &'a [String],
    help: Option<&'a str>,
}

#[derive(Debug, Serialize)]
struct JsonLabel<'a> {
    start: usize,
    end: usize,
    line: usize,
    column: usize,
    message: &'a str,
    primary: bool,
}

/// One JSON line for a diagnostic of `source`.
pub fn diagnostic_json(diagnostic: &Diagnostic, source: &SourceText) -> String {
    let labels = diagnostic
        .labels
        .iter()
        .map(|label| {
            let (line, column) = tern_grammar::line_and_column(&source.text, label.span.start);
            JsonLabel {
                start: label.span.start,
                end: label.span.end,
                line,
                column,
                message: &label.message,
                primary: label.primary,
            }
        })
        .collect();
    let json = JsonDiagnostic {
        file: &source.name,
        code: diagnostic.code,
        severity: diagnostic.severity,
        message: &diagnostic.message,
        labels,
        notes: &diagnostic.notes,
        help: diagnostic.help.as_deref(),
    };
    serde_json::to_string(&json).unwrap_or_else(|error| {
        format!(
            "{{\"file\":{:?},\"message\":\"cannot serialise a diagnostic: {error}\"}}",
            source.name
        )
    })
}
