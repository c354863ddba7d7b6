//! `tern bench`: times whole decision cycles, so users can measure Tern without criterion.
//!
//! With no argument it runs the three benchmark agents of rules/bench/ (built into the
//! binary): `count`, which counts to 100,000 with one proposal and one application per
//! decision, `count-step`, the same bare cycle with no limit and no halt (run for exactly
//! 100,000 decisions; Soar 9.6.3 runs it in 0.45 s as a whole process on the project
//! machine), and `hanoi`, Towers of Hanoi with 11 disks. Other agents are given as rule files.
//! Each agent is parsed and loaded into a fresh agent with the trace off (not timed), then run
//! to its `(halt)`, or for its fixed number of decisions (timed); the best of `--runs` runs is
//! reported in decisions per second. `cargo bench -p tern-runtime --bench cycle` measures the
//! same agents with criterion.
//!
//! Only the productions of a file are loaded; its commands (`run`, `watch`, ...) are ignored,
//! since the benchmark decides how the agent runs.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use tern_grammar::ast::Item;
use tern_runtime::{Agent, Loaded, RunUnit, StopReason};
use tern_session::{SourceText, read_source};

use crate::GlobalOptions;
use crate::source_files::report_diagnostics;
use crate::stdout::OutputError;

/// A benchmark agent built into the binary.
struct BuiltIn {
    name: &'static str,
    source: &'static str,
    /// How many decisions to run an agent that never halts; `None` runs it to its `(halt)`.
    decisions: Option<u64>,
}

/// The benchmark agents built into the binary.
const BUILT_IN: [BuiltIn; 3] = [
    BuiltIn { name: "count", source: include_str!("../rules/bench/count.soar"), decisions: None },
    BuiltIn {
        name: "count-step",
        source: include_str!("../rules/bench/count-step.soar"),
        decisions: Some(100_000),
    },
    BuiltIn { name: "hanoi", source: include_str!("../rules/bench/hanoi.soar"), decisions: None },
];

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Agents to time: `count`, `count-step`, `hanoi` (the built-in benchmarks, all three by
    /// default), or rule files whose productions make an agent that halts by itself.
    #[arg(value_name = "AGENT")]
    pub agents: Vec<String>,
    /// How many times to run each agent; the fastest run is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..))]
    pub runs: u32,
    /// Stop an agent that has not halted after this many decisions (and run one that never
    /// halts, `count-step`, for at most this many).
    #[arg(long, default_value_t = 10_000_000)]
    pub max_decisions: u64,
}

/// One agent's figures.
#[derive(Debug)]
struct Timing {
    name: String,
    decisions: u64,
    firings: u64,
    best: Duration,
    /// Halted by itself, or ran all its decisions (`fixed`).
    halted: bool,
    /// Run for a fixed number of decisions rather than to its halt.
    fixed: bool,
}

