//! What a session reports, and where it goes.
//!
//! A command's reply is a value, a [`Reply`]: the command's name and either its text or its
//! data with the text Soar would print. The session hands replies, the rendered trace and its
//! error reports to an [`Output`] its embedder supplies. A byte stream (stdout, a file, a
//! `Vec<u8>`) is an output: it writes each reply rendered in the session's format, Soar's
//! text or one JSON line ([`Reply::render`]). A [`MemoryOutput`] keeps the replies as values
//! beside the text, for a program that reads what its commands answered.

use std::io::Write;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use crate::trace_render::OutputFormat;

/// A command's reply.
#[derive(Debug, Clone, PartialEq)]
pub struct Reply {
    /// The command that replied, by its full name (`print`, `run`, `source`; `sp` for a
    /// production that was loaded, `smem` for `smem --add`).
    pub command: &'static str,
    pub body: ReplyBody,
}

/// What a reply holds.
#[derive(Debug, Clone, PartialEq)]
pub enum ReplyBody {
    /// Text, written as it is (`Agent reinitialized.`).
    Text(String),
    /// Data, for JSON, with the text Soar prints for it (`print`, `run`, `stats`, ...).
    Data { json: serde_json::Value, text: String },
}

impl Reply {
    /// A reply of text.
    pub fn text(command: &'static str, text: impl Into<String>) -> Reply {
        Reply { command, body: ReplyBody::Text(text.into()) }
    }

    /// A reply of data and the text that shows it.
    pub fn data(command: &'static str, json: serde_json::Value, text: impl Into<String>) -> Reply {
        Reply { command, body: ReplyBody::Data { json, text: text.into() } }
    }

    /// The text Soar prints for the reply.
    pub fn as_text(&self) -> &str {
        match &self.body {
            ReplyBody::Text(text) | ReplyBody::Data { text, .. } => text,
        }
    }

    /// The reply's data, if it has any beyond its text.
    pub fn as_data(&self) -> Option<&serde_json::Value> {
        match &self.body {
            ReplyBody::Text(_) => None,
            ReplyBody::Data { json, .. } => Some(json),
        }
    }

    /// The reply as one JSON object: its data with `"command"` added
    /// (`{"command":"print","objects":[...]}`), or `{"command":"srand","text":"..."}`.
    pub fn to_json(&self) -> serde_json::Value {
        match &self.body {
            ReplyBody::Text(text) => serde_json::json!({ "command": self.command, "text": text }),
            ReplyBody::Data { json, .. } => {
                let mut json = json.clone();
                if let Some(object) = json.as_object_mut() {
                    object.insert("command".into(), self.command.into());
                }
                json
            }
        }
    }

    /// The reply as written in `format`: its text, or its JSON object and a newline (nothing
    /// for a reply of empty text).
    pub fn render(&self, format: OutputFormat) -> String {
        match format {
            OutputFormat::Text => self.as_text().to_owned(),
            OutputFormat::Json if matches!(&self.body, ReplyBody::Text(text) if text.is_empty()) => {
                String::new()
            }
            OutputFormat::Json => format!("{}\n", self.to_json()),
        }
    }
}

/// Where a session's reports go.
pub trait Output: Send {
    /// A command's reply; `format` is the session's, for outputs that render it.
    fn reply(&mut self, reply: Reply, format: OutputFormat);
    /// Text for the output as it is: the rendered trace, diagnostics as JSON lines.
    fn write_text(&mut self, text: &str);
    /// Text for the error output: diagnostics rendered by ariadne, the `error: ...` line of a
    /// failed command.
    fn write_error(&mut self, text: &str);
}

/// A byte stream is an output: replies rendered in the session's format, and everything
/// else as it is, all to the one stream. Replies and errors are flushed as they are written.
impl<W: Write + Send> Output for W {
    fn reply(&mut self, reply: Reply, format: OutputFormat) {
        // A closed output (a broken pipe) leaves nowhere to write to; carry on.
        let _ = self.write_all(reply.render(format).as_bytes());
        let _ = self.flush();
    }

    fn write_text(&mut self, text: &str) {
        let _ = self.write_all(text.as_bytes());
    }

