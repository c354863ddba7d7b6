//! Soar 9.6.3's command set as Tern accepts it (issue 19, parts 3 and 6): each command's reply
//! carries what Soar's does, settings Tern only records say so, the commands Tern does not
//! provide are refused by name, and an agent laid out by VisualSoar loads through `pushd`,
//! `popd` and relative `source`.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use tern_session::{MemoryOutput, Session};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

/// A session whose replies and errors are kept.
fn new_session() -> (Session, Arc<Mutex<MemoryOutput>>) {
    let memory = MemoryOutput::shared();
    (Session::builder(memory.clone()).build(), memory)
}

/// Runs one line; returns its replies' text and its errors.
fn run(session: &mut Session, memory: &Arc<Mutex<MemoryOutput>>, line: &str) -> (String, String) {
    session.execute_line(line);
    let mut memory = memory.lock().unwrap();
    let replies: String =
        memory.take_replies().iter().map(|reply| reply.as_text().to_owned()).collect();
    (replies, memory.take_errors())
}

/// A reply with no error.
fn ok(session: &mut Session, memory: &Arc<Mutex<MemoryOutput>>, line: &str) -> String {
    let (replies, errors) = run(session, memory, line);
    assert!(errors.is_empty(), "`{line}` failed: {errors}");
    replies
}

/// An error, and no reply.
fn refused(session: &mut Session, memory: &Arc<Mutex<MemoryOutput>>, line: &str) -> String {
    let (_, errors) = run(session, memory, line);
    assert!(!errors.is_empty(), "`{line}` was refused");
    errors
}

const AGENT: &str = "
sp {propose*wait
    (state <s> ^superstate nil)
-->
    (<s> ^operator <o> +)
    (<o> ^name wait)
}
";

#[test]
fn an_agent_laid_out_by_visualsoar_loads_and_runs() {
    let (mut session, memory) = new_session();
    let top = fixtures().join("visualsoar/counter.soar");
    let replies = ok(&mut session, &memory, &format!("source {}\nrun 10", top.display()));
    assert!(replies.contains("Total: 6 productions sourced."), "{replies}");
    assert!(session.agent().is_halted(), "the counter counts to 3 and halts:\n{replies}");
    // The working directory came back where it was.
    let shown = ok(&mut session, &memory, "pwd");
    let here = std::env::current_dir().unwrap();
    assert_eq!(shown.trim_end(), here.display().to_string());
}

#[test]
fn a_failed_source_stops_the_file_that_ran_it() {
    let (mut session, memory) = new_session();
    let outer = fixtures().join("source_failure/outer.soar");
    let (replies, errors) = run(&mut session, &memory, &format!("source {}", outer.display()));
    assert!(errors.contains("cannot read"), "{errors}");
    assert!(errors.contains("main.soar` stopped at line 8"), "{errors}");
    assert!(errors.contains("outer.soar` stopped at line 2"), "{errors}");
    assert!(!replies.contains("not reached"), "{replies}");
    let productions = session.agent().productions();
    assert!(productions.by_name("loaded*before").is_some());
    assert!(productions.by_name("not*loaded*after").is_none(), "the file stopped at the failure");
}

#[test]
fn the_directory_stack_works_as_in_soar() {
    let (mut session, memory) = new_session();
    let base = fixtures().join("visualsoar");
    ok(&mut session, &memory, &format!("cd {}", base.display()));
    let listed = ok(&mut session, &memory, "ls");
    assert!(listed.contains("counter/\n") && listed.contains("counter.soar\n"), "{listed}");
    ok(&mut session, &memory, "pushd counter");
    let dirs = ok(&mut session, &memory, "dirs");
    assert!(dirs.starts_with(&format!("{}", base.join("counter").display())), "{dirs}");
    assert!(ok(&mut session, &memory, "ls").contains("counter_source.soar"));
    ok(&mut session, &memory, "popd");
    assert_eq!(ok(&mut session, &memory, "pwd").trim_end(), base.display().to_string());
    assert!(refused(&mut session, &memory, "popd").contains("the directory stack is empty"));
    assert!(refused(&mut session, &memory, "pushd no-such-folder").contains("pushd: cannot open"));
    // A relative source reads from the working directory.
    let replies = ok(&mut session, &memory, "source counter.soar");
    assert!(replies.contains("Total: 6 productions sourced."), "{replies}");
}

