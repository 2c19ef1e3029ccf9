//! The coupled gate: the Rust yade profile on `scenes/coupled-n1000.toml` against Yade's run of
//! the same protocol (`reference-data/n1000/yade-coupled/`), within the limits of
//! `reference-data/n1000/tolerances-coupled.toml` — the where Yade can meet them against
//! itself, the measured Yade-vs-Yade scatter where it cannot.

use std::path::Path;
use twophase::compare::{compare_dirs, Tolerances};
use twophase::scene::Scene;

#[test]
fn coupled_n1000_within_the_yade_scatter() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut scene = Scene::from_file(&root.join("scenes/coupled-n1000.toml")).unwrap();
    scene.output.plots = false;
    scene.output.vtk = false;
    let out = tempfile::tempdir().unwrap();
    twophase::pipeline::run_scene(&scene, None, out.path()).unwrap();
    let case = root.join("reference-data/n1000");
    let tol = Tolerances::from_file(&case.join("tolerances-coupled.toml")).unwrap();
    let agreement = compare_dirs(out.path(), &case.join("yade-coupled"), Some(&tol)).unwrap();
    assert!(agreement.passed(), "{}", agreement.to_markdown());
    assert!(
        agreement.gated().count() >= 6,
        "strain and saturation are gated"
    );
    // The same limits hold between Yade and each of its perturbed runs (the tolerances' own
    // basis: provenance [coupled.scatter] and [coupled.scatter_runs]).
    let mut perturbed = vec![case.join("yade-coupled-perturbed")];
    for entry in std::fs::read_dir(case.join("yade-coupled-scatter")).unwrap() {
        perturbed.push(entry.unwrap().path());
    }
    assert!(
        perturbed.len() >= 9,
        "{} perturbed Yade runs",
        perturbed.len()
    );
    for dir in &perturbed {
        let yade_vs_yade = compare_dirs(&case.join("yade-coupled"), dir, Some(&tol)).unwrap();
        assert!(
            yade_vs_yade.passed(),
            "{}: {}",
            dir.display(),
            yade_vs_yade.to_markdown()
        );
    }
}
