//! Drainage on the networks of the bundled packings, once the network exists: the full
//! event-resolved invasion with trapping (exact profile) and the 150-step stepped drainage of
//! Yade's example schedule (yade profile). `make bench` puts the latter next to Yade's 150
//! `invasion()` calls on the same packing, measured in the same run.

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use std::time::Duration;
use twophase::drainage::{drain_stepped, invade_events, Normalisation, Rules, Schedule};
use twophase::network::build_network;
use twophase::packing::read_packing;
use twophase::pipeline::drainage_input;
use twophase::profile::{NetworkOptions, Profile};

fn bench_drainage(c: &mut Criterion) {
    let mut group = c.benchmark_group("drainage");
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
        // Yade's example: γ = 10, pc = pg·γ/L for pg in arange(1e-5, 15, 0.1), L = (r_max + r_min)/2.
        let gamma = 10.0;
        let (lo, hi) = packing.radius_range();
        let units = Normalisation {
            surface_tension: gamma,
            length: (hi + lo) / 2.0,
        };
        let schedule = Schedule::arange(1e-5, 0.1, 15.0, units).unwrap();
        let input = drainage_input(&net, gamma, true);
        group.bench_function(format!("{name}/exact-events"), |b| {
            b.iter(|| invade_events(&input, Rules::YADE).unwrap())
        });
        group.bench_function(format!("{name}/yade-150"), |b| {
            b.iter(|| drain_stepped(&input, Rules::YADE, &schedule).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench_drainage);
criterion_main!(benches);
