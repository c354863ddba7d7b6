//! Renders [`Diagnostic`]s as text with ariadne: file, line, caret, labels, notes and help.
//!
//! Rendering is separate from the diagnostic type so that the same diagnostics can go to a
//! terminal (with colour), to a snapshot test (without), or to JSON (see the command's
//! `--error-format json`). Spans are byte offsets ([`IndexType::Byte`]). A file name may be a
//! real path or a synthetic name such as `<chunk chunk*x*t6-1>` for program-made source.

use std::fmt;

use ariadne::{Cache, CharSet, Config, IndexType, Label, Report, ReportKind, Source};

use crate::diagnostic::{Diagnostic, Severity};
use crate::span::Span;

/// Renders every diagnostic, in order, as one text. `color` turns ANSI colours on; tests and
/// output that is not a terminal leave it off.
pub fn render(diagnostics: &[Diagnostic], file_name: &str, source: &str, color: bool) -> String {
    Renderer::new(file_name, source).render(diagnostics, color)
}

/// Renders the diagnostics of one source text, a few at a time (a file being sourced reports
/// each production's as it loads). The index of the source's lines that rendering needs
/// costs a pass over the text, so it is made once, at the first diagnostic, and kept: a file
/// with thousands of diagnostics renders in linear time.
pub struct Renderer<'a> {
    file_name: &'a str,
    source: &'a str,
    cache: Option<Source<&'a str>>,
}

impl std::fmt::Debug for Renderer<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("file_name", &self.file_name)
            .field("indexed", &self.cache.is_some())
            .finish_non_exhaustive()
    }
}

impl<'a> Renderer<'a> {
    pub fn new(file_name: &'a str, source: &'a str) -> Renderer<'a> {
        Renderer { file_name, source, cache: None }
    }

    pub fn render(&mut self, diagnostics: &[Diagnostic], color: bool) -> String {
        if diagnostics.is_empty() {
            return String::new();
        }
        let mut out = Vec::new();
        let (file_name, source) = (self.file_name, self.source);
        let indexed = self.cache.get_or_insert_with(|| Source::from(source));
        for diagnostic in diagnostics {
            render_one(&mut out, diagnostic, file_name, indexed, source, color);
        }
        String::from_utf8_lossy(&out).into_owned()
    }
}

/// A span that ariadne can show: inside the source and on character boundaries. `None` for
/// synthetic spans, which point at no text.
fn visible_range(span: Span, source: &str) -> Option<std::ops::Range<usize>> {
    if span.is_synthetic() {
        return None;
    }
    let mut start = span.start.min(source.len());
    let mut end = span.end.clamp(start, source.len());
    while !source.is_char_boundary(start) {
        start -= 1;
    }
    while !source.is_char_boundary(end) {
        end += 1;
    }
    Some(start..end)
}

/// Where a label is drawn, for ariadne: the file, and which of the report's snippets the
/// label is in. ariadne starts a new snippet where a label's line comes before the line of the
/// label before it, and heads every snippet of the report's own source with the report's
/// location, but a snippet of another source with its first label's. So the snippet of the
/// primary label has the report's id, and every other snippet an id of its own: each header
/// names its own snippet's place.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct Snippet<'a> {
    file_name: &'a str,
    number: usize,
}

/// Every snippet is the same source text, indexed once.
struct SnippetCache<'s, 'a> {
    source: &'s Source<&'a str>,
}

impl<'a> Cache<Snippet<'a>> for SnippetCache<'_, 'a> {
    type Storage = &'a str;

