//! Read-only introspection of an agent, for the commands a Soar user inspects an agent with:
//! `print`, `wmes`, `preferences`, `matches`.
//!
//! Everything here is a value: lists of WMEs in Soar's print order, the preferences of a slot
//! with the instantiations behind them, a rule's partial-match counts per condition, the match
//! set. The command renders them as Soar's text or as JSON; the runtime prints nothing. Nothing
//! here changes the agent.

use rustc_hash::FxHashMap;
use tern_compiler::ProductionId;
use tern_compiler::ir::{Condition, PreferenceKind, Rule};
use tern_compiler::network::{NodeKind, PlacedCondition};
use tern_compiler::symbols::Symbol;

use super::Agent;
use super::state::{ImpasseKind, InstId, PrefId, WmeOrigin};
use crate::wm::{Wme, WmeId};

/// One state of the goal stack.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GoalView {
    pub id: Symbol,
    /// 1 for the top state.
    pub level: u32,
    /// The impasse the state is about, and whether it is about `state` (a state no-change)
    /// rather than `operator`; `None` for the top state.
    pub impasse: Option<(ImpasseKind, bool)>,
    /// The selected operator, if there is one.
    pub operator: Option<Symbol>,
}

/// One object printed by `print --depth N ID`: its identifier, how deep in the walk it was
/// printed (0 for the root), and its WMEs in print order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PrintedObject {
    pub id: Symbol,
    pub depth: u32,
    pub wmes: Vec<WmeId>,
}

/// One WME printed by `print --tree`, with its depth in the tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PrintedWme {
    pub wme: WmeId,
    pub depth: u32,
}

/// A WME an instantiation matched, as it was when it matched.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MatchedWmeView {
    pub data: Wme,
    /// Whether the WME is still in working memory.
    pub live: bool,
}

/// One preference of a slot, with what made it.
#[derive(Debug, Clone, PartialEq)]
pub struct PreferenceView {
    pub kind: PreferenceKind,
    pub id: Symbol,
    pub attr: Symbol,
    pub value: Symbol,
    pub referent: Option<Symbol>,
    pub o_supported: bool,
    /// The rule whose instantiation made it.
    pub rule: String,
    /// The WMEs that instantiation matched, in condition (token) order; negated conditions
    /// match none and are left out.
    pub wmes: Vec<MatchedWmeView>,
}

/// The preferences of one slot, in Soar's order: by kind (acceptable, require, reject,
/// prohibit, unary indifferent, best, worst, binary indifferent, better, worse, numeric
/// indifferent), and within a kind higher goals first, newest first.
#[derive(Debug, Clone, PartialEq)]
pub struct SlotView {
    pub id: Symbol,
    pub attr: Symbol,
    /// An operator slot of a state, decided in the decision phase.
    pub context: bool,
    pub preferences: Vec<PreferenceView>,
}

/// The order in which Soar's `preferences` command lists the kinds.
pub const PREFERENCE_PRINT_ORDER: [PreferenceKind; 11] = [
    PreferenceKind::Acceptable,
    PreferenceKind::Require,
    PreferenceKind::Reject,
    PreferenceKind::Prohibit,
    PreferenceKind::UnaryIndifferent,
    PreferenceKind::Best,
    PreferenceKind::Worst,
    PreferenceKind::BinaryIndifferent,
    PreferenceKind::Better,
    PreferenceKind::Worse,
    PreferenceKind::NumericIndifferent,
];

/// How far a rule's conditions match: one entry per condition in match (Rete) order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConditionMatches {
    /// Where the condition is in the rule: `path[0]` indexes `rule.conditions`, and for a
    /// condition inside a conjunctive negation the next index is within it.
    pub path: Vec<usize>,
    /// How many partial matches (tokens) there are up to and including this condition. For
    /// conditions inside a conjunctive negation: `None` (the subnetwork is not counted).
    pub count: Option<usize>,
    /// Nesting: 0 for the rule's own conditions, 1 inside a conjunctive negation.
    pub nesting: u32,
}

