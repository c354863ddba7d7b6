//! Benchmarks of semantic and episodic memory (`cargo bench -p tern-runtime --bench memory`).
//!
//! * `smem/query`: 10,000 facts added, then 2,000 cue queries (each a person by name and type,
//!   among 10,000 people in 100 cities): time per query (the target is at most 20 µs).
//! * `epmem/agent`: an agent that changes a counter and a few objects every decision, run for
//!   10,000 decisions with episodic memory recording every decision and without it; the
//!   difference divided by 10,000 is the recording cost per decision (target: at most 10 µs).
//!   The same for 2,000 decisions with a world of 100 objects (400 WMEs) that never changes.
//! * `epmem/record`: recording alone (the memory's bookkeeping and its database writes), one
//!   episode per iteration, without the agent's walk of working memory.
//! * `epmem/query`: cue queries over 100,000 stored episodes.
//! * `smem/open`: a file database of 100,000 facts (`TERN_BENCH_SMEM_FACTS` sets another
//!   number; 340,000 make a file of about 66 MB), made once, then per iteration: opening it,
//!   one query (a person by name and type), retrieving the winner and closing it. Opening
//!   reads nothing but two counters, so this stays in milliseconds however large the file.
//! * `epmem/open`: a file database of 100,000 episodes (`TERN_BENCH_EPMEM_EPISODES` sets
//!   another number), made once, then per iteration: opening it, one cue query, rebuilding
//!   the episode found and closing it. Opening reads three counters, so this stays in
//!   milliseconds however many episodes the file holds.
//!
//! The other benchmarks use in-memory SQLite databases, as by default. Each benchmark makes
//! its data only when it is chosen, so a filter (`-- epmem/agent`) pays for its own setup
//! alone.

use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use tern_compiler::symbols::{ConstantTable, Symbol};
use tern_grammar::ast::Item;
use tern_runtime::memory::epmem::{
    Bounds, Cue, CueLiteral, CueTarget, EpisodeWme, EpisodicMemory, WmValue,
};
use tern_runtime::memory::smem::{
    CueElement, CueValue, DatabaseChoice, Query, SemanticMemory, SmemValue,
};
use tern_runtime::{Agent, RunUnit};

const FACTS: usize = 10_000;
const QUERIES: usize = 2_000;

fn facts() -> (SemanticMemory, ConstantTable, Vec<Query>) {
    let mut constants = ConstantTable::new();
    let mut smem = SemanticMemory::new();
    smem.connect().expect("an in-memory database opens");
    let (type_, person, name, city, age) = (
        constants.symbol("type"),
        constants.symbol("person"),
        constants.symbol("name"),
        constants.symbol("city"),
        constants.symbol("age"),
    );
    let cities: Vec<u64> = (0..100)
        .map(|index| {
            let lti = smem.new_lti().expect("a new LTI");
            let city_name = constants.symbol(&format!("city{index}"));
            smem.append(lti, &[(name, SmemValue::Constant(city_name))], &constants).unwrap();
            lti
        })
        .collect();
    for index in 0..FACTS - cities.len() {
        let lti = smem.new_lti().expect("a new LTI");
        let person_name = constants.symbol(&format!("person{index}"));
        let years = constants.integer((index % 80) as i64);
        smem.append(
            lti,
            &[
                (type_, SmemValue::Constant(person)),
                (name, SmemValue::Constant(person_name)),
                (city, SmemValue::Lti(cities[index % cities.len()])),
                (age, SmemValue::Constant(years)),
            ],
            &constants,
        )
        .unwrap();
    }
    smem.commit().unwrap();
    let queries = (0..QUERIES)
        .map(|index| {
            let wanted = constants.symbol(&format!("person{}", (index * 7919) % (FACTS - 100)));
            Query {
                positive: vec![
                    CueElement { attr: type_, value: CueValue::Constant(person) },
                    CueElement { attr: name, value: CueValue::Constant(wanted) },
                    CueElement { attr: city, value: CueValue::Any },
                ],
                ..Query::default()
            }
        })
        .collect();
    (smem, constants, queries)
}

