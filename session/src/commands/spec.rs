//! What a command declaration is, and everything that is derived from one: the parser of a
//! command's words, its usage line, its `help` text and the REPL's completions.
//!
//! Each command is declared once, in [`super::table`]: its name, Soar's aliases, its
//! subcommands, its options with their values and short and long forms, its arguments, and
//! one line of help for each. The interpreter parses a command's words against the declaration
//! before the command's method runs, so a method never sees an option it did not declare, and
//! `help`, `COMMAND ?`, completion and the usage line of an error are all read from the same
//! table; they cannot drift apart.

use crate::session::CommandError;

/// How many words an argument takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arity {
    /// Exactly one word.
    One,
    /// One word or none. An optional value of an option is taken when the next word is one
    /// of its choices (any word that is not an option, when it has no choices).
    Optional,
    /// Any number of words, none included (only the last argument).
    Many,
    /// The rest of the command's words, options included, once it starts (the words of
    /// another command: `alias NAME WORDS...`, `time COMMAND...`; only the last argument).
    Rest,
}

/// An argument of a command or subcommand, or a value of an option.
#[derive(Debug, Clone, Copy)]
pub struct Argument {
    /// The name its usage shows: `N`, `FILE`, `ID`.
    pub name: &'static str,
    pub arity: Arity,
    /// The words it may be, when they are few (`on`, `off`); empty when any word will do.
    pub choices: &'static [&'static str],
    pub help: &'static str,
}

/// An option: `--long`, or `-s`, with its values.
#[derive(Debug, Clone, Copy)]
pub struct OptionSpec {
    pub long: &'static str,
    pub short: Option<char>,
    /// The words that follow it.
    pub values: &'static [Argument],
    pub help: &'static str,
}

/// A subcommand: `production firing-counts`, `chunk max-chunks`, `explain chunk`.
#[derive(Debug, Clone, Copy)]
pub struct Subcommand {
    pub name: &'static str,
    /// Other names of the subcommand (`c` for `explain chunk`).
    pub aliases: &'static [&'static str],
    pub arguments: &'static [Argument],
    pub options: &'static [OptionSpec],
    pub help: &'static str,
}

/// Another name of a command, which may stand for words put before the user's (`s` is
/// `run 1`, `pc` is `print --chunks`).
#[derive(Debug, Clone, Copy)]
pub struct Alias {
    pub name: &'static str,
    pub expands_to: &'static [&'static str],
}

/// One command, declared once.
#[derive(Debug, Clone, Copy)]
pub struct CommandSpec {
    pub name: &'static str,
    pub aliases: &'static [Alias],
    /// One line for the list of commands.
    pub summary: &'static str,
    /// The arguments when no subcommand is given.
    pub arguments: &'static [Argument],
    /// The options when no subcommand is given.
    pub options: &'static [OptionSpec],
    pub subcommands: &'static [Subcommand],
    /// Lines of help after the options, when something needs saying.
    pub notes: &'static str,
}

// Constructors that keep the table short.

pub const fn arg(name: &'static str, help: &'static str) -> Argument {
    Argument { name, arity: Arity::One, choices: &[], help }
}

pub const fn optional(name: &'static str, help: &'static str) -> Argument {
    Argument { name, arity: Arity::Optional, choices: &[], help }
}

pub const fn many(name: &'static str, help: &'static str) -> Argument {
    Argument { name, arity: Arity::Many, choices: &[], help }
}

pub const fn rest(name: &'static str, help: &'static str) -> Argument {
    Argument { name, arity: Arity::Rest, choices: &[], help }
}

pub const fn one_of(
    name: &'static str,
    choices: &'static [&'static str],
    help: &'static str,
) -> Argument {
    Argument { name, arity: Arity::One, choices, help }
}

pub const fn maybe_one_of(
    name: &'static str,
    choices: &'static [&'static str],
    help: &'static str,
) -> Argument {
    Argument { name, arity: Arity::Optional, choices, help }
}

pub const fn flag(long: &'static str, short: char, help: &'static str) -> OptionSpec {
    OptionSpec { long, short: Some(short), values: &[], help }
}

