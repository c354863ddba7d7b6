//! Writing to stdout as Unix tools do.
//!
//! `print!` panics when stdout fails, and a stream that drops its errors hides a full disk.
//! Every subcommand writes through here instead: a reader that went away (`tern world show |
//! head -1`, a broken pipe) ends the command quietly with exit 0, as `cat` or `grep` end, and
//! any other failure (`> /dev/full`) is reported and exits 2, since what `tern` was asked to
//! write did not arrive. Both travel as an [`OutputError`] up to `main`, which tells them
//! apart with [`exit_for`].

use std::io::{self, Write};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};

/// Why what a command wrote did not reach stdout.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The reader is gone: a broken pipe.
    #[error("stdout was closed")]
    Closed,
    #[error("cannot write to stdout: {0}")]
    Failed(io::Error),
}

impl From<io::Error> for OutputError {
    fn from(error: io::Error) -> OutputError {
        if error.kind() == io::ErrorKind::BrokenPipe {
            OutputError::Closed
        } else {
            OutputError::Failed(error)
        }
    }
}

/// Writes `text` to stdout and flushes it.
pub fn write(text: &str) -> Result<(), OutputError> {
    let mut stdout = io::stdout().lock();
    stdout.write_all(text.as_bytes())?;
    stdout.flush()?;
    Ok(())
}

/// Writes `text` and a newline to stdout and flushes it.
pub fn write_line(text: &str) -> Result<(), OutputError> {
    write(&format!("{text}\n"))
}

/// The exit code for an error that ended a command, and whether to report it: none for a
/// closed stdout, which ends quietly with 0; 2 for every other error.
pub fn exit_for(error: &anyhow::Error) -> (ExitCode, bool) {
    match error.downcast_ref::<OutputError>() {
        Some(OutputError::Closed) => (ExitCode::SUCCESS, false),
        _ => (ExitCode::from(2), true),
    }
}

/// Stdout for a session, which writes replies and the trace as they happen and has no way
/// to hand back an error: the first failure is kept for [`SessionStdout::result`], and what
/// comes after it is dropped unwritten. A failure, and every write after it, raises the
/// agent's interrupt flag, so that a run nobody can see any more stops instead of going on.
#[derive(Debug, Clone)]
pub struct SessionStdout {
    failure: Arc<Mutex<Option<io::Error>>>,
    interrupt: Arc<AtomicBool>,
}

impl SessionStdout {
    /// Stdout that raises `interrupt` when a write fails.
    pub fn new(interrupt: Arc<AtomicBool>) -> SessionStdout {
        SessionStdout { failure: Arc::default(), interrupt }
    }

    /// Whether a write has failed (then nothing more is written).
    pub fn failed(&self) -> bool {
        self.failure.lock().unwrap_or_else(PoisonError::into_inner).is_some()
    }

    /// Flushes stdout, and hands back the first failure of any write.
    pub fn result(&mut self) -> Result<(), OutputError> {
        let _ = self.flush();
        match self.failure.lock().unwrap_or_else(PoisonError::into_inner).take() {
            Some(error) => Err(error.into()),
            None => Ok(()),
        }
    }

    fn attempt(&self, write: impl FnOnce(&mut io::StdoutLock<'_>) -> io::Result<()>) {
        let mut failure = self.failure.lock().unwrap_or_else(PoisonError::into_inner);
        if failure.is_some() {
            // The agent takes the flag down when it stops; a later run that writes stops too.
            self.interrupt.store(true, Ordering::SeqCst);
        } else if let Err(error) = write(&mut io::stdout().lock()) {
            *failure = Some(error);
            self.interrupt.store(true, Ordering::SeqCst);
        }
    }
}

impl Write for SessionStdout {
    fn write(&mut self, buffer: &[u8]) -> io::Result<usize> {
        self.attempt(|stdout| stdout.write_all(buffer));
        Ok(buffer.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        self.attempt(|stdout| stdout.flush());
        Ok(())
    }
}
