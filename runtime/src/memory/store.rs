//! The runtime's only file IO: the SQLite databases behind semantic and episodic memory.
//!
//! Everything that touches SQLite is here, so the rest of the runtime works on plain values and
//! `runtime/clippy.toml` can forbid opening databases (and files) anywhere else. Each memory
//! has its own database: in memory by default, in a file when the agent sets a path.
//!
//! # Schema (version [`SCHEMA_VERSION`])
//!
//! Symbols are stored as a kind and a value: kind 0 a string (TEXT), 1 an integer, 2 a float
//! (REAL, or the TEXT `NaN` for a NaN, which SQLite would store as NULL), 3 (semantic memory
//! values only) a long-term identifier, whose value is its number.
//!
//! ```text
//! tern_meta(key TEXT PRIMARY KEY, value INTEGER)        -- schema_version, and each memory's
//!                                                        -- counters (smem_max_cycle, ...)
//! smem_ltis(lti INTEGER PRIMARY KEY, activation REAL, sequence INTEGER)
//!                                                        -- a trigger keeps the largest
//!                                                        -- sequence in smem_max_sequence
//! smem_augmentations(lti, position, attr_kind, attr, value_kind, value,
//!                    PRIMARY KEY (lti, position))
//! epmem_nodes(node INTEGER PRIMARY KEY, lti INTEGER)    -- identifier nodes (0 is the top state)
//! epmem_elements(element INTEGER PRIMARY KEY, parent, attr_kind, attr,
//!                child, value_kind, value)              -- an edge to `child`, or a constant
//! epmem_intervals(element, start, end, PRIMARY KEY (element, start))
//!                                                        -- `end` NULL while still open
//! ```
//!
//! # Durability and locking
//!
//! A file database runs in WAL mode with `synchronous = NORMAL`: every commit is appended to
//! the write-ahead log before the call returns, so a process that is killed (even with SIGKILL)
//! loses nothing it committed, and the next open replays the log. (A power cut can lose the
//! commits since the last checkpoint; that would need `synchronous = FULL` and a disk flush
//! per commit.) The connection takes SQLite's exclusive lock when it opens and keeps it, so a
//! second run on the same file is refused at once with [`StoreError::Locked`]; the operating
//! system drops the lock when the process ends, however it ends. A file with tables that are
//! not Tern's is refused ([`StoreError::Foreign`]) before its journal mode is touched.
//!
//! # Failures
//!
//! A decision is never partly written. A file database that commits every decision has one
//! decision in its transaction, which a failure rolls back. A lazy file database gathers the
//! decisions of a run in its transaction, so each decision's writes are a savepoint in it,
//! released into it at the decision's commit and rolled back alone when one of them fails.
//! A memory database gathers [`MEMORY_COMMIT_WINDOW`] decisions without savepoints (a
//! savepoint copies every page the decision changes, which is most of what recording an
//! episode costs): a failure rolls back its transaction, every decision since its last
//! commit, and says how many. Either way the database refuses every write from then on
//! ([`Database::failure`]): the memory above it still holds what was undone, and only
//! opening the database anew makes the two agree.

use std::path::{Path, PathBuf};

use std::fmt::Write as _;

use rusqlite::types::{Value, ValueRef};
use rusqlite::{Connection, ErrorCode, OpenFlags, params};
use rustc_hash::{FxHashMap, FxHashSet};

use super::smem::MathTest;

/// The version of the schema above. A database with another version is refused.
pub const SCHEMA_VERSION: i64 = 1;

/// How a NaN float is stored (SQLite turns a NaN REAL into NULL).
const NAN_TEXT: &str = "NaN";

/// The tables of the schema; a file holding any other table is refused ([`StoreError::Foreign`]).
const TERN_TABLES: [&str; 6] = [
    "tern_meta",
    "smem_ltis",
    "smem_augmentations",
    "epmem_nodes",
    "epmem_elements",
    "epmem_intervals",
];

/// How many commits an in-memory database gathers into one (a file database commits each).
pub const MEMORY_COMMIT_WINDOW: u32 = 1000;

/// Which memory a database belongs to, for messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MemoryKind {
    Semantic,
    Episodic,
}

impl MemoryKind {
    pub fn name(self) -> &'static str {
        match self {
            MemoryKind::Semantic => "semantic memory",
            MemoryKind::Episodic => "episodic memory",
        }
    }
}

/// What went wrong with a database.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StoreError {
    #[error(
        "the {} database {path} is in use by another run; stop that run or choose another path",
        memory.name()
    )]
    Locked { memory: MemoryKind, path: String },
    #[error(
        "the {} database {path} has schema version {found}; this Tern reads version {expected}",
        memory.name()
    )]
    Version { memory: MemoryKind, path: String, found: i64, expected: i64 },
    #[error("the {} database {path}: {message}", memory.name())]
    Sqlite { memory: MemoryKind, path: String, message: String },
    /// The file is some other application's database: it holds a table that is not Tern's.
    #[error(
        "the {} database {path} holds the table `{table}`, which is not Tern's; it is refused \
         so that another application's file is not changed (choose a new path)",
        memory.name()
    )]
    Foreign { memory: MemoryKind, path: String, table: String },
    /// The file is a database Soar wrote: its `versions` table names Soar's schemas. Tern keeps
    /// its memories in a schema of its own and does not read Soar's; the file is left as it is.
    #[error(
        "the {} database {path} was written by Soar ({schemas}); Tern does not read Soar's \
         schema and leaves the file as it is: load the knowledge from source (`smem --add`) \
         or choose a new path",
        memory.name()
    )]
    Soar { memory: MemoryKind, path: String, schemas: String },
    /// A row that no Tern writes (an unknown kind, an augmentation of a missing LTI): the
    /// database is refused rather than loaded without it.
    #[error(
        "the {} database {path} holds a row Tern cannot read ({row}); it is refused rather \
         than loaded in part",
        memory.name()
    )]
    Unreadable { memory: MemoryKind, path: String, row: String },
}

impl StoreError {
    pub fn memory(&self) -> MemoryKind {
        match self {
            StoreError::Locked { memory, .. }
            | StoreError::Version { memory, .. }
            | StoreError::Sqlite { memory, .. }
            | StoreError::Foreign { memory, .. }
            | StoreError::Soar { memory, .. }
            | StoreError::Unreadable { memory, .. } => *memory,
        }
    }
}

/// Where a database lives.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Location {
    Memory,
    File(PathBuf),
}

impl Location {
    pub fn describe(&self) -> String {
        match self {
            Location::Memory => "(in memory)".to_owned(),
            Location::File(path) => path.display().to_string(),
        }
    }
}

/// A symbol as stored: a string, an integer or a float, or (semantic memory values) a
/// long-term identifier.
#[derive(Debug, Clone, PartialEq)]
pub enum Stored {
    Str(String),
    Int(i64),
    Float(f64),
    Lti(u64),
}

impl Stored {
    fn encode(&self) -> (i64, Value) {
        match self {
            Stored::Str(text) => (0, Value::Text(text.clone())),
            Stored::Int(value) => (1, Value::Integer(*value)),
            // SQLite stores a NaN REAL as NULL, so NaN is kept as text; the infinities are REALs.
            Stored::Float(value) if value.is_nan() => (2, Value::Text(NAN_TEXT.to_owned())),
            Stored::Float(value) => (2, Value::Real(*value)),
            Stored::Lti(number) => (3, Value::Integer(*number as i64)),
        }
    }

    fn decode(kind: i64, value: Value) -> Option<Stored> {
        match (kind, value) {
            (0, Value::Text(text)) => Some(Stored::Str(text)),
            (1, Value::Integer(value)) => Some(Stored::Int(value)),
            (2, Value::Real(value)) => Some(Stored::Float(value)),
            (2, Value::Integer(value)) => Some(Stored::Float(value as f64)),
            // NULL is what an older Tern's episodic memory left for a NaN.
            (2, Value::Null) => Some(Stored::Float(f64::NAN)),
            (2, Value::Text(text)) if text == NAN_TEXT => Some(Stored::Float(f64::NAN)),
            (3, Value::Integer(value)) if value >= 0 => Some(Stored::Lti(value as u64)),
            _ => None,
        }
    }
}

impl StoredTarget {
    /// The target as the columns `child`, `value_kind`, `value` of `epmem_elements` hold it.
    fn encode(&self) -> (Option<i64>, Option<i64>, Value) {
        match self {
            StoredTarget::Node(node) => (Some(*node as i64), None, Value::Null),
            StoredTarget::Constant(value) => {
                let (kind, value) = value.encode();
                (None, Some(kind), value)
            }
        }
    }
}

/// One element of an episode, as [`Database::epmem_present`] reads it.
#[derive(Debug, Clone, PartialEq)]
pub struct PresentElement {
    pub element: u64,
    pub parent: u64,
    pub attr: Stored,
    pub target: StoredTarget,
    /// The long-term identifier of the child node, for an edge to one.
    pub lti: Option<u64>,
    pub start: u64,
    /// `None` while the interval is open.
    pub end: Option<u64>,
}

/// One long-term identifier of semantic memory as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredLti {
    pub lti: u64,
    pub activation: f64,
    pub sequence: u64,
    /// (attribute, value) in store order.
    pub augmentations: Vec<(Stored, Stored)>,
}

/// What a semantic memory database holds.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SmemSnapshot {
    pub ltis: Vec<StoredLti>,
    pub max_cycle: Option<u64>,
}

/// One element of episodic memory as stored: an edge to a child node, or a constant.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredElement {
    pub element: u64,
    pub parent: u64,
    pub attr: Stored,
    pub target: StoredTarget,
    /// (start, end) with `end` `None` while open, oldest first.
    pub intervals: Vec<(u64, Option<u64>)>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum StoredTarget {
    Node(u64),
    Constant(Stored),
}

/// What an episodic memory database holds.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EpmemSnapshot {
    /// The next episode's number, if any episode was stored.
    pub time: Option<u64>,
    pub next_node: Option<u64>,
    /// (node, LTI) for the nodes linked to long-term identifiers.
    pub node_ltis: Vec<(u64, u64)>,
    pub elements: Vec<StoredElement>,
}

/// Why a database's contents could not be loaded.
enum LoadError {
    Sqlite(rusqlite::Error),
    /// A row that cannot be read, described.
    Unreadable(String),
}

impl From<rusqlite::Error> for LoadError {
    fn from(error: rusqlite::Error) -> LoadError {
        LoadError::Sqlite(error)
    }
}

/// What [`Database::prepare`] found.
enum Prepared {
    Ready,
    Version(i64),
    Foreign(String),
    /// Soar's schemas and their versions, as its `versions` table lists them.
    Soar(String),
}

/// An open database: a connection with the schema in place and the lock held.
pub struct Database {
    connection: Connection,
    memory: MemoryKind,
    location: Location,
    in_transaction: bool,
    /// Whether the current decision's writes are open (in a savepoint of their own when the
    /// transaction gathers decisions that must outlive a failure, see
    /// [`Database::decision_savepoint`]): a decision's writes are undone whole when one of
    /// them fails.
    in_decision: bool,
    /// Whether the open decision has a savepoint.
    in_savepoint: bool,
    /// Decisions released into the open transaction and not yet committed (an in-memory or
    /// lazy database gathers several).
    decisions_pending: u32,
    /// The first write or commit that failed, with the number of decisions it undid; writes
    /// are refused from then on, until the memory opens the database anew.
    failure: Option<(StoreError, u32)>,
    /// Commits asked for since the last one (in-memory databases commit in batches).
    pending_commits: u32,
    /// Commit only when asked to close (Soar's `lazy-commit`).
    pub lazy_commit: bool,
    /// Episodic memory's counters (the next episode, the next node), written once when the
    /// decision's writes are released rather than with every episode.
    pending_epmem_counters: Option<(u64, u64)>,
}

impl std::fmt::Debug for Database {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Database")
            .field("memory", &self.memory)
            .field("location", &self.location)
            .field("in_transaction", &self.in_transaction)
            .finish_non_exhaustive()
    }
}

