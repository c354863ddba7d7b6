//! The commands a [`Session`] understands: how a word names one (its name, Soar's aliases, an
//! unambiguous prefix), and the interpreter that parses its words and runs it.
//!
//! Every command is declared once in [`table::COMMANDS`] (see [`spec`]): parsing, `help`,
//! `COMMAND ?`, the REPL's completion ([`complete`]) and the usage line of an error all come
//! from that declaration. Each command is one method of [`Session`], in the module of its area
//! (`control`: running and settings; `print`: working memory and productions; `production`:
//! firing counts, excise, matches; `preferences`; `stats`; `visualize`; `chunk`; `explain`;
//! `memory`: smem and epmem; `places`: the working directory and its stack; `more`: `wm`,
//! `rl`, `gp`, `output`, `load`, `save`, `debug`, `time`, `svs`, `alias`). Adding a command is
//! one declaration, one arm in [`Session::dispatch`] and one method; the method receives the
//! words already parsed.

mod chunk;
mod control;
mod explain;
mod find;
pub(crate) mod memory;
mod more;
mod places;
mod preferences;
mod print;
mod production;
pub(crate) mod spec;
mod stats;
pub(crate) mod table;
mod visualize;

pub(crate) use print::rule_command;
pub use stats::{CycleMaxima, CycleSample};

use crate::session::{CommandError, Session};

pub use spec::{Alias, Argument, Arity, CommandSpec, OptionSpec, Subcommand};
pub use table::COMMANDS;

/// What a word names: a command, and the words put before the user's (an alias's expansion).
#[derive(Debug, Clone)]
pub struct Resolved {
    pub spec: &'static CommandSpec,
    pub prefix_args: Vec<String>,
}

fn spec(name: &str) -> Option<&'static CommandSpec> {
    COMMANDS.iter().find(|spec| spec.name == name)
}

/// The declaration of a command, by its name.
pub fn command_spec(name: &str) -> Option<&'static CommandSpec> {
    spec(name)
}

/// Finds the command a word names: a command name, one of Soar's aliases, or an unambiguous
/// prefix of a command name (as Soar's command line accepts them). A word that is itself a
/// Soar command Tern does not provide is refused by name, never taken as a prefix of another.
pub fn resolve(word: &str) -> Result<Resolved, CommandError> {
    if let Some(spec) = spec(word) {
        return Ok(Resolved { spec, prefix_args: Vec::new() });
    }
    for spec in COMMANDS {
        if let Some(alias) = spec.aliases.iter().find(|alias| alias.name == word) {
            let prefix_args = alias.expands_to.iter().map(|word| (*word).to_owned()).collect();
            return Ok(Resolved { spec, prefix_args });
        }
    }
    if let Some((_, instead)) = table::NOT_PROVIDED.iter().find(|(name, _)| *name == word) {
        return Err(CommandError::NotProvided {
            name: word.to_owned(),
            instead: (*instead).to_owned(),
        });
    }
    let candidates: Vec<&'static CommandSpec> =
        COMMANDS.iter().filter(|spec| !word.is_empty() && spec.name.starts_with(word)).collect();
    match candidates.as_slice() {
        [spec] => Ok(Resolved { spec, prefix_args: Vec::new() }),
        [] => Err(CommandError::Unknown { name: word.to_owned(), nearest: nearest(word) }),
        several => Err(CommandError::Ambiguous {
            word: word.to_owned(),
            candidates: several.iter().map(|spec| spec.name).collect::<Vec<_>>().join(", "),
        }),
    }
}

/// The known command name closest to `word` (by edit distance), when one is close.
fn nearest(word: &str) -> Option<&'static str> {
    let names = COMMANDS
        .iter()
        .flat_map(|spec| std::iter::once(spec.name).chain(spec.aliases.iter().map(|a| a.name)));
    names
        .filter(|name| name.len() > 1)
        .map(|name| (edit_distance(word, name), name))
        .filter(|(distance, name)| *distance <= (name.len().max(word.len()) / 3).max(1))
        .min()
        .map(|(_, name)| name)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut previous = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let here = row[j + 1];
            row[j + 1] = (row[j + 1] + 1).min(row[j] + 1).min(previous + usize::from(ca != *cb));
            previous = here;
        }
    }
    row[b.len()]
}

