//! `tern compile FILE... [--network] [--dot]`: check rule files, build their Rete network, and
//! show it.
//!
//! Every file goes into one network, in order, as `source` would load them into one agent:
//! a rule with the name of a loaded one replaces it (warning W1015, as Soar does), and a rule
//! that is an exact duplicate of a loaded one under another name is not added (a note, N1018).
//! `excise NAME...` commands in the files take rules out again, so a file can show what an
//! excise removes; `multi-attributes ATTR [N]` (and `production optimize-attribute`) orders
//! the rules after it as it would in an agent; other commands are counted and skipped. With `--network` the network's text
//! dump goes to stdout, with `--dot` its Graphviz digraph; diagnostics and a summary go to
//! stderr. The exit code is 1 when any file cannot be read or has an error.
//!
//! [`Compilation`] is the command's engine, shared with the fixture tests under `tests/`.

use std::path::PathBuf;
use std::process::ExitCode;

use std::collections::HashMap;

use tern_compiler::codes;
use tern_compiler::network::{Excised, NodeKind};
use tern_compiler::order::OrderOptions;
use tern_compiler::{FunctionSignatures, LowerContext, Network, ProductionId, lower_production};
use tern_grammar::ast::{Command, Item, Production};
use tern_grammar::{Diagnostic, Severity, Span};
use tern_runtime::rhs::RhsFunctions;
use tern_runtime::symbols::SymbolTable;
use tern_session::{SourceText, read_source};

use crate::source_files::{report_diagnostics, report_source_error};
use crate::{ErrorFormat, GlobalOptions};

#[derive(Debug, clap::Args)]
pub struct CompileArgs {
    /// Rule files to compile into one network, in order.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Print the network as text: alpha memories, beta nodes, each rule's match order.
    #[arg(long, conflicts_with = "dot")]
    pub network: bool,
    /// Print the network as a Graphviz digraph.
    #[arg(long)]
    pub dot: bool,
}

pub fn run(args: &CompileArgs, global: GlobalOptions) -> anyhow::Result<ExitCode> {
    let mut compilation = Compilation::new();
    let mut failed = false;
    let mut totals = FileSummary::default();
    for path in &args.files {
        let source = match read_source(path) {
            Ok(source) => source,
            Err(error) => {
                report_source_error(&error, path, global)?;
                failed = true;
                continue;
            }
        };
        let summary = compilation.load(&source);
        report_diagnostics(&summary.diagnostics, &source, global)?;
        if summary.errors() > 0 {
            failed = true;
        }
        totals.absorb(&summary);
    }
    if global.error_format == ErrorFormat::Human {
        eprintln!("{}", totals.describe(compilation.network()));
    }
    if args.network {
        crate::stdout::write(&compilation.dump())?;
    } else if args.dot {
        crate::stdout::write(&compilation.dot())?;
    }
    Ok(if failed { ExitCode::FAILURE } else { ExitCode::SUCCESS })
}

/// What loading one file did.
#[derive(Debug, Default)]
pub struct FileSummary {
    /// Parse and compile diagnostics, in source order within each item.
    pub diagnostics: Vec<Diagnostic>,
    /// Rules added to the network (replacements included).
    pub added: usize,
    /// Rules that replaced a loaded rule of the same name.
    pub replaced: usize,
    /// Rules not added because an identical rule was loaded under another name.
    pub duplicates: usize,
    /// Rules with errors.
    pub rejected: usize,
    /// Rules taken out by `excise`.
    pub excised: usize,
    /// Commands other than `excise` (and `smem --add` bodies), skipped.
    pub skipped_commands: usize,
    /// Items that are not productions: commands and `smem --add` bodies, whether they did
    /// something (`excise`, `multi-attributes`) or were skipped.
    pub commands: usize,
}

impl FileSummary {
    pub fn errors(&self) -> usize {
        self.diagnostics.iter().filter(|diagnostic| diagnostic.is_error()).count()
    }

    pub fn warnings(&self) -> usize {
        self.diagnostics.iter().filter(|d| d.severity == Severity::Warning).count()
    }

    fn absorb(&mut self, other: &FileSummary) {
        self.added += other.added;
        self.replaced += other.replaced;
        self.duplicates += other.duplicates;
        self.rejected += other.rejected;
        self.excised += other.excised;
        self.skipped_commands += other.skipped_commands;
        self.commands += other.commands;
        // Only the counts of diagnostics matter for the totals.
        self.diagnostics.extend(other.diagnostics.iter().cloned());
    }

