//! Rules coming and going on a live network.
//!
//! A new rule's nodes are filled from what is already there: a new alpha memory from the WMEs
//! that pass its tests (found through working memory's attribute and identifier indexes, not
//! by scanning everything when the key allows it), a new beta node from its parent's tokens.
//! Excising a rule drops the memories of the nodes the network removed; the production's
//! fired matches come back as retractions.

use smallvec::SmallVec;
use tern_compiler::network::{Added, AlphaMemId, Excised, JoinTest, Location, NodeId, NodeKind};

use super::alpha::passes_filters;
use super::{Context, EMPTY_ALPHA, EMPTY_NODE, Matcher, NONE, Tag, TestSet, TokenKey};
use crate::wm::WmeId;

impl Matcher {
    pub(super) fn ensure_node(&mut self, node: NodeId) {
        if self.nodes.len() <= node.index() {
            self.nodes.resize(node.index() + 1, EMPTY_NODE);
        }
    }

    fn ensure_alpha(&mut self, memory: AlphaMemId) {
        if self.alpha.len() <= memory.index() {
            self.alpha.resize(memory.index() + 1, EMPTY_ALPHA);
        }
    }

    /// Fills the memories of a rule's new nodes; new matches join the match set.
    pub fn add_production(&mut self, context: Context<'_>, added: &Added) {
        for &memory in &added.new_alpha_memories {
            self.create_alpha_memory(context, memory);
        }
        for &node in &added.new_nodes {
            self.create_node(context, node);
        }
    }

    fn create_alpha_memory(&mut self, context: Context<'_>, memory: AlphaMemId) {
        self.ensure_alpha(memory);
        self.alpha[memory.index()] = EMPTY_ALPHA;
        self.alpha[memory.index()].live = true;
        let definition = context.network.alpha_memory(memory);
        self.dispatch.register(memory, definition, context.symbols);
        // The WMEs that belong in it, found through the narrowest index the key allows.
        let key = definition.key;
        let candidates: Vec<WmeId> = if let Some(attr) = key.attr {
            context.memory.with_attr(attr).collect()
        } else if let Some(id) = key.id {
            context.memory.of_id(id).collect()
        } else {
            context.memory.iter().map(|(wme_id, _)| wme_id).collect()
        };
        // Oldest first, as they were added.
        for wme_id in candidates.into_iter().rev() {
            let wme = *context.memory.wme(wme_id);
            let key_matches = wme.acceptable == key.acceptable
                && key.id.is_none_or(|id| id == wme.id)
                && key.attr.is_none_or(|attr| attr == wme.attr)
                && key.value.is_none_or(|value| value == wme.value);
            if key_matches && passes_filters(&definition.filters, &wme, context.symbols) {
                if self.wme_links.len() <= wme_id.index() {
                    self.wme_links.resize(wme_id.index() + 1, super::EMPTY_WME_LINKS);
                }
                // No node reads the memory yet, so adding the item activates nothing.
                self.alpha_activation(context, memory, wme_id, &wme);
            }
        }
    }

