//! The structure of a shared Rete network: alpha memories, beta nodes, productions.
//!
//! This is the network's blueprint. The runtime executes it and owns everything that changes
//! as working memory changes (tokens, the contents of alpha memories, which nodes are
//! unlinked); this module owns what changes as rules come and go.
//!
//! * Alpha memories are keyed by the constants a condition tests for equality on its
//!   identifier, attribute and value fields (any of the three may be absent, as in Soar), plus
//!   whether it matches acceptable-preference WMEs. Tests against constants that are not
//!   equalities (`> 3`, `<< a b >>`, `state`) are filters of the alpha memory, so the runtime
//!   can index them instead of visiting a join node per rule. Equal conditions share one
//!   alpha memory.
//! * Beta nodes: joins (with their equality and relational tests against earlier conditions,
//!   one equality chosen as the hash key), negative nodes, conjunctive-negation (NCC) nodes
//!   with their partners, and production nodes. A node is shared by every rule whose
//!   conditions, in match order, begin the same way; finding the node to share is one hash
//!   lookup on (parent, node contents), never a scan of the parent's children.
//! * Nodes and alpha memories are reference counted, so excising a rule removes exactly the
//!   nodes no other rule uses. Slots are reused after removal; each node also has a serial
//!   number that only grows, which dumps use so that they stay stable.

use std::hash::{Hash, Hasher};

use rustc_hash::FxHasher;
use serde::Serialize;
use smallvec::{SmallVec, smallvec};
use tern_grammar::ast::Relation;

use crate::hash_index::HashIndex;
use crate::ir::{Condition, Field, FieldTest, Rule, Triple, VarId, VariableRole};
use crate::order::{OrderOptions, Placement, VarSet, order_conditions};
use crate::symbols::Symbol;

/// A beta node: an index into the network's node slots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct NodeId(pub u32);

/// An alpha memory: an index into the network's alpha memory slots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct AlphaMemId(pub u32);

/// A production in the network: an index into its production slots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct ProductionId(pub u32);

/// The conversions every id type has: its index, and to and from the `u32` it wraps (which is
/// how the hash indexes store it).
macro_rules! id_conversions {
    ($($id:ident),*) => {$(
        impl $id {
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }

        impl From<u32> for $id {
            fn from(index: u32) -> $id {
                $id(index)
            }
        }

        impl From<$id> for u32 {
            fn from(id: $id) -> u32 {
                id.0
            }
        }
    )*};
}

id_conversions!(NodeId, AlphaMemId, ProductionId);

/// The root node: the parent of every rule's first condition. It holds one empty token.
pub const ROOT: NodeId = NodeId(0);

/// The equality part of an alpha memory's tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct AlphaKey {
    pub id: Option<Symbol>,
    pub attr: Option<Symbol>,
    pub value: Option<Symbol>,
    pub acceptable: bool,
}

impl AlphaKey {
    pub fn field(&self, field: Field) -> Option<Symbol> {
        match field {
            Field::Id => self.id,
            Field::Attr => self.attr,
            Field::Value => self.value,
        }
    }

    /// Which of the three fields the key fixes, as a 3-bit mask (id = 1, attr = 2, value = 4).
    pub fn shape(&self) -> u8 {
        u8::from(self.id.is_some())
            | (u8::from(self.attr.is_some()) << 1)
            | (u8::from(self.value.is_some()) << 2)
    }
}

/// A test of one WME field against a constant, other than plain equality.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum ConstantTest {
    /// `> 3`, `<> a`, `<=> 1.0`, and a second equality constant on an already keyed field.
    Relation(Relation, Symbol),
    /// `<< a b c >>`.
    Disjunction(Box<[Symbol]>),
    /// The identifier is a state.
    Goal,
    /// The identifier is an impasse.
    Impasse,
    /// The field holds an identifier linked to a long-term identifier.
    IsLti,
    /// The field does not hold an identifier linked to a long-term identifier.
    IsNotLti,
}

/// A constant test on one field of a WME.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct AlphaFilter {
    pub field: Field,
    pub test: ConstantTest,
}

/// An alpha memory's filters. Most memories have none or one, kept inline: a network may
/// have a hundred thousand memories, and an allocation each would cost more than the bytes.
pub type AlphaFilters = SmallVec<[AlphaFilter; 1]>;

