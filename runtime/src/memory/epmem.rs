//! Episodic memory: episodes of the top state's working memory, stored as intervals, and
//! cue-based queries over them.
//!
//! An episode is a graph of *nodes* (identifiers; the top state is node 0) and *elements*:
//! an edge `(parent node, attribute, child node)` or a constant `(parent node, attribute,
//! value)`. Each element keeps the intervals of episodes it was in, so an element that stays
//! in working memory costs nothing per episode: recording touches only what changed (and walks
//! the top state to find out what did).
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

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write;

use rustc_hash::{FxHashMap, FxHashSet};
use tern_compiler::symbols::{ConstantTable, Symbol};

use super::smem::DatabaseChoice;
use super::store::{Database, Location, MemoryKind, StoreError, StoredTarget};
use super::{from_stored, to_stored};

/// An interval's end while it is still open.
const OPEN: u64 = u64::MAX;

/// What an element leads to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Target {
    Node(u64),
    Constant(Symbol),
}

#[derive(Debug, Clone)]
struct Element {
    parent: u64,
    attr: Symbol,
    target: Target,
    /// (start, end) in time order; `end` is [`OPEN`] for the current interval.
    intervals: Vec<(u64, u64)>,
    /// The last episode it was seen in while recording.
    stamp: u64,
}

impl Element {
    fn is_open(&self) -> bool {
        self.intervals.last().is_some_and(|&(_, end)| end == OPEN)
    }

    fn contains(&self, time: u64) -> bool {
        let position = self.intervals.partition_point(|&(start, _)| start <= time);
        position > 0 && self.intervals[position - 1].1 >= time
    }
}

/// The elements with one parent and attribute, with what a lookup by episode needs.
#[derive(Debug, Clone, Default)]
struct Group {
    elements: Vec<u32>,
    /// Closed intervals in the order they closed, which is the order of their ends.
    closed: Vec<(u64, u64, u32)>,
    /// The longest closed interval, minus one.
    max_length: u64,
    open: Vec<u32>,
}

impl Group {
    /// The elements of this group in episode `time`.
    fn at(&self, time: u64, elements: &[Element], out: &mut Vec<u32>) {
        let first = self.closed.partition_point(|&(_, end, _)| end < time);
        let limit = time.saturating_add(self.max_length);
        for &(start, end, element) in &self.closed[first..] {
            if end > limit {
                break;
            }
            if start <= time {
                out.push(element);
            }
        }
        for &element in &self.open {
            if elements[element as usize].intervals.last().is_some_and(|&(start, _)| start <= time)
            {
                out.push(element);
            }
        }
    }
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

/// Episodic memory.
#[derive(Debug)]
pub struct EpisodicMemory {
    pub settings: EpmemSettings,
    pub stats: EpmemStats,
    /// The next episode's number ("time"); episodes are 1 to `time - 1`.
    time: u64,
    next_node: u64,
    elements: Vec<Element>,
    by_key: FxHashMap<(u64, Symbol, Target), u32>,
    groups: FxHashMap<(u64, Symbol), Group>,
    /// The attributes under each node, in the order first met.
    attrs_of: FxHashMap<u64, Vec<Symbol>>,
    node_lti: FxHashMap<u64, u64>,
    open: Vec<u32>,
    /// Working-memory identifiers and their nodes, with the episode they were last seen in.
    bindings: FxHashMap<Symbol, (u64, u64)>,
    bound_nodes: FxHashMap<u64, Symbol>,
    /// Nodes that once hung at (parent, attribute) and may be taken over.
    pools: FxHashMap<(u64, Symbol), BTreeSet<u64>>,
    database: Option<Database>,
    /// The newest output-link time tag seen by the `output` trigger.
    pub last_output_timetag: u64,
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
            elements: Vec::new(),
            by_key: FxHashMap::default(),
            groups: FxHashMap::default(),
            attrs_of: FxHashMap::default(),
            node_lti: FxHashMap::default(),
            open: Vec::new(),
            bindings: FxHashMap::default(),
            bound_nodes: FxHashMap::default(),
            pools: FxHashMap::default(),
            database: None,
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

