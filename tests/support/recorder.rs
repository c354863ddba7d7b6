//! A trace sink that keeps what the end-to-end tests compare: the decision trace, one line
//! per decision as Soar prints it, the text the agent wrote, and the errors and warnings the
//! run reported, as rendered.

use std::sync::{Arc, Mutex};

use tern_runtime::trace::{TraceEvent, TraceSink, format_decision};

/// The decision trace and the written text of a run.
#[derive(Debug, Default)]
pub struct Recorded {
    pub decisions: Vec<String>,
    pub written: String,
    pub messages: Vec<String>,
}

/// Records into a [`Recorded`] the test keeps a handle on.
pub struct Recorder(pub Arc<Mutex<Recorded>>);

impl TraceSink for Recorder {
    fn event(&mut self, event: TraceEvent) {
        let mut recorded = self.0.lock().unwrap();
        match event {
            TraceEvent::Decision { cycle, depth, decision } => {
                recorded.decisions.push(format_decision(cycle, depth, &decision))
            }
            TraceEvent::Write { text } => recorded.written.push_str(&text),
            TraceEvent::Warning { .. }
            | TraceEvent::Error { .. }
            | TraceEvent::MixedSupport { .. }
            | TraceEvent::GoalDepthExceeded { .. } => {
                recorded.messages.push(tern_session::render_text(&event).trim().to_owned())
            }
            _ => {}
        }
    }
}
