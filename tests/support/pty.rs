//! What the tests that drive `tern` through a pseudo-terminal or with signals share (included
//! with `#[path]`): a child that is killed when the test lets go of it, even by a panic, and
//! its output collected by a thread, so that a test waits for a text with a deadline.

// Each test file uses some of these.
#![allow(dead_code)]

use std::fs::File;
use std::io::Read;
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;

/// How long any one thing may take before the test fails (a hang is a failure, not a stuck
/// test suite).
pub const PATIENCE: Duration = Duration::from_secs(60);

/// A child process that is killed when the test lets go of it.
pub struct Running(pub Child);

impl Running {
    pub fn pid(&self) -> Pid {
        Pid::from_raw(i32::try_from(self.0.id()).expect("a pid fits in an i32"))
    }

    pub fn interrupt(&self) {
        kill(self.pid(), Signal::SIGINT).expect("SIGINT is sent to the child");
    }

    pub fn still_running(&mut self) -> bool {
        self.0.try_wait().expect("the child can be waited for").is_none()
    }

    /// Waits for the child to end, for at most [`PATIENCE`].
    pub fn wait(&mut self) -> ExitStatus {
        let started = Instant::now();
        loop {
            if let Some(status) = self.0.try_wait().expect("the child can be waited for") {
                return status;
            }
            assert!(started.elapsed() < PATIENCE, "tern did not end in time");
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Everything read so far from a child's output, by a thread of its own, so that the test
/// can wait for a text with a deadline.
#[derive(Clone, Default)]
pub struct Collected(Arc<Mutex<String>>);

impl Collected {
    pub fn read_from(mut source: impl Read + Send + 'static) -> Collected {
        let collected = Collected::default();
        let text = collected.0.clone();
        std::thread::spawn(move || {
            let mut buffer = [0u8; 4096];
            // A pseudo-terminal's master reads EIO once the child has closed its side.
            while let Ok(n @ 1..) = source.read(&mut buffer) {
                let chunk = String::from_utf8_lossy(&buffer[..n]);
                text.lock().unwrap_or_else(PoisonError::into_inner).push_str(&chunk);
            }
        });
        collected
    }

    pub fn text(&self) -> String {
        self.0.lock().unwrap_or_else(PoisonError::into_inner).clone()
    }

    /// Waits until `needle` appears at or after byte `from` of the output, and gives the
    /// position just after it.
    pub fn wait_for(&self, needle: &str, from: usize) -> usize {
        let started = Instant::now();
        loop {
            let text = self.text();
            if let Some(at) = text.get(from..).and_then(|rest| rest.find(needle)) {
                return from + at + needle.len();
            }
            assert!(started.elapsed() < PATIENCE, "no {needle:?} in time; the output:\n{text}");
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

/// `tern --color never repl FILES...` on a pseudo-terminal with `TERM=xterm`, so the line
/// editor is the real one, not the plain reader it falls back to on a dumb terminal; its
/// history file goes to `home`. Gives the child, the keyboard (the terminal's master side)
/// and the screen (what the child wrote to it).
pub fn repl_on_terminal(files: &[&Path], home: &Path) -> (Running, File, Collected) {
    let size = nix::pty::Winsize { ws_row: 24, ws_col: 80, ws_xpixel: 0, ws_ypixel: 0 };
    let pty = nix::pty::openpty(&size, None).expect("a pseudo-terminal");
    let terminal = |fd: &std::os::fd::OwnedFd| Stdio::from(fd.try_clone().expect("a dup"));
    let child = Running(
        Command::new(env!("CARGO_BIN_EXE_tern"))
            .args(["--color", "never", "repl"])
            .args(files)
            .env("TERM", "xterm")
            .env("HOME", home)
            .stdin(terminal(&pty.slave))
            .stdout(terminal(&pty.slave))
            .stderr(terminal(&pty.slave))
            .spawn()
            .expect("the tern binary starts"),
    );
    // Only the child holds the terminal's side now, so the master reads EIO when it ends.
    drop(pty.slave);
    let keyboard = File::from(pty.master);
    let screen = Collected::read_from(keyboard.try_clone().expect("a dup"));
    (child, keyboard, screen)
}