const SCHEMA: &str = "
CREATE TABLE IF NOT EXISTS tern_meta (key TEXT PRIMARY KEY, value INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS smem_ltis (
    lti INTEGER PRIMARY KEY, activation REAL NOT NULL, sequence INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS smem_augmentations (
    lti INTEGER NOT NULL, position INTEGER NOT NULL,
    attr_kind INTEGER NOT NULL, attr NOT NULL, value_kind INTEGER NOT NULL, value NOT NULL,
    PRIMARY KEY (lti, position)) WITHOUT ROWID;
CREATE INDEX IF NOT EXISTS smem_augmentations_by_value
    ON smem_augmentations (attr_kind, attr, value_kind, value);
CREATE TRIGGER IF NOT EXISTS smem_ltis_max_sequence AFTER INSERT ON smem_ltis BEGIN
    UPDATE tern_meta SET value = NEW.sequence
    WHERE key = 'smem_max_sequence' AND value < NEW.sequence;
END;
CREATE TABLE IF NOT EXISTS epmem_nodes (node INTEGER PRIMARY KEY, lti INTEGER);
CREATE TABLE IF NOT EXISTS epmem_elements (
    element INTEGER PRIMARY KEY, parent INTEGER NOT NULL,
    attr_kind INTEGER NOT NULL, attr NOT NULL,
    child INTEGER, value_kind INTEGER, value);
CREATE TABLE IF NOT EXISTS epmem_intervals (
    element INTEGER NOT NULL, start INTEGER NOT NULL, end INTEGER,
    PRIMARY KEY (element, start)) WITHOUT ROWID;
CREATE INDEX IF NOT EXISTS epmem_elements_by_key
    ON epmem_elements (parent, attr_kind, attr, child, value_kind, value);
CREATE INDEX IF NOT EXISTS epmem_intervals_by_end ON epmem_intervals (end, start);
CREATE INDEX IF NOT EXISTS epmem_intervals_long ON epmem_intervals (start)
    WHERE end IS NULL OR end - start >= 64;
";

/// The index of episodic memory's elements by key, as [`SCHEMA`] makes it (every open makes it
/// if it is missing). Recording drops it while the memory knows every element itself (a
/// database that opened empty, see [`Database::epmem_drop_key_index`]) and makes it again
/// when it no longer does, or before a file closes ([`Database::epmem_make_key_index`]).
const EPMEM_KEY_INDEX: &str = "CREATE INDEX IF NOT EXISTS epmem_elements_by_key
    ON epmem_elements (parent, attr_kind, attr, child, value_kind, value)";

/// How many rows episodic memory writes with one statement ([`Database::epmem_add_elements`],
/// [`Database::epmem_put_intervals`]). Those statements say `OR IGNORE`: a statement that could
/// stop half-way (`OR REPLACE`, or the default `ABORT` of a multi-row insert) makes SQLite
/// keep a journal of every page it changes, so that it can be undone alone, which cost as
/// much as the writes themselves. No row of theirs is ever there already: elements and
/// intervals get new keys, and after a failure they are replayed onto a copy that lacks them.
const ROWS_A_STATEMENT: usize = 16;

/// `insert` followed by `rows` groups of `columns` parameters: `(?, ?), (?, ?)`.
fn rows_sql(insert: &str, columns: usize, rows: usize) -> String {
    let mut sql = String::with_capacity(insert.len() + rows * (columns * 3 + 4));
    sql.push_str(insert);
    for row in 0..rows {
        sql.push_str(if row == 0 { "(" } else { ", (" });
        for column in 0..columns {
            sql.push_str(if column == 0 { "?" } else { ", ?" });
        }
        sql.push(')');
    }
    sql
}

/// How many intervals of an element [`Database::epmem_intervals_before`] reads at a time.
pub const EPMEM_INTERVAL_PAGE: usize = 64;

/// Intervals shorter than this many episodes are found, for the episodes they contain, by
/// their end (`epmem_intervals_by_end`); the longer ones, and the open ones, through the
/// partial index `epmem_intervals_long`, whose condition spells the same number.
const SHORT_INTERVAL: i64 = 64;

impl Database {
    /// Opens (or creates) a database, takes its lock, and checks or writes the schema.
    #[allow(
        clippy::disallowed_methods,
        reason = "this module is the runtime's one place that opens databases"
    )]
    pub fn open(memory: MemoryKind, location: Location) -> Result<Database, StoreError> {
        let path_text = location.describe();
        let sqlite = |error: rusqlite::Error| sqlite_error(memory, &path_text, error);
        let connection = match &location {
            Location::Memory => Connection::open_in_memory().map_err(sqlite)?,
            Location::File(path) => Connection::open_with_flags(
                path,
                OpenFlags::SQLITE_OPEN_READ_WRITE
                    | OpenFlags::SQLITE_OPEN_CREATE
                    | OpenFlags::SQLITE_OPEN_NO_MUTEX,
            )
            .map_err(sqlite)?,
        };
        let mut database = Database {
            connection,
            memory,
            location,
            in_transaction: false,
            in_decision: false,
            in_savepoint: false,
            decisions_pending: 0,
            failure: None,
            pending_commits: 0,
            pending_epmem_counters: None,
            lazy_commit: false,
        };
        match database.prepare() {
            Ok(Prepared::Ready) => Ok(database),
            Ok(Prepared::Version(found)) => Err(StoreError::Version {
                memory,
                path: path_text,
                found,
                expected: SCHEMA_VERSION,
            }),
            Ok(Prepared::Foreign(table)) => {
                Err(StoreError::Foreign { memory, path: path_text, table })
            }
            Ok(Prepared::Soar(schemas)) => {
                Err(StoreError::Soar { memory, path: path_text, schemas })
            }
            Err(error) => Err(database.error(error)),
        }
    }

    /// Sets the connection up, unless the file is another application's database or has
    /// another schema version; either is found before anything is written to the file.
    fn prepare(&mut self) -> rusqlite::Result<Prepared> {
        let connection = &self.connection;
        connection.busy_timeout(std::time::Duration::ZERO)?;
        // Queries are SQL whose text depends on the cue's shape; keep the shapes of an agent's
        // queries prepared.
        connection.set_prepared_statement_cache_capacity(64);
        // SQLite's query planner stability guarantee: a statement is planned once, whatever
        // values are bound to it. Without it SQLite plans anew, at the next step, a statement
        // whose bound value it looked at while planning (a LIMIT, or a parameter compared with
        // a column, when the value moves to or from 0 or 1), which the memories' statements
        // are, with node 0, kinds 0 and 1, every time: most of a query's or an episode's time.
        connection.set_db_config(rusqlite::config::DbConfig::SQLITE_DBCONFIG_ENABLE_QPSG, true)?;
        match self.location {
            Location::File(_) => {
                connection.pragma_update(None, "locking_mode", "EXCLUSIVE")?;
                // Before the journal mode changes: switching to WAL rewrites the file's header.
                if let Some(table) = Self::foreign_table(connection)? {
                    if let Some(schemas) = Self::soar_schemas(connection)? {
                        return Ok(Prepared::Soar(schemas));
                    }
                    return Ok(Prepared::Foreign(table));
                }
                connection.pragma_update(None, "journal_mode", "WAL")?;
                connection.pragma_update(None, "synchronous", "NORMAL")?;
            }
            // Nothing outlives an in-memory database, so its rollback journal is kept in
            // memory; it is there so that a failed decision can be undone.
            Location::Memory => {
                connection.pragma_update(None, "journal_mode", "MEMORY")?;
            }
        }
        // Take the write lock now and keep it (exclusive locking mode holds it until close).
        connection.execute_batch("BEGIN EXCLUSIVE")?;
        let found: Option<i64> = connection
            .query_row("SELECT value FROM tern_meta WHERE key = 'schema_version'", [], |row| {
                row.get(0)
            })
            .or_else(|error| match error {
                rusqlite::Error::QueryReturnedNoRows => Ok(None),
                rusqlite::Error::SqliteFailure(_, Some(ref message))
                    if message.contains("no such table") =>
                {
                    Ok(None)
                }
                other => Err(other),
            })?;
        if let Some(found) = found
            && found != SCHEMA_VERSION
        {
            connection.execute_batch("ROLLBACK")?;
            return Ok(Prepared::Version(found));
        }
        connection.execute_batch(SCHEMA)?;
        connection.execute(
            "INSERT OR IGNORE INTO tern_meta (key, value) VALUES ('schema_version', ?1)",
            params![SCHEMA_VERSION],
        )?;
        connection.execute_batch("COMMIT")?;
        Ok(Prepared::Ready)
    }

    /// Soar's schemas, if the file is a database Soar wrote: Soar 9.6 keeps a table `versions`
    /// of `(system, version_number)` rows such as `smem_schema 3.0` and `epmem_schema 2.0`.
    fn soar_schemas(connection: &Connection) -> rusqlite::Result<Option<String>> {
        let has_versions: bool = connection.query_row(
            "SELECT EXISTS (SELECT 1 FROM sqlite_schema WHERE type = 'table' AND name = 'versions')",
            [],
            |row| row.get(0),
        )?;
        if !has_versions {
            return Ok(None);
        }
        let Ok(mut statement) =
            connection.prepare("SELECT system, version_number FROM versions ORDER BY system")
        else {
            // A `versions` table without Soar's columns is some other application's.
            return Ok(None);
        };
        let rows = statement.query_map([], |row| {
            let system: String = row.get(0)?;
            let version: rusqlite::types::Value = row.get(1)?;
            Ok((system, version))
        })?;
        let mut schemas = Vec::new();
        for row in rows {
            let (system, version) = row?;
            if !system.ends_with("_schema") {
                continue;
            }
            let version = match version {
                rusqlite::types::Value::Text(text) => text,
                rusqlite::types::Value::Integer(number) => number.to_string(),
                rusqlite::types::Value::Real(number) => number.to_string(),
                _ => "?".to_owned(),
            };
            schemas.push(format!("{system} {version}"));
        }
        Ok((!schemas.is_empty()).then(|| schemas.join(", ")))
    }

    /// The first table or view of the file that is not one of [`TERN_TABLES`] (SQLite's own
    /// `sqlite_` tables aside).
    fn foreign_table(connection: &Connection) -> rusqlite::Result<Option<String>> {
        let mut statement = connection.prepare(
            "SELECT name FROM sqlite_schema WHERE type IN ('table', 'view')
             AND name NOT LIKE 'sqlite\\_%' ESCAPE '\\' ORDER BY name",
        )?;
        let names = statement.query_map([], |row| row.get::<_, String>(0))?;
        for name in names {
            let name = name?;
            if !TERN_TABLES.contains(&name.as_str()) {
                return Ok(Some(name));
            }
        }
        Ok(None)
    }

    fn error(&self, error: rusqlite::Error) -> StoreError {
        sqlite_error(self.memory, &self.location.describe(), error)
    }

    fn load_error(&self, error: LoadError) -> StoreError {
        match error {
            LoadError::Sqlite(error) => self.error(error),
            LoadError::Unreadable(row) => {
                StoreError::Unreadable { memory: self.memory, path: self.location.describe(), row }
            }
        }
    }

    pub fn location(&self) -> &Location {
        &self.location
    }

    /// Whether a transaction is open: writes not yet committed (a failure may undo them).
    pub fn in_transaction(&self) -> bool {
        self.in_transaction
    }

    /// Whether a decision's writes get a savepoint of their own: only in a lazy file
    /// database, whose transaction gathers the decisions of a whole run, which a failed
    /// decision must not undo. A file database that commits every decision has one
    /// decision in its transaction; a memory database (nothing outlives it) gives up its
    /// whole transaction, the decisions since its last commit, when a write fails, and says
    /// how many ([`Database::failure`]), as the memory still holds them all. A savepoint
    /// costs a copy of every page the decision changes, most of a decision's writes.
    fn decision_savepoint(&self) -> bool {
        self.lazy_commit && self.location != Location::Memory
    }

    /// Starts a transaction if none is open, and in it the decision's savepoint if none is
    /// open and the database wants one; every write goes through both.
    fn begin(&mut self) -> rusqlite::Result<()> {
        if !self.in_transaction {
            self.connection.prepare_cached("BEGIN")?.execute([])?;
            self.in_transaction = true;
        }
        if !self.in_decision {
            if self.decision_savepoint() {
                self.connection.prepare_cached("SAVEPOINT tern_decision")?.execute([])?;
                self.in_savepoint = true;
            }
            self.in_decision = true;
        }
        Ok(())
    }

    /// The write or commit that failed, if one did, and how many decisions' writes it undid
    /// (1: the decision's own; more when SQLite rolled back a transaction that held earlier
    /// decisions not yet committed).
    pub fn failure(&self) -> Option<(&StoreError, u32)> {
        self.failure.as_ref().map(|(error, undone)| (error, *undone))
    }

    /// Undoes the writes of the decision after a statement of it failed (all of the open
    /// transaction after a failed commit, or when SQLite rolled it back by itself), and
    /// refuses writes from now on.
    fn fail(&mut self, error: rusqlite::Error) -> StoreError {
        let error = self.error(error);
        let mut undone = 1;
        if !self.connection.is_autocommit() {
            let partial = self.in_savepoint
                && self
                    .connection
                    .execute_batch("ROLLBACK TO tern_decision; RELEASE tern_decision")
                    .is_ok();
            if !partial {
                let _ = self.connection.execute_batch("ROLLBACK");
            }
        }
        if self.connection.is_autocommit() {
            // The transaction is gone, with the decisions it gathered.
            undone += self.decisions_pending;
            self.in_transaction = false;
            self.decisions_pending = 0;
            self.pending_commits = 0;
        }
        self.in_decision = false;
        self.in_savepoint = false;
        // The counters belong to the decisions just undone; the last committed ones stay.
        self.pending_epmem_counters = None;
        if self.failure.is_none() {
            self.failure = Some((error.clone(), undone));
        }
        error
    }

    /// Limits the file to its current size and `extra_pages` more pages (SQLite's
    /// `max_page_count`, which lasts as long as the connection), so that a test can fill it.
    pub fn limit_growth(&mut self, extra_pages: u64) -> Result<(), StoreError> {
        let result = (|| {
            let pages: i64 =
                self.connection.query_row("PRAGMA page_count", [], |row| row.get(0))?;
            let limit = pages.saturating_add(extra_pages as i64);
            self.connection.query_row(&format!("PRAGMA max_page_count = {limit}"), [], |_| Ok(()))
        })();
        result.map_err(|error| self.error(error))
    }

    /// Commits what was written since the last commit (nothing to do if nothing was). With
    /// `lazy_commit` only `force` commits.
    pub fn commit(&mut self, force: bool) -> Result<(), StoreError> {
        // The decision's writes, with episodic memory's counters, join the transaction whole.
        if self.in_decision {
            // A memory database is never opened again, so its counters are written only when
            // it is told to commit (as it closes), not with every decision.
            let lasting = force || self.location != Location::Memory;
            let counters = self.pending_epmem_counters.take().filter(|_| lasting);
            let released = counters
                .map_or(Ok(()), |(time, next_node)| {
                    Self::write_epmem_counters(&self.connection, time, next_node)
                })
                .and_then(|()| {
                    if self.in_savepoint {
                        self.connection.prepare_cached("RELEASE tern_decision")?.execute([])?;
                    }
                    Ok(())
                });
            if let Err(error) = released {
                return Err(self.fail(error));
            }
            self.in_decision = false;
            self.in_savepoint = false;
            self.decisions_pending += 1;
        }
        if !self.in_transaction || (self.lazy_commit && !force) {
            return Ok(());
        }
        // Nothing outlives an in-memory database, so it commits in batches of
        // [`MEMORY_COMMIT_WINDOW`] (a file database commits every time it is asked).
        if self.location == Location::Memory && !force {
            self.pending_commits += 1;
            if self.pending_commits < MEMORY_COMMIT_WINDOW {
                return Ok(());
            }
        }
        self.pending_commits = 0;
        let result = self.connection.prepare_cached("COMMIT").and_then(|mut s| s.execute([]));
        match result {
            Ok(_) => {
                self.in_transaction = false;
                self.decisions_pending = 0;
                Ok(())
            }
            Err(error) => {
                // The decision was released into the transaction, so it counts among those
                // undone, not on top of them.
                self.decisions_pending = self.decisions_pending.saturating_sub(1);
                Err(self.fail(error))
            }
        }
    }

    /// Writes a copy of the database to `path` (`smem --backup`), a database in the same
    /// schema that `--set database file` and `--set path` open like this one. What was
    /// written is committed first; the copy is made with SQLite's `VACUUM INTO` into a file
    /// beside `path` and renamed over it, so an existing file at `path` is replaced whole or
    /// not at all. The database's own file is refused as a destination.
    #[allow(
        clippy::disallowed_methods,
        reason = "this module is the runtime's one place that writes database files"
    )]
    pub fn backup_to(&mut self, path: &Path) -> Result<(), StoreError> {
        if let Some((failure, _)) = &self.failure {
            return Err(failure.clone());
        }
        let destination = path.display().to_string();
        let memory = self.memory;
        let io_error =
            |message: String| StoreError::Sqlite { memory, path: destination.clone(), message };
        if let Location::File(own) = &self.location
            && let (Ok(own), Ok(target)) = (own.canonicalize(), path.canonicalize())
            && own == target
        {
            return Err(io_error("is the database itself; choose another file".into()));
        }
        self.commit(true)?;
        let mut partial = path.as_os_str().to_owned();
        partial.push(".tern-partial");
        let partial = PathBuf::from(partial);
        if partial.exists() {
            std::fs::remove_file(&partial).map_err(|error| io_error(error.to_string()))?;
        }
        let Some(partial_text) = partial.to_str() else {
            return Err(io_error("the path is not valid UTF-8".into()));
        };
        self.connection
            .execute("VACUUM INTO ?1", params![partial_text])
            .map_err(|error| sqlite_error(memory, &destination, error))?;
        std::fs::rename(&partial, path).map_err(|error| {
            let _ = std::fs::remove_file(&partial);
            io_error(error.to_string())
        })
    }

    /// Runs one write in the decision's savepoint; a failure undoes the decision's writes.
    fn write(
        &mut self,
        f: impl FnOnce(&Connection) -> rusqlite::Result<()>,
    ) -> Result<(), StoreError> {
        if let Some((failure, _)) = &self.failure {
            return Err(failure.clone());
        }
        let result = self.begin().and_then(|()| f(&self.connection));
        result.map_err(|error| self.fail(error))
    }

    fn set_meta(connection: &Connection, key: &str, value: i64) -> rusqlite::Result<()> {
        connection
            .prepare_cached("INSERT OR REPLACE INTO tern_meta (key, value) VALUES (?1, ?2)")?
            .execute(params![key, value])?;
        Ok(())
    }

    fn meta(&self, key: &str) -> rusqlite::Result<Option<i64>> {
        match self.connection.query_row(
            "SELECT value FROM tern_meta WHERE key = ?1",
            params![key],
            |row| row.get(0),
        ) {
            Ok(value) => Ok(Some(value)),
            Err(rusqlite::Error::QueryReturnedNoRows) => Ok(None),
            Err(error) => Err(error),
        }
    }

    /// SQLite's version, for `--stats`.
    pub fn sqlite_version() -> &'static str {
        rusqlite::version()
    }

    // -----------------------------------------------------------------------------------------
    // Semantic memory
    // -----------------------------------------------------------------------------------------

    /// Everything a semantic memory database holds.
    pub fn load_smem(&self) -> Result<SmemSnapshot, StoreError> {
        self.load_smem_inner().map_err(|error| self.load_error(error))
    }

    fn load_smem_inner(&self) -> Result<SmemSnapshot, LoadError> {
        let mut ltis: Vec<StoredLti> = Vec::new();
        let mut index = rustc_hash::FxHashMap::default();
        let mut statement = self
            .connection
            .prepare("SELECT lti, activation, sequence FROM smem_ltis ORDER BY lti")?;
        let rows = statement.query_map([], |row| {
            Ok((row.get::<_, i64>(0)?, row.get::<_, f64>(1)?, row.get::<_, i64>(2)?))
        })?;
        for row in rows {
            let (lti, activation, sequence) = row?;
            index.insert(lti, ltis.len());
            ltis.push(StoredLti {
                lti: lti as u64,
                activation,
                sequence: sequence.max(0) as u64,
                augmentations: Vec::new(),
            });
        }
        let mut statement = self.connection.prepare(
            "SELECT lti, attr_kind, attr, value_kind, value FROM smem_augmentations
             ORDER BY lti, position",
        )?;
        let rows = statement.query_map([], |row| {
            Ok((
                row.get::<_, i64>(0)?,
                row.get::<_, i64>(1)?,
                row.get::<_, Value>(2)?,
                row.get::<_, i64>(3)?,
                row.get::<_, Value>(4)?,
            ))
        })?;
        for row in rows {
            let (lti, attr_kind, attr, value_kind, value) = row?;
            let position = *index.get(&lti).ok_or_else(|| {
                LoadError::Unreadable(format!("an augmentation of @{lti} with no such LTI"))
            })?;
            let augmentation = decode_augmentation(lti as u64, attr_kind, attr, value_kind, value)?;
            ltis[position].augmentations.push(augmentation);
        }
        let max_cycle = self.meta("smem_max_cycle")?.map(|v| v.max(1) as u64);
        Ok(SmemSnapshot { ltis, max_cycle })
    }

    /// One LTI with its augmentations in store order, read where it lies.
    pub fn smem_lti(&self, lti: u64) -> Result<Option<StoredLti>, StoreError> {
        self.smem_lti_inner(lti).map_err(|error| self.load_error(error))
    }

    fn smem_lti_inner(&self, lti: u64) -> Result<Option<StoredLti>, LoadError> {
        let Some((activation, sequence)) = self.smem_lti_header_inner(lti)? else {
            return Ok(None);
        };
        let mut statement = self.connection.prepare_cached(
            "SELECT attr_kind, attr, value_kind, value FROM smem_augmentations
             WHERE lti = ?1 ORDER BY position",
        )?;
        let rows = statement.query_map(params![lti as i64], |row| {
            Ok((
                row.get::<_, i64>(0)?,
                row.get::<_, Value>(1)?,
                row.get::<_, i64>(2)?,
                row.get::<_, Value>(3)?,
            ))
        })?;
        let mut augmentations = Vec::new();
        for row in rows {
            let (attr_kind, attr, value_kind, value) = row?;
            augmentations.push(decode_augmentation(lti, attr_kind, attr, value_kind, value)?);
        }
        Ok(Some(StoredLti { lti, activation, sequence, augmentations }))
    }

    /// An LTI's activation and sequence, if it exists.
    pub fn smem_lti_header(&self, lti: u64) -> Result<Option<(f64, u64)>, StoreError> {
        self.smem_lti_header_inner(lti).map_err(|error| self.load_error(error))
    }

    fn smem_lti_header_inner(&self, lti: u64) -> Result<Option<(f64, u64)>, LoadError> {
        let Ok(key) = i64::try_from(lti) else { return Ok(None) };
        let mut statement = self
            .connection
            .prepare_cached("SELECT activation, sequence FROM smem_ltis WHERE lti = ?1")?;
        let mut rows = statement.query(params![key])?;
        match rows.next()? {
            Some(row) => Ok(Some((row.get::<_, f64>(0)?, row.get::<_, i64>(1)?.max(0) as u64))),
            None => Ok(None),
        }
    }

    /// The position after an LTI's last augmentation (0 if it has none).
    pub fn smem_next_position(&self, lti: u64) -> Result<usize, StoreError> {
        let position: rusqlite::Result<Option<i64>> = self
            .connection
            .prepare_cached("SELECT MAX(position) FROM smem_augmentations WHERE lti = ?1")
            .and_then(|mut statement| {
                statement.query_row(params![lti as i64], |row| row.get::<_, Option<i64>>(0))
            });
        position
            .map(|last| last.and_then(|last| usize::try_from(last).ok()).map_or(0, |last| last + 1))
            .map_err(|e| self.error(e))
    }

    /// How many LTIs and augmentations the database holds.
    pub fn smem_counts(&self) -> Result<(usize, usize), StoreError> {
        let count = |sql: &str| -> rusqlite::Result<usize> {
            self.connection
                .query_row(sql, [], |row| row.get::<_, i64>(0))
                .map(|n| n.max(0) as usize)
        };
        let ltis = count("SELECT count(*) FROM smem_ltis").map_err(|e| self.error(e))?;
        let augmentations =
            count("SELECT count(*) FROM smem_augmentations").map_err(|e| self.error(e))?;
        Ok((ltis, augmentations))
    }

    /// The largest LTI number, 0 if there is none.
    pub fn smem_max_lti(&self) -> Result<u64, StoreError> {
        self.connection
            .prepare_cached("SELECT MAX(lti) FROM smem_ltis")
            .and_then(|mut statement| statement.query_row([], |row| row.get::<_, Option<i64>>(0)))
            .map(|lti| lti.map_or(0, |lti| lti.max(0) as u64))
            .map_err(|error| self.error(error))
    }

    /// The largest sequence of an LTI (0 if there is none), and whether it had to be counted.
    /// The trigger `smem_ltis_max_sequence` keeps it in `tern_meta` as LTIs are written (by
    /// any Tern that opens the file, as the trigger is the file's), so opening reads one row;
    /// a database written before the trigger was kept has no such row, and its LTIs are read
    /// to find it, once ([`Database::smem_keep_max_sequence`] then keeps it).
    pub fn smem_max_sequence(&self) -> Result<(u64, bool), StoreError> {
        if let Some(sequence) = self.meta("smem_max_sequence").map_err(|e| self.error(e))? {
            return Ok((sequence.max(0) as u64, false));
        }
        self.connection
            .query_row("SELECT MAX(sequence) FROM smem_ltis", [], |row| {
                row.get::<_, Option<i64>>(0)
            })
            .map(|sequence| (sequence.map_or(0, |sequence| sequence.max(0) as u64), true))
            .map_err(|error| self.error(error))
    }

    /// The recency counter as last written, if it was.
    pub fn smem_max_cycle(&self) -> Result<Option<u64>, StoreError> {
        self.meta("smem_max_cycle")
            .map(|value| value.map(|v| v.max(1) as u64))
            .map_err(|error| self.error(error))
    }

    /// The best matches of a cue query, best first, at most `limit`: the LTIs that have every
    /// positive element, none of the negative ones, a numeric value passing each math test,
    /// and are not prohibited; ordered by the math query's maxima and minima, then by
    /// activation, then by sequence (the most recently stored first).
    ///
    /// The required elements are sampled through the `smem_augmentations_by_value` index (see
    /// [`Database::smem_candidates`]) to find the one with the fewest rows. When one has a
    /// single row, its LTI is the only candidate, and one statement checks that LTI's other
    /// elements through the primary key, which holds an LTI's few rows together; else the
    /// statement is driven by the rows of the rarest element, with the same checks per
    /// candidate. An element no row has fails the query at once. The statement gives the
    /// candidates that pass every test with their ordering keys; each LTI is kept once and
    /// the best `limit` are chosen here, which spares SQLite the two temporary b-trees a
    /// `DISTINCT ... ORDER BY` builds for every query. `plans` keeps each shape's statement
    /// text and the elements known to have many rows ([`QueryPlans`]); neither changes an
    /// answer.
    pub fn smem_query(
        &self,
        query: &StoredQuery<'_>,
        limit: usize,
        plans: &mut QueryPlans,
    ) -> Result<Vec<u64>, StoreError> {
        self.smem_query_inner(query, limit, plans).map_err(|error| self.error(error))
    }

    /// The rows that have the cue element, up to two, through the index by value: how many
    /// there are (0, 1 or 2), and the LTI of the first. The limit is written into the text:
    /// SQLite plans with a bound LIMIT's value, and would prepare the statement anew at every
    /// sample. One statement for each shape of element (with a value or without), prepared
    /// once.
    fn smem_sample(&self, element: &StoredCue<'_>) -> rusqlite::Result<(usize, i64)> {
        let (attr_kind, attr) = element.attr.encode();
        let mut statement;
        let mut rows = match element.value {
            None => {
                statement = self.connection.prepare_cached(
                    "SELECT lti FROM smem_augmentations WHERE attr_kind = ?1 AND attr = ?2 LIMIT 2",
                )?;
                statement.query(params![attr_kind, attr])?
            }
            Some(value) => {
                let (value_kind, value) = value.encode();
                statement = self.connection.prepare_cached(
                    "SELECT lti FROM smem_augmentations
                     WHERE attr_kind = ?1 AND attr = ?2 AND value_kind = ?3 AND value = ?4 LIMIT 2",
                )?;
                statement.query(params![attr_kind, attr, value_kind, value])?
            }
        };
        let mut count = 0;
        let mut first = 0;
        while let Some(row) = rows.next()? {
            if count == 0 {
                first = row.get(0)?;
            }
            count += 1;
        }
        Ok((count, first))
    }

    /// How many rows have the cue element, counted up to [`QUERY_SAMPLE`], through the index
    /// by value (the limit is in the text, as in [`Database::smem_sample`]).
    fn smem_wide_count(&self, element: &StoredCue<'_>) -> rusqlite::Result<i64> {
        const _: () = assert!(QUERY_SAMPLE == 64);
        let (attr_kind, attr) = element.attr.encode();
        match element.value {
            None => self
                .connection
                .prepare_cached(
                    "SELECT count(*) FROM (SELECT 1 FROM smem_augmentations
                     WHERE attr_kind = ?1 AND attr = ?2 LIMIT 64)",
                )?
                .query_row(params![attr_kind, attr], |row| row.get(0)),
            Some(value) => {
                let (value_kind, value) = value.encode();
                self.connection
                    .prepare_cached(
                        "SELECT count(*) FROM (SELECT 1 FROM smem_augmentations
                         WHERE attr_kind = ?1 AND attr = ?2 AND value_kind = ?3 AND value = ?4
                         LIMIT 64)",
                    )?
                    .query_row(params![attr_kind, attr, value_kind, value], |row| row.get(0))
            }
        }
    }

    /// Where a query's candidates come from (see [`Candidates`]). Elements with a value are
    /// sampled first, as they are the likelier to be rare. Each is sampled up to two rows: an
    /// element with none fails the query, and one with a single row gives the only candidate,
    /// so sampling stops there, and a cue such as a name and a type costs one or two short
    /// samples. An element `plans` knows to have many rows is not sampled again. Only when
    /// every element has at least two rows are they counted up to [`QUERY_SAMPLE`] to choose
    /// the rarest (and the count is kept in `plans`). Which element drives changes the work,
    /// not the answer.
    fn smem_candidates(
        &self,
        required: &[StoredCue<'_>],
        plans: &mut QueryPlans,
    ) -> rusqlite::Result<Candidates> {
        let mut counting: Vec<usize> = (0..required.len()).collect();
        counting.sort_by_key(|&index| required[index].value.is_none());
        for &index in &counting {
            if plans.common(&required[index]).is_some() {
                continue;
            }
            match self.smem_sample(&required[index])? {
                (0, _) => return Ok(Candidates::None),
                (1, lti) => return Ok(Candidates::One { element: index, lti }),
                _ => plans.remember_common(&required[index], None),
            }
        }
        if counting.len() == 1 {
            return Ok(Candidates::Rows { driver: counting[0] });
        }
        let mut driver = counting[0];
        let mut fewest = i64::MAX;
        for index in counting {
            let count = match plans.common(&required[index]).flatten() {
                Some(count) => count,
                None => {
                    let count = self.smem_wide_count(&required[index])?;
                    plans.remember_common(&required[index], Some(count));
                    count
                }
            };
            if count < fewest {
                fewest = count;
                driver = index;
            }
        }
        Ok(Candidates::Rows { driver })
    }

    fn smem_query_inner(
        &self,
        query: &StoredQuery<'_>,
        limit: usize,
        plans: &mut QueryPlans,
    ) -> rusqlite::Result<Vec<u64>> {
        let mut required: Vec<StoredCue<'_>> = query.positive.clone();
        required.extend(query.math.iter().map(|&(attr, _)| StoredCue { attr, value: None }));
        if required.is_empty() || limit == 0 {
            return Ok(Vec::new());
        }
        let candidates = self.smem_candidates(&required, plans)?;
        if candidates == Candidates::None {
            return Ok(Vec::new());
        }
        let sql = plans.text(query, &required, candidates);
        let values = query_values(query, &required, candidates);
        let mut statement = self.connection.prepare_cached(sql)?;
        let mut rows = statement.query(rusqlite::params_from_iter(values.iter()))?;
        // Whether each ordering key (a `^max` or `^min`) is largest first.
        let descending: Vec<bool> = query
            .math
            .iter()
            .filter_map(|(_, test)| match test {
                MathTest::Max => Some(true),
                MathTest::Min => Some(false),
                _ => None,
            })
            .collect();
        // The candidates, each LTI once (an LTI has as many rows of the driver as it has
        // values for a driver without one, or copies of the augmentation).
        let mut seen: FxHashSet<i64> = FxHashSet::default();
        let mut found: Vec<Candidate> = Vec::new();
        while let Some(row) = rows.next()? {
            let lti: i64 = row.get(0)?;
            if !seen.insert(lti) {
                continue;
            }
            let mut keys = Vec::with_capacity(descending.len());
            for index in 0..descending.len() {
                keys.push(row.get::<_, f64>(3 + index)?);
            }
            found.push(Candidate { lti, activation: row.get(1)?, sequence: row.get(2)?, keys });
        }
        Ok(best_candidates(found, &descending, limit))
    }

    /// Writes an LTI's activation and sequence (making the LTI if it is new).
    pub fn smem_put_lti(
        &mut self,
        lti: u64,
        activation: f64,
        sequence: u64,
    ) -> Result<(), StoreError> {
        self.write(|connection| {
            connection
                .prepare_cached(
                    "INSERT OR REPLACE INTO smem_ltis (lti, activation, sequence) VALUES (?1, ?2, ?3)",
                )?
                .execute(params![lti as i64, activation, sequence as i64])?;
            Ok(())
        })
    }

    /// Sets the activation of an LTI that exists (nothing happens to one that does not).
    pub fn smem_set_activation(&mut self, lti: u64, activation: f64) -> Result<(), StoreError> {
        self.write(|connection| {
            connection
                .prepare_cached("UPDATE smem_ltis SET activation = ?2 WHERE lti = ?1")?
                .execute(params![lti as i64, activation])?;
            Ok(())
        })
    }

    /// Writes augmentations of an LTI from `position` on; with `replace`, the old ones go first.
    pub fn smem_write_augmentations(
        &mut self,
        lti: u64,
        position: usize,
        augmentations: &[(Stored, Stored)],
        replace: bool,
    ) -> Result<(), StoreError> {
        self.write(|connection| {
            if replace {
                connection
                    .prepare_cached("DELETE FROM smem_augmentations WHERE lti = ?1")?
                    .execute(params![lti as i64])?;
            }
            let mut insert = connection.prepare_cached(
                "INSERT OR REPLACE INTO smem_augmentations
                 (lti, position, attr_kind, attr, value_kind, value) VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
            )?;
            for (offset, (attr, value)) in augmentations.iter().enumerate() {
                let (attr_kind, attr) = attr.encode();
                let (value_kind, value) = value.encode();
                insert.execute(params![
                    lti as i64,
                    (position + offset) as i64,
                    attr_kind,
                    attr,
                    value_kind,
                    value
                ])?;
            }
            Ok(())
        })
    }

    pub fn smem_set_max_cycle(&mut self, max_cycle: u64) -> Result<(), StoreError> {
        self.write(|connection| Self::set_meta(connection, "smem_max_cycle", max_cycle as i64))
    }

    /// Writes the largest sequence of an LTI, which the trigger `smem_ltis_max_sequence` keeps
    /// from then on (see [`Database::smem_max_sequence`]).
    pub fn smem_keep_max_sequence(&mut self, sequence: u64) -> Result<(), StoreError> {
        self.write(|connection| Self::set_meta(connection, "smem_max_sequence", sequence as i64))
    }

    /// Removes every semantic memory (`smem --clear`).
    pub fn smem_clear(&mut self) -> Result<(), StoreError> {
        self.write(|connection| {
            connection.execute_batch(
                "DELETE FROM smem_augmentations; DELETE FROM smem_ltis;
                 DELETE FROM tern_meta WHERE key LIKE 'smem_%';
                 INSERT INTO tern_meta (key, value) VALUES ('smem_max_sequence', 0);",
            )
        })
    }

    // -----------------------------------------------------------------------------------------
    // Episodic memory
    // -----------------------------------------------------------------------------------------

    /// Everything an episodic memory database holds.
    pub fn load_epmem(&self) -> Result<EpmemSnapshot, StoreError> {
        self.load_epmem_inner().map_err(|error| self.load_error(error))
    }

    fn load_epmem_inner(&self) -> Result<EpmemSnapshot, LoadError> {
        let (time, next_node) = match self.pending_epmem_counters {
            Some((time, next_node)) => (Some(time), Some(next_node)),
            None => (
                self.meta("epmem_time")?.map(|v| v.max(1) as u64),
                self.meta("epmem_next_node")?.map(|v| v.max(1) as u64),
            ),
        };
        let mut node_ltis = Vec::new();
        let mut statement = self
            .connection
            .prepare("SELECT node, lti FROM epmem_nodes WHERE lti IS NOT NULL ORDER BY node")?;
        for row in
            statement.query_map([], |row| Ok((row.get::<_, i64>(0)?, row.get::<_, i64>(1)?)))?
        {
            let (node, lti) = row?;
            node_ltis.push((node as u64, lti as u64));
        }
        let mut elements: Vec<StoredElement> = Vec::new();
        let mut index = rustc_hash::FxHashMap::default();
        let mut statement = self.connection.prepare(
            "SELECT element, parent, attr_kind, attr, child, value_kind, value FROM epmem_elements
             ORDER BY element",
        )?;
        let rows = statement.query_map([], |row| {
            Ok((
                row.get::<_, i64>(0)?,
                row.get::<_, i64>(1)?,
                row.get::<_, i64>(2)?,
                row.get::<_, Value>(3)?,
                row.get::<_, Option<i64>>(4)?,
                row.get::<_, Option<i64>>(5)?,
                row.get::<_, Value>(6)?,
            ))
        })?;
        for row in rows {
            let (element, parent, attr_kind, attr, child, value_kind, value) = row?;
            let (attr, target) =
                decode_element(element, attr_kind, attr, child, value_kind, value)?;
            index.insert(element, elements.len());
            elements.push(StoredElement {
                element: element as u64,
                parent: parent as u64,
                attr,
                target,
                intervals: Vec::new(),
            });
        }
        let mut statement = self
            .connection
            .prepare("SELECT element, start, end FROM epmem_intervals ORDER BY element, start")?;
        let rows = statement.query_map([], |row| {
            Ok((row.get::<_, i64>(0)?, row.get::<_, i64>(1)?, row.get::<_, Option<i64>>(2)?))
        })?;
        for row in rows {
            let (element, start, end) = row?;
            let position = *index.get(&element).ok_or_else(|| {
                LoadError::Unreadable(format!("an interval of element {element}, which is missing"))
            })?;
            elements[position].intervals.push((start as u64, end.map(|e| e as u64)));
        }
        Ok(EpmemSnapshot { time, next_node, node_ltis, elements })
    }

    /// The counters episodic memory keeps: the next episode and the next node, if written
    /// (the decision's own, not yet released, first).
    pub fn epmem_counters(&self) -> Result<(Option<u64>, Option<u64>), StoreError> {
        if let Some((time, next_node)) = self.pending_epmem_counters {
            return Ok((Some(time), Some(next_node)));
        }
        let read = || -> rusqlite::Result<(Option<u64>, Option<u64>)> {
            Ok((
                self.meta("epmem_time")?.map(|v| v.max(1) as u64),
                self.meta("epmem_next_node")?.map(|v| v.max(1) as u64),
            ))
        };
        read().map_err(|error| self.error(error))
    }

    /// The largest element number (0 when there is none); it is the table's key, so this
    /// reads one row.
    pub fn epmem_max_element(&self) -> Result<u64, StoreError> {
        self.epmem_max("SELECT max(element) FROM epmem_elements")
    }

    /// The largest child node (0 when there is none). No index has `child` first, so this
    /// reads the whole table: only for a file without the counter of the next node.
    pub fn epmem_max_child(&self) -> Result<u64, StoreError> {
        self.epmem_max("SELECT max(child) FROM epmem_elements")
    }

    fn epmem_max(&self, sql: &str) -> Result<u64, StoreError> {
        self.connection
            .prepare_cached(sql)
            .and_then(|mut statement| statement.query_row([], |row| row.get::<_, Option<i64>>(0)))
            .map(|max| max.map_or(0, |max| max.max(0) as u64))
            .map_err(|error| self.error(error))
    }

    /// Ends every open interval with episode `last`; an interval opened after it (in an
    /// episode that was never finished) is removed.
    pub fn epmem_end_open_intervals(&mut self, last: u64) -> Result<(), StoreError> {
        self.write(|connection| {
            connection
                .prepare_cached(
                    "UPDATE epmem_intervals SET end = ?1 WHERE end IS NULL AND start <= ?1",
                )?
                .execute(params![last as i64])?;
            connection
                .prepare_cached("DELETE FROM epmem_intervals WHERE end IS NULL")?
                .execute([])?;
            Ok(())
        })
    }

    /// Drops the index of elements by key: a memory that knows every element looks them up
    /// itself, and the index would cost a b-tree insert for every new element. The index is
    /// derived from the table, so a file killed without it gets it back when it next opens.
    pub fn epmem_drop_key_index(&mut self) -> Result<(), StoreError> {
        self.write(|connection| {
            connection.execute_batch("DROP INDEX IF EXISTS epmem_elements_by_key")
        })
    }

    /// Makes the index of elements by key if it is missing (from the whole table, in one go).
    pub fn epmem_make_key_index(&mut self) -> Result<(), StoreError> {
        self.write(|connection| connection.execute_batch(EPMEM_KEY_INDEX))
    }

    /// Whether the index of elements by key is there (for tests).
    #[cfg(test)]
    pub(crate) fn epmem_has_key_index(&self) -> Result<bool, StoreError> {
        self.connection
            .query_row(
                "SELECT count(*) FROM sqlite_master WHERE type = 'index'
                 AND name = 'epmem_elements_by_key'",
                [],
                |row| row.get::<_, i64>(0),
            )
            .map(|count| count > 0)
            .map_err(|error| self.error(error))
    }

    /// Removes a database file and its journals (for tests).
    #[cfg(test)]
    #[allow(clippy::disallowed_methods, reason = "a test removes its own temporary database")]
    pub(crate) fn remove_files(path: &Path) {
        for suffix in ["", "-wal", "-shm", "-journal"] {
            let _ = std::fs::remove_file(format!("{}{suffix}", path.display()));
        }
    }

    /// The element `(parent, attr, target)`, if there is one.
    pub fn epmem_find_element(
        &self,
        parent: u64,
        attr: &Stored,
        target: &StoredTarget,
    ) -> Result<Option<u64>, StoreError> {
        let (attr_kind, attr) = attr.encode();
        let (child, value_kind, value) = target.encode();
        let found = match child {
            Some(child) => self
                .connection
                .prepare_cached(
                    "SELECT element FROM epmem_elements
                     WHERE parent = ?1 AND attr_kind = ?2 AND attr = ?3 AND child = ?4",
                )
                .and_then(|mut statement| {
                    statement
                        .query(params![parent as i64, attr_kind, attr, child])?
                        .next()?
                        .map(|row| row.get::<_, i64>(0))
                        .transpose()
                }),
            None => self
                .connection
                .prepare_cached(
                    "SELECT element FROM epmem_elements
                     WHERE parent = ?1 AND attr_kind = ?2 AND attr = ?3 AND child IS NULL
                     AND value_kind = ?4 AND value = ?5",
                )
                .and_then(|mut statement| {
                    statement
                        .query(params![parent as i64, attr_kind, attr, value_kind, value])?
                        .next()?
                        .map(|row| row.get::<_, i64>(0))
                        .transpose()
                }),
        };
        found.map(|element| element.map(|e| e as u64)).map_err(|error| self.error(error))
    }

    /// The smallest child node of an edge `(parent, attr, child)` for which `taken` is false.
    pub fn epmem_free_child(
        &self,
        parent: u64,
        attr: &Stored,
        taken: impl Fn(u64) -> bool,
    ) -> Result<Option<u64>, StoreError> {
        let (attr_kind, attr) = attr.encode();
        let find = || -> rusqlite::Result<Option<u64>> {
            let mut statement = self.connection.prepare_cached(
                "SELECT child FROM epmem_elements
                 WHERE parent = ?1 AND attr_kind = ?2 AND attr = ?3 AND child IS NOT NULL
                 ORDER BY child",
            )?;
            let mut rows = statement.query(params![parent as i64, attr_kind, attr])?;
            while let Some(row) = rows.next()? {
                let child = row.get::<_, i64>(0)?.max(0) as u64;
                if !taken(child) {
                    return Ok(Some(child));
                }
            }
            Ok(None)
        };
        find().map_err(|error| self.error(error))
    }

    /// The long-term identifier a node is linked to, if any.
    pub fn epmem_node_lti(&self, node: u64) -> Result<Option<u64>, StoreError> {
        self.connection
            .prepare_cached("SELECT lti FROM epmem_nodes WHERE node = ?1")
            .and_then(|mut statement| {
                statement
                    .query(params![node as i64])?
                    .next()?
                    .map(|row| row.get::<_, Option<i64>>(0))
                    .transpose()
            })
            .map(|lti| lti.flatten().map(|l| l.max(0) as u64))
            .map_err(|error| self.error(error))
    }

    /// The edges `(parent, attr, child)` in the order they were made: (element, child node,
    /// the child's long-term identifier).
    pub fn epmem_edges(
        &self,
        parent: u64,
        attr: &Stored,
    ) -> Result<Vec<(u64, u64, Option<u64>)>, StoreError> {
        let (attr_kind, attr) = attr.encode();
        let read = || -> rusqlite::Result<Vec<(u64, u64, Option<u64>)>> {
            let mut statement = self.connection.prepare_cached(
                "SELECT e.element, e.child, n.lti FROM epmem_elements e
                 LEFT JOIN epmem_nodes n ON n.node = e.child
                 WHERE e.parent = ?1 AND e.attr_kind = ?2 AND e.attr = ?3
                 AND e.child IS NOT NULL ORDER BY e.element",
            )?;
            let rows = statement.query_map(params![parent as i64, attr_kind, attr], |row| {
                Ok((
                    row.get::<_, i64>(0)? as u64,
                    row.get::<_, i64>(1)? as u64,
                    row.get::<_, Option<i64>>(2)?.map(|l| l.max(0) as u64),
                ))
            })?;
            rows.collect()
        };
        read().map_err(|error| self.error(error))
    }

    /// An element's intervals that begin before episode `before`, newest first, at most
    /// [`EPMEM_INTERVAL_PAGE`] of them (written into the text, as a bound LIMIT makes SQLite
    /// prepare the statement anew each time); `None` ends an open one.
    pub fn epmem_intervals_before(
        &self,
        element: u64,
        before: u64,
    ) -> Result<Vec<(u64, Option<u64>)>, StoreError> {
        const _: () = assert!(EPMEM_INTERVAL_PAGE == 64);
        let read = || -> rusqlite::Result<Vec<(u64, Option<u64>)>> {
            let mut statement = self.connection.prepare_cached(
                "SELECT start, end FROM epmem_intervals WHERE element = ?1 AND start < ?2
                 ORDER BY start DESC LIMIT 64",
            )?;
            let before = before.min(i64::MAX as u64) as i64;
            let rows = statement.query_map(params![element as i64, before], |row| {
                Ok((row.get::<_, i64>(0)? as u64, row.get::<_, Option<i64>>(1)?.map(|e| e as u64)))
            })?;
            rows.collect()
        };
        read().map_err(|error| self.error(error))
    }

    /// Every element of episode `episode` (whatever it hangs from), in element order. The
    /// intervals that contain it are found through two indexes: the short ones by their end,
    /// which lies within [`SHORT_INTERVAL`] episodes after it, and the long and open ones
    /// through a partial index of their own, so the cost is the episode's size and the
    /// number of long intervals, not the number of episodes.
    pub fn epmem_present(&self, episode: u64) -> Result<Vec<PresentElement>, StoreError> {
        self.epmem_present_inner(episode).map_err(|error| self.load_error(error))
    }

    fn epmem_present_inner(&self, episode: u64) -> Result<Vec<PresentElement>, LoadError> {
        let time = episode.min(i64::MAX as u64 / 2) as i64;
        let mut statement = self.connection.prepare_cached(
            "SELECT e.element, e.parent, e.attr_kind, e.attr, e.child, e.value_kind, e.value,
                    n.lti, i.start, i.end
             FROM (SELECT element, start, end FROM epmem_intervals
                   WHERE end >= ?1 AND end < ?1 + 64 AND start <= ?1 AND end - start < 64
                   UNION ALL
                   SELECT element, start, end FROM epmem_intervals
                   WHERE (end IS NULL OR end - start >= 64) AND start <= ?1
                   AND (end IS NULL OR end >= ?1)) i
             CROSS JOIN epmem_elements e ON e.element = i.element
             LEFT JOIN epmem_nodes n ON n.node = e.child
             ORDER BY e.element",
        )?;
        const _: () = assert!(SHORT_INTERVAL == 64);
        let rows = statement.query_map(params![time], |row| {
            Ok((
                row.get::<_, i64>(0)?,
                row.get::<_, i64>(1)?,
                row.get::<_, i64>(2)?,
                row.get::<_, Value>(3)?,
                row.get::<_, Option<i64>>(4)?,
                row.get::<_, Option<i64>>(5)?,
                row.get::<_, Value>(6)?,
                row.get::<_, Option<i64>>(7)?,
                row.get::<_, i64>(8)?,
                row.get::<_, Option<i64>>(9)?,
            ))
        })?;
        let mut present = Vec::new();
        for row in rows {
            let (element, parent, attr_kind, attr, child, value_kind, value, lti, start, end) =
                row?;
            let (attr, target) =
                decode_element(element, attr_kind, attr, child, value_kind, value)?;
            present.push(PresentElement {
                element: element as u64,
                parent: parent as u64,
                attr,
                target,
                lti: lti.map(|l| l.max(0) as u64),
                start: start as u64,
                end: end.map(|e| e as u64),
            });
        }
        Ok(present)
    }

    /// Writes an interval as it is (for a copy of a database).
    pub fn epmem_put_interval(
        &mut self,
        element: u64,
        start: u64,
        end: Option<u64>,
    ) -> Result<(), StoreError> {
        self.write(|connection| {
            connection
                .prepare_cached(
                    "INSERT OR REPLACE INTO epmem_intervals (element, start, end) VALUES (?1, ?2, ?3)",
                )?
                .execute(params![element as i64, start as i64, end.map(|e| e as i64)])?;
            Ok(())
        })
    }

    /// Writes episodic memory's counters with the decision's writes (for a copy of a
    /// database, whose episodes are written without [`Database::epmem_episode`]).
    pub fn epmem_set_counters(&mut self, time: u64, next_node: u64) -> Result<(), StoreError> {
        self.write(|connection| Self::write_epmem_counters(connection, time, next_node))
    }

    pub fn epmem_add_node(&mut self, node: u64, lti: Option<u64>) -> Result<(), StoreError> {
        self.write(|connection| {
            connection
                .prepare_cached("INSERT OR REPLACE INTO epmem_nodes (node, lti) VALUES (?1, ?2)")?
                .execute(params![node as i64, lti.map(|l| l as i64)])?;
            Ok(())
        })
    }

    pub fn epmem_add_element(
        &mut self,
        element: u64,
        parent: u64,
        attr: &Stored,
        target: &StoredTarget,
    ) -> Result<(), StoreError> {
        self.epmem_add_elements(&[(element, parent, attr.clone(), target.clone())])
    }

    /// Writes new elements (element, parent, attribute, target), a row a statement: a
    /// multi-row insert into `epmem_elements` makes SQLite journal the pages it changes (see
    /// [`ROWS_A_STATEMENT`]), which costs more than the statements it saves.
    pub fn epmem_add_elements(
        &mut self,
        elements: &[(u64, u64, Stored, StoredTarget)],
    ) -> Result<(), StoreError> {
        self.write(|connection| {
            let mut insert = connection.prepare_cached(
                "INSERT OR IGNORE INTO epmem_elements
                 (element, parent, attr_kind, attr, child, value_kind, value)
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)",
            )?;
            for (element, parent, attr, target) in elements {
                let (attr_kind, attr) = attr.encode();
                let (child, value_kind, value) = target.encode();
                insert.execute(params![
                    *element as i64,
                    *parent as i64,
                    attr_kind,
                    attr,
                    child,
                    value_kind,
                    value
                ])?;
            }
            Ok(())
        })
    }

    /// Closes the interval of an element that began at `start`.
    pub fn epmem_close_interval(
        &mut self,
        element: u64,
        start: u64,
        end: u64,
    ) -> Result<(), StoreError> {
        self.write(|connection| {
            connection
                .prepare_cached(
                    "UPDATE epmem_intervals SET end = ?3 WHERE element = ?1 AND start = ?2",
                )?
                .execute(params![element as i64, start as i64, end as i64])?;
            Ok(())
        })
    }

    /// Writes one episode's changes: the intervals the database holds open that ended with the
    /// episode before (element and start); the counters (the next episode, the next node) go
    /// with the next commit. The intervals that begin with the episode are written when they
    /// close, or before a file database commits ([`Database::epmem_put_intervals`]).
    pub fn epmem_episode(
        &mut self,
        episode: u64,
        closed: &[(u64, u64)],
        time: u64,
        next_node: u64,
    ) -> Result<(), StoreError> {
        self.write(|connection| {
            if !closed.is_empty() {
                let mut update = connection.prepare_cached(
                    "UPDATE epmem_intervals SET end = ?3 WHERE element = ?1 AND start = ?2",
                )?;
                let end = episode.saturating_sub(1) as i64;
                for &(element, start) in closed {
                    update.execute(params![element as i64, start as i64, end])?;
                }
            }
            Ok(())
        })?;
        // The counters change with every episode but only matter once committed.
        self.pending_epmem_counters = Some((time, next_node));
        Ok(())
    }

    /// Writes intervals (element, start, end) as they are, `None` ending an open one: up to
    /// [`ROWS_A_STATEMENT`] rows a statement, one statement prepared for each number of
    /// rows.
    pub fn epmem_put_intervals(
        &mut self,
        intervals: &[(u64, u64, Option<u64>)],
    ) -> Result<(), StoreError> {
        self.write(|connection| {
            // The statements' text, made once for each number of rows.
            static INSERTS: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
            let inserts = INSERTS.get_or_init(|| {
                (1..=ROWS_A_STATEMENT)
                    .map(|rows| {
                        rows_sql(
                            "INSERT OR IGNORE INTO epmem_intervals (element, start, end) VALUES ",
                            3,
                            rows,
                        )
                    })
                    .collect()
            });
            for chunk in intervals.chunks(ROWS_A_STATEMENT) {
                let mut statement = connection.prepare_cached(&inserts[chunk.len() - 1])?;
                for (index, &(element, start, end)) in chunk.iter().enumerate() {
                    let at = index * 3;
                    statement.raw_bind_parameter(at + 1, element as i64)?;
                    statement.raw_bind_parameter(at + 2, start as i64)?;
                    statement.raw_bind_parameter(at + 3, end.map(|end| end as i64))?;
                }
                statement.raw_execute()?;
            }
            Ok(())
        })
    }

    fn write_epmem_counters(
        connection: &Connection,
        time: u64,
        next_node: u64,
    ) -> rusqlite::Result<()> {
        connection
            .prepare_cached(
                "INSERT OR REPLACE INTO tern_meta (key, value)
                 VALUES ('epmem_time', ?1), ('epmem_next_node', ?2)",
            )?
            .execute(params![time as i64, next_node as i64])?;
        Ok(())
    }

    /// Removes every episode (`epmem --init` on a database opened with `append off`).
    pub fn epmem_clear(&mut self) -> Result<(), StoreError> {
        self.pending_epmem_counters = None;
        self.write(|connection| {
            connection.execute_batch(
                "DELETE FROM epmem_intervals; DELETE FROM epmem_elements; DELETE FROM epmem_nodes;
                 DELETE FROM tern_meta WHERE key LIKE 'epmem_%';",
            )
        })
    }
}

