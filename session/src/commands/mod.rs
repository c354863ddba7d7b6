//! The commands a [`Session`] understands: their names, Soar's aliases, unambiguous prefixes,
//! help texts, and the option parsing they share.
//!
//! Each command is one method of [`Session`], in the module of its area (`control`: running
//! and settings; `print`: working memory and productions; `production`: firing counts,
//! excise, matches; `preferences`; `stats`; `visualize`). [`COMMANDS`] is the table the
//! interpreter and `help` read; adding a command is one entry there, one arm in
//! [`Session::dispatch`] and one method.

mod chunk;
mod control;
mod explain;
pub(crate) mod memory;
mod preferences;
mod print;
mod production;
mod stats;
mod visualize;

pub(crate) use print::rule_command;
pub use stats::{CycleMaxima, CycleSample};

use crate::session::{CommandError, Session};

/// One command: its name, aliases, and help.
#[derive(Debug, Clone, Copy)]
pub struct CommandSpec {
    pub name: &'static str,
    /// Other names that mean exactly this command.
    pub aliases: &'static [&'static str],
    pub usage: &'static str,
    pub summary: &'static str,
    /// Option lines for `help COMMAND`.
    pub details: &'static str,
}

/// Soar's aliases that stand for a command with arguments: `s` is `run 1`.
pub const EXPANDING_ALIASES: &[(&str, &[&str])] = &[
    ("s", &["run", "1"]),
    ("d", &["run", "-d", "1"]),
    ("e", &["run", "-e", "1"]),
    ("pc", &["print", "--chunks"]),
    ("ps", &["print", "--stack"]),
    ("wmes", &["print", "--depth", "0", "--internal"]),
    ("is", &["init"]),
    ("init-soar", &["init"]),
    ("stop-soar", &["soar", "stop"]),
    ("stop", &["soar", "stop"]),
    ("interrupt", &["soar", "stop"]),
    ("firing-counts", &["production", "firing-counts"]),
    ("fc", &["production", "firing-counts"]),
    ("ex", &["excise"]),
];