/// An alpha memory's definition.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize)]
pub struct AlphaMemory {
    pub key: AlphaKey,
    /// Sorted, so equal memories compare equal.
    pub filters: AlphaFilters,
    /// How many beta nodes read this memory.
    pub users: u32,
    pub serial: u32,
}

/// A place in a token: the field of the WME that matched the condition at `level` (levels
/// count from 1; a node's own level is the WME being joined).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct Location {
    pub level: u16,
    pub field: Field,
}

/// A test between the WME being joined and an earlier (or the same) WME of the token.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct JoinTest {
    /// The field of the WME being joined.
    pub field: Field,
    pub relation: Relation,
    /// What it is compared with.
    pub other: Location,
}

/// A node's join tests. Most nodes have one or two, kept inline, in the bytes a boxed slice
/// would take for its pointer and length.
pub type JoinTests = SmallVec<[JoinTest; 2]>;

/// The tests of a join or negative node.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize)]
pub struct JoinSpec {
    pub alpha: AlphaMemId,
    /// Sorted, so equal nodes compare equal.
    pub tests: JoinTests,
    /// The index in `tests` of the equality used to hash this join, if it has one with an
    /// earlier level.
    pub hash: Option<u8>,
}

impl JoinSpec {
    pub fn hash_test(&self) -> Option<&JoinTest> {
        self.hash.map(|index| &self.tests[index as usize])
    }
}

/// What a beta node does.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub enum NodeKind {
    Root,
    /// Joins each parent token with each WME of the alpha memory that passes the tests.
    Join(JoinSpec),
    /// Passes a parent token on while no WME of the alpha memory passes the tests.
    Negative(JoinSpec),
    /// Passes a parent token on while its subnetwork has no result for it.
    Ncc {
        partner: NodeId,
    },
    /// The bottom of an NCC's subnetwork: collects its results for the NCC node.
    NccPartner {
        ncc: NodeId,
        levels: u16,
    },
    /// A rule matches: every token reaching here is an instantiation.
    Production(ProductionId),
}

/// A beta node.
#[derive(Debug, Clone, Serialize)]
pub struct Node {
    pub kind: NodeKind,
    /// `None` only for the root.
    pub parent: Option<NodeId>,
    /// The length of the tokens this node outputs (the root's is 0).
    pub level: u16,
    /// How many productions use this node.
    pub users: u32,
    pub serial: u32,
}

/// A condition in match order, with the token level it occupies.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct PlacedCondition {
    /// The index of the condition in its list (the rule's, or the enclosing negation's).
    pub index: usize,
    pub level: u16,
    /// For a conjunctive negation: its conditions in match order, at the levels of its
    /// subnetwork.
    pub inner: Vec<PlacedCondition>,
}

/// A production as the network holds it.
#[derive(Debug, Clone, Serialize)]
pub struct CompiledProduction {
    pub rule: Rule,
    pub node: NodeId,
    /// The rule's top-level conditions in match order; the i-th is at level i + 1.
    pub order: Vec<PlacedCondition>,
    /// For each variable bound on the left-hand side, where its value is in a token.
    pub bindings: Locations,
    /// Every node the production uses, in the order its path was built.
    pub nodes: NodeList,
}

/// Where each of a rule's variables is in a token. Up to four are kept inline, in the same
/// 24 bytes a `Vec` takes, so most rules need no allocation for them (nor for their
/// [`NodeList`]).
pub type Locations = SmallVec<[Option<Location>; 4]>;

/// Nodes of one rule: its path, or those a change made. Up to four are kept inline.
pub type NodeList = SmallVec<[NodeId; 4]>;

impl CompiledProduction {
    pub fn binding(&self, var: VarId) -> Option<Location> {
        self.bindings.get(var.index()).copied().flatten()
    }
}

/// What adding a rule changed: the runtime fills the new nodes from working memory.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Added {
    pub production: ProductionId,
    /// Alpha memories created for the rule.
    pub new_alpha_memories: SmallVec<[AlphaMemId; 4]>,
    /// Beta nodes created for the rule, parents before children (the production node last).
    pub new_nodes: NodeList,
}

/// What excising a rule removed; the runtime drops their memories.
#[derive(Debug, Clone)]
pub struct Excised {
    pub rule: Rule,
    /// Beta nodes removed, children before parents (the production node first), with what
    /// they were.
    pub removed_nodes: Vec<(NodeId, Node)>,
    pub removed_alpha_memories: Vec<(AlphaMemId, AlphaMemory)>,
}

