//! The incremental matcher: it executes the compiler's network over working memory.
//!
//! The compiler's [`Network`] says what the nodes are; this module keeps what they hold:
//! the WMEs in each alpha memory, the tokens (partial matches) of each beta node, the join
//! results of negative nodes, the result counts of NCC nodes, and the match set.
//!
//! How it keeps work proportional to change:
//!
//! * Tokens form a tree (each has its parent, its children, its node and its WME), so removing
//!   a WME removes exactly the tokens that contain it and their descendants.
//! * Joins are hashed: an alpha memory indexes its WMEs by the field a join compares, and a
//!   node indexes its tokens by the value a child join compares, so an activation visits only
//!   the candidates with the right value.
//! * Left and right unlinking (Doorenbos' Rete/UL), done lazily as Soar does: a join that
//!   finds its alpha memory empty when a token reaches it leaves its parent's list of linked
//!   children, and comes back when a WME reaches it; one that finds its parent without tokens
//!   when a WME reaches it (or when the parent loses its last token) leaves its memory's list
//!   of successors, and comes back when a token reaches it. A join is never unlinked on both
//!   sides. Rules whose memories are empty cost nothing when WMEs arrive.
//! * Alpha memories are found by hashed keys and threshold indexes (see [`alpha`]), never by
//!   visiting every rule.
//!
//! The order in which matches are made is Soar 9.6.3's, because Soar fires a wave's matches
//! newest first and numbers chunks in that order. So the lists that order activations are kept
//! as Soar keeps them:
//!
//! * A *class* is one of Soar's alpha memories: the WMEs that match an equality key (Tern's
//!   memories of a key differ only by filters, which are tests of the join in Soar). A WME
//!   visits its classes in Soar's order (by the fields the key fixes), and a class's
//!   successors in their list's order; a join or negative node is relinked into that list just
//!   before its nearest relinked ancestor of the same class, or at its end.
//! * A node's children are *entries* in the order Soar keeps its children (newest first): a
//!   negative, NCC or production node, or a *group*, which is Soar's beta memory: the joins
//!   below the node that hash on the same place of its tokens (or on none). A group's linked
//!   joins are in the order they were relinked, newest first. A group that gets its second
//!   join, or is back to one, moves to the front, as Soar splits and merges its memory nodes.
//! * A new node is filled as Soar fills one: its parent's tokens replayed in the order Soar
//!   finds them (by the WMEs of the parent's alpha memory, then by the parent's parent
//!   tokens), and a new alpha memory takes the WMEs already there in the order Soar's would
//!   hold them.
//!
//! NCC nodes are written so that the order in which a token reaches an NCC node and its
//! subnetwork does not matter: results the partner finds before the NCC node has its token are
//! counted in the NCC's entry for the parent token and picked up when the token is made.

mod alpha;
mod changes;
mod matches;
#[cfg(test)]
mod tests;

use rustc_hash::FxHashMap;
use smallvec::SmallVec;
use tern_compiler::ir::Field;
use tern_compiler::network::{AlphaMemId, JoinTest, Location, Network, NodeId, ProductionId, ROOT};
use tern_compiler::symbols::Symbol;
use tern_grammar::ast::Relation;

use crate::symbols::SymbolTable;
use crate::wm::{Wme, WmeId, WorkingMemory};

use alpha::{AlphaDispatch, Candidate, KeyEntry, passes_filters, relation_holds};

const NONE: u32 = u32::MAX;

/// Puts `value` in a pool of records addressed by index, in a freed place if there is one.
#[inline(always)]
fn allocate<T>(pool: &mut Vec<T>, free: &mut Vec<u32>, value: T) -> u32 {
    match free.pop() {
        Some(id) => {
            pool[id as usize] = value;
            id
        }
        None => {
            pool.push(value);
            (pool.len() - 1) as u32
        }
    }
}

/// Marks an entry of a node's children that is a group, not a node.
const GROUP: u32 = 1 << 31;

/// (Token, entry) pairs in the order Soar removes its tokens for them, the newest first: by
/// how long ago Soar made its token (in entries made since), then by the token's place among
/// the WME's (the newest first; an entry made after the token, after them), then by the
/// entry's place among the node's entries (the last first).
type SoarGroups = SmallVec<[(u32, u32, std::cmp::Reverse<u32>, u32, u32); 8]>;

/// A token: a partial match, one WME per positive condition above it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TokenId(pub u32);

/// A complete match of a production: an entry of the match set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MatchId(pub u32);

/// What the matcher needs to read while it works.
#[derive(Clone, Copy)]
pub struct Context<'a> {
    pub network: &'a Network,
    pub memory: &'a WorkingMemory,
    pub symbols: &'a SymbolTable,
}

impl std::fmt::Debug for Context<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Context").finish_non_exhaustive()
    }
}

#[derive(Debug, Clone)]
struct Token {
    parent: u32,
    wme: u32,
    node: u32,
    first_child: u32,
    next_sibling: u32,
    prev_sibling: u32,
    next_in_node: u32,
    prev_in_node: u32,
    next_of_wme: u32,
    prev_of_wme: u32,
    /// Negative nodes: how many WMEs block the token; NCC nodes: how many subnetwork results.
    blockers: u32,
    /// Negative nodes: the head of the token's join results.
    first_result: u32,
    /// The head of the token's index entries.
    first_entry: u32,
    /// Production nodes: the match. Any other node: when the token was made, in the count of
    /// entries made (`births`).
    match_id: u32,
    dying: bool,
    /// Counted in its node's `active_count`: passed on to the node's children.
    active: bool,
    /// It has had children of more than one node, so perhaps of more than one entry.
    mixed: bool,
}

const EMPTY_TOKEN: Token = Token {
    parent: NONE,
    wme: NONE,
    node: NONE,
    first_child: NONE,
    next_sibling: NONE,
    prev_sibling: NONE,
    next_in_node: NONE,
    prev_in_node: NONE,
    next_of_wme: NONE,
    prev_of_wme: NONE,
    blockers: 0,
    first_result: NONE,
    first_entry: NONE,
    match_id: NONE,
    dying: false,
    active: false,
    mixed: false,
};

/// A token's entry in one of its node's hash indexes.
#[derive(Debug, Clone)]
struct IndexEntry {
    token: u32,
    key: TokenKey,
    next_in_bucket: u32,
    prev_in_bucket: u32,
    next_of_token: u32,
}

/// The key of a token index bucket: a node, the location it is indexed by, and the value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct TokenKey {
    node: u32,
    location: Location,
    value: Symbol,
}

/// A WME's membership in one alpha memory.
#[derive(Debug, Clone)]
struct AlphaItem {
    wme: u32,
    memory: u32,
    next_in_memory: u32,
    prev_in_memory: u32,
    next_of_wme: u32,
    /// Links in the memory's per-field hash buckets.
    next_in_bucket: [u32; 3],
    prev_in_bucket: [u32; 3],
}

/// A WME that blocks a token of a negative node.
#[derive(Debug, Clone)]
struct JoinResult {
    owner: u32,
    wme: u32,
    next_of_owner: u32,
    prev_of_owner: u32,
    next_of_wme: u32,
    prev_of_wme: u32,
}

#[derive(Debug, Clone, Default)]
struct WmeLinks {
    first_item: u32,
    first_token: u32,
    first_result: u32,
    /// The classes the WME belongs to without being in any of their memories (it passes
    /// none of their filters); the classes of its items are found through them.
    first_orphan: u32,
    /// When the WME entered the matcher (a count of the WMEs added before it).
    entered: u64,
    /// One of its tokens got an entry of its node made after it (see `note_entry`): its
    /// tokens' children are removed by `order_removal_of_tokens`.
    late_entries: bool,
}

const EMPTY_WME_LINKS: WmeLinks = WmeLinks {
    first_item: NONE,
    first_token: NONE,
    first_result: NONE,
    first_orphan: NONE,
    entered: 0,
    late_entries: false,
};

