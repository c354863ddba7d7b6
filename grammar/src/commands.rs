//! The command layer: splits a rule file into commands and their words, as Soar's command
//! line does, and hands `sp {...}` and `smem --add {...}` bodies to their parsers.
//!
//! A file mixes productions with Tcl-like commands (`source x.soar`, `watch 1`,
//! `echo {text}`). The rules, as Soar 9.6 has them:
//!
//! * A newline or `;` ends a command; white space separates its words. A backslash before a
//!   newline joins two lines.
//! * `#` starts a comment to the end of the line wherever a word may start, and also inside a
//!   bare word (`watch 1 # comment`), so `;#` is a comment after a command.
//! * A word that starts with `"` runs to the next unescaped `"`; backslash escapes are
//!   replaced (`\n`, `\t`, `\"`, ...).
//! * A word that starts with `{` runs to the matching `}`; braces nest, and inside they are
//!   taken literally except that a backslash keeps the next character from counting, a `#`
//!   comment is dropped, and text between `|` bars (Soar's quoted symbols) is skipped, so
//!   `|a}b|` does not close anything.
//!
//! Recovery: a `{` or `"` that is never closed would swallow the rest of the file. Instead the
//! command layer resumes at the next line that starts with `sp {`, so later rules still load.
//! Inside a production body such a line is taken as the start of the next production even
//! before the end of the file: a production body cannot contain one except inside a `|...|`
//! symbol, and a symbol with a line that starts with `sp {` is far less likely than a
//! forgotten brace.

use crate::ast::{Command, Item, Production, Quoting, SmemAdd, SourceFile, Word};
use crate::codes;
use crate::diagnostic::Diagnostic;
use crate::parser;
use crate::span::Span;

/// Parses a whole file.
pub fn parse_file(source: &str) -> (SourceFile, Vec<Diagnostic>) {
    let mut items = Vec::new();
    let mut diagnostics = Vec::new();
    for (item, found) in Items::new(source) {
        items.extend(item);
        diagnostics.extend(found);
    }
    (SourceFile { items }, diagnostics)
}

/// A file's items one command at a time, each with the problems found in reading it (an
/// item with an error is `None`, and problems between commands come with the next one).
/// Together they are what [`parse_file`] returns, in the same order.
#[derive(Debug)]
pub struct Items<'a> {
    splitter: Splitter<'a>,
}

impl<'a> Items<'a> {
    pub fn new(source: &'a str) -> Items<'a> {
        Items {
            splitter: Splitter {
                source,
                bytes: source.as_bytes(),
                position: 0,
                diagnostics: Vec::new(),
            },
        }
    }
}

impl Iterator for Items<'_> {
    type Item = (Option<Item>, Vec<Diagnostic>);

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let item = self.splitter.next_command().map(|words| self.splitter.interpret(words));
            let diagnostics = std::mem::take(&mut self.splitter.diagnostics);
            match item {
                Some(None) if diagnostics.is_empty() => continue,
                Some(item) => return Some((item, diagnostics)),
                None if diagnostics.is_empty() => return None,
                None => return Some((None, diagnostics)),
            }
        }
    }
}

/// A word as the splitter read it.
#[derive(Debug)]
struct RawWord {
    word: Word,
    /// For `{...}` and `"..."`: the span of what is between the delimiters.
    content: Span,
}

/// Why a delimited word could not be read.
enum Unclosed {
    /// The matching closer is missing; `resume` is where reading goes on.
    Brace { resume: usize },
    /// A `|` symbol inside braces is never closed.
    Bar { bar: usize, resume: usize },
}

#[derive(Debug)]
struct Splitter<'a> {
    source: &'a str,
    bytes: &'a [u8],
    position: usize,
    diagnostics: Vec<Diagnostic>,
}

/// The bytes `read_braces` looks at one by one; every other byte is copied as it is. A
/// table, so that scanning a production body costs a load and a test a byte.
const ENDS_PLAIN_RUN: [bool; 256] = {
    let mut table = [false; 256];
    let mut index = 0;
    let special = *b"\\#|{}\n";
    while index < special.len() {
        table[special[index] as usize] = true;
        index += 1;
    }
    table
};