/// What a shareable node is, for finding it again: the parts of a node two rules must agree
/// on to share it. Only its hash is stored; equality is checked against the node itself.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum ShareKey<'a> {
    Join {
        parent: NodeId,
        alpha: AlphaMemId,
        tests: &'a [JoinTest],
        hash: Option<u8>,
    },
    Negative {
        parent: NodeId,
        alpha: AlphaMemId,
        tests: &'a [JoinTest],
        hash: Option<u8>,
    },
    /// An NCC node by its parent and the bottom of its subnetwork.
    Ncc {
        parent: NodeId,
        bottom: NodeId,
    },
}

impl ShareKey<'_> {
    fn hash(&self) -> u64 {
        let mut hasher = FxHasher::default();
        Hash::hash(self, &mut hasher);
        hasher.finish()
    }
}

fn alpha_hash(key: &AlphaKey, filters: &[AlphaFilter]) -> u64 {
    let mut hasher = FxHasher::default();
    key.hash(&mut hasher);
    filters.hash(&mut hasher);
    hasher.finish()
}

/// The Rete network's structure.
#[derive(Debug)]
pub struct Network {
    nodes: Vec<Option<Node>>,
    free_nodes: Vec<NodeId>,
    alpha_memories: Vec<Option<AlphaMemory>>,
    free_alpha_memories: Vec<AlphaMemId>,
    productions: Vec<Option<CompiledProduction>>,
    free_productions: Vec<ProductionId>,
    shared_nodes: HashIndex<NodeId>,
    shared_alpha: HashIndex<AlphaMemId>,
    /// Productions by the hash of their parent node and action signature, to find duplicates.
    production_signatures: HashIndex<ProductionId>,
    next_node_serial: u32,
    next_alpha_serial: u32,
    live_nodes: usize,
    live_alpha: usize,
    live_productions: usize,
    /// What orders the conditions of the rules added from now on.
    ordering: OrderOptions,
}

impl Default for Network {
    fn default() -> Self {
        Network::new()
    }
}

/// Where a variable stands while a rule's path is built.
#[derive(Debug, Clone, Default)]
struct Bindings {
    locations: Locations,
    /// Relational tests on variables not bound when their condition was joined: they are
    /// checked, turned around, where the variable gets bound.
    pending: Vec<(VarId, Relation, Location)>,
    /// The rule's `state` and `impasse` tests, by the variable they test, and whether the
    /// test has been placed. The ordering may bind a state's variable in a condition other
    /// than the one written with `state`; the test goes on the first condition, in match
    /// order, whose identifier is that variable, and only there, as Soar's reorderer moves it
    /// (so that the first join looks only at states' WMEs, and later conditions share their
    /// nodes with rules that do not test `state`, as in Soar).
    states: SmallVec<[(VarId, ConstantTest, bool); 1]>,
}

impl Network {
    pub fn new() -> Network {
        let root = Node { kind: NodeKind::Root, parent: None, level: 0, users: 0, serial: 0 };
        Network {
            nodes: vec![Some(root)],
            free_nodes: Vec::new(),
            alpha_memories: Vec::new(),
            free_alpha_memories: Vec::new(),
            productions: Vec::new(),
            free_productions: Vec::new(),
            shared_nodes: HashIndex::default(),
            shared_alpha: HashIndex::default(),
            production_signatures: HashIndex::default(),
            next_node_serial: 1,
            next_alpha_serial: 1,
            live_nodes: 1,
            live_alpha: 0,
            live_productions: 0,
            ordering: OrderOptions::default(),
        }
    }

    /// The declarations that order the conditions of rules added from now on.
    pub fn ordering(&self) -> &OrderOptions {
        &self.ordering
    }

    /// Declares a multi-valued attribute (`multi-attributes ATTR N`). Like Soar's, the
    /// declaration orders the rules added after it; rules already in the network keep their
    /// order.
    pub fn declare_multi_attribute(&mut self, attribute: Symbol, values: u32) {
        self.ordering.declare_multi_attribute(attribute, values);
    }

    pub fn node(&self, id: NodeId) -> &Node {
        self.nodes[id.index()].as_ref().expect("a removed node was used")
    }

    pub fn alpha_memory(&self, id: AlphaMemId) -> &AlphaMemory {
        self.alpha_memories[id.index()].as_ref().expect("a removed alpha memory was used")
    }

    pub fn production(&self, id: ProductionId) -> &CompiledProduction {
        self.productions[id.index()].as_ref().expect("a removed production was used")
    }