/// A class a WME belongs to although no memory of the class holds it.
#[derive(Debug, Clone, Copy)]
struct Orphan {
    class: u32,
    /// The class's generation when the record was made: a record of a class since freed
    /// (and perhaps given to another key) is stale.
    generation: u32,
    next: u32,
}

#[derive(Debug, Clone)]
// One state per cache line: an activation reads a node's or memory's state with one miss.
#[repr(align(64))]
struct AlphaState {
    first_item: u32,
    count: u32,
    /// The class of the memory's key.
    class: u32,
    /// How many readers hash on each field.
    indexed: [u32; 3],
    /// The `entered` count of the last WME added to the memory: while a WME is being added,
    /// whether this memory took it.
    stamp: u64,
    live: bool,
}

// Alpha memory states are read on every alpha activation; one fits in a cache line.
const _: () = assert!(std::mem::size_of::<AlphaState>() <= 64);

const EMPTY_ALPHA: AlphaState =
    AlphaState { first_item: NONE, count: 0, class: NONE, indexed: [0; 3], stamp: 0, live: false };

/// One of Soar's alpha memories: every WME that matches an equality key, whatever the filters
/// of Tern's memories of the key, and the nodes that read any of them.
#[derive(Debug, Clone)]
struct ClassState {
    /// The WMEs in working memory that match the key.
    count: u32,
    /// The right-linked join and negative nodes, in the order a WME activates them.
    first_successor: u32,
    last_successor: u32,
    /// How many times the class number was freed.
    generation: u32,
    /// The `entered` count when the class was made: the WMEs that entered before are held in
    /// the order Soar's new alpha memory holds them (see `create_alpha_memory`).
    created: u64,
    /// The `entered` count of the last WME taken out of the class, so that a WME with items
    /// in several of its memories leaves it once.
    left: u64,
}

const EMPTY_CLASS: ClassState = ClassState {
    count: 0,
    first_successor: NONE,
    last_successor: NONE,
    generation: 0,
    created: 0,
    left: 0,
};

/// Soar's beta memory: the joins below one node that hash on the same place of its tokens.
#[derive(Debug, Clone)]
struct GroupState {
    parent: u32,
    key: GroupKey,
    /// The left-linked joins, the last relinked first.
    first_linked: u32,
    members: u32,
    /// This group in its parent's entries.
    next_entry: u32,
    prev_entry: u32,
    /// When it was made, in the count of entries made.
    born: u32,
}

/// Where a group's joins look up their parent's tokens: the place of the token their
/// identifier must equal (Soar hashes joins on the identifier only), or none.
type GroupKey = Option<Location>;

/// A node's kind, cached next to its state for the hot paths.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Tag {
    Root,
    Join,
    Negative,
    Ncc,
    Partner,
    Production,
}

#[derive(Debug, Clone)]
// One state per cache line: an activation reads a node's or memory's state with one miss.
#[repr(align(64))]
struct NodeState {
    tag: Tag,
    parent: u32,
    /// The alpha memory of a join or negative node.
    memory: u32,
    /// A join's group; an NCC node's partner; an NCC partner's NCC node; a production node's
    /// production.
    aux: u32,
    /// A join or negative node's nearest ancestor that reads the same class (through an NCC
    /// node's subnetwork), where it is relinked to its class's successors.
    ancestor: u32,
    /// An NCC partner's subnetwork length.
    levels: u16,
    /// The node's level in the network (the length of its tokens).
    level: u16,
    /// A join or negative node's tests and hashed equality, copied from the network so that
    /// activations do not read it: an index into the interned test sets (0 is none).
    test_set: u32,
    first_token: u32,
    token_count: u32,
    /// Tokens passed on to children (all of them for joins; unblocked ones for negative and
    /// NCC nodes).
    active_count: u32,
    /// The first of the node's children's entries (nodes and groups).
    first_entry: u32,
    /// A join: its place in its group's linked joins. Any other node: its place in its
    /// parent's entries.
    next_linked: u32,
    prev_linked: u32,
    /// A join: among its group's linked joins.
    left_linked: bool,
    /// This node in its class's list of successors.
    next_successor: u32,
    prev_successor: u32,
    right_linked: bool,
    /// The locations this node's tokens are indexed by (an index into the matcher's key
    /// lists, `NONE` when they are not indexed).
    index_keys: u32,
}

// Node states are read on every activation; one fits in a cache line.
const _: () = assert!(std::mem::size_of::<NodeState>() <= 64);

const EMPTY_NODE: NodeState = NodeState {
    tag: Tag::Root,
    parent: NONE,
    memory: NONE,
    aux: NONE,
    ancestor: NONE,
    levels: 0,
    level: 0,
    test_set: 0,
    first_token: NONE,
    token_count: 0,
    active_count: 0,
    first_entry: NONE,
    next_linked: NONE,
    prev_linked: NONE,
    left_linked: false,
    next_successor: NONE,
    prev_successor: NONE,
    right_linked: false,
    index_keys: NONE,
};

/// Join tests, shared by every node that has the same ones.
#[derive(Debug, Clone, Default)]
struct TestSet {
    /// The tests run on each candidate: all but the hashed equality, which every candidate
    /// meets (it comes from the hash bucket of the value compared).
    tests: Box<[JoinTest]>,
    /// The equality hashed on, if any.
    hash: Option<JoinTest>,
    users: u32,
}

/// The subnetwork results counted for one parent token of an NCC node.
#[derive(Debug, Clone, Copy)]
struct NccEntry {
    token: u32,
    results: u32,
}

/// The state of one match-set entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MatchState {
    /// Found, not yet fired: it is in the list of new matches.
    New,
    /// Fired; the payload is the caller's (an instantiation).
    Fired(u32),
}

#[derive(Debug, Clone)]
struct MatchSlot {
    production: ProductionId,
    token: u32,
    state: MatchState,
    next_new: u32,
    prev_new: u32,
    /// Where the match is in the log of created matches.
    log_index: u32,
    /// The caller has taken it from the log.
    filed: bool,
}

/// A fired match whose token has gone: the caller retracts its instantiation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Retraction {
    pub production: ProductionId,
    pub payload: u32,
}

/// Counters the `stats` command shows.
#[derive(Debug, Clone, Copy, Default)]
pub struct MatcherStats {
    pub tokens: usize,
    pub alpha_items: usize,
    pub join_results: usize,
    pub peak_tokens: usize,
}

