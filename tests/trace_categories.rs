//! The trace categories beyond the levels (issue 19, part 3): `watch --learning
//! print|fullprint`, `--epmem`, `--smem`, `--indifferent-selection`, `--backtracing` and
//! `--waterfall` make the runtime trace
//! what it does, rendered as Soar renders it; each is off until asked for (learning's names
//! excepted, which Tern has always shown), and `watch 0` turns them all off. And `epmem --set
//! phase selection` records and answers in the decision phase instead of the output phase.

use std::path::Path;
use std::sync::{Arc, Mutex};

use tern_session::{MemoryOutput, Session};

/// A session whose replies, trace and errors are kept.
fn new_session() -> (Session, Arc<Mutex<MemoryOutput>>) {
    let memory = MemoryOutput::shared();
    (Session::builder(memory.clone()).build(), memory)
}

/// Runs lines; returns the trace text written meanwhile, with no error allowed.
fn trace_of(session: &mut Session, memory: &Arc<Mutex<MemoryOutput>>, lines: &str) -> String {
    for line in lines.lines() {
        session.execute_line(line);
    }
    let mut memory = memory.lock().unwrap();
    let errors = memory.take_errors();
    assert!(errors.is_empty(), "{errors}");
    memory.take_replies();
    memory.take_text()
}

/// The replies' text of one line.
fn reply(session: &mut Session, memory: &Arc<Mutex<MemoryOutput>>, line: &str) -> String {
    session.execute_line(line);
    let mut memory = memory.lock().unwrap();
    memory.take_text();
    memory.take_replies().iter().map(|reply| reply.as_text().to_owned()).collect()
}

fn source(session: &mut Session, memory: &Arc<Mutex<MemoryOutput>>, text: &str) {
    // Named by its text, and written whole under a name of this process's before it takes its
    // own name, so a test running at once with the same agent never reads a half-written file.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("trace_categories");
    std::fs::create_dir_all(&dir).unwrap();
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    std::hash::Hash::hash(text, &mut hasher);
    let name = format!("agent-{:016x}.soar", std::hash::Hasher::finish(&hasher));
    let partial = dir.join(format!("{name}.{}", std::process::id()));
    std::fs::write(&partial, text).unwrap();
    std::fs::rename(&partial, dir.join(&name)).unwrap();
    trace_of(session, memory, &format!("source {}", dir.join(name).display()));
}

fn rhs_math() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/chunks/rhs-math.soar")
        .display()
        .to_string()
}

#[test]
fn learning_print_names_each_chunk_and_fullprint_prints_it_as_source() {
    let (mut session, memory) = new_session();
    let trace = trace_of(&mut session, &memory, &format!("source {}\nrun 20", rhs_math()));
    assert!(trace.contains("\nLearned chunk*price*total*t3-1"), "{trace}");
    assert!(!trace.contains("sp {chunk*price"), "print gives the name alone:\n{trace}");

    let (mut session, memory) = new_session();
    let trace = trace_of(
        &mut session,
        &memory,
        &format!("watch --learning fullprint\nsource {}\nrun 20", rhs_math()),
    );
    let name = trace.find("\nLearned chunk*price*total*t3-1\n").expect(&trace);
    let rule = trace.find("sp {chunk*price*total*t3-1\n").expect(&trace);
    assert!(name < rule, "the name, then the rule:\n{trace}");
    assert!(trace[rule..].contains("-->"), "{trace}");
    assert!(reply(&mut session, &memory, "trace ?").contains("Rules learned (verbosity level)"));
    assert!(reply(&mut session, &memory, "trace ?").contains(" full rules (2)     -L"));

    let (mut session, memory) = new_session();
    let trace = trace_of(
        &mut session,
        &memory,
        &format!("watch --learning noprint\nsource {}\nrun 20", rhs_math()),
    );
    assert!(!trace.contains("Learned"), "{trace}");
}

/// Counts to 4 with one operator a decision; at 3 it queries episodic memory for the
/// episode in which the count was 1.
const COUNTER: &str = "epmem --set learning on
sp {counter*propose*init
   (state <s> ^superstate nil -^count)
-->
   (<s> ^operator <o> +)
   (<o> ^name init)
}
sp {counter*apply*init
   (state <s> ^operator.name init)
-->
   (<s> ^count 1)
}
sp {counter*propose*count
   (state <s> ^superstate nil ^count { <c> < 4 })
-->
   (<s> ^operator <o> +)
   (<o> ^name count)
}
sp {counter*apply*count
   (state <s> ^operator.name count ^count <c>)
-->
   (<s> ^count <c> - (+ <c> 1))
}
sp {counter*query
   (state <s> ^count 3 ^epmem.command <command>)
-->
   (<command> ^query <q>)
   (<q> ^count 1)
}
";