    pub fn get_production(&self, id: ProductionId) -> Option<&CompiledProduction> {
        self.productions.get(id.index()).and_then(Option::as_ref)
    }

    /// One more than the highest node slot in use: the size of per-node arrays.
    pub fn node_capacity(&self) -> usize {
        self.nodes.len()
    }

    pub fn alpha_capacity(&self) -> usize {
        self.alpha_memories.len()
    }

    pub fn production_capacity(&self) -> usize {
        self.productions.len()
    }

    pub fn node_count(&self) -> usize {
        self.live_nodes
    }

    pub fn alpha_memory_count(&self) -> usize {
        self.live_alpha
    }

    pub fn production_count(&self) -> usize {
        self.live_productions
    }

    /// Live nodes, by slot.
    pub fn nodes(&self) -> impl Iterator<Item = (NodeId, &Node)> {
        self.nodes
            .iter()
            .enumerate()
            .filter_map(|(index, node)| Some((NodeId(index as u32), node.as_ref()?)))
    }

    pub fn alpha_memories(&self) -> impl Iterator<Item = (AlphaMemId, &AlphaMemory)> {
        self.alpha_memories
            .iter()
            .enumerate()
            .filter_map(|(index, memory)| Some((AlphaMemId(index as u32), memory.as_ref()?)))
    }

    pub fn productions(&self) -> impl Iterator<Item = (ProductionId, &CompiledProduction)> {
        self.productions
            .iter()
            .enumerate()
            .filter_map(|(index, p)| Some((ProductionId(index as u32), p.as_ref()?)))
    }

    // -----------------------------------------------------------------------------------------
    // Adding
    // -----------------------------------------------------------------------------------------

    /// Adds a checked rule: shares what it can, builds the rest, and returns what is new. A
    /// rule that tests exactly what a live production tests (in the same match order) and does
    /// exactly what it does, up to the names of variables, is not added: the live duplicate is
    /// returned instead, and the network is as it was.
    pub fn add(&mut self, rule: Rule) -> Result<Added, ProductionId> {
        let order = order_conditions(&rule.conditions, &VarSet::default(), &self.ordering);
        let mut bindings = Bindings {
            locations: smallvec![None; rule.variables.len()],
            pending: Vec::new(),
            states: SmallVec::new(),
        };
        for condition in &rule.conditions {
            let Condition::Positive(triple) = condition else { continue };
            for test in &triple.id {
                let state_test = match test {
                    FieldTest::Goal => ConstantTest::Goal,
                    FieldTest::Impasse => ConstantTest::Impasse,
                    _ => continue,
                };
                for var in triple.id.iter().filter_map(|test| match test {
                    FieldTest::Variable(var) => Some(*var),
                    _ => None,
                }) {
                    bindings.states.push((var, state_test.clone(), false));
                }
            }
        }
        // One node per condition and the production node, unless a negation is conjunctive.
        let mut build = Build {
            nodes: NodeList::with_capacity(order.len() + 1),
            new_nodes: NodeList::new(),
            new_alpha: SmallVec::new(),
        };
        let mut current = ROOT;
        let mut placed = Vec::with_capacity(order.len());
        for placement in &order {
            let (node, condition) = self.build_condition(
                current,
                &rule.conditions,
                placement,
                &mut bindings,
                &mut build,
            );
            current = node;
            placed.push(condition);
        }
        // Only bound variables keep a location: a negation's own variables were placed in a
        // scratch copy, and the others have none.
        let mut locations = std::mem::take(&mut bindings.locations);
        for (location, info) in locations.iter_mut().zip(&rule.variables) {
            if info.role != VariableRole::Bound {
                *location = None;
            }
        }
        // A rule that made no node of its own may be a duplicate of one on the same node: one
        // hash lookup on (node, actions), so loading many rules with equal conditions is linear.
        let signature = ActionSignature::of(&rule, &locations);
        let signature_hash = signature.hash_at(current);
        if build.new_nodes.is_empty() {
            let existing = self.production_signatures.find(signature_hash, |other| {
                let other = self.production(other);
                self.node(other.node).parent == Some(current)
                    && ActionSignature::of(&other.rule, &other.bindings) == signature
            });
            if let Some(existing) = existing {
                return Err(existing);
            }
        }
        let production = self.allocate_production();
        self.production_signatures.insert(signature_hash, production);
        let node = self.create_node(
            NodeKind::Production(production),
            current,
            self.node(current).level,
            &mut build,
        );
        build.nodes.push(node);
        for &id in &build.nodes {
            self.node_mut(id).users += 1;
        }
        build.nodes.shrink_to_fit();
        self.productions[production.index()] = Some(CompiledProduction {
            rule,
            node,
            order: placed,
            bindings: locations,
            nodes: build.nodes,
        });
        self.live_productions += 1;
        Ok(Added { production, new_alpha_memories: build.new_alpha, new_nodes: build.new_nodes })
    }