/// The replies of 19-commands' driver carry what Soar's do (tests/conformance/19-commands).
#[test]
fn the_conformance_commands_reply_as_soar_does() {
    let (mut session, memory) = new_session();
    let agent =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/conformance/19-commands/agent.soar");
    ok(&mut session, &memory, "watch 0\nchunk always");
    assert_eq!(ok(&mut session, &memory, "chunk max-chunks 50"), "max-chunks is now 50\n");
    assert!(ok(&mut session, &memory, "chunk max-dupes 3").starts_with("max-dupes is now 3\n"));
    assert_eq!(ok(&mut session, &memory, "chunk bottom-only off"), "bottom-only is now off\n");
    assert!(ok(&mut session, &memory, "chunk add-osk on").starts_with("add-osk is now on\n"));
    let singletons = ok(&mut session, &memory, "chunk singleton");
    assert!(
        singletons.contains("(<any> ^superstate <any>)") && singletons.contains("Valid types:")
    );
    assert_eq!(ok(&mut session, &memory, "explain all on"), "Will monitor all chunks created.\n");
    assert_eq!(
        ok(&mut session, &memory, "explain justifications on"),
        "Will record justifications created.\n"
    );
    ok(&mut session, &memory, &format!("source {}\nrun 40", agent.display()));
    assert_eq!(ok(&mut session, &memory, "stats --decision"), "8\n");
    assert_eq!(ok(&mut session, &memory, "stats -d"), "8\n");
    assert_eq!(ok(&mut session, &memory, "print --chunks --rl"), "chunk*snack*tie*compare*t4-1 \n");
    let full = ok(&mut session, &memory, "print -cf");
    assert!(full.starts_with("sp {chunk*snack*tie*compare*t4-1\n"), "{full}");
    assert_eq!(ok(&mut session, &memory, "print -fcr"), full);
    assert_eq!(ok(&mut session, &memory, "print -fcri"), full);
    assert_eq!(
        ok(&mut session, &memory, "explain list-chunks"),
        "Chunks available for explanation:\n   chunk*snack*tie*compare*t4-1 (c 1)\n"
    );
    assert_eq!(
        ok(&mut session, &memory, "production firing-counts --chunks"),
        "     8:  chunk*snack*tie*compare*t4-1\n"
    );
    assert_eq!(
        ok(&mut session, &memory, "production excise --never-fired"),
        "0 productions excised.\n"
    );
    // Explaining the chunk Soar's way, one subcommand at a time.
    let started = ok(&mut session, &memory, "explain chunk 1");
    assert!(started.starts_with("Now explaining chunk*snack*tie*compare*t4-1."), "{started}");
    assert!(ok(&mut session, &memory, "explain formation").contains("rule firings:\n   i 1 ("));
    assert!(ok(&mut session, &memory, "explain wm-trace").contains("^calories"));
    assert!(
        ok(&mut session, &memory, "explain instantiation 1")
            .contains("Working memory trace of instantiation # 1")
    );
    assert!(
        ok(&mut session, &memory, "explain identity")
            .contains("-== How variable identities map to identity sets ==-")
    );
    assert!(ok(&mut session, &memory, "explain stats").contains("Number of conditions"));
}

#[test]
fn chunk_settings_are_a_table_with_their_values() {
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, "chunk --set max-chunks 7\nchunk naming-style numbered");
    let table = ok(&mut session, &memory, "chunk ?");
    assert!(table.contains("max-chunks") && table.contains(" 7 "), "{table}");
    assert!(table.contains("numbered"), "{table}");
    assert_eq!(ok(&mut session, &memory, "chunk max-chunks"), "max-chunks is 7\n");
    assert_eq!(
        ok(&mut session, &memory, "chunk singleton any foo constant"),
        "Will unify conditions in super-states that match a WME that fits the pattern:  (<any> ^foo <constant>)\n"
    );
    assert!(ok(&mut session, &memory, "chunk singleton").contains("(<any> ^foo <constant>)"));
    assert!(
        ok(&mut session, &memory, "chunk singleton state foo any")
            .starts_with("Clearing previous singleton for foo.\n")
    );
    assert!(ok(&mut session, &memory, "chunk singleton").contains("(<state> ^foo <any>)"));
    assert!(
        ok(&mut session, &memory, "chunk singleton -r any foo constant").starts_with("Removed.")
    );
    assert!(!ok(&mut session, &memory, "chunk singleton").contains("^foo"));
    assert!(
        ok(&mut session, &memory, "chunk singleton -r any superstate any")
            .contains("cannot remove the architectural singleton for superstate")
    );
    assert_eq!(ok(&mut session, &memory, "chunk user-singletons"), "user-singletons is on\n");
    assert_eq!(
        ok(&mut session, &memory, "chunk automatically-create-singletons off"),
        "automatically-create-singletons is now off\n"
    );
    assert_eq!(ok(&mut session, &memory, "chunk allow-opaque"), "allow-opaque is on\n");
    let error = refused(&mut session, &memory, "chunk singleton thing foo any");
    assert!(error.contains("`thing` is not a type"), "{error}");
    let error = refused(&mut session, &memory, "chunk bottom-only maybe");
    assert!(error.contains("usage: chunk bottom-only [on|off]"), "{error}");
    assert!(ok(&mut session, &memory, "chunk stats").contains("Chunks learned"));
    assert!(ok(&mut session, &memory, "chunk stats").contains("Duplicates ignored"));
    // add-osk is a setting the chunking acts on: on by default, as in Soar 9.6.3.
    assert_eq!(ok(&mut session, &memory, "chunk add-osk"), "add-osk is on\n");
    assert_eq!(ok(&mut session, &memory, "chunk add-osk off"), "add-osk is now off\n");
    assert!(!session.agent().learning().add_osk);
    assert!(ok(&mut session, &memory, "chunk ?").contains("add-osk"));
}

