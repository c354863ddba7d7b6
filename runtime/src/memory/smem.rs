//! Semantic memory: long-term identifiers (LTIs) with their augmentations, activation by
//! recency, cue-based queries, and `print @`.
//!
//! The memory lives in its [`Database`] and is read where it lies: opening a database reads
//! two counters, a query is SQL over the tables and their index by (attribute, value), and a
//! retrieval reads the LTI's augmentations when it is retrieved. SQLite's page cache is the
//! only cache of what the memory holds, so a large memory costs little time to open and
//! little memory to hold; besides it the memory keeps only a bounded memo of query shapes'
//! statements and of the cue elements known to have many rows ([`QueryPlans`]).
//! Symbols are the agent's: a retrieval interns the constants it reads in the agent's
//! constant table; printing needs no table, since it prints the stored values.
//!
//! A database whose write or commit fails undoes the decision's writes (see [`super::store`])
//! while the agent still holds them, as the failure's message says: the memory keeps the
//! writes since the last commit in a journal, and on a failure copies what the database holds
//! into an in-memory database with the undone writes replayed, which it reads from then on
//! (and writes to, while the failed database refuses) until it connects anew.
//!
//! Soar 9.6.3's rules (see docs/LANGUAGE.md, "Semantic and episodic memory"): `smem --add`
//! numbers new LTIs clause by clause, values first, then the clause's own identifier; a query
//! succeeds with the matching LTI of highest activation, the most recently stored first among
//! equals; recency activation sets an accessed LTI to a cycle counter that starts at 1 and
//! grows with each access. `smem --add` and `^store` do not access.

use super::journal::{Journal, Replay};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::fmt::Write as _;

use compact_str::CompactString;
use rustc_hash::FxHashMap;
use tern_compiler::symbols::{Constant, ConstantTable, Symbol};
use tern_grammar::ast;
use tern_grammar::printer::{format_float, format_symbol};

use super::store::{
    Database, Location, MemoryKind, QueryPlans, StoreError, Stored, StoredCue, StoredLti,
    StoredQuery, StoredRef,
};
use super::{from_stored, to_stored};

/// A value of an augmentation: a constant, or another long-term identifier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SmemValue {
    Constant(Symbol),
    Lti(u64),
}

/// One long-term identifier.
#[derive(Debug, Clone, Default)]
pub struct Lti {
    /// (attribute, value) in store order.
    pub augmentations: Vec<(Symbol, SmemValue)>,
    pub activation: f64,
    /// When its augmentations were last written: the tie-break among equal activations.
    pub sequence: u64,
}

/// How activation is computed (`activation-mode`); only recency changes values in Tern.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActivationMode {
    Recency,
    Frequency,
    BaseLevel,
}

/// `smem --set` parameters.
#[derive(Debug, Clone)]
pub struct SmemSettings {
    pub learning: bool,
    pub database: DatabaseChoice,
    pub path: String,
    pub append: bool,
    pub lazy_commit: bool,
    pub activation_mode: ActivationMode,
    pub activate_on_query: bool,
    /// Accepted and shown as Soar shows them; they change nothing in Tern.
    pub passive: Vec<(&'static str, String)>,
}

/// `database memory|file`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DatabaseChoice {
    Memory,
    File,
}

impl DatabaseChoice {
    pub fn name(self) -> &'static str {
        match self {
            DatabaseChoice::Memory => "memory",
            DatabaseChoice::File => "file",
        }
    }
}

impl Default for SmemSettings {
    fn default() -> Self {
        SmemSettings {
            learning: false,
            database: DatabaseChoice::Memory,
            path: String::new(),
            append: true,
            lazy_commit: false,
            activation_mode: ActivationMode::Recency,
            activate_on_query: true,
            passive: vec![
                ("base-decay", "0.5".into()),
                ("base-update-policy", "stable".into()),
                ("base-incremental-threshes", "10".into()),
                ("thresh", "100".into()),
                ("base-inhibition", "off".into()),
                ("spreading", "off".into()),
                ("page-size", "8k".into()),
                ("cache-size", "10000".into()),
                ("optimization", "performance".into()),
                ("timers", "off".into()),
            ],
        }
    }
}