    fn build_condition(
        &mut self,
        parent: NodeId,
        conditions: &[Condition],
        placement: &Placement,
        bindings: &mut Bindings,
        build: &mut Build,
    ) -> (NodeId, PlacedCondition) {
        let level = self.node(parent).level + 1;
        let node = match &conditions[placement.index] {
            Condition::Positive(triple) => self.build_join(parent, triple, bindings, false, build),
            Condition::Negative(triple) => {
                // A negative condition binds nothing for the conditions after it.
                let mut scratch = bindings.clone();
                self.build_join(parent, triple, &mut scratch, true, build)
            }
            Condition::Conjunctive { conditions: inner, .. } => {
                let mut scratch = bindings.clone();
                let mut bottom = parent;
                let mut placed_inner = Vec::with_capacity(placement.inner.len());
                for inner_placement in &placement.inner {
                    let (node, placed) =
                        self.build_condition(bottom, inner, inner_placement, &mut scratch, build);
                    bottom = node;
                    placed_inner.push(placed);
                }
                let ncc = self.build_ncc(parent, bottom, build);
                return (
                    ncc,
                    PlacedCondition { index: placement.index, level, inner: placed_inner },
                );
            }
        };
        (node, PlacedCondition { index: placement.index, level, inner: Vec::new() })
    }

