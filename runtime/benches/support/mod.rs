//! What the runtime's agent benchmarks share (through `#[path]`): loading rule text.

use tern_grammar::ast::Item;
use tern_runtime::{Agent, Loaded};

/// Adds every production of `source` to `agent` as `source` does, each as soon as it is
/// parsed; each must parse and load.
pub fn add_rules(agent: &mut Agent, name: &str, source: &str) {
    for (item, diagnostics) in tern_grammar::items(source) {
        assert!(diagnostics.iter().all(|d| !d.is_error()), "{name} parses: {diagnostics:?}");
        if let Some(Item::Production(production)) = item {
            let rule = production.name.text.clone();
            let (loaded, diagnostics) = agent.add_production(production);
            assert!(
                matches!(loaded, Loaded::Added { .. }),
                "{name}: {rule} loads: {diagnostics:?}"
            );
        }
    }
}
