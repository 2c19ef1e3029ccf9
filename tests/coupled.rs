//! The coupled (deformable-skeleton) drainage: a small generated packing completes and its
//! vertical strain shrinks while saturated, then swells back (the seed's Fig. 6 shape).

use twophase::coupling::CouplingParams;
use twophase::dem::Equilibrium;
use twophase::drainage::ScheduleSpec;
use twophase::pack::{generate_packing, GenerateParams, PackingTarget};
use twophase::scene::*;

#[test]
fn small_packing_shrinks_then_swells() {
    let dir = tempfile::tempdir().unwrap();
    let (packing, _) = generate_packing(&GenerateParams {
        n: 400,
        seed: 3,
        target: PackingTarget::FixedFriction,
        ..GenerateParams::default()
    })
    .unwrap();
    let path = dir.path().join("packing.txt");
    twophase::packing::write_packing(&path, &packing, "test packing").unwrap();
    let schedule = ScheduleSetting::new(
        ScheduleSpec::Arange {
            start: 1e-5,
            step: 0.4,
            end: 15.0,
        },
        Some(LengthSpec::Named(NamedLength::YadeExample)),
    )
    .unwrap();
    let mut scene = Scene::new(path, schedule);
    scene.surface_tension = 10.0;
    scene.output = OutputSection {
        plots: false,
        vtk: false,
        force_steps: Some(vec![0, 10]),
        ..Default::default()
    };
    scene.deformation = Some(CouplingParams {
        step_equilibrium: Equilibrium {
            check_interval: 300,
            ..CouplingParams::default().step_equilibrium
        },
        ..CouplingParams::default()
    });
    let out = dir.path().join("out");
    let run = twophase::pipeline::run_scene(&scene, None, &out).unwrap();
    let r = &run.runs[0];
    let c = r.coupled.as_ref().expect("coupled");
    let wrc = &r.drainage.result.wrc;
    assert_eq!(c.steps.len(), wrc.len());
    assert!(wrc.last().unwrap().sw < 0.5, "the drainage went through");
    // The peak (largest shrinkage) lies inside the curve, and the curve swells back by a good
    // part of it by the end.
    let e: Vec<f64> = c.steps.iter().map(|s| s.strain_yy).collect();
    let (k, peak) = e
        .iter()
        .copied()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert!(peak < e[0], "shrinks: {e:?}");
    assert!(
        k > 0 && k + 1 < e.len(),
        "peak inside the curve: {k} of {}",
        e.len()
    );
    let recovered = (e[e.len() - 1] - peak) / (e[0] - peak);
    assert!(
        recovered > 0.2,
        "swells back: {recovered} of the shrinkage; {e:?}"
    );
    // Shrinkage happens while saturated: the peak is at or after the drainage starts.
    assert!(
        wrc[k].sw < 1.0 || wrc[k + 1].sw < 1.0,
        "peak near the onset of drainage"
    );
    // The results directory has the strain columns and the forces.
    let text = std::fs::read_to_string(out.join("wrc.csv")).unwrap();
    assert!(text.starts_with("step,pc,pc_norm,sw,n_drained,n_trapped,strain_yy,stress_yy"));
    let forces = std::fs::read_to_string(out.join("forces.csv")).unwrap();
    assert_eq!(forces.lines().count(), 1 + 2 * (packing.len() + 6));
}
