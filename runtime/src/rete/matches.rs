//! The match set: complete matches of productions, as the decision cycle sees them.
//!
//! A match is *new* until the caller fires it (and gives it a payload, its instantiation). A
//! new match whose token goes away simply disappears; a fired one comes back as a
//! [`Retraction`] carrying the payload. New matches are listed newest first, the order Soar
//! fires them in.

use tern_compiler::network::{Network, NodeId, ProductionId};

use super::{MatchId, MatchSlot, MatchState, Matcher, NONE, Retraction, Tag, TokenId, allocate};
use crate::wm::WmeId;

impl Matcher {
    pub(super) fn alloc_match(&mut self, production: ProductionId, token: u32) -> u32 {
        let slot = MatchSlot {
            production,
            token,
            state: MatchState::New,
            next_new: self.first_new,
            prev_new: NONE,
            log_index: self.created.len() as u32,
            filed: false,
        };
        let id = allocate(&mut self.matches, &mut self.free_matches, slot);
        if self.first_new != NONE {
            self.matches[self.first_new as usize].prev_new = id;
        }
        self.first_new = id;
        self.created.push(id);
        id
    }

    fn unlink_new(&mut self, id: u32) {
        let (next, prev) = (self.matches[id as usize].next_new, self.matches[id as usize].prev_new);
        if prev == NONE {
            self.first_new = next;
        } else {
            self.matches[prev as usize].next_new = next;
        }
        if next != NONE {
            self.matches[next as usize].prev_new = prev;
        }
        self.matches[id as usize].next_new = NONE;
        self.matches[id as usize].prev_new = NONE;
    }

    /// The match's token is gone.
    pub(super) fn release_match(&mut self, id: u32, production: ProductionId) {
        match self.matches[id as usize].state {
            MatchState::New => {
                self.unlink_new(id);
                let slot = &self.matches[id as usize];
                if slot.filed {
                    self.cancelled.push(MatchId(id));
                } else {
                    let index = slot.log_index as usize;
                    self.created[index] = NONE;
                }
            }
            MatchState::Fired(payload) => self.retractions.push(Retraction { production, payload }),
        }
        self.free_matches.push(id);
    }

    /// Matches created since the last call that still exist, oldest first; they count as
    /// filed from now on.
    pub fn take_created(&mut self) -> Vec<MatchId> {
        let mut list = Vec::with_capacity(self.created.len());
        self.take_created_into(&mut list);
        list
    }

    /// `take_created` into a list the caller keeps (appended to), so that filing matches
    /// allocates nothing. The log keeps its buffer, so the next matches are logged without
    /// allocating.
    pub fn take_created_into(&mut self, out: &mut Vec<MatchId>) {
        for index in 0..self.created.len() {
            let id = self.created[index];
            if id != NONE {
                self.matches[id as usize].filed = true;
                out.push(MatchId(id));
            }
        }
        self.created.clear();
    }

    /// `take_cancelled` by exchange: `spare` (emptied) becomes the matcher's list, and the
    /// cancelled matches come back in it, so that neither list is allocated afresh.
    pub fn swap_cancelled(&mut self, spare: &mut Vec<MatchId>) {
        spare.clear();
        std::mem::swap(&mut self.cancelled, spare);
    }

    /// `take_retractions` by exchange, as `swap_cancelled`.
    pub fn swap_retractions(&mut self, spare: &mut Vec<Retraction>) {
        spare.clear();
        std::mem::swap(&mut self.retractions, spare);
    }

    /// Filed matches that went away without firing since the last call.
    pub fn take_cancelled(&mut self) -> Vec<MatchId> {
        std::mem::take(&mut self.cancelled)
    }

    /// New matches, newest first.
    pub fn new_matches(&self) -> NewMatches<'_> {
        NewMatches { matcher: self, next: self.first_new }
    }

    pub fn has_new_matches(&self) -> bool {
        self.first_new != NONE
    }

    pub fn match_production(&self, id: MatchId) -> ProductionId {
        self.matches[id.0 as usize].production
    }

    pub fn match_token(&self, id: MatchId) -> TokenId {
        TokenId(self.matches[id.0 as usize].token)
    }

    pub fn match_state(&self, id: MatchId) -> MatchState {
        self.matches[id.0 as usize].state
    }

    /// Marks a new match as fired, with the caller's payload.
    pub fn fire(&mut self, id: MatchId, payload: u32) {
        debug_assert_eq!(self.matches[id.0 as usize].state, MatchState::New);
        self.unlink_new(id.0);
        self.matches[id.0 as usize].state = MatchState::Fired(payload);
    }

    /// Fired matches whose tokens have gone since the last call.
    pub fn take_retractions(&mut self) -> Vec<Retraction> {
        std::mem::take(&mut self.retractions)
    }

    pub fn has_retractions(&self) -> bool {
        !self.retractions.is_empty()
    }

    /// The WMEs of a match, by level: `out[level - 1]` is the WME matched at that level (none
    /// for negated conditions).
    pub fn match_wmes(&self, id: MatchId, out: &mut Vec<Option<WmeId>>) {
        let token = self.matches[id.0 as usize].token;
        // The production node's token adds no level; its parent holds the last WME.
        self.token_wmes(self.tokens[token as usize].parent, out);
    }

    /// The WMEs of a token's chain, by level.
    pub fn token_wmes(&self, token: u32, out: &mut Vec<Option<WmeId>>) {
        out.clear();
        let mut current = token;
        while current != NONE && current != self.root_token {
            let record = &self.tokens[current as usize];
            out.push((record.wme != NONE).then_some(WmeId(record.wme)));
            current = record.parent;
        }
        out.reverse();
    }

    /// The production's current matches (fired or not).
    pub fn matches_of(&self, network: &Network, production: ProductionId) -> Vec<MatchId> {
        let node = network.production(production).node;
        let mut list = Vec::new();
        let mut token = self.nodes[node.index()].first_token;
        while token != NONE {
            list.push(MatchId(self.tokens[token as usize].match_id));
            token = self.tokens[token as usize].next_in_node;
        }
        list.reverse();
        list
    }

    /// For each node on a production's path (root excluded, production node included), how
    /// many partial matches it passes on: what Soar's `matches RULE` counts per condition.
    pub fn partial_match_counts(
        &self,
        network: &Network,
        production: ProductionId,
    ) -> Vec<(NodeId, usize)> {
        let node = network.production(production).node;
        network
            .path_to(node)
            .into_iter()
            .skip(1)
            .map(|node| {
                let state = &self.nodes[node.index()];
                let count = match state.tag {
                    Tag::Negative | Tag::Ncc => state.active_count as usize,
                    _ => state.token_count as usize,
                };
                (node, count)
            })
            .collect()
    }
}

/// Iterates the new matches, newest first.
#[derive(Debug)]
pub struct NewMatches<'a> {
    matcher: &'a Matcher,
    next: u32,
}

impl Iterator for NewMatches<'_> {
    type Item = MatchId;

    fn next(&mut self) -> Option<MatchId> {
        if self.next == NONE {
            return None;
        }
        let id = self.next;
        self.next = self.matcher.matches[id as usize].next_new;
        Some(MatchId(id))
    }
}
