//! `cargo bench -p tern-runtime --bench matcher_memory`: the bytes per rule of the network
//! and the matcher at 100,000 rules of each family of `matcher_world/mod.rs`, counted by an
//! instrumented global allocator (the timed benchmarks, in `matcher`, run without it).

// The runtime prints nothing; its benchmark prints the memory figures.
#![allow(clippy::disallowed_macros, reason = "a benchmark prints its memory figures")]

use std::alloc::System;
use std::hint::black_box;

use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[path = "../../compiler/benches/support/mod.rs"]
mod support;
use support::{parse_rules, wanted};

#[path = "matcher_world/mod.rs"]
#[allow(dead_code, reason = "the timed benchmark uses the rest of the world")]
mod matcher_world;
use matcher_world::{Family, World};

#[global_allocator]
static ALLOCATOR: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

fn report_memory() {
    let count = 100_000;
    for family in Family::ALL {
        let rules = parse_rules(&family.source(count));
        let mut world = World::counting();
        let region = Region::new(ALLOCATOR);
        for production in &rules {
            world.add_rule(production);
        }
        world.settle();
        let change = region.change();
        // A reallocation counts its growth as allocated and its shrinking as deallocated.
        let live = change.bytes_allocated as isize - change.bytes_deallocated as isize;
        println!(
            "memory/{}: {count} rules: {} bytes per rule (network, rule IR, constants and the \
             matcher's state)",
            family.name(),
            live / count as isize,
        );
        drop(black_box(world));
    }
}

fn main() {
    if wanted("memory") {
        report_memory();
    }
}