    fn build_join(
        &mut self,
        parent: NodeId,
        triple: &Triple,
        bindings: &mut Bindings,
        negative: bool,
        build: &mut Build,
    ) -> NodeId {
        let level = self.node(parent).level + 1;
        let mut key = AlphaKey { id: None, attr: None, value: None, acceptable: triple.acceptable };
        let mut filters: SmallVec<[AlphaFilter; 2]> = SmallVec::new();
        let mut tests: SmallVec<[JoinTest; 4]> = SmallVec::new();
        let mut newly_bound: SmallVec<[(VarId, Location); 3]> = SmallVec::new();

        // Equalities first, so relations within the triple can refer to what it binds.
        for field in Field::ALL {
            for test in triple.field(field) {
                match test {
                    FieldTest::Constant(symbol) => {
                        let slot = match field {
                            Field::Id => &mut key.id,
                            Field::Attr => &mut key.attr,
                            Field::Value => &mut key.value,
                        };
                        match slot {
                            None => *slot = Some(*symbol),
                            Some(existing) if existing == symbol => {}
                            Some(_) => filters.push(AlphaFilter {
                                field,
                                test: ConstantTest::Relation(Relation::Equal, *symbol),
                            }),
                        }
                    }
                    FieldTest::Variable(var) => {
                        let here = Location { level, field };
                        match bindings.locations[var.index()] {
                            Some(other) => {
                                tests.push(JoinTest { field, relation: Relation::Equal, other })
                            }
                            None => {
                                bindings.locations[var.index()] = Some(here);
                                newly_bound.push((*var, here));
                            }
                        }
                    }
                    _ => {}
                }
            }
        }
        // A positive condition on a state's variable takes the state's test if no condition
        // before it did; a negative one keeps what it was written with.
        let id_var = triple.variable_in(Field::Id);
        let moved_state_test =
            !negative && id_var.is_some_and(|var| bindings.states.iter().any(|s| s.0 == var));
        if moved_state_test {
            for (state_var, test, placed) in &mut bindings.states {
                if Some(*state_var) == id_var && !*placed {
                    *placed = true;
                    filters.push(AlphaFilter { field: Field::Id, test: test.clone() });
                }
            }
        }
        for field in Field::ALL {
            for test in triple.field(field) {
                match test {
                    FieldTest::RelationToVariable(relation, var) => {
                        match bindings.locations[var.index()] {
                            Some(other) => {
                                tests.push(JoinTest { field, relation: *relation, other })
                            }
                            None => bindings.pending.push((
                                *var,
                                converse(*relation),
                                Location { level, field },
                            )),
                        }
                    }
                    FieldTest::RelationToConstant(relation, symbol) => filters.push(AlphaFilter {
                        field,
                        test: ConstantTest::Relation(*relation, *symbol),
                    }),
                    FieldTest::Disjunction(symbols) => filters.push(AlphaFilter {
                        field,
                        test: ConstantTest::Disjunction(symbols.clone()),
                    }),
                    FieldTest::Goal if !moved_state_test => {
                        filters.push(AlphaFilter { field, test: ConstantTest::Goal })
                    }
                    FieldTest::Impasse if !moved_state_test => {
                        filters.push(AlphaFilter { field, test: ConstantTest::Impasse })
                    }
                    FieldTest::Goal | FieldTest::Impasse => {}
                    FieldTest::IsLti => {
                        filters.push(AlphaFilter { field, test: ConstantTest::IsLti })
                    }
                    FieldTest::IsNotLti => {
                        filters.push(AlphaFilter { field, test: ConstantTest::IsNotLti })
                    }
                    FieldTest::Constant(_) | FieldTest::Variable(_) => {}
                }
            }
        }
        // Relations waiting for a variable this triple binds are checked here, turned around:
        // `earlier.field OP var` becomes `var CONVERSE earlier.field`.
        if !newly_bound.is_empty() {
            let mut index = 0;
            while index < bindings.pending.len() {
                let (var, relation, earlier) = bindings.pending[index];
                if let Some(&(_, here)) = newly_bound.iter().find(|(bound, _)| *bound == var) {
                    tests.push(JoinTest { field: here.field, relation, other: earlier });
                    bindings.pending.swap_remove(index);
                } else {
                    index += 1;
                }
            }
        }

        filters.sort();
        filters.dedup();
        tests.sort();
        tests.dedup();
        let hash = tests
            .iter()
            .position(|test| test.relation == Relation::Equal && test.other.level < level)
            .map(|index| u8::try_from(index).unwrap_or(u8::MAX))
            .filter(|&index| index != u8::MAX);
        let alpha = self.find_or_create_alpha(key, &filters, build);
        let share_key = if negative {
            ShareKey::Negative { parent, alpha, tests: &tests, hash }
        } else {
            ShareKey::Join { parent, alpha, tests: &tests, hash }
        };
        let share_hash = share_key.hash();
        let found =
            self.shared_nodes.find(share_hash, |node| self.share_key_of(node) == Some(share_key));
        let node = match found {
            // The alpha memory was found, not created, when the node is shared.
            Some(node) => node,
            None => {
                let spec = JoinSpec { alpha, tests: JoinTests::from_slice(&tests), hash };
                let kind = if negative { NodeKind::Negative(spec) } else { NodeKind::Join(spec) };
                self.alpha_mut(alpha).users += 1;
                let node = self.create_node(kind, parent, level, build);
                self.shared_nodes.insert(share_hash, node);
                node
            }
        };
        build.nodes.push(node);
        node
    }

