//! What the runtime's agent benchmarks share (through `#[path]`): loading rule text.

use tern_grammar::ast::Item;
use tern_runtime::{Agent, Loaded};

/// Adds every production of `source` to `agent`; each must parse and load.
pub fn add_rules(agent: &mut Agent, name: &str, source: &str) {
    let (file, diagnostics) = tern_grammar::parse(source);
    assert!(diagnostics.iter().all(|d| !d.is_error()), "{name} parses: {diagnostics:?}");
    for item in file.items {
        if let Item::Production(production) = item {
            let rule = production.name.text.clone();
            let (loaded, diagnostics) = agent.add_production(production);
            assert!(
                matches!(loaded, Loaded::Added { .. }),
                "{name}: {rule} loads: {diagnostics:?}"
            );
        }
    }
}
