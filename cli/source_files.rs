//! Reporting what reading and checking rule files found, for the subcommands that load source
//! without a session (`check`, `compile`, `bench`).
//!
//! Reading itself is the session's ([`tern_session::read_source`]). Reporting writes rendered
//! diagnostics to stderr (coloured only when asked or when stderr is a terminal), or one JSON
//! object per diagnostic per line to stdout with `--error-format json`.

use std::io::Write;
use std::path::Path;

use tern_grammar::Diagnostic;
use tern_session::{SourceError, SourceText, diagnostic_json};

use crate::stdout::OutputError;
use crate::{ErrorFormat, GlobalOptions};

/// Writes the diagnostics of one file as the global options ask; the error is stdout's, for
/// JSON lines.
pub fn report_diagnostics(
    diagnostics: &[Diagnostic],
    source: &SourceText,
    global: GlobalOptions,
) -> Result<(), OutputError> {
    if diagnostics.is_empty() {
        return Ok(());
    }
    match global.error_format {
        ErrorFormat::Human => {
            let text = tern_grammar::render(
                diagnostics,
                &source.name,
                &source.text,
                global.color.for_stderr(),
            );
            let mut stderr = std::io::stderr().lock();
            // A closed stderr leaves nowhere to report to; carry on.
            let _ = stderr.write_all(text.as_bytes());
            Ok(())
        }
        ErrorFormat::Json => {
            let lines: String = diagnostics
                .iter()
                .map(|diagnostic| format!("{}\n", diagnostic_json(diagnostic, source)))
                .collect();
            crate::stdout::write(&lines)
        }
    }
}

/// Reports a file that could not be read, as the global options ask.
pub fn report_source_error(
    error: &SourceError,
    path: &Path,
    global: GlobalOptions,
) -> Result<(), OutputError> {
    match global.error_format {
        ErrorFormat::Human => {
            eprintln!("error: {error}");
            Ok(())
        }
        ErrorFormat::Json => {
            let json = serde_json::json!({
                "file": path.display().to_string(),
                "code": "io",
                "severity": "error",
                "message": error.to_string(),
                "labels": [],
                "notes": [],
                "help": null,
            });
            crate::stdout::write_line(&json.to_string())
        }
    }
}
