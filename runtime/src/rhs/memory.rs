//! Functions about memories and learning: `deep-copy`, `@`, `link-stm-to-ltm`, `dont-learn`
//! and `force-learn`.
//!
//! None of them changes working memory or the long-term stores during the call. They leave
//! requests in [`Effects`](super::Effects) (`extra_wmes`, `lti_links`, `dont_learn`,
//! `force_learn`) for the decision cycle and the memories to carry out, since a firing's
//! changes are made together once all its actions have been evaluated.

use rustc_hash::{FxHashMap, FxHashSet};
use tern_compiler::symbols::{Constant, Symbol};
use tern_compiler::{Arity, FunctionUse};

use super::{Outcome, RhsCall, RhsFunctions, SlotWmes};

pub(super) fn register(functions: &mut RhsFunctions) {
    // Soar would crash on `(deep-copy)`; Tern refuses it when the rule loads.
    functions.register_builtin("deep-copy", Arity::at_least(1), FunctionUse::VALUE, deep_copy);
    functions.register_builtin("@", Arity::exactly(1), FunctionUse::VALUE, lti_number);
    functions.register_builtin(
        "link-stm-to-ltm",
        Arity::exactly(2),
        FunctionUse::ACTION,
        link_stm_to_ltm,
    );
    functions.register_builtin("dont-learn", Arity::exactly(1), FunctionUse::ACTION, dont_learn);
    functions.register_builtin("force-learn", Arity::exactly(1), FunctionUse::ACTION, force_learn);
}

/// Where the copy of one identifier has got to.
struct Frame {
    /// The copy the WMEs are made for.
    copy: Symbol,
    /// The original's (attribute, value) pairs, in Soar's slot order.
    wmes: Vec<(Symbol, Symbol)>,
    /// The WME being copied.
    next: usize,
    /// The copied attribute of that WME, once known.
    attr: Option<Symbol>,
    /// The copied value of that WME, once known.
    value: Option<Symbol>,
}

/// `(deep-copy <id> [<exclusions>])`: a new identifier `D<n>` holding a copy of everything
/// reachable from `<id>`, as extra WMEs of the firing. Each identifier met is copied once, with
/// its own letter, so shared and cyclic structure stays shared and cyclic; constants are kept.
/// Attributes of the exclusions identifier's WMEs are not followed. A constant argument gives
/// the string `*symbol not id*`.
///
/// The walk is Soar's depth-first one: an identifier's copy is made when it is first met and
/// its WMEs are copied before the WME that led to it, so identifiers are numbered and WMEs
/// listed in Soar's order. It keeps its own stack, so a long chain cannot overflow the call
/// stack.
fn deep_copy(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let root = args[0];
    if !root.is_identifier() {
        return Ok(Some(call.string("*symbol not id*")));
    }
    let mut excluded = FxHashSet::default();
    if let Some(&exclusions) = args.get(1) {
        if !exclusions.is_identifier() {
            return Err(format!(
                "Error: non-identifier ({}) passed to deep-copy as its exclusions",
                call.display(exclusions)
            ));
        }
        excluded.extend(call.slots(exclusions, SlotWmes::SlotsOnly).iter().map(|slot| slot.attr));
    }
    let top = call.symbols.identifiers.make(b'D', call.level);
    let mut copies: FxHashMap<Symbol, Symbol> = FxHashMap::default();
    let mut stack = vec![enter(call, &mut copies, &excluded, root, top)];
    while let Some(frame) = stack.last_mut() {
        let Some(&(attr, value)) = frame.wmes.get(frame.next) else {
            stack.pop();
            continue;
        };
        let (original, slot) = match (frame.attr, frame.value) {
            (None, _) => (attr, &mut frame.attr),
            (Some(_), None) => (value, &mut frame.value),
            (Some(attr), Some(value)) => {
                call.effects.extra_wmes.push((frame.copy, attr, value));
                frame.next += 1;
                frame.attr = None;
                frame.value = None;
                continue;
            }
        };
        if !original.is_identifier() {
            *slot = Some(original);
            continue;
        }
        if let Some(&copy) = copies.get(&original) {
            *slot = Some(copy);
            continue;
        }
        let letter = call.symbols.identifiers.get(original).map_or(b'I', |data| data.letter);
        let copy = call.symbols.identifiers.make(letter, call.level);
        *slot = Some(copy);
        let frame = enter(call, &mut copies, &excluded, original, copy);
        stack.push(frame);
    }
    Ok(Some(top))
}

