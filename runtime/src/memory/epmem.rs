//! Episodic memory: episodes of the top state's working memory, stored as intervals, and
//! cue-based queries over them.
//!
//! An episode is a graph of *nodes* (identifiers; the top state is node 0) and *elements*:
//! an edge `(parent node, attribute, child node)` or a constant `(parent node, attribute,
//! value)`. Each element keeps the intervals of episodes it was in, so an element that stays
//! in working memory costs nothing per episode. Recording is driven by what changed: the agent
//! walks the top state and says, for each identifier it reaches, whether its WMEs are the very
//! ones of the walk before ([`WalkGroup`]; working memory marks the identifiers whose WMEs it
//! adds or removes). The memory keeps the open elements by the node they hang from, so an
//! identifier that did not change keeps its elements open without a look at them, one that did
//! is compared with its node's elements in the episode before, and the nodes no longer reached
//! end all theirs.
//!
//! The episodes live in the memory's [`Database`] and are read where they lie: opening a
//! database reads three counters, a query reads the elements on the cue's paths and their
//! intervals, and a retrieval reads the elements of one episode (through the intervals'
//! indexes, see [`Database::epmem_present`]). SQLite's page cache is the only cache of
//! episodes. What the memory keeps in itself is bounded: the elements of the last episode
//! recorded (their intervals are open), which identifier is which node, and the elements it
//! made or found since the database opened, at most [`MAX_KNOWN`] of them. That last map
//! spares recording a lookup for each new WME: when the database opened with no element, it
//! is whole (until it fills and starts afresh), so an element not in it is new and recording
//! reads nothing from the database; while it is whole, queries look elements up in it too, and
//! the database goes without its index of elements by key (the index is made when the map
//! fills, and before a file closes; a file killed without it gets it when it next opens). An
//! open interval is written when it closes, whole, in one
//! row; a file database is also given the open ones before each commit (so a killed run
//! leaves every committed episode in the file), and until then reads take them from the
//! memory. An in-memory database, which nothing outlives, is given the intervals that closed
//! [`PENDING_INTERVALS`] at a time, and reads take those still waiting from the memory too
//! (they are the newest of their elements). So recording an episode into a memory database
//! costs an insert for each new element and a share of a batch for each interval that closed.
//!
//! A database whose write or commit fails undoes the decision's writes while the agent still
//! holds them, as the failure's message says: the memory keeps its writes since the last
//! commit in a journal and, on a failure, copies the database into an in-memory one with the
//! undone writes replayed, which it reads from then on (as semantic memory does).
//!
//! Node numbers are Soar's, because `epmem --print` shows them: a new identifier gets the next
//! number in breadth-first order, unless an identifier that held the same place (same parent
//! node and attribute) has left working memory, in which case the new one takes over its node
//! (the smallest such); so an operator proposed again and again keeps one node.
//!
//! A query scores each episode by its cue's *leaves* (cue WMEs whose value is a constant, a
//! long-term identifier, or an identifier with nothing under it): a leaf counts when some path
//! of episode elements with the leaf's attributes leads to it. The most recent episode with the
//! highest score wins; one that matches every positive leaf and none of the negative ones, and
//! (with graph-match on) whose cue identifiers map onto one consistent set of nodes, ends the
//! search at once. Scores change only where an element of the cue's paths begins or ends, so
//! the search looks at one episode per such stretch, newest first.

use super::journal::{Journal, Replay};
use std::collections::{BTreeMap, VecDeque};
use std::fmt::Write as _;

use rustc_hash::{FxHashMap, FxHashSet};
use tern_compiler::symbols::{ConstantTable, Symbol};

use super::smem::{DatabaseChoice, same_stored, stored_text};
use super::store::{
    Database, EPMEM_INTERVAL_PAGE, Location, MemoryKind, PresentElement, StoreError, Stored,
    StoredTarget,
};
use super::to_stored;

/// An interval's end while it is still open.
const OPEN: u64 = u64::MAX;

/// What an element leads to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Target {
    Node(u64),
    Constant(Symbol),
}

/// When episodes are recorded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Trigger {
    /// Every decision.
    Dc,
    /// When something on the output link is newer than the last episode.
    Output,
    None,
}

impl Trigger {
    pub fn name(self) -> &'static str {
        match self {
            Trigger::Dc => "dc",
            Trigger::Output => "output",
            Trigger::None => "none",
        }
    }
}

/// `force`: a one-shot override of the trigger.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Force {
    Remember,
    Ignore,
    Off,
}

impl Force {
    pub fn name(self) -> &'static str {
        match self {
            Force::Remember => "remember",
            Force::Ignore => "ignore",
            Force::Off => "off",
        }
    }
}

/// `epmem --set` parameters.
#[derive(Debug, Clone)]
pub struct EpmemSettings {
    pub learning: bool,
    pub trigger: Trigger,
    pub force: Force,
    /// Attributes not recorded (nor anything reached only through them).
    pub exclusions: Vec<String>,
    pub balance: f64,
    pub graph_match: bool,
    pub graph_match_ordering: String,
    pub database: DatabaseChoice,
    pub path: String,
    pub append: bool,
    pub lazy_commit: bool,
    /// `merge none|add`.
    pub merge_add: bool,
    /// `phase selection`: record and answer in the decision phase, after the operator is
    /// selected, instead of the output phase (`phase output`, the default).
    pub in_selection_phase: bool,
    /// Accepted and shown as Soar shows them; they change nothing in Tern.
    pub passive: Vec<(&'static str, String)>,
}

impl Default for EpmemSettings {
    fn default() -> Self {
        EpmemSettings {
            learning: false,
            trigger: Trigger::Dc,
            force: Force::Off,
            exclusions: vec!["epmem".into(), "smem".into()],
            balance: 1.0,
            graph_match: true,
            graph_match_ordering: "undefined".into(),
            database: DatabaseChoice::Memory,
            path: String::new(),
            append: true,
            lazy_commit: false,
            merge_add: false,
            in_selection_phase: false,
            passive: vec![
                ("page-size", "8k".into()),
                ("cache-size", "10000".into()),
                ("optimization", "performance".into()),
                ("timers", "off".into()),
            ],
        }
    }
}

/// Counters `epmem --stats` shows.
#[derive(Debug, Clone, Copy, Default)]
pub struct EpmemStats {
    pub queries: u64,
    pub nexts: u64,
    pub prevs: u64,
    pub last_retrieval_wmes: u64,
    pub last_query_positive: u64,
    pub last_query_negative: u64,
    pub last_query_retrieved: u64,
    pub last_query_cardinality: u64,
    pub last_query_literals: u64,
}

/// A value of a WME handed to [`EpisodicMemory::record`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WmValue {
    Identifier { id: Symbol, lti: Option<u64> },
    Constant(Symbol),
}

/// One WME of an episode: the walk from the top state gives them breadth first, each
/// identifier's WMEs after the WME that first reached it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpisodeWme {
    pub parent: Symbol,
    pub attr: Symbol,
    pub value: WmValue,
}

/// One identifier of an episode's walk (see [`EpisodicMemory::record_walk`]): its WMEs, the
/// walk's list from `start` to `end`, and whether they are the very WMEs it had in the walk of
/// the episode before (same WMEs, same order), which spares recording a look at them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WalkGroup {
    pub parent: Symbol,
    pub start: usize,
    pub end: usize,
    pub unchanged: bool,
}

/// What a cue WME's value asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CueTarget {
    Constant(Symbol),
    Lti(u64),
    /// A cue identifier (by index into the cue's identifiers).
    Id(usize),
}

/// One WME of a cue.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CueLiteral {
    /// The cue identifier it hangs from; a root maps to the top state.
    pub parent: usize,
    pub attr: Symbol,
    pub target: CueTarget,
    pub negative: bool,
}

/// A query's cue: identifiers by index (the roots are the query and neg-query identifiers),
/// and the literals between them.
#[derive(Debug, Clone, Default)]
pub struct Cue {
    pub id_count: usize,
    pub roots: Vec<usize>,
    pub literals: Vec<CueLiteral>,
}

/// The restrictions of a query.
#[derive(Debug, Clone, Default)]
pub struct Bounds {
    /// Only episodes before this one.
    pub before: Option<u64>,
    /// Only episodes after this one.
    pub after: Option<u64>,
    pub prohibit: Vec<u64>,
}

