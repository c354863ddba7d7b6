//! Reading rule files, and diagnostics as JSON lines.
//!
//! Reading is strict and explicit: a missing file, a directory, a device, a file larger than
//! [`MAX_SOURCE_BYTES`], a binary file or one that is not UTF-8 is a [`SourceError`] with a
//! message that says which, never a panic or a read without end.

use std::io::Read;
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

/// The largest rule file `source` reads, in bytes (64 MiB): a hundred thousand rules take a
/// third of it. Anything larger, and a pipe that gives more, is refused unread.
pub const MAX_SOURCE_BYTES: u64 = 64 * 1024 * 1024;

/// Why a rule file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    #[error("cannot read `{path}`: no such file")]
    Missing { path: PathBuf },
    #[error("cannot read `{path}`: it is a directory")]
    Directory { path: PathBuf },
    /// A device, a socket: only regular files and pipes are read.
    #[error("cannot read `{path}`: it is {kind}, not a file")]
    NotAFile { path: PathBuf, kind: &'static str },
    #[error("cannot read `{path}`: it is larger than {} MiB", MAX_SOURCE_BYTES >> 20)]
    TooLarge { path: PathBuf },
    #[error("cannot read `{path}`: it is binary, not text (a NUL byte at offset {offset})")]
    Binary { path: PathBuf, offset: usize },
    #[error("cannot read `{path}`: it is not UTF-8 text (invalid byte at offset {offset})")]
    NotUtf8 { path: PathBuf, offset: usize },
    #[error("cannot read `{path}`: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    /// A path that names no file of an embedded tree (see [`crate::EmbeddedLoader`]).
    #[error("cannot read `{path}`: {root} has no such file")]
    NotEmbedded { root: String, path: PathBuf },
}

/// Reads a rule file as UTF-8 text: a regular file or a pipe (`/dev/stdin`) of at most
/// [`MAX_SOURCE_BYTES`], with no NUL byte.
pub fn read_source(path: &Path) -> Result<SourceText, SourceError> {
    let io_error = |error: std::io::Error| match error.kind() {
        std::io::ErrorKind::NotFound => SourceError::Missing { path: path.to_path_buf() },
        std::io::ErrorKind::IsADirectory => SourceError::Directory { path: path.to_path_buf() },
        _ => SourceError::Io { path: path.to_path_buf(), source: error },
    };
    let metadata = std::fs::metadata(path).map_err(io_error)?;
    let kind = metadata.file_type();
    if kind.is_dir() {
        return Err(SourceError::Directory { path: path.to_path_buf() });
    }
    if !kind.is_file() && !is_pipe(&kind) {
        return Err(SourceError::NotAFile { path: path.to_path_buf(), kind: describe(&kind) });
    }
    if metadata.len() > MAX_SOURCE_BYTES {
        return Err(SourceError::TooLarge { path: path.to_path_buf() });
    }
    // A pipe has no length, and a file may grow: read one byte past the limit to tell.
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|file| file.take(MAX_SOURCE_BYTES + 1).read_to_end(&mut bytes))
        .map_err(io_error)?;
    if bytes.len() as u64 > MAX_SOURCE_BYTES {
        return Err(SourceError::TooLarge { path: path.to_path_buf() });
    }
    if let Some(offset) = bytes.iter().position(|&byte| byte == 0) {
        return Err(SourceError::Binary { path: path.to_path_buf(), offset });
    }
    let text = String::from_utf8(bytes).map_err(|error| SourceError::NotUtf8 {
        path: path.to_path_buf(),
        offset: error.utf8_error().valid_up_to(),
    })?;
    Ok(SourceText { name: path.display().to_string(), text })
}

#[cfg(unix)]
fn is_pipe(kind: &std::fs::FileType) -> bool {
    std::os::unix::fs::FileTypeExt::is_fifo(kind)
}

#[cfg(not(unix))]
fn is_pipe(_kind: &std::fs::FileType) -> bool {
    false
}

/// What a path that is neither a file, a directory nor a pipe is, for the message.
#[cfg(unix)]
fn describe(kind: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if kind.is_char_device() {
        "a character device"
    } else if kind.is_block_device() {
        "a block device"
    } else if kind.is_socket() {
        "a socket"
    } else {
        "neither a regular file nor a pipe"
    }
}

#[cfg(not(unix))]
fn describe(_kind: &std::fs::FileType) -> &'static str {
    "neither a regular file nor a pipe"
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