#[test]
fn epmem_traces_each_episode_and_each_answer() {
    let (mut session, memory) = new_session();
    source(&mut session, &memory, COUNTER);
    let quiet = trace_of(&mut session, &memory, "run 2");
    assert!(!quiet.contains("episodic"), "off by default:\n{quiet}");
    let trace = trace_of(&mut session, &memory, "watch --epmem\nrun 3");
    assert!(trace.contains("\nNew episodic memory recorded for time 2."), "{trace}");
    assert!(trace.contains("\nNew episodic memory recorded for time 4."), "{trace}");
    assert!(
        trace.contains("\nEpisodic memory query for S1: episode ")
            && trace.contains("episode 1 (cue size 1, match cardinality 1, match score 1.000000, perfect true, graph-match true)."),
        "{trace}"
    );
    let table = reply(&mut session, &memory, "trace");
    let row = table.lines().find(|l| l.starts_with("Episodic memory recording")).unwrap();
    assert!(row.ends_with(" on     -e, --epmem"), "{table}");
    let quiet = trace_of(&mut session, &memory, "watch 0\nwatch 1\nrun 2");
    assert!(!quiet.contains("episodic"), "watch 0 turned it off:\n{quiet}");
}

#[test]
fn epmem_phase_selection_records_in_the_decision_phase() {
    // With the default phase, the first episode is recorded in the output phase, after the
    // init operator applied; with `phase selection`, in the decision phase, before it did.
    let recorded_in = |phase: &str| {
        let (mut session, memory) = new_session();
        source(&mut session, &memory, COUNTER);
        let settings = format!("epmem --set phase {phase}");
        assert_eq!(reply(&mut session, &memory, &settings), format!("phase is now {phase}\n"));
        let trace = trace_of(&mut session, &memory, "watch 2\nwatch --epmem\nrun 2");
        let recorded = trace.find("New episodic memory recorded for time 1.").expect(&trace);
        let banner = trace[..recorded].rfind("\n--- ").expect(&trace);
        let phase = trace[banner..recorded].lines().nth(1).unwrap_or_default().to_owned();
        let episode = reply(&mut session, &memory, "epmem --print 1");
        (phase, episode)
    };
    let (phase, episode) = recorded_in("output");
    assert_eq!(phase, "--- Output Phase ---");
    assert!(episode.contains("^count 1"), "recorded after init applied:\n{episode}");
    let (phase, episode) = recorded_in("selection");
    assert_eq!(phase, "--- END Decision Phase ---");
    assert!(!episode.contains("^count"), "recorded before init applied:\n{episode}");
    assert!(episode.contains("^operator"), "with the operator just selected:\n{episode}");
}

/// Stores an object in semantic memory, then queries for it.
const STORE_AND_RECALL: &str = "smem --set learning on
sp {memory*propose*store
   (state <s> ^superstate nil -^stored)
-->
   (<s> ^operator <o> +)
   (<o> ^name store)
}
sp {memory*apply*store
   (state <s> ^operator.name store ^smem.command <command>)
-->
   (<s> ^stored <x>)
   (<x> ^name apple ^colour red)
   (<command> ^store <x>)
}
sp {memory*propose*recall
   (state <s> ^superstate nil ^stored -^recalled)
-->
   (<s> ^operator <o> +)
   (<o> ^name recall)
}
sp {memory*apply*recall
   (state <s> ^operator.name recall ^smem.command <command>)
-->
   (<s> ^recalled yes)
   (<command> ^query <q>)
   (<q> ^colour red)
}
";

#[test]
fn smem_traces_each_store_and_each_retrieval() {
    let (mut session, memory) = new_session();
    source(&mut session, &memory, STORE_AND_RECALL);
    let trace = trace_of(&mut session, &memory, "watch --smem\nrun 3");
    let removed = trace.find("\n<=SMEM: (@1 ^* *)").expect(&trace);
    let added = trace.find("\n=>SMEM: (@1 ^colour red)").expect(&trace);
    assert!(removed < added, "{trace}");
    assert!(trace.contains("\n=>SMEM: (@1 ^name apple)"), "{trace}");
    assert!(trace.contains("\nSemantic memory query for S1: @1 retrieved as L"), "{trace}");
    let (mut session, memory) = new_session();
    source(&mut session, &memory, STORE_AND_RECALL);
    let quiet = trace_of(&mut session, &memory, "run 3");
    assert!(!quiet.contains("SMEM") && !quiet.contains("Semantic"), "off by default:\n{quiet}");
}