/// Counters `smem --stats` shows.
#[derive(Debug, Clone, Copy, Default)]
pub struct SmemStats {
    pub retrieves: u64,
    pub queries: u64,
    pub stores: u64,
    pub activation_updates: u64,
}

/// What a cue element asks of an augmentation's value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CueValue {
    Constant(Symbol),
    Lti(u64),
    /// An identifier not linked to an LTI: any value will do.
    Any,
}

/// One `(<q> ^attr value)` of a cue.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CueElement {
    pub attr: Symbol,
    pub value: CueValue,
}

/// A numeric test of a math query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MathTest {
    Less(f64),
    Greater(f64),
    LessOrEqual(f64),
    GreaterOrEqual(f64),
    Max,
    Min,
}

/// A cue-based query.
#[derive(Debug, Clone, Default)]
pub struct Query {
    pub positive: Vec<CueElement>,
    pub negative: Vec<CueElement>,
    pub math: Vec<(Symbol, MathTest)>,
    pub prohibit: Vec<u64>,
}

/// Semantic memory.
#[derive(Debug)]
pub struct SemanticMemory {
    pub settings: SmemSettings,
    pub stats: SmemStats,
    /// The recency counter; the next access gets this activation.
    max_cycle: u64,
    /// Whether `max_cycle` changed since it was last written: it is written once, with the
    /// decision's commit, however many accesses the decision made.
    max_cycle_unwritten: bool,
    sequence: u64,
    database: Option<Database>,
    /// The writes since the last commit, and the copy held after a failure.
    journal: Journal<Write>,
    /// Query shapes' statements and the cue elements known to have many rows.
    plans: RefCell<QueryPlans>,
}

/// One write to a semantic memory database, as the journal keeps it.
#[derive(Debug, Clone)]
enum Write {
    Lti {
        lti: u64,
        activation: f64,
        sequence: u64,
    },
    /// A new activation of an LTI that exists (an access).
    Activation {
        lti: u64,
        activation: f64,
    },
    Augmentations {
        lti: u64,
        position: usize,
        augmentations: Vec<(Stored, Stored)>,
        replace: bool,
    },
    MaxCycle(u64),
    Clear,
}

impl Replay for Write {
    fn apply(&self, database: &mut Database) -> Result<(), StoreError> {
        match self {
            Write::Lti { lti, activation, sequence } => {
                database.smem_put_lti(*lti, *activation, *sequence)
            }
            Write::Activation { lti, activation } => {
                database.smem_set_activation(*lti, *activation)
            }
            Write::Augmentations { lti, position, augmentations, replace } => {
                database.smem_write_augmentations(*lti, *position, augmentations, *replace)
            }
            Write::MaxCycle(max_cycle) => database.smem_set_max_cycle(*max_cycle),
            Write::Clear => database.smem_clear(),
        }
    }
}

impl Drop for SemanticMemory {
    fn drop(&mut self) {
        // The database commits what was written when it closes; the recency counter goes with
        // it. A failure has nowhere to go: the next open sees the last commit that went through.
        let _ = self.write_max_cycle();
    }
}

impl Default for SemanticMemory {
    fn default() -> Self {
        SemanticMemory::new()
    }
}

