//! `cargo bench -p tern-compiler --bench network_memory`: what a network of 100,000
//! generated rules takes per rule, for each family of `families/mod.rs`: the bytes its
//! network, rule IR and constants keep, and the allocations made building it, counted by an
//! instrumented global allocator (timed benchmarks run without it, in `network`).

// The library prints nothing; its benchmark prints the memory figures.
#![allow(clippy::disallowed_macros, reason = "a benchmark prints its memory figures")]

use std::alloc::System;
use std::hint::black_box;

use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};
use tern_compiler::FunctionSignatures;

#[path = "support/mod.rs"]
mod support;
use support::{parse_rules, wanted};

#[path = "families/mod.rs"]
#[allow(dead_code, reason = "the memory is counted for networks built from parsed trees")]
mod families;
use families::{Family, build};

#[global_allocator]
static ALLOCATOR: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// Prints what a network of 100,000 rules of each family takes, per rule.
fn report_memory(functions: &FunctionSignatures) {
    let count = 100_000;
    for family in Family::ALL {
        let rules = parse_rules(&family.source(0, count));
        let region = Region::new(ALLOCATOR);
        let built = build(&rules, functions);
        let change = region.change();
        // A reallocation counts its growth as allocated and its shrinking as deallocated.
        let live = change.bytes_allocated as isize - change.bytes_deallocated as isize;
        println!(
            "memory/{}: {count} rules, {} beta nodes, {} alpha memories: {} bytes per rule \
             (network, rule IR and constants), {:.1} allocations per rule",
            family.name(),
            built.network.node_count(),
            built.network.alpha_memory_count(),
            live / count as isize,
            change.allocations as f64 / count as f64,
        );
        drop(black_box(built));
    }
}

fn main() {
    let functions = FunctionSignatures::new();
    if wanted("memory") {
        report_memory(&functions);
    }
}