/// A rule's partial matches, as `matches RULE` shows them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PartialMatches {
    pub production: ProductionId,
    pub conditions: Vec<ConditionMatches>,
    /// How many complete matches the rule has.
    pub complete: usize,
    /// The index in `conditions` of the first rule-level condition with no partial match.
    pub first_failing: Option<usize>,
}

/// One entry of the match set: a rule and the state it matches in, with its matches.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MatchSetEntry {
    pub production: ProductionId,
    pub rule: String,
    /// The state the match (or instantiation) belongs to.
    pub goal: Option<Symbol>,
    /// The matched WMEs of each match (live WMEs only).
    pub matches: Vec<Vec<WmeId>>,
}

/// What will fire and retract in the next waves: `matches` with no rule named.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct MatchSet {
    /// New matches that fire in persistent (o-supported) waves.
    pub o_assertions: Vec<MatchSetEntry>,
    /// New matches that fire in elaboration (i-supported) waves.
    pub i_assertions: Vec<MatchSetEntry>,
    /// Instantiations whose matches have gone and that retract in the next wave.
    pub retractions: Vec<MatchSetEntry>,
}

impl Agent {
    /// The goal stack from the top state down.
    pub fn goal_stack(&self) -> Vec<GoalView> {
        self.goals
            .iter()
            .map(|goal| GoalView {
                id: goal.id,
                level: goal.level,
                impasse: goal.impasse.as_ref().map(|i| (i.kind, i.attribute_is_state)),
                operator: goal.selected.map(|(operator, _)| operator),
            })
            .collect()
    }

    /// Each substate's goal dependency set, from the top down: the superstate WMEs its
    /// persistent results depend on (`print --gds`). The top state has none.
    pub fn goal_dependency_sets(&self) -> Vec<(Symbol, Vec<WmeId>)> {
        self.goals
            .iter()
            .skip(1)
            .map(|goal| {
                let wmes = goal.dependencies.iter().copied();
                (goal.id, wmes.filter(|&wme| self.memory.get(wme).is_some()).collect())
            })
            .collect()
    }

    /// The bottom state: where `preferences` and `matches` look by default.
    pub fn bottom_state(&self) -> Option<Symbol> {
        self.goals.last().map(|goal| goal.id)
    }

    /// Whether `symbol` is an identifier with WMEs, or any identifier at all.
    pub fn is_identifier(&self, symbol: Symbol) -> bool {
        self.symbols.identifiers.get(symbol).is_some()
    }

    /// An identifier's WMEs in Soar's print order. Soar lists an object's WMEs as
    /// architecture WMEs, input WMEs, then each slot's WMEs followed by its acceptable-
    /// preference WMEs (each list newest first), and sorts that list by the printed attribute
    /// (byte order, like `strcmp`), keeping the order of equal attributes.
    pub fn object_wmes(&self, id: Symbol) -> Vec<WmeId> {
        // Group rank, then slot, then age (newest first).
        let mut keyed: Vec<((u8, u32, u8), u64, WmeId)> = self
            .memory
            .of_id(id)
            .map(|wme| {
                let origin = self.wme_info.get(wme.index()).copied().flatten().map(|i| i.origin);
                let group = match origin {
                    Some(WmeOrigin::Architecture | WmeOrigin::Retrieval(_)) | None => (0, 0, 0),
                    Some(WmeOrigin::Input) => (1, 0, 0),
                    Some(WmeOrigin::Slot(slot, _)) => (2, slot.0, 0),
                    Some(WmeOrigin::Acceptable(slot)) => (2, slot.0, 1),
                };
                (group, self.memory.wme(wme).timetag, wme)
            })
            .collect();
        keyed.sort_by(|a, b| a.0.cmp(&b.0).then(b.1.cmp(&a.1)));
        let mut wmes: Vec<(String, WmeId)> = keyed
            .into_iter()
            .map(|(_, _, wme)| (self.symbols.display(self.memory.wme(wme).attr), wme))
            .collect();
        wmes.sort_by(|a, b| a.0.as_bytes().cmp(b.0.as_bytes()));
        wmes.into_iter().map(|(_, wme)| wme).collect()
    }