/// The matcher's state.
#[derive(Debug, Default)]
pub struct Matcher {
    tokens: Vec<Token>,
    free_tokens: Vec<u32>,
    entries: Vec<IndexEntry>,
    free_entries: Vec<u32>,
    token_buckets: FxHashMap<TokenKey, u32>,
    items: Vec<AlphaItem>,
    free_items: Vec<u32>,
    /// Heads of the per-field hash buckets of alpha memories: (memory, field, value).
    item_buckets: FxHashMap<(u32, u8, Symbol), u32>,
    results: Vec<JoinResult>,
    free_results: Vec<u32>,
    wme_links: Vec<WmeLinks>,
    alpha: Vec<AlphaState>,
    dispatch: AlphaDispatch,
    /// Soar's alpha memories, by class number.
    classes: Vec<ClassState>,
    nodes: Vec<NodeState>,
    /// When each node that is an entry of its parent (not a join) was made, in the count of
    /// entries made.
    node_born: Vec<u32>,
    /// How many entries were made. A token made before an entry of its node came is removed
    /// after that entry's children, as Soar would have made the entry's own token for it later.
    births: u32,
    groups: Vec<GroupState>,
    free_groups: Vec<u32>,
    /// The group of each (parent node, key).
    group_ids: FxHashMap<(u32, GroupKey), u32>,
    /// How many WMEs entered the matcher.
    entered: u64,
    /// Interned join tests; 0 is the empty set, which is never freed.
    test_sets: Vec<TestSet>,
    free_test_sets: Vec<u32>,
    test_set_ids: FxHashMap<(Box<[JoinTest]>, Option<JoinTest>), u32>,
    /// For each node whose tokens are indexed, the locations they are indexed by, with how
    /// many joins use each.
    index_key_lists: Vec<SmallVec<[(Location, u32); 2]>>,
    free_index_key_lists: Vec<u32>,
    ncc_entries: FxHashMap<(u32, u32), NccEntry>,
    matches: Vec<MatchSlot>,
    free_matches: Vec<u32>,
    first_new: u32,
    retractions: Vec<Retraction>,
    /// Matches created since the caller last looked (`NONE` for those gone again).
    created: Vec<u32>,
    /// Filed matches that went away before firing.
    cancelled: Vec<MatchId>,
    root_token: u32,
    stats: MatcherStats,
    /// A stack of node and token numbers for activations that must list what they visit
    /// before visiting it (the visits change the lists they come from). Each user pushes its
    /// list on top, walks it by position and truncates it back, so nested activations share
    /// the room without allocating.
    scratch: Vec<u32>,
    /// The memories of a key's group a WME being added may go to (kept for its room).
    candidates: Vec<Candidate>,
    orphans: Vec<Orphan>,
    free_orphans: Vec<u32>,
}

impl Matcher {
    /// A matcher for a network that has only its root.
    pub fn new() -> Matcher {
        let mut matcher = Matcher { first_new: NONE, root_token: NONE, ..Matcher::default() };
        matcher.test_sets.push(TestSet::default());
        matcher.ensure_node(ROOT);
        let token = matcher.alloc_token(ROOT.0, NONE, NONE);
        matcher.link_token_into_node(token, ROOT.0);
        matcher.tokens[token as usize].active = true;
        matcher.nodes[ROOT.index()].active_count = 1;
        matcher.root_token = token;
        matcher
    }

    pub fn stats(&self) -> MatcherStats {
        self.stats
    }

    // =========================================================================================
    // Working memory changes
    // =========================================================================================

    /// Matches a WME that has just been added to working memory.
    pub fn add_wme(&mut self, context: Context<'_>, wme_id: WmeId) {
        let wme = *context.memory.wme(wme_id);
        if self.wme_links.len() <= wme_id.index() {
            self.wme_links.resize(wme_id.index() + 1, EMPTY_WME_LINKS);
        }
        self.entered += 1;
        let entered = self.entered;
        self.wme_links[wme_id.index()] = WmeLinks { entered, ..EMPTY_WME_LINKS };
        // Class by class, as Soar adds a WME to one alpha memory and activates its successors
        // before the next: first into each of the class's memories whose filters it passes,
        // then to the class's successors.
        let mut shapes = self.dispatch.shapes_in_use(wme.acceptable);
        while shapes != 0 {
            let shape = shapes.trailing_zeros() as u8;
            shapes &= shapes - 1;
            let class = match self.dispatch.key_entry(&wme, shape) {
                None => continue,
                Some(KeyEntry::One(memory, filtered, class)) => {
                    if !self.take_into(context, memory, filtered, wme_id, &wme, entered) {
                        self.add_orphan(wme_id.0, class);
                    }
                    class
                }
                Some(KeyEntry::Group(group)) => {
                    let mut candidates = std::mem::take(&mut self.candidates);
                    candidates.clear();
                    let class = self.dispatch.group_candidates(
                        group,
                        &wme,
                        context.symbols,
                        &mut candidates,
                    );
                    let mut taken = false;
                    for &(memory, filtered) in &candidates {
                        taken |= self.take_into(context, memory, filtered, wme_id, &wme, entered);
                    }
                    self.candidates = candidates;
                    if !taken {
                        self.add_orphan(wme_id.0, class);
                    }
                    class
                }
            };
            self.class_activation(context, class, wme_id, &wme);
        }
    }

    /// Adds a WME to a memory if it passes the memory's filters (when it has any to check).
    #[inline]
    fn take_into(
        &mut self,
        context: Context<'_>,
        memory: AlphaMemId,
        filtered: bool,
        wme_id: WmeId,
        wme: &Wme,
        entered: u64,
    ) -> bool {
        if filtered
            && !passes_filters(&context.network.alpha_memory(memory).filters, wme, context.symbols)
        {
            return false;
        }
        self.add_item(memory, wme_id, wme);
        self.alpha[memory.index()].stamp = entered;
        true
    }

    /// Unmatches a WME that is about to be removed from working memory (it must still be
    /// there).
    pub fn remove_wme(&mut self, context: Context<'_>, wme_id: WmeId) {
        let Some(links) = self.wme_links.get(wme_id.index()).cloned() else { return };
        // Out of every alpha memory first, so nothing joins with it while its tokens go; and
        // out of every class, once, where one it leaves empty left-unlinks its joins.
        let mut item = links.first_item;
        while item != NONE {
            let next = self.items[item as usize].next_of_wme;
            let class = self.alpha[self.items[item as usize].memory as usize].class;
            self.remove_alpha_item(context, item);
            self.leave_class(class, links.entered);
            item = next;
        }
        self.wme_links[wme_id.index()].first_item = NONE;
        let mut orphan = links.first_orphan;
        while orphan != NONE {
            let Orphan { class, generation, next } = self.orphans[orphan as usize];
            if self.classes[class as usize].generation == generation {
                self.leave_class(class, links.entered);
            }
            self.free_orphans.push(orphan);
            orphan = next;
        }
        // Then the tokens that contain it, with their descendants: with several, their
        // children go in the order Soar's tokens of the WME would (see `remove_children`).
        if self.wme_links[wme_id.index()].late_entries {
            self.order_removal_of_tokens(context, self.wme_links[wme_id.index()].first_token);
        }
        loop {
            let token = self.wme_links[wme_id.index()].first_token;
            if token == NONE {
                break;
            }
            self.remove_token(context, token);
        }
        // Then the tokens it blocked: each may now pass.
        loop {
            let result = self.wme_links[wme_id.index()].first_result;
            if result == NONE {
                break;
            }
            let owner = self.results[result as usize].owner;
            self.free_join_result(result);
            let token = &mut self.tokens[owner as usize];
            token.blockers -= 1;
            if token.blockers == 0 {
                self.unblock(context, owner);
            }
        }
        self.wme_links[wme_id.index()] = EMPTY_WME_LINKS;
    }

    /// A WME (entered at `entered`) leaves a class, unless it already did.
    #[inline]
    fn leave_class(&mut self, class: u32, entered: u64) {
        let state = &mut self.classes[class as usize];
        if state.left == entered {
            return;
        }
        state.left = entered;
        state.count -= 1;
        if state.count == 0 {
            self.unlink_class_left(class);
        }
    }

    /// Records that a WME belongs to a class none of whose memories holds it.
    fn add_orphan(&mut self, wme: u32, class: u32) {
        let record = Orphan {
            class,
            generation: self.classes[class as usize].generation,
            next: self.wme_links[wme as usize].first_orphan,
        };
        let id = allocate(&mut self.orphans, &mut self.free_orphans, record);
        self.wme_links[wme as usize].first_orphan = id;
    }

    /// Puts a WME in an alpha memory (activating nothing).
    #[inline]
    fn add_item(&mut self, memory: AlphaMemId, wme_id: WmeId, wme: &Wme) {
        let item = self.alloc_item(wme_id.0, memory.0);
        let state = &mut self.alpha[memory.index()];
        // Link into the memory and the WME.
        let head = state.first_item;
        state.first_item = item;
        state.count += 1;
        let indexed = state.indexed;
        self.items[item as usize].next_in_memory = head;
        if head != NONE {
            self.items[head as usize].prev_in_memory = item;
        }
        let links = &mut self.wme_links[wme_id.index()];
        self.items[item as usize].next_of_wme = links.first_item;
        links.first_item = item;
        for field in Field::ALL {
            if indexed[field as usize] > 0 {
                self.insert_item_in_bucket(item, field, wme.field(field));
            }
        }
        self.stats.alpha_items += 1;
    }