impl SemanticMemory {
    pub fn new() -> SemanticMemory {
        SemanticMemory {
            settings: SmemSettings::default(),
            stats: SmemStats::default(),
            max_cycle: 1,
            max_cycle_unwritten: false,
            sequence: 0,
            database: None,
            journal: Journal::new(SemanticMemory::copy_of),
            plans: RefCell::new(QueryPlans::default()),
        }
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

    /// The location the settings ask for.
    pub fn wanted_location(&self) -> Location {
        match self.settings.database {
            DatabaseChoice::Memory => Location::Memory,
            DatabaseChoice::File => Location::File(self.settings.path.clone().into()),
        }
    }

    /// Opens the database the settings name, if none is open. Nothing is read into memory
    /// but the two counters: queries and retrievals read the database where it lies.
    pub fn connect(&mut self) -> Result<(), StoreError> {
        if self.database.is_some() {
            return Ok(());
        }
        let mut database = Database::open(MemoryKind::Semantic, self.wanted_location())?;
        database.lazy_commit = self.settings.lazy_commit;
        if !self.settings.append {
            database.smem_clear()?;
            database.commit(true)?;
        }
        self.max_cycle = database.smem_max_cycle()?.unwrap_or(1);
        self.max_cycle_unwritten = false;
        let (sequence, counted) = database.smem_max_sequence()?;
        if counted {
            // A new database, or one written before the largest sequence was kept: it is kept
            // from now on, and the next open reads it.
            database.smem_keep_max_sequence(sequence)?;
            database.commit(true)?;
        }
        self.sequence = sequence;
        self.journal.clear();
        self.plans.get_mut().forget_counts();
        self.database = Some(database);
        Ok(())
    }

    /// Closes the database (committing what was written). The memory is empty until it
    /// connects again.
    pub fn disconnect(&mut self) -> Result<(), StoreError> {
        let written = self.write_max_cycle();
        self.journal.clear();
        self.plans.get_mut().forget_counts();
        if let Some(mut database) = self.database.take() {
            database.commit(true)?;
        }
        written
    }

    /// Writes the recency counter if accesses changed it since it was written, as the last
    /// write of the decision (before its commit).
    fn write_max_cycle(&mut self) -> Result<(), StoreError> {
        if !self.max_cycle_unwritten || self.database.is_none() {
            return Ok(());
        }
        self.max_cycle_unwritten = false;
        self.write(Write::MaxCycle(self.max_cycle))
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

    /// Commits what was written since the last commit.
    pub fn commit(&mut self) -> Result<(), StoreError> {
        let written = self.write_max_cycle();
        let Some(database) = self.database.as_mut() else { return Ok(()) };
        let result = written.and(database.commit(false));
        self.journal.committed(database);
        result
    }

    /// Writes a copy of the database to `path` (`smem --backup`), connecting first if need
    /// be; what was written is committed (see [`Database::backup_to`]).
    pub fn backup(&mut self, path: &std::path::Path) -> Result<(), StoreError> {
        self.connect()?;
        self.write_max_cycle()?;
        let database = self.database.as_mut().expect("connected above");
        let committed = database.commit(true);
        self.journal.committed(database);
        committed?;
        database.backup_to(path)
    }

    /// Removes every memory (`smem --clear`).
    pub fn clear(&mut self) -> Result<(), StoreError> {
        self.max_cycle = 1;
        self.max_cycle_unwritten = false;
        self.sequence = 0;
        if self.database.is_none() {
            return Ok(());
        }
        self.write(Write::Clear)
    }

    /// The database reads go to: the held copy after a failure, else the database itself.
    fn view(&self) -> Option<&Database> {
        self.journal.view(self.database.as_ref())
    }

    /// Writes to the database (connecting first if need be), and to the held copy after a
    /// failure. The first write or commit that fails makes the held copy.
    fn write(&mut self, write: Write) -> Result<(), StoreError> {
        if self.database.is_none() {
            self.connect()?;
        }
        if matches!(write, Write::Augmentations { .. } | Write::Clear) {
            self.plans.get_mut().forget_counts();
        }
        let Some(database) = self.database.as_mut() else { return Ok(()) };
        self.journal.write(database, write)
    }

    /// What a failed database holds, copied into an in-memory database (the journal's
    /// [`super::journal::CopyOf`]).
    fn copy_of(database: &Database) -> Result<Database, StoreError> {
        let snapshot = database.load_smem()?;
        let mut held = Database::open(MemoryKind::Semantic, Location::Memory)?;
        held.lazy_commit = true;
        for lti in snapshot.ltis {
            held.smem_put_lti(lti.lti, lti.activation, lti.sequence)?;
            held.smem_write_augmentations(lti.lti, 0, &lti.augmentations, false)?;
        }
        if let Some(max_cycle) = snapshot.max_cycle {
            held.smem_set_max_cycle(max_cycle)?;
        }
        Ok(held)
    }

    // -----------------------------------------------------------------------------------------
    // Reading
    // -----------------------------------------------------------------------------------------

    /// An LTI's record, its constants interned in the agent's table.
    pub fn get(&self, lti: u64, constants: &mut ConstantTable) -> Result<Option<Lti>, StoreError> {
        let Some(view) = self.view() else { return Ok(None) };
        let Some(stored) = view.smem_lti(lti)? else { return Ok(None) };
        let augmentations = stored
            .augmentations
            .iter()
            .map(|(attr, value)| {
                let attr = from_stored(constants, attr);
                let value = match value {
                    Stored::Lti(number) => SmemValue::Lti(*number),
                    other => SmemValue::Constant(from_stored(constants, other)),
                };
                (attr, value)
            })
            .collect();
        Ok(Some(Lti { augmentations, activation: stored.activation, sequence: stored.sequence }))
    }

    /// An LTI's activation and sequence, if it exists.
    fn header(&self, lti: u64) -> Result<Option<(f64, u64)>, StoreError> {
        self.view().map_or(Ok(None), |view| view.smem_lti_header(lti))
    }

    /// Whether LTI `lti` exists (not when the database cannot say).
    pub fn contains(&self, lti: u64) -> bool {
        self.header(lti).is_ok_and(|header| header.is_some())
    }

    /// How many LTIs and augmentations the memory holds.
    pub fn counts(&self) -> Result<(usize, usize), StoreError> {
        self.view().map_or(Ok((0, 0)), Database::smem_counts)
    }

    /// How many LTIs the memory holds (0 when the database cannot say).
    pub fn lti_count(&self) -> usize {
        self.counts().map_or(0, |(ltis, _)| ltis)
    }

    /// How many augmentations the memory holds (0 when the database cannot say).
    pub fn augmentation_count(&self) -> usize {
        self.counts().map_or(0, |(_, augmentations)| augmentations)
    }

    fn try_max_lti(&self) -> Result<u64, StoreError> {
        self.view().map_or(Ok(0), Database::smem_max_lti)
    }

    /// The largest LTI number (0 when there is none or the database cannot say).
    pub fn max_lti(&self) -> u64 {
        self.try_max_lti().unwrap_or(0)
    }

    pub fn max_cycle(&self) -> u64 {
        self.max_cycle
    }

    // -----------------------------------------------------------------------------------------
    // Writing
    // -----------------------------------------------------------------------------------------

    /// Makes LTI `number` if it does not exist.
    pub fn ensure(&mut self, number: u64) -> Result<(), StoreError> {
        if self.header(number)?.is_some() {
            return Ok(());
        }
        self.sequence += 1;
        self.write(Write::Lti { lti: number, activation: 0.0, sequence: self.sequence })
    }

    /// Makes a new LTI with the next number.
    pub fn new_lti(&mut self) -> Result<u64, StoreError> {
        let number = self.try_max_lti()? + 1;
        self.ensure(number)?;
        Ok(number)
    }

    /// Adds augmentations to an LTI after the ones it has (`smem --add`).
    pub fn append(
        &mut self,
        lti: u64,
        augmentations: &[(Symbol, SmemValue)],
        constants: &ConstantTable,
    ) -> Result<(), StoreError> {
        self.ensure(lti)?;
        self.sequence += 1;
        let sequence = self.sequence;
        let (position, activation) = match self.view() {
            Some(view) => {
                (view.smem_next_position(lti)?, view.smem_lti_header(lti)?.map_or(0.0, |h| h.0))
            }
            None => (0, 0.0),
        };
        let stored = augmentations.iter().map(|&(a, v)| store_pair(constants, a, v)).collect();
        self.write(Write::Augmentations { lti, position, augmentations: stored, replace: false })?;
        self.write(Write::Lti { lti, activation, sequence })
    }

    /// Replaces an LTI's augmentations (`^store`, `smem --remove`).
    pub fn replace(
        &mut self,
        lti: u64,
        augmentations: Vec<(Symbol, SmemValue)>,
        constants: &ConstantTable,
    ) -> Result<(), StoreError> {
        let stored = augmentations.iter().map(|&(a, v)| store_pair(constants, a, v)).collect();
        self.replace_stored(lti, stored)
    }

    fn replace_stored(
        &mut self,
        lti: u64,
        augmentations: Vec<(Stored, Stored)>,
    ) -> Result<(), StoreError> {
        self.ensure(lti)?;
        self.sequence += 1;
        let sequence = self.sequence;
        let activation = self.header(lti)?.map_or(0.0, |(activation, _)| activation);
        self.write(Write::Augmentations { lti, position: 0, augmentations, replace: true })?;
        self.write(Write::Lti { lti, activation, sequence })
    }

    /// Records an access of an LTI (a retrieval or a query's winner).
    pub fn access(&mut self, lti: u64) -> Result<(), StoreError> {
        let cycle = self.max_cycle;
        let Some((activation, _)) = self.header(lti)? else { return Ok(()) };
        let activation = match self.settings.activation_mode {
            ActivationMode::Recency => cycle as f64,
            ActivationMode::Frequency => activation + 1.0,
            // Tern keeps no access history; base-level falls back to recency.
            ActivationMode::BaseLevel => cycle as f64,
        };
        self.max_cycle += 1;
        self.max_cycle_unwritten = true;
        self.stats.activation_updates += 1;
        self.write(Write::Activation { lti, activation })
    }

    // -----------------------------------------------------------------------------------------
    // smem --add
    // -----------------------------------------------------------------------------------------

    /// Adds the clauses of `smem --add` in order, each committed before the next is read, with
    /// Soar's numbering of new LTIs (see the module header).
    pub fn add(&mut self, add: &ast::SmemAdd, constants: &mut ConstantTable) -> Result<(), String> {
        let mut variables: FxHashMap<CompactString, u64> = FxHashMap::default();
        for (index, object) in add.objects.iter().enumerate() {
            let clause = index + 1;
            // New LTIs for variables first met as values, left to right, then the clause's own.
            let mut pending: Vec<CompactString> = Vec::new();
            for attribute in &object.attributes {
                for value in &attribute.values {
                    if let ast::SmemValue::Node(ast::SmemNode::Variable(variable)) = value
                        && !variables.contains_key(&variable.name)
                        && !pending.contains(&variable.name)
                    {
                        pending.push(variable.name.clone());
                    }
                }
            }
            if let ast::SmemNode::Variable(variable) = &object.id
                && !variables.contains_key(&variable.name)
                && !pending.contains(&variable.name)
            {
                pending.push(variable.name.clone());
            }
            for name in pending {
                let number = self.new_lti().map_err(|e| e.to_string())?;
                variables.insert(name, number);
            }
            let id = match &object.id {
                ast::SmemNode::Variable(variable) => variables[&variable.name],
                ast::SmemNode::Lti { number, .. } => {
                    if *number == 0 {
                        return Err(format!(
                            "Error parsing clause #{clause}\nIdentifier of smem -add clause is invalid: @0"
                        ));
                    }
                    *number
                }
            };
            let mut augmentations = Vec::new();
            for attribute in &object.attributes {
                let attr = constant_symbol(constants, &attribute.attr.value);
                for value in &attribute.values {
                    let value = match value {
                        ast::SmemValue::Constant(constant) => {
                            SmemValue::Constant(constant_symbol(constants, &constant.value))
                        }
                        ast::SmemValue::Node(ast::SmemNode::Variable(variable)) => {
                            SmemValue::Lti(variables[&variable.name])
                        }
                        ast::SmemValue::Node(ast::SmemNode::Lti { number, .. }) => {
                            if *number == 0 {
                                return Err(format!(
                                    "Error parsing clause #{clause}\nValue of smem -add clause for @{id} is invalid: @0"
                                ));
                            }
                            self.ensure(*number).map_err(|e| e.to_string())?;
                            SmemValue::Lti(*number)
                        }
                    };
                    augmentations.push((attr, value));
                }
            }
            self.append(id, &augmentations, constants).map_err(|e| e.to_string())?;
            self.commit().map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    // -----------------------------------------------------------------------------------------
    // Queries
    // -----------------------------------------------------------------------------------------

    /// The best matches of a query, best first: the highest activation, then the most
    /// recently stored. At most `limit` of them. The database answers it (SQL over its
    /// indexes; see [`Database::smem_query`]).
    pub fn query(
        &self,
        query: &Query,
        constants: &ConstantTable,
        limit: usize,
    ) -> Result<Vec<u64>, StoreError> {
        let Some(view) = self.view() else { return Ok(Vec::new()) };
        let cue = |element: &CueElement| StoredCue {
            attr: borrowed(constants, element.attr),
            value: match element.value {
                CueValue::Constant(symbol) => Some(borrowed(constants, symbol)),
                CueValue::Lti(number) => Some(StoredRef::Lti(number)),
                CueValue::Any => None,
            },
        };
        let stored = StoredQuery {
            positive: query.positive.iter().map(cue).collect(),
            negative: query.negative.iter().map(cue).collect(),
            math: query
                .math
                .iter()
                .map(|&(attr, test)| (borrowed(constants, attr), test))
                .collect(),
            prohibit: &query.prohibit,
        };
        view.smem_query(&stored, limit, &mut self.plans.borrow_mut())
    }

    // -----------------------------------------------------------------------------------------
    // smem --remove
    // -----------------------------------------------------------------------------------------

    /// Removes augmentations of an LTI: all of them, one attribute's, or some values of it.
    pub fn remove(
        &mut self,
        lti: u64,
        attr: Option<Symbol>,
        values: &[SmemValue],
        constants: &ConstantTable,
    ) -> Result<(), String> {
        let record = self.view().map_or(Ok(None), |view| view.smem_lti(lti));
        let Some(record) = record.map_err(|e| e.to_string())? else {
            return Err("Error: No LTI found for that id.".into());
        };
        let mut kept = record.augmentations;
        match attr {
            None => kept.clear(),
            Some(attr) => {
                let attr = to_stored(constants, attr);
                if !kept.iter().any(|(a, _)| same_stored(a, &attr)) {
                    return Err("Error: Attribute was not found.".into());
                }
                if values.is_empty() {
                    kept.retain(|(a, _)| !same_stored(a, &attr));
                } else {
                    for &value in values {
                        let value = stored_value(constants, value);
                        let Some(position) = kept
                            .iter()
                            .position(|(a, v)| same_stored(a, &attr) && same_stored(v, &value))
                        else {
                            return Err("Error: Value does not exist on attribute.".into());
                        };
                        kept.remove(position);
                    }
                }
            }
        }
        self.replace_stored(lti, kept).map_err(|e| e.to_string())
    }

    // -----------------------------------------------------------------------------------------
    // Printing
    // -----------------------------------------------------------------------------------------

    /// `(@3 ^floor 1 ^name |room 103| ^type room [+2.000])`; a database that cannot be read
    /// is said in place of the augmentations. The text comes from the database's values, so
    /// the constant table is not needed.
    pub fn format_lti(&self, lti: u64, _constants: &ConstantTable) -> String {
        self.lti_text(lti).unwrap_or_else(|error| format!("(@{lti} {error})"))
    }

    fn lti_text(&self, lti: u64) -> Result<String, StoreError> {
        let record = self.view().map_or(Ok(None), |view| view.smem_lti(lti))?;
        Ok(match record {
            Some(record) => stored_lti_text(&record),
            None => format!("(@{lti})"),
        })
    }

    /// `print @`: every LTI, in increasing number, one line each.
    pub fn print_all(&self, _constants: &ConstantTable) -> Result<String, StoreError> {
        let Some(view) = self.view() else { return Ok(String::new()) };
        let mut out = String::new();
        for record in view.load_smem()?.ltis {
            out.push_str(&stored_lti_text(&record));
            out.push('\n');
        }
        Ok(out)
    }

    /// `print @N --depth D`: LTI N, then breadth first the LTIs it reaches, indented two
    /// spaces per level.
    pub fn print_from(
        &self,
        lti: u64,
        depth: u32,
        _constants: &ConstantTable,
    ) -> Result<String, StoreError> {
        let Some(view) = self.view() else { return Ok(String::new()) };
        let mut out = String::new();
        let mut seen = vec![lti];
        let mut queue = std::collections::VecDeque::from([(lti, 0u32)]);
        while let Some((current, level)) = queue.pop_front() {
            let record = view.smem_lti(current)?;
            out.push_str(&"  ".repeat(level as usize));
            match &record {
                Some(record) => out.push_str(&stored_lti_text(record)),
                None => out.push_str(&format!("(@{current})")),
            }
            out.push('\n');
            if level + 1 >= depth {
                continue;
            }
            for (_, value) in record.iter().flat_map(|record| &record.augmentations) {
                if let Stored::Lti(child) = *value
                    && !seen.contains(&child)
                {
                    seen.push(child);
                    queue.push_back((child, level + 1));
                }
            }
        }
        Ok(out)
    }
}

/// An LTI as `print @` shows it: attributes sorted, values in store order, activation.
fn stored_lti_text(record: &StoredLti) -> String {
    let mut out = format!("(@{}", record.lti);
    let mut by_attr: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for (attr, value) in &record.augmentations {
        by_attr.entry(stored_text(attr)).or_default().push(stored_text(value));
    }
    for (attr, values) in by_attr {
        let _ = write!(out, " ^{attr}");
        for value in values {
            let _ = write!(out, " {value}");
        }
    }
    let sign = if record.activation >= 0.0 { "+" } else { "" };
    let _ = write!(out, " [{sign}{:.3}])", record.activation);
    out
}

/// A stored value as Soar prints it, rereadable (an LTI as `@N`).
pub(crate) fn stored_text(stored: &Stored) -> String {
    match stored {
        Stored::Str(text) => format_symbol(text),
        Stored::Int(value) => value.to_string(),
        Stored::Float(value) => format_float(*value),
        Stored::Lti(number) => format!("@{number}"),
    }
}

/// Whether two stored values are the same symbol: floats by their bits (minus zero is zero,
/// and every NaN is the one NaN the database keeps), as the constant table interns them.
pub(crate) fn same_stored(a: &Stored, b: &Stored) -> bool {
    let bits = |value: f64| {
        if value.is_nan() {
            f64::NAN.to_bits()
        } else if value == 0.0 {
            0
        } else {
            value.to_bits()
        }
    };
    match (a, b) {
        (Stored::Float(a), Stored::Float(b)) => bits(*a) == bits(*b),
        _ => a == b,
    }
}

fn stored_value(constants: &ConstantTable, value: SmemValue) -> Stored {
    match value {
        SmemValue::Constant(symbol) => to_stored(constants, symbol),
        SmemValue::Lti(number) => Stored::Lti(number),
    }
}

/// A constant as a query binds it, borrowed from the table (as [`to_stored`] stores it).
fn borrowed(constants: &ConstantTable, symbol: Symbol) -> StoredRef<'_> {
    match constants.get(symbol) {
        Some(Constant::Str(text)) => StoredRef::Str(text),
        Some(Constant::Int(value)) => StoredRef::Int(*value),
        Some(Constant::Float(value)) => StoredRef::Float(*value),
        None => StoredRef::Str(""),
    }
}

fn store_pair(constants: &ConstantTable, attr: Symbol, value: SmemValue) -> (Stored, Stored) {
    (to_stored(constants, attr), stored_value(constants, value))
}

/// Interns a constant of the syntax tree.
pub fn constant_symbol(constants: &mut ConstantTable, value: &ast::ConstantValue) -> Symbol {
    match value {
        ast::ConstantValue::Symbol(text) => constants.symbol(text),
        ast::ConstantValue::Integer(value) => constants.integer(*value),
        ast::ConstantValue::Float(value) => constants.float(*value),
    }
}

/// A constant as Soar prints it, rereadable.
pub fn constant_text(constants: &ConstantTable, symbol: Symbol) -> String {
    match constants.get(symbol) {
        Some(Constant::Str(text)) => format_symbol(text),
        Some(Constant::Int(value)) => value.to_string(),
        Some(Constant::Float(value)) => format_float(*value),
        None => "<unknown symbol>".to_owned(),
    }
}