#[test]
fn indifferent_selection_shows_the_candidates_and_their_values() {
    let agent = "sp {choose*propose*a
   (state <s> ^superstate nil)
-->
   (<s> ^operator <o> + = 0.25)
   (<o> ^name a)
}
sp {choose*propose*b
   (state <s> ^superstate nil)
-->
   (<s> ^operator <o> + = 0.75)
   (<o> ^name b)
}
";
    let (mut session, memory) = new_session();
    source(&mut session, &memory, agent);
    let trace = trace_of(&mut session, &memory, "watch --indifferent-selection\nrun 1");
    assert!(trace.contains("Value (Sum) = 0.250000, (Prob) = 0.250000"), "{trace}");
    assert!(trace.contains("Value (Sum) = 0.750000, (Prob) = 0.750000"), "{trace}");
    assert!(trace.contains("\n Candidate O1:  ") && trace.contains("\n Candidate O2:  "));
    let (mut session, memory) = new_session();
    source(&mut session, &memory, agent);
    let trace = trace_of(
        &mut session,
        &memory,
        "decide indifferent-selection --epsilon-greedy\nwatch -i\nrun 1",
    );
    assert!(trace.contains("Value (Sum) = 0.750000"), "{trace}");
    assert!(!trace.contains("(Prob)"), "epsilon-greedy gives values alone:\n{trace}");
    let (mut session, memory) = new_session();
    source(&mut session, &memory, agent);
    let quiet = trace_of(&mut session, &memory, "run 1");
    assert!(!quiet.contains("Candidate"), "off by default:\n{quiet}");
}

/// A state no-change substate in which `sub*see` returns a result built from a superstate
/// WME and from a substate WME that `sub*note` made.
const BACKTRACED: &str = "
sp {top*items
    (state <s> ^superstate nil)
-->
    (<s> ^item a)
}
sp {sub*note
    (state <s> ^superstate <ss>)
    (<ss> ^item <i>)
-->
    (<s> ^noted <i>)
}
sp {sub*see
    (state <s> ^superstate <ss> ^noted <i>)
-->
    (<ss> ^seen <i>)
}
";

#[test]
fn backtracing_traces_the_dependency_analysis_as_soar_does() {
    let (mut session, memory) = new_session();
    source(&mut session, &memory, BACKTRACED);
    let quiet = trace_of(&mut session, &memory, "watch 0\nchunk always\nrun 3");
    assert!(!quiet.contains("BT through"), "{quiet}");
    let (mut session, memory) = new_session();
    source(&mut session, &memory, BACKTRACED);
    let note = reply(&mut session, &memory, "trace --backtracing");
    assert!(!note.contains("--backtracing"), "no note that it is not traced: {note}");
    let table = reply(&mut session, &memory, "trace ?");
    let row = table.lines().find(|l| l.starts_with("Dependency analysis")).unwrap();
    assert!(row.ends_with(" on     -b, --backtracing"), "{table}");
    let trace =
        trace_of(&mut session, &memory, "watch 0\ntrace --backtracing\nchunk always\nrun 3");
    // The result, the instantiation that made it, then the local it tested, traced to the
    // rule that made it, whose condition on the superstate is a ground.
    let result = trace
        .find("\nFor result preference (S1 ^seen a +) ... BT through instantiation of sub*see\n");
    let locals = trace.find("\n\n*** Tracing Locals ***\n");
    let noted = trace.find("^noted a) ... BT through instantiation of sub*note\n");
    assert!(result.is_some() && locals.is_some() && noted.is_some(), "{trace}");
    assert!(result < locals && locals < noted, "{trace}");
    let after_note = &trace[noted.unwrap()..];
    let grounds = after_note.split("  -->Locals:").next().unwrap();
    assert!(
        grounds.contains("  -->Grounds:\n     (") && grounds.contains(": S1 ^item a)\n"),
        "{trace}"
    );
    // The substate's link to its superstate has no rule behind it.
    assert!(trace.contains("^superstate S1) ...no trace, can't BT"), "{trace}");
    // watch 0 turns it off.
    let trace = trace_of(&mut session, &memory, "watch 0\ninit-soar\nrun 3");
    assert!(!trace.contains("BT through"), "{trace}");
}

/// A state no-change substate whose result `^flag` is seen in one wave by a rule of the top
/// state and by a rule of the substate that changes the top state too: the waterfall rule
/// fires the top state's rule and holds the substate's back to the next wave.
const WATERFALL: &str = "
sp {sub*mark
    (state <s> ^impasse no-change ^superstate <ss>)
-->
    (<ss> ^flag yes)
}
sp {top*see-flag
    (state <s> ^superstate nil ^flag yes)
-->
    (<s> ^seen yes)
}
sp {sub*see-flag
    (state <s> ^impasse no-change ^superstate <ss>)
    (<ss> ^flag yes)
-->
    (<ss> ^also yes)
}
";