/// Every command Tern accepts, in the order `help` lists them.
pub const COMMANDS: &[CommandSpec] = &[
    CommandSpec {
        name: "run",
        aliases: &["r"],
        usage: "run [N] [-d|-e|-p|-o] [-f]",
        summary: "run the agent: N decisions (the default), elaborations, phases or outputs",
        details: "  N                 how many units (without a unit: decisions; without N: forever)\n  -d, --decision    count decision cycles; stops before the stop phase (soar stop-phase)\n  -e, --elaboration count elaboration waves (input, decision and output count one each)\n  -p, --phase       count phases\n  -o, --output      count output phases that changed the output link\n  -f, --forever     run until the agent halts or is interrupted (Ctrl-C in the REPL)",
    },
    CommandSpec {
        name: "step",
        aliases: &[],
        usage: "step",
        summary: "run one decision cycle (run -d 1)",
        details: "",
    },
    CommandSpec {
        name: "init",
        aliases: &[],
        usage: "init",
        summary: "reinitialize the agent: working memory, goals and counters (init-soar)",
        details: "",
    },
    CommandSpec {
        name: "print",
        aliases: &["p"],
        usage: "print [options] [ID | TIMETAG | RULE | (ID ^ATTR VALUE)]",
        summary: "print working memory, productions or the goal stack",
        details: "  ID                an object, with --depth N levels below it (default 1)\n  TIMETAG           the object of that WME\n  (ID ^ATTR VALUE)  the objects of the WMEs that match; `*` matches anything, a final `+` only acceptable preferences\n  RULE              a production as canonical source\n  -d, --depth N     how many levels of objects to print\n  -t, --tree        one WME per line, each followed by what it leads to\n  -i, --internal    WMEs with their time tags, one per line; rules in match order\n  -e, --exact       with a pattern: only the matching WMEs\n  -a, --all         the names of every production\n  -c, --chunks      chunks      -j, --justifications  justifications\n  -D, --defaults    default rules  -u, --user  user rules  -r, --rl  RL rules  -T, --template  templates\n  -f, --full        with -a -c -j -D -u -r -T: whole productions, not names\n  -s, --stack       the goal stack     -S, --states  states only   -o, --operators  operators only",
    },
    CommandSpec {
        name: "wmes",
        aliases: &[],
        usage: "wmes [ID | (ID ^ATTR VALUE)]",
        summary: "WMEs with time tags (print --depth 0 --internal)",
        details: "",
    },
    CommandSpec {
        name: "matches",
        aliases: &[],
        usage: "matches [RULE] [--assertions|--retractions] [--names|--timetags|--wmes]",
        summary: "the match set, or how far one rule matches, condition by condition",
        details: "  RULE              partial matches per condition; `>>>>` marks the first condition nothing matches\n  -a, --assertions  only what will fire\n  -r, --retractions only what will retract\n  -n, --names       names only (the default)\n  -t, --timetags    with the time tags of the matched WMEs\n  -w, --wmes        with the matched WMEs",
    },
    CommandSpec {
        name: "preferences",
        aliases: &["pref"],
        usage: "preferences [ID] [ATTR] [--names|--timetags|--wmes] [--object]",
        summary: "the preferences for a slot (default: the bottom state's operator), with support",
        details: "  ID ATTR           the slot (ID defaults to the bottom state, ATTR to operator)\n  -n, --names       with the rule behind each preference\n  -t, --timetags    with the rule and the time tags of what it matched\n  -w, --wmes        with the rule and the WMEs it matched\n  -o, --object      every slot of ID",
    },
    CommandSpec {
        name: "production",
        aliases: &[],
        usage: "production firing-counts|excise|matches|optimize-attribute|find ...",
        summary: "production subcommands, as Soar 9.6 spells them",
        details: "  production firing-counts [N | NAME]\n  production excise NAME | --all | --chunks | --default | --user | --rl | --never-fired\n  production matches ...   (as `matches`)\n  production optimize-attribute [ATTR [N]]   (as `multi-attributes`)",
    },
    CommandSpec {
        name: "excise",
        aliases: &[],
        usage: "excise NAME... | --all | --chunks | --default | --user | --rl | --never-fired",
        summary: "remove productions; their instantiations retract",
        details: "  NAME              the named productions\n  -a, --all         every production\n  -c, --chunks      chunks and justifications\n  -d, --default     default rules\n  -u, --user        user rules\n  -r, --rl          RL rules\n  -n, --never-fired productions that never fired",
    },
    CommandSpec {
        name: "watch",
        aliases: &["w", "trace"],
        usage: "watch [LEVEL] [-d|-p|-P|-w|-r] [0|1|on|off]",
        summary: "what the trace shows: a level from 0 to 5, or categories",
        details: "  LEVEL, -l N       0 nothing, 1 decisions, 2 phases, 3 rule firings, 4 WME changes, 5 preferences\n  -d, --decisions   decisions         -p, --phases      phases and state removals\n  -r, --productions rule firings      -w, --wmes        WME changes\n  -P, --preferences preferences       -n, --none        nothing\n  each category option may be followed by 0/off or 1/on (default on)",
    },
    CommandSpec {
        name: "stats",
        aliases: &["st"],
        usage: "stats [--rete] [--memory] [--max] [--cycle] [--cycle-csv] [--track|--stop-track] [--reset]",
        summary: "counters of the run: decisions, firings, WME changes, working-memory size",
        details: "  -r, --rete        the Rete network: nodes by kind, alpha memories, tokens\n  -m, --memory      memory in use: WMEs, preferences, instantiations, tokens\n  -M, --max         the largest single decision cycle: time, WME changes, firings\n  -c, --cycle       per-cycle statistics as a table\n  -C, --cycle-csv   per-cycle statistics as CSV\n  -T, --track       record per-cycle statistics (off until asked, as in Soar)\n  -t, --stop-track  stop recording them\n  -R, --reset       forget the per-cycle statistics",
    },
    CommandSpec {
        name: "soar",
        aliases: &[],
        usage: "soar init | stop | stop-phase [PHASE] | max-elaborations [N] | max-goal-depth [N] | max-wm-size [N] | max-memory [SIZE|off]",
        summary: "agent settings and control",
        details: "  stop-phase PHASE  where run -d stops: input, propose, decide, apply (default), output",
    },
    CommandSpec {
        name: "decide",
        aliases: &[],
        usage: "decide indifferent-selection [POLICY] | numeric-indifferent-mode --sum|--avg | set-random-seed N",
        summary: "how indifferent operators are chosen",
        details: "",
    },
    CommandSpec {
        name: "srand",
        aliases: &[],
        usage: "srand [SEED]",
        summary: "seed the random numbers",
        details: "",
    },
    CommandSpec {
        name: "source",
        aliases: &[],
        usage: "source FILE",
        summary: "load a rule file and run its commands (paths relative to the sourcing file)",
        details: "",
    },
    CommandSpec {
        name: "echo",
        aliases: &[],
        usage: "echo TEXT...",
        summary: "print the words",
        details: "",
    },
    CommandSpec {
        name: "chunk",
        aliases: &[],
        usage: "chunk never|always|...",
        summary: "learning settings",
        details: "",
    },
    CommandSpec {
        name: "multi-attributes",
        aliases: &[],
        usage: "multi-attributes [ATTR [N]]",
        summary: "declare that an attribute has many values, to order rules loaded later; list them",
        details: "  ATTR              an attribute (a symbolic constant)\n  N                 about how many values it has at once, a whole number above 0 (default 10)\n  Applies to rules loaded after it, as in Soar; `production optimize-attribute` is the same command.",
    },
    CommandSpec {
        name: "visualize",
        aliases: &[],
        usage: "visualize wm|rete FILE [--depth N] [--id ID]",
        summary: "write working memory or the Rete network as a Graphviz file",
        details: "  wm FILE           working memory from the top state (or --id ID), --depth N levels (default: all)\n  rete FILE         the network: alpha memories, beta nodes, productions",
    },
    CommandSpec {
        name: "help",
        aliases: &["?", "h", "man"],
        usage: "help [COMMAND]",
        summary: "the list of commands, or one command's options",
        details: "",
    },
    CommandSpec {
        name: "smem",
        aliases: &[],
        usage: "smem --enable | --add {...} | --set NAME VALUE | ...",
        summary: "semantic memory (see docs/LANGUAGE.md, Semantic and episodic memory)",
        details: "",
    },
    CommandSpec {
        name: "epmem",
        aliases: &[],
        usage: "epmem --set NAME VALUE | --print N | ...",
        summary: "episodic memory (see docs/LANGUAGE.md, Semantic and episodic memory)",
        details: "",
    },
    CommandSpec {
        name: "explain",
        aliases: &[],
        usage: "explain [NAME] | explain chunk NAME",
        summary: "how a chunk or justification was learned: the substate's firings, and which WMEs became which conditions",
        details: "  NAME              a chunk or justification (without it: the learned rules that can be explained)",
    },
];