/// A successful query.
#[derive(Debug, Clone, PartialEq)]
pub struct QueryMatch {
    pub episode: u64,
    pub score: f64,
    pub normalized_score: f64,
    pub cardinality: i64,
    pub cue_size: usize,
    /// `None` when graph matching is off.
    pub graph_match: Option<bool>,
    /// Cue identifier (the value of a literal) to episode node, when graph-matched.
    pub mapping: Vec<(usize, u64)>,
}

/// An episode's contents, for putting it back into working memory or printing it.
#[derive(Debug, Clone, Default)]
pub struct EpisodeContents {
    /// (parent, attribute, child) in order of parent, then child.
    pub edges: Vec<(u64, Symbol, u64)>,
    /// (parent, attribute, value) in order of parent, then element.
    pub constants: Vec<(u64, Symbol, Symbol)>,
    /// The nodes linked to long-term identifiers.
    pub ltis: FxHashMap<u64, u64>,
}

/// At most this many element paths are followed for one cue identifier (a cue over a very
/// bushy memory would otherwise grow without bound).
const MAX_PATHS: usize = 4096;

/// An element of the last episode recorded: its interval is open.
#[derive(Debug, Clone, Copy)]
struct OpenElement {
    /// Its number in the database.
    element: u64,
    /// The episode its open interval began with.
    start: u64,
    /// The last episode it was seen in while recording.
    stamp: u64,
    /// Whether the open interval is in the database (a row whose end is NULL). An interval is
    /// written when it closes, whole, in one row; a file database is also given the open ones
    /// before each commit, so that a killed run leaves them in the file (see
    /// [`EpisodicMemory::commit`]). Until then, reads take it from here.
    written: bool,
}

/// The open elements that hang from one node (its elements in the last episode recorded).
#[derive(Debug, Clone)]
struct NodeElements {
    /// The identifier that held the node then.
    parent: Symbol,
    /// The keys of its elements in `open`.
    keys: Vec<ElementKey>,
    /// The last episode they were recorded in (0 once they are no longer known to be the
    /// identifier's WMEs, see [`EpisodicMemory::forget_identifiers`]).
    stamp: u64,
}

/// At most this many elements are kept in [`EpisodicMemory::known`] (about 64 bytes each);
/// past it the map starts afresh and recording asks the database for elements it does not
/// know.
const MAX_KNOWN: usize = 1 << 17;

/// At most this many closed intervals wait in [`EpisodicMemory::pending`] for an in-memory
/// database, which is given them in one go when there are this many (sixteen rows a
/// statement) instead of a statement every episode.
const PENDING_INTERVALS: usize = 1024;

/// An element as the recording knows it: (parent node, attribute, target).
type ElementKey = (u64, Symbol, Target);

/// One way a query reaches a cue identifier: the node, and the elements on the way.
type Reach = (u64, Vec<u64>);

/// A leaf of a cue: whether it is negative, and the element paths that satisfy it.
type Leaf = (bool, Vec<Vec<u64>>);

/// One write to the database, as the journal keeps it.
#[derive(Debug, Clone)]
enum Change {
    Node {
        node: u64,
        lti: Option<u64>,
    },
    /// New elements: (element, parent, attribute, target).
    Elements {
        elements: Vec<(u64, u64, Stored, StoredTarget)>,
    },
    Close {
        element: u64,
        start: u64,
        end: u64,
    },
    /// A whole interval, written when it closes (or, with no end, an open one given to a file
    /// database before a commit).
    Intervals {
        intervals: Vec<(u64, u64, Option<u64>)>,
    },
    Episode {
        episode: u64,
        closed: Vec<(u64, u64)>,
        time: u64,
        next_node: u64,
    },
    /// The index of elements by key is made (the memory no longer knows every element).
    KeyIndex,
}

impl Replay for Change {
    fn apply(&self, database: &mut Database) -> Result<(), StoreError> {
        match self {
            Change::Node { node, lti } => database.epmem_add_node(*node, *lti),
            Change::Elements { elements } => database.epmem_add_elements(elements),
            Change::Close { element, start, end } => {
                database.epmem_close_interval(*element, *start, *end)
            }
            Change::Intervals { intervals } => database.epmem_put_intervals(intervals),
            Change::Episode { episode, closed, time, next_node } => {
                database.epmem_episode(*episode, closed, *time, *next_node)
            }
            Change::KeyIndex => database.epmem_make_key_index(),
        }
    }
}

/// What a cue literal asks for, in stored values.
#[derive(Debug, Clone)]
enum StoredCueTarget {
    Constant(Stored),
    Lti(u64),
    Id(usize),
}

/// A cue literal in stored values, as the database is asked.
#[derive(Debug, Clone)]
struct StoredLiteral {
    parent: usize,
    attr: Stored,
    target: StoredCueTarget,
    negative: bool,
}

/// Episodic memory.
#[derive(Debug)]
pub struct EpisodicMemory {
    pub settings: EpmemSettings,
    pub stats: EpmemStats,
    /// The next episode's number ("time"); episodes are 1 to `time - 1`.
    time: u64,
    next_node: u64,
    /// The number the next new element gets.
    next_element: u64,
    /// The elements of the last episode recorded.
    open: FxHashMap<ElementKey, OpenElement>,
    /// The same elements by the node they hang from: every key of `open` is in its node's
    /// list (unless `sweep` says otherwise), so recording finds the elements that end with an
    /// episode from the nodes whose WMEs changed, and looks at no other.
    nodes: FxHashMap<u64, NodeElements>,
    /// Whether `nodes` may miss some open elements (a recording stopped half-way by a read
    /// that failed): the next episode then looks at every WME and every open element.
    sweep: bool,
    /// The open elements a file database that commits every decision has not been given yet,
    /// so that [`EpisodicMemory::commit`] looks at those alone.
    unwritten: Vec<ElementKey>,
    /// Intervals that closed and that an in-memory database is not given yet, oldest first:
    /// (element key, element, start, end). Nothing outlives such a database, so they are
    /// written [`PENDING_INTERVALS`] at a time, and reads take them from here until then.
    pending: Vec<(ElementKey, u64, u64, u64)>,
    /// Scratch space for recording: the elements that may end with an episode.
    ending: Vec<ElementKey>,
    /// Elements made or found since the database opened (at most [`MAX_KNOWN`]), so that
    /// recording asks the database only for those it has not met.
    known: FxHashMap<ElementKey, u64>,
    /// How many elements `known` holds at most: [`MAX_KNOWN`] (tests set fewer, to cross it).
    known_limit: usize,
    /// Whether `known` holds every element of the database: it opened with none and the map
    /// never started afresh. Then an element not in it is new, and `children` is whole.
    complete: bool,
    /// The child nodes of the edges `(parent, attribute)` in `known`, in increasing order
    /// (kept while `complete`).
    children: FxHashMap<(u64, Symbol), Vec<u64>>,
    /// Working-memory identifiers and their nodes, with the episode they were last seen in.
    bindings: FxHashMap<Symbol, (u64, u64)>,
    bound_nodes: FxHashMap<u64, Symbol>,
    database: Option<Database>,
    /// The writes since the last commit, and the copy held after a failure.
    journal: Journal<Change>,
    /// The newest output-link time tag seen by the `output` trigger.
    pub last_output_timetag: u64,
}

impl Drop for EpisodicMemory {
    /// A file database is given the open intervals before it closes (and commits, as a
    /// database does when it closes), so that a memory dropped without
    /// [`EpisodicMemory::disconnect`] leaves every episode in the file. A failure here has
    /// nowhere to go, as in [`Database`]'s own drop.
    fn drop(&mut self) {
        let _ = self.finish_file();
    }
}

impl Default for EpisodicMemory {
    fn default() -> Self {
        EpisodicMemory::new()
    }
}

impl EpisodicMemory {
    pub fn new() -> EpisodicMemory {
        EpisodicMemory {
            settings: EpmemSettings::default(),
            stats: EpmemStats::default(),
            time: 1,
            next_node: 1,
            next_element: 1,
            open: FxHashMap::default(),
            nodes: FxHashMap::default(),
            sweep: false,
            unwritten: Vec::new(),
            pending: Vec::new(),
            ending: Vec::new(),
            known: FxHashMap::default(),
            known_limit: MAX_KNOWN,
            complete: true,
            children: FxHashMap::default(),
            bindings: FxHashMap::default(),
            bound_nodes: FxHashMap::default(),
            database: None,
            journal: Journal::new(EpisodicMemory::copy_of),
            last_output_timetag: 0,
        }
    }

