//! Helpers shared by the integration tests.

use std::path::Path;

/// The drainage scene of a case, from what its provenance recorded of the Yade run.
pub fn drainage_scene(case: &Path) -> twophase::scene::Scene {
    use twophase::scene::*;
    let text = std::fs::read_to_string(case.join("provenance.toml")).unwrap();
    let prov: toml::Value = toml::from_str(&text).unwrap();
    let d = &prov["drainage"];
    let f = |k: &str| {
        d[k].as_float()
            .unwrap_or_else(|| panic!("{}: drainage.{k}", case.display()))
    };
    let schedule = ScheduleSetting::new(
        twophase::drainage::ScheduleSpec::Arange {
            start: f("pc_start"),
            step: f("pc_step"),
            end: f("pc_end"),
        },
        Some(LengthSpec::Value(f("norm_length"))),
    )
    .unwrap();
    let mut scene = Scene::new(case.join("packing.txt"), schedule);
    scene.surface_tension = f("surface_tension");
    scene.trapping = d["isPhaseTrapped"].as_bool().unwrap();
    scene.normalisation = NormalisationSection {
        length: LengthSpec::Value(f("pc_norm_length")),
    };
    scene.output = OutputSection {
        plots: false,
        vtk: false,
        ..Default::default()
    };
    scene
}