fn smem_query(c: &mut Criterion) {
    let mut group = c.benchmark_group("smem");
    // Each benchmark makes its facts inside its closure, which criterion calls only when the
    // benchmark is chosen, so a filter for one benchmark does not pay for the others' setup.
    group.bench_function("query 2,000 cues over 10,000 facts", |b| {
        let (smem, constants, queries) = facts();
        b.iter(|| {
            for query in &queries {
                let found = smem.query(query, &constants, 1).expect("the query runs");
                black_box(found);
            }
        })
    });
    // The same with the winner's activation written back, as an agent's query does.
    group.bench_function("query and activate 2,000 cues", |b| {
        let (mut smem, constants, queries) = facts();
        b.iter(|| {
            for query in &queries {
                if let Some(&lti) = smem.query(query, &constants, 1).unwrap().first() {
                    smem.access(lti).unwrap();
                }
            }
            smem.commit().unwrap();
        })
    });
    group.finish();
}

const AGENT: &str = "
sp {b*propose*init (state <s> ^superstate nil -^count) --> (<s> ^operator <o> +) (<o> ^name init)}
sp {b*apply*init (state <s> ^operator.name init) -->
    (<s> ^count 0 ^box <b1> <b2> <b3>) (<b1> ^name a ^at 0) (<b2> ^name b ^at 0) (<b3> ^name c ^at 0)}
sp {b*propose*tick (state <s> ^count <n>) --> (<s> ^operator <o> +) (<o> ^name tick ^count <n>)}
sp {b*apply*tick (state <s> ^operator.name tick ^count <n>) --> (<s> ^count <n> - (+ <n> 1))}
sp {b*apply*move (state <s> ^operator.name tick ^count <n> ^box <b>) (<b> ^name a ^at <at>) -->
    (<b> ^at <at> - (mod (+ <at> 1) 10))}
";

/// The same agent with a world of `objects` objects (a link and three WMEs each) that never
/// changes, as a robot's map or a task's description would be.
fn agent_with_world(objects: usize) -> String {
    let links: String = (0..objects).map(|index| format!(" <o{index}>")).collect();
    let contents: String = (0..objects)
        .map(|index| format!(" (<o{index}> ^name o{index} ^x {index} ^y {})", index % 7))
        .collect();
    AGENT.replace(
        "(<b1> ^name a ^at 0)",
        &format!("(<s> ^world <w>) (<w> ^object{links}){contents} (<b1> ^name a ^at 0)"),
    )
}

fn agent(epmem: bool) -> Agent {
    agent_from(AGENT, epmem)
}

fn agent_from(source: &str, epmem: bool) -> Agent {
    let mut agent = Agent::new();
    let (file, _) = tern_grammar::parse(source);
    for item in file.items {
        if let Item::Production(production) = item {
            agent.add_production(production);
        }
    }
    agent.memories_mut().epmem.settings.learning = epmem;
    agent
}

fn epmem_agent(c: &mut Criterion) {
    let mut group = c.benchmark_group("epmem");
    group.sample_size(10);
    for (label, on) in
        [("agent 10,000 decisions, recording", true), ("agent 10,000 decisions, off", false)]
    {
        group.bench_function(label, |b| {
            b.iter_batched(
                || agent(on),
                |mut agent| {
                    agent.run(RunUnit::Decisions, Some(10_000));
                    black_box(agent.epmem().time())
                },
                BatchSize::PerIteration,
            )
        });
    }
    // Recording is driven by what changed: a large world that stays as it is costs a look at
    // each of its identifiers, not at each of its WMEs.
    let world = agent_with_world(100);
    for (label, on) in [
        ("agent 2,000 decisions, 400 unchanging WMEs, recording", true),
        ("agent 2,000 decisions, 400 unchanging WMEs, off", false),
    ] {
        group.bench_function(label, |b| {
            b.iter_batched(
                || agent_from(&world, on),
                |mut agent| {
                    agent.run(RunUnit::Decisions, Some(2_000));
                    black_box(agent.epmem().time())
                },
                BatchSize::PerIteration,
            )
        });
    }
    group.finish();
}

