//! Unit tests of the matcher: each node kind, unlinking and relinking, the threshold index,
//! tokens and memory freed by churn and by excises, and rules added to a live network.
//!
//! The property test in `runtime/tests/matcher_oracle.rs` checks match sets against a naive
//! matcher on random rules; these tests look inside the matcher (through the test-only
//! inspection methods at the end of this file) to check what the match sets cannot show.

use tern_compiler::network::{AlphaMemId, NodeKind};
use tern_compiler::{Network, NodeId, ProductionId, lower_production};
use tern_grammar::ast::Item;

use super::{Context, MatchState, Matcher, NONE, Tag};
use crate::rhs::RhsFunctions;
use crate::symbols::SymbolTable;
use crate::wm::{WmeId, WorkingMemory};
use tern_compiler::LowerContext;
use tern_compiler::symbols::Symbol;

/// A network, a matcher and working memory, driven by rule text and symbol names.
struct World {
    network: Network,
    matcher: Matcher,
    memory: WorkingMemory,
    symbols: SymbolTable,
    functions: RhsFunctions,
    state: Symbol,
}

impl World {
    fn new() -> World {
        let mut symbols = SymbolTable::new();
        let state = symbols.identifiers.make(b'S', 1);
        symbols.identifiers.get_mut(state).expect("the state exists").is_goal = true;
        World {
            network: Network::new(),
            matcher: Matcher::new(),
            memory: WorkingMemory::new(),
            symbols,
            functions: RhsFunctions::new(),
            state,
        }
    }

    /// Adds every rule of `text`; returns their ids in order.
    fn rules(&mut self, text: &str) -> Vec<ProductionId> {
        let (file, diagnostics) = tern_grammar::parse(text);
        assert!(diagnostics.is_empty(), "the test rules parse: {diagnostics:?}");
        let mut ids = Vec::new();
        for item in &file.items {
            let Item::Production(production) = item else { panic!("only rules") };
            let mut context = LowerContext {
                constants: &mut self.symbols.constants,
                functions: self.functions.signatures(),
                identifiers: None,
            };
            let lowered = lower_production(production, &mut context);
            let rule = lowered.rule.unwrap_or_else(|| panic!("{:?}", lowered.diagnostics));
            let added = self.network.add(rule).expect("the rule is new");
            let context =
                Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
            self.matcher.add_production(context, &added);
            ids.push(added.production);
        }
        ids
    }

    fn rule(&mut self, text: &str) -> ProductionId {
        self.rules(text)[0]
    }

    fn excise(&mut self, production: ProductionId) {
        let excised = self.network.excise(production).expect("a live rule");
        let context =
            Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
        self.matcher.excise_production(context, &excised);
    }

    /// A symbol by name: `S1` is the state, other names starting with an upper-case letter
    /// and a digit are identifiers made on first use, digits are integers, the rest strings.
    fn symbol(&mut self, name: &str) -> Symbol {
        if name == "S1" {
            return self.state;
        }
        let bytes = name.as_bytes();
        if bytes.len() > 1 && bytes[0].is_ascii_uppercase() && bytes[1].is_ascii_digit() {
            if let Some(symbol) = self.symbols.identifiers.find(name) {
                return symbol;
            }
            return self.symbols.identifiers.make_for_name(name, 1);
        }
        match name.parse::<i64>() {
            Ok(value) => self.symbols.constants.integer(value),
            Err(_) => self.symbols.constants.symbol(name),
        }
    }

    fn add(&mut self, id: &str, attr: &str, value: &str) -> WmeId {
        self.add_wme(id, attr, value, false)
    }

    fn add_acceptable(&mut self, id: &str, attr: &str, value: &str) -> WmeId {
        self.add_wme(id, attr, value, true)
    }

