//! The robot agent's speed: one job of the strategy experiment, 20 find requests in the
//! default building with every strategy family but interaction (S+L+E) and the world's
//! shuffle 0.2 between requests, from the robot's start to the last report. Throughput is in
//! decision cycles, so criterion reports the robot's decisions per second beside the time.
//!
//! `cargo bench -p tern-robot --bench requests`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use tern_experiment::{Job, Runner, StrategySet};
use tern_robot::RobotRunner;

fn job(seed: u64) -> Job {
    Job {
        seed,
        set: "S+L+E".parse::<StrategySet>().expect("a set"),
        requests: 20,
        move_probability: 0.2,
    }
}

fn twenty_requests(c: &mut Criterion) {
    let runner = RobotRunner::default_building();
    let mut group = c.benchmark_group("robot");
    group.sample_size(10);
    for seed in [1, 2] {
        let outcomes = runner.run(&job(seed)).expect("the robot runs");
        let decisions: u64 = outcomes.iter().filter_map(|outcome| outcome.decisions).sum();
        group.throughput(Throughput::Elements(decisions));
        group.bench_function(format!("twenty-requests/seed-{seed}"), |b| {
            b.iter(|| runner.run(&job(seed)).expect("the robot runs"));
        });
    }
    group.finish();
}

criterion_group!(benches, twenty_requests);
criterion_main!(benches);