impl Drop for Database {
    fn drop(&mut self) {
        // Whatever was written is kept when the memory closes, lazy or not. A failure here has
        // nowhere to go: the next open sees the last commit that went through.
        let _ = self.commit(true);
    }
}

/// An LTI that passes every test of a cue query, with what orders it among the others.
#[derive(Debug)]
struct Candidate {
    lti: i64,
    activation: f64,
    sequence: i64,
    /// The values of the `^max` and `^min` tests, in the query's order.
    keys: Vec<f64>,
}

/// Orders two candidates as a query ranks them (the better first): by each key (largest
/// first for `^max`, smallest for `^min`), then the higher activation, then the later
/// sequence. Floats compare as SQLite compares REALs (`-0.0` equals `0.0`); a NaN, which no
/// key or activation holds, would count as equal.
fn rank(a: &Candidate, b: &Candidate, descending: &[bool]) -> std::cmp::Ordering {
    use std::cmp::Ordering;
    let floats = |x: f64, y: f64| x.partial_cmp(&y).unwrap_or(Ordering::Equal);
    for (index, &down) in descending.iter().enumerate() {
        let order = floats(a.keys[index], b.keys[index]);
        let order = if down { order.reverse() } else { order };
        if order != Ordering::Equal {
            return order;
        }
    }
    floats(b.activation, a.activation).then(b.sequence.cmp(&a.sequence))
}