    fn add_wme(&mut self, id: &str, attr: &str, value: &str, acceptable: bool) -> WmeId {
        let (id, attr, value) = (self.symbol(id), self.symbol(attr), self.symbol(value));
        let wme = self.memory.add(id, attr, value, acceptable);
        let context =
            Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
        self.matcher.add_wme(context, wme);
        wme
    }

    fn remove(&mut self, wme: WmeId) {
        let context =
            Context { network: &self.network, memory: &self.memory, symbols: &self.symbols };
        self.matcher.remove_wme(context, wme);
        self.memory.remove(wme);
    }

    /// How many matches the rule has now.
    fn matches(&self, production: ProductionId) -> usize {
        self.matcher.matches_of(&self.network, production).len()
    }

    /// The rule's nodes from the first condition down, root excluded.
    fn path(&self, production: ProductionId) -> Vec<NodeId> {
        let node = self.network.production(production).node;
        self.network.path_to(node).into_iter().skip(1).collect()
    }

    fn alpha_of(&self, node: NodeId) -> AlphaMemId {
        match &self.network.node(node).kind {
            NodeKind::Join(spec) | NodeKind::Negative(spec) => spec.alpha,
            other => panic!("{other:?} reads no alpha memory"),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Node kinds
// ---------------------------------------------------------------------------------------------

#[test]
fn join_nodes_join_on_hashed_and_relational_tests() {
    let mut world = World::new();
    let rule = world.rule(
        "sp {join (state <s> ^item <i>) (<i> ^size <z>) (<s> ^limit { > <z> }) --> (<s> ^ok <i>)}",
    );
    world.add("S1", "limit", "5");
    world.add("S1", "item", "I1");
    world.add("S1", "item", "I2");
    assert_eq!(world.matches(rule), 0, "no item has a size yet");
    let small = world.add("I1", "size", "3");
    assert_eq!(world.matches(rule), 1, "3 < 5");
    world.add("I2", "size", "9");
    assert_eq!(world.matches(rule), 1, "9 is not below the limit");
    world.add("I2", "size", "4");
    assert_eq!(world.matches(rule), 2);
    world.remove(small);
    assert_eq!(world.matches(rule), 1);
}

#[test]
fn alpha_filters_test_constants_disjunctions_and_acceptable_preferences() {
    let mut world = World::new();
    let rules = world.rules(
        "sp {disjunction (state <s> ^color << red blue >>) --> (<s> ^warm-or-cold yes)}
         sp {relation (state <s> ^count { >= 2 < 4 }) --> (<s> ^small yes)}
         sp {acceptable (state <s> ^operator <o> +) --> (<s> ^proposed <o>)}
         sp {selected (state <s> ^operator <o>) --> (<s> ^chosen <o>)}",
    );
    let [disjunction, relation, acceptable, selected] = rules[..] else { unreachable!() };
    world.add("S1", "color", "green");
    assert_eq!(world.matches(disjunction), 0);
    world.add("S1", "color", "blue");
    assert_eq!(world.matches(disjunction), 1);
    for count in ["1", "2", "3", "4"] {
        world.add("S1", "count", count);
    }
    assert_eq!(world.matches(relation), 2, "2 and 3 pass, 1 and 4 do not");
    world.add_acceptable("S1", "operator", "O1");
    assert_eq!((world.matches(acceptable), world.matches(selected)), (1, 0));
    world.add("S1", "operator", "O1");
    assert_eq!((world.matches(acceptable), world.matches(selected)), (1, 1));
}

#[test]
fn negative_nodes_block_and_unblock() {
    let mut world = World::new();
    let rule =
        world.rule("sp {negative (state <s> ^block <b>) -(<b> ^on <other>) --> (<s> ^clear <b>)}");
    world.add("S1", "block", "B1");
    world.add("S1", "block", "B2");
    assert_eq!(world.matches(rule), 2);
    let on = world.add("B1", "on", "B2");
    let on_again = world.add("B1", "on", "B3");
    assert_eq!(world.matches(rule), 1, "B1 is blocked");
    world.remove(on);
    assert_eq!(world.matches(rule), 1, "B1 is still blocked by its other ^on");
    world.remove(on_again);
    assert_eq!(world.matches(rule), 2, "nothing blocks B1 any more");
    let node = world.path(rule)[1];
    assert_eq!(world.matcher.nodes[node.index()].tag, Tag::Negative);
    assert_eq!(world.matcher.stats().join_results, 0);
}

#[test]
fn ncc_nodes_count_subnetwork_results_in_any_order() {
    let mut world = World::new();
    let rule = world.rule(
        "sp {ncc (state <s> ^block <b>) -{ (<b> ^on-top <t>) (<t> ^color red) } --> (<s> ^safe <b>)}",
    );
    // The subnetwork's WMEs arrive before the token the NCC node blocks.
    let top = world.add("B1", "on-top", "B2");
    let red = world.add("B2", "color", "red");
    world.add("S1", "block", "B1");
    assert_eq!(world.matches(rule), 0, "a red block is on top");
    world.remove(red);
    assert_eq!(world.matches(rule), 1);
    let red_again = world.add("B2", "color", "red");
    assert_eq!(world.matches(rule), 0);
    let second_top = world.add("B1", "on-top", "B3");
    world.add("B3", "color", "red");
    world.remove(red_again);
    assert_eq!(world.matches(rule), 0, "B3 is red and on top too");
    world.remove(second_top);
    world.remove(top);
    assert_eq!(world.matches(rule), 1);
    let path = world.path(rule);
    let ncc = path[path.len() - 2];
    assert_eq!(world.matcher.nodes[ncc.index()].tag, Tag::Ncc);
}

#[test]
fn production_nodes_report_matches_as_created_cancelled_and_retracted() {
    let mut world = World::new();
    let rule = world.rule("sp {production (state <s> ^a <x>) --> (<s> ^b <x>)}");
    let first = world.add("S1", "a", "1");
    let created = world.matcher.take_created();
    assert_eq!(created.len(), 1);
    assert_eq!(world.matcher.match_production(created[0]), rule);
    assert_eq!(world.matcher.match_state(created[0]), MatchState::New);
    // A filed match that goes before it fires is cancelled.
    world.remove(first);
    assert_eq!(world.matcher.take_cancelled(), created);
    assert!(world.matcher.take_retractions().is_empty());
    // A fired match that goes is retracted, with its payload.
    world.add("S1", "a", "2");
    let created = world.matcher.take_created();
    world.matcher.fire(created[0], 77);
    let second = world.memory.iter().map(|(id, _)| id).next().expect("one WME");
    world.remove(second);
    let retractions = world.matcher.take_retractions();
    assert_eq!(retractions.len(), 1);
    assert_eq!((retractions[0].production, retractions[0].payload), (rule, 77));
    // A match that comes and goes between two looks is never reported.
    let third = world.add("S1", "a", "3");
    world.remove(third);
    assert!(world.matcher.take_created().is_empty());
    assert!(world.matcher.take_cancelled().is_empty());
}

#[test]
fn partial_match_counts_show_where_a_rule_stops_matching() {
    let mut world = World::new();
    let rule = world.rule("sp {counts (state <s> ^item <i>) (<i> ^color red) --> (<s> ^red <i>)}");
    world.add("S1", "item", "I1");
    world.add("S1", "item", "I2");
    world.add("I2", "color", "blue");
    let counts: Vec<usize> = world
        .matcher
        .partial_match_counts(&world.network, rule)
        .into_iter()
        .map(|(_, count)| count)
        .collect();
    assert_eq!(counts, [2, 0, 0], "two items, neither red: the second condition fails first");
}

// ---------------------------------------------------------------------------------------------
// Unlinking
// ---------------------------------------------------------------------------------------------

#[test]
fn a_join_whose_alpha_memory_is_empty_is_left_unlinked_and_relinked() {
    let mut world = World::new();
    let rules = world.rules(
        "sp {present (state <s> ^name count) (<s> ^count <c>) --> (<s> ^seen <c>)}
         sp {absent (state <s> ^name count) (<s> ^never <c>) --> (<s> ^seen <c>)}",
    );
    world.add("S1", "name", "count");
    world.add("S1", "count", "1");
    let present = world.path(rules[0])[1];
    let absent = world.path(rules[1])[1];
    let parent = world.path(rules[0])[0];
    assert!(world.matcher.linked_children_of(parent).contains(&present));
    assert!(
        !world.matcher.linked_children_of(parent).contains(&absent),
        "a join that found its alpha memory empty is not among its parent's linked children"
    );
    assert!(
        world.matcher.successors_of(world.alpha_of(absent)).contains(&absent),
        "a join is never unlinked on both sides: it waits for a WME among the successors"
    );
    // Its memory gets a WME: the join is relinked and matches.
    let never = world.add("S1", "never", "2");
    assert!(world.matcher.linked_children_of(parent).contains(&absent));
    assert!(world.matcher.successors_of(world.alpha_of(absent)).contains(&absent));
    assert_eq!(world.matches(rules[1]), 1);
    // And unlinked again when the memory empties.
    world.remove(never);
    assert!(!world.matcher.linked_children_of(parent).contains(&absent));
    assert!(world.matcher.successors_of(world.alpha_of(absent)).contains(&absent));
    assert_eq!(world.matches(rules[0]), 1);
}

#[test]
fn a_join_whose_parent_has_no_tokens_is_right_unlinked_and_relinked() {
    let mut world = World::new();
    let rule = world.rule("sp {right (state <s> ^item <i>) (<i> ^color red) --> (<s> ^red <i>)}");
    world.add("I1", "color", "red");
    let join = world.path(rule)[1];
    let memory = world.alpha_of(join);
    assert!(
        !world.matcher.successors_of(memory).contains(&join),
        "no token above: a new ^color WME must not visit the join"
    );
    let item = world.add("S1", "item", "I1");
    assert!(world.matcher.successors_of(memory).contains(&join));
    assert_eq!(world.matches(rule), 1);
    world.remove(item);
    assert!(!world.matcher.successors_of(memory).contains(&join));
    assert_eq!(world.matches(rule), 0);
}

#[test]
fn negative_nodes_stay_left_linked_and_are_right_linked_while_they_have_tokens() {
    let mut world = World::new();
    let rule = world.rule("sp {neg (state <s> ^item <i>) -(<i> ^broken yes) --> (<s> ^ok <i>)}");
    let negative = world.path(rule)[1];
    let parent = world.path(rule)[0];
    let memory = world.alpha_of(negative);
    assert!(world.matcher.linked_children_of(parent).contains(&negative));
    assert!(!world.matcher.successors_of(memory).contains(&negative));
    let item = world.add("S1", "item", "I1");
    assert!(world.matcher.successors_of(memory).contains(&negative));
    world.remove(item);
    assert!(!world.matcher.successors_of(memory).contains(&negative));
}

/// The point of unlinking: a thousand rules whose last memories are empty cost a new token
/// above them no visit.
#[test]
fn many_unlinked_joins_are_not_visited() {
    let mut world = World::new();
    let mut text = String::new();
    for index in 0..1_000 {
        text.push_str(&format!(
            "sp {{absent*{index} (state <s> ^count <c>) (<c> ^absent{index} <x>) --> (<s> ^x <x>)}}\n"
        ));
    }
    let rules = world.rules(&text);
    let parent = world.path(rules[0])[0];
    for value in 0..10 {
        let count = world.add("S1", "count", &value.to_string());
        world.remove(count);
    }
    assert!(world.matcher.linked_children_of(parent).is_empty());
    world.add("S1", "absent7", "3");
    assert_eq!(world.matcher.linked_children_of(parent), [world.path(rules[7])[1]]);
}

/// Soar's lists under churn: WMEs come and go, rules with filters of every kind are added and
/// excised, and after every step each class counts the WMEs of its key (whatever the filters
/// of its memories), a join is never unlinked on both sides, and each list holds exactly the
/// nodes that say they are linked into it.
#[test]
fn classes_count_their_wmes_and_the_lists_stay_whole_under_churn() {
    let mut world = World::new();
    let texts = [
        "sp {a (state <s> ^count > 3 ^item <i>) (<i> ^color red) --> (<s> ^a <i>)}",
        "sp {b (state <s> ^count < 5 ^item <i>) -(<i> ^color blue) --> (<s> ^b <i>)}",
        "sp {c (state <s> ^item <i>) (<i> ^color << red green >>) --> (<s> ^c <i>)}",
        "sp {d (state <s> ^item <i>) -{ (<i> ^part <p>) (<p> ^color red) } --> (<s> ^d <i>)}",
        "sp {e (state <s> ^<attr> red) --> (<s> ^e <attr>)}",
        "sp {f (state <s> ^item <i> ^count <c>) (<i> ^size > <c>) --> (<s> ^f <i>)}",
        "sp {g (state <s> ^item <i>) (<i> ^item <j>) (<j> ^item <k>) --> (<s> ^g <k>)}",
    ];
    let mut live: Vec<Option<ProductionId>> = vec![None; texts.len()];
    let ids = ["S1", "I1", "I2", "P1"];
    let attrs = ["count", "item", "color", "part", "size"];
    let values = ["1", "4", "7", "red", "blue", "green", "I1", "I2", "P1"];
    let mut wmes: Vec<WmeId> = Vec::new();
    let mut state = 7_u32;
    let mut next = |bound: usize| {
        state = state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
        (state >> 8) as usize % bound
    };
    for step in 0..3_000 {
        match next(10) {
            0 => {
                let rule = next(texts.len());
                match live[rule].take() {
                    Some(production) => world.excise(production),
                    None => live[rule] = Some(world.rule(texts[rule])),
                }
            }
            1..=4 if !wmes.is_empty() => {
                let wme = wmes.swap_remove(next(wmes.len()));
                world.remove(wme);
            }
            _ => {
                let (id, attr, value) = (ids[next(4)], attrs[next(5)], values[next(9)]);
                let wme = world.add_wme(id, attr, value, next(8) == 0);
                wmes.push(wme);
            }
        }
        let context =
            Context { network: &world.network, memory: &world.memory, symbols: &world.symbols };
        world.matcher.check_order_lists(context, step);
    }
}

// ---------------------------------------------------------------------------------------------
// The threshold index
// ---------------------------------------------------------------------------------------------

#[test]
fn thresholds_are_indexed_so_a_wme_visits_only_the_memories_it_passes() {
    let mut world = World::new();
    let mut text = String::new();
    for k in 0..1_000 {
        text.push_str(&format!(
            "sp {{above*{k} (state <s> ^count {{ > {k} }}) --> (<s> ^above {k})}}\n"
        ));
        text.push_str(&format!(
            "sp {{at-most*{k} (state <s> ^count {{ <= {k} }}) --> (<s> ^at-most {k})}}\n"
        ));
    }
    world.rules(&text);
    let wme = world.add("S1", "count", "10");
    let wme = *world.memory.wme(wme);
    let mut candidates = Vec::new();
    world.matcher.dispatch.candidates(&wme, &world.symbols, &mut candidates);
    // `> k` for k in 0..10 and `<= k` for k in 10..1000 pass; nothing else is visited.
    assert_eq!(candidates.len(), 10 + 990);
    assert_eq!(world.matcher.stats().alpha_items, 1_000);
    // A value that passes few thresholds visits few memories.
    let low = world.add("S1", "count", "-5");
    let low = *world.memory.wme(low);
    candidates.clear();
    world.matcher.dispatch.candidates(&low, &world.symbols, &mut candidates);
    assert_eq!(candidates.len(), 1_000, "only the `<= k` memories");
    let high = world.add("S1", "count", "5000");
    let high = *world.memory.wme(high);
    candidates.clear();
    world.matcher.dispatch.candidates(&high, &world.symbols, &mut candidates);
    assert_eq!(candidates.len(), 1_000, "only the `> k` memories");
    let text_value = world.add("S1", "count", "many");
    let text_value = *world.memory.wme(text_value);
    candidates.clear();
    world.matcher.dispatch.candidates(&text_value, &world.symbols, &mut candidates);
    assert!(candidates.is_empty(), "a string passes no numeric threshold");
}

// ---------------------------------------------------------------------------------------------
// Memory
// ---------------------------------------------------------------------------------------------

#[test]
fn tokens_are_freed_over_a_long_churn() {
    let mut world = World::new();
    world.rules(
        "sp {a (state <s> ^item <i>) (<i> ^size <z>) -(<i> ^broken yes) --> (<s> ^ok <i>)}
         sp {b (state <s> ^item <i>) -{ (<i> ^part <p>) (<p> ^color red) } --> (<s> ^fine <i>)}
         sp {c (state <s> ^item <i> ^item { <> <i> <j> }) --> (<s> ^pair <i>)}",
    );
    let baseline = world.matcher.stats();
    let mut peak = 0;
    for round in 0..300 {
        let mut wmes = Vec::new();
        for item in 0..4 {
            let id = format!("I{}", round * 4 + item + 1);
            wmes.push(world.add("S1", "item", &id));
            wmes.push(world.add(&id, "size", "1"));
            if item % 2 == 0 {
                wmes.push(world.add(&id, "broken", "yes"));
            }
            let part = format!("P{}", round * 4 + item + 1);
            wmes.push(world.add(&id, "part", &part));
            wmes.push(world.add(&part, "color", if item == 1 { "red" } else { "blue" }));
        }
        world.matcher.take_created();
        peak = peak.max(world.matcher.stats().tokens);
        // Remove in another order than they came.
        wmes.reverse();
        wmes.rotate_left(round % 7);
        for wme in wmes {
            world.remove(wme);
        }
        world.matcher.take_created();
        world.matcher.take_cancelled();
        let stats = world.matcher.stats();
        assert_eq!(stats.tokens, baseline.tokens, "round {round}: tokens left behind");
        assert_eq!(stats.alpha_items, 0, "round {round}");
        assert_eq!(stats.join_results, 0, "round {round}");
    }
    assert!(peak > baseline.tokens + 20, "the churn made tokens: {peak}");
    // Freed slots are reused: there are never more slots than tokens alive at once.
    assert_eq!(world.matcher.tokens.len(), world.matcher.stats().peak_tokens);
    assert!(world.matcher.token_buckets.is_empty() && world.matcher.item_buckets.is_empty());
}

#[test]
fn excising_every_rule_frees_the_matchers_memory() {
    let mut world = World::new();
    let rules = world.rules(
        "sp {a (state <s> ^item <i>) (<i> ^size <z>) -(<i> ^broken yes) --> (<s> ^ok <i>)}
         sp {b (state <s> ^item <i>) -{ (<i> ^part <p>) (<p> ^color red) } --> (<s> ^fine <i>)}
         sp {c (state <s> ^item <i>) (<i> ^size { > 2 }) --> (<s> ^big <i>)}",
    );
    for item in 1..=5 {
        let id = format!("I{item}");
        world.add("S1", "item", &id);
        world.add(&id, "size", &item.to_string());
        world.add(&id, "broken", "yes");
        world.add(&id, "part", &format!("P{item}"));
        world.add(&format!("P{item}"), "color", "red");
    }
    let created = world.matcher.take_created();
    assert_eq!(created.len(), 3, "c matches I3, I4 and I5");
    world.matcher.fire(created[0], 1);
    let nodes_in_use = world.network.node_count();
    assert!(world.matcher.stats().tokens > 10);
    for rule in rules {
        world.excise(rule);
    }
    assert_eq!(world.network.node_count(), 1, "only the root is left of {nodes_in_use} nodes");
    let stats = world.matcher.stats();
    assert_eq!(stats.tokens, 1, "only the root token is left");
    assert_eq!((stats.alpha_items, stats.join_results), (0, 0));
    assert_eq!(world.matcher.take_retractions().len(), 1, "the fired match is retracted");
    assert!(world.matcher.token_buckets.is_empty(), "token indexes are gone");
    assert!(world.matcher.item_buckets.is_empty(), "alpha indexes are gone");
    assert!(world.matcher.ncc_entries.is_empty());
    assert!(world.matcher.test_set_ids.is_empty(), "interned join tests are released");
    assert!(world.matcher.index_key_lists.iter().all(|keys| keys.is_empty()));
    assert!(world.matcher.alpha.iter().all(|memory| memory.first_item == NONE));
    assert_eq!(world.matcher.linked_children_of(tern_compiler::ROOT), []);
    // The working memory is untouched and a new rule still sees it.
    let again = world.rule("sp {d (state <s> ^item <i>) --> (<s> ^seen <i>)}");
    assert_eq!(world.matches(again), 5);
}

#[test]
fn excising_a_shared_rule_keeps_the_tokens_of_the_other() {
    let mut world = World::new();
    // `^size <z>` binds a variable, so it is joined after the test `^color red` and the two
    // rules share their first two conditions (two constant tests would tie, and the one on the
    // attribute seen later would go first).
    let rules = world.rules(
        "sp {one (state <s> ^item <i>) (<i> ^color red) --> (<s> ^red <i>)}
         sp {two (state <s> ^item <i>) (<i> ^color red) (<i> ^size <z>) --> (<s> ^red-of-size <z>)}",
    );
    world.add("S1", "item", "I1");
    world.add("I1", "color", "red");
    world.add("I1", "size", "big");
    assert_eq!((world.matches(rules[0]), world.matches(rules[1])), (1, 1));
    let tokens = world.matcher.stats().tokens;
    world.excise(rules[1]);
    assert_eq!(world.matches(rules[0]), 1);
    // Two tokens went: the ^size join's and the production node's.
    assert_eq!(world.matcher.stats().tokens, tokens - 2);
}

// ---------------------------------------------------------------------------------------------
// Live add
// ---------------------------------------------------------------------------------------------

#[test]
fn a_rule_added_to_a_live_network_matches_the_wmes_already_there() {
    let mut world = World::new();
    world.rule("sp {early (state <s> ^item <i>) --> (<s> ^seen <i>)}");
    world.add("S1", "item", "I1");
    world.add("S1", "item", "I2");
    world.add("I1", "color", "red");
    world.add("I2", "color", "blue");
    world.add("I2", "broken", "yes");
    world.add("I1", "part", "P1");
    world.add("P1", "color", "red");
    world.matcher.take_created();
    // Shares the `^item` join, has a new alpha memory and a negation that already blocks.
    let shared = world.rule(
        "sp {shared (state <s> ^item <i>) (<i> ^color <c>) -(<i> ^broken yes) --> (<s> ^ok <c>)}",
    );
    assert_eq!(world.matches(shared), 1, "I1 is red and not broken; I2 is broken");
    let ncc = world.rule(
        "sp {ncc (state <s> ^item <i>) -{ (<i> ^part <p>) (<p> ^color red) } --> (<s> ^fine <i>)}",
    );
    assert_eq!(world.matches(ncc), 1, "I1 has a red part; I2 has none");
    let created = world.matcher.take_created();
    assert_eq!(created.len(), 2, "the new matches are reported like any other");
    // And they keep up with changes after the add.
    world.add("S1", "item", "I3");
    assert_eq!(world.matches(ncc), 2);
}

// ---------------------------------------------------------------------------------------------
// Inspection for the tests
// ---------------------------------------------------------------------------------------------

impl Matcher {
    /// The join and negative nodes reached when a token of `node` is passed on.
    fn linked_children_of(&self, node: NodeId) -> Vec<NodeId> {
        self.linked_children(node.0).into_iter().map(NodeId).collect()
    }

    /// The invariants of the lists that order activations (see
    /// `classes_count_their_wmes_and_the_lists_stay_whole_under_churn`).
    fn check_order_lists(&self, context: Context<'_>, step: usize) {
        for (memory, definition) in context.network.alpha_memories() {
            let class = self.alpha[memory.index()].class;
            let key = definition.key;
            let of_key = context
                .memory
                .iter()
                .filter(|(_, wme)| {
                    wme.acceptable == key.acceptable
                        && key.id.is_none_or(|id| id == wme.id)
                        && key.attr.is_none_or(|attr| attr == wme.attr)
                        && key.value.is_none_or(|value| value == wme.value)
                })
                .count();
            assert_eq!(self.classes[class as usize].count as usize, of_key, "step {step}");
            let mut listed: Vec<u32> = Vec::new();
            let mut node = self.classes[class as usize].first_successor;
            let mut previous = NONE;
            while node != NONE {
                let state = &self.nodes[node as usize];
                assert!(state.right_linked, "step {step}: a listed node says it is linked");
                assert_eq!(self.alpha[state.memory as usize].class, class, "step {step}");
                assert_eq!(state.prev_successor, previous, "step {step}");
                listed.push(node);
                previous = node;
                node = state.next_successor;
            }
            assert_eq!(self.classes[class as usize].last_successor, previous, "step {step}");
            // A node comes before its linked ancestors of the class, so that a WME reaches it
            // before the tokens its ancestors make from the same WME do.
            for (position, &node) in listed.iter().enumerate() {
                let mut ancestor = self.nodes[node as usize].ancestor;
                while ancestor != NONE {
                    if let Some(at) = listed.iter().position(|&other| other == ancestor) {
                        assert!(at > position, "step {step}: an ancestor comes after");
                    }
                    ancestor = self.nodes[ancestor as usize].ancestor;
                }
            }
            let listed = listed.len();
            let linked = context
                .network
                .nodes()
                .filter(|(node, _)| {
                    let state = &self.nodes[node.index()];
                    matches!(state.tag, Tag::Join | Tag::Negative)
                        && state.right_linked
                        && self.alpha[state.memory as usize].class == class
                })
                .count();
            assert_eq!(listed, linked, "step {step}: every linked node is listed once");
        }
        for (node, _) in context.network.nodes() {
            let state = &self.nodes[node.index()];
            if state.tag != Tag::Join {
                continue;
            }
            assert!(state.left_linked || state.right_linked, "step {step}: never both unlinked");
            let group = &self.groups[state.aux as usize];
            let mut member = group.first_linked;
            let mut found = false;
            while member != NONE {
                assert!(self.nodes[member as usize].left_linked, "step {step}");
                assert_eq!(self.nodes[member as usize].aux, state.aux, "step {step}");
                found |= member == node.0;
                member = self.nodes[member as usize].next_linked;
            }
            assert_eq!(found, state.left_linked, "step {step}: in its group's list iff linked");
        }
    }

    /// The nodes reading `memory` that a WME of its class right-activates, in order.    /// The nodes reading `memory` that a WME of its class right-activates, in order.
    fn successors_of(&self, memory: AlphaMemId) -> Vec<NodeId> {
        let mut list = Vec::new();
        let class = self.alpha[memory.index()].class;
        let mut node = self.classes[class as usize].first_successor;
        while node != NONE {
            if self.nodes[node as usize].memory == memory.0 {
                list.push(NodeId(node));
            }
            node = self.nodes[node as usize].next_successor;
        }
        list
    }
}