fn ends_plain_run(byte: u8) -> bool {
    ENDS_PLAIN_RUN[byte as usize]
}

fn is_blank(byte: u8) -> bool {
    matches!(byte, b' ' | b'\t' | b'\r' | 0x0b | 0x0c)
}

impl Splitter<'_> {
    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.position).copied()
    }

    fn at_backslash_newline(&self, at: usize) -> bool {
        self.bytes.get(at) == Some(&b'\\')
            && (self.bytes.get(at + 1) == Some(&b'\n')
                || (self.bytes.get(at + 1) == Some(&b'\r')
                    && self.bytes.get(at + 2) == Some(&b'\n')))
    }

    /// Moves to the newline that ends the current line (or to the end of the file).
    fn skip_to_end_of_line(&mut self) {
        match self.bytes[self.position..].iter().position(|&byte| byte == b'\n') {
            Some(offset) => self.position += offset,
            None => self.position = self.bytes.len(),
        }
    }

    /// Whether the line starting at `line_start` starts a production: optional blanks, `sp`,
    /// blanks, `{`.
    fn line_starts_production(&self, line_start: usize) -> bool {
        let rest = &self.bytes[line_start.min(self.bytes.len())..];
        let mut index = rest.iter().take_while(|&&byte| is_blank(byte)).count();
        if !rest[index..].starts_with(b"sp") {
            return false;
        }
        index += 2;
        let blanks = rest[index..].iter().take_while(|&&byte| is_blank(byte)).count();
        blanks > 0 && rest.get(index + blanks) == Some(&b'{')
    }

    /// The start of the first line after `after` that starts a production, or the end.
    fn next_production_line(&self, after: usize) -> usize {
        let mut search = after;
        while let Some(offset) = self.bytes[search..].iter().position(|&byte| byte == b'\n') {
            let line_start = search + offset + 1;
            if self.line_starts_production(line_start) {
                return line_start;
            }
            search = line_start;
        }
        self.bytes.len()
    }

    /// Reads the next command's words; `None` at the end of the file. A command whose words
    /// could not be read (an unclosed brace) is reported and skipped.
    fn next_command(&mut self) -> Option<Vec<RawWord>> {
        'commands: loop {
            // Between commands: white space, newlines, `;` and comments.
            loop {
                match self.peek() {
                    Some(byte) if is_blank(byte) || byte == b'\n' || byte == b';' => {
                        self.position += 1;
                    }
                    Some(b'#') => self.skip_to_end_of_line(),
                    Some(b'\\') if self.at_backslash_newline(self.position) => self.position += 2,
                    _ => break,
                }
            }
            self.peek()?;
            let mut words: Vec<RawWord> = Vec::new();
            loop {
                match self.peek() {
                    None => break,
                    Some(byte) if is_blank(byte) => self.position += 1,
                    Some(b'\\') if self.at_backslash_newline(self.position) => {
                        self.position += if self.bytes[self.position + 1] == b'\r' { 3 } else { 2 };
                    }
                    Some(b'\n' | b';') => {
                        self.position += 1;
                        break;
                    }
                    Some(b'#') => self.skip_to_end_of_line(),
                    Some(b'"') => match self.read_quoted() {
                        Some(word) => words.push(word),
                        None => continue 'commands,
                    },
                    Some(b'{') => {
                        let production_body = matches!(
                            words.as_slice(),
                            [first] if first.word.quoting == Quoting::Bare && first.word.text == "sp"
                        );
                        match self.read_braces(production_body) {
                            Some(word) => words.push(word),
                            None => continue 'commands,
                        }
                    }
                    Some(b'}') => {
                        self.diagnostics.push(
                            Diagnostic::error(codes::UNMATCHED_CLOSE_BRACE, "unmatched `}`")
                                .with_primary(
                                    Span::new(self.position, self.position + 1),
                                    "no `{` is open here",
                                )
                                .with_help(
                                    "remove it, or check the braces of the production above",
                                ),
                        );
                        self.position += 1;
                    }
                    Some(_) => words.push(self.read_bare()),
                }
            }
            if !words.is_empty() {
                return Some(words);
            }
        }
    }

    fn read_bare(&mut self) -> RawWord {
        let start = self.position;
        let mut text = String::new();
        let mut plain_from = start;
        while let Some(byte) = self.peek() {
            if is_blank(byte) || matches!(byte, b'\n' | b';' | b'#') {
                break;
            }
            if byte == b'\\' {
                if self.at_backslash_newline(self.position) {
                    break;
                }
                text.push_str(&self.source[plain_from..self.position]);
                self.position += 1;
                match self.escaped_character() {
                    Some(character) => text.push(character),
                    None => break,
                }
                plain_from = self.position;
                continue;
            }
            self.position += 1;
        }
        text.push_str(&self.source[plain_from..self.position]);
        let span = Span::new(start, self.position);
        RawWord { word: Word { text, quoting: Quoting::Bare, span }, content: span }
    }

    /// Reads the character after a backslash (the backslash is consumed) with Tcl's
    /// substitutions; `None` at the end of the file, which is reported.
    fn escaped_character(&mut self) -> Option<char> {
        let Some(character) = self.source[self.position..].chars().next() else {
            self.diagnostics.push(
                Diagnostic::error(codes::TRAILING_BACKSLASH, "a backslash ends the file")
                    .with_primary(
                        Span::new(self.position - 1, self.position),
                        "there is nothing to escape",
                    )
                    .with_help("remove the backslash"),
            );
            return None;
        };
        self.position += character.len_utf8();
        Some(match character {
            'a' => '\u{7}',
            'b' => '\u{8}',
            'f' => '\u{c}',
            'n' => '\n',
            'r' => '\r',
            't' => '\t',
            'v' => '\u{b}',
            other => other,
        })
    }

    fn read_quoted(&mut self) -> Option<RawWord> {
        let start = self.position;
        self.position += 1;
        let mut text = String::new();
        let mut plain_from = self.position;
        loop {
            match self.peek() {
                None => {
                    let resume = self.next_production_line(start);
                    self.report_unclosed_quote(start, resume);
                    self.position = resume;
                    return None;
                }
                Some(b'"') => {
                    text.push_str(&self.source[plain_from..self.position]);
                    self.position += 1;
                    break;
                }
                Some(b'\\') => {
                    text.push_str(&self.source[plain_from..self.position]);
                    if self.at_backslash_newline(self.position) {
                        self.position += 1;
                        self.skip_white_space();
                        text.push(' ');
                    } else {
                        self.position += 1;
                        match self.escaped_character() {
                            Some(character) => text.push(character),
                            None => {
                                self.report_unclosed_quote(start, self.bytes.len());
                                return None;
                            }
                        }
                    }
                    plain_from = self.position;
                }
                Some(_) => self.position += 1,
            }
        }
        let span = Span::new(start, self.position);
        Some(RawWord {
            word: Word { text, quoting: Quoting::Quotes, span },
            content: Span::new(start + 1, self.position - 1),
        })
    }

    fn report_unclosed_quote(&mut self, start: usize, resume: usize) {
        let mut diagnostic = Diagnostic::error(codes::UNTERMINATED_QUOTE, "unterminated `\"`")
            .with_primary(Span::new(start, start + 1), "this quote is never closed")
            .with_help("close the word with `\"`, or write `\\\"` for a quote inside it");
        if resume < self.bytes.len() {
            diagnostic = diagnostic.with_secondary(
                Span::new(resume, resume + 2),
                "reading resumes at this production",
            );
        }
        self.diagnostics.push(diagnostic);
    }

    fn skip_white_space(&mut self) {
        while self.peek().is_some_and(|byte| byte.is_ascii_whitespace()) {
            self.position += 1;
        }
    }

    fn read_braces(&mut self, production_body: bool) -> Option<RawWord> {
        let start = self.position;
        self.position += 1;
        // Production bodies are lexed again from the source; other words need their text.
        let keep_text = !production_body;
        let mut text = String::new();
        let mut depth = 1usize;
        let mut open_bar: Option<usize> = None;
        let failure = loop {
            let Some(byte) = self.peek() else {
                let resume = self.next_production_line(start);
                break match open_bar {
                    Some(bar) if production_body => Unclosed::Bar { bar, resume },
                    _ => Unclosed::Brace { resume },
                };
            };
            match byte {
                b'\\' => {
                    if self.at_backslash_newline(self.position) {
                        self.position += 1;
                        self.skip_white_space();
                        if keep_text {
                            text.push(' ');
                        }
                        continue;
                    }
                    let escaped_end = self.source[self.position + 1..]
                        .chars()
                        .next()
                        .map_or(self.position + 1, |character| {
                            self.position + 1 + character.len_utf8()
                        });
                    if keep_text {
                        text.push_str(&self.source[self.position..escaped_end]);
                    }
                    self.position = escaped_end;
                }
                b'#' if open_bar.is_none() => self.skip_to_end_of_line(),
                b'|' => {
                    open_bar = if open_bar.is_some() { None } else { Some(self.position) };
                    if keep_text {
                        text.push('|');
                    }
                    self.position += 1;
                }
                b'{' if open_bar.is_none() => {
                    depth += 1;
                    if keep_text {
                        text.push('{');
                    }
                    self.position += 1;
                }
                b'}' if open_bar.is_none() => {
                    depth -= 1;
                    self.position += 1;
                    if depth == 0 {
                        let span = Span::new(start, self.position);
                        return Some(RawWord {
                            word: Word { text, quoting: Quoting::Braces, span },
                            content: Span::new(start + 1, self.position - 1),
                        });
                    }
                    if keep_text {
                        text.push('}');
                    }
                }
                b'\n' if production_body && self.line_starts_production(self.position + 1) => {
                    let resume = self.position + 1;
                    break match open_bar {
                        Some(bar) => Unclosed::Bar { bar, resume },
                        None => Unclosed::Brace { resume },
                    };
                }
                _ => {
                    // The byte here, and the run of bytes after it that no arm above looks
                    // at, are taken whole. A run stops only at an ASCII byte, so it ends on
                    // a character boundary.
                    let run_end = self.bytes[self.position..]
                        .iter()
                        .position(|&byte| ends_plain_run(byte))
                        .map_or(self.bytes.len(), |offset| self.position + offset);
                    let run_end = run_end.max(self.position + 1);
                    if keep_text {
                        text.push_str(&self.source[self.position..run_end]);
                    }
                    self.position = run_end;
                }
            }
        };
        let resume = match failure {
            Unclosed::Brace { resume } => {
                let what = if production_body { "a production body" } else { "a word" };
                let mut diagnostic = Diagnostic::error(codes::UNCLOSED_BRACE, "unclosed brace")
                    .with_primary(
                        Span::new(start, start + 1),
                        format!("this `{{` opens {what} that is never closed"),
                    )
                    .with_help("add the missing `}`");
                if resume < self.bytes.len() {
                    diagnostic = diagnostic.with_secondary(
                        Span::new(resume, resume + 2),
                        "the next production starts here",
                    );
                }
                self.diagnostics.push(diagnostic);
                resume
            }
            Unclosed::Bar { bar, resume } => {
                let mut diagnostic =
                    Diagnostic::error(codes::UNTERMINATED_SYMBOL, "unterminated `|` symbol")
                        .with_primary(Span::new(bar, bar + 1), "this `|` is never closed")
                        .with_secondary(
                            Span::new(start, start + 1),
                            "in the production body that starts here",
                        )
                        .with_help("close the symbol with `|`; write `\\|` for a bar inside it");
                if resume < self.bytes.len() {
                    diagnostic = diagnostic
                        .with_note("reading resumes at the next line that starts with `sp {`");
                }
                self.diagnostics.push(diagnostic);
                resume
            }
        };
        self.position = resume;
        None
    }

    /// Turns a command's words into an item, parsing `sp` and `smem --add` bodies.
    fn interpret(&mut self, mut words: Vec<RawWord>) -> Option<Item> {
        let first = &words[0].word;
        if first.quoting == Quoting::Bare && first.text == "sp" {
            return self.production(words).map(Item::Production);
        }
        let is_smem_add = first.quoting == Quoting::Bare
            && first.text == "smem"
            && words.get(1).is_some_and(|word| {
                word.word.quoting == Quoting::Bare
                    && matches!(word.word.text.as_str(), "--add" | "-a")
            });
        if is_smem_add {
            return self.smem_add(words).map(Item::SmemAdd);
        }
        let args: Vec<Word> = words.drain(1..).map(|raw| raw.word).collect();
        let name = words.pop().map(|raw| raw.word)?;
        let span = args.last().map_or(name.span, |last| name.span.to(last.span));
        Some(Item::Command(Command { name, args, span }))
    }

    fn production(&mut self, words: Vec<RawWord>) -> Option<Production> {
        let sp_span = words[0].word.span;
        let Some(body) = words.get(1) else {
            self.diagnostics.push(
                Diagnostic::error(codes::MALFORMED_SP, "`sp` needs a production body")
                    .with_primary(sp_span, "nothing follows `sp`")
                    .with_help(
                        "write the production in braces: `sp {name (conditions) --> (actions)}`",
                    ),
            );
            return None;
        };
        if body.word.quoting != Quoting::Braces {
            self.diagnostics.push(
                Diagnostic::error(codes::MALFORMED_SP, "the body of `sp` must be in braces")
                    .with_primary(body.word.span, "not in braces")
                    .with_help("write the production as `sp {name (conditions) --> (actions)}`"),
            );
            return None;
        }
        if let Some(extra) = words.get(2) {
            let last = words.last().map_or(extra.word.span, |word| word.word.span);
            self.diagnostics.push(
                Diagnostic::error(
                    codes::MALFORMED_SP,
                    "unexpected words after the production body",
                )
                .with_primary(extra.word.span.to(last), "after the closing `}`")
                .with_help("end the command with a newline or `;` before another command"),
            );
        }
        let content = body.content;
        let (production, diagnostics) =
            parser::parse_production_body(&self.source[content.range()], content.start);
        self.diagnostics.extend(diagnostics);
        production.map(|production| Production { span: sp_span.to(body.word.span), ..production })
    }

    fn smem_add(&mut self, words: Vec<RawWord>) -> Option<SmemAdd> {
        let command_span = words[0].word.span.to(words[1].word.span);
        let Some(body) = words.get(2) else {
            self.diagnostics.push(
                Diagnostic::error(codes::MALFORMED_SMEM_ADD, "`smem --add` needs a body")
                    .with_primary(command_span, "nothing to add")
                    .with_help("write the memories in braces: `smem --add { (<x> ^name value) }`"),
            );
            return None;
        };
        if body.word.quoting != Quoting::Braces {
            self.diagnostics.push(
                Diagnostic::error(
                    codes::MALFORMED_SMEM_ADD,
                    "the body of `smem --add` must be in braces",
                )
                .with_primary(body.word.span, "not in braces")
                .with_help("write the memories in braces: `smem --add { (<x> ^name value) }`"),
            );
            return None;
        }
        if let Some(extra) = words.get(3) {
            let last = words.last().map_or(extra.word.span, |word| word.word.span);
            self.diagnostics.push(
                Diagnostic::error(
                    codes::MALFORMED_SMEM_ADD,
                    "unexpected words after the `smem --add` body",
                )
                .with_primary(extra.word.span.to(last), "after the closing `}`"),
            );
            return None;
        }
        let content = body.content;
        let (objects, diagnostics) =
            parser::parse_smem_body(&self.source[content.range()], content.start);
        let failed = diagnostics.iter().any(Diagnostic::is_error);
        self.diagnostics.extend(diagnostics);
        if failed {
            return None;
        }
        Some(SmemAdd { objects, span: command_span.to(body.word.span) })
    }
}
