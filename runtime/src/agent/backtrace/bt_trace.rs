//! `trace --backtracing`: chunking's dependency analysis as Soar prints it, step by step
//! while the walk runs: each result, each instantiation backtraced through (or already
//! backtraced), the grounds and locals found so far after each, and each local traced in
//! turn. The text is Soar 9.6.3's; each step is one [`TraceEvent::Backtrace`], made only when
//! the category is on.

use super::{Found, Walk};
use crate::agent::Agent;
use crate::agent::state::{InstId, PrefId};
use crate::trace::TraceEvent;

impl Agent {
    fn tracing_backtracing(&self) -> bool {
        self.settings.trace.backtracing
    }

    fn emit_backtrace(&mut self, text: String) {
        self.emit(TraceEvent::Backtrace { text });
    }

    /// `For result preference (S1 ^seen yes +) `, before the result's instantiation.
    pub(super) fn trace_bt_result(&mut self, result: PrefId) {
        if self.tracing_backtracing() {
            let text = format!("\nFor result preference {} ", self.preference_text(result));
            self.emit_backtrace(text);
        }
    }

    /// `... BT through instantiation of RULE`, and whether it was backtraced already.
    pub(super) fn trace_bt_instantiation(&mut self, instantiation: InstId, already: bool) {
        if !self.tracing_backtracing() {
            return;
        }
        let name = self.instantiations.get(instantiation.0).map_or_else(
            || "[Architectural Fake Instantiation]".to_owned(),
            |inst| inst.rule.to_string(),
        );
        let mut text = format!("... BT through instantiation of {name}\n");
        if already {
            text.push_str("(We already backtraced through this instantiation.)\n");
        }
        self.emit_backtrace(text);
    }

    /// The grounds and the locals found so far, after an instantiation's conditions.
    pub(super) fn trace_bt_lists(&mut self, walk: &Walk) {
        if !self.tracing_backtracing() {
            return;
        }
        let mut text = String::from("  -->Grounds:\n");
        for found in &walk.grounds {
            text.push_str(&format!("     {}\n", self.wme_data_text(&found.wme.data, true)));
        }
        text.push_str("\n  -->Locals:\n");
        for found in &walk.locals {
            text.push_str(&format!("     {}\n", self.wme_data_text(&found.wme.data, true)));
        }
        text.push('\n');
        self.emit_backtrace(text);
    }

    /// `*** Tracing Locals ***`, once the results are backtraced.
    pub(super) fn trace_bt_locals_header(&mut self) {
        if self.tracing_backtracing() {
            self.emit_backtrace("\n\n*** Tracing Locals ***\n".to_owned());
        }
    }

    /// `For local (8: S2 ^superstate S1) `, before the local's instantiation.
    pub(super) fn trace_bt_local(&mut self, local: &Found) {
        if self.tracing_backtracing() {
            let text = format!("\nFor local {} ", self.wme_data_text(&local.wme.data, true));
            self.emit_backtrace(text);
        }
    }

    /// A local no rule made (an architecture WME, or one whose instantiation is gone).
    pub(super) fn trace_bt_no_trace(&mut self) {
        if self.tracing_backtracing() {
            self.emit_backtrace("...no trace, can't BT".to_owned());
        }
    }
}