pub const fn long_flag(long: &'static str, help: &'static str) -> OptionSpec {
    OptionSpec { long, short: None, values: &[], help }
}

pub const fn valued(
    long: &'static str,
    short: char,
    values: &'static [Argument],
    help: &'static str,
) -> OptionSpec {
    OptionSpec { long, short: Some(short), values, help }
}

pub const fn sub(
    name: &'static str,
    arguments: &'static [Argument],
    help: &'static str,
) -> Subcommand {
    Subcommand { name, aliases: &[], arguments, options: &[], help }
}

pub const fn alias(name: &'static str) -> Alias {
    Alias { name, expands_to: &[] }
}

pub const fn expands(name: &'static str, expands_to: &'static [&'static str]) -> Alias {
    Alias { name, expands_to }
}

/// The words of a command after parsing against its declaration.
#[derive(Debug, Clone)]
pub struct Parsed<'a> {
    pub spec: &'static CommandSpec,
    pub subcommand: Option<&'static Subcommand>,
    /// Options given, by long name, with their values, in the order given.
    pub options: Vec<(&'static str, Vec<&'a str>)>,
    pub positional: Vec<&'a str>,
}

impl<'a> Parsed<'a> {
    pub fn has(&self, long: &str) -> bool {
        self.options.iter().any(|(name, _)| *name == long)
    }

    /// The first value of the last `--long` given.
    pub fn value(&self, long: &str) -> Option<&'a str> {
        self.values(long).and_then(|values| values.first().copied())
    }

    /// The values of the last `--long` given.
    pub fn values(&self, long: &str) -> Option<&[&'a str]> {
        self.options.iter().rev().find(|(name, _)| *name == long).map(|(_, v)| v.as_slice())
    }

    /// The subcommand's name, if one was given.
    pub fn subcommand_name(&self) -> Option<&'static str> {
        self.subcommand.map(|sub| sub.name)
    }

    /// The refusal of a subcommand Tern does not provide (`debug port`): its declaration's
    /// help, past `not provided: `, says what to do instead.
    pub fn not_provided(&self, subcommand: &str) -> CommandError {
        CommandError::NotProvided {
            name: format!("{} {subcommand}", self.spec.name),
            instead: self
                .subcommand
                .map_or("", |sub| sub.help)
                .trim_start_matches("not provided: ")
                .to_owned(),
        }
    }

    /// An error naming what was wrong, with the usage line of this command (or subcommand).
    pub fn error(&self, problem: impl std::fmt::Display) -> CommandError {
        usage_error(self.spec, self.subcommand, problem)
    }
}

/// An error of `spec` (or of its subcommand): the problem, then the usage line.
pub fn usage_error(
    spec: &CommandSpec,
    subcommand: Option<&Subcommand>,
    problem: impl std::fmt::Display,
) -> CommandError {
    let name = match subcommand {
        Some(sub) => format!("{} {}", spec.name, sub.name),
        None => spec.name.to_owned(),
    };
    let usage = usage_line(spec, subcommand);
    let hint = if usage.contains("[OPTIONS]") {
        format!("; `help {}` lists the options", spec.name)
    } else {
        String::new()
    };
    CommandError::Usage(format!("{name}: {problem}; usage: {usage}{hint}"))
}

fn is_number(word: &str) -> bool {
    word.parse::<f64>().is_ok()
}

/// Whether `word` is written as an option (`-x`, `--long`), not a value.
fn looks_like_option(word: &str) -> bool {
    word.starts_with('-') && word != "-" && !is_number(word)
}