    fn write_error(&mut self, text: &str) {
        let _ = self.write_all(text.as_bytes());
        let _ = self.flush();
    }
}

/// An output shared by the session, which writes replies and errors, and the rendering trace
/// sink. A mutex, so that a session and its agent can move to another thread.
pub type SharedOutput = Arc<Mutex<dyn Output>>;

/// Shares an output: `shared_output(std::io::stdout())`, `shared_output(Vec::new())`.
pub fn shared_output(output: impl Output + 'static) -> SharedOutput {
    Arc::new(Mutex::new(output))
}

/// Locks a shared output. A writer that panicked while it held the lock leaves at worst a
/// partial line, which is no reason to stop writing.
pub fn lock_output(output: &SharedOutput) -> MutexGuard<'_, dyn Output + 'static> {
    output.lock().unwrap_or_else(PoisonError::into_inner)
}

/// An output kept in memory: the replies as values, everything written to the output as
/// text (replies rendered in the session's format, in order with the trace), and the error
/// output's text apart.
#[derive(Debug, Clone, Default)]
pub struct MemoryOutput {
    replies: Vec<Reply>,
    text: String,
    errors: String,
}

impl MemoryOutput {
    pub fn new() -> MemoryOutput {
        MemoryOutput::default()
    }

    /// A new memory output, ready to share with a session (`Session::new(memory.clone(),
    /// ...)`) while the caller keeps a handle to read it.
    pub fn shared() -> Arc<Mutex<MemoryOutput>> {
        Arc::new(Mutex::new(MemoryOutput::new()))
    }

    /// The replies written so far, oldest first.
    pub fn replies(&self) -> &[Reply] {
        &self.replies
    }

    /// Takes the replies written so far.
    pub fn take_replies(&mut self) -> Vec<Reply> {
        std::mem::take(&mut self.replies)
    }

    /// Everything written to the output so far.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Takes the text written to the output so far.
    pub fn take_text(&mut self) -> String {
        std::mem::take(&mut self.text)
    }

    /// Everything written to the error output so far.
    pub fn errors(&self) -> &str {
        &self.errors
    }

    /// Takes the text written to the error output so far.
    pub fn take_errors(&mut self) -> String {
        std::mem::take(&mut self.errors)
    }
}

impl Output for MemoryOutput {
    fn reply(&mut self, reply: Reply, format: OutputFormat) {
        self.text.push_str(&reply.render(format));
        self.replies.push(reply);
    }

    fn write_text(&mut self, text: &str) {
        self.text.push_str(text);
    }

    fn write_error(&mut self, text: &str) {
        self.errors.push_str(text);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replies_render_as_text_or_json_lines() {
        let text = Reply::text("srand", "Random number generator seed set to 3\n");
        assert_eq!(text.render(OutputFormat::Text), "Random number generator seed set to 3\n");
        assert_eq!(
            text.render(OutputFormat::Json),
            "{\"command\":\"srand\",\"text\":\"Random number generator seed set to 3\\n\"}\n"
        );
        let data = Reply::data("excise", serde_json::json!({ "excised": ["a"] }), "a\n");
        assert_eq!(data.render(OutputFormat::Text), "a\n");
        let line = data.render(OutputFormat::Json);
        assert!(line.ends_with('\n'), "one line: {line:?}");
        let json: serde_json::Value = serde_json::from_str(&line).expect("the line is JSON");
        assert_eq!(json, serde_json::json!({ "command": "excise", "excised": ["a"] }));
        assert_eq!(Reply::text("echo", "").render(OutputFormat::Json), "");
    }

    #[test]
    fn a_memory_output_keeps_replies_text_and_errors() {
        let mut memory = MemoryOutput::new();
        memory.write_text("\n     1: O: O1 (greet)");
        memory.reply(Reply::text("echo", "hi\n"), OutputFormat::Text);
        memory.write_error("error: no\n");
        assert_eq!(memory.text(), "\n     1: O: O1 (greet)hi\n");
        assert_eq!(memory.errors(), "error: no\n");
        assert_eq!(memory.take_replies(), vec![Reply::text("echo", "hi\n")]);
        assert!(memory.replies().is_empty());
    }
}
