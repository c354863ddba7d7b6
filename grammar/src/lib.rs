//! tern-grammar: from rule-file text to a syntax tree, and back to text.
//!
//! This crate knows nothing of Rete networks or working memory. It does no IO and prints
//! nothing: callers hand it text and get back trees and [`Diagnostic`]s.
//!
//! The way through: [`commands`](parse) splits a file into commands as Soar's command line
//! does; the bodies of `sp {...}` and `smem --add {...}` go through the [`lexer`] (logos) and
//! the lalrpop parser; the [`printer`] turns trees back into text; [`render`] shows
//! diagnostics with ariadne. Parsing never fails: every problem is a diagnostic, and every
//! item that has no error is still returned.

pub mod ast;
mod ast_spans;
pub mod codes;
mod commands;
pub mod diagnostic;
mod fast;
pub mod lexer;
mod location;
mod nesting;
mod parser;
pub mod printer;
mod render;
pub mod span;
mod syntax;

pub use commands::Items;
pub use diagnostic::{Diagnostic, Label, Severity};
pub use location::line_and_column;
pub use nesting::MAX_NESTING_DEPTH;
pub use printer::{format_float, format_symbol, print_production, print_source_file};
pub use render::{Renderer, render};
pub use span::Span;

use ast::{Item, Production, SmemObject, SourceFile};

/// Parses a rule file: productions, `smem --add` bodies and other commands, in order.
///
/// Never fails: an item with an error is left out and its problems are among the
/// diagnostics, and every other item is returned. The diagnostics are in source order within
/// each item.
pub fn parse(source: &str) -> (SourceFile, Vec<Diagnostic>) {
    commands::parse_file(source)
}

/// Parses a rule file one command at a time, for a loader that acts on each item as it is
/// read, as Soar's `source` does: each step gives the next item (`None` for one with an
/// error) and the problems found on the way to it. The items and diagnostics, taken
/// together, are those of [`parse`], in the same order.
///
/// Lowering a production just after parsing it reads a tree that is still in the cache;
/// after a parse of the whole of a large file, the first trees have long left it.
pub fn items(source: &str) -> Items<'_> {
    Items::new(source)
}

/// Parses text that holds exactly one production, `sp {...}`, as the printer writes it (for
/// learned chunks and tests). `None` when there is an error or the text holds anything else.
pub fn parse_production(source: &str) -> (Option<Production>, Vec<Diagnostic>) {
    let (file, mut diagnostics) = parse(source);
    let has_errors = diagnostics.iter().any(Diagnostic::is_error);
    let mut items = file.items.into_iter();
    match (items.next(), items.next()) {
        (Some(Item::Production(production)), None) if !has_errors => {
            (Some(production), diagnostics)
        }
        (None, None) if has_errors => (None, diagnostics),
        (first, second) => {
            if !has_errors {
                let span =
                    first.or(second).map_or(Span::new(0, source.len()), |item| item_span(&item));
                diagnostics.push(
                    Diagnostic::error(codes::UNEXPECTED_TOKEN, "expected exactly one production")
                        .with_primary(span, "not a single `sp {...}`"),
                );
            }
            (None, diagnostics)
        }
    }
}

/// Parses the text between the braces of an `sp {...}` whose body starts at byte `base` of
/// its file. The production's span is the body's.
pub fn parse_production_body(body: &str, base: usize) -> (Option<Production>, Vec<Diagnostic>) {
    parser::parse_production_body(body, base)
}

/// [`parse_production_body`] with lalrpop's parser alone, without the recursive-descent
/// reading of well-formed bodies that goes first: for the tests that check both readings
/// build the same tree and report the same problems.
#[doc(hidden)]
pub fn parse_production_body_by_tables(
    body: &str,
    base: usize,
) -> (Option<Production>, Vec<Diagnostic>) {
    parser::parse_production_body_by_tables(body, base)
}

/// Parses the text between the braces of an `smem --add {...}` whose body starts at byte
/// `base` of its file. The objects are empty when there is an error.
pub fn parse_smem_add_body(body: &str, base: usize) -> (Vec<SmemObject>, Vec<Diagnostic>) {
    parser::parse_smem_body(body, base)
}

/// Parses the text between the braces of an `smem --query {...}` cue or an `smem --remove
/// {...}` clause: `smem --add` objects whose attributes may be negated (`-^attr`) or have no
/// value. The objects are empty when there is an error.
pub fn parse_smem_cue(body: &str, base: usize) -> (Vec<ast::SmemCueObject>, Vec<Diagnostic>) {
    parser::parse_smem_cue(body, base)
}

fn item_span(item: &Item) -> Span {
    match item {
        Item::Production(production) => production.span,
        Item::SmemAdd(smem) => smem.span,
        Item::Command(command) => command.span,
    }
}
