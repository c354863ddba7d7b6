//! Replies as values: what a program embedding a session reads from a `MemoryOutput` after
//! its commands ran, with a trace sink of its own and errors kept apart.

use std::sync::{Arc, Mutex};

use tern_runtime::trace::TraceEvent;
use tern_session::{
    MemoryOutput, OutputFormat, Reply, ReplyBody, Session, SessionOptions, SharedOutput,
};

const AGENT: &str = "sp {count*propose (state <s> ^superstate nil -^done) --> (<s> ^operator <o> +) (<o> ^name finish)}
sp {count*apply (state <s> ^operator.name finish) --> (<s> ^done yes) (write |finished|)}
";

/// A session writing into memory, and what the test reads: the output, and the texts the
/// agent wrote as its own trace sink collected them.
struct Embedded {
    session: Session,
    memory: Arc<Mutex<MemoryOutput>>,
    writes: Arc<Mutex<Vec<String>>>,
}

fn embedded(format: OutputFormat) -> Embedded {
    let memory = MemoryOutput::shared();
    let writes = Arc::new(Mutex::new(Vec::new()));
    let sink_writes = writes.clone();
    let output: SharedOutput = memory.clone();
    let session = Session::builder(output)
        .options(SessionOptions { format, ..SessionOptions::default() })
        .trace_sink(Box::new(move |event| {
            if let TraceEvent::Write { text } = event {
                sink_writes.lock().unwrap().push(text);
            }
        }))
        .build();
    Embedded { session, memory, writes }
}

#[test]
fn replies_arrive_as_values_with_their_commands() {
    let Embedded { mut session, memory, writes } = embedded(OutputFormat::Text);
    assert!(session.execute_line(AGENT));
    assert!(session.execute_line("run 2\nsrand 7"));
    let replies = memory.lock().unwrap().take_replies();
    let commands: Vec<&str> = replies.iter().map(|reply| reply.command).collect();
    assert_eq!(commands, ["run", "srand"]);
    let run = replies[0].as_data().expect("run replies with data");
    assert_eq!(run["decisions"], 2);
    assert_eq!(run["stop"], "completed");
    assert!(replies[0].as_text().contains("2 decision cycles executed."));
    assert_eq!(replies[1].body, ReplyBody::Text("Random number generator seed set to 7\n".into()));
    assert_eq!(*writes.lock().unwrap(), ["finished"], "the trace went to the sink");
    let text = memory.lock().unwrap().take_text();
    assert!(!text.contains("finished"), "and not to the output: {text}");
    assert!(text.ends_with("Random number generator seed set to 7\n"), "{text}");
}

#[test]
fn the_text_of_a_json_session_is_json_lines_and_the_values_are_the_same() {
    let Embedded { mut session, memory, .. } = embedded(OutputFormat::Json);
    assert!(session.execute_line(AGENT));
    assert!(session.execute_line("excise count*apply\necho done"));
    let memory = memory.lock().unwrap();
    let lines: Vec<serde_json::Value> = memory
        .text()
        .lines()
        .map(|line| serde_json::from_str(line).expect("each line is JSON"))
        .collect();
    let values: Vec<serde_json::Value> = memory.replies().iter().map(Reply::to_json).collect();
    assert_eq!(lines, values);
    assert_eq!(values[0]["command"], "excise");
    assert_eq!(values[0]["excised"], serde_json::json!(["count*apply"]));
    assert_eq!(values[1], serde_json::json!({ "command": "echo", "text": "done\n" }));
}

#[test]
fn loading_replies_name_what_loaded_them_and_errors_stay_apart() {
    let Embedded { mut session, memory, .. } = embedded(OutputFormat::Text);
    let duplicate = "sp {again (state <s> ^superstate nil -^done) --> (<s> ^operator <o> +) (<o> ^name finish)}";
    assert!(session.execute_line(AGENT));
    assert!(session.execute_line(duplicate));
    assert!(session.execute_line("smem --add { (<p> ^name bob) }"));
    assert!(!session.execute_line("frobnicate"));
    let memory = memory.lock().unwrap();
    let commands: Vec<&str> = memory.replies().iter().map(|reply| reply.command).collect();
    assert_eq!(commands, ["sp", "smem"]);
    assert_eq!(
        memory.replies()[0].as_text(),
        "Ignoring again because it is a duplicate of count*propose\n"
    );
    assert_eq!(memory.replies()[1].as_text(), "Knowledge added to semantic memory.\n");
    assert_eq!(memory.errors(), "error: unknown command `frobnicate`; `help` lists the commands\n");
    assert!(session.had_errors());
}

#[test]
fn multi_attributes_declares_for_the_rules_loaded_after_it_and_lists_as_soar_does() {
    let Embedded { mut session, memory, .. } = embedded(OutputFormat::Text);
    // The same rule before and after the declaration: only the second is ordered by it.
    let rule = |name: &str| {
        format!(
            "sp {{{name} (state <s> ^name x ^disk <d> ^holds <h>) (<h> ^on <p>) (<d> ^on <p>) \
             --> (<s> ^{name} <p>)}}"
        )
    };
    assert!(session.execute_line(&rule("before")));
    assert!(session.execute_line("multi-attributes"));
    assert!(session.execute_line("multi-attributes disk 4\nproduction optimize-attribute holds"));
    assert!(session.execute_line(&rule("after")));
    assert!(session.execute_line("multi-attributes"));
    let replies = memory.lock().unwrap().take_replies();
    let texts: Vec<&str> = replies.iter().map(Reply::as_text).collect();
    assert_eq!(texts, ["No multi-attributes found.\n", "Value\tSymbol\n10\tholds\n4\tdisk\n"]);
    let data = replies[1].as_data().expect("the list is data too");
    assert_eq!(data["multi_attributes"][0]["attribute"], "holds");
    assert_eq!(data["multi_attributes"][1]["values"], 4);

    let second_attribute = |name: &str| {
        let agent = session.agent();
        let production = agent.productions().by_name(name).expect("loaded");
        let compiled = agent.network().production(production);
        let first = &compiled.rule.conditions[compiled.order[1].index];
        let tern_compiler::ir::Condition::Positive(triple) = first else { panic!("{first:?}") };
        let tern_compiler::ir::FieldTest::Constant(attribute) = triple.attr[0] else {
            panic!("{triple:?}")
        };
        agent.symbols().constant(attribute).and_then(|c| c.as_str()).unwrap_or("").to_owned()
    };
    // After the state's ^name: undeclared, ^disk and ^holds tie and the attribute interned
    // later goes first; declared, ^holds (10 values) goes after ^disk (4). The rule loaded
    // before the declarations keeps its order.
    assert_eq!(second_attribute("before"), "holds");
    assert_eq!(second_attribute("after"), "disk");
}

#[test]
fn a_bad_multi_attributes_command_is_refused_with_its_usage() {
    let Embedded { mut session, memory, .. } = embedded(OutputFormat::Text);
    assert!(!session.execute_line("multi-attributes holds 0"));
    assert!(!session.execute_line("multi-attributes holds many"));
    assert!(!session.execute_line("multi-attributes a 1 2"));
    assert!(session.execute_line("multi-attributes"));
    let errors = memory.lock().unwrap().take_errors();
    assert!(errors.contains("greater than 0"), "{errors}");
    assert!(errors.contains("usage: multi-attributes [ATTR] [N]"), "{errors}");
    let texts: Vec<String> =
        memory.lock().unwrap().take_replies().iter().map(|r| r.as_text().to_owned()).collect();
    assert_eq!(texts, ["No multi-attributes found.\n"], "nothing was declared");
}
