//! Firing a rule: binding its variables from the match, running its right-hand side, and
//! recording the instantiation and the preferences it made.
//!
//! Actions run in textual order (after the compiler's expansion of dot paths and several
//! values), and within an action the identifier, attribute, value and referent are evaluated
//! in that order, so new identifiers are numbered as Soar numbers them. A bad RHS call is
//! reported with the rule's name; the action that needed its value is dropped and the rest of
//! the rule still runs.

use smallvec::SmallVec;
use tern_compiler::ir::{Action, FunctionCall, PreferenceKind, RhsValue, Rule, VariableRole};
use tern_compiler::symbols::Symbol;

use super::Agent;
use super::state::{InstId, Instantiation, MatchedWme, NO_ACTION, PrefId, Preference};
use crate::rete::MatchId;
use crate::rhs::{Effects, RhsCall, RhsFunctions};
use crate::symbols::SymbolTable;
use crate::trace::TraceEvent;
use crate::wm::WorkingMemory;

/// Evaluates RHS values for one firing.
struct Evaluator<'a> {
    symbols: &'a mut SymbolTable,
    memory: &'a WorkingMemory,
    functions: &'a mut RhsFunctions,
    effects: &'a mut Effects,
    rule: &'a Rule,
    bindings: Vec<Option<Symbol>>,
    level: u32,
    decisions: u64,
    /// The attributes of an identifier's slots in the order they were made.
    slot_order: &'a dyn Fn(Symbol) -> SmallVec<[Symbol; 8]>,
    /// Each bad call's message, with where the firing's written text stood when it was
    /// made, so that the two are shown in the order the actions ran.
    errors: Vec<(usize, String)>,
}

impl Evaluator<'_> {
    fn eval(&mut self, value: &RhsValue) -> Option<Symbol> {
        match value {
            RhsValue::Constant(symbol) => Some(*symbol),
            RhsValue::Variable(var) => {
                if let Some(bound) = self.bindings[var.index()] {
                    return Some(bound);
                }
                let info = self.rule.variable(*var);
                if info.role != VariableRole::NewIdentifier {
                    return None;
                }
                let id = self.symbols.identifiers.make_for_name(&info.name, self.level);
                self.bindings[var.index()] = Some(id);
                Some(id)
            }
            RhsValue::Call(call) => self.eval_call(call),
        }
    }

    fn eval_call(&mut self, call: &FunctionCall) -> Option<Symbol> {
        {
            {
                let mut args: SmallVec<[Symbol; 4]> = SmallVec::new();
                let mut complete = true;
                for arg in &call.args {
                    match self.eval(arg) {
                        Some(symbol) => args.push(symbol),
                        None => complete = false,
                    }
                }
                if !complete {
                    return None;
                }
                let mut rhs_call = RhsCall {
                    symbols: self.symbols,
                    memory: self.memory,
                    effects: self.effects,
                    decisions: self.decisions,
                    level: self.level,
                    slot_order: Some(self.slot_order),
                };
                match self.functions.call(call.function, &mut rhs_call, &args) {
                    Ok(result) => result,
                    Err(message) => {
                        self.errors.push((self.effects.output.len(), message));
                        None
                    }
                }
            }
        }
    }
}

/// A preference the firing will make, before it is recorded.
struct Made {
    /// The index of the action in the rule (`NO_ACTION` for WMEs `deep-copy` made).
    action: u16,
    kind: PreferenceKind,
    id: Symbol,
    attr: Symbol,
    value: Symbol,
    referent: Option<Symbol>,
}

impl Agent {
    /// Runs the `(cmd ...)` calls of a rule whose arguments are known before it fires, with the
    /// command interpreter; `None` when there is no interpreter or no such call.
    fn run_rhs_commands(
        &self,
        rule: &Rule,
        bindings: &[Option<Symbol>],
    ) -> Option<rustc_hash::FxHashMap<String, Result<String, String>>> {
        let interpreter = self.command_interpreter.as_ref()?;
        let cmd = self.cmd_function?;
        let calls = Self::command_calls(rule, cmd);
        if calls.is_empty() {
            return None;
        }
        let mut replies = rustc_hash::FxHashMap::default();
        for call in calls {
            let mut words = Vec::with_capacity(call.args.len());
            for arg in &call.args {
                let symbol = match arg {
                    RhsValue::Constant(symbol) => Some(*symbol),
                    RhsValue::Variable(var) => bindings.get(var.index()).copied().flatten(),
                    RhsValue::Call(_) => None,
                };
                let Some(symbol) = symbol else {
                    words.clear();
                    break;
                };
                let mut text = String::new();
                self.symbols.write_text(&mut text, symbol);
                words.push(text);
            }
            if words.is_empty() {
                continue;
            }
            let line = words.join(" ");
            let reply = interpreter(self, &line);
            replies.insert(line, reply);
        }
        Some(replies)
    }