    fn fetch(&mut self, _: &Snippet<'a>) -> Result<&Source<&'a str>, impl fmt::Debug> {
        Ok::<_, std::convert::Infallible>(self.source)
    }

    fn display<'b>(&self, snippet: &'b Snippet<'a>) -> Option<impl fmt::Display + 'b> {
        Some(snippet.file_name)
    }
}

/// The snippet of each label ariadne is given (`None` for labels it is not), numbered as
/// ariadne will group them: labels in order, a new snippet when a label ends on an earlier
/// line than the one before it.
fn snippet_numbers(
    ranges: &[Option<std::ops::Range<usize>>],
    indexed: &Source<&str>,
) -> Vec<Option<usize>> {
    let mut number = 0;
    let mut previous_line: Option<usize> = None;
    ranges
        .iter()
        .map(|range| {
            let range = range.as_ref()?;
            let last_byte = if range.end > range.start { range.end - 1 } else { range.start };
            let line = indexed.get_byte_line(last_byte).map_or(0, |(_, line, _)| line);
            if previous_line.is_some_and(|previous| line < previous) {
                number += 1;
            }
            previous_line = Some(line);
            Some(number)
        })
        .collect()
}

fn render_one(
    out: &mut Vec<u8>,
    diagnostic: &Diagnostic,
    file_name: &str,
    indexed: &Source<&str>,
    source: &str,
    color: bool,
) {
    let kind = match diagnostic.severity {
        Severity::Error => ReportKind::Error,
        Severity::Warning => ReportKind::Warning,
        Severity::Note => ReportKind::Advice,
    };
    let ranges: Vec<Option<std::ops::Range<usize>>> =
        diagnostic.labels.iter().map(|label| visible_range(label.span, source)).collect();
    if ranges.iter().all(Option::is_none) {
        render_without_source(out, diagnostic, file_name);
        return;
    }
    let snippets = snippet_numbers(&ranges, indexed);
    // The report is anchored at the primary label (or the first one ariadne shows).
    let anchor_index = diagnostic
        .labels
        .iter()
        .zip(&ranges)
        .position(|(label, range)| label.primary && range.is_some())
        .or_else(|| ranges.iter().position(Option::is_some))
        .unwrap_or(0);
    let anchor = ranges[anchor_index].clone().unwrap_or(0..0);
    let anchor_snippet = Snippet { file_name, number: snippets[anchor_index].unwrap_or(0) };
    let config = Config::default()
        .with_color(color)
        .with_index_type(IndexType::Byte)
        .with_char_set(CharSet::Unicode);
    let mut report = Report::build(kind, (anchor_snippet, anchor))
        .with_config(config)
        .with_code(diagnostic.code)
        .with_message(&diagnostic.message);
    let mut hidden_labels = Vec::new();
    for (order, ((label, range), snippet)) in
        diagnostic.labels.iter().zip(ranges).zip(&snippets).enumerate()
    {
        match (range, snippet) {
            (Some(range), Some(number)) => {
                let priority = if label.primary { 1 } else { 0 };
                let snippet = Snippet { file_name, number: *number };
                report = report.with_label(
                    Label::new((snippet, range))
                        .with_message(&label.message)
                        .with_order(i32::try_from(order).unwrap_or(i32::MAX))
                        .with_priority(priority),
                );
            }
            _ => hidden_labels.push(label.message.clone()),
        }
    }
    for message in hidden_labels {
        report = report.with_note(format!("in program-made text: {message}"));
    }
    for note in &diagnostic.notes {
        report = report.with_note(note);
    }
    if let Some(help) = &diagnostic.help {
        report = report.with_help(help);
    }
    // Writing into a Vec cannot fail; a failure could only come from ariadne itself, and
    // then the plain message is better than nothing.
    if report.finish().write(SnippetCache { source: indexed }, &mut *out).is_err() {
        out.extend_from_slice(
            format!(
                "{}[{}]: {}\n",
                kind_word(diagnostic.severity),
                diagnostic.code,
                diagnostic.message
            )
            .as_bytes(),
        );
    }
}

/// A diagnostic none of whose labels points at text (program-made source): ariadne would
/// show only its first line, so write it plainly, in the same shape.
fn render_without_source(out: &mut Vec<u8>, diagnostic: &Diagnostic, file_name: &str) {
    let kind = match diagnostic.severity {
        Severity::Error => "Error",
        Severity::Warning => "Warning",
        Severity::Note => "Advice",
    };
    let mut text = format!(
        "[{}] {kind}: {}
   ╭─[ {file_name} ]
",
        diagnostic.code, diagnostic.message
    );
    for label in &diagnostic.labels {
        text.push_str(&format!(
            "   │ Note: in program-made text: {}
",
            label.message
        ));
    }
    for note in &diagnostic.notes {
        text.push_str(&format!(
            "   │ Note: {note}
"
        ));
    }
    if let Some(help) = &diagnostic.help {
        text.push_str(&format!(
            "   │ Help: {help}
"
        ));
    }
    text.push_str(
        "───╯
",
    );
    out.extend_from_slice(text.as_bytes());
}

fn kind_word(severity: Severity) -> &'static str {
    match severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
        Severity::Note => "note",
    }
}