    /// A WME of the class arrived: each right-linked node of the class hears of it, in the
    /// list's order; those whose memory took it join it.
    #[inline]
    fn class_activation(&mut self, context: Context<'_>, class: u32, wme_id: WmeId, wme: &Wme) {
        self.classes[class as usize].count += 1;
        let entered = self.wme_links[wme_id.index()].entered;
        // The list is walked as Soar walks it, reading the next node first: an activation may
        // unlink the node activated, and may link nodes into the list, but only just before
        // an ancestor of the same class, which is not after the node activated (so Soar's walk
        // does not reach them either); a node after it is not its descendant, so nothing it
        // does unlinks that one.
        let mut node = self.classes[class as usize].first_successor;
        while node != NONE {
            let state = &self.nodes[node as usize];
            let next = state.next_successor;
            if state.tag == Tag::Join && !state.left_linked {
                // Back into its group; with no token above, out of the class again.
                self.link_left(node);
                if self.nodes[self.nodes[node as usize].parent as usize].active_count == 0 {
                    self.unlink_right(node);
                    node = next;
                    continue;
                }
            }
            if self.alpha[self.nodes[node as usize].memory as usize].stamp == entered {
                self.right_activation(context, NodeId(node), wme_id, wme);
            }
            node = next;
        }
    }

    #[cfg(test)]
    fn linked_children(&self, node: u32) -> SmallVec<[u32; 8]> {
        let mut list = SmallVec::new();
        let mut entry = self.nodes[node as usize].first_entry;
        while entry != NONE {
            if entry & GROUP != 0 {
                let mut child = self.groups[(entry & !GROUP) as usize].first_linked;
                while child != NONE {
                    list.push(child);
                    child = self.nodes[child as usize].next_linked;
                }
            } else {
                list.push(entry);
            }
            entry = self.entry_next(entry);
        }
        list
    }

    fn remove_alpha_item(&mut self, context: Context<'_>, item: u32) {
        let AlphaItem { memory, next_in_memory, prev_in_memory, wme, .. } =
            self.items[item as usize].clone();
        let state = &mut self.alpha[memory as usize];
        if prev_in_memory == NONE {
            state.first_item = next_in_memory;
        } else {
            self.items[prev_in_memory as usize].next_in_memory = next_in_memory;
        }
        if next_in_memory != NONE {
            self.items[next_in_memory as usize].prev_in_memory = prev_in_memory;
        }
        let state = &mut self.alpha[memory as usize];
        state.count -= 1;
        let indexed = state.indexed;
        let wme_data = *context.memory.wme(WmeId(wme));
        for field in Field::ALL {
            if indexed[field as usize] > 0 {
                self.remove_item_from_bucket(item, field, wme_data.field(field));
            }
        }
        self.free_items.push(item);
        self.stats.alpha_items -= 1;
    }

    // =========================================================================================
    // Activations
    // =========================================================================================

    /// A WME arrived in the alpha memory of `node`.
    #[inline]
    fn right_activation(&mut self, context: Context<'_>, node: NodeId, wme_id: WmeId, wme: &Wme) {
        let state = &self.nodes[node.index()];
        let (tag, parent, level, hash_test) =
            (state.tag, state.parent, state.level, self.test_sets[state.test_set as usize].hash);
        match tag {
            Tag::Join => {
                let start = self.scratch.len();
                self.push_tokens_to_join(NodeId(parent), hash_test, wme);
                for position in start..self.scratch.len() {
                    let parent_token = self.scratch[position];
                    if self.tests_pass(context, node.0, parent_token, wme, level) {
                        self.make_token(context, node.0, parent_token, wme_id.0);
                    }
                }
                self.scratch.truncate(start);
            }
            Tag::Negative => {
                let candidates = self.own_tokens_to_join(node, hash_test, wme);
                for token in candidates {
                    let parent_token = self.tokens[token as usize].parent;
                    if self.tests_pass(context, node.0, parent_token, wme, level) {
                        self.add_join_result(token, wme_id.0);
                        let record = &mut self.tokens[token as usize];
                        record.blockers += 1;
                        if record.blockers == 1 {
                            self.block(context, token);
                        }
                    }
                }
            }
            _ => unreachable!("only joins and negative nodes read alpha memories"),
        }
    }

    /// Pushes on the scratch stack the parent tokens a join compares a new WME with: the
    /// hash bucket of its key, or all.
    fn push_tokens_to_join(&mut self, parent: NodeId, hash_test: Option<JoinTest>, wme: &Wme) {
        let list = &mut self.scratch;
        match hash_test {
            Some(test) => {
                let key =
                    TokenKey { node: parent.0, location: test.other, value: wme.field(test.field) };
                let mut entry = self.token_buckets.get(&key).copied().unwrap_or(NONE);
                while entry != NONE {
                    let record = &self.entries[entry as usize];
                    if self.tokens[record.token as usize].active {
                        list.push(record.token);
                    }
                    entry = record.next_in_bucket;
                }
            }
            None => {
                let mut token = self.nodes[parent.index()].first_token;
                while token != NONE {
                    let record = &self.tokens[token as usize];
                    if record.active {
                        list.push(token);
                    }
                    token = record.next_in_node;
                }
            }
        }
    }

    /// A negative node's own tokens that a new WME may block.
    fn own_tokens_to_join(
        &self,
        node: NodeId,
        hash_test: Option<JoinTest>,
        wme: &Wme,
    ) -> SmallVec<[u32; 8]> {
        let mut list = SmallVec::new();
        match hash_test {
            Some(test) => {
                let key =
                    TokenKey { node: node.0, location: test.other, value: wme.field(test.field) };
                let mut entry = self.token_buckets.get(&key).copied().unwrap_or(NONE);
                while entry != NONE {
                    let record = &self.entries[entry as usize];
                    list.push(record.token);
                    entry = record.next_in_bucket;
                }
            }
            None => {
                let mut token = self.nodes[node.index()].first_token;
                while token != NONE {
                    list.push(token);
                    token = self.tokens[token as usize].next_in_node;
                }
            }
        }
        list
    }

    /// Whether a token of a node is passed on to the node's children.
    fn is_active(&self, token: u32) -> bool {
        self.tokens[token as usize].active
    }