    /// The next episode's number.
    pub fn time(&self) -> u64 {
        self.time
    }

    /// How many episodes are stored.
    pub fn episode_count(&self) -> u64 {
        self.time - 1
    }

    pub fn is_valid_episode(&self, episode: u64) -> bool {
        episode >= 1 && episode < self.time
    }

    // -----------------------------------------------------------------------------------------
    // The database
    // -----------------------------------------------------------------------------------------

    pub fn is_connected(&self) -> bool {
        self.database.is_some()
    }

    pub fn location(&self) -> Option<&Location> {
        self.database.as_ref().map(Database::location)
    }

    pub fn wanted_location(&self) -> Location {
        match self.settings.database {
            DatabaseChoice::Memory => Location::Memory,
            DatabaseChoice::File => Location::File(self.settings.path.clone().into()),
        }
    }

    /// Forgets everything but the settings (with no database open, so nothing is written).
    fn clear_contents(&mut self) {
        let settings = std::mem::take(&mut self.settings);
        *self = EpisodicMemory::new();
        self.settings = settings;
    }

    /// Opens the database the settings name, if none is open. Nothing is read into memory but
    /// the counters: queries and retrievals read the database where it lies. Intervals left
    /// open by an earlier run end with its last episode.
    pub fn connect(&mut self) -> Result<(), StoreError> {
        if self.database.is_some() {
            return Ok(());
        }
        let mut database = Database::open(MemoryKind::Episodic, self.wanted_location())?;
        database.lazy_commit = self.settings.lazy_commit;
        if !self.settings.append {
            database.epmem_clear()?;
            database.commit(true)?;
        }
        let (time, next_node) = database.epmem_counters()?;
        // The counter of the next node is written with every episode; a file without it
        // (no episode) is asked for the nodes it holds.
        let next_node = match next_node {
            Some(next_node) => next_node,
            None => database.epmem_max_child()? + 1,
        };
        let next_element = database.epmem_max_element()? + 1;
        let stats = self.stats;
        self.clear_contents();
        self.stats = stats;
        self.time = time.unwrap_or(1);
        self.next_node = next_node;
        self.next_element = next_element;
        self.complete = next_element == 1;
        // A memory that knows every element finds them itself; the database's index of them
        // is made when it no longer does, or when a file closes (see [`EpisodicMemory::know`]).
        if self.complete {
            database.epmem_drop_key_index()?;
        }
        database.epmem_end_open_intervals(self.time - 1)?;
        database.commit(true)?;
        self.database = Some(database);
        Ok(())
    }

    pub fn disconnect(&mut self) -> Result<(), StoreError> {
        let written = self.finish_file();
        self.journal.clear();
        if let Some(mut database) = self.database.take() {
            database.commit(true)?;
        }
        written
    }

    /// Before a file database closes: gives it the open intervals it does not hold yet, and
    /// the index of elements by key if recording went without it, so that the next run finds
    /// both (a run killed before this leaves the open intervals of its last commit, and the
    /// next open makes the index).
    fn finish_file(&mut self) -> Result<(), StoreError> {
        self.write_open_intervals(true)?;
        let on_file =
            self.database.as_ref().is_some_and(|d| matches!(d.location(), Location::File(_)));
        if on_file && self.complete {
            self.write(Change::KeyIndex)?;
        }
        Ok(())
    }

    /// Gives a file database the open intervals it does not hold yet, before a commit that
    /// makes them last (`closing`: the one when the memory closes); a memory database, which
    /// nothing outlives, gets each interval only when it closes.
    fn write_open_intervals(&mut self, closing: bool) -> Result<(), StoreError> {
        let Some(database) = self.database.as_ref() else { return Ok(()) };
        let lasting =
            matches!(database.location(), Location::File(_)) && (closing || !database.lazy_commit);
        if !lasting {
            return Ok(());
        }
        let mut intervals: Vec<(u64, u64, Option<u64>)> = Vec::new();
        if closing {
            self.unwritten.clear();
            for open in self.open.values_mut().filter(|open| !open.written) {
                intervals.push((open.element, open.start, None));
                open.written = true;
            }
        } else {
            // A file that commits every decision: the elements opened since the last commit
            // (those that closed since were written whole).
            for key in std::mem::take(&mut self.unwritten) {
                if let Some(open) = self.open.get_mut(&key).filter(|open| !open.written) {
                    intervals.push((open.element, open.start, None));
                    open.written = true;
                }
            }
        }
        if intervals.is_empty() {
            return Ok(());
        }
        intervals.sort_unstable();
        self.write(Change::Intervals { intervals })
    }

    /// Forgets every episode and closes the database (`epmem --init` of a memory database).
    pub fn reset(&mut self) {
        // (A file database opened before the setting changed keeps its episodes.)
        let _ = self.finish_file();
        self.database = None;
        self.clear_contents();
    }

    /// The failure of the database's writes or commits, if one failed (see
    /// [`Database::failure`]); it refuses writes until the memory connects anew.
    pub fn store_failure(&self) -> Option<(&StoreError, u32)> {
        self.database.as_ref().and_then(Database::failure)
    }

    /// Limits the open database to its size and `extra_pages` more (for tests of a full disk).
    pub fn limit_database_growth(&mut self, extra_pages: u64) -> Result<(), StoreError> {
        self.database.as_mut().map_or(Ok(()), |database| database.limit_growth(extra_pages))
    }

    /// Ends the decision's writes (and commits them, as the database's commit policy says).
    /// A file database is given the open intervals first, so that what it commits holds
    /// every episode recorded (see [`OpenElement::written`]).
    pub fn commit(&mut self) -> Result<(), StoreError> {
        let written = self.write_open_intervals(false);
        let Some(database) = self.database.as_mut() else { return written };
        let result = database.commit(false);
        self.journal.committed(database);
        written.and(result)
    }

    /// The database reads go to: the held copy after a failure, else the database itself.
    fn view(&self) -> Option<&Database> {
        self.journal.view(self.database.as_ref())
    }

    /// Writes to the database, and to the held copy after a failure. The first write that
    /// fails makes the held copy.
    fn write(&mut self, change: Change) -> Result<(), StoreError> {
        let Some(database) = self.database.as_mut() else { return Ok(()) };
        self.journal.write(database, change)
    }

    /// What a failed database holds, copied into an in-memory database (the journal's
    /// [`super::journal::CopyOf`]).
    fn copy_of(database: &Database) -> Result<Database, StoreError> {
        let snapshot = database.load_epmem()?;
        let mut held = Database::open(MemoryKind::Episodic, Location::Memory)?;
        held.lazy_commit = true;
        for (node, lti) in snapshot.node_ltis {
            held.epmem_add_node(node, Some(lti))?;
        }
        for element in snapshot.elements {
            held.epmem_add_element(
                element.element,
                element.parent,
                &element.attr,
                &element.target,
            )?;
            for (start, end) in element.intervals {
                held.epmem_put_interval(element.element, start, end)?;
            }
        }
        if let (Some(time), Some(next_node)) = (snapshot.time, snapshot.next_node) {
            held.epmem_set_counters(time, next_node)?;
        }
        Ok(held)
    }

    /// Calls `visit` with every constant the memory holds (for the symbol collector): those
    /// of the last episode's elements. The rest are in the database, as values.
    pub fn visit_symbols(&self, visit: &mut dyn FnMut(Symbol)) {
        let pending = self.pending.iter().map(|(key, ..)| key);
        for &(_, attr, target) in self.open.keys().chain(self.known.keys()).chain(pending) {
            visit(attr);
            if let Target::Constant(value) = target {
                visit(value);
            }
        }
        for &(_, attr) in self.children.keys() {
            visit(attr);
        }
    }