    /// The objects `print --depth N ID` shows, in print order: each identifier once, at the
    /// shallowest place it is reached, right after the object it hangs from; an identifier
    /// with no WMEs is left out. The root is at depth 0.
    pub fn print_objects(&self, root: Symbol, depth: u32) -> Vec<PrintedObject> {
        let mut walk = PrintWalk::new(self, root, depth);
        let mut out = Vec::new();
        walk.objects(root, depth, &mut out);
        out
    }

    /// The WMEs `print --tree --depth N ID` shows, one per line: each WME of an object is
    /// followed by the objects it leads to.
    pub fn print_tree(&self, root: Symbol, depth: u32) -> Vec<PrintedWme> {
        let mut walk = PrintWalk::new(self, root, depth);
        let mut out = Vec::new();
        walk.tree(root, depth, &mut out);
        out
    }

    /// The WME with the given time tag, if it is in working memory.
    pub fn wme_by_timetag(&self, timetag: u64) -> Option<WmeId> {
        self.memory.iter().find(|(_, wme)| wme.timetag == timetag).map(|(id, _)| id)
    }

    /// `(timetag: id ^attr value [+])`, as the WME trace and `print --internal` write it.
    pub fn format_wme_with_timetag(&self, wme: WmeId) -> String {
        self.wme_text(wme)
    }

    /// ` ^attr value [+]` of a WME, as `print` writes it inside an object.
    pub fn format_wme_item(&self, wme: WmeId) -> String {
        let data = self.memory.wme(wme);
        let mut text = String::from(" ^");
        self.symbols.write_symbol(&mut text, data.attr);
        text.push(' ');
        self.symbols.write_symbol(&mut text, data.value);
        if data.acceptable {
            text.push_str(" +");
        }
        text
    }

    /// A WME's fields (with its time tag), if it is live.
    pub fn wme_data(&self, wme: WmeId) -> Option<Wme> {
        self.memory.get(wme).copied()
    }

    /// The preferences of the slot `(id ^attr)`, or `None` when there is no such slot.
    pub fn slot_preferences(&self, id: Symbol, attr: Symbol) -> Option<SlotView> {
        let slot = self.find_slot(id, attr)?;
        let record = self.slot_ref(slot);
        let mut preferences = Vec::new();
        for kind in PREFERENCE_PRINT_ORDER {
            let mut list: Vec<PrefId> = record.of_kind(kind).to_vec();
            list.sort_by(|&a, &b| {
                let (a, b) = (self.pref(a), self.pref(b));
                a.level.cmp(&b.level).then(b.sequence.cmp(&a.sequence))
            });
            preferences.extend(list.into_iter().map(|p| self.preference_view(p)));
        }
        Some(SlotView { id, attr, context: record.context, preferences })
    }

    /// The attributes of an identifier that have slots (preferences or slot WMEs), in the
    /// order the slots were made.
    pub fn slot_attributes(&self, id: Symbol) -> Vec<Symbol> {
        self.slots_of_id
            .get(&id)
            .map(|slots| slots.iter().map(|&slot| self.slot_ref(slot).attr).collect())
            .unwrap_or_default()
    }

    /// The preference that put a WME into working memory, for WMEs made from preferences.
    pub fn wme_support(&self, wme: WmeId) -> Option<PreferenceView> {
        match self.wme_info.get(wme.index()).copied().flatten()?.origin {
            WmeOrigin::Slot(_, preference) if self.preferences.get(preference.0).is_some() => {
                Some(self.preference_view(preference))
            }
            _ => None,
        }
    }

    fn preference_view(&self, preference: PrefId) -> PreferenceView {
        let record = self.pref(preference);
        let instantiation = self.instantiations.get(record.instantiation.0);
        PreferenceView {
            kind: record.kind,
            id: record.id,
            attr: record.attr,
            value: record.value,
            referent: record.referent,
            o_supported: record.o_supported,
            rule: instantiation.map(|i| i.rule.to_string()).unwrap_or_default(),
            wmes: instantiation.map(|i| self.instantiation_wmes(i)).unwrap_or_default(),
        }
    }

