//! Ctrl-C end to end, with the real signal: in the REPL on a pseudo-terminal (`TERM=xterm`,
//! so the line editor is the real one, not the plain reader it falls back to on a dumb
//! terminal), SIGINT during `run` stops the run and gives the prompt back; in `tern run` it
//! stops the run, prints its summary, closes the memories (committing what they wrote) and
//! exits 130 (cli/interrupt.rs). Every child is killed when its test ends, even by a panic.

#[path = "support/pty.rs"]
mod pty;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use pty::{Collected, Running, repl_on_terminal};
use tern_runtime::Agent;
use tern_runtime::memory::smem::DatabaseChoice;

/// An agent that counts for ever: one `count-up` operator a decision, which writes `tick N`.
const COUNT_FOR_EVER: &str = "
sp {forever*propose*initialize
   (state <s> ^superstate nil -^count)
-->
   (<s> ^operator <o> +)
   (<o> ^name initialize)
}

sp {forever*apply*initialize
   (state <s> ^operator.name initialize)
-->
   (<s> ^count 1)
}

sp {forever*propose*count-up
   (state <s> ^count <n>)
-->
   (<s> ^operator <o> +)
   (<o> ^name count-up)
}

sp {forever*apply*count-up
   (state <s> ^operator.name count-up ^count <n>)
-->
   (<s> ^count <n> - (+ <n> 1))
   (write (crlf) |tick | <n>)
}
";

/// A scratch directory of this test binary, emptied first.
fn scratch(name: &str) -> PathBuf {
    let directory = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ctrl_c").join(name);
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(&directory).expect("a scratch directory");
    directory
}

#[test]
fn ctrl_c_stops_a_run_in_the_repl_on_a_terminal_and_gives_the_prompt_back() {
    let dir = scratch("repl");
    let rules = dir.join("forever.soar");
    std::fs::write(&rules, COUNT_FOR_EVER).unwrap();
    let (mut child, mut keyboard, screen) = repl_on_terminal(&[&rules], &dir);

    // The editor asks the terminal where the cursor is before it shows the prompt, and
    // would take keys typed meanwhile for the answer: type only once the prompt is there.
    let prompt = screen.wait_for("tern % ", 0);
    keyboard.write_all(b"run\r").unwrap();
    let running = screen.wait_for("tick 100", prompt);
    child.interrupt();
    let stopped = screen.wait_for("The run was interrupted.", running);
    screen.wait_for("tern % ", stopped);
    assert!(child.still_running(), "Ctrl-C did not end the REPL");

    keyboard.write_all(b"exit\r").unwrap();
    let status = child.wait();
    assert!(status.success(), "{status}; the output:\n{}", screen.text());
}

#[test]
fn ctrl_c_ends_tern_run_with_130_after_the_summary_and_commits_the_memories() {
    let dir = scratch("run");
    let smem_path = dir.join("facts.db").display().to_string();
    let driver = dir.join("driver.soar");
    // With lazy-commit, what smem stored is committed only when the memory closes; each
    // tick stores a fact, and a rule takes the store command down again.
    let driver_text = format!(
        "watch 0
smem --set database file
smem --set path {smem_path}
smem --set lazy-commit on
smem --enable
source forever.soar
sp {{forever*apply*count-up*store
   (state <s> ^operator.name count-up ^count <n> ^smem.command <c>)
-->
   (<c> ^store <f>)
   (<f> ^number <n>)
}}
sp {{forever*apply*count-up*forget
   (state <s> ^operator.name count-up ^smem.command <c>)
   (<c> ^store <old>)
-->
   (<c> ^store <old> -)
}}
run
echo after the run
"
    );
    std::fs::write(&driver, driver_text).unwrap();
    std::fs::write(dir.join("forever.soar"), COUNT_FOR_EVER).unwrap();
    let mut child = Running(
        Command::new(env!("CARGO_BIN_EXE_tern"))
            .args(["--color", "never", "run"])
            .arg(&driver)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the tern binary starts"),
    );
    let stdout = Collected::read_from(child.0.stdout.take().expect("piped"));
    let stderr = Collected::read_from(child.0.stderr.take().expect("piped"));

    stdout.wait_for("tick 100", 0);
    child.interrupt();
    let status = child.wait();
    let output = stdout.text();
    assert_eq!(status.code(), Some(130), "stderr: {}\nstdout:\n{output}", stderr.text());
    assert!(output.contains("decision cycles executed."), "no summary:\n{output}");
    assert!(output.contains("The run was interrupted."), "no summary:\n{output}");
    assert!(!output.contains("after the run"), "the file went on after Ctrl-C:\n{output}");
    assert_eq!(stderr.text(), "");

    // Every tick up to the hundredth stored its fact before the signal was sent.
    let mut agent = Agent::new();
    let memories = agent.memories_mut();
    memories.smem.settings.database = DatabaseChoice::File;
    memories.smem.settings.path = smem_path;
    agent.smem_connect().expect("the facts database opens after the run");
    let constants = &agent.symbols().constants;
    for fact in 1..=100 {
        let printed = agent.smem().format_lti(fact, constants);
        assert!(printed.contains(&format!("^number {fact} ")), "fact {fact}: {printed}");
    }
}