    /// A new token reached `node` from its parent: `parent_token` is the parent's token.
    fn left_activation(&mut self, context: Context<'_>, node: u32, parent_token: u32) {
        let state = &self.nodes[node as usize];
        match state.tag {
            Tag::Join => {
                if !state.right_linked {
                    // Back into its class's successors; with nothing to join, out of its
                    // group instead.
                    self.link_right(node);
                    let class = self.alpha[self.nodes[node as usize].memory as usize].class;
                    if self.classes[class as usize].count == 0 {
                        self.unlink_left(node);
                        return;
                    }
                }
                self.join_tokens(context, node, parent_token);
            }
            Tag::Negative => {
                let (level, memory, hash_test) =
                    (state.level, state.memory, self.test_sets[state.test_set as usize].hash);
                let token = self.alloc_token(node, parent_token, NONE);
                self.link_token(context, token);
                let wmes = self.wmes_to_join(context, memory, hash_test, parent_token, level);
                let mut blockers = 0;
                for wme_id in wmes {
                    let wme = *context.memory.wme(WmeId(wme_id));
                    if self.tests_pass(context, node, parent_token, &wme, level) {
                        self.add_join_result(token, wme_id);
                        blockers += 1;
                    }
                }
                self.tokens[token as usize].blockers = blockers;
                if blockers == 0 {
                    self.activate_token(context, token);
                }
            }
            Tag::Ncc => {
                let token = self.alloc_token(node, parent_token, NONE);
                self.link_token(context, token);
                let entry = self
                    .ncc_entries
                    .entry((node, parent_token))
                    .or_insert(NccEntry { token: NONE, results: 0 });
                entry.token = token;
                let results = entry.results;
                self.tokens[token as usize].blockers = results;
                if results == 0 {
                    self.activate_token(context, token);
                }
            }
            Tag::Partner => {
                let (ncc, levels) = (state.aux, state.levels);
                let result = self.alloc_token(node, parent_token, NONE);
                self.link_token(context, result);
                let owner_parent = self.ancestor(parent_token, levels);
                let entry = self
                    .ncc_entries
                    .entry((ncc, owner_parent))
                    .or_insert(NccEntry { token: NONE, results: 0 });
                entry.results += 1;
                let (owner, results) = (entry.token, entry.results);
                if owner != NONE {
                    self.tokens[owner as usize].blockers = results;
                    if results == 1 {
                        self.block(context, owner);
                    }
                }
            }
            Tag::Production => {
                let production = ProductionId(state.aux);
                let token = self.alloc_token(node, parent_token, NONE);
                self.link_token(context, token);
                let slot = self.alloc_match(production, token);
                self.tokens[token as usize].match_id = slot;
            }
            Tag::Root => unreachable!("the root has no parent"),
        }
    }

    /// Joins a parent token with the WMEs of a join's alpha memory.
    fn join_tokens(&mut self, context: Context<'_>, node: u32, parent_token: u32) {
        let state = &self.nodes[node as usize];
        let (level, memory, hash_test) =
            (state.level, state.memory, self.test_sets[state.test_set as usize].hash);
        // The alpha memory's items are walked in place: a new token's activations never add an
        // item to an alpha memory or take one away.
        let (mut item, field) =
            self.first_item_to_join(context, memory, hash_test, parent_token, level);
        while item != NONE {
            let (wme_id, next) = (self.items[item as usize].wme, self.next_item(item, field));
            let wme = *context.memory.wme(WmeId(wme_id));
            if self.tests_pass(context, node, parent_token, &wme, level) {
                self.make_token(context, node, parent_token, wme_id);
            }
            item = next;
        }
    }

    /// Where the walk over the items a parent token is compared with starts, and the field
    /// whose bucket list it follows (`None`: the memory's whole list).
    fn first_item_to_join(
        &self,
        context: Context<'_>,
        memory: u32,
        hash_test: Option<JoinTest>,
        parent_token: u32,
        level: u16,
    ) -> (u32, Option<usize>) {
        match hash_test {
            Some(test) => {
                let value = self.token_value(context, parent_token, test.other, level);
                let key = (memory, test.field as u8, value);
                (self.item_buckets.get(&key).copied().unwrap_or(NONE), Some(test.field as usize))
            }
            None => (self.alpha[memory as usize].first_item, None),
        }
    }

    /// The WMEs of a join's alpha memory a parent token is compared with.
    fn wmes_to_join(
        &self,
        context: Context<'_>,
        memory: u32,
        hash_test: Option<JoinTest>,
        parent_token: u32,
        level: u16,
    ) -> SmallVec<[u32; 8]> {
        let mut list = SmallVec::new();
        let (mut item, field) =
            self.first_item_to_join(context, memory, hash_test, parent_token, level);
        while item != NONE {
            list.push(self.items[item as usize].wme);
            item = self.next_item(item, field);
        }
        list
    }

    /// The item after `item` on the walk `first_item_to_join` started: in the bucket of
    /// `field`, or in the whole memory.
    fn next_item(&self, item: u32, field: Option<usize>) -> u32 {
        let record = &self.items[item as usize];
        match field {
            Some(field) => record.next_in_bucket[field],
            None => record.next_in_memory,
        }
    }

    /// The value at `location` in the token chain ending at `parent_token` (whose level is
    /// `level - 1`).
    fn token_value(
        &self,
        context: Context<'_>,
        parent_token: u32,
        location: Location,
        level: u16,
    ) -> Symbol {
        debug_assert!(location.level < level, "a join test looks at a later level");
        let mut token = parent_token;
        let mut token_level = level - 1;
        while token_level > location.level {
            token = self.tokens[token as usize].parent;
            token_level -= 1;
        }
        let wme = self.tokens[token as usize].wme;
        context.memory.wme(WmeId(wme)).field(location.field)
    }

    /// Whether a WME passes the tests of join or negative node `node` (at `level`) against
    /// the token chain ending at `parent_token`.
    fn tests_pass(
        &self,
        context: Context<'_>,
        node: u32,
        parent_token: u32,
        wme: &Wme,
        level: u16,
    ) -> bool {
        let tests = &self.test_sets[self.nodes[node as usize].test_set as usize].tests;
        tests.iter().all(|test| {
            let mine = wme.field(test.field);
            let other = if test.other.level == level {
                wme.field(test.other.field)
            } else {
                self.token_value(context, parent_token, test.other, level)
            };
            match test.relation {
                Relation::Equal => mine == other,
                Relation::NotEqual => mine != other,
                relation => relation_holds(relation, mine, other, context.symbols),
            }
        })
    }

    /// The token `levels` steps above `token`.
    fn ancestor(&self, token: u32, levels: u16) -> u32 {
        let mut current = token;
        for _ in 0..levels {
            current = self.tokens[current as usize].parent;
        }
        current
    }

    /// Makes a join's token and passes it on.
    fn make_token(&mut self, context: Context<'_>, node: u32, parent_token: u32, wme: u32) {
        let token = self.alloc_token(node, parent_token, wme);
        self.link_token(context, token);
        let links = &mut self.wme_links[wme as usize];
        let head = links.first_token;
        links.first_token = token;
        self.tokens[token as usize].next_of_wme = head;
        if head != NONE {
            self.tokens[head as usize].prev_of_wme = token;
        }
        self.activate_token(context, token);
    }

    /// Counts a token as passed on and left-activates the node's children with it, entry by
    /// entry, a group's linked joins in their order.
    fn activate_token(&mut self, context: Context<'_>, token: u32) {
        self.tokens[token as usize].active = true;
        let node = self.tokens[token as usize].node;
        self.nodes[node as usize].active_count += 1;
        // The entries do not change while they are activated (only rules coming and going
        // change them). A join may leave its group's list when activated, so the next one is
        // read first.
        let mut entry = self.nodes[node as usize].first_entry;
        while entry != NONE {
            let next_entry = self.entry_next(entry);
            if entry & GROUP != 0 {
                let mut child = self.groups[(entry & !GROUP) as usize].first_linked;
                while child != NONE {
                    let next = self.nodes[child as usize].next_linked;
                    self.left_activation(context, child, token);
                    child = next;
                }
            } else {
                self.left_activation(context, entry, token);
            }
            entry = next_entry;
        }
    }

    /// A negative or NCC token became blocked: its descendants go.
    fn block(&mut self, context: Context<'_>, token: u32) {
        if !self.tokens[token as usize].active {
            return;
        }
        self.tokens[token as usize].active = false;
        self.remove_children(context, token);
        let node = self.tokens[token as usize].node;
        let state = &mut self.nodes[node as usize];
        state.active_count -= 1;
        if state.active_count == 0 {
            self.unlink_children_right(node);
        }
    }

    /// A negative or NCC token lost its last blocker: it passes on again.
    fn unblock(&mut self, context: Context<'_>, token: u32) {
        if self.tokens[token as usize].dying || self.tokens[token as usize].active {
            return;
        }
        self.activate_token(context, token);
    }

    // =========================================================================================
    // Token bookkeeping
    // =========================================================================================