/// Finds the subcommand a word names.
pub fn find_subcommand(spec: &'static CommandSpec, word: &str) -> Option<&'static Subcommand> {
    spec.subcommands.iter().find(|sub| sub.name == word || sub.aliases.contains(&word))
}

/// Parses a command's words against its declaration: a first word that names a subcommand
/// selects it; options are `--long`, Soar's older `-long`, or `-s`, and several short flags
/// may share one dash (`-fc`); a negative number is an argument, not an option.
pub fn parse<'a>(
    spec: &'static CommandSpec,
    words: &[&'a str],
) -> Result<Parsed<'a>, CommandError> {
    let (subcommand, words) = match words.split_first() {
        Some((first, rest)) if !spec.subcommands.is_empty() => match find_subcommand(spec, first) {
            Some(sub) => (Some(sub), rest),
            None => (None, words),
        },
        _ => (None, words),
    };
    let (options, arguments) = match subcommand {
        Some(sub) => (sub.options, sub.arguments),
        None => (spec.options, spec.arguments),
    };
    let fail = |problem: String| usage_error(spec, subcommand, problem);
    if subcommand.is_none()
        && !spec.subcommands.is_empty()
        && spec.arguments.is_empty()
        && let Some(first) = words.first()
        && !looks_like_option(first)
    {
        return Err(fail(format!("unknown subcommand `{first}`")));
    }
    let mut parsed = Parsed { spec, subcommand, options: Vec::new(), positional: Vec::new() };
    // Where an argument that takes the rest of the words starts, counted in positional words.
    let rest_at = arguments.iter().position(|argument| argument.arity == Arity::Rest);
    let mut index = 0;
    while index < words.len() {
        if rest_at.is_some_and(|at| parsed.positional.len() >= at) {
            parsed.positional.extend_from_slice(&words[index..]);
            break;
        }
        let word = words[index];
        index += 1;
        if !looks_like_option(word) {
            parsed.positional.push(word);
            continue;
        }
        if word == "--" {
            parsed.positional.extend_from_slice(&words[index..]);
            break;
        }
        let long_name = word.strip_prefix("--").or_else(|| {
            let name = &word[1..];
            (name.len() > 1 && options.iter().any(|option| option.long == name)).then_some(name)
        });
        let found: Vec<&'static OptionSpec> = match long_name {
            Some(name) => {
                let option = options
                    .iter()
                    .find(|option| option.long == name)
                    .ok_or_else(|| fail(format!("unknown option `{word}`")))?;
                vec![option]
            }
            None => word[1..]
                .chars()
                .map(|short| {
                    options
                        .iter()
                        .find(|option| option.short == Some(short))
                        .ok_or_else(|| fail(format!("unknown option `-{short}`")))
                })
                .collect::<Result<_, _>>()?,
        };
        for option in found {
            let mut values = Vec::new();
            for value in option.values {
                let next = words.get(index).copied();
                let taken = match (value.arity, next) {
                    (_, None) => None,
                    (Arity::One, Some(next)) => Some(next),
                    (Arity::Optional, Some(next)) => {
                        let fits = if value.choices.is_empty() {
                            !looks_like_option(next)
                        } else {
                            value.choices.contains(&next)
                        };
                        fits.then_some(next)
                    }
                    (Arity::Many | Arity::Rest, Some(_)) => {
                        values.extend_from_slice(&words[index..]);
                        index = words.len();
                        None
                    }
                };
                match taken {
                    Some(taken) => {
                        if value.arity == Arity::One
                            && !value.choices.is_empty()
                            && !value.choices.contains(&taken)
                        {
                            return Err(fail(format!(
                                "`{taken}` is not a valid {} for --{}; valid: {}",
                                value.name,
                                option.long,
                                value.choices.join(", ")
                            )));
                        }
                        values.push(taken);
                        index += 1;
                    }
                    None if value.arity == Arity::One => {
                        return Err(fail(format!("--{} needs {}", option.long, value.name)));
                    }
                    None => {}
                }
            }
            parsed.options.push((option.long, values));
        }
    }
    check_arguments(arguments, &parsed.positional).map_err(fail)?;
    Ok(parsed)
}