/// The best `limit` candidates, best first; among equals, the one found first.
fn best_candidates(mut candidates: Vec<Candidate>, descending: &[bool], limit: usize) -> Vec<u64> {
    if limit == 1 {
        let mut best: Option<&Candidate> = None;
        for candidate in &candidates {
            if best.is_none_or(|best| rank(candidate, best, descending).is_lt()) {
                best = Some(candidate);
            }
        }
        return best.map(|best| best.lti as u64).into_iter().collect();
    }
    candidates.sort_by(|a, b| rank(a, b, descending));
    candidates.into_iter().take(limit).map(|candidate| candidate.lti as u64).collect()
}

/// How many rows of a query's element are counted, at most, to choose the element that
/// drives the query (the one with the fewest rows).
const QUERY_SAMPLE: u32 = 64;

/// How many cue elements with many rows [`QueryPlans`] remembers, and how many statement
/// texts; past that it forgets them all and starts again.
const QUERY_PLANS_KEPT: usize = 4096;

/// A symbol as a query binds it, borrowed from the agent's constant table (see [`Stored`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StoredRef<'a> {
    Str(&'a str),
    Int(i64),
    Float(f64),
    Lti(u64),
}

impl<'a> StoredRef<'a> {
    /// The kind and the value as the columns hold them (see [`Stored::encode`]).
    fn encode(self) -> (i64, ValueRef<'a>) {
        match self {
            StoredRef::Str(text) => (0, ValueRef::Text(text.as_bytes())),
            StoredRef::Int(value) => (1, ValueRef::Integer(value)),
            StoredRef::Float(value) if value.is_nan() => (2, ValueRef::Text(NAN_TEXT.as_bytes())),
            StoredRef::Float(value) => (2, ValueRef::Real(value)),
            StoredRef::Lti(number) => (3, ValueRef::Integer(number as i64)),
        }
    }