/// What the REPL may complete the last word of `line` with (a command line typed so far):
/// where the word starts and the candidates, read from the declarations.
pub fn complete(line: &str) -> (usize, Vec<String>) {
    spec::complete(line, COMMANDS)
}

/// Parses a count option's value.
pub(crate) fn parse_number<T: std::str::FromStr>(
    command: &str,
    what: &str,
    text: &str,
) -> Result<T, CommandError> {
    text.parse().map_err(|_| {
        CommandError::Usage(format!(
            "{command}: `{text}` is not a valid {what}; give a whole number"
        ))
    })
}

impl Session {
    /// Finds the command a word names, the user's aliases (`alias`) after the command names.
    pub(crate) fn resolve_word(&self, word: &str) -> Result<Resolved, CommandError> {
        if spec(word).is_none()
            && let Some(words) = self.aliases.get(word)
            && let Some((first, rest)) = words.split_first()
        {
            let mut resolved = resolve(first)?;
            resolved.prefix_args.extend(rest.iter().cloned());
            return Ok(resolved);
        }
        resolve(word)
    }

    /// Runs a command named by `name` (a name, alias or prefix) with its words: the words are
    /// parsed against the command's declaration, and its method gets what was parsed.
    pub(crate) fn dispatch(&mut self, name: &str, args: &[&str]) -> Result<(), CommandError> {
        let resolved = self.resolve_word(name)?;
        let mut words: Vec<&str> = resolved.prefix_args.iter().map(String::as_str).collect();
        words.extend_from_slice(args);
        let spec = resolved.spec;
        self.current_command = spec.name;
        // `COMMAND ?` is the command's help, unless the command has a `?` of its own (a
        // settings table with the current values: `chunk ?`, `soar ?`, `explain ?`, `trace ?`).
        let own_question = spec::find_subcommand(spec, "?").is_some() || spec.name == "watch";
        if words == ["?"] && !own_question {
            self.reply(&spec::help_text(spec));
            return Ok(());
        }
        let parsed = spec::parse(spec, &words)?;
        match spec.name {
            "run" => self.run_command(&parsed),
            "step" => self.step(),
            "init" => self.init(),
            "print" => self.print(&parsed),
            "wmes" => self.print_wmes(&parsed),
            "matches" => self.matches(&parsed),
            "preferences" => self.preferences(&parsed),
            "production" => self.production(&parsed),
            "excise" => self.excise(&parsed),
            "watch" => self.watch(&parsed),
            "stats" => self.stats(&parsed),
            "soar" => self.soar(&parsed),
            "decide" => self.decide(&parsed),
            "srand" => self.srand(parsed.positional.first().copied()),
            "source" => self.source_command(&parsed),
            "echo" => self.echo(&parsed),
            "chunk" => self.chunk(&parsed),
            "multi-attributes" => self.multi_attributes(&parsed.positional),
            "visualize" => self.visualize(&parsed),
            "help" => self.help(parsed.positional.first().copied()),
            "smem" => {
                let reply = memory::smem(&mut self.agent, &parsed)?;
                self.reply(&reply);
                Ok(())
            }
            "epmem" => {
                let reply = memory::epmem(&mut self.agent, &parsed)?;
                self.reply(&reply);
                Ok(())
            }
            "explain" => self.explain(&parsed),
            "wm" => self.wm(&parsed),
            "rl" => self.rl(&parsed),
            "gp" => self.gp(&parsed),
            "output" => self.output_command(&parsed),
            "load" => self.load(&parsed),
            "save" => self.save(&parsed),
            "debug" => self.debug(&parsed),
            "time" => self.time(&parsed.positional),
            "svs" => self.svs(&parsed),
            "alias" => self.alias(&parsed),
            "pwd" => self.pwd(),
            "cd" => self.cd(parsed.positional.first().copied()),
            "pushd" => self.pushd(parsed.positional[0]),
            "popd" => self.popd(),
            "dirs" => self.dirs(),
            "ls" => self.ls(),
            other => Err(CommandError::Unknown { name: other.to_owned(), nearest: None }),
        }
    }