/// What a word names: a command, possibly with arguments to put before the user's.
#[derive(Debug, Clone, Copy)]
pub struct Resolved {
    pub spec: &'static CommandSpec,
    pub prefix_args: &'static [&'static str],
}

fn spec(name: &str) -> Option<&'static CommandSpec> {
    COMMANDS.iter().find(|spec| spec.name == name)
}

/// Finds the command a word names: a command name, an alias, or an unambiguous prefix of a
/// command name (as Soar's command line accepts them).
pub fn resolve(word: &str) -> Result<Resolved, CommandError> {
    if let Some(spec) = spec(word) {
        return Ok(Resolved { spec, prefix_args: &[] });
    }
    if let Some((_, expansion)) = EXPANDING_ALIASES.iter().find(|(alias, _)| *alias == word)
        && let Some((name, args)) = expansion.split_first()
        && let Some(spec) = spec(name)
    {
        return Ok(Resolved { spec, prefix_args: args });
    }
    if let Some(spec) = COMMANDS.iter().find(|spec| spec.aliases.contains(&word)) {
        return Ok(Resolved { spec, prefix_args: &[] });
    }
    let candidates: Vec<&'static CommandSpec> =
        COMMANDS.iter().filter(|spec| !word.is_empty() && spec.name.starts_with(word)).collect();
    match candidates.as_slice() {
        [spec] => Ok(Resolved { spec, prefix_args: &[] }),
        [] => Err(CommandError::Unknown(word.to_owned())),
        several => Err(CommandError::Ambiguous {
            word: word.to_owned(),
            candidates: several.iter().map(|spec| spec.name).collect::<Vec<_>>().join(", "),
        }),
    }
}

