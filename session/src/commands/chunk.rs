//! `chunk`: learning settings (`chunk always|never|only|except`, `chunk --set NAME VALUE`),
//! and `chunk --save FILE` to write the learned rules as source.

use tern_runtime::Agent;
use tern_runtime::agent::LearningMode;

/// Runs `chunk ARGS...` and returns its reply.
pub fn chunk_command(agent: &mut Agent, args: &[&str]) -> Result<String, String> {
    let settings = agent.learning_mut();
    match args {
        [] => Ok(format!(
            "Learns rules in states: {}\nbottom-only: {}\nmax-chunks: {}\nallow-local-negations: {}\n",
            settings.mode.name(),
            on_off(settings.bottom_only),
            settings.max_chunks,
            on_off(settings.allow_local_negations),
        )),
        [mode] if !mode.starts_with('-') => {
            settings.mode = match *mode {
                "never" | "off" | "disable" => LearningMode::Never,
                "always" | "on" | "enable" => LearningMode::Always,
                "only" | "flagged" => LearningMode::Only,
                "except" | "unflagged" => LearningMode::Except,
                other => {
                    return Err(format!(
                        "chunk: `{other}` is not a learning mode; valid: always never only except"
                    ));
                }
            };
            Ok(format!("Learns rules in states: {}\n", settings.mode.name()))
        }
        ["--set" | "-s", name, value] => {
            match *name {
                "bottom-only" => settings.bottom_only = parse_on_off(value, name)?,
                "allow-local-negations" => {
                    settings.allow_local_negations = parse_on_off(value, name)?
                }
                "max-chunks" => {
                    settings.max_chunks =
                        value.parse().ok().filter(|&n: &u32| n > 0).ok_or_else(|| {
                            format!(
                                "chunk --set max-chunks: `{value}` is not a positive whole number"
                            )
                        })?
                }
                other => {
                    return Err(format!(
                        "chunk --set: unknown setting `{other}`; valid: bottom-only max-chunks allow-local-negations"
                    ));
                }
            }
            Ok(String::new())
        }
        ["--save", path] => {
            let text = agent.learned_rules_source();
            std::fs::write(path, &text)
                .map_err(|error| format!("chunk --save: cannot write `{path}`: {error}"))?;
            Ok(String::new())
        }
        _ => Err(
            "usage: chunk [always|never|only|except] | chunk --set NAME VALUE | chunk --save FILE"
                .into(),
        ),
    }
}

fn on_off(value: bool) -> &'static str {
    if value { "on" } else { "off" }
}

fn parse_on_off(value: &str, name: &str) -> Result<bool, String> {
    match value {
        "on" | "true" | "yes" => Ok(true),
        "off" | "false" | "no" => Ok(false),
        other => Err(format!("chunk --set {name}: `{other}` is not on or off")),
    }
}