    fn create_node(&mut self, context: Context<'_>, node: NodeId) {
        self.ensure_node(node);
        let definition = context.network.node(node);
        let parent = definition.parent.expect("only the root has no parent").0;
        let mut state = EMPTY_NODE;
        state.parent = parent;
        state.tag = match &definition.kind {
            NodeKind::Root => Tag::Root,
            NodeKind::Join(_) => Tag::Join,
            NodeKind::Negative(_) => Tag::Negative,
            NodeKind::Ncc { .. } => Tag::Ncc,
            NodeKind::NccPartner { ncc, levels } => {
                state.aux = ncc.0;
                state.levels = *levels;
                Tag::Partner
            }
            NodeKind::Production(production) => {
                state.aux = production.0;
                Tag::Production
            }
        };
        state.level = definition.level;
        if let NodeKind::Join(spec) | NodeKind::Negative(spec) = &definition.kind {
            state.memory = spec.alpha.0;
            // The hashed equality is left out of the tests run on a candidate: every
            // candidate comes from the bucket of the value it compares, so it holds.
            let unhashed: tern_compiler::network::JoinTests = spec
                .tests
                .iter()
                .enumerate()
                .filter(|&(index, _)| spec.hash != Some(index as u8))
                .map(|(_, test)| *test)
                .collect();
            state.test_set = self.intern_tests(&unhashed, spec.hash_test().copied());
        }
        self.nodes[node.index()] = state;

        match &definition.kind {
            NodeKind::Join(spec) | NodeKind::Negative(spec) => {
                let memory = spec.alpha;
                self.alpha[memory.index()].readers.push(node);
                if let Some(test) = spec.hash_test() {
                    self.add_alpha_index(context, memory, test.field);
                    let indexed_node =
                        if matches!(definition.kind, NodeKind::Join(_)) { parent } else { node.0 };
                    self.add_token_index(context, indexed_node, test.other);
                }
                let is_join = matches!(definition.kind, NodeKind::Join(_));
                if !is_join || self.alpha[memory.index()].count > 0 {
                    self.link_left(node.0, parent);
                }
                if is_join
                    && self.alpha[memory.index()].count > 0
                    && self.nodes[parent as usize].active_count > 0
                {
                    self.link_right(node.0);
                }
                if is_join && self.alpha[memory.index()].count == 0 {
                    // Nothing to join with yet.
                    return;
                }
            }
            _ => self.link_left(node.0, parent),
        }
        // Fill from the parent's tokens that it passes on.
        let mut parent_tokens: SmallVec<[u32; 8]> = SmallVec::new();
        let mut token = self.nodes[parent as usize].first_token;
        while token != NONE {
            if self.is_active(token) {
                parent_tokens.push(token);
            }
            token = self.tokens[token as usize].next_in_node;
        }
        // Oldest first.
        for token in parent_tokens.into_iter().rev() {
            self.left_activation(context, node.0, token);
        }
    }

    /// One more join hashes the memory's WMEs on `field`.
    fn add_alpha_index(
        &mut self,
        context: Context<'_>,
        memory: AlphaMemId,
        field: tern_compiler::ir::Field,
    ) {
        let state = &mut self.alpha[memory.index()];
        state.indexed[field as usize] += 1;
        if state.indexed[field as usize] > 1 {
            return;
        }
        let mut item = state.first_item;
        while item != NONE {
            let wme = self.items[item as usize].wme;
            let value = context.memory.wme(WmeId(wme)).field(field);
            self.insert_item_in_bucket(item, field, value);
            item = self.items[item as usize].next_in_memory;
        }
    }

    fn remove_alpha_index(
        &mut self,
        context: Context<'_>,
        memory: AlphaMemId,
        field: tern_compiler::ir::Field,
    ) {
        let state = &mut self.alpha[memory.index()];
        state.indexed[field as usize] -= 1;
        if state.indexed[field as usize] > 0 {
            return;
        }
        let mut item = state.first_item;
        while item != NONE {
            let wme = self.items[item as usize].wme;
            let value = context.memory.wme(WmeId(wme)).field(field);
            let next = self.items[item as usize].next_in_memory;
            self.remove_item_from_bucket(item, field, value);
            item = next;
        }
    }

    /// One more join looks a node's tokens up by `location`.
    fn add_token_index(&mut self, context: Context<'_>, node: u32, location: Location) {
        let mut list = self.nodes[node as usize].index_keys;
        if list == NONE {
            list = match self.free_index_key_lists.pop() {
                Some(list) => list,
                None => {
                    self.index_key_lists.push(SmallVec::new());
                    (self.index_key_lists.len() - 1) as u32
                }
            };
            self.nodes[node as usize].index_keys = list;
        }
        let keys = &mut self.index_key_lists[list as usize];
        if let Some(entry) = keys.iter_mut().find(|(l, _)| *l == location) {
            entry.1 += 1;
            return;
        }
        keys.push((location, 1));
        let level = self.nodes[node as usize].level;
        let mut token = self.nodes[node as usize].first_token;
        while token != NONE {
            let value = self.value_in_own_token(context, token, location, level);
            self.insert_token_in_bucket(token, TokenKey { node, location, value });
            token = self.tokens[token as usize].next_in_node;
        }
    }

    fn remove_token_index(&mut self, node: u32, location: Location) {
        let list = self.nodes[node as usize].index_keys;
        if list == NONE {
            return;
        }
        let keys = &mut self.index_key_lists[list as usize];
        let Some(position) = keys.iter().position(|(l, _)| *l == location) else { return };
        keys[position].1 -= 1;
        if keys[position].1 > 0 {
            return;
        }
        keys.swap_remove(position);
        if keys.is_empty() {
            self.free_index_key_list(node);
        }
        self.remove_entries_for_key(node, location);
    }

