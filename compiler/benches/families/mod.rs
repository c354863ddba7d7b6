//! The generated rule families of the compiler's benchmarks (`network` times them,
//! `network_memory` counts what their networks take), and building a network from them.
//!
//! * `shared-prefix`: every rule starts with the same three conditions and ends with a
//!   condition on a constant of its own, so all of them share one prefix of join nodes;
//! * `distinct-attribute`: every rule tests an attribute of its own, so each has its own alpha
//!   memory under a shared state join;
//! * `relational`: every rule tests `^count { > K }` with a K of its own;
//! * `same-conditions`: every rule has the same conditions and actions of its own, so all of
//!   their production nodes hang from one node (telling a new rule from a duplicate there is
//!   a hashed lookup, not a comparison with each of them).

use std::fmt::Write as _;

use tern_compiler::{ConstantTable, FunctionSignatures, LowerContext, Network, lower_production};
use tern_grammar::ast::{Item, Production};

#[derive(Debug, Clone, Copy)]
pub enum Family {
    SharedPrefix,
    DistinctAttribute,
    Relational,
    SameConditions,
}

impl Family {
    pub const ALL: [Family; 4] = [
        Family::SharedPrefix,
        Family::DistinctAttribute,
        Family::Relational,
        Family::SameConditions,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Family::SharedPrefix => "shared-prefix",
            Family::DistinctAttribute => "distinct-attribute",
            Family::Relational => "relational",
            Family::SameConditions => "same-conditions",
        }
    }

    /// The text of rule number `index` of the family.
    fn rule(self, index: usize, out: &mut String) {
        let _ = match self {
            Family::SharedPrefix => writeln!(
                out,
                "sp {{prefix*{index}\n   (state <s> ^name bench ^item <i>)\n   (<i> ^part <p>)\n   (<p> ^kind k{index})\n-->\n   (<s> ^found k{index})\n}}"
            ),
            Family::DistinctAttribute => writeln!(
                out,
                "sp {{attribute*{index}\n   (state <s> ^name bench)\n   (<s> ^attr{index} <v>)\n-->\n   (<s> ^seen <v>)\n}}"
            ),
            Family::Relational => writeln!(
                out,
                "sp {{relational*{index}\n   (state <s> ^name bench)\n   (<s> ^count {{ > {index} }})\n-->\n   (<s> ^above {index})\n}}"
            ),
            Family::SameConditions => writeln!(
                out,
                "sp {{same*{index}\n   (state <s> ^name bench ^item <i>)\n-->\n   (<s> ^out v{index})\n}}"
            ),
        };
    }

    pub fn source(self, first: usize, count: usize) -> String {
        let mut source = String::with_capacity(count * 120);
        for index in first..first + count {
            self.rule(index, &mut source);
        }
        source
    }
}

/// A network and the constants its rules interned.
pub struct Built {
    pub network: Network,
    pub constants: ConstantTable,
}

pub fn build(rules: &[Production], functions: &FunctionSignatures) -> Built {
    let mut built = Built { network: Network::new(), constants: ConstantTable::new() };
    for production in rules {
        add_rule(&mut built, production, functions);
    }
    built
}

/// The network of a text of rules, each rule lowered and added as soon as it is parsed, as
/// `tern compile` and `source` load a file.
pub fn compile(source: &str, functions: &FunctionSignatures) -> Built {
    let mut built = Built { network: Network::new(), constants: ConstantTable::new() };
    for (item, diagnostics) in tern_grammar::items(source) {
        assert!(diagnostics.is_empty(), "the generated rules must parse cleanly");
        match item {
            Some(Item::Production(production)) => {
                add_rule(&mut built, &production, functions);
            }
            other => panic!("the generated text holds only productions, not {other:?}"),
        }
    }
    built
}

pub fn add_rule(
    built: &mut Built,
    production: &Production,
    functions: &FunctionSignatures,
) -> tern_compiler::ProductionId {
    let mut context =
        LowerContext { constants: &mut built.constants, functions, identifiers: None };
    let rule = lower_production(production, &mut context).rule.expect("the rule compiles");
    built.network.add(rule).expect("the rule is new").production
}
