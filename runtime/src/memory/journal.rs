//! What keeps a memory's writes whole when its database fails: the writes since the last
//! commit, kept in a journal, and after a failure a held copy.
//!
//! A database whose write or commit fails undoes the decision's writes (or every write since
//! its last commit, see [`Database::failure`]) while the agent still holds them. On the first
//! failure the memory copies what the database holds into an in-memory database and replays
//! the undone writes there; reads go to that copy from then on, and so do writes, which the
//! failed database refuses, until the memory connects anew. Semantic and episodic memory keep
//! one [`Journal`] each, of their own kind of write.

use super::store::{Database, StoreError};

/// One write a memory makes to its database, as its journal keeps it.
pub(crate) trait Replay {
    fn apply(&self, database: &mut Database) -> Result<(), StoreError>;
}

/// Makes an in-memory copy of what a failed database holds (before the journal is replayed).
pub(crate) type CopyOf = fn(&Database) -> Result<Database, StoreError>;

/// A memory's writes since its database's last commit, and the copy held after a failure.
#[derive(Debug)]
pub(crate) struct Journal<W> {
    /// After the database failed: the memory as the agent holds it.
    held: Option<Database>,
    /// The writes since the database's last commit, oldest first.
    writes: Vec<W>,
    /// How many of `writes` belong to decisions already released into the open transaction;
    /// a failure that undoes only the current decision undoes the ones after.
    released: usize,
    copy_of: CopyOf,
}

impl<W: Replay> Journal<W> {
    pub(crate) fn new(copy_of: CopyOf) -> Journal<W> {
        Journal { held: None, writes: Vec::new(), released: 0, copy_of }
    }

    /// Forgets the writes and the held copy (the memory connects anew or closes).
    pub(crate) fn clear(&mut self) {
        self.held = None;
        self.writes.clear();
        self.released = 0;
    }

    /// The database reads go to: the held copy after a failure, else `database` itself.
    pub(crate) fn view<'a>(&'a self, database: Option<&'a Database>) -> Option<&'a Database> {
        self.held.as_ref().or(database)
    }

    /// Writes to `database`, and to the held copy after a failure. The first write that fails
    /// makes the held copy.
    pub(crate) fn write(&mut self, database: &mut Database, write: W) -> Result<(), StoreError> {
        let result = write.apply(database);
        match self.held.as_mut() {
            Some(held) => write.apply(held)?,
            None => {
                self.writes.push(write);
                if database.failure().is_some() {
                    self.hold(database);
                }
            }
        }
        result
    }

    /// After `database` committed (or tried to): a failure makes the held copy; a commit
    /// that went through forgets the writes it made lasting; one that only released them into
    /// the open transaction marks them released.
    pub(crate) fn committed(&mut self, database: &Database) {
        if self.held.is_some() {
            return;
        }
        if database.failure().is_some() {
            self.hold(database);
        } else if !database.in_transaction() {
            self.writes.clear();
            self.released = 0;
        } else {
            self.released = self.writes.len();
        }
    }

    /// Copies what the failed database holds into an in-memory database and replays the
    /// undone writes there. This reads the whole database, once, and only on a failure; a copy
    /// that cannot be made leaves reads on the database, which holds what it committed (the
    /// failure already said that the two differ).
    fn hold(&mut self, database: &Database) {
        let undone = database.failure().map_or(1, |(_, undone)| undone);
        let from = if undone > 1 { 0 } else { self.released.min(self.writes.len()) };
        let writes = std::mem::take(&mut self.writes);
        self.released = 0;
        let copy = (|| {
            let mut held = (self.copy_of)(database)?;
            for write in &writes[from..] {
                write.apply(&mut held)?;
            }
            held.commit(true)?;
            Ok::<Database, StoreError>(held)
        })();
        self.held = copy.ok();
    }
}