    // Inlined into its callers: the call was a fifth of what making a token cost count-step.
    #[inline(always)]
    fn alloc_token(&mut self, node: u32, parent: u32, wme: u32) -> u32 {
        let token = Token { parent, wme, node, match_id: self.births, ..EMPTY_TOKEN };
        let id = allocate(&mut self.tokens, &mut self.free_tokens, token);
        if parent != NONE {
            let head = self.tokens[parent as usize].first_child;
            self.tokens[id as usize].next_sibling = head;
            if head != NONE {
                let head_record = &mut self.tokens[head as usize];
                head_record.prev_sibling = id;
                if head_record.node != node {
                    self.tokens[parent as usize].mixed = true;
                }
            }
            self.tokens[parent as usize].first_child = id;
        }
        self.stats.tokens += 1;
        self.stats.peak_tokens = self.stats.peak_tokens.max(self.stats.tokens);
        id
    }

    /// Puts a token in its node's list and indexes, and keeps negative nodes right-linked
    /// while they have tokens.
    fn link_token(&mut self, context: Context<'_>, token: u32) {
        let node = self.tokens[token as usize].node;
        self.link_token_into_node(token, node);
        let list = self.nodes[node as usize].index_keys;
        if list != NONE {
            let level = self.nodes[node as usize].level;
            // Indexing a token leaves the node's key list as it is.
            for index in 0..self.index_key_lists[list as usize].len() {
                let location = self.index_key_lists[list as usize][index].0;
                let value = self.value_in_own_token(context, token, location, level);
                self.insert_token_in_bucket(token, TokenKey { node, location, value });
            }
        }
        if self.nodes[node as usize].token_count == 1
            && self.nodes[node as usize].tag == Tag::Negative
        {
            self.link_right(node);
        }
    }

    fn link_token_into_node(&mut self, token: u32, node: u32) {
        let state = &mut self.nodes[node as usize];
        let head = state.first_token;
        state.first_token = token;
        state.token_count += 1;
        self.tokens[token as usize].next_in_node = head;
        if head != NONE {
            self.tokens[head as usize].prev_in_node = token;
        }
    }

    /// The value at `location` in a node's own token (level `level`).
    fn value_in_own_token(
        &self,
        context: Context<'_>,
        token: u32,
        location: Location,
        level: u16,
    ) -> Symbol {
        let mut current = token;
        let mut current_level = level;
        while current_level > location.level {
            current = self.tokens[current as usize].parent;
            current_level -= 1;
        }
        let wme = self.tokens[current as usize].wme;
        context.memory.wme(WmeId(wme)).field(location.field)
    }

    /// Removes a token and everything below it.
    fn remove_token(&mut self, context: Context<'_>, token: u32) {
        self.tokens[token as usize].dying = true;
        self.remove_children(context, token);
        let Token {
            parent,
            wme,
            node,
            next_sibling,
            prev_sibling,
            next_in_node,
            prev_in_node,
            next_of_wme,
            prev_of_wme,
            match_id,
            active,
            ..
        } = self.tokens[token as usize].clone();
        // Out of the parent's children.
        if prev_sibling == NONE {
            if parent != NONE {
                self.tokens[parent as usize].first_child = next_sibling;
            }
        } else {
            self.tokens[prev_sibling as usize].next_sibling = next_sibling;
        }
        if next_sibling != NONE {
            self.tokens[next_sibling as usize].prev_sibling = prev_sibling;
        }
        // Out of the WME's tokens.
        if wme != NONE {
            if prev_of_wme == NONE {
                self.wme_links[wme as usize].first_token = next_of_wme;
            } else {
                self.tokens[prev_of_wme as usize].next_of_wme = next_of_wme;
            }
            if next_of_wme != NONE {
                self.tokens[next_of_wme as usize].prev_of_wme = prev_of_wme;
            }
        }
        // Out of the node's tokens and indexes.
        if prev_in_node == NONE {
            self.nodes[node as usize].first_token = next_in_node;
        } else {
            self.tokens[prev_in_node as usize].next_in_node = next_in_node;
        }
        if next_in_node != NONE {
            self.tokens[next_in_node as usize].prev_in_node = prev_in_node;
        }
        self.remove_token_entries(token);
        let tag = self.nodes[node as usize].tag;
        let state = &mut self.nodes[node as usize];
        state.token_count -= 1;
        let now_without_tokens = state.token_count == 0;
        if active {
            state.active_count -= 1;
            if state.active_count == 0 {
                self.unlink_children_right(node);
            }
        }
        match tag {
            Tag::Negative => {
                let mut result = self.tokens[token as usize].first_result;
                while result != NONE {
                    let next = self.results[result as usize].next_of_owner;
                    self.free_join_result(result);
                    result = next;
                }
                if now_without_tokens {
                    self.unlink_right(node);
                }
            }
            Tag::Ncc => {
                self.ncc_entries.remove(&(node, parent));
            }
            Tag::Partner => {
                let (ncc, levels) =
                    (self.nodes[node as usize].aux, self.nodes[node as usize].levels);
                let owner_parent = self.ancestor(parent, levels);
                let key = (ncc, owner_parent);
                let owner_parent_dying = self.tokens[owner_parent as usize].dying;
                if let Some(entry) = self.ncc_entries.get_mut(&key) {
                    entry.results -= 1;
                    let (owner, results) = (entry.token, entry.results);
                    if owner == NONE {
                        if results == 0 {
                            self.ncc_entries.remove(&key);
                        }
                    } else {
                        self.tokens[owner as usize].blockers = results;
                        if results == 0 && !owner_parent_dying {
                            self.unblock(context, owner);
                        }
                    }
                }
            }
            Tag::Production => {
                let production = ProductionId(self.nodes[node as usize].aux);
                self.release_match(match_id, production);
            }
            Tag::Root | Tag::Join => {}
        }
        // (A freed token is written whole again when it is allocated.)
        self.free_tokens.push(token);
        self.stats.tokens -= 1;
    }

    /// Removes a token's children, as Soar removes them. Soar's join keeps no tokens: each of
    /// its children (a beta memory, a negative node, a production node) makes its own token
    /// for a match, in the order of the join's children when the match passed, and Soar removes
    /// the newest first. So the children go entry by entry, the last entry first, each
    /// entry's newest first (an entry added or moved since the token passed is taken where it
    /// is now).
    // Inlined into `remove_token`, which it recurses through: a call a token was a tenth of
    // count-step's removals.
    #[inline(always)]
    fn remove_children(&mut self, context: Context<'_>, token: u32) {
        if self.tokens[token as usize].mixed {
            self.remove_several_children(context, token);
        }
        loop {
            let child = self.tokens[token as usize].first_child;
            if child == NONE {
                break;
            }
            self.remove_token(context, child);
        }
    }

    /// `remove_children` for a token with several children: those of more than one entry go
    /// entry by entry.
    #[inline(never)]
    fn remove_several_children(&mut self, context: Context<'_>, token: u32) {
        let first = self.tokens[token as usize].first_child;
        if first == NONE {
            return;
        }
        let entry = self.entry_of(self.tokens[first as usize].node);
        let mut child = self.tokens[first as usize].next_sibling;
        while child != NONE && self.entry_of(self.tokens[child as usize].node) == entry {
            child = self.tokens[child as usize].next_sibling;
        }
        if child != NONE {
            let mut groups = SoarGroups::new();
            self.add_child_groups(token, 0, &mut groups);
            self.remove_groups(context, &mut groups);
        }
    }

