//! Operator selection knowledge: the preferences that chose a substate's operator.
//!
//! Soar's manual ("Relevant Operator Selection Knowledge Tracking", and "Determining Which
//! OSK Preferences are Relevant"): when an operator is selected in a substate, the
//! preferences that played a necessary part in the choice are kept with it (the ROSK); an
//! instantiation that tests the selected operator is then backtraced through the rules that
//! made those preferences as well, so that a chunk also tests the superstate knowledge that
//! made the substate choose as it did. With `chunk add-osk on` (Soar 9.6.3's default) every
//! filter of the decision contributes; with it off only the requirement preferences do
//! (require and prohibit).
//!
//! The knowledge is computed once, when the operator is selected, and kept on the goal with
//! the serial of each preference's instantiation, so a later backtrace follows only
//! instantiations that are still the ones that made the preferences.

use tern_compiler::ir::PreferenceKind;
use tern_compiler::symbols::Symbol;

use super::Agent;
use super::state::{InstId, PrefId, SlotId};

/// One preference of a selected operator's selection knowledge, by the instantiation that
/// made it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SelectionKnowledge {
    pub preference: PrefId,
    pub instantiation: InstId,
    /// The instantiation's serial when the operator was selected.
    pub serial: u64,
}

impl Agent {
    /// The relevant operator selection knowledge of `winner`, just selected in `slot`:
    /// the preferences each filter of Soar's preference semantics needed to reach it.
    pub(crate) fn selection_knowledge(
        &self,
        slot: SlotId,
        winner: Symbol,
    ) -> Vec<SelectionKnowledge> {
        let slot_ref = self.slot_ref(slot);
        let of = |kind: PreferenceKind| slot_ref.of_kind(kind);
        let first_for = |kind: PreferenceKind, value: Symbol| {
            of(kind).iter().copied().find(|&preference| self.pref(preference).value == value)
        };
        let mut chosen: Vec<PrefId> = Vec::new();
        // Require: the require preference that selected the operator is all there is.
        if let Some(require) = first_for(PreferenceKind::Require, winner) {
            return self.knowledge_of(&[require]);
        }
        let mut candidates: Vec<Symbol> = Vec::new();
        for &preference in of(PreferenceKind::Acceptable) {
            let value = self.pref(preference).value;
            if !candidates.contains(&value) {
                candidates.push(value);
            }
        }
        // Prohibit and reject: what eliminated the other candidates.
        let desirability = self.learning.add_osk;
        let eliminated: Vec<Symbol> = candidates
            .iter()
            .copied()
            .filter(|&value| {
                first_for(PreferenceKind::Prohibit, value).is_some()
                    || first_for(PreferenceKind::Reject, value).is_some()
            })
            .collect();
        for &value in &eliminated {
            chosen.extend(first_for(PreferenceKind::Prohibit, value));
            if desirability {
                chosen.extend(first_for(PreferenceKind::Reject, value));
            }
        }
        if !desirability {
            return self.knowledge_of(&chosen);
        }
        candidates.retain(|value| !eliminated.contains(value));
        // Better and worse: every such preference about a candidate that is not worse than
        // another.
        let beats = |a: Symbol, b: Symbol| {
            of(PreferenceKind::Better).iter().any(|&p| {
                let record = self.pref(p);
                record.value == a && record.referent == Some(b)
            }) || of(PreferenceKind::Worse).iter().any(|&p| {
                let record = self.pref(p);
                record.value == b && record.referent == Some(a)
            })
        };
        let not_worse: Vec<Symbol> = candidates
            .iter()
            .copied()
            .filter(|&value| !candidates.iter().any(|&other| other != value && beats(other, value)))
            .collect();
        for kind in [PreferenceKind::Better, PreferenceKind::Worse] {
            for &preference in of(kind) {
                let record = self.pref(preference);
                let Some(referent) = record.referent else { continue };
                let about_candidates =
                    candidates.contains(&record.value) && candidates.contains(&referent);
                let about_survivor =
                    not_worse.contains(&record.value) || not_worse.contains(&referent);
                if about_candidates && about_survivor {
                    self.add_first(&mut chosen, preference);
                }
            }
        }
        let mut remaining = if not_worse.is_empty() { candidates } else { not_worse };
        // Best: the best preferences of the candidates left.
        let best: Vec<Symbol> = remaining
            .iter()
            .copied()
            .filter(|&value| first_for(PreferenceKind::Best, value).is_some())
            .collect();
        if !best.is_empty() {
            for &value in &best {
                chosen.extend(first_for(PreferenceKind::Best, value));
            }
            remaining = best;
        }
        // Worst: the worst preferences that removed a candidate.
        let not_worst: Vec<Symbol> = remaining
            .iter()
            .copied()
            .filter(|&value| first_for(PreferenceKind::Worst, value).is_none())
            .collect();
        if !not_worst.is_empty() && not_worst.len() < remaining.len() {
            for &value in remaining.iter().filter(|value| !not_worst.contains(value)) {
                chosen.extend(first_for(PreferenceKind::Worst, value));
            }
            remaining = not_worst;
        }
        // Indifferent: what let the exploration policy choose among the candidates left.
        if remaining.len() > 1 {
            let numeric_for = |value: Symbol| {
                of(PreferenceKind::NumericIndifferent)
                    .iter()
                    .copied()
                    .filter(move |&p| self.pref(p).value == value)
            };
            let binary_with = |others: &[Symbol]| -> Vec<PrefId> {
                of(PreferenceKind::BinaryIndifferent)
                    .iter()
                    .copied()
                    .filter(|&p| {
                        let record = self.pref(p);
                        let Some(referent) = record.referent else { return false };
                        (record.value == winner && others.contains(&referent))
                            || (referent == winner && others.contains(&record.value))
                    })
                    .collect()
            };
            let numeric = remaining.iter().any(|&value| numeric_for(value).next().is_some());
            let others: Vec<Symbol> = if numeric {
                chosen.extend(numeric_for(winner));
                remaining
                    .iter()
                    .copied()
                    .filter(|&value| value != winner && numeric_for(value).next().is_none())
                    .collect()
            } else {
                chosen.extend(first_for(PreferenceKind::UnaryIndifferent, winner));
                remaining.iter().copied().filter(|&value| value != winner).collect()
            };
            for preference in binary_with(&others) {
                self.add_first(&mut chosen, preference);
            }
        }
        self.knowledge_of(&chosen)
    }

    /// Adds a binary preference unless one of the same kind, value and referent is there
    /// (Soar keeps the first it meets: more would make the chunk over-specific).
    fn add_first(&self, chosen: &mut Vec<PrefId>, preference: PrefId) {
        let record = self.pref(preference);
        let same = chosen.iter().any(|&other| {
            let other = self.pref(other);
            other.kind == record.kind
                && other.value == record.value
                && other.referent == record.referent
        });
        if !same {
            chosen.push(preference);
        }
    }

    fn knowledge_of(&self, preferences: &[PrefId]) -> Vec<SelectionKnowledge> {
        preferences
            .iter()
            .filter_map(|&preference| {
                let instantiation = self.pref(preference).instantiation;
                let inst = self.instantiations.get(instantiation.0)?;
                Some(SelectionKnowledge { preference, instantiation, serial: inst.serial })
            })
            .collect()
    }
}
