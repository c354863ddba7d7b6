//! Production memory as the user sees it: names, kinds, firing counts, and the source of each
//! rule (for `print`).

use std::sync::Arc;

use rustc_hash::FxHashMap;
use tern_compiler::ProductionId;
use tern_compiler::ir::RuleKind;
use tern_grammar::ast;

/// What is known about one loaded production.
#[derive(Debug, Clone)]
pub struct ProductionInfo {
    pub name: String,
    pub kind: RuleKind,
    pub firing_count: u64,
    /// The rule as written (or as learned), for printing.
    pub source: ast::Production,
    /// Order of loading: larger is newer.
    pub sequence: u64,
    /// How many levels of learning lie behind a learned rule (1 for a chunk learned from a
    /// user rule's firing, 2 for one learned from a chunk's, ...).
    pub naming_depth: u32,
    /// For a learned rule, the user rule its learning started from.
    pub original_name: Option<String>,
    /// For a learned rule, how it was learned (`explain`). Boxed: a session may hold hundreds
    /// of thousands of user rules, which have none.
    pub explanation: Option<Box<Explanation>>,
    /// The rule's `equivalence::shape`, under which the agent files it to find duplicates.
    pub shape: u64,
    /// The name once more, shared by every instantiation of the rule (so that a firing
    /// copies a pointer instead of the text).
    pub(crate) shared_name: Arc<str>,
    /// Whether the right-hand side calls `cmd`, found at the first firing (so that later
    /// firings skip the search of its actions).
    pub(crate) runs_commands: Option<bool>,
}

/// How a rule was learned: the firings of the substate it was built from, and which WME
/// became which condition.
#[derive(Debug, Clone, Default)]
pub struct Explanation {
    /// The decision cycle it was learned in.
    pub decision: u64,
    /// The firings backtraced through, in the order visited.
    pub firings: Vec<FiringExplanation>,
    /// The superstate WMEs the learned rule's conditions were made from, in the order found.
    pub grounds: Vec<GroundExplanation>,
    /// The negated conditions the learned rule kept.
    pub negations: Vec<NegationExplanation>,
    /// The identities of the explanation (one a variable, or a field tested without one, of
    /// each backtraced firing), in the order they were met, with the identity set each joined.
    pub identities: Vec<IdentityExplanation>,
    /// The identity sets, by number, and what each became in the learned rule.
    pub identity_sets: Vec<IdentitySetExplanation>,
    /// The constraints the explanation placed on identities, in the order they were found.
    pub constraints: Vec<ConstraintExplanation>,
    /// The operator selection knowledge backtraced through: the rules that made the
    /// preferences which selected a substate operator the explanation tested, in order, each
    /// with its firing's number (from 1, 0 if it is not among the firings).
    pub selection_knowledge: Vec<(usize, String)>,
}

/// One identity of the explanation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IdentityExplanation {
    /// The identity's number.
    pub identity: u32,
    /// The firing it belongs to, numbered as `explain instantiation` numbers them (from 1).
    pub instantiation: usize,
    pub rule: String,
    /// The variable as the rule wrote it (`<d>`), or, for a field tested without a variable,
    /// the field and the condition's number (`value of condition 2`).
    pub name: String,
    /// The identity set it joined (the number of the set's representative identity).
    pub set: u32,
}

/// One identity set and what it became.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IdentitySetExplanation {
    pub set: u32,
    pub mapping: IdentityMapping,
    /// Some condition of the learned rule carries the set, or it became one of the rule's
    /// variables.
    pub in_rule: bool,
}

/// What an identity set became in the learned rule.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum IdentityMapping {
    /// The learned rule's variable, without angle brackets (`d1`).
    Variable(String),
    /// Literalized: the rule tests the constant the set matched (`12`).
    Literal(String),
    /// Neither: no condition of the learned rule carries it (it was local to the substate).
    Unmapped,
}

/// One constraint of the explanation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConstraintExplanation {
    /// The identity set constrained.
    pub set: u32,
    /// What that set became.
    pub on: IdentityMapping,
    /// The test, on the learned rule's terms: `> <f1>`, `< 23`, `<< red blue >>`, `@+`.
    pub test: String,
    /// The test as the rule wrote it, on its own variables: `> <f>`.
    pub written: String,
    /// The firing it came from (from 1), its rule, and the condition as the rule wrote it.
    pub instantiation: usize,
    pub rule: String,
    pub condition: String,
}