/// Checks the number of positional words, and each word's choices.
fn check_arguments(arguments: &[Argument], words: &[&str]) -> Result<(), String> {
    let required = arguments.iter().filter(|a| a.arity == Arity::One).count();
    let unbounded = arguments.iter().any(|a| matches!(a.arity, Arity::Many | Arity::Rest));
    if words.len() < required {
        let missing = arguments.iter().filter(|a| a.arity == Arity::One).nth(words.len());
        return Err(format!("{} is missing", missing.map_or("an argument", |a| a.name)));
    }
    if !unbounded && words.len() > arguments.len() {
        let extra = words[arguments.len()];
        return Err(if arguments.is_empty() {
            format!("unexpected `{extra}`; it takes no arguments")
        } else {
            format!("unexpected `{extra}`")
        });
    }
    // Words fill the required arguments first, then the optional ones, in order.
    let mut optional_left = words.len() - required;
    let mut position = 0;
    for argument in arguments {
        let take = match argument.arity {
            Arity::One => 1,
            Arity::Optional if optional_left > 0 => {
                optional_left -= 1;
                1
            }
            Arity::Optional => 0,
            Arity::Many | Arity::Rest => words.len() - position,
        };
        for word in &words[position..position + take] {
            if !argument.choices.is_empty() && !argument.choices.contains(word) {
                return Err(format!(
                    "`{word}` is not a valid {}; valid: {}",
                    argument.name,
                    argument.choices.join(", ")
                ));
            }
        }
        position += take;
    }
    Ok(())
}

fn argument_usage(argument: &Argument) -> String {
    let name = if argument.choices.is_empty() || argument.choices.len() > 6 {
        argument.name.to_owned()
    } else {
        argument.choices.join("|")
    };
    match argument.arity {
        Arity::One => name,
        Arity::Optional => format!("[{name}]"),
        Arity::Many | Arity::Rest => format!("[{name}...]"),
    }
}

fn option_usage(option: &OptionSpec) -> String {
    let mut text = match option.short {
        Some(short) => format!("-{short}|--{}", option.long),
        None => format!("--{}", option.long),
    };
    for value in option.values {
        text.push(' ');
        text.push_str(&argument_usage(value));
    }
    text
}

fn form_usage(options: &[OptionSpec], arguments: &[Argument]) -> String {
    let mut parts: Vec<String> = Vec::new();
    if !options.is_empty() {
        if options.len() <= 4 {
            parts.extend(options.iter().map(|option| format!("[{}]", option_usage(option))));
        } else {
            parts.push("[OPTIONS]".into());
        }
    }
    parts.extend(arguments.iter().map(argument_usage));
    parts.join(" ")
}

/// The usage line of a command, or of one of its subcommands.
pub fn usage_line(spec: &CommandSpec, subcommand: Option<&Subcommand>) -> String {
    if let Some(sub) = subcommand {
        let form = form_usage(sub.options, sub.arguments);
        return [spec.name, sub.name, &form]
            .iter()
            .filter(|part| !part.is_empty())
            .copied()
            .collect::<Vec<_>>()
            .join(" ");
    }
    let mut forms = Vec::new();
    let own = form_usage(spec.options, spec.arguments);
    if !spec.subcommands.is_empty() {
        let names: Vec<&str> = spec.subcommands.iter().map(|sub| sub.name).collect();
        forms.push(format!("{} {} ...", spec.name, names.join("|")));
        if !own.is_empty() {
            forms.push(format!("{} {own}", spec.name));
        }
    } else if own.is_empty() {
        forms.push(spec.name.to_owned());
    } else {
        forms.push(format!("{} {own}", spec.name));
    }
    forms.join(" | ")
}

fn help_line(text: &mut String, left: &str, help: &str) {
    if left.len() >= 24 {
        text.push_str(&format!("  {left}\n  {:24}{help}\n", ""));
    } else {
        text.push_str(&format!("  {left:<24}{help}\n"));
    }
}

fn option_left(option: &OptionSpec) -> String {
    let mut left = match option.short {
        Some(short) => format!("-{short}, --{}", option.long),
        None => format!("    --{}", option.long),
    };
    for value in option.values {
        left.push(' ');
        left.push_str(&argument_usage(value));
    }
    left
}

