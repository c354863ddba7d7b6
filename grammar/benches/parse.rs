//! `cargo bench -p tern-grammar`: parse a generated file of 50,000 productions.
//!
//! The productions vary in shape (conditions with tests, negations, dot paths; actions with
//! preferences and function calls) so that the benchmark exercises the whole grammar, not
//! one path through it. The target is under one second in release on the project's 2-core
//! machine. `render/10_000_errors` renders a diagnostic for each of 10,000 broken productions.

use std::fmt::Write as _;
use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

/// A rule file of `count` productions, a few commands and an `smem --add` block.
fn generated_file(count: usize) -> String {
    let mut source = String::with_capacity(count * 260);
    source.push_str("# generated for the parser benchmark\nsrand 1\nwatch 1\n");
    for index in 0..count {
        let _ = match index % 4 {
            0 => write!(
                source,
                "sp {{bench*propose*task-{index}\n   \"Rule {index}.\"\n   (state <s> ^superstate nil ^task-{index} <t> -^done)\n   (<t> ^count {{ <c> > {index} < 100000 }} ^name << a b c >>)\n-->\n   (<s> ^operator <o> + =)\n   (<o> ^name task-{index} ^count (+ <c> 1))\n}}\n\n"
            ),
            1 => write!(
                source,
                "sp {{bench*apply*task-{index}\n   :o-support\n   (state <s> ^operator <o> ^counter <c>)\n   (<o> ^name task-{index})\n  -{{(<s> ^blocked <b>)\n    (<b> ^by <o>)}}\n-->\n   (<s> ^counter <c> - ^counter (+ <c> 1) ^path.to.leaf |value {index}|)\n   (write (crlf) |applied | <c>)\n}}\n\n"
            ),
            2 => write!(
                source,
                "sp {{bench*compare*task-{index}\n   (state <s> ^operator <o1> + <o2> + ^io.input-link.sensor <v>)\n   (<o1> ^value {{ <x> >= 0.5 }})\n   (<o2> ^value < <x>)\n-->\n   (<s> ^operator <o1> > <o2> ^operator <o2> < ^seen <v>)\n}}\n\n"
            ),
            _ => write!(
                source,
                "sp {{bench*elaborate*task-{index}\n   (state <s> ^item <i>)\n   (<i> ^weight <w> ^kind {{ <k> <> junk }})\n   -(<i> ^ignored yes)\n-->\n   (<i> ^heavy (* <w> 2.5) ^label (concat <k> |-| {index}))\n}}\n\n"
            ),
        };
    }
    source.push_str(
        "smem --add {\n   (<a> ^name alice ^office <r>)\n   (<r> ^name |room 101|)\n}\nrun 10\n",
    );
    source
}

fn parse_50_000_productions(criterion: &mut Criterion) {
    let source = generated_file(50_000);
    let (file, diagnostics) = tern_grammar::parse(&source);
    assert!(diagnostics.is_empty(), "the generated file must parse cleanly");
    assert_eq!(file.items.len(), 50_000 + 4);
    let mut group = criterion.benchmark_group("parse");
    group.sample_size(10);
    group.throughput(Throughput::Bytes(source.len() as u64));
    group.bench_function("50_000_productions", |bencher| {
        bencher.iter(|| tern_grammar::parse(black_box(&source)));
    });
    group.bench_function("print_50_000_productions", |bencher| {
        bencher.iter(|| tern_grammar::print_source_file(black_box(&file)));
    });
    group.finish();
}

/// A file of 10,000 productions, each with its own syntax error, parsed and every error
/// rendered: the render indexes the text once, so this grows linearly with the file.
fn render_10_000_errors(criterion: &mut Criterion) {
    let mut source = String::new();
    for index in 0..10_000 {
        let _ = writeln!(
            source,
            "sp {{broken*{index}\n   (state <s> ^count > )\n-->\n   (<s> ^n {index})\n}}"
        );
    }
    let (_, diagnostics) = tern_grammar::parse(&source);
    assert!(diagnostics.len() >= 10_000, "every production reports its error");
    let mut group = criterion.benchmark_group("render");
    group.sample_size(10);
    group.throughput(Throughput::Elements(diagnostics.len() as u64));
    group.bench_function("10_000_errors", |bencher| {
        bencher
            .iter(|| tern_grammar::render(black_box(&diagnostics), "broken.soar", &source, false));
    });
    group.finish();
}

criterion_group!(benches, parse_50_000_productions, render_10_000_errors);
criterion_main!(benches);