    /// The value's bytes, after a byte that says its kind, for [`QueryPlans`]' keys.
    fn key_into(self, key: &mut Vec<u8>) {
        match self {
            StoredRef::Str(text) => {
                key.push(0);
                key.extend_from_slice(&(text.len() as u64).to_le_bytes());
                key.extend_from_slice(text.as_bytes());
            }
            StoredRef::Int(value) => {
                key.push(1);
                key.extend_from_slice(&value.to_le_bytes());
            }
            StoredRef::Float(value) => {
                key.push(2);
                key.extend_from_slice(&value.to_bits().to_le_bytes());
            }
            StoredRef::Lti(number) => {
                key.push(3);
                key.extend_from_slice(&number.to_le_bytes());
            }
        }
    }
}

impl Stored {
    /// The value borrowed, as a query binds it.
    pub fn borrowed(&self) -> StoredRef<'_> {
        match self {
            Stored::Str(text) => StoredRef::Str(text),
            Stored::Int(value) => StoredRef::Int(*value),
            Stored::Float(value) => StoredRef::Float(*value),
            Stored::Lti(number) => StoredRef::Lti(*number),
        }
    }
}

/// A cue element as the database matches it: an attribute, and a value or (`None`) any.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StoredCue<'a> {
    pub attr: StoredRef<'a>,
    pub value: Option<StoredRef<'a>>,
}