/// Starts copying `original` into `copy`: records the pair and lists the WMEs to copy.
fn enter(
    call: &RhsCall<'_>,
    copies: &mut FxHashMap<Symbol, Symbol>,
    excluded: &FxHashSet<Symbol>,
    original: Symbol,
    copy: Symbol,
) -> Frame {
    copies.insert(original, copy);
    let wmes = call
        .slots(original, SlotWmes::WithInput)
        .into_iter()
        .filter(|slot| !excluded.contains(&slot.attr))
        .flat_map(|slot| slot.wmes)
        .map(|wme| (wme.attr, wme.value))
        .collect();
    Frame { copy, wmes, next: 0, attr: None, value: None }
}

/// `(@ <id>)`: the number of the long-term identifier `<id>` is linked to.
fn lti_number(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let Some(lti) = call.symbols.identifiers.lti(args[0]) else {
        return Err(format!(
            "Error: {} is not linked to a semantic identifier.",
            call.display(args[0])
        ));
    };
    let lti = i64::try_from(lti).unwrap_or(i64::MAX);
    Ok(Some(call.symbols.constants.transient().integer(lti)))
}

/// `(link-stm-to-ltm <id> <n>)`: asks for `<id>` to be linked to long-term identifier `@n`.
/// Semantic memory checks that `@n` exists when it carries the request out.
fn link_stm_to_ltm(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let (id, lti) = (args[0], args[1]);
    if !id.is_identifier() {
        return Err(format!(
            "Error: '@' rhs function cannot accept {} because it is not a Soar identifier",
            call.display(id)
        ));
    }
    let Some(&Constant::Int(number)) = call.symbols.constant(lti) else {
        return Err(format!(
            "Error: '@' rhs function cannot accept {} as an LTI ID because it is not an integer",
            call.display(lti)
        ));
    };
    // Soar reads the number as unsigned, so a negative one names an LTI that cannot exist.
    call.effects.lti_links.push((id, number as u64));
    Ok(None)
}

/// Checks the argument of `dont-learn`/`force-learn` and adds it to `list` once. As in Soar,
/// an identifier that is not a state is added all the same, with an error.
fn flag_state(
    call: &RhsCall<'_>,
    state: Symbol,
    name: &str,
    list: &mut Vec<Symbol>,
) -> Result<(), String> {
    if !state.is_identifier() {
        return Err(format!(
            "Error: non-identifier ({}) passed to {name} function.",
            call.display(state)
        ));
    }
    if !list.contains(&state) {
        list.push(state);
    }
    if !call.symbols.identifiers.is_goal(state) {
        return Err(format!(
            "Error: identifier passed to {name} is not a state: {}.",
            call.display(state)
        ));
    }
    Ok(())
}

/// `(dont-learn <state>)`: no chunks from this state when learning is `except`.
fn dont_learn(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let mut list = std::mem::take(&mut call.effects.dont_learn);
    let result = flag_state(call, args[0], "dont-learn", &mut list);
    call.effects.dont_learn = list;
    result.map(|()| None)
}

/// `(force-learn <state>)`: chunks from this state when learning is `only`.
fn force_learn(call: &mut RhsCall<'_>, args: &[Symbol]) -> Outcome {
    let mut list = std::mem::take(&mut call.effects.force_learn);
    let result = flag_state(call, args[0], "force-learn", &mut list);
    call.effects.force_learn = list;
    result.map(|()| None)
}
