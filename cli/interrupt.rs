//! Ctrl-C: the one SIGINT handler of the process.
//!
//! Ctrl-C stops a run, not Tern: the handler only raises the flags its caller names, the
//! agent's interrupt flag (the run stops at the end of the current phase, leaving the agent
//! as it was) and, for `tern run`, the session's cancel flag (no more commands are sourced).
//! The `ctrlc` crate allows one handler a process, so it is installed once and
//! [`raise_on_ctrl_c`] changes which flags it raises.
//!
//! The REPL's line editor wants SIGINT too: rustyline installs a handler of its own when the
//! editor is made (`DefaultEditor::new`) and puts back the one it found when the editor is
//! dropped. So the REPL makes its editor first and then calls [`raise_on_ctrl_c`], whose
//! handler replaces rustyline's, and drops the editor only at the very end. rustyline does
//! not need its handler: at the prompt the terminal is in raw mode, and Ctrl-C arrives as a
//! key. (Its `signal-hook` feature would leave SIGINT alone, but with it, keys typed ahead
//! of the editor wait in its buffer until one more key is pressed.)

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock, PoisonError};

/// The flags Ctrl-C raises.
static FLAGS: Mutex<Vec<Arc<AtomicBool>>> = Mutex::new(Vec::new());
/// Whether the handler could be installed, decided once.
static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();

/// From now on, Ctrl-C (SIGINT) raises every flag of `flags`, instead of the ones named
/// before, and no longer ends the process.
pub fn raise_on_ctrl_c(flags: Vec<Arc<AtomicBool>>) -> anyhow::Result<()> {
    *FLAGS.lock().unwrap_or_else(PoisonError::into_inner) = flags;
    let installed = INSTALLED.get_or_init(|| {
        // The handler runs on a thread of its own, not in the signal handler, so it may lock.
        ctrlc::set_handler(|| {
            for flag in FLAGS.lock().unwrap_or_else(PoisonError::into_inner).iter() {
                flag.store(true, Ordering::SeqCst);
            }
        })
        .map_err(|error| error.to_string())
    });
    installed.clone().map_err(|message| anyhow::anyhow!("cannot catch Ctrl-C: {message}"))
}
