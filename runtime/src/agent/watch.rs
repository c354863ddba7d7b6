//! The events of the trace categories that the levels do not cover: learned rules (`watch
//! --learning`), and the indifferent choices (`watch --indifferent-selection`). Episodic and
//! semantic memory build theirs in `long_term`. Each is built only when its category is on
//! ([`super::TraceCategories`]), so a quiet agent pays nothing for them.

use tern_compiler::ProductionId;

use super::{Agent, LearningTrace};
use crate::trace::{CandidateTrace, TraceEvent};

impl Agent {
    /// A chunk was learned: its name, and at `fullprint` the whole rule as source.
    pub(crate) fn trace_learned(&mut self, production: ProductionId) {
        let learning = self.settings.trace.learning;
        if learning == LearningTrace::NoPrint {
            return;
        }
        let Some(info) = self.productions.info(production) else { return };
        let rule = info.name.clone();
        let source = (learning == LearningTrace::FullPrint)
            .then(|| tern_grammar::print_production(&info.source));
        self.emit(TraceEvent::Learned { rule: rule.clone() });
        if let Some(source) = source {
            self.emit(TraceEvent::LearnedSource { rule, source });
        }
    }

    /// An indifferent choice among `candidates` (with their numeric `values`), when the
    /// category is on. `probabilities` are the policy's, for the policies that draw by weight.
    pub(crate) fn trace_indifferent_selection(
        &mut self,
        candidates: &[tern_compiler::symbols::Symbol],
        values: &[f64],
        probabilities: Option<&[f64]>,
        chosen: tern_compiler::symbols::Symbol,
    ) {
        let candidates = candidates
            .iter()
            .zip(values)
            .enumerate()
            .map(|(index, (&candidate, &value))| CandidateTrace {
                candidate: self.symbols.display(candidate),
                value,
                probability: probabilities.and_then(|p| p.get(index).copied()),
            })
            .collect();
        let chosen = self.symbols.display(chosen);
        self.emit(TraceEvent::IndifferentSelection { candidates, chosen });
    }
}