#[test]
fn trace_alone_prints_soars_table_on_a_new_agent() {
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, "trace --learning noprint");
    // Soar 9.6.3's reply to `trace` on a new agent (recorded with tests/differential/tools/
    // soar_sml_cli.py from a file holding `trace`), here with the learned-rule trace off, as
    // Soar's is by default.
    let soar =
        std::fs::read_to_string(fixtures().join("trace-table.txt")).expect("the fixture reads");
    assert_eq!(ok(&mut session, &memory, "trace"), soar);
}

#[test]
fn trace_categories_are_accepted_and_listed() {
    let (mut session, memory) = new_session();
    let note = ok(
        &mut session,
        &memory,
        "trace --epmem --smem --wma --rl --waterfall --indifferent-selection",
    );
    // The memories, indifferent selection and the waterfall are traced now; the others still
    // are not.
    assert!(note.contains("emits no trace for --wma, --rl;"), "{note}");
    assert!(!note.contains("--epmem") && !note.contains("--smem"), "{note}");
    assert!(!note.contains("--waterfall"), "{note}");
    ok(&mut session, &memory, "trace --gds remove\ntrace --learning noprint");
    let table = ok(&mut session, &memory, "trace ?");
    // Soar 9.6.3's table, with a note after it for what Tern records and does not trace.
    let epmem_row = table.lines().find(|l| l.starts_with("Episodic memory recording")).unwrap();
    assert_eq!(
        epmem_row, "Episodic memory recording and queries                     on     -e, --epmem",
        "{table}"
    );
    let rl_row = table.lines().find(|l| l.starts_with("Reinforcement learning")).unwrap();
    assert!(rl_row.ends_with(" on     -R, --rl"), "{table}");
    assert!(
        table.ends_with(
            "Note: Tern's runtime emits no trace for --rl, --wma; the setting is recorded.\n"
        ),
        "{table}"
    );
    let learning_row = table.lines().find(|l| l.starts_with("Rules learned")).unwrap();
    assert!(learning_row.contains(" none (0)     -L, --learning [0-2]"), "{table}");
    let gds_row = table.lines().find(|l| l.starts_with("State removals caused by GDS")).unwrap();
    assert!(gds_row.contains(" off     -g, --gds"), "{table}");
    assert_eq!(ok(&mut session, &memory, "trace"), table);
    let error = refused(&mut session, &memory, "trace --bogus");
    assert!(
        error.contains("watch: unknown option `--bogus`; usage: watch [OPTIONS] [LEVEL]"),
        "{error}"
    );
}

#[test]
fn stats_options_give_what_soar_gives() {
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\n{AGENT}\nstats --track\nrun 3"));
    assert!(ok(&mut session, &memory, "stats -l").contains("Chunks learned"));
    let cycles = ok(&mut session, &memory, "stats -c --sort -1");
    let numbers: Vec<u64> = cycles
        .lines()
        .skip(1)
        .filter_map(|line| line.split_whitespace().next()?.parse().ok())
        .collect();
    assert!(
        numbers.len() == 3 && numbers.windows(2).all(|w| w[0] >= w[1]),
        "descending:\n{cycles}"
    );
    ok(&mut session, &memory, "stats -T");
    assert!(ok(&mut session, &memory, "stats -c").contains("not being tracked"));
}

#[test]
fn working_memory_can_be_changed_by_command() {
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, "watch 0\nrun 1");
    let reply = ok(&mut session, &memory, "wm add s1 foo bar");
    let timetag: u64 = reply.trim().strip_prefix("Timetag: ").unwrap().parse().unwrap();
    assert!(ok(&mut session, &memory, "print s1").contains("^foo bar"));
    ok(&mut session, &memory, &format!("wm remove {timetag}"));
    assert!(!ok(&mut session, &memory, "print s1").contains("^foo bar"));
    assert!(refused(&mut session, &memory, "wm add s99 foo bar").contains("no identifier `s99`"));
    assert!(
        refused(&mut session, &memory, "wm remove 1")
            .contains("made by a rule or the architecture")
    );
    assert!(ok(&mut session, &memory, "aw s1 ^baz 3").starts_with("Timetag: "));
    assert!(ok(&mut session, &memory, "wma").contains("not provided"));
}

#[test]
fn prefixes_never_hide_a_soar_command() {
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\n{AGENT}\nrun 1"));
    // `p <s>` and `p <o>` read Soar's context variables.
    assert!(ok(&mut session, &memory, "p <s>").starts_with("(S1 "));
    assert!(ok(&mut session, &memory, "p <o>").starts_with("(O1 ^name wait)"));
    assert!(ok(&mut session, &memory, "pf (<s> ^superstate nil)").contains("propose*wait"));
    assert!(ok(&mut session, &memory, "pf --rhs (<o> ^name *)").contains("propose*wait"));
    assert!(ok(&mut session, &memory, "version").starts_with("Tern "));
    assert!(ok(&mut session, &memory, "time print s1").contains("s) real"));
    assert!(
        refused(&mut session, &memory, "rete-net --save x")
            .contains("Soar command that Tern does not provide")
    );
    assert!(
        ok(&mut session, &memory, "gds-print").starts_with("********************* Current GDS")
    );
    ok(&mut session, &memory, "alias zz print --depth 2");
    assert!(ok(&mut session, &memory, "zz s1").contains("(O1 ^name wait)"));
    assert!(ok(&mut session, &memory, "alias").contains("zz = print --depth 2"));
    ok(&mut session, &memory, "alias -r zz");
    assert!(refused(&mut session, &memory, "alias print run").contains("is a command"));
    let unknown = refused(&mut session, &memory, "prnt s1");
    assert!(unknown.contains("unknown command `prnt`; did you mean `print`?"), "{unknown}");
}

