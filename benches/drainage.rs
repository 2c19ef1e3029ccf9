//! Drainage on the networks of the bundled packings, once the network exists: the full
//! event-resolved invasion with trapping (exact profile) and the 150-step stepped drainage of
//! Yade's example schedule (yade profile). `make bench` puts the latter next to Yade's 150
//! `invasion()` calls on the same packing, measured in the same run.

mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Duration;
use twophase::drainage::{drain_stepped, invade_events, Rules};

fn bench_drainage(c: &mut Criterion) {
    let mut group = c.benchmark_group("drainage");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(5));
    for (name, rel) in common::CASES {
        let Some(case) = common::example_drainage(name, rel) else {
            continue;
        };
        let (input, schedule) = (&case.input, &case.schedule);
        group.bench_function(format!("{name}/exact-events"), |b| {
            b.iter(|| invade_events(input, Rules::YADE).unwrap())
        });
        group.bench_function(format!("{name}/yade-150"), |b| {
            b.iter(|| drain_stepped(input, Rules::YADE, schedule).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench_drainage);
criterion_main!(benches);
