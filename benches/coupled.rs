//! The coupled drainage of the bundled 1000-sphere case (`scenes/coupled-n1000.toml`, the
//! protocol of `docs/coupled-protocol.md`): stabilisation, network, 150 pc steps with fluid
//! forces and 1000+ DEM iterations each. `make bench` times Yade's run of the same protocol
//! (`yade-scripts/drainage_dem.py`) in the same run and prints the ratio.
//!
//! The exact profile is timed twice beside it: its default `converged` pc step and Yade's
//! protocol (`deformation.step_equilibrium.mode = "fixed-checks"`), `docs/quasi-static.md`.
//!
//! Then one timed run of the same protocol on the 40k-sphere packing
//! (`scenes/coupled-bench40k.toml`; the limit is 5 min, Yade is not run there: its
//! 150 steps of 1000+ iterations would take hours) and one of the exact profile's converged
//! pc steps on it (issue 16's 30 s), with both runs' pc-step iterations, written to
//! `target/bench/rows-coupled.txt` for `scripts/bench_report.py`. `COUPLED_BENCH_40K=0`
//! skips them.

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use std::time::{Duration, Instant};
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
    // issue 16: the exact profile's converged step beside Yade's protocol (fixed-checks) on
    // the same profile, in the same run
    for mode in ["converged", "fixed-checks"] {
        let o = [
            "profile=exact".parse().expect("override"),
            format!("deformation.step_equilibrium.mode={mode}")
                .parse()
                .expect("override"),
        ];
        let mut s =
            Scene::from_file_with(&root.join("scenes/coupled-n1000.toml"), &o).expect("scene");
        s.output.plots = false;
        s.output.vtk = false;
        s.output.pore_states = false;
        group.bench_function(format!("n1000/exact-{mode}"), |b| {
            b.iter(|| twophase::pipeline::run_scene(&s, None, out.path()).expect("coupled run"))
        });
    }
    group.finish();
    if std::env::var("COUPLED_BENCH_40K").is_ok_and(|v| v == "0") {
        return;
    }
    let scene40k = root.join("scenes/coupled-bench40k.toml");
    // Yade's protocol (the scene's yade profile), then the exact profile's converged pc steps
    // (issue 16: target 30 s) on the same packing, one timed run each
    let mut rows = String::new();
    let mut protocol_iterations = None;
    for (label, overrides) in [
        (
            "coupled drainage, N=40k, 150 steps (one run; limit 300 s)",
            vec![],
        ),
        (
            "  the same, exact profile, converged steps (target 30 s)",
            vec!["profile=exact".parse().expect("override")],
        ),
    ] {
        let mut big = Scene::from_file_with(&scene40k, &overrides).expect("scene");
        if !big.packing.exists() {
            eprintln!("skipping the 40k run: {} not found", big.packing.display());
            return;
        }
        big.output.plots = false;
        big.output.vtk = false;
        big.output.pore_states = false;
        let t = Instant::now();
        twophase::pipeline::run_scene(&big, None, out.path()).expect("coupled 40k run");
        let total = t.elapsed().as_secs_f64();
        let iterations = step_iterations(out.path());
        let ratio = match (protocol_iterations, iterations) {
            (Some(p), Some(i)) if i > 0 => format!(", {:.1}x fewer", p as f64 / i as f64),
            _ => String::new(),
        };
        protocol_iterations = protocol_iterations.or(iterations);
        rows += &format!(
            "{:<62} {:>12} {:>12} {:>9}\n",
            label,
            format!("{total:.1} s"),
            "—",
            "—"
        );
        if let Some(i) = iterations {
            rows += &format!("      pc-step DEM iterations: {i}{ratio}\n");
        }
    }
    print!("{rows}");
    let dir = root.join("target/bench");
    if std::fs::create_dir_all(&dir).is_ok() {
        let _ = std::fs::write(dir.join("rows-coupled.txt"), rows);
    }
}

/// The pc steps' DEM iterations of the run in `dir` (run.json
/// `deformation.equilibrium.steps.iterations`).
fn step_iterations(dir: &Path) -> Option<u64> {
    let text = std::fs::read_to_string(dir.join("run.json")).ok()?;
    let run: serde_json::Value = serde_json::from_str(&text).ok()?;
    run["deformation"]["equilibrium"]["steps"]["iterations"].as_u64()
}

criterion_group!(benches, bench_coupled);
criterion_main!(benches);
