//! What the runtime's integration tests share (through `#[path]`): loading a test agent's
//! productions.

use tern_runtime::Agent;

/// Adds every production of `rules` to `agent`. The text must parse and every rule load
/// without an error; warnings are allowed.
pub fn add_productions(agent: &mut Agent, rules: &str) {
    let (file, diagnostics) = tern_grammar::parse(rules);
    assert!(diagnostics.iter().all(|d| !d.is_error()), "{diagnostics:?}");
    for item in file.items {
        if let tern_grammar::ast::Item::Production(production) = item {
            let (_, diagnostics) = agent.add_production(production);
            assert!(diagnostics.iter().all(|d| !d.is_error()), "{diagnostics:?}");
        }
    }
}
