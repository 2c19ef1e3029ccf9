//! Fluid forces on the networks of the bundled packings, once the network and the drainage
//! exist: the per-network precomputation of both profiles (parallel over cells) and the
//! per-state evaluation (one pass over the cells, plus the interface throats in the exact
//! profile), at step 50 of Yade's example schedule (the front is in the middle of the box).
//! Yade's own timings of the same calls are in `yade-forces/run.json` of each case
//! (`first_force_call_s`: the cache build; `force_calls_s`: the cached calls).

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use std::time::Duration;
use twophase::drainage::{drain_stepped, Normalisation, Rules, Schedule};
use twophase::forces::{phase_state, ContactLines, ExactForces, ExactOptions, Gauge, YadeForces};
use twophase::network::build_network;
use twophase::packing::read_packing;
use twophase::pipeline::drainage_input;
use twophase::profile::{NetworkOptions, Profile};

fn bench_forces(c: &mut Criterion) {
    let mut group = c.benchmark_group("forces");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(5));
    for (name, path) in [
        ("n5000", "reference-data/n5000/packing.txt"),
        ("bench40k", "reference-data/bench40k/packing.txt"),
    ] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
        if !path.exists() {
            eprintln!("skipping {name}: {} not found", path.display());
            continue;
        }
        let (packing, _) = read_packing(&path).expect("bundled packing");
        let options = NetworkOptions::for_profile(Profile::Yade);
        let net = build_network(&packing, None, &options, Default::default(), true).unwrap();
        let gamma = 10.0;
        let (lo, hi) = packing.radius_range();
        let units = Normalisation {
            surface_tension: gamma,
            length: (hi + lo) / 2.0,
        };
        let schedule = Schedule::arange(1e-5, 0.1, 15.0, units).unwrap();
        let input = drainage_input(&net, gamma, true);
        let result = drain_stepped(&input, Rules::YADE, &schedule).unwrap();
        let state = phase_state(&input, &result, 50, Gauge::YadeExample);
        let yade = YadeForces::new(&net, &packing).unwrap();
        let exact = ExactForces::new(&net, &packing).unwrap();
        let opts = ExactOptions {
            surface_tension: gamma,
            contact_lines: ContactLines::Msp,
        };
        group.bench_function(format!("{name}/yade-precompute"), |b| {
            b.iter(|| YadeForces::new(&net, &packing).unwrap())
        });
        group.bench_function(format!("{name}/yade-evaluate"), |b| {
            b.iter(|| yade.forces(&state.pressure).unwrap())
        });
        group.bench_function(format!("{name}/exact-precompute"), |b| {
            b.iter(|| ExactForces::new(&net, &packing).unwrap())
        });
        group.bench_function(format!("{name}/exact-evaluate"), |b| {
            b.iter(|| exact.forces(&state, &opts).unwrap())
        });
        group.bench_function(format!("{name}/phase-state"), |b| {
            b.iter(|| phase_state(&input, &result, 50, Gauge::YadeExample))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_forces);
criterion_main!(benches);
