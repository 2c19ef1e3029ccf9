//! The forces gate: for every reference case with Yade forces (`reference-data/<case>/yade-forces/`,
//! written by `yade-scripts/forces.py`), the Rust network + drainage of the case's drainage scene
//! and the `yade`-profile forces at the same steps in the same gauge reproduce Yade's
//! `fluidForce` of every sphere and wall within `[forces] rel_to_max` of the case's
//! `tolerances.toml` (|ΔF| relative to the largest |F| of the step).

use std::path::{Path, PathBuf};
use twophase::compare::{compare_dirs, Tolerances};
use twophase::forces::{forces_at_steps, Gauge};
use twophase::output::tables::{forces_csv, read_forces_csv};
use twophase::profile::Profile;

fn cases() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference-data");
    let mut v: Vec<PathBuf> = std::fs::read_dir(root)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("yade-forces").is_dir() && p.join("tolerances.toml").is_file())
        .collect();
    v.sort();
    v
}

/// The drainage scene of a case without outputs (only the forces are compared here).
fn drainage_scene(case: &Path) -> twophase::scene::Scene {
    let mut scene = common::drainage_scene(case);
    scene.output = twophase::scene::OutputSection {
        plots: false,
        network: false,
        wrc: false,
        pore_states: false,
        events: false,
        vtk: false,
        ..Default::default()
    };
    scene
}

mod common;

/// The Yade force directories of a case: `yade-forces` (Yade's example gauge) and any
/// `yade-forces-*` (other gauges).
fn force_dirs(case: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(case)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_dir()
                && p.file_name()
                    .unwrap()
                    .to_string_lossy()
                    .starts_with("yade-forces")
        })
        .collect();
    v.sort();
    v
}

/// The steps and gauge Yade recorded.
fn yade_run(dir: &Path) -> (Vec<usize>, Gauge) {
    let text = std::fs::read_to_string(dir.join("run.json")).unwrap();
    let run: serde_json::Value = serde_json::from_str(&text).unwrap();
    let steps = run["force_steps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_u64().unwrap() as usize)
        .collect();
    let gauge = Gauge::from_name(run["gauge"].as_str().unwrap()).unwrap();
    (steps, gauge)
}

#[test]
fn every_network_case_has_yade_forces() {
    let names: Vec<String> = cases()
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for required in ["loose30", "n1000", "n5000"] {
        assert!(
            names.iter().any(|n| n == required),
            "{required} missing: {names:?}"
        );
    }
}

/// Runs the Rust network, drainage and `yade`-profile forces of `case` and gates them against
/// every Yade force directory of the case.
fn check_case(case: &Path) {
    let out = tempfile::tempdir().unwrap();
    let scene = drainage_scene(case);
    let run = twophase::pipeline::run_scene(&scene, None, out.path()).unwrap();
    let pr = &run.runs[0];
    let input = &pr.input;
    for dir in force_dirs(case) {
        let name = format!(
            "{}/{}",
            case.file_name().unwrap().to_string_lossy(),
            dir.file_name().unwrap().to_string_lossy()
        );
        let (steps, gauge) = yade_run(&dir);
        let frames = forces_at_steps(
            &Profile::Yade.options().forces,
            &pr.network,
            &run.packing,
            input,
            &pr.drainage.result,
            &steps,
            gauge,
            scene.surface_tension,
        )
        .unwrap()
        .frames;
        let ours_dir = out.path().join(dir.file_name().unwrap());
        std::fs::create_dir_all(&ours_dir).unwrap();
        std::fs::write(ours_dir.join("forces.csv"), forces_csv(&frames)).unwrap();
        std::fs::write(ours_dir.join("run.json"), "{\"program\": \"twophase\"}").unwrap();

        // Per-step summary (printed with --nocapture), then the gate.
        let yade_text = std::fs::read_to_string(dir.join("forces.csv")).unwrap();
        let yade = read_forces_csv(&yade_text, pr.network.n_spheres).unwrap();
        assert_eq!(yade.len(), frames.len(), "{name}");
        for ((k, ours), (ky, theirs)) in frames.iter().zip(&yade) {
            assert_eq!(k, ky);
            let scale = theirs.max_norm();
            let (mut worst, mut bit) = (0.0f64, 0usize);
            for (a, b) in ours.force.iter().zip(&theirs.force) {
                let d =
                    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
                worst = worst.max(d / scale);
                bit += (a == b) as usize;
            }
            println!(
                "{name} ({}) step {k}: max |ΔF|/max|F| = {worst:.3e}, bit-identical bodies {bit}/{}",
                gauge.name(),
                ours.force.len()
            );
        }
        let tol = Tolerances::from_file(&case.join("tolerances.toml")).unwrap();
        let agreement = compare_dirs(&ours_dir, &dir, Some(&tol)).unwrap();
        assert!(agreement.passed(), "{name}: {}", agreement.to_markdown());
        assert!(
            agreement.gated().any(|(file, _)| file == "forces.csv"),
            "{name}: forces.csv is gated"
        );
    }
}

#[test]
fn yade_profile_forces_pass_the_gate_on_every_case() {
    let mut checked = 0;
    for case in cases() {
        check_case(&case);
        checked += 1;
    }
    assert!(checked >= 3, "force references checked: {checked}");
}

/// The same gate on a case folder outside `reference-data/` (e.g. the 40k benchmark packing,
/// whose Yade run uses the walls-first layout): `FORCES_CASE=DIR cargo test --release --test
/// forces_gate -- --ignored --nocapture`. DIR holds `packing.txt`, `provenance.toml` (with the
/// `[drainage]` section), `tolerances.toml` and `yade-forces/`.
#[test]
#[ignore]
fn yade_profile_forces_pass_the_gate_on_an_extra_case() {
    let dir = std::env::var("FORCES_CASE").expect("FORCES_CASE=DIR");
    check_case(Path::new(&dir));
}
