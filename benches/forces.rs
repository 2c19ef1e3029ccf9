//! Fluid forces on the networks of the bundled packings, once the network and the drainage
//! exist: the per-network precomputation of both profiles (parallel over cells) and the
//! per-state evaluation (one pass over the cells, plus the interface throats in the exact
//! profile), at step 50 of Yade's example schedule (the front is in the middle of the box).
//! Yade's own timings of the same calls are in `yade-forces/run.json` of each case
//! (`first_force_call_s`: the cache build; `force_calls_s`: the cached calls).

mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Duration;
use twophase::drainage::{drain_stepped, Rules};
use twophase::forces::{phase_state, ExactForces, ExactOptions, Gauge, YadeForces};
use twophase::profile::ContactLines;

fn bench_forces(c: &mut Criterion) {
    let mut group = c.benchmark_group("forces");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(5));
    for (name, rel) in common::CASES {
        let Some(case) = common::example_drainage(name, rel) else {
            continue;
        };
        let (input, schedule) = (&case.input, &case.schedule);
        let (packing, net, gamma) = (&case.packing, &case.net, case.gamma);
        let result = drain_stepped(input, Rules::YADE, schedule).unwrap();
        let state = phase_state(input, &result, 50, Gauge::YadeExample);
        let yade = YadeForces::new(net, packing).unwrap();
        let exact = ExactForces::new(net, packing).unwrap();
        let opts = ExactOptions {
            surface_tension: gamma,
            contact_lines: ContactLines::Msp,
        };
        group.bench_function(format!("{name}/yade-precompute"), |b| {
            b.iter(|| YadeForces::new(net, packing).unwrap())
        });
        group.bench_function(format!("{name}/yade-evaluate"), |b| {
            b.iter(|| yade.forces(&state.pressure).unwrap())
        });
        group.bench_function(format!("{name}/exact-precompute"), |b| {
            b.iter(|| ExactForces::new(net, packing).unwrap())
        });
        group.bench_function(format!("{name}/exact-evaluate"), |b| {
            b.iter(|| exact.forces(&state, &opts).unwrap())
        });
        group.bench_function(format!("{name}/phase-state"), |b| {
            b.iter(|| phase_state(input, &result, 50, Gauge::YadeExample))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_forces);
criterion_main!(benches);