/// 100,000 episodes of a small top state: a counter, a clock that goes round every 60
/// episodes, and an object whose colour changes every 7.
fn episodes() -> (EpisodicMemory, ConstantTable, Vec<Cue>) {
    let mut constants = ConstantTable::new();
    let mut epmem = EpisodicMemory::new();
    epmem.connect().expect("an in-memory database opens");
    let root = Symbol::identifier(0);
    let object = Symbol::identifier(1);
    let (count, clock, thing, colour, name) = (
        constants.symbol("count"),
        constants.symbol("clock"),
        constants.symbol("thing"),
        constants.symbol("colour"),
        constants.symbol("name"),
    );
    let colours: Vec<Symbol> =
        ["red", "green", "blue", "black"].iter().map(|c| constants.symbol(c)).collect();
    let ball = constants.symbol("ball");
    let mut wmes = Vec::new();
    for episode in 0..100_000i64 {
        wmes.clear();
        let value = constants.integer(episode);
        let tick = constants.integer(episode % 60);
        wmes.push(EpisodeWme { parent: root, attr: count, value: WmValue::Constant(value) });
        wmes.push(EpisodeWme { parent: root, attr: clock, value: WmValue::Constant(tick) });
        wmes.push(EpisodeWme {
            parent: root,
            attr: thing,
            value: WmValue::Identifier { id: object, lti: None },
        });
        wmes.push(EpisodeWme { parent: object, attr: name, value: WmValue::Constant(ball) });
        let shade = colours[(episode / 7) as usize % colours.len()];
        wmes.push(EpisodeWme { parent: object, attr: colour, value: WmValue::Constant(shade) });
        epmem.record(root, &wmes, &constants).unwrap();
    }
    epmem.commit().unwrap();
    let exact = constants.integer(1234);
    let tick = constants.integer(17);
    let cues = vec![
        // One leaf: a counter value (episode 1235).
        Cue {
            id_count: 1,
            roots: vec![0],
            literals: vec![CueLiteral {
                parent: 0,
                attr: count,
                target: CueTarget::Constant(exact),
                negative: false,
            }],
        },
        // Two leaves through an object: the newest green ball with the clock at 17.
        Cue {
            id_count: 2,
            roots: vec![0],
            literals: vec![
                CueLiteral { parent: 0, attr: thing, target: CueTarget::Id(1), negative: false },
                CueLiteral {
                    parent: 1,
                    attr: colour,
                    target: CueTarget::Constant(colours[1]),
                    negative: false,
                },
                CueLiteral {
                    parent: 0,
                    attr: clock,
                    target: CueTarget::Constant(tick),
                    negative: false,
                },
            ],
        },
    ];
    (epmem, constants, cues)
}

fn epmem_query(c: &mut Criterion) {
    // The episodes are recorded by the first benchmark chosen, and only if one is.
    let mut recorded: Option<(EpisodicMemory, ConstantTable, Vec<Cue>)> = None;
    let mut group = c.benchmark_group("epmem");
    group.bench_function("query a counter value over 100,000 episodes", |b| {
        let (epmem, constants, cues) = recorded.get_or_insert_with(episodes);
        b.iter(|| black_box(epmem.query(&cues[0], &Bounds::default(), constants).unwrap()))
    });
    group.bench_function("query an object and the clock over 100,000 episodes", |b| {
        let (epmem, constants, cues) = recorded.get_or_insert_with(episodes);
        b.iter(|| black_box(epmem.query(&cues[1], &Bounds::default(), constants).unwrap()))
    });
    group.bench_function("rebuild one episode of 100,000", |b| {
        let (epmem, constants, _) = recorded.get_or_insert_with(episodes);
        b.iter(|| black_box(epmem.episode(54_321, constants).unwrap()))
    });
    group.finish();
}

/// Recording alone: one episode of 21 WMEs (a counter, a clock, an operator proposal with
/// three WMEs, five objects of three WMEs each) in which three WMEs change, as in the agent.
fn epmem_record(c: &mut Criterion) {
    let mut constants = ConstantTable::new();
    let mut epmem = EpisodicMemory::new();
    epmem.connect().expect("an in-memory database opens");
    let root = Symbol::identifier(0);
    let (count, clock, object, name, at, operator) = (
        constants.symbol("count"),
        constants.symbol("clock"),
        constants.symbol("object"),
        constants.symbol("name"),
        constants.symbol("at"),
        constants.symbol("operator*"),
    );
    let names: Vec<Symbol> = (0..5).map(|i| constants.symbol(&format!("box{i}"))).collect();
    let numbers: Vec<Symbol> = (0..1000).map(|i| constants.integer(i)).collect();
    let tick = constants.symbol("tick");
    let mut episode = 0usize;
    let mut wmes = Vec::new();
    c.bench_function("epmem/record one episode (21 WMEs, 3 changed)", |b| {
        b.iter(|| {
            episode += 1;
            // A new operator identifier each episode, as a proposal that retracts and returns.
            let proposal = Symbol::identifier(100 + (episode % 2) as u32);
            wmes.clear();
            let number = numbers[episode % numbers.len()];
            wmes.push(EpisodeWme { parent: root, attr: count, value: WmValue::Constant(number) });
            wmes.push(EpisodeWme {
                parent: root,
                attr: clock,
                value: WmValue::Constant(numbers[(episode / 10) % 60]),
            });
            wmes.push(EpisodeWme {
                parent: root,
                attr: operator,
                value: WmValue::Identifier { id: proposal, lti: None },
            });
            wmes.push(EpisodeWme { parent: proposal, attr: name, value: WmValue::Constant(tick) });
            wmes.push(EpisodeWme {
                parent: proposal,
                attr: count,
                value: WmValue::Constant(number),
            });
            for (index, &box_name) in names.iter().enumerate() {
                let id = Symbol::identifier(10 + index as u32);
                wmes.push(EpisodeWme {
                    parent: root,
                    attr: object,
                    value: WmValue::Identifier { id, lti: None },
                });
                wmes.push(EpisodeWme {
                    parent: id,
                    attr: name,
                    value: WmValue::Constant(box_name),
                });
                wmes.push(EpisodeWme {
                    parent: id,
                    attr: at,
                    value: WmValue::Constant(numbers[index]),
                });
            }
            epmem.record(root, &wmes, &constants).unwrap();
            epmem.commit().unwrap();
        })
    });
}