/// Runs the benchmarks. Exit code: 0 when every agent ran and halted by itself, 1 when an
/// agent could not be loaded or did not halt within `--max-decisions`.
pub fn run(args: &BenchArgs, global: GlobalOptions) -> anyhow::Result<ExitCode> {
    // Each agent with its source and, for one that never halts, how many decisions to run.
    let mut sources: Vec<(String, SourceText, Option<u64>)> = Vec::new();
    let names: Vec<String> = if args.agents.is_empty() {
        BUILT_IN.iter().map(|built_in| built_in.name.to_owned()).collect()
    } else {
        args.agents.clone()
    };
    for name in names {
        let (source, decisions) = match BUILT_IN.iter().find(|built_in| built_in.name == name) {
            Some(built_in) => (
                SourceText {
                    name: format!("<rules/bench/{name}.soar>"),
                    text: built_in.source.to_owned(),
                },
                built_in.decisions,
            ),
            None => (
                read_source(&PathBuf::from(&name)).with_context(|| {
                    format!("`{name}` is neither a built-in benchmark (count, count-step, hanoi) nor a readable rule file")
                })?,
                None,
            ),
        };
        sources.push((name, source, decisions));
    }
    if cfg!(debug_assertions) {
        crate::stdout::write_line(
            "note: this is a debug build; build with --release for meaningful figures",
        )?;
    }
    let mut timings = Vec::new();
    let mut failed = false;
    for (name, source, fixed) in &sources {
        // Load once to check the file; a file with errors is reported and skipped.
        if load(source, global)?.is_none() {
            eprintln!("error: {name}: the rules have errors; `tern check {name}` lists them");
            failed = true;
            continue;
        }
        let mut best: Option<Duration> = None;
        let mut decisions = 0;
        let mut firings = 0;
        let mut halted = true;
        for _ in 0..args.runs {
            let Some(mut agent) = load(source, global)? else { break };
            let started = Instant::now();
            // A fixed count is capped by `--max-decisions` too.
            let budget = fixed.map_or(args.max_decisions, |count| count.min(args.max_decisions));
            let outcome = agent.run(RunUnit::Decisions, Some(budget));
            let elapsed = started.elapsed();
            decisions = agent.stats().decisions;
            firings = agent.stats().firings;
            // An agent run for a fixed number of decisions is done when it has run them.
            halted = match fixed {
                Some(_) => outcome.stop == StopReason::Completed,
                None => outcome.stop == StopReason::Halted,
            };
            best = Some(best.map_or(elapsed, |best| best.min(elapsed)));
            if !halted {
                break;
            }
        }
        if !halted {
            match fixed {
                Some(count) => eprintln!("error: {name} stopped before its {count} decisions"),
                None => eprintln!(
                    "error: {name} did not halt within {} decisions (--max-decisions)",
                    args.max_decisions
                ),
            }
            failed = true;
        }
        timings.push(Timing {
            name: name.clone(),
            decisions,
            firings,
            best: best.unwrap_or_default(),
            halted,
            fixed: fixed.is_some(),
        });
    }
    crate::stdout::write(&render(&timings, args.runs))?;
    Ok(if failed { ExitCode::FAILURE } else { ExitCode::SUCCESS })
}

/// A fresh agent with the trace off and every production of `source`; `None` when the file
/// has errors (they are reported); the error is stdout's, for diagnostics as JSON lines.
fn load(source: &SourceText, global: GlobalOptions) -> Result<Option<Agent>, OutputError> {
    let (file, diagnostics) = tern_grammar::parse(&source.text);
    if diagnostics.iter().any(|d| d.is_error()) {
        report_diagnostics(&diagnostics, source, global)?;
        return Ok(None);
    }
    let mut agent = Agent::new();
    agent.settings_mut().watch_level = 0;
    for item in file.items {
        if let Item::Production(production) = item {
            let (loaded, diagnostics) = agent.add_production(production);
            if matches!(loaded, Loaded::Rejected) {
                report_diagnostics(&diagnostics, source, global)?;
                return Ok(None);
            }
        }
    }
    Ok(Some(agent))
}

/// The table of figures.
fn render(timings: &[Timing], runs: u32) -> String {
    let width = timings.iter().map(|timing| timing.name.len()).max().unwrap_or(0).max(5);
    let mut text = format!(
        "{:<width$}  {:>10} {:>10} {:>11} {:>14}\n",
        "agent", "decisions", "firings", "best time", "decisions/s"
    );
    for timing in timings {
        let seconds = timing.best.as_secs_f64();
        let rate = if seconds > 0.0 { timing.decisions as f64 / seconds } else { 0.0 };
        text.push_str(&format!(
            "{:<width$}  {:>10} {:>10} {:>9.3} s {:>14}{}\n",
            timing.name,
            timing.decisions,
            timing.firings,
            seconds,
            thousands(rate.round() as u64),
            match (timing.halted, timing.fixed) {
                (true, false) => "",
                (true, true) => "  (fixed count, no halt)",
                (false, false) => "  (did not halt)",
                (false, true) => "  (stopped early)",
            }
        ));
    }
    text.push_str(&format!(
        "best of {runs} {}, each from a fresh agent with the trace off; loading is not timed\n",
        if runs == 1 { "run" } else { "runs" }
    ));
    text
}

/// `1234567` as `1,234,567`.
fn thousands(value: u64) -> String {
    let digits = value.to_string();
    let mut text = String::new();
    for (index, digit) in digits.chars().enumerate() {
        if index > 0 && (digits.len() - index).is_multiple_of(3) {
            text.push(',');
        }
        text.push(digit);
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thousands_are_separated() {
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(1000), "1,000");
        assert_eq!(thousands(302_123), "302,123");
        assert_eq!(thousands(12_345_678), "12,345,678");
    }
}
