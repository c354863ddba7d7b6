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

use crate::{ErrorFormat, GlobalOptions};

/// Writes the diagnostics of one file as the global options ask.
pub fn report_diagnostics(diagnostics: &[Diagnostic], source: &SourceText, global: GlobalOptions) {
    if diagnostics.is_empty() {
        return;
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
        }
        ErrorFormat::Json => {
            let mut stdout = std::io::stdout().lock();
            for diagnostic in diagnostics {
                let _ = writeln!(stdout, "{}", diagnostic_json(diagnostic, source));
            }
        }
    }
}

/// Reports a file that could not be read, as the global options ask.
pub fn report_source_error(error: &SourceError, path: &Path, global: GlobalOptions) {
    match global.error_format {
        ErrorFormat::Human => eprintln!("error: {error}"),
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
            println!("{json}");
        }
    }
}
