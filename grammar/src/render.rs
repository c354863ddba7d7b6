//! Renders [`Diagnostic`]s as text with ariadne: file, line, caret, labels, notes and help.
//!
//! Rendering is separate from the diagnostic type so that the same diagnostics can go to a
//! terminal (with colour), to a snapshot test (without), or to JSON (see the command's
//! `--error-format json`). Spans are byte offsets ([`IndexType::Byte`]). A file name may be a
//! real path or a synthetic name such as `<chunk chunk*x*t6-1>` for program-made source.

use ariadne::{CharSet, Config, IndexType, Label, Report, ReportKind, Source};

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
    cache: Option<(&'a str, Source<&'a str>)>,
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
        let cache = self.cache.get_or_insert_with(|| (file_name, Source::from(source)));
        for diagnostic in diagnostics {
            render_one(&mut out, diagnostic, cache, source, color);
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

fn render_one(
    out: &mut Vec<u8>,
    diagnostic: &Diagnostic,
    cache: &mut (&str, Source<&str>),
    source: &str,
    color: bool,
) {
    let file_name = cache.0;
    let kind = match diagnostic.severity {
        Severity::Error => ReportKind::Error,
        Severity::Warning => ReportKind::Warning,
        Severity::Note => ReportKind::Advice,
    };
    let anchor = diagnostic
        .primary_span()
        .or_else(|| diagnostic.labels.first().map(|label| label.span))
        .and_then(|span| visible_range(span, source))
        .unwrap_or(0..0);
    let config = Config::default()
        .with_color(color)
        .with_index_type(IndexType::Byte)
        .with_char_set(CharSet::Unicode);
    let mut report = Report::build(kind, (file_name, anchor))
        .with_config(config)
        .with_code(diagnostic.code)
        .with_message(&diagnostic.message);
    let visible = diagnostic.labels.iter().any(|label| visible_range(label.span, source).is_some());
    if !visible {
        render_without_source(out, diagnostic, file_name);
        return;
    }
    let mut hidden_labels = Vec::new();
    for (order, label) in diagnostic.labels.iter().enumerate() {
        match visible_range(label.span, source) {
            Some(range) => {
                let priority = if label.primary { 1 } else { 0 };
                report = report.with_label(
                    Label::new((file_name, range))
                        .with_message(&label.message)
                        .with_order(i32::try_from(order).unwrap_or(i32::MAX))
                        .with_priority(priority),
                );
            }
            None => hidden_labels.push(label.message.clone()),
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
    if report.finish().write(&mut *cache, &mut *out).is_err() {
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