#[test]
fn waterfall_shows_each_pass_of_a_wave_and_the_firings_it_holds_back() {
    let (mut session, memory) = new_session();
    source(&mut session, &memory, WATERFALL);
    let trace = trace_of(&mut session, &memory, "watch 3 --waterfall\nrun 2");
    // Soar's lines: a banner for each pass of the inner loop, with its level and state, and
    // one line for each match the waterfall holds back.
    let held = "*** Waterfall: aborting firing because (S1 * *) level 1 is on or higher (lower int) \
                than change level 1\n";
    let top = "\n--- Inner Elaboration Phase, active level 1 goal S1 ---\n";
    let sub = "\n--- Inner Elaboration Phase, active level 2 goal S2 ---\n";
    let held_at = trace.find(held).expect(&trace);
    let top_at = trace.find(top).expect(&trace);
    assert!(top_at < held_at, "the top state's pass comes first:\n{trace}");
    assert!(trace[top_at..held_at].contains("Firing top*see-flag"), "{trace}");
    assert!(trace[top_at..held_at].contains(sub), "{trace}");
    assert!(!trace[..held_at].contains("Firing sub*see-flag"), "held back:\n{trace}");
    assert!(trace[held_at..].contains("Firing sub*see-flag"), "fired in the next wave:\n{trace}");
    assert_eq!(trace.matches(held).count(), 1, "{trace}");
    let table = reply(&mut session, &memory, "trace ?");
    let row = table.lines().find(|l| l.starts_with("Firings inhibited")).expect(&table);
    assert!(row.ends_with(" on     -W, --waterfall"), "{table}");

    // On from level 3, as in Soar (`watch 3` shows the passes); off below it, and a level
    // sets it.
    let (mut session, memory) = new_session();
    source(&mut session, &memory, WATERFALL);
    let level_3 = trace_of(&mut session, &memory, "watch 3\nrun 2");
    assert!(level_3.contains(top) && level_3.contains(held), "{level_3}");
    let (mut session, memory) = new_session();
    source(&mut session, &memory, WATERFALL);
    let quiet = trace_of(&mut session, &memory, "watch -W\nwatch 2\nrun 2");
    assert!(quiet.contains("--- Application Phase ---"), "{quiet}");
    assert!(!quiet.contains("Inner Elaboration") && !quiet.contains("Waterfall"), "{quiet}");
}

fn soar_trace_fixture(name: &str) -> (String, String) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/trace-soar");
    let agent = dir.join(format!("{name}.soar")).display().to_string();
    let expected = std::fs::read_to_string(dir.join(format!("{name}.expected.txt"))).unwrap();
    (agent, expected)
}

/// The lines of `text` that `keep` picks, in order.
fn lines_where(text: &str, keep: impl Fn(&str) -> bool) -> Vec<String> {
    text.lines().filter(|line| keep(line)).map(str::to_owned).collect()
}

#[test]
fn gds_and_gds_wmes_trace_in_soar_words() {
    let (agent, soar) = soar_trace_fixture("gds");
    let (mut session, memory) = new_session();
    trace_of(&mut session, &memory, &format!("source {agent}"));
    let on = reply(&mut session, &memory, "trace --gds-wmes");
    assert_eq!(on, "Now printing all WMEs added or removed from the Goal Dependency Set.\n");
    let on = reply(&mut session, &memory, "trace --gds");
    assert_eq!(on, "Now printing when a state is removed because of a GDS violation.\n");
    let trace = trace_of(&mut session, &memory, "run 6");
    let gds = |line: &str| line.contains("GDS");
    assert_eq!(
        lines_where(&trace, gds),
        lines_where(&soar, |line| gds(line) && !line.starts_with("Now "))
    );
}

#[test]
fn assertions_trace_each_new_match_and_instantiation_in_soar_words() {
    let (agent, soar) = soar_trace_fixture("assertions");
    let (mut session, memory) = new_session();
    trace_of(&mut session, &memory, &format!("source {agent}"));
    let on = reply(&mut session, &memory, "trace --assertions");
    assert_eq!(
        on,
        "Now printing assertions of rule instantiations and the preferences they generate.\n"
    );
    let trace = trace_of(&mut session, &memory, "run 2");
    // Soar also prints `   in assert_new_preferences:` from inside its preference phase
    // (four times before the first firing); Tern has no such step and leaves it out.
    let assertion = |line: &str| {
        line.contains("RETE: putting")
            || line.contains("asserting instantiation")
            || line.starts_with("New match of")
            || line.contains("    O: ")
            || line.contains("==>S: ")
    };
    assert_eq!(lines_where(&trace, assertion), lines_where(&soar, assertion), "{trace}");
    assert!(
        soar.contains("   in assert_new_preferences:"),
        "the recording shows Soar's extra line"
    );
}