#[test]
fn memory_settings_of_soar_are_stored_with_a_warning_where_not_acted_on() {
    let (mut session, memory) = new_session();
    let reply = ok(&mut session, &memory, "smem --set spreading-baseline 0.5");
    assert!(
        reply.starts_with("spreading-baseline = 0.5\nWarning: spreading-baseline is stored"),
        "{reply}"
    );
    assert_eq!(ok(&mut session, &memory, "smem --get spreading-baseline"), "0.5\n");
    assert_eq!(ok(&mut session, &memory, "smem --get base-unused-age-offset"), "0\n");
    let reply = ok(&mut session, &memory, "epmem --set phase selection");
    // The phase is acted on now (tests/trace_categories.rs), so it has no warning.
    assert_eq!(reply, "phase is now selection\n");
    assert_eq!(ok(&mut session, &memory, "epmem --get phase"), "selection\n");
    ok(
        &mut session,
        &memory,
        "smem --enable\nsmem --add {(<a> ^name alice ^friend <b>) (<b> ^name bob)}",
    );
    let query = ok(&mut session, &memory, "smem --query {(<q> ^name alice -^enemy)}");
    assert!(query.contains("^name alice"), "{query}");
    // The backup is a copy of the database (SQLite's file), not source: it opens as a
    // semantic memory database with the same facts and LTI numbers.
    let backup = std::env::temp_dir().join(format!("tern-smem-backup-{}.db", std::process::id()));
    std::fs::write(&backup, "an older file that the backup replaces").unwrap();
    let reply = ok(&mut session, &memory, &format!("smem --backup {}", backup.display()));
    assert_eq!(reply, format!("SMem| Database backed up to {}\n", backup.display()));
    let bytes = std::fs::read(&backup).unwrap();
    assert!(bytes.starts_with(b"SQLite format 3\0"), "the backup is a database file");
    let original = ok(&mut session, &memory, "print @");
    let (mut fresh, fresh_memory) = new_session();
    let open = format!(
        "smem --set database file\nsmem --set path {}\nsmem --set append on\nsmem --enable",
        backup.display()
    );
    ok(&mut fresh, &fresh_memory, &open);
    let reloaded = ok(&mut fresh, &fresh_memory, "print @");
    assert_eq!(reloaded, original);
    assert!(reloaded.contains("(@1 ^name bob") && reloaded.contains("^name alice"), "{reloaded}");
    let query = ok(&mut fresh, &fresh_memory, "smem --query {(<q> ^name alice -^enemy)}");
    assert!(query.contains("^name alice"), "{query}");
    drop(fresh);
    let _ = std::fs::remove_file(&backup);
    // A path that cannot be written is an error naming it.
    let error = refused(&mut session, &memory, "smem --backup /no-such-dir/x.db");
    assert!(error.contains("smem --backup") && error.contains("/no-such-dir/x.db"), "{error}");
}

#[test]
fn settings_of_what_tern_does_not_provide_say_so() {
    let (mut session, memory) = new_session();
    assert!(ok(&mut session, &memory, "rl --set learning on").contains("not provided"));
    assert_eq!(ok(&mut session, &memory, "rl --get learning"), "on\n");
    assert!(ok(&mut session, &memory, "rl --stats").contains("RL rules: 0"));
    assert!(ok(&mut session, &memory, "svs --enable").contains("not provided"));
    assert!(ok(&mut session, &memory, "soar ?").contains("max-goal-depth"));
    assert!(ok(&mut session, &memory, "soar max-gp 10").contains("max-gp is now 10"));
    assert!(
        refused(&mut session, &memory, "load library x")
            .contains("`load library` is a Soar command")
    );
    assert!(refused(&mut session, &memory, "debug port").contains("not provide"));
    assert!(!ok(&mut session, &memory, "print s1").contains("(I1 ^input-link"));
    ok(&mut session, &memory, "output print-depth 2");
    let deeper = ok(&mut session, &memory, "print s1");
    assert!(deeper.contains("(I1 ^input-link"), "depth 2 by default now:\n{deeper}");
    ok(&mut session, &memory, "output agent-writes off");
    assert_eq!(ok(&mut session, &memory, "output agent-writes"), "agent-writes is off\n");
}