    /// Forgets the freed working-memory identifiers: they left working memory, so the next
    /// episode finds them gone, as it would have without their being freed.
    pub fn forget_identifiers(&mut self, freed: &[Symbol]) {
        for id in freed {
            if let Some((node, _)) = self.bindings.remove(id) {
                self.bound_nodes.remove(&node);
                // Its elements are no longer known to be an identifier's WMEs: the next
                // episode looks at the node's WMEs, or ends them all.
                if let Some(record) = self.nodes.get_mut(&node) {
                    record.stamp = 0;
                }
            }
        }
    }

    /// Forgets which working-memory identifiers are which nodes (after `init-soar`, when
    /// identifiers are made anew). Their intervals end with the last episode.
    pub fn forget_bindings(&mut self) -> Result<(), StoreError> {
        // The intervals that closed before come first in the database, as reads expect.
        let mut flushed = Ok(());
        if !self.pending.is_empty() {
            let mut intervals: Vec<(u64, u64, Option<u64>)> = self
                .pending
                .drain(..)
                .map(|(_, element, start, end)| (element, start, Some(end)))
                .collect();
            intervals.sort_unstable_by_key(|&(element, start, end)| (end, start, element));
            flushed = self.write(Change::Intervals { intervals });
        }
        self.bindings.clear();
        self.bound_nodes.clear();
        self.nodes.clear();
        self.unwritten.clear();
        self.sweep = false;
        let last = self.time - 1;
        let mut open: Vec<OpenElement> = self.open.drain().map(|(_, open)| open).collect();
        open.sort_unstable_by_key(|open| open.element);
        let mut finished = Vec::new();
        for open in open {
            if last < open.start {
                continue;
            }
            if open.written {
                self.write(Change::Close { element: open.element, start: open.start, end: last })?;
            } else {
                finished.push((open.element, open.start, Some(last)));
            }
        }
        if !finished.is_empty() {
            self.write(Change::Intervals { intervals: finished })?;
        }
        flushed
    }

    // -----------------------------------------------------------------------------------------
    // Recording
    // -----------------------------------------------------------------------------------------

    /// The element `(parent, attr, target)`: known, found in the database, or made (and
    /// added to `made`, which the episode writes in one go).
    fn element(
        &mut self,
        parent: u64,
        attr: Symbol,
        target: Target,
        constants: &ConstantTable,
        made: &mut Vec<(u64, u64, Stored, StoredTarget)>,
    ) -> Result<u64, StoreError> {
        let key = (parent, attr, target);
        if let Some(&element) = self.known.get(&key) {
            return Ok(element);
        }
        let stored_attr = to_stored(constants, attr);
        let stored = stored_target(constants, target);
        if !self.complete
            && let Some(view) = self.view()
            && let Some(element) = view.epmem_find_element(parent, &stored_attr, &stored)?
        {
            self.know(key, element)?;
            return Ok(element);
        }
        let element = self.next_element;
        self.next_element += 1;
        self.know(key, element)?;
        made.push((element, parent, stored_attr, stored));
        Ok(element)
    }

    /// Notes an element made or found; past [`MAX_KNOWN`] the map starts afresh and is no
    /// longer whole, so the database is given its index of elements by key (which a memory
    /// that knows every element goes without), made from the table in one go.
    fn know(&mut self, key: ElementKey, element: u64) -> Result<(), StoreError> {
        if self.known.len() >= self.known_limit {
            self.known.clear();
            self.children.clear();
            if self.complete {
                self.complete = false;
                self.write(Change::KeyIndex)?;
            }
        }
        self.known.insert(key, element);
        if self.complete
            && let (parent, attr, Target::Node(child)) = key
        {
            let children = self.children.entry((parent, attr)).or_default();
            if let Err(position) = children.binary_search(&child) {
                children.insert(position, child);
            }
        }
        Ok(())
    }

    /// Records the next episode from the top state's WMEs and returns its number. A write
    /// that fails does not stop the recording: the memory (with its held copy of the
    /// database, see [`EpisodicMemory::hold`]) records the whole episode, as the failure's
    /// message says, and the first failure is returned.
    ///
    /// `wmes` is the walk from the top state, breadth first; every WME is looked at (as if
    /// each identifier's WMEs had changed). [`EpisodicMemory::record_walk`] is told which did
    /// not.
    pub fn record(
        &mut self,
        root: Symbol,
        wmes: &[EpisodeWme],
        constants: &ConstantTable,
    ) -> Result<u64, StoreError> {
        // One group for each run of WMEs with the same parent, all of them looked at.
        let mut groups: Vec<WalkGroup> = Vec::new();
        for (index, wme) in wmes.iter().enumerate() {
            match groups.last_mut() {
                Some(group) if group.parent == wme.parent => group.end = index + 1,
                _ => groups.push(WalkGroup {
                    parent: wme.parent,
                    start: index,
                    end: index + 1,
                    unchanged: false,
                }),
            }
        }
        self.record_walk(root, wmes, &groups, constants)
    }

    /// Records the next episode from a walk of the top state and returns its number: `wmes`
    /// breadth first, in `groups`, one for each identifier the walk reached (in the order it
    /// reached them, the top state first; one with no WMEs too), each with its WMEs. A group
    /// marked unchanged, whose identifier still holds the node it held in the episode before,
    /// keeps its elements open without a look at its WMEs; the others are compared with the
    /// node's elements in the episode before. So an episode costs what changed, and one
    /// look at each identifier. Failures are as in [`EpisodicMemory::record`].
    pub fn record_walk(
        &mut self,
        root: Symbol,
        wmes: &[EpisodeWme],
        groups: &[WalkGroup],
        constants: &ConstantTable,
    ) -> Result<u64, StoreError> {
        if self.database.is_none() {
            self.connect()?;
        }
        let time = self.time;
        let result = self.record_groups(root, wmes, groups, constants);
        if self.time == time {
            // Stopped half-way: the next episode looks at everything.
            self.sweep = true;
        }
        result
    }