    /// The entries of a token's node, each with when Soar would have made its own token for
    /// this one: an entry made after the token made it when it was filled; the others made
    /// theirs as the token passed, in their order (an entry moved since is taken where it is
    /// now).
    fn add_child_groups(&self, token: u32, rank: u32, groups: &mut SoarGroups) {
        let (node, born) = (self.tokens[token as usize].node, self.tokens[token as usize].match_id);
        let mut entry = self.nodes[node as usize].first_entry;
        let mut position = 0;
        while entry != NONE {
            let entry_born = self.entry_born(entry);
            let later = entry_born > born;
            let (made, rank, place) =
                if later { (entry_born, u32::MAX, 0) } else { (born, rank, position) };
            let age = self.births - made;
            groups.push((age, rank, std::cmp::Reverse(place), token, entry));
            position += 1;
            entry = self.entry_next(entry);
        }
    }

    /// Removes the children of each (token, entry) of `groups`, the group Soar made last
    /// first, each group's children newest first.
    fn remove_groups(&mut self, context: Context<'_>, groups: &mut SoarGroups) {
        groups.sort_unstable();
        for &(_, _, _, token, entry) in groups.iter() {
            let start = self.scratch.len();
            let mut child = self.tokens[token as usize].first_child;
            while child != NONE {
                if self.entry_of(self.tokens[child as usize].node) == entry {
                    self.scratch.push(child);
                }
                child = self.tokens[child as usize].next_sibling;
            }
            for position in start..self.scratch.len() {
                let child = self.scratch[position];
                self.remove_token(context, child);
            }
            self.scratch.truncate(start);
        }
    }

    /// Removes the children of a WME's tokens (`first` and those after it in the WME's list)
    /// in Soar's order, for a WME one of whose tokens got an entry made after it: that
    /// entry's children may have to go before those of newer tokens.
    #[cold]
    #[inline(never)]
    fn order_removal_of_tokens(&mut self, context: Context<'_>, first: u32) {
        let mut groups = SoarGroups::new();
        let (mut token, mut rank) = (first, 0);
        while token != NONE {
            self.add_child_groups(token, rank, &mut groups);
            token = self.tokens[token as usize].next_of_wme;
            rank += 1;
        }
        self.remove_groups(context, &mut groups);
    }

    fn next_birth(&mut self) -> u32 {
        self.births += 1;
        self.births
    }

    /// When an entry was made.
    fn entry_born(&self, entry: u32) -> u32 {
        if entry & GROUP != 0 {
            self.groups[(entry & !GROUP) as usize].born
        } else {
            self.node_born.get(entry as usize).copied().unwrap_or(0)
        }
    }

    /// The entry of a node's parent that the node is, or is in (a join's group).
    fn entry_of(&self, node: u32) -> u32 {
        let state = &self.nodes[node as usize];
        if state.tag == Tag::Join { state.aux | GROUP } else { node }
    }

    fn insert_token_in_bucket(&mut self, token: u32, key: TokenKey) {
        let entry = IndexEntry {
            token,
            key,
            next_in_bucket: NONE,
            prev_in_bucket: NONE,
            next_of_token: self.tokens[token as usize].first_entry,
        };
        let id = allocate(&mut self.entries, &mut self.free_entries, entry);
        self.tokens[token as usize].first_entry = id;
        let head = self.token_buckets.insert(key, id).unwrap_or(NONE);
        self.entries[id as usize].next_in_bucket = head;
        if head != NONE {
            self.entries[head as usize].prev_in_bucket = id;
        }
    }

    fn remove_token_entries(&mut self, token: u32) {
        let mut entry = self.tokens[token as usize].first_entry;
        while entry != NONE {
            let IndexEntry { key, next_in_bucket, prev_in_bucket, next_of_token, .. } =
                self.entries[entry as usize].clone();
            if prev_in_bucket == NONE {
                if next_in_bucket == NONE {
                    self.token_buckets.remove(&key);
                } else {
                    self.token_buckets.insert(key, next_in_bucket);
                }
            } else {
                self.entries[prev_in_bucket as usize].next_in_bucket = next_in_bucket;
            }
            if next_in_bucket != NONE {
                self.entries[next_in_bucket as usize].prev_in_bucket = prev_in_bucket;
            }
            self.free_entries.push(entry);
            entry = next_of_token;
        }
        self.tokens[token as usize].first_entry = NONE;
    }

    /// Removes the entries a node's tokens have for one index key.
    fn remove_entries_for_key(&mut self, node: u32, location: Location) {
        let mut token = self.nodes[node as usize].first_token;
        while token != NONE {
            // Rebuild the token's entry list without the entries of this key.
            let mut entry = self.tokens[token as usize].first_entry;
            let mut keep = NONE;
            let mut kept: SmallVec<[u32; 4]> = SmallVec::new();
            while entry != NONE {
                let record = self.entries[entry as usize].clone();
                if record.key.node == node && record.key.location == location {
                    if record.prev_in_bucket == NONE {
                        if record.next_in_bucket == NONE {
                            self.token_buckets.remove(&record.key);
                        } else {
                            self.token_buckets.insert(record.key, record.next_in_bucket);
                        }
                    } else {
                        self.entries[record.prev_in_bucket as usize].next_in_bucket =
                            record.next_in_bucket;
                    }
                    if record.next_in_bucket != NONE {
                        self.entries[record.next_in_bucket as usize].prev_in_bucket =
                            record.prev_in_bucket;
                    }
                    self.free_entries.push(entry);
                } else {
                    kept.push(entry);
                }
                entry = record.next_of_token;
            }
            for &kept_entry in kept.iter().rev() {
                self.entries[kept_entry as usize].next_of_token = keep;
                keep = kept_entry;
            }
            self.tokens[token as usize].first_entry = keep;
            token = self.tokens[token as usize].next_in_node;
        }
    }

    fn add_join_result(&mut self, owner: u32, wme: u32) {
        let result = JoinResult {
            owner,
            wme,
            next_of_owner: self.tokens[owner as usize].first_result,
            prev_of_owner: NONE,
            next_of_wme: self.wme_links[wme as usize].first_result,
            prev_of_wme: NONE,
        };
        let id = allocate(&mut self.results, &mut self.free_results, result);
        let owner_head = self.tokens[owner as usize].first_result;
        if owner_head != NONE {
            self.results[owner_head as usize].prev_of_owner = id;
        }
        self.tokens[owner as usize].first_result = id;
        let wme_head = self.wme_links[wme as usize].first_result;
        if wme_head != NONE {
            self.results[wme_head as usize].prev_of_wme = id;
        }
        self.wme_links[wme as usize].first_result = id;
        self.stats.join_results += 1;
    }

    fn free_join_result(&mut self, result: u32) {
        let JoinResult { owner, wme, next_of_owner, prev_of_owner, next_of_wme, prev_of_wme } =
            self.results[result as usize].clone();
        if prev_of_owner == NONE {
            self.tokens[owner as usize].first_result = next_of_owner;
        } else {
            self.results[prev_of_owner as usize].next_of_owner = next_of_owner;
        }
        if next_of_owner != NONE {
            self.results[next_of_owner as usize].prev_of_owner = prev_of_owner;
        }
        if prev_of_wme == NONE {
            self.wme_links[wme as usize].first_result = next_of_wme;
        } else {
            self.results[prev_of_wme as usize].next_of_wme = next_of_wme;
        }
        if next_of_wme != NONE {
            self.results[next_of_wme as usize].prev_of_wme = prev_of_wme;
        }
        self.free_results.push(result);
        self.stats.join_results -= 1;
    }

    // =========================================================================================
    // Alpha items and their buckets
    // =========================================================================================

    fn alloc_item(&mut self, wme: u32, memory: u32) -> u32 {
        let item = AlphaItem {
            wme,
            memory,
            next_in_memory: NONE,
            prev_in_memory: NONE,
            next_of_wme: NONE,
            next_in_bucket: [NONE; 3],
            prev_in_bucket: [NONE; 3],
        };
        allocate(&mut self.items, &mut self.free_items, item)
    }