    /// The `(cmd ...)` calls of a rule's actions, in the order they are written.
    fn command_calls(rule: &Rule, cmd: tern_compiler::FunctionId) -> Vec<&FunctionCall> {
        let mut calls: Vec<&FunctionCall> = Vec::new();
        fn collect<'r>(
            value: &'r RhsValue,
            cmd: tern_compiler::FunctionId,
            calls: &mut Vec<&'r FunctionCall>,
        ) {
            if let RhsValue::Call(call) = value {
                if call.function == cmd {
                    calls.push(call);
                }
                for arg in &call.args {
                    collect(arg, cmd, calls);
                }
            }
        }
        for action in &rule.actions {
            match action {
                Action::Call(call) => {
                    if call.function == cmd {
                        calls.push(call);
                    }
                    for arg in &call.args {
                        collect(arg, cmd, &mut calls);
                    }
                }
                Action::Make(make) => {
                    for value in
                        [&make.id, &make.attr, &make.value].into_iter().chain(make.referent.iter())
                    {
                        collect(value, cmd, &mut calls);
                    }
                }
            }
        }
        calls
    }

    /// The WMEs of a match by token level, and the deepest state among their identifiers.
    pub(crate) fn match_contents(
        &self,
        match_id: MatchId,
    ) -> (Vec<Option<MatchedWme>>, Symbol, u32) {
        let mut wmes = Vec::new();
        let (goal, level) = self.match_contents_into(match_id, &mut wmes);
        (wmes, goal, level)
    }

    /// `match_contents` into a list the caller has (emptied first).
    fn match_contents_into(
        &self,
        match_id: MatchId,
        wmes: &mut Vec<Option<MatchedWme>>,
    ) -> (Symbol, u32) {
        let mut levels = self.buffer.match_levels.borrow_mut();
        self.matcher.match_wmes(match_id, &mut levels);
        wmes.clear();
        wmes.extend(
            levels.iter().map(|wme| wme.map(|wme| MatchedWme { wme, data: *self.memory.wme(wme) })),
        );
        drop(levels);
        self.deepest_goal(wmes)
    }

    /// The deepest state among the identifiers of a match's WMEs, and its level.
    fn deepest_goal(&self, wmes: &[Option<MatchedWme>]) -> (Symbol, u32) {
        let mut deepest = 1;
        for matched in wmes.iter().flatten() {
            let level = self.symbols.identifiers.level(matched.data.id);
            if level > deepest {
                deepest = level;
            }
        }
        let deepest = deepest.min(self.goals.len() as u32).max(1);
        (self.goals[deepest as usize - 1].id, deepest)
    }

    /// Calls `f` with what `match_contents` returns, without allocating the list of WMEs
    /// (for callers that only look at it).
    pub(crate) fn with_match_contents<R>(
        &self,
        match_id: MatchId,
        f: impl FnOnce(&[Option<MatchedWme>], Symbol, u32) -> R,
    ) -> R {
        // The matcher writes the WMEs into a list the agent keeps for the purpose.
        let mut levels = self.buffer.match_levels.borrow_mut();
        self.matcher.match_wmes(match_id, &mut levels);
        let wmes: SmallVec<[Option<MatchedWme>; 8]> = levels
            .iter()
            .map(|wme| wme.map(|wme| MatchedWme { wme, data: *self.memory.wme(wme) }))
            .collect();
        drop(levels);
        let (goal, deepest) = self.deepest_goal(&wmes);
        f(&wmes, goal, deepest)
    }

    /// Fires a pending match and returns its instantiation (its preferences are not yet in
    /// preference memory).
    pub(crate) fn fire(&mut self, match_id: MatchId, o_supported_wave: bool) -> InstId {
        let production = self.matcher.match_production(match_id);
        // The lists an instantiation keeps come from those of freed ones (see
        // `Buffer::recycle_instantiation_lists`).
        let mut wmes = self.buffer.spare_wmes.pop().unwrap_or_default();
        let (match_goal, match_level) = self.match_contents_into(match_id, &mut wmes);
        let traces =
            if match_level >= 2 { self.compute_traces(&wmes, match_level) } else { Vec::new() };
        if self.settings.trace.assertions {
            self.trace_instantiation_asserted(production, match_goal, match_level);
        }
        self.instantiation_serial += 1;
        let serial = self.instantiation_serial;
        let compiled = self.network.production(production);
        let rule = &compiled.rule;
        let mut bindings = self.buffer.spare_bindings.pop().unwrap_or_default();
        bindings.clear();
        bindings.resize(rule.variables.len(), None);
        for (index, binding) in bindings.iter_mut().enumerate() {
            if let Some(location) = compiled.bindings[index]
                && let Some(Some(matched)) = wmes.get(usize::from(location.level) - 1)
            {
                *binding = Some(matched.data.field(location.field));
            }
        }
        let o_supported = match rule.declared_support {
            tern_compiler::ir::DeclaredSupport::OSupport => true,
            tern_compiler::ir::DeclaredSupport::ISupport => false,
            tern_compiler::ir::DeclaredSupport::None => o_supported_wave,
        };
        // A `:interrupt` rule stops the run at the end of the phase it fires in, as Soar's does.
        self.effects.interrupt |= rule.interrupt;
        let operator = self.operator;
        let rule_name: std::sync::Arc<str> = match self.productions.info(production) {
            Some(info) => info.shared_name.clone(),
            None => rule.name.as_str().into(),
        };
        // `(cmd ...)` runs a command of the interpreter, which reads the agent as it is now;
        // run them before the firing changes anything, and hand the replies to the function.
        // Whether the rule calls `cmd` at all is worked out at its first firing and kept with
        // the production, so later firings do not search its actions.
        let runs_commands = match (self.cmd_function, self.command_interpreter.is_some()) {
            (Some(cmd), true) => match self.productions.info_mut(production) {
                Some(info) => *info
                    .runs_commands
                    .get_or_insert_with(|| !Self::command_calls(rule, cmd).is_empty()),
                None => !Self::command_calls(rule, cmd).is_empty(),
            },
            _ => false,
        };
        let replies = if runs_commands { self.run_rhs_commands(rule, &bindings) } else { None };
        let saved_hook = match replies {
            Some(replies) => {
                let hook: crate::rhs::CommandHook = Box::new(move |line: &str| {
                    match replies.get(line) {
                        Some(reply) => reply.clone(),
                        None => Err(format!(
                            "(cmd {line}): the arguments of cmd must be constants or variables the conditions bind"
                        )),
                    }
                });
                Some(self.effects.command_hook.replace(hook))
            }
            None => None,
        };
        let (slots_of_id, slots) = (&self.slots_of_id, &self.slots);
        let slot_order = move |id: Symbol| -> SmallVec<[Symbol; 8]> {
            slots_of_id
                .get(&id)
                .map(|list| {
                    list.iter().filter_map(|slot| slots.get(slot.0)).map(|s| s.attr).collect()
                })
                .unwrap_or_default()
        };
        let mut evaluator = Evaluator {
            symbols: &mut self.symbols,
            memory: &self.memory,
            functions: &mut self.functions,
            effects: &mut self.effects,
            rule,
            bindings,
            level: match_level,
            decisions: self.stats.decisions,
            slot_order: &slot_order,
            errors: Vec::new(),
        };
        let mut made: SmallVec<[Made; 4]> = SmallVec::new();
        let mut messages: Vec<String> = Vec::new();
        for (action_index, action) in rule.actions.iter().enumerate() {
            match action {
                Action::Call(call) => {
                    evaluator.eval_call(call);
                }
                Action::Make(make) => {
                    let id = evaluator.eval(&make.id);
                    // A new identifier belongs where the object it hangs from does.
                    evaluator.level = id
                        .map(|id| evaluator.symbols.identifiers.level(id))
                        .filter(|&level| level > 0)
                        .unwrap_or(match_level);
                    let attr = evaluator.eval(&make.attr);
                    let value = evaluator.eval(&make.value);
                    let referent = match &make.referent {
                        Some(referent) => evaluator.eval(referent),
                        None => None,
                    };
                    evaluator.level = match_level;
                    if make.referent.is_some() && referent.is_none() {
                        continue;
                    }
                    let (Some(id), Some(attr), Some(value)) = (id, attr, value) else { continue };
                    if !id.is_identifier() {
                        messages.push(format!(
                            "Error: RHS of action makes a preference for {} (not an identifier)",
                            evaluator.symbols.display(id)
                        ));
                        continue;
                    }
                    let mut kind = make.preference;
                    if kind == PreferenceKind::BinaryIndifferent
                        && referent.is_some_and(|r| evaluator.symbols.number(r).is_some())
                    {
                        kind = PreferenceKind::NumericIndifferent;
                    } else if kind == PreferenceKind::NumericIndifferent
                        && referent.is_some_and(|r| evaluator.symbols.number(r).is_none())
                    {
                        kind = PreferenceKind::BinaryIndifferent;
                    }
                    let plain = matches!(kind, PreferenceKind::Acceptable | PreferenceKind::Reject);
                    let operator_slot =
                        attr == operator && evaluator.symbols.identifiers.is_goal(id);
                    if !(plain || operator_slot) {
                        let mut text =
                            String::from("Error: attribute preference other than +/- for ");
                        evaluator.symbols.write_symbol(&mut text, id);
                        text.push_str(" ^");
                        evaluator.symbols.write_symbol(&mut text, attr);
                        text.push_str(" -- ignoring it.");
                        messages.push(text);
                        continue;
                    }
                    let action = u16::try_from(action_index).unwrap_or(NO_ACTION);
                    made.push(Made { action, kind, id, attr, value, referent });
                }
            }
        }
        for (id, attr, value) in std::mem::take(&mut evaluator.effects.extra_wmes) {
            made.push(Made {
                action: NO_ACTION,
                kind: PreferenceKind::Acceptable,
                id,
                attr,
                value,
                referent: None,
            });
        }
        let errors = std::mem::take(&mut evaluator.errors);
        let bindings = std::mem::take(&mut evaluator.bindings);
        if let Some(saved) = saved_hook {
            self.effects.command_hook = saved;
        }

        let instantiation = InstId(self.instantiations.insert(Instantiation {
            production,
            rule: rule_name.clone(),
            match_id: Some(match_id),
            match_goal,
            match_level,
            wmes,
            bindings,
            preferences: SmallVec::new(),
            live_preferences: 0,
            o_supported,
            learned: false,
            backtrace_mark: 0,
            serial,
            traces,
            references: 0,
            inherited: Default::default(),
        }));
        let mut preferences: SmallVec<[PrefId; 4]> = SmallVec::new();
        for Made { action, kind, id, attr, value, referent } in made {
            let preference = PrefId(self.preferences.insert(Preference {
                action,
                kind,
                id,
                attr,
                value,
                referent,
                o_supported,
                instantiation,
                slot: None,
                level: match_level,
                sequence: 0,
                in_memory: false,
                goal_position: 0,
            }));
            preferences.push(preference);
        }
        if let Some(inst) = self.instantiations.get_mut(instantiation.0) {
            inst.preferences = preferences;
        }
        self.matcher.fire(match_id, instantiation.0);
        self.stats.firings += 1;
        if let Some(info) = self.productions.info_mut(production) {
            info.firing_count += 1;
        }
        if self.watching(3) {
            self.emit(TraceEvent::Firing { rule: rule_name.to_string(), wmes: Vec::new() });
        }
        // The firing's writes and its bad calls' errors, in the order its actions ran.
        let output = std::mem::take(&mut self.effects.output);
        let mut written = 0;
        for (at, message) in errors {
            if at > written && output.is_char_boundary(at) {
                self.emit(TraceEvent::Write { text: output[written..at].to_owned() });
                written = at;
            }
            self.emit(TraceEvent::Error { rule: Some(rule_name.to_string()), message });
        }
        if written == 0 && !output.is_empty() {
            self.emit(TraceEvent::Write { text: output });
        } else if written < output.len() {
            self.emit(TraceEvent::Write { text: output[written..].to_owned() });
        }
        for message in messages {
            self.emit(TraceEvent::Error { rule: Some(rule_name.to_string()), message });
        }
        instantiation
    }
}

impl Agent {
    /// `trace --assertions`: a new match joined a match set.
    #[cold]
    pub(crate) fn trace_match_asserted(&mut self, match_id: MatchId, persistent: bool) {
        let production = self.matcher.match_production(match_id);
        let rule =
            self.productions.info(production).map_or_else(String::new, |info| info.name.clone());
        self.emit(TraceEvent::MatchAsserted { rule, persistent });
    }

    /// `trace --assertions`: a match is about to be instantiated.
    #[cold]
    fn trace_instantiation_asserted(
        &mut self,
        production: tern_compiler::ProductionId,
        goal: Symbol,
        level: u32,
    ) {
        let rule =
            self.productions.info(production).map_or_else(String::new, |info| info.name.clone());
        let state = self.symbols.display(goal);
        self.emit(TraceEvent::InstantiationAsserted { rule, state, level });
    }
}