    fn record_groups(
        &mut self,
        root: Symbol,
        wmes: &[EpisodeWme],
        groups: &[WalkGroup],
        constants: &ConstantTable,
    ) -> Result<u64, StoreError> {
        let time = self.time;
        let sweep = self.sweep;
        // Identifiers that left the episode give up their nodes. Those it holds are the top
        // state, the groups' identifiers, and the identifiers among the WMEs looked at (an
        // unchanged group's identifiers have groups of their own).
        self.bindings.insert(root, (0, time));
        self.bound_nodes.insert(0, root);
        for group in groups {
            if let Some(binding) = self.bindings.get_mut(&group.parent) {
                binding.1 = time;
            }
            if group.unchanged && !sweep {
                continue;
            }
            for wme in &wmes[group.start..group.end] {
                if let WmValue::Identifier { id, .. } = wme.value
                    && let Some(binding) = self.bindings.get_mut(&id)
                {
                    binding.1 = time;
                }
            }
        }
        let gone: Vec<Symbol> = self
            .bindings
            .iter()
            .filter(|&(_, &(_, seen))| seen != time)
            .map(|(&symbol, _)| symbol)
            .collect();
        for symbol in gone {
            if let Some((node, _)) = self.bindings.remove(&symbol) {
                self.bound_nodes.remove(&node);
            }
        }
        // Nodes for new identifiers, and the elements of this episode: those of the last
        // episode stay open, the others open an interval. The elements the nodes had before
        // and may have lost are gathered in `ending`.
        let mut failure: Option<StoreError> = None;
        let mut made = Vec::new();
        let mut ending = std::mem::take(&mut self.ending);
        ending.clear();
        let mut misplaced = false;
        let lasting_open = self.database.as_ref().is_some_and(|database| {
            matches!(database.location(), Location::File(_)) && !database.lazy_commit
        });
        for group in groups {
            let Some(&(group_node, _)) = self.bindings.get(&group.parent) else { continue };
            if group.unchanged
                && !sweep
                && let Some(record) = self.nodes.get_mut(&group_node)
                && record.parent == group.parent
                && record.stamp + 1 == time
            {
                record.stamp = time;
                continue;
            }
            // The node's elements in the episode before may end (a second group of the node
            // in this episode adds to the first).
            let mut keys = match self.nodes.get_mut(&group_node) {
                Some(record) if record.stamp == time => std::mem::take(&mut record.keys),
                Some(record) => {
                    ending.append(&mut record.keys);
                    std::mem::take(&mut record.keys)
                }
                None => Vec::new(),
            };
            for wme in &wmes[group.start..group.end] {
                let Some(&(parent, _)) = self.bindings.get(&wme.parent) else { continue };
                let target = match wme.value {
                    WmValue::Constant(value) => Target::Constant(value),
                    WmValue::Identifier { id, lti } => {
                        let node = match self.bindings.get(&id) {
                            Some(&(node, _)) => node,
                            None => {
                                let node = self.take_node(parent, wme.attr, constants)?;
                                self.bindings.insert(id, (node, time));
                                self.bound_nodes.insert(node, id);
                                if let Some(lti) = lti
                                    && self.node_lti(node)? != Some(lti)
                                    && let Err(error) =
                                        self.write(Change::Node { node, lti: Some(lti) })
                                {
                                    failure.get_or_insert(error);
                                }
                                node
                            }
                        };
                        Target::Node(node)
                    }
                };
                let key = (parent, wme.attr, target);
                if parent == group_node {
                    keys.push(key);
                } else {
                    // A WME of another identifier than the group's (a caller's mistake): its
                    // element is in no node's list, so the next episode looks at everything.
                    misplaced = true;
                }
                if let Some(open) = self.open.get_mut(&key) {
                    open.stamp = time;
                    continue;
                }
                let element = self.element(parent, wme.attr, target, constants, &mut made)?;
                let open = OpenElement { element, start: time, stamp: time, written: false };
                self.open.insert(key, open);
                if lasting_open {
                    self.unwritten.push(key);
                }
            }
            let record = NodeElements { parent: group.parent, keys, stamp: time };
            self.nodes.insert(group_node, record);
        }
        // The nodes not in this episode lose every element.
        self.nodes.retain(|_, record| {
            if record.stamp == time {
                return true;
            }
            ending.append(&mut record.keys);
            false
        });
        // The intervals that ended with the episode before: updated if the database holds
        // them open, else written whole.
        let mut closed: Vec<(u64, u64)> = Vec::new();
        let mut finished: Vec<(u64, u64, Option<u64>)> = Vec::new();
        let end = time - 1;
        let deferred = self.database.as_ref().is_some_and(|d| d.location() == &Location::Memory);
        let pending = &mut self.pending;
        let mut finish = |key: &ElementKey, open: OpenElement| {
            if open.written {
                closed.push((open.element, open.start));
            } else if deferred {
                pending.push((*key, open.element, open.start, end));
            } else {
                finished.push((open.element, open.start, Some(end)));
            }
        };
        if sweep {
            self.open.retain(|key, open| {
                let present = open.stamp == time;
                if !present {
                    finish(key, *open);
                }
                present
            });
        } else {
            for key in ending.drain(..) {
                if self.open.get(&key).is_some_and(|open| open.stamp != time)
                    && let Some(open) = self.open.remove(&key)
                {
                    finish(&key, open);
                }
            }
        }
        self.ending = ending;
        if self.pending.len() >= PENDING_INTERVALS {
            let due =
                self.pending.drain(..).map(|(_, element, start, end)| (element, start, Some(end)));
            finished.extend(due);
        }
        closed.sort_unstable();
        // In the order of the index by end, so that the statements add them to it one after
        // the other.
        finished.sort_unstable_by_key(|&(element, start, end)| (end, start, element));
        // A write that fails does not stop the recording (see above).
        if !made.is_empty()
            && let Err(error) = self.write(Change::Elements { elements: made })
        {
            failure.get_or_insert(error);
        }
        if !finished.is_empty()
            && let Err(error) = self.write(Change::Intervals { intervals: finished })
        {
            failure.get_or_insert(error);
        }
        self.sweep = misplaced;
        self.time = time + 1;
        let (time_after, next_node) = (self.time, self.next_node);
        let written =
            self.write(Change::Episode { episode: time, closed, time: time_after, next_node });
        match failure {
            Some(error) => Err(error),
            None => written.map(|()| time),
        }
    }

    /// A node for a new identifier at (parent, attribute): one an identifier that left held
    /// there (the smallest free one), or the next number.
    fn take_node(
        &mut self,
        parent: u64,
        attr: Symbol,
        constants: &ConstantTable,
    ) -> Result<u64, StoreError> {
        let bound = &self.bound_nodes;
        if self.complete {
            let children = self.children.get(&(parent, attr)).map_or(&[][..], Vec::as_slice);
            if let Some(&node) = children.iter().find(|&node| !bound.contains_key(node)) {
                return Ok(node);
            }
        } else if let Some(view) = self.view() {
            let attr = to_stored(constants, attr);
            if let Some(node) = view.epmem_free_child(parent, &attr, |n| bound.contains_key(&n))? {
                return Ok(node);
            }
        }
        let node = self.next_node;
        self.next_node += 1;
        Ok(node)
    }

    fn node_lti(&self, node: u64) -> Result<Option<u64>, StoreError> {
        self.view().map_or(Ok(None), |view| view.epmem_node_lti(node))
    }

    // -----------------------------------------------------------------------------------------
    // Episodes
    // -----------------------------------------------------------------------------------------

    /// The elements of an episode reached from the top state, breadth first, in the order
    /// the database gives them (element order).
    fn reached(
        &self,
        episode: u64,
        constants: &ConstantTable,
    ) -> Result<Vec<PresentElement>, StoreError> {
        let Some(view) = self.view() else { return Ok(Vec::new()) };
        if !self.is_valid_episode(episode) {
            return Ok(Vec::new());
        }
        let present = self.present(view, episode, constants)?;
        let mut by_parent: FxHashMap<u64, Vec<usize>> = FxHashMap::default();
        for (index, element) in present.iter().enumerate() {
            by_parent.entry(element.parent).or_default().push(index);
        }
        let mut visited: FxHashSet<u64> = FxHashSet::from_iter([0]);
        let mut queue = VecDeque::from([0u64]);
        let mut reached: Vec<usize> = Vec::new();
        while let Some(node) = queue.pop_front() {
            for &index in by_parent.get(&node).map_or(&[][..], Vec::as_slice) {
                reached.push(index);
                if let StoredTarget::Node(child) = present[index].target
                    && visited.insert(child)
                {
                    queue.push_back(child);
                }
            }
        }
        reached.sort_unstable();
        let mut present: Vec<Option<PresentElement>> = present.into_iter().map(Some).collect();
        Ok(reached.into_iter().filter_map(|index| present[index].take()).collect())
    }

    /// Every element of episode `episode`, in element order: those the database holds, the
    /// open ones it is not given yet (see [`OpenElement::written`]), and the closed ones it
    /// is not given yet (see [`EpisodicMemory::pending`]).
    fn present(
        &self,
        view: &Database,
        episode: u64,
        constants: &ConstantTable,
    ) -> Result<Vec<PresentElement>, StoreError> {
        let mut present = view.epmem_present(episode)?;
        let before = present.len();
        for (&(parent, attr, target), open) in &self.open {
            if open.written || open.start > episode {
                continue;
            }
            let lti = match target {
                Target::Node(child) => view.epmem_node_lti(child)?,
                Target::Constant(_) => None,
            };
            present.push(PresentElement {
                element: open.element,
                parent,
                attr: to_stored(constants, attr),
                target: stored_target(constants, target),
                lti,
                start: open.start,
                end: None,
            });
        }
        for &((parent, attr, target), element, start, end) in &self.pending {
            if start > episode || end < episode {
                continue;
            }
            let lti = match target {
                Target::Node(child) => view.epmem_node_lti(child)?,
                Target::Constant(_) => None,
            };
            present.push(PresentElement {
                element,
                parent,
                attr: to_stored(constants, attr),
                target: stored_target(constants, target),
                lti,
                start,
                end: Some(end),
            });
        }
        if present.len() > before {
            present.sort_by_key(|element| element.element);
        }
        Ok(present)
    }

    /// The start of each open interval the database is not given yet, by element.
    fn unwritten_starts(&self) -> FxHashMap<u64, u64> {
        self.open
            .values()
            .filter(|open| !open.written)
            .map(|open| (open.element, open.start))
            .collect()
    }

