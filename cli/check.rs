//! `tern check FILE...`: read rule files and report every diagnostic, the parser's and the
//! compiler's.
//!
//! Checking reads each file, parses it and checks every rule as loading it would (the
//! compiler's checks: a rule with no state test, an action on an identifier bound nowhere,
//! an unknown RHS function, a rule that replaces or duplicates a loaded one), and reports
//! every problem as `tern compile` does, without printing a network. The files go into one
//! network, in order, as `source` would load them into one agent. Checking does not stop at
//! the first file with errors. The exit code is 0 when no file has an error (warnings and
//! notes are allowed) and 1 otherwise, including when a file cannot be read.

use std::path::PathBuf;
use std::process::ExitCode;

use tern_grammar::Severity;
use tern_session::read_source;

use crate::compile_cmd::Compilation;
use crate::source_files::{report_diagnostics, report_source_error};
use crate::{ErrorFormat, GlobalOptions};

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// Rule files to check.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
}

pub fn run(args: &CheckArgs, global: GlobalOptions) -> anyhow::Result<ExitCode> {
    let mut compilation = Compilation::new();
    let mut failed_files = 0usize;
    for path in &args.files {
        let source = match read_source(path) {
            Ok(source) => source,
            Err(error) => {
                report_source_error(&error, path, global)?;
                failed_files += 1;
                continue;
            }
        };
        let summary = compilation.load(&source);
        report_diagnostics(&summary.diagnostics, &source, global)?;
        let errors = summary.errors();
        if errors > 0 {
            failed_files += 1;
        }
        if global.error_format == ErrorFormat::Human {
            let notes = summary
                .diagnostics
                .iter()
                .filter(|diagnostic| diagnostic.severity == Severity::Note)
                .count();
            eprintln!(
                "{}: {} loaded, {} other {}; {}",
                source.name,
                count(summary.added, "production"),
                summary.commands,
                if summary.commands == 1 { "command" } else { "commands" },
                problems(errors, summary.warnings(), notes),
            );
        }
    }
    Ok(if failed_files == 0 { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}

fn count(number: usize, noun: &str) -> String {
    if number == 1 { format!("1 {noun}") } else { format!("{number} {noun}s") }
}

fn problems(errors: usize, warnings: usize, notes: usize) -> String {
    let parts: Vec<String> = [(errors, "error"), (warnings, "warning"), (notes, "note")]
        .into_iter()
        .filter(|&(number, _)| number > 0)
        .map(|(number, noun)| count(number, noun))
        .collect();
    if parts.is_empty() { "no problems".to_string() } else { parts.join(", ") }
}