#[test]
fn gp_load_and_save_make_and_keep_rules() {
    let (mut session, memory) = new_session();
    ok(
        &mut session,
        &memory,
        "gp {pick (state <s> ^superstate nil) --> (<s> ^colour [red green] ^size [1 2 3])}",
    );
    let names = ok(&mut session, &memory, "print --user");
    assert_eq!(names.lines().count(), 6, "{names}");
    assert!(names.contains("pick*1") && names.contains("pick*6"), "{names}");
    let saved = std::env::temp_dir().join(format!("tern-save-agent-{}.soar", std::process::id()));
    assert!(
        ok(&mut session, &memory, &format!("save agent {}", saved.display()))
            .contains("6 productions saved")
    );
    let (mut fresh, fresh_memory) = new_session();
    let loaded = ok(&mut fresh, &fresh_memory, &format!("load file {}", saved.display()));
    let _ = std::fs::remove_file(&saved);
    assert!(loaded.contains("Total: 6 productions sourced."), "{loaded}");
    ok(&mut session, &memory, "soar max-gp 4");
    assert!(
        refused(&mut session, &memory, "gp {big (state <s>) --> (<s> ^a [1 2 3] ^b [1 2])}")
            .contains("more than 4")
    );
}

#[test]
fn help_and_question_mark_come_from_the_declarations() {
    let (mut session, memory) = new_session();
    let help = ok(&mut session, &memory, "help print");
    assert!(
        help.contains("-c, --chunks") && help.contains("-r, --rl") && help.contains("-g, --gds"),
        "{help}"
    );
    assert_eq!(ok(&mut session, &memory, "print ?"), help);
    let error = refused(&mut session, &memory, "print --bogus");
    assert_eq!(
        error,
        "error: print: unknown option `--bogus`; usage: print [OPTIONS] [WHAT...]; `help print` lists the options\n"
    );
    let error = refused(&mut session, &memory, "production firing-counts --bogus");
    assert!(error.contains("usage: production firing-counts [OPTIONS] [N|NAME]"), "{error}");
}

/// Two operators, `first` better than `second`, proposed in every decision.
const TWO_OPERATORS: &str = "
sp {propose*first (state <s> ^superstate nil) --> (<s> ^operator <o> + >) (<o> ^name first)}
sp {propose*second (state <s> ^superstate nil) --> (<s> ^operator <o> +) (<o> ^name second)}
sp {prefer*first (state <s> ^operator <f> + ^operator <g> +) (<f> ^name first) (<g> ^name second)
--> (<s> ^operator <f> > <g>)}
";

#[test]
fn decide_select_forces_a_proposed_operator_once() {
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\n{TWO_OPERATORS}"));
    // The first elaboration proposes both; find the one named second.
    ok(&mut session, &memory, "run 1 -p");
    ok(&mut session, &memory, "run 1 -p");
    let agent = session.agent();
    let second = agent
        .memory()
        .iter()
        .find(|(_, wme)| agent.symbols().display(wme.value) == "second")
        .map(|(_, wme)| agent.symbols().display(wme.id).to_string())
        .expect("the operator named second is proposed");
    assert_eq!(ok(&mut session, &memory, "select"), "No operator selected.\n");
    ok(&mut session, &memory, &format!("decide select {second}"));
    assert_eq!(ok(&mut session, &memory, "select"), format!("{second}\n"));
    ok(&mut session, &memory, "run 1 -p\nrun 1 -p");
    let selected = ok(&mut session, &memory, "p <o>");
    assert!(selected.contains("^name second"), "the forced operator won: {selected}");
    assert_eq!(ok(&mut session, &memory, "select"), "No operator selected.\n");
    // An identifier that no slot proposes: the error, and the preferences decide.
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\n{TWO_OPERATORS}"));
    ok(&mut session, &memory, "select S1");
    ok(&mut session, &memory, "run 1");
    // The run's error is part of the trace.
    let trace = memory.lock().unwrap().take_text();
    assert!(trace.contains("decide select: S1 is not a proposed operator"), "{trace}");
    assert!(ok(&mut session, &memory, "p <o>").contains("^name first"));
    let error = refused(&mut session, &memory, "select Q99");
    assert!(error.contains("there is no identifier `Q99`"), "{error}");
}

/// A state no-change substate in which `sub*see` fires once for each of five items, and each
/// firing after the first learns the same chunk again; `sub*mark` learns a second chunk.
const LEARNER: &str = "
sp {top*items
    (state <s> ^superstate nil)
-->
    (<s> ^item a b c d e ^flag f)
}
sp {sub*see
    (state <s> ^superstate <ss>)
    (<ss> ^item <i>)
-->
    (<ss> ^seen yes)
}
sp {sub*mark
    (state <s> ^superstate <ss>)
    (<ss> ^flag f)
-->
    (<ss> ^marked yes)
}
";

fn chunk_names(session: &mut Session, memory: &Arc<Mutex<MemoryOutput>>) -> Vec<String> {
    ok(session, memory, "print --chunks").lines().map(|line| line.trim_end().to_owned()).collect()
}

fn duplicates_ignored(session: &mut Session, memory: &Arc<Mutex<MemoryOutput>>) -> u32 {
    let stats = ok(session, memory, "chunk stats");
    let row = stats.lines().find(|line| line.starts_with("Duplicates ignored")).unwrap();
    row.split_whitespace().last().unwrap().parse().unwrap()
}