    /// How a live node is found for sharing; `None` for nodes that are never shared.
    fn share_key_of(&self, node: NodeId) -> Option<ShareKey<'_>> {
        let definition = self.node(node);
        let parent = definition.parent?;
        match &definition.kind {
            NodeKind::Join(spec) => Some(ShareKey::Join {
                parent,
                alpha: spec.alpha,
                tests: &spec.tests,
                hash: spec.hash,
            }),
            NodeKind::Negative(spec) => Some(ShareKey::Negative {
                parent,
                alpha: spec.alpha,
                tests: &spec.tests,
                hash: spec.hash,
            }),
            NodeKind::Ncc { partner } => {
                Some(ShareKey::Ncc { parent, bottom: self.node(*partner).parent? })
            }
            _ => None,
        }
    }

    fn build_ncc(&mut self, parent: NodeId, bottom: NodeId, build: &mut Build) -> NodeId {
        let key = ShareKey::Ncc { parent, bottom };
        let share_hash = key.hash();
        if let Some(ncc) =
            self.shared_nodes.find(share_hash, |node| self.share_key_of(node) == Some(key))
        {
            let NodeKind::Ncc { partner } = self.node(ncc).kind else {
                unreachable!("an NCC key names an NCC node")
            };
            build.nodes.push(partner);
            build.nodes.push(ncc);
            return ncc;
        }
        let level = self.node(parent).level + 1;
        let levels = self.node(bottom).level - self.node(parent).level;
        // The NCC node first, so the partner can name it; the partner hangs below the
        // subnetwork's bottom.
        let ncc = self.create_node(NodeKind::Ncc { partner: ROOT }, parent, level, build);
        let partner = self.create_node(
            NodeKind::NccPartner { ncc, levels },
            bottom,
            self.node(bottom).level,
            build,
        );
        self.node_mut(ncc).kind = NodeKind::Ncc { partner };
        self.shared_nodes.insert(share_hash, ncc);
        build.nodes.push(partner);
        build.nodes.push(ncc);
        ncc
    }

    fn find_or_create_alpha(
        &mut self,
        key: AlphaKey,
        filters: &[AlphaFilter],
        build: &mut Build,
    ) -> AlphaMemId {
        let hash = alpha_hash(&key, filters);
        let found = self.shared_alpha.find(hash, |id| {
            let memory = self.alpha_memory(id);
            memory.key == key && *memory.filters == *filters
        });
        if let Some(id) = found {
            return id;
        }
        let serial = self.next_alpha_serial;
        self.next_alpha_serial += 1;
        let memory = AlphaMemory { key, filters: AlphaFilters::from(filters), users: 0, serial };
        let id = match self.free_alpha_memories.pop() {
            Some(id) => {
                self.alpha_memories[id.index()] = Some(memory);
                id
            }
            None => {
                let id = AlphaMemId(u32::try_from(self.alpha_memories.len()).expect("too many"));
                self.alpha_memories.push(Some(memory));
                id
            }
        };
        self.live_alpha += 1;
        self.shared_alpha.insert(hash, id);
        build.new_alpha.push(id);
        id
    }

    fn create_node(
        &mut self,
        kind: NodeKind,
        parent: NodeId,
        level: u16,
        build: &mut Build,
    ) -> NodeId {
        let serial = self.next_node_serial;
        self.next_node_serial += 1;
        let node = Node { kind, parent: Some(parent), level, users: 0, serial };
        let id = match self.free_nodes.pop() {
            Some(id) => {
                self.nodes[id.index()] = Some(node);
                id
            }
            None => {
                let id = NodeId(u32::try_from(self.nodes.len()).expect("too many nodes"));
                self.nodes.push(Some(node));
                id
            }
        };
        self.live_nodes += 1;
        build.new_nodes.push(id);
        id
    }

    fn allocate_production(&mut self) -> ProductionId {
        match self.free_productions.pop() {
            Some(id) => id,
            None => {
                let id = ProductionId(u32::try_from(self.productions.len()).expect("too many"));
                self.productions.push(None);
                id
            }
        }
    }

    fn node_mut(&mut self, id: NodeId) -> &mut Node {
        self.nodes[id.index()].as_mut().expect("a removed node was used")
    }

    fn alpha_mut(&mut self, id: AlphaMemId) -> &mut AlphaMemory {
        self.alpha_memories[id.index()].as_mut().expect("a removed alpha memory was used")
    }

    // -----------------------------------------------------------------------------------------
    // Excising
    // -----------------------------------------------------------------------------------------

    /// Removes a production and every node and alpha memory that no other production uses.
    pub fn excise(&mut self, production: ProductionId) -> Option<Excised> {
        let compiled = self.productions.get_mut(production.index())?.take()?;
        if let Some(parent) = self.node(compiled.node).parent {
            let signature = ActionSignature::of(&compiled.rule, &compiled.bindings);
            self.production_signatures.remove(signature.hash_at(parent), production);
        }
        self.live_productions -= 1;
        self.free_productions.push(production);
        let mut removed_nodes = Vec::new();
        let mut removed_alpha_memories = Vec::new();
        for &id in compiled.nodes.iter().rev() {
            let node = self.node_mut(id);
            node.users -= 1;
            if node.users > 0 {
                continue;
            }
            // Out of the sharing index while the node (and an NCC's partner) can still be read.
            if let Some(key) = self.share_key_of(id) {
                let hash = key.hash();
                self.shared_nodes.remove(hash, id);
            }
            let node = self.nodes[id.index()].take().expect("a node is removed twice");
            self.live_nodes -= 1;
            self.free_nodes.push(id);
            if let NodeKind::Join(spec) | NodeKind::Negative(spec) = &node.kind {
                let memory = self.alpha_mut(spec.alpha);
                memory.users -= 1;
                if memory.users == 0 {
                    let memory =
                        self.alpha_memories[spec.alpha.index()].take().expect("removed twice");
                    self.shared_alpha.remove(alpha_hash(&memory.key, &memory.filters), spec.alpha);
                    self.free_alpha_memories.push(spec.alpha);
                    self.live_alpha -= 1;
                    removed_alpha_memories.push((spec.alpha, memory));
                }
            }
            removed_nodes.push((id, node));
        }
        Some(Excised { rule: compiled.rule, removed_nodes, removed_alpha_memories })
    }

    /// The production node's ancestors from the root down, the production node included.
    pub fn path_to(&self, node: NodeId) -> Vec<NodeId> {
        let mut path = vec![node];
        let mut current = node;
        while let Some(parent) = self.node(current).parent {
            path.push(parent);
            current = parent;
        }
        path.reverse();
        path
    }
}

