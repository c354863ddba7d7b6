//! Semantic memory: long-term identifiers (LTIs) with their augmentations, activation by
//! recency, cue-based queries, and `print @`.
//!
//! The memory is kept in memory for queries (an index from each (attribute, value) and each
//! attribute to the LTIs that have it) and written through to its [`Database`], which is the
//! record that survives the run. Symbols are the agent's: constants are interned in the
//! agent's constant table, so the memory needs that table to load or print.
//!
//! Soar 9.6.3's rules (see docs/LANGUAGE.md, "Semantic and episodic memory"): `smem --add`
//! numbers new LTIs clause by clause, values first, then the clause's own identifier; a query
//! succeeds with the matching LTI of highest activation, the most recently stored first among
//! equals; recency activation sets an accessed LTI to a cycle counter that starts at 1 and
//! grows with each access. `smem --add` and `^store` do not access.

use std::collections::BTreeMap;
use std::fmt::Write;

use compact_str::CompactString;
use rustc_hash::FxHashMap;
use tern_compiler::symbols::{Constant, ConstantTable, Symbol};
use tern_grammar::ast;
use tern_grammar::printer::{format_float, format_symbol};

use super::store::{Database, Location, MemoryKind, StoreError, Stored};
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
    ltis: BTreeMap<u64, Lti>,
    /// (attribute, value) to the LTIs that have it, with how many times.
    by_value: FxHashMap<(Symbol, SmemValue), FxHashMap<u64, u32>>,
    by_attr: FxHashMap<Symbol, FxHashMap<u64, u32>>,
    /// The recency counter; the next access gets this activation.
    max_cycle: u64,
    sequence: u64,
    database: Option<Database>,
}

impl Default for SemanticMemory {
    fn default() -> Self {
        SemanticMemory::new()
    }
}

impl SemanticMemory {
    /// Calls `visit` with every constant the memory holds (for the symbol collector).
    pub fn visit_symbols(&self, visit: &mut dyn FnMut(Symbol)) {
        for lti in self.ltis.values() {
            for &(attr, value) in &lti.augmentations {
                visit(attr);
                if let SmemValue::Constant(value) = value {
                    visit(value);
                }
            }
        }
    }

