//! Rules coming and going on a live network.
//!
//! A new rule's nodes are filled from what is already there: a new alpha memory from the WMEs
//! that pass its tests (found through working memory's attribute and identifier indexes, not
//! by scanning everything when the key allows it), a new beta node from its parent's tokens.
//! Both in the order Soar's would be filled in, and a new node takes its place among its
//! parent's entries, its group's joins and its class's successors as Soar's does (see the
//! matcher's header). Excising a rule drops the memories of the nodes the network removed;
//! the production's fired matches come back as retractions.

use rustc_hash::FxHashMap;
use smallvec::SmallVec;
use tern_compiler::network::{
    Added, AlphaMemId, Excised, JoinSpec, JoinTest, Location, NodeId, NodeKind, ROOT,
};
use tern_grammar::ast::Relation;

use super::alpha::passes_filters;
use super::{
    ClassState, Context, EMPTY_ALPHA, EMPTY_CLASS, EMPTY_NODE, GROUP, GroupKey, GroupState,
    Matcher, NONE, Tag, TestSet, TokenKey,
};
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
        let registered = self.dispatch.register(memory, definition, context.symbols);
        let class = registered.class;
        self.alpha[memory.index()].class = class;
        if self.classes.len() <= class as usize {
            self.classes.resize(class as usize + 1, EMPTY_CLASS);
        }
        // The WMEs of the key, found through the narrowest index the key allows.
        let key = definition.key;
        let candidates: Vec<WmeId> = if let Some(attr) = key.attr {
            context.memory.with_attr(attr).collect()
        } else if let Some(id) = key.id {
            context.memory.of_id(id).collect()
        } else {
            context.memory.iter().map(|(wme_id, _)| wme_id).collect()
        };
        let mut of_key: Vec<(WmeId, u64)> = candidates
            .into_iter()
            .filter(|&wme_id| {
                let wme = context.memory.wme(wme_id);
                wme.acceptable == key.acceptable
                    && key.id.is_none_or(|id| id == wme.id)
                    && key.attr.is_none_or(|attr| attr == wme.attr)
                    && key.value.is_none_or(|value| value == wme.value)
            })
            .map(|wme_id| {
                let entered = self.wme_links.get(wme_id.index()).map_or(0, |links| links.entered);
                (wme_id, entered)
            })
            .collect();
        if registered.new_class {
            let count = u32::try_from(of_key.len()).expect("too many WMEs");
            let generation = self.classes[class as usize].generation;
            self.classes[class as usize] =
                ClassState { count, generation, created: self.entered, ..EMPTY_CLASS };
        }
        // Soar fills a new alpha memory from the WMEs already there, newest first, each put
        // first: it holds them oldest first, the reverse of what arrives later (newest first).
        // A memory of a class that is not new holds them as the class does: those that came
        // after the class newest first, then those it was made with, oldest first. Items go in
        // first, so they are added in the reverse of that order.
        let created = self.classes[class as usize].created;
        of_key.sort_unstable_by_key(|&(_, entered)| {
            if entered <= created { (0, u64::MAX - entered) } else { (1, entered) }
        });
        for (wme_id, _) in of_key {
            let wme = *context.memory.wme(wme_id);
            if self.wme_links.len() <= wme_id.index() {
                self.wme_links.resize(wme_id.index() + 1, super::EMPTY_WME_LINKS);
            }
            if passes_filters(&definition.filters, &wme, context.symbols) {
                // No node reads the memory yet, so adding the item activates nothing.
                self.add_item(memory, wme_id, &wme);
            } else if registered.new_class {
                self.add_orphan(wme_id.0, class);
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
            NodeKind::Ncc { partner } => {
                state.aux = partner.0;
                Tag::Ncc
            }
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
        if !matches!(definition.kind, NodeKind::Join(_)) {
            if self.node_born.len() <= node.index() {
                self.node_born.resize(node.index() + 1, 0);
            }
            self.node_born[node.index()] = self.next_birth();
            self.note_entry(parent);
        }

        match &definition.kind {
            NodeKind::Join(spec) => {
                self.index_for(context, node, parent, spec, true);
                self.nodes[node.index()].ancestor = self.nearest_ancestor_of_class(node.0);
                self.place_in_group(node.0, parent, group_key(spec, definition.level));
                // As Soar makes a positive join: linked on both sides, then unlinked from its
                // class if the parent has no token, or else from its group if the class has
                // no WME.
                self.link_left(node.0);
                self.link_right(node.0);
                if self.nodes[parent as usize].active_count == 0 {
                    self.unlink_right(node.0);
                }
                let class = self.alpha[spec.alpha.index()].class;
                if self.classes[class as usize].count == 0 && self.nodes[node.index()].right_linked
                {
                    self.unlink_left(node.0);
                }
                if self.nodes[parent as usize].active_count == 0 {
                    return;
                }
                // Its tokens as Soar fills the memory below a new join: each WME of its alpha
                // memory in turn joined with the parent's tokens.
                let mut items: SmallVec<[u32; 8]> = SmallVec::new();
                let mut item = self.alpha[spec.alpha.index()].first_item;
                while item != NONE {
                    items.push(self.items[item as usize].wme);
                    item = self.items[item as usize].next_in_memory;
                }
                for wme_id in items {
                    let wme = *context.memory.wme(WmeId(wme_id));
                    self.right_activation(context, node, WmeId(wme_id), &wme);
                }
            }
            NodeKind::Negative(spec) => {
                self.index_for(context, node, parent, spec, false);
                self.nodes[node.index()].ancestor = self.nearest_ancestor_of_class(node.0);
                self.insert_entry_first(parent, node.0);
                // Soar links a new negative node to its class, fills it, and unlinks it again
                // if no token came.
                self.link_right(node.0);
                self.fill_from_parent(context, node.0, parent);
                if self.nodes[node.index()].token_count == 0 {
                    self.unlink_right(node.0);
                }
            }
            NodeKind::Ncc { partner } => {
                // The subnetwork's top goes first among the parent's entries, the NCC node
                // right after it.
                let bottom = context.network.node(*partner).parent.expect("a partner has one");
                let mut top = bottom;
                while let Some(above) = context.network.node(top).parent
                    && above.0 != parent
                {
                    top = above;
                }
                let top_entry = match self.nodes[top.index()].tag {
                    Tag::Join => self.nodes[top.index()].aux | GROUP,
                    _ => top.0,
                };
                self.move_entry_first(parent, top_entry);
                self.insert_entry_after(top_entry, node.0);
                self.fill_from_parent(context, node.0, parent);
            }
            NodeKind::NccPartner { .. } | NodeKind::Production(_) => {
                self.insert_entry_first(parent, node.0);
                self.fill_from_parent(context, node.0, parent);
            }
            NodeKind::Root => unreachable!("the root is never made"),
        }
    }

    /// The indexes a new join or negative node looks WMEs and tokens up by.
    fn index_for(
        &mut self,
        context: Context<'_>,
        node: NodeId,
        parent: u32,
        spec: &JoinSpec,
        is_join: bool,
    ) {
        if let Some(test) = spec.hash_test() {
            self.add_alpha_index(context, spec.alpha, test.field);
            let indexed_node = if is_join { parent } else { node.0 };
            self.add_token_index(context, indexed_node, test.other);
        }
    }

    /// Left-activates a new node with each token its parent passes on, in the order Soar
    /// finds them.
    fn fill_from_parent(&mut self, context: Context<'_>, node: u32, parent: u32) {
        for token in self.replayed_tokens(parent) {
            self.left_activation(context, node, token);
        }
    }

    /// The tokens a node passes on, in the order Soar hands them to a new child: the root's
    /// one token; a negative or NCC node's unblocked tokens, newest first; a join's tokens
    /// as its right activations would make them again, by the WMEs of its alpha memory in
    /// turn, each with the parent's tokens newest first.
    fn replayed_tokens(&self, node: u32) -> Vec<u32> {
        let state = &self.nodes[node as usize];
        match state.tag {
            Tag::Root => vec![self.root_token],
            Tag::Negative | Tag::Ncc => {
                let mut list = Vec::new();
                let mut token = state.first_token;
                while token != NONE {
                    if self.is_active(token) {
                        list.push(token);
                    }
                    token = self.tokens[token as usize].next_in_node;
                }
                list
            }
            Tag::Join => {
                if state.token_count == 0 {
                    return Vec::new();
                }
                let mut position: FxHashMap<u32, u32> = FxHashMap::default();
                let mut token = self.nodes[state.parent as usize].first_token;
                let mut index = 0;
                while token != NONE {
                    position.insert(token, index);
                    index += 1;
                    token = self.tokens[token as usize].next_in_node;
                }
                let mut list = Vec::with_capacity(state.token_count as usize);
                let mut item = self.alpha[state.memory as usize].first_item;
                while item != NONE {
                    let wme = self.items[item as usize].wme;
                    let mut made: SmallVec<[(u32, u32); 4]> = SmallVec::new();
                    let mut token = self.wme_links[wme as usize].first_token;
                    while token != NONE {
                        let record = &self.tokens[token as usize];
                        if record.node == node {
                            made.push((position[&record.parent], token));
                        }
                        token = record.next_of_wme;
                    }
                    made.sort_unstable();
                    list.extend(made.into_iter().map(|(_, token)| token));
                    item = self.items[item as usize].next_in_memory;
                }
                list
            }
            Tag::Partner | Tag::Production => Vec::new(),
        }
    }

    /// A join or negative node's nearest ancestor reading the same class. An NCC node's
    /// ancestors are its subnetwork's, then its parent's, as in Soar.
    fn nearest_ancestor_of_class(&self, node: u32) -> u32 {
        let class = self.alpha[self.nodes[node as usize].memory as usize].class;
        let mut current = node;
        loop {
            let state = &self.nodes[current as usize];
            current = if state.tag == Tag::Ncc {
                self.nodes[state.aux as usize].parent
            } else {
                state.parent
            };
            if current == ROOT.0 || current == NONE {
                return NONE;
            }
            let state = &self.nodes[current as usize];
            if matches!(state.tag, Tag::Join | Tag::Negative)
                && self.alpha[state.memory as usize].class == class
            {
                return current;
            }
        }
    }

    /// Notes that `parent` got an entry just now: the WMEs of its tokens, made before it, have
    /// tokens that Soar would remove in another order than the newest first.
    fn note_entry(&mut self, parent: u32) {
        let mut token = self.nodes[parent as usize].first_token;
        while token != NONE {
            let record = &self.tokens[token as usize];
            if record.wme != NONE {
                self.wme_links[record.wme as usize].late_entries = true;
            }
            token = record.next_in_node;
        }
    }

    /// Puts a new join in its parent's group of its key: a group that gets its second join
    /// moves to the front of the parent's entries (Soar splits its merged memory node), a new
    /// group goes first.
    fn place_in_group(&mut self, node: u32, parent: u32, key: GroupKey) {
        let group = match self.group_ids.get(&(parent, key)) {
            Some(&group) => {
                if self.groups[group as usize].members == 1 {
                    self.move_entry_first(parent, group | GROUP);
                }
                self.groups[group as usize].members += 1;
                group
            }
            None => {
                let record = GroupState {
                    parent,
                    key,
                    first_linked: NONE,
                    members: 1,
                    next_entry: NONE,
                    prev_entry: NONE,
                    born: self.next_birth(),
                };
                self.note_entry(parent);
                let group = match self.free_groups.pop() {
                    Some(group) => {
                        self.groups[group as usize] = record;
                        group
                    }
                    None => {
                        self.groups.push(record);
                        u32::try_from(self.groups.len() - 1).expect("too many groups")
                    }
                };
                self.group_ids.insert((parent, key), group);
                self.insert_entry_first(parent, group | GROUP);
                group
            }
        };
        self.nodes[node as usize].aux = group;
    }

    /// A join leaves its group: the last one takes the group away, and a group back to one
    /// join moves to the front (Soar merges its memory node with the join).
    fn leave_group(&mut self, node: u32) {
        let group = self.nodes[node as usize].aux;
        let record = &mut self.groups[group as usize];
        record.members -= 1;
        let (parent, key, members) = (record.parent, record.key, record.members);
        if members == 0 {
            self.remove_entry(parent, group | GROUP);
            self.group_ids.remove(&(parent, key));
            self.free_groups.push(group);
        } else if members == 1 {
            self.move_entry_first(parent, group | GROUP);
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
        // Each bucket keeps the memory's order: the items go in last first.
        let mut items: SmallVec<[u32; 8]> = SmallVec::new();
        let mut item = state.first_item;
        while item != NONE {
            items.push(item);
            item = self.items[item as usize].next_in_memory;
        }
        for &item in items.iter().rev() {
            let wme = self.items[item as usize].wme;
            let value = context.memory.wme(WmeId(wme)).field(field);
            self.insert_item_in_bucket(item, field, value);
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
        // Each bucket keeps the node's order: the tokens go in last first.
        let mut tokens: SmallVec<[u32; 8]> = SmallVec::new();
        let mut token = self.nodes[node as usize].first_token;
        while token != NONE {
            tokens.push(token);
            token = self.tokens[token as usize].next_in_node;
        }
        for &token in tokens.iter().rev() {
            let value = self.value_in_own_token(context, token, location, level);
            self.insert_token_in_bucket(token, TokenKey { node, location, value });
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
            let parent = self.nodes[node.index()].parent;
            match self.nodes[node.index()].tag {
                Tag::Join => {
                    self.unlink_left(node.0);
                    self.unlink_right(node.0);
                    self.leave_group(node.0);
                }
                Tag::Negative => {
                    self.unlink_right(node.0);
                    self.remove_entry(parent, node.0);
                }
                _ => self.remove_entry(parent, node.0),
            }
            if let NodeKind::Join(spec) | NodeKind::Negative(spec) = &definition.kind {
                let memory = spec.alpha;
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
            let class = self.alpha[memory.index()].class;
            let freed = self.dispatch.unregister(*memory, definition).is_some();
            if freed {
                // Records of the class made before are stale from now on.
                let generation = self.classes[class as usize].generation.wrapping_add(1);
                self.classes[class as usize] = ClassState { generation, ..EMPTY_CLASS };
            }
            // Its readers are gone; take its WMEs out quietly.
            let mut item = self.alpha[memory.index()].first_item;
            while item != NONE {
                let next = self.items[item as usize].next_in_memory;
                let wme = self.items[item as usize].wme;
                self.unlink_item_from_wme(item, wme);
                // A WME the class keeps without an item in it belongs to it all the same.
                if !freed && !self.has_item_of_class(wme, class) {
                    self.add_orphan(wme, class);
                }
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

    fn has_item_of_class(&self, wme: u32, class: u32) -> bool {
        let mut item = self.wme_links[wme as usize].first_item;
        while item != NONE {
            let record = &self.items[item as usize];
            if self.alpha[record.memory as usize].class == class {
                return true;
            }
            item = record.next_of_wme;
        }
        false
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

/// A join's group key: the earlier place its identifier must equal, which Soar hashes on.
fn group_key(spec: &JoinSpec, level: u16) -> GroupKey {
    spec.tests
        .iter()
        .find(|test| {
            test.field == tern_compiler::ir::Field::Id
                && test.relation == Relation::Equal
                && test.other.level < level
        })
        .map(|test| test.other)
}
