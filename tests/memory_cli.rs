//! Semantic and episodic memory through `tern run`: the `print @` and `epmem --print` output
//! of conformance cases 12 and 13 against Soar's, bad options, and a run killed with SIGKILL in
//! the middle whose file databases open cleanly afterwards with everything committed.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use tern_runtime::Agent;
use tern_runtime::memory::smem::DatabaseChoice;

fn tern(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tern")).args(args).output().expect("the tern binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).expect("tern writes UTF-8")
}

fn case_dir(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/conformance").join(name)
}

/// A scratch directory of this test binary, emptied first.
fn scratch(name: &str) -> PathBuf {
    let directory = Path::new(env!("CARGO_TARGET_TMPDIR")).join("memory_cli").join(name);
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(&directory).expect("a scratch directory");
    directory
}

#[test]
fn print_at_matches_soar_in_case_12() {
    let dir = case_dir("12-smem");
    let output = tern(&["run", &dir.join("run.soar").display().to_string()]);
    let ours: Vec<String> =
        text(&output.stdout).lines().filter(|l| l.starts_with("(@")).map(str::to_owned).collect();
    let expected = std::fs::read_to_string(dir.join("expected.txt")).unwrap();
    // The first line of `print @` is glued to the run's reply in Soar's accumulated output.
    let soar: Vec<String> = expected
        .lines()
        .filter_map(|line| line.find("(@").map(|at| line[at..].to_owned()))
        .collect();
    assert_eq!(soar.len(), 21);
    assert_eq!(ours, soar);
}

/// The lines from the `Episode N` header to the blank line after the episode.
fn episode_block(output: &str, episode: u64) -> Vec<String> {
    let lines: Vec<&str> = output.lines().collect();
    let title = format!("Episode {episode}");
    let Some(at) = lines.iter().position(|line| line.trim() == title) else { return Vec::new() };
    let mut block = vec!["=".repeat(40)];
    block.extend(lines[at..].iter().take_while(|line| !line.is_empty()).map(|l| l.to_string()));
    block
}

#[test]
fn epmem_print_matches_soar_in_case_13() {
    let dir = case_dir("13-epmem");
    let output = tern(&["run", &dir.join("run.soar").display().to_string()]);
    let ours = episode_block(&text(&output.stdout), 3);
    let expected = std::fs::read_to_string(dir.join("expected.txt")).unwrap();
    let soar = episode_block(&expected, 3);
    assert_eq!(soar.len(), 12);
    assert_eq!(ours, soar);
    // Soar's CLI ends the episode with a blank line; so does Tern.
    assert!(text(&output.stdout).contains("(<id11> ^number 4 ^to shed)\n\n"));
}