    pub fn new() -> SemanticMemory {
        SemanticMemory {
            settings: SmemSettings::default(),
            stats: SmemStats::default(),
            ltis: BTreeMap::new(),
            by_value: FxHashMap::default(),
            by_attr: FxHashMap::default(),
            max_cycle: 1,
            sequence: 0,
            database: None,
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

    /// Opens the database the settings name, if none is open, and loads what it holds.
    pub fn connect(&mut self, constants: &mut ConstantTable) -> Result<(), StoreError> {
        if self.database.is_some() {
            return Ok(());
        }
        let mut database = Database::open(MemoryKind::Semantic, self.wanted_location())?;
        database.lazy_commit = self.settings.lazy_commit;
        if !self.settings.append {
            database.smem_clear()?;
            database.commit(true)?;
        }
        let snapshot = database.load_smem()?;
        self.clear_contents();
        self.max_cycle = snapshot.max_cycle.unwrap_or(1);
        for stored in snapshot.ltis {
            let augmentations: Vec<(Symbol, SmemValue)> = stored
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
            self.sequence = self.sequence.max(stored.sequence);
            let record = self.ltis.entry(stored.lti).or_default();
            record.activation = stored.activation;
            record.sequence = stored.sequence;
            for &(attr, value) in &augmentations {
                index_add(&mut self.by_value, &mut self.by_attr, stored.lti, attr, value);
            }
            record.augmentations = augmentations;
        }
        self.database = Some(database);
        Ok(())
    }

    /// Closes the database (committing what was written).
    pub fn disconnect(&mut self) -> Result<(), StoreError> {
        if let Some(mut database) = self.database.take() {
            database.commit(true)?;
        }
        Ok(())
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
        match self.database.as_mut() {
            Some(database) => database.commit(false),
            None => Ok(()),
        }
    }

    fn clear_contents(&mut self) {
        self.ltis.clear();
        self.by_value.clear();
        self.by_attr.clear();
        self.max_cycle = 1;
        self.sequence = 0;
    }

    /// Removes every memory (`smem --clear`).
    pub fn clear(&mut self) -> Result<(), StoreError> {
        self.clear_contents();
        if let Some(database) = self.database.as_mut() {
            database.smem_clear()?;
        }
        Ok(())
    }

    fn database(&mut self) -> Option<&mut Database> {
        self.database.as_mut()
    }

    // -----------------------------------------------------------------------------------------
    // Reading
    // -----------------------------------------------------------------------------------------

    pub fn get(&self, lti: u64) -> Option<&Lti> {
        self.ltis.get(&lti)
    }

    pub fn contains(&self, lti: u64) -> bool {
        self.ltis.contains_key(&lti)
    }

    pub fn lti_count(&self) -> usize {
        self.ltis.len()
    }

    pub fn augmentation_count(&self) -> usize {
        self.ltis.values().map(|lti| lti.augmentations.len()).sum()
    }

    pub fn max_lti(&self) -> u64 {
        self.ltis.keys().next_back().copied().unwrap_or(0)
    }

    pub fn max_cycle(&self) -> u64 {
        self.max_cycle
    }

    // -----------------------------------------------------------------------------------------
    // Writing
    // -----------------------------------------------------------------------------------------

    /// Makes LTI `number` if it does not exist.
    pub fn ensure(&mut self, number: u64) -> Result<(), StoreError> {
        if self.ltis.contains_key(&number) {
            return Ok(());
        }
        self.sequence += 1;
        let sequence = self.sequence;
        self.ltis.insert(number, Lti { augmentations: Vec::new(), activation: 0.0, sequence });
        if let Some(database) = self.database() {
            database.smem_put_lti(number, 0.0, sequence)?;
        }
        Ok(())
    }

    /// Makes a new LTI with the next number.
    pub fn new_lti(&mut self) -> Result<u64, StoreError> {
        let number = self.max_lti() + 1;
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
        let record = self.ltis.get_mut(&lti).expect("ensured above");
        let position = record.augmentations.len();
        record.augmentations.extend_from_slice(augmentations);
        record.sequence = sequence;
        let activation = record.activation;
        for &(attr, value) in augmentations {
            index_add(&mut self.by_value, &mut self.by_attr, lti, attr, value);
        }
        if let Some(database) = self.database.as_mut() {
            let stored: Vec<(Stored, Stored)> =
                augmentations.iter().map(|&(a, v)| store_pair(constants, a, v)).collect();
            database.smem_write_augmentations(lti, position, &stored, false)?;
            database.smem_put_lti(lti, activation, sequence)?;
        }
        Ok(())
    }

    /// Replaces an LTI's augmentations (`^store`, `smem --remove`).
    pub fn replace(
        &mut self,
        lti: u64,
        augmentations: Vec<(Symbol, SmemValue)>,
        constants: &ConstantTable,
    ) -> Result<(), StoreError> {
        self.ensure(lti)?;
        self.sequence += 1;
        let sequence = self.sequence;
        let record = self.ltis.get_mut(&lti).expect("ensured above");
        let old = std::mem::replace(&mut record.augmentations, augmentations.clone());
        record.sequence = sequence;
        let activation = record.activation;
        for (attr, value) in old {
            index_remove(&mut self.by_value, &mut self.by_attr, lti, attr, value);
        }
        for &(attr, value) in &augmentations {
            index_add(&mut self.by_value, &mut self.by_attr, lti, attr, value);
        }
        if let Some(database) = self.database.as_mut() {
            let stored: Vec<(Stored, Stored)> =
                augmentations.iter().map(|&(a, v)| store_pair(constants, a, v)).collect();
            database.smem_write_augmentations(lti, 0, &stored, true)?;
            database.smem_put_lti(lti, activation, sequence)?;
        }
        Ok(())
    }

    /// Records an access of an LTI (a retrieval or a query's winner).
    pub fn access(&mut self, lti: u64) -> Result<(), StoreError> {
        let cycle = self.max_cycle;
        let Some(record) = self.ltis.get_mut(&lti) else { return Ok(()) };
        match self.settings.activation_mode {
            ActivationMode::Recency => {
                record.activation = cycle as f64;
                self.max_cycle += 1;
            }
            ActivationMode::Frequency => {
                record.activation += 1.0;
                self.max_cycle += 1;
            }
            ActivationMode::BaseLevel => {
                // Tern keeps no access history; base-level falls back to recency.
                record.activation = cycle as f64;
                self.max_cycle += 1;
            }
        }
        self.stats.activation_updates += 1;
        let (activation, sequence) = (record.activation, record.sequence);
        let max_cycle = self.max_cycle;
        if let Some(database) = self.database() {
            database.smem_put_lti(lti, activation, sequence)?;
            database.smem_set_max_cycle(max_cycle)?;
        }
        Ok(())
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

    fn has(&self, lti: u64, element: &CueElement) -> bool {
        match element.value {
            CueValue::Any => self.by_attr.get(&element.attr).is_some_and(|m| m.contains_key(&lti)),
            CueValue::Constant(value) => self
                .by_value
                .get(&(element.attr, SmemValue::Constant(value)))
                .is_some_and(|m| m.contains_key(&lti)),
            CueValue::Lti(value) => self
                .by_value
                .get(&(element.attr, SmemValue::Lti(value)))
                .is_some_and(|m| m.contains_key(&lti)),
        }
    }

    fn candidates_of(&self, element: &CueElement) -> Option<&FxHashMap<u64, u32>> {
        match element.value {
            CueValue::Any => self.by_attr.get(&element.attr),
            CueValue::Constant(value) => {
                self.by_value.get(&(element.attr, SmemValue::Constant(value)))
            }
            CueValue::Lti(value) => self.by_value.get(&(element.attr, SmemValue::Lti(value))),
        }
    }

    /// The numbers of an attribute's values on an LTI.
    fn numbers(&self, lti: u64, attr: Symbol, constants: &ConstantTable) -> Vec<f64> {
        self.ltis.get(&lti).map_or_else(Vec::new, |record| {
            record
                .augmentations
                .iter()
                .filter(|(a, _)| *a == attr)
                .filter_map(|(_, value)| match value {
                    SmemValue::Constant(symbol) => constants.number_of(*symbol).map(|n| n.as_f64()),
                    SmemValue::Lti(_) => None,
                })
                .collect()
        })
    }

    /// The best matches of a query, best first: the highest activation, then the most
    /// recently stored. At most `limit` of them.
    pub fn query(&self, query: &Query, constants: &ConstantTable, limit: usize) -> Vec<u64> {
        if query.positive.is_empty() && query.math.is_empty() {
            return Vec::new();
        }
        // Every positive element and math attribute must have been stored at all.
        let mut positive = query.positive.clone();
        for &(attr, _) in &query.math {
            positive.push(CueElement { attr, value: CueValue::Any });
        }
        let mut smallest: Option<&FxHashMap<u64, u32>> = None;
        for element in &positive {
            let Some(set) = self.candidates_of(element) else { return Vec::new() };
            if smallest.is_none_or(|s| set.len() < s.len()) {
                smallest = Some(set);
            }
        }
        let Some(candidates) = smallest else { return Vec::new() };
        let has_extreme =
            query.math.iter().any(|(_, t)| matches!(t, MathTest::Max | MathTest::Min));
        let mut passing: Vec<(u64, f64, u64)> = Vec::new();
        'candidates: for &lti in candidates.keys() {
            if query.prohibit.contains(&lti) {
                continue;
            }
            for element in &positive {
                if !self.has(lti, element) {
                    continue 'candidates;
                }
            }
            for element in &query.negative {
                if self.has(lti, element) {
                    continue 'candidates;
                }
            }
            for &(attr, test) in &query.math {
                let values = self.numbers(lti, attr, constants);
                let pass = match test {
                    MathTest::Less(x) => values.iter().any(|&v| v < x),
                    MathTest::Greater(x) => values.iter().any(|&v| v > x),
                    MathTest::LessOrEqual(x) => values.iter().any(|&v| v <= x),
                    MathTest::GreaterOrEqual(x) => values.iter().any(|&v| v >= x),
                    MathTest::Max | MathTest::Min => !values.is_empty(),
                };
                if !pass {
                    continue 'candidates;
                }
            }
            let record = &self.ltis[&lti];
            passing.push((lti, record.activation, record.sequence));
        }
        if has_extreme {
            // The extreme value wins outright; ties by activation, then recency of storage.
            let key = |lti: u64| -> Vec<f64> {
                query
                    .math
                    .iter()
                    .filter_map(|&(attr, test)| {
                        let values = self.numbers(lti, attr, constants);
                        match test {
                            MathTest::Max => Some(values.iter().copied().fold(f64::MIN, f64::max)),
                            MathTest::Min => Some(-values.iter().copied().fold(f64::MAX, f64::min)),
                            _ => None,
                        }
                    })
                    .collect()
            };
            passing.sort_by(|a, b| {
                key(b.0)
                    .partial_cmp(&key(a.0))
                    .unwrap_or(std::cmp::Ordering::Equal)
                    .then(b.1.total_cmp(&a.1))
                    .then(b.2.cmp(&a.2))
            });
        } else if limit == 1 {
            let best =
                passing.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1).then(a.2.cmp(&b.2)));
            return best.map(|(lti, _, _)| vec![lti]).unwrap_or_default();
        } else {
            passing.sort_by(|a, b| b.1.total_cmp(&a.1).then(b.2.cmp(&a.2)));
        }
        passing.into_iter().take(limit).map(|(lti, _, _)| lti).collect()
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
        let Some(record) = self.ltis.get(&lti) else {
            return Err("Error: No LTI found for that id.".into());
        };
        let mut kept = record.augmentations.clone();
        match attr {
            None => kept.clear(),
            Some(attr) => {
                if !kept.iter().any(|(a, _)| *a == attr) {
                    return Err("Error: Attribute was not found.".into());
                }
                if values.is_empty() {
                    kept.retain(|(a, _)| *a != attr);
                } else {
                    for value in values {
                        let Some(position) =
                            kept.iter().position(|(a, v)| *a == attr && v == value)
                        else {
                            return Err("Error: Value does not exist on attribute.".into());
                        };
                        kept.remove(position);
                    }
                }
            }
        }
        self.replace(lti, kept, constants).map_err(|e| e.to_string())
    }

