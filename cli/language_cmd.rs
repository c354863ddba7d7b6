//! `tern language ...`: what the robot understands of the instructor's English.
//!
//! `tern language parse SENTENCE...` parses each sentence (one an argument) and prints its
//! frame: the tree of attributes a bridge puts on the input link, as text, or one JSON object
//! a line with `--format json`. A sentence that does not parse is reported on stderr, naming
//! the word the parser stopped at (as JSON with `--error-format json`), and the others are
//! still printed. `tern language lexicon` prints the shipped lexicon, to copy and extend;
//! `--lexicon FILE` parses with another. Exit codes: 0 when every sentence parsed, 1 when one
//! did not, 2 for a lexicon that cannot be read. docs/LANGUAGE-ENGLISH.md lists the grammar.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use tern_language::Lexicon;

use crate::stdout::OutputError;
use crate::{ErrorFormat, GlobalOptions, OutputFormat};

#[derive(Debug, clap::Subcommand)]
pub enum LanguageCommand {
    /// Parse sentences and print the frame of each one.
    Parse(ParseArgs),
    /// Print the lexicon shipped with Tern (the words the parser knows).
    Lexicon,
}

#[derive(Debug, clap::Args)]
pub struct ParseArgs {
    /// The sentences, one an argument: `tern language parse 'Fetch a stapler' 'Turn around'`.
    #[arg(required = true, value_name = "SENTENCE")]
    pub sentences: Vec<String>,
    /// A lexicon file (TOML) to parse with instead of the shipped one.
    #[arg(long, value_name = "FILE")]
    pub lexicon: Option<PathBuf>,
}

pub fn run(
    command: LanguageCommand,
    format: OutputFormat,
    global: GlobalOptions,
) -> anyhow::Result<ExitCode> {
    let result = match command {
        LanguageCommand::Parse(args) => parse(&args, format, global),
        LanguageCommand::Lexicon => {
            crate::stdout::write(Lexicon::standard_text())?;
            Ok(ExitCode::SUCCESS)
        }
    };
    result.or_else(|error| {
        // A closed stdout ends the command quietly (main tells it apart); anything else is a
        // lexicon that could not be read.
        if error.downcast_ref::<OutputError>().is_some() {
            return Err(error);
        }
        eprintln!("error: {error:#}");
        Ok(ExitCode::from(2))
    })
}

fn parse(
    args: &ParseArgs,
    format: OutputFormat,
    global: GlobalOptions,
) -> anyhow::Result<ExitCode> {
    let loaded;
    let lexicon = match &args.lexicon {
        None => Lexicon::standard(),
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read the lexicon {}", path.display()))?;
            loaded = Lexicon::from_toml(&text)
                .with_context(|| format!("cannot use the lexicon {}", path.display()))?;
            &loaded
        }
    };
    let mut all_parsed = true;
    for (index, sentence) in args.sentences.iter().enumerate() {
        match lexicon.parse(sentence) {
            Ok(frame) => match format {
                OutputFormat::Text => {
                    let separator = if index > 0 { "\n" } else { "" };
                    crate::stdout::write(&format!("{separator}{}", frame.to_text()))?;
                }
                OutputFormat::Json => {
                    crate::stdout::write_line(&serde_json::to_string(&frame)?)?;
                }
            },
            Err(error) => {
                all_parsed = false;
                match global.error_format {
                    ErrorFormat::Human => {
                        eprintln!("error: {error}");
                        if let Some(pointer) = error.pointer() {
                            for line in pointer.lines() {
                                eprintln!("  {line}");
                            }
                        }
                    }
                    ErrorFormat::Json => {
                        let mut value = serde_json::to_value(&error)?;
                        if let Some(fields) = value.as_object_mut() {
                            fields.insert("message".to_owned(), error.to_string().into());
                        }
                        eprintln!("{value}");
                    }
                }
            }
        }
    }
    Ok(if all_parsed { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