    /// The contents of an episode. The constants it holds are interned in `constants` as
    /// collectable (working memory keeps those it is given).
    pub fn episode(
        &self,
        episode: u64,
        constants: &mut ConstantTable,
    ) -> Result<EpisodeContents, StoreError> {
        let mut contents = EpisodeContents::default();
        let mut edges: Vec<(u64, u64, u64, Symbol)> = Vec::new();
        for element in self.reached(episode, constants)? {
            let attr = intern(constants, &element.attr);
            match element.target {
                StoredTarget::Node(child) => {
                    edges.push((element.parent, child, element.element, attr));
                    if let Some(lti) = element.lti {
                        contents.ltis.insert(child, lti);
                    }
                }
                StoredTarget::Constant(value) => {
                    let value = intern(constants, &value);
                    contents.constants.push((element.parent, attr, value));
                }
            }
        }
        // Constants come in element order; order them by parent, then element.
        contents.constants.sort_by_key(|&(parent, _, _)| parent);
        edges.sort_unstable_by_key(|&(parent, child, element, _)| (parent, child, element));
        contents.edges =
            edges.into_iter().map(|(parent, child, _, attr)| (parent, attr, child)).collect();
        Ok(contents)
    }

    /// `epmem --print N`: a header, then one line per node with something under it. The text
    /// comes from the database's values, and for the open intervals the database is not
    /// given yet, from `constants` (the table the episodes were recorded with).
    pub fn print_episode(&self, episode: u64, constants: &ConstantTable) -> String {
        if !self.is_valid_episode(episode) {
            return String::new();
        }
        let reached = match self.reached(episode, constants) {
            Ok(reached) => reached,
            Err(error) => return format!("{error}\n"),
        };
        let mut out = String::new();
        let title = format!("Episode {episode}");
        let bar = "=".repeat(40);
        let left = 40usize.saturating_sub(title.len()) / 2;
        let right = 40usize.saturating_sub(title.len() + left);
        let _ = writeln!(out, "{bar}\n{}{title}{}\n{bar}", " ".repeat(left), " ".repeat(right));
        let mut nodes: BTreeMap<u64, BTreeMap<String, Vec<(u64, String)>>> = BTreeMap::new();
        for element in &reached {
            let value = match &element.target {
                StoredTarget::Node(child) => match element.lti {
                    Some(lti) => format!("@{lti}"),
                    None => format!("<id{child}>"),
                },
                StoredTarget::Constant(value) => stored_text(value),
            };
            nodes
                .entry(element.parent)
                .or_default()
                .entry(stored_text(&element.attr))
                .or_default()
                .push((element.element, value));
        }
        for (node, attrs) in nodes {
            let _ = write!(out, "(<id{node}>");
            for (attr, mut values) in attrs {
                values.sort_by_key(|&(element, _)| element);
                let _ = write!(out, " ^{attr}");
                for (_, value) in values {
                    let _ = write!(out, " {value}");
                }
            }
            out.push_str(")\n");
        }
        out
    }

    // -----------------------------------------------------------------------------------------
    // Queries
    // -----------------------------------------------------------------------------------------

    /// The edges `(parent, attr, child)` in the order they were made: (element, child node,
    /// the child's long-term identifier). A memory that knows every element finds them in its
    /// maps (the database has no index of elements by key then).
    fn edges(
        &self,
        view: &Database,
        parent: u64,
        attr: Symbol,
        stored_attr: &Stored,
    ) -> Result<Vec<(u64, u64, Option<u64>)>, StoreError> {
        if !self.complete {
            return view.epmem_edges(parent, stored_attr);
        }
        let mut edges = Vec::new();
        for &child in self.children.get(&(parent, attr)).map_or(&[][..], Vec::as_slice) {
            if let Some(&element) = self.known.get(&(parent, attr, Target::Node(child))) {
                edges.push((element, child, view.epmem_node_lti(child)?));
            }
        }
        edges.sort_unstable();
        Ok(edges)
    }

    /// The element `(parent, attr, value)` of a constant, if there is one (from the maps of a
    /// memory that knows every element, as [`EpisodicMemory::edges`]).
    fn constant_element(
        &self,
        view: &Database,
        parent: u64,
        (attr, value): (Symbol, Symbol),
        (stored_attr, stored_value): (&Stored, &Stored),
    ) -> Result<Option<u64>, StoreError> {
        if !self.complete {
            let target = StoredTarget::Constant(stored_value.clone());
            return view.epmem_find_element(parent, stored_attr, &target);
        }
        Ok(self.known.get(&(parent, attr, Target::Constant(value))).copied())
    }