#[test]
fn naming_style_numbered_names_chunks_with_a_counter() {
    // The rule style, Soar's default, names the rule and the decision.
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\nchunk always\n{LEARNER}\nrun 2"));
    let names = chunk_names(&mut session, &memory);
    assert_eq!(names.len(), 2, "{names:?}");
    assert!(names.iter().all(|name| name.starts_with("chunk*sub*")), "{names:?}");
    // Soar names the impasse of the match goal's superstate, which the top state has none of.
    let mut names = names;
    names.sort();
    assert_eq!(names, ["chunk*sub*mark*t1-1", "chunk*sub*see*t1-2"]);
    // The numbered style: chunk1, chunk3 (Soar's counter goes up in twos).
    let (mut session, memory) = new_session();
    assert_eq!(
        ok(&mut session, &memory, "chunk naming-style numbered"),
        "naming-style is now numbered\n"
    );
    assert_eq!(ok(&mut session, &memory, "chunk naming-style"), "naming-style is numbered\n");
    ok(&mut session, &memory, &format!("watch 0\nchunk always\n{LEARNER}\nrun 2"));
    let mut names = chunk_names(&mut session, &memory);
    names.sort();
    assert_eq!(names, ["chunk1", "chunk3"]);
    // init-soar starts the count again; the rules already learned keep their names, so the
    // next free number is taken.
    ok(&mut session, &memory, "init-soar\nrun 2");
    let shown = ok(&mut session, &memory, "chunk ?");
    assert!(shown.lines().any(|l| l.starts_with("naming-style") && l.contains("numbered")));
}