    fn instantiation_wmes(
        &self,
        instantiation: &super::state::Instantiation,
    ) -> Vec<MatchedWmeView> {
        instantiation
            .wmes
            .iter()
            .flatten()
            .map(|matched| MatchedWmeView {
                data: matched.data,
                live: self
                    .memory
                    .get(matched.wme)
                    .is_some_and(|wme| wme.timetag == matched.data.timetag),
            })
            .collect()
    }

    /// How far a rule matches: the partial-match count of each condition in match order and
    /// the first condition nothing matches, as Soar's `matches RULE` shows them.
    pub fn partial_matches(&self, production: ProductionId) -> Option<PartialMatches> {
        let compiled = self.network.get_production(production)?;
        let counts: FxHashMap<u16, usize> = self
            .matcher
            .partial_match_counts(&self.network, production)
            .into_iter()
            .filter(|(node, _)| {
                !matches!(
                    self.network.node(*node).kind,
                    NodeKind::Production(_) | NodeKind::NccPartner { .. }
                )
            })
            .map(|(node, count)| (self.network.node(node).level, count))
            .collect();
        let mut conditions = Vec::new();
        let mut first_failing = None;
        for placed in &compiled.order {
            let count = counts.get(&placed.level).copied();
            if count == Some(0) && first_failing.is_none() {
                first_failing = Some(conditions.len());
            }
            conditions.push(ConditionMatches { path: vec![placed.index], count, nesting: 0 });
            if matches!(compiled.rule.conditions[placed.index], Condition::Conjunctive { .. }) {
                push_inner(&placed.inner, &[placed.index], 1, &mut conditions);
            }
        }
        let complete = self.matcher.matches_of(&self.network, production).len();
        Some(PartialMatches { production, conditions, complete, first_failing })
    }

    /// The checked rule of a production (for printing its conditions).
    pub fn rule_of(&self, production: ProductionId) -> Option<&Rule> {
        self.network.get_production(production).map(|compiled| &compiled.rule)
    }

    /// The complete matches of a production: the matched WMEs of each, by condition.
    pub fn complete_matches(&self, production: ProductionId) -> Vec<Vec<Option<WmeId>>> {
        if self.network.get_production(production).is_none() {
            return Vec::new();
        }
        self.matcher
            .matches_of(&self.network, production)
            .into_iter()
            .map(|match_id| {
                let mut wmes = Vec::new();
                self.matcher.match_wmes(match_id, &mut wmes);
                wmes
            })
            .collect()
    }

    /// The match set: what fires and what retracts next, per state from the top down, in
    /// the order it will happen.
    pub fn match_set(&self) -> MatchSet {
        let mut set = MatchSet::default();
        for goal in &self.goals {
            // New matches are fired newest first.
            for (list, out) in [
                (&goal.pending.o_assertions, &mut set.o_assertions),
                (&goal.pending.i_assertions, &mut set.i_assertions),
            ] {
                for &match_id in list.iter().rev() {
                    let production = self.matcher.match_production(match_id);
                    let mut wmes = Vec::new();
                    self.matcher.match_wmes(match_id, &mut wmes);
                    let wmes: Vec<WmeId> = wmes.into_iter().flatten().collect();
                    add_entry(out, self, production, Some(goal.id), wmes);
                }
            }
            for &instantiation in &goal.pending.retractions {
                self.add_retraction(&mut set, instantiation, Some(goal.id));
            }
        }
        for &instantiation in &self.nil_goal_retractions {
            self.add_retraction(&mut set, instantiation, None);
        }
        set
    }

    fn add_retraction(&self, set: &mut MatchSet, instantiation: InstId, goal: Option<Symbol>) {
        let Some(record) = self.instantiations.get(instantiation.0) else { return };
        let wmes: Vec<WmeId> = record
            .wmes
            .iter()
            .flatten()
            .filter(|m| self.memory.get(m.wme).is_some_and(|w| w.timetag == m.data.timetag))
            .map(|m| m.wme)
            .collect();
        add_entry(&mut set.retractions, self, record.production, goal, wmes);
    }
}