    // -----------------------------------------------------------------------------------------
    // Printing
    // -----------------------------------------------------------------------------------------

    /// `(@3 ^floor 1 ^name |room 103| ^type room [+2.000])`.
    pub fn format_lti(&self, lti: u64, constants: &ConstantTable) -> String {
        let mut out = format!("(@{lti}");
        if let Some(record) = self.ltis.get(&lti) {
            let mut by_attr: BTreeMap<String, Vec<String>> = BTreeMap::new();
            for &(attr, value) in &record.augmentations {
                let value = match value {
                    SmemValue::Constant(symbol) => constant_text(constants, symbol),
                    SmemValue::Lti(number) => format!("@{number}"),
                };
                by_attr.entry(constant_text(constants, attr)).or_default().push(value);
            }
            for (attr, values) in by_attr {
                let _ = write!(out, " ^{attr}");
                for value in values {
                    let _ = write!(out, " {value}");
                }
            }
            let sign = if record.activation >= 0.0 { "+" } else { "" };
            let _ = write!(out, " [{sign}{:.3}]", record.activation);
        }
        out.push(')');
        out
    }

    /// `print @`: every LTI, in increasing number, one line each.
    pub fn print_all(&self, constants: &ConstantTable) -> String {
        let mut out = String::new();
        for &lti in self.ltis.keys() {
            out.push_str(&self.format_lti(lti, constants));
            out.push('\n');
        }
        out
    }

