//! The gate: for every case in `reference-data/`, the Rust `yade` profile reproduces the
//! recorded Yade results within the case's `tolerances.toml`.

use std::path::{Path, PathBuf};
use twophase::compare::{compare_dirs, Tolerances};
use twophase::network::ReservoirFaces;
use twophase::pipeline::network_job;
use twophase::profile::Profile;

mod common;
use common::drainage_scene;

/// Reference cases with a recorded Yade network.
fn cases() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference-data");
    let mut v: Vec<PathBuf> = std::fs::read_dir(root)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("yade-network").is_dir() && p.join("tolerances.toml").is_file())
        .collect();
    v.sort();
    v
}

#[test]
fn every_case_has_a_recorded_yade_network() {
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

#[test]
fn yade_profile_network_passes_the_gate_on_every_case() {
    for case in cases() {
        let out = tempfile::tempdir().unwrap();
        let profile = Profile::Yade;
        network_job(
            &case.join("packing.txt"),
            out.path(),
            profile,
            ReservoirFaces::default(),
        )
        .unwrap();
        let tol = Tolerances::from_file(&case.join("tolerances.toml")).unwrap();
        let agreement = compare_dirs(out.path(), &case.join("yade-network"), Some(&tol)).unwrap();
        assert!(
            agreement.passed(),
            "{}: {}",
            case.display(),
            agreement.to_markdown()
        );
        assert!(
            agreement.gated().count() >= 4,
            "the network quantities are gated"
        );
    }
}

#[test]
fn yade_profile_drainage_passes_the_gate_on_every_case() {
    let mut checked = 0;
    for case in cases()
        .into_iter()
        .filter(|c| c.join("yade-drainage").is_dir())
    {
        let out = tempfile::tempdir().unwrap();
        let scene = drainage_scene(&case);
        let run = twophase::pipeline::run_scene(&scene, None, out.path()).unwrap();
        assert_eq!(
            run.runs[0].drainage.result.wrc.len(),
            150,
            "{}",
            case.display()
        );
        let tol = Tolerances::from_file(&case.join("tolerances.toml")).unwrap();
        let agreement = compare_dirs(out.path(), &case.join("yade-drainage"), Some(&tol)).unwrap();
        assert!(
            agreement.passed(),
            "{}: {}",
            case.display(),
            agreement.to_markdown()
        );
        assert!(
            agreement.gated().count() >= 2,
            "drained steps and sw are gated"
        );
        checked += 1;
    }
    assert!(checked >= 3, "drainage references checked: {checked}");
}