/// A cue query in stored values (see [`Database::smem_query`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StoredQuery<'a> {
    pub positive: Vec<StoredCue<'a>>,
    pub negative: Vec<StoredCue<'a>>,
    pub math: Vec<(StoredRef<'a>, MathTest)>,
    pub prohibit: &'a [u64],
}

/// Where a query's candidates come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Candidates {
    /// A required element has no row: nothing matches.
    None,
    /// Required element `element` has one row, of LTI `lti`: the only candidate.
    One { element: usize, lti: i64 },
    /// The rows of required element `driver`, through the index by value.
    Rows { driver: usize },
}

/// What a semantic memory keeps between its queries, to spare work that gives the same
/// answer: the statement text of each query shape (what the text depends on: where the
/// candidates come from, the kinds of each element, the math tests, how many LTIs are
/// prohibited; the values are bound), and the cue elements found to have at least two rows,
/// with their count up to [`QUERY_SAMPLE`] once one was made. The elements are the database's
/// to answer: the memory forgets them whenever augmentations are written
/// ([`QueryPlans::forget_counts`]), and a count that was out of date would only choose another
/// element to drive a query, never change its answer (every element is checked per
/// candidate). Both are kept up to [`QUERY_PLANS_KEPT`] entries.
#[derive(Debug, Default)]
pub struct QueryPlans {
    texts: FxHashMap<QueryShape, Box<str>>,
    /// The shape of the query at hand (kept to reuse its space).
    shape: QueryShape,
    /// Each element with at least two rows (by [`StoredRef::key_into`] of its attribute and
    /// value), and its count up to [`QUERY_SAMPLE`] if it was counted.
    common: FxHashMap<Vec<u8>, Option<i64>>,
    /// The key of the element at hand (kept to reuse its space).
    key: Vec<u8>,
}

impl QueryPlans {
    /// Forgets which elements have many rows (augmentations were written or removed).
    pub fn forget_counts(&mut self) {
        self.common.clear();
    }

    fn element_key(&mut self, element: &StoredCue<'_>) {
        self.key.clear();
        element.attr.key_into(&mut self.key);
        match element.value {
            Some(value) => value.key_into(&mut self.key),
            None => self.key.push(u8::MAX),
        }
    }

    /// `Some` when the element is known to have at least two rows, with its count up to
    /// [`QUERY_SAMPLE`] if it was counted.
    fn common(&mut self, element: &StoredCue<'_>) -> Option<Option<i64>> {
        if self.common.is_empty() {
            return None;
        }
        self.element_key(element);
        self.common.get(self.key.as_slice()).copied()
    }

    fn remember_common(&mut self, element: &StoredCue<'_>, count: Option<i64>) {
        if self.common.len() >= QUERY_PLANS_KEPT {
            self.common.clear();
        }
        self.element_key(element);
        self.common.insert(self.key.clone(), count);
    }

    /// The statement text of a query, made once for each shape.
    fn text(
        &mut self,
        query: &StoredQuery<'_>,
        required: &[StoredCue<'_>],
        candidates: Candidates,
    ) -> &str {
        let shape = &mut self.shape;
        shape.candidates = candidates_shape(candidates);
        shape.required.clear();
        shape.required.extend(required.iter().map(ElementShape::of));
        shape.negative.clear();
        shape.negative.extend(query.negative.iter().map(ElementShape::of));
        shape.math.clear();
        shape.math.extend(query.math.iter().map(|(_, test)| MathShape::of(*test)));
        shape.prohibit = query.prohibit.len();
        if !self.texts.contains_key(&self.shape) {
            if self.texts.len() >= QUERY_PLANS_KEPT {
                self.texts.clear();
            }
            let text = query_sql(&self.shape).into_boxed_str();
            self.texts.insert(self.shape.clone(), text);
        }
        &self.texts[&self.shape]
    }
}

/// What a query's statement text depends on (see [`query_sql`]).
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash)]
struct QueryShape {
    candidates: CandidatesShape,
    /// The positive elements, then an element (without a value) for each math test.
    required: Vec<ElementShape>,
    negative: Vec<ElementShape>,
    math: Vec<MathShape>,
    prohibit: usize,
}

/// [`Candidates`] without the LTI (which is bound).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
enum CandidatesShape {
    #[default]
    None,
    One(usize),
    Rows(usize),
}

fn candidates_shape(candidates: Candidates) -> CandidatesShape {
    match candidates {
        Candidates::None => CandidatesShape::None,
        Candidates::One { element, .. } => CandidatesShape::One(element),
        Candidates::Rows { driver } => CandidatesShape::Rows(driver),
    }
}

/// The kinds of a cue element's attribute and value (`None`: any value), which the text
/// spells (see [`cue_test`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct ElementShape {
    attr_kind: i64,
    value_kind: Option<i64>,
}

