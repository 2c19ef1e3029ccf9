//! Network construction (triangulation + pore geometry) on the bundled packings, yade and
//! exact profiles. `make bench` puts these next to Yade's `initialization()` measured in the
//! same run (`yade-scripts/bench_yade.py`).

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use std::time::Duration;
use twophase::network::build_network;
use twophase::packing::read_packing;
use twophase::profile::{NetworkOptions, Profile};

fn bench_network(c: &mut Criterion) {
    let cases = [
        ("n5000", "reference-data/n5000/packing.txt"),
        ("bench40k", "reference-data/bench40k/packing.txt"),
    ];
    let mut group = c.benchmark_group("network");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(8));
    for (name, path) in cases {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
        if !path.exists() {
            eprintln!("skipping {name}: {} not found", path.display());
            continue;
        }
        let (packing, _) = read_packing(&path).expect("bundled packing");
        let profile = Profile::Yade;
        let options = NetworkOptions::for_profile(profile);
        group.bench_function(format!("{name}/{}", profile.name()), |b| {
            b.iter(|| build_network(&packing, None, &options, Default::default(), true).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench_network);
criterion_main!(benches);