/// One option a command takes.
#[derive(Debug, Clone, Copy)]
pub(crate) struct OptionSpec {
    pub long: &'static str,
    pub short: Option<char>,
    /// Takes the next word as its value.
    pub takes_value: bool,
}

pub(crate) const fn flag(long: &'static str, short: char) -> OptionSpec {
    OptionSpec { long, short: Some(short), takes_value: false }
}

pub(crate) const fn valued(long: &'static str, short: char) -> OptionSpec {
    OptionSpec { long, short: Some(short), takes_value: true }
}

/// A command's words after option parsing.
#[derive(Debug, Default)]
pub(crate) struct Parsed<'a> {
    /// Options given, by long name, with their values, in order.
    pub options: Vec<(&'static str, Option<&'a str>)>,
    pub positional: Vec<&'a str>,
}

impl<'a> Parsed<'a> {
    pub fn has(&self, long: &str) -> bool {
        self.options.iter().any(|(name, _)| *name == long)
    }

    pub fn value(&self, long: &str) -> Option<&'a str> {
        self.options.iter().rev().find(|(name, _)| *name == long).and_then(|(_, value)| *value)
    }
}

/// Splits a command's words into options and positional words. Long options are `--name`
/// (or Soar's older `-name`), short ones `-x`, and several short flags may share one dash
/// (`-fc`). A word that is a negative number is positional.
pub(crate) fn parse_options<'a>(
    command: &str,
    args: &[&'a str],
    specs: &[OptionSpec],
) -> Result<Parsed<'a>, CommandError> {
    let valid = || {
        specs
            .iter()
            .map(|spec| match spec.short {
                Some(short) => format!("-{short}/--{}", spec.long),
                None => format!("--{}", spec.long),
            })
            .collect::<Vec<_>>()
            .join(" ")
    };
    let mut parsed = Parsed::default();
    let mut index = 0;
    while index < args.len() {
        let word = args[index];
        index += 1;
        let is_number = word.parse::<f64>().is_ok();
        if !word.starts_with('-') || word == "-" || is_number {
            parsed.positional.push(word);
            continue;
        }
        let long_name = word.strip_prefix("--").or_else(|| {
            let name = &word[1..];
            (name.len() > 1 && specs.iter().any(|spec| spec.long == name)).then_some(name)
        });
        let found: Vec<&OptionSpec> = match long_name {
            Some(name) => {
                let spec = specs.iter().find(|spec| spec.long == name).ok_or_else(|| {
                    CommandError::Usage(format!(
                        "{command}: unknown option `{word}`; valid: {}",
                        valid()
                    ))
                })?;
                vec![spec]
            }
            None => word[1..]
                .chars()
                .map(|short| {
                    specs.iter().find(|spec| spec.short == Some(short)).ok_or_else(|| {
                        CommandError::Usage(format!(
                            "{command}: unknown option `-{short}`; valid: {}",
                            valid()
                        ))
                    })
                })
                .collect::<Result<_, _>>()?,
        };
        for spec in found {
            let value = if spec.takes_value {
                let Some(value) = args.get(index) else {
                    return Err(CommandError::Usage(format!(
                        "{command}: --{} needs a value",
                        spec.long
                    )));
                };
                index += 1;
                Some(*value)
            } else {
                None
            };
            parsed.options.push((spec.long, value));
        }
    }
    Ok(parsed)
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
    /// Runs a command named by `name` (a name, alias or prefix) with its words.
    pub(crate) fn dispatch(&mut self, name: &str, args: &[&str]) -> Result<(), CommandError> {
        let resolved = resolve(name)?;
        let mut words: Vec<&str> = resolved.prefix_args.to_vec();
        words.extend_from_slice(args);
        let args = words.as_slice();
        self.current_command = resolved.spec.name;
        match resolved.spec.name {
            "run" => self.run_command(args),
            "step" => self.step(args),
            "init" => self.init(args),
            "print" => self.print(args),
            "wmes" => self.print_wmes(args),
            "matches" => self.matches(args),
            "preferences" => self.preferences(args),
            "production" => self.production(args),
            "excise" => self.excise(args),
            "watch" => self.watch(args),
            "stats" => self.stats(args),
            "soar" => self.soar(args),
            "decide" => self.decide(args),
            "srand" => self.srand(args),
            "source" => self.source_command(args),
            "echo" => self.echo(args),
            "chunk" => self.chunk(args),
            "multi-attributes" => self.multi_attributes(args),
            "visualize" => self.visualize(args),
            "help" => self.help(args),
            "smem" => {
                let reply = memory::smem(&mut self.agent, args)?;
                self.reply(&reply);
                Ok(())
            }
            "epmem" => {
                let reply = memory::epmem(&mut self.agent, args)?;
                self.reply(&reply);
                Ok(())
            }
            "explain" => self.explain(args),
            other => Err(CommandError::Unknown(other.to_owned())),
        }
    }

    fn help(&mut self, args: &[&str]) -> Result<(), CommandError> {
        match args {
            [] => {
                let mut text =
                    String::from("Commands (an unambiguous prefix of a name works too):\n");
                for spec in COMMANDS {
                    let mut names = spec.name.to_owned();
                    let aliases: Vec<&str> = spec
                        .aliases
                        .iter()
                        .copied()
                        .chain(
                            EXPANDING_ALIASES
                                .iter()
                                .filter(|(_, expansion)| expansion[0] == spec.name)
                                .map(|(alias, _)| *alias),
                        )
                        .collect();
                    if !aliases.is_empty() {
                        names.push_str(&format!(" ({})", aliases.join(", ")));
                    }
                    text.push_str(&format!("  {names:<34} {}\n", spec.summary));
                }
                text.push_str("Use `help COMMAND` for a command's options.\n");
                self.reply(&text);
                Ok(())
            }
            [name] => {
                let resolved = resolve(name)?;
                let spec = resolved.spec;
                let mut text = format!("{}: {}\nusage: {}\n", spec.name, spec.summary, spec.usage);
                if !resolved.prefix_args.is_empty() {
                    text = format!(
                        "`{name}` stands for `{} {}`\n{text}",
                        spec.name,
                        resolved.prefix_args.join(" ")
                    );
                }
                if !spec.details.is_empty() {
                    text.push_str(spec.details);
                    text.push('\n');
                }
                self.reply(&text);
                Ok(())
            }
            _ => Err(CommandError::Usage("usage: help [COMMAND]".into())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_aliases_and_prefixes_resolve_as_in_soar() {
        assert_eq!(resolve("print").map(|r| r.spec.name).ok(), Some("print"));
        assert_eq!(resolve("p").map(|r| r.spec.name).ok(), Some("print"));
        assert_eq!(resolve("pref").map(|r| r.spec.name).ok(), Some("preferences"));
        assert_eq!(resolve("st").map(|r| r.spec.name).ok(), Some("stats"));
        let step = resolve("s").ok();
        assert_eq!(step.map(|r| (r.spec.name, r.prefix_args)), Some(("run", &["1"][..])));
        assert_eq!(resolve("pri").map(|r| r.spec.name).ok(), Some("print"));
        assert_eq!(resolve("vis").map(|r| r.spec.name).ok(), Some("visualize"));
        assert!(matches!(resolve("pr"), Err(CommandError::Ambiguous { .. })));
        assert!(matches!(resolve("frobnicate"), Err(CommandError::Unknown(_))));
    }

    #[test]
    fn options_accept_long_short_combined_and_old_style() {
        let specs = [flag("full", 'f'), flag("chunks", 'c'), valued("depth", 'd')];
        let parsed = parse_options("print", &["-fc", "-depth", "3", "s1"], &specs).unwrap();
        assert!(parsed.has("full") && parsed.has("chunks"));
        assert_eq!(parsed.value("depth"), Some("3"));
        assert_eq!(parsed.positional, vec!["s1"]);
        let error = parse_options("print", &["--bogus"], &specs).unwrap_err().to_string();
        assert_eq!(
            error,
            "print: unknown option `--bogus`; valid: -f/--full -c/--chunks -d/--depth"
        );
    }
}