    /// One line for people: what went in and what the network became.
    pub fn describe(&self, network: &Network) -> String {
        let mut parts = vec![format!(
            "{} compiled into {}, {}, {}",
            count(self.added, "rule"),
            count(network.production_count(), "production"),
            count(network.node_count(), "beta node"),
            count(network.alpha_memory_count(), "alpha memory"),
        )];
        if self.replaced > 0 {
            parts.push(format!("{} replaced", self.replaced));
        }
        if self.duplicates > 0 {
            parts.push(format!("{} ignored as duplicates", self.duplicates));
        }
        if self.rejected > 0 {
            parts.push(format!("{} rejected", self.rejected));
        }
        if self.excised > 0 {
            parts.push(format!("{} excised", self.excised));
        }
        if self.skipped_commands > 0 {
            parts.push(format!("{} skipped", count(self.skipped_commands, "other command")));
        }
        let problems = match (self.errors(), self.warnings()) {
            (0, 0) => "no problems".to_owned(),
            (0, warnings) => count(warnings, "warning"),
            (errors, 0) => count(errors, "error"),
            (errors, warnings) => {
                format!("{}, {}", count(errors, "error"), count(warnings, "warning"))
            }
        };
        format!("{}; {problems}", parts.join(", "))
    }
}

fn count(number: usize, noun: &str) -> String {
    match (number, noun) {
        (1, _) => format!("1 {noun}"),
        (_, "alpha memory") => format!("{number} alpha memories"),
        _ => format!("{number} {noun}s"),
    }
}

/// Where a loaded rule came from, for the duplicate-name warning.
#[derive(Debug, Clone)]
struct Origin {
    production: ProductionId,
    file: String,
    name_span: Span,
}

/// One network built from rule files, with the symbols its dumps print.
#[derive(Debug)]
pub struct Compilation {
    network: Network,
    symbols: SymbolTable,
    functions: FunctionSignatures,
    by_name: HashMap<String, Origin>,
}

impl Default for Compilation {
    fn default() -> Self {
        Compilation::new()
    }
}

/// What loading one item did, for callers that go item by item (the fixture tests).
#[derive(Debug)]
pub enum ItemOutcome {
    Added {
        production: ProductionId,
        replaced: bool,
    },
    Duplicate {
        of: String,
    },
    Rejected,
    Excised(Vec<Excised>),
    /// A `multi-attributes` declaration, which orders the rules loaded after it.
    Declared,
    Skipped,
}

impl Compilation {
    /// An empty network that knows the runtime's RHS functions.
    pub fn new() -> Compilation {
        Compilation {
            network: Network::new(),
            symbols: SymbolTable::new(),
            functions: RhsFunctions::new().signatures().clone(),
            by_name: HashMap::new(),
        }
    }

    pub fn network(&self) -> &Network {
        &self.network
    }

    /// Parses a file and loads its items in order, each as soon as it is read.
    pub fn load(&mut self, source: &SourceText) -> FileSummary {
        let mut summary = FileSummary::default();
        for (item, diagnostics) in tern_grammar::items(&source.text) {
            summary.diagnostics.extend(diagnostics);
            let Some(item) = item else { continue };
            if !matches!(item, Item::Production(_)) {
                summary.commands += 1;
            }
            match self.load_item(&item, source, &mut summary.diagnostics) {
                ItemOutcome::Added { replaced, .. } => {
                    summary.added += 1;
                    summary.replaced += usize::from(replaced);
                }
                ItemOutcome::Duplicate { .. } => summary.duplicates += 1,
                ItemOutcome::Rejected => summary.rejected += 1,
                ItemOutcome::Excised(excised) => summary.excised += excised.len(),
                ItemOutcome::Declared => {}
                ItemOutcome::Skipped => summary.skipped_commands += 1,
            }
        }
        // Keep the diagnostics in source order across items.
        summary.diagnostics.sort_by_key(|diagnostic| {
            diagnostic.primary_span().map_or(usize::MAX, |span| span.start)
        });
        summary
    }

    /// Loads one item of `source`: a production is checked and added, `excise` takes rules
    /// out, anything else is skipped. Diagnostics go to `diagnostics`.
    pub fn load_item(
        &mut self,
        item: &Item,
        source: &SourceText,
        diagnostics: &mut Vec<Diagnostic>,
    ) -> ItemOutcome {
        match item {
            Item::Production(production) => self.add_production(production, source, diagnostics),
            Item::Command(command) if command.name.text == "excise" => {
                ItemOutcome::Excised(self.excise_command(command, diagnostics))
            }
            Item::Command(command) => self.declare_multi_attribute(command),
            Item::SmemAdd(_) => ItemOutcome::Skipped,
        }
    }