impl ElementShape {
    fn of(element: &StoredCue<'_>) -> ElementShape {
        ElementShape {
            attr_kind: element.attr.encode().0,
            value_kind: element.value.map(|value| value.encode().0),
        }
    }
}

/// A math test without its bound (which is bound).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum MathShape {
    Less,
    Greater,
    LessOrEqual,
    GreaterOrEqual,
    Max,
    Min,
}

impl MathShape {
    fn of(test: MathTest) -> MathShape {
        match test {
            MathTest::Less(_) => MathShape::Less,
            MathTest::Greater(_) => MathShape::Greater,
            MathTest::LessOrEqual(_) => MathShape::LessOrEqual,
            MathTest::GreaterOrEqual(_) => MathShape::GreaterOrEqual,
            MathTest::Max => MathShape::Max,
            MathTest::Min => MathShape::Min,
        }
    }

    /// The comparison's operator, for the tests that compare with a bound.
    fn operator(self) -> Option<&'static str> {
        match self {
            MathShape::Less => Some("<"),
            MathShape::Greater => Some(">"),
            MathShape::LessOrEqual => Some("<="),
            MathShape::GreaterOrEqual => Some(">="),
            MathShape::Max | MathShape::Min => None,
        }
    }
}

/// The statement of a query of this shape; its parameters are [`query_values`], in the order
/// of their `?`. It gives each candidate that passes every test (a candidate LTI with as
/// many rows as it has rows of the driver) with its activation, its sequence and the value
/// of each `^max` and `^min` test.
fn query_sql(shape: &QueryShape) -> String {
    let positive = shape.required.len() - shape.math.len();
    let lti = match shape.candidates {
        CandidatesShape::One(_) => "l.lti",
        _ => "d.lti",
    };
    let mut sql = format!("SELECT {lti}, l.activation, l.sequence");
    for (index, test) in shape.math.iter().enumerate() {
        let aggregate = match test {
            MathShape::Max => "max",
            MathShape::Min => "min",
            _ => continue,
        };
        // The bound is where Tern's fold of the values starts, so that (as before) an
        // infinity on the far side counts as the largest finite float, and an LTI whose only
        // value is NaN comes last.
        let _ = write!(
            sql,
            ", {aggregate}(coalesce((SELECT {aggregate}(CAST(k.value AS REAL)) \
             FROM smem_augmentations k WHERE k.lti = {lti} AND {} AND {}), ?), ?)",
            cue_test("+k", shape.required[positive + index]),
            numeric("k")
        );
    }
    let driver = match shape.candidates {
        CandidatesShape::One(element) => {
            sql.push_str(" FROM smem_ltis l WHERE l.lti = ?");
            element
        }
        CandidatesShape::Rows(driver) => {
            let _ = write!(
                sql,
                " FROM smem_augmentations d CROSS JOIN smem_ltis l ON l.lti = d.lti WHERE {}",
                cue_test("d", shape.required[driver])
            );
            driver
        }
        CandidatesShape::None => usize::MAX,
    };
    for (index, &element) in shape.required.iter().enumerate() {
        if index != driver {
            let _ = write!(
                sql,
                " AND EXISTS (SELECT 1 FROM smem_augmentations a WHERE a.lti = {lti} AND {})",
                cue_test("+a", element)
            );
        }
    }
    for &element in &shape.negative {
        let _ = write!(
            sql,
            " AND NOT EXISTS (SELECT 1 FROM smem_augmentations a WHERE a.lti = {lti} AND {})",
            cue_test("+a", element)
        );
    }
    for (index, test) in shape.math.iter().enumerate() {
        // A comparison needs a number; `^max` and `^min` need a value that is a number or
        // NaN (which takes part but can never be the extreme).
        let values_wanted = match test.operator() {
            Some(_) => numeric("a"),
            None => format!("({} OR a.value_kind = 2 AND a.value = '{NAN_TEXT}')", numeric("a")),
        };
        let _ = write!(
            sql,
            " AND EXISTS (SELECT 1 FROM smem_augmentations a WHERE a.lti = {lti} AND {} AND {values_wanted}",
            cue_test("+a", shape.required[positive + index])
        );
        if let Some(operator) = test.operator() {
            let _ = write!(sql, " AND CAST(a.value AS REAL) {operator} ?");
        }
        sql.push(')');
    }
    if shape.prohibit > 0 {
        let _ = write!(sql, " AND {lti} NOT IN (");
        for index in 0..shape.prohibit {
            sql.push_str(if index == 0 { "?" } else { ", ?" });
        }
        sql.push(')');
    }
    sql
}

/// The parameters of [`query_sql`]'s statement for `query`, in the order of their `?`.
fn query_values<'a>(
    query: &StoredQuery<'a>,
    required: &[StoredCue<'a>],
    candidates: Candidates,
) -> Vec<ValueRef<'a>> {
    fn element<'a>(values: &mut Vec<ValueRef<'a>>, element: &StoredCue<'a>) {
        values.push(element.attr.encode().1);
        if let Some(value) = element.value {
            values.push(value.encode().1);
        }
    }
    let mut values = Vec::with_capacity(2 * required.len() + 2 * query.negative.len() + 4);
    for (attr, test) in &query.math {
        let bound = match test {
            MathTest::Max => f64::MIN,
            MathTest::Min => f64::MAX,
            _ => continue,
        };
        values.push(attr.encode().1);
        values.push(ValueRef::Real(bound));
        values.push(ValueRef::Real(bound));
    }
    let driver = match candidates {
        Candidates::One { element, lti } => {
            values.push(ValueRef::Integer(lti));
            element
        }
        Candidates::Rows { driver } => {
            element(&mut values, &required[driver]);
            driver
        }
        Candidates::None => usize::MAX,
    };
    for (index, cue) in required.iter().enumerate() {
        if index != driver {
            element(&mut values, cue);
        }
    }
    for cue in &query.negative {
        element(&mut values, cue);
    }
    for (attr, test) in &query.math {
        values.push(attr.encode().1);
        match test {
            MathTest::Less(bound)
            | MathTest::Greater(bound)
            | MathTest::LessOrEqual(bound)
            | MathTest::GreaterOrEqual(bound) => values.push(ValueRef::Real(*bound)),
            MathTest::Max | MathTest::Min => {}
        }
    }
    values.extend(
        query.prohibit.iter().map(|&lti| ValueRef::Integer(lti.min(i64::MAX as u64) as i64)),
    );
    values
}

/// The SQL test that row `alias` of `smem_augmentations` is an element of this shape, with a
/// `?` for the attribute and one for the value if it has one. An alias written `+a` tests
/// row `a` with each column behind SQLite's unary `+`, which keeps the planner off the index
/// by value: a test of one candidate LTI's rows must go through the primary key, which holds
/// them together, not scan every row with the attribute.
///
/// The kinds are written into the text, not bound: SQLite plans anew a statement whose
/// parameter, compared with a column no index of the plan covers, changes to or from 0 or
/// 1, which the kinds do from one query to the next.
fn cue_test(alias: &str, element: ElementShape) -> String {
    let attr_kind = element.attr_kind;
    match element.value_kind {
        None => format!("{alias}.attr_kind = {attr_kind} AND {alias}.attr = ?"),
        Some(value_kind) => format!(
            "{alias}.attr_kind = {attr_kind} AND {alias}.attr = ? \
             AND {alias}.value_kind = {value_kind} AND {alias}.value = ?"
        ),
    }
}

/// The SQL test that row `alias`'s value is a number (an integer or a float that is not NaN,
/// which is stored as text), as a math query compares them.
fn numeric(alias: &str) -> String {
    format!("{alias}.value_kind IN (1, 2) AND typeof({alias}.value) IN ('integer', 'real')")
}

/// One row of `smem_augmentations`, decoded.
fn decode_augmentation(
    lti: u64,
    attr_kind: i64,
    attr: Value,
    value_kind: i64,
    value: Value,
) -> Result<(Stored, Stored), LoadError> {
    let unreadable =
        |what: &str| LoadError::Unreadable(format!("an augmentation of @{lti} with {what}"));
    let attr = Stored::decode(attr_kind, attr)
        .ok_or_else(|| unreadable(&format!("an attribute of kind {attr_kind}")))?;
    let value = Stored::decode(value_kind, value)
        .ok_or_else(|| unreadable(&format!("a value of kind {value_kind}")))?;
    Ok((attr, value))
}

/// One row of `epmem_elements`, decoded: its attribute and what it leads to.
fn decode_element(
    element: i64,
    attr_kind: i64,
    attr: Value,
    child: Option<i64>,
    value_kind: Option<i64>,
    value: Value,
) -> Result<(Stored, StoredTarget), LoadError> {
    let unreadable = |what: String| LoadError::Unreadable(format!("element {element} with {what}"));
    let attr = Stored::decode(attr_kind, attr)
        .ok_or_else(|| unreadable(format!("an attribute of kind {attr_kind}")))?;
    let target = match (child, value_kind) {
        (Some(child), _) => StoredTarget::Node(child as u64),
        (None, Some(kind)) => match Stored::decode(kind, value) {
            Some(value) => StoredTarget::Constant(value),
            None => return Err(unreadable(format!("a value of kind {kind}"))),
        },
        (None, None) => return Err(unreadable("neither a child nor a value".into())),
    };
    Ok((attr, target))
}

fn sqlite_error(memory: MemoryKind, path: &str, error: rusqlite::Error) -> StoreError {
    let locked = matches!(
        error.sqlite_error_code(),
        Some(ErrorCode::DatabaseBusy | ErrorCode::DatabaseLocked)
    );
    if locked {
        return StoreError::Locked { memory, path: path.to_owned() };
    }
    StoreError::Sqlite { memory, path: path.to_owned(), message: error.to_string() }
}

/// Whether two locations name the same file (so two memories would lock each other out).
pub fn same_file(a: &Location, b: &Location) -> bool {
    match (a, b) {
        (Location::File(a), Location::File(b)) => normalise(a) == normalise(b),
        _ => false,
    }
}