/// A rule's actions with its variables replaced by what they stand for: a bound variable by
/// where its value is in a token, a new identifier by the order in which it first appears. Two
/// rules on the same node with equal signatures do the same thing.
#[derive(Debug, PartialEq, Hash)]
struct ActionSignature {
    support: crate::ir::DeclaredSupport,
    actions: SmallVec<[SignatureAction; 2]>,
}

#[derive(Debug, PartialEq, Hash)]
enum SignatureValue {
    Bound(Location),
    New(usize),
    Constant(Symbol),
    Call(crate::functions::FunctionId, Vec<SignatureValue>),
}

#[derive(Debug, PartialEq, Hash)]
enum SignatureAction {
    Make {
        id: SignatureValue,
        attr: SignatureValue,
        value: SignatureValue,
        preference: crate::ir::PreferenceKind,
        referent: Option<SignatureValue>,
    },
    Call(crate::functions::FunctionId, Vec<SignatureValue>),
}

impl ActionSignature {
    /// The hash of this signature on the production node's parent `node`.
    fn hash_at(&self, node: NodeId) -> u64 {
        let mut hasher = FxHasher::default();
        node.hash(&mut hasher);
        self.hash(&mut hasher);
        hasher.finish()
    }

    fn of(rule: &Rule, locations: &[Option<Location>]) -> ActionSignature {
        use crate::ir::Action;
        let mut new_ids: Vec<VarId> = Vec::new();
        let actions = rule
            .actions
            .iter()
            .map(|action| match action {
                Action::Make(make) => SignatureAction::Make {
                    id: signature_value(&make.id, locations, &mut new_ids),
                    attr: signature_value(&make.attr, locations, &mut new_ids),
                    value: signature_value(&make.value, locations, &mut new_ids),
                    preference: make.preference,
                    referent: make
                        .referent
                        .as_ref()
                        .map(|referent| signature_value(referent, locations, &mut new_ids)),
                },
                Action::Call(call) => SignatureAction::Call(
                    call.function,
                    call.args
                        .iter()
                        .map(|arg| signature_value(arg, locations, &mut new_ids))
                        .collect(),
                ),
            })
            .collect();
        ActionSignature { support: rule.declared_support, actions }
    }
}

fn signature_value(
    value: &crate::ir::RhsValue,
    locations: &[Option<Location>],
    new_ids: &mut Vec<VarId>,
) -> SignatureValue {
    use crate::ir::RhsValue;
    match value {
        RhsValue::Variable(var) => match locations.get(var.index()).copied().flatten() {
            Some(location) => SignatureValue::Bound(location),
            None => {
                let position = new_ids.iter().position(|v| v == var).unwrap_or_else(|| {
                    new_ids.push(*var);
                    new_ids.len() - 1
                });
                SignatureValue::New(position)
            }
        },
        RhsValue::Constant(symbol) => SignatureValue::Constant(*symbol),
        RhsValue::Call(call) => SignatureValue::Call(
            call.function,
            call.args.iter().map(|arg| signature_value(arg, locations, new_ids)).collect(),
        ),
    }
}

/// Nodes touched while building one rule's path.
#[derive(Debug)]
struct Build {
    /// Every node on the path (shared or new), once per use.
    nodes: NodeList,
    new_nodes: NodeList,
    new_alpha: SmallVec<[AlphaMemId; 4]>,
}

/// The relation with its sides swapped: `a < b` is `b > a`.
pub fn converse(relation: Relation) -> Relation {
    match relation {
        Relation::Less => Relation::Greater,
        Relation::Greater => Relation::Less,
        Relation::LessOrEqual => Relation::GreaterOrEqual,
        Relation::GreaterOrEqual => Relation::LessOrEqual,
        symmetric => symmetric,
    }
}
