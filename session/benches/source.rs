//! `cargo bench -p tern-session --bench source`: sourcing a rule file through a session, the
//! path `tern run FILE` takes: the file read from disk by the session's loader, parsed one
//! item at a time, each production lowered, checked against the rules already loaded (by
//! name and for duplicates) and added to the network and the matcher, and the `Total: N
//! productions sourced.` reply at the end.
//!
//! * `source/distinct/N`: N rules that share nothing but the state test, such as
//!   `sp {distinct*12 (state <s> ^a12 <x>) (<x> ^b 12) --> (<s> ^c12 <x>)}`;
//! * `source/shared/N`: N rules whose first condition is the same
//!   (`(state <s> ^name task ^item <x>)`), so that they share its nodes and differ below it;
//!
//! at 50,000, 100,000 and 200,000 rules. Criterion reports rules per second, which should not
//! fall as N grows: loading is linear in the number of rules. The session is dropped outside
//! the timing (`tern run` exits without freeing it).
//!
//! `cargo bench -p tern-session --bench source -- distinct/200000` runs one of them.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{BatchSize, Criterion, Throughput};
use tern_session::{Session, shared_output};

#[path = "../../compiler/benches/support/mod.rs"]
#[allow(dead_code, reason = "only the name filter is used here, not the rule parsing")]
mod support;
use support::wanted;

const SIZES: [usize; 3] = [50_000, 100_000, 200_000];

/// The text of rule `index` of a family.
type Rule = fn(usize) -> String;

/// The two families of rules: their name and the text of each rule.
const FAMILIES: [(&str, Rule); 2] = [
    ("distinct", |index| {
        format!(
            "sp {{distinct*{index} (state <s> ^a{index} <x>) (<x> ^b {index}) --> (<s> ^c{index} <x>)}}\n"
        )
    }),
    ("shared", |index| {
        format!(
            "sp {{shared*{index} (state <s> ^name task ^item <x>) (<x> ^b {index}) --> (<s> ^c{index} <x>)}}\n"
        )
    }),
];

/// Writes the file of `count` rules of a family into the benchmark's scratch directory.
fn rule_file(family: &str, rule: Rule, count: usize) -> PathBuf {
    let directory = Path::new(env!("CARGO_TARGET_TMPDIR")).join("source-bench");
    std::fs::create_dir_all(&directory).expect("a scratch directory");
    let path = directory.join(format!("{family}-{count}.soar"));
    let text: String = (0..count).map(rule).collect();
    std::fs::write(&path, text).expect("the rule file is written");
    path
}

/// Sources a file into a new session whose output is discarded, as `tern run` does.
fn source(path: &Path) -> Session {
    let mut session = Session::builder(shared_output(std::io::sink()))
        .errors(shared_output(std::io::sink()))
        .build();
    session.source_path(path).expect("the file is read");
    assert!(!session.had_errors(), "every rule loads");
    session
}

fn bench_source(criterion: &mut Criterion) {
    let mut group = criterion.benchmark_group("source");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    for (family, rule) in FAMILIES {
        for count in SIZES {
            let id = format!("{family}/{count}");
            if !wanted(&format!("source/{id}")) {
                continue;
            }
            let path = rule_file(family, rule, count);
            group.throughput(Throughput::Elements(count as u64));
            group.bench_function(id, |bencher| {
                bencher.iter_batched(|| (), |()| source(black_box(&path)), BatchSize::PerIteration);
            });
        }
    }
    group.finish();
}

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    bench_source(&mut criterion);
    criterion.final_summary();
}