fn normalise(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smem_round_trips_through_a_database() {
        let mut database = Database::open(MemoryKind::Semantic, Location::Memory).unwrap();
        database.smem_put_lti(3, 2.0, 7).unwrap();
        database
            .smem_write_augmentations(
                3,
                0,
                &[
                    (Stored::Str("name".into()), Stored::Str("room 103".into())),
                    (Stored::Str("floor".into()), Stored::Int(1)),
                    (Stored::Int(4), Stored::Lti(9)),
                    (Stored::Str("w".into()), Stored::Float(1.5)),
                ],
                true,
            )
            .unwrap();
        database.smem_set_max_cycle(5).unwrap();
        database.commit(false).unwrap();
        let snapshot = database.load_smem().unwrap();
        assert_eq!(snapshot.max_cycle, Some(5));
        assert_eq!(snapshot.ltis.len(), 1);
        assert_eq!(snapshot.ltis[0].augmentations[2], (Stored::Int(4), Stored::Lti(9)));
        assert_eq!(snapshot.ltis[0].augmentations[3].1, Stored::Float(1.5));
    }

    #[test]
    fn epmem_round_trips_through_a_database() {
        let mut database = Database::open(MemoryKind::Episodic, Location::Memory).unwrap();
        database.epmem_add_node(1, None).unwrap();
        database.epmem_add_node(2, Some(7)).unwrap();
        database
            .epmem_add_element(1, 0, &Stored::Str("io".into()), &StoredTarget::Node(1))
            .unwrap();
        database
            .epmem_add_element(
                2,
                1,
                &Stored::Str("x".into()),
                &StoredTarget::Constant(Stored::Int(3)),
            )
            .unwrap();
        database.epmem_put_intervals(&[(1, 1, None), (2, 1, None)]).unwrap();
        database.epmem_episode(1, &[], 2, 3).unwrap();
        database.epmem_episode(5, &[(2, 1)], 6, 3).unwrap();
        database.commit(true).unwrap();
        let snapshot = database.load_epmem().unwrap();
        assert_eq!(snapshot.time, Some(6));
        assert_eq!(snapshot.next_node, Some(3));
        assert_eq!(snapshot.node_ltis, vec![(2, 7)]);
        assert_eq!(snapshot.elements[0].intervals, vec![(1, None)]);
        assert_eq!(snapshot.elements[1].intervals, vec![(1, Some(4))]);
        assert_eq!(snapshot.elements[1].target, StoredTarget::Constant(Stored::Int(3)));
    }

    #[test]
    fn nan_and_the_infinities_round_trip_in_both_memories() {
        let floats = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.5];
        let mut smem = Database::open(MemoryKind::Semantic, Location::Memory).unwrap();
        smem.smem_put_lti(1, 0.0, 1).unwrap();
        let pairs: Vec<(Stored, Stored)> =
            floats.iter().map(|&f| (Stored::Str("x".into()), Stored::Float(f))).collect();
        smem.smem_write_augmentations(1, 0, &pairs, true).unwrap();
        smem.commit(true).unwrap();
        let mut epmem = Database::open(MemoryKind::Episodic, Location::Memory).unwrap();
        for (element, &float) in floats.iter().enumerate() {
            let target = StoredTarget::Constant(Stored::Float(float));
            epmem.epmem_add_element(element as u64, 0, &Stored::Str("x".into()), &target).unwrap();
        }
        epmem.commit(true).unwrap();
        let smem_floats: Vec<String> = smem.load_smem().unwrap().ltis[0]
            .augmentations
            .iter()
            .map(|(_, value)| format!("{value:?}"))
            .collect();
        let epmem_floats: Vec<String> = epmem
            .load_epmem()
            .unwrap()
            .elements
            .iter()
            .map(|element| format!("{:?}", element.target))
            .collect();
        assert_eq!(smem_floats, ["Float(NaN)", "Float(inf)", "Float(-inf)", "Float(-0.5)"]);
        assert_eq!(
            epmem_floats,
            [
                "Constant(Float(NaN))",
                "Constant(Float(inf))",
                "Constant(Float(-inf))",
                "Constant(Float(-0.5))"
            ]
        );
    }

    #[test]
    fn smem_queries_keep_soar_s_order_and_compare_only_numbers() {
        let mut database = Database::open(MemoryKind::Semantic, Location::Memory).unwrap();
        let text = |t: &str| Stored::Str(t.into());
        // (lti, activation, its ages): @2 also has a NaN, a word and a float; @3 has 20 twice.
        let people: [(u64, f64, Vec<Stored>); 4] = [
            (1, 3.0, vec![Stored::Int(30)]),
            (
                2,
                1.0,
                vec![Stored::Int(40), Stored::Float(f64::NAN), text("old"), Stored::Float(2.5)],
            ),
            (3, 2.0, vec![Stored::Int(20), Stored::Int(20)]),
            (4, 2.0, vec![Stored::Float(f64::NAN)]),
        ];
        for (lti, activation, ages) in &people {
            database.smem_put_lti(*lti, *activation, *lti).unwrap();
            let mut pairs = vec![(text("type"), text("person"))];
            pairs.extend(ages.iter().map(|age| (text("age"), age.clone())));
            database.smem_write_augmentations(*lti, 0, &pairs, false).unwrap();
        }
        let (type_, person_text, age, name) =
            (text("type"), text("person"), text("age"), text("name"));
        let person = StoredCue { attr: type_.borrowed(), value: Some(person_text.borrowed()) };
        let mut plans = QueryPlans::default();
        let mut ask = |math: Vec<MathTest>, prohibit: &[u64], limit: usize| {
            let query = StoredQuery {
                positive: vec![person],
                math: math.into_iter().map(|test| (age.borrowed(), test)).collect(),
                prohibit,
                ..StoredQuery::default()
            };
            database.smem_query(&query, limit, &mut plans).unwrap()
        };
        // Activation first, then the later sequence among equals; each LTI once.
        assert_eq!(ask(vec![], &[], 10), [1, 4, 3, 2]);
        assert_eq!(ask(vec![], &[1], 2), [4, 3]);
        // A NaN alone passes `^max` and `^min` but comes last, as the fold over it gives the
        // far bound.
        assert_eq!(ask(vec![MathTest::Max], &[], 10), [2, 1, 3, 4]);
        assert_eq!(ask(vec![MathTest::Min], &[], 10), [2, 3, 1, 4]);
        assert_eq!(ask(vec![MathTest::Less(25.0)], &[], 10), [3, 2]);
        // Neither a NaN nor a word is greater than 100.
        assert_eq!(ask(vec![MathTest::Greater(100.0)], &[], 10), Vec::<u64>::new());
        let twenty = Stored::Int(20);
        let negative = StoredQuery {
            positive: vec![person],
            negative: vec![StoredCue { attr: age.borrowed(), value: Some(twenty.borrowed()) }],
            ..StoredQuery::default()
        };
        assert_eq!(database.smem_query(&negative, 10, &mut plans).unwrap(), [1, 4, 2]);
        let nothing = StoredQuery {
            positive: vec![person, StoredCue { attr: name.borrowed(), value: None }],
            ..StoredQuery::default()
        };
        assert_eq!(database.smem_query(&nothing, 10, &mut plans).unwrap(), Vec::<u64>::new());
    }

    #[test]
    fn an_element_with_one_row_gives_the_only_candidate_and_counts_are_forgotten_on_writes() {
        let mut database = Database::open(MemoryKind::Semantic, Location::Memory).unwrap();
        let text = |t: &str| Stored::Str(t.into());
        // Ten people of ages 0 to 9, one of them named; @11 is a person without an age.
        for lti in 1..=11u64 {
            database.smem_put_lti(lti, lti as f64, lti).unwrap();
            let mut pairs = vec![(text("type"), text("person"))];
            if lti <= 10 {
                pairs.push((text("age"), Stored::Int(lti as i64 - 1)));
            }
            if lti == 4 {
                pairs.push((text("name"), text("ann")));
            }
            database.smem_write_augmentations(lti, 0, &pairs, false).unwrap();
        }
        let (type_, person, name, ann, age) =
            (text("type"), text("person"), text("name"), text("ann"), text("age"));
        let is_person = StoredCue { attr: type_.borrowed(), value: Some(person.borrowed()) };
        let named_ann = StoredCue { attr: name.borrowed(), value: Some(ann.borrowed()) };
        let mut plans = QueryPlans::default();
        let mut ask = |negative: Vec<StoredCue>, math: Vec<MathTest>, prohibit: &[u64]| {
            let query = StoredQuery {
                positive: vec![is_person, named_ann],
                negative,
                math: math.into_iter().map(|test| (age.borrowed(), test)).collect(),
                prohibit,
            };
            database.smem_query(&query, 5, &mut plans).unwrap()
        };
        assert_eq!(ask(vec![], vec![], &[]), [4]);
        // The one candidate must still pass every other test.
        assert_eq!(ask(vec![], vec![], &[4]), Vec::<u64>::new());
        assert_eq!(ask(vec![], vec![MathTest::Greater(2.5)], &[]), [4]);
        assert_eq!(ask(vec![], vec![MathTest::Less(2.5)], &[]), Vec::<u64>::new());
        assert_eq!(ask(vec![], vec![MathTest::Max], &[]), [4]);
        let has_age_3 = StoredCue { attr: age.borrowed(), value: Some(StoredRef::Int(3)) };
        assert_eq!(ask(vec![has_age_3], vec![], &[]), Vec::<u64>::new());
        // `type` is now known to have many rows; a query by it alone still ranks them all.
        let mut plans = QueryPlans::default();
        let people = StoredQuery { positive: vec![is_person], ..StoredQuery::default() };
        assert_eq!(database.smem_query(&people, 3, &mut plans).unwrap(), [11, 10, 9]);
        assert_eq!(plans.common.len(), 1);
        let aged = StoredQuery {
            positive: vec![is_person, StoredCue { attr: age.borrowed(), value: None }],
            ..StoredQuery::default()
        };
        assert_eq!(database.smem_query(&aged, 2, &mut plans).unwrap(), [10, 9]);
        // Both were counted to choose the driver (`age` has fewer rows, 10 against 11).
        assert_eq!(plans.common.len(), 2);
        plans.forget_counts();
        assert!(plans.common.is_empty());
        // A single row of `age` now: it gives the only candidate.
        database.smem_write_augmentations(10, 0, &[(text("type"), text("person"))], true).unwrap();
        for lti in 1..=8u64 {
            database
                .smem_write_augmentations(lti, 0, &[(text("type"), text("person"))], true)
                .unwrap();
        }
        assert_eq!(database.smem_query(&aged, 2, &mut plans).unwrap(), [9]);
    }

    #[test]
    fn the_last_sequence_is_read_from_its_counter_or_counted_in_an_older_database() {
        let mut database = Database::open(MemoryKind::Semantic, Location::Memory).unwrap();
        assert_eq!(database.smem_max_sequence().unwrap(), (0, true));
        // As a database written before the counter was kept: LTIs and no counter.
        database.smem_put_lti(1, 0.0, 7).unwrap();
        database.smem_put_lti(2, 0.0, 5).unwrap();
        database.commit(true).unwrap();
        assert_eq!(database.smem_max_sequence().unwrap(), (7, true));
        database.smem_keep_max_sequence(7).unwrap();
        // The trigger keeps it from then on, whatever writes the LTI.
        database.smem_put_lti(2, 0.0, 9).unwrap();
        database.smem_put_lti(3, 0.0, 8).unwrap();
        database.commit(true).unwrap();
        assert_eq!(database.smem_max_sequence().unwrap(), (9, false));
        database.smem_clear().unwrap();
        assert_eq!(database.smem_max_sequence().unwrap(), (0, false));
        database.smem_put_lti(1, 0.0, 2).unwrap();
        assert_eq!(database.smem_max_sequence().unwrap(), (2, false));
    }

    #[test]
    fn a_row_that_cannot_be_read_refuses_the_database() {
        let database = Database::open(MemoryKind::Semantic, Location::Memory).unwrap();
        database
            .connection
            .execute_batch(
                "INSERT INTO smem_ltis VALUES (1, 0.0, 1);
                 INSERT INTO smem_augmentations VALUES (1, 0, 0, 'x', 9, 'what');",
            )
            .unwrap();
        assert_eq!(
            database.load_smem().unwrap_err().to_string(),
            "the semantic memory database (in memory) holds a row Tern cannot read (an \
             augmentation of @1 with a value of kind 9); it is refused rather than loaded in part"
        );
    }

    #[test]
    fn a_failed_write_undoes_the_decision_and_refuses_the_next() {
        let path =
            std::env::temp_dir().join(format!("tern-{}-failed-write.db", std::process::id()));
        remove(&path);
        let mut database =
            Database::open(MemoryKind::Semantic, Location::File(path.clone())).unwrap();
        // A lazy file database gathers the decisions of a run: each is a savepoint of its own.
        database.lazy_commit = true;
        database.smem_put_lti(1, 0.0, 1).unwrap();
        database.commit(false).unwrap();
        database.smem_put_lti(2, 0.0, 2).unwrap();
        database.connection.execute_batch("DROP TABLE smem_augmentations").unwrap();
        let pairs = [(Stored::Str("x".into()), Stored::Int(1))];
        let error = database.smem_write_augmentations(2, 0, &pairs, false).unwrap_err();
        assert!(error.to_string().contains("no such table: smem_augmentations"), "{error}");
        assert_eq!(database.failure().map(|(_, undone)| undone), Some(1));
        assert_eq!(database.smem_put_lti(3, 0.0, 3), Err(error));
        database.commit(true).unwrap();
        // The decision before is kept; the failed one's LTI 2 is undone, and so is the table's
        // drop, which was one of its writes.
        let ltis: Vec<u64> = database.load_smem().unwrap().ltis.iter().map(|l| l.lti).collect();
        drop(database);
        remove(&path);
        assert_eq!(ltis, [1]);
    }

    #[test]
    fn a_failed_write_to_a_memory_database_undoes_the_decisions_since_its_commit() {
        let mut database = Database::open(MemoryKind::Semantic, Location::Memory).unwrap();
        database.smem_put_lti(1, 0.0, 1).unwrap();
        database.commit(true).unwrap();
        database.smem_put_lti(2, 0.0, 2).unwrap();
        database.commit(false).unwrap();
        database.smem_put_lti(3, 0.0, 3).unwrap();
        database.connection.execute_batch("DROP TABLE smem_augmentations").unwrap();
        let pairs = [(Stored::Str("x".into()), Stored::Int(1))];
        let error = database.smem_write_augmentations(3, 0, &pairs, false).unwrap_err();
        assert!(error.to_string().contains("no such table: smem_augmentations"), "{error}");
        // The decision of LTI 2, released but not committed, is undone with the failed one.
        assert_eq!(database.failure().map(|(_, undone)| undone), Some(2));
        assert_eq!(database.smem_put_lti(4, 0.0, 4), Err(error));
        database.commit(true).unwrap();
        let ltis: Vec<u64> = database.load_smem().unwrap().ltis.iter().map(|l| l.lti).collect();
        assert_eq!(ltis, [1]);
    }

    #[allow(clippy::disallowed_methods, reason = "the test removes its own temporary files")]
    fn remove(path: &Path) {
        for suffix in ["", "-wal", "-shm", "-journal"] {
            let _ = std::fs::remove_file(format!("{}{suffix}", path.display()));
        }
    }

    #[test]
    fn a_database_of_another_schema_version_is_refused() {
        let path = std::env::temp_dir().join(format!("tern-{}-version.db", std::process::id()));
        remove(&path);
        {
            let database =
                Database::open(MemoryKind::Episodic, Location::File(path.clone())).unwrap();
            database
                .connection
                .execute("UPDATE tern_meta SET value = 99 WHERE key = 'schema_version'", [])
                .unwrap();
        }
        let error = Database::open(MemoryKind::Episodic, Location::File(path.clone())).unwrap_err();
        remove(&path);
        assert_eq!(
            error,
            StoreError::Version {
                memory: MemoryKind::Episodic,
                path: path.display().to_string(),
                found: 99,
                expected: SCHEMA_VERSION
            }
        );
        assert!(error.to_string().contains("has schema version 99; this Tern reads version 1"));
    }
}
