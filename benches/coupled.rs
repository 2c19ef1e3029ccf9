//! The coupled drainage of the bundled 1000-sphere case (`scenes/coupled-n1000.toml`, the
//! protocol of `docs/coupled-protocol.md`): stabilisation, network, 150 pc steps with fluid
//! forces and 1000+ DEM iterations each. `make bench` times Yade's run of the same protocol
//! (`yade-scripts/drainage_dem.py`) in the same run and prints the ratio.

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use std::time::Duration;
use twophase::scene::Scene;

fn bench_coupled(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut scene = Scene::from_file(&root.join("scenes/coupled-n1000.toml")).expect("scene");
    scene.output.plots = false;
    scene.output.vtk = false;
    scene.output.pore_states = false;
    let out = tempfile::tempdir().expect("temp dir");
    let mut group = c.benchmark_group("coupled");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(60));
    group.bench_function("n1000/yade-150", |b| {
        b.iter(|| twophase::pipeline::run_scene(&scene, None, out.path()).expect("coupled run"))
    });
    group.finish();
}

criterion_group!(benches, bench_coupled);
criterion_main!(benches);
