//! The RHS function `cmd` runs a command of the attached interpreter, which reads the agent
//! as it is when the rule fires; without an interpreter it reports an error and the run goes on.

use std::sync::{Arc, Mutex};

use tern_runtime::trace::{TraceEvent, TraceSink};
use tern_runtime::{Agent, RunUnit};

/// What the agent wrote, and the errors it reported.
type Recorded = Arc<Mutex<(String, Vec<String>)>>;

struct Writes(Recorded);

impl TraceSink for Writes {
    fn event(&mut self, event: TraceEvent) {
        let mut recorded = self.0.lock().unwrap();
        match event {
            TraceEvent::Write { text } => recorded.0.push_str(&text),
            TraceEvent::Error { message, .. } => recorded.1.push(message),
            _ => {}
        }
    }
}

fn agent_with(rules: &str) -> (Agent, Recorded) {
    let mut agent = Agent::new();
    let recorded = Arc::new(Mutex::new((String::new(), Vec::new())));
    agent.set_trace_sink(Box::new(Writes(recorded.clone())));
    let (file, diagnostics) = tern_grammar::parse(rules);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    for item in file.items {
        if let tern_grammar::ast::Item::Production(production) = item {
            let (_, diagnostics) = agent.add_production(production);
            assert!(diagnostics.iter().all(|d| !d.is_error()), "{diagnostics:?}");
        }
    }
    (agent, recorded)
}

const RULES: &str = r#"
sp {ask (state <s> ^superstate nil) --> (<s> ^asked yes) (write (cmd print <s>))}
"#;

#[test]
fn cmd_returns_the_interpreters_reply() {
    let (mut agent, recorded) = agent_with(RULES);
    agent.set_command_interpreter(Some(Box::new(|agent: &Agent, line: &str| {
        // A stand-in interpreter: it answers with the line and something only the agent knows.
        Ok(format!("[{line} with {} WMEs]", agent.memory().len()))
    })));
    agent.run(RunUnit::Decisions, Some(1));
    let recorded = recorded.lock().unwrap();
    assert_eq!(recorded.0, "[print S1 with 13 WMEs]");
    assert!(recorded.1.is_empty(), "{:?}", recorded.1);
}

#[test]
fn cmd_without_an_interpreter_is_an_error_and_the_rule_still_acts() {
    let (mut agent, recorded) = agent_with(RULES);
    agent.run(RunUnit::Decisions, Some(1));
    let recorded = recorded.lock().unwrap();
    assert_eq!(recorded.0, "", "the write needs cmd's value, so it writes nothing");
    assert_eq!(recorded.1.len(), 1);
    assert!(recorded.1[0].contains("needs a command interpreter"), "{:?}", recorded.1);
    let asked = agent.symbols().constants.find_symbol("asked").expect("interned");
    assert!(agent.memory().iter().any(|(_, wme)| wme.attr == asked), "the other action still ran");
}