/// One firing of the substate that a learned rule was built from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FiringExplanation {
    pub rule: String,
    /// The WMEs it matched, in match order, with their time tags: `(12: S1 ^operator O2 +)`.
    pub wmes: Vec<String>,
}

/// One superstate WME behind a learned rule's condition.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GroundExplanation {
    /// The WME with its time tag: `(12: S1 ^operator O2 +)`.
    pub wme: String,
    /// The backtraced rule whose condition matched it, and that condition as the rule wrote it
    /// (`(<s> ^operator <o> +)`); none for a tie's item, which the architecture made.
    pub matched: Option<(String, String)>,
    /// The learned rule's condition it became: `(<s1> ^operator <o1> +)`.
    pub condition: String,
}

/// A negated condition a learned rule kept.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NegationExplanation {
    /// The backtraced rule it came from.
    pub rule: String,
    /// The condition as the learned rule tests it: `-(<b1> ^painted yes)`.
    pub condition: String,
}

/// The loaded productions.
#[derive(Debug, Default)]
pub struct Productions {
    /// Keyed by each rule's shared name, so a rule's name is stored twice, not three times.
    by_name: FxHashMap<Arc<str>, ProductionId>,
    info: Vec<Option<ProductionInfo>>,
    next_sequence: u64,
}

impl Productions {
    pub(crate) fn insert(
        &mut self,
        id: ProductionId,
        name: String,
        kind: RuleKind,
        source: ast::Production,
    ) {
        if self.info.len() <= id.index() {
            self.info.resize(id.index() + 1, None);
        }
        self.next_sequence += 1;
        let shared_name: Arc<str> = name.as_str().into();
        self.by_name.insert(Arc::clone(&shared_name), id);
        self.info[id.index()] = Some(ProductionInfo {
            name,
            kind,
            firing_count: 0,
            source,
            sequence: self.next_sequence,
            naming_depth: 0,
            original_name: None,
            explanation: None,
            shape: 0,
            shared_name,
            runs_commands: None,
        });
    }

    pub(crate) fn remove(&mut self, id: ProductionId) -> Option<ProductionInfo> {
        let info = self.info.get_mut(id.index())?.take()?;
        if self.by_name.get(info.name.as_str()) == Some(&id) {
            self.by_name.remove(info.name.as_str());
        }
        Some(info)
    }

    pub fn by_name(&self, name: &str) -> Option<ProductionId> {
        self.by_name.get(name).copied()
    }

    pub fn info(&self, id: ProductionId) -> Option<&ProductionInfo> {
        self.info.get(id.index()).and_then(Option::as_ref)
    }

    pub(crate) fn info_mut(&mut self, id: ProductionId) -> Option<&mut ProductionInfo> {
        self.info.get_mut(id.index()).and_then(Option::as_mut)
    }

    pub fn ids(&self) -> impl Iterator<Item = ProductionId> + '_ {
        self.info
            .iter()
            .enumerate()
            .filter_map(|(index, info)| info.as_ref().map(|_| ProductionId(index as u32)))
    }

    /// Every production, oldest first.
    pub fn in_load_order(&self) -> Vec<(ProductionId, &ProductionInfo)> {
        let mut all: Vec<(ProductionId, &ProductionInfo)> = self
            .info
            .iter()
            .enumerate()
            .filter_map(|(index, info)| Some((ProductionId(index as u32), info.as_ref()?)))
            .collect();
        all.sort_by_key(|(_, info)| info.sequence);
        all
    }

    pub fn count(&self) -> usize {
        self.by_name.len()
    }

    pub fn count_of(&self, kind: RuleKind) -> usize {
        self.info.iter().flatten().filter(|info| info.kind == kind).count()
    }

    /// Zeroes every firing count (`init-soar`).
    pub(crate) fn reset_counts(&mut self) {
        for info in self.info.iter_mut().flatten() {
            info.firing_count = 0;
        }
    }
}