fn justification_names(session: &mut Session, memory: &Arc<Mutex<MemoryOutput>>) -> Vec<String> {
    let mut names: Vec<String> = ok(session, memory, "print --justifications")
        .lines()
        .map(|line| line.trim_end().to_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn justifications_are_named_as_soar_names_them() {
    // Learning off (`chunk never`, the default): `justifyN` whatever the style, from a
    // counter that goes up in twos. The substate's six firings each make a justification.
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\n{LEARNER}\nrun 2"));
    let names = justification_names(&mut session, &memory);
    let mut expected: Vec<String> = (0..6).map(|n| format!("justify{}", 2 * n + 1)).collect();
    expected.sort();
    assert_eq!(names, expected);
    // Learning on but not in this state (`chunk only`, no `force-learn`): the rule style
    // names a justification as it names a chunk, `justify*RULE*...*tD-N`, N counting the
    // decision's justifications.
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\nchunk only\n{LEARNER}\nrun 2"));
    let names = justification_names(&mut session, &memory);
    assert_eq!(names.len(), 6, "{names:?}");
    let mut numbers: Vec<u32> = names
        .iter()
        .map(|name| {
            let rest = name
                .strip_prefix("justify*sub*see*t1-")
                .or_else(|| name.strip_prefix("justify*sub*mark*t1-"))
                .unwrap_or_else(|| panic!("a rule-style justification name: {name}"));
            rest.parse().expect("the justification's number in the decision")
        })
        .collect();
    numbers.sort();
    assert_eq!(numbers, [1, 2, 3, 4, 5, 6]);
    assert_eq!(names.iter().filter(|name| name.starts_with("justify*sub*mark*")).count(), 1);
    // After `init-soar` (which removes justifications), the names carry the run's number:
    // `t2-1-N` is the second run's first decision.
    ok(&mut session, &memory, "init-soar\nrun 2");
    let names = justification_names(&mut session, &memory);
    assert_eq!(names.len(), 6, "{names:?}");
    assert!(
        names.iter().all(|name| name.starts_with("justify*sub*") && name.contains("*t2-1-")),
        "{names:?}"
    );
    // The numbered style with learning on: `justifyN` too.
    let (mut session, memory) = new_session();
    ok(
        &mut session,
        &memory,
        &format!("watch 0\nchunk only\nchunk naming-style numbered\n{LEARNER}\nrun 2"),
    );
    assert_eq!(justification_names(&mut session, &memory), expected);
}

#[test]
fn a_chunks_number_in_the_decision_counts_the_duplicates_before_it() {
    // Soar numbers a chunk when it is named, before it is found to be a duplicate: sub*see's
    // two firings make a chunk (1) and a duplicate (2), so sub*after's chunk, learned in the
    // next wave of the same decision, is the third.
    let (mut session, memory) = new_session();
    let rules = "
sp {top*items
    (state <s> ^superstate nil)
-->
    (<s> ^item a b)
}
sp {sub*see
    (state <s> ^superstate <ss>)
    (<ss> ^item <i>)
-->
    (<ss> ^seen yes)
}
sp {sub*after
    (state <s> ^superstate <ss>)
    (<ss> ^seen yes)
-->
    (<ss> ^after yes)
}
";
    ok(&mut session, &memory, &format!("watch 0\nchunk always\n{rules}\nrun 2"));
    assert_eq!(duplicates_ignored(&mut session, &memory), 1);
    let mut names = chunk_names(&mut session, &memory);
    names.sort();
    assert_eq!(names, ["chunk*sub*after*t1-3", "chunk*sub*see*t1-1"]);
}

#[test]
fn max_dupes_stops_learning_from_a_rule_for_the_decision() {
    // Soar's default, 3: the second, third and fourth firings of sub*see are duplicates and
    // the fifth is not tried.
    let (mut session, memory) = new_session();
    assert_eq!(ok(&mut session, &memory, "chunk max-dupes"), "max-dupes is 3\n");
    ok(&mut session, &memory, &format!("watch 0\nchunk always\n{LEARNER}\nrun 2"));
    assert_eq!(duplicates_ignored(&mut session, &memory), 3);
    // With 1, the second firing is the only duplicate, and the warning says so.
    let (mut session, memory) = new_session();
    assert_eq!(ok(&mut session, &memory, "chunk max-dupes 1"), "max-dupes is now 1\n");
    ok(&mut session, &memory, &format!("watch 0\nchunk always\n{LEARNER}\nrun 2"));
    let trace = memory.lock().unwrap().take_text();
    assert_eq!(duplicates_ignored(&mut session, &memory), 1);
    assert!(
        trace.contains("Rule has produced maximum number of duplicate chunks this decision cycle.")
            && trace.contains("Rule that has reached the max-dupes limit: sub*see"),
        "{trace}"
    );
    // With more than the firings, every later firing is a duplicate.
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\nchunk max-dupes 10\nchunk always\n{LEARNER}"));
    ok(&mut session, &memory, "run 2");
    assert_eq!(duplicates_ignored(&mut session, &memory), 4);
    let error = refused(&mut session, &memory, "chunk max-dupes 0");
    assert!(error.contains("`0` is not a whole number above 0"), "{error}");
}

#[test]
fn chunk_interrupts_stop_the_run_with_soars_reason() {
    // Without the interrupt, run 3 runs its three decisions.
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\nchunk always\n{LEARNER}"));
    let reply = ok(&mut session, &memory, "run 3");
    assert!(reply.contains("3 decision cycles executed"), "{reply}");
    // interrupt: the run stops in the decision the first chunk is learned in.
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\nchunk always\nchunk interrupt on\n{LEARNER}"));
    assert_eq!(ok(&mut session, &memory, "chunk interrupt"), "interrupt is on\n");
    let reply = ok(&mut session, &memory, "run 3");
    assert!(reply.contains("1 decision cycle executed"), "{reply}");
    assert!(reply.ends_with("\nSoar learned a new rule.\n"), "{reply}");
    // The run's data carries the reason too.
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\nchunk always\nchunk interrupt on\n{LEARNER}"));
    session.execute_line("run 3");
    let data = memory.lock().unwrap().take_replies().pop().unwrap().as_data().cloned().unwrap();
    assert_eq!(data["stop"], "interrupted");
    assert_eq!(data["reason"], "Soar learned a new rule.");
    // explain-interrupt: only a chunk of a rule the explainer watches stops the run.
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\nchunk always\n{LEARNER}"));
    ok(&mut session, &memory, "chunk explain-interrupt on\nexplain record top*items");
    let reply = ok(&mut session, &memory, "run 3");
    assert!(reply.contains("3 decision cycles executed"), "{reply}");
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\nchunk always\n{LEARNER}"));
    ok(&mut session, &memory, "chunk explain-interrupt on\nexplain record sub*mark");
    let reply = ok(&mut session, &memory, "run 3");
    assert!(reply.contains("1 decision cycle executed"), "{reply}");
    assert!(reply.ends_with("\nSoar learned a new rule from a watched production.\n"), "{reply}");
    // warning-interrupt: a result that depends on nothing in the superstate makes no rule,
    // and Soar stops there.
    let lonely = "
sp {sub*lonely
    (state <s> ^superstate <ss>)
-->
    (<ss> ^lonely yes)
}";
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\nchunk always\n{lonely}"));
    assert!(ok(&mut session, &memory, "run 3").contains("3 decision cycles executed"));
    let (mut session, memory) = new_session();
    ok(
        &mut session,
        &memory,
        &format!("watch 0\nchunk always\nchunk warning-interrupt on\n{lonely}"),
    );
    let reply = ok(&mut session, &memory, "run 3");
    assert!(reply.contains("1 decision cycle executed"), "{reply}");
    assert!(reply.ends_with("\nChunking failure:  Rule learned had no conditions.\n"), "{reply}");
    let table = ok(&mut session, &memory, "chunk ?");
    let row = table.lines().find(|l| l.starts_with("warning-interrupt")).unwrap();
    assert!(row.contains(" on "), "{table}");
}

const GUMBY: &str = "
sp {propose*foo
    (state <s> ^superstate nil)
-->
    (<s> ^operator <o> +)
    (<o> ^name foo)
}
sp {gumby*alive
    (state <s> ^gumby <g> ^operator.name foo)
    (<g> ^alive t)
-->
    (<s> ^ok yes)
}
sp {gumby*elsewhere
    (state <s> ^gumby <g> ^other <h> ^operator.name foo)
    (<h> ^alive t)
-->
    (<s> ^ok no)
}
";

#[test]
fn production_find_follows_the_patterns_links() {
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, GUMBY);
    // Soar's example: gumby*elsewhere tests `alive` on another object, so it is not found.
    assert_eq!(
        ok(&mut session, &memory, "pf (<state> ^gumby <gv> ^operator.name foo)(<gv> ^alive t)"),
        "gumby*alive\n"
    );
    assert_eq!(ok(&mut session, &memory, "pf {(<j> ^alive t)}"), "gumby*alive\ngumby*elsewhere\n");
    assert_eq!(ok(&mut session, &memory, "pf (<s> ^gumby *)"), "gumby*alive\ngumby*elsewhere\n");
    assert_eq!(
        ok(&mut session, &memory, "production find --rhs (<x> ^operator <op> +)(<op> ^name foo)"),
        "propose*foo\n"
    );
    assert_eq!(ok(&mut session, &memory, "pf --rhs (<x> ^ok *)"), "gumby*alive\ngumby*elsewhere\n");
    assert_eq!(ok(&mut session, &memory, "pf --rhs (<x> ^* no)"), "gumby*elsewhere\n");
    assert_eq!(
        ok(&mut session, &memory, "pf --show-bindings (<a> ^gumby <b>)(<b> ^alive t)"),
        "gumby*alive\n   <a> : <s>\n   <b> : <g>\n"
    );
    assert_eq!(ok(&mut session, &memory, "pf (<s> ^nothing here)"), "No productions match.\n");
    assert_eq!(ok(&mut session, &memory, "pf --chunks (<s> ^gumby *)"), "No productions match.\n");
    let error = refused(&mut session, &memory, "pf (<s> ^gumby");
    assert!(error.contains("cannot read the pattern"), "{error}");
}

/// The operator the top state selected, as its identifier's text.
fn selected_operator(session: &Session) -> Option<String> {
    let agent = session.agent();
    let top = agent.goal_stack().into_iter().next()?;
    top.operator.map(|operator| agent.symbols().display(operator).to_string())
}

#[test]
fn decide_predict_says_what_the_next_decision_selects() {
    // Before any proposal: no operator (a state no-change).
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\n{TWO_OPERATORS}"));
    assert_eq!(ok(&mut session, &memory, "decide predict"), "none\n");
    // Proposed, with first better than second: first, and the decision agrees.
    ok(&mut session, &memory, "run 1 -p\nrun 1 -p");
    let predicted = ok(&mut session, &memory, "decide predict").trim_end().to_owned();
    assert!(predicted.starts_with('O'), "{predicted}");
    ok(&mut session, &memory, "run 1 -p");
    assert_eq!(selected_operator(&session).as_deref(), Some(predicted.as_str()));
    // Two operators and no preference between them: a tie.
    let tie = "
sp {propose*a (state <s> ^superstate nil) --> (<s> ^operator <o> +) (<o> ^name a)}
sp {propose*b (state <s> ^superstate nil) --> (<s> ^operator <o> +) (<o> ^name b)}";
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\n{tie}\nrun 1 -p\nrun 1 -p"));
    assert_eq!(ok(&mut session, &memory, "decide predict"), "tie\n");
    // Two required operators: a constraint failure.
    let required = tie.replace("^operator <o> +)", "^operator <o> !)");
    let (mut session, memory) = new_session();
    ok(&mut session, &memory, &format!("watch 0\n{required}\nrun 1 -p\nrun 1 -p"));
    assert_eq!(ok(&mut session, &memory, "decide predict"), "constraint\n");
    // Indifferent operators: the random choice is predicted without being made, so asking
    // twice gives the same answer, and the decision then selects it.
    let indifferent: String = (1..=6)
        .map(|n| {
            format!(
                "sp {{propose*op{n} (state <s> ^superstate nil) --> (<s> ^operator <o> + =) (<o> ^name op{n})}}\n"
            )
        })
        .collect();
    for seed in [1, 7, 42] {
        let (mut session, memory) = new_session();
        ok(
            &mut session,
            &memory,
            &format!("watch 0\nsrand {seed}\n{indifferent}run 1 -p\nrun 1 -p"),
        );
        let first = ok(&mut session, &memory, "decide predict");
        assert_eq!(ok(&mut session, &memory, "decide predict"), first);
        ok(&mut session, &memory, "run 1 -p");
        assert_eq!(selected_operator(&session), Some(first.trim_end().to_owned()), "seed {seed}");
    }
}

#[test]
fn decide_alone_prints_soars_summary() {
    let (mut session, memory) = new_session();
    // Soar 9.6.3's reply to `decide` on a new agent.
    let soar = "=======================================================\n                     Decide \
                Summary\n=======================================================\nNumeric \
                indifference mode:                          \
                sum\n-------------------------------------------------------\nExploration \
                Policy:                             softmax\nAutomatic Policy Parameter \
                Reduction:               off\nEpsilon:                                       \
                0.100000\nEpsilon Reduction Policy:                   \
                exponential\nTemperature:                                  25.000000\nTemperature \
                Reduction Policy:               \
                exponential\n-------------------------------------------------------\n\nUse \
                'decide ?' for a command overview or 'help decide' for the manual page.\n";
    assert_eq!(ok(&mut session, &memory, "decide"), soar);
    ok(&mut session, &memory, "decide numeric-indifferent-mode --avg");
    ok(&mut session, &memory, "decide indifferent-selection --epsilon-greedy");
    let changed = ok(&mut session, &memory, "decide");
    assert!(
        changed.contains("Numeric indifference mode:                          avg\n"),
        "{changed}"
    );
    assert!(
        changed.contains("Exploration Policy:                      epsilon-greedy\n"),
        "{changed}"
    );
}