    fn free_index_key_list(&mut self, node: u32) {
        let list = self.nodes[node as usize].index_keys;
        if list != NONE {
            self.index_key_lists[list as usize].clear();
            self.free_index_key_lists.push(list);
            self.nodes[node as usize].index_keys = NONE;
        }
    }

    /// The index of a node's join tests among the interned sets (0 for none).
    fn intern_tests(&mut self, tests: &[JoinTest], hash: Option<JoinTest>) -> u32 {
        if tests.is_empty() && hash.is_none() {
            return 0;
        }
        let key: (Box<[JoinTest]>, Option<JoinTest>) = (tests.into(), hash);
        if let Some(&set) = self.test_set_ids.get(&key) {
            self.test_sets[set as usize].users += 1;
            return set;
        }
        let entry = TestSet { tests: tests.into(), hash, users: 1 };
        let set = match self.free_test_sets.pop() {
            Some(set) => {
                self.test_sets[set as usize] = entry;
                set
            }
            None => {
                self.test_sets.push(entry);
                (self.test_sets.len() - 1) as u32
            }
        };
        self.test_set_ids.insert(key, set);
        set
    }

    fn release_tests(&mut self, set: u32) {
        if set == 0 {
            return;
        }
        let entry = &mut self.test_sets[set as usize];
        entry.users -= 1;
        if entry.users == 0 {
            let key = (std::mem::take(&mut entry.tests), entry.hash);
            self.test_set_ids.remove(&key);
            self.free_test_sets.push(set);
        }
    }

    /// Drops the memories of the nodes and alpha memories an excise removed.
    pub fn excise_production(&mut self, context: Context<'_>, excised: &Excised) {
        for (node, definition) in &excised.removed_nodes {
            // Its children went first, so its tokens have no descendants left but matches.
            loop {
                let token = self.nodes[node.index()].first_token;
                if token == NONE {
                    break;
                }
                self.remove_token(context, token);
            }
            self.unlink_left(node.0);
            self.unlink_right(node.0);
            let parent = self.nodes[node.index()].parent;
            if let NodeKind::Join(spec) | NodeKind::Negative(spec) = &definition.kind {
                let memory = spec.alpha;
                let readers = &mut self.alpha[memory.index()].readers;
                if let Some(position) = readers.iter().position(|&r| r == *node) {
                    readers.swap_remove(position);
                }
                if let Some(test) = spec.hash_test() {
                    if self.alpha[memory.index()].live {
                        self.remove_alpha_index(context, memory, test.field);
                    }
                    let indexed_node =
                        if matches!(definition.kind, NodeKind::Join(_)) { parent } else { node.0 };
                    if indexed_node != node.0 {
                        self.remove_token_index(indexed_node, test.other);
                    }
                }
            }
            // A negative node indexes its own tokens; nothing else will take the index down.
            self.free_index_key_list(node.0);
            self.release_tests(self.nodes[node.index()].test_set);
            self.nodes[node.index()] = EMPTY_NODE;
        }
        for (memory, definition) in &excised.removed_alpha_memories {
            self.dispatch.unregister(*memory, definition);
            // Its readers are gone; take its WMEs out quietly.
            let mut item = self.alpha[memory.index()].first_item;
            while item != NONE {
                let next = self.items[item as usize].next_in_memory;
                let wme = self.items[item as usize].wme;
                self.unlink_item_from_wme(item, wme);
                let wme_data = *context.memory.wme(WmeId(wme));
                for field in tern_compiler::ir::Field::ALL {
                    if self.alpha[memory.index()].indexed[field as usize] > 0 {
                        self.remove_item_from_bucket(item, field, wme_data.field(field));
                    }
                }
                self.free_items.push(item);
                self.stats.alpha_items -= 1;
                item = next;
            }
            self.alpha[memory.index()] = EMPTY_ALPHA;
        }
    }

    fn unlink_item_from_wme(&mut self, item: u32, wme: u32) {
        let next = self.items[item as usize].next_of_wme;
        let links = &mut self.wme_links[wme as usize];
        if links.first_item == item {
            links.first_item = next;
            return;
        }
        let mut current = links.first_item;
        while current != NONE {
            let following = self.items[current as usize].next_of_wme;
            if following == item {
                self.items[current as usize].next_of_wme = next;
                return;
            }
            current = following;
        }
    }
}
