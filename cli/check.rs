//! `tern check FILE...`: parse rule files and report every diagnostic.
//!
//! Checking reads each file, parses it, and reports every problem; it does not stop at the
//! first file with errors. The exit code is 0 when no file has an error (warnings are
//! allowed) and 1 otherwise, including when a file cannot be read.

use std::path::PathBuf;
use std::process::ExitCode;

use tern_grammar::ast::Item;
use tern_session::read_source;

use crate::source_files::{report_diagnostics, report_source_error};
use crate::{ErrorFormat, GlobalOptions};

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// Rule files to check.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
}

pub fn run(args: &CheckArgs, global: GlobalOptions) -> anyhow::Result<ExitCode> {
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
        let (file, diagnostics) = tern_grammar::parse(&source.text);
        report_diagnostics(&diagnostics, &source, global)?;
        let errors = diagnostics.iter().filter(|diagnostic| diagnostic.is_error()).count();
        let warnings = diagnostics.len() - errors;
        if errors > 0 {
            failed_files += 1;
        }
        if global.error_format == ErrorFormat::Human {
            let productions =
                file.items.iter().filter(|item| matches!(item, Item::Production(_))).count();
            let others = file.items.len() - productions;
            eprintln!(
                "{}: {} loaded, {} other {}; {}",
                source.name,
                count(productions, "production"),
                others,
                if others == 1 { "command" } else { "commands" },
                summary(errors, warnings),
            );
        }
    }
    Ok(if failed_files == 0 { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}

fn count(number: usize, noun: &str) -> String {
    if number == 1 { format!("1 {noun}") } else { format!("{number} {noun}s") }
}

fn summary(errors: usize, warnings: usize) -> String {
    match (errors, warnings) {
        (0, 0) => "no problems".to_string(),
        (0, warnings) => count(warnings, "warning"),
        (errors, 0) => count(errors, "error"),
        (errors, warnings) => format!("{}, {}", count(errors, "error"), count(warnings, "warning")),
    }
}