    pub fn element_count(&self) -> usize {
        self.elements.len()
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

    fn clear_contents(&mut self) {
        let settings = std::mem::take(&mut self.settings);
        *self = EpisodicMemory { settings, ..EpisodicMemory::new() };
    }

    /// Opens the database the settings name, if none is open, and loads its episodes. Intervals
    /// left open by an earlier run end with its last episode.
    pub fn connect(&mut self, constants: &mut ConstantTable) -> Result<(), StoreError> {
        if self.database.is_some() {
            return Ok(());
        }
        let mut database = Database::open(MemoryKind::Episodic, self.wanted_location())?;
        database.lazy_commit = self.settings.lazy_commit;
        if !self.settings.append {
            database.epmem_clear()?;
            database.commit(true)?;
        }
        let snapshot = database.load_epmem()?;
        let stats = self.stats;
        self.clear_contents();
        self.stats = stats;
        self.time = snapshot.time.unwrap_or(1);
        self.next_node = snapshot.next_node.unwrap_or(1);
        self.node_lti = snapshot.node_ltis.into_iter().collect();
        let last = self.time - 1;
        for stored in snapshot.elements {
            let attr = from_stored(constants, &stored.attr);
            let target = match &stored.target {
                StoredTarget::Node(node) => Target::Node(*node),
                StoredTarget::Constant(value) => Target::Constant(from_stored(constants, value)),
            };
            let index = self.elements.len() as u32;
            let mut intervals: Vec<(u64, u64)> = Vec::new();
            for (start, end) in stored.intervals {
                match end {
                    Some(end) => intervals.push((start, end)),
                    None if start <= last => {
                        intervals.push((start, last));
                        database.epmem_close_interval(stored.element, start, last)?;
                    }
                    None => {}
                }
            }
            if let Target::Node(child) = target {
                self.pools.entry((stored.parent, attr)).or_default().insert(child);
                self.next_node = self.next_node.max(child + 1);
            }
            let group = self.groups.entry((stored.parent, attr)).or_default();
            group.elements.push(index);
            for &(start, end) in &intervals {
                group.closed.push((start, end, index));
                group.max_length = group.max_length.max(end - start);
            }
            let attrs = self.attrs_of.entry(stored.parent).or_default();
            if !attrs.contains(&attr) {
                attrs.push(attr);
            }
            self.by_key.insert((stored.parent, attr, target), index);
            self.elements.push(Element {
                parent: stored.parent,
                attr,
                target,
                intervals,
                stamp: 0,
            });
        }
        for group in self.groups.values_mut() {
            group.closed.sort_by_key(|&(_, end, _)| end);
        }
        database.commit(true)?;
        self.database = Some(database);
        Ok(())
    }

    pub fn disconnect(&mut self) -> Result<(), StoreError> {
        if let Some(mut database) = self.database.take() {
            database.commit(true)?;
        }
        Ok(())
    }

    /// Forgets every episode and closes the database (`epmem --init` of a memory database).
    pub fn reset(&mut self) {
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

    pub fn commit(&mut self) -> Result<(), StoreError> {
        match self.database.as_mut() {
            Some(database) => database.commit(false),
            None => Ok(()),
        }
    }

    /// Calls `visit` with every constant the memory holds (for the symbol collector).
    pub fn visit_symbols(&self, visit: &mut dyn FnMut(Symbol)) {
        for element in &self.elements {
            visit(element.attr);
            if let Target::Constant(value) = element.target {
                visit(value);
            }
        }
    }

    /// Forgets the freed working-memory identifiers: they left working memory, so the next
    /// episode finds them gone, as it would have without their being freed.
    pub fn forget_identifiers(&mut self, freed: &[Symbol]) {
        for id in freed {
            if let Some((node, _)) = self.bindings.remove(id) {
                self.bound_nodes.remove(&node);
            }
        }
    }

    /// Forgets which working-memory identifiers are which nodes (after `init-soar`, when
    /// identifiers are made anew). Their intervals end with the last episode.
    pub fn forget_bindings(&mut self) -> Result<(), StoreError> {
        self.bindings.clear();
        self.bound_nodes.clear();
        let last = self.time - 1;
        for element in std::mem::take(&mut self.open) {
            self.close(element, last)?;
        }
        Ok(())
    }

    // -----------------------------------------------------------------------------------------
    // Recording
    // -----------------------------------------------------------------------------------------

    fn element(
        &mut self,
        parent: u64,
        attr: Symbol,
        target: Target,
        constants: &ConstantTable,
    ) -> Result<u32, StoreError> {
        if let Some(&index) = self.by_key.get(&(parent, attr, target)) {
            return Ok(index);
        }
        let index = self.elements.len() as u32;
        self.elements.push(Element { parent, attr, target, intervals: Vec::new(), stamp: 0 });
        self.by_key.insert((parent, attr, target), index);
        self.groups.entry((parent, attr)).or_default().elements.push(index);
        let attrs = self.attrs_of.entry(parent).or_default();
        if !attrs.contains(&attr) {
            attrs.push(attr);
        }
        if let Some(database) = self.database.as_mut() {
            let stored_target = match target {
                Target::Node(node) => StoredTarget::Node(node),
                Target::Constant(value) => StoredTarget::Constant(to_stored(constants, value)),
            };
            database.epmem_add_element(
                u64::from(index) + 1,
                parent,
                &to_stored(constants, attr),
                &stored_target,
            )?;
        }
        Ok(index)
    }

    fn close(&mut self, index: u32, end: u64) -> Result<(), StoreError> {
        if let Some(start) = self.close_in_memory(index, end)
            && let Some(database) = self.database.as_mut()
        {
            database.epmem_close_interval(u64::from(index) + 1, start, end)?;
        }
        Ok(())
    }

    /// Ends an element's open interval at `end`; its start, if it had one open.
    fn close_in_memory(&mut self, index: u32, end: u64) -> Option<u64> {
        let element = &mut self.elements[index as usize];
        let last = element.intervals.last_mut()?;
        if last.1 != OPEN {
            return None;
        }
        let start = last.0;
        if end < start {
            // Opened in an episode that was never finished: forget the interval.
            element.intervals.pop();
        } else {
            last.1 = end;
        }
        let (parent, attr, target) = (element.parent, element.attr, element.target);
        let group = self.groups.entry((parent, attr)).or_default();
        group.open.retain(|&e| e != index);
        if end >= start {
            group.closed.push((start, end, index));
            group.max_length = group.max_length.max(end - start);
        }
        if let Target::Node(child) = target {
            self.pools.entry((parent, attr)).or_default().insert(child);
        }
        Some(start)
    }

    /// Records the next episode from the top state's WMEs and returns its number.
    pub fn record(
        &mut self,
        root: Symbol,
        wmes: &[EpisodeWme],
        constants: &ConstantTable,
    ) -> Result<u64, StoreError> {
        let time = self.time;
        // Identifiers that left the episode give up their nodes.
        self.bindings.insert(root, (0, time));
        self.bound_nodes.insert(0, root);
        for wme in wmes {
            if let WmValue::Identifier { id, .. } = wme.value
                && let Some(binding) = self.bindings.get_mut(&id)
            {
                binding.1 = time;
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
        for &index in &self.open {
            let element = &self.elements[index as usize];
            if let Target::Node(child) = element.target
                && !self.bound_nodes.contains_key(&child)
            {
                self.pools.entry((element.parent, element.attr)).or_default().insert(child);
            }
        }
        // Nodes for new identifiers, and the elements of this episode.
        let mut present: Vec<u32> = Vec::with_capacity(wmes.len());
        for wme in wmes {
            let Some(&(parent, _)) = self.bindings.get(&wme.parent) else { continue };
            let target = match wme.value {
                WmValue::Constant(value) => Target::Constant(value),
                WmValue::Identifier { id, lti } => {
                    let node = match self.bindings.get(&id) {
                        Some(&(node, _)) => node,
                        None => {
                            let node = self.take_node(parent, wme.attr);
                            self.bindings.insert(id, (node, time));
                            self.bound_nodes.insert(node, id);
                            if let Some(lti) = lti
                                && self.node_lti.get(&node) != Some(&lti)
                            {
                                self.node_lti.insert(node, lti);
                                if let Some(database) = self.database.as_mut() {
                                    database.epmem_add_node(node, Some(lti))?;
                                }
                            }
                            node
                        }
                    };
                    Target::Node(node)
                }
            };
            let index = self.element(parent, wme.attr, target, constants)?;
            let element = &mut self.elements[index as usize];
            if element.stamp != time {
                element.stamp = time;
                present.push(index);
            }
        }
        let mut opened: Vec<u64> = Vec::new();
        for &index in &present {
            let element = &mut self.elements[index as usize];
            if !element.is_open() {
                element.intervals.push((time, OPEN));
                let key = (element.parent, element.attr);
                self.groups.entry(key).or_default().open.push(index);
                self.open.push(index);
                opened.push(u64::from(index) + 1);
            }
        }
        let open = std::mem::take(&mut self.open);
        let mut still_open = Vec::with_capacity(open.len());
        let mut closed: Vec<(u64, u64)> = Vec::new();
        for index in open {
            if self.elements[index as usize].stamp == time {
                still_open.push(index);
            } else if let Some(start) = self.close_in_memory(index, time - 1) {
                closed.push((u64::from(index) + 1, start));
            }
        }
        self.open = still_open;
        self.time = time + 1;
        let (next_time, next_node) = (self.time, self.next_node);
        if let Some(database) = self.database.as_mut() {
            database.epmem_episode(time, &opened, &closed, next_time, next_node)?;
        }
        Ok(time)
    }

    /// A node for a new identifier at (parent, attribute): one an identifier that left held
    /// there (the smallest free one), or the next number.
    fn take_node(&mut self, parent: u64, attr: Symbol) -> u64 {
        if let Some(pool) = self.pools.get_mut(&(parent, attr)) {
            let free = pool.iter().copied().find(|node| !self.bound_nodes.contains_key(node));
            if let Some(node) = free {
                pool.remove(&node);
                return node;
            }
        }
        let node = self.next_node;
        self.next_node += 1;
        node
    }

    // -----------------------------------------------------------------------------------------
    // Episodes
    // -----------------------------------------------------------------------------------------

    /// The contents of an episode.
    pub fn episode(&self, episode: u64) -> EpisodeContents {
        let mut contents = EpisodeContents::default();
        if !self.is_valid_episode(episode) {
            return contents;
        }
        let mut visited: FxHashSet<u64> = FxHashSet::default();
        visited.insert(0);
        let mut queue = std::collections::VecDeque::from([0u64]);
        let mut found: Vec<u32> = Vec::new();
        while let Some(node) = queue.pop_front() {
            let Some(attrs) = self.attrs_of.get(&node) else { continue };
            for &attr in attrs {
                found.clear();
                if let Some(group) = self.groups.get(&(node, attr)) {
                    group.at(episode, &self.elements, &mut found);
                }
                for &index in &found {
                    let element = &self.elements[index as usize];
                    match element.target {
                        Target::Node(child) => {
                            contents.edges.push((node, attr, child));
                            if visited.insert(child) {
                                queue.push_back(child);
                                if let Some(&lti) = self.node_lti.get(&child) {
                                    contents.ltis.insert(child, lti);
                                }
                            }
                        }
                        Target::Constant(value) => {
                            contents.constants.push((node, attr, value));
                        }
                    }
                }
            }
        }
        contents.edges.sort_by_key(|&(parent, _, child)| (parent, child));
        let order: FxHashMap<(u64, Symbol, Symbol), u32> = contents
            .constants
            .iter()
            .map(|&(parent, attr, value)| {
                let index = self.by_key[&(parent, attr, Target::Constant(value))];
                ((parent, attr, value), index)
            })
            .collect();
        contents.constants.sort_by_key(|key| (key.0, order[key]));
        contents
    }

    /// `epmem --print N`: a header, then one line per node with something under it.
    pub fn print_episode(&self, episode: u64, constants: &ConstantTable) -> String {
        if !self.is_valid_episode(episode) {
            return String::new();
        }
        let contents = self.episode(episode);
        let mut out = String::new();
        let title = format!("Episode {episode}");
        let bar = "=".repeat(40);
        let left = 40usize.saturating_sub(title.len()) / 2;
        let right = 40usize.saturating_sub(title.len() + left);
        let _ = writeln!(out, "{bar}\n{}{title}{}\n{bar}", " ".repeat(left), " ".repeat(right));
        let mut nodes: BTreeMap<u64, BTreeMap<String, Vec<(u64, String)>>> = BTreeMap::new();
        for &(parent, attr, child) in &contents.edges {
            let value = match contents.ltis.get(&child) {
                Some(lti) => format!("@{lti}"),
                None => format!("<id{child}>"),
            };
            let element = self.by_key[&(parent, attr, Target::Node(child))];
            nodes
                .entry(parent)
                .or_default()
                .entry(super::smem::constant_text(constants, attr))
                .or_default()
                .push((u64::from(element), value));
        }
        for &(parent, attr, value) in &contents.constants {
            let element = self.by_key[&(parent, attr, Target::Constant(value))];
            nodes
                .entry(parent)
                .or_default()
                .entry(super::smem::constant_text(constants, attr))
                .or_default()
                .push((u64::from(element), super::smem::constant_text(constants, value)));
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

    /// Every way of reaching each cue identifier: (node, the elements on the way).
    fn paths(&self, cue: &Cue) -> Vec<Vec<(u64, Vec<u32>)>> {
        let mut paths: Vec<Vec<(u64, Vec<u32>)>> = vec![Vec::new(); cue.id_count];
        let mut reached = vec![false; cue.id_count];
        let mut queue = std::collections::VecDeque::new();
        for &root in &cue.roots {
            if root < cue.id_count && !reached[root] {
                reached[root] = true;
                paths[root] = vec![(0, Vec::new())];
                queue.push_back(root);
            }
        }
        while let Some(id) = queue.pop_front() {
            for literal in cue.literals.iter().filter(|l| l.parent == id) {
                let CueTarget::Id(child) = literal.target else { continue };
                if child >= cue.id_count || reached[child] {
                    continue;
                }
                reached[child] = true;
                let mut list = Vec::new();
                'parents: for (node, path) in &paths[id] {
                    let Some(group) = self.groups.get(&(*node, literal.attr)) else { continue };
                    for &index in &group.elements {
                        if let Target::Node(target) = self.elements[index as usize].target {
                            let mut extended = path.clone();
                            extended.push(index);
                            list.push((target, extended));
                            if list.len() >= MAX_PATHS {
                                break 'parents;
                            }
                        }
                    }
                }
                paths[child] = list;
                queue.push_back(child);
            }
        }
        paths
    }

    /// The leaves of a cue with the element paths that satisfy each.
    fn leaves(&self, cue: &Cue) -> Vec<(bool, Vec<Vec<u32>>)> {
        let paths = self.paths(cue);
        let has_children: Vec<bool> = (0..cue.id_count)
            .map(|id| cue.literals.iter().any(|literal| literal.parent == id))
            .collect();
        let mut leaves = Vec::new();
        for literal in &cue.literals {
            let leaf = match literal.target {
                CueTarget::Id(child) => child < cue.id_count && !has_children[child],
                CueTarget::Constant(_) | CueTarget::Lti(_) => true,
            };
            if !leaf || literal.parent >= cue.id_count {
                continue;
            }
            let mut satisfying: Vec<Vec<u32>> = Vec::new();
            for (node, path) in &paths[literal.parent] {
                let Some(group) = self.groups.get(&(*node, literal.attr)) else { continue };
                let matches = |index: u32| -> bool {
                    let element = &self.elements[index as usize];
                    match (literal.target, element.target) {
                        (CueTarget::Constant(value), Target::Constant(stored)) => value == stored,
                        (CueTarget::Lti(lti), Target::Node(node)) => {
                            self.node_lti.get(&node) == Some(&lti)
                        }
                        (CueTarget::Id(_), Target::Node(_)) => true,
                        _ => false,
                    }
                };
                if let CueTarget::Constant(value) = literal.target {
                    if let Some(&index) =
                        self.by_key.get(&(*node, literal.attr, Target::Constant(value)))
                    {
                        let mut full = path.clone();
                        full.push(index);
                        satisfying.push(full);
                    }
                } else {
                    for &index in &group.elements {
                        if matches(index) {
                            let mut full = path.clone();
                            full.push(index);
                            satisfying.push(full);
                        }
                    }
                }
                if satisfying.len() >= MAX_PATHS {
                    break;
                }
            }
            leaves.push((literal.negative, satisfying));
        }
        leaves
    }

    /// Finds the best episode for a cue.
    pub fn query(&self, cue: &Cue, bounds: &Bounds) -> Option<QueryMatch> {
        let leaves = self.leaves(cue);
        let positive_count = leaves.iter().filter(|(negative, _)| !negative).count();
        let cue_size = leaves.len();
        if positive_count == 0 || self.time <= 1 {
            return None;
        }
        let perfect_score = positive_count as f64;
        // Stretches of episodes in which nothing on the cue's paths changes.
        let mut breaks: Vec<u64> = vec![1];
        for (_, paths) in &leaves {
            for path in paths {
                for &index in path {
                    for &(start, end) in &self.elements[index as usize].intervals {
                        breaks.push(start);
                        if end != OPEN {
                            breaks.push(end + 1);
                        }
                    }
                }
            }
        }
        let mut high = self.time - 1;
        if let Some(before) = bounds.before {
            high = high.min(before.saturating_sub(1));
        }
        let low = bounds.after.map_or(1, |after| after.saturating_add(1)).max(1);
        let prohibited: FxHashSet<u64> = bounds.prohibit.iter().copied().collect();
        let mut best: Option<QueryMatch> = None;
        breaks.sort_unstable();
        breaks.dedup();
        for &start in breaks.iter().rev() {
            if high < low {
                break;
            }
            if start > high {
                continue;
            }
            let region_low = start.max(low);
            let mut candidate = high;
            while candidate >= region_low && prohibited.contains(&candidate) {
                candidate -= 1;
            }
            high = start.saturating_sub(1);
            if candidate < region_low {
                continue;
            }
            let satisfied = |paths: &Vec<Vec<u32>>| {
                paths.iter().any(|path| {
                    path.iter().all(|&index| self.elements[index as usize].contains(candidate))
                })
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
                if perfect && let Some(found) = self.graph_match(cue, candidate) {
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
        best
    }

    /// Maps the positive cue's identifiers onto nodes of an episode so that every positive
    /// literal holds at once; each cue identifier gets its own node.
    fn graph_match(&self, cue: &Cue, episode: u64) -> Option<Vec<(usize, u64)>> {
        let literals: Vec<CueLiteral> =
            cue.literals.iter().filter(|l| !l.negative).copied().collect();
        let mut order: Vec<usize> = Vec::new();
        let mut queue: std::collections::VecDeque<usize> = cue.roots.iter().copied().collect();
        let mut seen: FxHashSet<usize> = cue.roots.iter().copied().collect();
        while let Some(id) = queue.pop_front() {
            for literal in literals.iter().filter(|l| l.parent == id) {
                if let CueTarget::Id(child) = literal.target
                    && seen.insert(child)
                {
                    order.push(child);
                    queue.push_back(child);
                }
            }
        }
        let mut search = GraphSearch {
            memory: self,
            episode,
            order,
            literals,
            mapping: cue.roots.iter().map(|&root| (root, 0)).collect(),
            used: FxHashSet::default(),
            budget: 100_000,
        };
        if !search.search(0) {
            return None;
        }
        Some(search.order.iter().map(|&id| (id, search.mapping[&id])).collect())
    }
}

/// A backtracking search for a graph match.
struct GraphSearch<'a> {
    memory: &'a EpisodicMemory,
    episode: u64,
    /// The cue identifiers to map, breadth first from the roots.
    order: Vec<usize>,
    literals: Vec<CueLiteral>,
    mapping: FxHashMap<usize, u64>,
    used: FxHashSet<u64>,
    /// Steps left before the search gives up (a pathological cue fails instead of hanging).
    budget: u32,
}

impl GraphSearch<'_> {
    /// Whether a literal holds under the mapping; `None` while an end is unmapped.
    fn holds(&self, literal: &CueLiteral) -> Option<bool> {
        let memory = self.memory;
        let episode = self.episode;
        let parent = *self.mapping.get(&literal.parent)?;
        let present = |index: &u32| memory.elements[*index as usize].contains(episode);
        Some(match literal.target {
            CueTarget::Constant(value) => memory
                .by_key
                .get(&(parent, literal.attr, Target::Constant(value)))
                .is_some_and(present),
            CueTarget::Lti(lti) => memory.groups.get(&(parent, literal.attr)).is_some_and(|group| {
                group.elements.iter().any(|index| {
                    let element = &memory.elements[*index as usize];
                    matches!(element.target, Target::Node(n) if memory.node_lti.get(&n) == Some(&lti))
                        && present(index)
                })
            }),
            CueTarget::Id(child) => {
                let child = *self.mapping.get(&child)?;
                memory.by_key.get(&(parent, literal.attr, Target::Node(child))).is_some_and(present)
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
        let Some(first) = self.literals.iter().find(|l| l.target == CueTarget::Id(id)).copied()
        else {
            return false;
        };
        let Some(&parent) = self.mapping.get(&first.parent) else { return false };
        let Some(group) = self.memory.groups.get(&(parent, first.attr)) else { return false };
        let mut candidates = Vec::new();
        group.at(self.episode, &self.memory.elements, &mut candidates);
        for index in candidates {
            let Target::Node(node) = self.memory.elements[index as usize].target else { continue };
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