/// `help COMMAND`: the summary, the usage line, every argument, option and subcommand with
/// its help, the aliases and the notes, all from the declaration.
pub fn help_text(spec: &CommandSpec) -> String {
    let mut text = format!("{}: {}\nusage: {}\n", spec.name, spec.summary, usage_line(spec, None));
    for argument in spec.arguments {
        help_line(&mut text, &argument_usage(argument), argument.help);
    }
    for option in spec.options {
        help_line(&mut text, &option_left(option), option.help);
    }
    if !spec.subcommands.is_empty() {
        text.push_str("subcommands:\n");
        for sub in spec.subcommands {
            let mut left = sub.name.to_owned();
            for alias in sub.aliases {
                left.push_str(&format!(" ({alias})"));
            }
            let form = form_usage(sub.options, sub.arguments);
            if !form.is_empty() {
                left.push(' ');
                left.push_str(&form);
            }
            help_line(&mut text, &left, sub.help);
            for argument in sub.arguments.iter().filter(|a| !a.help.is_empty()) {
                help_line(&mut text, &format!("  {}", argument_usage(argument)), argument.help);
            }
            for option in sub.options {
                help_line(&mut text, &format!("  {}", option_left(option)), option.help);
            }
        }
    }
    if !spec.aliases.is_empty() {
        let aliases: Vec<String> = spec
            .aliases
            .iter()
            .map(|alias| {
                if alias.expands_to.is_empty() {
                    alias.name.to_owned()
                } else {
                    format!("{} ({} {})", alias.name, spec.name, alias.expands_to.join(" "))
                }
            })
            .collect();
        text.push_str(&format!("aliases: {}\n", aliases.join(", ")));
    }
    if !spec.notes.is_empty() {
        text.push_str(spec.notes);
        if !spec.notes.ends_with('\n') {
            text.push('\n');
        }
    }
    text
}

/// The words that may complete the last word of `line` (a command's start, as typed): command
/// names and aliases for the first word; then subcommands, options and the choices of the
/// value or argument being typed. Returns where the completed word starts and the candidates.
pub fn complete(line: &str, commands: &'static [CommandSpec]) -> (usize, Vec<String>) {
    let start = line.rfind(|c: char| c.is_whitespace()).map_or(0, |i| i + 1);
    let partial = &line[start..];
    let words: Vec<&str> = line[..start].split_whitespace().collect();
    let mut candidates: Vec<String> = Vec::new();
    let Some((&first, rest)) = words.split_first() else {
        for spec in commands {
            candidates.push(spec.name.to_owned());
            candidates.extend(spec.aliases.iter().map(|alias| alias.name.to_owned()));
        }
        candidates.retain(|word| word.starts_with(partial));
        candidates.sort();
        candidates.dedup();
        return (start, candidates);
    };
    let Some((spec, expanded)) = commands.iter().find_map(|spec| {
        if spec.name == first {
            return Some((spec, &[][..]));
        }
        spec.aliases.iter().find(|alias| alias.name == first).map(|alias| (spec, alias.expands_to))
    }) else {
        return (start, candidates);
    };
    let mut all: Vec<&str> = expanded.to_vec();
    all.extend_from_slice(rest);
    let subcommand = all.first().and_then(|word| find_subcommand(spec, word));
    let (options, arguments) = match subcommand {
        Some(sub) => (sub.options, sub.arguments),
        None => (spec.options, spec.arguments),
    };
    // The value of the option just typed, when it has choices.
    if let Some(last) = all.last()
        && let Some(option) = options.iter().find(|option| {
            last.strip_prefix("--") == Some(option.long)
                || (last.len() == 2
                    && last.strip_prefix('-').and_then(|s| s.chars().next()) == option.short)
        })
        && let Some(value) = option.values.first()
    {
        candidates.extend(value.choices.iter().map(|choice| (*choice).to_owned()));
    }
    if all.is_empty() {
        candidates.extend(spec.subcommands.iter().map(|sub| sub.name.to_owned()));
    } else if let Some(sub) = subcommand
        && all.len() == 1
    {
        for argument in sub.arguments {
            candidates.extend(argument.choices.iter().map(|choice| (*choice).to_owned()));
        }
    }
    if partial.starts_with('-') {
        candidates.extend(options.iter().map(|option| format!("--{}", option.long)));
    } else if candidates.is_empty() {
        for argument in arguments {
            candidates.extend(argument.choices.iter().map(|choice| (*choice).to_owned()));
        }
    }
    candidates.retain(|word| word.starts_with(partial));
    candidates.sort();
    candidates.dedup();
    (start, candidates)
}