    fn insert_item_in_bucket(&mut self, item: u32, field: Field, value: Symbol) {
        let memory = self.items[item as usize].memory;
        let slot = field as usize;
        let head = self.item_buckets.insert((memory, field as u8, value), item).unwrap_or(NONE);
        self.items[item as usize].next_in_bucket[slot] = head;
        self.items[item as usize].prev_in_bucket[slot] = NONE;
        if head != NONE {
            self.items[head as usize].prev_in_bucket[slot] = item;
        }
    }

    fn remove_item_from_bucket(&mut self, item: u32, field: Field, value: Symbol) {
        let memory = self.items[item as usize].memory;
        let slot = field as usize;
        let next = self.items[item as usize].next_in_bucket[slot];
        let prev = self.items[item as usize].prev_in_bucket[slot];
        let key = (memory, field as u8, value);
        if prev == NONE {
            if next == NONE {
                self.item_buckets.remove(&key);
            } else {
                self.item_buckets.insert(key, next);
            }
        } else {
            self.items[prev as usize].next_in_bucket[slot] = next;
        }
        if next != NONE {
            self.items[next as usize].prev_in_bucket[slot] = prev;
        }
    }

    // =========================================================================================
    // Unlinking, and the lists that order activations
    // =========================================================================================

    /// The class lost its last WME: the joins among its successors leave their groups (Soar
    /// left-unlinks the positive nodes attached to an alpha memory that empties).
    fn unlink_class_left(&mut self, class: u32) {
        let mut node = self.classes[class as usize].first_successor;
        while node != NONE {
            if self.nodes[node as usize].tag == Tag::Join {
                self.unlink_left(node);
            }
            node = self.nodes[node as usize].next_successor;
        }
    }

    /// The node passes on no token any more: the linked joins of its groups leave their
    /// classes' successors (Soar right-unlinks the children of a beta memory that empties).
    fn unlink_children_right(&mut self, node: u32) {
        let mut entry = self.nodes[node as usize].first_entry;
        while entry != NONE {
            if entry & GROUP != 0 {
                let mut child = self.groups[(entry & !GROUP) as usize].first_linked;
                while child != NONE {
                    self.unlink_right(child);
                    child = self.nodes[child as usize].next_linked;
                }
            }
            entry = self.entry_next(entry);
        }
    }

    /// Puts a join first among its group's linked joins.
    fn link_left(&mut self, node: u32) {
        if self.nodes[node as usize].left_linked {
            return;
        }
        let group = self.nodes[node as usize].aux;
        let head = self.groups[group as usize].first_linked;
        self.groups[group as usize].first_linked = node;
        let state = &mut self.nodes[node as usize];
        state.next_linked = head;
        state.prev_linked = NONE;
        state.left_linked = true;
        if head != NONE {
            self.nodes[head as usize].prev_linked = node;
        }
    }

    fn unlink_left(&mut self, node: u32) {
        let state = &mut self.nodes[node as usize];
        if !state.left_linked {
            return;
        }
        state.left_linked = false;
        let (next, prev, group) = (state.next_linked, state.prev_linked, state.aux);
        if prev == NONE {
            self.groups[group as usize].first_linked = next;
        } else {
            self.nodes[prev as usize].next_linked = next;
        }
        if next != NONE {
            self.nodes[next as usize].prev_linked = prev;
        }
    }

    /// Puts a join or negative node among its class's successors as Soar relinks one: just
    /// before its nearest ancestor of the same class that is linked, or last. So a node is
    /// activated before its ancestors of the class, and a WME never reaches a node twice.
    fn link_right(&mut self, node: u32) {
        if self.nodes[node as usize].right_linked {
            return;
        }
        let class = self.alpha[self.nodes[node as usize].memory as usize].class;
        let mut ancestor = self.nodes[node as usize].ancestor;
        while ancestor != NONE && !self.nodes[ancestor as usize].right_linked {
            ancestor = self.nodes[ancestor as usize].ancestor;
        }
        let (prev, next) = if ancestor == NONE {
            (self.classes[class as usize].last_successor, NONE)
        } else {
            (self.nodes[ancestor as usize].prev_successor, ancestor)
        };
        let state = &mut self.nodes[node as usize];
        state.next_successor = next;
        state.prev_successor = prev;
        state.right_linked = true;
        if prev == NONE {
            self.classes[class as usize].first_successor = node;
        } else {
            self.nodes[prev as usize].next_successor = node;
        }
        if next == NONE {
            self.classes[class as usize].last_successor = node;
        } else {
            self.nodes[next as usize].prev_successor = node;
        }
    }

    fn unlink_right(&mut self, node: u32) {
        let state = &mut self.nodes[node as usize];
        if !state.right_linked {
            return;
        }
        state.right_linked = false;
        let (next, prev) = (state.next_successor, state.prev_successor);
        let class = self.alpha[state.memory as usize].class;
        if prev == NONE {
            self.classes[class as usize].first_successor = next;
        } else {
            self.nodes[prev as usize].next_successor = next;
        }
        if next == NONE {
            self.classes[class as usize].last_successor = prev;
        } else {
            self.nodes[next as usize].prev_successor = prev;
        }
    }

    /// The entry after `entry` among its parent's entries.
    fn entry_next(&self, entry: u32) -> u32 {
        if entry & GROUP != 0 {
            self.groups[(entry & !GROUP) as usize].next_entry
        } else {
            self.nodes[entry as usize].next_linked
        }
    }

    fn entry_prev(&self, entry: u32) -> u32 {
        if entry & GROUP != 0 {
            self.groups[(entry & !GROUP) as usize].prev_entry
        } else {
            self.nodes[entry as usize].prev_linked
        }
    }

    fn set_entry_links(&mut self, entry: u32, prev: u32, next: u32) {
        if entry & GROUP != 0 {
            let group = &mut self.groups[(entry & !GROUP) as usize];
            group.prev_entry = prev;
            group.next_entry = next;
        } else {
            let node = &mut self.nodes[entry as usize];
            node.prev_linked = prev;
            node.next_linked = next;
        }
    }

    fn set_entry_next(&mut self, entry: u32, next: u32) {
        if entry & GROUP != 0 {
            self.groups[(entry & !GROUP) as usize].next_entry = next;
        } else {
            self.nodes[entry as usize].next_linked = next;
        }
    }

    fn set_entry_prev(&mut self, entry: u32, prev: u32) {
        if entry & GROUP != 0 {
            self.groups[(entry & !GROUP) as usize].prev_entry = prev;
        } else {
            self.nodes[entry as usize].prev_linked = prev;
        }
    }

    /// Puts an entry first among a node's entries (Soar puts a new child first).
    fn insert_entry_first(&mut self, parent: u32, entry: u32) {
        let head = self.nodes[parent as usize].first_entry;
        self.set_entry_links(entry, NONE, head);
        if head != NONE {
            self.set_entry_prev(head, entry);
        }
        self.nodes[parent as usize].first_entry = entry;
    }

    /// Puts an entry right after another of the same parent.
    fn insert_entry_after(&mut self, after: u32, entry: u32) {
        let next = self.entry_next(after);
        self.set_entry_links(entry, after, next);
        self.set_entry_next(after, entry);
        if next != NONE {
            self.set_entry_prev(next, entry);
        }
    }

    fn remove_entry(&mut self, parent: u32, entry: u32) {
        let (prev, next) = (self.entry_prev(entry), self.entry_next(entry));
        if prev == NONE {
            self.nodes[parent as usize].first_entry = next;
        } else {
            self.set_entry_next(prev, next);
        }
        if next != NONE {
            self.set_entry_prev(next, prev);
        }
        self.set_entry_links(entry, NONE, NONE);
    }

    /// Moves an entry to the front of its parent's entries.
    fn move_entry_first(&mut self, parent: u32, entry: u32) {
        if self.nodes[parent as usize].first_entry == entry {
            return;
        }
        self.remove_entry(parent, entry);
        self.insert_entry_first(parent, entry);
    }
}
