//! For property tests that generate their input: a panic, raised again with the input that
//! caused it, so the failure report shows the agent or script and not only the message.

use std::any::Any;

/// Runs `case`; if it panics, panics again with its message followed by `input`.
pub fn with_input_on_panic(input: &str, case: impl FnOnce() + std::panic::UnwindSafe) {
    if let Err(panic) = std::panic::catch_unwind(case) {
        panic!("{}\n{input}", message(panic.as_ref()));
    }
}

fn message(panic: &(dyn Any + Send)) -> &str {
    panic
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| panic.downcast_ref::<&str>().copied())
        .unwrap_or("a panic")
}
