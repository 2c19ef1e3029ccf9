//! Cost of one DEM iteration on the bundled 1k, 5k and 40k packings, in the scene that
//! `yade-scripts/dem_bench.py` times in Yade (spheres in frictionless walls at their extents,
//! all walls servo-controlled to 1e5 Pa, Yade's drainage-example engines). When Yade's JSON of
//! the same run is in `target/bench/yade-dem-<case>.json`, the ratio is written to
//! `target/bench/rows-dem.txt`, which `scripts/bench_report.py` prints with the other rows.
//!
//! Each case is timed on the serial and on the parallel (rayon) path; both give the same bits
//! (`DemParams::parallel_min_spheres` picks one, the row marked "default"). Yade runs on one
//! thread. The 40k case is skipped unless `DEM_BENCH_40K=1` (its Yade JSON takes minutes:
//! `PACKING=reference-data/bench40k/packing.txt OUT=target/bench/yade-dem-bench40k.json
//! ITERS=500 nice yade -x -n yade-scripts/dem_bench.py`).

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use std::time::{Duration, Instant};
use twophase::dem::{Dem, DemParams, FrictMat};
use twophase::packing::read_packing;

const CASES: [(&str, &str); 3] = [
    ("n1000", "reference-data/n1000/packing.txt"),
    ("n5000", "reference-data/n5000/packing.txt"),
    ("bench40k", "reference-data/bench40k/packing.txt"),
];

fn scene(path: &Path, parallel_min_spheres: usize) -> Dem {
    let (packing, _) = read_packing(path).expect("bundled packing");
    let mut dem = Dem::new(
        &packing,
        &packing.extents(),
        FrictMat::default(),
        FrictMat::frictionless_wall(),
        DemParams {
            parallel_min_spheres,
            ..DemParams::default()
        },
    )
    .expect("scene");
    dem.control.max_vel = 10.0;
    dem.set_isotropic_stress(-1e5);
    dem.run(1000); // as dem_bench.py's WARMUP
    dem
}

fn yade_iteration_s(case: &str) -> Option<f64> {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("target/bench/yade-dem-{case}.json"));
    let text = std::fs::read_to_string(path).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v["timings"]["dem_iteration_s"].as_f64()
}

fn bench_dem(c: &mut Criterion) {
    let mut group = c.benchmark_group("dem");
    group.sample_size(20);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(5));
    let mut rows = String::new();
    for (name, rel) in CASES {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
        if !path.exists() {
            eprintln!("skipping {name}: {} not found", path.display());
            continue;
        }
        let big = name == "bench40k";
        if big && std::env::var("DEM_BENCH_40K").map_or(true, |v| v != "1") {
            eprintln!("skipping {name} (DEM_BENCH_40K=1 times it)");
            continue;
        }
        for (path_name, threshold) in [("serial", usize::MAX), ("parallel", 0)] {
            let mut dem = scene(&path, threshold);
            let default =
                (dem.len() >= DemParams::default().parallel_min_spheres) == (threshold == 0);
            let label = if default {
                format!("iteration-{path_name} (default)")
            } else {
                format!("iteration-{path_name}")
            };
            group.bench_function(format!("{name}/iteration-{path_name}"), |b| {
                b.iter(|| dem.step())
            });
            // a plain timing of the same work for the ratio row
            let t = Instant::now();
            let n = if big { 300 } else { 1000 };
            dem.run(n);
            let rust = t.elapsed().as_secs_f64() / n as f64;
            let yade = yade_iteration_s(name);
            let ratio = yade
                .map(|y| format!("{:.1}×", y / rust))
                .unwrap_or_else(|| "—".into());
            let yade_text = yade
                .map(|y| format!("{:.2} ms", y * 1e3))
                .unwrap_or_else(|| "—".into());
            rows.push_str(&format!(
                "{:<62} {:>12} {:>12} {:>9}\n",
                format!(
                    "DEM {label}, N={} ({} contacts)",
                    dem.len(),
                    dem.contact_counts().0 + dem.contact_counts().1
                ),
                format!("{:.3} ms", rust * 1e3),
                yade_text,
                ratio
            ));
        }
    }
    group.finish();
    if std::env::var("DEM_BENCH_PACK").is_ok_and(|v| v == "1") {
        rows.push_str(&pack_rows());
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench");
    if std::fs::create_dir_all(&dir).is_ok() {
        let _ = std::fs::write(dir.join("rows-dem.txt"), &rows);
    }
    print!("{rows}");
}

/// One timed `generate_packing` per size (the seed's PSD and porosity 0.34), next to the wall
/// clock Yade's example procedure needed for its packing of the same N (recorded in the case's
/// `provenance.toml`: not the same run, and a different procedure, hence "recorded").
fn pack_rows() -> String {
    use twophase::pack::{generate_packing, GenerateParams};
    let mut rows = String::new();
    for (n, case) in [(5000usize, "n5000"), (40000, "bench40k")] {
        let t = Instant::now();
        let result = generate_packing(&GenerateParams {
            n,
            ..GenerateParams::default()
        });
        let rust = t.elapsed().as_secs_f64();
        let porosity = match &result {
            Ok((_, r)) => format!("{:.4}", r.porosity),
            Err(e) => format!("failed: {e}"),
        };
        let prov = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("reference-data/{case}/provenance.toml"));
        let yade = std::fs::read_to_string(prov)
            .ok()
            .and_then(|t| t.parse::<toml::Table>().ok())
            .and_then(|t| t.get("packing")?.get("wall_clock_s")?.as_float());
        rows.push_str(&format!(
            "{:<62} {:>12} {:>12} {:>9}\n",
            format!("pack N={n} (porosity {porosity}; Yade recorded)"),
            format!("{rust:.1} s"),
            yade.map(|y| format!("{y:.1} s"))
                .unwrap_or_else(|| "—".into()),
            yade.map(|y| format!("{:.1}×", y / rust))
                .unwrap_or_else(|| "—".into()),
        ));
    }
    rows
}

criterion_group!(benches, bench_dem);
criterion_main!(benches);