/// A semantic memory on the file `path`, as `smem --set database file` and `--set path` make.
fn on_file(path: &std::path::Path) -> SemanticMemory {
    let mut smem = SemanticMemory::new();
    smem.settings.database = DatabaseChoice::File;
    smem.settings.path = path.display().to_string();
    smem
}

/// Makes the file database of `count` people in 100 cities once (its size names it).
fn facts_file(count: usize) -> std::path::PathBuf {
    scratch_database("smem-bench", &format!("facts-{count}.db"), |partial| {
        fill_facts(partial, count)
    })
}

/// Writes `count` people in 100 cities into the file database at `partial`.
fn fill_facts(partial: &std::path::Path, count: usize) {
    let mut constants = ConstantTable::new();
    let mut smem = on_file(partial);
    smem.settings.lazy_commit = true;
    smem.connect().expect("the file database opens");
    let [type_, person, name, city, age, note] =
        ["type", "person", "name", "city", "age", "note"].map(|text| constants.symbol(text));
    let text = constants.symbol("a line of text about this person");
    let cities: Vec<u64> = (0..100)
        .map(|index| {
            let lti = smem.new_lti().expect("a new LTI");
            let city_name = constants.symbol(&format!("city{index}"));
            smem.append(lti, &[(name, SmemValue::Constant(city_name))], &constants).unwrap();
            lti
        })
        .collect();
    for index in 0..count {
        let lti = smem.new_lti().expect("a new LTI");
        let person_name = constants.symbol(&format!("person{index}"));
        let years = constants.integer((index % 80) as i64);
        let augmentations = [
            (type_, SmemValue::Constant(person)),
            (name, SmemValue::Constant(person_name)),
            (city, SmemValue::Lti(cities[index % cities.len()])),
            (age, SmemValue::Constant(years)),
            (note, SmemValue::Constant(text)),
        ];
        smem.append(lti, &augmentations, &constants).unwrap();
    }
    smem.disconnect().expect("the facts are committed");
}

/// A database file made once under the target's scratch directory and kept for later runs:
/// `fill` writes it under a `.partial` name (what an interrupted run left there is removed
/// first), and it takes its name only when finished.
#[allow(clippy::disallowed_methods, reason = "the benchmark makes its own scratch file")]
fn scratch_database(
    folder: &str,
    name: &str,
    fill: impl FnOnce(&std::path::Path),
) -> std::path::PathBuf {
    let directory = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(folder);
    let path = directory.join(name);
    if path.exists() {
        return path;
    }
    std::fs::create_dir_all(&directory).expect("a scratch directory");
    let partial = directory.join(format!("{name}.partial"));
    for suffix in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{}{suffix}", partial.display()));
    }
    fill(&partial);
    std::fs::rename(&partial, &path).expect("the finished file takes its name");
    path
}

/// A benchmark's size from the environment variable `name`, else `default`.
fn size_from_env<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name).ok().and_then(|text| text.parse().ok()).unwrap_or(default)
}