    /// `print @N --depth D`: LTI N, then breadth first the LTIs it reaches, indented two
    /// spaces per level.
    pub fn print_from(&self, lti: u64, depth: u32, constants: &ConstantTable) -> String {
        let mut out = String::new();
        let mut seen = vec![lti];
        let mut queue = std::collections::VecDeque::from([(lti, 0u32)]);
        while let Some((current, level)) = queue.pop_front() {
            out.push_str(&"  ".repeat(level as usize));
            out.push_str(&self.format_lti(current, constants));
            out.push('\n');
            if level + 1 >= depth {
                continue;
            }
            if let Some(record) = self.ltis.get(&current) {
                for &(_, value) in &record.augmentations {
                    if let SmemValue::Lti(child) = value
                        && !seen.contains(&child)
                    {
                        seen.push(child);
                        queue.push_back((child, level + 1));
                    }
                }
            }
        }
        out
    }
}

fn index_add(
    by_value: &mut FxHashMap<(Symbol, SmemValue), FxHashMap<u64, u32>>,
    by_attr: &mut FxHashMap<Symbol, FxHashMap<u64, u32>>,
    lti: u64,
    attr: Symbol,
    value: SmemValue,
) {
    *by_value.entry((attr, value)).or_default().entry(lti).or_default() += 1;
    *by_attr.entry(attr).or_default().entry(lti).or_default() += 1;
}

fn index_remove(
    by_value: &mut FxHashMap<(Symbol, SmemValue), FxHashMap<u64, u32>>,
    by_attr: &mut FxHashMap<Symbol, FxHashMap<u64, u32>>,
    lti: u64,
    attr: Symbol,
    value: SmemValue,
) {
    fn decrement<K: std::hash::Hash + Eq>(
        map: &mut FxHashMap<K, FxHashMap<u64, u32>>,
        key: K,
        lti: u64,
    ) {
        if let Some(counts) = map.get_mut(&key) {
            if let Some(count) = counts.get_mut(&lti) {
                *count -= 1;
                if *count == 0 {
                    counts.remove(&lti);
                }
            }
            if counts.is_empty() {
                map.remove(&key);
            }
        }
    }
    decrement(by_value, (attr, value), lti);
    decrement(by_attr, attr, lti);
}

fn store_pair(constants: &ConstantTable, attr: Symbol, value: SmemValue) -> (Stored, Stored) {
    let value = match value {
        SmemValue::Constant(symbol) => to_stored(constants, symbol),
        SmemValue::Lti(number) => Stored::Lti(number),
    };
    (to_stored(constants, attr), value)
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