    fn help(&mut self, name: Option<&str>) -> Result<(), CommandError> {
        let Some(name) = name else {
            let mut text = String::from("Commands (an unambiguous prefix of a name works too):\n");
            for spec in COMMANDS {
                let mut names = spec.name.to_owned();
                let aliases: Vec<&str> = spec.aliases.iter().map(|alias| alias.name).collect();
                if !aliases.is_empty() {
                    names.push_str(&format!(" ({})", aliases.join(", ")));
                }
                if names.len() > 34 {
                    text.push_str(&format!("  {names}\n  {:34} {}\n", "", spec.summary));
                } else {
                    text.push_str(&format!("  {names:<34} {}\n", spec.summary));
                }
            }
            text.push_str("Use `help COMMAND` (or `COMMAND ?`) for a command's options.\n");
            self.reply(&text);
            return Ok(());
        };
        let resolved = self.resolve_word(name)?;
        let mut text = spec::help_text(resolved.spec);
        if !resolved.prefix_args.is_empty() {
            text = format!(
                "`{name}` stands for `{} {}`\n{text}",
                resolved.spec.name,
                resolved.prefix_args.join(" ")
            );
        }
        self.reply(&text);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::spec::{Arity, help_text, parse};
    use super::*;

    #[test]
    fn names_aliases_and_prefixes_resolve_as_in_soar() {
        let name = |word: &str| resolve(word).map(|r| r.spec.name).ok();
        assert_eq!(name("print"), Some("print"));
        assert_eq!(name("p"), Some("print"));
        assert_eq!(name("pref"), Some("preferences"));
        assert_eq!(name("st"), Some("stats"));
        let step = resolve("s").ok();
        assert_eq!(step.map(|r| (r.spec.name, r.prefix_args)), Some(("run", vec!["1".to_owned()])));
        assert_eq!(name("pri"), Some("print"));
        assert_eq!(name("vis"), Some("visualize"));
        assert!(matches!(resolve("pr"), Err(CommandError::Ambiguous { .. })));
        assert!(matches!(resolve("frobnicate"), Err(CommandError::Unknown { .. })));
    }

    /// `wm` is a Soar command, not a prefix of `wmes`; a Soar command Tern does not provide
    /// is refused by its name.
    #[test]
    fn a_soar_command_is_never_a_prefix_of_another() {
        let name = |word: &str| resolve(word).map(|r| r.spec.name).ok();
        assert_eq!(name("wm"), Some("wm"));
        assert_eq!(name("aw"), Some("wm"));
        assert_eq!(name("pf"), Some("production"));
        assert_eq!(name("gds-print"), Some("print"));
        assert_eq!(name("select"), Some("decide"));
        assert_eq!(name("version"), Some("soar"));
        assert_eq!(name("time"), Some("time"));
        assert_eq!(name("alias"), Some("alias"));
        let refused = resolve("rete-net").unwrap_err().to_string();
        assert!(
            refused.contains("`rete-net` is a Soar command that Tern does not provide"),
            "{refused}"
        );
        let unknown = resolve("prnt").unwrap_err().to_string();
        assert_eq!(
            unknown,
            "unknown command `prnt`; did you mean `print`? `help` lists the commands"
        );
    }

    #[test]
    fn options_accept_long_short_combined_and_old_style() {
        let print = command_spec("print").expect("declared");
        let parsed = parse(print, &["-fc", "-depth", "3", "s1"]).unwrap();
        assert!(parsed.has("full") && parsed.has("chunks"));
        assert_eq!(parsed.value("depth"), Some("3"));
        assert_eq!(parsed.positional, vec!["s1"]);
        let error = parse(print, &["--bogus"]).unwrap_err().to_string();
        assert_eq!(
            error,
            "print: unknown option `--bogus`; usage: print [OPTIONS] [WHAT...]; `help print` lists the options"
        );
        let chunk = command_spec("chunk").expect("declared");
        let parsed = parse(chunk, &["max-chunks", "50"]).unwrap();
        assert_eq!(parsed.subcommand_name(), Some("max-chunks"));
        assert_eq!(parsed.positional, vec!["50"]);
        let error = parse(chunk, &["bottom-only", "maybe"]).unwrap_err().to_string();
        assert!(error.starts_with("chunk bottom-only: `maybe` is not a valid on|off"), "{error}");
    }

    /// A word for each value of an option: its first choice, or a number.
    fn sample_values(option: &OptionSpec) -> Vec<&'static str> {
        option
            .values
            .iter()
            .filter(|value| value.arity != Arity::Optional || !value.choices.is_empty())
            .map(|value| value.choices.first().copied().unwrap_or("1"))
            .collect()
    }