fn smem_open(c: &mut Criterion) {
    let count = size_from_env("TERN_BENCH_SMEM_FACTS", 100_000);
    let mut constants = ConstantTable::new();
    let (type_, person, name) =
        (constants.symbol("type"), constants.symbol("person"), constants.symbol("name"));
    let wanted = constants.symbol(&format!("person{}", count / 2));
    let query = Query {
        positive: vec![
            CueElement { attr: type_, value: CueValue::Constant(person) },
            CueElement { attr: name, value: CueValue::Constant(wanted) },
        ],
        ..Query::default()
    };
    let mut group = c.benchmark_group("smem");
    group.bench_function(format!("open, query and retrieve over {count} facts"), |b| {
        let path = facts_file(count);
        b.iter(|| {
            let mut smem = on_file(&path);
            smem.connect().expect("the file database opens");
            let found = smem.query(&query, &constants, 1).expect("the query runs");
            let lti = found.first().copied().expect("the person is there");
            let record = smem.get(lti, &mut constants).expect("the LTI reads");
            black_box(record);
            smem.disconnect().expect("the database closes");
        })
    });
    group.finish();
}

/// An episodic memory on the file `path`, as `epmem --set database file` and `--set path`
/// make.
fn epmem_on_file(path: &std::path::Path) -> EpisodicMemory {
    let mut epmem = EpisodicMemory::new();
    epmem.settings.database = DatabaseChoice::File;
    epmem.settings.path = path.display().to_string();
    epmem
}

/// Makes the file database of `count` episodes once (its size names it): a counter, a clock
/// that goes round every 60 episodes, and a note replaced every episode.
fn episodes_file(count: u64) -> std::path::PathBuf {
    scratch_database("epmem-bench", &format!("episodes-{count}.db"), |partial| {
        fill_episodes(partial, count)
    })
}

/// Records `count` episodes into the file database at `partial`.
fn fill_episodes(partial: &std::path::Path, count: u64) {
    let mut constants = ConstantTable::new();
    let mut epmem = epmem_on_file(partial);
    epmem.settings.lazy_commit = true;
    epmem.connect().expect("the file database opens");
    let root = Symbol::identifier(0);
    let [count_attr, clock, note, n, text] =
        ["count", "clock", "note", "n", "text"].map(|name| constants.symbol(name));
    let line = constants.symbol("a line of text about this episode");
    let mut wmes = Vec::new();
    for episode in 0..count {
        wmes.clear();
        let value = constants.integer(episode as i64);
        let tick = constants.integer((episode % 60) as i64);
        // A new identifier for the note every episode, which takes over the old one's node.
        let id = Symbol::identifier(1 + (episode % 2) as u32);
        wmes.push(EpisodeWme { parent: root, attr: count_attr, value: WmValue::Constant(value) });
        wmes.push(EpisodeWme { parent: root, attr: clock, value: WmValue::Constant(tick) });
        wmes.push(EpisodeWme {
            parent: root,
            attr: note,
            value: WmValue::Identifier { id, lti: None },
        });
        wmes.push(EpisodeWme { parent: id, attr: n, value: WmValue::Constant(value) });
        wmes.push(EpisodeWme { parent: id, attr: text, value: WmValue::Constant(line) });
        epmem.record(root, &wmes, &constants).unwrap();
    }
    epmem.disconnect().expect("the episodes are committed");
}

fn epmem_open(c: &mut Criterion) {
    let count = size_from_env("TERN_BENCH_EPMEM_EPISODES", 100_000u64);
    let mut constants = ConstantTable::new();
    let [note, n] = ["note", "n"].map(|name| constants.symbol(name));
    let wanted = constants.integer((count / 2) as i64);
    // The note numbered half the count: one episode has it.
    let cue = Cue {
        id_count: 2,
        roots: vec![0],
        literals: vec![
            CueLiteral { parent: 0, attr: note, target: CueTarget::Id(1), negative: false },
            CueLiteral { parent: 1, attr: n, target: CueTarget::Constant(wanted), negative: false },
        ],
    };
    let mut group = c.benchmark_group("epmem");
    group.bench_function(format!("open, query and rebuild over {count} episodes"), |b| {
        let path = episodes_file(count);
        b.iter(|| {
            let mut epmem = epmem_on_file(&path);
            epmem.connect().expect("the file database opens");
            let found = epmem.query(&cue, &Bounds::default(), &constants).expect("the query runs");
            let episode = found.expect("the note is there").episode;
            black_box(epmem.episode(episode, &mut constants).expect("the episode reads"));
            epmem.disconnect().expect("the database closes");
        })
    });
    group.finish();
}

criterion_group!(
    benches,
    smem_query,
    smem_open,
    epmem_agent,
    epmem_record,
    epmem_query,
    epmem_open
);
criterion_main!(benches);