    /// Every way of reaching each cue identifier: (node, the elements on the way).
    fn paths(
        &self,
        view: &Database,
        cue: &Cue,
        literals: &[StoredLiteral],
    ) -> Result<Vec<Vec<Reach>>, StoreError> {
        let mut paths: Vec<Vec<Reach>> = vec![Vec::new(); cue.id_count];
        let mut reached = vec![false; cue.id_count];
        let mut queue = VecDeque::new();
        for &root in &cue.roots {
            if root < cue.id_count && !reached[root] {
                reached[root] = true;
                paths[root] = vec![(0, Vec::new())];
                queue.push_back(root);
            }
        }
        while let Some(id) = queue.pop_front() {
            for (literal, cue_literal) in
                literals.iter().zip(&cue.literals).filter(|(l, _)| l.parent == id)
            {
                let StoredCueTarget::Id(child) = literal.target else { continue };
                if child >= cue.id_count || reached[child] {
                    continue;
                }
                reached[child] = true;
                let mut list = Vec::new();
                'parents: for (node, path) in &paths[id] {
                    for (element, target, _) in
                        self.edges(view, *node, cue_literal.attr, &literal.attr)?
                    {
                        let mut extended = path.clone();
                        extended.push(element);
                        list.push((target, extended));
                        if list.len() >= MAX_PATHS {
                            break 'parents;
                        }
                    }
                }
                paths[child] = list;
                queue.push_back(child);
            }
        }
        Ok(paths)
    }

    /// The leaves of a cue with the element paths that satisfy each.
    fn leaves(
        &self,
        view: &Database,
        cue: &Cue,
        literals: &[StoredLiteral],
    ) -> Result<Vec<Leaf>, StoreError> {
        let paths = self.paths(view, cue, literals)?;
        let has_children: Vec<bool> = (0..cue.id_count)
            .map(|id| literals.iter().any(|literal| literal.parent == id))
            .collect();
        let mut leaves = Vec::new();
        for (literal, cue_literal) in literals.iter().zip(&cue.literals) {
            let leaf = match literal.target {
                StoredCueTarget::Id(child) => child < cue.id_count && !has_children[child],
                StoredCueTarget::Constant(_) | StoredCueTarget::Lti(_) => true,
            };
            if !leaf || literal.parent >= cue.id_count {
                continue;
            }
            let mut satisfying: Vec<Vec<u64>> = Vec::new();
            for (node, path) in &paths[literal.parent] {
                match &literal.target {
                    StoredCueTarget::Constant(value) => {
                        let CueTarget::Constant(symbol) = cue_literal.target else { continue };
                        if let Some(element) = self.constant_element(
                            view,
                            *node,
                            (cue_literal.attr, symbol),
                            (&literal.attr, value),
                        )? {
                            let mut full = path.clone();
                            full.push(element);
                            satisfying.push(full);
                        }
                    }
                    StoredCueTarget::Lti(_) | StoredCueTarget::Id(_) => {
                        for (element, _, lti) in
                            self.edges(view, *node, cue_literal.attr, &literal.attr)?
                        {
                            let matches = match literal.target {
                                StoredCueTarget::Lti(wanted) => lti == Some(wanted),
                                _ => true,
                            };
                            if matches {
                                let mut full = path.clone();
                                full.push(element);
                                satisfying.push(full);
                            }
                        }
                    }
                }
                if satisfying.len() >= MAX_PATHS {
                    break;
                }
            }
            leaves.push((literal.negative, satisfying));
        }
        Ok(leaves)
    }

    /// Finds the best episode for a cue. The cue's constants are looked up in the database as
    /// `constants` names them (the table the episodes were recorded with, which also names
    /// the open intervals the database is not given yet).
    pub fn query(
        &self,
        cue: &Cue,
        bounds: &Bounds,
        constants: &ConstantTable,
    ) -> Result<Option<QueryMatch>, StoreError> {
        let Some(view) = self.view() else { return Ok(None) };
        let literals: Vec<StoredLiteral> =
            cue.literals.iter().map(|literal| stored_literal(constants, literal)).collect();
        let leaves = self.leaves(view, cue, &literals)?;
        let positive_count = leaves.iter().filter(|(negative, _)| !negative).count();
        let cue_size = leaves.len();
        if positive_count == 0 || self.time <= 1 {
            return Ok(None);
        }
        // The intervals of the elements on the cue's paths, read newest first as the search
        // walks back (one timeline an element; a path names elements by timeline).
        let mut timelines: Vec<Timeline> = Vec::new();
        let mut timeline_of: FxHashMap<u64, usize> = FxHashMap::default();
        let unwritten = self.unwritten_starts();
        let mut pending: FxHashMap<u64, Vec<(u64, u64)>> = FxHashMap::default();
        for &(_, element, start, end) in self.pending.iter().rev() {
            pending.entry(element).or_default().push((start, end));
        }
        let leaves: Vec<(bool, Vec<Vec<usize>>)> = leaves
            .into_iter()
            .map(|(negative, paths)| {
                let paths = paths
                    .into_iter()
                    .map(|path| {
                        path.into_iter()
                            .map(|element| {
                                *timeline_of.entry(element).or_insert_with(|| {
                                    let open = unwritten.get(&element).copied();
                                    let closed = pending.remove(&element).unwrap_or_default();
                                    timelines.push(Timeline::new(element, open, closed));
                                    timelines.len() - 1
                                })
                            })
                            .collect()
                    })
                    .collect();
                (negative, paths)
            })
            .collect();
        let perfect_score = positive_count as f64;
        let mut high = self.time - 1;
        if let Some(before) = bounds.before {
            high = high.min(before.saturating_sub(1));
        }
        let low = bounds.after.map_or(1, |after| after.saturating_add(1)).max(1);
        let prohibited: FxHashSet<u64> = bounds.prohibit.iter().copied().collect();
        let mut best: Option<QueryMatch> = None;
        // Stretches of episodes in which nothing on the cue's paths changes, newest first: a
        // stretch begins at the latest start or end (plus one) of an interval at or before
        // its top, or at episode 1.
        while high >= low {
            let mut floor = 1;
            for timeline in &mut timelines {
                if let Some((start, end)) = timeline.latest(view, high)? {
                    let begins = if end != OPEN && end < high { end + 1 } else { start };
                    floor = floor.max(begins);
                }
            }
            let region_low = floor.max(low);
            let mut candidate = high;
            while candidate >= region_low && prohibited.contains(&candidate) {
                candidate -= 1;
            }
            high = floor.saturating_sub(1);
            if candidate < region_low {
                continue;
            }
            let mut present = Vec::with_capacity(timelines.len());
            for timeline in &mut timelines {
                present.push(timeline.contains(view, candidate)?);
            }
            let satisfied = |paths: &Vec<Vec<usize>>| {
                paths.iter().any(|path| path.iter().all(|&timeline| present[timeline]))
            };
            let mut score = 0.0;
            let mut cardinality: i64 = 0;
            let mut any = false;
            for (negative, paths) in &leaves {
                if satisfied(paths) {
                    any = true;
                    if *negative {
                        score -= 1.0;
                        cardinality -= 1;
                    } else {
                        score += 1.0;
                        cardinality += 1;
                    }
                }
            }
            // Tern has no working-memory activation: every leaf's activation counts as 1, so
            // balance * cardinality + (1 - balance) * activation is the cardinality.
            let balance = self.settings.balance;
            let score = balance * score + (1.0 - balance) * score;
            if !any || score <= 0.0 {
                continue;
            }
            let perfect = cardinality == positive_count as i64;
            let mut graph_match = None;
            let mut mapping = Vec::new();
            if self.settings.graph_match {
                graph_match = Some(false);
                if perfect
                    && let Some(found) =
                        self.graph_match(view, cue, &literals, candidate, constants)?
                {
                    graph_match = Some(true);
                    mapping = found;
                }
            }
            let better = match &best {
                None => true,
                Some(current) => {
                    score > current.score
                        || (score == current.score
                            && graph_match == Some(true)
                            && current.graph_match != Some(true))
                }
            };
            if better {
                best = Some(QueryMatch {
                    episode: candidate,
                    score,
                    normalized_score: score / perfect_score,
                    cardinality,
                    cue_size,
                    graph_match,
                    mapping,
                });
            }
            if perfect && graph_match != Some(false) {
                break;
            }
        }
        Ok(best)
    }

    /// Maps the positive cue's identifiers onto nodes of an episode so that every positive
    /// literal holds at once; each cue identifier gets its own node.
    fn graph_match(
        &self,
        view: &Database,
        cue: &Cue,
        literals: &[StoredLiteral],
        episode: u64,
        constants: &ConstantTable,
    ) -> Result<Option<Vec<(usize, u64)>>, StoreError> {
        let literals: Vec<StoredLiteral> =
            literals.iter().filter(|l| !l.negative).cloned().collect();
        let mut order: Vec<usize> = Vec::new();
        let mut queue: VecDeque<usize> = cue.roots.iter().copied().collect();
        let mut seen: FxHashSet<usize> = cue.roots.iter().copied().collect();
        while let Some(id) = queue.pop_front() {
            for literal in literals.iter().filter(|l| l.parent == id) {
                if let StoredCueTarget::Id(child) = literal.target
                    && seen.insert(child)
                {
                    order.push(child);
                    queue.push_back(child);
                }
            }
        }
        // The episode's elements by parent; candidates for a cue identifier in the order
        // their intervals end (the open ones last), then by element.
        let mut present = self.present(view, episode, constants)?;
        present.sort_by_key(|e| (e.end.unwrap_or(OPEN), e.start, e.element));
        let mut by_parent: FxHashMap<u64, Vec<PresentElement>> = FxHashMap::default();
        for element in present {
            by_parent.entry(element.parent).or_default().push(element);
        }
        let mut search = GraphSearch {
            by_parent,
            order,
            literals,
            mapping: cue.roots.iter().map(|&root| (root, 0)).collect(),
            used: FxHashSet::default(),
            budget: 100_000,
        };
        if !search.search(0) {
            return Ok(None);
        }
        Ok(Some(search.order.iter().map(|&id| (id, search.mapping[&id])).collect()))
    }
}

/// One element's intervals as a query reads them: newest first, a page at a time, as far
/// back as the search has gone.
#[derive(Debug)]
struct Timeline {
    element: u64,
    /// (start, end) newest first; `end` is [`OPEN`] for an open interval.
    loaded: Vec<(u64, u64)>,
    /// Whether every interval is loaded.
    complete: bool,
}

impl Timeline {
    /// An element's timeline; `open` is the start of its open interval when the database is
    /// not given it yet, and `closed` the intervals that closed and that it is not given yet,
    /// newest first. Those are the newest, so the pages read from the database come after.
    fn new(element: u64, open: Option<u64>, closed: Vec<(u64, u64)>) -> Timeline {
        let mut loaded = open.map(|start| vec![(start, OPEN)]).unwrap_or_default();
        loaded.extend(closed);
        Timeline { element, loaded, complete: false }
    }

    /// The interval that began last at or before episode `time`, if any. The search asks for
    /// ever earlier episodes, so the pages read are the ones it needs.
    fn latest(&mut self, view: &Database, time: u64) -> Result<Option<(u64, u64)>, StoreError> {
        while !self.complete && self.loaded.last().is_none_or(|&(start, _)| start > time) {
            let before = self.loaded.last().map_or(u64::MAX, |&(start, _)| start);
            let page = view.epmem_intervals_before(self.element, before)?;
            self.complete = page.len() < EPMEM_INTERVAL_PAGE;
            self.loaded.extend(page.into_iter().map(|(start, end)| (start, end.unwrap_or(OPEN))));
        }
        let position = self.loaded.partition_point(|&(start, _)| start > time);
        Ok(self.loaded.get(position).copied())
    }

    /// Whether one of the intervals contains episode `time`.
    fn contains(&mut self, view: &Database, time: u64) -> Result<bool, StoreError> {
        Ok(self.latest(view, time)?.is_some_and(|(_, end)| end >= time))
    }
}