/// Adds a match to the entry of its (production, goal), making the entry if needed.
fn add_entry(
    entries: &mut Vec<MatchSetEntry>,
    agent: &Agent,
    production: ProductionId,
    goal: Option<Symbol>,
    wmes: Vec<WmeId>,
) {
    if let Some(entry) =
        entries.iter_mut().find(|entry| entry.production == production && entry.goal == goal)
    {
        entry.matches.push(wmes);
        return;
    }
    let rule = agent.productions.info(production).map(|info| info.name.clone()).unwrap_or_default();
    entries.push(MatchSetEntry { production, rule, goal, matches: vec![wmes] });
}

fn push_inner(
    placed: &[PlacedCondition],
    prefix: &[usize],
    nesting: u32,
    out: &mut Vec<ConditionMatches>,
) {
    for inner in placed {
        let mut path = prefix.to_vec();
        path.push(inner.index);
        out.push(ConditionMatches { path: path.clone(), count: None, nesting });
        push_inner(&inner.inner, &path, nesting + 1, out);
    }
}

/// The two passes of Soar's working-memory print: first mark each identifier with the
/// largest depth it is reached at, then print each identifier once, where it has that depth.
struct PrintWalk<'a> {
    agent: &'a Agent,
    /// The largest remaining depth each identifier is reached with.
    depth_of: FxHashMap<Symbol, u32>,
    printed: rustc_hash::FxHashSet<Symbol>,
    /// The depth asked for: remaining depth `d` prints at `total - d`.
    total: u32,
    /// Each identifier's WMEs, computed once.
    wmes: FxHashMap<Symbol, Vec<WmeId>>,
}

impl<'a> PrintWalk<'a> {
    fn new(agent: &'a Agent, root: Symbol, depth: u32) -> PrintWalk<'a> {
        let mut walk = PrintWalk {
            agent,
            depth_of: FxHashMap::default(),
            printed: Default::default(),
            total: depth,
            wmes: FxHashMap::default(),
        };
        walk.mark(root, depth);
        walk
    }

    fn wmes_of(&mut self, id: Symbol) -> Vec<WmeId> {
        let agent = self.agent;
        self.wmes.entry(id).or_insert_with(|| agent.object_wmes(id)).clone()
    }

    fn mark(&mut self, symbol: Symbol, depth: u32) {
        if !self.agent.is_identifier(symbol) {
            return;
        }
        if self.depth_of.get(&symbol).is_some_and(|&marked| marked >= depth) {
            return;
        }
        self.depth_of.insert(symbol, depth);
        if depth <= 1 {
            return;
        }
        for wme in self.wmes_of(symbol) {
            let data = *self.agent.memory.wme(wme);
            self.mark(data.attr, depth - 1);
            self.mark(data.value, depth - 1);
        }
    }

    /// Whether to print `symbol` here, and at which remaining depth.
    fn visit(&mut self, symbol: Symbol, depth: u32) -> Option<u32> {
        if !self.agent.is_identifier(symbol) || self.printed.contains(&symbol) {
            return None;
        }
        let marked = self.depth_of.get(&symbol).copied().unwrap_or(depth);
        if marked > depth {
            return None;
        }
        self.printed.insert(symbol);
        Some(marked)
    }

    fn objects(&mut self, symbol: Symbol, depth: u32, out: &mut Vec<PrintedObject>) {
        let Some(depth) = self.visit(symbol, depth) else { return };
        let wmes = self.wmes_of(symbol);
        if !wmes.is_empty() {
            out.push(PrintedObject { id: symbol, depth: self.total - depth, wmes: wmes.clone() });
        }
        if depth > 1 {
            for wme in wmes {
                let data = *self.agent.memory.wme(wme);
                self.objects(data.attr, depth - 1, out);
                self.objects(data.value, depth - 1, out);
            }
        }
    }

    fn tree(&mut self, symbol: Symbol, depth: u32, out: &mut Vec<PrintedWme>) {
        let Some(depth) = self.visit(symbol, depth) else { return };
        for wme in self.wmes_of(symbol) {
            out.push(PrintedWme { wme, depth: self.total - depth });
            if depth > 1 {
                let data = *self.agent.memory.wme(wme);
                self.tree(data.attr, depth - 1, out);
                self.tree(data.value, depth - 1, out);
            }
        }
    }
}