    /// `multi-attributes ATTR [N]` or `production optimize-attribute ATTR [N]`: declares the
    /// attribute for the rules after it. Any other command, or a declaration the session
    /// would refuse, is skipped.
    fn declare_multi_attribute(&mut self, command: &Command) -> ItemOutcome {
        let words: Vec<&str> = command.args.iter().map(|word| word.text.as_str()).collect();
        let declaration = match (command.name.text.as_str(), words.as_slice()) {
            ("multi-attributes", rest) => rest,
            ("production", ["optimize-attribute", rest @ ..]) => rest,
            _ => return ItemOutcome::Skipped,
        };
        let (attribute, values) = match declaration {
            [attribute] => (*attribute, OrderOptions::DEFAULT_VALUES),
            [attribute, values] => match values.parse::<u32>() {
                Ok(values) if values > 0 => (*attribute, values),
                _ => return ItemOutcome::Skipped,
            },
            _ => return ItemOutcome::Skipped,
        };
        let attribute = self.symbols.constants.symbol(attribute);
        self.network.declare_multi_attribute(attribute, values);
        ItemOutcome::Declared
    }

    fn add_production(
        &mut self,
        production: &Production,
        source: &SourceText,
        diagnostics: &mut Vec<Diagnostic>,
    ) -> ItemOutcome {
        let mut context = LowerContext {
            constants: &mut self.symbols.constants,
            functions: &self.functions,
            identifiers: None,
        };
        let lowered = lower_production(production, &mut context);
        diagnostics.extend(lowered.diagnostics);
        let Some(rule) = lowered.rule else { return ItemOutcome::Rejected };
        let name = rule.name.to_string();
        let replaced = match self.by_name.remove(&name) {
            Some(earlier) => {
                let mut warning = Diagnostic::warning(
                    codes::DUPLICATE_NAME,
                    format!("a rule named `{name}` is already loaded"),
                )
                .with_primary(production.name.span, "this rule replaces it");
                if earlier.file == source.name {
                    warning = warning.with_secondary(earlier.name_span, "the rule it replaces");
                } else {
                    warning = warning.with_note(format!("the earlier rule is in {}", earlier.file));
                }
                diagnostics.push(warning.with_help("rename one of the rules to keep both"));
                self.network.excise(earlier.production);
                true
            }
            None => false,
        };
        match self.network.add(rule) {
            Ok(added) => {
                self.by_name.insert(
                    name,
                    Origin {
                        production: added.production,
                        file: source.name.clone(),
                        name_span: production.name.span,
                    },
                );
                ItemOutcome::Added { production: added.production, replaced }
            }
            Err(existing) => {
                let of = self.network.production(existing).rule.name.clone();
                diagnostics.push(
                    Diagnostic {
                        severity: Severity::Note,
                        ..Diagnostic::error(
                            codes::DUPLICATE_RULE,
                            format!("`{name}` is not added: it is a duplicate of `{of}`"),
                        )
                    }
                    .with_primary(production.name.span, "tests and does what a loaded rule does")
                    .with_help("Soar ignores such a rule too; remove one of the two"),
                );
                ItemOutcome::Duplicate { of: of.to_string() }
            }
        }
    }

    /// `excise NAME...`: takes each named rule out; an unknown name is a warning.
    fn excise_command(
        &mut self,
        command: &Command,
        diagnostics: &mut Vec<Diagnostic>,
    ) -> Vec<Excised> {
        let mut excised = Vec::new();
        for word in &command.args {
            match self.excise(&word.text) {
                Some(removed) => excised.push(removed),
                None => diagnostics.push(
                    Diagnostic::warning(
                        codes::UNKNOWN_EXCISE,
                        format!("no rule named `{}` is loaded", word.text),
                    )
                    .with_primary(word.span, "nothing to excise"),
                ),
            }
        }
        excised
    }

    /// Takes a rule out of the network by name.
    pub fn excise(&mut self, name: &str) -> Option<Excised> {
        let origin = self.by_name.remove(name)?;
        self.network.excise(origin.production)
    }

    /// The network's text dump, symbols as Soar prints them.
    pub fn dump(&self) -> String {
        self.network.dump(&|symbol| self.symbols.display(symbol))
    }

    /// The network as a Graphviz digraph.
    pub fn dot(&self) -> String {
        self.network.to_dot(&|symbol| self.symbols.display(symbol))
    }
}

/// What an excise removed, one line: `removed n7 production r2, n6 join, a4 (* ^b *)`.
pub fn describe_excised(excised: &Excised) -> String {
    let mut parts: Vec<String> = excised
        .removed_nodes
        .iter()
        .map(|(_, node)| {
            let kind = match &node.kind {
                NodeKind::Root => "root",
                NodeKind::Join(_) => "join",
                NodeKind::Negative(_) => "negative",
                NodeKind::Ncc { .. } => "ncc",
                NodeKind::NccPartner { .. } => "ncc-partner",
                NodeKind::Production(_) => "production",
            };
            format!("n{} {kind}", node.serial)
        })
        .collect();
    parts.extend(
        excised.removed_alpha_memories.iter().map(|(_, memory)| format!("a{}", memory.serial)),
    );
    if parts.is_empty() {
        "removed nothing".to_owned()
    } else {
        format!("removed {}", parts.join(", "))
    }
}