#[test]
fn bad_options_get_one_line_naming_what_is_valid() {
    let dir = scratch("bad-options");
    let driver = dir.join("bad.soar");
    std::fs::write(
        &driver,
        "smem --set learning maybe\nepmem --set trigger sometimes\nepmem --set phase selection\n\
         smem --frobnicate\nepmem --print 5\nprint @9\nsmem --set colour blue\n",
    )
    .unwrap();
    let output = tern(&["run", &driver.display().to_string()]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = text(&output.stderr);
    let lines: Vec<&str> = stderr.lines().collect();
    // `epmem --set phase selection` is a setting like the others, with no warning.
    assert!(text(&output.stdout).contains("phase is now selection\n"));
    assert!(!text(&output.stdout).contains("Warning: phase"));
    assert_eq!(
        lines,
        vec![
            "error: smem --set learning: `maybe` is not a valid value; valid: on, off",
            "error: epmem --set trigger: `sometimes` is not a valid value; valid: dc, output, none",
            "error: smem: unknown option `--frobnicate`; usage: smem [OPTIONS]; `help smem` lists the options",
            "error: epmem --print: there is no episode 5; episodes run from 1 to 0",
            "error: print: there is no long-term identifier @9",
            "error: smem: `colour` is not a valid NAME for --set; valid: learning, database, path, append, lazy-commit, activation-mode, activate-on-query, base-decay, base-update-policy, base-incremental-threshes, thresh, base-inhibition, spreading, spreading-baseline, spreading-continue-probability, spreading-loop-avoidance, spreading-edge-updating, spreading-wma-source, spreading-edge-update-factor, spreading-depth-limit, spreading-limit, spreading-traversal, spreading-direction, spreading-time, spreading-crawl-time, base-unused-age-offset, mirroring, merge, page-size, cache-size, optimization, timers; usage: smem [OPTIONS]; `help smem` lists the options",
        ]
    );
}

#[test]
fn smem_query_and_remove_on_the_command_line() {
    let dir = scratch("query-remove");
    let driver = dir.join("query.soar");
    std::fs::write(
        &driver,
        "smem --add { (<a> ^name alice ^age 30) (<b> ^name bob ^age 40 ^friend <a>) }\n\
         smem --query {(<q> ^name bob ^age <any>)}\n\
         smem --query {(<q> ^name zed)}\n\
         smem --query {(<q> ^age <x> -^friend)}\n\
         smem --remove {(@2 ^age 40)}\n\
         print @2\n\
         smem --remove {(@7)}\n",
    )
    .unwrap();
    let output = tern(&["run", &driver.display().to_string()]);
    let stdout = text(&output.stdout);
    assert_eq!(
        stdout,
        "Knowledge added to semantic memory.\n\
         (@2 ^age 40 ^friend @1 ^name bob [+0.000])\nSMem| Query complete.\n\
         SMem| No results for query.\nSMem| Query complete.\n\
         (@1 ^age 30 ^name alice [+0.000])\nSMem| Query complete.\n\
         SMem| Removal complete.\n\
         (@2 ^friend @1 ^name bob [+0.000])\n\
         \nTotal: 0 productions sourced.\n"
    );
    let stderr = text(&output.stderr);
    assert_eq!(
        stderr,
        "error: Error while attempting removal.\nError: No LTI found for that id.\n"
    );
}

/// Reads the child's lines until `tick N` with N at least `until`, and returns that N.
fn read_ticks(stdout: impl std::io::Read, until: u64) -> u64 {
    let mut last = 0;
    for line in BufReader::new(stdout).lines() {
        let Ok(line) = line else { break };
        if let Some(number) = line.strip_prefix("tick ").and_then(|n| n.parse::<u64>().ok()) {
            last = number;
            if number >= until {
                break;
            }
        }
    }
    last
}

#[test]
fn a_run_killed_in_the_middle_keeps_everything_it_committed() {
    let dir = scratch("killed");
    let smem_path = dir.join("facts.db").display().to_string();
    let epmem_path = dir.join("episodes.db").display().to_string();
    let driver = dir.join("forever.soar");
    std::fs::write(
        &driver,
        format!(
            "watch 0
smem --set database file
smem --set path {smem_path}
smem --enable
epmem --set database file
epmem --set path {epmem_path}
epmem --set learning on
sp {{k*propose*init (state <s> ^superstate nil -^count) --> (<s> ^operator <o> +) (<o> ^name init)}}
sp {{k*apply*init (state <s> ^operator.name init) --> (<s> ^count 1)}}
sp {{k*propose*tick (state <s> ^count <n>) --> (<s> ^operator <o> +) (<o> ^name tick)}}
sp {{k*apply*tick (state <s> ^operator.name tick ^count <n> ^smem.command <c>) -->
    (<s> ^count <n> - (+ <n> 1)) (<c> ^store <f>) (<f> ^number <n>) (write (crlf) |tick | <n>)}}
sp {{k*apply*forget (state <s> ^operator.name tick ^smem.command <c>) (<c> ^store <old>) -->
    (<c> ^store <old> -)}}
run 1000000
"
        ),
    )
    .unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_tern"))
        .args(["run", &driver.display().to_string()])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("the tern binary starts");
    let stdout = child.stdout.take().expect("piped");
    // The line `tick K` is complete once the next line has begun, which is written in the
    // decision after the one that stored fact K and episode K+1 and committed them.
    let last = read_ticks(stdout, 300);
    child.kill().expect("the child is killed (SIGKILL)");
    let status = child.wait().expect("the child is waited for");
    assert!(!status.success());
    assert!(last >= 300, "the run got to tick {last} only");

    let mut agent = Agent::new();
    let memories = agent.memories_mut();
    memories.smem.settings.database = DatabaseChoice::File;
    memories.smem.settings.path = smem_path;
    memories.epmem.settings.database = DatabaseChoice::File;
    memories.epmem.settings.path = epmem_path;
    agent.smem_connect().expect("the facts database opens after the kill");
    agent.epmem_connect().expect("the episodes database opens after the kill");
    let constants = &agent.symbols().constants;
    for fact in 1..=last {
        let printed = agent.smem().format_lti(fact, constants);
        assert!(printed.contains(&format!("^number {fact} ")), "fact {fact}: {printed}");
    }
    assert!(agent.epmem().episode_count() > last);
    for episode in 1..=last {
        let printed = agent.epmem().print_episode(episode, constants);
        assert!(printed.contains(&format!("^count {episode} ")), "episode {episode}: {printed}");
    }
}

#[test]
fn a_lazy_commit_database_holds_what_the_run_wrote_when_tern_run_ends() {
    // With lazy-commit, nothing is committed until the memory closes, which `tern run` does
    // at its end, before the process exits without freeing the agent.
    let dir = scratch("lazy-end");
    let smem_path = dir.join("facts.db").display().to_string();
    let driver = dir.join("lazy.soar");
    std::fs::write(
        &driver,
        format!(
            "smem --set database file\nsmem --set path {smem_path}\nsmem --set lazy-commit on\n\
             smem --add {{ (<a> ^name alice ^age 30) }}\n"
        ),
    )
    .unwrap();
    let output = tern(&["run", &driver.display().to_string()]);
    assert!(output.status.success(), "stderr: {}", text(&output.stderr));

    let mut agent = Agent::new();
    let memories = agent.memories_mut();
    memories.smem.settings.database = DatabaseChoice::File;
    memories.smem.settings.path = smem_path;
    agent.smem_connect().expect("the facts database opens after the run");
    let printed = agent.smem().format_lti(1, &agent.symbols().constants);
    assert!(printed.contains("^name alice"), "the fact was committed: {printed}");
}

#[test]
fn another_applications_database_is_refused_byte_for_byte_untouched() {
    let dir = scratch("foreign");
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/memory/foreign.db");
    let database = dir.join("app.db");
    std::fs::copy(&fixture, &database).unwrap();
    let agent = dir.join("agent.soar");
    std::fs::write(
        &agent,
        format!(
            "smem --set database file\nsmem --set path {}\nsmem --enable\n",
            database.display()
        ),
    )
    .unwrap();
    let output = tern(&["run", &agent.display().to_string()]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = text(&output.stderr);
    assert!(
        stderr.contains(&format!(
            "the semantic memory database {} holds the table `customers`, which is not Tern's",
            database.display()
        )),
        "{stderr}"
    );
    assert_eq!(std::fs::read(&database).unwrap(), std::fs::read(&fixture).unwrap());
    assert!(!dir.join("app.db-wal").exists());
}

/// Stores a new fact of three augmentations every decision (one operator a decision).
const STORE_EVERY_DECISION: &str = "
sp {test*propose*init (state <s> ^superstate nil -^count) --> (<s> ^operator <o> +) (<o> ^name init)}
sp {test*apply*init (state <s> ^operator.name init) --> (<s> ^count 1)}
sp {test*propose*store (state <s> ^count <n>) --> (<s> ^operator <o> +) (<o> ^name store ^n <n>)}
sp {test*apply*store (state <s> ^operator <o> ^count <n> ^smem.command <c>) (<o> ^name store ^n <n>) -->
    (<s> ^count <n> - (+ <n> 1))
    (<c> ^store <f>) (<f> ^n <n> ^text |a line of text that takes some room on a page| ^half (/ <n> 2.0))}
sp {test*apply*forget (state <s> ^operator <o> ^smem.command <c>) (<o> ^name store ^n <n>)
    (<c> ^store <old>) (<old> ^n < <n>) --> (<c> ^store <old> -)}
";

#[test]
fn a_full_database_stops_the_run_with_one_error_naming_the_path_and_the_decision() {
    use tern_session::{MemoryOutput, Session, SharedOutput};
    let dir = scratch("full");
    let database = dir.join("smem.db");
    let memory = MemoryOutput::shared();
    let output: SharedOutput = memory.clone();
    let mut session = Session::builder(output).build();
    let setup = format!(
        "smem --set database file\nsmem --set path {}\nsmem --enable\n{STORE_EVERY_DECISION}",
        database.display()
    );
    assert!(session.execute_line(&setup));
    session.agent_mut().memories_mut().smem.limit_database_growth(4).unwrap();
    session.execute_line("run 5000\necho after");
    let errors = memory.lock().unwrap().take_errors();
    let text = memory.lock().unwrap().take_text();
    let lines: Vec<&str> = errors.lines().collect();
    assert_eq!(lines.len(), 1, "{errors}");
    let decision = session.agent().decision_cycle() - 1;
    assert!(
        lines[0].starts_with(&format!(
            "error: decision {decision}: the semantic memory database {}: database or disk is full; ",
            database.display()
        )),
        "{errors}"
    );
    assert!(session.had_errors(), "tern run exits with 1");
    assert!(text.contains("The run stopped: a long-term memory's database failed."), "{text}");
    assert!(!text.contains("database or disk is full"), "nothing of it on the output: {text}");
    assert!(text.contains("after"), "the commands after the run still run");
    assert_eq!(session.runs().last().unwrap().stop, tern_runtime::StopReason::MemoryStore);
    let held = session.agent().smem().lti_count();

    // The database refuses writes until it is reopened, and says why.
    session.execute_line("smem --add {(<x> ^late 1)}");
    let errors = memory.lock().unwrap().take_errors();
    assert!(
        errors.trim_end().ends_with(
            "the agent's semantic memory holds changes the database does not; `smem --init` \
             reloads the database"
        ),
        "{errors}"
    );
    // `smem --init` reloads what was committed: the failed decision's fact is not there, and
    // the memory and the database agree again, so a run goes on (the new connection has no
    // page limit).
    session.execute_line("smem --init");
    assert_eq!(session.agent().smem().lti_count(), held - 1, "neither the failed fact nor ^late");
    session.execute_line("run 3");
    assert_eq!(session.runs().last().unwrap().stop, tern_runtime::StopReason::Completed);
    assert_eq!(memory.lock().unwrap().take_errors(), "");
}