fn stored_target(constants: &ConstantTable, target: Target) -> StoredTarget {
    match target {
        Target::Node(node) => StoredTarget::Node(node),
        Target::Constant(value) => StoredTarget::Constant(to_stored(constants, value)),
    }
}

fn stored_literal(constants: &ConstantTable, literal: &CueLiteral) -> StoredLiteral {
    StoredLiteral {
        parent: literal.parent,
        attr: to_stored(constants, literal.attr),
        target: match literal.target {
            CueTarget::Constant(value) => StoredCueTarget::Constant(to_stored(constants, value)),
            CueTarget::Lti(lti) => StoredCueTarget::Lti(lti),
            CueTarget::Id(id) => StoredCueTarget::Id(id),
        },
        negative: literal.negative,
    }
}

/// A stored constant as a symbol of this agent, collectable once nothing holds it.
fn intern(constants: &mut ConstantTable, stored: &Stored) -> Symbol {
    let mut transient = constants.transient();
    match stored {
        Stored::Str(text) => transient.symbol(text),
        Stored::Int(value) => transient.integer(*value),
        Stored::Float(value) => transient.float(*value),
        Stored::Lti(number) => transient.integer(i64::try_from(*number).unwrap_or(i64::MAX)),
    }
}

/// A backtracking search for a graph match over one episode's elements.
struct GraphSearch {
    by_parent: FxHashMap<u64, Vec<PresentElement>>,
    /// The cue identifiers to map, breadth first from the roots.
    order: Vec<usize>,
    literals: Vec<StoredLiteral>,
    mapping: FxHashMap<usize, u64>,
    used: FxHashSet<u64>,
    /// Steps left before the search gives up (a pathological cue fails instead of hanging).
    budget: u32,
}

impl GraphSearch {
    /// The episode's elements under `parent` with attribute `attr`.
    fn under<'a>(
        &'a self,
        parent: u64,
        attr: &'a Stored,
    ) -> impl Iterator<Item = &'a PresentElement> {
        self.by_parent
            .get(&parent)
            .map_or(&[][..], Vec::as_slice)
            .iter()
            .filter(move |element| same_stored(&element.attr, attr))
    }

    /// Whether a literal holds under the mapping; `None` while an end is unmapped.
    fn holds(&self, literal: &StoredLiteral) -> Option<bool> {
        let parent = *self.mapping.get(&literal.parent)?;
        let mut under = self.under(parent, &literal.attr);
        Some(match &literal.target {
            StoredCueTarget::Constant(value) => under.any(|element| {
                matches!(&element.target, StoredTarget::Constant(stored) if same_stored(stored, value))
            }),
            StoredCueTarget::Lti(lti) => under.any(|element| {
                matches!(element.target, StoredTarget::Node(_)) && element.lti == Some(*lti)
            }),
            StoredCueTarget::Id(child) => {
                let child = *self.mapping.get(child)?;
                under.any(|element| element.target == StoredTarget::Node(child))
            }
        })
    }

    fn search(&mut self, position: usize) -> bool {
        if self.budget == 0 {
            return false;
        }
        self.budget -= 1;
        let Some(&id) = self.order.get(position) else {
            return self.literals.iter().all(|l| self.holds(l) == Some(true));
        };
        let Some(first) =
            self.literals.iter().find(|l| matches!(l.target, StoredCueTarget::Id(i) if i == id))
        else {
            return false;
        };
        let Some(&parent) = self.mapping.get(&first.parent) else { return false };
        let candidates: Vec<u64> = self
            .under(parent, &first.attr)
            .filter_map(|element| match element.target {
                StoredTarget::Node(node) => Some(node),
                StoredTarget::Constant(_) => None,
            })
            .collect();
        for node in candidates {
            if self.used.contains(&node) {
                continue;
            }
            self.mapping.insert(id, node);
            self.used.insert(node);
            let consistent = self.literals.iter().all(|l| self.holds(l) != Some(false));
            if consistent && self.search(position + 1) {
                return true;
            }
            self.mapping.remove(&id);
            self.used.remove(&node);
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Records `episodes` episodes of a counter (a new element each) and a thing whose colour
    /// changes every third episode into each memory.
    fn record_counter(memories: &mut [&mut EpisodicMemory], constants: &mut ConstantTable) {
        let (root, thing) = (Symbol::identifier(0), Symbol::identifier(1));
        let [count, object, colour] = ["count", "thing", "colour"].map(|t| constants.symbol(t));
        let colours = ["red", "green", "blue"].map(|c| constants.symbol(c));
        for episode in 1..=40i64 {
            let value = constants.integer(episode);
            let wmes = [
                EpisodeWme { parent: root, attr: count, value: WmValue::Constant(value) },
                EpisodeWme {
                    parent: root,
                    attr: object,
                    value: WmValue::Identifier { id: thing, lti: None },
                },
                EpisodeWme {
                    parent: thing,
                    attr: colour,
                    value: WmValue::Constant(colours[(episode / 3) as usize % 3]),
                },
            ];
            for memory in memories.iter_mut() {
                memory.record(root, &wmes, constants).unwrap();
                memory.commit().unwrap();
            }
        }
    }

    fn has_key_index(memory: &EpisodicMemory) -> bool {
        memory.database.as_ref().unwrap().epmem_has_key_index().unwrap()
    }

    #[test]
    fn a_memory_that_knows_every_element_goes_without_the_index_until_its_map_fills() {
        let mut constants = ConstantTable::new();
        let mut whole = EpisodicMemory::new();
        whole.connect().unwrap();
        let mut filled = EpisodicMemory::new();
        filled.connect().unwrap();
        filled.known_limit = 8;
        record_counter(&mut [&mut whole, &mut filled], &mut constants);
        assert!(whole.complete && !has_key_index(&whole));
        assert!(!filled.complete && has_key_index(&filled));
        // Both give the same episodes and answer queries alike: the one from its maps, the
        // other from the index (made when its map filled, with the elements made before).
        for episode in 1..=40 {
            let printed = whole.print_episode(episode, &constants);
            assert!(printed.contains(&format!("^count {episode}")), "{printed}");
            assert_eq!(printed, filled.print_episode(episode, &constants));
        }
        let [count, object, colour, green] =
            ["count", "thing", "colour", "green"].map(|t| constants.symbol(t));
        let literal = |parent, attr, target| CueLiteral { parent, attr, target, negative: false };
        let cues = [
            (vec![literal(0, count, CueTarget::Constant(constants.integer(5)))], 5),
            (
                vec![
                    literal(0, object, CueTarget::Id(1)),
                    literal(1, colour, CueTarget::Constant(green)),
                    literal(0, count, CueTarget::Constant(constants.integer(4))),
                ],
                4,
            ),
            (
                vec![
                    literal(0, object, CueTarget::Id(1)),
                    literal(1, colour, CueTarget::Constant(green)),
                ],
                40,
            ),
        ];
        for (literals, episode) in cues {
            let id_count = if literals.len() > 1 { 2 } else { 1 };
            let cue = Cue { id_count, roots: vec![0], literals };
            let found = whole.query(&cue, &Bounds::default(), &constants).unwrap().unwrap();
            assert_eq!(found.episode, episode, "{cue:?}");
            assert_eq!(found.graph_match, Some(true));
            let other = filled.query(&cue, &Bounds::default(), &constants).unwrap().unwrap();
            assert_eq!(other, found);
        }
    }

    #[test]
    fn a_file_recorded_without_the_index_is_given_it_before_it_closes() {
        let path = std::env::temp_dir().join(format!("tern-{}-epmem-index.db", std::process::id()));
        Database::remove_files(&path);
        let mut memory = EpisodicMemory::new();
        memory.settings.database = DatabaseChoice::File;
        memory.settings.path = path.display().to_string();
        memory.connect().unwrap();
        let mut constants = ConstantTable::new();
        record_counter(&mut [&mut memory], &mut constants);
        assert!(!has_key_index(&memory));
        memory.finish_file().unwrap();
        assert!(has_key_index(&memory));
        memory.disconnect().unwrap();
        // Reopened, the memory no longer knows every element and reads them through the index.
        memory.connect().unwrap();
        assert!(!memory.complete && has_key_index(&memory));
        assert_eq!(memory.time(), 41);
        drop(memory);
        Database::remove_files(&path);
    }
}
