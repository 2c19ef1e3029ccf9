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
    Scene {
        packing: case.join("packing.txt"),
        profile: ProfileChoice::Yade,
        surface_tension: f("surface_tension"),
        trapping: d["isPhaseTrapped"].as_bool().unwrap(),
        body_criterion: true,
        reservoirs: Default::default(),
        normalisation: NormalisationSection {
            length: LengthSpec::Value(f("pc_norm_length")),
        },
        schedule: ScheduleSection {
            start: Some(f("pc_start")),
            step: Some(f("pc_step")),
            end: Some(f("pc_end")),
            length: Some(LengthSpec::Value(f("norm_length"))),
            ..Default::default()
        },
        network: Default::default(),
        output: OutputSection {
            plots: false,
            vtk: false,
            ..Default::default()
        },
        deformation: None,
    }
}