    /// Every declared option, of every command and subcommand, parses in its long and short
    /// forms, and appears in its command's help.
    #[test]
    fn every_declared_option_parses_and_is_in_its_help() {
        for spec in COMMANDS {
            let help = help_text(spec);
            let forms: Vec<(Option<&Subcommand>, &[OptionSpec])> =
                std::iter::once((None, spec.options))
                    .chain(spec.subcommands.iter().map(|sub| (Some(sub), sub.options)))
                    .collect();
            for (subcommand, options) in forms {
                for option in options {
                    assert!(
                        help.contains(&format!("--{}", option.long)),
                        "`help {}` names --{}:\n{help}",
                        spec.name,
                        option.long
                    );
                    let mut spellings = vec![format!("--{}", option.long)];
                    if let Some(short) = option.short {
                        spellings.push(format!("-{short}"));
                    }
                    for spelling in spellings {
                        let mut words: Vec<&str> =
                            subcommand.map(|sub| sub.name).into_iter().collect();
                        words.push(&spelling);
                        words.extend(sample_values(option));
                        let arguments = subcommand.map_or(spec.arguments, |sub| sub.arguments);
                        let required = arguments.iter().filter(|a| a.arity == Arity::One);
                        words.extend(required.map(|a| a.choices.first().copied().unwrap_or("x")));
                        let parsed = parse(spec, &words).unwrap_or_else(|error| {
                            panic!("`{} {}` parses: {error}", spec.name, words.join(" "))
                        });
                        assert!(
                            parsed.has(option.long),
                            "`{} {}` has --{}",
                            spec.name,
                            words.join(" "),
                            option.long
                        );
                    }
                }
            }
            for sub in spec.subcommands {
                assert!(help.contains(sub.name), "`help {}` names {}", spec.name, sub.name);
            }
        }
    }

    /// No command declares two options with one short or long form.
    #[test]
    fn option_forms_are_unique_within_a_command() {
        for spec in COMMANDS {
            let forms =
                std::iter::once(spec.options).chain(spec.subcommands.iter().map(|s| s.options));
            for options in forms {
                for (index, option) in options.iter().enumerate() {
                    for other in &options[index + 1..] {
                        assert_ne!(option.long, other.long, "{}", spec.name);
                        if option.short.is_some() {
                            assert_ne!(
                                option.short, other.short,
                                "{} --{} --{}",
                                spec.name, option.long, other.long
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn completion_reads_the_declarations() {
        let (start, words) = complete("pri");
        assert_eq!((start, words), (0, vec!["print".to_owned()]));
        let (start, words) = complete("print --ch");
        assert_eq!((start, words), (6, vec!["--chunks".to_owned()]));
        let (_, words) = complete("chunk max-");
        assert_eq!(words, vec!["max-chunks".to_owned(), "max-dupes".to_owned()]);
        let (_, words) = complete("chunk bottom-only ");
        assert_eq!(words, vec!["off".to_owned(), "on".to_owned()]);
    }
}
